//! The one error type of the core crate: every variant carries the offending values.

use thiserror::Error;

/// Errors from building a model or running the core algorithms.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
#[allow(missing_docs)] // the fields are named by the messages
pub enum Error {
    /// A chain needs at least one link.
    #[error("a chain needs at least one link (got N = 0)")]
    NoLinks,
    /// A per-link or per-joint list has the wrong number of entries.
    #[error("{field}: {got} values given, expected 1 or {expected} (one per link)")]
    SizeMismatch {
        field: &'static str,
        got: usize,
        expected: usize,
    },
    /// A physical parameter is out of its domain.
    #[error("{field}[{index}] = {}: {requirement}", crate::text::format_f64(*value))]
    InvalidParameter {
        field: &'static str,
        index: usize,
        value: f64,
        requirement: &'static str,
    },
    /// A scalar option is out of its domain.
    #[error("{field} = {}: {requirement}", crate::text::format_f64(*value))]
    InvalidOption {
        field: &'static str,
        value: f64,
        requirement: &'static str,
    },
    /// A scalar option is out of the domain another option sets (the
    /// feed-forward torque above the torque limit, a pulse longer than the
    /// control period).
    #[error("{field} = {}: {requirement} {other} = {}", crate::text::format_f64(*value), crate::text::format_f64(*bound))]
    InvalidRelation {
        field: &'static str,
        value: f64,
        requirement: &'static str,
        other: &'static str,
        bound: f64,
    },
    /// A size chosen by the user would make the job hold more memory than
    /// [`crate::resources::MEMORY_LIMIT`].
    #[error("{field} = {}: needs about {} of memory, over the limit of {}",
            crate::text::format_f64(*value), crate::resources::gib(*bytes), crate::resources::gib(crate::resources::MEMORY_LIMIT))]
    TooLarge {
        field: &'static str,
        value: f64,
        bytes: f64,
    },
    /// A fit ended on a non-finite residual or estimate.
    #[error("the fit produced a non-finite {what} ({value}): the recordings hold values the model cannot follow (an outlier or a corrupt file?)")]
    FitDiverged { what: &'static str, value: f64 },
    /// The state vector does not match the chain.
    #[error("state has {got} entries, the chain needs {expected}")]
    StateSize { got: usize, expected: usize },
    /// The right-hand side produced NaN or infinity.
    #[error("the solution became non-finite at t = {t} s (step {h} s)")]
    NonFinite { t: f64, h: f64 },
    /// The adaptive step fell below what floating point can resolve.
    #[error("step size underflow at t = {t} s (h = {h:.3e} s): the problem is too stiff or singular for the tolerances")]
    StepUnderflow { t: f64, h: f64 },
    /// The step budget ran out before the stop condition.
    #[error(
        "step budget of {max_steps} steps exhausted at t = {t} s of {t_end} s with the {method} method; \
         {advice}"
    )]
    StepBudget {
        max_steps: u64,
        t: f64,
        t_end: f64,
        method: &'static str,
        advice: &'static str,
    },
    /// The implicit method's Newton iteration failed repeatedly.
    #[error("the implicit solver's Newton iteration did not converge at t = {t} s (h = {h} s)")]
    NewtonFailure { t: f64, h: f64 },
    /// The start configuration puts a link inside an obstacle.
    #[error(
        "link {link} starts inside obstacle {peg} ({depth:.3e} m deep): move the peg or the start"
    )]
    StartInObstacle { link: usize, peg: usize, depth: f64 },
    /// The parts given to a merge are not the whole study (a shard missing,
    /// given twice, or of another study).
    #[error("the parts are not one whole study: {0}")]
    Incomplete(String),
    /// A bound of a fit that cannot be used (unknown parameter, lower above
    /// upper, a start value outside).
    #[error("bound on {0}")]
    Bound(String),
    /// Time must move forward.
    #[error("cannot advance backwards: at t = {t} s, asked for t = {target} s")]
    Backwards { t: f64, target: f64 },
}

impl Error {
    /// Whether the error is bad input (a value the caller gave: the CLI's
    /// exit 2, Python's `ValueError`) rather than a computation that could
    /// not finish (exit 1, `RuntimeError`). The one home of this choice for
    /// every front-end; the match is exhaustive so that a new variant must
    /// be classified.
    pub fn is_input(&self) -> bool {
        match self {
            Error::NoLinks
            | Error::SizeMismatch { .. }
            | Error::InvalidParameter { .. }
            | Error::InvalidOption { .. }
            | Error::InvalidRelation { .. }
            | Error::TooLarge { .. }
            | Error::StateSize { .. }
            | Error::StartInObstacle { .. }
            | Error::Incomplete(_)
            | Error::Bound(_)
            | Error::Backwards { .. } => true,
            Error::FitDiverged { .. }
            | Error::NonFinite { .. }
            | Error::StepUnderflow { .. }
            | Error::StepBudget { .. }
            | Error::NewtonFailure { .. } => false,
        }
    }
}

/// Result alias of the core crate.
pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::Error;

    #[test]
    fn input_errors_and_failed_computations_are_told_apart() {
        let bad = Error::InvalidOption {
            field: "grid",
            value: 0.0,
            requirement: "must be positive",
        };
        assert!(bad.is_input());
        assert!(Error::StartInObstacle {
            link: 1,
            peg: 1,
            depth: 1e-3
        }
        .is_input());
        assert!(!Error::StepUnderflow { t: 0.1, h: 1e-20 }.is_input());
        assert!(!Error::FitDiverged {
            what: "damping",
            value: f64::NAN
        }
        .is_input());
    }
}
