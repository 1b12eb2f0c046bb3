//! The ideal-workspace disk: points in the figure's frame (cm, mirrored if
//! asked), the disk's chart with its rings, spokes and rim (plotters has no
//! polar axes), and the motor axis at its centre.

use super::axes::{chart, Axes, Chart};
use super::clip::polyline;
use super::labels::nice_step;
use crate::error::Result;
use crate::style::{GRID, RIM};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A point in the figure's frame, cm (x mirrored if asked: the paper draws
/// its figures mirrored, MODEL.md).
pub(crate) fn cm(p: [f64; 2], mirror: bool) -> (f64, f64) {
    let s = if mirror { -100.0 } else { 100.0 };
    (s * p[0], 100.0 * p[1])
}

/// `", target (x, y) cm"` for a title, the coordinates to 1 mm.
pub(crate) fn target_title(t: [f64; 2]) -> String {
    let (x, y) = cm(t, false);
    format!(
        ", target ({}, {}) cm",
        super::tick(&((x * 10.0).round() / 10.0)),
        super::tick(&((y * 10.0).round() / 10.0))
    )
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

/// Pegs `(x, y, R)` (m) as filled disks to scale, outlined.
pub(crate) fn pegs<DB: DrawingBackend>(
    c: &mut Chart<DB>,
    pegs: &[[f64; 3]],
    mirror: bool,
) -> Result<()> {
    for &[x, y, r] in pegs {
        let outline: Vec<(f64, f64)> = (0..=72)
            .map(|k| {
                let a = (5.0 * k as f64).to_radians();
                cm([x + r * a.cos(), y + r * a.sin()], mirror)
            })
            .collect();
        c.draw_series(std::iter::once(Polygon::new(
            outline.clone(),
            crate::style::PEG.filled(),
        )))?;
        polyline(c, outline, BLACK.stroke_width(1), None)?;
    }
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
