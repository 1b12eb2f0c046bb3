//! What `paper` and `plot` share: the computations behind each figure (with
//! hfm-core, on the chain and solver of the shared flags) and their drawing
//! (with hfm-plot).

use crate::common::Setup;
use crate::exit::UsageError;
use anyhow::{Context, Result};
use hfm_core::analysis::{
    coverage, crossings, non_intersecting_window, reach, sweep, trace, Coverage, CoverageOptions,
    CyclePath, ReachOptions, ReachResult, Solution, TorqueSpec, TraceOptions,
};
use hfm_core::control::evaluate::{evaluate, ControlOutcome, ControlScenario};
use hfm_core::control::montecarlo::{Bands, Mode, MonteCarlo};
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::pid::{DEFAULT_ENGAGE_ANGLE, DEFAULT_HOLD_ANGLE};
use hfm_core::control::{Gains, LoopOptions};
use hfm_core::identify::{
    identify, synthetic_recording, Fit, FitSpec, Observation, SyntheticRecording,
};
use hfm_core::{Chain, SolverOptions, State};
use hfm_plot::{
    animation_gif, chain_caption, frame_sequence, joint_positions, snapshots_figure, start_tcp,
    thetas_at, workspace_figure, Animation, FitSeries, Format, Options, Snapshots, WorkspacePanel,
};
use std::path::Path;

/// Convergence threshold of the loop on |r - r_d|, m.
pub const THRESHOLD: f64 = crate::controller::DEFAULT_THRESHOLD;
/// Watched angle of the loop, deg swept.
pub const WATCH_DEG: f64 = crate::controller::DEFAULT_WATCH_DEG;
/// Sample spacing of the desired path of a closed-loop study, m.
pub const DESIRED_SPACING: f64 = crate::controller::DESIRED_SPACING;

/// The chain and solver of the flags, and the caption of the figures.
#[derive(Debug, Clone)]
pub struct Ctx {
    /// The chain.
    pub chain: Chain,
    /// The solver of the flags.
    pub solver: SolverOptions,
    /// [`chain_caption`].
    pub caption: String,
    /// The chain's reach, m.
    pub radius: f64,
}

impl Ctx {
    /// Of a setup.
    pub fn of(setup: &Setup) -> Self {
        Self {
            chain: setup.chain.clone(),
            solver: setup.scenario.solver,
            caption: chain_caption(&setup.chain),
            radius: setup.chain.reach(),
        }
    }

    /// Path tracing with the flags' solver.
    pub fn trace_opts(&self) -> TraceOptions {
        TraceOptions {
            solver: self.solver,
            ..TraceOptions::default()
        }
    }

    /// The paper's loop (250 Hz) with the flags' solver.
    pub fn loop_opts(&self) -> LoopOptions {
        LoopOptions {
            solver: self.solver,
            ..LoopOptions::default()
        }
    }

    /// All links at `deg`, at rest.
    pub fn start(&self, deg: f64) -> State {
        State::straight(self.chain.links(), deg.to_radians())
    }

    /// The reach solver's options with the flags' solver.
    pub fn reach_opts(&self) -> ReachOptions {
        ReachOptions {
            solver: self.solver,
            ..ReachOptions::default()
        }
    }
}

/// `n` evenly spaced values from `a` to `b`.
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![a];
    }
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A constant-torque family from one start (traced in parallel) and its
/// non-intersecting window, rad.
pub fn family(ctx: &Ctx, start: &State, torques: &[f64]) -> Result<(Vec<CyclePath>, f64)> {
    if let Some(t) = torques.iter().find(|t| **t == 0.0 || !t.is_finite()) {
        return Err(UsageError(format!(
            "torque {t} N m cannot end a first cycle: every torque must be non-zero and finite"
        ))
        .into());
    }
    let members = sweep(
        &ctx.chain,
        std::slice::from_ref(start),
        torques,
        &ctx.trace_opts(),
    )
    .context("tracing the constant-torque family")?;
    let window = non_intersecting_window(&crossings(&members, 1e-3 * ctx.radius));
    Ok((members.into_iter().map(|m| m.path).collect(), window))
}

/// The smallest radius of each path over `0..=max_phi` swept, and the
/// largest radius of all of them there, m.
pub fn radii_within(paths: &[CyclePath], max_phi: f64) -> (Vec<f64>, f64) {
    let mut mins = Vec::new();
    let mut max = 0f64;
    for p in paths {
        let s = p.sign();
        let mut m = f64::INFINITY;
        for i in 0..p.len() {
            let a = s * p.phi[i];
            if (0.0..=max_phi).contains(&a) {
                m = m.min(p.r(i));
                max = max.max(p.r(i));
            }
        }
        mins.push(m);
    }
    (mins, max)
}

/// The coverage of the four starts 0, 90, 180, 270 deg (start rasters in that order).
pub fn coverage4(ctx: &Ctx, lo: f64, hi: f64, grid: usize) -> Result<Coverage> {
    let starts: Vec<State> = [0.0, 90.0, 180.0, 270.0]
        .iter()
        .map(|&d| ctx.start(d))
        .collect();
    coverage(
        &ctx.chain,
        &starts,
        &TorqueSpec::Range { lo, hi },
        &CoverageOptions {
            grid,
            trace: ctx.trace_opts(),
            ..CoverageOptions::default()
        },
    )
    .context("computing the coverage")
}

/// Draw Fig. 4 (three panels: {0}, {0, 180}, {0, 90, 180, 270}) from a [`coverage4`].
pub fn draw_workspace(ctx: &Ctx, cov: &Coverage, out: &Path, o: &Options) -> Result<()> {
    let mut two = cov.start_rasters[0].clone();
    two.union(&cov.start_rasters[2]);
    let tcps: Vec<[f64; 2]> = [0.0, 90.0, 180.0, 270.0]
        .iter()
        .map(|&d| start_tcp(&ctx.chain, &ctx.start(d)))
        .collect();
    let panels = vec![
        WorkspacePanel {
            raster: &cov.start_rasters[0],
            label: "a) start 0 deg".into(),
            starts: vec![tcps[0]],
        },
        WorkspacePanel {
            raster: &two,
            label: "b) starts 0, 180 deg".into(),
            starts: vec![tcps[0], tcps[2]],
        },
        WorkspacePanel {
            raster: &cov.raster,
            label: "c) starts 0, 90, 180, 270 deg".into(),
            starts: tcps.clone(),
        },
    ];
    workspace_figure(out, &panels, o)?;
    Ok(())
}

/// The coverage of the union of the first and third start rasters (0, 180 deg).
pub fn two_start_coverage(cov: &Coverage) -> f64 {
    let mut two = cov.start_rasters[0].clone();
    two.union(&cov.start_rasters[2]);
    two.coverage()
}

/// Monte-Carlo bands of the open loop at `tau0`, or of the closed loop
/// holding the path of `desired` from the feed-forward `tau0`.
pub fn bands(
    ctx: &Ctx,
    start: &State,
    tau0: f64,
    desired: Option<f64>,
    runs: usize,
    seed: u64,
) -> Result<Bands> {
    let mode = match desired {
        None => Mode::Open,
        Some(tau_d) => Mode::Closed {
            gains: Gains::DEFAULT,
            desired: trace(
                &ctx.chain,
                start,
                tau_d,
                &TraceOptions {
                    max_spacing: DESIRED_SPACING,
                    ..ctx.trace_opts()
                },
            )
            .context("tracing the desired path")?,
            engage_angle: DEFAULT_ENGAGE_ANGLE,
            hold_angle: DEFAULT_HOLD_ANGLE,
        },
    };
    MonteCarlo {
        runs,
        seed,
        uncertainty: Uncertainty::paper(),
        tau0,
        mode,
        loop_options: ctx.loop_opts(),
        watch: None,
        phi_step: 1f64.to_radians(),
        threshold: THRESHOLD,
    }
    .run(&ctx.chain, start)
    .with_context(|| format!("the Monte-Carlo study at {tau0} N m"))
}

/// The closed and the open loop: feed-forward `tau0`, desired path of
/// `desired`, the paper's uncertainty, hfm's default gains, watched at 150 deg.
pub fn control(
    ctx: &Ctx,
    start: &State,
    tau0: f64,
    desired: f64,
    seed: u64,
    target: Option<[f64; 2]>,
) -> Result<ControlOutcome> {
    evaluate(&ControlScenario {
        nominal: ctx.chain.clone(),
        start: start.clone(),
        tau0,
        desired_torque: desired,
        gains: Gains::DEFAULT,
        engage_angle: DEFAULT_ENGAGE_ANGLE,
        hold_angle: DEFAULT_HOLD_ANGLE,
        uncertainty: Uncertainty::paper(),
        seed,
        loop_options: ctx.loop_opts(),
        target,
        watch_angle: Some(WATCH_DEG.to_radians()),
        threshold: THRESHOLD,
    })
    .context("the control run failed")
}

/// The reach solver's first solution for `target` from `start`, if reachable.
pub fn reach_target(ctx: &Ctx, start: &State, target: [f64; 2]) -> Result<Option<Solution>> {
    match reach(
        &ctx.chain,
        std::slice::from_ref(start),
        target,
        &ctx.reach_opts(),
    )
    .context("the reach solver failed")?
    {
        ReachResult::Reached(sol) => Ok(sol.into_iter().next()),
        ReachResult::Unreachable { .. } => Ok(None),
    }
}

/// The first reachable point at radius `r` on the polar angles `degs`
/// (swept counter-clockwise from the start at 0 deg).
pub fn reachable_at_radius(
    ctx: &Ctx,
    start: &State,
    r: f64,
    degs: &[f64],
) -> Result<Option<([f64; 2], Solution)>> {
    for &d in degs {
        let a = d.to_radians();
        let target = [r * a.sin(), -r * a.cos()];
        if let Some(s) = reach_target(ctx, start, target)? {
            return Ok(Some((target, s)));
        }
    }
    Ok(None)
}

/// Draw the snapshots of the chain reaching `target` with the solution `s`.
pub fn draw_snapshots(
    ctx: &Ctx,
    start: &State,
    target: [f64; 2],
    s: &Solution,
    out: &Path,
    o: &Options,
) -> Result<()> {
    let times = linspace(0.0, s.time, 8);
    let frames = joint_positions(&ctx.chain, &thetas_at(&ctx.chain, start, s.torque, &times)?)?;
    let path = trace(
        &ctx.chain,
        start,
        s.torque,
        &TraceOptions {
            duration: Some(s.time),
            ..ctx.trace_opts()
        },
    )?;
    let pts: Vec<[f64; 2]> = (0..path.len()).map(|i| [path.x[i], path.y[i]]).collect();
    let snaps = Snapshots {
        frames: &frames,
        times: Some(&times),
        path: Some(&pts),
        target: Some(target),
        radius: ctx.radius,
    };
    snapshots_figure(out, &snaps, o)?;
    Ok(())
}

/// Caption of a snapshots figure.
pub fn snapshots_caption(ctx: &Ctx, target: [f64; 2], s: &Solution) -> String {
    format!(
        "{}; constant torque {:.4} N m from the reach solver, target ({:.1}, {:.1}) cm, r = {:.1} cm, reached at t = {:.3} s",
        ctx.caption,
        s.torque,
        100.0 * target[0],
        100.0 * target[1],
        100.0 * target[0].hypot(target[1]),
        s.time
    )
}

/// The GIF of one first cycle at `torque` in `count` frames.
pub fn draw_animation(
    ctx: &Ctx,
    start: &State,
    torque: f64,
    count: usize,
    out: &Path,
    frames_dir: Option<&Path>,
) -> Result<()> {
    let cycle = trace(&ctx.chain, start, torque, &ctx.trace_opts())?;
    let times = linspace(0.0, cycle.end_time(), count.max(2));
    let frames = joint_positions(&ctx.chain, &thetas_at(&ctx.chain, start, torque, &times)?)?;
    let pts: Vec<[f64; 2]> = (0..cycle.len()).map(|i| [cycle.x[i], cycle.y[i]]).collect();
    let anim = Animation {
        frames: &frames,
        times: Some(&times),
        desired: Some(&pts),
        target: None,
        radius: ctx.radius,
        frame_delay_ms: 60,
    };
    let o = Options::with_caption(format!("{}; {} N m", ctx.caption, torque));
    animation_gif(out, &anim, &o)?;
    if let Some(dir) = frames_dir {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the frame folder {}", dir.display()))?;
        frame_sequence(dir, "frame", Format::Png, &anim, &o)?;
    }
    Ok(())
}

/// Marker noise of the synthetic recordings, m.
pub const RECORDING_NOISE: f64 = 5e-4;

/// A synthetic motion-capture recording (1000 Hz for 1 s, marker noise, a
/// rotated and shifted frame, an onset), as in hfm-core's identification tests.
pub fn recording(ctx: &Ctx, start: &State, tau: f64, seed: u64) -> Result<Observation> {
    let spec = SyntheticRecording {
        noise: RECORDING_NOISE,
        ..SyntheticRecording::default()
    };
    Ok(synthetic_recording(
        &ctx.chain,
        start,
        tau,
        &spec,
        seed,
        &ctx.solver,
    )?)
}

/// Start value of the damping of the synthetic fit, N m s/rad.
pub const FIT_GUESS: f64 = 2.1e-4;

/// Identify the damping from two synthetic recordings (0.03, 0.07 N m).
pub fn synthetic_fit(ctx: &Ctx, start: &State, seed: u64) -> Result<(Vec<Observation>, Fit)> {
    let recs = vec![
        recording(ctx, start, 0.03, seed)?,
        recording(ctx, start, 0.07, seed)?,
    ];
    let guess = ctx.chain.with_damping(&[FIT_GUESS])?;
    let fit = identify(
        &guess,
        start,
        &recs,
        &FitSpec {
            expected_noise: RECORDING_NOISE,
            ..Default::default()
        },
    )
    .context("the identification failed")?;
    Ok((recs, fit))
}

/// The series of a fit figure.
pub fn fit_series<'a>(
    recs: &'a [Observation],
    fit: &'a Fit,
    labels: &'a [String],
) -> Vec<FitSeries<'a>> {
    recs.iter()
        .zip(&fit.predicted)
        .zip(labels)
        .map(|((r, p), label)| FitSeries {
            label,
            t: &r.t,
            recorded: &r.xy,
            fitted: p,
        })
        .collect()
}

/// Median of the finite values (NaN if none).
pub fn median(v: impl IntoIterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}
