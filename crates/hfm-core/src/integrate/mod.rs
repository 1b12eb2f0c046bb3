//! Time integration: an adaptive explicit Runge-Kutta of order 8 with dense
//! output ([`Dop853`]), L-stable diagonally implicit methods of order 4
//! (SDIRK4) and 5 (ESDIRK5(4)7L\[2\]SA2) whose implicit stages take the joint
//! damping implicitly in O(N) ([`Dirk`]), a fixed-step RK4 for
//! real-time loops ([`Rk4`]), and event location on the dense output
//! ([`event`]). Why these methods: `docs/design.md`.

mod dirk;
mod dirk_tableau;
mod dop853;
mod dop853_tableau;
pub mod event;
mod krylov;
mod rk4;
pub mod spectrum;

pub use dirk::Dirk;
pub use dop853::Dop853;
pub use rk4::Rk4;

use crate::error::{Error, Result};

/// A first-order system `y' = f(t, y)`.
pub trait OdeSystem {
    /// Dimension of `y`.
    fn dim(&self) -> usize;
    /// Write `f(t, y)` into `dy`.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]);
    /// How many leading components of `y` are angles that wind without bound
    /// (the chain's absolute link angles). Their error weight takes the
    /// relative tolerance of one radian rather than of the unwrapped angle:
    /// an angle is a point on a circle, and after 30 turns of a spinning chain
    /// (`|theta| ~ 200 rad`) a weight `rtol |theta|` would let each step err
    /// 200 times more than at the start.
    fn periodic(&self) -> usize {
        0
    }
    /// The longest step the system allows from `(t, y)`, s: the adaptive
    /// methods take no longer step, whatever their error estimate says.
    /// A system whose forces switch on abruptly uses it so that no step
    /// jumps over them (the chain among pegs: a step may not carry a link
    /// through a peg unseen, [`crate::contact`]). None by default.
    fn step_limit(&mut self, _t: f64, _y: &[f64]) -> f64 {
        f64::INFINITY
    }
    /// For a right-hand side with corners in time (a contact beginning or
    /// releasing, [`crate::contact`]): how far `(t, y)` lies inside the
    /// modes recorded by the last [`OdeSystem::commit_corners`]; positive
    /// while they hold, falling through zero at a corner. The simulator
    /// locates that zero on the dense output and cuts the step there, so
    /// that no step integrates across a corner (where the error estimate
    /// would be wrong). Infinite (no corners) by default.
    fn corner_margin(&mut self, _t: f64, _y: &[f64]) -> f64 {
        f64::INFINITY
    }
    /// Record the modes at `(t, y)`, where the next step starts.
    fn commit_corners(&mut self, _t: f64, _y: &[f64]) {}
}

/// A mechanical system `q' = v, v' = a(t, q, v)` with `y = [q, v]`, whose
/// stiffness is a linear damping `-B v` that the implicit method takes
/// implicitly (the chain's joint damping).
pub trait Mechanical: OdeSystem {
    /// Number of coordinates `n` (`dim() = 2 n`).
    fn coords(&self) -> usize {
        self.dim() / 2
    }
    /// The accelerations of an implicit stage: solve
    /// `(M(q) + hg B) a = F(t, q, v_stage) - B v_star`, where `F` is every force
    /// but the damping, so that with `v_stage = v_star + hg a` the result is
    /// the acceleration at `(q, v_stage)` with the damping at the new rate.
    #[allow(clippy::too_many_arguments)]
    fn stage_accel(
        &mut self,
        t: f64,
        q: &[f64],
        v_stage: &[f64],
        v_star: &[f64],
        hg: f64,
        a: &mut [f64],
    );
    /// `out = (M(q) + hg B)^{-1} B v`.
    fn damped_solve(&mut self, q: &[f64], v: &[f64], hg: f64, out: &mut [f64]);
}

/// Step-size control shared by the adaptive methods.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Tolerances {
    /// Relative tolerance per component.
    pub rtol: f64,
    /// Absolute tolerance per component (rad and rad/s for the chain).
    pub atol: f64,
    /// Largest step, s (`f64::INFINITY`: none; left out of, or `null` in,
    /// JSON and TOML, which have no infinity).
    #[cfg_attr(
        feature = "serde",
        serde(
            default = "step_limit::none",
            with = "step_limit",
            skip_serializing_if = "step_limit::is_none"
        )
    )]
    pub h_max: f64,
    /// First step, s (`None`: chosen automatically).
    pub h_init: Option<f64>,
}

/// `h_max` in text formats: infinity (no limit) as an absent or null field.
#[cfg(feature = "serde")]
mod step_limit {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn none() -> f64 {
        f64::INFINITY
    }

    pub fn is_none(v: &f64) -> bool {
        v.is_infinite() && *v > 0.0
    }

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if is_none(v) {
            s.serialize_none()
        } else {
            s.serialize_some(v)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

impl Default for Tolerances {
    /// Defaults that give a TCP error below 1e-8 m over 1 s of the paper's rig.
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-9,
            h_max: f64::INFINITY,
            h_init: None,
        }
    }
}

impl Tolerances {
    /// Check the values, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value, requirement| {
            Err(Error::InvalidOption {
                field,
                value,
                requirement,
            })
        };
        if !(self.rtol.is_finite() && self.rtol > 0.0 && self.rtol < 1.0) {
            return bad("rtol", self.rtol, "must lie in (0, 1)");
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return bad("atol", self.atol, "must be positive and finite");
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return bad("h_max", self.h_max, "must be positive (s)");
        }
        if let Some(h) = self.h_init {
            if !(h.is_finite() && h > 0.0) {
                return bad("h_init", h, "must be positive and finite (s)");
            }
        }
        Ok(())
    }

    /// Weight `atol + rtol max(|a|, |b|)` of one component in the error norm.
    #[inline]
    pub(crate) fn scale(&self, a: f64, b: f64) -> f64 {
        self.atol + self.rtol * a.abs().max(b.abs())
    }

    /// Weight of component `i` when the first `periodic` components are
    /// angles ([`OdeSystem::periodic`]): `atol + rtol` for those (a relative
    /// tolerance of one radian), [`Tolerances::scale`] for the others.
    #[inline]
    pub(crate) fn weight(&self, i: usize, periodic: usize, a: f64, b: f64) -> f64 {
        if i < periodic {
            self.atol + self.rtol
        } else {
            self.scale(a, b)
        }
    }
}

/// Counters of an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error too large, or a failed implicit iteration).
    pub rejected: u64,
    /// Right-hand side (or stage-solve) evaluations.
    pub evaluations: u64,
    /// Iterations of the implicit stage equations.
    pub iterations: u64,
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, o: Self) {
        self.steps += o.steps;
        self.rejected += o.rejected;
        self.evaluations += o.evaluations;
        self.iterations += o.iterations;
    }
}

/// RMS norm of `e` weighted by `tol.weight(i, periodic, a_i, b_i)`
/// (Hairer-Norsett-Wanner I, Eq. II.4.11).
pub(crate) fn weighted_rms(
    tol: &Tolerances,
    periodic: usize,
    e: &[f64],
    a: &[f64],
    b: &[f64],
) -> f64 {
    let s: f64 = e
        .iter()
        .zip(a.iter().zip(b))
        .enumerate()
        .map(|(i, (e, (a, b)))| (e / tol.weight(i, periodic, *a, *b)).powi(2))
        .sum();
    (s / e.len().max(1) as f64).sqrt()
}

/// Hairer's starting step (Hairer-Norsett-Wanner I, Sec. II.4, "automatic
/// step size selection"): `h` with `h^{p+1} max(|f'|, |y''|) ~ 0.01`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<S: OdeSystem>(
    sys: &mut S,
    tol: &Tolerances,
    order: i32,
    t: f64,
    y: &[f64],
    f0: &[f64],
    scratch_y: &mut [f64],
    scratch_f: &mut [f64],
) -> f64 {
    let periodic = sys.periodic();
    let d0 = weighted_rms(tol, periodic, y, y, y);
    let d1 = weighted_rms(tol, periodic, f0, y, y);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let h0 = h0.min(tol.h_max);
    for i in 0..y.len() {
        scratch_y[i] = y[i] + h0 * f0[i];
    }
    sys.rhs(t + h0, scratch_y, scratch_f);
    for i in 0..y.len() {
        scratch_y[i] = scratch_f[i] - f0[i];
    }
    let d2 = weighted_rms(tol, periodic, scratch_y, y, y) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / f64::from(order + 1))
    };
    (100.0 * h0).min(h1).min(tol.h_max)
}

/// One-step integrator with dense output over its last step.
pub trait Stepper<S: OdeSystem> {
    /// Short name of the method.
    fn name(&self) -> &'static str;
    /// Current time, s.
    fn t(&self) -> f64;
    /// Current state.
    fn y(&self) -> &[f64];
    /// Start (again) at `(t, y)`: after a change of the input, the derivative
    /// carried over from the last step is stale and is recomputed.
    fn restart(&mut self, sys: &mut S, t: f64, y: &[f64]);
    /// Take one accepted step that does not pass `t_limit`, and lands exactly on
    /// it when it would.
    fn step(&mut self, sys: &mut S, t_limit: f64) -> Result<()>;
    /// Start of the last accepted step.
    fn t_prev(&self) -> f64;
    /// The dense output of the last accepted step at `t` in `[t_prev, t]`.
    fn dense_into(&mut self, sys: &mut S, t: f64, out: &mut [f64]);
    /// Counters so far.
    fn stats(&self) -> Stats;
    /// The step size proposed for the next step, s.
    fn next_step(&self) -> f64;
    /// Whether the method found the problem stiff (explicit methods only).
    fn stiff(&self) -> bool {
        false
    }
}

/// Safety factor, and the bounds of the step-size ratio, of the controllers
/// (Hairer-Norsett-Wanner I, Eq. II.4.13).
pub(crate) const SAFETY: f64 = 0.9;
pub(crate) const FAC_MIN: f64 = 0.2;
pub(crate) const FAC_MAX: f64 = 6.0;

/// Clip the step so that it does not pass `t_limit`; if the remainder after
/// the step would be tiny, take it now. Returns `(h, lands_on_limit)`.
#[inline]
pub(crate) fn clip_step(t: f64, h: f64, t_limit: f64) -> (f64, bool) {
    let rest = t_limit - t;
    if h >= rest || rest - h <= 1e-12 * t.abs().max(rest) {
        (rest, true)
    } else {
        (h, false)
    }
}

/// Smallest step allowed at time `t` before [`Error::StepUnderflow`].
#[inline]
pub(crate) fn min_step(t: f64) -> f64 {
    16.0 * f64::EPSILON * t.abs().max(1e-3)
}
