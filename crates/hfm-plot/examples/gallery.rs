//! Every figure of hfm-plot from real hfm-core computations, as PNG and SVG.
//!
//! cargo run --release -p hfm-plot --example gallery [-- OUT_DIR]
//!
//! OUT_DIR defaults to /tmp/gallery. `GALLERY_RUNS` sets the Monte-Carlo
//! runs per torque (default 50, the paper's count).
use hfm_core::analysis::{
    coverage, crossings, non_intersecting_window, reach, sweep, trace, CoverageOptions, Raster,
    ReachOptions, ReachResult, TorqueSpec, TraceOptions,
};
use hfm_core::control::evaluate::{evaluate, ControlScenario};
use hfm_core::control::montecarlo::{Mode, MonteCarlo};
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::pid::{DEFAULT_ENGAGE_ANGLE, DEFAULT_HOLD_ANGLE};
use hfm_core::control::{Gains, LoopOptions};
use hfm_core::identify::{identify, synthetic_recording, FitSpec, Observation, SyntheticRecording};
use hfm_core::{Chain, SolverOptions, State};
use hfm_plot::*;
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

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A synthetic motion-capture recording (1000 Hz, marker noise, a rotated
/// and shifted frame, an onset), as in hfm-core's identification tests.
fn recording(chain: &Chain, tau: f64, seed: u64) -> Res<Observation> {
    let start = State::straight(3, 0.0);
    let spec = SyntheticRecording::default();
    Ok(synthetic_recording(
        chain,
        &start,
        tau,
        &spec,
        seed,
        &SolverOptions::default(),
    )?)
}

fn run(dir: &Path) -> Res<()> {
    std::fs::create_dir_all(dir)?;
    let chain = Chain::paper_rig();
    let radius = chain.reach();
    let caption = chain_caption(&chain);
    let start = State::straight(3, 0.0);
    let opts = TraceOptions::default();
    let clock = Instant::now();
    let lap = |what: &str| println!("{what} ({:.1} s)", clock.elapsed().as_secs_f64());

    // Fig. 3: constant-torque paths, and where the family stops being non-intersecting.
    let torques: Vec<f64> = (0..8).map(|i| 0.02 + 0.01 * i as f64).collect();
    let members = sweep(&chain, std::slice::from_ref(&start), &torques, &opts)?;
    let window = non_intersecting_window(&crossings(&members, 1e-3 * radius));
    let paths: Vec<_> = members.into_iter().map(|m| m.path).collect();
    lap("fig3: traced 8 paths");
    let o = Options::with_caption(format!(
        "{caption}; start: all links at 0 deg, at rest; non-intersecting up to {:.0} deg",
        window.to_degrees()
    ));
    both(dir, "fig3_paths", |p| paths_figure(p, &paths, radius, &o))?;
    let wide = linspace(0.02, 0.3, 24);
    let wide_paths: Vec<_> = sweep(&chain, std::slice::from_ref(&start), &wide, &opts)?
        .into_iter()
        .map(|m| m.path)
        .collect();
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
    let starts: Vec<State> = [0.0f64, 90.0, 180.0, 270.0]
        .iter()
        .map(|d| State::straight(3, d.to_radians()))
        .collect();
    let cov = coverage(
        &chain,
        &starts,
        &TorqueSpec::Range { lo: -0.3, hi: 0.3 },
        &CoverageOptions::default(),
    )?;
    lap(&format!(
        "fig4: coverage {:.1} % with {} torques",
        100.0 * cov.coverage,
        cov.torques.len()
    ));
    let mut two = cov.start_rasters[0].clone();
    two.union(&cov.start_rasters[2]);
    let tcps: Vec<[f64; 2]> = starts.iter().map(|s| start_tcp(&chain, s)).collect();
    let rasters: [&Raster; 3] = [&cov.start_rasters[0], &two, &cov.raster];
    let panels = vec![
        WorkspacePanel {
            raster: rasters[0],
            label: "a) start 0 deg".into(),
            starts: vec![tcps[0]],
        },
        WorkspacePanel {
            raster: rasters[1],
            label: "b) starts 0, 180 deg".into(),
            starts: vec![tcps[0], tcps[2]],
        },
        WorkspacePanel {
            raster: rasters[2],
            label: "c) starts 0, 90, 180, 270 deg".into(),
            starts: tcps.clone(),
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
        let bands = MonteCarlo {
            runs,
            seed: 7,
            uncertainty: Uncertainty::paper(),
            tau0,
            mode: Mode::Open,
            loop_options: LoopOptions::default(),
            watch: None,
            phi_step: 1f64.to_radians(),
            threshold: 2e-3,
        }
        .run(&chain, &start)?;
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
    let ReachResult::Reached(sol) = reach(
        &chain,
        std::slice::from_ref(&start),
        target,
        &ReachOptions::default(),
    )?
    else {
        return Err("target (10, 0) cm unreachable".into());
    };
    let tau_a = sol[0].torque;
    let out = evaluate(&ControlScenario {
        nominal: chain.clone(),
        start: start.clone(),
        tau0: tau_a,
        desired_torque: tau_a,
        gains: Gains::DEFAULT,
        engage_angle: DEFAULT_ENGAGE_ANGLE,
        hold_angle: DEFAULT_HOLD_ANGLE,
        uncertainty: Uncertainty::paper(),
        seed: 3,
        loop_options: LoopOptions::default(),
        target: Some(target),
        watch_angle: None,
        threshold: 2e-3,
    })?;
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
        let ReachResult::Reached(sol) = reach(
            &chain,
            std::slice::from_ref(&start),
            target,
            &ReachOptions::default(),
        )?
        else {
            println!("  {name}: target unreachable, skipped");
            continue;
        };
        let s = &sol[0];
        let times = linspace(0.0, s.time, 8);
        let frames = joint_positions(&chain, &thetas_at(&chain, &start, s.torque, &times)?)?;
        let path = trace(
            &chain,
            &start,
            s.torque,
            &TraceOptions {
                duration: Some(s.time),
                ..opts
            },
        )?;
        let pts: Vec<[f64; 2]> = (0..path.len()).map(|i| [path.x[i], path.y[i]]).collect();
        let snaps = Snapshots {
            frames: &frames,
            times: Some(&times),
            path: Some(&pts),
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
    let cycle = trace(&chain, &start, 0.05, &opts)?;
    let times = linspace(0.0, cycle.end_time(), 60);
    let frames = joint_positions(&chain, &thetas_at(&chain, &start, 0.05, &times)?)?;
    let cycle_pts: Vec<[f64; 2]> = (0..cycle.len()).map(|i| [cycle.x[i], cycle.y[i]]).collect();
    let anim = Animation {
        frames: &frames,
        times: Some(&times),
        desired: Some(&cycle_pts),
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
    let recs = [recording(&chain, 0.03, 1)?, recording(&chain, 0.07, 1)?];
    let guess = chain.with_damping(&[2.1e-4])?;
    let fit = identify(
        &guess,
        &start,
        &recs,
        &FitSpec {
            expected_noise: 5e-4,
            ..Default::default()
        },
    )?;
    lap("identification");
    let labels = ["0.03 N m", "0.07 N m"];
    let series: Vec<FitSeries> = recs
        .iter()
        .zip(&fit.predicted)
        .zip(labels)
        .map(|((r, p), label)| FitSeries {
            label,
            t: &r.t,
            recorded: &r.xy,
            fitted: p,
        })
        .collect();
    let o = Options::with_caption(format!("fitted from b = 2.1e-4: {}", fit_caption(&fit)));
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
