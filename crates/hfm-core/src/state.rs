//! The state of the chain: absolute angles and rates.

use crate::error::{Error, Result};

/// Angles `theta_k` (rad) and rates `omega_k` (rad/s) of the links.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct State {
    /// Absolute link angles, rad (0: along -y).
    pub theta: Vec<f64>,
    /// Absolute angular rates, rad/s.
    pub omega: Vec<f64>,
}

impl State {
    /// All `n` links at angle `theta` (rad), at rest.
    pub fn straight(n: usize, theta: f64) -> Self {
        Self {
            theta: vec![theta; n],
            omega: vec![0.0; n],
        }
    }

    /// From lists of one value (all links) or `n` values, checked finite.
    pub fn from_lists(n: usize, theta: &[f64], omega: &[f64]) -> Result<Self> {
        let expand = |field: &'static str, v: &[f64]| -> Result<Vec<f64>> {
            let out = match v.len() {
                1 => vec![v[0]; n],
                len if len == n => v.to_vec(),
                got => {
                    return Err(Error::SizeMismatch {
                        field,
                        got,
                        expected: n,
                    })
                }
            };
            if let Some(index) = out.iter().position(|x| !x.is_finite()) {
                return Err(Error::InvalidParameter {
                    field,
                    index,
                    value: out[index],
                    requirement: "must be finite",
                });
            }
            Ok(out)
        };
        Ok(Self {
            theta: expand("theta0", theta)?,
            omega: expand("omega0", omega)?,
        })
    }

    /// The state mirrored about the y axis: `theta -> -theta`, `omega -> -omega`.
    pub fn mirrored(&self) -> Self {
        Self {
            theta: self.theta.iter().map(|v| -v).collect(),
            omega: self.omega.iter().map(|v| -v).collect(),
        }
    }

    /// `[theta, omega]` as one vector.
    pub fn to_vector(&self) -> Vec<f64> {
        let mut y = self.theta.clone();
        y.extend_from_slice(&self.omega);
        y
    }

    /// The state of the vector `y = [theta, omega]` (of even length), the
    /// inverse of [`State::to_vector`].
    pub fn from_vector(y: &[f64]) -> Self {
        let (theta, omega) = y.split_at(y.len() / 2);
        Self {
            theta: theta.to_vec(),
            omega: omega.to_vec(),
        }
    }
}
