//! The flags of `hfm plot KIND`: the groups the kinds share (output, start,
//! model, torques), the kinds and the subcommand; one set per figure in
//! [`figures`] (each kind's `--help` lists only its own). Defaults that the
//! help states come from their one home: the core's sweep and coverage specs
//! and the paper's presets.

use crate::args::{list, parse_list, ChainArgs, List, SolverArgs};
use clap::{Args, Subcommand};
use hfm_core::analysis::sweep_spec;
use std::path::PathBuf;

mod figures;

pub use figures::{
    AnimationArgs, ControlArgs, FamilyArgs, FitArgs, PivotPlotArgs, PolarArgs, SnapshotsArgs,
    SweptCoverageArgs, WorkspaceArgs,
};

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
    Elastic(crate::plot::elastic::ElasticArgs),
    /// Fig. 4's coverage against the axial stiffness of extensible links
    Extensible(crate::plot::extensible::ExtensibleArgs),
    /// A torque plan (--plan: `hfm plan -o` file): its TCP path beside its torque
    Plan(crate::plot::plan::PlanPlotArgs),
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
