//! One closed-loop run beside the open loop under the identical plant and
//! noise, and the figures of the paper's Fig. 8.

use super::montecarlo::convergence_angle;
use super::noise::{rng_for, Uncertainty};
use super::pid::{Gains, RadialPid, CONVERGENCE_WINDOW_END};
use super::{run_loop, LoopOptions, LoopRecord, OpenLoop};
use crate::analysis::geometry::polyline_distance;
use crate::analysis::CyclePath;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;

/// A closed-loop experiment.
#[derive(Debug, Clone)]
pub struct ControlScenario {
    /// The nominal model (the controller's, and the plant's before perturbation).
    pub nominal: Chain,
    /// Start state.
    pub start: State,
    /// Feed-forward torque, N m.
    pub tau0: f64,
    /// Torque whose nominal path is the desired path, N m (usually `tau0`).
    pub desired_torque: f64,
    /// PID gains.
    pub gains: Gains,
    /// Engage and hold angles of the PID, rad.
    pub engage_angle: f64,
    /// See [`RadialPid::hold_angle`].
    pub hold_angle: f64,
    /// Parameter error and noise.
    pub uncertainty: Uncertainty,
    /// Seed of the perturbation and the noise.
    pub seed: u64,
    /// The loop.
    pub loop_options: LoopOptions,
    /// A target point, m: the error there and the miss distance are reported.
    pub target: Option<[f64; 2]>,
    /// Otherwise (or also), a polar angle swept (rad, in the direction of
    /// motion) where the radial error is reported.
    pub watch_angle: Option<f64>,
    /// Convergence threshold on |e|, m.
    pub threshold: f64,
}

/// Figures of one loop run.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LoopSummary {
    /// First swept angle after which |r - r_d| < threshold up to 170 deg, rad.
    pub convergence_angle: Option<f64>,
    /// RMS of r - r_d from the convergence angle to 170 deg, m.
    pub rms_after_convergence: Option<f64>,
    /// r - r_d at the watched angle (the target's, or `watch_angle`), m.
    pub error_at_watch: Option<f64>,
    /// Smallest distance from the TCP path to the target, m.
    pub miss_distance: Option<f64>,
    /// TCP where the path passed the watched angle, m.
    pub passage: Option<[f64; 2]>,
    /// Torque commanded at the last tick, N m.
    pub final_torque: f64,
    /// Whether the first cycle completed.
    pub completed: bool,
}

/// The closed and the open loop of one scenario.
#[derive(Debug, Clone)]
pub struct ControlOutcome {
    /// Closed-loop figures.
    pub closed: LoopSummary,
    /// Open-loop figures under the same plant and noise.
    pub open: LoopSummary,
    /// Closed-loop record (ticks and dense path).
    pub closed_record: LoopRecord,
    /// Open-loop record.
    pub open_record: LoopRecord,
    /// The desired (nominal) path.
    pub desired: CyclePath,
    /// The PID as configured (for `desired_radius`).
    pub pid: RadialPid,
    /// The plant's masses and damping.
    pub plant: Chain,
}

fn summarize(
    rec: &LoopRecord,
    pid: &RadialPid,
    s: &ControlScenario,
    watch: Option<f64>,
) -> LoopSummary {
    let path = rec.path.as_ref().expect("the loop records its path");
    let conv = convergence_angle(path, pid, s.threshold);
    let sign = pid.tau0.signum();
    let rms = conv.and_then(|c| {
        let (mut sum, mut n) = (0.0, 0usize);
        for i in 0..path.len() {
            let a = sign * path.phi[i];
            if a >= c && a <= CONVERGENCE_WINDOW_END {
                if let Some(rd) = pid.desired_radius(path.phi[i]) {
                    sum += (path.r(i) - rd).powi(2);
                    n += 1;
                }
            }
        }
        (n > 0).then(|| (sum / n as f64).sqrt())
    });
    let error_at_watch = rec.passage.and_then(|p| {
        let a = watch?;
        Some(p.tcp[0].hypot(p.tcp[1]) - pid.desired_radius(sign * a)?)
    });
    let miss_distance = s
        .target
        .map(|t| polyline_distance(t, (0..path.len()).map(|i| [path.x[i], path.y[i]])));
    LoopSummary {
        convergence_angle: conv,
        rms_after_convergence: rms,
        error_at_watch,
        miss_distance,
        passage: rec.passage.map(|p| p.tcp),
        final_torque: rec.ticks.last().map_or(pid.tau0, |t| t.command),
        completed: rec.completed,
    }
}

/// Run the closed loop and the open loop of `s` on the same perturbed plant
/// with the same noise sequence.
pub fn evaluate(s: &ControlScenario) -> Result<ControlOutcome> {
    if s.tau0 == 0.0 || s.desired_torque == 0.0 || s.tau0.signum() != s.desired_torque.signum() {
        return Err(Error::InvalidOption {
            field: "desired_torque",
            value: s.desired_torque,
            requirement: "must be non-zero and of the same sign as the feed-forward torque",
        });
    }
    if !(s.threshold.is_finite() && s.threshold > 0.0) {
        return Err(Error::InvalidOption {
            field: "threshold",
            value: s.threshold,
            requirement: "must be positive (m)",
        });
    }
    let desired =
        super::spec::desired_path(&s.nominal, &s.start, s.desired_torque, &s.loop_options)?;
    let mut pid = RadialPid::new(s.tau0, &desired, s.gains, s.loop_options.tau_max);
    pid.engage_angle = s.engage_angle;
    pid.hold_angle = s.hold_angle;
    // The target's polar angle swept from the start in the direction of motion.
    let watch = match s.target {
        Some(t) => {
            let a0 = crate::analysis::path::start_polar(&s.nominal, &s.start).1;
            let at = crate::dynamics::kinematics::polar(t).1;
            Some((s.tau0.signum() * (at - a0)).rem_euclid(std::f64::consts::TAU))
        }
        None => s.watch_angle,
    };
    let mut rng = rng_for(s.seed, 0);
    let plant = s.uncertainty.perturb(&s.nominal, &mut rng)?;
    let mut rng_open = rng.clone();
    let mut lo = s.loop_options;
    lo.path_spacing = Some(lo.path_spacing.unwrap_or(1e-4));
    let signed_watch = watch.map(|a| s.tau0.signum() * a);
    let closed_record = run_loop(
        &plant,
        &s.start,
        &mut pid.clone(),
        s.tau0,
        &s.uncertainty,
        &mut rng,
        signed_watch,
        &lo,
    )?;
    let mut open = OpenLoop { tau0: s.tau0 };
    let open_record = run_loop(
        &plant,
        &s.start,
        &mut open,
        s.tau0,
        &s.uncertainty,
        &mut rng_open,
        signed_watch,
        &lo,
    )?;
    Ok(ControlOutcome {
        closed: summarize(&closed_record, &pid, s, watch),
        open: summarize(&open_record, &pid, s, watch),
        closed_record,
        open_record,
        desired,
        pid,
        plant,
    })
}
