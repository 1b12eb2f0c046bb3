//! `hfm workspace --segments K`: the map of K-segment torque plans, on the
//! same spec as the constant torques' map. Flags -> [`PlanShape`] -> one call
//! of [`run_plan_coverage`] -> a summary, JSON, the rasters.

use crate::args::num;
use crate::common::{self, ModelJson, Setup};
use crate::exit::usage;
use anyhow::Result;
use clap::Args;
use hfm_core::analysis::plan::{run_plan_coverage, PlanCoverageResult, PlanShape, LAST_MAX_PATHS};
use hfm_core::analysis::CoverageSpec;
use hfm_core::State;
use serde::Serialize;

/// The plan shape's flags.
#[derive(Debug, Clone, Args)]
pub struct SegmentArgs {
    /// Segments per torque plan, K: 1 maps the constant torques (the paper's
    /// Fig. 4); 2 or 3 map piecewise-constant plans, switching on the 250 Hz
    /// control grid [default: 1]
    #[arg(long, value_name = "K", help_heading = "Plans")]
    pub segments: Option<usize>,

    #[arg(long, value_name = "N", help_heading = "Plans",
          help = format!("Torques per sign of every segment but the last [default: {}]",
                         dflt().first_grid))]
    pub first_grid: Option<usize>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Plans",
          help = format!("Step of the switching times, s, a multiple of 1/250 s [default: {}]",
                         num(dflt().switch_step)))]
    pub switch_step: Option<f64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Plans",
          help = format!("Latest switching time, s [default: {}]", num(dflt().max_switch)))]
    pub max_switch: Option<f64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Plans",
          help = format!("Longest a last segment's path is traced, s [default: {}]",
                         num(dflt().max_last)))]
    pub max_last: Option<f64>,

    #[arg(long, value_name = "F", allow_negative_numbers = true, help_heading = "Plans",
          help = format!("Smallest last torque, as a fraction of the limit [default: {}]",
                         num(dflt().last_floor)))]
    pub last_floor: Option<f64>,

    /// Refine the plans' families until the strips between close paths
    /// alone cover what they can (the robust coverage; slower), not only
    /// until some path covers each cell
    #[arg(long, help_heading = "Plans")]
    pub robust: bool,
}

fn dflt() -> PlanShape {
    PlanShape::default()
}

impl SegmentArgs {
    /// The plan shape, if more than one segment is asked for.
    pub fn shape(&self) -> Result<Option<PlanShape>> {
        let k = self.segments.unwrap_or(1);
        let d = dflt();
        let shape = PlanShape {
            segments: k,
            first_grid: self.first_grid.unwrap_or(d.first_grid),
            switch_step: self.switch_step.unwrap_or(d.switch_step),
            max_switch: self.max_switch.unwrap_or(d.max_switch),
            max_last: self.max_last.unwrap_or(d.max_last),
            last_floor: self.last_floor.unwrap_or(d.last_floor),
            robust: self.robust,
        };
        shape.validate().map_err(common::option_error)?;
        let plan_flags = [
            self.first_grid.is_some(),
            self.switch_step.is_some(),
            self.max_switch.is_some(),
            self.max_last.is_some(),
            self.last_floor.is_some(),
            self.robust,
        ];
        if k == 1 && plan_flags.contains(&true) {
            return Err(usage(
                "--first-grid, --switch-step, --max-switch, --max-last, --last-floor and \
                 --robust shape plans of two or three segments: add --segments 2 or 3"
                    .to_owned(),
            ));
        }
        Ok((k > 1).then_some(shape))
    }
}

#[derive(Serialize)]
struct Report<'a> {
    version: &'static str,
    command: &'static str,
    #[serde(flatten)]
    result: &'a PlanCoverageResult,
    parameters: Parameters,
    outputs: super::render::Outputs,
    wall_time: f64,
}

#[derive(Serialize)]
struct Parameters {
    #[serde(flatten)]
    model: ModelJson,
    tolerance_cells: f64,
    max_torques: usize,
}

/// Compute and report the K-segment map; `start` replaces the spec's sets.
pub(super) fn run(
    a: &super::WorkspaceArgs,
    setup: &Setup,
    spec: &CoverageSpec,
    shape: &PlanShape,
    start: Option<&State>,
    traced: &(dyn Fn() + Sync),
) -> Result<(PlanCoverageResult, f64)> {
    if a.torques.is_some() {
        return Err(usage(format!(
            "--segments {}: a plan map needs the motor's limit as --torque-range, not --torques",
            shape.segments
        )));
    }
    let clock = std::time::Instant::now();
    let solver = &setup.scenario.solver;
    let map =
        run_plan_coverage(&setup.chain, start, solver, spec, shape, traced).map_err(
            |e| match e {
                hfm_core::Error::InvalidOption { .. } => common::option_error(e),
                e => anyhow::Error::from(e).context("computing the plan map"),
            },
        )?;
    Ok((map, clock.elapsed().as_secs_f64()))
}

/// The JSON document, or the summary on stderr.
pub(super) fn render(
    a: &super::WorkspaceArgs,
    setup: &Setup,
    spec: &CoverageSpec,
    map: &PlanCoverageResult,
    wall: f64,
) -> Result<()> {
    if a.json {
        return common::print_json(&Report {
            version: common::VERSION,
            command: "workspace",
            result: map,
            parameters: Parameters {
                model: ModelJson::of(&setup.scenario),
                tolerance_cells: spec.tolerance_cells,
                max_torques: spec.max_torques,
            },
            outputs: super::render::outputs(a, spec, map.raster_set),
            wall_time: wall,
        });
    }
    let s = &map.shape;
    let mut out = format!(
        "coverage of the ideal workspace (radius {} m) by {}-segment torque plans within [{}, {}] \
         N m, {} x {} grid (first segments: {} torques per sign, switching every {} s up to {} s; \
         last segment traced at most {} s)\n",
        num(map.disk_radius),
        s.segments,
        num(map.torque_range.0),
        num(map.torque_range.1),
        map.grid,
        map.grid,
        s.first_grid,
        num(s.switch_step),
        num(s.max_switch),
        num(s.max_last),
    );
    for set in &map.sets {
        let names: Vec<String> = set
            .starts_deg
            .iter()
            .map(|d| {
                d.map_or_else(
                    || "the given start".to_owned(),
                    |d| format!("{} deg", num(d)),
                )
            })
            .collect();
        out.push_str(&format!(
            "  starts {{{}}}: {:.2} % (robust, by strips of last torques: {:.2} %; constant \
             torques {:.2} %); nearest covered cell to the axis {:.1} mm (constant torques \
             {:.1} mm)\n",
            names.join(", "),
            100.0 * set.coverage,
            100.0 * set.robust_coverage,
            100.0 * set.single,
            1e3 * set.core_radius,
            1e3 * set.single_core_radius,
        ));
    }
    out.push_str(&format!(
        "{} switch states, {} paths traced from them ({} cut at {} s), {}, symmetry {}; a lower \
         bound (the first segments are sampled); {:.2} s\n",
        map.switch_states,
        map.paths,
        map.truncated_paths,
        num(s.max_last),
        if map.converged {
            "converged".to_owned()
        } else {
            format!(
                "some families' refinement stopped at the cap of {} paths",
                LAST_MAX_PATHS.min(spec.max_torques)
            )
        },
        if map.symmetry { "used" } else { "not used" },
        wall
    ));
    common::eprint(&out);
    Ok(())
}
