//! A search over peg positions for the pivot study: the pivoting arm of
//! one peg at each position of a grid, against the free chain's arm.

use super::{free_arm, pivot_arm, Outcome, PivotSpec};
use crate::contact::{ContactModel, Peg};
use crate::error::Result;
use crate::model::Chain;
use crate::state::State;

/// One peg position of a search and its pivoting arm.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PegTrial {
    /// The peg.
    pub peg: Peg,
    /// Its pivoting arm, or why there is none.
    pub pivot: Outcome,
    /// Its spread of the nearest approaches over the free chain's.
    pub spread_ratio: Option<f64>,
}

/// A search over peg positions: the free chain's arm and each position's.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PivotSearch {
    /// The free chain's arm.
    pub free: Outcome,
    /// One trial per peg position, in the order given.
    pub trials: Vec<PegTrial>,
    /// The trial of the smallest spread among those that pivot.
    pub best: Option<usize>,
    /// How many trials pivot, and how many of those reduce the spread.
    pub pivoting: usize,
    /// Trials whose spread ratio is below 1.
    pub reducing: usize,
}

/// Peg positions of radius `radius` (m) on a square grid of step `step` (m)
/// over the rectangle `[x0, x1] x [y0, y1]` (m), kept where the whole peg
/// lies in the ideal disk of `chain` and clear of `target` by a radius:
/// the positions of a [`search`]. Row by row from `(x0, y0)`.
pub fn peg_grid(
    chain: &Chain,
    target: [f64; 2],
    [x0, x1, y0, y1]: [f64; 4],
    step: f64,
    radius: f64,
) -> Result<Vec<Peg>> {
    for (field, v) in [("search_step", step), ("peg_radius", radius)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(crate::Error::InvalidOption {
                field,
                value: v,
                requirement: "must be positive and finite (m)",
            });
        }
    }
    if !([x0, x1, y0, y1].iter().all(|v| v.is_finite()) && x0 <= x1 && y0 <= y1) {
        return Err(crate::Error::InvalidOption {
            field: "search_area",
            value: if x0 > x1 { x0 } else { y0 },
            requirement: "needs finite x0 <= x1 and y0 <= y1 (m)",
        });
    }
    let count = |a: f64, b: f64| ((b - a) / step + 1e-9).floor() as usize + 1;
    let (nx, ny) = (count(x0, x1), count(y0, y1));
    if nx.saturating_mul(ny) > 100_000 {
        return Err(crate::Error::InvalidOption {
            field: "search_step",
            value: step,
            requirement: "gives more than 100000 positions: take a larger step",
        });
    }
    let mut out = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = (x0 + i as f64 * step, y0 + j as f64 * step);
            let inside = x.hypot(y) + radius < chain.reach();
            let clear = (x - target[0]).hypot(y - target[1]) > 2.0 * radius;
            if inside && clear {
                out.push(Peg::new(x, y, radius));
            }
        }
    }
    Ok(out)
}

/// The free arm of `chain` (its pegs removed), then the pivoting arm for
/// each peg of `pegs` in turn (one peg at a time, with the contact law
/// `contact`); a peg that holds the start is reported as such rather than
/// failing the search. `progress` is told how many positions are done.
pub fn search(
    chain: &Chain,
    start: &State,
    spec: &PivotSpec,
    pegs: &[Peg],
    contact: ContactModel,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<PivotSearch> {
    spec.validate()?;
    let free_chain = chain.without_obstacles();
    let free = free_arm(&free_chain, start, spec)?;
    let free_spread = free.arm().map(|a| a.approach.nearest_spread);
    let mut trials = Vec::with_capacity(pegs.len());
    for (i, &peg) in pegs.iter().enumerate() {
        let pegged = free_chain.clone().with_obstacles(&[peg], contact)?;
        let pivot = match crate::contact::check_starts(&pegged, std::slice::from_ref(start)) {
            Err(e) => Outcome::None(e.to_string()),
            Ok(()) => pivot_arm(&pegged, start, spec)?,
        };
        let spread_ratio = pivot
            .arm()
            .zip(free_spread)
            .map(|(a, f)| a.approach.nearest_spread / f);
        trials.push(PegTrial {
            peg,
            pivot,
            spread_ratio,
        });
        progress(i + 1);
    }
    let best = (trials.iter().enumerate())
        .filter_map(|(i, t)| t.pivot.arm().map(|a| (i, a.approach.nearest_spread)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i);
    let pivoting = trials.iter().filter(|t| t.pivot.arm().is_some()).count();
    let reducing = (trials.iter())
        .filter(|t| t.spread_ratio.is_some_and(|r| r < 1.0))
        .count();
    Ok(PivotSearch {
        free,
        trials,
        best,
        pivoting,
        reducing,
    })
}
