//! Polylines on a chart: clipped to the chart's ranges (non-finite points
//! break them) and thinned to segments of a few pixels before drawing.

use super::axes::ChartOf;
use crate::error::Result;
use plotters::prelude::*;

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
}
