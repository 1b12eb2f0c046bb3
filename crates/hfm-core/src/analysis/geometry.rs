//! Plane geometry of TCP paths: the nearest point of a segment or a polyline.

/// The point of the segment `a`-`b` nearest to `p`: its parameter `w` in
/// `[0, 1]` (`a + w (b - a)`) and the point itself. A degenerate segment
/// (`a == b`) gives `w = 0`.
#[inline]
pub fn nearest_on_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, [f64; 2]) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let w = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (w, [a[0] + w * dx, a[1] + w * dy])
}

/// Distance from `p` to the segment `a`-`b`, m.
#[inline]
pub fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let q = nearest_on_segment(p, a, b).1;
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Distance from `p` to the polyline through `points` (its segments, not
/// only its vertices); one point: the distance to it; none: infinity.
pub fn polyline_distance(p: [f64; 2], points: impl IntoIterator<Item = [f64; 2]>) -> f64 {
    let mut it = points.into_iter();
    let Some(mut a) = it.next() else {
        return f64::INFINITY;
    };
    let mut best = (p[0] - a[0]).hypot(p[1] - a[1]);
    for b in it {
        best = best.min(segment_distance(p, a, b));
        a = b;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_and_polyline_distances() {
        // Perpendicular foot inside, beyond either end, degenerate segment.
        assert_eq!(
            nearest_on_segment([1.0, 1.0], [0.0, 0.0], [2.0, 0.0]),
            (0.5, [1.0, 0.0])
        );
        assert_eq!(segment_distance([3.0, 4.0], [-1.0, 0.0], [0.0, 0.0]), 5.0);
        assert_eq!(segment_distance([-4.0, 3.0], [0.0, 0.0], [2.0, 0.0]), 5.0);
        assert_eq!(
            nearest_on_segment([5.0, 5.0], [1.0, 1.0], [1.0, 1.0]).0,
            0.0
        );
        // An L-shaped polyline: the corner region and a leg.
        let l = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]];
        assert_eq!(polyline_distance([1.0, 0.5], l), 0.5);
        assert_eq!(polyline_distance([3.0, 1.0], l), 1.0);
        assert_eq!(polyline_distance([5.0, 4.0], l), 13f64.sqrt());
        assert_eq!(polyline_distance([3.0, 4.0], [[0.0, 0.0]]), 5.0);
        assert_eq!(polyline_distance([0.0, 0.0], []), f64::INFINITY);
    }
}
