//! The paper's analysis (Sec. IV): families of constant-torque first-cycle
//! paths, where they cross, the workspace they cover, and the torque that
//! reaches a given point.

pub mod converge;
pub mod converge_spec;
pub mod coverage;
pub mod coverage_families;
pub mod coverage_pegs;
pub mod coverage_spec;
pub mod family;
pub mod frames;
pub mod geometry;
pub mod path;
pub mod plan;
pub mod raster;
pub mod reach;
pub mod reach_batch;
pub mod reach_pegs;
pub mod rope_fit;
pub mod shard;
pub mod starts;
pub mod stats;
pub mod sweep_spec;
pub mod torques;
pub mod verify;

pub use coverage::{coverage, Coverage, CoverageOptions, TorqueSpec};
pub use coverage_spec::{run_coverage, CoverageResult, CoverageSpec, PegEffect};
pub use family::{
    crossings, non_intersecting_window, summarize, sweep, Crossing, Member, MemberSummary,
};
pub use frames::frames_at;
pub use path::{trace, CyclePath, MinRadius, TraceOptions};
pub use raster::Raster;
pub use reach::{
    reach, run_reach, Nearest, ReachOptions, ReachResult, ReachRun, ReachSpec, Solution,
};
pub use shard::Shard;
pub use starts::StartConfig;
pub use stats::{median, percentile, Distribution};
pub use sweep_spec::{run_sweep, SweepResult, SweepSpec};
pub use torques::{Spacing, TorqueSet};
