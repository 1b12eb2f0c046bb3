//! A square raster over the ideal workspace, for coverage (MODEL.md).

/// `size x size` cells over `[-radius, radius]^2`; row `j` is `y` from the
/// bottom, column `i` is `x` from the left.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// Cells across the diameter.
    pub size: usize,
    /// Radius of the ideal workspace, m.
    pub radius: f64,
    /// Covered cells, row-major.
    pub cells: Vec<bool>,
}

impl Raster {
    /// An empty raster.
    pub fn new(size: usize, radius: f64) -> Self {
        Self {
            size,
            radius,
            cells: vec![false; size * size],
        }
    }

    /// Cell width, m.
    pub fn cell(&self) -> f64 {
        2.0 * self.radius / self.size as f64
    }

    /// Centre of cell `(i, j)`, m.
    pub fn center(&self, i: usize, j: usize) -> [f64; 2] {
        let c = self.cell();
        [
            -self.radius + (i as f64 + 0.5) * c,
            -self.radius + (j as f64 + 0.5) * c,
        ]
    }

    /// Whether the centre of cell `(i, j)` lies in the ideal workspace.
    pub fn in_disk(&self, i: usize, j: usize) -> bool {
        let [x, y] = self.center(i, j);
        x.hypot(y) <= self.radius
    }

    fn cell_of(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let c = self.cell();
        let fi = ((p[0] + self.radius) / c).floor();
        let fj = ((p[1] + self.radius) / c).floor();
        let n = self.size as f64;
        (fi >= 0.0 && fj >= 0.0 && fi < n && fj < n).then_some((fi as usize, fj as usize))
    }

    /// Distance from the centre (the motor axis) to the nearest covered
    /// cell's centre, m (infinite when none is covered).
    pub fn core_radius(&self) -> f64 {
        (0..self.size * self.size)
            .filter(|&k| self.cells[k])
            .map(|k| {
                let [x, y] = self.center(k % self.size, k / self.size);
                x.hypot(y)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether the cell containing `p` is covered.
    pub fn covered_at(&self, p: [f64; 2]) -> bool {
        self.cell_of(p)
            .is_some_and(|(i, j)| self.cells[j * self.size + i])
    }

    /// Cover every cell whose centre lies in the triangle `abc` (edges included).
    pub fn fill_triangle(&mut self, a: [f64; 2], b: [f64; 2], c: [f64; 2]) {
        let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if area == 0.0 || !area.is_finite() {
            return;
        }
        let cw = self.cell();
        let lo = |v: f64| (((v + self.radius) / cw - 0.5).ceil().max(0.0)) as usize;
        let hi = |v: f64| {
            ((((v + self.radius) / cw - 0.5).floor()).min(self.size as f64 - 1.0)).max(-1.0)
        };
        let (x0, x1) = (a[0].min(b[0]).min(c[0]), a[0].max(b[0]).max(c[0]));
        let (y0, y1) = (a[1].min(b[1]).min(c[1]), a[1].max(b[1]).max(c[1]));
        let (i1, j1) = (hi(x1), hi(y1));
        if i1 < 0.0 || j1 < 0.0 {
            return;
        }
        let s = area.signum();
        let edge = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
            s * ((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))
        };
        for j in lo(y0)..=(j1 as usize) {
            for i in lo(x0)..=(i1 as usize) {
                let p = self.center(i, j);
                if edge(a, b, p) >= 0.0 && edge(b, c, p) >= 0.0 && edge(c, a, p) >= 0.0 {
                    self.cells[j * self.size + i] = true;
                }
            }
        }
    }

    /// Cover every cell a polyline passes through (sampled at a quarter cell).
    pub fn mark_polyline(&mut self, pts: &[[f64; 2]]) {
        let step = 0.25 * self.cell();
        if let Some(&p) = pts.first() {
            if let Some((i, j)) = self.cell_of(p) {
                self.cells[j * self.size + i] = true;
            }
        }
        for w in pts.windows(2) {
            let (p, q) = (w[0], w[1]);
            let len = (q[0] - p[0]).hypot(q[1] - p[1]);
            let k = ((len / step).ceil() as usize).max(1);
            for s in 1..=k {
                let u = s as f64 / k as f64;
                let r = [p[0] + u * (q[0] - p[0]), p[1] + u * (q[1] - p[1])];
                if let Some((i, j)) = self.cell_of(r) {
                    self.cells[j * self.size + i] = true;
                }
            }
        }
    }

    /// Cover what `other` covers (same geometry).
    pub fn union(&mut self, other: &Raster) {
        for (a, b) in self.cells.iter_mut().zip(&other.cells) {
            *a |= *b;
        }
    }

    /// Covered fraction of the cells whose centres lie within `radius` (m)
    /// of the motor axis.
    pub fn coverage_within(&self, radius: f64) -> f64 {
        let (mut inside, mut covered) = (0usize, 0usize);
        for j in 0..self.size {
            for i in 0..self.size {
                let [x, y] = self.center(i, j);
                if x.hypot(y) <= radius {
                    inside += 1;
                    covered += usize::from(self.cells[j * self.size + i]);
                }
            }
        }
        if inside == 0 {
            0.0
        } else {
            covered as f64 / inside as f64
        }
    }

    /// Covered cells inside the disk over all cells inside the disk.
    pub fn coverage(&self) -> f64 {
        self.coverage_within(self.radius)
    }

    /// The raster resampled in polar form: `nr x nphi` cells over radius
    /// `[0, R]` and polar angle `[0, 2 pi)` from the -y axis, counter-clockwise;
    /// row `k` is the radius, column `l` the angle.
    pub fn polar(&self, nr: usize, nphi: usize) -> Vec<bool> {
        let mut out = vec![false; nr * nphi];
        for k in 0..nr {
            let r = (k as f64 + 0.5) / nr as f64 * self.radius;
            for l in 0..nphi {
                let a = (l as f64 + 0.5) / nphi as f64 * std::f64::consts::TAU;
                out[k * nphi + l] = self.covered_at([r * a.sin(), -r * a.cos()]);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_filled_half_disk_covers_half() {
        let mut r = Raster::new(400, 1.0);
        // Fan of triangles over the upper half disk.
        let k = 2000;
        for s in 0..k {
            let a0 = std::f64::consts::PI * s as f64 / k as f64;
            let a1 = std::f64::consts::PI * (s + 1) as f64 / k as f64;
            r.fill_triangle([0.0, 0.0], [a0.cos(), a0.sin()], [a1.cos(), a1.sin()]);
        }
        assert!((r.coverage() - 0.5).abs() < 0.005, "{}", r.coverage());
    }

    #[test]
    fn a_polyline_marks_a_thin_band() {
        let mut r = Raster::new(100, 1.0);
        r.mark_polyline(&[[-0.5, 0.0], [0.5, 0.0]]);
        let n = r.cells.iter().filter(|&&c| c).count();
        assert!((50..=52).contains(&n), "{n}");
    }
}
