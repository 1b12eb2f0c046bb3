//! Uncertainty about a pivot: the paper's hypothesis that "by allowing the
//! center part of the HFM to collide with the environment, the workspace can
//! be increased, while reducing uncertainty" (Sec. VII, future work), put to
//! a test (docs/obstacles.md, "Uncertainty about a pivot").
//!
//! For one target both the free chain and the chain among pegs reach, the
//! same open-loop Monte Carlo (parameter error and noise, the same draws run
//! for run: [`super::noise::rng_for`]) is run on each:
//! - **free**: the earliest torque whose free path passes the target;
//! - **pivot**: the earliest torque whose path among the pegs passes the
//!   target *after touching a peg* (its nominal path's first contact comes
//!   before the arrival), so the chain has pivoted on the way.
//!
//! Each arm reports how the runs approach the target ([`TargetApproach`]):
//! the spread of the runs' nearest approaches and of their TCP at the nominal
//! arrival time. A search over peg positions repeats the pivot arm for each.

use super::montecarlo::{Mode, MonteCarlo, TargetWatch};
use super::noise::Uncertainty;
use super::results::{approach_of, TargetApproach};
use super::{LoopOptions, DEFAULT_THRESHOLD};
use crate::analysis::{reach, ReachOptions, ReachResult, Solution};
use crate::contact::first_contact;
use crate::error::Result;
use crate::model::Chain;
use crate::state::State;

/// The default radius of a searched peg, m (the README's peg).
pub const DEFAULT_PEG_RADIUS: f64 = 0.005;
/// The default grid step of a search over peg positions, m.
pub const DEFAULT_SEARCH_STEP: f64 = 0.02;

/// A pivot study: the target, the search for its torques and the Monte Carlo.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PivotSpec {
    /// The target, m.
    pub target: [f64; 2],
    /// The reach solver (its solver also integrates the runs).
    pub reach: ReachOptions,
    /// Parameter error and noise (the paper's by default).
    pub uncertainty: Uncertainty,
    /// Runs per arm.
    pub runs: usize,
    /// Base seed (run `i` of each arm draws from `(seed, i)`).
    pub seed: u64,
}

impl PivotSpec {
    /// The study of `target` (m) with the paper's Monte Carlo (50 runs, 5 %
    /// parameter error, 2 % noise) and the reach solver's defaults.
    pub fn new(target: [f64; 2]) -> Self {
        Self {
            target,
            reach: ReachOptions::default(),
            uncertainty: Uncertainty::paper(),
            runs: super::spec::DEFAULT_RUNS,
            seed: 0,
        }
    }
}

impl PivotSpec {
    /// Check every field, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        crate::analysis::reach::validate_target(self.target)?;
        if self.runs == 0 {
            return Err(crate::Error::InvalidOption {
                field: "runs",
                value: 0.0,
                requirement: "must be at least 1",
            });
        }
        self.reach.validate()?;
        self.uncertainty.validate()
    }
}

/// One arm of the comparison: its torque and how its runs approach the target.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Arm {
    /// The constant torque, N m.
    pub torque: f64,
    /// The runs' approach to the target (its `pivot_onset` is when the
    /// nominal path first touches a peg).
    pub approach: TargetApproach,
}

/// Either an arm or why there is none.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Outcome {
    /// The arm ran.
    Ran(Arm),
    /// No torque of the range serves it, and why.
    None(String),
}

impl Outcome {
    /// The arm, if it ran.
    pub fn arm(&self) -> Option<&Arm> {
        match self {
            Outcome::Ran(a) => Some(a),
            Outcome::None(_) => None,
        }
    }
}

/// The free chain against the chain pivoting on the pegs, at one target.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PivotComparison {
    /// The free chain's arm.
    pub free: Outcome,
    /// The pivoting arm among the pegs.
    pub pivot: Outcome,
    /// Spread of the nearest approaches, pivot over free (below 1: the
    /// pivot reduces the uncertainty); `None` unless both arms ran.
    pub spread_ratio: Option<f64>,
}

/// The open-loop Monte Carlo of `torque` against the target, whose nominal
/// path passes it at `arrival` (s) and first touches a peg at `onset` (s).
fn arm(
    chain: &Chain,
    start: &State,
    spec: &PivotSpec,
    (torque, arrival): (f64, f64),
    onset: Option<f64>,
) -> Result<Arm> {
    let loop_options = LoopOptions {
        solver: spec.reach.solver,
        path_spacing: Some(5e-4),
        ..LoopOptions::default()
    };
    let watch = TargetWatch {
        point: spec.target,
        arrival,
    };
    let mc = MonteCarlo {
        runs: spec.runs,
        seed: spec.seed,
        uncertainty: spec.uncertainty,
        tau0: torque,
        mode: Mode::Open,
        loop_options,
        watch: None,
        phi_step: 1f64.to_radians(),
        threshold: DEFAULT_THRESHOLD,
        target: Some(watch),
    };
    let bands = mc.run(chain, start)?;
    let approach = approach_of(watch, &bands, onset);
    Ok(Arm { torque, approach })
}

/// The earliest solution of `chain` for the target that `keep` accepts
/// (returning its first contact with a peg, `Some(onset)`, or `None` to
/// pass it over), with its onset; or why there is none.
fn earliest(
    chain: &Chain,
    start: &State,
    spec: &PivotSpec,
    mut keep: impl FnMut(&Solution) -> Result<Option<Option<f64>>>,
) -> Result<std::result::Result<(Solution, Option<f64>), String>> {
    match reach(chain, std::slice::from_ref(start), spec.target, &spec.reach)? {
        ReachResult::Unreachable { reason, .. } => Ok(Err(reason)),
        ReachResult::Reached(mut sols) => {
            sols.sort_by(|a, b| a.time.total_cmp(&b.time));
            for s in sols {
                if let Some(onset) = keep(&s)? {
                    return Ok(Ok((s, onset)));
                }
            }
            Ok(Err(
                "no torque that reaches the target touches a peg before it".into(),
            ))
        }
    }
}

/// The arm of the chosen solution, or why there is none.
fn outcome(
    chain: &Chain,
    start: &State,
    spec: &PivotSpec,
    chosen: std::result::Result<(Solution, Option<f64>), String>,
) -> Result<Outcome> {
    Ok(match chosen {
        Ok((s, onset)) => Outcome::Ran(arm(chain, start, spec, (s.torque, s.time), onset)?),
        Err(reason) => Outcome::None(reason),
    })
}

/// The pivoting arm of `pegged` (a chain among pegs), or why there is none.
pub fn pivot_arm(pegged: &Chain, start: &State, spec: &PivotSpec) -> Result<Outcome> {
    let chosen = earliest(pegged, start, spec, |s| {
        let onset = first_contact(pegged, start, s.torque, &spec.reach.solver, s.time)?;
        Ok(onset.map(Some))
    })?;
    outcome(pegged, start, spec, chosen)
}

/// The free chain's arm: its earliest torque for the target (a free chain
/// touches no peg).
pub(super) fn free_arm(free_chain: &Chain, start: &State, spec: &PivotSpec) -> Result<Outcome> {
    let chosen = earliest(free_chain, start, spec, |_| Ok(Some(None)))?;
    outcome(free_chain, start, spec, chosen)
}

/// The free chain of `pegged` (its pegs removed) against `pegged` pivoting.
pub fn compare(pegged: &Chain, start: &State, spec: &PivotSpec) -> Result<PivotComparison> {
    spec.validate()?;
    crate::contact::check_starts(pegged, std::slice::from_ref(start))?;
    let free = free_arm(&pegged.without_obstacles(), start, spec)?;
    let pivot = pivot_arm(pegged, start, spec)?;
    let spread_ratio = match (free.arm(), pivot.arm()) {
        (Some(f), Some(p)) => Some(p.approach.nearest_spread / f.approach.nearest_spread),
        _ => None,
    };
    Ok(PivotComparison {
        free,
        pivot,
        spread_ratio,
    })
}

mod search;
pub use search::{peg_grid, search, PegTrial, PivotSearch};
