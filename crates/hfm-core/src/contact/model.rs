//! The pegs and the contact law's parameters, with their checks, and the
//! damping ratio that gives a chosen coefficient of restitution.

use crate::error::{Error, Result};

/// A round peg fixed in the plane of the chain (frame of MODEL.md: the motor
/// axis at the origin, y up).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Peg {
    /// Centre, x, m.
    pub x: f64,
    /// Centre, y, m.
    pub y: f64,
    /// Radius, m.
    pub radius: f64,
}

impl Peg {
    /// A peg at `(x, y)` (m) of radius `radius` (m).
    pub fn new(x: f64, y: f64, radius: f64) -> Self {
        Self { x, y, radius }
    }

    /// Check the centre (finite) and the radius (positive, finite).
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [("obstacle.x", self.x), ("obstacle.y", self.y)] {
            if !v.is_finite() {
                return Err(Error::InvalidOption {
                    field,
                    value: v,
                    requirement: "must be finite (m)",
                });
            }
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(Error::InvalidOption {
                field: "obstacle.radius",
                value: self.radius,
                requirement: "must be positive and finite (m)",
            });
        }
        Ok(())
    }
}

/// The pegs around a chain and the contact law between them and the links
/// ([`crate::Chain::with_obstacles`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacles {
    /// The pegs, in the order given (numbered from 1 in messages).
    pub pegs: Vec<Peg>,
    /// The contact law.
    pub contact: ContactModel,
}

/// The smallest coefficient of restitution the contact law can give: that
/// of critical damping, `e^-2` ([`damping_ratio`]).
pub const MIN_RESTITUTION: f64 = 0.135_335_283_236_612_7;

/// The contact law between the links and the pegs ([`super`]): a stiff
/// spring-damper along the normal that can push and never pull.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ContactModel {
    /// Normal stiffness `k`, N/m. The default 1e7 keeps the penetration
    /// below 1e-5 m for normal forces up to 100 N.
    pub stiffness: f64,
    /// Coefficient of restitution `e` of a normal impact, in
    /// `[MIN_RESTITUTION, 1)`; the default is the smallest (critical damping).
    pub restitution: f64,
    /// Half-thickness of the links, m (they are capsules of this radius
    /// around their axes; 0: segments).
    pub link_radius: f64,
    /// Coefficient of Coulomb friction `mu` between the links and the pegs
    /// (0: frictionless, the default).
    pub friction: f64,
    /// The stiction speed `v_s` of the regularised friction law, m/s
    /// ([`super`]): below it the friction force grows linearly with the
    /// slip speed, so a contact held inside the friction cone creeps at
    /// `v_s atanh(f_t / (mu f_n))` instead of sticking exactly.
    pub stiction_speed: f64,
}

impl Default for ContactModel {
    fn default() -> Self {
        Self {
            stiffness: 1e7,
            restitution: MIN_RESTITUTION,
            link_radius: 0.0,
            friction: 0.0,
            stiction_speed: 1e-4,
        }
    }
}

impl ContactModel {
    /// Check every field, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        if !(self.stiffness.is_finite() && self.stiffness > 0.0) {
            return Err(Error::InvalidOption {
                field: "contact_stiffness",
                value: self.stiffness,
                requirement: "must be positive and finite (N/m)",
            });
        }
        // A little below e^-2 is allowed for the rounding of the constant.
        if !(self.restitution >= MIN_RESTITUTION - 1e-12 && self.restitution < 1.0) {
            return Err(Error::InvalidOption {
                field: "restitution",
                value: self.restitution,
                requirement: "must lie in [0.1353, 1): a contact that cannot pull rebounds \
                              at least e^-2 at critical damping (docs/obstacles.md)",
            });
        }
        if !(self.link_radius.is_finite() && self.link_radius >= 0.0) {
            return Err(Error::InvalidOption {
                field: "link_radius",
                value: self.link_radius,
                requirement: "must be non-negative and finite (m)",
            });
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(Error::InvalidOption {
                field: "friction",
                value: self.friction,
                requirement: "must be non-negative and finite (a coefficient of friction)",
            });
        }
        if !(self.stiction_speed.is_finite() && self.stiction_speed > 0.0) {
            return Err(Error::InvalidOption {
                field: "stiction_speed",
                value: self.stiction_speed,
                requirement: "must be positive and finite (m/s)",
            });
        }
        Ok(())
    }
}

/// The restitution of the one-mass contact `m x'' = -max(0, k x + c x')`
/// (`x` the penetration, entered at `x' = v > 0`) at the damping ratio
/// `zeta = c / (2 sqrt(k m))`: the exit speed over the entry speed, where the
/// exit is the moment the force falls to zero. Solved in closed form
/// (time in units of `1/omega`, `omega = sqrt(k/m)`):
///
/// - `zeta < 1`: `x = e^{-zeta t} sin(w t)/w`, `w = sqrt(1 - zeta^2)`; the
///   force vanishes at `w t = atan2(2 zeta w, 2 zeta^2 - 1)`;
/// - `zeta = 1`: `x = t e^{-t}`, exit at `t = 2`, `e = e^-2`;
/// - `zeta > 1`: the roots `r = -zeta +- s`, `s = sqrt(zeta^2 - 1)`; exit at
///   `t = ln A / (2 s)`, `A = (1 - 2 zeta^2 - 2 zeta s) / (1 - 2 zeta^2 + 2 zeta s)`.
///
/// It falls from 1 at `zeta = 0` to `e^-2` at `zeta = 1` (and on towards 0
/// only as `zeta` grows without bound, which would make the equations stiff).
pub fn restitution_of(zeta: f64) -> f64 {
    if zeta <= 0.0 {
        return 1.0;
    }
    if (zeta - 1.0).abs() < 1e-9 {
        return MIN_RESTITUTION;
    }
    if zeta < 1.0 {
        let w = (1.0 - zeta * zeta).sqrt();
        let phase = (2.0 * zeta * w).atan2(2.0 * zeta * zeta - 1.0);
        let t = phase / w;
        let v = (-zeta * t).exp() * (phase.cos() - zeta * phase.sin() / w);
        -v
    } else {
        let s = (zeta * zeta - 1.0).sqrt();
        let (r1, r2) = (-zeta + s, -zeta - s);
        let a =
            (1.0 - 2.0 * zeta * zeta - 2.0 * zeta * s) / (1.0 - 2.0 * zeta * zeta + 2.0 * zeta * s);
        let t = a.ln() / (2.0 * s);
        let v = (r1 * (r1 * t).exp() - r2 * (r2 * t).exp()) / (r1 - r2);
        -v
    }
}

/// The damping ratio in `(0, 1]` whose restitution ([`restitution_of`]) is
/// `e` (in `[MIN_RESTITUTION, 1)`), by bisection (the restitution falls
/// monotonically with the ratio).
pub fn damping_ratio(e: f64) -> f64 {
    if e <= MIN_RESTITUTION {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if restitution_of(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed form against a fine RK4 integration of the one-mass
    /// contact, from underdamped to overdamped.
    #[test]
    fn restitution_matches_the_integrated_one_mass_contact() {
        for zeta in [0.05, 0.2, 0.5, 0.8, 1.0, 1.5, 3.0] {
            let accel = |x: f64, v: f64| -(x + 2.0 * zeta * v).max(0.0);
            let (mut x, mut v, dt) = (0.0_f64, 1.0_f64, 1e-5);
            loop {
                let (k1x, k1v) = (v, accel(x, v));
                let (k2x, k2v) = (
                    v + 0.5 * dt * k1v,
                    accel(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v),
                );
                let (k3x, k3v) = (
                    v + 0.5 * dt * k2v,
                    accel(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v),
                );
                let (k4x, k4v) = (v + dt * k3v, accel(x + dt * k3x, v + dt * k3v));
                x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
                v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
                if x + 2.0 * zeta * v <= 0.0 {
                    break;
                }
            }
            let e = restitution_of(zeta);
            assert!(
                (e + v).abs() < 1e-4,
                "zeta {zeta}: closed form {e}, integrated {}",
                -v
            );
        }
    }

    #[test]
    fn damping_ratio_inverts_the_restitution() {
        for e in [0.2, 0.5, 0.9, 0.99] {
            let z = damping_ratio(e);
            assert!((restitution_of(z) - e).abs() < 1e-12, "e {e}: zeta {z}");
        }
        assert_eq!(damping_ratio(MIN_RESTITUTION), 1.0);
        assert!((restitution_of(1.0 - 1e-6) - MIN_RESTITUTION).abs() < 1e-5);
        assert!((restitution_of(1.0 + 1e-6) - MIN_RESTITUTION).abs() < 1e-5);
    }
}
