//! The TCP's unwrapped polar angle `phi` along a run (MODEL.md, "first
//! cycle"), and the first cycle as an event ([`FirstCycle`]).
//!
//! `atan2` gives the angle modulo `2 pi`; across a step the simulator picks
//! the branch nearest to the trapezoidal estimate `h (rate_0 + rate_1) / 2`
//! of the swept angle, and inside a step the branch nearest to the linear
//! interpolation of `phi` between the step's ends.

use super::events::EventFunction;
use crate::dynamics::kinematics::{polar, tcp, tcp_velocity, wrap_angle};
use crate::model::Chain;
use crate::system::ChainSystem;
use std::f64::consts::TAU;

/// TCP polar angle (rad, from -y, counter-clockwise) and its rate (rad/s).
pub(crate) fn polar_and_rate(chain: &Chain, y: &[f64]) -> (f64, f64) {
    let n = chain.links();
    let (theta, omega) = y.split_at(n);
    polar_of_point(tcp(chain, theta), tcp_velocity(chain, theta, omega))
}

/// A system with a TCP whose polar angle the simulator tracks (MODEL.md,
/// "first cycle"): the chain ([`ChainSystem`]) and the extensible chain
/// ([`crate::extensible::ExtensibleSystem`]).
pub trait TcpPolar {
    /// The TCP at the state `y`, m.
    fn tcp_at(&self, y: &[f64]) -> [f64; 2];
    /// The TCP's velocity at the state `y`, m/s.
    fn tcp_velocity_at(&self, y: &[f64]) -> [f64; 2];
    /// The TCP's polar angle (rad, from -y, counter-clockwise, in (-pi, pi])
    /// and its rate (rad/s) at the state `y`.
    fn tcp_polar(&self, y: &[f64]) -> (f64, f64) {
        polar_of_point(self.tcp_at(y), self.tcp_velocity_at(y))
    }
}

impl<F> TcpPolar for ChainSystem<F> {
    fn tcp_at(&self, y: &[f64]) -> [f64; 2] {
        let chain = self.chain();
        tcp(chain, &y[..chain.links()])
    }
    fn tcp_velocity_at(&self, y: &[f64]) -> [f64; 2] {
        let chain = self.chain();
        let n = chain.links();
        tcp_velocity(chain, &y[..n], &y[n..2 * n])
    }
    fn tcp_polar(&self, y: &[f64]) -> (f64, f64) {
        polar_and_rate(self.chain(), y)
    }
}

/// The polar angle and rate of the TCP at `p` moving at `v`.
pub(crate) fn polar_of_point(p: [f64; 2], v: [f64; 2]) -> (f64, f64) {
    let (r, a) = polar(p);
    let rate = if r > 0.0 {
        (p[0] * v[1] - p[1] * v[0]) / (r * r)
    } else {
        0.0
    };
    (a, rate)
}

/// [`TcpPolar::tcp_polar`] as the simulator stores it.
pub(crate) fn tracked<S: TcpPolar>(sys: &S, y: &[f64]) -> (f64, f64) {
    sys.tcp_polar(y)
}

/// The unwrapped change of the polar angle from `raw0` to `raw1`, choosing
/// the branch nearest to `estimate`.
fn unwrap_step(raw0: f64, raw1: f64, estimate: f64) -> f64 {
    let d = wrap_angle(raw1 - raw0);
    d + TAU * ((estimate - d) / TAU).round()
}

/// The TCP's polar angle at the ends of the last step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PolarTrack {
    raw_prev: f64,
    raw: f64,
    pub(crate) phi_prev: f64,
    pub(crate) phi: f64,
    rate: f64,
    rate_prev: f64,
}

impl PolarTrack {
    /// At the start, where `phi = 0`, with the raw angle and rate there.
    pub(crate) fn new((raw, rate): (f64, f64)) -> Self {
        Self {
            raw_prev: raw,
            raw,
            phi_prev: 0.0,
            phi: 0.0,
            rate,
            rate_prev: rate,
        }
    }

    /// A step of `h` (s) ended at the raw angle and rate `(raw, rate)`.
    pub(crate) fn advance(&mut self, (raw, rate): (f64, f64), h: f64) {
        self.raw_prev = self.raw;
        self.phi_prev = self.phi;
        self.rate_prev = self.rate;
        self.phi += unwrap_step(self.raw, raw, 0.5 * h * (self.rate + rate));
        self.raw = raw;
        self.rate = rate;
    }

    /// `phi` at `t` inside the last step `[t0, t1]`, where the raw angle is
    /// `raw`: the branch nearest to the linear interpolation of the ends.
    pub(crate) fn inside_step(&self, (t0, t1): (f64, f64), t: f64, raw: f64) -> f64 {
        let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        self.phi_prev + unwrap_step(self.raw_prev, raw, s * (self.phi - self.phi_prev))
    }

    /// The last step now ends earlier, where `phi`, the raw angle and the
    /// rate are as given.
    pub(crate) fn cut(&mut self, phi: f64, (raw, rate): (f64, f64)) {
        self.phi = phi;
        self.raw = raw;
        self.rate = rate;
    }
}

/// `phi` at `t` of the step `[t0, t1]` whose dense state there is `y`:
/// the end value at `t1`, else [`PolarTrack::inside`].
pub(crate) fn phi_in_step<S: TcpPolar>(
    track: &PolarTrack,
    sys: &S,
    step: (f64, f64),
    t: f64,
    y: &[f64],
) -> f64 {
    if t >= step.1 {
        return track.phi;
    }
    track.inside_step(step, t, sys.tcp_polar(y).0)
}

/// The event `sign * phi - angle`, rising: with `angle = 2 pi` and `sign`
/// the torque's sign it is the end of the first cycle (MODEL.md), located
/// exactly where [`crate::Simulator::first_cycle_in_step`] finds it. `phi`
/// counts from the state at which the event is added.
#[derive(Debug, Clone, Copy)]
pub struct FirstCycle {
    sign: f64,
    angle: f64,
    track: PolarTrack,
    step: (f64, f64),
}

impl FirstCycle {
    /// The end of the first cycle in the direction `sign` (the torque's).
    pub fn new(sign: f64) -> Self {
        Self::angle(sign, TAU)
    }

    /// The moment `sign * phi` rises through `angle` (rad), like
    /// [`crate::Simulator::angle_in_step`].
    pub fn angle(sign: f64, angle: f64) -> Self {
        Self {
            sign,
            angle,
            track: PolarTrack::new((0.0, 0.0)),
            step: (0.0, 0.0),
        }
    }
}

impl<S: TcpPolar> EventFunction<S> for FirstCycle {
    fn value(&mut self, sys: &S, t: f64, y: &[f64]) -> f64 {
        self.sign * phi_in_step(&self.track, sys, self.step, t, y) - self.angle
    }
    fn start(&mut self, sys: &S, t: f64, y: &[f64]) {
        self.track = PolarTrack::new(sys.tcp_polar(y));
        self.step = (t, t);
    }
    fn accepted(&mut self, sys: &S, t0: f64, t1: f64, y1: &[f64]) {
        self.track.advance(sys.tcp_polar(y1), t1 - t0);
        self.step = (t0, t1);
    }
    fn cut(&mut self, sys: &S, t: f64, y: &[f64]) {
        let phi = phi_in_step(&self.track, sys, self.step, t, y);
        self.track.cut(phi, sys.tcp_polar(y));
        self.step.1 = t;
    }
}
