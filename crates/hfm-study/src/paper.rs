//! The paper's experiments as data: the presets of every figure, the spec of
//! a reproduction, and [`reproduce`], which computes every figure's data and
//! the paper's claims beside this run's values. Drawing and files are the
//! front-ends' (`hfm paper`).

use crate::context::{linspace, Study};
use crate::error::{Error, Result};
use crate::figures::{self as fig, Motion, COVERAGE_STARTS_DEG, FIT_GUESS};
use hfm_core::analysis::{median, Coverage, CyclePath, Solution};
use hfm_core::control::evaluate::ControlOutcome;
use hfm_core::control::montecarlo::Bands;
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::{Gains, DEFAULT_THRESHOLD, DEFAULT_WATCH_DEG};
use hfm_core::identify::{Fit, Observation};
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;

/// The fixed choices of the reproduction, one per figure (Sec. VI of the paper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Presets {
    /// Torques of Fig. 3 (and the radii claim), N m: from, to, count.
    pub fig3: (f64, f64, usize),
    /// Torques of the Monte-Carlo bands of Fig. 6 and of Fig. 7, N m.
    pub bands: [f64; 4],
    /// The simulated torque range of Fig. 4, N m.
    pub coverage_range: (f64, f64),
    /// Feed-forward and desired torque of Fig. 8, N m.
    pub control: (f64, f64),
    /// Seed of the Monte-Carlo studies.
    pub mc_seed: u64,
    /// Seed of the control run of Fig. 8.
    pub control_seed: u64,
    /// Seed of the synthetic recordings.
    pub fit_seed: u64,
    /// Radii of the targets of Figs. 10 and 11, m.
    pub targets: (f64, f64),
    /// Polar angles tried for the outer and the inner target, deg swept from the start at 0.
    pub target_degs: ([f64; 6], [f64; 6]),
    /// Torque (N m) and frames of the animation.
    pub animation: (f64, usize),
}

/// The paper's presets.
pub const PAPER: Presets = Presets {
    fig3: (0.02, 0.09, 8),
    bands: [0.02, 0.04, 0.06, 0.09],
    coverage_range: (-0.3, 0.3),
    control: (0.04, 0.06),
    mc_seed: 7,
    control_seed: 3,
    fit_seed: 1,
    targets: (0.15, 0.09),
    target_degs: (
        [150.0, 140.0, 160.0, 130.0, 90.0, 60.0],
        [90.0, 60.0, 120.0, 45.0, 135.0, 150.0],
    ),
    animation: (0.05, 60),
};

/// What a reproduction may vary: the sizes of its studies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PaperSpec {
    /// Monte-Carlo runs per study (the paper: 50).
    pub runs: usize,
    /// Seeds of the closed-loop convergence statistics (0..seeds).
    pub seeds: u64,
    /// Raster cells across the diameter for the coverage.
    pub grid: usize,
}

impl Default for PaperSpec {
    fn default() -> Self {
        Self {
            runs: 50,
            seeds: 20,
            grid: 400,
        }
    }
}

impl PaperSpec {
    /// Check the sizes, naming the bad field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value: String, requirement| {
            Err(Error::InvalidSpec {
                field,
                value,
                requirement,
            })
        };
        if self.runs < 2 {
            return bad("runs", self.runs.to_string(), "needs at least 2 runs");
        }
        if self.seeds == 0 {
            return bad("seeds", "0".into(), "needs at least one seed");
        }
        if !(16..=4000).contains(&self.grid) {
            return bad("grid", self.grid.to_string(), "must lie in 16..=4000");
        }
        // The memory contract (hfm_core::resources): every Monte-Carlo run
        // and every seed's closed loop is kept until its figure is drawn.
        for (field, n) in [("runs", self.runs as f64), ("seeds", self.seeds as f64)] {
            if n * run_bytes() > hfm_core::resources::MEMORY_LIMIT {
                return bad(
                    field,
                    n.to_string(),
                    "needs more memory than the limit of 4 GiB (each run keeps up to 60 s of \
                     ticks at 250 Hz and its path)",
                );
            }
        }
        Ok(())
    }
}

/// What one closed-loop run of the study keeps at most, bytes: the core's
/// bound for the default loop and a chain of up to 1 m reach.
fn run_bytes() -> f64 {
    let lo = hfm_core::control::LoopOptions::default();
    hfm_core::control::montecarlo::run_bytes(&lo, 1.0, 1f64.to_radians())
}

/// One claim of the paper beside this run's value.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// What the paper claims.
    pub claim: &'static str,
    /// The paper's value.
    pub paper: &'static str,
    /// This run's value.
    pub hfm: String,
}

/// The parameters of a reproduction, as its report lists them.
#[derive(Debug, Clone, Serialize)]
pub struct Parameters {
    /// Torques of Fig. 3, N m.
    pub fig3_torques: Vec<f64>,
    /// Torque range of the coverage, N m.
    pub coverage_torque_range: [f64; 2],
    /// Starts of the coverage, deg.
    pub coverage_starts_deg: [f64; 4],
    /// Raster cells across the diameter.
    pub grid: usize,
    /// Torques of the open-loop bands, N m.
    pub bands_torques: Vec<f64>,
    /// Monte-Carlo runs per study.
    pub runs: usize,
    /// Seed of the Monte-Carlo studies.
    pub monte_carlo_seed: u64,
    /// Feed-forward torque of Fig. 8, N m.
    pub control_torque: f64,
    /// Desired torque of Fig. 8, N m.
    pub control_desired_torque: f64,
    /// Seed of Fig. 8.
    pub control_seed: u64,
    /// Seeds of the convergence statistics.
    pub convergence_seeds: u64,
    /// Control rate, Hz.
    pub rate: f64,
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain.
    pub ki: f64,
    /// Derivative gain.
    pub kd: f64,
    /// Convergence threshold, m.
    pub threshold: f64,
    /// Watched angle, deg.
    pub watch_deg: f64,
    /// Relative parameter error.
    pub param_error: f64,
    /// Relative torque and measurement noise.
    pub noise: f64,
    /// Seed of the synthetic recordings.
    pub fit_seed: u64,
}

/// Fig. 3: the constant-torque family and its non-intersecting window.
#[derive(Debug, Clone)]
pub struct Fig3 {
    /// The torques, N m.
    pub torques: Vec<f64>,
    /// Their first-cycle paths.
    pub paths: Vec<CyclePath>,
    /// The non-intersecting window, rad.
    pub window: f64,
}

/// A reached target of Figs. 10, 11.
#[derive(Debug, Clone)]
pub struct Reached {
    /// The target, m.
    pub target: [f64; 2],
    /// The reach solver's solution.
    pub solution: Solution,
    /// The snapshots.
    pub motion: Motion,
}

/// A snapshots figure: its name and, if a target was reached, its data.
#[derive(Debug, Clone)]
pub struct TargetFigure {
    /// File stem (`fig10_snapshots_outer`, `fig11_snapshots_inner`).
    pub name: &'static str,
    /// Radius of the targets tried, m.
    pub radius: f64,
    /// The first target reached, if any.
    pub reached: Option<Reached>,
}

/// Every figure's data of a reproduction, the claims and the parameters.
#[derive(Debug, Clone)]
pub struct PaperRun {
    /// Fig. 3.
    pub fig3: Fig3,
    /// Fig. 4: coverage of the four starts.
    pub coverage: Coverage,
    /// Fig. 6: the open-loop bands per torque of [`Presets::bands`].
    pub open_bands: Vec<(f64, Bands)>,
    /// Fig. 7: the family of both rotation directions.
    pub both_directions: Vec<CyclePath>,
    /// Fig. 8: the closed and the open loop.
    pub control: ControlOutcome,
    /// Figs. 10, 11.
    pub targets: Vec<TargetFigure>,
    /// The animation's frames.
    pub animation: Motion,
    /// The synthetic recordings of the fit.
    pub recordings: Vec<Observation>,
    /// The fit.
    pub fit: Fit,
    /// The claims beside this run's values.
    pub claims: Vec<Claim>,
    /// The parameters.
    pub parameters: Parameters,
    /// What went wrong without stopping the run.
    pub warnings: Vec<String>,
    /// One line per reached target, for the report.
    pub target_lines: Vec<String>,
    /// The fit's line, for the report.
    pub fit_line: String,
}

/// Progress of a reproduction: each of its [`STEPS`] starts and finishes.
pub trait Progress {
    /// A step starts.
    fn start(&mut self, what: &str);
    /// A step finished.
    fn finish(&mut self, what: &str);
}

/// Number of steps a reproduction reports to its [`Progress`].
pub const STEPS: u64 = 9;

/// No progress reports.
impl Progress for () {
    fn start(&mut self, _: &str) {}
    fn finish(&mut self, _: &str) {}
}

fn cm(v: f64) -> String {
    format!("{:.2} cm", 100.0 * v)
}

fn damping_list(b: &[f64]) -> String {
    b.iter()
        .map(|b| format!("{b:.4e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Compute every figure of the paper on `study` with the sizes of `spec`.
#[allow(clippy::too_many_lines)]
pub fn reproduce(study: &Study, spec: &PaperSpec, progress: &mut dyn Progress) -> Result<PaperRun> {
    spec.validate()?;
    let p = PAPER;
    let mut warnings: Vec<String> = Vec::new();
    let mut claims: Vec<Claim> = Vec::new();
    let start = study.start(0.0);

    // Fig. 3: the constant-torque family and its non-intersecting window.
    progress.start("fig3: tracing the constant-torque paths");
    let torques = linspace(p.fig3.0, p.fig3.1, p.fig3.2);
    let (paths, window) = fig::family(study, &start, &torques)?;
    claims.push(Claim {
        claim: "constant-torque paths do not intersect (first half-turn)",
        paper: "Fig. 3 (0..180 deg)",
        hfm: format!(
            "non-intersecting window 0..{:.1} deg ({} torques {}..{} N m)",
            window.to_degrees(),
            torques.len(),
            p.fig3.0,
            p.fig3.1
        ),
    });
    let (mins, max_r) = fig::radii_within(&paths, PI);
    let lo = mins.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = mins.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let at_half: Vec<f64> = paths
        .iter()
        .filter_map(|p| p.at_angle(PI).map(|(r, _)| r))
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
    let fig3 = Fig3 {
        torques,
        paths,
        window,
    };

    // Fig. 4: coverage of 1, 2 and 4 starts.
    progress.start("fig4: coverage of the start configurations");
    let cov = fig::coverage4(study, p.coverage_range.0, p.coverage_range.1, spec.grid)?;
    if !cov.converged {
        warnings.push("the coverage refinement did not converge within its torque budget".into());
    }
    claims.push(Claim {
        claim: "coverage, four start configurations, torque in [-0.3, 0.3] N m",
        paper: "about 84 %",
        hfm: format!(
            "{:.1} % (two starts 0, 180 deg: {:.1} %)",
            100.0 * cov.coverage,
            100.0 * fig::two_start_coverage(&cov)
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
    let mut open_bands = Vec::new();
    let (mut open_max, mut open_mean) = (0f64, Vec::new());
    let mut open_worst = p.bands[0];
    for &tau in &p.bands {
        let b = fig::bands(study, &start, tau, None, spec.runs, p.mc_seed)?;
        if b.max_spread > open_max {
            open_max = b.max_spread;
            open_worst = tau;
        }
        open_mean.push(b.mean_spread);
        open_bands.push((tau, b));
    }
    let open_mean = open_mean.iter().sum::<f64>() / open_mean.len() as f64;
    progress.finish(&format!(
        "fig6: {} runs x {} torques, max spread {:.2} mm",
        spec.runs,
        p.bands.len(),
        1e3 * open_max
    ));

    // Fig. 7: both rotation directions in r-phi.
    progress.start("fig7: both rotation directions");
    let both_dirs: Vec<f64> = p
        .bands
        .iter()
        .rev()
        .map(|t| -t)
        .chain(p.bands.iter().copied())
        .collect();
    let (both_directions, _) = fig::family(study, &start, &both_dirs)?;
    progress.finish("fig7: 8 paths, both directions");

    // Fig. 8 and the loop statistics.
    progress.start("fig8: the closed loop");
    let (tau0, tau_d) = p.control;
    let control = fig::control(study, &start, tau0, tau_d, p.control_seed, None)?;
    let runs: Vec<_> = (0..spec.seeds)
        .into_par_iter()
        .map(|seed| fig::control(study, &start, tau0, tau_d, seed, None))
        .collect::<Result<_>>()?;
    let never = runs
        .iter()
        .filter(|r| r.closed.convergence_angle.is_none())
        .count();
    let conv = median(
        runs.iter()
            .filter_map(|r| r.closed.convergence_angle.map(f64::to_degrees)),
    );
    let err_closed = median(
        runs.iter()
            .filter_map(|r| r.closed.error_at_watch.map(f64::abs)),
    );
    let err_open = median(
        runs.iter()
            .filter_map(|r| r.open.error_at_watch.map(f64::abs)),
    );
    claims.push(Claim {
        claim: "closed loop closes after",
        paper: "about 130 deg",
        hfm: format!(
            "median convergence angle {conv:.1} deg over {} seeds ({never} never within {} mm); \
             median abs. error at {} deg: closed {:.2} mm, open {:.2} mm ({tau0} -> {tau_d} N m)",
            spec.seeds,
            1e3 * DEFAULT_THRESHOLD,
            DEFAULT_WATCH_DEG,
            1e3 * err_closed,
            1e3 * err_open
        ),
    });
    progress.finish(&format!(
        "fig8: closed loop, median convergence {conv:.1} deg over {} seeds",
        spec.seeds
    ));

    progress.start("the spread of the closed loop");
    let closed = fig::bands(study, &start, tau0, Some(tau_d), spec.runs, p.mc_seed)?;
    let open_c = fig::bands(study, &start, tau_d, None, spec.runs, p.mc_seed)?;
    let pct = |v: f64| 100.0 * v / study.radius;
    claims.push(Claim {
        claim: "TCP spread over 50 runs: max / mean",
        paper: "0.93 cm (6.11 % of length) / 0.2978 cm",
        hfm: format!(
            "open loop ({} torques): max {} ({:.2} % of reach, at {open_worst} N m) / mean {}; \
             open loop at {tau_d} N m: {} / {}; closed loop ({tau0} -> {tau_d} N m): \
             max {} ({:.2} %) / mean {} ({} runs)",
            p.bands.len(),
            cm(open_max),
            pct(open_max),
            cm(open_mean),
            cm(open_c.max_spread),
            cm(open_c.mean_spread),
            cm(closed.max_spread),
            pct(closed.max_spread),
            cm(closed.mean_spread),
            spec.runs
        ),
    });
    progress.finish(&format!(
        "spread: closed loop max {:.2} mm",
        1e3 * closed.max_spread
    ));

    // Figs. 10, 11: snapshots reaching an outer and an inner target.
    progress.start("fig10/11: reaching the targets");
    let mut targets = Vec::new();
    let mut target_lines = Vec::new();
    for (name, r, degs) in [
        ("fig10_snapshots_outer", p.targets.0, &p.target_degs.0),
        ("fig11_snapshots_inner", p.targets.1, &p.target_degs.1),
    ] {
        let reached = match fig::reachable_at_radius(study, &start, r, degs)? {
            Some((target, solution)) => {
                target_lines.push(format!(
                    "{name}: target ({:.2}, {:.2}) cm, torque {:.5} N m, t = {:.3} s",
                    100.0 * target[0],
                    100.0 * target[1],
                    solution.torque,
                    solution.time
                ));
                let motion = fig::snapshots(study, &start, &solution)?;
                Some(Reached {
                    target,
                    solution,
                    motion,
                })
            }
            None => {
                warnings.push(format!(
                    "{name}: no reachable target at r = {} cm on the angles tried; skipped",
                    100.0 * r
                ));
                None
            }
        };
        targets.push(TargetFigure {
            name,
            radius: r,
            reached,
        });
    }
    progress.finish("fig10/11: snapshots");

    progress.start("animation.gif");
    let animation = fig::animation(study, &start, p.animation.0, p.animation.1)?;
    progress.finish(&format!(
        "animation: {} frames at {} N m",
        p.animation.1, p.animation.0
    ));

    progress.start("fig_fit: identification");
    let (recordings, fit) = fig::synthetic_fit(study, &start, p.fit_seed)?;
    let fit_line = format!(
        "fitted damping [{}] N m s/rad (true [{}]) from b = {}, RMS {:.3} mm, {} iterations",
        damping_list(fit.chain.damping()),
        damping_list(study.chain.damping()),
        FIT_GUESS,
        1e3 * fit.rms,
        fit.iterations
    );
    progress.finish("fig_fit: identification");

    let u = Uncertainty::paper();
    let g = Gains::DEFAULT;
    let parameters = Parameters {
        fig3_torques: fig3.torques.clone(),
        coverage_torque_range: [p.coverage_range.0, p.coverage_range.1],
        coverage_starts_deg: COVERAGE_STARTS_DEG,
        grid: spec.grid,
        bands_torques: p.bands.to_vec(),
        runs: spec.runs,
        monte_carlo_seed: p.mc_seed,
        control_torque: tau0,
        control_desired_torque: tau_d,
        control_seed: p.control_seed,
        convergence_seeds: spec.seeds,
        rate: study.loop_opts().rate,
        kp: g.kp,
        ki: g.ki,
        kd: g.kd,
        threshold: DEFAULT_THRESHOLD,
        watch_deg: DEFAULT_WATCH_DEG,
        param_error: u.param_error,
        noise: u.torque_noise,
        fit_seed: p.fit_seed,
    };
    Ok(PaperRun {
        fig3,
        coverage: cov,
        open_bands,
        both_directions,
        control,
        targets,
        animation,
        recordings,
        fit,
        claims,
        parameters,
        warnings,
        target_lines,
        fit_line,
    })
}
