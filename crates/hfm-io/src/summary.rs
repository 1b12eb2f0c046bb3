//! The JSON summary of a run: the core's [`RunSummary`] and the scenario
//! that produced it, in the layout of a scenario file.

use crate::error::Result;
use crate::scenario::ScenarioFile;
use hfm_core::{RunSummary, Scenario};
use serde::Serialize;

/// One run, as one JSON document.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport<'a> {
    /// Version of the tool that ran it.
    pub version: &'a str,
    /// Every parameter of the run (a scenario file's layout, readable back
    /// with [`crate::parse_scenario`] after conversion to TOML).
    pub scenario: ScenarioFile,
    /// The torque plan the run played, if any (its first torque is the
    /// scenario's `[input] torque`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan: Option<hfm_core::analysis::plan::TorquePlan>,
    /// What the core reports.
    pub summary: &'a RunSummary,
    /// Where the trajectory was written (`None`: nowhere).
    pub output: Option<String>,
    /// Wall-clock time of the run, s.
    pub wall_time: f64,
}

impl<'a> RunReport<'a> {
    /// The report of a run of `scenario`.
    pub fn new(scenario: &Scenario, summary: &'a RunSummary) -> Self {
        Self {
            version: env!("CARGO_PKG_VERSION"),
            scenario: ScenarioFile::from_scenario(scenario),
            plan: scenario.plan.clone(),
            summary,
            output: None,
            wall_time: 0.0,
        }
    }

    /// Pretty-printed JSON, with a final newline.
    pub fn to_json(&self) -> Result<String> {
        let mut s = serde_json::to_string_pretty(self)?;
        s.push('\n');
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hfm_core::{run, Stop};

    #[test]
    fn report_carries_summary_and_scenario() {
        let scenario = Scenario {
            stop: Stop::Duration { duration: 0.01 },
            ..Default::default()
        };
        let summary = run(&scenario, |_, _| {}).unwrap();
        let json = RunReport::new(&scenario, &summary).to_json().unwrap();
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(v["summary"]["end_reason"], "duration");
        assert_eq!(v["summary"]["end_time"], 0.01);
        assert_eq!(v["summary"]["samples"], 11);
        assert_eq!(v["scenario"]["chain"]["links"], 3);
        assert_eq!(v["scenario"]["chain"]["damping"], 1.5e-4);
        assert_eq!(v["scenario"]["solver"]["method"], "auto");
        assert!(v["scenario"]["solver"].get("h_max").is_none());
        // The scenario part reads back as a scenario file.
        let file: ScenarioFile = serde_json::from_value(v["scenario"].clone()).unwrap();
        assert_eq!(file.to_scenario("json").unwrap(), scenario);
    }
}
