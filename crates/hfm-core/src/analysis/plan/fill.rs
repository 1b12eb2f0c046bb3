//! The pieces of [`super::workspace`]: the switch states after the first
//! segments, and the fillings of the last segment's families from them.

use super::grid::states_after;
pub(super) use super::grid::SwitchState;
use crate::analysis::coverage::{CoverageOptions, Family, TorqueSpec};
use crate::analysis::coverage_pegs::{self, Worth};
use crate::analysis::path::CyclePath;
use crate::analysis::raster::Raster;
use crate::error::Result;
use crate::model::Chain;

/// The states after one more segment from each of `from`: every torque of
/// `torques`, recorded at each switching time after the state's own.
pub(super) fn advance(
    chain: &Chain,
    from: &[SwitchState],
    torques: &[f64],
    switches: &[f64],
    solver: &crate::simulator::SolverOptions,
) -> Result<Vec<SwitchState>> {
    let one = |(s, &tau): (&SwitchState, &f64)| {
        states_after(chain, (s.t, &s.state), tau, switches, solver)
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
pub(super) struct Last<'a> {
    pub chain: &'a Chain,
    pub lasts: Vec<(f64, TorqueSpec)>,
    pub copts: CoverageOptions,
    pub tol: f64,
    pub mirror: Option<f64>,
}

impl Last<'_> {
    /// The fillings of the families from every switch state (both signs,
    /// and mirrored under the symmetry), refined where `worth` says: the
    /// cells the paths and strips cover, the cells of the strips alone
    /// (reached by an interval of last torques), and their tallies.
    pub fn fill_all(
        &self,
        states: &[SwitchState],
        worth: Worth,
        traced: &(dyn Fn() + Sync),
    ) -> Result<Filled> {
        let (grid, reach) = (self.copts.grid, self.chain.reach());
        let fill = |s: &SwitchState| -> Result<Filled> {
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
            Ok(Filled {
                cells: r,
                robust,
                tally: t,
            })
        };
        let empty = || Filled {
            cells: Raster::new(grid, reach),
            robust: Raster::new(grid, reach),
            tally: Tally::default(),
        };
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

/// What [`Last::fill_all`] covers.
pub(super) struct Filled {
    /// Cells the paths pass through or the strips fill.
    pub cells: Raster,
    /// Cells of the strips alone.
    pub robust: Raster,
    pub tally: Tally,
}

/// Two fillings, joined.
fn merge(mut a: Filled, b: Filled) -> Filled {
    a.cells.union(&b.cells);
    a.robust.union(&b.robust);
    a.tally.add(b.tally);
    a
}

/// Tallies of the last segments' families.
#[derive(Default, Clone, Copy)]
pub(super) struct Tally {
    pub paths: usize,
    pub truncated: usize,
    pub discontinuities: usize,
    pub unconverged: bool,
}

impl Tally {
    pub fn add(&mut self, o: Tally) {
        self.paths += o.paths;
        self.truncated += o.truncated;
        self.discontinuities += o.discontinuities;
        self.unconverged |= o.unconverged;
    }
}
