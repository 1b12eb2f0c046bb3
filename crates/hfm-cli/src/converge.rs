//! `hfm converge`: the rope limit (paper Sec. VI). One rope split into N equal
//! links, the TCP path against the finest split; optionally the paper's
//! "3-link model fitted to a rope".

use crate::args::{num, SolverArgs};
use crate::common;
use crate::exit::UsageError;
use anyhow::{Context, Result};
use clap::Args;
use hfm_core::analysis::converge::{converge, ConvergenceRow, Rope};
pub use hfm_core::analysis::converge::{
    DEFAULT_DURATION, DEFAULT_INTERVAL, DEFAULT_SPLITS, DEFAULT_TOL, DEFAULT_TORQUE,
};
use hfm_core::analysis::rope_fit::{
    three_link_fit, ThreeLinkFit, ThreeLinkSpec, DEFAULT_NOISE, DEFAULT_RECORDING_LINKS,
};
use hfm_core::{Scenario, Tolerances};
use serde::Serialize;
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

#[derive(Debug, Clone, Serialize)]
struct RopeJson {
    length: f64,
    mass: f64,
    bending_damping: f64,
    base_damping: f64,
}

#[derive(Debug, Clone, Serialize)]
struct Parameters {
    rope: RopeJson,
    splits: Vec<usize>,
    finest: usize,
    torque: f64,
    duration: f64,
    sample_interval: f64,
    solver: hfm_io::scenario::SolverSection,
}

#[derive(Debug, Clone, Serialize)]
struct RowJson {
    links: usize,
    /// m.
    link_length: f64,
    /// kg.
    link_mass: f64,
    /// N m s/rad (c N / L).
    inner_damping: f64,
    /// N m s/rad.
    base_damping: f64,
    /// Hausdorff distance of the TCP paths, m.
    path_distance: f64,
    /// Largest distance at equal time, m.
    max_distance: f64,
    /// Distance at the end, m.
    end_distance: f64,
    steps: u64,
}

#[derive(Debug, Clone, Serialize)]
struct Report {
    version: &'static str,
    command: &'static str,
    parameters: Parameters,
    rows: Vec<RowJson>,
    three_link_fit: Option<ThreeLinkFit>,
    wall_time: f64,
}

fn finite_nonneg(v: f64, flag: &str, unit: &str) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(UsageError(format!(
            "{flag} {v}: must be non-negative and finite ({unit})"
        ))
        .into())
    }
}

/// Run the subcommand.
pub fn run(a: &ConvergeArgs) -> Result<()> {
    let d = dflt_rope();
    let rope = Rope {
        length: common::positive(a.rope_length.unwrap_or(d.length), "--rope-length", "m")?,
        mass: common::positive(a.rope_mass.unwrap_or(d.mass), "--rope-mass", "kg")?,
        bending_damping: finite_nonneg(
            a.bending_damping.unwrap_or(d.bending_damping),
            "--bending-damping",
            "N m^2 s/rad",
        )?,
        base_damping: finite_nonneg(
            a.base_damping.unwrap_or(d.base_damping),
            "--base-damping",
            "N m s/rad",
        )?,
    };
    let mut splits = a
        .splits
        .clone()
        .map_or_else(|| DEFAULT_SPLITS.to_vec(), |s| s.0);
    splits.sort_unstable();
    splits.dedup();
    if splits.len() < 2 {
        return Err(UsageError(format!(
            "--splits {}: give at least two different numbers of links",
            splits_str(&splits)
        ))
        .into());
    }
    let finest = *splits.last().expect("two splits");
    let torque = a.torque.unwrap_or(DEFAULT_TORQUE);
    if !torque.is_finite() {
        return Err(UsageError(format!("--torque {torque}: must be finite (N m)")).into());
    }
    let duration = common::positive(a.duration.unwrap_or(DEFAULT_DURATION), "--duration", "s")?;
    let dt = common::positive(
        a.sample_interval.unwrap_or(DEFAULT_INTERVAL),
        "--sample-interval",
        "s",
    )?;
    let mut s = Scenario::default();
    s.solver.tol = Tolerances {
        rtol: DEFAULT_TOL,
        atol: DEFAULT_TOL,
        ..s.solver.tol
    };
    a.solver.apply(&mut s);
    let solver = s.solver;
    solver.validate().context("invalid solver options")?;
    let rec_links = a.recording_links.unwrap_or(DEFAULT_RECORDING_LINKS);
    if rec_links == 0 {
        return Err(UsageError("--recording-links 0: needs at least one link".into()).into());
    }
    let noise = finite_nonneg(a.noise.unwrap_or(DEFAULT_NOISE), "--noise", "m")?;
    let seed = a.seed.unwrap_or(0);
    // Every split must be a valid chain (e.g. a zero bending damping is fine,
    // a zero length is not) before any work.
    rope.chain(finest).context("invalid rope")?;

    let clock = Instant::now();
    let pb = common::spinner(&format!(
        "splitting the rope into {} links",
        splits_str(&splits)
    ));
    let rows = converge(&rope, &splits, torque, duration, dt, &solver);
    pb.finish_and_clear();
    let rows = rows.context("simulating the splits")?;

    let three = if a.fit_three_links {
        let pb = common::spinner(&format!(
            "recording the {rec_links}-link split and fitting a 3-link model"
        ));
        let spec = ThreeLinkSpec {
            links: rec_links,
            torque,
            duration,
            noise,
            seed,
            per_joint: a.per_joint,
            solver,
        };
        let r = three_link_fit(&rope, &spec);
        pb.finish_and_clear();
        Some(r.with_context(|| format!("the 3-link fit to the {rec_links}-link recording"))?)
    } else {
        None
    };
    let wall = clock.elapsed().as_secs_f64();

    let report = Report {
        version: common::VERSION,
        command: "converge",
        parameters: Parameters {
            rope: RopeJson {
                length: rope.length,
                mass: rope.mass,
                bending_damping: rope.bending_damping,
                base_damping: rope.base_damping,
            },
            splits: splits.clone(),
            finest,
            torque,
            duration,
            sample_interval: dt,
            solver: hfm_io::ScenarioFile::from_scenario(&s).solver,
        },
        rows: rows.iter().map(|r| row_json(&rope, r)).collect(),
        three_link_fit: three,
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

fn row_json(rope: &Rope, r: &ConvergenceRow) -> RowJson {
    RowJson {
        links: r.links,
        link_length: rope.length / r.links as f64,
        link_mass: rope.mass / r.links as f64,
        inner_damping: r.inner_damping,
        base_damping: rope.base_damping,
        path_distance: r.path_distance,
        max_distance: r.max_distance,
        end_distance: r.end_distance,
        steps: r.steps,
    }
}

fn human(r: &Report) -> String {
    let p = &r.parameters;
    let mut out = format!(
        "rope {} m, {} kg, bending dissipation {} N m^2 s/rad, base joint {} N m s/rad; \
         {} N m for {} s from rest, sampled every {} s; reference: N = {} ({:.2} s)\n",
        num(p.rope.length),
        num(p.rope.mass),
        common::short(p.rope.bending_damping),
        num(p.rope.base_damping),
        num(p.torque),
        num(p.duration),
        num(p.sample_interval),
        p.finest,
        r.wall_time
    );
    out.push_str(&format!(
        "{:>5} {:>12} {:>14} {:>13} {:>12} {:>7}\n",
        "N", "path dist m", "equal-time m", "at end m", "inner b", "steps"
    ));
    for row in &r.rows {
        out.push_str(&format!(
            "{:>5} {:>12.3e} {:>14.3e} {:>13.3e} {:>12.3e} {:>7}\n",
            row.links,
            row.path_distance,
            row.max_distance,
            row.end_distance,
            row.inner_damping,
            row.steps
        ));
    }
    if let Some(t) = &r.three_link_fit {
        out.push_str(&format!(
            "3-link model fitted to the {}-link rope ({} samples at {} Hz, noise {} m, seed {}):\n\
             \x20 start values b = [{}] N m s/rad: RMS {:.3} mm\n",
            t.recording.links,
            t.recording.samples,
            num(t.recording.rate),
            num(t.recording.noise),
            t.recording.seed,
            t.start_damping
                .iter()
                .map(|&b| common::short(b))
                .collect::<Vec<_>>()
                .join(", "),
            1e3 * t.start_rms
        ));
        if let Some(best) = t.scan.iter().min_by(|a, b| a.rms.total_cmp(&b.rms)) {
            out.push_str(&format!(
                "  scan of a common damping, {}..{} x the start values: lowest RMS {:.3} mm at \
                 [{}] N m s/rad\n",
                num(t.scan[0].scale),
                num(t.scan[t.scan.len() - 1].scale),
                1e3 * best.rms,
                best.damping
                    .iter()
                    .map(|&b| common::short(b))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        let fits = std::iter::once(("common", &t.common))
            .chain(t.per_joint.iter().map(|f| ("per joint", f)));
        for (what, f) in fits {
            let est = f
                .estimates
                .iter()
                .map(|e| {
                    format!(
                        "{} = {} +- {:.2e} {}",
                        e.name,
                        common::short(e.value),
                        e.std_error,
                        e.unit
                    )
                })
                .collect::<Vec<_>>()
                .join(", ");
            out.push_str(&format!(
                "  {what}: {est}; RMS {:.3} mm ({:.1} x the noise), autocorrelation {:.2}, {} \
                 iterations{}\n",
                1e3 * f.rms,
                f.rms_over_noise,
                f.autocorrelation,
                f.iterations,
                if f.converged { "" } else { ", NOT converged" }
            ));
        }
    }
    out
}
