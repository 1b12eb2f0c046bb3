//! Parameter error and noise, seeded and reproducible.
//!
//! Every random draw comes from a `Xoshiro256++` generator seeded from the
//! user's seed and the run index through SplitMix64 (`seed_from_u64`), so a
//! run's numbers do not depend on which thread runs it or in what order.

use crate::error::{Error, Result};
use crate::model::Chain;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The random generator of one run.
pub type Rng = Xoshiro256PlusPlus;

/// The generator of run `index` under `seed`.
pub fn rng_for(seed: u64, index: u64) -> Rng {
    // Distinct streams: mix the index into the seed with an odd constant.
    Rng::seed_from_u64(seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17))
}

/// A standard normal draw.
pub fn gauss(rng: &mut Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// How the plant differs from the nominal model, and what noise it sees.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Uncertainty {
    /// Relative error of each mass and each joint damping, drawn uniformly in
    /// `+-param_error` (the paper: up to 5 %).
    pub param_error: f64,
    /// Relative Gaussian noise (standard deviation) on the applied torque,
    /// drawn each control tick (the paper: 2 %).
    pub torque_noise: f64,
    /// Relative Gaussian noise on the measured TCP position (the paper: 2 %):
    /// each coordinate is multiplied by `1 + measurement_noise N(0, 1)`.
    pub measurement_noise: f64,
    /// Absolute Gaussian noise on the measured TCP position, m per axis (motion capture).
    pub measurement_noise_abs: f64,
}

impl Default for Uncertainty {
    /// No error and no noise.
    fn default() -> Self {
        Self {
            param_error: 0.0,
            torque_noise: 0.0,
            measurement_noise: 0.0,
            measurement_noise_abs: 0.0,
        }
    }
}

impl Uncertainty {
    /// The paper's Sec. VI: 5 % parameter error, 2 % noise on input and measurement.
    pub fn paper() -> Self {
        Self {
            param_error: 0.05,
            torque_noise: 0.02,
            measurement_noise: 0.02,
            measurement_noise_abs: 0.0,
        }
    }

    /// Check the values, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        for (field, v, requirement) in [
            (
                "param_error",
                self.param_error,
                "must be non-negative and finite (relative)",
            ),
            (
                "torque_noise",
                self.torque_noise,
                "must be non-negative and finite (relative)",
            ),
            (
                "measurement_noise",
                self.measurement_noise,
                "must be non-negative and finite (relative)",
            ),
            (
                "measurement_noise_abs",
                self.measurement_noise_abs,
                "must be non-negative and finite (m)",
            ),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidOption {
                    field,
                    value: v,
                    requirement,
                });
            }
        }
        if self.param_error >= 1.0 {
            return Err(Error::InvalidOption {
                field: "param_error",
                value: self.param_error,
                requirement: "must be below 1 (a relative error; 0.05 is +-5 %)",
            });
        }
        Ok(())
    }

    /// The plant: `nominal` with every mass and damping scaled by `1 + U(-e, e)`.
    pub fn perturb(&self, nominal: &Chain, rng: &mut Rng) -> Result<Chain> {
        let e = self.param_error;
        let mut draw = |v: f64| {
            let u: f64 = rng.random_range(-1.0..=1.0);
            v * (1.0 + e * u)
        };
        let masses: Vec<f64> = nominal.masses().iter().map(|&m| draw(m)).collect();
        let damping: Vec<f64> = nominal.damping().iter().map(|&b| draw(b)).collect();
        nominal.with_masses(&masses)?.with_damping(&damping)
    }
}
