//! The JSON blocks that `control`, `montecarlo` and `rig run` share: the
//! spec as configured (feed-forward, PID, loop, uncertainty, watched angle).

use hfm_core::control::noise::Uncertainty;
use hfm_core::control::spec::{ControlSpec, Prepared};
use hfm_core::control::{Actuation, LoopOptions};
use hfm_core::State;
use serde::Serialize;

/// Where the feed-forward torque came from.
#[derive(Debug, Clone, Serialize)]
pub struct FeedForwardJson {
    /// N m.
    pub torque: f64,
    /// `"torque"` (the flag or its default) or `"reach"` (the target's).
    pub source: &'static str,
    /// The reach solution, for a target.
    pub reach: Option<ReachJson>,
    /// The torque plan played (`rig run --plan`): its segments.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan: Option<Vec<hfm_core::analysis::plan::Segment>>,
}

/// The reach solver's answer for a target.
#[derive(Debug, Clone, Serialize)]
pub struct ReachJson {
    /// Torque range searched, N m.
    pub torque_range: [f64; 2],
    /// Time of arrival, s.
    pub time: f64,
    /// Swept polar angle at arrival, deg (signed like the torque).
    pub phi_deg: f64,
    /// Radial miss of the nominal path at the target's polar angle, m.
    pub radial_miss: f64,
}

impl FeedForwardJson {
    /// Of a prepared spec.
    pub fn of(spec: &ControlSpec, p: &Prepared) -> Self {
        Self {
            torque: p.tau0,
            source: if p.reach.is_some() { "reach" } else { "torque" },
            reach: p.reach.as_ref().map(|best| ReachJson {
                torque_range: [spec.reach_range.0, spec.reach_range.1],
                time: best.time,
                phi_deg: best.phi.to_degrees(),
                radial_miss: best.distance,
            }),
            plan: None,
        }
    }

    /// Of a torque plan: its first torque, and its segments.
    pub fn of_plan(plan: &hfm_core::analysis::plan::TorquePlan) -> Self {
        Self {
            torque: plan.segments[0].torque,
            source: "plan",
            reach: None,
            plan: Some(plan.segments.clone()),
        }
    }
}

/// The PID as configured.
#[derive(Debug, Clone, Serialize)]
pub struct PidJson {
    /// Preset named by --gains, if any.
    pub preset: Option<&'static str>,
    /// N m/m.
    pub kp: f64,
    /// N m/(m s).
    pub ki: f64,
    /// N m s/m.
    pub kd: f64,
    /// deg.
    pub engage_deg: f64,
    /// deg.
    pub hold_deg: f64,
    /// m.
    pub threshold: f64,
}

impl PidJson {
    /// Of a spec and the name of its preset.
    pub fn of(s: &ControlSpec, preset: Option<&'static str>) -> Self {
        Self {
            preset,
            kp: s.gains.kp,
            ki: s.gains.ki,
            kd: s.gains.kd,
            engage_deg: s.engage_angle.to_degrees(),
            hold_deg: s.hold_angle.to_degrees(),
            threshold: s.threshold,
        }
    }
}

/// The loop as configured.
#[derive(Debug, Clone, Serialize)]
pub struct LoopJson {
    /// Hz.
    pub rate: f64,
    /// Ticks.
    pub delay_ticks: usize,
    /// `"continuous"` or `"impulse"`.
    pub actuation: &'static str,
    /// s (null: continuous).
    pub pulse_width: Option<f64>,
    /// N m.
    pub tau_max: f64,
    /// s; null: to the end of the first cycle.
    pub duration: Option<f64>,
    /// Cap of the first cycle, s.
    pub max_duration: Option<f64>,
}

impl LoopJson {
    /// Of the loop's options.
    pub fn of(o: &LoopOptions) -> Self {
        let (actuation, pulse_width) = match o.actuation {
            Actuation::Continuous => ("continuous", None),
            Actuation::Impulse { width } => ("impulse", Some(width)),
        };
        Self {
            rate: o.rate,
            delay_ticks: o.delay_ticks,
            actuation,
            pulse_width,
            tau_max: o.tau_max,
            duration: (!o.until_first_cycle).then_some(o.duration),
            max_duration: o.until_first_cycle.then_some(o.duration),
        }
    }
}

/// The uncertainty.
#[derive(Debug, Clone, Serialize)]
pub struct UncertaintyJson {
    /// Relative, uniform +-.
    pub param_error: f64,
    /// Relative, Gaussian.
    pub torque_noise: f64,
    /// Relative, Gaussian, per coordinate.
    pub measurement_noise: f64,
    /// m, Gaussian, per coordinate.
    pub mocap_noise: f64,
    /// Seed.
    pub seed: u64,
}

impl UncertaintyJson {
    /// Of an uncertainty and its seed.
    pub fn of(u: &Uncertainty, seed: u64) -> Self {
        Self {
            param_error: u.param_error,
            torque_noise: u.torque_noise,
            measurement_noise: u.measurement_noise,
            mocap_noise: u.measurement_noise_abs,
            seed,
        }
    }
}

/// The watched angle.
#[derive(Debug, Clone, Serialize)]
pub struct WatchJson {
    /// Swept polar angle, deg (in the direction of motion).
    pub angle_deg: f64,
    /// `"target"` or `"--watch-deg"`.
    pub from: &'static str,
    /// The target, m.
    pub target: Option<[f64; 2]>,
}

impl WatchJson {
    /// Of a spec and its resolved watched angle (rad).
    pub fn of(s: &ControlSpec, angle: f64) -> Self {
        let target = s.target();
        Self {
            angle_deg: angle.to_degrees(),
            from: if target.is_some() {
                "target"
            } else {
                "--watch-deg"
            },
            target,
        }
    }
}

/// The start of a run.
#[derive(Debug, Clone, Serialize)]
pub struct StartJson {
    /// Link angles, rad.
    pub theta0: Vec<f64>,
    /// Link rates, rad/s.
    pub omega0: Vec<f64>,
}

impl StartJson {
    /// Of a state.
    pub fn of(s: &State) -> Self {
        Self {
            theta0: s.theta.clone(),
            omega0: s.omega.clone(),
        }
    }
}
