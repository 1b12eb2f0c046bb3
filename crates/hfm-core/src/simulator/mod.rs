//! The simulation driver: integrates the chain, switches to the implicit
//! method when the explicit one finds the problem stiff and back when it no
//! longer is ([`auto`]), lands exactly on
//! requested times ([`Simulator::advance_to`], for fixed-rate control loops),
//! tracks the TCP's unwrapped polar angle, and locates the end of the first
//! cycle on the dense output.

use crate::dynamics::kinematics::{polar, tcp, tcp_velocity, wrap_angle};
use crate::error::{Error, Result};
use crate::integrate::{event, Dop853, Rk4, Sdirk4, Stats, Stepper, Tolerances};
use crate::model::Chain;
use crate::state::State;
use crate::system::ChainSystem;
use std::f64::consts::TAU;

mod auto;
use auto::AutoSwitch;
pub use auto::Switch;

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Method {
    /// DOP853 while the problem is not stiff, SDIRK4 while it is (Hairer's
    /// stiffness test confirmed by the Jacobian's dominant eigenvalue).
    #[default]
    Auto,
    /// Explicit Dormand-Prince 8(5,3) only.
    Dop853,
    /// Implicit SDIRK4 only.
    Sdirk4,
    /// Fixed-step RK4 with step [`SolverOptions::step`].
    Rk4,
}

impl Method {
    /// The method's name as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::Dop853 => "dop853",
            Method::Sdirk4 => "sdirk4",
            Method::Rk4 => "rk4",
        }
    }
}

/// Options of the integration.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SolverOptions {
    /// The method.
    pub method: Method,
    /// Tolerances of the adaptive methods.
    pub tol: Tolerances,
    /// Step of the fixed-step method, s.
    pub step: f64,
    /// Largest number of accepted steps before the run stops with an error.
    pub max_steps: u64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            tol: Tolerances::default(),
            step: 1e-4,
            max_steps: 2_000_000,
        }
    }
}

impl SolverOptions {
    /// Check the values, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        self.tol.validate()?;
        if self.max_steps == 0 {
            return Err(Error::InvalidOption {
                field: "max_steps",
                value: 0.0,
                requirement: "must be at least 1",
            });
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(Error::InvalidOption {
                field: "step",
                value: self.step,
                requirement: "must be positive and finite (s)",
            });
        }
        Ok(())
    }
}

/// One per simulator, never in a collection: the size difference is harmless.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Solver {
    Dop853(Dop853),
    Sdirk4(Sdirk4),
    Rk4(Rk4),
}

macro_rules! with_solver {
    ($s:expr, $x:ident => $body:expr) => {
        match $s {
            Solver::Dop853($x) => $body,
            Solver::Sdirk4($x) => $body,
            Solver::Rk4($x) => $body,
        }
    };
}

/// The TCP's polar angle at the ends of the last step.
#[derive(Debug, Clone, Copy)]
struct PolarTrack {
    raw_prev: f64,
    raw: f64,
    phi_prev: f64,
    phi: f64,
    rate: f64,
    rate_prev: f64,
}

/// Integrates one chain from one state; see the module docs.
#[derive(Debug, Clone)]
pub struct Simulator {
    sys: ChainSystem,
    solver: Solver,
    opts: SolverOptions,
    /// Counters of solvers retired by a switch.
    retired: Stats,
    auto: AutoSwitch,
    polar: PolarTrack,
    dense: Vec<f64>,
}

/// TCP polar angle (rad, from -y, counter-clockwise) and its rate (rad/s).
fn polar_and_rate(chain: &Chain, y: &[f64]) -> (f64, f64) {
    let n = chain.links();
    let (theta, omega) = y.split_at(n);
    let p = tcp(chain, theta);
    let v = tcp_velocity(chain, theta, omega);
    let (r, a) = polar(p);
    let rate = if r > 0.0 {
        (p[0] * v[1] - p[1] * v[0]) / (r * r)
    } else {
        0.0
    };
    (a, rate)
}

/// The unwrapped change of the polar angle from `raw0` to `raw1`, choosing
/// the branch nearest to `estimate`.
fn unwrap_step(raw0: f64, raw1: f64, estimate: f64) -> f64 {
    let d = wrap_angle(raw1 - raw0);
    d + TAU * ((estimate - d) / TAU).round()
}

impl Simulator {
    /// A simulator of `chain` from `state` under the torque `tau` (N m).
    pub fn new(chain: Chain, state: &State, tau: f64, opts: &SolverOptions) -> Result<Self> {
        opts.validate()?;
        let n = chain.links();
        for (field, v) in [("theta0", &state.theta), ("omega0", &state.omega)] {
            if v.len() != n {
                return Err(Error::SizeMismatch {
                    field,
                    got: v.len(),
                    expected: n,
                });
            }
        }
        if !tau.is_finite() {
            return Err(Error::InvalidOption {
                field: "torque",
                value: tau,
                requirement: "must be finite (N m)",
            });
        }
        let mut sys = ChainSystem::new(chain, tau);
        let y0 = state.to_vector();
        let mut solver = match opts.method {
            Method::Auto | Method::Dop853 => Solver::Dop853(Dop853::new(2 * n, opts.tol)),
            Method::Sdirk4 => Solver::Sdirk4(Sdirk4::new(n, opts.tol)),
            Method::Rk4 => Solver::Rk4(Rk4::new(2 * n, opts.step)?),
        };
        with_solver!(&mut solver, s => s.restart(&mut sys, 0.0, &y0));
        let (raw, rate) = polar_and_rate(sys.chain(), &y0);
        Ok(Self {
            sys,
            solver,
            opts: *opts,
            retired: Stats::default(),
            auto: AutoSwitch::new(2 * n),
            polar: PolarTrack {
                raw_prev: raw,
                raw,
                phi_prev: 0.0,
                phi: 0.0,
                rate,
                rate_prev: rate,
            },
            dense: vec![0.0; 2 * n],
        })
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        self.sys.chain()
    }
    /// Current time, s.
    pub fn t(&self) -> f64 {
        with_solver!(&self.solver, s => Stepper::<ChainSystem>::t(s))
    }
    /// Current state `[theta, omega]`.
    pub fn y(&self) -> &[f64] {
        with_solver!(&self.solver, s => Stepper::<ChainSystem>::y(s))
    }
    /// Start of the last step, s.
    pub fn t_prev(&self) -> f64 {
        with_solver!(&self.solver, s => Stepper::<ChainSystem>::t_prev(s))
    }
    /// The motor torque, N m.
    pub fn torque(&self) -> f64 {
        self.sys.torque()
    }
    /// The TCP's polar angle swept since the start (unwrapped), rad.
    pub fn phi(&self) -> f64 {
        self.polar.phi
    }
    /// Name of the method in use now.
    pub fn method_name(&self) -> &'static str {
        with_solver!(&self.solver, s => Stepper::<ChainSystem>::name(s))
    }
    /// When `auto` first switched from the explicit to the implicit method, s.
    pub fn switched_at(&self) -> Option<f64> {
        self.auto
            .switches()
            .iter()
            .find(|s| s.to == Method::Sdirk4)
            .map(|s| s.t)
    }
    /// Every switch of method so far, in order.
    pub fn switches(&self) -> &[Switch] {
        self.auto.switches()
    }
    /// Counters of the whole run (eigenvalue estimates of `auto` included
    /// in the evaluations).
    pub fn stats(&self) -> Stats {
        let mut s = self.retired;
        s += with_solver!(&self.solver, x => Stepper::<ChainSystem>::stats(x));
        s.evaluations += self.auto.evaluations;
        s
    }

    /// Change the motor torque from now on (N m); the input is held constant
    /// between changes (zero-order hold).
    pub fn set_torque(&mut self, tau: f64) -> Result<()> {
        if !tau.is_finite() {
            return Err(Error::InvalidOption {
                field: "torque",
                value: tau,
                requirement: "must be finite (N m)",
            });
        }
        if tau != self.sys.torque() {
            self.sys.set_torque(tau);
            let (t, y) = (self.t(), self.y().to_vec());
            with_solver!(&mut self.solver, s => s.restart(&mut self.sys, t, &y));
        }
        Ok(())
    }

    /// Take one accepted step that ends at or before `t_limit` (s).
    pub fn step(&mut self, t_limit: f64) -> Result<()> {
        let stats = self.stats();
        if stats.steps >= self.opts.max_steps {
            let explicit = matches!(self.solver, Solver::Dop853(_) | Solver::Rk4(_));
            return Err(Error::StepBudget {
                max_steps: self.opts.max_steps,
                t: self.t(),
                t_end: t_limit,
                method: self.method_name(),
                advice: if explicit && self.opts.method != Method::Auto {
                    "the problem may be stiff: use the auto or sdirk4 method, or raise max-steps"
                } else {
                    "loosen rtol/atol, shorten the run, or raise max-steps"
                },
            });
        }
        with_solver!(&mut self.solver, s => s.step(&mut self.sys, t_limit))?;
        self.after_step();
        if self.opts.method == Method::Auto {
            self.maybe_switch(stats.steps + 1);
        }
        Ok(())
    }

    /// `auto`'s decision after an accepted step ([`auto`]).
    fn maybe_switch(&mut self, steps: u64) {
        let (t, h) = (self.t(), self.t() - self.t_prev());
        let to_implicit = match &mut self.solver {
            Solver::Dop853(d) if Stepper::<ChainSystem>::stiff(d) => {
                let y = Stepper::<ChainSystem>::y(d);
                if self.auto.go_implicit(&mut self.sys, t, y, h, steps) {
                    true
                } else {
                    d.reset_stiffness();
                    false
                }
            }
            Solver::Sdirk4(s) => {
                let y = Stepper::<ChainSystem>::y(s);
                if self.auto.go_explicit(&mut self.sys, t, y, h) {
                    self.switch_to(Method::Dop853);
                }
                return;
            }
            _ => false,
        };
        if to_implicit {
            self.switch_to(Method::Sdirk4);
        }
    }

    fn after_step(&mut self) {
        let (raw, rate) = polar_and_rate(self.sys.chain(), self.y());
        let h = self.t() - self.t_prev();
        let p = &mut self.polar;
        p.raw_prev = p.raw;
        p.phi_prev = p.phi;
        p.rate_prev = p.rate;
        p.phi += unwrap_step(p.raw, raw, 0.5 * h * (p.rate + rate));
        p.raw = raw;
        p.rate = rate;
    }

    /// Hand the state and the step size over to a new solver of `method`.
    fn switch_to(&mut self, method: Method) {
        let n = self.chain().links();
        let (t, y) = (self.t(), self.y().to_vec());
        let h = with_solver!(&self.solver, s => Stepper::<ChainSystem>::next_step(s));
        self.retired += with_solver!(&self.solver, x => Stepper::<ChainSystem>::stats(x));
        self.solver = if method == Method::Sdirk4 {
            let mut s = Sdirk4::new(n, self.opts.tol);
            s.set_step(h);
            Solver::Sdirk4(s)
        } else {
            let mut d = Dop853::new(2 * n, self.opts.tol);
            d.set_step(h);
            Solver::Dop853(d)
        };
        with_solver!(&mut self.solver, s => s.restart(&mut self.sys, t, &y));
    }

    /// Integrate up to exactly `t` (s), e.g. the next control tick.
    pub fn advance_to(&mut self, t: f64) -> Result<()> {
        if t < self.t() {
            return Err(Error::Backwards {
                t: self.t(),
                target: t,
            });
        }
        while self.t() < t {
            self.step(t)?;
        }
        Ok(())
    }

    /// The state `[theta, omega]` at `t` within the last step, from the dense output.
    pub fn dense_state(&mut self, t: f64) -> &[f64] {
        self.dense_view(t).1
    }

    /// The chain and its dense state at `t` within the last step.
    pub fn dense_view(&mut self, t: f64) -> (&Chain, &[f64]) {
        if t == self.t() {
            let y = with_solver!(&self.solver, s => Stepper::<ChainSystem>::y(s));
            self.dense.copy_from_slice(y);
        } else {
            with_solver!(&mut self.solver, s => s.dense_into(&mut self.sys, t, &mut self.dense));
        }
        (self.sys.chain(), &self.dense)
    }

    /// The unwrapped polar angle swept since the start at `t` within the last step, rad.
    pub fn phi_at(&mut self, t: f64) -> f64 {
        let (t0, t1) = (self.t_prev(), self.t());
        let p = self.polar;
        if t >= t1 {
            return p.phi;
        }
        let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        let (chain, y) = self.dense_view(t);
        let (raw, _) = polar_and_rate(chain, y);
        p.phi_prev + unwrap_step(p.raw_prev, raw, s * (p.phi - p.phi_prev))
    }

    /// If the first cycle (the polar angle advanced by 2 pi in the direction
    /// `sign`) ended within the last step, its time (s).
    pub fn first_cycle_in_step(&mut self, sign: f64) -> Option<f64> {
        self.angle_in_step(sign, TAU)
    }

    /// If `sign * phi` first rose through `angle` (rad) within the last step,
    /// the time it did (s), located on the dense output by the Illinois method.
    pub fn angle_in_step(&mut self, sign: f64, angle: f64) -> Option<f64> {
        let p = self.polar;
        let g0 = sign * p.phi_prev - angle;
        let g1 = sign * p.phi - angle;
        if !(g0 < 0.0 && g1 >= 0.0) {
            return None;
        }
        let (t0, t1) = (self.t_prev(), self.t());
        let tol = 1e-13 * t1.abs().max(1e-3);
        Some(event::illinois(
            |t| sign * self.phi_at(t) - angle,
            (t0, g0),
            (t1, g1),
            tol,
        ))
    }
}
