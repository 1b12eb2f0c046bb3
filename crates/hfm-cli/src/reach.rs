//! `hfm reach`: the constant torque whose first-cycle path passes through a
//! target (paper Sec. IV).

use crate::args::{list, num, parse_list, ChainArgs, List, SolverArgs};
use crate::common::{self, ModelJson, StartJson, STARTS_HELP};
use crate::exit::{Infeasible, UsageError};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::analysis::verify::{choose, verify, Verification, VERIFY_WARN};
use hfm_core::analysis::{
    reach, trace, CyclePath, Nearest, ReachOptions, ReachResult, Solution, TraceOptions,
};
use hfm_core::Method;
use hfm_io::{format_f64, OutputTarget};
use serde::Serialize;
use std::io::{self, Write};
use std::time::Instant;

/// The paper's simulated torque range, N m.
pub use hfm_core::control::spec::DEFAULT_REACH_RANGE as DEFAULT_RANGE;

/// Which solution to pick when several torques reach the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Prefer {
    /// The earliest arrival
    Earliest,
    /// The smallest |torque|
    LeastTorque,
}

/// Find the constant torque whose first-cycle path passes through a target
/// point.
///
/// Every start (from rest) and both torque signs in the range are searched;
/// every solution is listed and one is chosen by --prefer.
///
/// For each start and sign the radius at which a path first reaches the
/// target's polar angle is bracketed on a grid of torques and solved to
/// --tolerance. A target that no torque reaches exits with code 3 and names
/// why and the nearest point found.
impl From<Prefer> for hfm_core::analysis::verify::Prefer {
    fn from(p: Prefer) -> Self {
        match p {
            Prefer::Earliest => Self::Earliest,
            Prefer::LeastTorque => Self::LeastTorque,
        }
    }
}

#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Arrival angles are the polar angle swept since the start, in \
    deg, signed like the torque. --verify traces the chosen torque again with \
    rtol = atol = 1e-12, samples 2e-6 m apart, and dop853 (or --method) and reports \
    the smallest distance from the target to that path; above 1e-4 m it warns. \
    The scenario file gives the chain, the start and the solver (and [run] \
    max_duration); its [input] and other [run] keys are not used.\n\
    Examples: hfm reach --target 0.05,-0.1; hfm reach --target -0.1,-0.05 --starts 0,180 \
    --prefer least-torque --verify --json.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 the target is not reachable."
)]
pub struct ReachArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    /// The target, m: x,y in the plane of the chain (the motor axis at the
    /// origin, the chain at theta = 0 along -y)
    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          required = true, help_heading = "Target")]
    pub target: List,

    #[arg(long, value_name = "DEG[,DEG..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["theta0", "omega0"], help_heading = "Target",
          help = format!("{STARTS_HELP} [default: 0, or the single start of --theta0/--omega0 \
                          or the scenario file's [start]]"))]
    pub starts: Option<List>,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Target",
          help = format!("Torques tried, N m, both signs allowed [default: {},{}]",
                         num(DEFAULT_RANGE.0), num(DEFAULT_RANGE.1)))]
    pub torque_range: Option<List>,

    /// Which solution to choose when several reach the target
    #[arg(
        long,
        value_enum,
        value_name = "WHICH",
        default_value = "earliest",
        help_heading = "Target"
    )]
    pub prefer: Prefer,

    #[arg(long, value_name = "N", help_heading = "Accuracy",
          help = format!("Torques per sign in the bracketing grid [default: {}]",
                         ReachOptions::default().grid))]
    pub bracket_count: Option<usize>,

    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = "Accuracy",
          help = format!("Radial tolerance of a solution, m [default: {}]",
                         num(ReachOptions::default().tolerance)))]
    pub tolerance: Option<f64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Accuracy",
          help = format!("Give up a first cycle after this simulated time, s [default: {}]",
                         num(common::ANALYSIS_MAX_DURATION)))]
    pub max_duration: Option<f64>,

    /// Re-simulate the chosen torque independently (see below) and report
    /// the miss distance
    #[arg(long, help_heading = "Accuracy")]
    pub verify: bool,

    /// Write the chosen torque's first-cycle path as CSV (t, x, y, r, phi)
    /// to this file; `-` is stdout
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Print the result as one JSON document on stdout (else a summary on
    /// stderr); also when the target is unreachable
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,
}

#[derive(Debug, Clone, Serialize)]
struct SolutionJson {
    start: usize,
    torque: f64,
    time: f64,
    phi: f64,
    phi_deg: f64,
    radial_miss: f64,
}

impl From<&Solution> for SolutionJson {
    fn from(s: &Solution) -> Self {
        Self {
            start: s.start,
            torque: s.torque,
            time: s.time,
            phi: s.phi,
            phi_deg: s.phi.to_degrees(),
            radial_miss: s.distance,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
struct NearestJson {
    start: usize,
    /// `null`: a point of the rim of the ideal workspace.
    torque: Option<f64>,
    point: [f64; 2],
    distance: f64,
}

#[derive(Debug, Clone, Serialize)]
struct UnreachableJson {
    reason: String,
    nearest: Option<NearestJson>,
}

#[derive(Debug, Clone, Serialize)]
struct TargetJson {
    x: f64,
    y: f64,
    r: f64,
    /// Polar angle from -y, counter-clockwise, in [0, 360).
    angle_deg: f64,
}

#[derive(Debug, Clone, Serialize)]
struct Parameters {
    #[serde(flatten)]
    model: ModelJson,
    starts: Vec<StartJson>,
    torque_range: [f64; 2],
    prefer: &'static str,
    bracket_count: usize,
    tolerance: f64,
    max_duration: f64,
}

#[derive(Debug, Clone, Serialize)]
struct Report {
    version: &'static str,
    command: &'static str,
    target: TargetJson,
    reachable: bool,
    solutions: Vec<SolutionJson>,
    /// Index into `solutions`.
    chosen_index: Option<usize>,
    chosen: Option<SolutionJson>,
    verify: Option<Verification>,
    unreachable: Option<UnreachableJson>,
    parameters: Parameters,
    output: Option<String>,
    wall_time: f64,
}

/// Run the subcommand.
pub fn run(a: &ReachArgs) -> Result<()> {
    let setup = common::setup(&a.chain, &a.solver)?;
    let starts = common::resolve_starts(&setup, a.starts.as_ref(), &[0.0])?;
    let (x, y) = common::pair(&a.target, "--target", "X,Y")?;
    if !(x.is_finite() && y.is_finite()) {
        return Err(UsageError(format!(
            "--target {}: the coordinates must be finite (m)",
            list(&a.target.0)
        ))
        .into());
    }
    let (lo, hi) = match &a.torque_range {
        Some(r) => common::pair(r, "--torque-range", "LO,HI")?,
        None => DEFAULT_RANGE,
    };
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(UsageError(format!(
            "--torque-range {},{}: needs finite LO < HI (N m)",
            num(lo),
            num(hi)
        ))
        .into());
    }
    let defaults = ReachOptions::default();
    let opts = ReachOptions {
        torque_range: (lo, hi),
        grid: a.bracket_count.unwrap_or(defaults.grid),
        tolerance: common::positive(
            a.tolerance.unwrap_or(defaults.tolerance),
            "--tolerance",
            "m",
        )?,
        solver: setup.scenario.solver,
        max_duration: common::max_duration(&setup, a.max_duration)?,
    };
    if opts.grid < 2 {
        return Err(
            UsageError(format!("--bracket-count {}: must be at least 2", opts.grid)).into(),
        );
    }
    common::check_outputs(a.json, &[("--output", a.output.as_ref())])?;
    let out = common::open(a.output.as_ref())?;
    let chain = &setup.chain;
    let target = [x, y];

    let clock = Instant::now();
    let pb = common::spinner(&format!(
        "searching torques in [{}, {}] N m for ({}, {}) m",
        num(lo),
        num(hi),
        num(x),
        num(y)
    ));
    let states: Vec<_> = starts.iter().map(|s| s.state.clone()).collect();
    let result = reach(chain, &states, target, &opts);
    pb.finish_and_clear();
    let result = result.context("searching the torque")?;

    let (solutions, unreachable) = match result {
        ReachResult::Reached(s) => (s, None),
        ReachResult::Unreachable { reason, nearest } => (Vec::new(), Some((reason, nearest))),
    };
    let chosen_index = (!solutions.is_empty()).then(|| choose(&solutions, a.prefer.into()));
    let chosen = chosen_index.map(|i| &solutions[i]);

    let mut verify_json = None;
    if let (Some(c), true) = (chosen, a.verify) {
        let method = a.solver.method.map_or(Method::Dop853, Into::into);
        let pb = common::spinner("verifying the chosen torque");
        let v = verify(
            chain,
            &starts[c.start].state,
            c.torque,
            target,
            (method, &setup.scenario.solver, opts.max_duration),
        );
        pb.finish_and_clear();
        verify_json = Some(v.context("re-simulating the chosen torque for --verify")?);
    }
    let mut written = None;
    match chosen {
        Some(c) => {
            if out.is_some() {
                let popts = TraceOptions {
                    solver: setup.scenario.solver,
                    max_duration: opts.max_duration,
                    ..TraceOptions::default()
                };
                let path = trace(chain, &starts[c.start].state, c.torque, &popts)
                    .context("tracing the chosen path for --output")?;
                common::commit(out, |w| write_path(w, &path))?;
                written = a.output.as_ref().map(ToString::to_string);
            }
        }
        // Unreachable: the output is left as it was.
        None => drop(out),
    }
    let wall = clock.elapsed().as_secs_f64();

    let (r_t, ang) = (x.hypot(y), x.atan2(-y).rem_euclid(std::f64::consts::TAU));
    let report = Report {
        version: common::VERSION,
        command: "reach",
        target: TargetJson {
            x,
            y,
            r: r_t,
            angle_deg: ang.to_degrees(),
        },
        reachable: unreachable.is_none(),
        solutions: solutions.iter().map(SolutionJson::from).collect(),
        chosen_index,
        chosen: chosen.map(SolutionJson::from),
        verify: verify_json,
        unreachable: unreachable.as_ref().map(|(reason, n)| UnreachableJson {
            reason: reason.clone(),
            nearest: n.as_ref().map(nearest_json),
        }),
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            starts: starts
                .iter()
                .enumerate()
                .map(|(i, s)| s.to_json(i))
                .collect(),
            torque_range: [lo, hi],
            prefer: hfm_core::analysis::verify::Prefer::from(a.prefer).name(),
            bracket_count: opts.grid,
            tolerance: opts.tolerance,
            max_duration: opts.max_duration,
        },
        output: written,
        wall_time: wall,
    };

    if let Some(v) = &report.verify {
        if !v.ok {
            common::eprint(&format!(
                "warning: --verify: the independent re-simulation misses the target by {:.3e} m \
                 (more than {:e} m)\n",
                v.miss, VERIFY_WARN
            ));
        }
    }
    if a.json {
        common::print_json(&report)?;
    } else if report.reachable {
        common::eprint(&human(&report));
    }
    match unreachable {
        None => Ok(()),
        Some((reason, nearest)) => Err(Infeasible(common::unreachable_message(
            target,
            &reason,
            nearest.as_ref(),
        ))
        .into()),
    }
}

fn nearest_json(n: &Nearest) -> NearestJson {
    NearestJson {
        start: n.start,
        torque: (n.torque != 0.0).then_some(n.torque),
        point: n.point,
        distance: n.distance,
    }
}

fn write_path(w: &mut impl Write, p: &CyclePath) -> io::Result<()> {
    w.write_all(b"t,x,y,r,phi\n")?;
    for i in 0..p.len() {
        writeln!(
            w,
            "{},{},{},{},{}",
            format_f64(p.t[i]),
            format_f64(p.x[i]),
            format_f64(p.y[i]),
            format_f64(p.r(i)),
            format_f64(p.phi[i])
        )?;
    }
    Ok(())
}

fn human(r: &Report) -> String {
    let t = &r.target;
    let mut out = format!(
        "target ({}, {}) m: r = {:.5} m at {:.2} deg; {} solution(s) in {:.2} s\n",
        num(t.x),
        num(t.y),
        t.r,
        t.angle_deg,
        r.solutions.len(),
        r.wall_time
    );
    out.push_str(&format!(
        "  {:>1} {:>5} {:>14} {:>10} {:>10} {:>11}\n",
        "", "start", "torque N m", "time s", "phi deg", "miss m"
    ));
    for (i, s) in r.solutions.iter().enumerate() {
        out.push_str(&format!(
            "  {:>1} {:>5} {:>14.8} {:>10.5} {:>10.3} {:>11.3e}\n",
            if Some(i) == r.chosen_index { "*" } else { "" },
            s.start,
            s.torque,
            s.time,
            s.phi_deg,
            s.radial_miss
        ));
    }
    out.push_str(&format!("  * chosen ({})\n", r.parameters.prefer));
    if let Some(v) = &r.verify {
        out.push_str(&format!(
            "verified ({}, rtol = atol = {:e}, samples {:e} m apart): miss {:.3e} m at t = {:.5} s\n",
            v.method, v.rtol, v.max_spacing, v.miss, v.closest_t
        ));
    }
    if let Some(o) = &r.output {
        out.push_str(&format!("chosen path written to {o}\n"));
    }
    out
}
