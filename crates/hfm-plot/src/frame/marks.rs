//! Marks on a chart: markers at data points (start, target, dots) and
//! direction arrows along a path.

use super::axes::Chart;
use crate::error::Result;
use plotters::prelude::*;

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
