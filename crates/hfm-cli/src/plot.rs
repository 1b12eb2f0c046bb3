//! `hfm plot KIND`: draw one figure, from the files of the other
//! subcommands or by running what it needs.

use crate::args::{list, parse_list, ChainArgs, List, SolverArgs};
use crate::common;
use crate::exit::{Infeasible, UsageError};
use crate::figures::{self as fig, Ctx};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::analysis::{crossings, non_intersecting_window, CyclePath, Member, Raster};
use hfm_plot::{
    control_figure, fit_caption, fit_figure, paths_figure, polar_figure, workspace_figure,
    ControlView, FitSeries, Options, PolarSeries, WorkspacePanel,
};
use std::collections::HashMap;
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
    /// Fig. 8: closed vs open loop and the desired path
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
/// identify`'s overlay (recording,t,x_measured,y_measured,x_fitted,y_fitted,residual).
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
    snap.png; hfm plot animation -o chain.gif.\n\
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

fn usage(msg: impl Into<String>) -> anyhow::Error {
    UsageError(msg.into()).into()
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
            Kind::Paths | Kind::Polar | Kind::Workspace | Kind::Fit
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
    let ctx = Ctx::of(&setup);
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
    Ok(fig::linspace(lo, hi, n))
}

/// Draw the figure to `out`; gives a note for the user.
fn draw(a: &PlotArgs, ctx: &Ctx, start: &State, out: &Path) -> Result<String> {
    let cap = &ctx.caption;
    match a.kind {
        Kind::Paths | Kind::Polar => {
            let (paths, window, source) = match &a.input {
                Some(f) => {
                    let members = read_sweep(f)?;
                    let window = non_intersecting_window(&crossings(&members, 1e-3 * ctx.radius));
                    let paths: Vec<CyclePath> = members.into_iter().map(|m| m.path).collect();
                    (paths, window, format!("from {}", f.display()))
                }
                None => {
                    let torques = torques_of(a, (0.02, 0.09), 8)?;
                    let (p, w) = fig::family(ctx, start, &torques)?;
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
                        let b = fig::bands(ctx, start, p.torque, None, runs, seed)?;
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
                let raster = read_raster(f)?;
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
                let cov = fig::coverage4(ctx, lo, hi, grid)?;
                let caption = format!(
                    "{cap}; torque range [{lo}, {hi}] N m ({}, {} paths traced), grid {grid}",
                    cov.method,
                    cov.torques.len()
                );
                fig::draw_workspace(ctx, &cov, out, &opts(a, caption))?;
                Ok(format!(" (coverage {:.1} %)", 100.0 * cov.coverage))
            }
        },
        Kind::Control => {
            let seed = a.seed.unwrap_or(3);
            let target = a.target.as_ref().map(target_of).transpose()?;
            let (tau0, tau_d) = match target {
                Some(t) => {
                    let sol = fig::reach_target(ctx, start, t)?.ok_or_else(|| {
                        anyhow::Error::from(Infeasible(format!(
                            "target ({}, {}) m is not reachable from the start",
                            t[0], t[1]
                        )))
                    })?;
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
            let o = fig::control(ctx, start, tau0, tau_d, seed, target)?;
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
            let sol = fig::reach_target(ctx, start, target)?.ok_or_else(|| {
                anyhow::Error::from(Infeasible(format!(
                    "target ({}, {}) m is not reachable from the start",
                    target[0], target[1]
                )))
            })?;
            let o = opts(a, fig::snapshots_caption(ctx, target, &sol));
            fig::draw_snapshots(ctx, start, target, &sol, out, &o)?;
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
            fig::draw_animation(ctx, start, tau, frames, out, a.frames_dir.as_deref())?;
            Ok(format!(" ({frames} frames)"))
        }
        Kind::Fit => match &a.input {
            Some(f) => {
                let recs = read_overlay(f)?;
                let labels: Vec<String> =
                    recs.iter().map(|r| format!("recording {}", r.0)).collect();
                let series: Vec<FitSeries> = recs
                    .iter()
                    .zip(&labels)
                    .map(|(r, label)| FitSeries {
                        label,
                        t: &r.1,
                        recorded: &r.2,
                        fitted: &r.3,
                    })
                    .collect();
                let caption = format!("overlay of {}", f.display());
                fit_figure(out, &series, &opts(a, caption))?;
                Ok(format!(" ({} recordings)", recs.len()))
            }
            None => {
                let (recs, fit) = fig::synthetic_fit(ctx, start, a.seed.unwrap_or(1))?;
                let labels = vec!["0.03 N m".to_string(), "0.07 N m".to_string()];
                let series = fig::fit_series(&recs, &fit, &labels);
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

/// A CSV file by column name; empty cells are NaN.
struct Csv {
    names: Vec<String>,
    rows: Vec<Vec<String>>,
    path: PathBuf,
}

impl Csv {
    fn read(path: &Path, required: &[&str]) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| usage(format!("cannot read --input {}: {e}", path.display())))?;
        let mut lines = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'));
        let header = lines
            .next()
            .ok_or_else(|| usage(format!("--input {}: the file is empty", path.display())))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_owned()).collect();
        for r in required {
            if !names.iter().any(|n| n == r) {
                return Err(usage(format!(
                    "--input {}: no column {r:?} (expected {})",
                    path.display(),
                    required.join(",")
                )));
            }
        }
        let rows = lines
            .map(|l| l.split(',').map(|s| s.trim().to_owned()).collect())
            .collect();
        Ok(Self {
            names,
            rows,
            path: path.to_path_buf(),
        })
    }

    fn col(&self, name: &str) -> usize {
        self.names.iter().position(|n| n == name).unwrap_or(0)
    }

    fn num(&self, row: usize, col: usize) -> Result<f64> {
        let cell = self.rows[row].get(col).map(String::as_str).unwrap_or("");
        if cell.is_empty() {
            return Ok(f64::NAN);
        }
        cell.parse().map_err(|_| {
            usage(format!(
                "--input {}: data row {}: {:?} in column {} is not a number",
                self.path.display(),
                row + 1,
                cell,
                self.names[col]
            ))
        })
    }
}

/// `hfm sweep`'s long CSV as paths, in the order of the file.
fn read_sweep(path: &Path) -> Result<Vec<Member>> {
    let csv = Csv::read(path, &["torque", "start", "t", "x", "y", "phi"])?;
    let c: Vec<usize> = ["torque", "start", "t", "x", "y", "phi"]
        .iter()
        .map(|n| csv.col(n))
        .collect();
    let mut members: Vec<Member> = Vec::new();
    let mut index: HashMap<(u64, u64), usize> = HashMap::new();
    for i in 0..csv.rows.len() {
        let v: Vec<f64> = c.iter().map(|&k| csv.num(i, k)).collect::<Result<_>>()?;
        let key = (v[0].to_bits(), v[1].to_bits());
        let m = *index.entry(key).or_insert_with(|| {
            members.push(Member {
                start: v[1].max(0.0) as usize,
                path: CyclePath {
                    torque: v[0],
                    t: vec![],
                    x: vec![],
                    y: vec![],
                    phi: vec![],
                    completed: true,
                },
            });
            members.len() - 1
        });
        let p = &mut members[m].path;
        p.t.push(v[2]);
        p.x.push(v[3]);
        p.y.push(v[4]);
        p.phi.push(v[5]);
    }
    if members.is_empty() {
        return Err(usage(format!("--input {}: no data rows", path.display())));
    }
    Ok(members)
}

/// `hfm workspace --raster`'s CSV (cells inside the disk) as a raster.
fn read_raster(path: &Path) -> Result<Raster> {
    let csv = Csv::read(path, &["i", "j", "x", "covered"])?;
    let (ci, cj, cx, cc) = (csv.col("i"), csv.col("j"), csv.col("x"), csv.col("covered"));
    let mut cells = Vec::with_capacity(csv.rows.len());
    let mut size = 0usize;
    let mut radius = f64::NAN;
    for r in 0..csv.rows.len() {
        let (i, j, x, c) = (
            csv.num(r, ci)?,
            csv.num(r, cj)?,
            csv.num(r, cx)?,
            csv.num(r, cc)?,
        );
        if !(i >= 0.0 && j >= 0.0 && i.fract() == 0.0 && j.fract() == 0.0 && i < 1e5 && j < 1e5) {
            return Err(usage(format!(
                "--input {}: data row {}: i, j must be cell indices",
                path.display(),
                r + 1
            )));
        }
        let (i, j) = (i as usize, j as usize);
        size = size.max(i + 1).max(j + 1);
        cells.push((i, j, x, c != 0.0));
    }
    if cells.is_empty() {
        return Err(usage(format!("--input {}: no data rows", path.display())));
    }
    // x of a cell = -R + (i + 0.5) 2R / size: R from the leftmost cell.
    if let Some(&(i, _, x, _)) = cells.iter().min_by_key(|c| c.0) {
        radius = x / ((2 * i + 1) as f64 / size as f64 - 1.0);
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(usage(format!(
            "--input {}: cannot infer the disk radius from the cell centres",
            path.display()
        )));
    }
    let mut raster = Raster::new(size, radius);
    for (i, j, _, c) in cells {
        raster.cells[j * size + i] = c;
    }
    Ok(raster)
}

type Overlay = (String, Vec<f64>, Vec<[f64; 2]>, Vec<[f64; 2]>);

/// `hfm identify`'s overlay CSV, per recording.
fn read_overlay(path: &Path) -> Result<Vec<Overlay>> {
    let names = [
        "recording",
        "t",
        "x_measured",
        "y_measured",
        "x_fitted",
        "y_fitted",
    ];
    let csv = Csv::read(path, &names)?;
    let c: Vec<usize> = names.iter().map(|n| csv.col(n)).collect();
    let mut out: Vec<Overlay> = Vec::new();
    for r in 0..csv.rows.len() {
        let rec = csv.rows[r].get(c[0]).cloned().unwrap_or_default();
        let v: Vec<f64> = c[1..]
            .iter()
            .map(|&k| csv.num(r, k))
            .collect::<Result<_>>()?;
        if out.last().is_none_or(|o| o.0 != rec) {
            out.push((rec, vec![], vec![], vec![]));
        }
        let o = out.last_mut().expect("pushed");
        o.1.push(v[0]);
        o.2.push([v[1], v[2]]);
        o.3.push([v[3], v[4]]);
    }
    if out.is_empty() {
        return Err(usage(format!("--input {}: no data rows", path.display())));
    }
    Ok(out)
}
