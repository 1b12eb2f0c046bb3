//! The figures of `hfm workspace` for people (a summary on stderr) and for
//! programs (one JSON document: the core's [`CoverageResult`] as it
//! serializes, then the parameters and the outputs).

use super::WorkspaceArgs;
use crate::args::{list, num};
use crate::common::{self, ModelJson, Setup, Start};
use hfm_core::analysis::{CoverageResult, CoverageSpec, StartConfig, TorqueSpec};
use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
enum TorqueJson<'a> {
    Range { lo: f64, hi: f64 },
    List { list: &'a [f64] },
}

#[derive(Debug, Clone, Serialize)]
struct Parameters<'a> {
    #[serde(flatten)]
    model: ModelJson,
    torque: TorqueJson<'a>,
    starts: &'a [StartConfig],
    grid: usize,
    tolerance_cells: f64,
    max_torques: usize,
    max_duration: f64,
}

#[derive(Debug, Clone, Serialize)]
pub(super) struct Outputs {
    raster: Option<String>,
    polar_raster: Option<String>,
    polar_size: [usize; 2],
    /// Index of the start set the rasters show.
    raster_set: usize,
}

#[derive(Debug, Clone, Serialize)]
pub(super) struct Report<'a> {
    version: &'static str,
    command: &'static str,
    #[serde(flatten)]
    result: &'a CoverageResult,
    parameters: Parameters<'a>,
    outputs: Outputs,
    wall_time: f64,
}

/// The JSON document of a coverage map.
pub(super) fn report<'a>(
    a: &WorkspaceArgs,
    setup: &Setup,
    spec: &'a CoverageSpec,
    cov: &'a CoverageResult,
    wall: f64,
) -> Report<'a> {
    Report {
        version: common::VERSION,
        command: "workspace",
        result: cov,
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            torque: match &spec.torques {
                TorqueSpec::Range { lo, hi } => TorqueJson::Range { lo: *lo, hi: *hi },
                TorqueSpec::List(l) => TorqueJson::List { list: l },
            },
            starts: &cov.starts,
            grid: spec.grid,
            tolerance_cells: spec.tolerance_cells,
            max_torques: spec.max_torques,
            max_duration: spec.max_duration,
        },
        outputs: outputs(a, spec, cov.raster_set),
        wall_time: wall,
    }
}

/// The outputs of the command, showing start set `raster_set`.
pub(super) fn outputs(a: &WorkspaceArgs, spec: &CoverageSpec, raster_set: usize) -> Outputs {
    Outputs {
        raster: a.raster.as_ref().map(ToString::to_string),
        polar_raster: a.polar_raster.as_ref().map(ToString::to_string),
        polar_size: [spec.polar_size.0, spec.polar_size.1],
        raster_set,
    }
}

pub(super) fn human(r: &Report<'_>) -> String {
    let c = r.result;
    let torque = match &r.parameters.torque {
        TorqueJson::Range { lo, hi } => format!("torque range [{}, {}] N m", num(*lo), num(*hi)),
        TorqueJson::List { list: l } => format!("torques {} N m", list(l)),
    };
    let mut out = format!(
        "coverage of the ideal workspace (radius {} m), {torque}, {} x {} grid\n",
        num(c.disk_radius),
        c.grid,
        c.grid
    );
    let label = |i: usize| {
        let s = &c.starts[i];
        let start = Start {
            angle_deg: s.angle_deg,
            state: s.state(),
        };
        start.label()
    };
    for s in &c.sets {
        let names: Vec<String> = s.per_start.iter().map(|p| label(p.start)).collect();
        out.push_str(&format!(
            "  starts {{{}}}: {:.2} %",
            names.join(", "),
            100.0 * s.coverage
        ));
        if let (Some(free), Some(robust)) = (s.free_coverage, s.robust_coverage) {
            out.push_str(&format!(
                " (of the free area {:.2} %; robust {:.2} %)",
                100.0 * free,
                100.0 * robust
            ));
        }
        if let Some(w) = &s.without_pegs {
            out.push_str(&format!(
                "; without pegs {:.2} %: the pegs open {:.2} % of the disk and shadow {:.2} %",
                100.0 * w.coverage,
                100.0 * w.opened,
                100.0 * w.shadowed
            ));
        }
        if s.per_start.len() > 1 {
            let each: Vec<String> = s
                .per_start
                .iter()
                .map(|p| format!("{:.2}", 100.0 * p.coverage))
                .collect();
            out.push_str(&format!(" (each: {} %)", each.join(", ")));
        }
        out.push('\n');
    }
    out.push_str(&format!(
        "method {}: {} torques traced, {}, symmetry {}; {:.2} s\n",
        c.method,
        c.torques_evaluated,
        if c.converged {
            "converged"
        } else {
            "NOT converged"
        },
        if c.symmetry { "used" } else { "not used" },
        r.wall_time
    ));
    if c.method.ends_with("-among-pegs") {
        out.push_str(&format!(
            "among pegs: {:.2} % of the disk inside the pegs; {} torque intervals whose paths \
             part for good (not filled between); {} paths ended at the time cap\n",
            100.0 * c.blocked_fraction,
            c.discontinuities,
            c.truncated_paths
        ));
    } else if c.truncated_paths > 0 {
        out.push_str(&format!(
            "{} of the smallest torques turn the chain so slowly that their first cycle \
             outlasts --max-duration: left to the band along the rim\n",
            c.truncated_paths
        ));
    }
    for (what, o) in [
        ("raster", &r.outputs.raster),
        ("polar raster", &r.outputs.polar_raster),
    ] {
        if let Some(o) = o {
            out.push_str(&format!(
                "{what} of start set {} written to {o}\n",
                r.outputs.raster_set
            ));
        }
    }
    out
}
