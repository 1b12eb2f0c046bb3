//! Playing a plan: the torque switched at each segment's start as the
//! simulator passes it ([`PlanPlayer`]), the state at a time ([`play`]) and
//! the sampled TCP path ([`plan_path`]).

use super::TorquePlan;
use crate::analysis::path::{CyclePath, PathRecorder};
use crate::dynamics::kinematics::tcp_velocity;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::{Simulator, SolverOptions};
use crate::state::State;

/// A plan being played: the simulator, its torque switched at each
/// segment's start as it passes.
pub struct PlanPlayer<'a> {
    plan: &'a TorquePlan,
    sim: Simulator,
    next: usize,
}

impl<'a> PlanPlayer<'a> {
    /// `plan` on `chain` from `start` at `t = 0`.
    pub fn new(
        chain: &Chain,
        start: &State,
        plan: &'a TorquePlan,
        solver: &SolverOptions,
    ) -> Result<Self> {
        plan.validate((f64::NEG_INFINITY, f64::INFINITY))?;
        let sim = Simulator::new(chain.clone(), start, plan.segments[0].torque, solver)?;
        Ok(Self { plan, sim, next: 1 })
    }

    /// Integrate to exactly `t` (s), switching at each segment's start
    /// before it, calling `each_step` after every step.
    pub fn advance_with(
        &mut self,
        t: f64,
        mut each_step: impl FnMut(&mut Simulator),
    ) -> Result<()> {
        loop {
            let (end, switch) = match self.plan.segments.get(self.next).filter(|s| s.start < t) {
                Some(s) => (s.start, Some(s.torque)),
                None => (t, None),
            };
            while self.sim.t() < end {
                self.sim.step(end)?;
                each_step(&mut self.sim);
            }
            match switch {
                Some(tau) => {
                    self.sim.set_torque(tau)?;
                    self.next += 1;
                }
                None => return Ok(()),
            }
        }
    }

    /// Integrate to exactly `t` (s), switching on the way.
    pub fn advance_to(&mut self, t: f64) -> Result<()> {
        self.advance_with(t, |_| {})
    }

    /// The simulator.
    pub fn sim(&self) -> &Simulator {
        &self.sim
    }
}

/// Play `plan` on `chain` from `start` until `until` (s): the simulator
/// there, each torque switched at its segment's start.
pub fn play(
    chain: &Chain,
    start: &State,
    plan: &TorquePlan,
    solver: &SolverOptions,
    until: f64,
) -> Result<Simulator> {
    let mut p = PlanPlayer::new(chain, start, plan, solver)?;
    p.advance_to(until)?;
    Ok(p.sim)
}

/// The TCP path of `plan` from `start` until `until` (s), sampled from the
/// dense output at most `spacing` (m) apart, the torque switched at each
/// segment's start (the path's `torque` is the first segment's).
pub fn plan_path(
    chain: &Chain,
    start: &State,
    plan: &TorquePlan,
    solver: &SolverOptions,
    until: f64,
    spacing: f64,
) -> Result<CyclePath> {
    let mut p = PlanPlayer::new(chain, start, plan, solver)?;
    if !(until.is_finite() && until > 0.0 && spacing.is_finite() && spacing > 0.0) {
        return Err(Error::InvalidOption {
            field: if until.is_finite() && until > 0.0 {
                "spacing"
            } else {
                "until"
            },
            value: if until.is_finite() && until > 0.0 {
                spacing
            } else {
                until
            },
            requirement: "must be positive and finite (s, m)",
        });
    }
    let mut rec = PathRecorder::new(p.sim(), plan.segments[0].torque, spacing);
    p.advance_with(until, |sim| {
        let t = sim.t();
        rec.record_step(sim, t);
    })?;
    Ok(rec.finish(true))
}

/// Points of each step at which [`top_speed`] samples the TCP speed on the
/// dense output (the step's end among them).
const SPEED_SAMPLES: usize = 4;

/// The largest TCP speed (m/s) along the path of `plan` from `start` until
/// `until` (s): the start, then four points of every step on the dense
/// output (a maximum between two samples is missed by at most the speed's
/// change over a quarter step).
pub fn top_speed(
    chain: &Chain,
    start: &State,
    plan: &TorquePlan,
    solver: &SolverOptions,
    until: f64,
) -> Result<f64> {
    let n = chain.links();
    let speed = |y: &[f64]| {
        let [vx, vy] = tcp_velocity(chain, &y[..n], &y[n..]);
        vx.hypot(vy)
    };
    let mut p = PlanPlayer::new(chain, start, plan, solver)?;
    let mut top = speed(p.sim().y());
    p.advance_with(until, |sim| {
        let (t0, t1) = (sim.t_prev(), sim.t());
        for j in 1..=SPEED_SAMPLES {
            let t = t0 + (t1 - t0) * j as f64 / SPEED_SAMPLES as f64;
            let (_, y) = sim.dense_view(t.min(t1));
            top = top.max(speed(y));
        }
    })?;
    Ok(top)
}
