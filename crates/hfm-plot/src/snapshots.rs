//! Figs. 1, 10, 11: overlaid snapshots of the chain; animations.

use crate::error::{PlotError, Result};
use crate::frame::{self, cm, Chart, Key, KeyKind, Marker};
use crate::paths::check_radius;
use crate::style::{RIM, START, TARGET};
use crate::{check_size, render, save, Figure, Format, Options};
use hfm_core::dynamics::kinematics::joint_positions_into;
use hfm_core::Chain;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Colour of the links.
const LINK: RGBColor = RGBColor(25, 55, 120);
/// Colour of the TCP path.
const PATH: RGBColor = RGBColor(150, 150, 150);

/// Joint positions `P_0 .. P_N` (m) of `chain` for each vector of absolute
/// link angles (rad), by `hfm_core::dynamics::kinematics::joint_positions_into`.
pub fn joint_positions(chain: &Chain, thetas: &[Vec<f64>]) -> Result<Vec<Vec<[f64; 2]>>> {
    let n = chain.links();
    thetas
        .iter()
        .map(|th| {
            if th.len() != n {
                return Err(PlotError::SizeMismatch {
                    field: "theta",
                    got: th.len(),
                    expected: n,
                });
            }
            let mut out = vec![[0.0; 2]; n + 1];
            joint_positions_into(chain, th, &mut out);
            Ok(out)
        })
        .collect()
}

fn check_frames(frames: &[Vec<[f64; 2]>], times: Option<&[f64]>) -> Result<()> {
    if frames.is_empty() || frames.iter().any(|f| f.len() < 2) {
        return Err(PlotError::NoData {
            what: "snapshots: every frame needs the motor axis and at least one more joint",
        });
    }
    if let Some(t) = times {
        if t.len() != frames.len() {
            return Err(PlotError::SizeMismatch {
                field: "times",
                got: t.len(),
                expected: frames.len(),
            });
        }
    }
    Ok(())
}

/// Draw one chain: links as lines, joints as circles, the TCP highlighted,
/// all at opacity `alpha`.
fn draw_chain<DB: DrawingBackend>(
    c: &mut Chart<DB>,
    joints: &[[f64; 2]],
    alpha: f64,
    mirror: bool,
) -> Result<()> {
    let pts: Vec<(f64, f64)> = joints.iter().map(|p| cm(*p, mirror)).collect();
    c.draw_series(std::iter::once(PathElement::new(
        pts.clone(),
        LINK.mix(alpha).stroke_width(3),
    )))?;
    let n = pts.len();
    c.draw_series(
        pts[1..n - 1]
            .iter()
            .map(|p| Circle::new(*p, 4, WHITE.mix(alpha).filled())),
    )?;
    c.draw_series(
        pts[1..n - 1]
            .iter()
            .map(|p| Circle::new(*p, 4, LINK.mix(alpha).stroke_width(2))),
    )?;
    c.draw_series(std::iter::once(Circle::new(
        pts[n - 1],
        6,
        TARGET.mix(alpha).filled(),
    )))?;
    Ok(())
}

/// The data of [`snapshots_figure`].
#[derive(Debug, Clone, Copy)]
pub struct Snapshots<'a> {
    /// Joint positions per snapshot, `P_0 .. P_N`, m, in time order (see [`joint_positions`]).
    pub frames: &'a [Vec<[f64; 2]>],
    /// The snapshots' times, s (for the title).
    pub times: Option<&'a [f64]>,
    /// The TCP path, m.
    pub path: Option<&'a [[f64; 2]]>,
    /// A target point, m.
    pub target: Option<[f64; 2]>,
    /// Radius of the ideal workspace, m.
    pub radius: f64,
}

impl Figure for Snapshots<'_> {
    fn default_size(&self) -> (u32, u32) {
        (1040, 860)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        check_radius(self.radius)?;
        check_frames(self.frames, self.times)?;
        let mut title = format!("{} overlaid snapshots of the chain", self.frames.len());
        if let Some(t) = self.times {
            title.push_str(&format!(
                ", t = {} to {} s",
                frame::tick(&((t[0] * 1e3).round() / 1e3)),
                frame::tick(&((t[t.len() - 1] * 1e3).round() / 1e3))
            ));
        }
        let title = opts.title_or(title);
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let (w, _) = body.dim_in_pixel();
        let (left, right) = body.split_horizontally(w.saturating_sub(250));
        let mut c = frame::disk_chart(&left, self.radius, true)?;
        if let Some(p) = self.path {
            let pts: Vec<(f64, f64)> = p.iter().map(|q| cm(*q, opts.mirror)).collect();
            frame::polyline(&mut c, pts.iter().copied(), PATH.stroke_width(2), None)?;
            frame::arrows(
                &mut c,
                &pts,
                &[0.2, 0.5, 0.8],
                0.025 * 100.0 * self.radius,
                PATH.to_rgba(),
            )?;
        }
        let n = self.frames.len();
        for (i, f) in self.frames.iter().enumerate() {
            let alpha = if n > 1 {
                0.18 + 0.82 * i as f64 / (n - 1) as f64
            } else {
                1.0
            };
            draw_chain(&mut c, f, alpha, opts.mirror)?;
        }
        frame::pegs(&mut c, &opts.pegs, opts.mirror)?;
        frame::motor_axis(&mut c)?;
        if let Some(t) = self.target {
            frame::mark(&mut c, cm(t, opts.mirror), Marker::Target, TARGET.to_rgba())?;
        }
        let start = self
            .path
            .and_then(|p| p.first().copied())
            .unwrap_or(self.frames[0][self.frames[0].len() - 1]);
        frame::mark(
            &mut c,
            cm(start, opts.mirror),
            Marker::Start,
            START.to_rgba(),
        )?;
        let mut keys = vec![
            Key::new("chain (latest darkest)", LINK, KeyKind::Chain),
            Key::new("earlier snapshot", LINK.mix(0.25), KeyKind::Line(3)),
            Key::new("TCP", TARGET, KeyKind::Marker(Marker::Dot(6))),
        ];
        if self.path.is_some() {
            keys.push(Key::new("TCP path", PATH, KeyKind::Line(2)));
        }
        if self.target.is_some() {
            keys.push(Key::new("target", TARGET, KeyKind::Marker(Marker::Target)));
        }
        keys.push(Key::new("start", START, KeyKind::Marker(Marker::Start)));
        keys.push(Key::new(
            format!(
                "ideal workspace, R = {} cm",
                frame::tick(&(100.0 * self.radius))
            ),
            RIM,
            KeyKind::Line(2),
        ));
        keys.push(Key::new("motor axis", BLACK, KeyKind::Motor));
        if !opts.pegs.is_empty() {
            keys.push(Key::new("peg", crate::style::PEG, KeyKind::Cells));
        }
        frame::legend(&right, None, &keys, 14)?;
        Ok(())
    }
}

/// Figs. 1/10/11: the chain at each snapshot (links as lines, joints as
/// circles, the TCP highlighted), fading from early (faint) to late (solid),
/// over the TCP path with direction arrows and an optional target. Axes in
/// cm, equal aspect.
pub fn snapshots_figure(out: impl AsRef<Path>, snaps: &Snapshots, opts: &Options) -> Result<()> {
    save(snaps, out, opts)
}

/// The data of [`animation_gif`] and [`frame_sequence`].
#[derive(Debug, Clone, Copy)]
pub struct Animation<'a> {
    /// Joint positions per frame, m (see [`joint_positions`]).
    pub frames: &'a [Vec<[f64; 2]>],
    /// The frames' times, s (shown in the title).
    pub times: Option<&'a [f64]>,
    /// A path to follow (e.g. the desired one), drawn dashed, m.
    pub desired: Option<&'a [[f64; 2]]>,
    /// A target point, m.
    pub target: Option<[f64; 2]>,
    /// Radius of the ideal workspace, m.
    pub radius: f64,
    /// Delay between GIF frames, ms.
    pub frame_delay_ms: u32,
}

impl Animation<'_> {
    fn default_size(&self) -> (u32, u32) {
        (640, 700)
    }

    /// Frame `i`: the chain, the TCP trail so far, the desired path and target.
    fn draw_frame<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        i: usize,
        opts: &Options,
    ) -> Result<()> {
        let title = match self.times {
            Some(t) => format!("t = {:.3} s", t[i]),
            None => format!("frame {} of {}", i + 1, self.frames.len()),
        };
        let title = match &opts.title {
            Some(s) => format!("{s}, {title}"),
            None => format!("Chain following its path, {title}"),
        };
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let mut c = frame::disk_chart(&body, self.radius, true)?;
        if let Some(d) = self.desired {
            frame::polyline(
                &mut c,
                d.iter().map(|q| cm(*q, opts.mirror)),
                BLACK.stroke_width(1),
                Some((6, 5)),
            )?;
        }
        let trail: Vec<(f64, f64)> = self.frames[..=i]
            .iter()
            .map(|f| cm(f[f.len() - 1], opts.mirror))
            .collect();
        frame::polyline(&mut c, trail, PATH.stroke_width(2), None)?;
        if let Some(t) = self.target {
            frame::mark(&mut c, cm(t, opts.mirror), Marker::Target, TARGET.to_rgba())?;
        }
        draw_chain(&mut c, &self.frames[i], 1.0, opts.mirror)?;
        frame::pegs(&mut c, &opts.pegs, opts.mirror)?;
        frame::motor_axis(&mut c)?;
        Ok(())
    }

    fn check(&self) -> Result<()> {
        check_radius(self.radius)?;
        check_frames(self.frames, self.times)
    }
}

fn size_of(anim: &Animation, opts: &Options) -> (u32, u32) {
    opts.size.unwrap_or_else(|| anim.default_size())
}

/// An animated GIF (`.gif`) of the chain following its path: one frame per
/// entry of `anim.frames`, `anim.frame_delay_ms` apart, looping.
pub fn animation_gif(out: impl AsRef<Path>, anim: &Animation, opts: &Options) -> Result<()> {
    let out = out.as_ref();
    let ext = out
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext != "gif" {
        return Err(PlotError::UnsupportedFormat {
            path: out.to_path_buf(),
            extension: ext,
            expected: ".gif",
        });
    }
    let bytes = animation_gif_bytes(anim, opts)?;
    render::write(out, &bytes)
}

/// The bytes of [`animation_gif`]'s file: every frame drawn as SVG and
/// rasterized (anti-aliased, as the PNGs), then quantized to 256 colours.
pub fn animation_gif_bytes(anim: &Animation, opts: &Options) -> Result<Vec<u8>> {
    anim.check()?;
    let (w, h) = check_size(size_of(anim, opts))?;
    let gif_err = |e: gif::EncodingError| PlotError::Drawing(format!("encoding the GIF: {e}"));
    let mut bytes = Vec::new();
    {
        // check_size bounds both sides to 20000 px, within u16.
        let mut enc = gif::Encoder::new(&mut bytes, w as u16, h as u16, &[]).map_err(gif_err)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
        for i in 0..anim.frames.len() {
            let svg = render::svg_with((w, h), |root| anim.draw_frame(root, i, opts))?;
            let pixmap = render::rasterize(&svg)?;
            // Opaque on white: the premultiplied RGB is the colour.
            let rgb: Vec<u8> = pixmap
                .data()
                .chunks_exact(4)
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect();
            let mut frame = gif::Frame::from_rgb_speed(w as u16, h as u16, &rgb, 10);
            frame.delay = ((anim.frame_delay_ms + 5) / 10).min(u16::MAX as u32) as u16;
            enc.write_frame(&frame).map_err(gif_err)?;
        }
    }
    Ok(bytes)
}

/// The frames of `anim` as numbered files `dir/{stem}_0000.{svg,png}`, ..;
/// creates `dir`; returns the paths written.
pub fn frame_sequence(
    dir: impl AsRef<Path>,
    stem: &str,
    format: Format,
    anim: &Animation,
    opts: &Options,
) -> Result<Vec<PathBuf>> {
    anim.check()?;
    let dir = dir.as_ref();
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let size = check_size(size_of(anim, opts))?;
    let mut written = Vec::with_capacity(anim.frames.len());
    for i in 0..anim.frames.len() {
        let path = dir.join(format!("{stem}_{i:04}.{}", format.extension()));
        let bytes = render::bytes_with(format, size, |root| anim.draw_frame(root, i, opts))?;
        render::write(&path, &bytes)?;
        written.push(path);
    }
    Ok(written)
}
