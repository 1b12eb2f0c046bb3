//! The computation behind each of the paper's figures, on a [`Study`]'s
//! chain and solver: the constant-torque family (Fig. 3), the coverage of
//! the start configurations (Fig. 4), the Monte-Carlo bands (Fig. 6), the
//! closed loop (Fig. 8), the reached targets and their snapshots
//! (Figs. 10, 11), and the identification on synthetic recordings.

use crate::context::{linspace, Study};
use crate::error::{During, Error, Result};
use hfm_core::analysis::{
    coverage, crossings, frames_at, non_intersecting_window, reach, sweep, trace, Coverage,
    CoverageOptions, CyclePath, ReachResult, Solution, TorqueSpec, TraceOptions,
};
use hfm_core::control::evaluate::{evaluate, ControlOutcome, ControlScenario};
use hfm_core::control::montecarlo::{Bands, Mode, MonteCarlo};
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::pid::{DEFAULT_ENGAGE_ANGLE, DEFAULT_HOLD_ANGLE};
use hfm_core::control::{Gains, DEFAULT_THRESHOLD, DEFAULT_WATCH_DEG, DESIRED_SPACING};
use hfm_core::identify::{
    identify, synthetic_recording, Fit, FitSpec, Observation, SyntheticRecording,
};
use hfm_core::State;

/// The start angles of the paper's coverage (Fig. 4), deg.
pub const COVERAGE_STARTS_DEG: [f64; 4] = [0.0, 90.0, 180.0, 270.0];

/// A constant-torque family from one start (traced in parallel) and its
/// non-intersecting window, rad.
pub fn family(study: &Study, start: &State, torques: &[f64]) -> Result<(Vec<CyclePath>, f64)> {
    if let Some(t) = torques.iter().find(|t| **t == 0.0 || !t.is_finite()) {
        return Err(Error::InvalidSpec {
            field: "torques",
            value: format!("{t} N m"),
            requirement: "cannot end a first cycle: every torque must be non-zero and finite",
        });
    }
    let members = sweep(
        &study.chain,
        std::slice::from_ref(start),
        torques,
        &study.trace_opts(),
    )
    .during("tracing the constant-torque family")?;
    let window = non_intersecting_window(&crossings(&members, 1e-3 * study.radius));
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

/// The coverage of the four starts of [`COVERAGE_STARTS_DEG`] (start rasters
/// in that order) over the continuous torque range `lo..hi` (N m).
pub fn coverage4(study: &Study, lo: f64, hi: f64, grid: usize) -> Result<Coverage> {
    let starts: Vec<State> = COVERAGE_STARTS_DEG
        .iter()
        .map(|&d| study.start(d))
        .collect();
    coverage(
        &study.chain,
        &starts,
        &TorqueSpec::Range { lo, hi },
        &CoverageOptions {
            grid,
            trace: study.trace_opts(),
            ..CoverageOptions::default()
        },
    )
    .during("computing the coverage")
}

/// The union of the first and third start rasters (0, 180 deg).
pub fn two_start_raster(cov: &Coverage) -> hfm_core::analysis::raster::Raster {
    let mut two = cov.start_rasters[0].clone();
    two.union(&cov.start_rasters[2]);
    two
}

/// The coverage of [`two_start_raster`].
pub fn two_start_coverage(cov: &Coverage) -> f64 {
    two_start_raster(cov).coverage()
}

/// Monte-Carlo bands of the open loop at `tau0`, or of the closed loop
/// holding the path of `desired` from the feed-forward `tau0`, under the
/// paper's uncertainty.
pub fn bands(
    study: &Study,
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
                &study.chain,
                start,
                tau_d,
                &TraceOptions {
                    max_spacing: DESIRED_SPACING,
                    ..study.trace_opts()
                },
            )
            .during("tracing the desired path")?,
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
        loop_options: study.loop_opts(),
        watch: None,
        phi_step: 1f64.to_radians(),
        threshold: DEFAULT_THRESHOLD,
        target: None,
    }
    .run(&study.chain, start)
    .during(format!("the Monte-Carlo study at {tau0} N m"))
}

/// The closed and the open loop: feed-forward `tau0`, desired path of
/// `desired`, the paper's uncertainty, hfm's default gains, watched at
/// [`DEFAULT_WATCH_DEG`].
pub fn control(
    study: &Study,
    start: &State,
    tau0: f64,
    desired: f64,
    seed: u64,
    target: Option<[f64; 2]>,
) -> Result<ControlOutcome> {
    evaluate(&ControlScenario {
        nominal: study.chain.clone(),
        start: start.clone(),
        tau0,
        desired_torque: desired,
        gains: Gains::DEFAULT,
        engage_angle: DEFAULT_ENGAGE_ANGLE,
        hold_angle: DEFAULT_HOLD_ANGLE,
        uncertainty: Uncertainty::paper(),
        seed,
        loop_options: study.loop_opts(),
        target,
        watch_angle: Some(DEFAULT_WATCH_DEG.to_radians()),
        threshold: DEFAULT_THRESHOLD,
    })
    .during("the control run failed")
}

/// The reach solver's first solution for `target` from `start`, if reachable.
pub fn reach_target(study: &Study, start: &State, target: [f64; 2]) -> Result<Option<Solution>> {
    match reach(
        &study.chain,
        std::slice::from_ref(start),
        target,
        &study.reach_opts(),
    )
    .during("the reach solver failed")?
    {
        ReachResult::Reached(sol) => Ok(sol.into_iter().next()),
        ReachResult::Unreachable { .. } => Ok(None),
    }
}

/// The first reachable point at radius `r` (m) on the polar angles `degs`
/// (swept counter-clockwise from the start at 0 deg).
pub fn reachable_at_radius(
    study: &Study,
    start: &State,
    r: f64,
    degs: &[f64],
) -> Result<Option<([f64; 2], Solution)>> {
    for &d in degs {
        let a = d.to_radians();
        let target = [r * a.sin(), -r * a.cos()];
        if let Some(s) = reach_target(study, start, target)? {
            return Ok(Some((target, s)));
        }
    }
    Ok(None)
}

/// The chain's configurations along a constant-torque run and the TCP path
/// they lie on: the data of a snapshots figure or an animation.
#[derive(Debug, Clone)]
pub struct Motion {
    /// The times of the frames, s.
    pub times: Vec<f64>,
    /// Joint positions `P_0 .. P_N` of each frame, m.
    pub frames: Vec<Vec<[f64; 2]>>,
    /// The TCP path over the same run, m.
    pub path: Vec<[f64; 2]>,
}

fn points(p: &CyclePath) -> Vec<[f64; 2]> {
    (0..p.len()).map(|i| [p.x[i], p.y[i]]).collect()
}

/// Eight snapshots of the chain reaching a target with the solution `s`.
pub fn snapshots(study: &Study, start: &State, s: &Solution) -> Result<Motion> {
    let times = linspace(0.0, s.time, 8);
    let frames = frames_at(&study.chain, start, s.torque, &times, &study.solver)
        .during("simulating the snapshots")?;
    let path = trace(
        &study.chain,
        start,
        s.torque,
        &TraceOptions {
            duration: Some(s.time),
            ..study.trace_opts()
        },
    )
    .during("tracing the snapshots' path")?;
    Ok(Motion {
        times,
        frames,
        path: points(&path),
    })
}

/// `count` frames (at least 2) of one first cycle at `torque` (N m).
pub fn animation(study: &Study, start: &State, torque: f64, count: usize) -> Result<Motion> {
    let cycle = trace(&study.chain, start, torque, &study.trace_opts())
        .during("tracing the animation's first cycle")?;
    let times = linspace(0.0, cycle.end_time(), count.max(2));
    let frames = frames_at(&study.chain, start, torque, &times, &study.solver)
        .during("simulating the animation")?;
    Ok(Motion {
        times,
        frames,
        path: points(&cycle),
    })
}

/// Marker noise of the synthetic recordings, m.
pub const RECORDING_NOISE: f64 = 5e-4;

/// A synthetic motion-capture recording (1000 Hz for 1 s, marker noise, a
/// rotated and shifted frame, an onset), as in hfm-core's identification tests.
pub fn recording(study: &Study, start: &State, tau: f64, seed: u64) -> Result<Observation> {
    let spec = SyntheticRecording {
        noise: RECORDING_NOISE,
        ..SyntheticRecording::default()
    };
    synthetic_recording(&study.chain, start, tau, &spec, seed, &study.solver)
        .during("generating a synthetic recording")
}

/// Start value of the damping of the synthetic fit, N m s/rad.
pub const FIT_GUESS: f64 = 2.1e-4;
/// Torques of the two synthetic recordings of the fit, N m.
pub const FIT_TORQUES: [f64; 2] = [0.03, 0.07];

/// Identify the damping from two synthetic recordings ([`FIT_TORQUES`]).
pub fn synthetic_fit(study: &Study, start: &State, seed: u64) -> Result<(Vec<Observation>, Fit)> {
    let recs = FIT_TORQUES
        .iter()
        .map(|&tau| recording(study, start, tau, seed))
        .collect::<Result<Vec<_>>>()?;
    let guess = study
        .chain
        .with_damping(&[FIT_GUESS])
        .during("the start value of the fit")?;
    let fit = identify(
        &guess,
        start,
        &recs,
        &FitSpec {
            expected_noise: RECORDING_NOISE,
            ..Default::default()
        },
    )
    .during("the identification failed")?;
    Ok((recs, fit))
}
