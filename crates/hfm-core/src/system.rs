//! The chain as an ODE system for the integrators: `y = [theta, omega]`.

use crate::contact::Pegs;
use crate::dynamics::{self, AppliedForces, Loads, TorsionalSprings, Workspace};
use crate::integrate::{Mechanical, OdeSystem};
use crate::model::Chain;

/// The loads a chain carries itself: its joints' springs
/// ([`Chain::with_springs`]) and its pegs ([`Chain::with_obstacles`]), each
/// if it has them.
pub type ChainLoads = (Option<TorsionalSprings>, Option<Pegs>);

/// The loads of `chain` ([`ChainLoads`]).
pub fn chain_loads(chain: &Chain) -> ChainLoads {
    (chain.springs().cloned(), Pegs::of(chain))
}

/// The chain under a motor torque that is constant between calls of
/// [`ChainSystem::set_torque`], and under the loads `F` ([`AppliedForces`]:
/// springs, contacts). By default the loads are the chain's own
/// ([`ChainLoads`]: its springs and its pegs, if it has any); without them
/// the chain is the free chain of the paper, computed exactly as without
/// loads.
#[derive(Clone)]
pub struct ChainSystem<F = ChainLoads> {
    chain: Chain,
    ws: Workspace,
    tau: f64,
    forces: F,
    loads: Loads,
}

impl<F> std::fmt::Debug for ChainSystem<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChainSystem")
            .field("chain", &self.chain)
            .field("tau", &self.tau)
            .field("forces", &std::any::type_name::<F>())
            .finish_non_exhaustive()
    }
}

impl ChainSystem {
    /// The chain under the torque `tau` (N m), with its springs and among
    /// its pegs if it has any.
    pub fn new(chain: Chain, tau: f64) -> Self {
        let n = chain.links();
        Self {
            ws: Workspace::new(n),
            loads: Loads::new(n),
            forces: chain_loads(&chain),
            chain,
            tau,
        }
    }
}

impl<F> ChainSystem<F> {
    /// The same chain and torque under the loads `forces` instead (they
    /// replace the chain's pegs), evaluated once per right-hand side at its
    /// `(t, theta, omega)`.
    pub fn with_forces<G: AppliedForces>(self, forces: G) -> ChainSystem<G> {
        ChainSystem {
            chain: self.chain,
            ws: self.ws,
            tau: self.tau,
            forces,
            loads: self.loads,
        }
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
    /// The applied loads.
    pub fn forces(&self) -> &F {
        &self.forces
    }
    /// The applied loads, to change (the integrator must be restarted).
    pub fn forces_mut(&mut self) -> &mut F {
        &mut self.forces
    }
}

impl<F: AppliedForces> ChainSystem<F> {
    /// The loads at `(t, theta, omega)`, in the reused buffer.
    #[inline]
    fn eval_loads(&mut self, t: f64, theta: &[f64], omega: &[f64]) {
        self.loads.clear();
        self.forces.apply(t, theta, omega, &mut self.loads);
    }
}

impl<F: AppliedForces> OdeSystem for ChainSystem<F> {
    fn dim(&self) -> usize {
        2 * self.chain.links()
    }
    /// The link angles `theta` wind without bound as the chain spins.
    fn periodic(&self) -> usize {
        self.chain.links()
    }
    /// The loads' limit ([`AppliedForces::step_limit`]).
    fn step_limit(&mut self, t: f64, y: &[f64]) -> f64 {
        if F::ACTIVE && self.forces.active() {
            let (theta, omega) = y.split_at(self.chain.links());
            self.forces.step_limit(t, theta, omega)
        } else {
            f64::INFINITY
        }
    }
    /// The loads' corners ([`AppliedForces::corner_margin`]).
    fn corner_margin(&mut self, _t: f64, y: &[f64]) -> f64 {
        if F::ACTIVE && self.forces.active() {
            let (theta, omega) = y.split_at(self.chain.links());
            self.forces.corner_margin(theta, omega)
        } else {
            f64::INFINITY
        }
    }
    fn commit_corners(&mut self, _t: f64, y: &[f64]) {
        if F::ACTIVE && self.forces.active() {
            let (theta, omega) = y.split_at(self.chain.links());
            self.forces.commit_corners(theta, omega);
        }
    }
    #[inline]
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.chain.links();
        let (theta, omega) = y.split_at(n);
        let (dtheta, domega) = dy.split_at_mut(n);
        dtheta.copy_from_slice(omega);
        if F::ACTIVE && self.forces.active() {
            self.eval_loads(t, theta, omega);
            dynamics::accel_with_loads_into(
                &self.chain,
                &mut self.ws,
                theta,
                omega,
                self.tau,
                &self.loads,
                domega,
            );
        } else {
            dynamics::accel_into(&self.chain, &mut self.ws, theta, omega, self.tau, domega);
        }
    }
}

impl<F: AppliedForces> Mechanical for ChainSystem<F> {
    /// The loads are part of `F` ("every force but the damping"), evaluated
    /// at the stage `(t, q, v_stage)`.
    fn stage_accel(
        &mut self,
        t: f64,
        q: &[f64],
        v_stage: &[f64],
        v_star: &[f64],
        hg: f64,
        a: &mut [f64],
    ) {
        if F::ACTIVE && self.forces.active() {
            self.eval_loads(t, q, v_stage);
            dynamics::implicit_accel_with_loads_into(
                &self.chain,
                &mut self.ws,
                q,
                v_stage,
                v_star,
                self.tau,
                &self.loads,
                hg,
                a,
            );
        } else {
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
    }
    fn damped_solve(&mut self, q: &[f64], v: &[f64], hg: f64, out: &mut [f64]) {
        dynamics::damped_solve_into(&self.chain, &mut self.ws, q, v, hg, out);
    }
}
