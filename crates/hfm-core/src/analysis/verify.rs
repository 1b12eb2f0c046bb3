//! Choosing among the torques that reach a target, and checking the choice
//! independently: the chosen torque traced again at a tight tolerance with
//! fine samples, and the smallest distance from the target to that path
//! (in space and in time).

use super::geometry::nearest_on_segment;
use super::path::{trace, CyclePath, TraceOptions};
use super::reach::Solution;
use crate::error::Result;
use crate::integrate::Tolerances;
use crate::model::Chain;
use crate::simulator::{Method, SolverOptions};
use crate::state::State;

/// Tolerance (rtol = atol) of the re-simulation.
pub const VERIFY_TOL: f64 = 1e-12;
/// Sample spacing of the re-simulated path, m.
pub const VERIFY_SPACING: f64 = 2e-6;
/// The method of the re-simulation unless one is asked for: the explicit
/// 8th-order method, independent of the switching logic of `auto`.
pub const DEFAULT_VERIFY_METHOD: Method = Method::Dop853;
/// A re-simulated miss above this (m) fails the check.
pub const VERIFY_WARN: f64 = 1e-4;

/// Which solution to choose when several torques reach the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Prefer {
    /// The earliest arrival.
    #[default]
    Earliest,
    /// The smallest |torque|.
    LeastTorque,
}

impl Prefer {
    /// The name as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            Prefer::Earliest => "earliest",
            Prefer::LeastTorque => "least-torque",
        }
    }
}

/// The index of the preferred solution (0 if `sols` is empty).
pub fn choose(sols: &[Solution], prefer: Prefer) -> usize {
    let key = |s: &Solution| match prefer {
        Prefer::Earliest => s.time,
        Prefer::LeastTorque => s.torque.abs(),
    };
    (0..sols.len())
        .min_by(|&a, &b| key(&sols[a]).total_cmp(&key(&sols[b])))
        .unwrap_or(0)
}

/// The smallest distance from `p` to the polyline of `path` (m), the time
/// there (s, interpolated along the segment) and the nearest point.
pub fn nearest_on_path(path: &CyclePath, p: [f64; 2]) -> (f64, f64, [f64; 2]) {
    nearest_within(path, p, f64::INFINITY)
}

/// [`nearest_on_path`] over the part of `path` up to the time `t_end` (s):
/// its segments that begin before `t_end`, the last one cut there.
pub fn nearest_within(path: &CyclePath, p: [f64; 2], t_end: f64) -> (f64, f64, [f64; 2]) {
    let mut best = (f64::INFINITY, 0.0, [f64::NAN; 2]);
    let mut consider = |d: f64, t: f64, q: [f64; 2]| {
        if d < best.0 {
            best = (d, t, q);
        }
    };
    if path.len() == 1 {
        let q = [path.x[0], path.y[0]];
        consider((q[0] - p[0]).hypot(q[1] - p[1]), path.t[0], q);
    }
    for i in 1..path.len() {
        let (t0, t1) = (path.t[i - 1], path.t[i]);
        if t0 >= t_end {
            break;
        }
        let a = [path.x[i - 1], path.y[i - 1]];
        let mut b = [path.x[i], path.y[i]];
        let mut t1c = t1;
        if t1 > t_end {
            let w = (t_end - t0) / (t1 - t0);
            b = [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])];
            t1c = t_end;
        }
        let (w, q) = nearest_on_segment(p, a, b);
        let t = t0 + w * (t1c - t0);
        consider((q[0] - p[0]).hypot(q[1] - p[1]), t, q);
    }
    best
}

/// The independent check of a chosen torque.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Verification {
    /// The method of the re-simulation.
    pub method: String,
    /// Its relative tolerance.
    pub rtol: f64,
    /// Its absolute tolerance.
    pub atol: f64,
    /// Its sample spacing, m.
    pub max_spacing: f64,
    /// Smallest distance from the target to the re-simulated path, m.
    pub miss: f64,
    /// Time there, s.
    pub closest_t: f64,
    /// Point there, m.
    pub closest: [f64; 2],
    /// `miss <= VERIFY_WARN`.
    pub ok: bool,
}

/// Trace `torque` from `start` again with `method` at [`VERIFY_TOL`] and
/// [`VERIFY_SPACING`] (the rest of `solver` kept), capped at `max_duration`
/// (s), and measure how near it passes `target`.
pub fn verify(
    chain: &Chain,
    start: &State,
    torque: f64,
    target: [f64; 2],
    (method, solver, max_duration): (Method, &SolverOptions, f64),
) -> Result<Verification> {
    let opts = TraceOptions {
        solver: SolverOptions {
            method,
            tol: Tolerances {
                rtol: VERIFY_TOL,
                atol: VERIFY_TOL,
                ..solver.tol
            },
            ..*solver
        },
        duration: None,
        max_duration,
        max_spacing: VERIFY_SPACING,
    };
    let path = trace(chain, start, torque, &opts)?;
    let (miss, closest_t, closest) = nearest_on_path(&path, target);
    Ok(Verification {
        method: method.name().to_owned(),
        rtol: VERIFY_TOL,
        atol: VERIFY_TOL,
        max_spacing: VERIFY_SPACING,
        miss,
        closest_t,
        closest,
        ok: miss <= VERIFY_WARN,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sol(torque: f64, time: f64) -> Solution {
        Solution {
            start: 0,
            torque,
            time,
            phi: 1.0,
            distance: 0.0,
        }
    }

    #[test]
    fn the_preference_picks_by_time_or_by_torque() {
        let s = [sol(0.2, 0.1), sol(-0.05, 0.4), sol(0.1, 0.2)];
        assert_eq!(choose(&s, Prefer::Earliest), 0);
        assert_eq!(choose(&s, Prefer::LeastTorque), 1);
    }

    #[test]
    fn the_nearest_point_of_a_straight_path_and_its_time() {
        // x = t on y = 0, sampled at t = 0, 1, 2: from (1.5, 0.3) the nearest
        // point is (1.5, 0) at t = 1.5, 0.3 away.
        let path = CyclePath {
            torque: 0.1,
            t: vec![0.0, 1.0, 2.0],
            x: vec![0.0, 1.0, 2.0],
            y: vec![0.0; 3],
            phi: vec![0.0; 3],
            completed: true,
        };
        let (d, t, q) = nearest_on_path(&path, [1.5, 0.3]);
        assert!((d - 0.3).abs() < 1e-15 && (t - 1.5).abs() < 1e-15 && q == [1.5, 0.0]);
        // Up to t = 0.5 only: the nearest point is the cut end (0.5, 0).
        let (d, t, q) = nearest_within(&path, [1.5, 0.3], 0.5);
        assert!((d - 1.09f64.sqrt()).abs() < 1e-15 && t == 0.5 && q == [0.5, 0.0]);
    }
}
