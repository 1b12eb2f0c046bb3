//! `hfm plot KIND`: draw one figure, from the files of the other
//! subcommands or by running what it needs.

use crate::args::{list, parse_list, ChainArgs, List, SolverArgs};
use crate::common;
use crate::exit::{usage, Infeasible};
use crate::render;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::analysis::{crossings, non_intersecting_window, CyclePath};
use hfm_io::tables::control_log::read_control_log;
use hfm_io::tables::overlay::read_overlay;
use hfm_io::tables::raster::read_raster;
use hfm_io::tables::sweep::read_sweep;
use hfm_plot::{
    control_figure, fit_caption, fit_figure, paths_figure, polar_figure, workspace_figure,
    ControlView, FitSeries, Options, PolarSeries, WorkspacePanel,
};
use hfm_study::figures as fig;
use hfm_study::Study;
use std::path::{Path, PathBuf};

/// The figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Kind {
    /// Fig. 3: constant-torque TCP paths (--input: `hfm sweep` CSV)
    Paths,
    /// Fig. 4: coverage of the ideal workspace (--input: `hfm workspace --raster` CSV)
    Workspace,
    /// Figs. 6/7: r-phi paths with Monte-Carlo bands (--input: `hfm sweep` CSV)
    Polar,
    /// Fig. 8: closed vs open loop and the desired path (--input: `hfm control -o` CSV
    /// or an `hfm rig run` log)
    Control,
    /// Figs. 10/11: chain snapshots reaching --target
    Snapshots,
    /// GIF of the chain over one first cycle (--output FILE.gif)
    Animation,
    /// Identification: recorded vs fitted TCP (--input: `hfm identify` overlay CSV)
    Fit,
}

/// Draw one figure of the paper, from a file of another subcommand
/// (--input) or by running what it needs with the shared flags.
///
/// With --input: paths and polar read `hfm sweep -o` (torque,start,t,x,y,r,phi),
/// workspace reads `hfm workspace --raster` (i,j,x,y,covered), fit reads `hfm
/// identify`'s overlay (recording,t,x_measured,y_measured,x_fitted,y_fitted,residual),
/// control reads `hfm control -o` (t,x,y,phi,tau) or an `hfm rig run` log
/// (t,x,y,phi,tau_cmd) against the desired path of --desired-torque (default:
/// --torque, the reach solver's torque for --target, or the first row's torque).
/// Without it: paths traces --torques (or --torque-range/--count) from --start;
/// workspace computes the coverage of Fig. 4 (starts {0}, {0,180},
/// {0,90,180,270}, --torque-range, --grid); polar runs --runs Monte-Carlo runs
/// per torque (0: nominal paths only); control runs the closed and the open loop
/// (--torque -> --desired-torque, or the reach solver's torque for --target);
/// snapshots reaches --target; animation draws one first cycle at --torque;
/// fit identifies the damping from two synthetic recordings.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The format follows the extension of --output: .png or .svg \
    (animation: .gif). The file is written beside its target and moved into place.\n\
    Examples: hfm plot paths --torques 0.02,0.05,0.09 -o paths.svg; hfm sweep -o family.csv \
    && hfm plot paths --input family.csv -o paths.png; hfm plot snapshots --target 0.1,0 -o \
    snap.png; hfm plot animation -o chain.gif; hfm plot control --input run.csv --target \
    0.12,0 -o rig.png (a rig run).\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 infeasible (unreachable target)."
)]
pub struct PlotArgs {
    /// The figure
    #[arg(value_enum)]
    pub kind: Kind,

    /// Output image: .png or .svg (animation: .gif)
    #[arg(long, short, value_name = "FILE", help_heading = "Output")]
    pub output: PathBuf,

    /// Read the data from this file of another subcommand instead of computing it
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Input")]
    pub input: Option<PathBuf>,

    #[command(flatten)]
    pub chain: ChainArgs,

    /// Explicit torques, N m, comma-separated (paths, polar)
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["torque_range", "count"], help_heading = "Figure")]
    pub torques: Option<List>,

    /// Torque range, N m [default: paths 0.02,0.09; workspace -0.3,0.3]
    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Figure")]
    pub torque_range: Option<List>,

    /// Torques in --torque-range (paths) [default: 8]
    #[arg(long, value_name = "K", help_heading = "Figure")]
    pub count: Option<usize>,

    /// Start configuration: all links at this angle, DEGREES, at rest [default: 0]
    #[arg(
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        help_heading = "Figure"
    )]
    pub start: Option<f64>,

    /// Raster cells across the diameter (workspace) [default: 400]
    #[arg(long, value_name = "N", help_heading = "Figure")]
    pub grid: Option<usize>,

    /// Constant or feed-forward torque, N m [default: control 0.04, animation 0.05]
    #[arg(
        long,
        value_name = "T",
        allow_negative_numbers = true,
        help_heading = "Figure"
    )]
    pub torque: Option<f64>,

    /// Torque of the desired path of control, N m [default: 0.06]
    #[arg(
        long,
        value_name = "T",
        allow_negative_numbers = true,
        help_heading = "Figure"
    )]
    pub desired_torque: Option<f64>,

    /// Target X,Y, m (snapshots: required; control: feed-forward from the reach solver)
    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Figure")]
    pub target: Option<List>,

    /// Monte-Carlo runs per torque (polar; 0: nominal paths) [default: 50]
    #[arg(long, value_name = "N", help_heading = "Figure")]
    pub runs: Option<usize>,

    /// Seed of the noise (polar, control, fit) [default: polar 7, control 3, fit 1]
    #[arg(long, value_name = "SEED", help_heading = "Figure")]
    pub seed: Option<u64>,

    /// Frames of the animation [default: 60]
    #[arg(long, value_name = "N", help_heading = "Figure")]
    pub frames: Option<usize>,

    /// animation: also write the frames as numbered PNGs (frame_000.png, ..) into this folder
    #[arg(long, value_name = "DIR", help_heading = "Figure")]
    pub frames_dir: Option<std::path::PathBuf>,

    /// Replace the figure's title
    #[arg(long, value_name = "TEXT", help_heading = "Output")]
    pub title: Option<String>,

    /// Draw mirrored (x -> -x), as the paper's figures (positive torque clockwise)
    #[arg(long, help_heading = "Output")]
    pub mirror: bool,

    #[command(flatten)]
    pub solver: SolverArgs,
}

fn check_output(kind: Kind, out: &Path) -> Result<()> {
    let ext = out
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let ok = match kind {
        Kind::Animation => ext == "gif",
        _ => ext == "png" || ext == "svg",
    };
    if ok {
        return Ok(());
    }
    let expected = if kind == Kind::Animation {
        ".gif"
    } else {
        ".png or .svg"
    };
    Err(usage(format!(
        "--output {}: unsupported extension {:?} (expected {expected})",
        out.display(),
        ext
    )))
}

/// Run the subcommand.
pub fn run(a: &PlotArgs) -> Result<()> {
    check_output(a.kind, &a.output)?;
    if a.input.is_some()
        && !matches!(
            a.kind,
            Kind::Paths | Kind::Polar | Kind::Workspace | Kind::Fit | Kind::Control
        )
    {
        return Err(usage(
            format!(
                "--input is not supported for {:?}: it runs what it needs (drop --input)",
                a.kind
            )
            .to_lowercase(),
        ));
    }
    let setup = common::setup(&a.chain, &a.solver)?;
    let ctx = Study::new(setup.chain.clone(), setup.scenario.solver);
    let deg = a.start.unwrap_or(0.0);
    if !deg.is_finite() {
        return Err(usage(format!(
            "--start {deg}: must be a finite angle (deg)"
        )));
    }
    let start = ctx.start(deg);
    // Draw beside the target, then move into place.
    let name = a
        .output
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("figure");
    let ext = a.output.extension().and_then(|e| e.to_str()).unwrap_or("");
    let tmp = a
        .output
        .with_file_name(format!(".{name}.tmp-{}.{ext}", std::process::id()));
    let pb = common::spinner(&format!("drawing {}", a.output.display()));
    let drawn = draw(a, &ctx, &start, &tmp);
    pb.finish_and_clear();
    match drawn.and_then(|caption| {
        std::fs::rename(&tmp, &a.output)
            .with_context(|| format!("cannot move the figure to {}", a.output.display()))
            .map(|()| caption)
    }) {
        Ok(note) => {
            common::eprint(&format!("wrote {}{note}\n", a.output.display()));
            Ok(())
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

fn opts(a: &PlotArgs, caption: String) -> Options {
    Options {
        caption: Some(caption),
        title: a.title.clone(),
        mirror: a.mirror,
        ..Options::default()
    }
}

fn torques_of(a: &PlotArgs, default: (f64, f64), count: usize) -> Result<Vec<f64>> {
    if let Some(List(v)) = &a.torques {
        return Ok(v.clone());
    }
    let (lo, hi) = match &a.torque_range {
        Some(r) => common::pair(r, "--torque-range", "LO,HI")?,
        None => default,
    };
    let n = a.count.unwrap_or(count);
    if n < 1 {
        return Err(usage("--count 0: needs at least one torque"));
    }
    Ok(hfm_study::linspace(lo, hi, n))
}

/// Draw the figure to `out`; gives a note for the user.
fn draw(a: &PlotArgs, ctx: &Study, start: &State, out: &Path) -> Result<String> {
    let cap = &render::caption(ctx);
    match a.kind {
        Kind::Paths | Kind::Polar => {
            let (paths, window, source) = match &a.input {
                Some(f) => {
                    let members = read_sweep(f).context("--input")?;
                    let window = non_intersecting_window(&crossings(&members, 1e-3 * ctx.radius));
                    let paths: Vec<CyclePath> = members.into_iter().map(|m| m.path).collect();
                    (paths, window, format!("from {}", f.display()))
                }
                None => {
                    let torques = torques_of(a, (0.02, 0.09), 8)?;
                    let (p, w) = fig::family(ctx, start, &torques).map_err(common::study_error)?;
                    (
                        p,
                        w,
                        format!("{cap}; start {} deg, at rest", a.start.unwrap_or(0.0)),
                    )
                }
            };
            if paths.is_empty() {
                return Err(usage("no paths to draw"));
            }
            let caption = format!(
                "{source}; non-intersecting up to {:.0} deg",
                window.to_degrees()
            );
            if a.kind == Kind::Paths {
                paths_figure(out, &paths, ctx.radius, &opts(a, caption))?;
                return Ok(format!(" ({} paths)", paths.len()));
            }
            let runs = a.runs.unwrap_or(50);
            let series: Vec<PolarSeries> = if runs == 0 || a.input.is_some() {
                paths.iter().map(PolarSeries::from_path).collect()
            } else {
                if runs < 2 {
                    return Err(usage("--runs 1: needs 0 (no bands) or at least 2 runs"));
                }
                let seed = a.seed.unwrap_or(7);
                paths
                    .iter()
                    .map(|p| {
                        let b = fig::bands(ctx, start, p.torque, None, runs, seed)
                            .map_err(common::study_error)?;
                        Ok(PolarSeries::from_bands(
                            format!("{} N m", common::short(p.torque)),
                            Some(p.torque),
                            &b,
                        ))
                    })
                    .collect::<Result<_>>()?
            };
            let caption = if runs > 0 && a.input.is_none() {
                format!(
                    "{caption}; open loop, {runs} runs per torque, 5 % parameter error, 2 % noise"
                )
            } else {
                caption
            };
            polar_figure(out, &series, ctx.radius, Some(window), &opts(a, caption))?;
            Ok(format!(" ({} series)", series.len()))
        }
        Kind::Workspace => match &a.input {
            Some(f) => {
                let raster = read_raster(f).context("--input")?;
                let panel = WorkspacePanel {
                    raster: &raster,
                    label: format!("{}", f.display()),
                    starts: vec![],
                };
                let caption = format!("raster of {} ({} cells across)", f.display(), raster.size);
                workspace_figure(out, &[panel], &opts(a, caption))?;
                Ok(format!(" (coverage {:.1} %)", 100.0 * raster.coverage()))
            }
            None => {
                let (lo, hi) = match &a.torque_range {
                    Some(r) => common::pair(r, "--torque-range", "LO,HI")?,
                    None => (-0.3, 0.3),
                };
                let grid = a.grid.unwrap_or(400);
                if !(16..=4000).contains(&grid) {
                    return Err(usage(format!("--grid {grid}: must lie in 16..=4000")));
                }
                let cov = fig::coverage4(ctx, lo, hi, grid).map_err(common::study_error)?;
                let caption = format!(
                    "{cap}; torque range [{lo}, {hi}] N m ({}, {} paths traced), grid {grid}",
                    cov.method,
                    cov.torques.len()
                );
                render::workspace(ctx, &cov, out, &opts(a, caption))?;
                Ok(format!(" (coverage {:.1} %)", 100.0 * cov.coverage))
            }
        },
        Kind::Control if a.input.is_some() => {
            let f = a.input.as_ref().expect("matched");
            let rec = read_control_log(f).context("--input")?;
            let target = a.target.as_ref().map(target_of).transpose()?;
            // The feed-forward: the flag, the reach solution, or the first
            // tick's command (the PID engages only after a few degrees).
            let tau0 = match (a.torque, target) {
                (Some(t), _) => t,
                (None, Some(t)) => reached(ctx, start, t)?.torque,
                (None, None) => rec.ticks[0].command,
            };
            let tau_d = a.desired_torque.unwrap_or(tau0);
            if !(tau_d.is_finite() && tau_d != 0.0) {
                return Err(usage(format!(
                    "--desired-torque {tau_d}: must be non-zero and finite (N m)"
                )));
            }
            let desired = hfm_core::analysis::trace(&ctx.chain, start, tau_d, &ctx.trace_opts())
                .context("tracing the desired path")?;
            let view = ControlView {
                closed: &rec,
                open: None,
                desired: &desired,
                target,
                radius: ctx.radius,
                details: true,
            };
            let caption = format!(
                "{cap}; the run of {} ({} ticks), desired path of {} N m",
                f.display(),
                rec.ticks.len(),
                common::short(tau_d)
            );
            control_figure(out, &view, &opts(a, caption))?;
            Ok(String::new())
        }
        Kind::Control => {
            let seed = a.seed.unwrap_or(3);
            let target = a.target.as_ref().map(target_of).transpose()?;
            let (tau0, tau_d) = match target {
                Some(t) => {
                    let sol = reached(ctx, start, t)?;
                    (
                        a.torque.unwrap_or(sol.torque),
                        a.desired_torque.unwrap_or(sol.torque),
                    )
                }
                None => (a.torque.unwrap_or(0.04), a.desired_torque.unwrap_or(0.06)),
            };
            for (flag, v) in [("--torque", tau0), ("--desired-torque", tau_d)] {
                if !(v.is_finite() && v != 0.0) {
                    return Err(usage(format!(
                        "{flag} {v}: must be non-zero and finite (N m)"
                    )));
                }
            }
            let o =
                fig::control(ctx, start, tau0, tau_d, seed, target).map_err(common::study_error)?;
            let view = ControlView {
                closed: &o.closed_record,
                open: Some(&o.open_record),
                desired: &o.desired,
                target,
                radius: ctx.radius,
                details: true,
            };
            let g = hfm_core::control::Gains::DEFAULT;
            let caption = format!(
                "{cap}; feed-forward {} N m, desired path of {} N m; radial PID Kp {} Ki {} Kd {}, \
                 250 Hz, 5 % parameter error, 2 % noise, seed {seed}",
                common::short(tau0),
                common::short(tau_d),
                g.kp,
                g.ki,
                g.kd
            );
            control_figure(out, &view, &opts(a, caption))?;
            Ok(match o.closed.convergence_angle {
                Some(c) => format!(" (closed loop converged at {:.1} deg)", c.to_degrees()),
                None => " (closed loop did not converge)".into(),
            })
        }
        Kind::Snapshots => {
            let Some(t) = &a.target else {
                return Err(usage("snapshots needs --target X,Y (m)"));
            };
            let target = target_of(t)?;
            let sol = reached(ctx, start, target)?;
            let o = opts(a, render::snapshots_caption(ctx, target, &sol));
            let motion = fig::snapshots(ctx, start, &sol).map_err(common::study_error)?;
            render::snapshots(ctx, target, &motion, out, &o)?;
            Ok(format!(" (torque {:.5} N m)", sol.torque))
        }
        Kind::Animation => {
            let tau = a.torque.unwrap_or(0.05);
            if !(tau.is_finite() && tau != 0.0) {
                return Err(usage(format!(
                    "--torque {tau}: must be non-zero and finite (N m)"
                )));
            }
            let frames = a.frames.unwrap_or(60);
            if !(2..=2000).contains(&frames) {
                return Err(usage(format!("--frames {frames}: must lie in 2..=2000")));
            }
            let motion = fig::animation(ctx, start, tau, frames).map_err(common::study_error)?;
            render::animation(ctx, tau, &motion, out, a.frames_dir.as_deref())?;
            Ok(format!(" ({frames} frames)"))
        }
        Kind::Fit => match &a.input {
            Some(f) => {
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
                let caption = format!("overlay of {}", f.display());
                fit_figure(out, &series, &opts(a, caption))?;
                Ok(format!(" ({} recordings)", recs.len()))
            }
            None => {
                let (recs, fit) = fig::synthetic_fit(ctx, start, a.seed.unwrap_or(1))
                    .map_err(common::study_error)?;
                let labels: Vec<String> = fig::FIT_TORQUES
                    .iter()
                    .map(|t| format!("{t} N m"))
                    .collect();
                let series = FitSeries::of_fit(&recs, &fit, &labels);
                let caption = format!(
                    "synthetic recordings, fitted from b = {}: {}",
                    fig::FIT_GUESS,
                    fit_caption(&fit)
                );
                fit_figure(out, &series, &opts(a, caption))?;
                Ok(String::new())
            }
        },
    }
}

use hfm_core::State;

/// The reach solver's solution for `target`; exit 3 if no torque reaches it.
fn reached(ctx: &Study, start: &State, target: [f64; 2]) -> Result<hfm_core::analysis::Solution> {
    fig::reach_target(ctx, start, target)
        .map_err(common::study_error)?
        .ok_or_else(|| {
            Infeasible(format!(
                "target ({}, {}) m is not reachable from the start",
                target[0], target[1]
            ))
            .into()
        })
}

fn target_of(v: &List) -> Result<[f64; 2]> {
    let (x, y) = common::pair(v, "--target", "X,Y")?;
    if !(x.is_finite() && y.is_finite()) {
        return Err(usage(format!(
            "--target {}: must be finite (m)",
            list(&v.0)
        )));
    }
    Ok([x, y])
}
