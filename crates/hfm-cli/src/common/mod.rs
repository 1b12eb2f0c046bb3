//! What the analysis subcommands (`sweep`, `workspace`, `reach`) share: the
//! chain and start configurations, checked numbers, outputs, JSON and
//! progress bars. Here the setup, the model as JSON and the message of an
//! unreachable target; the starts in [`starts`], checked numbers and folders
//! in [`values`], the progress bars in [`progress`].

use crate::args::{ChainArgs, ObstacleArgs, SolverArgs};
use crate::exit::UsageError;
use anyhow::{Context, Result};
use hfm_core::analysis::Nearest;
use hfm_core::{Chain, Scenario, State};
use hfm_io::ScenarioFile;
use serde::Serialize;

mod progress;
mod starts;
mod values;

pub use progress::{progress_bar, spinner};
pub use starts::{resolve_starts, Start, StartJson};
pub use values::{folder, max_duration, out_folder, pair, positive};

/// Cap of a first cycle in the analyses, s (the core's default).
pub const ANALYSIS_MAX_DURATION: f64 = hfm_core::analysis::path::DEFAULT_MAX_DURATION;

/// Help text of `--starts`.
pub const STARTS_HELP: &str = "Start configurations, in DEGREES: all links at that angle \
    (0: along -y, counter-clockwise positive), at rest; comma-separated";

/// The chain, its solver and the start the flags or the scenario file give.
#[derive(Debug, Clone)]
pub struct Setup {
    /// Defaults, then the scenario file, then the flags.
    pub scenario: Scenario,
    /// The validated chain.
    pub chain: Chain,
    /// The start of the scenario (`--theta0`, `--omega0`, `[start]`).
    pub start: State,
    /// Whether the user gave a start (flags or the file's `[start]`).
    pub explicit_start: bool,
    /// `[run] max_duration` of the scenario file.
    pub file_max_duration: Option<f64>,
}

/// Defaults, then the scenario file (its `[chain]`, `[start]`, `[solver]`
/// and `[run] max_duration`), then the flags; validated. For the commands
/// that do not take pegs yet: pegs in the scenario file are an error.
pub fn setup(chain: &ChainArgs, solver: &SolverArgs) -> Result<Setup> {
    let s = setup_with(chain, solver, None, false)?;
    if !s.scenario.obstacles.is_empty() {
        return Err(UsageError(format!(
            "{}: [[obstacle]] pegs are not supported by this command yet \
             (hfm simulate, sweep, workspace, reach, control, montecarlo, pivot, plot, rig virtual and export take them)",
            chain
                .scenario
                .as_deref()
                .unwrap_or(std::path::Path::new("the scenario"))
                .display()
        ))
        .into());
    }
    Ok(s)
}

/// [`setup`] for the commands that take pegs: the file's `[[obstacle]]`
/// and `[contact]`, then the flags `--obstacle` etc.
pub fn setup_among(chain: &ChainArgs, solver: &SolverArgs, pegs: &ObstacleArgs) -> Result<Setup> {
    setup_with(chain, solver, Some(pegs), false)
}

/// [`setup_among`] for the commands that trace first cycles only (sweep,
/// workspace, reach, export), which also take extensible links
/// (`--axial-stiffness`).
pub fn setup_traced(chain: &ChainArgs, solver: &SolverArgs, pegs: &ObstacleArgs) -> Result<Setup> {
    setup_with(chain, solver, Some(pegs), true)
}

fn setup_with(
    chain: &ChainArgs,
    solver: &SolverArgs,
    pegs: Option<&ObstacleArgs>,
    axial: bool,
) -> Result<Setup> {
    let mut s = Scenario::default();
    let mut explicit_start = chain.theta0.is_some() || chain.omega0.is_some();
    let mut file_max_duration = None;
    if let Some(path) = &chain.scenario {
        let file = hfm_io::load_scenario(path)?;
        file.apply_to(&mut s, path)?;
        explicit_start |= file.start.theta0.is_some() || file.start.omega0.is_some();
        file_max_duration = file.run.max_duration;
    }
    chain.apply(&mut s);
    solver.apply(&mut s);
    if let Some(p) = pegs {
        p.apply(&mut s);
    }
    let built = if axial {
        s.chain_and_start_with_axial()
    } else {
        s.chain_and_start()
    }
    .and_then(|cs| s.solver.validate().map(|()| cs));
    let (chain, start) = built.context("invalid scenario")?;
    Ok(Setup {
        scenario: s,
        chain,
        start,
        explicit_start,
        file_max_duration,
    })
}

/// The chain and solver of a scenario, spelled as a scenario file's
/// `[chain]` and `[solver]` sections.
#[derive(Debug, Clone, Serialize)]
pub struct ModelJson {
    /// `[chain]`.
    pub chain: hfm_io::scenario::ChainSection,
    /// `[solver]`.
    pub solver: hfm_io::scenario::SolverSection,
    /// `[[obstacle]]` (left out without pegs).
    #[serde(rename = "obstacle", skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<hfm_core::contact::Peg>,
    /// `[contact]` (left out without pegs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact: Option<hfm_io::scenario::ContactSection>,
}

impl ModelJson {
    /// Of a scenario.
    pub fn of(s: &Scenario) -> Self {
        let f = ScenarioFile::from_scenario(s);
        Self {
            chain: f.chain,
            solver: f.solver,
            contact: (!f.obstacles.is_empty()).then_some(f.contact),
            obstacles: f.obstacles,
        }
    }
}

/// The message of a target that no torque of the range reaches, with the
/// nearest point found.
pub fn unreachable_message(target: [f64; 2], reason: &str, nearest: Option<&Nearest>) -> String {
    // The core's reason names the torque range where it matters.
    let mut msg = format!(
        "the target ({}, {}) m is not reachable: {reason}",
        crate::args::num(target[0]),
        crate::args::num(target[1]),
    );
    match nearest {
        Some(n) if n.torque == 0.0 => msg.push_str(&format!(
            "; the nearest point of the workspace is ({:.5}, {:.5}) m on its rim, {:.5} m away",
            n.point[0], n.point[1], n.distance
        )),
        Some(n) => msg.push_str(&format!(
            "; the nearest reachable point found is ({:.5}, {:.5}) m (torque {} N m, start {}), \
             {:.5} m away",
            n.point[0],
            n.point[1],
            short(n.torque),
            n.start,
            n.distance
        )),
        None => msg.push_str("; no path of the range came near it"),
    }
    msg
}

pub use crate::flag_errors::{option_error, spec_error, study_error, FlagName};
pub use crate::outputs::{
    check_outputs, commit, commit_table, eprint, open, print_json, print_stdout,
};
pub use hfm_core::text::short;

/// The version of the tool, for the JSON documents.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
