//! `hfm plot KIND`: draw one figure, from the files of the other
//! subcommands or by running what it needs. Each kind is flags -> spec ->
//! one library call (hfm-study) -> render (hfm-plot, in memory) -> the file,
//! written through hfm-io's atomic output, which is opened before any
//! computation so that an unusable path fails at once (exit 2).

mod args;
mod control;
mod elastic;
mod extensible;
mod family;
mod figures;
mod plan;

pub use args::PlotArgs;

use crate::common;
use crate::exit::{usage, Infeasible};
use anyhow::Result;
use args::{Kind, ModelArgs, OutArgs, StartArg};
use hfm_core::text::short;
use hfm_core::State;
use hfm_io::{Output, OutputTarget};
use hfm_plot::{Format, Options};
use hfm_study::figures as fig;
use hfm_study::Study;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Run the subcommand.
pub fn run(a: &PlotArgs) -> Result<()> {
    match &a.kind {
        Kind::Paths(k) => family::paths(k),
        Kind::Polar(k) => family::polar(k),
        Kind::Workspace(k) => figures::workspace(k),
        Kind::Control(k) => control::run(k),
        Kind::Snapshots(k) => figures::snapshots(k),
        Kind::Animation(k) => figures::animation(k),
        Kind::Fit(k) => figures::fit(k),
        Kind::Pivot(k) => figures::pivot(k),
        Kind::Elastic(k) => elastic::run(k),
        Kind::Extensible(k) => extensible::run(k),
        Kind::Plan(k) => plan::run(k),
    }
}

/// The figure's file: its format, and the temporary file beside it that
/// becomes it when complete.
pub(super) struct Figure {
    path: PathBuf,
    format: Option<Format>,
    out: Output,
}

impl Figure {
    /// Check `--output` (extension, not a directory, its folder writable) by
    /// opening the temporary file beside it; `gif` for the animation.
    pub(super) fn open(o: &OutArgs, gif: bool) -> Result<Self> {
        let path = o.output.clone();
        // A folder first: `-o figs` is a missing file name, not a format.
        if path.is_dir() {
            return Err(usage(format!(
                "--output {}: is a directory, needs a file name",
                path.display()
            )));
        }
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let format = match (gif, ext.as_str()) {
            (true, "gif") => None,
            (false, "png") => Some(Format::Png),
            (false, "svg") => Some(Format::Svg),
            _ => {
                let expected = if gif { ".gif" } else { ".png or .svg" };
                return Err(usage(format!(
                    "--output {}: unsupported extension {ext:?} (expected {expected})",
                    path.display()
                )));
            }
        };
        let out = OutputTarget::File(path.clone())
            .open()
            .map_err(|e| usage(format!("--output {}: {}", path.display(), io_cause(&e))))?;
        Ok(Self { path, format, out })
    }

    /// The still format (`None`: the GIF).
    pub(super) fn format(&self) -> Option<Format> {
        self.format
    }

    /// Write the figure's bytes, move it into place, and tell the user.
    pub(super) fn write(mut self, bytes: &[u8], note: &str) -> Result<()> {
        self.out
            .write_all(bytes)
            .map_err(|source| hfm_io::Error::Write {
                target: self.path.display().to_string(),
                action: "write",
                source,
            })?;
        self.out.commit()?;
        common::eprint(&format!("wrote {}{note}\n", self.path.display()));
        Ok(())
    }
}

/// The innermost cause of an hfm-io error (the OS's reason).
fn io_cause(e: &hfm_io::Error) -> String {
    let mut cause: &dyn std::error::Error = e;
    while let Some(next) = cause.source() {
        cause = next;
    }
    cause.to_string()
}

/// The chain, the solver and the start of a kind's flags.
pub(super) struct Ctx {
    pub study: Study,
    pub start: State,
    pub start_deg: f64,
    /// The pegs `(x, y, R)`, m, of the flags and the scenario file (the chain's).
    pub pegs: Vec<[f64; 3]>,
}

impl Ctx {
    pub(super) fn new(m: &ModelArgs, s: Option<&StartArg>) -> Result<Self> {
        let setup = common::setup_among(&m.chain, &m.solver, &m.obstacles)?;
        let study = Study::new(setup.chain.clone(), setup.scenario.solver);
        let pegs = crate::render::pegs_of(&setup.chain);
        let start_deg = s.and_then(|s| s.start).unwrap_or(0.0);
        if !start_deg.is_finite() {
            return Err(usage(format!(
                "--start {}: must be a finite angle (deg)",
                short(start_deg)
            )));
        }
        let start = study.start(start_deg);
        Ok(Self {
            study,
            start,
            start_deg,
            pegs,
        })
    }

    /// The drawing options of a kind's flags, with the pegs.
    pub(super) fn opts(&self, o: &OutArgs, caption: String) -> Options {
        Options {
            pegs: self.pegs.clone(),
            ..opts(o, caption)
        }
    }

    /// The caption of the chain.
    pub(super) fn caption(&self) -> String {
        crate::render::caption(&self.study)
    }

    /// The reach solver's solution for `target`; exit 3 if no torque reaches it.
    pub(super) fn reached(&self, target: [f64; 2]) -> Result<hfm_core::analysis::Solution> {
        fig::reach_target(&self.study, &self.start, target)
            .map_err(common::study_error)?
            .ok_or_else(|| {
                Infeasible(format!(
                    "target ({}, {}) m is not reachable from the start",
                    short(target[0]),
                    short(target[1])
                ))
                .into()
            })
    }
}

/// The drawing options of a kind's flags.
pub(super) fn opts(o: &OutArgs, caption: String) -> Options {
    Options {
        caption: Some(caption),
        title: o.title.clone(),
        mirror: o.mirror,
        ..Options::default()
    }
}

/// The coverage's torque range and grid from `--torque-range` and `--grid`
/// over the coverage spec's defaults (`grid` replaced by `default_grid`),
/// validated by the spec: `(lo, hi, grid)`.
pub(super) fn coverage_flags(
    torque_range: Option<&crate::args::List>,
    grid: Option<usize>,
    default_grid: Option<usize>,
) -> Result<(f64, f64, usize)> {
    use hfm_core::analysis::{CoverageSpec, TorqueSpec};
    let mut spec = CoverageSpec::default();
    if let Some(g) = default_grid {
        spec.grid = g;
    }
    if let Some(r) = torque_range {
        let (lo, hi) = common::pair(r, "--torque-range", "LO,HI")?;
        spec.torques = TorqueSpec::Range { lo, hi };
    }
    if let Some(g) = grid {
        spec.grid = g;
    }
    spec.validate().map_err(common::option_error)?;
    match spec.torques {
        TorqueSpec::Range { lo, hi } => Ok((lo, hi, spec.grid)),
        TorqueSpec::List(_) => unreachable!("a range"),
    }
}

/// A `--target X,Y` flag: two finite numbers, m.
pub(super) fn target_of(v: &crate::args::List) -> Result<[f64; 2]> {
    let (x, y) = common::pair(v, "--target", "X,Y")?;
    if !(x.is_finite() && y.is_finite()) {
        return Err(usage(format!(
            "--target {}: must be finite (m)",
            crate::args::list(&v.0)
        )));
    }
    Ok([x, y])
}

/// A torque flag: non-zero and finite, N m.
pub(super) fn torque_flag(flag: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v != 0.0 {
        Ok(v)
    } else {
        Err(usage(format!(
            "{flag} {}: must be non-zero and finite (N m)",
            short(v)
        )))
    }
}

/// `--input`'s file as the captions name it.
pub(super) fn shown(p: &Path) -> String {
    p.display().to_string()
}
