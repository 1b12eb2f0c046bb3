//! Coverage of the ideal workspace by the reachable sets (MODEL.md, paper
//! Sec. IV, Fig. 4).
//!
//! **Method.** For a continuous torque range the reachable set of a start is
//! the region swept by the family of first-cycle paths. Adjacent paths (by
//! |torque|) are joined by quadrilaterals between points at equal normalized
//! time `u = t / T_cycle`, and the quadrilaterals and the paths themselves are
//! rasterized. The torque sweep is refined by bisection until adjacent paths
//! lie within `tolerance_cells` cells of each other everywhere, so the strips
//! approximate the swept region to about one cell. When the range contains 0
//! the limit `tau -> 0` - the chain turning quasi-statically, its TCP on the
//! rim - joins the family, and refinement stops at `1e-4 max |tau|`; the band
//! between the rim and that path is filled (MODEL.md: at 1e-4 N m the path
//! still dips 7 mm inside the rim). For an explicit torque list the region
//! between adjacent listed paths is filled without refinement or rim.
//!
//! **Symmetry.** Rest starts with all links at one angle `alpha` are rotations
//! of the start `alpha = 0` (the dynamics has no preferred direction in the
//! plane), and a negative torque gives the mirror image of the positive one.
//! Such starts are computed once and rotated and mirrored; any other start is
//! computed directly.

use super::coverage_families::Plan;
use super::family::sweep_with_progress;
use super::path::{CyclePath, TraceOptions};
use super::raster::Raster;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;
use std::f64::consts::TAU;

/// Which torques the reachable sets use; in TOML `torques = { range = { lo =
/// -0.3, hi = 0.3 } }` or `torques = { list = [-0.09, 0.09] }`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum TorqueSpec {
    /// Every torque in `[lo, hi]`, N m.
    Range {
        /// Lower end, N m.
        lo: f64,
        /// Upper end, N m.
        hi: f64,
    },
    /// Only these torques, N m.
    List(Vec<f64>),
}

/// Options of the coverage computation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverageOptions {
    /// Raster cells across the diameter.
    pub grid: usize,
    /// Refine until adjacent paths are at most this many cells apart.
    pub tolerance_cells: f64,
    /// Initial torques per sign of a range.
    pub initial: usize,
    /// Largest number of traced paths per family.
    pub max_torques: usize,
    /// Path tracing.
    pub trace: TraceOptions,
}

impl Default for CoverageOptions {
    fn default() -> Self {
        Self {
            grid: 400,
            tolerance_cells: 2.0,
            initial: 16,
            max_torques: 4000,
            trace: TraceOptions::default(),
        }
    }
}

impl TorqueSpec {
    /// Check the torques, naming the bad field (`torque_range` or `torques`).
    pub fn validate(&self) -> Result<()> {
        match self {
            TorqueSpec::Range { lo, hi } if !(lo.is_finite() && hi.is_finite() && lo < hi) => {
                Err(Error::InvalidOption {
                    field: "torque_range",
                    value: if lo.is_finite() && !hi.is_finite() {
                        *hi
                    } else {
                        *lo
                    },
                    requirement: "needs finite lo < hi (N m)",
                })
            }
            TorqueSpec::List(l) if l.is_empty() => Err(Error::InvalidOption {
                field: "torques",
                value: 0.0,
                requirement: "the list must not be empty (N m)",
            }),
            TorqueSpec::List(l) => match l.iter().find(|t| !t.is_finite() || **t == 0.0) {
                Some(&t) => Err(Error::InvalidOption {
                    field: "torques",
                    value: t,
                    requirement: "the torques must be finite and non-zero (a zero torque has \
                                  no first cycle)",
                }),
                None => Ok(()),
            },
            TorqueSpec::Range { .. } => Ok(()),
        }
    }
}

impl CoverageOptions {
    /// Check the options, naming the bad field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value, requirement| {
            Err(Error::InvalidOption {
                field,
                value,
                requirement,
            })
        };
        if !(8..=20_000).contains(&self.grid) {
            return bad("grid", self.grid as f64, "must lie in 8..=20000 cells");
        }
        if !(self.tolerance_cells.is_finite() && self.tolerance_cells > 0.0) {
            return bad(
                "tolerance_cells",
                self.tolerance_cells,
                "must be positive and finite (cells)",
            );
        }
        if self.max_torques < 2 {
            return bad("max_torques", self.max_torques as f64, "must be at least 2");
        }
        let t = &self.trace;
        if !(t.max_duration.is_finite() && t.max_duration > 0.0) {
            return bad(
                "max_duration",
                t.max_duration,
                "must be positive and finite (s)",
            );
        }
        if !(t.max_spacing.is_finite() && t.max_spacing > 0.0) {
            return bad(
                "max_spacing",
                t.max_spacing,
                "must be positive and finite (m)",
            );
        }
        t.solver.validate()
    }
}

/// The coverage of one computation.
#[derive(Debug, Clone)]
pub struct Coverage {
    /// Covered fraction of the ideal disk, 0..1, over all starts.
    pub coverage: f64,
    /// Radius of the ideal disk, m: the chain's reach, or for extensible
    /// links the farthest TCP of the traced first cycles (MODEL.md).
    pub disk_radius: f64,
    /// Covered fraction of the disk of the chain's (rigid) reach: the
    /// coverage itself for rigid links.
    pub rigid_disk_coverage: f64,
    /// Covered fraction per start.
    pub per_start: Vec<f64>,
    /// Raster cells across the diameter.
    pub grid: usize,
    /// Torques traced (the distinct ones; symmetric copies not counted), N m.
    pub torques: Vec<f64>,
    /// Whether every family met the tolerance within `max_torques`.
    pub converged: bool,
    /// Whether rotation and mirror symmetry were used.
    pub symmetry: bool,
    /// `"continuous-range"` or `"torque-list"`, with `"-among-pegs"` for a
    /// chain among pegs ([`super::coverage_pegs`]).
    pub method: &'static str,
    /// Share of the ideal disk inside the pegs (unreachable, never covered).
    pub blocked: f64,
    /// Intervals of torque among pegs whose paths part for good (not filled
    /// between).
    pub discontinuities: usize,
    /// Paths ended at the time cap: among pegs neither complete nor at rest
    /// ([`super::coverage_pegs::PEG_MAX_DURATION`]); on a free chain the
    /// smallest torques of a range from 0 whose first cycle outlasts
    /// max_duration, left to the rim band.
    pub truncated: usize,
    /// Among pegs, per start: the cells of the filled pieces alone (reached by
    /// an interval of torques, not only by an isolated path,
    /// [`super::coverage_pegs`]); empty for a free chain, where every
    /// covered cell is.
    pub robust_rasters: Vec<Raster>,
    /// The union raster.
    pub raster: Raster,
    /// The rasters per start.
    pub start_rasters: Vec<Raster>,
}

/// A family of one start and torque sign, sorted by |torque|, with the rim
/// limit first when it belongs to it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Family {
    /// The traced paths, by |torque|.
    pub paths: Vec<CyclePath>,
    /// Whether the rim limit (tau -> 0) belongs to the family.
    pub rim: bool,
    /// The torque sign, +1 or -1.
    pub sign: f64,
}

pub(super) fn is_equal_angle_rest(s: &State) -> bool {
    let a = s.theta[0];
    s.theta.iter().all(|&t| t == a) && s.omega.iter().all(|&w| w == 0.0)
}

/// `count` points of a path at equal normalized time; for the rim, the
/// circle of radius `reach` from the start angle in direction `sign`.
pub(super) fn resample(
    path: Option<&CyclePath>,
    reach: f64,
    start_angle: f64,
    sign: f64,
    count: usize,
) -> Vec<[f64; 2]> {
    (0..count)
        .map(|j| {
            let u = j as f64 / (count - 1) as f64;
            match path {
                Some(p) => p.at_fraction(u),
                None => {
                    let a = start_angle + sign * TAU * u;
                    [reach * a.sin(), -reach * a.cos()]
                }
            }
        })
        .collect()
}

/// The largest distance from a point of `a` to the nearby points of `b`
/// (both resampled at equal normalized time): the gap between two adjacent
/// paths, measured across them rather than along them.
fn max_gap(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    const WINDOW: usize = 24;
    let mut worst = 0.0f64;
    for (j, p) in a.iter().enumerate() {
        let lo = j.saturating_sub(WINDOW);
        let hi = (j + WINDOW + 1).min(b.len());
        let d = b[lo..hi]
            .iter()
            .map(|q| (p[0] - q[0]).hypot(p[1] - q[1]))
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(d);
    }
    worst
}

/// The first torque magnitudes of the family of one `sign` (ascending),
/// whether the rim limit belongs to it (a range from 0), and whether it is
/// refined (a range); `None` if the spec has no torque of that sign.
pub(super) fn magnitudes(
    spec: &TorqueSpec,
    sign: f64,
    initial: usize,
) -> Option<(Vec<f64>, bool, bool)> {
    let (mags, rim, refine) = match spec {
        TorqueSpec::List(list) => {
            let mut m: Vec<f64> = list
                .iter()
                .filter(|t| **t * sign > 0.0)
                .map(|t| t.abs())
                .collect();
            m.sort_by(f64::total_cmp);
            m.dedup();
            (m, false, false)
        }
        &TorqueSpec::Range { lo, hi } => {
            let (a, b) = if sign > 0.0 {
                (lo.max(0.0), hi)
            } else {
                ((-hi).max(0.0), -lo)
            };
            if b <= 0.0 || b < a {
                return None;
            }
            let rim = a == 0.0;
            let floor = if rim { 1e-4 * b } else { a };
            let k = initial.max(2);
            let (la, lb) = (floor.ln(), b.ln());
            let m = (0..k)
                .map(|i| (la + (lb - la) * i as f64 / (k - 1) as f64).exp())
                .collect();
            (m, rim, true)
        }
    };
    (!mags.is_empty()).then_some((mags, rim, refine))
}

/// The torque magnitude that splits `a < b`: their geometric mean on a wide
/// interval (the family changes with log tau there), else the midpoint.
pub(super) fn split(a: f64, b: f64) -> f64 {
    if b / a > 1.5 {
        (a * b).sqrt()
    } else {
        0.5 * (a + b)
    }
}

/// Trace the family of `start` for the magnitudes of one sign, refining a
/// range until adjacent members are within `tol` (m) of each other.
pub(super) fn family(
    chain: &Chain,
    start: &State,
    sign: f64,
    spec: &TorqueSpec,
    opts: &CoverageOptions,
    tol: f64,
    traced: &(dyn Fn() + Sync),
) -> Result<Option<(Family, bool, usize)>> {
    let reach = chain.reach();
    let start_angle = super::path::start_polar(chain, start).1;
    let Some((mags, rim, refine)) = magnitudes(spec, sign, opts.initial) else {
        return Ok(None);
    };
    let members = sweep_with_progress(
        chain,
        std::slice::from_ref(start),
        &mags.iter().map(|m| sign * m).collect::<Vec<_>>(),
        &opts.trace,
        traced,
    )?;
    let mut paths: Vec<CyclePath> = members.into_iter().map(|m| m.path).collect();
    // A heavily damped chain turns so slowly at the smallest torques of a
    // range from 0 (1e-4 of the largest) that their first cycles outlast
    // max_duration. Such a chain turns quasi-statically, its TCP near the
    // rim the family starts from: those torques are left to the band
    // between the rim and the smallest torque whose cycle completes (their
    // count is reported).
    let mut slow = 0;
    if rim {
        slow = paths.iter().take_while(|p| !p.completed).count();
        if slow < paths.len() {
            paths.drain(..slow);
        } else {
            slow = 0;
        }
    }
    let check = 1024;
    let mut converged = true;
    if refine {
        loop {
            let pts: Vec<Vec<[f64; 2]>> = paths
                .iter()
                .map(|p| resample(Some(p), reach, start_angle, sign, check))
                .collect();
            let mut new = Vec::new();
            for i in 0..pts.len() - 1 {
                if max_gap(&pts[i], &pts[i + 1]) > tol {
                    new.push(split(paths[i].torque.abs(), paths[i + 1].torque.abs()));
                }
            }
            if new.is_empty() {
                break;
            }
            if paths.len() + new.len() > opts.max_torques {
                converged = false;
                break;
            }
            let torques: Vec<f64> = new.iter().map(|m| sign * m).collect();
            let more = sweep_with_progress(
                chain,
                std::slice::from_ref(start),
                &torques,
                &opts.trace,
                traced,
            )?;
            paths.extend(more.into_iter().map(|m| m.path));
            paths.sort_by(|a, b| a.torque.abs().total_cmp(&b.torque.abs()));
        }
    }
    if let Some(p) = paths.iter().find(|p| !p.completed) {
        return Err(Error::InvalidOption {
            field: "torque",
            value: p.torque,
            requirement: "the first cycle did not complete within max_duration; raise it or narrow the torque range",
        });
    }
    Ok(Some((Family { paths, rim, sign }, converged, slow)))
}

/// Rotate a point by `alpha` (rad, counter-clockwise) and mirror it (`x -> -x`) if asked.
fn transform(p: [f64; 2], alpha: f64, mirror: bool) -> [f64; 2] {
    let x = if mirror { -p[0] } else { p[0] };
    let (s, c) = alpha.sin_cos();
    [x * c - p[1] * s, x * s + p[1] * c]
}

/// Rasterize a family (rotated by `alpha`, mirrored if asked) into `raster`.
pub(super) fn rasterize(
    raster: &mut Raster,
    fam: &Family,
    reach: f64,
    start_angle: f64,
    alpha: f64,
    mirror: bool,
) {
    let cell = raster.cell();
    // Segments of about two cells: the chords' sagitta is far below a cell.
    let count_for =
        |p: &CyclePath| ((0.5 * p.arc_length() / cell).ceil() as usize).clamp(128, 20_000);
    let mut members: Vec<Vec<[f64; 2]>> = Vec::with_capacity(fam.paths.len() + 1);
    let count = fam.paths.iter().map(count_for).max().unwrap_or(256);
    if fam.rim {
        members.push(resample(None, reach, start_angle, fam.sign, count));
    }
    for p in &fam.paths {
        members.push(resample(Some(p), reach, start_angle, fam.sign, count));
    }
    for m in members.iter_mut() {
        for p in m.iter_mut() {
            *p = transform(*p, alpha, mirror);
        }
    }
    for m in &members {
        raster.mark_polyline(m);
    }
    for w in members.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        for j in 0..count - 1 {
            raster.fill_triangle(a[j], a[j + 1], b[j + 1]);
            raster.fill_triangle(a[j], b[j + 1], b[j]);
        }
    }
}

/// Coverage of the ideal disk by the reachable sets of `starts` under `spec`.
pub fn coverage(
    chain: &Chain,
    starts: &[State],
    spec: &TorqueSpec,
    opts: &CoverageOptions,
) -> Result<Coverage> {
    coverage_with_progress(chain, starts, spec, opts, &|| {})
}

/// [`coverage()`], calling `traced` after each traced path (from the worker
/// threads), e.g. to advance a progress counter: the number of paths is not
/// known in advance, the refinement decides it.
pub fn coverage_with_progress(
    chain: &Chain,
    starts: &[State],
    spec: &TorqueSpec,
    opts: &CoverageOptions,
    traced: &(dyn Fn() + Sync),
) -> Result<Coverage> {
    let plan = Plan::of(chain, starts, spec, opts)?;
    let families = (0..plan.jobs.len())
        .map(|job| plan.trace(chain, starts, spec, job, traced))
        .collect::<Result<Vec<_>>>()?;
    Ok(plan.assemble(chain, starts, spec, families))
}
