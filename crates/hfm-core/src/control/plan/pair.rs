//! One run of a plan on one uncertain plant, closed loop beside open loop
//! (`hfm control --plan`): the plan's nominal passage time from its nominal
//! path, then the plant of run 0 of the seed ([`super::plan_monte_carlo`]'s
//! first run) played with the plan as feed-forward, once tracked by the
//! radial PID ([`PlanTracker`]) and once open loop, under the identical
//! noise sequence; each measured by its path's nearest approach to the
//! target.

use super::{PlanFeedForward, PlanMonteCarloSpec, PlanTracker};
use crate::analysis::plan::{plan_path, TorquePlan};
use crate::control::noise::rng_for;
use crate::control::spec::ControlSpec;
use crate::control::{run_loop, Controller, LoopOptions, LoopRecord};
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;

/// One side of [`PlanPair`].
#[derive(Debug, Clone)]
pub struct PlanSide {
    /// The nearest approach of the plant's path to the target, m.
    pub point: [f64; 2],
    /// Its distance from the target, m.
    pub distance: f64,
    /// Every tick and the path.
    pub record: LoopRecord,
}

/// A plan played closed and open loop on one perturbed plant.
#[derive(Debug, Clone)]
pub struct PlanPair {
    /// The nominal plan's passage time (its nearest approach), s.
    pub passage_time: f64,
    /// The nominal plan's miss distance (its nearest approach), m.
    pub nominal_distance: f64,
    /// The plant's masses and damping.
    pub plant: Chain,
    /// Tracking the nominal path.
    pub closed: PlanSide,
    /// The plan alone.
    pub open: PlanSide,
}

/// `plan` from `start` through `target` (m) on the plant of run 0 of
/// `spec.seed`, closed and open loop (module docs); `spec.runs` and
/// `spec.closed` are not used.
pub fn plan_pair(
    chain: &Chain,
    start: &State,
    plan: &TorquePlan,
    target: [f64; 2],
    spec: &PlanMonteCarloSpec,
) -> Result<PlanPair> {
    let lo = &spec.loop_options;
    plan.validate((-lo.tau_max, lo.tau_max))?;
    spec.uncertainty.validate()?;
    if !target.iter().all(|v| v.is_finite()) {
        return Err(Error::InvalidOption {
            field: "target",
            value: target[0] + target[1],
            requirement: "must be finite (m)",
        });
    }
    let spacing = lo.path_spacing.unwrap_or(1e-4);
    let end = plan.segments.last().map_or(0.0, |s| s.end);
    let nominal = plan_path(chain, start, plan, &lo.solver, end + spec.margin, spacing)?;
    let (_, nominal_distance, passage_time) = nominal.nearest_approach(target);
    let opts = LoopOptions {
        until_first_cycle: false,
        duration: passage_time + spec.margin,
        path_spacing: Some(spacing),
        ..*lo
    };
    let mut rng = rng_for(spec.seed, 0);
    let plant = spec.uncertainty.perturb(chain, &mut rng)?;
    let tau0 = plan.segments[0].torque;
    let side = |controller: &mut dyn Controller, rng| {
        run_side(&plant, start, controller, tau0, spec, rng, &opts, target)
    };
    let mut tracker = spec.tracker(chain, start, plan, &opts)?;
    let closed = side(&mut tracker, rng.clone())?;
    let open = side(&mut PlanFeedForward { plan: plan.clone() }, rng)?;
    Ok(PlanPair {
        passage_time,
        nominal_distance,
        plant,
        closed,
        open,
    })
}

/// One loop of `controller` on `plant` from `start` (first command
/// `tau0`, the noise of `spec` drawn from `rng`), measured by its path's
/// nearest approach to `target`.
#[allow(clippy::too_many_arguments)]
pub(super) fn run_side(
    plant: &Chain,
    start: &State,
    controller: &mut dyn Controller,
    tau0: f64,
    spec: &PlanMonteCarloSpec,
    mut rng: crate::control::noise::Rng,
    opts: &LoopOptions,
    target: [f64; 2],
) -> Result<PlanSide> {
    let record = run_loop(
        plant,
        start,
        controller,
        tau0,
        &spec.uncertainty,
        &mut rng,
        None,
        opts,
    )?;
    let path = record.path.as_ref().expect("the loop records its path");
    let (point, distance, _) = path.nearest_approach(target);
    Ok(PlanSide {
        point,
        distance,
        record,
    })
}

impl PlanMonteCarloSpec {
    /// The radial PID tracking `plan`'s nominal path from `start` with this
    /// spec's gains, torque limit and engage time, over the loop `opts`.
    pub(super) fn tracker(
        &self,
        chain: &Chain,
        start: &State,
        plan: &TorquePlan,
        opts: &LoopOptions,
    ) -> Result<PlanTracker> {
        PlanTracker::new(
            chain,
            start,
            plan,
            self.gains,
            self.loop_options.tau_max,
            self.engage_time,
            (opts.rate, opts.duration),
            &opts.solver,
        )
    }

    /// The plan runs of a control job (`hfm control --plan`, Python
    /// `control(plan=..)`): its seed, uncertainty, gains and loop, tracking,
    /// one run; the rest the plan Monte Carlo's defaults.
    pub fn of_control(s: &ControlSpec) -> Self {
        let d = Self::default();
        Self {
            runs: 1,
            seed: s.seed,
            uncertainty: s.uncertainty,
            closed: true,
            gains: s.gains,
            loop_options: LoopOptions {
                path_spacing: d.loop_options.path_spacing,
                until_first_cycle: false,
                ..s.loop_options
            },
            ..d
        }
    }
}

/// The figures of one side of a [`PlanPair`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SideFigures {
    /// The nearest approach's distance from the target, m.
    pub miss_distance: f64,
    /// The nearest approach, m.
    pub point: [f64; 2],
    /// Control ticks run.
    pub ticks: usize,
}

/// The figures of a [`PlanPair`], as every front-end reports them.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PairFigures {
    /// The nominal plan's passage time, s.
    pub passage_time: f64,
    /// The nominal plan's miss distance, m.
    pub nominal_miss_distance: f64,
    /// Closed loop.
    pub closed: SideFigures,
    /// Open loop.
    pub open: SideFigures,
    /// Open-loop over closed-loop miss distance.
    pub miss_ratio_open_closed: Option<f64>,
}

impl PlanPair {
    /// Its figures.
    pub fn figures(&self) -> PairFigures {
        let side = |s: &PlanSide| SideFigures {
            miss_distance: s.distance,
            point: s.point,
            ticks: s.record.ticks.len(),
        };
        PairFigures {
            passage_time: self.passage_time,
            nominal_miss_distance: self.nominal_distance,
            closed: side(&self.closed),
            open: side(&self.open),
            miss_ratio_open_closed: (self.closed.distance > 0.0)
                .then(|| self.open.distance / self.closed.distance),
        }
    }
}
