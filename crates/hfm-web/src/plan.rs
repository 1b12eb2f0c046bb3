//! The page's torque plans: a plan of K constant segments through a target
//! (`hfm plan`), and the chain along it.

use crate::jobs::{frames, Frames};
use crate::setup::{at_start, default_starts};
use hfm_core::analysis::path::DEFAULT_MAX_SPACING;
use hfm_core::analysis::plan::{plan_path, run_plan, PlanOptions, PlanRun, TorquePlan};
use hfm_io::scenario::ScenarioFile;
use serde::{Deserialize, Serialize};

/// The plan is animated this much past its passage through the target.
const AFTER_PASSAGE: f64 = 0.25;

/// A plan to search.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanRequest {
    /// The scenario file.
    #[serde(default)]
    pub scenario: ScenarioFile,
    /// The start set, deg.
    #[serde(default = "default_starts")]
    pub starts_deg: Vec<f64>,
    /// Index of the start in the set.
    #[serde(default)]
    pub start: usize,
    /// The target, m.
    pub target: [f64; 2],
    /// The plan shape and the search.
    #[serde(default)]
    pub options: PlanOptions,
}

/// The plans found, and the chosen one's frames.
#[derive(Debug, Clone, Serialize)]
pub struct PlanAnswer {
    /// What `hfm plan --json` reports.
    pub run: PlanRun,
    /// The chain along the chosen plan, to a little past its passage.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames: Option<Frames>,
    /// Its TCP path as the planner traces it: times (s) and points (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// The chosen plan as a plan file (hfm-io's, as `hfm plan -o` writes
    /// it), for `hfm simulate --plan` and `hfm rig run --plan`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub toml: Option<String>,
}

/// Search plans ([`run_plan`]) and trace the chosen one.
pub fn plan(r: &PlanRequest) -> Result<PlanAnswer, String> {
    let (s, start) = at_start(&r.scenario, &r.starts_deg, r.start)?;
    let start = &start;
    let mut options = r.options;
    options.reach.solver = s.scenario.solver;
    let run = run_plan(&s.chain, start, r.target, &options).map_err(|e| e.to_string())?;
    let (mut drawn, mut path, mut toml) = (None, None, None);
    if let (Some(segments), Some(t)) = (&run.segments, run.passage_time) {
        let plan = TorquePlan {
            segments: segments.clone(),
        };
        let until = t * (1.0 + AFTER_PASSAGE);
        let p = plan_path(
            &s.chain,
            start,
            &plan,
            &s.scenario.solver,
            until,
            DEFAULT_MAX_SPACING,
        )
        .map_err(|e| e.to_string())?;
        path = Some((p.t, p.x, p.y));
        toml = Some(hfm_io::plan::plan_to_toml(
            &plan,
            &format!(
                "hfm page plan to ({}, {}) m: passage at {} s, miss {:.2e} m",
                r.target[0],
                r.target[1],
                t,
                run.miss_distance.unwrap_or(f64::NAN)
            ),
        ));
        let mut scenario = s.scenario.clone();
        scenario.plan = Some(plan);
        drawn = Some(frames(&s.chain, start, &mut scenario, until)?);
    }
    Ok(PlanAnswer {
        run,
        frames: drawn,
        path,
        toml,
    })
}
