//! # hfm-core
//!
//! The pure core of **hfm**: the planar multi-link model of a single-actuator
//! hyper-flexible manipulator (paper Sec. III), its O(N) dynamics with a dense
//! Lagrangian oracle ([`dynamics`]), accurate and stiff-safe integration
//! ([`integrate`], [`Simulator`]), and whole runs ([`run()`]). No I/O, no printing.
//!
//! The core is open: loads beyond the motor torque (joint springs, point
//! forces such as contacts: [`dynamics::loads`], [`ChainSystem::with_forces`])
//! enter the O(N) recursion; events of the user's choice ([`Event`]) are
//! located on the dense output; and [`Simulator`] runs any
//! [`integrate::Mechanical`] system ([`Simulator::with_system`]).
//!
//! Conventions (shared `MODEL.md`): absolute link angles `theta_k` from the
//! -y axis, counter-clockwise positive; `u(theta) = (sin theta, -cos theta)`;
//! the motor torque is the generalized force on `theta_1`; SI units.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod analysis;
pub mod contact;
pub mod control;
pub mod dynamics;
pub mod error;
pub mod extensible;
pub mod frame;
pub mod identify;
pub mod integrate;
pub mod linalg;
pub mod model;
pub mod resources;
mod run;
mod simulator;
mod state;
mod system;
pub mod text;
pub(crate) mod trig;

pub use error::{Error, Result};
pub use integrate::{Stats, Tolerances};
pub use model::{Chain, ChainParams};
pub use run::{run, run_chain, ContactSummary, EndReason, RunSummary, Sample, Scenario, Stop};
pub use simulator::{
    Direction, Event, EventFunction, EventHit, FirstCycle, Method, Simulator, SolverOptions,
    Switch, TcpPolar,
};
pub use state::State;
pub use system::{chain_loads, ChainLoads, ChainSystem};
