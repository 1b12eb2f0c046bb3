//! What the analysis subcommands (`sweep`, `workspace`, `reach`) share: the
//! chain and start configurations, checked numbers, outputs, JSON and
//! progress bars.

use crate::args::{ChainArgs, List, SolverArgs};
use crate::exit::UsageError;
use anyhow::{Context, Result};
use hfm_core::analysis::Nearest;
use hfm_core::{Chain, Scenario, State};
use hfm_io::{Output, OutputTarget, ScenarioFile};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::io::{self, IsTerminal, Write};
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
/// and `[run] max_duration`), then the flags; validated.
pub fn setup(chain: &ChainArgs, solver: &SolverArgs) -> Result<Setup> {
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
    let built = Chain::new(&s.chain)
        .and_then(|c| State::from_lists(c.links(), &s.theta0, &s.omega0).map(|st| (c, st)))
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
}

impl ModelJson {
    /// Of a scenario.
    pub fn of(s: &Scenario) -> Self {
        let f = ScenarioFile::from_scenario(s);
        Self {
            chain: f.chain,
            solver: f.solver,
        }
    }
}

/// A study's error for the CLI: a bad field of a spec becomes a usage error
/// naming its flag (`--field-name VALUE: requirement`).
pub fn study_error(e: hfm_study::Error) -> anyhow::Error {
    match e {
        hfm_study::Error::InvalidSpec {
            field,
            value,
            requirement,
        } => UsageError(format!(
            "--{} {value}: {requirement}",
            field.replace('_', "-")
        ))
        .into(),
        // A size over the memory contract is the user's choice: name its flag.
        hfm_study::Error::Core {
            source: source @ hfm_core::Error::TooLarge { .. },
            ..
        } => option_error(source),
        other => other.into(),
    }
}

/// A core error for the CLI: an invalid option of a spec becomes a usage
/// error naming its flag (angles in degrees, as the flags take them).
pub fn option_error(e: hfm_core::Error) -> anyhow::Error {
    match e {
        hfm_core::Error::InvalidOption {
            field,
            value,
            requirement,
        } => {
            let (flag, value) = match field.strip_suffix("_angle") {
                Some(stem) => (format!("--{stem}-deg"), value.to_degrees()),
                None => (format!("--{}", field.replace('_', "-")), value),
            };
            UsageError(format!("{flag} {}: {requirement}", short(value))).into()
        }
        hfm_core::Error::TooLarge {
            field,
            value,
            bytes,
        } => too_large(
            &format!("--{}", field.replace('_', "-")),
            &short(value),
            bytes,
        ),
        other => other.into(),
    }
}

/// A size over the memory contract, as a usage error naming the flag.
fn too_large(flag: &str, value: &str, bytes: f64) -> anyhow::Error {
    use hfm_core::resources::{gib, MEMORY_LIMIT};
    UsageError(format!(
        "{flag} {value}: needs about {} of memory, over the limit of {}",
        gib(bytes),
        gib(MEMORY_LIMIT)
    ))
    .into()
}

/// How a spec's field is spelled on the command line, for its messages.
#[derive(Debug, Clone)]
pub struct FlagName {
    /// The spec's field (`hold_angle`).
    pub field: &'static str,
    /// The flag that set it (`--hold-deg`), or where else it came from.
    pub flag: String,
    /// The spec holds radians and the flag degrees.
    pub degrees: bool,
    /// The unit shown after the field's value when it bounds another field.
    pub unit: &'static str,
    /// The value as the flag spells it (a list), instead of the spec's number.
    pub shown: Option<String>,
}

impl FlagName {
    /// `field` set by `flag`, in the spec's units.
    pub fn new(field: &'static str, flag: impl Into<String>, unit: &'static str) -> Self {
        Self {
            field,
            flag: flag.into(),
            degrees: false,
            unit,
            shown: None,
        }
    }

    /// `field` (rad) set by `flag` (deg).
    pub fn degrees(field: &'static str, flag: &str) -> Self {
        Self {
            degrees: true,
            ..Self::new(field, flag, "deg")
        }
    }

    /// The value as the flag spells it.
    pub fn shown(mut self, text: String) -> Self {
        self.shown = Some(text);
        self
    }

    fn value(&self, v: f64) -> String {
        match &self.shown {
            Some(text) => text.clone(),
            None if self.degrees => short(v.to_degrees()),
            None => short(v),
        }
    }
}

/// A core error for a command whose spec fields the table `names` maps to
/// its flags: an invalid field becomes a usage error naming the flag and the
/// value as the flag takes it (`--hold-deg 2: must lie above --engage-deg 5
/// deg`); fields not in the table fall back to [`option_error`].
pub fn spec_error(e: hfm_core::Error, names: &[FlagName]) -> anyhow::Error {
    let find = |f: &str| names.iter().find(|n| n.field == f);
    match e {
        hfm_core::Error::InvalidOption {
            field,
            value,
            requirement,
        } if find(field).is_some() => {
            let n = find(field).expect("found");
            UsageError(format!("{} {}: {requirement}", n.flag, n.value(value))).into()
        }
        hfm_core::Error::TooLarge {
            field,
            value,
            bytes,
        } if find(field).is_some() => {
            let n = find(field).expect("found");
            too_large(&n.flag, &n.value(value), bytes)
        }
        hfm_core::Error::InvalidRelation {
            field,
            value,
            requirement,
            other,
            bound,
        } => {
            let this = find(field).map_or_else(
                || format!("--{} {}", field.replace('_', "-"), short(value)),
                |n| format!("{} {}", n.flag, n.value(value)),
            );
            let that = find(other).map_or_else(
                || format!("{} {}", other.replace('_', " "), short(bound)),
                |n| format!("{} {} {}", n.flag, n.value(bound), n.unit),
            );
            UsageError(format!("{this}: {requirement} {}", that.trim_end())).into()
        }
        other => option_error(other),
    }
}

/// A core spec's invalid field as a usage error naming its flag. `lists`
/// names the fields whose flag takes a list: (field, flag, the flag's value
/// as given, unit of the bad value); they print `--flag GIVEN: VALUE UNIT:
/// requirement`. Any other field goes through [`option_error`].
pub fn spec_field_error(e: hfm_core::Error, lists: &[(&str, &str, String, &str)]) -> anyhow::Error {
    if let hfm_core::Error::InvalidOption {
        field,
        value,
        requirement,
    } = &e
    {
        if let Some((_, flag, given, unit)) = lists.iter().find(|l| l.0 == *field) {
            return UsageError(format!(
                "{flag} {given}: {}{unit}: {requirement}",
                short(*value)
            ))
            .into();
        }
    }
    if let hfm_core::Error::TooLarge { field, bytes, .. } = &e {
        if let Some((_, flag, given, _)) = lists.iter().find(|l| l.0 == *field) {
            return too_large(flag, given, *bytes);
        }
    }
    option_error(e)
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

/// Check where outputs go: with `--json` none may be stdout, at most one
/// may be, and no two may name the same file (the last would win).
pub fn check_outputs(json: bool, outputs: &[(&str, Option<&OutputTarget>)]) -> Result<()> {
    let files: Vec<(&str, std::path::PathBuf)> = outputs
        .iter()
        .filter_map(|(flag, t)| match t {
            Some(OutputTarget::File(p)) => Some((*flag, same_file_key(p))),
            _ => None,
        })
        .collect();
    for (i, (flag, key)) in files.iter().enumerate() {
        if let Some((other, _)) = files[..i].iter().find(|(_, k)| k == key) {
            return Err(UsageError(format!(
                "{other} and {flag} name the same file {}: give each its own",
                key.display()
            ))
            .into());
        }
    }
    let on_stdout: Vec<&str> = outputs
        .iter()
        .filter(|(_, t)| t.is_some_and(OutputTarget::is_stdout))
        .map(|(flag, _)| *flag)
        .collect();
    if json && !on_stdout.is_empty() {
        return Err(UsageError(format!(
            "--json prints the summary on stdout, so {} needs a file, not -",
            on_stdout.join(" and ")
        ))
        .into());
    }
    if on_stdout.len() > 1 {
        return Err(UsageError(format!(
            "only one output can go to stdout (-): {}",
            on_stdout.join(" and ")
        ))
        .into());
    }
    Ok(())
}

/// A path in a form that two names of one file share: the folder resolved
/// (links and `..` included) and the file name.
fn same_file_key(p: &std::path::Path) -> std::path::PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    match (abs.parent().map(std::fs::canonicalize), abs.file_name()) {
        (Some(Ok(dir)), Some(name)) => dir.join(name),
        _ => abs,
    }
}

/// Open an output (a temporary file beside the target) before the work, so
/// a bad path fails early.
pub fn open(target: Option<&OutputTarget>) -> Result<Option<(OutputTarget, Output)>> {
    target.map(|t| Ok((t.clone(), t.open()?))).transpose()
}

/// Write an opened output and move it into place; a closed stdout is not a failure.
pub fn commit(
    opened: Option<(OutputTarget, Output)>,
    write: impl FnOnce(&mut Output) -> io::Result<()>,
) -> Result<()> {
    let Some((target, mut out)) = opened else {
        return Ok(());
    };
    let written = write(&mut out)
        .map_err(|source| hfm_io::Error::Write {
            target: target.to_string(),
            action: "write",
            source,
        })
        .and_then(|()| out.commit());
    match written {
        Ok(()) => Ok(()),
        Err(e) if e.is_broken_pipe() => Ok(()),
        Err(e) => Err(e.into()),
    }
}

/// Print one pretty JSON document on stdout; a closed stdout is not a failure.
pub fn print_json(value: &impl Serialize) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value).map_err(hfm_io::Error::Json)?;
    text.push('\n');
    write_stdout(&text, "the JSON summary")
}

/// Text for programs on stdout (flushed); a closed stdout (`hfm ... | head
/// -1`) is success, as for the JSON.
pub fn print_stdout(text: &str) -> Result<()> {
    write_stdout(text, "")
}

/// `text` on stdout, flushed; a closed stdout is success. `what` names the
/// text in the error.
fn write_stdout(text: &str, what: &str) -> Result<()> {
    let mut stdout = io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Err(e) if e.kind() != io::ErrorKind::BrokenPipe => {
            let what = if what.is_empty() {
                String::new()
            } else {
                format!(" {what}")
            };
            Err(e).with_context(|| format!("cannot write{what} to stdout"))
        }
        _ => Ok(()),
    }
}

/// Text for people on stderr; a closed stderr is ignored.
pub fn eprint(text: &str) {
    let _ = io::stderr().write_all(text.as_bytes());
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

pub use hfm_core::text::short;

/// The version of the tool, for the JSON documents.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
