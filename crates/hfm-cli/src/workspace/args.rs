//! The flags of `hfm workspace`: the start sets, the torques, the accuracy
//! of the rasters, the outputs (the plan shape's flags are in
//! [`super::segments`]).

use crate::args::{list, num, parse_list, ChainArgs, List, SolverArgs};
use crate::common::STARTS_HELP;
use crate::shard::ShardArgs;
use clap::Args;
use hfm_core::analysis::coverage_spec::{DEFAULT_POLAR_SIZE, DEFAULT_TORQUE_RANGE};
use hfm_core::analysis::path::DEFAULT_MAX_DURATION;
use hfm_core::analysis::CoverageSpec;
use hfm_io::OutputTarget;

/// Coverage of the ideal workspace by the reachable sets of start
/// configurations (paper Fig. 4).
///
/// The coverage of the ideal workspace (the disk of radius sum L_k) is
/// the area of the union of the reachable sets of the start configurations,
/// over the disk's area.
///
/// The reachable set of a start is the region swept by its first-cycle paths
/// for the torques given. For a continuous range (--torque-range) the region
/// between adjacent paths is filled and the torques are refined until
/// adjacent paths lie within --tolerance-cells cells; a range containing 0
/// also covers the band out to the rim (the tau -> 0 limit). For an explicit
/// list (--torques) only the region between adjacent listed paths is filled.
/// Among pegs (--obstacle) every start and sign is traced, a path may end at
/// rest against a peg, and a strip between adjacent paths is filled only
/// where they lie within --tolerance-cells of each other; the report adds the
/// coverage of the free area, the robust coverage (the filled strips alone:
/// reached by an interval of torques) and the discontinuities of the family.
/// By default the three start sets of the paper's Fig. 4 are reported
/// together: {0}, {0, 180} and {0, 90, 180, 270} deg.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "--starts may be repeated: each occurrence is one start set \
    (--starts 0 --starts 0,90,180,270). The rasters (--raster, --polar-raster) are \
    those of the LAST start set (by default the four-start set); polar angles are \
    measured from the -y axis, counter-clockwise, in deg. The scenario file gives the \
    chain, the start and the solver (and [run] max_duration); its [input] and other \
    [run] keys are not used.\n\
    Examples: hfm workspace --json; hfm workspace --starts 0 --grid 200 --raster cov.csv; \
    hfm workspace --torques -0.09,-0.02,0.02,0.09.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 infeasible."
)]
pub struct WorkspaceArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    #[arg(long, value_name = "DEG[,DEG..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["theta0", "omega0"], help_heading = "Starts",
          help = format!("{STARTS_HELP}; one start set per occurrence [default: the sets of \
                          Fig. 4: {}, or the single start of --theta0/--omega0 or the scenario \
                          file's [start]]", fig4_sets()))]
    pub starts: Vec<List>,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with = "torques", help_heading = "Torques",
          help = format!("Continuous torque range, N m [default: {},{}, the paper's \
                          simulations]", num(DEFAULT_TORQUE_RANGE.0), num(DEFAULT_TORQUE_RANGE.1)))]
    pub torque_range: Option<List>,

    /// Only these torques, N m, comma-separated (non-zero): the region
    /// between adjacent listed paths is filled, nothing is refined
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Torques")]
    pub torques: Option<List>,

    #[arg(long, value_name = "N", help_heading = "Accuracy",
          help = format!("Raster cells across the diameter of the disk [default: {}]",
                         CoverageSpec::default().grid))]
    pub grid: Option<usize>,

    #[arg(long, value_name = "X", allow_negative_numbers = true, help_heading = "Accuracy",
          help = format!("Refine a range until adjacent paths lie within X cells \
                          [default: {}]", num(CoverageSpec::default().tolerance_cells)))]
    pub tolerance_cells: Option<f64>,

    #[arg(long, value_name = "N", help_heading = "Accuracy",
          help = format!("Largest number of traced paths per family; beyond it the result \
                          is reported as not converged [default: {}]",
                         CoverageSpec::default().max_torques))]
    pub max_torques: Option<usize>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Accuracy",
          help = format!("Give up a first cycle after this simulated time, s [default: {}]",
                         num(DEFAULT_MAX_DURATION)))]
    pub max_duration: Option<f64>,

    /// Write the Cartesian raster of the last start set as CSV, cells inside
    /// the disk: i, j (column from the left, row from the bottom), x, y (cell
    /// centre, m), covered (0/1); `-` is stdout. With --shard: the part file
    /// (the merge writes the raster, to hfm merge -o)
    #[arg(
        long,
        short = 'o',
        visible_alias = "output",
        value_name = "FILE.csv",
        help_heading = "Output"
    )]
    pub raster: Option<OutputTarget>,

    /// Write the polar raster of the last start set as CSV: r (m), phi_deg
    /// (cell centre, from -y, counter-clockwise), covered (0/1); `-` is
    /// stdout. With --shard the merge writes it
    #[arg(long, value_name = "FILE.csv", help_heading = "Output")]
    pub polar_raster: Option<OutputTarget>,

    #[arg(long, value_name = "NR,NPHI", value_parser = parse_list, help_heading = "Output",
          help = format!("Cells of the polar raster: radii x angles [default: {},{}]",
                         DEFAULT_POLAR_SIZE.0, DEFAULT_POLAR_SIZE.1))]
    pub polar_size: Option<List>,

    /// Print the result as one JSON document on stdout (else a summary on
    /// stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,

    #[command(flatten)]
    pub obstacles: crate::args::ObstacleArgs,

    #[command(flatten)]
    pub plans: super::segments::SegmentArgs,

    #[command(flatten)]
    pub shard: ShardArgs,
}

/// The default start sets as the help shows them: `0; 0,180; ...`.
fn fig4_sets() -> String {
    let sets = CoverageSpec::default().start_sets_deg;
    sets.iter().map(|s| list(s)).collect::<Vec<_>>().join("; ")
}
