//! The integration method and its options.

use crate::error::{Error, Result};
use crate::integrate::Tolerances;

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Method {
    /// DOP853 while the problem is not stiff, ESDIRK5 while it is (Hairer's
    /// stiffness test confirmed by the Jacobian's dominant eigenvalue).
    #[default]
    Auto,
    /// Explicit Dormand-Prince 8(5,3) only.
    Dop853,
    /// Implicit SDIRK4 (Hairer-Wanner, order 4) only.
    Sdirk4,
    /// Implicit ESDIRK5(4)7L\[2\]SA2 (Kennedy-Carpenter, order 5) only: the
    /// method `auto` switches to.
    Esdirk5,
    /// Fixed-step RK4 with step [`SolverOptions::step`].
    Rk4,
}

impl Method {
    /// The implicit method `auto` switches to when the problem is stiff.
    pub const STIFF: Method = Method::Esdirk5;

    /// Whether the method is implicit.
    pub fn implicit(self) -> bool {
        matches!(self, Method::Sdirk4 | Method::Esdirk5)
    }

    /// Every method, in the order the CLI lists them.
    pub const ALL: [Method; 5] = [
        Method::Auto,
        Method::Dop853,
        Method::Sdirk4,
        Method::Esdirk5,
        Method::Rk4,
    ];

    /// The method named `name` ([`Method::name`]), if any.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The method's name as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::Dop853 => "dop853",
            Method::Sdirk4 => "sdirk4",
            Method::Esdirk5 => "esdirk5",
            Method::Rk4 => "rk4",
        }
    }
}

/// Options of the integration.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SolverOptions {
    /// The method.
    pub method: Method,
    /// Tolerances of the adaptive methods.
    pub tol: Tolerances,
    /// Step of the fixed-step method, s.
    pub step: f64,
    /// Largest number of accepted steps before the run stops with an error.
    pub max_steps: u64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            tol: Tolerances::default(),
            step: 1e-4,
            max_steps: 2_000_000,
        }
    }
}

impl SolverOptions {
    /// `method` with `rtol = atol = tol`, the other options the defaults.
    pub fn with_tolerance(method: Method, tol: f64) -> Self {
        Self {
            method,
            tol: Tolerances {
                rtol: tol,
                atol: tol,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    /// Check the values, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        self.tol.validate()?;
        if self.max_steps == 0 {
            return Err(Error::InvalidOption {
                field: "max_steps",
                value: 0.0,
                requirement: "must be at least 1",
            });
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(Error::InvalidOption {
                field: "step",
                value: self.step,
                requirement: "must be positive and finite (s)",
            });
        }
        Ok(())
    }
}
