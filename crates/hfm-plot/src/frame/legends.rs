//! Legends: the entries ([`Key`], drawn as a swatch and a label), a legend
//! of rows beside a chart, one in centred rows at the foot of a figure, and
//! the colour bar.

use super::labels::{bold, text, tick};
use super::marks::Marker;
use crate::error::Result;
use crate::style::{self, AXIS_PX, LEGEND_PX, TICK_PX};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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
