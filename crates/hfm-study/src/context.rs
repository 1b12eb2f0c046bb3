//! The chain and solver a study runs on, and the options of the core's
//! analyses derived from them.

use hfm_core::analysis::{ReachOptions, TraceOptions};
use hfm_core::control::LoopOptions;
use hfm_core::{Chain, SolverOptions, State};

/// The chain and solver of a study (the flags' or the scenario file's).
#[derive(Debug, Clone)]
pub struct Study {
    /// The chain.
    pub chain: Chain,
    /// The solver of every simulation.
    pub solver: SolverOptions,
    /// The chain's reach, m.
    pub radius: f64,
}

impl Study {
    /// A study of `chain` with `solver`.
    pub fn new(chain: Chain, solver: SolverOptions) -> Self {
        let radius = chain.reach();
        Self {
            chain,
            solver,
            radius,
        }
    }

    /// Path tracing with the study's solver.
    pub fn trace_opts(&self) -> TraceOptions {
        TraceOptions {
            solver: self.solver,
            ..TraceOptions::default()
        }
    }

    /// The paper's loop (250 Hz) with the study's solver.
    pub fn loop_opts(&self) -> LoopOptions {
        LoopOptions {
            solver: self.solver,
            ..LoopOptions::default()
        }
    }

    /// The reach solver's options with the study's solver.
    pub fn reach_opts(&self) -> ReachOptions {
        ReachOptions {
            solver: self.solver,
            ..ReachOptions::default()
        }
    }

    /// All links at `deg` (degrees), at rest.
    pub fn start(&self, deg: f64) -> State {
        State::straight(self.chain.links(), deg.to_radians())
    }
}

/// `n` evenly spaced values from `a` to `b` (just `a` if `n < 2`).
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![a];
    }
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}
