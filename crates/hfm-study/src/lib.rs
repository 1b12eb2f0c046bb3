//! The paper's experiments for hfm as data and functions: a pure layer (no
//! files, no terminal) between the science of `hfm-core` and the front-ends
//! (the `hfm` CLI, the Python package), so that every number `hfm paper`
//! reports is one library call away.
//!
//! - [`Study`]: the chain and solver a study runs on;
//! - [`figures`]: the computation behind each figure (Figs. 3-11, the fit);
//! - [`paper`]: the presets, the spec of a reproduction, and
//!   [`paper::reproduce`], which returns every figure's data and the paper's
//!   claims beside this run's values;
//! - [`future`]: the paper's future work tried with a peg and with elastic joints;
//! - [`elastic`]: Fig. 4's coverage against the joints' stiffness.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod context;
pub mod design;
pub mod elastic;
mod error;
pub mod figures;
pub mod future;
pub mod paper;

pub use context::{linspace, Study};
pub use error::{Error, Result};
