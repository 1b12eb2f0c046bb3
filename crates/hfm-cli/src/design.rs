//! `hfm design`: a design study over a grid of chains (hfm_study::design).

use crate::args::{list, parse_list, List};
use crate::common::{self, FlagName};
use crate::shard::{self, ShardArgs, Work};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::analysis::shard::Item;
use hfm_io::OutputTarget;
use hfm_plot::{DesignPoint, ParetoView};
use hfm_study::design::{
    design_merged, design_part, DesignGrid, DesignRow, DesignStudy, MassProfile, DESIGN_COLUMNS,
};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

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
fn grid_of(a: &DesignArgs) -> Result<DesignGrid> {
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

#[derive(Debug, Serialize)]
struct Report<'a> {
    version: &'static str,
    command: &'static str,
    grid: &'a DesignGrid,
    designs: usize,
    /// The Pareto front, largest coverage first.
    front: Vec<&'a DesignRow>,
    rows: &'a [DesignRow],
    output: Option<String>,
    threads: usize,
    wall_time: f64,
}

/// Run the subcommand.
pub fn run(a: &DesignArgs) -> Result<()> {
    run_with(a, Work::of(&a.shard))
}

/// Run the subcommand on `work`: the whole study, a shard of its designs,
/// or the designs of a merge's parts.
pub fn run_with(a: &DesignArgs, work: Work<Item<DesignRow>>) -> Result<()> {
    let grid = grid_of(a)?;
    let figure = (a.figure.as_ref())
        .map(|p| {
            let format = hfm_plot::Format::from_path(p)
                .map_err(|e| crate::exit::UsageError(format!("--figure {}: {e}", p.display())))?;
            Ok::<_, anyhow::Error>((OutputTarget::File(p.clone()), format))
        })
        .transpose()?;
    let figure_target = figure.as_ref().map(|(t, _)| t);
    common::check_outputs(
        a.json,
        &[("--output", a.output.as_ref()), ("--figure", figure_target)],
    )?;
    let study = shard::study_of(&grid);
    let designs = grid.designs().len();
    let clock = Instant::now();
    let threads = rayon::current_num_threads();
    let evaluate = |s| {
        let n = hfm_core::analysis::Shard::items(&s, designs).count();
        let pb = common::progress_bar(n as u64, "evaluating designs");
        let done = || pb.inc(1);
        let items = design_part(&grid, s, &done);
        pb.finish_and_clear();
        items.context("evaluating the designs")
    };
    if let Work::Shard(s) = work {
        let output = shard::part_output(a.output.as_ref())?;
        if a.figure.is_some() {
            return Err(crate::exit::UsageError(
                "--figure draws the whole study: give it to hfm merge, not to a shard".into(),
            )
            .into());
        }
        let items = evaluate(s)?;
        return shard::write("design", s, designs, study, items, output, a.json, clock);
    }
    let out = common::open(a.output.as_ref())?;
    let fig_out = common::open(figure_target)?;
    let items = match work {
        Work::Merged {
            results,
            study: parts_study,
        } => {
            shard::check_study(&parts_study, &study)?;
            results
        }
        _ => evaluate(hfm_core::analysis::Shard::WHOLE)?,
    };
    let result: DesignStudy = design_merged(&grid, items)?;
    let records: Vec<serde_json::Value> = (result.records().iter())
        .map(|r| serde_json::to_value(r).expect("a row serializes"))
        .collect();
    common::commit_table(out, DESIGN_COLUMNS, &records)?;
    if let Some((_, format)) = figure {
        let bytes = pareto(&result, format)?;
        common::commit(fig_out, |w| std::io::Write::write_all(w, &bytes))?;
    }
    let report = Report {
        version: common::VERSION,
        command: "design",
        grid: &grid,
        designs,
        front: result.front.iter().map(|&i| &result.rows[i]).collect(),
        rows: &result.rows,
        output: a.output.as_ref().map(ToString::to_string),
        threads,
        wall_time: clock.elapsed().as_secs_f64(),
    };
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&human(&report));
        Ok(())
    }
}

/// The Pareto figure of a study.
fn pareto(r: &DesignStudy, format: hfm_plot::Format) -> Result<Vec<u8>> {
    let designs: Vec<DesignPoint> = (r.rows.iter().zip(&r.pareto))
        .map(|(row, &front)| DesignPoint {
            coverage: row.figures.coverage,
            spread: row.figures.spread,
            links: row.design.links,
            front,
            label: format!(" #{} {}", row.design.index, row.design.profile.name()),
        })
        .collect();
    let caption = format!(
        "{} designs; coverage from the start at 0 deg, torques within each design's limit; \
         closed loop, 5 % parameter error, 2 % noise",
        r.rows.len()
    );
    Ok(hfm_plot::render(
        &ParetoView { designs: &designs },
        format,
        &hfm_plot::Options::with_caption(caption),
    )?)
}

fn human(r: &Report) -> String {
    let mut s = format!(
        "hfm design: {} designs in {:.1} s on {} threads; the Pareto front of coverage \
         (one start, more is better) against the closed loop's largest spread (less is \
         better), {} designs:\n",
        r.designs,
        r.wall_time,
        r.threads,
        r.front.len()
    );
    s.push_str("  #  links  length m  mass kg  profile    damping    limit N m  coverage  spread mm  window deg\n");
    for row in &r.front {
        let (d, f) = (&row.design, &row.figures);
        s.push_str(&format!(
            "{:>3}  {:>5}  {:>8.4}  {:>7.4}  {:<9}  {:>9.2e}  {:>9.3}  {:>7.2} %  {:>9.3}  {:>10.1}\n",
            d.index,
            d.links,
            d.total_length,
            d.total_mass,
            d.profile.name(),
            d.damping,
            d.torque_limit,
            100.0 * f.coverage,
            1e3 * f.spread,
            f.window_deg
        ));
    }
    if let Some(o) = &r.output {
        s.push_str(&format!("every design: {o}\n"));
    }
    s
}
