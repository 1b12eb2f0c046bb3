//! The spec of a coverage map (paper Fig. 4; `hfm workspace`, Python
//! `hfm.coverage`): sets of start configurations, the torques and the
//! raster, with the one home of their defaults and their validation by field
//! name, and [`run_coverage`], the one call that gives every figure the
//! front-ends report: the covered fraction of the ideal workspace by each
//! start set and by each of its starts (method: [`mod@super::coverage`]).

use super::coverage::TorqueSpec;
use super::coverage::{coverage, coverage_with_progress, Coverage, CoverageOptions};
use super::coverage_families::{self, TracedFamily};
use super::path::DEFAULT_MAX_DURATION;
use super::raster::Raster;
use super::shard::{in_order, Item, Shard};
use super::starts::{check_angles, StartConfig};
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::SolverOptions;
use crate::state::State;

/// The start sets of the paper's Fig. 4, deg.
pub const FIG4_START_SETS: [&[f64]; 3] = [&[0.0], &[0.0, 180.0], &[0.0, 90.0, 180.0, 270.0]];
/// The default torque range, N m: the paper's simulated torques.
pub const DEFAULT_TORQUE_RANGE: (f64, f64) = (-0.3, 0.3);
/// The default size of the polar raster: radii x angles.
pub const DEFAULT_POLAR_SIZE: (usize, usize) = (100, 360);
/// The largest number of cells of the polar raster per direction.
pub const MAX_POLAR_CELLS: usize = 100_000;

const RANGE_METHOD: &str = "continuous range: the reachable set of a start is the region \
    swept by its first-cycle paths; adjacent paths (by |torque|) are joined at equal \
    normalized time and the strips between them filled on the raster; the torques are \
    refined by bisection until adjacent paths lie within tolerance_cells cells; when the \
    range contains 0 the limit tau -> 0 (the chain turning quasi-statically, its TCP on the \
    rim) joins the family, refinement stops at 1e-4 max|tau| and the band between the rim \
    and that path is filled (torques so small that their first cycle outlasts max_duration \
    are left to that band: truncated_paths counts them)";
const LIST_METHOD: &str = "torque list: only the listed torques; the region between \
    adjacent listed first-cycle paths of the same sign (by |torque|, joined at equal \
    normalized time) is filled on the raster, without refinement and without the rim";
const PEGS_METHOD: &str = "among pegs: every start and torque sign is traced (no symmetry, \
    no rim limit: the smallest torque of a range is 1e-4 max|tau|); a path may end at rest \
    against a peg, and is traced for at most 30 s (or max_duration if shorter); the torques \
    are refined until adjacent paths lie within tolerance_cells cells, and an interval narrower than 1e-3 of its torque whose paths still part is a \
    discontinuity; the strip between adjacent paths is filled only where both lie within \
    tolerance_cells cells of each other (robust_coverage counts those strips alone), \
    elsewhere only the cells the paths pass through; cells inside a peg are never covered";
const SYMMETRY_NOTE: &str = "starts with all links at one angle, at rest, are rotations of \
    the start at 0 and negative torques mirror positive ones: such families are traced once";

/// A coverage map: the start sets, the torques, the raster.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct CoverageSpec {
    /// The start sets, each a list of angles, deg (all links at that angle,
    /// at rest); the rasters show the last set.
    pub start_sets_deg: Vec<Vec<f64>>,
    /// The torques, N m.
    pub torques: TorqueSpec,
    /// Raster cells across the diameter of the ideal workspace.
    pub grid: usize,
    /// Refine a range until adjacent paths lie within this many cells.
    pub tolerance_cells: f64,
    /// Largest number of traced paths per family; beyond it the coverage is
    /// reported as not converged.
    pub max_torques: usize,
    /// Give up a first cycle after this simulated time, s.
    pub max_duration: f64,
    /// Cells of the polar raster: radii x angles.
    pub polar_size: (usize, usize),
}

impl Default for CoverageSpec {
    fn default() -> Self {
        let o = CoverageOptions::default();
        Self {
            start_sets_deg: FIG4_START_SETS.iter().map(|s| s.to_vec()).collect(),
            torques: TorqueSpec::Range {
                lo: DEFAULT_TORQUE_RANGE.0,
                hi: DEFAULT_TORQUE_RANGE.1,
            },
            grid: o.grid,
            tolerance_cells: o.tolerance_cells,
            max_torques: o.max_torques,
            max_duration: DEFAULT_MAX_DURATION,
            polar_size: DEFAULT_POLAR_SIZE,
        }
    }
}

impl CoverageSpec {
    /// The core's options of the computation with `solver`.
    pub fn options(&self, solver: &SolverOptions) -> CoverageOptions {
        let o = CoverageOptions::default();
        CoverageOptions {
            grid: self.grid,
            tolerance_cells: self.tolerance_cells,
            max_torques: self.max_torques,
            trace: super::TraceOptions {
                solver: *solver,
                max_duration: self.max_duration,
                ..o.trace
            },
            ..o
        }
    }

    /// Check every field, naming the first bad one (the CLI maps the field to
    /// its flag).
    pub fn validate(&self) -> Result<()> {
        if self.start_sets_deg.is_empty() {
            return Err(Error::InvalidOption {
                field: "start_sets_deg",
                value: 0.0,
                requirement: "at least one start set is needed",
            });
        }
        for set in &self.start_sets_deg {
            check_angles("start_sets_deg", set)?;
        }
        self.torques.validate()?;
        self.options(&SolverOptions::default()).validate()?;
        let (nr, nphi) = self.polar_size;
        match [nr, nphi]
            .into_iter()
            .find(|n| !(1..=MAX_POLAR_CELLS).contains(n))
        {
            Some(n) => Err(Error::InvalidOption {
                field: "polar_size",
                value: n as f64,
                requirement: "needs two whole numbers of cells in 1..=100000",
            }),
            // One cell per (radius, angle) of the polar raster.
            None => crate::resources::within_limit(
                "polar_size",
                (nr * nphi) as f64,
                (nr * nphi) as f64 * std::mem::size_of::<bool>() as f64,
            ),
        }
    }
}

/// The coverage of one start of a set.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct StartCoverage {
    /// Index of the start.
    pub start: usize,
    /// Its angle, deg (`None`: an explicit state).
    pub angle_deg: Option<f64>,
    /// Covered fraction of the ideal workspace, 0..1.
    pub coverage: f64,
}

/// The coverage of one start set.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SetCoverage {
    /// The angles of its starts, deg (`None`: an explicit state).
    pub starts_deg: Vec<Option<f64>>,
    /// Covered fraction of the ideal workspace by the union of its
    /// reachable sets, 0..1.
    pub coverage: f64,
    /// Each start's coverage.
    pub per_start: Vec<StartCoverage>,
    /// Among pegs: the covered fraction of the disk outside the pegs,
    /// `coverage / (1 - blocked_fraction)`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub free_coverage: Option<f64>,
    /// Among pegs: the fraction of the disk covered by the filled strips
    /// alone, reached by an interval of torques whose paths stay together
    /// there (not only by an isolated path at a discontinuity).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub robust_coverage: Option<f64>,
    /// Among pegs: the same set on the free chain, and what the pegs change.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub without_pegs: Option<PegEffect>,
    /// Extensible links: the covered fraction of the disk of the rigid
    /// reach (the ideal disk is then larger, [`CoverageResult::disk_radius`]).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub rigid_disk_coverage: Option<f64>,
}

/// What the pegs change in a start set's coverage: the free chain's
/// coverage (its own method, [`super::coverage()`]), and the fractions of the
/// disk the pegs open (covered among them only) and shadow (covered by the
/// free chain only).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PegEffect {
    /// Coverage of the free chain, 0..1.
    pub coverage: f64,
    /// Fraction of the disk covered among the pegs and not by the free chain.
    pub opened: f64,
    /// Fraction of the disk covered by the free chain and not among the pegs.
    pub shadowed: f64,
}

/// Everything a coverage map reports; the serialized fields are the figures,
/// the others say what was computed.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CoverageResult {
    /// The distinct starts of the sets, in index order.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub starts: Vec<StartConfig>,
    /// Each start set's coverage.
    pub sets: Vec<SetCoverage>,
    /// Raster cells across the diameter.
    pub grid: usize,
    /// Width of a cell, m.
    pub cell_size: f64,
    /// Radius of the ideal workspace (the chain's reach), m.
    pub disk_radius: f64,
    /// Number of distinct torques traced.
    pub torques_evaluated: usize,
    /// The torques traced, N m, ascending.
    pub torques: Vec<f64>,
    /// Whether every family met the tolerance within `max_torques`.
    pub converged: bool,
    /// Whether rotation and mirror symmetry were used.
    pub symmetry: bool,
    /// `"continuous-range"` or `"torque-list"`.
    pub method: &'static str,
    /// The method in words.
    pub method_description: String,
    /// Share of the ideal disk inside the pegs (never covered); 0 without.
    pub blocked_fraction: f64,
    /// Intervals of torque among pegs whose paths part for good (not
    /// filled between, [`super::coverage_pegs`]).
    pub discontinuities: usize,
    /// Paths ended at the time cap: among pegs (30 s, or max_duration if
    /// shorter) neither complete nor at rest; on a free chain the smallest
    /// torques of a range from 0 whose first cycle outlasts max_duration (a
    /// heavily damped chain turning quasi-statically), left to the band
    /// between the rim and the smallest torque that completes.
    pub truncated_paths: usize,
    /// Index of the start set the rasters show (the last).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub raster_set: usize,
    /// The union raster of that set.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub raster: Raster,
}

/// The coverage of the spec's start sets on `chain` with `solver`; `start`,
/// if given, replaces them by one set of that explicit state.
pub fn run_coverage(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &CoverageSpec,
) -> Result<CoverageResult> {
    run_coverage_with_progress(chain, start, solver, spec, &|| {})
}

/// [`run_coverage`], calling `traced` after each traced path (from the
/// worker threads; [`super::coverage::coverage_with_progress`]).
pub fn run_coverage_with_progress(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &CoverageSpec,
    traced: &(dyn Fn() + Sync),
) -> Result<CoverageResult> {
    let (starts, sets, states, opts) = inputs(chain, start, solver, spec)?;
    let cov = coverage_with_progress(chain, &states, &spec.torques, &opts, traced)?;
    // The free chain's map, to say what the pegs open and shadow.
    let free = (chain.obstacles().is_some())
        .then(|| coverage(&chain.without_obstacles(), &states, &spec.torques, &opts))
        .transpose()?;
    result_of(chain, spec, starts, &sets, cov, free)
}

/// What a spec resolves to: the distinct starts, the sets (indices into
/// them), the starts' states and the options.
type Inputs = (
    Vec<StartConfig>,
    Vec<Vec<usize>>,
    Vec<State>,
    CoverageOptions,
);

/// The inputs of a spec.
fn inputs(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &CoverageSpec,
) -> Result<Inputs> {
    spec.validate()?;
    let (starts, sets) = distinct_starts(chain, start, spec);
    let states: Vec<State> = starts.iter().map(StartConfig::state).collect();
    Ok((starts, sets, states, spec.options(solver)))
}

/// The items of a map's shards: its families
/// ([`super::coverage_families`]) and, among pegs, then those of the free
/// chain (what the pegs change is measured against it).
struct Families {
    /// The chains whose families are traced: the chain, and the free chain
    /// among pegs.
    chains: Vec<Chain>,
    /// Their numbers of families.
    counts: Vec<usize>,
}

impl Families {
    fn of(
        chain: &Chain,
        states: &[State],
        spec: &CoverageSpec,
        o: &CoverageOptions,
    ) -> Result<Self> {
        let mut chains = vec![chain.clone()];
        if chain.obstacles().is_some() {
            chains.push(chain.without_obstacles());
        }
        let counts = (chains.iter())
            .map(|c| coverage_families::coverage_items(c, states, &spec.torques, o))
            .collect::<Result<_>>()?;
        Ok(Families { chains, counts })
    }

    fn total(&self) -> usize {
        self.counts.iter().sum()
    }

    /// Item `index` as (which chain, which of its families).
    fn locate(&self, index: usize) -> (usize, usize) {
        let first = self.counts[0];
        if index < first {
            (0, index)
        } else {
            (1, index - first)
        }
    }
}

/// The number of items of a shard of the map: its families (a start and a
/// torque sign each, or one canonical family under symmetry) and, among
/// pegs, those of the free chain too.
pub fn coverage_items(chain: &Chain, start: Option<&State>, spec: &CoverageSpec) -> Result<usize> {
    let (_, _, states, opts) = inputs(chain, start, &SolverOptions::default(), spec)?;
    Ok(Families::of(chain, &states, spec, &opts)?.total())
}

/// Shard `shard` of [`run_coverage`]: its families
/// ([`coverage_families::trace_family`]), calling `traced` after each path.
pub fn coverage_part(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &CoverageSpec,
    shard: Shard,
    traced: &(dyn Fn() + Sync),
) -> Result<Vec<Item<TracedFamily>>> {
    let (_, _, states, opts) = inputs(chain, start, solver, spec)?;
    let f = Families::of(chain, &states, spec, &opts)?;
    (shard.items(f.total()))
        .map(|index| {
            let (c, k) = f.locate(index);
            let t = &spec.torques;
            let value =
                coverage_families::trace_family(&f.chains[c], &states, t, &opts, k, traced)?;
            Ok(Item { index, value })
        })
        .collect()
}

/// The map from `items`, which hold each family once (from any number of
/// shards of [`coverage_part`]): the same, every number and cell, as
/// [`run_coverage`].
pub fn coverage_merged(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &CoverageSpec,
    items: Vec<Item<TracedFamily>>,
) -> Result<CoverageResult> {
    let (starts, sets, states, opts) = inputs(chain, start, solver, spec)?;
    let f = Families::of(chain, &states, spec, &opts)?;
    let mut families = in_order(f.total(), items, "the coverage's families")?;
    let free_families = families.split_off(f.counts[0]);
    let assemble = |c: &Chain, fams: Vec<TracedFamily>| {
        coverage_families::coverage_of_families(c, &states, &spec.torques, &opts, fams)
    };
    let cov = assemble(chain, families)?;
    let free = (f.chains.len() > 1)
        .then(|| assemble(&f.chains[1], free_families))
        .transpose()?;
    result_of(chain, spec, starts, &sets, cov, free)
}

/// The figures of the start sets `sets` from the coverage `cov` of the
/// distinct `starts`, and among pegs the free chain's `free`.
fn result_of(
    chain: &Chain,
    spec: &CoverageSpec,
    starts: Vec<StartConfig>,
    sets: &[Vec<usize>],
    cov: Coverage,
    free: Option<Coverage>,
) -> Result<CoverageResult> {
    let union_of = |set: &[usize]| {
        let mut r = Raster::new(cov.raster.size, cov.raster.radius);
        for &i in set {
            r.union(&cov.start_rasters[i]);
        }
        r
    };
    let among_pegs = chain.obstacles().is_some();
    let effect_of = |set: &[usize], with: &Raster| {
        let f = free.as_ref()?;
        let mut without = Raster::new(f.raster.size, f.raster.radius);
        for &i in set {
            without.union(&f.start_rasters[i]);
        }
        let (mut inside, mut opened, mut shadowed) = (0usize, 0usize, 0usize);
        for j in 0..with.size {
            for i in 0..with.size {
                if with.in_disk(i, j) {
                    let k = j * with.size + i;
                    inside += 1;
                    opened += usize::from(with.cells[k] && !without.cells[k]);
                    shadowed += usize::from(!with.cells[k] && without.cells[k]);
                }
            }
        }
        let n = inside.max(1) as f64;
        Some(PegEffect {
            coverage: without.coverage(),
            opened: opened as f64 / n,
            shadowed: shadowed as f64 / n,
        })
    };
    let robust_of = |set: &[usize]| {
        let mut r = Raster::new(cov.raster.size, cov.raster.radius);
        for &i in set {
            r.union(&cov.robust_rasters[i]);
        }
        r.coverage()
    };
    let set_coverage = sets
        .iter()
        .map(|set| {
            let with = union_of(set);
            let coverage = with.coverage();
            SetCoverage {
                starts_deg: set.iter().map(|&i| starts[i].angle_deg).collect(),
                coverage,
                free_coverage: among_pegs.then(|| coverage / (1.0 - cov.blocked)),
                robust_coverage: among_pegs.then(|| robust_of(set)),
                without_pegs: effect_of(set, &with),
                rigid_disk_coverage: chain.axial().map(|_| with.coverage_within(chain.reach())),
                per_start: set
                    .iter()
                    .map(|&i| StartCoverage {
                        start: i,
                        angle_deg: starts[i].angle_deg,
                        coverage: cov.per_start[i],
                    })
                    .collect(),
            }
        })
        .collect();
    let raster_set = sets.len() - 1;
    let raster = union_of(&sets[raster_set]);
    Ok(CoverageResult {
        sets: set_coverage,
        grid: cov.grid,
        cell_size: cov.raster.cell(),
        disk_radius: cov.raster.radius,
        torques_evaluated: cov.torques.len(),
        method_description: method_description(&spec.torques, cov.symmetry, among_pegs),
        blocked_fraction: cov.blocked,
        discontinuities: cov.discontinuities,
        truncated_paths: cov.truncated,
        torques: cov.torques,
        converged: cov.converged,
        symmetry: cov.symmetry,
        method: cov.method,
        starts,
        raster_set,
        raster,
    })
}

/// The distinct starts of the spec's sets (or the one explicit `start`),
/// and each set as indices into them.
pub(crate) fn distinct_starts(
    chain: &Chain,
    start: Option<&State>,
    spec: &CoverageSpec,
) -> (Vec<StartConfig>, Vec<Vec<usize>>) {
    let mut starts: Vec<StartConfig> = Vec::new();
    let sets: Vec<Vec<usize>> = match start {
        Some(s) => {
            starts.push(StartConfig::explicit(0, s));
            vec![vec![0]]
        }
        None => (spec.start_sets_deg.iter())
            .map(|set| {
                set.iter()
                    .map(|&d| {
                        let s = StartConfig::at_angle(chain, starts.len(), d);
                        let same =
                            |t: &StartConfig| t.angle_deg == s.angle_deg && t.theta0 == s.theta0;
                        starts.iter().position(same).unwrap_or_else(|| {
                            starts.push(s);
                            starts.len() - 1
                        })
                    })
                    .collect()
            })
            .collect(),
    };
    (starts, sets)
}

fn method_description(torques: &TorqueSpec, symmetry: bool, among_pegs: bool) -> String {
    let mut d = match torques {
        TorqueSpec::Range { lo, hi } => {
            let mut d = RANGE_METHOD.to_owned();
            if !(*lo <= 0.0 && *hi >= 0.0) {
                d.push_str(" (this range does not contain 0: no rim band)");
            }
            d
        }
        TorqueSpec::List(_) => LIST_METHOD.to_owned(),
    };
    if among_pegs {
        d.push_str("; ");
        d.push_str(PEGS_METHOD);
    }
    if symmetry {
        d.push_str("; symmetry: ");
        d.push_str(SYMMETRY_NOTE);
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_value_of_each_field_is_named() {
        let d = CoverageSpec::default();
        d.validate().unwrap();
        let cases: Vec<(CoverageSpec, &str)> = vec![
            (
                CoverageSpec {
                    start_sets_deg: vec![],
                    ..d.clone()
                },
                "start_sets_deg",
            ),
            (
                CoverageSpec {
                    start_sets_deg: vec![vec![0.0], vec![f64::NAN]],
                    ..d.clone()
                },
                "start_sets_deg",
            ),
            (
                CoverageSpec {
                    torques: TorqueSpec::Range { lo: 0.3, hi: -0.3 },
                    ..d.clone()
                },
                "torque_range",
            ),
            (
                CoverageSpec {
                    torques: TorqueSpec::List(vec![0.1, 0.0]),
                    ..d.clone()
                },
                "torques",
            ),
            (
                CoverageSpec {
                    grid: 3,
                    ..d.clone()
                },
                "grid",
            ),
            (
                CoverageSpec {
                    tolerance_cells: 0.0,
                    ..d.clone()
                },
                "tolerance_cells",
            ),
            (
                CoverageSpec {
                    max_torques: 1,
                    ..d.clone()
                },
                "max_torques",
            ),
            (
                CoverageSpec {
                    max_duration: -1.0,
                    ..d.clone()
                },
                "max_duration",
            ),
            (
                CoverageSpec {
                    polar_size: (10, 0),
                    ..d.clone()
                },
                "polar_size",
            ),
        ];
        for (spec, field) in &cases {
            match spec.validate() {
                Err(Error::InvalidOption { field: f, .. }) => assert_eq!(f, *field, "{spec:?}"),
                other => panic!("{spec:?}: expected an invalid option, got {other:?}"),
            }
        }
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serde_round_trips_through_json_and_toml() {
        let spec = CoverageSpec {
            start_sets_deg: vec![vec![0.0, 90.0]],
            torques: TorqueSpec::List(vec![-0.09, 0.02, 0.09]),
            grid: 120,
            tolerance_cells: 1.5,
            max_torques: 300,
            max_duration: 50.0,
            polar_size: (20, 36),
        };
        for s in [spec, CoverageSpec::default()] {
            let json = serde_json::to_string(&s).unwrap();
            assert_eq!(serde_json::from_str::<CoverageSpec>(&json).unwrap(), s);
            let toml = toml::to_string(&s).unwrap();
            assert_eq!(toml::from_str::<CoverageSpec>(&toml).unwrap(), s, "{toml}");
        }
        let t: CoverageSpec =
            toml::from_str("grid = 100\n[torques.range]\nlo = -0.2\nhi = 0.2").unwrap();
        assert_eq!(t.torques, TorqueSpec::Range { lo: -0.2, hi: 0.2 });
        assert_eq!(t.start_sets_deg, CoverageSpec::default().start_sets_deg);
        assert!(toml::from_str::<CoverageSpec>("grids = 100").is_err());
    }
}
