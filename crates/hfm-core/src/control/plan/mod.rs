//! A torque plan on an uncertain plant (issue 18, robustness): the spread of
//! its passage under parameter error and noise, played open loop or with a
//! radial PID tracking the plan's nominal path.
//!
//! **Runs.** Each run perturbs the plant ([`Uncertainty::perturb`], run `i`
//! drawn from `rng_for(seed, i)` as the constant-torque Monte Carlo does)
//! and runs the 250 Hz loop ([`run_loop`](super::run_loop)) until the nominal passage time
//! plus [`PlanMonteCarloSpec::margin`]. The run's passage is its TCP path's
//! nearest approach to the target (the path from the dense output, samples
//! at most 0.1 mm apart), as the plan search measures a passage.
//!
//! **Tracking** ([`PlanTracker`]). A plan's path may reverse, so it is
//! followed in time, not in polar angle: the desired radius at tick `t` is
//! the nominal plan's TCP radius at `t` (the nominal plant, no noise), and
//! the command is the plan's torque plus `sign(tau(t)) (Kp e + Ki int e)`
//! with `e = r_measured - r_desired`, the constant-torque loop's law
//! ([`crate::control::pid::RadialPid`]) with the current segment's sign; it engages
//! after [`PlanMonteCarloSpec::engage_time`] (the start's backward twitch)
//! and the integral is frozen while the command saturates.

mod pair;
mod tracker;
mod tune;

pub use pair::{plan_pair, PairFigures, PlanPair, PlanSide, SideFigures};
pub use tracker::{PlanFeedForward, PlanTracker};
pub use tune::{tune_gains, tuning_seed, GainTuning, GAIN_SCALES};

use super::noise::{rng_for, Uncertainty};
use super::pid::Gains;
use super::{Controller, LoopOptions};
use crate::analysis::plan::TorquePlan;
use crate::analysis::stats::{mean_and_spread, Distribution};
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;

/// A Monte Carlo of a plan through a target.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct PlanMonteCarloSpec {
    /// Runs.
    pub runs: usize,
    /// Seed of the perturbations and the noise.
    pub seed: u64,
    /// Parameter error and noise (default: the paper's 5 % and 2 %).
    pub uncertainty: Uncertainty,
    /// Track the nominal path with the radial PID (else open loop).
    pub closed: bool,
    /// PID gains of the tracking.
    pub gains: Gains,
    /// Choose the tracking gains for the plan first ([`tune_gains`], on
    /// plants of another seed) and run the Monte Carlo with them (closed
    /// loop only).
    pub tune_gains: bool,
    /// The tracking engages at this time, s.
    pub engage_time: f64,
    /// A run lasts until the nominal passage plus this, s.
    pub margin: f64,
    /// The loop (rate, torque limit, solver).
    pub loop_options: LoopOptions,
}

impl Default for PlanMonteCarloSpec {
    fn default() -> Self {
        Self {
            runs: super::spec::DEFAULT_RUNS,
            seed: 0,
            uncertainty: Uncertainty::paper(),
            closed: false,
            gains: Gains::DEFAULT,
            tune_gains: false,
            engage_time: 0.02,
            margin: 0.05,
            loop_options: LoopOptions {
                tau_max: crate::analysis::reach::DEFAULT_TORQUE_RANGE.1,
                until_first_cycle: false,
                path_spacing: Some(1e-4),
                ..LoopOptions::default()
            },
        }
    }
}

/// The spread of a plan's passage over the runs.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlanSpread {
    /// Whether the runs tracked the nominal path.
    pub closed: bool,
    /// The nominal passage time, s.
    pub passage_time: f64,
    /// Each run's nearest approach to the target, m.
    pub distances: Vec<f64>,
    /// Their median and 10/90 % percentiles, m.
    pub distance: Distribution,
    /// The largest, m.
    pub max_distance: f64,
    /// Mean of the runs' passage points, m.
    pub mean_point: [f64; 2],
    /// Spread of the passage points about their mean, `sqrt(var x + var y)`, m.
    pub spread: f64,
}

/// `spec.runs` runs of `plan` from `start` on perturbed copies of `chain`,
/// each measured by its nearest approach to `target` (m) up to the nominal
/// `passage_time` (s) plus the margin (module docs).
pub fn plan_monte_carlo(
    chain: &Chain,
    start: &State,
    plan: &TorquePlan,
    target: [f64; 2],
    passage_time: f64,
    spec: &PlanMonteCarloSpec,
) -> Result<PlanSpread> {
    let lo = &spec.loop_options;
    plan.validate((-lo.tau_max, lo.tau_max))?;
    spec.uncertainty.validate()?;
    for (field, v) in [
        ("passage_time", passage_time),
        ("margin", spec.margin),
        ("engage_time", spec.engage_time),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::InvalidOption {
                field,
                value: v,
                requirement: "must be finite and not negative (s)",
            });
        }
    }
    if spec.runs == 0 {
        return Err(Error::InvalidOption {
            field: "runs",
            value: 0.0,
            requirement: "must be at least 1",
        });
    }
    let opts = LoopOptions {
        until_first_cycle: false,
        duration: passage_time + spec.margin,
        path_spacing: Some(lo.path_spacing.unwrap_or(1e-4)),
        ..*lo
    };
    let tracker = if spec.closed {
        Some(spec.tracker(chain, start, plan, &opts)?)
    } else {
        None
    };
    let tau0 = plan.segments[0].torque;
    let one = |i: usize| -> Result<([f64; 2], f64)> {
        let mut rng = rng_for(spec.seed, i as u64);
        let plant = spec.uncertainty.perturb(chain, &mut rng)?;
        let mut open = PlanFeedForward { plan: plan.clone() };
        let mut closed = tracker.clone();
        let controller: &mut dyn Controller = match closed.as_mut() {
            Some(t) => t,
            None => &mut open,
        };
        let side = pair::run_side(&plant, start, controller, tau0, spec, rng, &opts, target)?;
        Ok((side.point, side.distance))
    };
    #[cfg(feature = "parallel")]
    let found: Vec<([f64; 2], f64)> = {
        use rayon::prelude::*;
        (0..spec.runs)
            .into_par_iter()
            .map(one)
            .collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let found: Vec<([f64; 2], f64)> = (0..spec.runs).map(one).collect::<Result<_>>()?;
    let points: Vec<[f64; 2]> = found.iter().map(|f| f.0).collect();
    let distances: Vec<f64> = found.iter().map(|f| f.1).collect();
    let (mean_point, spread) = mean_and_spread(&points);
    Ok(PlanSpread {
        closed: spec.closed,
        passage_time,
        distance: Distribution::of(distances.iter().map(|d| Some(*d))),
        max_distance: distances.iter().copied().fold(0.0, f64::max),
        distances,
        mean_point,
        spread,
    })
}

/// `hfm plan`'s figures: the plan search and, if asked, the chosen plan's
/// Monte Carlo; one call for every front-end.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlanStudy {
    /// The search and the chosen plan re-simulated.
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub run: crate::analysis::plan::PlanRun,
    /// The chosen plan on uncertain plants, if asked and a plan was found.
    pub monte_carlo: Option<PlanSpread>,
    /// The tracking gains chosen for the plan, if asked
    /// ([`PlanMonteCarloSpec::tune_gains`]); the Monte Carlo ran with them.
    pub gain_tuning: Option<GainTuning>,
}

/// [`crate::analysis::plan::run_plan`], then [`plan_monte_carlo`] of the
/// chosen plan when `mc` is given.
pub fn run_plan_study(
    chain: &Chain,
    start: &State,
    target: [f64; 2],
    opts: &crate::analysis::plan::PlanOptions,
    mc: Option<&PlanMonteCarloSpec>,
) -> Result<PlanStudy> {
    if let Some(spec) = mc.filter(|s| s.tune_gains && !s.closed) {
        return Err(Error::InvalidOption {
            field: "tune_gains",
            value: spec.runs as f64,
            requirement: "tunes the tracking: the Monte Carlo must be closed loop",
        });
    }
    let run = crate::analysis::plan::run_plan(chain, start, target, opts)?;
    let (mut monte_carlo, mut gain_tuning) = (None, None);
    if let (Some(spec), Some(segments), Some(t)) = (mc, &run.segments, run.passage_time) {
        let plan = TorquePlan {
            segments: segments.clone(),
        };
        let mut spec = *spec;
        if spec.tune_gains {
            let tuned = tune_gains(chain, start, &plan, target, t, &spec)?;
            spec.gains = tuned.gains;
            gain_tuning = Some(tuned);
        }
        monte_carlo = Some(plan_monte_carlo(chain, start, &plan, target, t, &spec)?);
    }
    Ok(PlanStudy {
        run,
        monte_carlo,
        gain_tuning,
    })
}
