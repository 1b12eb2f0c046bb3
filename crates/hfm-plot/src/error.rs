//! The one error type of the crate.

use std::path::PathBuf;

/// What can go wrong while drawing a figure.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The output path's extension names no format this function writes.
    #[error("cannot write {path}: unsupported extension {extension:?} (expected {expected})")]
    UnsupportedFormat {
        /// The output path.
        path: PathBuf,
        /// Its extension (empty if none).
        extension: String,
        /// The extensions accepted, in words.
        expected: &'static str,
    },
    /// The input holds nothing drawable (no samples, or only NaN).
    #[error("nothing to plot: {what}")]
    NoData {
        /// What is missing.
        what: &'static str,
    },
    /// Two inputs that go together have different lengths.
    #[error("{field} has {got} entries, expected {expected}")]
    SizeMismatch {
        /// The input.
        field: &'static str,
        /// Its length.
        got: usize,
        /// The length it should have.
        expected: usize,
    },
    /// A numeric option out of its range.
    #[error("invalid {field} = {value}: {requirement}")]
    InvalidOption {
        /// The option.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// The backend (plotters) failed, e.g. while encoding or writing the file.
    #[error("drawing failed: {0}")]
    Drawing(String),
    /// The embedded font could not be parsed (never expected).
    #[error("the embedded font could not be registered")]
    Font,
    /// Writing the file failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The output path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Creating an output directory failed.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// A simulation needed for the figure failed.
    #[error("simulation failed: {0}")]
    Model(#[from] hfm_core::Error),
}

impl<E: std::error::Error + Send + Sync> From<plotters::drawing::DrawingAreaErrorKind<E>>
    for PlotError
{
    fn from(e: plotters::drawing::DrawingAreaErrorKind<E>) -> Self {
        PlotError::Drawing(e.to_string())
    }
}

/// Result with [`PlotError`].
pub type Result<T> = std::result::Result<T, PlotError>;
