//! Start configurations of the analyses (sweep, coverage): all links at one
//! angle at rest, given in degrees as at the CLI edge, or one explicit state.

use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;

/// One start configuration of an analysis, as its report lists it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StartConfig {
    /// Index (the `start` of the paths and rasters).
    pub index: usize,
    /// Common angle of the links, deg (`None`: an explicit state).
    pub angle_deg: Option<f64>,
    /// Link angles, rad.
    pub theta0: Vec<f64>,
    /// Link rates, rad/s.
    pub omega0: Vec<f64>,
}

impl StartConfig {
    /// All links of `chain` at `deg` degrees, at rest.
    pub fn at_angle(chain: &Chain, index: usize, deg: f64) -> Self {
        let s = State::straight(chain.links(), deg.to_radians());
        Self {
            index,
            angle_deg: Some(deg),
            theta0: s.theta,
            omega0: s.omega,
        }
    }

    /// An explicit state.
    pub fn explicit(index: usize, state: &State) -> Self {
        Self {
            index,
            angle_deg: None,
            theta0: state.theta.clone(),
            omega0: state.omega.clone(),
        }
    }

    /// The state.
    pub fn state(&self) -> State {
        State {
            theta: self.theta0.clone(),
            omega: self.omega0.clone(),
        }
    }
}

/// Check a list of start angles (deg) of the spec field `field`: not empty,
/// every angle finite.
pub fn check_angles(field: &'static str, degrees: &[f64]) -> Result<()> {
    if degrees.is_empty() {
        return Err(Error::InvalidOption {
            field,
            value: 0.0,
            requirement: "at least one start angle is needed (deg)",
        });
    }
    match degrees.iter().find(|d| !d.is_finite()) {
        Some(&d) => Err(Error::InvalidOption {
            field,
            value: d,
            requirement: "the start angles must be finite (deg)",
        }),
        None => Ok(()),
    }
}
