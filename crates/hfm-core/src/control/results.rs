//! The figures a control job reports, computed once for every front-end:
//! [`run_control`] (one closed-loop run beside the open loop) and
//! [`run_monte_carlo`] (the spread of repeated runs), from a [`ControlSpec`].

use super::evaluate::{evaluate, ControlOutcome, LoopSummary};
use super::montecarlo::{Bands, MonteCarlo, RunPart, TargetWatch, APPROACH_HORIZON};
use super::spec::{ControlSpec, MonteCarloSpec, Prepared, Unreachable};
use super::Tick;
use crate::analysis::shard::Shard;
use crate::analysis::stats::mean_and_spread;
use crate::analysis::Distribution;
use crate::contact::first_contact;
use crate::error::Result;
use crate::model::Chain;
use crate::state::State;

/// The figures of one loop run.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LoopFigures {
    /// First swept angle after which |r - r_d| stays below the threshold up
    /// to 170 deg, deg.
    pub convergence_angle_deg: Option<f64>,
    /// RMS of r - r_d from the convergence angle to 170 deg, m.
    pub rms_after_convergence: Option<f64>,
    /// r - r_d where the run passed the watched angle, m.
    pub error_at_watch: Option<f64>,
    /// Smallest distance from the TCP path to the target, m.
    pub miss_distance: Option<f64>,
    /// TCP where the run passed the watched angle, m.
    pub passage: Option<[f64; 2]>,
    /// Torque commanded at the last tick, N m.
    pub final_torque: f64,
    /// Whether the first cycle completed (null for a run of fixed duration).
    pub completed: Option<bool>,
    /// Control ticks.
    pub ticks: usize,
    /// Time of the last tick, s.
    pub end_time: f64,
}

impl LoopFigures {
    /// Of a loop's summary and ticks.
    pub fn of(s: &LoopSummary, ticks: &[Tick], until_first_cycle: bool) -> Self {
        Self {
            convergence_angle_deg: s.convergence_angle.map(f64::to_degrees),
            rms_after_convergence: s.rms_after_convergence,
            error_at_watch: s.error_at_watch,
            miss_distance: s.miss_distance,
            passage: s.passage,
            final_torque: s.final_torque,
            completed: until_first_cycle.then_some(s.completed),
            ticks: ticks.len(),
            end_time: ticks.last().map_or(0.0, |t| t.t),
        }
    }
}

/// One closed-loop run beside the open loop, and their figures.
#[derive(Debug, Clone)]
pub struct ControlRun {
    /// The resolved feed-forward, desired torque and watched angle.
    pub prepared: Prepared,
    /// The runs.
    pub outcome: ControlOutcome,
    /// Figures of the closed loop.
    pub closed: LoopFigures,
    /// Figures of the open loop.
    pub open: LoopFigures,
    /// |error at the watched angle| of the open loop over the closed loop's.
    pub error_ratio_open_closed: Option<f64>,
}

/// Run `spec` on `chain` from `start`: `Ok(Err(..))` if its target is unreachable.
pub fn run_control(
    chain: &Chain,
    start: &State,
    spec: &ControlSpec,
) -> Result<std::result::Result<ControlRun, Unreachable>> {
    prepared_then(chain, start, spec, |p| {
        control_prepared(chain, start, spec, p)
    })
}

/// Prepare `spec` ([`ControlSpec::prepare`]) and run `job` on it, or give
/// back why its target is unreachable.
fn prepared_then<T>(
    chain: &Chain,
    start: &State,
    spec: &ControlSpec,
    job: impl FnOnce(Prepared) -> Result<T>,
) -> Result<std::result::Result<T, Unreachable>> {
    // Before the reach search of the target, which would run them.
    chain.require_rigid_links("control and Monte Carlo take rigid links")?;
    match spec.prepare(chain, start)? {
        Ok(p) => job(p).map(Ok),
        Err(u) => Ok(Err(u)),
    }
}

/// [`run_control`] once the spec is prepared.
pub fn control_prepared(
    chain: &Chain,
    start: &State,
    spec: &ControlSpec,
    prepared: Prepared,
) -> Result<ControlRun> {
    let o = evaluate(&spec.scenario(chain, start, &prepared))?;
    let first = spec.loop_options.until_first_cycle;
    let ratio = match (o.open.error_at_watch, o.closed.error_at_watch) {
        (Some(e_open), Some(e_closed)) if e_closed != 0.0 => Some(e_open.abs() / e_closed.abs()),
        _ => None,
    };
    Ok(ControlRun {
        closed: LoopFigures::of(&o.closed, &o.closed_record.ticks, first),
        open: LoopFigures::of(&o.open, &o.open_record.ticks, first),
        error_ratio_open_closed: ratio,
        outcome: o,
        prepared,
    })
}

/// The spread of a Monte-Carlo study.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Spread {
    /// Largest spread over the angles, m.
    pub max: f64,
    /// The same, cm.
    pub max_cm: f64,
    /// The same, % of the chain's length.
    pub max_pct_of_length: f64,
    /// Swept angle of the largest spread, deg (signed like the torque).
    pub max_at_deg: Option<f64>,
    /// Mean spread over the angles, m.
    pub mean: f64,
    /// The same, cm.
    pub mean_cm: f64,
    /// The same, % of the chain's length.
    pub mean_pct_of_length: f64,
    /// The chain's length (its reach), m.
    pub chain_length: f64,
    /// Angles every run reached.
    pub angles: usize,
    /// Angles of the bands.
    pub angles_total: usize,
}

/// A Monte-Carlo study and its figures.
#[derive(Debug, Clone)]
pub struct MonteCarloRun {
    /// The resolved feed-forward, desired torque and watched angle.
    pub prepared: Prepared,
    /// The bands.
    pub bands: Bands,
    /// Their spread.
    pub spread: Spread,
    /// Swept angle of convergence, deg (closed loop only).
    pub convergence_angle_deg: Option<Distribution>,
    /// |TCP - target| where a run passes the target's polar angle, m (with a
    /// target only).
    pub miss_distance: Option<Distribution>,
    /// How the runs approach the target, by time and by nearest approach
    /// (with a target only).
    pub approach: Option<TargetApproach>,
}

/// How the runs of a Monte-Carlo study approach its target: the measure
/// that does not assume paths sweeping forward in polar angle, so it serves
/// a chain among pegs and the free chain alike (docs/obstacles.md,
/// "Uncertainty about a pivot").
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TargetApproach {
    /// The target, m.
    pub target: [f64; 2],
    /// When the nominal path passes it, s.
    pub arrival: f64,
    /// The nearest approach is looked for up to this time, s
    /// ([`APPROACH_HORIZON`] times the arrival).
    pub horizon: f64,
    /// Each run's nearest approach to the target, m.
    pub nearest: Distribution,
    /// Spread `sqrt(var x + var y)` of the runs' nearest points, m.
    pub nearest_spread: f64,
    /// Each run's |TCP - target| at the nominal arrival time, m.
    pub at_arrival: Distribution,
    /// Spread of the runs' TCP at the nominal arrival time, m.
    pub at_arrival_spread: f64,
    /// When the nominal path first touches a peg, s, if it does before the
    /// arrival (the chain pivots on the way); `None` for a free chain.
    pub pivot_onset: Option<f64>,
}

/// The [`TargetApproach`] of `bands` (whose runs carry their approaches)
/// against the target `w`; `pivot_onset` is when the nominal path first
/// touches a peg ([`crate::contact::first_contact`]).
pub(crate) fn approach_of(
    w: TargetWatch,
    bands: &Bands,
    pivot_onset: Option<f64>,
) -> TargetApproach {
    let runs = &bands.runs;
    let near: Vec<[f64; 2]> = runs
        .iter()
        .filter_map(|r| r.nearest.map(|a| a.point))
        .collect();
    let at: Vec<[f64; 2]> = runs.iter().filter_map(|r| r.at_arrival).collect();
    let dist = |p: [f64; 2]| (p[0] - w.point[0]).hypot(p[1] - w.point[1]);
    TargetApproach {
        target: w.point,
        arrival: w.arrival,
        horizon: APPROACH_HORIZON * w.arrival,
        nearest: Distribution::of(runs.iter().map(|r| r.nearest.map(|a| a.distance))),
        nearest_spread: mean_and_spread(&near).1,
        at_arrival: Distribution::of(runs.iter().map(|r| r.at_arrival.map(dist))),
        at_arrival_spread: mean_and_spread(&at).1,
        pivot_onset,
    }
}

/// Run the Monte-Carlo study `mc` of `spec`: `Ok(Err(..))` if its target is
/// unreachable.
pub fn run_monte_carlo(
    chain: &Chain,
    start: &State,
    spec: &ControlSpec,
    mc: &MonteCarloSpec,
) -> Result<std::result::Result<MonteCarloRun, Unreachable>> {
    prepared_then(chain, start, spec, |p| {
        monte_carlo_prepared(chain, start, spec, mc, p)
    })
}

/// The runs of `shard` of the Monte-Carlo study `mc` of `spec` (a part for
/// [`monte_carlo_merged`]): `Ok(Err(..))` if its target is unreachable.
pub fn monte_carlo_part(
    chain: &Chain,
    start: &State,
    spec: &ControlSpec,
    mc: &MonteCarloSpec,
    shard: Shard,
) -> Result<std::result::Result<Vec<RunPart>, Unreachable>> {
    prepared_then(chain, start, spec, |p| {
        spec.monte_carlo(chain, start, &p, mc)?
            .run_part(chain, start, shard)
    })
}

/// The Monte-Carlo study from `parts`, which hold each of its runs once
/// (from any number of shards of [`monte_carlo_part`]): the same, every
/// number bit for bit, as [`run_monte_carlo`].
pub fn monte_carlo_merged(
    chain: &Chain,
    start: &State,
    spec: &ControlSpec,
    mc: &MonteCarloSpec,
    parts: Vec<RunPart>,
) -> Result<std::result::Result<MonteCarloRun, Unreachable>> {
    prepared_then(chain, start, spec, |p| {
        let study = spec.monte_carlo(chain, start, &p, mc)?;
        monte_carlo_from(chain, start, spec, mc, p, &study, parts)
    })
}

/// [`run_monte_carlo`] once the spec is prepared.
pub fn monte_carlo_prepared(
    chain: &Chain,
    start: &State,
    spec: &ControlSpec,
    mc: &MonteCarloSpec,
    prepared: Prepared,
) -> Result<MonteCarloRun> {
    let study = spec.monte_carlo(chain, start, &prepared, mc)?;
    let parts = study.run_part(chain, start, Shard::WHOLE)?;
    monte_carlo_from(chain, start, spec, mc, prepared, &study, parts)
}

/// The study's figures from all its runs.
fn monte_carlo_from(
    chain: &Chain,
    start: &State,
    spec: &ControlSpec,
    mc: &MonteCarloSpec,
    prepared: Prepared,
    study: &MonteCarlo,
    parts: Vec<RunPart>,
) -> Result<MonteCarloRun> {
    let bands = study.bands_from(parts)?;
    let approach = match study.target {
        Some(w) => {
            let solver = &spec.loop_options.solver;
            let onset = first_contact(chain, start, prepared.tau0, solver, w.arrival)?;
            Some(approach_of(w, &bands, onset))
        }
        None => None,
    };
    let (sign, step_deg) = (prepared.tau0.signum(), mc.phi_step_deg);
    let length = chain.reach();
    let max_at = (0..bands.spread.len())
        .filter(|&k| bands.spread[k].is_finite())
        .max_by(|&i, &j| bands.spread[i].total_cmp(&bands.spread[j]))
        .map(|k| k as f64 * step_deg * sign);
    let spread = Spread {
        max: bands.max_spread,
        max_cm: 100.0 * bands.max_spread,
        max_pct_of_length: 100.0 * bands.max_spread / length,
        max_at_deg: max_at,
        mean: bands.mean_spread,
        mean_cm: 100.0 * bands.mean_spread,
        mean_pct_of_length: 100.0 * bands.mean_spread / length,
        chain_length: length,
        angles: bands.spread.iter().filter(|v| v.is_finite()).count(),
        angles_total: bands.phi.len(),
    };
    let convergence_angle_deg = mc.closed.then(|| {
        Distribution::of(
            bands
                .runs
                .iter()
                .map(|r| r.convergence_angle.map(f64::to_degrees)),
        )
    });
    let miss_distance = spec.target().map(|t| {
        Distribution::of(
            bands
                .runs
                .iter()
                .map(|r| r.passage.map(|p| (p[0] - t[0]).hypot(p[1] - t[1]))),
        )
    });
    Ok(MonteCarloRun {
        prepared,
        bands,
        spread,
        convergence_angle_deg,
        miss_distance,
        approach,
    })
}
