//! First-cycle TCP paths, sampled from the dense output.

use crate::dynamics::kinematics::{polar, tcp};
use crate::error::{Error, Result};
use crate::extensible::{ExtensibleChain, ExtensibleSystem};
use crate::integrate::Mechanical;
use crate::model::Chain;
use crate::simulator::{Simulator, SolverOptions, TcpPolar};
use crate::state::State;

/// How a path is traced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceOptions {
    /// Integrator options.
    pub solver: SolverOptions,
    /// `None`: to the end of the first cycle (MODEL.md); `Some(s)`: for `s` seconds.
    pub duration: Option<f64>,
    /// Give up a first cycle after this simulated time, s.
    pub max_duration: f64,
    /// Largest distance between consecutive samples along the path, m.
    pub max_spacing: f64,
}

/// The default cap of a first cycle in the analyses, s.
pub const DEFAULT_MAX_DURATION: f64 = 600.0;
/// The default largest distance between samples of a traced path, m.
pub const DEFAULT_MAX_SPACING: f64 = 2e-4;

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            solver: SolverOptions::default(),
            duration: None,
            max_duration: DEFAULT_MAX_DURATION,
            max_spacing: DEFAULT_MAX_SPACING,
        }
    }
}

/// A TCP path from one start under one constant torque.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CyclePath {
    /// Motor torque, N m.
    pub torque: f64,
    /// Sample times, s (the first is 0, the last the end of the path).
    #[cfg_attr(
        feature = "serde",
        serde(with = "crate::analysis::shard::packed::values")
    )]
    pub t: Vec<f64>,
    /// TCP positions, m.
    #[cfg_attr(
        feature = "serde",
        serde(with = "crate::analysis::shard::packed::values")
    )]
    pub x: Vec<f64>,
    /// TCP positions, m.
    #[cfg_attr(
        feature = "serde",
        serde(with = "crate::analysis::shard::packed::values")
    )]
    pub y: Vec<f64>,
    /// Polar angle swept since the start, rad (unwrapped).
    #[cfg_attr(
        feature = "serde",
        serde(with = "crate::analysis::shard::packed::values")
    )]
    pub phi: Vec<f64>,
    /// Whether the first cycle was completed (always `true` for a fixed duration).
    pub completed: bool,
}

/// The smallest radius of a path and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MinRadius {
    /// Radius, m.
    pub r: f64,
    /// Time, s.
    pub t: f64,
    /// Polar angle swept, rad.
    pub phi: f64,
    /// Position, m.
    pub x: f64,
    /// Position, m.
    pub y: f64,
}

impl CyclePath {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether the path has no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// End time (the cycle time for a completed first cycle), s.
    pub fn end_time(&self) -> f64 {
        *self.t.last().unwrap_or(&0.0)
    }
    /// Radius of sample `i`, m.
    pub fn r(&self, i: usize) -> f64 {
        self.x[i].hypot(self.y[i])
    }
    /// The direction of the torque, +1 or -1 (+1 for zero torque).
    pub fn sign(&self) -> f64 {
        if self.torque < 0.0 {
            -1.0
        } else {
            1.0
        }
    }

    /// The smallest radius along the path.
    pub fn min_radius(&self) -> MinRadius {
        let mut best = 0;
        for i in 1..self.len() {
            if self.r(i) < self.r(best) {
                best = i;
            }
        }
        MinRadius {
            r: self.r(best),
            t: self.t[best],
            phi: self.phi[best],
            x: self.x[best],
            y: self.y[best],
        }
    }

    /// Radius and time where `sign * phi` first rises through `angle` (rad),
    /// linearly interpolated between samples.
    pub fn at_angle(&self, angle: f64) -> Option<(f64, f64)> {
        let s = self.sign();
        for i in 1..self.len() {
            let (a, b) = (s * self.phi[i - 1], s * self.phi[i]);
            if a < angle && b >= angle {
                let w = (angle - a) / (b - a);
                let lerp = |v: &[f64]| v[i - 1] + w * (v[i] - v[i - 1]);
                let (x, y) = (lerp(&self.x), lerp(&self.y));
                return Some((x.hypot(y), lerp(&self.t)));
            }
        }
        None
    }

    /// The radius at the first passage of the polar angles `k * step`,
    /// `k = 0, 1, ..` up to `2 pi`, on the main forward sweep: after the
    /// backward dip at the start (MODEL.md), i.e. from the sample where
    /// `sign * phi` is least in the first half of the path. NaN where the path
    /// never gets there.
    pub fn radius_profile(&self, step: f64) -> Vec<f64> {
        self.profile_points(step)
            .iter()
            .map(|p| p[0].hypot(p[1]))
            .collect()
    }

    /// The TCP at the first passage of the polar angles `k * step` on the main
    /// forward sweep (see [`CyclePath::radius_profile`]); NaN where never
    /// reached. One pass: the first passage of an angle is where the running
    /// maximum of `sign * phi` rises through it.
    pub fn profile_points(&self, step: f64) -> Vec<[f64; 2]> {
        let count = (std::f64::consts::TAU / step).floor() as usize + 1;
        let mut out = vec![[f64::NAN; 2]; count];
        if self.is_empty() {
            return out;
        }
        let s = self.sign();
        let half = self
            .t
            .partition_point(|&t| t <= 0.5 * self.end_time())
            .max(1);
        let i0 = (0..half)
            .min_by(|&a, &b| (s * self.phi[a]).total_cmp(&(s * self.phi[b])))
            .unwrap_or(0);
        let mut best = s * self.phi[i0];
        let mut next = if best < 0.0 {
            0
        } else {
            (best / step).floor() as usize + 1
        };
        for i in i0 + 1..self.len() {
            let b = s * self.phi[i];
            if b <= best {
                continue;
            }
            let a = (s * self.phi[i - 1]).max(best);
            while next < count && (next as f64 * step) <= b {
                let angle = next as f64 * step;
                let w = ((angle - a) / (b - a)).clamp(0.0, 1.0);
                out[next] = [
                    self.x[i - 1] + w * (self.x[i] - self.x[i - 1]),
                    self.y[i - 1] + w * (self.y[i] - self.y[i - 1]),
                ];
                next += 1;
            }
            best = b;
        }
        out
    }

    /// The point at normalized time `u` in [0, 1] of the path (linear between samples).
    pub fn at_fraction(&self, u: f64) -> [f64; 2] {
        let t = u.clamp(0.0, 1.0) * self.end_time();
        let i = self
            .t
            .partition_point(|&ti| ti < t)
            .clamp(1, self.len() - 1);
        let (t0, t1) = (self.t[i - 1], self.t[i]);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        [
            self.x[i - 1] + w * (self.x[i] - self.x[i - 1]),
            self.y[i - 1] + w * (self.y[i] - self.y[i - 1]),
        ]
    }

    /// The point at time `t` (s; linear between samples, the ends outside
    /// the path's span).
    pub fn at_time(&self, t: f64) -> [f64; 2] {
        if self.len() < 2 || t <= self.t[0] {
            return [self.x[0], self.y[0]];
        }
        let end = self.end_time();
        self.at_fraction(t.min(end) / end)
    }

    /// The polyline's nearest point to `target` (m): the point, its
    /// distance (m) and its time (s, linear along the chord).
    pub fn nearest_approach(&self, target: [f64; 2]) -> ([f64; 2], f64, f64) {
        let mut best = ([f64::NAN; 2], f64::INFINITY, f64::NAN);
        for w in 0..self.len().saturating_sub(1) {
            let (a, b) = ([self.x[w], self.y[w]], [self.x[w + 1], self.y[w + 1]]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let l2 = d[0] * d[0] + d[1] * d[1];
            let u = if l2 > 0.0 {
                (((target[0] - a[0]) * d[0] + (target[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let p = [a[0] + u * d[0], a[1] + u * d[1]];
            let dist = (p[0] - target[0]).hypot(p[1] - target[1]);
            if dist < best.1 {
                best = (p, dist, self.t[w] + u * (self.t[w + 1] - self.t[w]));
            }
        }
        best
    }

    /// Length of the polyline, m.
    pub fn arc_length(&self) -> f64 {
        (1..self.len())
            .map(|i| (self.x[i] - self.x[i - 1]).hypot(self.y[i] - self.y[i - 1]))
            .sum()
    }
}

/// Records a TCP path from the dense output of a running [`Simulator`]:
/// each step is sampled at most `spacing` apart along the path (the sample
/// count follows the TCP speed at the step's ends).
pub(crate) struct PathRecorder {
    path: CyclePath,
    spacing: f64,
    v_prev: f64,
}

fn tcp_speed<S: TcpPolar>(sys: &S, y: &[f64]) -> f64 {
    let v = sys.tcp_velocity_at(y);
    v[0].hypot(v[1])
}

impl PathRecorder {
    /// Start at the simulator's current (initial) state.
    pub(crate) fn new<S: Mechanical + TcpPolar>(
        sim: &Simulator<S>,
        tau: f64,
        spacing: f64,
    ) -> Self {
        let sys = sim.system();
        let p0 = sys.tcp_at(sim.y());
        Self {
            path: CyclePath {
                torque: tau,
                t: vec![sim.t()],
                x: vec![p0[0]],
                y: vec![p0[1]],
                phi: vec![sim.phi()],
                completed: false,
            },
            spacing,
            v_prev: tcp_speed(sys, sim.y()),
        }
    }

    /// Sample the last step of `sim` from its start up to `until` (its end,
    /// or an event inside it).
    pub(crate) fn record_step<S: Mechanical + TcpPolar>(
        &mut self,
        sim: &mut Simulator<S>,
        until: f64,
    ) {
        let t0 = sim.t_prev();
        let v1 = tcp_speed(sim.system(), sim.y());
        let arc = (until - t0) * self.v_prev.max(v1);
        let k = ((arc / self.spacing).ceil() as usize).clamp(1, 100_000);
        for i in 1..=k {
            let t = t0 + (until - t0) * i as f64 / k as f64;
            let phi = sim.phi_at(t);
            let (sys, y) = sim.dense_with_system(t);
            let p = sys.tcp_at(y);
            self.path.t.push(t);
            self.path.x.push(p[0]);
            self.path.y.push(p[1]);
            self.path.phi.push(phi);
        }
        self.v_prev = v1;
    }

    /// The path, marked completed or not.
    pub(crate) fn finish(mut self, completed: bool) -> CyclePath {
        self.path.completed = completed;
        self.path
    }
}

/// Trace the TCP path of `chain` from `start` under the constant torque `tau` (N m).
pub fn trace(chain: &Chain, start: &State, tau: f64, opts: &TraceOptions) -> Result<CyclePath> {
    if opts.duration.is_none() && tau == 0.0 {
        return Err(Error::InvalidOption {
            field: "torque",
            value: 0.0,
            requirement: "must be non-zero to end a first cycle (its sign gives the direction)",
        });
    }
    for (field, v) in [
        ("duration", opts.duration.unwrap_or(1.0)),
        ("max_duration", opts.max_duration),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::InvalidOption {
                field,
                value: v,
                requirement: "must be positive and finite (s)",
            });
        }
    }
    if !(opts.max_spacing.is_finite() && opts.max_spacing > 0.0) {
        return Err(Error::InvalidOption {
            field: "max_spacing",
            value: opts.max_spacing,
            requirement: "must be positive (m)",
        });
    }
    if let Some(ext) = ExtensibleChain::of(chain)? {
        // Extensible links: the springs unstretched at the start.
        let y0 = ext.state(start);
        let sim = ExtensibleSystem::simulator(ext, &y0, tau, &opts.solver)?;
        return trace_on(sim, tau, opts, None);
    }
    let sim = Simulator::new(chain.clone(), start, tau, &opts.solver)?;
    trace_on(sim, tau, opts, crate::contact::Pegs::of(chain))
}

/// [`trace`] on the simulator `sim` of any system with a TCP.
fn trace_on<S: Mechanical + TcpPolar>(
    mut sim: Simulator<S>,
    tau: f64,
    opts: &TraceOptions,
    mut pegs: Option<crate::contact::Pegs>,
) -> Result<CyclePath> {
    let t_end = opts.duration.unwrap_or(opts.max_duration);
    let sign = if tau < 0.0 { -1.0 } else { 1.0 };
    let mut recorder = PathRecorder::new(&sim, tau, opts.max_spacing);
    while sim.t() < t_end {
        sim.step(t_end)?;
        let end = if opts.duration.is_none() {
            sim.first_cycle_in_step(sign)
        } else {
            None
        };
        let until = end.unwrap_or(sim.t());
        recorder.record_step(&mut sim, until);
        if end.is_some() {
            return Ok(recorder.finish(true));
        }
        // Among pegs a first cycle may never end: the chain comes to rest
        // against a peg, and its path ends there.
        if opts.duration.is_none() && held_by_peg(pegs.as_mut(), sim.y()) {
            return Ok(recorder.finish(false));
        }
    }
    Ok(recorder.finish(opts.duration.is_some()))
}

/// Every link turns slower than [`REST_RATE`].
fn at_rest(y: &[f64]) -> bool {
    y[y.len() / 2..].iter().all(|w| w.abs() < REST_RATE)
}

/// A chain among pegs has stopped at the state `y`: every link turns
/// slower than [`REST_RATE`] while it touches a peg. Its first-cycle path
/// ends there (the one rule of the traced paths, the reach solver among
/// pegs and the control loop). Never for a free chain (`pegs` is `None`).
pub(crate) fn held_by_peg(pegs: Option<&mut crate::contact::Pegs>, y: &[f64]) -> bool {
    pegs.is_some_and(|p| {
        let n = y.len() / 2;
        at_rest(y) && p.state(&y[..n], &y[n..]).contacts > 0
    })
}

/// Below this rate every link of a chain among pegs counts as at rest, and
/// its first-cycle path ends, rad/s (the TCP of the paper's rig then moves
/// under 0.2 mm/s).
pub const REST_RATE: f64 = 1e-3;

/// The TCP's radius (m) and polar angle (rad, from -y) at a start state.
pub fn start_polar(chain: &Chain, start: &State) -> (f64, f64) {
    polar(tcp(chain, &start.theta))
}
