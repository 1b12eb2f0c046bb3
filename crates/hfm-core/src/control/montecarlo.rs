//! Monte-Carlo spread of the TCP over repeated runs with randomized
//! parameters and noise (paper Sec. VI, Fig. 6: 50 runs, grey bands).
//!
//! Run `i` draws everything from [`rng_for`]`(seed, i)`, so the result is the
//! same whatever the number of threads. The spread at a polar angle is
//! `sqrt(var x + var y)` of the TCP positions where the runs first pass that
//! angle on their main sweep (sample variance over the runs).

use super::noise::{rng_for, Uncertainty};
use super::pid::{Gains, RadialPid, CONVERGENCE_WINDOW_END};
use super::{run_loop, Controller, LoopOptions, LoopRecord, OpenLoop};
use crate::analysis::shard::{in_order, Item, Shard};
use crate::analysis::stats::mean_and_spread;
use crate::analysis::verify::nearest_within;
use crate::analysis::CyclePath;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;
use std::f64::consts::TAU;

/// The controller of every run.
#[derive(Debug, Clone)]
pub enum Mode {
    /// Constant torque `tau0`.
    Open,
    /// Radial PID holding the TCP on `desired` (a nominal path).
    Closed {
        /// Gains.
        gains: Gains,
        /// The desired path.
        desired: CyclePath,
        /// Engage angle, rad (see [`RadialPid::engage_angle`]).
        engage_angle: f64,
        /// Hold angle, rad (see [`RadialPid::hold_angle`]).
        hold_angle: f64,
    },
}

/// Options of a Monte-Carlo study.
#[derive(Debug, Clone)]
pub struct MonteCarlo {
    /// Number of runs.
    pub runs: usize,
    /// Base seed.
    pub seed: u64,
    /// Parameter error and noise.
    pub uncertainty: Uncertainty,
    /// Feed-forward torque, N m.
    pub tau0: f64,
    /// Open or closed loop.
    pub mode: Mode,
    /// The loop.
    pub loop_options: LoopOptions,
    /// Watched polar angle (swept, rad, signed like the motion), for the error there.
    pub watch: Option<f64>,
    /// Grid step of the bands, rad.
    pub phi_step: f64,
    /// Convergence threshold on |e|, m.
    pub threshold: f64,
    /// A target the runs are measured against (`None`: none).
    pub target: Option<TargetWatch>,
}

/// A target of a Monte-Carlo study: each run's nearest approach to it
/// within [`APPROACH_HORIZON`] times the nominal arrival, and its TCP at the
/// nominal arrival time.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TargetWatch {
    /// The target, m.
    pub point: [f64; 2],
    /// When the nominal path passes it, s.
    pub arrival: f64,
}

/// A run's nearest approach to the target is looked for up to this
/// multiple of the nominal arrival time: a perturbed run passes the target
/// a little earlier or later, while a chain held against a peg may wander
/// near any point much later, which is no reach of the target.
pub const APPROACH_HORIZON: f64 = 2.0;

/// Where a run came nearest to the target.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Approach {
    /// The TCP there, m.
    pub point: [f64; 2],
    /// Its distance to the target, m.
    pub distance: f64,
    /// The time, s.
    pub t: f64,
}

/// One run's figures.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RunOutcome {
    /// TCP where the run passed the watched angle, m.
    pub passage: Option<[f64; 2]>,
    /// First swept angle after which |r - r_d| stays below the threshold
    /// up to 170 deg, rad (closed loop; `None` if never).
    pub convergence_angle: Option<f64>,
    /// The nearest approach to the target (with a target).
    pub nearest: Option<Approach>,
    /// The TCP at the nominal arrival time, m (with a target).
    pub at_arrival: Option<[f64; 2]>,
}

/// The bands and figures of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct Bands {
    /// Polar angles swept, rad.
    pub phi: Vec<f64>,
    /// Mean TCP per angle, m (NaN where some run never got there).
    pub mean: Vec<[f64; 2]>,
    /// Spread per angle, m.
    pub spread: Vec<f64>,
    /// Largest spread, m.
    pub max_spread: f64,
    /// Mean spread over the angles, m.
    pub mean_spread: f64,
    /// Per run.
    pub runs: Vec<RunOutcome>,
}

/// One run as a shard computes it and a merge collects it: the run's index,
/// its TCP at each angle of the bands' grid (packed: exact, NaN included)
/// and its figures.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RunPart {
    /// The run's index (its seed is `rng_for(seed, index)`).
    pub index: usize,
    /// Where the run first passes each angle of the grid, m, up to its last.
    #[cfg_attr(
        feature = "serde",
        serde(with = "crate::analysis::shard::packed::pairs")
    )]
    pub profile: Vec<[f64; 2]>,
    /// Its figures.
    pub outcome: RunOutcome,
}

/// First swept angle after which `|r - r_d(phi)| < threshold` up to
/// [`CONVERGENCE_WINDOW_END`] (170 deg), where the constant-torque family starts to cross.
pub fn convergence_angle(path: &CyclePath, pid: &RadialPid, threshold: f64) -> Option<f64> {
    let end = CONVERGENCE_WINDOW_END;
    let s = pid.tau0.signum();
    let mut last_bad = None;
    let mut seen = false;
    for i in 0..path.len() {
        let a = s * path.phi[i];
        if a < pid.engage_angle || a > end {
            continue;
        }
        let Some(rd) = pid.desired_radius(path.phi[i]) else {
            continue;
        };
        seen = true;
        if (path.r(i) - rd).abs() >= threshold {
            last_bad = Some(a);
        }
    }
    match (seen, last_bad) {
        (false, _) => None,
        (true, None) => Some(pid.engage_angle),
        (true, Some(a)) if a >= end - 1e-3 => None,
        (true, Some(a)) => Some(a),
    }
}

/// What one run of a study keeps until the bands are made, at most, bytes:
/// a tick per period up to the loop's duration, its path (a chain of reach
/// `reach` m, every 0.5 mm) and its profile every `phi_step` rad.
pub fn run_bytes(lo: &LoopOptions, reach: f64, phi_step: f64) -> f64 {
    use crate::resources::{path_samples, PATH_SAMPLE_BYTES, TICK_BYTES};
    (lo.rate * lo.duration + 1.0) * TICK_BYTES
        + path_samples(reach, 5e-4) * PATH_SAMPLE_BYTES
        + (TAU / phi_step + 1.0) * 16.0
}

/// What the bands of `runs` runs hold at the end, bytes: every run's
/// profile and the mean and spread, at `steps` angles. [`MonteCarlo::run`]
/// plans this plus [`run_bytes`] per run; the spec checks it before a chain
/// exists ([`super::spec::MonteCarloSpec::validate`]).
pub fn band_bytes(steps: f64, runs: usize) -> f64 {
    steps * (16.0 * runs as f64 + 40.0)
}

impl MonteCarlo {
    /// Run the study on `nominal` from `start`.
    pub fn run(&self, nominal: &Chain, start: &State) -> Result<Bands> {
        let parts = self.run_part(nominal, start, Shard::WHOLE)?;
        self.bands_from(parts)
    }

    /// Check the options and that every run's record fits the memory
    /// contract.
    fn check(&self, nominal: &Chain) -> Result<()> {
        if self.runs == 0 {
            return Err(Error::InvalidOption {
                field: "runs",
                value: 0.0,
                requirement: "must be at least 1",
            });
        }
        if !(self.phi_step > 0.0 && self.phi_step < 1.0) {
            return Err(Error::InvalidOption {
                field: "phi_step",
                value: self.phi_step,
                requirement: "must lie in (0, 1) rad",
            });
        }
        self.uncertainty.validate()?;
        self.loop_options.validate()?;
        // Every run's record is kept until the bands are made: its ticks,
        // its path and its profile.
        let per_run = run_bytes(&self.loop_options, nominal.reach(), self.phi_step);
        let bands = band_bytes((TAU / self.phi_step).floor() + 1.0, self.runs);
        crate::resources::within_limit(
            "runs",
            self.runs as f64,
            self.runs as f64 * per_run + bands,
        )?;
        Ok(())
    }

    /// The runs of `shard` (all of them for [`Shard::WHOLE`]), in index
    /// order: what [`MonteCarlo::bands_from`] makes the bands of.
    pub fn run_part(&self, nominal: &Chain, start: &State, shard: Shard) -> Result<Vec<RunPart>> {
        self.check(nominal)?;
        let mut lo = self.loop_options;
        // Samples 0.5 mm apart: the bands are read on a 1 deg grid (~3 mm of
        // path), where linear interpolation errs by well under a micrometre.
        lo.path_spacing = Some(lo.path_spacing.unwrap_or(5e-4));
        let record = |i: usize| -> Result<(LoopRecord, Option<f64>)> {
            let mut rng = rng_for(self.seed, i as u64);
            let plant = self.uncertainty.perturb(nominal, &mut rng)?;
            match &self.mode {
                Mode::Open => {
                    let mut c = OpenLoop { tau0: self.tau0 };
                    let rec = run_loop(
                        &plant,
                        start,
                        &mut c,
                        self.tau0,
                        &self.uncertainty,
                        &mut rng,
                        self.watch,
                        &lo,
                    )?;
                    Ok((rec, None))
                }
                Mode::Closed {
                    gains,
                    desired,
                    engage_angle,
                    hold_angle,
                } => {
                    let mut c = RadialPid::new(self.tau0, desired, *gains, lo.tau_max);
                    c.engage_angle = *engage_angle;
                    c.hold_angle = *hold_angle;
                    let rec = run_loop(
                        &plant,
                        start,
                        &mut c as &mut dyn Controller,
                        self.tau0,
                        &self.uncertainty,
                        &mut rng,
                        self.watch,
                        &lo,
                    )?;
                    let conv = rec
                        .path
                        .as_ref()
                        .and_then(|p| convergence_angle(p, &c, self.threshold));
                    Ok((rec, conv))
                }
            }
        };
        let one = |i: usize| -> Result<RunPart> {
            let (r, c) = record(i)?;
            let watch = self.target.zip(r.path.as_ref());
            Ok(RunPart {
                index: i,
                profile: (r.path.as_ref())
                    .map(|p| p.profile_points(self.phi_step))
                    .unwrap_or_default(),
                outcome: RunOutcome {
                    passage: r.passage.map(|p| p.tcp),
                    convergence_angle: c,
                    nearest: watch.map(|(w, p)| {
                        let (distance, t, point) =
                            nearest_within(p, w.point, APPROACH_HORIZON * w.arrival);
                        Approach { point, distance, t }
                    }),
                    at_arrival: watch.map(|(w, p)| p.at_time(w.arrival)),
                },
            })
        };
        let items: Vec<usize> = shard.items(self.runs).collect();
        #[cfg(feature = "parallel")]
        let parts = {
            use rayon::prelude::*;
            items.into_par_iter().map(one).collect::<Result<_>>()?
        };
        #[cfg(not(feature = "parallel"))]
        let parts = items.into_iter().map(one).collect::<Result<_>>()?;
        Ok(parts)
    }

    /// The bands of the runs `parts`, which must hold every run of the
    /// study once (in any order, from any number of shards): the same, bit
    /// for bit, as [`MonteCarlo::run`].
    pub fn bands_from(&self, parts: Vec<RunPart>) -> Result<Bands> {
        let items = (parts.into_iter())
            .map(|p| Item {
                index: p.index,
                value: p,
            })
            .collect();
        let parts = in_order(self.runs, items, "the Monte-Carlo runs")?;
        let profiles: Vec<&[[f64; 2]]> = parts.iter().map(|p| p.profile.as_slice()).collect();
        let count = (TAU / self.phi_step).floor() as usize + 1;
        let mut bands = Bands {
            phi: (0..count)
                .map(|k| k as f64 * self.phi_step * self.tau0.signum())
                .collect(),
            mean: vec![[f64::NAN; 2]; count],
            spread: vec![f64::NAN; count],
            max_spread: 0.0,
            mean_spread: 0.0,
            runs: parts.iter().map(|p| p.outcome).collect(),
        };
        let (mut sum, mut used) = (0.0, 0usize);
        for k in 0..count {
            let pts: Vec<[f64; 2]> = profiles.iter().filter_map(|p| p.get(k).copied()).collect();
            if pts.len() < self.runs || pts.iter().any(|p| p[0].is_nan()) {
                continue;
            }
            let (mean, spread) = mean_and_spread(&pts);
            bands.mean[k] = mean;
            bands.spread[k] = spread;
            bands.max_spread = bands.max_spread.max(spread);
            sum += spread;
            used += 1;
        }
        bands.mean_spread = if used > 0 {
            sum / used as f64
        } else {
            f64::NAN
        };
        Ok(bands)
    }
}
