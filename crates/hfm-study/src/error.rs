//! Errors of the studies: a bad field of a spec, or a core computation that
//! failed, named by what it was computing.

/// An error of a study.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A field of a spec is out of its range.
    #[error("{field} {value}: {requirement}")]
    InvalidSpec {
        /// The field's name (the CLI maps it to its flag).
        field: &'static str,
        /// The bad value.
        value: String,
        /// What the value must satisfy.
        requirement: &'static str,
    },
    /// A computation of the core failed.
    #[error("{during}")]
    Core {
        /// What was being computed.
        during: String,
        /// The core's error.
        #[source]
        source: hfm_core::Error,
    },
}

/// A study's result.
pub type Result<T> = std::result::Result<T, Error>;

/// Name what a core computation was doing when it failed.
pub(crate) trait During<T> {
    fn during(self, what: impl Into<String>) -> Result<T>;
}

impl<T> During<T> for hfm_core::Result<T> {
    fn during(self, what: impl Into<String>) -> Result<T> {
        self.map_err(|source| Error::Core {
            during: what.into(),
            source,
        })
    }
}
