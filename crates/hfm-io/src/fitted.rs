//! The fitted chain as a scenario file (`hfm identify --scenario-out`, the
//! Python bindings): the chain with the fitted damping, masses and springs, the
//! first recording's torque and duration from its onset, and, in comments,
//! the estimates and what a scenario cannot hold (the mocap frame, the
//! onsets, a fitted damping rate).

use crate::recording::Observed;
use crate::scenario::scenario_to_toml;
use hfm_core::identify::report::EstimateReport;
use hfm_core::identify::{Fit, TorqueInput};
use hfm_core::text::short;
use hfm_core::{Scenario, Stop};

/// What the fitted scenario is written from.
#[derive(Debug, Clone, Copy)]
pub struct FittedScenario<'a> {
    /// The scenario the fit started from (chain, start, solver).
    pub base: &'a Scenario,
    /// The fit.
    pub fit: &'a Fit,
    /// The recordings, in the fit's order.
    pub recordings: &'a [Observed],
    /// The reported estimates ([`hfm_core::identify::report::estimates`]).
    pub estimates: &'a [EstimateReport],
    /// Whether a damping rate was fitted.
    pub damping_rate: bool,
    /// The writing tool's version.
    pub version: &'a str,
}

/// Equal values as one, else the list.
fn compact(v: &[f64]) -> Vec<f64> {
    if v.iter().all(|x| *x == v[0]) {
        vec![v[0]]
    } else {
        v.to_vec()
    }
}

fn joined(v: impl IntoIterator<Item = f64>) -> String {
    v.into_iter().map(short).collect::<Vec<_>>().join(", ")
}

/// The scenario file's text.
pub fn fitted_scenario_toml(f: &FittedScenario) -> String {
    let fit = f.fit;
    let mut s = f.base.clone();
    s.chain.links = fit.chain.links();
    s.chain.damping = compact(fit.chain.damping());
    s.chain.mass = compact(fit.chain.masses());
    if let Some(sp) = fit.chain.springs() {
        // Every joint, the motor shaft first (the springs' full layout).
        s.chain.stiffness = sp.stiffness().to_vec();
        s.chain.rest_angle = sp.rest_angle().to_vec();
    }
    let first = &f.recordings[0];
    s.torque = match &first.observation.torque {
        TorqueInput::Constant(t) => *t,
        TorqueInput::Samples(v) | TorqueInput::Commands { tau: v, .. } => {
            v.last().copied().unwrap_or(0.0)
        }
    };
    let end = first.observation.t.last().copied().unwrap_or(0.0);
    let duration = end - fit.onsets[0];
    if duration > 0.0 {
        s.stop = Stop::Duration { duration };
    }
    s.sample_interval = 1.0 / first.summary.rate;
    let files: Vec<&str> = f
        .recordings
        .iter()
        .map(|r| r.summary.file.as_str())
        .collect();
    let mut out = format!(
        "# Fitted by `hfm identify` (hfm {}) to {}.\n",
        f.version,
        files.join(", ")
    );
    for e in f.estimates {
        out.push_str(&format!(
            "#   {} = {} +- {} {}\n",
            e.name,
            short(e.value),
            short(e.std_error),
            e.unit
        ));
    }
    out.push_str(&format!(
        "# Residual RMS {:.4} mm per axis; converged: {}.\n\
         # Not part of a scenario: the mocap frame (rotation {} deg, origin {}, {} m), the \
         onsets ({} s)",
        1e3 * fit.rms,
        fit.converged,
        short(fit.frame.rotation.to_degrees()),
        short(fit.frame.offset[0]),
        short(fit.frame.offset[1]),
        joined(fit.onsets.iter().copied())
    ));
    if f.damping_rate {
        out.push_str(&format!(
            ",\n# and the fitted damping rate b1 = [{}] N m s^2/rad^2 (a scenario has no damping \
             rate: a simulation of this file leaves it out).\n",
            joined(fit.chain.damping_rate().iter().copied())
        ));
    } else {
        out.push_str("; a fitted damping rate (--fit-damping-rate) could not be written either.\n");
    }
    out.push_str(
        "# [input] torque and [run] duration: the first recording's torque and its time from the \
         onset to its end.\n",
    );
    out.push_str(&scenario_to_toml(&s));
    out
}
