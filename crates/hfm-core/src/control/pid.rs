//! The paper's radial PID (Sec. IV, VI): the error is the TCP's radius minus
//! the desired path's radius at the measured polar angle.
//!
//! ```text
//!   e(t)   = r_measured - r_d(phi_measured)                        (m)
//!   u(t)   = sign(tau0) (Kp e + Ki int e dt + Kd de/dt)             (N m)
//!   tau(t) = clamp(tau0 + u, -tau_max, tau_max)
//! ```
//!
//! A TCP outside its desired path (`e > 0`) means the chain is too straight:
//! more torque in the direction of motion bends it more and pulls the TCP
//! inward, hence the sign of `tau0`. Units: `Kp` N m per m, `Ki` N m per m s,
//! `Kd` N m s per m. The integral is frozen while the output saturates
//! (conditional integration, the anti-windup).

use super::{Controller, Measurement};
use crate::analysis::CyclePath;

/// Step of the desired-radius table, rad (0.02 deg).
const PROFILE_STEP: f64 = std::f64::consts::TAU / 18000.0;

/// Default engage angle, rad (5 deg).
pub const DEFAULT_ENGAGE_ANGLE: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Default hold angle, rad (90 deg): past a quarter turn the radius of the
/// constant-torque paths hardly depends on the torque any more (they
/// converge towards their crossing near 180 deg), and radial feedback there
/// only feeds noise and overshoot into the motor. Measured: holding at 90
/// instead of 170 deg cuts the median error at 150 deg of the path-switching
/// scenario from 1.0 to 0.62 mm (`examples/acceptance_control.rs`).
pub const DEFAULT_HOLD_ANGLE: f64 = 90.0 * std::f64::consts::PI / 180.0;

/// End of the window in which convergence is judged, rad (170 deg): the
/// constant-torque family does not cross before it (MODEL.md, `hfm sweep`).
pub const CONVERGENCE_WINDOW_END: f64 = 170.0 * std::f64::consts::PI / 180.0;

/// PID gains of the radial loop.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Gains {
    /// Proportional gain, N m/m.
    pub kp: f64,
    /// Integral gain, N m/(m s).
    pub ki: f64,
    /// Derivative gain, N m s/m.
    pub kd: f64,
}

impl Gains {
    /// The paper's gains, Kp = 1, Ki = 0.1, read in SI units (N m per m).
    pub const PAPER: Gains = Gains {
        kp: 1.0,
        ki: 0.1,
        kd: 0.0,
    };
    /// hfm's defaults, Kp = 1.5, Ki = 0.15: the same median error as the
    /// paper's gains in the acceptance scenarios, with a smaller 90th
    /// percentile (1.1 vs 1.7 mm at 150 deg in the path switch).
    pub const DEFAULT: Gains = Gains {
        kp: 1.5,
        ki: 0.15,
        kd: 0.0,
    };
}

impl Default for Gains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The radial PID controller with a desired first-cycle path.
#[derive(Debug, Clone)]
pub struct RadialPid {
    /// Feed-forward (open-loop) torque, N m.
    pub tau0: f64,
    /// Gains.
    pub gains: Gains,
    /// Torque limit, N m (`f64::INFINITY`: none).
    pub tau_max: f64,
    /// The loop engages once the measured polar angle has swept this far in
    /// the direction of `tau0`, rad: before it the TCP twitches forward and
    /// dips back (MODEL.md), where a radial error means nothing.
    pub engage_angle: f64,
    /// Past this swept angle, rad, the loop holds its last command (see
    /// [`DEFAULT_HOLD_ANGLE`]); beyond about half a turn the paths even cross,
    /// and radial feedback would push the wrong way.
    pub hold_angle: f64,
    held: Option<f64>,
    last_command: f64,
    desired: Vec<f64>,
    integral: f64,
    last_error: Option<(f64, f64)>,
    last_output_saturated: bool,
}

impl RadialPid {
    /// A controller that holds the TCP on `desired` (a nominal first-cycle path).
    pub fn new(tau0: f64, desired: &CyclePath, gains: Gains, tau_max: f64) -> Self {
        Self {
            tau0,
            gains,
            tau_max,
            engage_angle: DEFAULT_ENGAGE_ANGLE,
            hold_angle: DEFAULT_HOLD_ANGLE,
            held: None,
            last_command: tau0,
            desired: desired.radius_profile(PROFILE_STEP),
            integral: 0.0,
            last_error: None,
            last_output_saturated: false,
        }
    }

    /// The desired radius at the swept polar angle `phi` (rad, in the
    /// direction of `tau0`), m; `None` before the main sweep or after the cycle.
    pub fn desired_radius(&self, phi: f64) -> Option<f64> {
        let a = self.tau0.signum() * phi;
        if a.is_nan() || a < 0.0 {
            return None;
        }
        let x = a / PROFILE_STEP;
        let i = x.floor() as usize;
        let (r0, r1) = (*self.desired.get(i)?, *self.desired.get(i + 1)?);
        let r = r0 + (x - i as f64) * (r1 - r0);
        r.is_finite().then_some(r)
    }
}

impl Controller for RadialPid {
    fn reset(&mut self) {
        self.integral = 0.0;
        self.last_error = None;
        self.last_output_saturated = false;
        self.held = None;
        self.last_command = self.tau0;
    }

    fn update(&mut self, m: &Measurement) -> (f64, Option<f64>, Option<f64>) {
        let swept = self.tau0.signum() * m.phi;
        if swept >= self.hold_angle || self.held.is_some() {
            let tau = *self.held.get_or_insert(self.last_command);
            return (tau, self.desired_radius(m.phi), None);
        }
        let engaged = swept >= self.engage_angle;
        let Some(rd) = self.desired_radius(m.phi).filter(|_| engaged) else {
            return (self.tau0.clamp(-self.tau_max, self.tau_max), None, None);
        };
        let e = m.r - rd;
        let de = match self.last_error {
            Some((t, e0)) if m.t > t => (e - e0) / (m.t - t),
            _ => 0.0,
        };
        if let Some((t, _)) = self.last_error {
            if !self.last_output_saturated {
                self.integral += e * (m.t - t);
            }
        }
        self.last_error = Some((m.t, e));
        let g = self.gains;
        let u = self.tau0.signum() * (g.kp * e + g.ki * self.integral + g.kd * de);
        let raw = self.tau0 + u;
        let tau = raw.clamp(-self.tau_max, self.tau_max);
        self.last_output_saturated = tau != raw;
        self.last_command = tau;
        (tau, Some(rd), Some(e))
    }
}
