//! A coverage map as families: one per start and torque sign (or one
//! canonical family under symmetry), each traced and refined by itself
//! ([`mod@super::coverage`]), then drawn into the rasters. The families are the
//! items of a shard ([`super::shard`], [`super::coverage_spec::coverage_part`]):
//! traced anywhere, in any number of parts, they give the same map, every
//! cell and number, as one process.

use super::coverage::{family, is_equal_angle_rest, rasterize};
use super::coverage::{Coverage, CoverageOptions, Family, TorqueSpec};
use super::coverage_pegs::PegCells;
use super::raster::Raster;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;

/// One family as a shard traces it: the item of `hfm workspace --shard`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TracedFamily {
    /// The family (`None`: the torques have none of its sign).
    pub family: Option<Family>,
    /// Whether its refinement met the tolerance within `max_torques`.
    pub converged: bool,
    /// Among pegs: intervals of torque whose paths part for good.
    pub discontinuities: usize,
    /// Paths ended at the time cap: among pegs, neither complete nor at
    /// rest; on a free chain, the smallest torques of a range from 0 whose
    /// first cycle outlasts max_duration (left to the rim band).
    pub truncated: usize,
}

/// The number of families (the items of a shard) of the coverage of
/// `starts`.
pub fn coverage_items(
    chain: &Chain,
    starts: &[State],
    spec: &TorqueSpec,
    opts: &CoverageOptions,
) -> Result<usize> {
    Ok(Plan::of(chain, starts, spec, opts)?.jobs.len())
}

/// Trace family `index` (of [`coverage_items`]) of the coverage of `starts`.
pub fn trace_family(
    chain: &Chain,
    starts: &[State],
    spec: &TorqueSpec,
    opts: &CoverageOptions,
    index: usize,
    traced: &(dyn Fn() + Sync),
) -> Result<TracedFamily> {
    let plan = Plan::of(chain, starts, spec, opts)?;
    if index >= plan.jobs.len() {
        return Err(Error::Incomplete(format!(
            "family {index} of a coverage of {} families",
            plan.jobs.len()
        )));
    }
    plan.trace(chain, starts, spec, index, traced)
}

/// The coverage of `starts` from its traced families, each once and in
/// the order of [`trace_family`]'s indices (from any number of shards):
/// the same, every number and cell, as [`super::coverage()`].
pub fn coverage_of_families(
    chain: &Chain,
    starts: &[State],
    spec: &TorqueSpec,
    opts: &CoverageOptions,
    families: Vec<TracedFamily>,
) -> Result<Coverage> {
    let plan = Plan::of(chain, starts, spec, opts)?;
    if families.len() != plan.jobs.len() {
        return Err(Error::Incomplete(format!(
            "{} families for a coverage of {}",
            families.len(),
            plan.jobs.len()
        )));
    }
    Ok(plan.assemble(chain, starts, spec, families))
}

/// What a coverage computes, decided before anything is traced.
pub(super) struct Plan {
    /// The options, paths sampled at half a cell.
    opts: CoverageOptions,
    /// Largest gap between adjacent paths, m.
    tol: f64,
    /// Whether the starts are rotations of the canonical start.
    symmetry: bool,
    /// Whether the negative torques mirror the positive ones.
    symmetric_spec: bool,
    /// The families, in order: (start index, or `None` for the canonical
    /// start under symmetry; torque sign).
    pub(super) jobs: Vec<(Option<usize>, f64)>,
}

impl Plan {
    pub(super) fn of(
        chain: &Chain,
        starts: &[State],
        spec: &TorqueSpec,
        opts: &CoverageOptions,
    ) -> Result<Plan> {
        if starts.is_empty() {
            return Err(Error::InvalidOption {
                field: "starts",
                value: 0.0,
                requirement: "at least one start configuration is needed",
            });
        }
        opts.validate()?;
        spec.validate()?;
        // Every start outside the pegs, before anything is traced.
        crate::contact::check_starts(chain, starts)?;
        let reach = chain.reach();
        let tol = opts.tolerance_cells * 2.0 * reach / opts.grid as f64;
        // Sample the paths at half a cell: finer adds nothing to the raster.
        let mut opts = *opts;
        opts.trace.max_spacing = opts.trace.max_spacing.max(reach / opts.grid as f64);
        let symmetric_spec = match spec {
            TorqueSpec::Range { lo, hi } => *lo == -*hi,
            TorqueSpec::List(l) => {
                let mut p: Vec<f64> = l.iter().filter(|t| **t > 0.0).copied().collect();
                let mut m: Vec<f64> = l.iter().filter(|t| **t < 0.0).map(|t| -t).collect();
                p.sort_by(f64::total_cmp);
                m.sort_by(f64::total_cmp);
                p.dedup();
                m.dedup();
                p == m
            }
        };
        let among_pegs = chain.obstacles().is_some();
        let symmetry =
            !among_pegs && chain.is_symmetric() && starts.iter().all(is_equal_angle_rest);
        // Under symmetry a symmetric spec's negative family is the mirror
        // image of the positive one (and a symmetric spec without positive
        // torques has no negative ones either).
        let jobs = if symmetry && symmetric_spec {
            vec![(None, 1.0)]
        } else if symmetry {
            vec![(None, 1.0), (None, -1.0)]
        } else {
            (0..starts.len())
                .flat_map(|i| [(Some(i), 1.0), (Some(i), -1.0)])
                .collect()
        };
        Ok(Plan {
            opts,
            tol,
            symmetry,
            symmetric_spec,
            jobs,
        })
    }

    /// Trace family `job`.
    pub(super) fn trace(
        &self,
        chain: &Chain,
        starts: &[State],
        spec: &TorqueSpec,
        job: usize,
        traced: &(dyn Fn() + Sync),
    ) -> Result<TracedFamily> {
        let (start, sign) = self.jobs[job];
        let canonical;
        let state = match start {
            Some(i) => &starts[i],
            None => {
                canonical = State::straight(chain.links(), 0.0);
                &canonical
            }
        };
        let none = TracedFamily {
            family: None,
            converged: true,
            discontinuities: 0,
            truncated: 0,
        };
        if chain.obstacles().is_some() {
            let tol = (self.tol, None);
            let f =
                super::coverage_pegs::family(chain, state, sign, spec, &self.opts, tol, traced)?;
            return Ok(f.map_or(none, |f| TracedFamily {
                family: Some(f.family),
                converged: f.converged,
                discontinuities: f.discontinuities,
                truncated: f.truncated,
            }));
        }
        let f = family(chain, state, sign, spec, &self.opts, self.tol, traced)?;
        Ok(match f {
            Some((family, converged, slow)) => TracedFamily {
                family: Some(family),
                converged,
                truncated: slow,
                ..none
            },
            None => none,
        })
    }

    /// The coverage from its traced families (in the order of the jobs).
    pub(super) fn assemble(
        &self,
        chain: &Chain,
        starts: &[State],
        spec: &TorqueSpec,
        families: Vec<TracedFamily>,
    ) -> Coverage {
        let opts = &self.opts;
        let reach = chain.reach();
        let mut torques: Vec<f64> = (families.iter())
            .flat_map(|f| {
                f.family
                    .iter()
                    .flat_map(|f| f.paths.iter().map(|p| p.torque))
            })
            .collect();
        torques.sort_by(f64::total_cmp);
        let among_pegs = chain.obstacles().is_some();
        let figures = Figures {
            torques,
            converged: families.iter().all(|f| f.converged),
            symmetry: self.symmetry,
            method: match (spec, among_pegs) {
                (TorqueSpec::Range { .. }, false) => "continuous-range",
                (TorqueSpec::List(_), false) => "torque-list",
                (TorqueSpec::Range { .. }, true) => "continuous-range-among-pegs",
                (TorqueSpec::List(_), true) => "torque-list-among-pegs",
            },
        };
        if among_pegs {
            return self.assemble_pegs(chain, starts, figures, &families);
        }
        // Extensible links reach past the rigid reach: the ideal disk is
        // then the disk of the farthest TCP of the traced first cycles
        // (MODEL.md); the rim stays the rigid reach (no stretch at tau -> 0).
        let disk = match chain.axial() {
            None => reach,
            Some(_) => families
                .iter()
                .flat_map(|f| f.family.iter().flat_map(|f| f.paths.iter()))
                .flat_map(|p| p.x.iter().zip(&p.y).map(|(x, y)| x.hypot(*y)))
                .fold(reach, f64::max),
        };
        let start_rasters: Vec<Raster> = if self.symmetry {
            let draw = |s: &State| {
                let alpha = s.theta[0];
                let mut r = Raster::new(opts.grid, disk);
                for (f, &(_, sign)) in families.iter().zip(&self.jobs) {
                    if let Some(f) = &f.family {
                        rasterize(&mut r, f, reach, 0.0, alpha, false);
                        if sign > 0.0 && self.symmetric_spec {
                            rasterize(&mut r, f, reach, 0.0, alpha, true);
                        }
                    }
                }
                r
            };
            #[cfg(feature = "parallel")]
            {
                use rayon::prelude::*;
                starts.par_iter().map(draw).collect()
            }
            #[cfg(not(feature = "parallel"))]
            {
                starts.iter().map(draw).collect()
            }
        } else {
            let mut rasters: Vec<Raster> = (0..starts.len())
                .map(|_| Raster::new(opts.grid, disk))
                .collect();
            for (f, &(start, _)) in families.iter().zip(&self.jobs) {
                if let (Some(f), Some(i)) = (&f.family, start) {
                    let angle = super::path::start_polar(chain, &starts[i]).1;
                    rasterize(&mut rasters[i], f, reach, angle, 0.0, false);
                }
            }
            rasters
        };
        let slow = PegFigures {
            truncated: families.iter().map(|f| f.truncated).sum(),
            ..PegFigures::default()
        };
        finish(opts, disk, reach, figures, slow, start_rasters)
    }

    /// Among pegs ([`super::coverage_pegs`]): the paths and the strips
    /// between close ones per start, the filled strips alone (robust), the
    /// pegs' cells cleared.
    fn assemble_pegs(
        &self,
        chain: &Chain,
        starts: &[State],
        figures: Figures,
        families: &[TracedFamily],
    ) -> Coverage {
        let opts = &self.opts;
        let reach = chain.reach();
        let peg_cells = PegCells::of(chain, &Raster::new(opts.grid, reach));
        let mut pegs = PegFigures {
            blocked: peg_cells.share,
            discontinuities: families.iter().map(|f| f.discontinuities).sum(),
            truncated: families.iter().map(|f| f.truncated).sum(),
            robust_rasters: Vec::with_capacity(starts.len()),
        };
        let mut start_rasters: Vec<Raster> = Vec::with_capacity(starts.len());
        for i in 0..starts.len() {
            let mut r = Raster::new(opts.grid, reach);
            let mut robust = Raster::new(opts.grid, reach);
            for (f, &(start, _)) in families.iter().zip(&self.jobs) {
                if let (Some(f), Some(true)) = (&f.family, start.map(|s| s == i)) {
                    super::coverage_pegs::rasterize(&mut r, &mut robust, f, self.tol);
                }
            }
            peg_cells.clear(&mut r);
            peg_cells.clear(&mut robust);
            pegs.robust_rasters.push(robust);
            start_rasters.push(r);
        }
        finish(opts, reach, reach, figures, pegs, start_rasters)
    }
}

/// What every coverage reports besides its rasters.
struct Figures {
    torques: Vec<f64>,
    converged: bool,
    symmetry: bool,
    method: &'static str,
}

/// What a coverage among pegs adds.
#[derive(Default)]
struct PegFigures {
    blocked: f64,
    discontinuities: usize,
    truncated: usize,
    robust_rasters: Vec<Raster>,
}

/// The coverage from the rasters per start.
fn finish(
    opts: &CoverageOptions,
    disk: f64,
    reach: f64,
    figures: Figures,
    pegs: PegFigures,
    start_rasters: Vec<Raster>,
) -> Coverage {
    let mut raster = Raster::new(opts.grid, disk);
    for r in &start_rasters {
        raster.union(r);
    }
    Coverage {
        coverage: raster.coverage(),
        disk_radius: disk,
        rigid_disk_coverage: raster.coverage_within(reach),
        per_start: start_rasters.iter().map(Raster::coverage).collect(),
        grid: opts.grid,
        torques: figures.torques,
        converged: figures.converged,
        symmetry: figures.symmetry,
        method: figures.method,
        blocked: pegs.blocked,
        discontinuities: pegs.discontinuities,
        truncated: pegs.truncated,
        robust_rasters: pegs.robust_rasters,
        raster,
        start_rasters,
    }
}
