//! Events: functions `g(t, y)` whose sign changes the simulator locates on
//! the dense output after every accepted step.
//!
//! A step `[t0, t1]` crosses an event when `g(t0) < 0 <= g(t1)` (rising) or
//! `g(t0) > 0 >= g(t1)` (falling); the crossing is then located by the
//! Illinois method ([`crate::integrate::event::illinois`]) on the dense
//! output, to `1e-13 max(|t1|, 1e-3)` s, on the side past the root, so that
//! the next step starts with `g` of the new sign and does not find the same
//! crossing again. A sign change and back within one step is missed: bound
//! the step ([`crate::Tolerances::h_max`]) below the shortest excursion.
//!
//! The crossings of one step are reported in time order
//! ([`crate::Simulator::events_in_step`]). A *terminal* event cuts the step
//! at its crossing: the state there becomes the simulator's current state
//! (`t()`, `y()`), the dense output still covers `[t_prev, t]`, crossings after
//! it are dropped (the next step integrates that stretch again from the cut),
//! and the integrator restarts from the cut at the next step.

use crate::integrate::event::illinois;

/// Which sign changes of `g` count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Direction {
    /// From negative to zero or positive.
    Rising,
    /// From positive to zero or negative.
    Falling,
    /// Either.
    #[default]
    Either,
}

impl Direction {
    /// `Some(rising)` if `g0 -> g1` is a crossing of this direction.
    fn crossing(self, g0: f64, g1: f64) -> Option<bool> {
        let rising = g0 < 0.0 && g1 >= 0.0;
        let falling = g0 > 0.0 && g1 <= 0.0;
        match self {
            Direction::Rising => rising.then_some(true),
            Direction::Falling => falling.then_some(false),
            Direction::Either => (rising || falling).then_some(rising),
        }
    }
}

/// An event function of the system `S`, with a history if it needs one (an
/// unwrapped angle): the simulator calls `start` once, `accepted` after every
/// accepted step, `cut` when a terminal event shortens the step, and `value`
/// at the step's end and inside it.
pub trait EventFunction<S>: Send {
    /// `g` at the time `t` (s) and state `y` of the last step given to
    /// [`EventFunction::accepted`] (its end, or a dense state inside it).
    fn value(&mut self, sys: &S, t: f64, y: &[f64]) -> f64;
    /// The event was added to a simulator at `(t, y)`.
    fn start(&mut self, _sys: &S, _t: f64, _y: &[f64]) {}
    /// An accepted step `[t0, t1]` ended at `y1`; called before `value` on it.
    fn accepted(&mut self, _sys: &S, _t0: f64, _t1: f64, _y1: &[f64]) {}
    /// A terminal event cut the last step: it now ends at `(t, y)`.
    fn cut(&mut self, _sys: &S, _t: f64, _y: &[f64]) {}
}

/// `g(t, y)` as a closure: no history.
#[derive(Clone)]
struct StateFunction<G>(G);

impl<S, G: FnMut(f64, &[f64]) -> f64 + Send> EventFunction<S> for StateFunction<G> {
    fn value(&mut self, _sys: &S, t: f64, y: &[f64]) -> f64 {
        (self.0)(t, y)
    }
}

/// An [`EventFunction`] that can be cloned behind a box (the simulator is
/// `Clone`).
trait BoxedFunction<S>: EventFunction<S> {
    fn clone_box(&self) -> Box<dyn BoxedFunction<S>>;
}

impl<S, T: EventFunction<S> + Clone + 'static> BoxedFunction<S> for T {
    fn clone_box(&self) -> Box<dyn BoxedFunction<S>> {
        Box::new(self.clone())
    }
}

/// An event: its function, direction and whether it ends the run.
pub struct Event<S> {
    function: Box<dyn BoxedFunction<S>>,
    direction: Direction,
    terminal: bool,
    name: &'static str,
    /// `g` at the end of the last step.
    last: f64,
}

impl<S> Clone for Event<S> {
    fn clone(&self) -> Self {
        Self {
            function: self.function.clone_box(),
            direction: self.direction,
            terminal: self.terminal,
            name: self.name,
            last: self.last,
        }
    }
}

impl<S> std::fmt::Debug for Event<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Event")
            .field("name", &self.name)
            .field("direction", &self.direction)
            .field("terminal", &self.terminal)
            .finish_non_exhaustive()
    }
}

impl<S> Event<S> {
    /// The event `g(t, y) = 0` (t in s, `y` the state), either direction,
    /// not terminal.
    pub fn new(g: impl FnMut(f64, &[f64]) -> f64 + Clone + Send + 'static) -> Self {
        Self::with_function(StateFunction(g))
    }

    /// The event of an [`EventFunction`] (one that reads the system or keeps
    /// a history), either direction, not terminal.
    pub fn with_function(function: impl EventFunction<S> + Clone + 'static) -> Self {
        Self {
            function: Box::new(function),
            direction: Direction::Either,
            terminal: false,
            name: "event",
            last: f64::NAN,
        }
    }

    /// Count only the crossings in `direction`.
    pub fn direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    /// Whether a crossing ends the step there (module docs).
    pub fn terminal(mut self, terminal: bool) -> Self {
        self.terminal = terminal;
        self
    }

    /// A name for reports and `Debug`.
    pub fn named(mut self, name: &'static str) -> Self {
        self.name = name;
        self
    }

    /// Its name.
    pub fn name(&self) -> &'static str {
        self.name
    }
    /// Which crossings count.
    pub fn crossing_direction(&self) -> Direction {
        self.direction
    }
    /// Whether it cuts the step at a crossing.
    pub fn is_terminal(&self) -> bool {
        self.terminal
    }
}

/// A crossing located within the last step.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EventHit {
    /// Which event: its index in the order of [`crate::Simulator::add_event`].
    pub event: usize,
    /// When, s.
    pub t: f64,
    /// `true` if `g` rose through zero, `false` if it fell.
    pub rising: bool,
    /// Whether the event is terminal (then this is the last hit of the step).
    pub terminal: bool,
}

/// The events of one simulator and the crossings of its last step.
#[derive(Debug, Clone)]
pub(crate) struct EventSet<S> {
    events: Vec<Event<S>>,
    hits: Vec<EventHit>,
}

impl<S> EventSet<S> {
    pub(crate) fn new() -> Self {
        Self {
            events: Vec::new(),
            hits: Vec::new(),
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.events.is_empty()
    }

    pub(crate) fn hits(&self) -> &[EventHit] {
        &self.hits
    }

    pub(crate) fn get(&self, i: usize) -> Option<&Event<S>> {
        self.events.get(i)
    }

    /// Add `event` at the current state `(t, y)`; its index.
    pub(crate) fn add(&mut self, mut event: Event<S>, sys: &S, t: f64, y: &[f64]) -> usize {
        event.function.start(sys, t, y);
        event.last = event.function.value(sys, t, y);
        self.events.push(event);
        self.events.len() - 1
    }

    /// Find the crossings of the accepted step `[t0, t1]` ending at `y1`,
    /// `dense(t, out)` giving the state inside it. Returns the time of the
    /// first terminal crossing, after which nothing is kept.
    pub(crate) fn locate(
        &mut self,
        sys: &mut S,
        (t0, t1): (f64, f64),
        y1: &[f64],
        out: &mut [f64],
        mut dense: impl FnMut(&mut S, f64, &mut [f64]),
    ) -> Option<f64> {
        self.hits.clear();
        let tol = 1e-13 * t1.abs().max(1e-3);
        for (i, e) in self.events.iter_mut().enumerate() {
            e.function.accepted(sys, t0, t1, y1);
            let g0 = e.last;
            let g1 = e.function.value(sys, t1, y1);
            e.last = g1;
            let Some(rising) = e.direction.crossing(g0, g1) else {
                continue;
            };
            let f = &mut e.function;
            let t = illinois(
                |t| {
                    dense(sys, t, out);
                    f.value(sys, t, out)
                },
                (t0, g0),
                (t1, g1),
                tol,
            );
            self.hits.push(EventHit {
                event: i,
                t,
                rising,
                terminal: e.terminal,
            });
        }
        // In place, without the buffer of a stable sort.
        self.hits
            .sort_unstable_by(|a, b| a.t.total_cmp(&b.t).then(a.event.cmp(&b.event)));
        let first = self.hits.iter().position(|h| h.terminal)?;
        self.hits.truncate(first + 1);
        Some(self.hits[first].t)
    }

    /// A terminal event cut the step at `(t, y)`: every event's step ends there.
    pub(crate) fn cut(&mut self, sys: &S, t: f64, y: &[f64]) {
        for e in &mut self.events {
            e.function.cut(sys, t, y);
            e.last = e.function.value(sys, t, y);
        }
    }
}
