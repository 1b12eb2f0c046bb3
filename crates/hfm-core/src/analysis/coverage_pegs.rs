//! Coverage among pegs (MODEL.md, "Obstacles"; docs/obstacles.md).
//!
//! Among pegs a first-cycle path may stop against a peg (it ends at rest,
//! [`super::path::REST_RATE`]), reverse, or wrap around one; and two paths
//! of nearly equal torque may part for good where one passes a peg on one
//! side and the other on the other side. The free chain's filling, which
//! joins every pair of adjacent paths, would then fill across a peg or
//! between paths that went different ways. Here:
//!
//! - **Refinement.** As for the free chain, an interval of torques is
//!   bisected while its two paths lie more than the tolerance apart; an
//!   interval narrower than [`MIN_WIDTH`] (relative to its torque) that still
//!   does is a *discontinuity* of the family and is left as it is.
//! - **Filling, only where the paths are close.** Two adjacent paths are
//!   resampled at equal normalized time; the quadrilateral between samples
//!   `j` and `j + 1` is filled only where each of its four corners lies
//!   within the tolerance of the other path (measured across the paths, in a
//!   window along them). A filled piece is therefore never wider than the
//!   tolerance, whatever the paths do elsewhere; where they part, only the
//!   paths themselves count (the cells they pass through, MODEL.md).
//! - **No rim, no symmetry.** The limit `tau -> 0` (the straight chain
//!   turning on the rim) is not a path among pegs (the straight chain meets
//!   them), and pegs break the rotation and mirror symmetry: every start and
//!   sign is traced. The smallest torque of a range is `1e-4 max |tau|`; the
//!   band between its path and the rim (a few mm for the paper's rig) is not
//!   counted.
//! - **Time cap.** A path is traced for at most `min(max_duration,`
//!   [`PEG_MAX_DURATION`]`)`; one that has neither completed its cycle nor
//!   come to rest by then ends there and is counted as truncated.
//! - **The pegs' own cells.** Cells whose centre lies within `R + r_link` of
//!   a peg's centre cannot be reached; they are cleared and their share of
//!   the disk is reported, so that the coverage of the free area is
//!   `coverage / (1 - blocked)`.

use super::coverage::{resample, CoverageOptions, Family, TorqueSpec};
use super::family::sweep_with_progress;
use super::path::CyclePath;
use super::raster::Raster;
use crate::error::Result;
use crate::model::Chain;
use crate::state::State;

/// The narrowest interval of torques that is still bisected, relative to
/// its upper end: an interval this narrow whose paths still part is counted
/// as a discontinuity.
pub const MIN_WIDTH: f64 = 1e-3;

/// The longest a path among pegs is traced, s: a chain held against a peg
/// may jiggle for long before it comes to rest, in steps as short as the
/// contact's period; a path that has neither completed its cycle nor come to
/// rest by then ends there (counted as truncated).
pub const PEG_MAX_DURATION: f64 = 30.0;

/// Samples either side of a point where the nearest point of the other path
/// is looked for.
const WINDOW: usize = 24;

/// One family of a start and torque sign among pegs.
pub(super) struct PegFamily {
    pub family: Family,
    /// Whether the refinement stayed within `max_torques`.
    pub converged: bool,
    /// Intervals narrower than [`MIN_WIDTH`] whose paths still part.
    pub discontinuities: usize,
    /// Paths ended at the time cap, neither complete nor at rest.
    pub truncated: usize,
}

/// For each point of `a`, the distance to the nearest point of `b` within
/// [`WINDOW`] samples (both resampled at equal normalized time).
fn cross_gaps(a: &[[f64; 2]], b: &[[f64; 2]]) -> Vec<f64> {
    a.iter()
        .enumerate()
        .map(|(j, p)| {
            let lo = j.saturating_sub(WINDOW);
            let hi = (j + WINDOW + 1).min(b.len());
            b[lo..hi]
                .iter()
                .map(|q| (p[0] - q[0]).hypot(p[1] - q[1]))
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// Two adjacent paths resampled at equal normalized time, about two cells
/// (`cell`, m) apart along the longer.
fn resampled(a: &CyclePath, b: &CyclePath, cell: f64) -> [Vec<[f64; 2]>; 2] {
    let count = [a, b]
        .iter()
        .map(|p| ((0.5 * p.arc_length() / cell).ceil() as usize).clamp(128, 20_000))
        .max()
        .unwrap_or(256);
    [a, b].map(|p| resample(Some(p), 0.0, 0.0, 1.0, count))
}

/// The gap at each sample between two adjacent paths, resampled by
/// [`resampled`]: the larger of the two cross distances.
fn gaps_of(a: &[[f64; 2]], b: &[[f64; 2]]) -> Vec<f64> {
    let (ga, gb) = (cross_gaps(a, b), cross_gaps(b, a));
    ga.iter().zip(&gb).map(|(x, y)| x.max(*y)).collect()
}

/// Whether an interval of torques whose two paths (resampled at equal
/// normalized time) part by more than the tolerance is worth bisecting;
/// given the two resampled paths and the gap at each sample (m).
pub(super) type Worth<'a> = &'a (dyn Fn(&[[f64; 2]], &[[f64; 2]], &[f64]) -> bool + Sync);

/// Trace the family of `start` for one torque `sign` among pegs, refining a
/// range until adjacent members lie within `tol` (m) of each other wherever
/// they do not part for good; among those, only the intervals `worth`
/// accepts (every one without it).
pub(super) fn family(
    chain: &Chain,
    start: &State,
    sign: f64,
    spec: &TorqueSpec,
    opts: &CoverageOptions,
    (tol, worth): (f64, Option<Worth>),
    progress: &(dyn Fn() + Sync),
) -> Result<Option<PegFamily>> {
    let Some((mags, _rim, refine)) = super::coverage::magnitudes(spec, sign, opts.initial) else {
        return Ok(None);
    };
    let mut trace = opts.trace;
    trace.max_duration = trace.max_duration.min(PEG_MAX_DURATION);
    let traced = |mags: &[f64]| -> Result<Vec<CyclePath>> {
        let torques: Vec<f64> = mags.iter().map(|m| sign * m).collect();
        let members = sweep_with_progress(
            chain,
            std::slice::from_ref(start),
            &torques,
            &trace,
            progress,
        )?;
        Ok(members.into_iter().map(|m| m.path).collect())
    };
    let mut paths = traced(&mags)?;
    let cell = 2.0 * chain.reach() / opts.grid as f64;
    let (mut converged, mut discontinuities) = (true, 0);
    // Pairs (by their torques' bits) already found close, or parted for good.
    let key = |a: &CyclePath, b: &CyclePath| (a.torque.to_bits(), b.torque.to_bits());
    let mut settled = std::collections::HashSet::new();
    if refine {
        loop {
            let mut new = Vec::new();
            for w in paths.windows(2) {
                if settled.contains(&key(&w[0], &w[1])) {
                    continue;
                }
                let [pa, pb] = resampled(&w[0], &w[1], cell);
                let gaps = gaps_of(&pa, &pb);
                let worst = gaps.iter().copied().fold(0.0, f64::max);
                let (a, b) = (w[0].torque.abs(), w[1].torque.abs());
                if worst <= tol || worth.is_some_and(|f| !f(&pa, &pb, &gaps)) {
                    settled.insert(key(&w[0], &w[1]));
                } else if b - a < MIN_WIDTH * b {
                    settled.insert(key(&w[0], &w[1]));
                    discontinuities += 1;
                } else {
                    new.push(super::coverage::split(a, b));
                }
            }
            if new.is_empty() {
                break;
            }
            if paths.len() + new.len() > opts.max_torques {
                converged = false;
                break;
            }
            paths.extend(traced(&new)?);
            paths.sort_by(|a, b| a.torque.abs().total_cmp(&b.torque.abs()));
        }
    }
    let cap = trace.max_duration * (1.0 - 1e-12);
    let truncated = (paths.iter())
        .filter(|p| !p.completed && p.t.last().is_some_and(|&t| t >= cap))
        .count();
    Ok(Some(PegFamily {
        family: Family {
            paths,
            rim: false,
            sign,
        },
        converged,
        discontinuities,
        truncated,
    }))
}

/// Rasterize a family among pegs: its paths (their samples are half a cell
/// apart, [`super::coverage::coverage`]), and the pieces between adjacent
/// paths whose corners all lie within `tol` (m) of the other path.
/// The filled pieces and their edges go into `robust` too: the cells reached
/// by a torque interval whose paths stay within `tol` of each other there,
/// rather than by an isolated path at a discontinuity.
pub(super) fn rasterize(raster: &mut Raster, robust: &mut Raster, fam: &Family, tol: f64) {
    for p in &fam.paths {
        let pts: Vec<[f64; 2]> = p.x.iter().zip(&p.y).map(|(&x, &y)| [x, y]).collect();
        raster.mark_polyline(&pts);
    }
    let cell = raster.cell();
    for w in fam.paths.windows(2) {
        let [a, b] = resampled(&w[0], &w[1], cell);
        let gaps = gaps_of(&a, &b);
        for j in 0..a.len() - 1 {
            if gaps[j] <= tol && gaps[j + 1] <= tol {
                for r in [&mut *raster, &mut *robust] {
                    r.fill_triangle(a[j], a[j + 1], b[j + 1]);
                    r.fill_triangle(a[j], b[j + 1], b[j]);
                }
                // The strip's edges: the cells its two paths pass through.
                robust.mark_polyline(&a[j..j + 2]);
                robust.mark_polyline(&b[j..j + 2]);
            }
        }
    }
    // The edges as resampled (chords of the paths' samples) count too.
    raster.union(robust);
}

/// The cells of the coverage rasters inside the pegs (centre within
/// `R + r_link` of a peg's centre, and in the disk): found once, cleared
/// from every raster.
pub(super) struct PegCells {
    cells: Vec<usize>,
    /// Their share of the ideal disk.
    pub share: f64,
}

impl PegCells {
    /// The cells of `template`'s geometry inside the pegs of `chain` (none
    /// for a free chain).
    pub fn of(chain: &Chain, template: &Raster) -> Self {
        let (mut inside, mut cells) = (0usize, Vec::new());
        if let Some(obstacles) = chain.obstacles() {
            let rl = obstacles.contact.link_radius;
            for j in 0..template.size {
                for i in 0..template.size {
                    if !template.in_disk(i, j) {
                        continue;
                    }
                    inside += 1;
                    let [x, y] = template.center(i, j);
                    if (obstacles.pegs.iter()).any(|p| (x - p.x).hypot(y - p.y) <= p.radius + rl) {
                        cells.push(j * template.size + i);
                    }
                }
            }
        }
        let share = cells.len() as f64 / inside.max(1) as f64;
        Self { cells, share }
    }

    /// Uncover the cells inside the pegs.
    pub fn clear(&self, raster: &mut Raster) {
        for &k in &self.cells {
            raster.cells[k] = false;
        }
    }
}
