//! The flags of each figure of `hfm plot` (paths, polar, workspace, control,
//! snapshots, animation, fit, pivot) and the coverage flags of the swept
//! figures (elastic, extensible).

use super::{ModelArgs, OutArgs, StartArg, TorqueArgs};
use crate::args::{list, num, parse_list, List};
use clap::Args;
use hfm_core::analysis::{CoverageSpec, TorqueSpec};
use hfm_study::paper::{PaperSpec, PAPER};
use std::path::PathBuf;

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
        crate::plot::coverage_flags(self.torque_range.as_ref(), self.grid, Some(SWEPT_GRID))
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
