//! The simulation driver of any [`Mechanical`] system: integrates it,
//! switches to the implicit method when the explicit one finds the problem
//! stiff and back when it no longer is ([`auto`]), lands exactly on requested
//! times ([`Simulator::advance_to`], for fixed-rate control loops), and
//! locates the user's events on the dense output after every step
//! ([`events`]).
//!
//! `Simulator` alone is `Simulator<ChainSystem>`, the free chain of the paper;
//! for chains ([`ChainSystem`] with any loads) it also tracks the TCP's
//! unwrapped polar angle and finds the end of the first cycle ([`chain`]).

use crate::error::{Error, Result};
use crate::integrate::{Dirk, Dop853, Mechanical, Rk4, Stats, Stepper, Tolerances};
use crate::system::ChainSystem;

mod auto;
mod chain;
mod events;
mod options;
mod polar;
use auto::AutoSwitch;
pub use auto::Switch;
use events::EventSet;
pub use events::{Direction, Event, EventFunction, EventHit};
pub use options::{Method, SolverOptions};
pub(crate) use polar::polar_of_point;
use polar::PolarTrack;
pub use polar::{FirstCycle, TcpPolar};

/// One per simulator, never in a collection: the size difference is harmless.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Solver {
    Dop853(Dop853),
    Dirk(Dirk),
    Rk4(Rk4),
}

macro_rules! with_solver {
    ($s:expr, $x:ident => $body:expr) => {
        match $s {
            Solver::Dop853($x) => $body,
            Solver::Dirk($x) => $body,
            Solver::Rk4($x) => $body,
        }
    };
}

/// The raw TCP polar angle and its rate of a state of the system.
type PolarOf<S> = fn(&S, &[f64]) -> (f64, f64);

/// Integrates one system from one state: DOP853, SDIRK4, ESDIRK5, RK4 or the
/// automatic switch between DOP853 and ESDIRK5 ([`Method`]), landing exactly on
/// requested times, and locating events ([`Event`]) on the dense output after
/// every step. `Simulator` alone is the free chain, `Simulator<ChainSystem>`
/// ([`Simulator::new`]); [`Simulator::with_chain`] takes a chain with loads
/// and [`Simulator::with_system`] any [`Mechanical`] system.
///
/// ```
/// use hfm_core::{Chain, Event, Simulator, SolverOptions, State};
///
/// let start = State::straight(3, 0.0);
/// let mut sim = Simulator::new(Chain::paper_rig(), &start, 0.05, &SolverOptions::default())?;
/// sim.add_event(Event::first_cycle(1.0));
/// let hit = sim.advance_until(5.0)?.expect("the first cycle ends within 5 s");
/// assert_eq!(sim.t(), hit.t);
/// assert!((sim.phi() - std::f64::consts::TAU).abs() < 1e-9);
/// # Ok::<(), hfm_core::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Simulator<S = ChainSystem> {
    sys: S,
    solver: Solver,
    opts: SolverOptions,
    /// Counters of solvers retired by a switch.
    retired: Stats,
    auto: AutoSwitch,
    /// The TCP's polar angle, tracked when `polar_of` is set (chains).
    polar: PolarTrack,
    polar_of: Option<PolarOf<S>>,
    dense: Vec<f64>,
    events: EventSet<S>,
    /// Where a terminal event cut the last step: the current time until the
    /// next step restarts the integrator there; the state is `cut_y`.
    cut: Option<f64>,
    cut_y: Vec<f64>,
    /// The state at the end of the step in which events are being located.
    y_end: Vec<f64>,
    /// `auto`'s switch decided after the last step, made at the start of the
    /// next one so that the last step's dense output stays valid.
    pending: Option<Method>,
    /// The system's corner margin ([`OdeSystem::corner_margin`]) where the
    /// current step starts; infinite for a system without corners.
    corner_last: f64,
}

impl<S: Mechanical> Simulator<S> {
    /// A simulator of the system `sys` from the state `y0` at `t = 0`. For a
    /// chain, [`Simulator::with_chain`] also tracks the TCP's polar angle.
    pub fn with_system(sys: S, y0: &[f64], opts: &SolverOptions) -> Result<Self> {
        opts.validate()?;
        if y0.len() != sys.dim() {
            return Err(Error::SizeMismatch {
                field: "y0",
                got: y0.len(),
                expected: sys.dim(),
            });
        }
        if let Some(index) = y0.iter().position(|v| !v.is_finite()) {
            return Err(Error::InvalidParameter {
                field: "y0",
                index,
                value: y0[index],
                requirement: "must be finite",
            });
        }
        Self::start(sys, y0, opts, None)
    }

    /// Track the TCP's polar angle with `polar_of` from now on (it counts
    /// from zero here).
    fn track_polar(&mut self, polar_of: PolarOf<S>) {
        self.polar = PolarTrack::new(polar_of(&self.sys, self.y()));
        self.polar_of = Some(polar_of);
    }

    /// Start at `t = 0` from the checked `y0`.
    fn start(
        mut sys: S,
        y0: &[f64],
        opts: &SolverOptions,
        polar_of: Option<PolarOf<S>>,
    ) -> Result<Self> {
        let dim = y0.len();
        let mut solver = match opts.method {
            Method::Auto | Method::Dop853 => Solver::Dop853(Dop853::new(dim, opts.tol)),
            Method::Sdirk4 | Method::Esdirk5 => {
                Solver::Dirk(implicit(opts.method, sys.coords(), opts.tol))
            }
            Method::Rk4 => Solver::Rk4(Rk4::new(dim, opts.step)?),
        };
        with_solver!(&mut solver, s => s.restart(&mut sys, 0.0, y0));
        sys.commit_corners(0.0, y0);
        let corner_last = sys.corner_margin(0.0, y0);
        let polar = PolarTrack::new(polar_of.map_or((0.0, 0.0), |f| f(&sys, y0)));
        Ok(Self {
            sys,
            solver,
            opts: *opts,
            retired: Stats::default(),
            auto: AutoSwitch::new(dim),
            polar,
            polar_of,
            dense: vec![0.0; dim],
            events: EventSet::new(),
            cut: None,
            cut_y: vec![0.0; dim],
            y_end: vec![0.0; dim],
            pending: None,
            corner_last,
        })
    }

    /// The system.
    pub fn system(&self) -> &S {
        &self.sys
    }
    /// Change the system from now on (its parameters, its loads): `change`
    /// gets it, then the integrator restarts from the current state.
    pub fn update_system(&mut self, change: impl FnOnce(&mut S)) {
        change(&mut self.sys);
        self.restart_here();
    }
    /// Current time, s.
    pub fn t(&self) -> f64 {
        match self.cut {
            Some(t) => t,
            None => with_solver!(&self.solver, s => Stepper::<S>::t(s)),
        }
    }
    /// Current state.
    pub fn y(&self) -> &[f64] {
        match self.cut {
            Some(_) => &self.cut_y,
            None => with_solver!(&self.solver, s => Stepper::<S>::y(s)),
        }
    }
    /// Start of the last step, s.
    pub fn t_prev(&self) -> f64 {
        with_solver!(&self.solver, s => Stepper::<S>::t_prev(s))
    }
    /// Name of the method in use now.
    pub fn method_name(&self) -> &'static str {
        match self.pending {
            Some(m) => m.name(),
            None => with_solver!(&self.solver, s => Stepper::<S>::name(s)),
        }
    }
    /// When `auto` first switched from the explicit to the implicit method, s.
    pub fn switched_at(&self) -> Option<f64> {
        self.auto
            .switches()
            .iter()
            .find(|s| s.to.implicit())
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
        s += with_solver!(&self.solver, x => Stepper::<S>::stats(x));
        s.evaluations += self.auto.evaluations;
        s
    }

    /// Add an event from the current state on; its index in
    /// [`EventHit::event`]. Several events may be added.
    pub fn add_event(&mut self, event: Event<S>) -> usize {
        let t = self.t();
        let y = match self.cut {
            Some(_) => &self.cut_y,
            None => with_solver!(&self.solver, s => Stepper::<S>::y(s)),
        };
        self.events.add(event, &self.sys, t, y)
    }
    /// The event of index `i`.
    pub fn event(&self, i: usize) -> Option<&Event<S>> {
        self.events.get(i)
    }
    /// The crossings found in the last step, in time order; a terminal one
    /// is the last and the step ends at it.
    pub fn events_in_step(&self) -> &[EventHit] {
        self.events.hits()
    }
    /// The terminal crossing that ended the last step, if one did.
    pub fn terminal_event(&self) -> Option<EventHit> {
        // From the hits, not from `cut`: a switch of method right after the
        // cut restarts the integrator there and clears it.
        self.events.hits().last().copied().filter(|h| h.terminal)
    }

    /// Restart the integrator from the current state (after a change of the
    /// input, or at a cut).
    fn restart_here(&mut self) {
        let t = self.t();
        if self.cut.take().is_none() {
            with_solver!(&self.solver, s => self.cut_y.copy_from_slice(Stepper::<S>::y(s)));
        }
        with_solver!(&mut self.solver, s => s.restart(&mut self.sys, t, &self.cut_y));
        self.sys.commit_corners(t, &self.cut_y);
        self.corner_last = self.sys.corner_margin(t, &self.cut_y);
    }

    /// Take one accepted step that ends at or before `t_limit` (s), or at a
    /// terminal event within it.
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
                    "the problem may be stiff: use the auto, esdirk5 or sdirk4 method, or raise max-steps"
                } else {
                    "loosen rtol/atol, shorten the run, or raise max-steps"
                },
            });
        }
        if let Some(method) = self.pending.take() {
            self.switch_to(method);
        }
        if let Some(t) = self.cut.take() {
            with_solver!(&mut self.solver, s => s.restart(&mut self.sys, t, &self.cut_y));
        }
        with_solver!(&mut self.solver, s => s.step(&mut self.sys, t_limit))?;
        self.after_step();
        let (corner, g_end) = self.locate_corner();
        if !self.events.is_empty() {
            self.locate_events(corner);
        }
        if let Some(tc) = corner {
            if self.cut.is_none() {
                self.cut_at(tc);
            }
        }
        // The next step starts at the step's end, in the same modes, or at
        // a cut (a corner or a terminal event), where they are taken anew.
        self.corner_last = g_end;
        if let (Some(t), true) = (self.cut, g_end.is_finite()) {
            self.sys.commit_corners(t, &self.cut_y);
            self.corner_last = self.sys.corner_margin(t, &self.cut_y);
        }
        if self.opts.method == Method::Auto {
            self.maybe_switch(stats.steps + 1);
        }
        Ok(())
    }

    /// An error unless `t` (s) is not before the current time.
    fn check_ahead(&self, t: f64) -> Result<()> {
        if t < self.t() {
            return Err(Error::Backwards {
                t: self.t(),
                target: t,
            });
        }
        Ok(())
    }

    /// Integrate up to exactly `t` (s), e.g. the next control tick. Terminal
    /// events cut the steps they fall in but do not stop it: use
    /// [`Simulator::advance_until`] to stop there.
    pub fn advance_to(&mut self, t: f64) -> Result<()> {
        self.check_ahead(t)?;
        while self.t() < t {
            self.step(t)?;
        }
        Ok(())
    }

    /// Integrate up to exactly `t` (s), or to the first terminal event before
    /// it, which is returned (the simulator then stands at the event).
    pub fn advance_until(&mut self, t: f64) -> Result<Option<EventHit>> {
        self.check_ahead(t)?;
        while self.t() < t {
            self.step(t)?;
            if let Some(hit) = self.terminal_event() {
                return Ok(Some(hit));
            }
        }
        Ok(None)
    }

    /// The system and its state at `t` within the last step, from the dense
    /// output ([`Simulator::dense_state`]).
    pub fn dense_with_system(&mut self, t: f64) -> (&S, &[f64]) {
        self.dense_state(t);
        (&self.sys, &self.dense)
    }

    /// The state at `t` within the last step, from the dense output.
    pub fn dense_state(&mut self, t: f64) -> &[f64] {
        if t == self.t() {
            let y = match self.cut {
                Some(_) => &self.cut_y,
                None => with_solver!(&self.solver, s => Stepper::<S>::y(s)),
            };
            self.dense.copy_from_slice(y);
        } else {
            with_solver!(&mut self.solver, s => s.dense_into(&mut self.sys, t, &mut self.dense));
        }
        &self.dense
    }

    /// Track the TCP's polar angle over the step just taken.
    fn after_step(&mut self) {
        if let Some(polar_of) = self.polar_of {
            let y = with_solver!(&self.solver, s => Stepper::<S>::y(s));
            let h = self.t() - self.t_prev();
            self.polar.advance(polar_of(&self.sys, y), h);
        }
    }

    /// If the system's corner margin fell through zero within the last
    /// step, the time it did (s), located like an event's crossing on the
    /// side past the corner; and the margin at the step's end.
    fn locate_corner(&mut self) -> (Option<f64>, f64) {
        let g0 = self.corner_last;
        if !g0.is_finite() {
            return (None, g0);
        }
        let Self {
            sys, solver, dense, ..
        } = self;
        let (t0, t1, g1) = with_solver!(&*solver, s => {
            let (t0, t1) = (Stepper::<S>::t_prev(s), Stepper::<S>::t(s));
            (t0, t1, sys.corner_margin(t1, Stepper::<S>::y(s)))
        });
        if !(g0 > 0.0 && g1 <= 0.0) {
            return (None, g1);
        }
        let tol = 1e-13 * t1.abs().max(1e-3);
        let tc = crate::integrate::event::illinois(
            |t| {
                with_solver!(&mut *solver, s => s.dense_into(sys, t, dense));
                sys.corner_margin(t, dense)
            },
            (t0, g0),
            (t1, g1),
            tol,
        );
        (Some(tc), g1)
    }

    /// Locate the events in the step just taken, up to the corner `corner`
    /// if one cuts it; cut it at a terminal one.
    fn locate_events(&mut self, corner: Option<f64>) {
        let Self {
            sys,
            solver,
            events,
            dense,
            y_end,
            ..
        } = self;
        let (t0, t1) = with_solver!(&mut *solver, s => {
            match corner {
                Some(tc) => s.dense_into(sys, tc, y_end),
                None => y_end.copy_from_slice(Stepper::<S>::y(s)),
            }
            (Stepper::<S>::t_prev(s), corner.unwrap_or(Stepper::<S>::t(s)))
        });
        let cut = events.locate(
            sys,
            (t0, t1),
            y_end,
            dense,
            |sys, t, out| with_solver!(&mut *solver, s => s.dense_into(sys, t, out)),
        );
        if let Some(tc) = cut {
            self.cut_at(tc);
        }
    }

    /// End the last step at `tc` (s), inside it.
    fn cut_at(&mut self, tc: f64) {
        let mut y = std::mem::take(&mut self.cut_y);
        with_solver!(&mut self.solver, s => s.dense_into(&mut self.sys, tc, &mut y));
        if let Some(polar_of) = self.polar_of {
            let now = polar_of(&self.sys, &y);
            let phi = self.polar.inside_step((self.t_prev(), self.t()), tc, now.0);
            self.polar.cut(phi, now);
        }
        self.events.cut(&self.sys, tc, &y);
        self.cut_y = y;
        self.cut = Some(tc);
    }

    /// `auto`'s decision after an accepted step ([`auto`]), carried out at the
    /// start of the next step.
    fn maybe_switch(&mut self, steps: u64) {
        // At the solver's step end, where its state is (after a cut too).
        let t = with_solver!(&self.solver, s => Stepper::<S>::t(s));
        let h = t - self.t_prev();
        let to_implicit = match &mut self.solver {
            Solver::Dop853(d) if Stepper::<S>::stiff(d) => {
                let y = Stepper::<S>::y(d);
                if self.auto.go_implicit(&mut self.sys, t, y, h, steps) {
                    true
                } else {
                    d.reset_stiffness();
                    false
                }
            }
            Solver::Dirk(s) => {
                let y = Stepper::<S>::y(s);
                if self.auto.go_explicit(&mut self.sys, t, y, h) {
                    self.pending = Some(Method::Dop853);
                }
                return;
            }
            _ => false,
        };
        if to_implicit {
            self.pending = Some(Method::STIFF);
        }
    }

    /// Hand the state and the step size over to a new solver of `method`.
    fn switch_to(&mut self, method: Method) {
        let n = self.sys.coords();
        let dim = self.sys.dim();
        let (t, y) = (self.t(), self.y().to_vec());
        let h = with_solver!(&self.solver, s => Stepper::<S>::next_step(s));
        self.retired += with_solver!(&self.solver, x => Stepper::<S>::stats(x));
        self.solver = if method.implicit() {
            let mut s = implicit(method, n, self.opts.tol);
            s.set_step(h);
            Solver::Dirk(s)
        } else {
            let mut d = Dop853::new(dim, self.opts.tol);
            d.set_step(h);
            Solver::Dop853(d)
        };
        self.cut = None;
        with_solver!(&mut self.solver, s => s.restart(&mut self.sys, t, &y));
    }
}

/// The integrator of the implicit `method` for `n` coordinates (ESDIRK5 for
/// any method but SDIRK4).
fn implicit(method: Method, n: usize, tol: Tolerances) -> Dirk {
    match method {
        Method::Sdirk4 => Dirk::sdirk4(n, tol),
        _ => Dirk::esdirk5(n, tol),
    }
}
