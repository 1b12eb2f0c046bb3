//! The flags of `hfm plot KIND`, one set per figure (each kind's `--help`
//! lists only its own). Defaults that the help states come from their one
//! home: the core's sweep and coverage specs and the paper's presets.

use crate::args::{list, num, parse_list, ChainArgs, List, SolverArgs};
use clap::{Args, Subcommand};
use hfm_core::analysis::{sweep_spec, CoverageSpec, TorqueSpec};
use hfm_study::paper::{PaperSpec, PAPER};
use std::path::PathBuf;

/// The output file and how to draw it: every kind has them.
#[derive(Debug, Clone, Args)]
#[command(next_help_heading = "Output")]
pub struct OutArgs {
    /// Output image: .png or .svg (animation: .gif); written beside its
    /// target and moved into place when complete
    #[arg(long, short, value_name = "FILE")]
    pub output: PathBuf,

    /// Replace the figure's title
    #[arg(long, value_name = "TEXT")]
    pub title: Option<String>,

    /// Draw mirrored (x -> -x), as the paper's figures (positive torque clockwise)
    #[arg(long)]
    pub mirror: bool,
}

/// The start configuration.
#[derive(Debug, Clone, Args)]
pub struct StartArg {
    /// Start configuration: all links at this angle, DEGREES, at rest [default: 0]
    #[arg(
        long,
        value_name = "DEG",
        allow_hyphen_values = true,
        help_heading = "Figure"
    )]
    pub start: Option<f64>,
}

/// The chain and the solver (shared with the other subcommands).
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Pegs the chain meets (drawn to scale in the plane's figures); with
    /// `workspace --input`, drawn on the last panel
    #[command(flatten)]
    pub obstacles: crate::args::ObstacleArgs,
}

/// The torques of a family: a list, or a range with a count.
#[derive(Debug, Clone, Args)]
#[command(next_help_heading = "Figure")]
pub struct TorqueArgs {
    /// Explicit torques, N m, comma-separated
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["torque_range", "count"])]
    pub torques: Option<List>,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help = format!("Torque range, N m [default: {}]",
                         list(&[sweep_spec::DEFAULT_TORQUE_RANGE.0, sweep_spec::DEFAULT_TORQUE_RANGE.1])))]
    pub torque_range: Option<List>,

    #[arg(long, value_name = "K",
          help = format!("Torques in --torque-range [default: {}]", sweep_spec::DEFAULT_COUNT))]
    pub count: Option<usize>,
}

/// Fig. 3 (`paths`) and Figs. 6/7 (`polar`).
#[derive(Debug, Clone, Args)]
pub struct FamilyArgs {
    /// Read the paths from `hfm sweep -o` (torque,start,t,x,y,r,phi) instead of tracing them
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Input")]
    pub input: Option<PathBuf>,
    #[command(flatten)]
    pub torques: TorqueArgs,
    #[command(flatten)]
    pub start: StartArg,
    #[command(flatten)]
    pub out: OutArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Figs. 6/7: the family in the r-phi plane, with Monte-Carlo bands.
#[derive(Debug, Clone, Args)]
pub struct PolarArgs {
    #[command(flatten)]
    pub family: FamilyArgs,

    #[arg(long, value_name = "N", help_heading = "Figure",
          help = format!("Monte-Carlo runs per torque (0: nominal paths, no bands) [default: {}]",
                         PaperSpec::default().runs))]
    pub runs: Option<usize>,

    #[arg(long, value_name = "SEED", help_heading = "Figure",
          help = format!("Seed of the noise [default: {}]", PAPER.mc_seed))]
    pub seed: Option<u64>,
}

pub(super) fn coverage_range() -> (f64, f64) {
    match CoverageSpec::default().torques {
        TorqueSpec::Range { lo, hi } => (lo, hi),
        _ => (f64::NAN, f64::NAN),
    }
}

/// Fig. 4: coverage of the ideal workspace.
#[derive(Debug, Clone, Args)]
pub struct WorkspaceArgs {
    /// Read the raster from `hfm workspace --raster` (i,j,x,y,covered) instead of computing it;
    /// repeat for panels side by side (e.g. without and with pegs)
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Input")]
    pub input: Vec<PathBuf>,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Figure",
          help = format!("Torque range, N m [default: {}]",
                         list(&[coverage_range().0, coverage_range().1])))]
    pub torque_range: Option<List>,

    #[arg(long, value_name = "N", help_heading = "Figure",
          help = format!("Raster cells across the diameter [default: {}]", CoverageSpec::default().grid))]
    pub grid: Option<usize>,

    #[command(flatten)]
    pub out: OutArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Fig. 8: closed vs open loop.
#[derive(Debug, Clone, Args)]
pub struct ControlArgs {
    /// Read the closed loop from `hfm control -o` (t,x,y,phi,tau) or an `hfm rig run` log
    /// (t,x,y,phi,tau_cmd) instead of running it
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Input")]
    pub input: Option<PathBuf>,

    #[arg(long, value_name = "T", allow_hyphen_values = true, help_heading = "Figure",
          help = format!("Feed-forward torque, N m [default: {} (with --target: the reach \
                          solver's; with --input: the first tick's command)]", num(PAPER.control.0)))]
    pub torque: Option<f64>,

    #[arg(long, value_name = "T", allow_hyphen_values = true, help_heading = "Figure",
          help = format!("Torque of the desired path, N m [default: {} (with --target: the reach \
                          solver's; with --input: --torque)]", num(PAPER.control.1)))]
    pub desired_torque: Option<f64>,

    /// Target X,Y, m: the feed-forward and desired torque from the reach solver
    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Figure")]
    pub target: Option<List>,

    #[arg(long, value_name = "SEED", help_heading = "Figure",
          help = format!("Seed of the noise [default: {}]", PAPER.control_seed))]
    pub seed: Option<u64>,

    #[command(flatten)]
    pub start: StartArg,
    #[command(flatten)]
    pub out: OutArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Figs. 10/11: snapshots of the chain reaching a target.
#[derive(Debug, Clone, Args)]
pub struct SnapshotsArgs {
    /// Target X,Y, m
    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          required = true, help_heading = "Figure")]
    pub target: List,
    #[command(flatten)]
    pub start: StartArg,
    #[command(flatten)]
    pub out: OutArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// The coverage of each chain of a swept figure (`hfm plot elastic`,
/// `hfm plot extensible`): its torque range and grid.
#[derive(Debug, Clone, Args)]
pub struct SweptCoverageArgs {
    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Figure",
          help = format!("Torque range, N m [default: {}]",
                         list(&[coverage_range().0, coverage_range().1])))]
    pub torque_range: Option<List>,

    #[arg(long, value_name = "N", help_heading = "Figure",
          help = format!("Raster cells across the diameter [default: {SWEPT_GRID}]"))]
    pub grid: Option<usize>,
}

impl SweptCoverageArgs {
    /// The torque range (N m) and the grid, checked.
    pub fn range(&self) -> anyhow::Result<(f64, f64, usize)> {
        super::coverage_flags(self.torque_range.as_ref(), self.grid, Some(SWEPT_GRID))
    }
}

/// The default grid of a swept figure: a coverage per chain.
pub const SWEPT_GRID: usize = 100;

/// The animated GIF of one first cycle.
#[derive(Debug, Clone, Args)]
pub struct AnimationArgs {
    #[arg(long, value_name = "T", allow_hyphen_values = true, help_heading = "Figure",
          help = format!("Constant torque, N m [default: {}]", num(PAPER.animation.0)))]
    pub torque: Option<f64>,

    #[arg(long, value_name = "N", help_heading = "Figure",
          help = format!("Frames of the animation, 2..=2000 [default: {}]", PAPER.animation.1))]
    pub frames: Option<usize>,

    /// Also write the frames as numbered PNGs (frame_0000.png, ..) into this folder
    #[arg(long, value_name = "DIR", help_heading = "Figure")]
    pub frames_dir: Option<PathBuf>,

    #[command(flatten)]
    pub start: StartArg,
    #[command(flatten)]
    pub out: OutArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// The identification fit.
#[derive(Debug, Clone, Args)]
pub struct FitArgs {
    /// Read `hfm identify --overlay` (recording,t,x_measured,y_measured,x_fitted,y_fitted,
    /// residual) instead of fitting two synthetic recordings
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Input")]
    pub input: Option<PathBuf>,

    #[arg(long, value_name = "SEED", help_heading = "Figure",
          help = format!("Seed of the synthetic recordings' noise [default: {}]", PAPER.fit_seed))]
    pub seed: Option<u64>,

    #[command(flatten)]
    pub start: StartArg,
    #[command(flatten)]
    pub out: OutArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// The spread about a pivot against the peg's position.
#[derive(Debug, Clone, Args)]
pub struct PivotPlotArgs {
    /// The positions from `hfm pivot --search ... -o` (x,y,radius,...,spread_ratio)
    #[arg(
        long,
        short,
        value_name = "FILE.csv",
        required = true,
        help_heading = "Input"
    )]
    pub input: PathBuf,
    /// The search's target X,Y, m
    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          required = true, help_heading = "Figure")]
    pub target: List,
    #[command(flatten)]
    pub out: OutArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// The figures.
#[derive(Debug, Clone, Subcommand)]
pub enum Kind {
    /// Fig. 3: constant-torque TCP paths (--input: `hfm sweep -o` CSV)
    Paths(FamilyArgs),
    /// Fig. 4: coverage of the ideal workspace (--input: `hfm workspace --raster` CSV)
    Workspace(WorkspaceArgs),
    /// Figs. 6/7: r-phi paths, with Monte-Carlo bands unless --runs 0 or --input
    Polar(PolarArgs),
    /// Fig. 8: closed vs open loop and the desired path (--input: `hfm control -o` CSV
    /// or an `hfm rig run` log)
    Control(ControlArgs),
    /// Figs. 10/11: chain snapshots reaching --target
    Snapshots(SnapshotsArgs),
    /// GIF of the chain over one first cycle (--output FILE.gif)
    Animation(AnimationArgs),
    /// Identification: recorded vs fitted TCP (--input: `hfm identify --overlay` CSV)
    Fit(FitArgs),
    /// Spread about a pivot vs peg position (--input: `hfm pivot --search -o` CSV)
    Pivot(PivotPlotArgs),
    /// Fig. 4's coverage against the stiffness of springs in the passive joints
    Elastic(super::elastic::ElasticArgs),
    /// Fig. 4's coverage against the axial stiffness of extensible links
    Extensible(super::extensible::ExtensibleArgs),
    /// A torque plan (--plan: `hfm plan -o` file): its TCP path beside its torque
    Plan(super::plan::PlanPlotArgs),
}

/// Draw one figure of the paper, from a file of another subcommand
/// (--input) or by running what it needs; `hfm plot KIND --help` lists the
/// flags of each.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The format follows the extension of --output: .png or .svg \
    (animation: .gif); a PNG is the SVG rasterized (anti-aliased). The file is written \
    beside its target and moved into place.\n\
    Examples: hfm plot paths --torques 0.02,0.05,0.09 -o paths.svg; hfm sweep -o family.csv \
    && hfm plot paths --input family.csv -o paths.png; hfm plot snapshots --target 0.1,0 -o \
    snap.png; hfm plot animation -o chain.gif; hfm plot control --input run.csv --target \
    0.12,0 -o rig.png (a rig run).\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input (also an unusable output path), \
    3 infeasible (unreachable target)."
)]
pub struct PlotArgs {
    /// The figure
    #[command(subcommand)]
    pub kind: Kind,
}
