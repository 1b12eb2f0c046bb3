//! What the analysis subcommands (`sweep`, `workspace`, `reach`) share: the
//! chain and start configurations, checked numbers, outputs, JSON and
//! progress bars.

use crate::args::{ChainArgs, List, ObstacleArgs, SolverArgs};
use crate::exit::UsageError;
use anyhow::{Context, Result};
use hfm_core::analysis::Nearest;
use hfm_core::{Chain, Scenario, State};
use hfm_io::ScenarioFile;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::io::{self, IsTerminal};
use std::time::Duration;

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

/// One start configuration.
#[derive(Debug, Clone)]
pub struct Start {
    /// The common angle of the links, deg (`None`: an explicit start).
    pub angle_deg: Option<f64>,
    /// The state.
    pub state: State,
}

/// A start as JSON: its index, angle and state.
#[derive(Debug, Clone, Serialize)]
pub struct StartJson {
    /// Index (the `start` column of the outputs).
    pub index: usize,
    /// Common angle of the links, deg (null: given by --theta0/--omega0).
    pub angle_deg: Option<f64>,
    /// Link angles, rad.
    pub theta0: Vec<f64>,
    /// Link rates, rad/s.
    pub omega0: Vec<f64>,
}

impl Start {
    /// As JSON, with its index.
    pub fn to_json(&self, index: usize) -> StartJson {
        StartJson {
            index,
            angle_deg: self.angle_deg,
            theta0: self.state.theta.clone(),
            omega0: self.state.omega.clone(),
        }
    }

    /// A short label for people.
    pub fn label(&self) -> String {
        match self.angle_deg {
            Some(a) => format!("{} deg", crate::args::num(a)),
            None => format!(
                "theta0 = [{}] rad, omega0 = [{}] rad/s",
                crate::args::list(&self.state.theta),
                crate::args::list(&self.state.omega)
            ),
        }
    }
}

/// Starts at the angles `degrees` (all links, at rest); `flag` names them in errors.
pub fn starts_at(chain: &Chain, degrees: &[f64], flag: &str) -> Result<Vec<Start>> {
    degrees
        .iter()
        .map(|&d| {
            if !d.is_finite() {
                return Err(UsageError(format!("{flag}: {d} deg is not a finite angle")).into());
            }
            Ok(Start {
                angle_deg: Some(d),
                state: State::straight(chain.links(), d.to_radians()),
            })
        })
        .collect()
}

/// `--starts` if given, else the explicit start of the flags or the file,
/// else the starts at `default_deg`.
pub fn resolve_starts(
    setup: &Setup,
    starts: Option<&List>,
    default_deg: &[f64],
) -> Result<Vec<Start>> {
    match starts {
        Some(List(d)) => starts_at(&setup.chain, d, "--starts"),
        None if setup.explicit_start => Ok(vec![Start {
            angle_deg: None,
            state: setup.start.clone(),
        }]),
        None => starts_at(&setup.chain, default_deg, "--starts"),
    }
}

/// The folder of `--out`, created if missing, and a staging folder in it
/// whose files are moved into it when complete; an unusable folder is bad
/// input, found before any work.
pub fn out_folder(out: &std::path::Path) -> Result<hfm_io::temporaries::StagingDir> {
    folder("--out", out)
}

/// [`out_folder`] for the folder of flag `flag`.
pub fn folder(flag: &str, out: &std::path::Path) -> Result<hfm_io::temporaries::StagingDir> {
    let unusable = |why: String| UsageError(format!("{flag} {}: {why}", out.display()));
    if out.exists() && !out.is_dir() {
        return Err(unusable("exists and is not a folder".into()).into());
    }
    std::fs::create_dir_all(out)
        .map_err(|e| unusable(format!("cannot create the folder ({e})")))?;
    Ok(hfm_io::temporaries::StagingDir::create(out)
        .map_err(|e| unusable(format!("cannot write in the folder ({e})")))?)
}

/// Exactly two values of a list flag.
pub fn pair(v: &List, flag: &str, names: &str) -> Result<(f64, f64)> {
    match v.0.as_slice() {
        &[a, b] => Ok((a, b)),
        other => Err(UsageError(format!(
            "{flag} needs two values {names}, got {} ({})",
            other.len(),
            crate::args::list(other)
        ))
        .into()),
    }
}

/// A positive, finite number of a flag.
pub fn positive(v: f64, flag: &str, unit: &str) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(UsageError(format!("{flag} {v}: must be positive and finite ({unit})")).into())
    }
}

/// The cap of a first cycle: the flag, else the file's `[run] max_duration`,
/// else [`ANALYSIS_MAX_DURATION`].
pub fn max_duration(setup: &Setup, flag: Option<f64>) -> Result<f64> {
    match (flag, setup.file_max_duration) {
        (Some(v), _) => positive(v, "--max-duration", "s"),
        (None, Some(v)) => positive(v, "[run] max_duration of the scenario file", "s"),
        (None, None) => Ok(ANALYSIS_MAX_DURATION),
    }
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

/// A progress bar of `len` steps on stderr, hidden unless stderr is a terminal.
pub fn progress_bar(len: u64, message: &str) -> ProgressBar {
    if !io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{msg} [{bar:32}] {pos}/{len} ({elapsed}, eta {eta})")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(message.to_owned());
    pb
}

/// A spinner with a message on stderr, hidden unless stderr is a terminal.
pub fn spinner(message: &str) -> ProgressBar {
    if !io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        pb.set_style(style);
    }
    pb.set_message(message.to_owned());
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}

pub use crate::flag_errors::{option_error, spec_error, study_error, FlagName};
pub use crate::outputs::{
    check_outputs, commit, commit_table, eprint, open, print_json, print_stdout,
};
pub use hfm_core::text::short;

/// The version of the tool, for the JSON documents.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
