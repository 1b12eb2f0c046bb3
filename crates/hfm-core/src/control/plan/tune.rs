//! Tracking gains per plan (issue 18): the radial PID's gains were tuned
//! for the constant-torque loop, and on a slow plan of small torques its
//! corrections outweigh the plan's own torque. Here one plan's gains are
//! chosen among the default gains scaled by [`GAIN_SCALES`] (0 is the open
//! loop: the tracker with zero gains commands the plan's torque alone), by
//! the least median nearest approach of the plan's closed-loop Monte Carlo
//! on **tuning** plants drawn from their own seed ([`tuning_seed`]), so
//! that the Monte Carlo that reports the chosen gains (on the user's seed)
//! is out of sample.

use super::{plan_monte_carlo, PlanMonteCarloSpec};
use crate::analysis::plan::TorquePlan;
use crate::control::pid::Gains;
use crate::error::Result;
use crate::model::Chain;
use crate::state::State;

/// The scales of the default gains tried, ascending (ties go to the
/// smaller).
pub const GAIN_SCALES: [f64; 8] = [0.0, 0.0625, 0.125, 0.25, 0.5, 1.0, 2.0, 4.0];

/// The seed of the tuning plants for a Monte Carlo seeded `seed`: another
/// stream (`seed` with its top bit flipped), so tuning and evaluation never
/// share a plant.
pub fn tuning_seed(seed: u64) -> u64 {
    seed ^ (1 << 63)
}

/// The gains chosen for one plan and how each scale did.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct GainTuning {
    /// The scales tried (of the spec's gains).
    pub scales: Vec<f64>,
    /// The median nearest approach on the tuning plants at each scale, m.
    pub medians: Vec<f64>,
    /// The scale chosen.
    pub scale: f64,
    /// The gains chosen (the spec's gains times the scale).
    pub gains: Gains,
    /// Seed of the tuning plants.
    pub seed: u64,
    /// Runs per scale.
    pub runs: usize,
}

/// `spec.gains` scaled for `plan` through `target` (m) passing at
/// `passage_time` (s) (module docs): `spec.runs` closed-loop runs per scale
/// on the tuning plants of `spec.seed`.
pub fn tune_gains(
    chain: &Chain,
    start: &State,
    plan: &TorquePlan,
    target: [f64; 2],
    passage_time: f64,
    spec: &PlanMonteCarloSpec,
) -> Result<GainTuning> {
    let seed = tuning_seed(spec.seed);
    let scaled = |s: f64| Gains {
        kp: s * spec.gains.kp,
        ki: s * spec.gains.ki,
        kd: s * spec.gains.kd,
    };
    let medians = GAIN_SCALES
        .iter()
        .map(|&s| {
            let tuning = PlanMonteCarloSpec {
                closed: true,
                tune_gains: false,
                seed,
                gains: scaled(s),
                ..*spec
            };
            let spread = plan_monte_carlo(chain, start, plan, target, passage_time, &tuning)?;
            Ok(spread.distance.median.unwrap_or(f64::INFINITY))
        })
        .collect::<Result<Vec<f64>>>()?;
    let best = (0..medians.len())
        .min_by(|&a, &b| medians[a].total_cmp(&medians[b]).then(a.cmp(&b)))
        .expect("scales are tried");
    Ok(GainTuning {
        scales: GAIN_SCALES.to_vec(),
        medians,
        scale: GAIN_SCALES[best],
        gains: scaled(GAIN_SCALES[best]),
        seed,
        runs: spec.runs,
    })
}
