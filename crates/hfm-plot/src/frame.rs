//! Layout pieces shared by the figures: the title block, Cartesian charts
//! with an exact equal aspect, the ideal-workspace disk with its rings and
//! spokes (plotters has no polar axes), legends, a colour bar, clipping and
//! direction arrows.

use crate::error::Result;
use crate::style::{self, AXIS_PX, CAPTION_PX, FONT, GRID, LEGEND_PX, RIM, TICK_PX, TITLE_PX};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A chart with `f64` axes.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
/// A chart with an `f64` y axis and any `f64` x axis (e.g. with fixed key points).
pub(crate) type ChartOf<'a, DB, X> = ChartContext<'a, DB, Cartesian2d<X, RangedCoordf64>>;

/// A text style of the figures' font.
pub(crate) fn text(px: u32) -> TextStyle<'static> {
    TextStyle::from((FONT, px).into_font()).color(&BLACK)
}

/// A bold text style.
pub(crate) fn bold(px: u32) -> TextStyle<'static> {
    TextStyle::from((FONT, px, FontStyle::Bold).into_font()).color(&BLACK)
}

/// A tick label: the shortest of up to 4 decimals, no `-0`.
pub(crate) fn tick(v: &f64) -> String {
    let mut s = format!("{:.4}", v);
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// The fewest decimals (at least those of [`tick`]'s 4 where needed, at
/// most 12) at which the tick labels of an axis over `range` with about
/// `count` ticks are all distinct (issue 14: a torque axis printed 0.0044
/// twice).
pub(crate) fn tick_decimals(range: (f64, f64), count: usize) -> usize {
    let keys = RangedCoordf64::from(range.0..range.1).key_points(count);
    (0..=12)
        .find(|&d| {
            let labels: Vec<String> = keys.iter().map(|v| tick_with(*v, d)).collect();
            labels.windows(2).all(|w| w[0] != w[1])
        })
        .map_or(12, |d| d.max(keys_decimals(&keys)))
}

/// The decimals [`tick`] would show for these values (up to 4), so that
/// axes that were distinct keep their look.
fn keys_decimals(keys: &[f64]) -> usize {
    keys.iter()
        .map(|v| tick(v).split_once('.').map_or(0, |(_, f)| f.len()))
        .max()
        .unwrap_or(0)
}

/// A tick label with up to `decimals` decimals, trailing zeros dropped, no `-0`.
pub(crate) fn tick_with(v: f64, decimals: usize) -> String {
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// A "nice" step (1, 2 or 5 times a power of ten) near `span / count`.
pub(crate) fn nice_step(span: f64, count: f64) -> f64 {
    let raw = (span / count).abs().max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// Split `text` into lines that fit `width` px in `style`.
fn wrap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    width: u32,
) -> Vec<String> {
    let fits = |s: &str| {
        area.estimate_text_size(s, style)
            .map(|(w, _)| w <= width)
            .unwrap_or(true)
    };
    let mut out = Vec::new();
    for para in text.lines() {
        let mut line = String::new();
        for word in para.split_whitespace() {
            let candidate = if line.is_empty() {
                word.to_string()
            } else {
                format!("{line} {word}")
            };
            if fits(&candidate) || line.is_empty() {
                line = candidate;
            } else {
                out.push(std::mem::replace(&mut line, word.to_string()));
            }
        }
        out.push(line);
    }
    out
}

/// Draw a bold title and the caption (the parameters; wrapped to the width)
/// centred at the top of `area`; return the area below them.
pub(crate) fn header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    caption: Option<&str>,
) -> Result<DrawingArea<DB, Shift>> {
    let (w, _) = area.dim_in_pixel();
    let cap = text(CAPTION_PX).color(&RGBColor(60, 60, 60));
    let heading = bold(TITLE_PX);
    let width = w.saturating_sub(40);
    let titles = wrap(area, title, &heading, width);
    let lines = caption
        .map(|c| wrap(area, c, &cap, width))
        .unwrap_or_default();
    let title_h = (TITLE_PX as f64 * 1.35) as i32;
    let line_h = (CAPTION_PX as f64 * 1.4) as i32;
    let height = 10 + titles.len() as i32 * title_h + lines.len() as i32 * line_h + 8;
    let (top, rest) = area.split_vertically(height);
    let cx = w as i32 / 2;
    let centre = Pos::new(HPos::Center, VPos::Top);
    let mut y = 10;
    for t in titles {
        top.draw(&Text::new(t, (cx, y), heading.clone().pos(centre)))?;
        y += title_h;
    }
    for line in lines {
        top.draw(&Text::new(line, (cx, y), cap.clone().pos(centre)))?;
        y += line_h;
    }
    Ok(rest)
}

/// A panel title centred at the top of `area`; returns the area below.
pub(crate) fn panel_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>> {
    let (w, _) = area.dim_in_pixel();
    let h = (style::PANEL_PX as f64 * 1.6) as u32;
    let (top, rest) = area.split_vertically(h);
    top.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, 4),
        bold(style::PANEL_PX).pos(Pos::new(HPos::Center, VPos::Top)),
    ))?;
    Ok(rest)
}

/// Expand the shorter of two ranges so that one unit spans as many pixels on
/// both axes (`w x h` px of plotting area).
pub(crate) fn equal_aspect(
    x: (f64, f64),
    y: (f64, f64),
    w: u32,
    h: u32,
) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (w.max(1) as f64, h.max(1) as f64);
    let s = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
    let grow = |r: (f64, f64), px: f64| {
        let c = 0.5 * (r.0 + r.1);
        (c - 0.5 * s * px, c + 0.5 * s * px)
    };
    (grow(x, w), grow(y, h))
}

/// How a chart's axes look.
pub(crate) struct Axes<'s> {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub x_desc: &'s str,
    pub y_desc: &'s str,
    /// Same scale on both axes (Cartesian paths).
    pub equal: bool,
    /// Light grid lines.
    pub grid: bool,
    /// Approximate number of ticks on x and y.
    pub ticks: (usize, usize),
}

/// Build a chart on `area` and draw its axes.
pub(crate) fn chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    ax: &Axes,
) -> Result<Chart<'a, DB>> {
    let build = |x: (f64, f64), y: (f64, f64)| {
        // Room for the longest y tick label beside the axis title (issue 14:
        // "0.0044"-long labels ran into the title).
        let d = tick_decimals(y, ax.ticks.1);
        let chars = RangedCoordf64::from(y.0..y.1)
            .key_points(ax.ticks.1)
            .iter()
            .map(|v| tick_with(*v, d).chars().count())
            .max()
            .unwrap_or(1);
        let y_area = (66).max(AXIS_PX as usize + 18 + chars * (TICK_PX as usize * 6 / 10)) as u32;
        ChartBuilder::on(area)
            .margin_top(8)
            .margin_right(16)
            .margin_left(6)
            .margin_bottom(4)
            .x_label_area_size(52)
            .y_label_area_size(y_area)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
    };
    let (mut x, mut y) = (ax.x, ax.y);
    if ax.equal {
        let (w, h) = build(x, y)?.plotting_area().dim_in_pixel();
        (x, y) = equal_aspect(x, y, w, h);
    }
    let mut c = build(x, y)?;
    let (xd, yd) = (tick_decimals(x, ax.ticks.0), tick_decimals(y, ax.ticks.1));
    let xf = move |v: &f64| tick_with(*v, xd);
    let yf = move |v: &f64| tick_with(*v, yd);
    let mut mesh = c.configure_mesh();
    mesh.x_desc(ax.x_desc)
        .y_desc(ax.y_desc)
        .x_labels(ax.ticks.0)
        .y_labels(ax.ticks.1)
        .label_style(text(TICK_PX))
        .axis_desc_style(text(AXIS_PX))
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .light_line_style(TRANSPARENT)
        .bold_line_style(BLACK.mix(0.08));
    if !ax.grid {
        mesh.disable_mesh();
    }
    mesh.draw()?;
    Ok(c)
}

/// A linear `f64` axis with ticks at the multiples of `step` (e.g. 30 deg),
/// which plotters' own key-point choice (1, 2, 5 times a power of ten) cannot give.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepAxis {
    lo: f64,
    hi: f64,
    step: f64,
}

impl Ranged for StepAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let u = (v - self.lo) / (self.hi - self.lo);
        let px = (limit.1 - limit.0) as f64;
        if !u.is_finite() {
            return limit.1;
        }
        // Far outside values are clamped so that the backends never overflow.
        limit.0 + (px * u.clamp(-10.0, 10.0) + 1e-3).floor() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.max_num_points() == 0 || hint.weight().allow_light_points() {
            return Vec::new();
        }
        let first = (self.lo / self.step - 1e-9).ceil() as i64;
        let last = (self.hi / self.step + 1e-9).floor() as i64;
        (first..=last).map(|k| k as f64 * self.step).collect()
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// A chart whose x axis is an angle in degrees with ticks every `step`.
pub(crate) type DegChart<'a, DB> = ChartOf<'a, DB, StepAxis>;

/// Build a chart with x in degrees (`x`, ticks every `step` deg), grid lines
/// at the ticks, and draw its axes.
pub(crate) fn deg_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: (f64, f64),
    step: f64,
    y: (f64, f64),
    x_desc: &str,
    y_desc: &str,
) -> Result<DegChart<'a, DB>> {
    let mut c = ChartBuilder::on(area)
        .margin_top(8)
        .margin_right(16)
        .margin_left(6)
        .margin_bottom(4)
        .x_label_area_size(52)
        .y_label_area_size(66)
        .build_cartesian_2d(
            StepAxis {
                lo: x.0,
                hi: x.1,
                step,
            },
            y.0..y.1,
        )?;
    c.configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .y_labels(8)
        .label_style(text(TICK_PX))
        .axis_desc_style(text(AXIS_PX))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .light_line_style(TRANSPARENT)
        .bold_line_style(BLACK.mix(0.08))
        .draw()?;
    Ok(c)
}

/// A point in the figure's frame, cm (x mirrored if asked: the paper draws
/// its figures mirrored, MODEL.md).
pub(crate) fn cm(p: [f64; 2], mirror: bool) -> (f64, f64) {
    let s = if mirror { -100.0 } else { 100.0 };
    (s * p[0], 100.0 * p[1])
}

/// A chart of the ideal-workspace disk of radius `radius` m, in cm; with
/// `decor`, its rings, spokes and rim (see [`disk_decor`]).
pub(crate) fn disk_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    radius: f64,
    decor: bool,
) -> Result<Chart<'a, DB>> {
    let r = 100.0 * radius;
    let pad = 0.06 * r;
    let mut c = chart(
        area,
        &Axes {
            x: (-r - pad, r + pad),
            y: (-r - pad, r + pad),
            x_desc: "x (cm)",
            y_desc: "y (cm)",
            equal: true,
            grid: false,
            ticks: (9, 9),
        },
    )?;
    if decor {
        disk_decor(&mut c, r)?;
    }
    Ok(c)
}

/// Rings and spokes every 30 deg, and the rim (`r` in cm).
pub(crate) fn disk_decor<DB: DrawingBackend>(c: &mut Chart<DB>, r: f64) -> Result<()> {
    let step = nice_step(r, 3.5);
    let ring = |rr: f64| {
        (0..=180).map(move |k| {
            let a = (2.0 * k as f64).to_radians();
            (rr * a.cos(), rr * a.sin())
        })
    };
    let mut rr = step;
    while rr < r - 1e-9 {
        polyline(c, ring(rr), GRID.stroke_width(1), None)?;
        rr += step;
    }
    for k in 0..12 {
        let a = (30.0 * k as f64).to_radians();
        polyline(
            c,
            [(0.0, 0.0), (r * a.cos(), r * a.sin())],
            GRID.stroke_width(1),
            None,
        )?;
    }
    polyline(c, ring(r), RIM.stroke_width(2), None)?;
    Ok(())
}

/// The motor axis: a circled cross at the origin.
pub(crate) fn motor_axis<DB: DrawingBackend>(c: &mut Chart<DB>) -> Result<()> {
    let s = BLACK.stroke_width(2);
    c.draw_series(std::iter::once(
        EmptyElement::at((0.0, 0.0))
            + Circle::new((0, 0), 8, WHITE.filled())
            + Circle::new((0, 0), 8, s)
            + PathElement::new(vec![(-8, 0), (8, 0)], s)
            + PathElement::new(vec![(0, -8), (0, 8)], s),
    ))?;
    Ok(())
}

/// A marker at a data point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Marker {
    /// The start: a filled circle with a dark edge.
    Start,
    /// A target: a cross in a ring.
    Target,
    /// A small filled dot.
    Dot(u32),
}

/// Draw `marker` at `p` (chart coordinates) in `color`.
pub(crate) fn mark<DB: DrawingBackend>(
    c: &mut Chart<DB>,
    p: (f64, f64),
    marker: Marker,
    color: RGBAColor,
) -> Result<()> {
    match marker {
        Marker::Start => c.draw_series(std::iter::once(
            EmptyElement::at(p)
                + Circle::new((0, 0), 7, color.filled())
                + Circle::new((0, 0), 7, BLACK.stroke_width(1)),
        ))?,
        Marker::Target => c.draw_series(std::iter::once(
            EmptyElement::at(p)
                + Circle::new((0, 0), 11, color.stroke_width(2))
                + PathElement::new(vec![(-7, -7), (7, 7)], color.stroke_width(3))
                + PathElement::new(vec![(-7, 7), (7, -7)], color.stroke_width(3)),
        ))?,
        Marker::Dot(r) => c.draw_series(std::iter::once(Circle::new(p, r, color.filled())))?,
    };
    Ok(())
}

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum KeyKind {
    Line(u32),
    Dashed(u32),
    Band,
    Cells,
    Marker(Marker),
    Motor,
    Chain,
}

/// One legend entry.
#[derive(Debug, Clone)]
pub(crate) struct Key {
    pub label: String,
    pub color: RGBAColor,
    pub kind: KeyKind,
}

impl Key {
    pub fn new(label: impl Into<String>, color: impl Color, kind: KeyKind) -> Self {
        Self {
            label: label.into(),
            color: color.to_rgba(),
            kind,
        }
    }
}

/// Width of a legend swatch, px.
const SWATCH: i32 = 34;

/// Draw the swatch of `k` from `x0` (width [`SWATCH`]) centred on row `cy`.
fn swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    k: &Key,
    x0: i32,
    cy: i32,
) -> Result<()> {
    let c = k.color;
    let x1 = x0 + SWATCH;
    let xm = x0 + SWATCH / 2;
    match k.kind {
        KeyKind::Line(w) => area.draw(&PathElement::new(
            vec![(x0, cy), (x1, cy)],
            c.stroke_width(w),
        ))?,
        KeyKind::Dashed(w) => {
            for s in 0..3 {
                let a = x0 + s * 13;
                area.draw(&PathElement::new(
                    vec![(a, cy), (a + 8, cy)],
                    c.stroke_width(w),
                ))?;
            }
        }
        KeyKind::Band => area.draw(&Rectangle::new([(x0, cy - 7), (x1, cy + 7)], c.filled()))?,
        KeyKind::Cells => area.draw(&Rectangle::new(
            [(x0 + 8, cy - 8), (x1 - 8, cy + 8)],
            c.filled(),
        ))?,
        KeyKind::Marker(Marker::Start) => {
            area.draw(&Circle::new((xm, cy), 7, c.filled()))?;
            area.draw(&Circle::new((xm, cy), 7, BLACK.stroke_width(1)))?;
        }
        KeyKind::Marker(Marker::Target) => {
            area.draw(&Circle::new((xm, cy), 10, c.stroke_width(2)))?;
            area.draw(&PathElement::new(
                vec![(xm - 6, cy - 6), (xm + 6, cy + 6)],
                c.stroke_width(3),
            ))?;
            area.draw(&PathElement::new(
                vec![(xm - 6, cy + 6), (xm + 6, cy - 6)],
                c.stroke_width(3),
            ))?;
        }
        KeyKind::Marker(Marker::Dot(r)) => {
            area.draw(&Circle::new((xm, cy), r.max(3), c.filled()))?
        }
        KeyKind::Motor => {
            let s = BLACK.stroke_width(2);
            area.draw(&Circle::new((xm, cy), 8, s))?;
            area.draw(&PathElement::new(vec![(xm - 8, cy), (xm + 8, cy)], s))?;
            area.draw(&PathElement::new(vec![(xm, cy - 8), (xm, cy + 8)], s))?;
        }
        KeyKind::Chain => {
            area.draw(&PathElement::new(
                vec![(x0, cy + 6), (xm, cy - 6), (x1, cy + 6)],
                c.stroke_width(3),
            ))?;
            for p in [(x0, cy + 6), (xm, cy - 6)] {
                area.draw(&Circle::new(p, 4, WHITE.filled()))?;
                area.draw(&Circle::new(p, 4, c.stroke_width(2)))?;
            }
            area.draw(&Circle::new((x1, cy + 6), 5, style::TARGET.filled()))?;
        }
    }
    Ok(())
}

/// Height of a legend row, px.
pub(crate) const ROW: i32 = LEGEND_PX as i32 * 7 / 4;

/// Draw a legend (an optional heading, then one row per key) from the top
/// of `area`, starting `top` px down; returns the y below the last row.
pub(crate) fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    heading: Option<&str>,
    keys: &[Key],
    top: i32,
) -> Result<i32> {
    let x0 = 10;
    let mut y = top;
    let left = Pos::new(HPos::Left, VPos::Center);
    if let Some(h) = heading {
        area.draw(&Text::new(
            h.to_string(),
            (x0, y + ROW / 2),
            bold(LEGEND_PX).pos(left),
        ))?;
        y += ROW;
    }
    for k in keys {
        let cy = y + ROW / 2;
        swatch(area, k, x0, cy)?;
        area.draw(&Text::new(
            k.label.clone(),
            (x0 + SWATCH + 8, cy),
            text(LEGEND_PX).pos(left),
        ))?;
        y += ROW;
    }
    Ok(y)
}

/// Draw `keys` left to right in centred rows (as many as the width needs)
/// at the bottom of `area`; return the area above them.
pub(crate) fn legend_footer<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    keys: &[Key],
) -> Result<DrawingArea<DB, Shift>> {
    let style = text(LEGEND_PX);
    let widths: Vec<i32> = keys
        .iter()
        .map(|k| {
            let tw = area
                .estimate_text_size(&k.label, &style)
                .map(|s| s.0 as i32)
                .unwrap_or(100);
            SWATCH + 8 + tw + 28
        })
        .collect();
    let (w, h) = area.dim_in_pixel();
    let avail = w as i32 - 8;
    let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
    let mut used = 0;
    for (i, kw) in widths.iter().enumerate() {
        let row = rows.last_mut().expect("one row");
        if !row.is_empty() && used + kw > avail {
            rows.push(vec![i]);
            used = *kw;
        } else {
            row.push(i);
            used += kw;
        }
    }
    let height = rows.len() as i32 * ROW + 12;
    let (top, foot) = area.split_vertically((h as i32 - height).max(0));
    let left = Pos::new(HPos::Left, VPos::Center);
    for (r, row) in rows.iter().enumerate() {
        let total: i32 = row.iter().map(|&i| widths[i]).sum();
        let mut x = ((w as i32 - total) / 2).max(4);
        let cy = 6 + r as i32 * ROW + ROW / 2;
        for &i in row {
            swatch(&foot, &keys[i], x, cy)?;
            foot.draw(&Text::new(
                keys[i].label.clone(),
                (x + SWATCH + 8, cy),
                style.clone().pos(left),
            ))?;
            x += widths[i];
        }
    }
    Ok(top)
}

/// A vertical colour bar for values `lo..hi` in `area` (a strip), with
/// `desc` on its axis.
pub(crate) fn colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lo: f64,
    hi: f64,
    desc: &str,
    color: impl Fn(f64) -> RGBColor,
) -> Result<()> {
    let hi = if hi > lo { hi } else { lo + 1.0 };
    let mut c = ChartBuilder::on(area)
        .margin_top(10)
        .margin_bottom(10)
        .margin_right(120)
        .margin_left(40)
        .y_label_area_size(0)
        .right_y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    let steps = 128;
    c.draw_series((0..steps).map(|k| {
        let a = lo + (hi - lo) * k as f64 / steps as f64;
        let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
        let u = (k as f64 + 0.5) / steps as f64;
        Rectangle::new([(0.0, a), (1.0, b)], color(u).filled())
    }))?;
    c.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .set_all_tick_mark_size(6)
        .y_desc(desc)
        .y_labels(8)
        .label_style(text(TICK_PX))
        .axis_desc_style(text(AXIS_PX))
        .y_label_formatter(&tick)
        .draw()?;
    c.plotting_area().draw(&Rectangle::new(
        [(0.0, lo), (1.0, hi)],
        BLACK.stroke_width(1),
    ))?;
    Ok(())
}

/// Clip one segment to a box (Liang-Barsky); `None` if it misses.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    x: (f64, f64),
    y: (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x.0),
        (dx, x.1 - a.0),
        (-dy, a.1 - y.0),
        (dy, y.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// The runs of a polyline inside the box `x * y`; non-finite points break it.
pub(crate) fn clip_polyline(
    pts: impl IntoIterator<Item = (f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    let finite = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite();
    for p in pts {
        if !finite(p) {
            if cur.len() > 1 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            prev = None;
            continue;
        }
        match prev {
            None => {
                let inside = p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1;
                if inside {
                    cur.push(p);
                }
            }
            Some(a) => match clip_segment(a, p, x, y) {
                Some((s, e)) => {
                    if cur.is_empty() {
                        cur.push(s);
                    }
                    cur.push(e);
                    if e != p {
                        out.push(std::mem::take(&mut cur));
                    }
                }
                None => {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                }
            },
        }
        prev = Some(p);
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// Draw a polyline clipped to the chart's ranges.
pub(crate) fn polyline<DB: DrawingBackend, X: Ranged<ValueType = f64>>(
    c: &mut ChartOf<DB, X>,
    pts: impl IntoIterator<Item = (f64, f64)>,
    style: ShapeStyle,
    dashed: Option<(u32, u32)>,
) -> Result<()> {
    let (xr, yr) = (c.x_range(), c.y_range());
    for run in clip_polyline(pts, (xr.start, xr.end), (yr.start, yr.end)) {
        let run = decimate(c, run);
        match dashed {
            None => {
                c.draw_series(std::iter::once(PathElement::new(run, style)))?;
            }
            Some((dash, gap)) => {
                c.draw_series(DashedLineSeries::new(run, dash, gap, style))?;
            }
        }
    }
    Ok(())
}

/// Drop the points of a run closer than [`MIN_SEGMENT_PX`] to the last one
/// kept (the last point is always kept): paths sampled every 0.1 mm would
/// otherwise draw hundreds of sub-pixel segments, which bloats SVGs and
/// leaves a saw-tooth fringe on thick bitmap lines (plotters draws each
/// segment of a wide line as its own quadrilateral).
const MIN_SEGMENT_PX: f64 = 3.0;

fn decimate<DB: DrawingBackend, X: Ranged<ValueType = f64>>(
    c: &ChartOf<DB, X>,
    run: Vec<(f64, f64)>,
) -> Vec<(f64, f64)> {
    let n = run.len();
    let mut out = Vec::with_capacity(n.min(4096));
    let mut last: Option<(i32, i32)> = None;
    for (k, p) in run.into_iter().enumerate() {
        let q = c.backend_coord(&p);
        let far = last.is_none_or(|l| {
            let (dx, dy) = ((q.0 - l.0) as f64, (q.1 - l.1) as f64);
            dx.hypot(dy) >= MIN_SEGMENT_PX
        });
        if far || k + 1 == n {
            out.push(p);
            last = Some(q);
        }
    }
    out
}

/// Filled arrowheads along a polyline at the fractions `at` of its length,
/// pointing along it; `size` in data units (equal-aspect charts only).
pub(crate) fn arrows<DB: DrawingBackend>(
    c: &mut Chart<DB>,
    pts: &[(f64, f64)],
    at: &[f64],
    size: f64,
    color: RGBAColor,
) -> Result<()> {
    let seg: Vec<f64> = pts
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
        .collect();
    let total: f64 = seg.iter().filter(|s| s.is_finite()).sum();
    if total <= 0.0 {
        return Ok(());
    }
    for &f in at {
        let target = f * total;
        let mut acc = 0.0;
        for (i, s) in seg.iter().enumerate() {
            if !s.is_finite() || *s == 0.0 {
                continue;
            }
            if acc + s >= target {
                let w = (target - acc) / s;
                let (a, b) = (pts[i], pts[i + 1]);
                let p = (a.0 + w * (b.0 - a.0), a.1 + w * (b.1 - a.1));
                let (ux, uy) = ((b.0 - a.0) / s, (b.1 - a.1) / s);
                let tip = (p.0 + ux * size, p.1 + uy * size);
                let l = (
                    p.0 - ux * size - uy * 0.6 * size,
                    p.1 - uy * size + ux * 0.6 * size,
                );
                let r = (
                    p.0 - ux * size + uy * 0.6 * size,
                    p.1 - uy * size - ux * 0.6 * size,
                );
                c.draw_series(std::iter::once(Polygon::new(
                    vec![tip, l, r],
                    color.filled(),
                )))?;
                break;
            }
            acc += s;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_cuts_at_the_box_and_breaks_at_nan() {
        let runs = clip_polyline(
            [
                (-1.0, 0.5),
                (0.5, 0.5),
                (2.0, 0.5),
                (f64::NAN, 0.0),
                (0.2, 0.2),
                (0.8, 0.8),
            ],
            (0.0, 1.0),
            (0.0, 1.0),
        );
        assert_eq!(runs.len(), 2, "{runs:?}");
        assert_eq!(runs[0], vec![(0.0, 0.5), (0.5, 0.5), (1.0, 0.5)]);
        assert_eq!(runs[1], vec![(0.2, 0.2), (0.8, 0.8)]);
    }

    #[test]
    fn equal_aspect_gives_equal_scales() {
        let (x, y) = equal_aspect((-1.0, 1.0), (-1.0, 1.0), 400, 200);
        let sx = (x.1 - x.0) / 400.0;
        let sy = (y.1 - y.0) / 200.0;
        assert!((sx - sy).abs() < 1e-12 && (y.1 - y.0 - 2.0).abs() < 1e-12);
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(&-0.0), "0");
        assert_eq!(tick(&2.5), "2.5");
        assert_eq!(tick(&10.0), "10");
        assert_eq!(nice_step(18.0, 3.5), 5.0);
    }
}
