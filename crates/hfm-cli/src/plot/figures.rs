//! `hfm plot workspace` (Fig. 4), `snapshots` (Figs. 10/11), `animation`
//! (the GIF) and `fit` (the identification).

use super::args::{AnimationArgs, FitArgs, PivotPlotArgs, SnapshotsArgs, WorkspaceArgs};
use super::{opts, shown, target_of, torque_flag, Ctx, Figure};
use crate::common;
use crate::exit::usage;
use crate::render;
use anyhow::{Context, Result};
use hfm_core::text::short;
use hfm_io::tables::overlay::read_overlay;
use hfm_io::tables::pivot_search::read_pivot_search;
use hfm_io::tables::raster::read_raster;
use hfm_plot::{
    fit_caption, FitSeries, FitView, PegSpread, PivotView, WorkspacePanel, WorkspaceView,
};
use hfm_study::figures as fig;
use hfm_study::paper::PAPER;

/// Fig. 4.
pub fn workspace(a: &WorkspaceArgs) -> Result<()> {
    let ctx = Ctx::new(&a.model, None)?;
    if !a.input.is_empty() {
        let out = Figure::open(&a.out, false)?;
        let rasters = (a.input.iter())
            .map(|f| read_raster(f).with_context(|| format!("--input {}", shown(f))))
            .collect::<Result<Vec<_>>>()?;
        let pegs = ctx.pegs.clone();
        let panels: Vec<WorkspacePanel> = (rasters.iter().zip(&a.input).enumerate())
            .map(|(k, (raster, f))| WorkspacePanel {
                raster,
                label: shown(f),
                starts: vec![],
                pegs: if k + 1 == rasters.len() {
                    pegs.clone()
                } else {
                    vec![]
                },
            })
            .collect();
        let names: Vec<String> = a.input.iter().map(|f| shown(f)).collect();
        let caption = format!(
            "rasters of {} ({} cells across)",
            names.join(", "),
            rasters[0].size
        );
        let bytes = hfm_plot::render(
            &WorkspaceView { panels: &panels },
            out.format().expect("a still figure"),
            &opts(&a.out, caption),
        )?;
        let each: Vec<String> = rasters.iter().map(|r| pct(r.coverage())).collect();
        let note = format!(" (coverage {} %)", each.join(", "));
        return out.write(&bytes, &note);
    }
    // The coverage spec's defaults and its validation.
    let (lo, hi, grid) = super::coverage_flags(a.torque_range.as_ref(), a.grid, None)?;
    let out = Figure::open(&a.out, false)?;
    let cov = fig::coverage4(&ctx.study, lo, hi, grid).map_err(common::study_error)?;
    let caption = format!(
        "{}; torque range [{}, {}] N m ({}, {} paths traced), grid {grid}",
        ctx.caption(),
        short(lo),
        short(hi),
        cov.method,
        cov.torques.len()
    );
    let format = out.format().expect("a still figure");
    let bytes = render::workspace(&ctx.study, &cov, format, &opts(&a.out, caption))?;
    out.write(&bytes, &format!(" (coverage {} %)", pct(cov.coverage)))
}

/// A fraction as a percentage with one decimal.
fn pct(f: f64) -> String {
    format!("{:.1}", 100.0 * f)
}

/// Figs. 10/11.
pub fn snapshots(a: &SnapshotsArgs) -> Result<()> {
    let ctx = Ctx::new(&a.model, Some(&a.start))?;
    let target = target_of(&a.target)?;
    let out = Figure::open(&a.out, false)?;
    let sol = ctx.reached(target)?;
    let o = ctx.opts(&a.out, render::snapshots_caption(&ctx.study, target, &sol));
    let motion = fig::snapshots(&ctx.study, &ctx.start, &sol).map_err(common::study_error)?;
    let format = out.format().expect("a still figure");
    let bytes = render::snapshots(&ctx.study, target, &motion, format, &o)?;
    out.write(&bytes, &format!(" (torque {} N m)", short(sol.torque)))
}

/// The GIF.
pub fn animation(a: &AnimationArgs) -> Result<()> {
    let ctx = Ctx::new(&a.model, Some(&a.start))?;
    let tau = torque_flag("--torque", a.torque.unwrap_or(PAPER.animation.0))?;
    let frames = a.frames.unwrap_or(PAPER.animation.1);
    if !(2..=2000).contains(&frames) {
        return Err(usage(format!("--frames {frames}: must lie in 2..=2000")));
    }
    let out = Figure::open(&a.out, true)?;
    if let Some(dir) = &a.frames_dir {
        // Before computing: a folder that can be made (issue 14: a regular
        // file here failed only after the run, exit 1).
        if dir.exists() && !dir.is_dir() {
            return Err(usage(format!(
                "--frames-dir {}: exists and is not a directory",
                dir.display()
            )));
        }
        std::fs::create_dir_all(dir).map_err(|e| {
            usage(format!(
                "--frames-dir {}: cannot create the folder: {e}",
                dir.display()
            ))
        })?;
    }
    let motion =
        fig::animation(&ctx.study, &ctx.start, tau, frames).map_err(common::study_error)?;
    let gif = render::animation(&ctx.study, tau, &motion, a.frames_dir.as_deref())?;
    out.write(&gif, &format!(" ({frames} frames)"))
}

/// The identification fit.
pub fn fit(a: &FitArgs) -> Result<()> {
    let ctx = Ctx::new(&a.model, Some(&a.start))?;
    let out = Figure::open(&a.out, false)?;
    let format = out.format().expect("a still figure");
    if let Some(f) = &a.input {
        let recs = read_overlay(f).context("--input")?;
        let labels: Vec<String> = recs
            .iter()
            .map(|r| format!("recording {}", r.label))
            .collect();
        let series: Vec<FitSeries> = recs
            .iter()
            .zip(&labels)
            .map(|(r, label)| FitSeries {
                label,
                t: &r.t,
                recorded: &r.measured,
                fitted: &r.fitted,
            })
            .collect();
        let caption = format!("overlay of {}", shown(f));
        let view = FitView { series: &series };
        let bytes = hfm_plot::render(&view, format, &opts(&a.out, caption))?;
        return out.write(&bytes, &format!(" ({} recordings)", recs.len()));
    }
    let seed = a.seed.unwrap_or(PAPER.fit_seed);
    let (recs, fit) =
        fig::synthetic_fit(&ctx.study, &ctx.start, seed).map_err(common::study_error)?;
    let labels: Vec<String> = fig::FIT_TORQUES
        .iter()
        .map(|t| format!("{} N m", short(*t)))
        .collect();
    let series = FitSeries::of_fit(&recs, &fit, &labels);
    let caption = format!(
        "synthetic recordings, fitted from b = {}: {}",
        short(fig::FIT_GUESS),
        fit_caption(&fit)
    );
    let bytes = hfm_plot::render(&FitView { series: &series }, format, &opts(&a.out, caption))?;
    out.write(&bytes, "")
}

/// The spread about a pivot against the peg's position.
pub fn pivot(a: &PivotPlotArgs) -> Result<()> {
    let ctx = Ctx::new(&a.model, None)?;
    let target = target_of(&a.target)?;
    let out = Figure::open(&a.out, false)?;
    let rows =
        read_pivot_search(&a.input).with_context(|| format!("--input {}", shown(&a.input)))?;
    let trials: Vec<PegSpread> = (rows.iter())
        .map(|r| PegSpread {
            peg: r.peg,
            ratio: r.spread_ratio,
        })
        .collect();
    let view = PivotView {
        radius: ctx.study.radius,
        target,
        start: hfm_plot::start_tcp(&ctx.study.chain, &ctx.start),
        trials: &trials,
    };
    let caption = format!("{}; positions of {}", ctx.caption(), shown(&a.input));
    let bytes = hfm_plot::render(
        &view,
        out.format().expect("a still figure"),
        &opts(&a.out, caption),
    )?;
    let pivoting = trials.iter().filter(|t| t.ratio.is_some()).count();
    out.write(
        &bytes,
        &format!(" ({pivoting} of {} positions pivot)", trials.len()),
    )
}
