//! Start configurations: one start with its label and its JSON, the starts
//! at given angles, and `--starts` resolved against the scenario's start.

use super::Setup;
use crate::args::List;
use crate::exit::UsageError;
use anyhow::Result;
use hfm_core::{Chain, State};
use serde::Serialize;

/// One start configuration.
#[derive(Debug, Clone)]
pub struct Start {
    /// The common angle of the links, deg (`None`: an explicit start).
    pub angle_deg: Option<f64>,
    /// The state.
    pub state: State,
}

/// A start as JSON: its index, angle and state.
#[derive(Debug, Clone, Serialize)]
pub struct StartJson {
    /// Index (the `start` column of the outputs).
    pub index: usize,
    /// Common angle of the links, deg (null: given by --theta0/--omega0).
    pub angle_deg: Option<f64>,
    /// Link angles, rad.
    pub theta0: Vec<f64>,
    /// Link rates, rad/s.
    pub omega0: Vec<f64>,
}

impl Start {
    /// As JSON, with its index.
    pub fn to_json(&self, index: usize) -> StartJson {
        StartJson {
            index,
            angle_deg: self.angle_deg,
            theta0: self.state.theta.clone(),
            omega0: self.state.omega.clone(),
        }
    }

    /// A short label for people.
    pub fn label(&self) -> String {
        match self.angle_deg {
            Some(a) => format!("{} deg", crate::args::num(a)),
            None => format!(
                "theta0 = [{}] rad, omega0 = [{}] rad/s",
                crate::args::list(&self.state.theta),
                crate::args::list(&self.state.omega)
            ),
        }
    }
}

/// Starts at the angles `degrees` (all links, at rest); `flag` names them in errors.
pub fn starts_at(chain: &Chain, degrees: &[f64], flag: &str) -> Result<Vec<Start>> {
    degrees
        .iter()
        .map(|&d| {
            if !d.is_finite() {
                return Err(UsageError(format!("{flag}: {d} deg is not a finite angle")).into());
            }
            Ok(Start {
                angle_deg: Some(d),
                state: State::straight(chain.links(), d.to_radians()),
            })
        })
        .collect()
}

/// `--starts` if given, else the explicit start of the flags or the file,
/// else the starts at `default_deg`.
pub fn resolve_starts(
    setup: &Setup,
    starts: Option<&List>,
    default_deg: &[f64],
) -> Result<Vec<Start>> {
    match starts {
        Some(List(d)) => starts_at(&setup.chain, d, "--starts"),
        None if setup.explicit_start => Ok(vec![Start {
            angle_deg: None,
            state: setup.start.clone(),
        }]),
        None => starts_at(&setup.chain, default_deg, "--starts"),
    }
}
