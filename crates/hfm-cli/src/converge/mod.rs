//! `hfm converge`: the rope limit (paper Sec. VI). One rope split into N equal
//! links, the TCP path against the finest split; optionally the paper's
//! "3-link model fitted to a rope".

use crate::args::{num, SolverArgs};
use crate::common;
use crate::exit::UsageError;
mod render;

use anyhow::{Context, Result};
use clap::Args;
use hfm_core::analysis::converge::Rope;
pub use hfm_core::analysis::converge::{
    DEFAULT_DURATION, DEFAULT_INTERVAL, DEFAULT_SPLITS, DEFAULT_TOL, DEFAULT_TORQUE,
};
use hfm_core::analysis::converge_spec::{run_converge, ConvergeSpec, ThreeLinkOptions};
use hfm_core::analysis::rope_fit::{DEFAULT_NOISE, DEFAULT_RECORDING_LINKS};
use hfm_core::Scenario;
use render::{human, Parameters, Report};
use std::time::Instant;

fn dflt_rope() -> Rope {
    Rope::default()
}

/// A list of link counts.
#[derive(Debug, Clone, PartialEq)]
pub struct Splits(pub Vec<usize>);

/// A comma-separated list of link counts, naming the bad item.
pub fn parse_splits(s: &str) -> std::result::Result<Splits, String> {
    s.split(',')
        .map(|item| {
            let item = item.trim();
            if item.is_empty() {
                return Err(format!("empty item in the list '{s}'"));
            }
            match item.parse::<usize>() {
                Ok(0) => Err("'0': a split needs at least one link".into()),
                Ok(n) => Ok(n),
                Err(_) => Err(format!("'{item}' is not a number of links")),
            }
        })
        .collect::<std::result::Result<Vec<_>, _>>()
        .map(Splits)
}

fn splits_str(v: &[usize]) -> String {
    v.iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(",")
}

/// Split one rope into N equal links and measure how its TCP path converges
/// as N grows (the rope limit, paper Sec. VI: "at the limit of N -> infinity
/// we arrive at the same physical model").
///
/// Each split is the rope of --rope-length and --rope-mass cut into N equal
/// links with point masses at their middles, started straight and at rest
/// and swung by --torque for --duration. Damping rule: the rope dissipates
/// c kappa_dot^2 per unit length (--bending-damping c); cut into joints L/N
/// apart, matching the power gives every inner joint b = c N / L, while the
/// base joint is the motor shaft and keeps the motor's damping
/// (--base-damping) for every N. Reported per split against the finest:
/// the Hausdorff distance between the TCP paths as curves, the largest
/// distance at equal time, the distance at the end, the inner damping and the
/// integrator steps. Units are SI (m, kg, s, N m, N m s/rad, N m^2 s/rad).
#[derive(Debug, Clone, Args)]
#[command(
    mut_arg("rtol", |a| a.help(format!(
        "Relative tolerance of the adaptive methods [default here: {}, which keeps N = 100 \
         within 5e-6 m of a 100 times tighter run]", num(DEFAULT_TOL)))),
    mut_arg("atol", |a| a.help(format!(
        "Absolute tolerance of the adaptive methods, rad and rad/s [default here: {}]",
        num(DEFAULT_TOL)))),
    after_help = "--fit-three-links: record the TCP of the --recording-links split over \
    --duration at 1000 Hz (from rest, torque from t = 0) with Gaussian marker noise of \
    --noise per axis (seeded by --seed), then fit a 3-link model of the same total length \
    and mass with `hfm identify`'s fit: start values from the rope's 3-link split (its \
    inner damping c 3 / L), the frame fixed to the model's and the onset at t = 0, the \
    expected noise = --noise; the fit uses the default solver (rtol 1e-9). Reported: the \
    fitted common damping (and with --per-joint one per joint), the residual RMS, its \
    ratio to the noise, the autocorrelation and the fit's warnings: a 3-link model does \
    not fit a rope to the noise, so warnings are expected (printed as `warning: ...`). \
    Beside the fit, the RMS over a log grid of the common damping (0.001..100 times the \
    start values, 4 per decade) shows the cost landscape; the fit is local, and a grid \
    point below it gives a warning.\n\
    The rope flags replace the chain flags of the other subcommands; --splits is the list \
    of link counts (not --links, which is one chain's N elsewhere).\n\
    Examples: hfm converge; hfm converge --splits 3,10,30 --torque 0.08 --json; hfm \
    converge --fit-three-links --recording-links 30 --per-joint.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input."
)]
pub struct ConvergeArgs {
    #[arg(long, value_name = "L", allow_negative_numbers = true, help_heading = "Rope",
          help = format!("Total length of the rope, m [default: {}]", num(dflt_rope().length)))]
    pub rope_length: Option<f64>,

    #[arg(long, value_name = "M", allow_negative_numbers = true, help_heading = "Rope",
          help = format!("Total mass of the rope, kg [default: {}]", num(dflt_rope().mass)))]
    pub rope_mass: Option<f64>,

    #[arg(long, value_name = "C", allow_negative_numbers = true, help_heading = "Rope",
          help = format!("Bending dissipation c, N m^2 s/rad: inner joints get c N / L \
                          [default: {}, so that the 3-link split has b = 1.5e-4 on every \
                          joint]", common::short(dflt_rope().bending_damping)))]
    pub bending_damping: Option<f64>,

    #[arg(long, value_name = "B", allow_negative_numbers = true, help_heading = "Rope",
          help = format!("Damping of the base joint (the motor shaft), N m s/rad, the same \
                          for every N [default: {}]", num(dflt_rope().base_damping)))]
    pub base_damping: Option<f64>,

    #[arg(long, value_name = "EI", allow_negative_numbers = true, help_heading = "Rope",
          help = format!("Bending stiffness EI, N m^2: inner joints get the spring EI N / L \
                          (a planar elastic rod; docs in hfm_core::analysis::converge) \
                          [default: {}, a limp rope]", num(dflt_rope().bending_stiffness)))]
    pub bending_stiffness: Option<f64>,

    #[arg(long, value_name = "N[,N..]", value_parser = parse_splits, help_heading = "Run",
          help = format!("Numbers of links to split the rope into, comma-separated; the \
                          largest is the reference [default: {}]", splits_str(DEFAULT_SPLITS)))]
    pub splits: Option<Splits>,

    #[arg(long, value_name = "T", allow_negative_numbers = true, help_heading = "Run",
          help = format!("Constant motor torque, N m (positive: counter-clockwise) \
                          [default: {}]", num(DEFAULT_TORQUE)))]
    pub torque: Option<f64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Run",
          help = format!("Simulated time from rest, s [default: {}]", num(DEFAULT_DURATION)))]
    pub duration: Option<f64>,

    #[arg(long, value_name = "DT", allow_negative_numbers = true, help_heading = "Run",
          help = format!("Sampling interval of the TCP paths compared, s [default: {}]",
                         num(DEFAULT_INTERVAL)))]
    pub sample_interval: Option<f64>,

    /// Also fit a 3-link model to a noisy recording of one split (see below)
    #[arg(long, help_heading = "Three-link fit")]
    pub fit_three_links: bool,

    #[arg(long, value_name = "N", requires = "fit_three_links", help_heading = "Three-link fit",
          help = format!("Links of the split the recording is made from \
                          [default: {DEFAULT_RECORDING_LINKS}]"))]
    pub recording_links: Option<usize>,

    #[arg(long, value_name = "M", allow_negative_numbers = true, requires = "fit_three_links",
          help_heading = "Three-link fit",
          help = format!("Marker noise of the recording per axis, m (Gaussian) [default: {}]",
                         num(DEFAULT_NOISE)))]
    pub noise: Option<f64>,

    /// Seed of the recording's noise [default: 0]
    #[arg(
        long,
        value_name = "SEED",
        requires = "fit_three_links",
        help_heading = "Three-link fit"
    )]
    pub seed: Option<u64>,

    /// Also fit one damping per joint
    #[arg(long, requires = "fit_three_links", help_heading = "Three-link fit")]
    pub per_joint: bool,

    /// Print the result as one JSON document on stdout (else a table on
    /// stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,
}

/// Flags -> spec: what the user gave over the spec's defaults.
fn spec(a: &ConvergeArgs) -> Result<(ConvergeSpec, Scenario)> {
    let d = ConvergeSpec::default();
    let rope = Rope {
        length: a.rope_length.unwrap_or(d.rope.length),
        mass: a.rope_mass.unwrap_or(d.rope.mass),
        bending_damping: a.bending_damping.unwrap_or(d.rope.bending_damping),
        base_damping: a.base_damping.unwrap_or(d.rope.base_damping),
        bending_stiffness: a.bending_stiffness.unwrap_or(d.rope.bending_stiffness),
    };
    let mut s = Scenario {
        solver: d.solver,
        ..Scenario::default()
    };
    a.solver.apply(&mut s);
    s.solver.validate().context("invalid solver options")?;
    let t = ThreeLinkOptions::default();
    let spec = ConvergeSpec {
        rope,
        splits: a.splits.clone().map_or(d.splits, |s| s.0),
        torque: a.torque.unwrap_or(d.torque),
        duration: a.duration.unwrap_or(d.duration),
        sample_interval: a.sample_interval.unwrap_or(d.sample_interval),
        solver: s.solver,
        three_link: a.fit_three_links.then(|| ThreeLinkOptions {
            recording_links: a.recording_links.unwrap_or(t.recording_links),
            noise: a.noise.unwrap_or(t.noise),
            seed: a.seed.unwrap_or(t.seed),
            per_joint: a.per_joint,
        }),
    };
    spec.validate().map_err(|e| match e {
        hfm_core::Error::InvalidOption {
            field: "splits",
            requirement,
            ..
        } => UsageError(format!(
            "--splits {}: {requirement}",
            splits_str(&spec.sorted_splits())
        ))
        .into(),
        e @ hfm_core::Error::InvalidOption { .. } => common::option_error(e),
        e => anyhow::Error::new(e).context("invalid rope"),
    })?;
    Ok((spec, s))
}

/// Run the subcommand.
pub fn run(a: &ConvergeArgs) -> Result<()> {
    let (spec, scenario) = spec(a)?;
    let clock = Instant::now();
    let pb = common::spinner(&format!(
        "splitting the rope into {} links",
        splits_str(&spec.sorted_splits())
    ));
    let fitting = std::cell::Cell::new(false);
    let result = run_converge(&spec, || {
        fitting.set(true);
        if let Some(t) = &spec.three_link {
            pb.set_message(format!(
                "recording the {}-link split and fitting a 3-link model",
                t.recording_links
            ));
        }
    });
    pb.finish_and_clear();
    let r = result.with_context(|| match &spec.three_link {
        Some(t) if fitting.get() => {
            format!("the 3-link fit to the {}-link recording", t.recording_links)
        }
        _ => "simulating the splits".into(),
    })?;
    let wall = clock.elapsed().as_secs_f64();

    let report = Report {
        version: common::VERSION,
        command: "converge",
        parameters: Parameters {
            rope: spec.rope,
            splits: r.splits,
            finest: r.finest,
            torque: spec.torque,
            duration: spec.duration,
            sample_interval: spec.sample_interval,
            solver: hfm_io::ScenarioFile::from_scenario(&scenario).solver,
        },
        rows: r.rows,
        three_link_fit: r.three_link_fit,
        wall_time: wall,
    };
    if a.json {
        common::print_json(&report)?;
    } else {
        common::eprint(&human(&report));
    }
    if let Some(t) = &report.three_link_fit {
        let fits = std::iter::once(("common damping", &t.common))
            .chain(t.per_joint.iter().map(|f| ("per-joint damping", f)));
        for (what, f) in fits {
            for w in &f.warnings {
                common::eprint(&format!("warning: 3-link fit ({what}): {w}\n"));
            }
        }
    }
    Ok(())
}
