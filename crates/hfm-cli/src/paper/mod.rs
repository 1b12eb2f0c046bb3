//! `hfm paper`: the whole reproduction of the paper on the embedded defaults:
//! every figure (PNG and SVG), an animation and `report.md` with the paper's
//! claims beside the values of this run. The computation is the study
//! layer's ([`hfm_study::paper::reproduce`]); this module draws and writes.

mod draw;
mod report;

use crate::args::{ChainArgs, SolverArgs};
use crate::common::{self, ModelJson};
use crate::render;
use anyhow::{Context, Result};
use clap::Args;
use hfm_study::future::{future_work, FutureWork, FUTURE_STEPS};
use hfm_study::paper::{reproduce, Claim, PaperSpec};
use hfm_study::Study;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Run the whole reproduction of the paper and write every figure, an
/// animation and report.md into one directory.
///
/// Figures (PNG and SVG): fig3_paths (constant-torque paths, 0.02..0.09 N m),
/// fig4_workspace (coverage of 1, 2 and 4 start configurations, torques in
/// [-0.3, 0.3] N m), fig6_polar_bands (open-loop Monte-Carlo bands),
/// fig7_polar_paths (both rotation directions in r-phi), fig8_control
/// (closed loop 0.04 -> 0.06 N m), fig10_snapshots_outer and
/// fig11_snapshots_inner (targets reached with the reach solver), fig_fit
/// (identification on synthetic recordings); animation.gif; report.md (the
/// paper's claims beside this run's values, the parameters, the figures).
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The chain and solver flags (and a scenario file's [chain] and \
    [solver]) apply to every computation; the starts are all links at one angle, at rest. \
    Files are drawn into DIR/.tmp-<pid> and moved into DIR when complete; DIR is created if \
    missing and reused if it exists.\n\
    Examples: hfm paper; hfm paper --out /tmp/paper --json; hfm paper --damping 1.1e-4.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input."
)]
pub struct PaperArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    /// Output directory
    #[arg(
        long,
        value_name = "DIR",
        default_value = "paper-out",
        help_heading = "Output"
    )]
    pub out: PathBuf,

    /// Monte-Carlo runs per study (the paper: 50)
    #[arg(long, value_name = "N", default_value_t = 50, help_heading = "Run")]
    pub runs: usize,

    /// Seeds of the closed-loop convergence statistics (0..N)
    #[arg(long, value_name = "N", default_value_t = 20, help_heading = "Run")]
    pub seeds: u64,

    /// Raster cells across the diameter for the coverage
    #[arg(long, value_name = "N", default_value_t = 400, help_heading = "Run")]
    pub grid: usize,

    /// Print a summary (claims, files, wall time) as one JSON document on stdout
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    /// Also try the paper's future work with a peg (a "Future work, tried" section: the
    /// workspace with it, a target of the free chain's core reached round it, the spread
    /// about a pivot; about 4 more minutes on 2 threads)
    #[arg(long, help_heading = "Run")]
    pub future_work: bool,

    #[command(flatten)]
    pub solver: SolverArgs,
}

/// The parameters: the chain and solver as a scenario file spells them,
/// then the study's.
#[derive(Debug, Clone, Serialize)]
pub struct Parameters {
    #[serde(flatten)]
    model: ModelJson,
    #[serde(flatten)]
    study: hfm_study::paper::Parameters,
}

/// The JSON summary of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    version: &'static str,
    command: &'static str,
    out: String,
    claims: Vec<Claim>,
    /// With --future-work: the three results.
    #[serde(skip_serializing_if = "Option::is_none")]
    future_work: Option<FutureWork>,
    parameters: Parameters,
    files: Vec<String>,
    warnings: Vec<String>,
    wall_time: f64,
}

/// Steps on stderr: a bar on a terminal, else one line per step.
struct Progress {
    bar: Option<ProgressBar>,
    clock: Instant,
    done: u64,
    total: u64,
}

impl Progress {
    fn new(total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let pb = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template("paper [{bar:24}] {pos}/{len} {msg}") {
                pb.set_style(style.progress_chars("=> "));
            }
            pb
        });
        Self {
            bar,
            clock: Instant::now(),
            done: 0,
            total,
        }
    }

    fn set_total(&mut self, total: u64) {
        self.total = total;
        if let Some(b) = &self.bar {
            b.set_length(total);
        }
    }

    fn clear(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl hfm_study::paper::Progress for Progress {
    fn start(&mut self, what: &str) {
        if let Some(b) = &self.bar {
            b.set_message(what.to_owned());
        }
    }

    fn finish(&mut self, what: &str) {
        self.done += 1;
        let t = self.clock.elapsed().as_secs_f64();
        match &self.bar {
            Some(b) => {
                b.println(format!("{what} ({t:.1} s)"));
                b.inc(1);
            }
            None => common::eprint(&format!(
                "paper [{}/{}] {what} ({t:.1} s)\n",
                self.done, self.total
            )),
        }
    }
}

/// Run the subcommand.
pub fn run(a: &PaperArgs) -> Result<()> {
    let setup = common::setup(&a.chain, &a.solver)?;
    let spec = PaperSpec {
        runs: a.runs,
        seeds: a.seeds,
        grid: a.grid,
    };
    spec.validate().map_err(common::study_error)?;
    let study = Study::new(setup.chain.clone(), setup.scenario.solver);
    let clock = Instant::now();
    let staging = common::out_folder(&a.out)?;
    let tmp = staging.path();
    let result = produce(a, &spec, &setup, &study, tmp, clock);
    let result = result.and_then(|(summary, files)| {
        for f in &files {
            std::fs::rename(tmp.join(f), a.out.join(f))
                .with_context(|| format!("cannot move {f} into {}", a.out.display()))?;
        }
        Ok(summary)
    });
    drop(staging);
    let summary = result?;
    if a.json {
        common::print_json(&summary)
    } else {
        common::eprint(&format!(
            "wrote {} files into {} in {:.1} s (see report.md)\n",
            summary.files.len(),
            a.out.display(),
            summary.wall_time
        ));
        Ok(())
    }
}

/// The reproduction's figures drawn into `dir`, and the file names.
fn produce(
    a: &PaperArgs,
    spec: &PaperSpec,
    setup: &common::Setup,
    study: &Study,
    dir: &Path,
    clock: Instant,
) -> Result<(Summary, Vec<String>)> {
    let mut progress = Progress::new(hfm_study::paper::STEPS + draw::MAX_FIGURES);
    let run = reproduce(study, spec, &mut progress).map_err(common::study_error);
    let files = run.and_then(|run| {
        progress.set_total(hfm_study::paper::STEPS + draw::count(&run));
        let files = draw::draw(study, &run, spec, dir, &mut progress)?;
        Ok((run, files))
    });
    let future = match files {
        Ok(_) if a.future_work => {
            progress.set_total(progress.total + FUTURE_STEPS);
            Some(future_work(study, spec.runs, &mut progress).map_err(common::study_error))
        }
        _ => None,
    }
    .transpose();
    progress.clear();
    let (run, files) = files?;
    let future = future?;
    let wall = clock.elapsed().as_secs_f64();
    let mut listed = files.clone();
    listed.push("report.md".into());
    let summary = Summary {
        version: common::VERSION,
        command: "paper",
        out: a.out.display().to_string(),
        claims: run.claims,
        future_work: future,
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            study: run.parameters,
        },
        files: listed.clone(),
        warnings: run.warnings,
        wall_time: wall,
    };
    let md = report::report_md(
        &summary,
        &render::caption(study),
        &run.target_lines,
        &run.fit_line,
    );
    std::fs::write(dir.join("report.md"), md).context("cannot write report.md")?;
    for w in &summary.warnings {
        common::eprint(&format!("warning: {w}\n"));
    }
    Ok((summary, listed))
}
