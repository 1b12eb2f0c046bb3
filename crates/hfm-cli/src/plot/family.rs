//! `hfm plot paths` (Fig. 3) and `hfm plot polar` (Figs. 6/7): a family of
//! constant-torque paths, read from `hfm sweep -o` or traced.

use super::args::{FamilyArgs, PolarArgs, TorqueArgs};
use super::{opts, shown, Ctx, Figure};
use crate::args::List;
use crate::common;
use crate::exit::usage;
use anyhow::{Context, Result};
use hfm_core::analysis::{crossings, non_intersecting_window, sweep_spec, CyclePath};
use hfm_core::text::short;
use hfm_io::tables::sweep::read_sweep;
use hfm_plot::{render, PathsView, PolarSeries, PolarView};
use hfm_study::figures as fig;
use hfm_study::paper::{PaperSpec, PAPER};

/// The torques of the flags, else the sweep spec's default range.
fn torques_of(t: &TorqueArgs) -> Result<Vec<f64>> {
    if let Some(List(v)) = &t.torques {
        return Ok(v.clone());
    }
    let (lo, hi) = match &t.torque_range {
        Some(r) => common::pair(r, "--torque-range", "LO,HI")?,
        None => sweep_spec::DEFAULT_TORQUE_RANGE,
    };
    let n = t.count.unwrap_or(sweep_spec::DEFAULT_COUNT);
    if n < 1 {
        return Err(usage("--count 0: needs at least one torque"));
    }
    Ok(hfm_study::linspace(lo, hi, n))
}

/// The family, its non-intersecting window (rad) and the caption's source.
fn family(a: &FamilyArgs, ctx: &Ctx) -> Result<(Vec<CyclePath>, f64, String)> {
    let (paths, window, source) = match &a.input {
        Some(f) => {
            let members = read_sweep(f).context("--input")?;
            let noise = sweep_spec::CROSSING_NOISE * ctx.study.radius;
            let window = non_intersecting_window(&crossings(&members, noise));
            let paths: Vec<CyclePath> = members.into_iter().map(|m| m.path).collect();
            (paths, window, format!("from {}", shown(f)))
        }
        None => {
            let torques = torques_of(&a.torques)?;
            let (p, w) =
                fig::family(&ctx.study, &ctx.start, &torques).map_err(common::study_error)?;
            let source = format!(
                "{}; start {} deg, at rest",
                ctx.caption(),
                short(ctx.start_deg)
            );
            (p, w, source)
        }
    };
    if paths.is_empty() {
        return Err(usage("no paths to draw"));
    }
    let caption = format!(
        "{source}; non-intersecting up to {:.0} deg",
        window.to_degrees()
    );
    Ok((paths, window, caption))
}

/// Fig. 3.
pub fn paths(a: &FamilyArgs) -> Result<()> {
    let ctx = Ctx::new(&a.model, Some(&a.start))?;
    let out = Figure::open(&a.out, false)?;
    let (paths, _, caption) = family(a, &ctx)?;
    let view = PathsView {
        paths: &paths,
        radius: ctx.study.radius,
    };
    let format = out.format().expect("a still figure");
    let bytes = render(&view, format, &ctx.opts(&a.out, caption))?;
    out.write(&bytes, &format!(" ({} paths)", paths.len()))
}

/// Figs. 6/7.
pub fn polar(a: &PolarArgs) -> Result<()> {
    let f = &a.family;
    let ctx = Ctx::new(&f.model, Some(&f.start))?;
    let runs = a.runs.unwrap_or(PaperSpec::default().runs);
    let bands = runs > 0 && f.input.is_none();
    if bands && runs < 2 {
        return Err(usage("--runs 1: needs 0 (no bands) or at least 2 runs"));
    }
    let out = Figure::open(&f.out, false)?;
    let (paths, window, caption) = family(f, &ctx)?;
    let series: Vec<PolarSeries> = if bands {
        let seed = a.seed.unwrap_or(PAPER.mc_seed);
        paths
            .iter()
            .map(|p| {
                let b = fig::bands(&ctx.study, &ctx.start, p.torque, None, runs, seed)
                    .map_err(common::study_error)?;
                Ok(PolarSeries::from_bands(
                    format!("{} N m", short(p.torque)),
                    Some(p.torque),
                    &b,
                ))
            })
            .collect::<Result<_>>()?
    } else {
        paths.iter().map(PolarSeries::from_path).collect()
    };
    let caption = if bands {
        format!("{caption}; open loop, {runs} runs per torque, 5 % parameter error, 2 % noise")
    } else {
        caption
    };
    let view = PolarView {
        series: &series,
        radius: ctx.study.radius,
        window_end: Some(window),
    };
    let format = out.format().expect("a still figure");
    let bytes = render(&view, format, &opts(&f.out, caption))?;
    out.write(&bytes, &format!(" ({} series)", series.len()))
}
