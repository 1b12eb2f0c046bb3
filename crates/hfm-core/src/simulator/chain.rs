//! What a simulator of a chain adds: the motor torque as its input, the
//! TCP's unwrapped polar angle `phi`, and the end of the first cycle
//! ([`super::polar`]).

use super::polar::{phi_in_step, tracked, TcpPolar};
use super::{Event, FirstCycle, Simulator, SolverOptions};
use crate::dynamics::AppliedForces;
use crate::error::{Error, Result};
use crate::integrate::event;
use crate::integrate::Mechanical;
use crate::model::Chain;
use crate::state::State;
use crate::system::ChainSystem;
use std::f64::consts::TAU;

fn check_torque(tau: f64) -> Result<()> {
    if tau.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidOption {
            field: "torque",
            value: tau,
            requirement: "must be finite (N m)",
        })
    }
}

impl Simulator {
    /// A simulator of `chain` from `state` under the torque `tau` (N m),
    /// among the chain's pegs if it has any ([`Chain::with_obstacles`]).
    pub fn new(chain: Chain, state: &State, tau: f64, opts: &SolverOptions) -> Result<Self> {
        Self::with_chain(ChainSystem::new(chain, tau), state, opts)
    }
}

impl<S: TcpPolar + 'static> Event<S> {
    /// The end of the first cycle in the direction `sign` (the torque's,
    /// MODEL.md): rising, terminal ([`FirstCycle`]).
    pub fn first_cycle(sign: f64) -> Self {
        Self::with_function(FirstCycle::new(sign))
            .direction(super::Direction::Rising)
            .terminal(true)
            .named("first cycle")
    }
}

impl<F: AppliedForces> Simulator<ChainSystem<F>> {
    /// A simulator of the chain system `sys` (a chain with its torque and
    /// loads) from `state`; it tracks the TCP's polar angle.
    pub fn with_chain(sys: ChainSystem<F>, state: &State, opts: &SolverOptions) -> Result<Self> {
        opts.validate()?;
        let n = sys.chain().links();
        for (field, v) in [("theta0", &state.theta), ("omega0", &state.omega)] {
            if v.len() != n {
                return Err(Error::SizeMismatch {
                    field,
                    got: v.len(),
                    expected: n,
                });
            }
        }
        check_torque(sys.torque())?;
        sys.chain().require_rigid_links(
            "extensible links run on hfm_core::extensible::ExtensibleSystem, \
             not on the rigid chain's simulator",
        )?;
        let mut sys = sys;
        sys.forces_mut().check_start(&state.theta)?;
        Self::start(
            sys,
            &state.to_vector(),
            opts,
            Some(tracked::<ChainSystem<F>>),
        )
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        self.sys.chain()
    }
    /// The motor torque, N m.
    pub fn torque(&self) -> f64 {
        self.sys.torque()
    }
    /// Change the motor torque from now on (N m); the input is held constant
    /// between changes (zero-order hold).
    pub fn set_torque(&mut self, tau: f64) -> Result<()> {
        check_torque(tau)?;
        if tau != self.sys.torque() {
            self.sys.set_torque(tau);
            self.restart_here();
        }
        Ok(())
    }

    /// The chain and its dense state at `t` within the last step.
    pub fn dense_view(&mut self, t: f64) -> (&Chain, &[f64]) {
        self.dense_state(t);
        (self.sys.chain(), &self.dense)
    }
}

/// What a simulator of a system with a TCP adds (the chain, the extensible
/// chain): the TCP's unwrapped polar angle and the end of the first cycle.
impl<S: Mechanical + TcpPolar> Simulator<S> {
    /// A simulator of `sys` from the state `y0` at `t = 0` that tracks the
    /// TCP's polar angle ([`Simulator::phi`]).
    pub fn with_tcp(sys: S, y0: &[f64], opts: &SolverOptions) -> Result<Self> {
        let mut sim = Self::with_system(sys, y0, opts)?;
        sim.track_polar(tracked::<S>);
        Ok(sim)
    }

    /// The TCP's polar angle swept since the start (unwrapped), rad.
    pub fn phi(&self) -> f64 {
        self.polar.phi
    }

    /// The unwrapped polar angle swept since the start at `t` within the last step, rad.
    pub fn phi_at(&mut self, t: f64) -> f64 {
        let step = (self.t_prev(), self.t());
        let track = self.polar;
        if t >= step.1 {
            return track.phi;
        }
        self.dense_state(t);
        phi_in_step(&track, &self.sys, step, t, &self.dense)
    }

    /// If the first cycle (the polar angle advanced by 2 pi in the direction
    /// `sign`) ended within the last step, its time (s). The same as the
    /// crossing of [`Event::first_cycle`].
    pub fn first_cycle_in_step(&mut self, sign: f64) -> Option<f64> {
        self.angle_in_step(sign, TAU)
    }

    /// If `sign * phi` first rose through `angle` (rad) within the last step,
    /// the time it did (s), located on the dense output by the Illinois method.
    pub fn angle_in_step(&mut self, sign: f64, angle: f64) -> Option<f64> {
        let p = self.polar;
        let g0 = sign * p.phi_prev - angle;
        let g1 = sign * p.phi - angle;
        if !(g0 < 0.0 && g1 >= 0.0) {
            return None;
        }
        let (t0, t1) = (self.t_prev(), self.t());
        let tol = 1e-13 * t1.abs().max(1e-3);
        Some(event::illinois(
            |t| sign * self.phi_at(t) - angle,
            (t0, g0),
            (t1, g1),
            tol,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::super::polar::polar_and_rate;
    use super::*;

    #[test]
    fn polar_angle_of_a_straight_chain_is_its_angle() {
        let chain = Chain::paper_rig();
        let y = [0.7, 0.7, 0.7, 1.0, 1.0, 1.0];
        let (a, rate) = polar_and_rate(&chain, &y);
        assert!((a - 0.7).abs() < 1e-15 && (rate - 1.0).abs() < 1e-14);
    }
}
