//! Charts and their axes: the chart types, Cartesian charts with an exact
//! equal aspect ([`chart`]) and charts whose x axis is an angle in degrees
//! with ticks at multiples of a step ([`deg_chart`]).

use super::labels::{text, tick, tick_decimals, tick_with};
use crate::error::Result;
use crate::style::{AXIS_PX, TICK_PX};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// A chart with `f64` axes.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
/// A chart with an `f64` y axis and any `f64` x axis (e.g. with fixed key points).
pub(crate) type ChartOf<'a, DB, X> = ChartContext<'a, DB, Cartesian2d<X, RangedCoordf64>>;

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

/// A chart of the motor torque (N m, `y` padded by `pad` of its span) over
/// time (s, from 0 to `t_end`).
pub(crate) fn torque_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    t_end: f64,
    (lo, hi): (f64, f64),
    pad: f64,
) -> Result<Chart<'a, DB>> {
    let pad = pad * (hi - lo).max(1e-3);
    chart(
        area,
        &Axes {
            x: (0.0, t_end),
            y: (lo - pad, hi + pad),
            x_desc: "time t (s)",
            y_desc: "torque (N m)",
            equal: false,
            grid: true,
            ticks: (10, 8),
        },
    )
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_aspect_gives_equal_scales() {
        let (x, y) = equal_aspect((-1.0, 1.0), (-1.0, 1.0), 400, 200);
        let sx = (x.1 - x.0) / 400.0;
        let sy = (y.1 - y.0) / 200.0;
        assert!((sx - sy).abs() < 1e-12 && (y.1 - y.0 - 2.0).abs() < 1e-12);
    }
}
