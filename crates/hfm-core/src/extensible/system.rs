//! The extensible chain as an ODE system: `y = (theta, s, omega, s')`.

use super::{ExtensibleChain, Workspace};
use crate::error::{Error, Result};
use crate::integrate::{Mechanical, OdeSystem};
use crate::simulator::{Simulator, SolverOptions, TcpPolar};

/// The extensible chain under a motor torque constant between calls of
/// [`ExtensibleSystem::set_torque`]; [`Simulator::with_system`] integrates it
/// with every method (the axial damping is taken implicitly with the joint
/// damping).
#[derive(Debug, Clone)]
pub struct ExtensibleSystem {
    ext: ExtensibleChain,
    ws: Workspace,
    tau: f64,
}

impl ExtensibleSystem {
    /// The chain under the torque `tau` (N m).
    pub fn new(ext: ExtensibleChain, tau: f64) -> Self {
        let n = ext.links();
        Self {
            ws: Workspace::new(n),
            ext,
            tau,
        }
    }

    /// The chain.
    pub fn chain(&self) -> &ExtensibleChain {
        &self.ext
    }

    /// The motor torque, N m.
    pub fn torque(&self) -> f64 {
        self.tau
    }

    /// Change the motor torque, N m (the integrator must be restarted).
    pub fn set_torque(&mut self, tau: f64) {
        self.tau = tau;
    }

    /// The accelerations `(alpha, s'')` at the state `y` (O(N)).
    pub fn accel_into(&mut self, y: &[f64], acc: &mut [f64]) {
        let dim = 2 * self.ext.links();
        let (q, v) = y.split_at(dim);
        self.ws.set_forces(&self.ext, q, v, v, self.tau);
        self.ws.recursion(&self.ext, q, Some(v), 0.0, acc);
    }

    /// A simulator of the chain under the torque `tau` (N m) from the state
    /// `y0 = (theta, s, omega, s')` at `t = 0`.
    pub fn simulator(
        ext: ExtensibleChain,
        y0: &[f64],
        tau: f64,
        opts: &SolverOptions,
    ) -> Result<Simulator<Self>> {
        if !tau.is_finite() {
            return Err(Error::InvalidOption {
                field: "torque",
                value: tau,
                requirement: "must be finite (N m)",
            });
        }
        Simulator::with_tcp(Self::new(ext, tau), y0, opts)
    }
}

impl TcpPolar for ExtensibleSystem {
    fn tcp_at(&self, y: &[f64]) -> [f64; 2] {
        self.ext.tcp(&y[..2 * self.ext.links()])
    }
    fn tcp_velocity_at(&self, y: &[f64]) -> [f64; 2] {
        self.ext.tcp_and_velocity(y).1
    }
    fn tcp_polar(&self, y: &[f64]) -> (f64, f64) {
        let (p, v) = self.ext.tcp_and_velocity(y);
        crate::simulator::polar_of_point(p, v)
    }
}

impl OdeSystem for ExtensibleSystem {
    fn dim(&self) -> usize {
        4 * self.ext.links()
    }
    /// The link angles lead `y` and wind without bound.
    fn periodic(&self) -> usize {
        self.ext.links()
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let dim = 2 * self.ext.links();
        let (dq, dv) = dy.split_at_mut(dim);
        dq.copy_from_slice(&y[dim..]);
        self.accel_into(y, dv);
    }
}

impl Mechanical for ExtensibleSystem {
    fn stage_accel(
        &mut self,
        _t: f64,
        q: &[f64],
        v_stage: &[f64],
        v_star: &[f64],
        hg: f64,
        a: &mut [f64],
    ) {
        self.ws.set_forces(&self.ext, q, v_star, v_stage, self.tau);
        self.ws.recursion(&self.ext, q, Some(v_stage), hg, a);
    }
    fn damped_solve(&mut self, q: &[f64], v: &[f64], hg: f64, out: &mut [f64]) {
        self.ws.set_damping_forces(&self.ext, v);
        self.ws.recursion(&self.ext, q, None, hg, out);
    }
}
