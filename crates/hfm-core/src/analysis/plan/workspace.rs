//! What a plan shape covers (`hfm workspace --segments K`): the region of
//! the ideal disk that the TCP paths of K-segment plans pass through, with
//! the coverage definition of MODEL.md.
//!
//! **Method.** A K-segment plan is K - 1 segments on a grid (each torque
//! among [`PlanCoverageOptions::first_grid`] magnitudes per sign, each
//! switching time on the grid of [`PlanCoverageOptions::switch_step`] up
//! to [`PlanCoverageOptions::max_switch`]) followed by a last segment whose
//! torque takes every value of the range. The chain is swung through the
//! first segments and its state recorded at each switching time; from each
//! such *switch state* the last torque's family of first-cycle paths is
//! traced and filled as a constant torque's family is from a moving start
//! ([`super::super::coverage_pegs`]: refined until adjacent paths lie
//! within the tolerance, filled only where they do, no rim, a time cap of
//! [`PlanCoverageOptions::max_last`] on each path). The map is the union of
//! those fillings and of the constant torques' coverage (K = 1, which every
//! K includes: a plan may keep its torque). The first segments' paths up to
//! their switch belong to the K = 1 family already.
//!
//! The first segments are sampled, not refined, so the map is a lower
//! bound that grows as their grid is refined (the README reports it at two
//! grids). Under the mirror symmetry of the coverage (a symmetric chain,
//! no pegs, starts at rest with all links at one angle) a plan and its
//! mirror image (every torque negated) cover mirror regions: only plans
//! whose first torque is positive are traced, and their fillings are drawn
//! mirrored as well.

use super::search::{first_torques, switch_times};
use crate::analysis::coverage::{coverage_with_progress, CoverageOptions, Family, TorqueSpec};
use crate::analysis::coverage_pegs::{self, PegCells, Worth};
use crate::analysis::path::CyclePath;
use crate::analysis::raster::Raster;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::Simulator;
use crate::state::State;

/// What [`plan_coverage`] maps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanCoverageOptions {
    /// Segments per plan, K (1..=3).
    pub segments: usize,
    /// The motor's torque limit, N m.
    pub torque_range: (f64, f64),
    /// Raster, refinement of the last segment's family, tracing.
    pub coverage: CoverageOptions,
    /// Torque magnitudes per sign of every segment but the last.
    pub first_grid: usize,
    /// Step of the switching times, s (a multiple of 1/250 s).
    pub switch_step: f64,
    /// Latest switching time, s.
    pub max_switch: f64,
    /// Longest the last segment's path is traced, s.
    pub max_last: f64,
    /// The last torque's smallest magnitude, as a fraction of the limit of
    /// its sign (a smaller torque barely steers a moving chain, and its path
    /// coasts for long before its cycle ends).
    pub last_floor: f64,
}

impl Default for PlanCoverageOptions {
    fn default() -> Self {
        Self {
            segments: 2,
            torque_range: (-0.3, 0.3),
            coverage: CoverageOptions {
                grid: 200,
                ..CoverageOptions::default()
            },
            first_grid: 6,
            switch_step: 0.02,
            max_switch: 0.2,
            max_last: 1.0,
            last_floor: 0.01,
        }
    }
}

impl PlanCoverageOptions {
    /// Check the options, naming the bad field.
    pub fn validate(&self) -> Result<()> {
        if !(1..=3).contains(&self.segments) {
            return Err(Error::InvalidOption {
                field: "segments",
                value: self.segments as f64,
                requirement: "must be 1, 2 or 3",
            });
        }
        TorqueSpec::Range {
            lo: self.torque_range.0,
            hi: self.torque_range.1,
        }
        .validate()?;
        self.coverage.validate()?;
        if !(self.max_last.is_finite() && self.max_last > 0.0) {
            return Err(Error::InvalidOption {
                field: "max_last",
                value: self.max_last,
                requirement: "must be positive and finite (s)",
            });
        }
        if !(self.last_floor > 0.0 && self.last_floor < 1.0) {
            return Err(Error::InvalidOption {
                field: "last_floor",
                value: self.last_floor,
                requirement: "must lie strictly between 0 and 1 (a fraction of the limit)",
            });
        }
        first_torques(self.torque_range, self.first_grid, &[1.0])?;
        switch_times(self.switch_step, self.max_switch).map(|_| ())
    }
}

/// The map of one start set.
#[derive(Debug, Clone)]
pub struct PlanCoverage {
    /// Segments per plan, K.
    pub segments: usize,
    /// Covered fraction of the ideal disk, 0..1.
    pub coverage: f64,
    /// The constant torques' coverage of the same starts (K = 1), 0..1.
    pub single: f64,
    /// Switch states the last segment started from.
    pub switch_states: usize,
    /// Paths traced for the last segments (not counting K = 1's).
    pub paths: usize,
    /// Of those, paths cut at [`PlanCoverageOptions::max_last`].
    pub truncated: usize,
    /// Torque intervals whose paths part for good (not filled).
    pub discontinuities: usize,
    /// Whether every family's refinement stayed within `max_torques`.
    pub converged: bool,
    /// Whether the mirror symmetry was used.
    pub symmetry: bool,
    /// Distance from the motor axis to the nearest covered cell's centre, m.
    pub core_radius: f64,
    /// The covered cells.
    pub raster: Raster,
}

/// A state the last segment starts from.
struct SwitchState {
    /// When, s.
    t: f64,
    state: State,
}

/// The states after one more segment from each of `from`: every torque of
/// `torques`, recorded at each switching time after the state's own.
fn advance(
    chain: &Chain,
    from: &[SwitchState],
    torques: &[f64],
    switches: &[f64],
    opts: &PlanCoverageOptions,
) -> Result<Vec<SwitchState>> {
    let solver = &opts.coverage.trace.solver;
    let one = |(s, &tau): (&SwitchState, &f64)| -> Result<Vec<SwitchState>> {
        let mut sim = Simulator::new(chain.clone(), &s.state, tau, solver)?;
        let mut out = Vec::new();
        for &ts in switches.iter().filter(|&&ts| ts > s.t + 1e-12) {
            sim.advance_to(ts - s.t)?;
            out.push(SwitchState {
                t: ts,
                state: State::from_vector(sim.y()),
            });
        }
        Ok(out)
    };
    let pairs: Vec<(&SwitchState, &f64)> = from
        .iter()
        .flat_map(|s| torques.iter().map(move |t| (s, t)))
        .collect();
    #[cfg(feature = "parallel")]
    let next: Vec<Vec<SwitchState>> = {
        use rayon::prelude::*;
        pairs.into_par_iter().map(one).collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let next: Vec<Vec<SwitchState>> = pairs.into_iter().map(one).collect::<Result<_>>()?;
    Ok(next.into_iter().flatten().collect())
}

/// Reflect a point across the line through the motor axis along the
/// direction of a start with all links at `alpha` (rad).
fn reflect(p: [f64; 2], alpha: f64) -> [f64; 2] {
    // The straight chain at `alpha` points along (sin alpha, -cos alpha).
    let (s, c) = alpha.sin_cos();
    let d = [s, -c];
    let k = 2.0 * (p[0] * d[0] + p[1] * d[1]);
    [k * d[0] - p[0], k * d[1] - p[1]]
}

fn reflected(fam: &Family, alpha: f64) -> Family {
    let paths = fam
        .paths
        .iter()
        .map(|p| {
            let (x, y) =
                p.x.iter()
                    .zip(&p.y)
                    .map(|(&x, &y)| {
                        let [a, b] = reflect([x, y], alpha);
                        (a, b)
                    })
                    .unzip();
            CyclePath { x, y, ..p.clone() }
        })
        .collect();
    Family {
        paths,
        rim: false,
        sign: -fam.sign,
    }
}

/// What the last segment's families share: the chain, the last torque's
/// ranges per sign, the options, the tolerance (m), and the start's angle
/// (rad) when the mirror symmetry is used.
struct Last<'a> {
    chain: &'a Chain,
    lasts: Vec<(f64, TorqueSpec)>,
    copts: CoverageOptions,
    tol: f64,
    mirror: Option<f64>,
}

impl Last<'_> {
    /// The fillings of the families from every switch state (both signs,
    /// and mirrored under the symmetry), refined where `worth` says, and
    /// their tallies.
    fn fill_all(
        &self,
        states: &[SwitchState],
        worth: Worth,
        traced: &(dyn Fn() + Sync),
    ) -> Result<(Raster, Tally)> {
        let (grid, reach) = (self.copts.grid, self.chain.reach());
        let fill = |s: &SwitchState| -> Result<(Raster, Tally)> {
            let mut r = Raster::new(grid, reach);
            let mut robust = Raster::new(grid, reach);
            let mut t = Tally::default();
            for (sign, last) in &self.lasts {
                let refine = (self.tol, Some(worth));
                let Some(f) = coverage_pegs::family(
                    self.chain,
                    &s.state,
                    *sign,
                    last,
                    &self.copts,
                    refine,
                    traced,
                )?
                else {
                    continue;
                };
                t.add(Tally {
                    paths: f.family.paths.len(),
                    truncated: f.truncated,
                    discontinuities: f.discontinuities,
                    unconverged: !f.converged,
                });
                coverage_pegs::rasterize(&mut r, &mut robust, &f.family, self.tol);
                if let Some(alpha) = self.mirror {
                    let m = reflected(&f.family, alpha);
                    coverage_pegs::rasterize(&mut r, &mut robust, &m, self.tol);
                }
            }
            Ok((r, t))
        };
        let empty = || (Raster::new(grid, reach), Tally::default());
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            states
                .par_iter()
                .map(fill)
                .try_fold(empty, |acc, x| x.map(|x| merge(acc, x)))
                .try_reduce(empty, |a, b| Ok(merge(a, b)))
        }
        #[cfg(not(feature = "parallel"))]
        states
            .iter()
            .map(fill)
            .try_fold(empty(), |acc, x| x.map(|x| merge(acc, x)))
    }
}

/// Two fillings and their tallies, joined.
fn merge((mut a, mut ta): (Raster, Tally), (b, tb): (Raster, Tally)) -> (Raster, Tally) {
    a.union(&b);
    ta.add(tb);
    (a, ta)
}

/// Tallies of the last segments' families.
#[derive(Default, Clone, Copy)]
struct Tally {
    paths: usize,
    truncated: usize,
    discontinuities: usize,
    unconverged: bool,
}

impl Tally {
    fn add(&mut self, o: Tally) {
        self.paths += o.paths;
        self.truncated += o.truncated;
        self.discontinuities += o.discontinuities;
        self.unconverged |= o.unconverged;
    }
}

/// The coverage of the ideal disk by the TCP paths of K-segment plans from
/// `starts` (at rest or moving), for the motor's torque range (module
/// docs). `traced` is called after each traced path.
pub fn plan_coverage(
    chain: &Chain,
    starts: &[State],
    opts: &PlanCoverageOptions,
    traced: &(dyn Fn() + Sync),
) -> Result<PlanCoverage> {
    opts.validate()?;
    let (lo, hi) = opts.torque_range;
    let spec = TorqueSpec::Range { lo, hi };
    let single = coverage_with_progress(chain, starts, &spec, &opts.coverage, traced)?;
    let reach = chain.reach();
    let grid = opts.coverage.grid;
    let symmetry = single.symmetry;
    let mut raster = single.raster.clone();
    let mut tally = Tally::default();
    let mut switch_states = 0;
    if opts.segments >= 2 {
        let switches = switch_times(opts.switch_step, opts.max_switch)?;
        let both = first_torques(opts.torque_range, opts.first_grid, &[1.0, -1.0])?;
        let positive = first_torques(opts.torque_range, opts.first_grid, &[1.0])?;
        let mut copts = opts.coverage;
        copts.trace.max_duration = opts.max_last;
        copts.trace.max_spacing = copts.trace.max_spacing.max(reach / grid as f64);
        // The last torque's two ranges, each from its floor.
        let f = opts.last_floor;
        let lasts: Vec<(f64, TorqueSpec)> = [
            (hi > 0.0).then(|| {
                (
                    1.0,
                    TorqueSpec::Range {
                        lo: (f * hi).max(lo),
                        hi,
                    },
                )
            }),
            (lo < 0.0).then(|| {
                (
                    -1.0,
                    TorqueSpec::Range {
                        lo,
                        hi: (f * lo).min(hi),
                    },
                )
            }),
        ]
        .into_iter()
        .flatten()
        .collect();
        let tol = copts.tolerance_cells * 2.0 * reach / grid as f64;
        for start in starts {
            let last = Last {
                chain,
                lasts: lasts.clone(),
                copts,
                tol,
                mirror: symmetry.then_some(start.theta[0]),
            };
            let firsts = if symmetry { &positive } else { &both };
            let origin = [SwitchState {
                t: 0.0,
                state: start.clone(),
            }];
            let mut states = advance(chain, &origin, firsts, &switches, opts)?;
            for _ in 2..opts.segments {
                states = advance(chain, &states, &both, &switches, opts)?;
            }
            switch_states += states.len();
            // Two passes over the switch states: the last torque's first grid
            // alone, then refined only where the first pass left cells
            // uncovered (the map is a lower bound either way; the passes keep
            // it independent of the number of threads).
            let never = |_: &[[f64; 2]], _: &[[f64; 2]], _: &[f64]| false;
            let (first, t1) = last.fill_all(&states, &never, traced)?;
            let mut seen = raster.clone();
            seen.union(&first);
            raster.union(&first);
            tally.add(t1);
            if seen.coverage() >= 1.0 {
                continue;
            }
            let open = |a: &[[f64; 2]], b: &[[f64; 2]], gaps: &[f64]| {
                (0..gaps.len()).any(|j| {
                    let mid = [0.5 * (a[j][0] + b[j][0]), 0.5 * (a[j][1] + b[j][1])];
                    gaps[j] > tol && [a[j], b[j], mid].iter().any(|p| !seen.covered_at(*p))
                })
            };
            let (r, t) = last.fill_all(&states, &open, traced)?;
            raster.union(&r);
            tally.add(t);
        }
        if chain.obstacles().is_some() {
            PegCells::of(chain, &raster).clear(&mut raster);
        }
    }
    let core_radius = (0..grid)
        .flat_map(|j| (0..grid).map(move |i| (i, j)))
        .filter(|&(i, j)| raster.cells[j * grid + i])
        .map(|(i, j)| {
            let [x, y] = raster.center(i, j);
            x.hypot(y)
        })
        .fold(f64::INFINITY, f64::min);
    Ok(PlanCoverage {
        segments: opts.segments,
        coverage: raster.coverage(),
        single: single.coverage,
        switch_states,
        paths: tally.paths,
        truncated: tally.truncated,
        discontinuities: tally.discontinuities,
        converged: single.converged && !tally.unconverged,
        symmetry,
        core_radius,
        raster,
    })
}
