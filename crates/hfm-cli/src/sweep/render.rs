//! The figures of `hfm sweep` for people (a table on stderr) and for
//! programs (one JSON document: the parameters, then the core's
//! [`SweepResult`] as it serializes).

use super::SweepArgs;
use crate::args::num;
use crate::common::{self, ModelJson, Setup, Start};
use hfm_core::analysis::{Spacing, StartConfig, SweepResult, SweepSpec, TorqueSet};
use serde::Serialize;

/// How the torques were chosen, for the JSON.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum TorquesJson {
    List,
    Range {
        lo: f64,
        hi: f64,
        count: usize,
        spacing: Spacing,
    },
}

#[derive(Debug, Clone, Serialize)]
struct Parameters<'a> {
    #[serde(flatten)]
    model: ModelJson,
    torque_set: TorquesJson,
    torques: &'a [f64],
    starts: &'a [StartConfig],
    /// `null`: to the end of the first cycle.
    duration: Option<f64>,
    max_duration: f64,
    max_spacing: f64,
    crossing_noise: f64,
}

#[derive(Debug, Clone, Serialize)]
pub(super) struct Report<'a> {
    version: &'static str,
    command: &'static str,
    parameters: Parameters<'a>,
    #[serde(flatten)]
    result: &'a SweepResult,
    output: Option<String>,
    wall_time: f64,
}

/// The JSON document of a sweep.
pub(super) fn report<'a>(
    a: &SweepArgs,
    setup: &Setup,
    spec: &SweepSpec,
    result: &'a SweepResult,
    wall: f64,
) -> Report<'a> {
    Report {
        version: common::VERSION,
        command: "sweep",
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            torque_set: match spec.torques {
                TorqueSet::List(_) => TorquesJson::List,
                TorqueSet::Range {
                    lo,
                    hi,
                    count,
                    spacing,
                } => TorquesJson::Range {
                    lo,
                    hi,
                    count,
                    spacing,
                },
            },
            torques: &result.torques,
            starts: &result.starts,
            duration: spec.duration,
            max_duration: spec.max_duration,
            max_spacing: spec.max_spacing,
            crossing_noise: result.crossing_noise,
        },
        result,
        output: a.output.as_ref().map(ToString::to_string),
        wall_time: wall,
    }
}

pub(super) fn human(r: &Report<'_>) -> String {
    let (p, res) = (&r.parameters, r.result);
    let until = match p.duration {
        Some(d) => format!("for {} s", num(d)),
        None => "to the end of the first cycle".into(),
    };
    let mut out = format!(
        "swept {} torques x {} start(s) {until} in {:.2} s\n",
        p.torques.len(),
        p.starts.len(),
        r.wall_time
    );
    for (i, s) in p.starts.iter().enumerate() {
        let s = Start {
            angle_deg: s.angle_deg,
            state: s.state(),
        };
        out.push_str(&format!("  start {i}: {}\n", s.label()));
    }
    out.push_str(&format!(
        "{:>12} {:>5} {:>10} {:>5} {:>9} {:>9} {:>9}\n",
        "torque N m", "start", "cycle s", "done", "r_min m", "at t s", "at deg"
    ));
    for q in &res.paths {
        out.push_str(&format!(
            "{:>12} {:>5} {:>10.4} {:>5} {:>9.5} {:>9.4} {:>9.1}\n",
            common::short(q.torque),
            q.start,
            q.cycle_time,
            if q.completed { "yes" } else { "NO" },
            q.min_radius.r,
            q.min_radius.t,
            q.min_radius.phi_deg
        ));
    }
    if !res.crossings.is_empty() {
        out.push_str(&format!(
            "first crossings of adjacent paths (noise {:.2} mm):\n",
            1e3 * p.crossing_noise
        ));
        for c in &res.crossings {
            let at = c
                .phi_deg
                .map_or_else(|| "none in the cycle".into(), |d| format!("{d:.1} deg"));
            out.push_str(&format!(
                "  start {}: {} / {} N m: {at}\n",
                c.start,
                common::short(c.torques[0]),
                common::short(c.torques[1])
            ));
        }
    }
    let w = &res.non_intersecting_window;
    out.push_str(&format!(
        "non-intersecting window: 0..{:.1} deg{}\n",
        w.to_deg,
        if w.limited_by_crossing {
            ""
        } else if w.pairs == 0 {
            " (no adjacent pairs: fewer than two torques of one sign per start)"
        } else {
            " (no adjacent pair crosses)"
        }
    ));
    if let Some(o) = &r.output {
        out.push_str(&format!("paths written to {o}\n"));
    }
    out
}
