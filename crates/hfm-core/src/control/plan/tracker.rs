//! The controllers of a plan: played as it is, or tracked in time
//! ([`super`] module docs).

use crate::analysis::plan::{PlanPlayer, TorquePlan};
use crate::control::pid::Gains;
use crate::control::{Controller, Measurement};
use crate::dynamics::kinematics::tcp;
use crate::error::Result;
use crate::model::Chain;
use crate::simulator::SolverOptions;
use crate::state::State;

/// The plan played as it is: its torque at each tick.
#[derive(Debug, Clone)]
pub struct PlanFeedForward {
    /// The plan.
    pub plan: TorquePlan,
}

impl Controller for PlanFeedForward {
    fn reset(&mut self) {}
    fn update(&mut self, m: &Measurement) -> (f64, Option<f64>, Option<f64>) {
        (self.plan.torque_at(m.t), None, None)
    }
}

/// The plan's torque corrected by a radial PID on its nominal path, in time
/// (module docs).
#[derive(Debug, Clone)]
pub struct PlanTracker {
    plan: TorquePlan,
    gains: Gains,
    tau_max: f64,
    engage_time: f64,
    rate: f64,
    /// The nominal TCP radius at each tick, m.
    desired: Vec<f64>,
    integral: f64,
    last: Option<f64>,
    saturated: bool,
}

impl PlanTracker {
    /// A tracker of `plan` from `start` on the nominal `chain`, ticking at
    /// `rate` Hz for `duration` s.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        chain: &Chain,
        start: &State,
        plan: &TorquePlan,
        gains: Gains,
        tau_max: f64,
        engage_time: f64,
        (rate, duration): (f64, f64),
        solver: &SolverOptions,
    ) -> Result<Self> {
        let ticks = (duration * rate).ceil() as usize + 1;
        let mut desired = Vec::with_capacity(ticks);
        let mut player = PlanPlayer::new(chain, start, plan, solver)?;
        for k in 0..ticks {
            player.advance_to(k as f64 / rate)?;
            let n = chain.links();
            let p = tcp(chain, &player.sim().y()[..n]);
            desired.push(p[0].hypot(p[1]));
        }
        Ok(Self {
            plan: plan.clone(),
            gains,
            tau_max,
            engage_time,
            rate,
            desired,
            integral: 0.0,
            last: None,
            saturated: false,
        })
    }
}

impl Controller for PlanTracker {
    fn reset(&mut self) {
        self.integral = 0.0;
        self.last = None;
        self.saturated = false;
    }

    fn update(&mut self, m: &Measurement) -> (f64, Option<f64>, Option<f64>) {
        let tau = self.plan.torque_at(m.t);
        let k = (m.t * self.rate).round() as usize;
        let Some(&rd) = self.desired.get(k).filter(|_| m.t >= self.engage_time) else {
            return (tau.clamp(-self.tau_max, self.tau_max), None, None);
        };
        let e = m.r - rd;
        if let Some(t0) = self.last {
            if !self.saturated {
                self.integral += e * (m.t - t0);
            }
        }
        self.last = Some(m.t);
        let raw = tau + tau.signum() * (self.gains.kp * e + self.gains.ki * self.integral);
        let command = raw.clamp(-self.tau_max, self.tau_max);
        self.saturated = command != raw;
        (command, Some(rd), Some(e))
    }
}
