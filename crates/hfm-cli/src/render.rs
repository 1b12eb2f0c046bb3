//! Drawing glue that `paper` and `plot` share: the study layer's results
//! handed to hfm-plot's figures, and the captions that name the chain.

use anyhow::{Context, Result};
use hfm_core::analysis::{Coverage, Solution};
use hfm_plot::{
    animation_gif_bytes, chain_caption, frame_sequence, render, start_tcp, Animation, Format,
    Options, Snapshots, WorkspacePanel, WorkspaceView,
};
use hfm_study::figures::{Motion, COVERAGE_STARTS_DEG};
use hfm_study::Study;
use std::path::Path;

/// The caption of a study's chain ([`chain_caption`]).
pub fn caption(study: &Study) -> String {
    chain_caption(&study.chain)
}

/// Write a rendered figure to `out` (`hfm paper`'s files; `hfm plot`
/// writes through its atomic output instead).
pub fn write(out: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(out, bytes).with_context(|| format!("cannot write {}", out.display()))
}

/// The format of a still figure's path.
pub fn format_of(out: &Path) -> Result<Format> {
    Ok(Format::from_path(out)?)
}

/// The pegs of `chain` as the figures draw them, `(x, y, R)` in m (none for
/// a free chain).
pub fn pegs_of(chain: &hfm_core::Chain) -> Vec<[f64; 3]> {
    (chain.obstacles().iter())
        .flat_map(|ob| ob.pegs.iter().map(|p| [p.x, p.y, p.radius]))
        .collect()
}

/// Draw Fig. 4 (three panels: {0}, {0, 180}, {0, 90, 180, 270}) from a
/// coverage of the four starts, with the study chain's pegs on each.
pub fn workspace(study: &Study, cov: &Coverage, format: Format, o: &Options) -> Result<Vec<u8>> {
    let pegs = pegs_of(&study.chain);
    let mut two = cov.start_rasters[0].clone();
    two.union(&cov.start_rasters[2]);
    let tcps: Vec<[f64; 2]> = COVERAGE_STARTS_DEG
        .iter()
        .map(|&d| start_tcp(&study.chain, &study.start(d)))
        .collect();
    let panels = vec![
        WorkspacePanel {
            raster: &cov.start_rasters[0],
            label: "a) start 0 deg".into(),
            starts: vec![tcps[0]],
            pegs: pegs.clone(),
        },
        WorkspacePanel {
            raster: &two,
            label: "b) starts 0, 180 deg".into(),
            starts: vec![tcps[0], tcps[2]],
            pegs: pegs.clone(),
        },
        WorkspacePanel {
            raster: &cov.raster,
            label: "c) starts 0, 90, 180, 270 deg".into(),
            starts: tcps.clone(),
            pegs: pegs.clone(),
        },
    ];
    Ok(render(&WorkspaceView { panels: &panels }, format, o)?)
}

/// Draw the snapshots of the chain reaching `target`.
pub fn snapshots(
    study: &Study,
    target: [f64; 2],
    m: &Motion,
    format: Format,
    o: &Options,
) -> Result<Vec<u8>> {
    let snaps = Snapshots {
        frames: &m.frames,
        times: Some(&m.times),
        path: Some(&m.path),
        target: Some(target),
        radius: study.radius,
    };
    Ok(render(&snaps, format, o)?)
}

/// Caption of a snapshots figure.
pub fn snapshots_caption(study: &Study, target: [f64; 2], s: &Solution) -> String {
    format!(
        "{}; constant torque {:.4} N m from the reach solver, target ({:.1}, {:.1}) cm, r = {:.1} cm, reached at t = {:.3} s",
        caption(study),
        s.torque,
        100.0 * target[0],
        100.0 * target[1],
        100.0 * target[0].hypot(target[1]),
        s.time
    )
}

/// The GIF of one first cycle at `torque` (N m), with the study chain's
/// pegs, and its frames as PNG files in `frames_dir` if given.
pub fn animation(
    study: &Study,
    torque: f64,
    m: &Motion,
    frames_dir: Option<&Path>,
) -> Result<Vec<u8>> {
    let anim = Animation {
        frames: &m.frames,
        times: Some(&m.times),
        desired: Some(&m.path),
        target: None,
        radius: study.radius,
        frame_delay_ms: 60,
    };
    let o = Options {
        pegs: pegs_of(&study.chain),
        ..Options::with_caption(format!("{}; {} N m", caption(study), torque))
    };
    let gif = animation_gif_bytes(&anim, &o)?;
    if let Some(dir) = frames_dir {
        frame_sequence(dir, "frame", Format::Png, &anim, &o)?;
    }
    Ok(gif)
}
