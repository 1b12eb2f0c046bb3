//! `hfm sweep`: a family of constant-torque first-cycle paths (paper Fig. 3,
//! 6), their smallest radii and where adjacent paths cross.

use crate::args::{list, num, parse_list, ChainArgs, List, SolverArgs};
use crate::common::{self, ModelJson, Start, StartJson, STARTS_HELP};
use crate::exit::UsageError;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::analysis::{
    crossings, non_intersecting_window, summarize, trace, Member, Spacing, TorqueSet, TraceOptions,
};
use hfm_io::OutputTarget;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// The paper's experimental torques, N m.
pub const DEFAULT_RANGE: (f64, f64) = (0.02, 0.09);
/// Torques of the default range.
pub const DEFAULT_COUNT: usize = 8;

/// Spacing of `--torque-range`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SpacingArg {
    /// Evenly spaced torques
    Lin,
    /// Evenly spaced in log |torque| (the range must lie on one side of 0)
    Log,
}

impl From<SpacingArg> for Spacing {
    fn from(s: SpacingArg) -> Self {
        match s {
            SpacingArg::Lin => Spacing::Lin,
            SpacingArg::Log => Spacing::Log,
        }
    }
}

/// Trace a family of constant-torque first-cycle paths: cycle times, smallest
/// radii and where adjacent paths cross.
///
/// Each path starts from rest and runs to the end of its first cycle (the
/// TCP's polar angle has advanced by 2 pi in the direction of the torque).
/// Reported: each path's cycle time and smallest radius, and where adjacent
/// paths (by |torque|, per start and torque sign) first cross.
///
/// The non-intersecting window is [0, w]: the polar angles over which no
/// adjacent pair crosses (the paper's "effective workspace", 0..180 deg).
/// Radii are compared at equal polar angle, with a noise threshold of 1e-3 of
/// the chain's reach. Units are SI (m, s, N m, rad), except where a flag or
/// a field says deg.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The CSV (only with --output) is long-format: one row per \
    sample, columns torque (N m), start (index into the starts of the JSON), t (s), \
    x, y, r (m, TCP), phi (rad, TCP polar angle swept since the start). The scenario \
    file gives the chain, the start and the solver (and [run] max_duration); its \
    [input] and other [run] keys are not used.\n\
    Examples: hfm sweep --json -o paths.csv; hfm sweep --torque-range -0.3,0.3 --count 12; \
    hfm sweep --torques 0.02,0.05 --starts 0,90.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 infeasible."
)]
pub struct SweepArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    /// Explicit torques, N m, comma-separated (positive: counter-clockwise);
    /// instead of --torque-range
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["torque_range", "count", "spacing"], help_heading = "Torques")]
    pub torques: Option<List>,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Torques",
          help = format!("Torque range, N m, both ends included [default: {},{}, the paper's \
                          experiments]", num(DEFAULT_RANGE.0), num(DEFAULT_RANGE.1)))]
    pub torque_range: Option<List>,

    #[arg(long, value_name = "K", help_heading = "Torques",
          help = format!("Number of torques in the range [default: {DEFAULT_COUNT}]"))]
    pub count: Option<usize>,

    /// Spacing of the torques in the range [default: lin]
    #[arg(long, value_enum, value_name = "SPACING", help_heading = "Torques")]
    pub spacing: Option<SpacingArg>,

    #[arg(long, value_name = "DEG[,DEG..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["theta0", "omega0"], help_heading = "Run",
          help = format!("{STARTS_HELP} [default: 0, or the single start of --theta0/--omega0 \
                          or the scenario file's [start]]"))]
    pub starts: Option<List>,

    /// Trace each path for this long, s, instead of to the end of its first
    /// cycle
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        conflicts_with = "max_duration",
        help_heading = "Run"
    )]
    pub duration: Option<f64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Run",
          help = format!("Give up a first cycle after this simulated time, s [default: {}]",
                         num(common::ANALYSIS_MAX_DURATION)))]
    pub max_duration: Option<f64>,

    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = "Run",
          help = format!("Largest distance between consecutive samples of a path, m \
                          [default: {}]", num(TraceOptions::default().max_spacing)))]
    pub max_spacing: Option<f64>,

    /// Write the paths as CSV to this file (replaced only when the sweep
    /// succeeds); `-` is stdout. Without it no CSV is written
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Print the summary as one JSON document on stdout (else a table on
    /// stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,
}

/// How the torques were chosen, for the JSON.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum TorquesJson {
    List,
    Range {
        lo: f64,
        hi: f64,
        count: usize,
        spacing: &'static str,
    },
}

#[derive(Debug, Clone, Serialize)]
struct Parameters {
    #[serde(flatten)]
    model: ModelJson,
    torque_set: TorquesJson,
    torques: Vec<f64>,
    starts: Vec<StartJson>,
    /// `null`: to the end of the first cycle.
    duration: Option<f64>,
    max_duration: f64,
    max_spacing: f64,
    crossing_noise: f64,
}

#[derive(Debug, Clone, Serialize)]
struct MinRadiusJson {
    r: f64,
    t: f64,
    phi: f64,
    phi_deg: f64,
    x: f64,
    y: f64,
}

#[derive(Debug, Clone, Serialize)]
struct PathJson {
    torque: f64,
    start: usize,
    cycle_time: f64,
    completed: bool,
    samples: usize,
    min_radius: MinRadiusJson,
}

#[derive(Debug, Clone, Serialize)]
struct CrossingJson {
    start: usize,
    torques: [f64; 2],
    phi: Option<f64>,
    phi_deg: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
struct WindowJson {
    from_deg: f64,
    to_deg: f64,
    to_rad: f64,
    /// Whether a crossing limits the window (else it is the whole turn).
    limited_by_crossing: bool,
    pairs: usize,
}

#[derive(Debug, Clone, Serialize)]
struct Report {
    version: &'static str,
    command: &'static str,
    parameters: Parameters,
    paths: Vec<PathJson>,
    crossings: Vec<CrossingJson>,
    non_intersecting_window: WindowJson,
    output: Option<String>,
    wall_time: f64,
}

/// The torques of the flags, and how they were chosen.
fn torques_of(a: &SweepArgs) -> Result<(Vec<f64>, TorquesJson)> {
    if let Some(List(v)) = &a.torques {
        let t = TorqueSet::List(v.clone())
            .torques()
            .with_context(|| format!("--torques {}", list(v)))?;
        return Ok((t, TorquesJson::List));
    }
    let (lo, hi) = match &a.torque_range {
        Some(r) => common::pair(r, "--torque-range", "LO,HI")?,
        None => DEFAULT_RANGE,
    };
    let count = a.count.unwrap_or(DEFAULT_COUNT);
    let spacing = a.spacing.unwrap_or(SpacingArg::Lin);
    let name = match spacing {
        SpacingArg::Lin => "lin",
        SpacingArg::Log => "log",
    };
    let t = TorqueSet::Range {
        lo,
        hi,
        count,
        spacing: spacing.into(),
    }
    .torques()
    .with_context(|| {
        format!(
            "--torque-range {},{} --count {count} --spacing {name}",
            num(lo),
            num(hi)
        )
    })?;
    Ok((
        t,
        TorquesJson::Range {
            lo,
            hi,
            count,
            spacing: name,
        },
    ))
}

/// Run the subcommand.
pub fn run(a: &SweepArgs) -> Result<()> {
    let setup = common::setup(&a.chain, &a.solver)?;
    let starts = common::resolve_starts(&setup, a.starts.as_ref(), &[0.0])?;
    let (torques, torque_set) = torques_of(a)?;
    let duration = a
        .duration
        .map(|d| common::positive(d, "--duration", "s"))
        .transpose()?;
    let max_duration = common::max_duration(&setup, a.max_duration)?;
    let max_spacing = common::positive(
        a.max_spacing.unwrap_or(TraceOptions::default().max_spacing),
        "--max-spacing",
        "m",
    )?;
    if duration.is_none() {
        if let Some(t) = torques.iter().find(|t| **t == 0.0) {
            return Err(UsageError(format!(
                "torque {} N m in the sweep cannot end a first cycle (its sign gives the \
                 direction): leave it out (e.g. an even --count for a range symmetric about 0) \
                 or give --duration",
                num(*t)
            ))
            .into());
        }
    }
    common::check_outputs(a.json, &[("--output", a.output.as_ref())])?;
    let opts = TraceOptions {
        solver: setup.scenario.solver,
        duration,
        max_duration,
        max_spacing,
    };
    let chain = &setup.chain;
    let noise = 1e-3 * chain.reach();
    let out = common::open(a.output.as_ref())?;

    let clock = Instant::now();
    let jobs: Vec<(usize, f64)> = (0..starts.len())
        .flat_map(|s| torques.iter().map(move |&t| (s, t)))
        .collect();
    let pb = common::progress_bar(jobs.len() as u64, "tracing paths");
    let traced: Vec<Member> = jobs
        .par_iter()
        .map(|&(s, t)| {
            let path = trace(chain, &starts[s].state, t, &opts)
                .with_context(|| format!("tracing the path of {} N m from start {s}", num(t)))?;
            pb.inc(1);
            Ok(Member { start: s, path })
        })
        .collect::<Result<_>>()?;
    pb.finish_and_clear();
    let cross = crossings(&traced, noise);
    let window = non_intersecting_window(&cross);
    let wall = clock.elapsed().as_secs_f64();

    common::commit(out, |w| hfm_io::tables::sweep::write_sweep(w, &traced))?;

    let incomplete = traced.iter().filter(|m| !m.path.completed).count();
    if incomplete > 0 {
        common::eprint(&format!(
            "warning: {incomplete} of {} paths did not complete their first cycle within \
             --max-duration {} s\n",
            traced.len(),
            num(max_duration)
        ));
    }

    let paths: Vec<PathJson> = summarize(&traced)
        .into_iter()
        .zip(&traced)
        .map(|(s, m)| PathJson {
            torque: s.torque,
            start: s.start,
            cycle_time: s.cycle_time,
            completed: s.completed,
            samples: m.path.len(),
            min_radius: MinRadiusJson {
                r: s.min_radius.r,
                t: s.min_radius.t,
                phi: s.min_radius.phi,
                phi_deg: s.min_radius.phi.to_degrees(),
                x: s.min_radius.x,
                y: s.min_radius.y,
            },
        })
        .collect();
    let report = Report {
        version: common::VERSION,
        command: "sweep",
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            torque_set,
            torques,
            starts: starts
                .iter()
                .enumerate()
                .map(|(i, s)| s.to_json(i))
                .collect(),
            duration,
            max_duration,
            max_spacing,
            crossing_noise: noise,
        },
        paths,
        crossings: cross
            .iter()
            .map(|c| CrossingJson {
                start: c.start,
                torques: c.torques,
                phi: c.phi,
                phi_deg: c.phi.map(f64::to_degrees),
            })
            .collect(),
        non_intersecting_window: WindowJson {
            from_deg: 0.0,
            to_deg: window.to_degrees(),
            to_rad: window,
            limited_by_crossing: cross.iter().any(|c| c.phi.is_some()),
            pairs: cross.len(),
        },
        output: a.output.as_ref().map(ToString::to_string),
        wall_time: wall,
    };
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&human(&report, &starts));
        Ok(())
    }
}

fn human(r: &Report, starts: &[Start]) -> String {
    let p = &r.parameters;
    let until = match p.duration {
        Some(d) => format!("for {} s", num(d)),
        None => "to the end of the first cycle".into(),
    };
    let mut out = format!(
        "swept {} torques x {} start(s) {until} in {:.2} s\n",
        p.torques.len(),
        starts.len(),
        r.wall_time
    );
    for (i, s) in starts.iter().enumerate() {
        out.push_str(&format!("  start {i}: {}\n", s.label()));
    }
    out.push_str(&format!(
        "{:>12} {:>5} {:>10} {:>5} {:>9} {:>9} {:>9}\n",
        "torque N m", "start", "cycle s", "done", "r_min m", "at t s", "at deg"
    ));
    for q in &r.paths {
        out.push_str(&format!(
            "{:>12} {:>5} {:>10.4} {:>5} {:>9.5} {:>9.4} {:>9.1}\n",
            common::short(q.torque),
            q.start,
            q.cycle_time,
            if q.completed { "yes" } else { "NO" },
            q.min_radius.r,
            q.min_radius.t,
            q.min_radius.phi_deg
        ));
    }
    if !r.crossings.is_empty() {
        out.push_str(&format!(
            "first crossings of adjacent paths (noise {:.2} mm):\n",
            1e3 * p.crossing_noise
        ));
        for c in &r.crossings {
            let at = c
                .phi_deg
                .map_or_else(|| "none in the cycle".into(), |d| format!("{d:.1} deg"));
            out.push_str(&format!(
                "  start {}: {} / {} N m: {at}\n",
                c.start,
                common::short(c.torques[0]),
                common::short(c.torques[1])
            ));
        }
    }
    let w = &r.non_intersecting_window;
    out.push_str(&format!(
        "non-intersecting window: 0..{:.1} deg{}\n",
        w.to_deg,
        if w.limited_by_crossing {
            ""
        } else if w.pairs == 0 {
            " (no adjacent pairs: fewer than two torques of one sign per start)"
        } else {
            " (no adjacent pair crosses)"
        }
    ));
    if let Some(o) = &r.output {
        out.push_str(&format!("paths written to {o}\n"));
    }
    out
}
