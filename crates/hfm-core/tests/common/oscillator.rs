//! A damped harmonic oscillator `x'' + c x' + w0^2 x = 0` as a [`Mechanical`]
//! system that is not the chain, with its exact solution.
#![allow(dead_code)]

use hfm_core::integrate::{Mechanical, OdeSystem};

/// `y = [x, v]`; the damping `c` (1/s) is what the implicit method takes implicitly.
#[derive(Debug, Clone, Copy)]
pub struct Oscillator {
    /// Natural angular frequency, rad/s.
    pub w0: f64,
    /// Damping, 1/s.
    pub c: f64,
}

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -self.w0 * self.w0 * y[0] - self.c * y[1];
    }
}

impl Mechanical for Oscillator {
    /// `(1 + hg c) a = -w0^2 q - c v_star`.
    fn stage_accel(
        &mut self,
        _t: f64,
        q: &[f64],
        _v_stage: &[f64],
        v_star: &[f64],
        hg: f64,
        a: &mut [f64],
    ) {
        a[0] = (-self.w0 * self.w0 * q[0] - self.c * v_star[0]) / (1.0 + hg * self.c);
    }
    fn damped_solve(&mut self, _q: &[f64], v: &[f64], hg: f64, out: &mut [f64]) {
        out[0] = self.c * v[0] / (1.0 + hg * self.c);
    }
}

impl Oscillator {
    /// The exact `[x, v]` at `t` from `[x0, v0]` at 0: the roots of
    /// `r^2 + c r + w0^2 = 0` (complex when under-damped).
    pub fn exact(&self, y0: [f64; 2], t: f64) -> [f64; 2] {
        let [x0, v0] = y0;
        let s = 0.5 * self.c;
        let disc = s * s - self.w0 * self.w0;
        if disc < 0.0 {
            let wd = (-disc).sqrt();
            let (a, b) = (x0, (v0 + s * x0) / wd);
            let (sn, cs) = (wd * t).sin_cos();
            let e = (-s * t).exp();
            let x = e * (a * cs + b * sn);
            let v = e * (-s * (a * cs + b * sn) + wd * (-a * sn + b * cs));
            [x, v]
        } else {
            let q = disc.sqrt();
            let (r1, r2) = (-s + q, -s - q);
            let b = (v0 - r1 * x0) / (r2 - r1);
            let a = x0 - b;
            let (e1, e2) = ((r1 * t).exp(), (r2 * t).exp());
            [a * e1 + b * e2, a * r1 * e1 + b * r2 * e2]
        }
    }

    /// Damped angular frequency `sqrt(w0^2 - c^2/4)` (under-damped only), rad/s.
    pub fn damped_frequency(&self) -> f64 {
        (self.w0 * self.w0 - 0.25 * self.c * self.c).sqrt()
    }
}
