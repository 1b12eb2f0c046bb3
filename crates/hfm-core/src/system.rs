//! The chain as an ODE system for the integrators: `y = [theta, omega]`.

use crate::dynamics::{self, Workspace};
use crate::integrate::{Mechanical, OdeSystem};
use crate::model::Chain;

/// The chain under a motor torque that is constant between calls of
/// [`ChainSystem::set_torque`].
#[derive(Debug, Clone)]
pub struct ChainSystem {
    chain: Chain,
    ws: Workspace,
    tau: f64,
}

impl ChainSystem {
    /// The chain under the torque `tau` (N m).
    pub fn new(chain: Chain, tau: f64) -> Self {
        let ws = Workspace::new(chain.links());
        Self { chain, ws, tau }
    }
    /// The chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }
    /// The motor torque, N m.
    pub fn torque(&self) -> f64 {
        self.tau
    }
    /// Change the motor torque, N m (the integrator must be restarted).
    pub fn set_torque(&mut self, tau: f64) {
        self.tau = tau;
    }
}

impl OdeSystem for ChainSystem {
    fn dim(&self) -> usize {
        2 * self.chain.links()
    }
    /// The link angles `theta` wind without bound as the chain spins.
    fn periodic(&self) -> usize {
        self.chain.links()
    }
    #[inline]
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.chain.links();
        let (theta, omega) = y.split_at(n);
        let (dtheta, domega) = dy.split_at_mut(n);
        dtheta.copy_from_slice(omega);
        dynamics::accel_into(&self.chain, &mut self.ws, theta, omega, self.tau, domega);
    }
}

impl Mechanical for ChainSystem {
    fn stage_accel(
        &mut self,
        _t: f64,
        q: &[f64],
        v_stage: &[f64],
        v_star: &[f64],
        hg: f64,
        a: &mut [f64],
    ) {
        dynamics::implicit_accel_into(
            &self.chain,
            &mut self.ws,
            q,
            v_stage,
            v_star,
            self.tau,
            hg,
            a,
        );
    }
    fn damped_solve(&mut self, q: &[f64], v: &[f64], hg: f64, out: &mut [f64]) {
        dynamics::damped_solve_into(&self.chain, &mut self.ws, q, v, hg, out);
    }
}
