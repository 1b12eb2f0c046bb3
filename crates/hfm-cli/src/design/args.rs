//! The flags of `hfm design`: the grid of chains (a `--grid` file and the
//! lists over it), the measures, the outputs; and the grid they build.

use crate::args::{list, parse_list, List};
use crate::common::{self, FlagName};
use crate::shard::ShardArgs;
use anyhow::Result;
use clap::{Args, ValueEnum};
use hfm_io::OutputTarget;
use hfm_study::design::{DesignGrid, MassProfile};
use std::path::PathBuf;

/// A mass profile as the flag spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ProfileArg {
    /// Every link the same mass
    Uniform,
    /// Heaviest at the motor (link k of N in proportion to N - k + 1)
    Tapered,
    /// Heaviest at the tip (in proportion to k)
    TipHeavy,
}

impl From<ProfileArg> for MassProfile {
    fn from(p: ProfileArg) -> Self {
        match p {
            ProfileArg::Uniform => MassProfile::Uniform,
            ProfileArg::Tapered => MassProfile::Tapered,
            ProfileArg::TipHeavy => MassProfile::TipHeavy,
        }
    }
}

/// Which chain for one motor? Evaluate every design of a grid (links,
/// total length and mass, mass profile, damping, torque limit) by the
/// paper's measures and report the Pareto front of workspace against
/// uncertainty.
///
/// Per design: the coverage of the ideal disk from the start sets {0},
/// {0, 180} and {0, 90, 180, 270} deg with torques in [-L, L] (L its torque
/// limit; `coverage` is the first), the non-intersecting window of the
/// paper's sweep (0.02..0.09 N m times L / 0.3), and the largest
/// Monte-Carlo spread of the closed loop (feed-forward 0.05 N m times
/// L / 0.3, or the torque that reaches --target; the paper's 5 % parameter
/// error and 2 % noise). A design is on the front if no other has at least
/// its coverage and at most its spread, and is better in one. The grid is
/// the product of the lists; every design is an item for --shard. Units:
/// m, kg, N m s/rad, N m.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The table (--output, CSV or Parquet) has one row per design: index, links, \
    total_length (m), total_mass (kg), profile, damping (N m s/rad), torque_limit (N m), \
    coverage, coverage_two_starts, coverage_four_starts (0..1), coverage_converged, \
    window_deg, spread (m), spread_pct_of_length, mean_spread (m), feed_forward (N m), \
    target_time (s), target_miss_median (m), pareto. A spread is empty where --target is \
    out of a design's reach.\n\
    A --grid file (study.toml):\n  links = [2, 3, 4]\n  profile = [\"uniform\", \"tip-heavy\"]\n  damping = [1e-4, 3e-4]\n\
    Examples: hfm design; hfm design --grid study.toml --runs 50; hfm design --links 2,3,4,6 --profile uniform,tip-heavy \
    --damping 1e-4,3e-4 -o designs.csv --json; hfm design --links 3,5 --shard 0/4 -o part-0.json.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input."
)]
pub struct DesignArgs {
    /// A TOML file of the grid: the keys links, total_length, total_mass,
    /// profile, damping, torque_limit (lists), coverage_grid, max_torques,
    /// runs, seed, target; a key left out keeps its default, a flag given
    /// replaces the file's value
    #[arg(long, value_name = "FILE.toml", help_heading = "Grid")]
    pub grid: Option<PathBuf>,

    #[arg(long, value_name = "N[,N..]", value_delimiter = ',', allow_negative_numbers = true,
          help_heading = "Grid", help = format!("Numbers of links [default: {}]",
          DesignGrid::default().links.iter().map(ToString::to_string).collect::<Vec<_>>().join(",")))]
    pub links: Option<Vec<usize>>,

    #[arg(long, value_name = "M[,M..]", value_parser = parse_list, help_heading = "Grid",
          help = format!("Total lengths of the chain, m, split equally over its links [default: {}]",
          list(&DesignGrid::default().total_length)))]
    pub total_length: Option<List>,

    #[arg(long, value_name = "KG[,KG..]", value_parser = parse_list, help_heading = "Grid",
          help = format!("Total masses, kg [default: {}]", list(&DesignGrid::default().total_mass)))]
    pub total_mass: Option<List>,

    /// Mass profiles along the chain [default: uniform,tapered,tip-heavy]
    #[arg(
        long,
        value_enum,
        value_name = "PROFILE[,..]",
        value_delimiter = ',',
        help_heading = "Grid"
    )]
    pub profile: Option<Vec<ProfileArg>>,

    #[arg(long, value_name = "B[,B..]", value_parser = parse_list, help_heading = "Grid",
          help = format!("Joint damping, N m s/rad (every joint) [default: {}]",
          list(&DesignGrid::default().damping)))]
    pub damping: Option<List>,

    #[arg(long, value_name = "N_M[,N_M..]", value_parser = parse_list, help_heading = "Grid",
          help = format!("Torque limits of the motor, N m [default: {}]",
          list(&DesignGrid::default().torque_limit)))]
    pub torque_limit: Option<List>,

    #[arg(long, value_name = "CELLS", allow_negative_numbers = true, help_heading = "Measures",
          help = format!("Raster cells across each coverage map [default: {}]", DesignGrid::default().coverage_grid))]
    pub coverage_grid: Option<usize>,

    #[arg(long, value_name = "N", allow_negative_numbers = true, help_heading = "Measures",
          help = format!("Most traced paths per family of a coverage map [default: {}]", DesignGrid::default().max_torques))]
    pub max_torques: Option<usize>,

    #[arg(long, value_name = "N", allow_negative_numbers = true, help_heading = "Measures",
          help = format!("Monte-Carlo runs per design [default: {}]", DesignGrid::default().runs))]
    pub runs: Option<usize>,

    #[arg(long, value_name = "SEED", allow_negative_numbers = true, help_heading = "Measures",
          help = format!("Seed of the Monte-Carlo runs [default: {}]", DesignGrid::default().seed))]
    pub seed: Option<u64>,

    /// A target, m (x,y): the closed loop aims at it and its time and miss
    /// are reported
    #[arg(long, value_name = "X,Y", value_parser = parse_list, help_heading = "Measures")]
    pub target: Option<List>,

    /// Write the table of designs to this file (replaced only when the study
    /// succeeds): Parquet if the name ends in .parquet, else CSV; `-` is
    /// stdout (CSV)
    #[arg(long, short, value_name = "FILE.csv|parquet", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Draw the Pareto front (coverage against spread, every design) to
    /// this file: .svg or .png
    #[arg(long, value_name = "FILE.svg|png", help_heading = "Output")]
    pub figure: Option<PathBuf>,

    /// Print the summary as one JSON document on stdout (else on stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub shard: ShardArgs,
}

/// The grid of the flags.
pub(super) fn grid_of(a: &DesignArgs) -> Result<DesignGrid> {
    let d: DesignGrid = match &a.grid {
        Some(path) => hfm_io::load_toml(path)?,
        None => DesignGrid::default(),
    };
    let target = match &a.target {
        None => d.target,
        Some(List(v)) if v.len() == 2 => Some([v[0], v[1]]),
        Some(List(v)) => {
            return Err(crate::exit::UsageError(format!(
                "--target {}: needs two numbers x,y (m), got {}",
                list(v),
                v.len()
            ))
            .into())
        }
    };
    let g = DesignGrid {
        links: a.links.clone().unwrap_or(d.links),
        total_length: a.total_length.clone().map_or(d.total_length, |l| l.0),
        total_mass: a.total_mass.clone().map_or(d.total_mass, |l| l.0),
        profile: (a.profile.clone()).map_or(d.profile, |p| p.into_iter().map(Into::into).collect()),
        damping: a.damping.clone().map_or(d.damping, |l| l.0),
        torque_limit: a.torque_limit.clone().map_or(d.torque_limit, |l| l.0),
        coverage_grid: a.coverage_grid.unwrap_or(d.coverage_grid),
        max_torques: a.max_torques.unwrap_or(d.max_torques),
        runs: a.runs.unwrap_or(d.runs),
        seed: a.seed.unwrap_or(d.seed),
        target,
    };
    let names = [
        FlagName::new("links", "--links", ""),
        FlagName::new("total_length", "--total-length", "m"),
        FlagName::new("total_mass", "--total-mass", "kg"),
        FlagName::new("profile", "--profile", ""),
        FlagName::new("damping", "--damping", "N m s/rad"),
        FlagName::new("torque_limit", "--torque-limit", "N m"),
        FlagName::new("coverage_grid", "--coverage-grid", ""),
        FlagName::new("max_torques", "--max-torques", ""),
        FlagName::new("runs", "--runs", ""),
        FlagName::new("target", "--target", "m"),
    ];
    g.validate().map_err(|e| common::spec_error(e, &names))?;
    Ok(g)
}
