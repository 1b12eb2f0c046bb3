//! Families of constant-torque paths (paper Sec. IV, Fig. 3) and where
//! adjacent paths cross (the "effective workspace", Figs. 6, 7).

use super::path::{trace, CyclePath, MinRadius, TraceOptions};
use super::shard::Shard;
use crate::error::Result;
use crate::model::Chain;
use crate::state::State;
use std::f64::consts::TAU;

/// One traced member of a family.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Member {
    /// Index of the start configuration.
    pub start: usize,
    /// The path.
    pub path: CyclePath,
}

/// Summary of one member.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MemberSummary {
    /// Motor torque, N m.
    pub torque: f64,
    /// Index of the start configuration.
    pub start: usize,
    /// End of the first cycle (or of the fixed duration), s.
    pub cycle_time: f64,
    /// Whether the first cycle completed.
    pub completed: bool,
    /// Smallest TCP radius and where it occurs.
    pub min_radius: MinRadius,
}

/// A crossing of two adjacent paths of one start and torque sign.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Crossing {
    /// Index of the start configuration.
    pub start: usize,
    /// The two torques, N m (ascending magnitude).
    pub torques: [f64; 2],
    /// The polar angle swept (in the torque's direction) where their radii,
    /// compared at equal polar angle, first change order; `None`: never in the cycle.
    pub phi: Option<f64>,
}

/// Trace every torque from every start, in parallel when the `parallel`
/// feature is on. Members come out grouped by start, in torque order.
pub fn sweep(
    chain: &Chain,
    starts: &[State],
    torques: &[f64],
    opts: &TraceOptions,
) -> Result<Vec<Member>> {
    sweep_with_progress(chain, starts, torques, opts, &|| {})
}

/// [`sweep`], calling `traced` after each path (from the worker threads),
/// e.g. to advance a progress bar.
pub fn sweep_with_progress(
    chain: &Chain,
    starts: &[State],
    torques: &[f64],
    opts: &TraceOptions,
    traced: &(dyn Fn() + Sync),
) -> Result<Vec<Member>> {
    sweep_part(chain, starts, torques, opts, Shard::WHOLE, traced)
}

/// The members of `shard` of the family ([`sweep_with_progress`]'s, whose
/// item `k` is start `k / torques.len()` under torque `k % torques.len()`),
/// in item order.
pub fn sweep_part(
    chain: &Chain,
    starts: &[State],
    torques: &[f64],
    opts: &TraceOptions,
    shard: Shard,
    traced: &(dyn Fn() + Sync),
) -> Result<Vec<Member>> {
    let n = torques.len();
    let jobs: Vec<(usize, f64)> = shard
        .items(starts.len() * n)
        .map(|k| (k / n, torques[k % n]))
        .collect();
    let run = |&(s, t): &(usize, f64)| -> Result<Member> {
        let path = trace(chain, &starts[s], t, opts)?;
        traced();
        Ok(Member { start: s, path })
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        jobs.par_iter().map(run).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        jobs.iter().map(run).collect()
    }
}

/// Summaries of the members.
pub fn summarize(members: &[Member]) -> Vec<MemberSummary> {
    members
        .iter()
        .map(|m| MemberSummary {
            torque: m.path.torque,
            start: m.start,
            cycle_time: m.path.end_time(),
            completed: m.path.completed,
            min_radius: m.path.min_radius(),
        })
        .collect()
}

/// Grid step of the crossing analysis, rad (0.1 deg).
const CROSSING_STEP: f64 = TAU / 3600.0;

/// Where two paths of the same torque sign first change their radial order
/// at equal polar angle (first passage), after their radii have separated by
/// more than `noise` (m). `None` if they never do within the cycle.
pub fn crossing_angle(a: &CyclePath, b: &CyclePath, noise: f64) -> Option<f64> {
    crossing_of_profiles(
        &a.radius_profile(CROSSING_STEP),
        &b.radius_profile(CROSSING_STEP),
        noise,
    )
}

fn crossing_of_profiles(ra: &[f64], rb: &[f64], noise: f64) -> Option<f64> {
    // The order is set once the radii differ by more than `noise`, and a
    // crossing counts once the other order is as clear; its angle is the last
    // sign change before that (hysteresis against touching near the start).
    let mut reference = 0.0;
    let mut last_change = None;
    for k in 1..ra.len().min(rb.len()) {
        let d = rb[k] - ra[k];
        let d_prev = rb[k - 1] - ra[k - 1];
        if d.is_nan() {
            continue;
        }
        let phi = k as f64 * CROSSING_STEP;
        if reference == 0.0 {
            if d.abs() > noise {
                reference = d.signum();
            }
            continue;
        }
        if d * reference < 0.0 && d_prev * reference >= 0.0 {
            let p0 = phi - CROSSING_STEP;
            last_change = Some(if d_prev != d && !d_prev.is_nan() {
                p0 + CROSSING_STEP * d_prev / (d_prev - d)
            } else {
                phi
            });
        }
        if d * reference < -noise {
            return last_change.or(Some(phi));
        }
    }
    None
}

/// The crossing analysis of a sweep: for each start and torque sign, the
/// members sorted by |torque| and each adjacent pair's first crossing.
pub fn crossings(members: &[Member], noise: f64) -> Vec<Crossing> {
    let mut out = Vec::new();
    let starts = members.iter().map(|m| m.start).max().map_or(0, |s| s + 1);
    for s in 0..starts {
        for sign in [1.0, -1.0] {
            let mut group: Vec<&Member> = members
                .iter()
                .filter(|m| m.start == s && m.path.torque * sign > 0.0)
                .collect();
            group.sort_by(|a, b| a.path.torque.abs().total_cmp(&b.path.torque.abs()));
            let profiles: Vec<Vec<f64>> = group
                .iter()
                .map(|m| m.path.radius_profile(CROSSING_STEP))
                .collect();
            for (i, w) in group.windows(2).enumerate() {
                out.push(Crossing {
                    start: s,
                    torques: [w[0].path.torque, w[1].path.torque],
                    phi: crossing_of_profiles(&profiles[i], &profiles[i + 1], noise),
                });
            }
        }
    }
    out
}

/// The polar-angle window `[0, phi)` over which no adjacent pair crosses, rad
/// (`2 pi` when none crosses).
pub fn non_intersecting_window(crossings: &[Crossing]) -> f64 {
    crossings.iter().filter_map(|c| c.phi).fold(TAU, f64::min)
}
