//! How many links the recordings support: the same recordings fitted with
//! chains of N = 2, 3, ... links of the nominal chain's total length and
//! mass, each scored
//! by its residual, an information criterion and, with two recordings or
//! more, its leave-one-out prediction error ([`super::validation`]).
//!
//! With `m` residuals, `p` fitted parameters and residual sum of squares
//! `RSS`: `AIC = m ln(RSS / m) + 2 p` (Akaike 1974) and `BIC = m ln(RSS / m) +
//! p ln m` (Schwarz 1978), for Gaussian errors of unknown variance; the
//! smallest BIC is the chosen N (the held-out error is reported beside it).
//! Every N has the same parameters here (damping, frame, onsets), so the
//! criteria rank the models by their residual; they are reported so that
//! fits of other parameter sets compare too.
//!
//! Two ways to split ([`Split`]): equal links with the nominal chain's mass
//! position and mean damping ([`split_chain`]), or a rope
//! ([`crate::analysis::converge::Rope::chain`]: point masses at the links' middles,
//! the inner joints' damping `c N / L` of the rope's bending dissipation
//! `c`, the base joint's its own), whose `c` and base damping are read off
//! the nominal chain ([`rope_of`]).

use super::validation::cross_validate;
use super::{identify, FitSpec, Observation};
use crate::analysis::converge::Rope;
use crate::error::{Error, Result};
use crate::model::{Chain, ChainParams};
use crate::state::State;

/// One candidate number of links.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LinkModel {
    /// Number of links.
    pub links: usize,
    /// Residual RMS per axis, m.
    pub rms: f64,
    /// Number of residuals and of fitted parameters.
    pub residuals: usize,
    /// Number of fitted parameters.
    pub parameters: usize,
    /// Akaike's criterion.
    pub aic: f64,
    /// Schwarz's (Bayesian) criterion.
    pub bic: f64,
    /// Mean leave-one-out prediction error (RMS per axis), m; `None` with
    /// one recording.
    pub cv_rms: Option<f64>,
    /// The fitted damping per joint, N m s/rad.
    pub damping: Vec<f64>,
    /// Whether the fit converged.
    pub converged: bool,
}

/// The chain of `links` equal links with the total length, total mass,
/// mass position and mean damping of `nominal`.
pub fn split_chain(nominal: &Chain, links: usize) -> Result<Chain> {
    let b = nominal.damping().iter().sum::<f64>() / nominal.links() as f64;
    Chain::new(&ChainParams {
        links,
        length: vec![nominal.reach() / links as f64],
        mass: vec![nominal.total_mass() / links as f64],
        damping: vec![b],
        mass_at: nominal.mass_at(),
        ..ChainParams::default()
    })
}

/// How a candidate chain of N links is made from the nominal one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Split {
    /// Equal links ([`split_chain`]).
    #[default]
    Equal,
    /// A rope split into N ([`rope_of`]).
    Rope,
}

/// The rope of `nominal`: its reach and total mass, the bending
/// dissipation `c = mean inner damping x L / N` (so that its own split has
/// its inner damping), the base damping its first joint's.
pub fn rope_of(nominal: &Chain) -> Rope {
    let b = nominal.damping();
    let n = nominal.links();
    let inner = if n > 1 {
        b[1..].iter().sum::<f64>() / (n - 1) as f64
    } else {
        b[0]
    };
    Rope {
        length: nominal.reach(),
        mass: nominal.total_mass(),
        bending_damping: inner * nominal.reach() / n as f64,
        base_damping: b[0],
        bending_stiffness: 0.0,
    }
}

/// The candidate of `links` links of `nominal` split as `split`.
pub fn candidate(nominal: &Chain, links: usize, split: Split) -> Result<Chain> {
    match split {
        Split::Equal => split_chain(nominal, links),
        Split::Rope => rope_of(nominal).chain(links),
    }
}

/// Fit `recs` with each number of links of `candidates` ([`split_chain`]
/// of `nominal`), in order.
pub fn select_links(
    nominal: &Chain,
    recs: &[Observation],
    spec: &FitSpec,
    candidates: &[usize],
) -> Result<Vec<LinkModel>> {
    select_split(nominal, recs, spec, candidates, Split::Equal)
}

/// Fit `recs` with each number of links of `candidates`, `nominal` split as
/// `split` ([`candidate`]), in order.
pub fn select_split(
    nominal: &Chain,
    recs: &[Observation],
    spec: &FitSpec,
    candidates: &[usize],
    split: Split,
) -> Result<Vec<LinkModel>> {
    if candidates.is_empty() || candidates.iter().any(|&n| !(1..=100).contains(&n)) {
        return Err(Error::InvalidOption {
            field: "select_links",
            value: candidates
                .iter()
                .copied()
                .find(|&n| !(1..=100).contains(&n))
                .unwrap_or(0) as f64,
            requirement: "give one or more numbers of links in 1..=100",
        });
    }
    let model = |&n: &usize| -> Result<LinkModel> {
        let chain = candidate(nominal, n, split)?;
        let start = State::straight(n, 0.0);
        let spec = &super::spec_for(&chain, recs, spec);
        let fit = identify(&chain, &start, recs, spec)?;
        let residuals = 2
            * (recs.iter())
                .map(|r| {
                    r.xy.iter()
                        .filter(|p| !p[0].is_nan() && !p[1].is_nan())
                        .count()
                })
                .sum::<usize>();
        let parameters = fit.estimates.len();
        let m = residuals as f64;
        // rms is per axis: RSS = rms^2 m.
        let log_like = m * (fit.rms * fit.rms).max(1e-300).ln();
        let cv_rms = if recs.len() >= 2 {
            // The folds start where the whole fit ended (its damping and
            // frame): the same optima, fewer iterations.
            let warm = FitSpec {
                frame: spec.fit_frame.then_some(fit.frame).or(spec.frame),
                ..spec.clone()
            };
            let folds = cross_validate(&fit.chain, &start, recs, &warm)?;
            Some(folds.iter().map(|f| f.held_out.rms).sum::<f64>() / folds.len() as f64)
        } else {
            None
        };
        Ok(LinkModel {
            links: n,
            rms: fit.rms,
            residuals,
            parameters,
            aic: log_like + 2.0 * parameters as f64,
            bic: log_like + parameters as f64 * m.ln(),
            cv_rms,
            damping: fit.chain.damping().to_vec(),
            converged: fit.converged,
        })
    };
    // The candidates on all cores (each fit is sequential).
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        candidates.par_iter().map(model).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        candidates.iter().map(model).collect()
    }
}

/// The candidate with the smallest BIC.
pub fn chosen(models: &[LinkModel]) -> Option<&LinkModel> {
    models.iter().min_by(|a, b| a.bic.total_cmp(&b.bic))
}
