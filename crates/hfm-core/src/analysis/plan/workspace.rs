//! What a plan shape covers (`hfm workspace --segments K`): the region of
//! the ideal disk that the TCP paths of K-segment plans pass through, with
//! the coverage definition of MODEL.md.
//!
//! **Method.** A K-segment plan is K - 1 segments on a grid (each torque
//! among [`PlanShape::first_grid`] magnitudes per sign, each
//! switching time on the grid of [`PlanShape::switch_step`] up
//! to [`PlanShape::max_switch`]) followed by a last segment whose
//! torque takes every value of the range. The chain is swung through the
//! first segments and its state recorded at each switching time; from each
//! such *switch state* the last torque's family of first-cycle paths is
//! traced and filled as a constant torque's family is from a moving start
//! ([`super::super::coverage_pegs`]: refined until adjacent paths lie
//! within the tolerance, filled only where they do, no rim, a time cap of
//! [`PlanShape::max_last`] on each path). The map is the union of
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

use super::fill::{advance, Last, SwitchState, Tally};
use super::grid::{first_torques, switch_times};
use super::workspace_spec::PlanShape;
use crate::analysis::coverage::{coverage_with_progress, CoverageOptions, TorqueSpec};
use crate::analysis::coverage_pegs::PegCells;
use crate::analysis::raster::Raster;
use crate::error::Result;
use crate::model::Chain;
use crate::state::State;

/// The most paths a last segment's family is refined to (or `max_torques`
/// if fewer): its paths, up to `max_last` long, may keep parting under
/// bisection as a whip's do; beyond it the map is reported as not converged
/// (a lower bound, as it is anyway).
pub const LAST_MAX_PATHS: usize = 256;

/// What [`plan_coverage`] maps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanCoverageOptions {
    /// The plans.
    pub shape: PlanShape,
    /// The motor's torque limit, N m.
    pub torque_range: (f64, f64),
    /// Raster, refinement of the last segment's family, tracing.
    pub coverage: CoverageOptions,
}

impl Default for PlanCoverageOptions {
    fn default() -> Self {
        Self {
            shape: PlanShape::default(),
            torque_range: crate::analysis::reach::DEFAULT_TORQUE_RANGE,
            coverage: CoverageOptions::default(),
        }
    }
}

impl PlanCoverageOptions {
    /// Check the options, naming the bad field.
    pub fn validate(&self) -> Result<()> {
        self.shape.validate()?;
        TorqueSpec::Range {
            lo: self.torque_range.0,
            hi: self.torque_range.1,
        }
        .validate()?;
        self.coverage.validate()
    }
}

/// The map of a set of starts.
#[derive(Debug, Clone)]
pub struct PlanCoverage {
    /// Segments per plan, K.
    pub segments: usize,
    /// Covered fraction of the ideal disk, 0..1.
    pub coverage: f64,
    /// Covered by the filled strips alone (an interval of last torques
    /// passes there) and the constant torques' map, 0..1: a lower bound,
    /// the second pass refines only where cells were still open.
    pub robust_coverage: f64,
    /// The constant torques' coverage of the same starts (K = 1), 0..1.
    pub single: f64,
    /// Switch states the last segment started from.
    pub switch_states: usize,
    /// Paths traced for the last segments (not counting K = 1's).
    pub paths: usize,
    /// Of those, paths cut at [`PlanShape::max_last`].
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
    /// The covered cells per start.
    pub start_rasters: Vec<Raster>,
    /// The constant torques' covered cells per start.
    pub single_rasters: Vec<Raster>,
    /// The robust cells per start (`robust_coverage`).
    pub robust_rasters: Vec<Raster>,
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
    let mut start_rasters = single.start_rasters.clone();
    // The constant torques' map fills between adjacent paths: robust.
    let mut robust_rasters = single.start_rasters.clone();
    let mut tally = Tally::default();
    let mut switch_states = 0;
    if opts.shape.segments >= 2 {
        let switches = switch_times(opts.shape.switch_step, opts.shape.max_switch)?;
        let both = first_torques(opts.torque_range, opts.shape.first_grid, &[1.0, -1.0])?;
        let positive = first_torques(opts.torque_range, opts.shape.first_grid, &[1.0])?;
        let mut copts = opts.coverage;
        copts.trace.max_duration = opts.shape.max_last;
        copts.max_torques = copts.max_torques.min(LAST_MAX_PATHS);
        copts.trace.max_spacing = copts.trace.max_spacing.max(reach / grid as f64);
        // The last torque's two ranges, each from its floor.
        let f = opts.shape.last_floor;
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
        for ((start, raster), robust) in starts
            .iter()
            .zip(start_rasters.iter_mut())
            .zip(robust_rasters.iter_mut())
        {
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
            let mut states = advance(
                chain,
                &origin,
                firsts,
                &switches,
                &opts.coverage.trace.solver,
            )?;
            for _ in 2..opts.shape.segments {
                states = advance(
                    chain,
                    &states,
                    &both,
                    &switches,
                    &opts.coverage.trace.solver,
                )?;
            }
            switch_states += states.len();
            // Two passes over the switch states: the last torque's first grid
            // alone, then refined only where the first pass left cells open
            // (the map is a lower bound either way; the passes keep it
            // independent of the number of threads).
            let never = |_: &[[f64; 2]], _: &[[f64; 2]], _: &[f64]| false;
            let first = last.fill_all(&states, &never, traced)?;
            robust.union(&first.robust);
            raster.union(&first.cells);
            // Refined where no strip covers a cell yet, or (the default)
            // where neither a strip nor a path does.
            let seen = if opts.shape.robust {
                robust.clone()
            } else {
                raster.clone()
            };
            tally.add(first.tally);
            if seen.coverage() >= 1.0 {
                continue;
            }
            let open = |a: &[[f64; 2]], b: &[[f64; 2]], gaps: &[f64]| {
                (0..gaps.len()).any(|j| {
                    let mid = [0.5 * (a[j][0] + b[j][0]), 0.5 * (a[j][1] + b[j][1])];
                    gaps[j] > tol && [a[j], b[j], mid].iter().any(|p| !seen.covered_at(*p))
                })
            };
            let second = last.fill_all(&states, &open, traced)?;
            robust.union(&second.robust);
            let (r, t) = (second.cells, second.tally);
            raster.union(&r);
            tally.add(t);
        }
        if chain.obstacles().is_some() {
            let cells = PegCells::of(chain, &single.raster);
            start_rasters.iter_mut().for_each(|r| cells.clear(r));
            robust_rasters.iter_mut().for_each(|r| cells.clear(r));
        }
    }
    let mut robust = Raster::new(grid, reach);
    robust_rasters.iter().for_each(|r| robust.union(r));
    let mut raster = Raster::new(grid, reach);
    start_rasters.iter().for_each(|r| raster.union(r));
    let core_radius = raster.core_radius();
    Ok(PlanCoverage {
        segments: opts.shape.segments,
        coverage: raster.coverage(),
        robust_coverage: robust.coverage(),
        single: single.coverage,
        switch_states,
        paths: tally.paths,
        truncated: tally.truncated,
        discontinuities: tally.discontinuities,
        converged: single.converged && !tally.unconverged,
        symmetry,
        core_radius,
        raster,
        start_rasters,
        single_rasters: single.start_rasters,
        robust_rasters,
    })
}
