//! The K-segment map of a coverage spec's start sets (`hfm workspace
//! --segments K`, Python `hfm.coverage(segments=K)`): one call for every
//! front-end, [`run_plan_coverage`], on the same spec as the constant
//! torques' map.

use super::grid::{first_torques, switch_times};
use super::workspace::{plan_coverage, PlanCoverageOptions};
use crate::analysis::coverage::TorqueSpec;
use crate::analysis::coverage_spec::{distinct_starts, CoverageSpec};
use crate::analysis::raster::Raster;
use crate::analysis::starts::StartConfig;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::SolverOptions;
use crate::state::State;

/// The shape of the plans a map covers (`hfm workspace --segments K`): K
/// segments, the grid of the first K - 1 and the cap of the last; in TOML
/// the `[segments]` keys.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct PlanShape {
    /// Segments per plan, K (1..=3; 1 is the constant torques' coverage).
    pub segments: usize,
    /// Torque magnitudes per sign of every segment but the last.
    pub first_grid: usize,
    /// Step of the switching times, s (a multiple of 1/250 s).
    pub switch_step: f64,
    /// Latest switching time, s.
    pub max_switch: f64,
    /// Longest the last segment's path is traced, s.
    pub max_last: f64,
    /// The last torque's smallest magnitude, as a fraction of the limit of
    /// its sign (a smaller torque barely steers a moving chain, and its path
    /// coasts for long before its cycle ends).
    pub last_floor: f64,
    /// Refine the last segments' families until their strips alone cover
    /// what they can (the robust coverage), not only until some path or
    /// strip covers each cell: slower, a tighter robust coverage.
    pub robust: bool,
}

impl Default for PlanShape {
    fn default() -> Self {
        Self {
            segments: 2,
            first_grid: 6,
            switch_step: 0.02,
            max_switch: 0.2,
            max_last: 1.0,
            last_floor: 0.01,
            robust: false,
        }
    }
}

impl PlanShape {
    /// Check the shape, naming the bad field.
    pub fn validate(&self) -> Result<()> {
        if !(1..=3).contains(&self.segments) {
            return Err(Error::InvalidOption {
                field: "segments",
                value: self.segments as f64,
                requirement: "must be 1, 2 or 3",
            });
        }
        if !(self.max_last.is_finite() && self.max_last > 0.0) {
            return Err(Error::InvalidOption {
                field: "max_last",
                value: self.max_last,
                requirement: "must be positive and finite (s)",
            });
        }
        if !(self.last_floor > 0.0 && self.last_floor < 1.0) {
            return Err(Error::InvalidOption {
                field: "last_floor",
                value: self.last_floor,
                requirement: "must lie strictly between 0 and 1 (a fraction of the limit)",
            });
        }
        first_torques((-1.0, 1.0), self.first_grid, &[1.0])?;
        switch_times(self.switch_step, self.max_switch).map(|_| ())
    }
}

const METHOD: &str = "K-segment plans: the first K - 1 segments on a grid (first_grid \
    torque magnitudes per sign, switching every switch_step s up to max_switch s, on the 250 \
    Hz control grid), the last torque over the whole range from last_floor of its limit; from \
    each switch state the last torque's family of first-cycle paths is traced (at most \
    max_last s each), refined and filled as a moving start's (no rim; a strip is filled only \
    where its two paths lie within tolerance_cells cells), the constant torques' map (K = 1) \
    included; the first segments are sampled, not refined: the map is a lower bound";

/// The K-segment map of one start set.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SetPlanCoverage {
    /// Its starts, deg (`None` for an explicit start state).
    pub starts_deg: Vec<Option<f64>>,
    /// Covered fraction of the ideal disk by K-segment plans, 0..1.
    pub coverage: f64,
    /// By the filled strips alone and the constant torques (an interval of
    /// last torques passes each such cell; a lower bound), 0..1.
    pub robust_coverage: f64,
    /// By constant torques (K = 1), 0..1.
    pub single: f64,
    /// Distance from the motor axis to the nearest covered cell's centre, m.
    pub core_radius: f64,
    /// The same for constant torques, m.
    pub single_core_radius: f64,
}

/// Everything `hfm workspace --segments K` reports.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlanCoverageResult {
    /// The plans mapped.
    pub shape: PlanShape,
    /// The motor's torque limit, N m.
    pub torque_range: (f64, f64),
    /// The distinct starts of the sets.
    pub starts: Vec<StartConfig>,
    /// Per start set.
    pub sets: Vec<SetPlanCoverage>,
    /// Raster cells across the diameter.
    pub grid: usize,
    /// Cell width, m.
    pub cell_size: f64,
    /// Radius of the ideal workspace, m.
    pub disk_radius: f64,
    /// Switch states the last segments started from (all starts).
    pub switch_states: usize,
    /// Paths traced from them.
    pub paths: usize,
    /// Of those, cut at `max_last`.
    pub truncated_paths: usize,
    /// Torque intervals whose paths part for good (not filled).
    pub discontinuities: usize,
    /// Whether every refinement stayed within `max_torques`.
    pub converged: bool,
    /// Whether the mirror symmetry was used.
    pub symmetry: bool,
    /// How the map was computed.
    pub method_description: String,
    /// The set whose raster is kept (the last).
    pub raster_set: usize,
    /// The union raster of that set.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub raster: Raster,
}

/// The K-segment map of the spec's start sets on `chain` with `solver`
/// (`start`, if given, replaces them by one set of that state); the spec's
/// torques must be a range, the motor's limit.
pub fn run_plan_coverage(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &CoverageSpec,
    shape: &PlanShape,
    traced: &(dyn Fn() + Sync),
) -> Result<PlanCoverageResult> {
    spec.validate()?;
    let TorqueSpec::Range { lo, hi } = spec.torques else {
        return Err(Error::InvalidOption {
            field: "torques",
            value: f64::NAN,
            requirement: "a K-segment map needs a torque range (the motor's limit), not a list",
        });
    };
    let (starts, sets) = distinct_starts(chain, start, spec);
    let opts = PlanCoverageOptions {
        shape: *shape,
        torque_range: (lo, hi),
        coverage: spec.options(solver),
    };
    let states: Vec<State> = starts.iter().map(StartConfig::state).collect();
    let map = plan_coverage(chain, &states, &opts, traced)?;
    let union_of = |rasters: &[Raster], set: &[usize]| {
        let mut r = Raster::new(map.raster.size, map.raster.radius);
        set.iter().for_each(|&i| r.union(&rasters[i]));
        r
    };
    let per_set = sets
        .iter()
        .map(|set| {
            let (k, one) = (
                union_of(&map.start_rasters, set),
                union_of(&map.single_rasters, set),
            );
            SetPlanCoverage {
                starts_deg: set.iter().map(|&i| starts[i].angle_deg).collect(),
                coverage: k.coverage(),
                robust_coverage: union_of(&map.robust_rasters, set).coverage(),
                single: one.coverage(),
                core_radius: k.core_radius(),
                single_core_radius: one.core_radius(),
            }
        })
        .collect();
    let raster_set = sets.len() - 1;
    Ok(PlanCoverageResult {
        shape: *shape,
        torque_range: (lo, hi),
        raster: union_of(&map.start_rasters, &sets[raster_set]),
        starts,
        sets: per_set,
        grid: map.raster.size,
        cell_size: map.raster.cell(),
        disk_radius: map.raster.radius,
        switch_states: map.switch_states,
        paths: map.paths,
        truncated_paths: map.truncated,
        discontinuities: map.discontinuities,
        converged: map.converged,
        symmetry: map.symmetry,
        method_description: METHOD.to_owned(),
        raster_set,
    })
}
