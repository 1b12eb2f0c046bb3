//! Every figure of hfm-plot from real hfm-core computations, as PNG and SVG.
//!
//! cargo run --release -p hfm-plot --example gallery [-- OUT_DIR]
//!
//! OUT_DIR defaults to /tmp/gallery. `GALLERY_RUNS` sets the Monte-Carlo
//! runs per torque (default 50, the paper's count).
use hfm_core::analysis::Raster;
use hfm_core::control::Gains;
use hfm_core::{Chain, SolverOptions};
use hfm_plot::*;
use hfm_study::figures as fig;
use hfm_study::{linspace, Study};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

type Res<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// Render one figure to `dir/name.png` and `dir/name.svg`.
fn both(dir: &Path, name: &str, f: impl Fn(&Path) -> hfm_plot::Result<()>) -> Res<()> {
    for ext in ["png", "svg"] {
        let p = dir.join(format!("{name}.{ext}"));
        f(&p)?;
        println!("  wrote {}", p.display());
    }
    Ok(())
}

fn run(dir: &Path) -> Res<()> {
    std::fs::create_dir_all(dir)?;
    let study = Study::new(Chain::paper_rig(), SolverOptions::default());
    let (chain, radius) = (&study.chain, study.radius);
    let caption = chain_caption(chain);
    let start = study.start(0.0);
    let clock = Instant::now();
    let lap = |what: &str| println!("{what} ({:.1} s)", clock.elapsed().as_secs_f64());

    // Fig. 3: constant-torque paths, and where the family stops being non-intersecting.
    let (paths, window) = fig::family(&study, &start, &linspace(0.02, 0.09, 8))?;
    lap("fig3: traced 8 paths");
    let o = Options::with_caption(format!(
        "{caption}; start: all links at 0 deg, at rest; non-intersecting up to {:.0} deg",
        window.to_degrees()
    ));
    both(dir, "fig3_paths", |p| paths_figure(p, &paths, radius, &o))?;
    let wide = linspace(0.02, 0.3, 24);
    let (wide_paths, _) = fig::family(&study, &start, &wide)?;
    lap("fig3: traced 24 paths");
    let o = Options {
        caption: Some(format!("{caption}; start: all links at 0 deg, at rest")),
        mirror: true,
        title: Some(
            "First-cycle TCP paths, 24 torques, mirrored as in the paper (clockwise)".into(),
        ),
        ..Options::default()
    };
    both(dir, "fig3_paths_wide_mirrored", |p| {
        paths_figure(p, &wide_paths, radius, &o)
    })?;

    // Fig. 4: coverage of 1, 2 and 4 starts from one computation with four starts.
    let cov = fig::coverage4(&study, -0.3, 0.3, 400)?;
    lap(&format!(
        "fig4: coverage {:.1} % with {} torques",
        100.0 * cov.coverage,
        cov.torques.len()
    ));
    let mut two = cov.start_rasters[0].clone();
    two.union(&cov.start_rasters[2]);
    let tcps: Vec<[f64; 2]> = fig::COVERAGE_STARTS_DEG
        .iter()
        .map(|&d| start_tcp(chain, &study.start(d)))
        .collect();
    let rasters: [&Raster; 3] = [&cov.start_rasters[0], &two, &cov.raster];
    let panels = vec![
        WorkspacePanel {
            raster: rasters[0],
            label: "a) start 0 deg".into(),
            starts: vec![tcps[0]],
            pegs: vec![],
        },
        WorkspacePanel {
            raster: rasters[1],
            label: "b) starts 0, 180 deg".into(),
            starts: vec![tcps[0], tcps[2]],
            pegs: vec![],
        },
        WorkspacePanel {
            raster: rasters[2],
            label: "c) starts 0, 90, 180, 270 deg".into(),
            starts: tcps.clone(),
            pegs: vec![],
        },
    ];
    let o = Options::with_caption(format!(
        "{caption}; torque range [-0.3, 0.3] N m ({}, {} paths traced)",
        cov.method,
        cov.torques.len()
    ));
    both(dir, "fig4_workspace", |p| workspace_figure(p, &panels, &o))?;

    // Fig. 6: Monte-Carlo bands of the open loop; Fig. 7: the family in r-phi.
    let runs: usize = std::env::var("GALLERY_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(50);
    let mut series = Vec::new();
    for &tau0 in &[0.02, 0.04, 0.06, 0.09] {
        let bands = fig::bands(&study, &start, tau0, None, runs, 7)?;
        lap(&format!(
            "fig6: {runs} runs at {tau0} N m, max spread {:.2} mm, mean {:.2} mm",
            1e3 * bands.max_spread,
            1e3 * bands.mean_spread
        ));
        series.push(PolarSeries::from_bands(
            format!("{tau0} N m"),
            Some(tau0),
            &bands,
        ));
    }
    let o = Options::with_caption(format!(
        "{caption}; open loop, {runs} runs per torque, 5 % parameter error, 2 % torque and measurement noise, 250 Hz"
    ));
    both(dir, "fig6_polar_bands", |p| {
        polar_figure(p, &series, radius, Some(window), &o)
    })?;
    let family: Vec<PolarSeries> = paths.iter().map(PolarSeries::from_path).collect();
    let o = Options::with_caption(format!(
        "{caption}; nominal model, start 0 deg; either torque sign gives the same r(phi)"
    ));
    both(dir, "fig7_polar_paths", |p| {
        polar_figure(p, &family, radius, Some(window), &o)
    })?;

    // Fig. 8: the closed loop reaching (10, 0) cm, feed-forward from `reach`.
    let target = [0.1, 0.0];
    let sol = fig::reach_target(&study, &start, target)?.ok_or("target (10, 0) cm unreachable")?;
    let out = fig::control(&study, &start, sol.torque, sol.torque, 3, Some(target))?;
    lap(&format!(
        "fig8: miss closed {:.2} mm, open {:.2} mm",
        1e3 * out.closed.miss_distance.unwrap_or(f64::NAN),
        1e3 * out.open.miss_distance.unwrap_or(f64::NAN)
    ));
    let view = ControlView {
        closed: &out.closed_record,
        open: Some(&out.open_record),
        desired: &out.desired,
        target: Some(target),
        radius,
        details: true,
    };
    let o = Options::with_caption(format!(
        "{caption}; radial PID Kp {} Ki {}, 250 Hz, 5 % parameter error, 2 % noise, seed 3",
        Gains::DEFAULT.kp,
        Gains::DEFAULT.ki
    ));
    both(dir, "fig8_control", |p| control_figure(p, &view, &o))?;
    let simple = ControlView {
        details: false,
        open: None,
        ..view
    };
    both(dir, "fig8_control_disk", |p| control_figure(p, &simple, &o))?;

    // Figs. 10/11: snapshots reaching an outer and an inner target.
    // The inner target: on the 0.06 N m path at 60 deg swept (r about 7 cm).
    let (r_in, _) = paths[4]
        .at_angle(60f64.to_radians())
        .ok_or("no 60 deg passage")?;
    let inner = [
        r_in * 60f64.to_radians().sin(),
        -r_in * 60f64.to_radians().cos(),
    ];
    for (name, target) in [
        ("fig10_snapshots_outer", [0.1, 0.0]),
        ("fig11_snapshots_inner", inner),
    ] {
        let Some(s) = fig::reach_target(&study, &start, target)? else {
            println!("  {name}: target unreachable, skipped");
            continue;
        };
        let m = fig::snapshots(&study, &start, &s)?;
        let snaps = Snapshots {
            frames: &m.frames,
            times: Some(&m.times),
            path: Some(&m.path),
            target: Some(target),
            radius,
        };
        let o = Options::with_caption(format!(
            "{caption}; constant torque {:.4} N m from `reach`, target ({:.1}, {:.1}) cm",
            s.torque,
            100.0 * target[0],
            100.0 * target[1]
        ));
        both(dir, name, |p| snapshots_figure(p, &snaps, &o))?;
    }
    lap("snapshots");

    // The animation: one first cycle at 0.05 N m.
    let m = fig::animation(&study, &start, 0.05, 60)?;
    let (frames, times) = (&m.frames, &m.times);
    let anim = Animation {
        frames,
        times: Some(times),
        desired: Some(&m.path),
        target: None,
        radius,
        frame_delay_ms: 60,
    };
    let o = Options::with_caption(format!("{caption}; 0.05 N m"));
    let gif = dir.join("animation.gif");
    animation_gif(&gif, &anim, &o)?;
    println!("  wrote {}", gif.display());
    let few = Animation {
        frames: &frames[..12],
        times: Some(&times[..12]),
        ..anim
    };
    let written = frame_sequence(dir.join("frames"), "frame", Format::Png, &few, &o)?;
    println!(
        "  wrote {} frames in {}",
        written.len(),
        dir.join("frames").display()
    );
    lap("animation");

    // Identification from two synthetic recordings.
    let (recs, fit) = fig::synthetic_fit(&study, &start, 1)?;
    lap("identification");
    let labels: Vec<String> = fig::FIT_TORQUES
        .iter()
        .map(|t| format!("{t} N m"))
        .collect();
    let series = FitSeries::of_fit(&recs, &fit, &labels);
    let o = Options::with_caption(format!(
        "fitted from b = {}: {}",
        fig::FIT_GUESS,
        fit_caption(&fit)
    ));
    both(dir, "fit", |p| fit_figure(p, &series, &o))?;
    lap("done");
    Ok(())
}

fn main() -> ExitCode {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/tmp/gallery"));
    match run(&dir) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gallery: {e}");
            ExitCode::FAILURE
        }
    }
}
