//! `hfm paper`: the whole reproduction of the paper on the embedded defaults:
//! every figure (PNG and SVG), an animation and `report.md` with the paper's
//! claims beside the values of this run.

use crate::args::{ChainArgs, SolverArgs};
use crate::common::{self, ModelJson};
use crate::exit::UsageError;
use crate::figures::{self as fig, Ctx};
use anyhow::{Context, Result};
use clap::Args;
use hfm_core::control::Gains;
use hfm_plot::{control_figure, fit_caption, fit_figure, paths_figure, polar_figure};
use hfm_plot::{ControlView, Options, PolarSeries};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Torques of Fig. 3 (and the radii claim), N m: 0.02 to 0.09 in 8 steps.
const FIG3: (f64, f64, usize) = (0.02, 0.09, 8);
/// Torques of the Monte-Carlo bands of Fig. 6 and of Fig. 7, N m.
const BANDS: [f64; 4] = [0.02, 0.04, 0.06, 0.09];
/// The simulated torque range of Fig. 4, N m.
const COVERAGE_RANGE: (f64, f64) = (-0.3, 0.3);
/// Feed-forward and desired torque of Fig. 8, N m.
const CONTROL: (f64, f64) = (0.04, 0.06);
/// Seed of the Monte-Carlo studies.
const MC_SEED: u64 = 7;
/// Seed of the control run of Fig. 8.
const CONTROL_SEED: u64 = 3;
/// Seed of the synthetic recordings.
const FIT_SEED: u64 = 1;
/// Radii of the targets of Figs. 10 and 11, m.
const TARGETS: (f64, f64) = (0.15, 0.09);
/// Polar angles tried for the outer and the inner target, deg swept from the start at 0.
const TARGET_DEGS: ([f64; 6], [f64; 6]) = (
    [150.0, 140.0, 160.0, 130.0, 90.0, 60.0],
    [90.0, 60.0, 120.0, 45.0, 135.0, 150.0],
);
/// Torque and frames of the animation.
const ANIMATION: (f64, usize) = (0.05, 60);

/// Run the whole reproduction of the paper and write every figure, an
/// animation and report.md into one directory.
///
/// Figures (PNG and SVG): fig3_paths (constant-torque paths, 0.02..0.09 N m),
/// fig4_workspace (coverage of 1, 2 and 4 start configurations, torques in
/// [-0.3, 0.3] N m), fig6_polar_bands (open-loop Monte-Carlo bands),
/// fig7_polar_paths (both rotation directions in r-phi), fig8_control
/// (closed loop 0.04 -> 0.06 N m), fig10_snapshots_outer and
/// fig11_snapshots_inner (targets reached with the reach solver), fig_fit
/// (identification on synthetic recordings); animation.gif; report.md (the
/// paper's claims beside this run's values, the parameters, the figures).
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The chain and solver flags (and a scenario file's [chain] and \
    [solver]) apply to every computation; the starts are all links at one angle, at rest. \
    Files are drawn into DIR/.tmp-<pid> and moved into DIR when complete; DIR is created if \
    missing and reused if it exists.\n\
    Examples: hfm paper; hfm paper --out /tmp/paper --json; hfm paper --damping 1.1e-4.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input."
)]
pub struct PaperArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    /// Output directory
    #[arg(
        long,
        value_name = "DIR",
        default_value = "paper-out",
        help_heading = "Output"
    )]
    pub out: PathBuf,

    /// Monte-Carlo runs per study (the paper: 50)
    #[arg(long, value_name = "N", default_value_t = 50, help_heading = "Run")]
    pub runs: usize,

    /// Seeds of the closed-loop convergence statistics (0..N)
    #[arg(long, value_name = "N", default_value_t = 20, help_heading = "Run")]
    pub seeds: u64,

    /// Raster cells across the diameter for the coverage
    #[arg(long, value_name = "N", default_value_t = 400, help_heading = "Run")]
    pub grid: usize,

    /// Print a summary (claims, files, wall time) as one JSON document on stdout
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,
}

/// One claim of the paper beside this run's value.
#[derive(Debug, Clone, Serialize)]
struct Claim {
    claim: &'static str,
    paper: &'static str,
    hfm: String,
}

#[derive(Debug, Clone, Serialize)]
struct Parameters {
    #[serde(flatten)]
    model: ModelJson,
    fig3_torques: Vec<f64>,
    coverage_torque_range: [f64; 2],
    coverage_starts_deg: [f64; 4],
    grid: usize,
    bands_torques: Vec<f64>,
    runs: usize,
    monte_carlo_seed: u64,
    control_torque: f64,
    control_desired_torque: f64,
    control_seed: u64,
    convergence_seeds: u64,
    rate: f64,
    kp: f64,
    ki: f64,
    kd: f64,
    threshold: f64,
    watch_deg: f64,
    param_error: f64,
    noise: f64,
    fit_seed: u64,
}

#[derive(Debug, Clone, Serialize)]
struct Summary {
    version: &'static str,
    command: &'static str,
    out: String,
    claims: Vec<Claim>,
    parameters: Parameters,
    files: Vec<String>,
    warnings: Vec<String>,
    wall_time: f64,
}

/// Steps on stderr: a bar on a terminal, else one line per step.
struct Progress {
    bar: Option<ProgressBar>,
    clock: Instant,
    done: u64,
    total: u64,
}

impl Progress {
    fn new(total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let pb = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template("paper [{bar:24}] {pos}/{len} {msg}") {
                pb.set_style(style.progress_chars("=> "));
            }
            pb
        });
        Self {
            bar,
            clock: Instant::now(),
            done: 0,
            total,
        }
    }

    fn start(&self, what: &str) {
        if let Some(b) = &self.bar {
            b.set_message(what.to_owned());
        }
    }

    fn finish(&mut self, what: &str) {
        self.done += 1;
        let t = self.clock.elapsed().as_secs_f64();
        match &self.bar {
            Some(b) => {
                b.println(format!("{what} ({t:.1} s)"));
                b.inc(1);
            }
            None => common::eprint(&format!(
                "paper [{}/{}] {what} ({t:.1} s)\n",
                self.done, self.total
            )),
        }
    }

    fn clear(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Draw a figure as `name.png` and `name.svg` into `dir`.
fn both(
    dir: &Path,
    name: &str,
    files: &mut Vec<String>,
    f: impl Fn(&Path) -> Result<()>,
) -> Result<()> {
    for ext in ["png", "svg"] {
        let file = format!("{name}.{ext}");
        f(&dir.join(&file)).with_context(|| format!("drawing {file}"))?;
        files.push(file);
    }
    Ok(())
}

fn cm(v: f64) -> String {
    format!("{:.2} cm", 100.0 * v)
}

/// Run the subcommand.
pub fn run(a: &PaperArgs) -> Result<()> {
    let setup = common::setup(&a.chain, &a.solver)?;
    if a.runs < 2 {
        return Err(UsageError(format!("--runs {}: needs at least 2 runs", a.runs)).into());
    }
    if a.seeds == 0 {
        return Err(UsageError("--seeds 0: needs at least one seed".into()).into());
    }
    if !(16..=4000).contains(&a.grid) {
        return Err(UsageError(format!("--grid {}: must lie in 16..=4000", a.grid)).into());
    }
    let ctx = Ctx::of(&setup);
    let clock = Instant::now();
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the directory {}", a.out.display()))?;
    let tmp = a.out.join(format!(".tmp-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)
        .with_context(|| format!("cannot create the directory {}", tmp.display()))?;
    let result = produce(a, &setup, &ctx, &tmp, clock);
    let result = result.and_then(|(summary, files)| {
        for f in &files {
            std::fs::rename(tmp.join(f), a.out.join(f))
                .with_context(|| format!("cannot move {f} into {}", a.out.display()))?;
        }
        Ok(summary)
    });
    let _ = std::fs::remove_dir_all(&tmp);
    let summary = result?;
    if a.json {
        common::print_json(&summary)
    } else {
        common::eprint(&format!(
            "wrote {} files into {} in {:.1} s (see report.md)\n",
            summary.files.len(),
            a.out.display(),
            summary.wall_time
        ));
        Ok(())
    }
}

#[allow(clippy::too_many_lines)]
fn produce(
    a: &PaperArgs,
    setup: &common::Setup,
    ctx: &Ctx,
    dir: &Path,
    clock: Instant,
) -> Result<(Summary, Vec<String>)> {
    let mut progress = Progress::new(9);
    let mut files: Vec<String> = Vec::new();
    let mut warnings: Vec<String> = Vec::new();
    let mut claims: Vec<Claim> = Vec::new();
    let start = ctx.start(0.0);
    let cap = &ctx.caption;

    // Fig. 3: the constant-torque family and its non-intersecting window.
    progress.start("fig3: tracing the constant-torque paths");
    let torques = fig::linspace(FIG3.0, FIG3.1, FIG3.2);
    let (paths, window) = fig::family(ctx, &start, &torques)?;
    let o = Options::with_caption(format!(
        "{cap}; start: all links at 0 deg, at rest; non-intersecting up to {:.0} deg",
        window.to_degrees()
    ));
    both(dir, "fig3_paths", &mut files, |p| {
        Ok(paths_figure(p, &paths, ctx.radius, &o)?)
    })?;
    claims.push(Claim {
        claim: "constant-torque paths do not intersect (first half-turn)",
        paper: "Fig. 3 (0..180 deg)",
        hfm: format!(
            "non-intersecting window 0..{:.1} deg ({} torques {}..{} N m)",
            window.to_degrees(),
            torques.len(),
            FIG3.0,
            FIG3.1
        ),
    });
    let (mins, max_r) = fig::radii_within(&paths, std::f64::consts::PI);
    let lo = mins.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = mins.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let at_half: Vec<f64> = paths
        .iter()
        .filter_map(|p| p.at_angle(std::f64::consts::PI).map(|(r, _)| r))
        .collect();
    let half = |f: fn(f64, f64) -> f64, init: f64| at_half.iter().copied().fold(init, f);
    claims.push(Claim {
        claim: "reachable radii over 0..180 deg for 0.02-0.09 N m",
        paper: "6 to 16 cm",
        hfm: format!(
            "smallest radius {:.2}..{:.2} cm (0.09..0.02 N m); radius at 180 deg {:.2}..{:.2} cm; \
             largest radius {} (the start, on the rim)",
            100.0 * lo,
            100.0 * hi,
            100.0 * half(f64::min, f64::INFINITY),
            100.0 * half(f64::max, f64::NEG_INFINITY),
            cm(max_r)
        ),
    });
    progress.finish(&format!(
        "fig3: {} paths, non-intersecting up to {:.1} deg",
        paths.len(),
        window.to_degrees()
    ));

    // Fig. 4: coverage of 1, 2 and 4 starts.
    progress.start("fig4: coverage of the start configurations");
    let cov = fig::coverage4(ctx, COVERAGE_RANGE.0, COVERAGE_RANGE.1, a.grid)?;
    if !cov.converged {
        warnings.push("the coverage refinement did not converge within its torque budget".into());
    }
    let o = Options::with_caption(format!(
        "{cap}; torque range [{}, {}] N m ({}, {} paths traced), grid {}",
        COVERAGE_RANGE.0,
        COVERAGE_RANGE.1,
        cov.method,
        cov.torques.len(),
        a.grid
    ));
    both(dir, "fig4_workspace", &mut files, |p| {
        fig::draw_workspace(ctx, &cov, p, &o)
    })?;
    let two = fig::two_start_coverage(&cov);
    claims.push(Claim {
        claim: "coverage, four start configurations, torque in [-0.3, 0.3] N m",
        paper: "about 84 %",
        hfm: format!(
            "{:.1} % (two starts 0, 180 deg: {:.1} %)",
            100.0 * cov.coverage,
            100.0 * two
        ),
    });
    claims.push(Claim {
        claim: "coverage, one start, both rotation directions",
        paper: "61.9 %",
        hfm: format!(
            "{:.1} % (start 0 deg, torque in [-0.3, 0.3] N m)",
            100.0 * cov.per_start[0]
        ),
    });
    progress.finish(&format!(
        "fig4: coverage {:.1} % with {} torques",
        100.0 * cov.coverage,
        cov.torques.len()
    ));

    // Fig. 6: open-loop Monte-Carlo bands.
    progress.start("fig6: Monte-Carlo bands of the open loop");
    let mut series = Vec::new();
    let (mut open_max, mut open_mean) = (0f64, Vec::new());
    let mut open_worst = BANDS[0];
    for &tau in &BANDS {
        let b = fig::bands(ctx, &start, tau, None, a.runs, MC_SEED)?;
        if b.max_spread > open_max {
            open_max = b.max_spread;
            open_worst = tau;
        }
        open_mean.push(b.mean_spread);
        series.push(PolarSeries::from_bands(format!("{tau} N m"), Some(tau), &b));
    }
    let open_mean = open_mean.iter().sum::<f64>() / open_mean.len() as f64;
    let o = Options::with_caption(format!(
        "{cap}; open loop, {} runs per torque, 5 % parameter error, 2 % torque and measurement \
         noise, 250 Hz, seed {MC_SEED}",
        a.runs
    ));
    both(dir, "fig6_polar_bands", &mut files, |p| {
        Ok(polar_figure(p, &series, ctx.radius, Some(window), &o)?)
    })?;
    progress.finish(&format!(
        "fig6: {} runs x {} torques, max spread {:.2} mm",
        a.runs,
        BANDS.len(),
        1e3 * open_max
    ));

    // Fig. 7: both rotation directions in r-phi.
    progress.start("fig7: both rotation directions");
    let both_dirs: Vec<f64> = BANDS
        .iter()
        .rev()
        .map(|t| -t)
        .chain(BANDS.iter().copied())
        .collect();
    let (family, _) = fig::family(ctx, &start, &both_dirs)?;
    let polar: Vec<PolarSeries> = family.iter().map(PolarSeries::from_path).collect();
    let o = Options::with_caption(format!(
        "{cap}; nominal model, start 0 deg; torques of both signs (the curves of +tau and -tau \
         coincide)"
    ));
    both(dir, "fig7_polar_paths", &mut files, |p| {
        Ok(polar_figure(p, &polar, ctx.radius, Some(window), &o)?)
    })?;
    progress.finish("fig7: 8 paths, both directions");

    // Fig. 8 and the loop statistics.
    progress.start("fig8: the closed loop");
    let (tau0, tau_d) = CONTROL;
    let out = fig::control(ctx, &start, tau0, tau_d, CONTROL_SEED, None)?;
    let view = ControlView {
        closed: &out.closed_record,
        open: Some(&out.open_record),
        desired: &out.desired,
        target: None,
        radius: ctx.radius,
        details: true,
    };
    let g = Gains::DEFAULT;
    let o = Options::with_caption(format!(
        "{cap}; feed-forward {tau0} N m, desired path of {tau_d} N m; radial PID Kp {} Ki {} \
         Kd {}, 250 Hz, 5 % parameter error, 2 % noise, seed {CONTROL_SEED}",
        g.kp, g.ki, g.kd
    ));
    both(dir, "fig8_control", &mut files, |p| {
        Ok(control_figure(p, &view, &o)?)
    })?;
    let runs: Vec<_> = (0..a.seeds)
        .into_par_iter()
        .map(|seed| fig::control(ctx, &start, tau0, tau_d, seed, None))
        .collect::<Result<_>>()?;
    let never = runs
        .iter()
        .filter(|r| r.closed.convergence_angle.is_none())
        .count();
    let conv = fig::median(
        runs.iter()
            .filter_map(|r| r.closed.convergence_angle.map(f64::to_degrees)),
    );
    let err_closed = fig::median(
        runs.iter()
            .filter_map(|r| r.closed.error_at_watch.map(f64::abs)),
    );
    let err_open = fig::median(
        runs.iter()
            .filter_map(|r| r.open.error_at_watch.map(f64::abs)),
    );
    claims.push(Claim {
        claim: "closed loop closes after",
        paper: "about 130 deg",
        hfm: format!(
            "median convergence angle {conv:.1} deg over {} seeds ({never} never within {} mm); \
             median abs. error at {} deg: closed {:.2} mm, open {:.2} mm ({tau0} -> {tau_d} N m)",
            a.seeds,
            1e3 * fig::THRESHOLD,
            fig::WATCH_DEG,
            1e3 * err_closed,
            1e3 * err_open
        ),
    });
    progress.finish(&format!(
        "fig8: closed loop, median convergence {conv:.1} deg over {} seeds",
        a.seeds
    ));

    progress.start("the spread of the closed loop");
    let closed = fig::bands(ctx, &start, tau0, Some(tau_d), a.runs, MC_SEED)?;
    let open_c = fig::bands(ctx, &start, tau_d, None, a.runs, MC_SEED)?;
    let pct = |v: f64| 100.0 * v / ctx.radius;
    claims.push(Claim {
        claim: "TCP spread over 50 runs: max / mean",
        paper: "0.93 cm (6.11 % of length) / 0.2978 cm",
        hfm: format!(
            "open loop ({} torques): max {} ({:.2} % of reach, at {open_worst} N m) / mean {}; \
             open loop at {tau_d} N m: {} / {}; closed loop ({tau0} -> {tau_d} N m): \
             max {} ({:.2} %) / mean {} ({} runs)",
            BANDS.len(),
            cm(open_max),
            pct(open_max),
            cm(open_mean),
            cm(open_c.max_spread),
            cm(open_c.mean_spread),
            cm(closed.max_spread),
            pct(closed.max_spread),
            cm(closed.mean_spread),
            a.runs
        ),
    });
    progress.finish(&format!(
        "spread: closed loop max {:.2} mm",
        1e3 * closed.max_spread
    ));

    // Figs. 10, 11: snapshots reaching an outer and an inner target.
    progress.start("fig10/11: reaching the targets");
    let mut targets = Vec::new();
    for (name, r, degs) in [
        ("fig10_snapshots_outer", TARGETS.0, &TARGET_DEGS.0),
        ("fig11_snapshots_inner", TARGETS.1, &TARGET_DEGS.1),
    ] {
        match fig::reachable_at_radius(ctx, &start, r, degs)? {
            Some((target, sol)) => {
                let o = Options::with_caption(fig::snapshots_caption(ctx, target, &sol));
                both(dir, name, &mut files, |p| {
                    fig::draw_snapshots(ctx, &start, target, &sol, p, &o)
                })?;
                targets.push(format!(
                    "{name}: target ({:.2}, {:.2}) cm, torque {:.5} N m, t = {:.3} s",
                    100.0 * target[0],
                    100.0 * target[1],
                    sol.torque,
                    sol.time
                ));
            }
            None => warnings.push(format!(
                "{name}: no reachable target at r = {} cm on the angles tried; skipped",
                100.0 * r
            )),
        }
    }
    progress.finish("fig10/11: snapshots");

    progress.start("animation.gif");
    fig::draw_animation(
        ctx,
        &start,
        ANIMATION.0,
        ANIMATION.1,
        &dir.join("animation.gif"),
        None,
    )?;
    files.push("animation.gif".into());
    progress.finish(&format!(
        "animation: {} frames at {} N m",
        ANIMATION.1, ANIMATION.0
    ));

    progress.start("fig_fit: identification");
    let (recs, fit) = fig::synthetic_fit(ctx, &start, FIT_SEED)?;
    let labels = vec!["0.03 N m".to_string(), "0.07 N m".to_string()];
    let series = fig::fit_series(&recs, &fit, &labels);
    let o = Options::with_caption(format!(
        "synthetic recordings of {cap}, fitted from b = {}: {}",
        fig::FIT_GUESS,
        fit_caption(&fit)
    ));
    both(dir, "fig_fit", &mut files, |p| {
        Ok(fit_figure(p, &series, &o)?)
    })?;
    let fit_line = format!(
        "fitted damping [{}] N m s/rad (true [{}]) from b = {}, RMS {:.3} mm, {} iterations",
        fit.chain
            .damping()
            .iter()
            .map(|b| format!("{b:.4e}"))
            .collect::<Vec<_>>()
            .join(", "),
        ctx.chain
            .damping()
            .iter()
            .map(|b| format!("{b:.4e}"))
            .collect::<Vec<_>>()
            .join(", "),
        fig::FIT_GUESS,
        1e3 * fit.rms,
        fit.iterations
    );
    progress.finish("fig_fit: identification");
    progress.clear();

    let u = hfm_core::control::noise::Uncertainty::paper();
    let parameters = Parameters {
        model: ModelJson::of(&setup.scenario),
        fig3_torques: torques,
        coverage_torque_range: [COVERAGE_RANGE.0, COVERAGE_RANGE.1],
        coverage_starts_deg: [0.0, 90.0, 180.0, 270.0],
        grid: a.grid,
        bands_torques: BANDS.to_vec(),
        runs: a.runs,
        monte_carlo_seed: MC_SEED,
        control_torque: tau0,
        control_desired_torque: tau_d,
        control_seed: CONTROL_SEED,
        convergence_seeds: a.seeds,
        rate: ctx.loop_opts().rate,
        kp: g.kp,
        ki: g.ki,
        kd: g.kd,
        threshold: fig::THRESHOLD,
        watch_deg: fig::WATCH_DEG,
        param_error: u.param_error,
        noise: u.torque_noise,
        fit_seed: FIT_SEED,
    };
    files.push("report.md".into());
    let wall = clock.elapsed().as_secs_f64();
    let summary = Summary {
        version: common::VERSION,
        command: "paper",
        out: a.out.display().to_string(),
        claims,
        parameters,
        files: files.clone(),
        warnings,
        wall_time: wall,
    };
    let md = report_md(&summary, ctx, &targets, &fit_line);
    std::fs::write(dir.join("report.md"), md).context("cannot write report.md")?;
    for w in &summary.warnings {
        common::eprint(&format!("warning: {w}\n"));
    }
    Ok((summary, files))
}

fn report_md(s: &Summary, ctx: &Ctx, targets: &[String], fit_line: &str) -> String {
    let p = &s.parameters;
    let mut md = format!(
        "# Reproduction of the paper with hfm {}\n\n\
         Chain: {}. Solver and chain from the flags (defaults: the paper's rig, MODEL.md).\n\
         Wall time: {:.1} s.\n\n\
         ## Claims\n\n\
         | claim | paper | hfm |\n| --- | --- | --- |\n",
        s.version, ctx.caption, s.wall_time
    );
    for c in &s.claims {
        md.push_str(&format!("| {} | {} | {} |\n", c.claim, c.paper, c.hfm));
    }
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| common::short(*x))
            .collect::<Vec<_>>()
            .join(", ")
    };
    md.push_str(&format!(
        "\n## Parameters\n\n\
         - chain: {}; solver: `{}`\n\
         - Fig. 3 torques: {} N m, start 0 deg at rest\n\
         - coverage: continuous torque range [{}, {}] N m, starts {} deg, grid {} cells\n\
         - Monte-Carlo: {} runs, seed {}, parameter error {} %, torque and measurement noise {} %, \
           open-loop torques {} N m\n\
         - loop: {} Hz, radial PID Kp {} Ki {} Kd {} (hfm's defaults), feed-forward {} N m, \
           desired path {} N m, threshold {} mm, watched at {} deg; Fig. 8 seed {}, \
           convergence statistics over seeds 0..{}\n\
         - identification: two synthetic 1000 Hz recordings (0.03, 0.07 N m, 0.5 mm noise, \
           seed {}); {}\n",
        ctx.caption,
        serde_json::to_string(&p.model.solver).unwrap_or_default(),
        list(&p.fig3_torques),
        p.coverage_torque_range[0],
        p.coverage_torque_range[1],
        list(&p.coverage_starts_deg),
        p.grid,
        p.runs,
        p.monte_carlo_seed,
        100.0 * p.param_error,
        100.0 * p.noise,
        list(&p.bands_torques),
        p.rate,
        p.kp,
        p.ki,
        p.kd,
        p.control_torque,
        p.control_desired_torque,
        1e3 * p.threshold,
        p.watch_deg,
        p.control_seed,
        p.convergence_seeds,
        p.fit_seed,
        fit_line
    ));
    for t in targets {
        md.push_str(&format!("- {t}\n"));
    }
    if !s.warnings.is_empty() {
        md.push_str("\n## Warnings\n\n");
        for w in &s.warnings {
            md.push_str(&format!("- {w}\n"));
        }
    }
    md.push_str("\n## Figures\n\n");
    for f in &s.files {
        if f.ends_with(".png") || f.ends_with(".gif") {
            md.push_str(&format!("### {f}\n\n![]({f})\n\n"));
        } else if f != "report.md" {
            md.push_str(&format!("- [{f}]({f})\n\n"));
        }
    }
    md
}
