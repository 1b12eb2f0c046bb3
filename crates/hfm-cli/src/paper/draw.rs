//! The figures of `hfm paper`, drawn from the study's data with hfm-plot.

use crate::render;
use anyhow::{Context, Result};
use hfm_core::control::Gains;
use hfm_plot::{control_figure, fit_caption, fit_figure, paths_figure, polar_figure};
use hfm_plot::{ControlView, FitSeries, Options, PolarSeries};
use hfm_study::figures::{FIT_GUESS, FIT_TORQUES};
use hfm_study::paper::{PaperRun, PaperSpec, Progress, PAPER};
use hfm_study::Study;
use std::path::Path;

/// The most figures [`draw`] writes (PNG + SVG pairs and the GIF).
pub const MAX_FIGURES: u64 = 9;

/// Figures (PNG + SVG pairs and the GIF) that [`draw`] writes for `run`.
pub fn count(run: &PaperRun) -> u64 {
    7 + run.targets.iter().filter(|t| t.reached.is_some()).count() as u64
}

/// Where the figures go: the directory, the files written so far, the progress.
struct Out<'a> {
    dir: &'a Path,
    files: Vec<String>,
    progress: &'a mut dyn Progress,
}

impl Out<'_> {
    /// Draw a figure as `name.png` and `name.svg`.
    fn both(&mut self, name: &str, f: impl Fn(&Path) -> Result<()>) -> Result<()> {
        self.progress.start(&format!("drawing {name}"));
        for ext in ["png", "svg"] {
            let file = format!("{name}.{ext}");
            f(&self.dir.join(&file)).with_context(|| format!("drawing {file}"))?;
            self.files.push(file);
        }
        self.progress.finish(&format!("drew {name}"));
        Ok(())
    }
}

/// Draw every figure of `run` into `dir`; the names of the files written.
pub fn draw(
    study: &Study,
    run: &PaperRun,
    spec: &PaperSpec,
    dir: &Path,
    progress: &mut dyn Progress,
) -> Result<Vec<String>> {
    let p = PAPER;
    let mut out = Out {
        dir,
        files: Vec::new(),
        progress,
    };
    let cap = render::caption(study);
    let window = run.fig3.window;
    let o = Options::with_caption(format!(
        "{cap}; start: all links at 0 deg, at rest; non-intersecting up to {:.0} deg",
        window.to_degrees()
    ));
    out.both("fig3_paths", |f| {
        Ok(paths_figure(f, &run.fig3.paths, study.radius, &o)?)
    })?;

    let cov = &run.coverage;
    let o = Options::with_caption(format!(
        "{cap}; torque range [{}, {}] N m ({}, {} paths traced), grid {}",
        p.coverage_range.0,
        p.coverage_range.1,
        cov.method,
        cov.torques.len(),
        spec.grid
    ));
    out.both("fig4_workspace", |f| {
        render::write(
            f,
            &render::workspace(study, cov, render::format_of(f)?, &o)?,
        )
    })?;

    let series: Vec<PolarSeries> = run
        .open_bands
        .iter()
        .map(|(tau, b)| PolarSeries::from_bands(format!("{tau} N m"), Some(*tau), b))
        .collect();
    let o = Options::with_caption(format!(
        "{cap}; open loop, {} runs per torque, 5 % parameter error, 2 % torque and measurement \
         noise, 250 Hz, seed {}",
        spec.runs, p.mc_seed
    ));
    out.both("fig6_polar_bands", |f| {
        Ok(polar_figure(f, &series, study.radius, Some(window), &o)?)
    })?;

    let polar: Vec<PolarSeries> = run
        .both_directions
        .iter()
        .map(PolarSeries::from_path)
        .collect();
    let o = Options::with_caption(format!(
        "{cap}; nominal model, start 0 deg; torques of both signs (the curves of +tau and -tau \
         coincide)"
    ));
    out.both("fig7_polar_paths", |f| {
        Ok(polar_figure(f, &polar, study.radius, Some(window), &o)?)
    })?;

    let c = &run.control;
    let view = ControlView {
        closed: &c.closed_record,
        open: Some(&c.open_record),
        desired: &c.desired,
        target: None,
        radius: study.radius,
        details: true,
    };
    let (g, (tau0, tau_d)) = (Gains::DEFAULT, p.control);
    let o = Options::with_caption(format!(
        "{cap}; feed-forward {tau0} N m, desired path of {tau_d} N m; radial PID Kp {} Ki {} \
         Kd {}, 250 Hz, 5 % parameter error, 2 % noise, seed {}",
        g.kp, g.ki, g.kd, p.control_seed
    ));
    out.both("fig8_control", |f| Ok(control_figure(f, &view, &o)?))?;

    for t in &run.targets {
        if let Some(r) = &t.reached {
            let o = Options::with_caption(render::snapshots_caption(study, r.target, &r.solution));
            out.both(t.name, |f| {
                let bytes =
                    render::snapshots(study, r.target, &r.motion, render::format_of(f)?, &o)?;
                render::write(f, &bytes)
            })?;
        }
    }

    out.progress.start("drawing animation.gif");
    let gif = render::animation(study, p.animation.0, &run.animation, None)?;
    render::write(&dir.join("animation.gif"), &gif)?;
    out.files.push("animation.gif".into());
    out.progress.finish("drew animation.gif");

    let labels: Vec<String> = FIT_TORQUES.iter().map(|t| format!("{t} N m")).collect();
    let series = FitSeries::of_fit(&run.recordings, &run.fit, &labels);
    let o = Options::with_caption(format!(
        "synthetic recordings of {cap}, fitted from b = {}: {}",
        FIT_GUESS,
        fit_caption(&run.fit)
    ));
    out.both("fig_fit", |f| Ok(fit_figure(f, &series, &o)?))?;
    Ok(out.files)
}
