//! Design studies: which chain should a lab build for one motor? A grid of
//! designs (number of links, length, mass and its profile along the chain,
//! damping, torque limit), each measured by what the paper measures: the
//! coverage of the ideal disk from the paper's start sets (Fig. 4), the
//! non-intersecting window of its constant-torque family (Fig. 3) and the
//! Monte-Carlo spread of its closed loop (Sec. VI), optionally the time and
//! miss at a target; and the Pareto front of coverage (more is better)
//! against spread (less is better).
//!
//! Every design is one item of the study: shard `I/N` evaluates the designs
//! `i mod N = I` ([`design_part`]) and [`design_merged`] gives the whole
//! study, bit for bit, from the parts.
//!
//! Scaling with the torque limit `tau_max`: the sweep uses the paper's torques
//! (0.02..0.09 N m) times `tau_max / 0.3` (the paper's limit), and the closed
//! loop the paper's feed-forward 0.05 N m times the same factor, so that
//! every design is asked the same question relative to its motor.

use hfm_core::analysis::shard::{in_order, Item, Shard};
use hfm_core::analysis::{
    run_coverage, run_sweep, CoverageSpec, Spacing, SweepSpec, TorqueSet, TorqueSpec,
};
use hfm_core::control::results::run_monte_carlo;
use hfm_core::control::spec::{ControlSpec, FeedForward, MonteCarloSpec};
use hfm_core::model::{PAPER_DAMPING, PAPER_LENGTH, PAPER_MASS};
use hfm_core::{Chain, ChainParams, Error, Result, SolverOptions, State};
use serde::{Deserialize, Serialize};

/// How the mass is spread over the links.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MassProfile {
    /// Every link the same mass.
    Uniform,
    /// Heaviest at the motor: link `k` (1-based) of `N` weighs in proportion
    /// to `N - k + 1`.
    Tapered,
    /// Heaviest at the tip: in proportion to `k`.
    TipHeavy,
}

impl MassProfile {
    /// The masses of `links` links of total mass `total`, kg.
    pub fn masses(self, links: usize, total: f64) -> Vec<f64> {
        let w = |k: usize| match self {
            MassProfile::Uniform => 1.0,
            MassProfile::Tapered => (links - k) as f64,
            MassProfile::TipHeavy => (k + 1) as f64,
        };
        let sum: f64 = (0..links).map(w).sum();
        (0..links).map(|k| total * w(k) / sum).collect()
    }

    /// Its name as the CLI and the tables spell it.
    pub fn name(self) -> &'static str {
        match self {
            MassProfile::Uniform => "uniform",
            MassProfile::Tapered => "tapered",
            MassProfile::TipHeavy => "tip-heavy",
        }
    }
}

/// The paper's torque limit, N m: the torques of a design scale with its
/// own limit over this one.
pub const PAPER_TORQUE_LIMIT: f64 = 0.3;

/// The grid of a design study and how each design is measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DesignGrid {
    /// Numbers of links.
    pub links: Vec<usize>,
    /// Total lengths, m (split equally over the links).
    pub total_length: Vec<f64>,
    /// Total masses, kg.
    pub total_mass: Vec<f64>,
    /// Mass profiles.
    pub profile: Vec<MassProfile>,
    /// Joint damping, N m s/rad (every joint).
    pub damping: Vec<f64>,
    /// Torque limits of the motor, N m.
    pub torque_limit: Vec<f64>,
    /// Raster cells across the diameter of each coverage map.
    pub coverage_grid: usize,
    /// Most traced paths per family of a coverage map.
    pub max_torques: usize,
    /// Monte-Carlo runs per design.
    pub runs: usize,
    /// Seed of the Monte-Carlo runs (run `i` of every design draws from
    /// `(seed, i)`).
    pub seed: u64,
    /// A target, m: the closed loop aims at it (feed-forward from the reach
    /// solver) and the time to it and the runs' miss are reported.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<[f64; 2]>,
}

impl Default for DesignGrid {
    /// 2 to 6 links of the paper's total length and mass, the three profiles,
    /// the paper's damping and torque limit: 15 designs.
    fn default() -> Self {
        Self {
            links: vec![2, 3, 4, 5, 6],
            total_length: vec![3.0 * PAPER_LENGTH],
            total_mass: vec![3.0 * PAPER_MASS],
            profile: vec![
                MassProfile::Uniform,
                MassProfile::Tapered,
                MassProfile::TipHeavy,
            ],
            damping: vec![PAPER_DAMPING],
            torque_limit: vec![PAPER_TORQUE_LIMIT],
            coverage_grid: 100,
            max_torques: 400,
            runs: 20,
            seed: 1,
            target: None,
        }
    }
}

/// One design of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// Its index in the study (the grid's order: links outermost, then
    /// length, mass, profile, damping, torque limit).
    pub index: usize,
    /// Number of links.
    pub links: usize,
    /// Total length, m.
    pub total_length: f64,
    /// Total mass, kg.
    pub total_mass: f64,
    /// Mass profile.
    pub profile: MassProfile,
    /// Joint damping, N m s/rad.
    pub damping: f64,
    /// Torque limit, N m.
    pub torque_limit: f64,
}

impl Design {
    /// The chain of the design.
    pub fn chain(&self) -> Result<Chain> {
        Chain::new(&ChainParams {
            links: self.links,
            length: vec![self.total_length / self.links as f64],
            mass: self.profile.masses(self.links, self.total_mass),
            damping: vec![self.damping],
            ..Default::default()
        })
    }
}

/// What a design achieves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignFigures {
    /// Coverage of the ideal disk from one start (all links at 0 deg, at
    /// rest) with torques in `[-tau_max, tau_max]`, 0..1: the study's
    /// measure of workspace.
    pub coverage: f64,
    /// The same from the starts {0, 180} deg.
    pub coverage_two_starts: f64,
    /// The same from the starts {0, 90, 180, 270} deg.
    pub coverage_four_starts: f64,
    /// Whether the three maps met their tolerance within `max_torques`.
    pub coverage_converged: bool,
    /// End of the non-intersecting window of the scaled paper sweep, deg.
    pub window_deg: f64,
    /// Largest Monte-Carlo spread of the closed loop, m: the study's
    /// measure of uncertainty.
    pub spread: f64,
    /// The same, % of the chain's length.
    pub spread_pct_of_length: f64,
    /// Mean spread over the angles, m.
    pub mean_spread: f64,
    /// The closed loop's feed-forward torque, N m.
    pub feed_forward: f64,
    /// With a target: when the nominal path passes it, s (`None`: not
    /// reachable by this design).
    pub target_time: Option<f64>,
    /// With a target: the median of the runs' nearest approach to it, m.
    pub target_miss_median: Option<f64>,
}

/// A design and what it achieves: one row of the study (one flat record
/// in JSON, the columns of [`DESIGN_COLUMNS`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignRow {
    /// The design.
    #[serde(flatten)]
    pub design: Design,
    /// Its figures.
    #[serde(flatten)]
    pub figures: DesignFigures,
}

/// The columns of a study's table, in order: a row's fields, then
/// `pareto` (whether it is on the front).
pub const DESIGN_COLUMNS: &[&str] = &[
    "index",
    "links",
    "total_length",
    "total_mass",
    "profile",
    "damping",
    "torque_limit",
    "coverage",
    "coverage_two_starts",
    "coverage_four_starts",
    "coverage_converged",
    "window_deg",
    "spread",
    "spread_pct_of_length",
    "mean_spread",
    "feed_forward",
    "target_time",
    "target_miss_median",
    "pareto",
];

/// A row of the study's table: the design, its figures and whether it is
/// on the front (one flat record: the columns of [`DESIGN_COLUMNS`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DesignRecord<'a> {
    /// The design and its figures.
    #[serde(flatten)]
    pub row: &'a DesignRow,
    /// Whether it is on the Pareto front.
    pub pareto: bool,
}

/// The whole study.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignStudy {
    /// Every design's row, in the grid's order.
    pub rows: Vec<DesignRow>,
    /// Whether each row is on the Pareto front of coverage against spread.
    pub pareto: Vec<bool>,
    /// The front's rows, by coverage, largest first.
    pub front: Vec<usize>,
}

fn invalid(field: &'static str, value: f64, requirement: &'static str) -> Error {
    Error::InvalidOption {
        field,
        value,
        requirement,
    }
}

impl DesignGrid {
    /// Check every field, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        let lists: [(&'static str, usize); 6] = [
            ("links", self.links.len()),
            ("total_length", self.total_length.len()),
            ("total_mass", self.total_mass.len()),
            ("profile", self.profile.len()),
            ("damping", self.damping.len()),
            ("torque_limit", self.torque_limit.len()),
        ];
        if let Some((field, _)) = lists.iter().find(|(_, n)| *n == 0) {
            return Err(invalid(field, 0.0, "needs at least one value"));
        }
        if let Some(&n) = self.links.iter().find(|&&n| !(1..=100).contains(&n)) {
            return Err(invalid("links", n as f64, "must lie in 1..100"));
        }
        let positive = |field, v: &[f64]| match v.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
            Some(&x) => Err(invalid(field, x, "must be positive and finite")),
            None => Ok(()),
        };
        positive("total_length", &self.total_length)?;
        positive("total_mass", &self.total_mass)?;
        positive("torque_limit", &self.torque_limit)?;
        if let Some(&b) = self.damping.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
            return Err(invalid("damping", b, "must be non-negative and finite"));
        }
        if !(10..=2000).contains(&self.coverage_grid) {
            return Err(invalid(
                "coverage_grid",
                self.coverage_grid as f64,
                "must lie in 10..2000 cells",
            ));
        }
        if self.max_torques < 4 {
            return Err(invalid(
                "max_torques",
                self.max_torques as f64,
                "must be at least 4",
            ));
        }
        if self.runs < 2 {
            return Err(invalid(
                "runs",
                self.runs as f64,
                "must be at least 2 (a spread)",
            ));
        }
        if let Some(t) = self.target {
            if let Some(&v) = t.iter().find(|v| !v.is_finite()) {
                return Err(invalid("target", v, "must be finite (m)"));
            }
        }
        Ok(())
    }

    /// The designs of the grid, in its order.
    pub fn designs(&self) -> Vec<Design> {
        let mut out = Vec::new();
        for &links in &self.links {
            for &total_length in &self.total_length {
                for &total_mass in &self.total_mass {
                    for &profile in &self.profile {
                        for &damping in &self.damping {
                            for &torque_limit in &self.torque_limit {
                                out.push(Design {
                                    index: out.len(),
                                    links,
                                    total_length,
                                    total_mass,
                                    profile,
                                    damping,
                                    torque_limit,
                                });
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// What design `d` achieves.
    pub fn evaluate(&self, d: &Design) -> Result<DesignFigures> {
        let chain = d.chain()?;
        let solver = SolverOptions::default();
        let scale = d.torque_limit / PAPER_TORQUE_LIMIT;
        let coverage = run_coverage(
            &chain,
            None,
            &solver,
            &CoverageSpec {
                torques: TorqueSpec::Range {
                    lo: -d.torque_limit,
                    hi: d.torque_limit,
                },
                grid: self.coverage_grid,
                max_torques: self.max_torques,
                ..Default::default()
            },
        )?;
        let sweep = run_sweep(
            &chain,
            None,
            &solver,
            &SweepSpec {
                torques: TorqueSet::Range {
                    lo: 0.02 * scale,
                    hi: 0.09 * scale,
                    count: 8,
                    spacing: Spacing::default(),
                },
                ..Default::default()
            },
        )?;
        let mut spec = ControlSpec {
            uncertainty: MonteCarloSpec::uncertainty(),
            seed: self.seed,
            reach_range: (-d.torque_limit, d.torque_limit),
            ..Default::default()
        };
        spec.loop_options.tau_max = d.torque_limit;
        spec.feed_forward = match self.target {
            Some(t) => FeedForward::Target(t),
            None => FeedForward::Torque(0.05 * scale),
        };
        let mc = MonteCarloSpec {
            runs: self.runs,
            ..Default::default()
        };
        let start = State::straight(d.links, 0.0);
        let run = run_monte_carlo(&chain, &start, &spec, &mc)?;
        let sets = &coverage.sets;
        let (spread, spread_pct, mean_spread, feed_forward, target_time, miss) = match &run {
            Ok(m) => (
                m.spread.max,
                m.spread.max_pct_of_length,
                m.spread.mean,
                m.prepared.tau0,
                m.approach.as_ref().map(|a| a.arrival),
                m.approach.as_ref().map(|a| a.nearest.median),
            ),
            // The target is out of this design's reach: no loop to measure.
            Err(_) => (f64::NAN, f64::NAN, f64::NAN, f64::NAN, None, None),
        };
        Ok(DesignFigures {
            coverage: sets[0].coverage,
            coverage_two_starts: sets[1].coverage,
            coverage_four_starts: sets[2].coverage,
            coverage_converged: coverage.converged,
            window_deg: sweep.non_intersecting_window.to_deg,
            spread,
            spread_pct_of_length: spread_pct,
            mean_spread,
            feed_forward,
            target_time,
            target_miss_median: miss.flatten(),
        })
    }
}

/// The rows of `shard` of the study (a part for [`design_merged`]), each
/// with its index, calling `evaluated` after each design (from the worker
/// threads).
pub fn design_part(
    grid: &DesignGrid,
    shard: Shard,
    evaluated: &(dyn Fn() + Sync),
) -> Result<Vec<Item<DesignRow>>> {
    use rayon::prelude::*;
    grid.validate()?;
    let designs = grid.designs();
    let mine: Vec<&Design> = designs.iter().filter(|d| shard.owns(d.index)).collect();
    mine.par_iter()
        .map(|d| {
            let figures = grid.evaluate(d)?;
            evaluated();
            Ok(Item {
                index: d.index,
                value: DesignRow {
                    design: **d,
                    figures,
                },
            })
        })
        .collect()
}

/// The study from `items`, which hold each of its designs once (from any
/// number of shards): the same, bit for bit, as [`run_design`].
pub fn design_merged(grid: &DesignGrid, items: Vec<Item<DesignRow>>) -> Result<DesignStudy> {
    grid.validate()?;
    let rows = in_order(grid.designs().len(), items, "the designs")?;
    let pareto = pareto_front(&rows);
    let mut front: Vec<usize> = (0..rows.len()).filter(|&i| pareto[i]).collect();
    front.sort_by(|&a, &b| {
        (rows[b].figures.coverage)
            .total_cmp(&rows[a].figures.coverage)
            .then(a.cmp(&b))
    });
    Ok(DesignStudy {
        rows,
        pareto,
        front,
    })
}

impl DesignStudy {
    /// The rows of the study's table, in the grid's order.
    pub fn records(&self) -> Vec<DesignRecord<'_>> {
        (self.rows.iter().zip(&self.pareto))
            .map(|(row, &pareto)| DesignRecord { row, pareto })
            .collect()
    }
}

/// The whole study in this process.
pub fn run_design(grid: &DesignGrid, evaluated: &(dyn Fn() + Sync)) -> Result<DesignStudy> {
    design_merged(grid, design_part(grid, Shard::WHOLE, evaluated)?)
}

/// Whether each row is on the Pareto front of coverage (larger is better)
/// against spread (smaller is better): no other row is at least as good in
/// both and better in one. A row without a spread (its target out of
/// reach) is never on the front.
pub fn pareto_front(rows: &[DesignRow]) -> Vec<bool> {
    let key = |r: &DesignRow| (r.figures.coverage, r.figures.spread);
    (0..rows.len())
        .map(|i| {
            let (c, s) = key(&rows[i]);
            s.is_finite()
                && !rows.iter().enumerate().any(|(j, r)| {
                    let (cj, sj) = key(r);
                    j != i && sj.is_finite() && cj >= c && sj <= s && (cj > c || sj < s)
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profiles_spread_the_total_mass_as_they_say() {
        let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-15);
        assert!(close(
            &MassProfile::Uniform.masses(3, 0.3),
            &[0.1, 0.1, 0.1]
        ));
        assert!(close(
            &MassProfile::Tapered.masses(3, 0.6),
            &[0.3, 0.2, 0.1]
        ));
        assert!(close(
            &MassProfile::TipHeavy.masses(3, 0.6),
            &[0.1, 0.2, 0.3]
        ));
        for p in [
            MassProfile::Uniform,
            MassProfile::Tapered,
            MassProfile::TipHeavy,
        ] {
            let total: f64 = p.masses(7, 0.039).iter().sum();
            assert!((total - 0.039).abs() < 1e-15);
        }
    }

    #[test]
    fn the_grid_is_the_product_of_its_lists_in_order() {
        let g = DesignGrid {
            links: vec![2, 3],
            damping: vec![1e-4, 2e-4],
            ..Default::default()
        };
        let d = g.designs();
        assert_eq!(d.len(), 2 * 3 * 2);
        assert!(d.iter().enumerate().all(|(i, x)| x.index == i));
        assert_eq!(
            (d[0].links, d[0].profile, d[0].damping),
            (2, MassProfile::Uniform, 1e-4)
        );
        assert_eq!((d[1].links, d[1].damping), (2, 2e-4));
        assert_eq!((d[11].links, d[11].profile), (3, MassProfile::TipHeavy));
    }

    #[test]
    fn a_bad_field_is_named() {
        let field = |g: DesignGrid| match g.validate() {
            Err(Error::InvalidOption { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let d = DesignGrid::default();
        assert!(d.validate().is_ok());
        assert_eq!(
            field(DesignGrid {
                links: vec![],
                ..d.clone()
            }),
            "links"
        );
        assert_eq!(
            field(DesignGrid {
                links: vec![0],
                ..d.clone()
            }),
            "links"
        );
        assert_eq!(
            field(DesignGrid {
                total_mass: vec![-1.0],
                ..d.clone()
            }),
            "total_mass"
        );
        assert_eq!(
            field(DesignGrid {
                damping: vec![f64::NAN],
                ..d.clone()
            }),
            "damping"
        );
        assert_eq!(
            field(DesignGrid {
                torque_limit: vec![0.0],
                ..d.clone()
            }),
            "torque_limit"
        );
        assert_eq!(
            field(DesignGrid {
                runs: 1,
                ..d.clone()
            }),
            "runs"
        );
        assert_eq!(
            field(DesignGrid {
                coverage_grid: 5,
                ..d
            }),
            "coverage_grid"
        );
    }

    fn row(coverage: f64, spread: f64) -> DesignRow {
        let design = DesignGrid::default().designs()[0];
        DesignRow {
            design,
            figures: DesignFigures {
                coverage,
                coverage_two_starts: 0.0,
                coverage_four_starts: 0.0,
                coverage_converged: true,
                window_deg: 0.0,
                spread,
                spread_pct_of_length: 0.0,
                mean_spread: 0.0,
                feed_forward: 0.0,
                target_time: None,
                target_miss_median: None,
            },
        }
    }

    #[test]
    fn the_front_holds_the_rows_no_other_row_beats_in_both() {
        let rows = [
            row(0.6, 0.010), // dominated by the next
            row(0.7, 0.009),
            row(0.8, 0.012), // more coverage, more spread: on the front
            row(0.8, 0.012), // its twin: neither beats the other
            row(0.5, 0.020),
            row(0.9, f64::NAN), // no spread: never on the front
        ];
        assert_eq!(pareto_front(&rows), [false, true, true, true, false, false]);
    }
}
