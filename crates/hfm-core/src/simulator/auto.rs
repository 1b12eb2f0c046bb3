//! When `auto` switches between the explicit and the implicit method.
//!
//! - **To the implicit method** when Hairer's stiffness test fires in DOP853
//!   *and* the dominant eigenvalue of the Jacobian
//!   ([`crate::integrate::spectrum`]) is a decaying mode (within 45 deg of the
//!   negative real axis) that limits the step (`h |lambda| >= 3`). A fast
//!   oscillation also puts DOP853's step on its stability boundary, but the
//!   implicit method must resolve it just as finely (the spinning rig); then
//!   the test's history is cleared and the next check waits twice as long.
//! - **Back to the explicit method** when, checked after
//!   [`BACK_CHECK_STEPS`] implicit steps and then at doubling intervals (up to
//!   [`MAX_COOLDOWN`]), the implicit step `h` has
//!   `h |lambda| < 2`: DOP853 is stable at that step (its stability interval
//!   on the real axis reaches about -6.1), so its order 8 is the better buy.
//!
//! Every switch is recorded with its time and the method switched to.

use crate::integrate::spectrum::{dominant_eigenvalue, Eigenvalue, SpectrumWork};
use crate::integrate::OdeSystem;
use crate::simulator::Method;

/// Implicit steps between checks for going back to the explicit method.
pub(crate) const BACK_CHECK_STEPS: u64 = 50;
/// Least `h |lambda|` of a dominant decaying mode that makes a switch worth it.
const SWITCH_TO_IMPLICIT: f64 = 3.0;
/// Largest `h |lambda|` at which DOP853 takes over the implicit method's step.
const SWITCH_TO_EXPLICIT: f64 = 2.0;
/// Longest wait between two checks, steps.
const MAX_COOLDOWN: u64 = 4096;

/// A change of method during a run.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Switch {
    /// When, s.
    pub t: f64,
    /// The method switched to.
    pub to: Method,
    /// The dominant eigenvalue of the Jacobian that decided it, `[re, im]`, 1/s.
    pub eigenvalue: [f64; 2],
}

/// The switching state of one run.
#[derive(Debug, Clone)]
pub(crate) struct AutoSwitch {
    work: SpectrumWork,
    switches: Vec<Switch>,
    /// No check for going implicit before this many accepted steps.
    next_check: u64,
    cooldown: u64,
    /// Implicit steps since the last check for going back.
    implicit_steps: u64,
    /// Implicit steps between two checks for going back.
    back_interval: u64,
    /// Right-hand-side evaluations spent on eigenvalue estimates.
    pub(crate) evaluations: u64,
}

impl AutoSwitch {
    pub(crate) fn new(dim: usize) -> Self {
        Self {
            work: SpectrumWork::new(dim),
            switches: Vec::new(),
            next_check: 0,
            cooldown: 64,
            implicit_steps: 0,
            back_interval: BACK_CHECK_STEPS,
            evaluations: 0,
        }
    }

    pub(crate) fn switches(&self) -> &[Switch] {
        &self.switches
    }

    fn estimate<S: OdeSystem>(&mut self, sys: &mut S, t: f64, y: &[f64]) -> Eigenvalue {
        let (ev, evals) = dominant_eigenvalue(sys, &mut self.work, t, y);
        self.evaluations += evals;
        ev
    }

    /// DOP853's stiffness test fired after `steps` accepted steps with the
    /// step `h`: switch to the implicit method?
    pub(crate) fn go_implicit<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        steps: u64,
    ) -> bool {
        if steps < self.next_check {
            return false;
        }
        let ev = self.estimate(sys, t, y);
        if ev.dissipative() && h * ev.modulus() >= SWITCH_TO_IMPLICIT {
            self.record(t, Method::STIFF, ev);
            self.implicit_steps = 0;
            self.back_interval = BACK_CHECK_STEPS;
            true
        } else {
            self.next_check = steps + self.cooldown;
            self.cooldown = (2 * self.cooldown).min(MAX_COOLDOWN);
            false
        }
    }

    /// One more implicit step of size `h`: go back to the explicit method?
    pub(crate) fn go_explicit<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
    ) -> bool {
        self.implicit_steps += 1;
        if self.implicit_steps < self.back_interval {
            return false;
        }
        self.implicit_steps = 0;
        let ev = self.estimate(sys, t, y);
        if h * ev.modulus() < SWITCH_TO_EXPLICIT {
            self.record(t, Method::Dop853, ev);
            self.next_check = 0;
            self.cooldown = 64;
            true
        } else {
            self.back_interval = (2 * self.back_interval).min(MAX_COOLDOWN);
            false
        }
    }

    fn record(&mut self, t: f64, to: Method, ev: Eigenvalue) {
        self.switches.push(Switch {
            t,
            to,
            eigenvalue: [ev.re, ev.im],
        });
    }
}
