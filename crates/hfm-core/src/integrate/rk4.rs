//! The classical fixed-step Runge-Kutta method of order 4 (Kutta 1901), for
//! real-time loops where every step must cost the same; dense output is the
//! cubic Hermite interpolant of the step ends.
//!
//! ```text
//!  0   |
//!  1/2 | 1/2
//!  1/2 | 0    1/2
//!  1   | 0    0    1
//!  ----+-------------------
//!      | 1/6  1/3  1/3  1/6
//! ```

use super::{clip_step, OdeSystem, Stats, Stepper};
use crate::error::{Error, Result};

/// Fixed-step RK4; all memory is allocated in [`Rk4::new`].
#[derive(Debug, Clone)]
pub struct Rk4 {
    h: f64,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    f: Vec<f64>,
    f_prev: Vec<f64>,
    k: [Vec<f64>; 3],
    tmp: Vec<f64>,
    t: f64,
    t_prev: f64,
    stats: Stats,
}

impl Rk4 {
    /// RK4 with step `h` (s) for systems of dimension `n`.
    pub fn new(n: usize, h: f64) -> Result<Self> {
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::InvalidOption {
                field: "step",
                value: h,
                requirement: "must be positive and finite (s)",
            });
        }
        let v = || vec![0.0; n];
        Ok(Self {
            h,
            y: v(),
            y_prev: v(),
            f: v(),
            f_prev: v(),
            k: [v(), v(), v()],
            tmp: v(),
            t: 0.0,
            t_prev: 0.0,
            stats: Stats::default(),
        })
    }
}

impl<S: OdeSystem> Stepper<S> for Rk4 {
    fn name(&self) -> &'static str {
        "rk4"
    }
    fn t(&self) -> f64 {
        self.t
    }
    fn y(&self) -> &[f64] {
        &self.y
    }
    fn t_prev(&self) -> f64 {
        self.t_prev
    }
    fn stats(&self) -> Stats {
        self.stats
    }
    fn next_step(&self) -> f64 {
        self.h
    }

    fn restart(&mut self, sys: &mut S, t: f64, y: &[f64]) {
        self.t = t;
        self.t_prev = t;
        self.y.copy_from_slice(y);
        self.y_prev.copy_from_slice(y);
        sys.rhs(t, y, &mut self.f);
        self.f_prev.copy_from_slice(&self.f);
        self.stats.evaluations += 1;
    }

    fn step(&mut self, sys: &mut S, t_limit: f64) -> Result<()> {
        let (h, lands) = clip_step(self.t, self.h, t_limit);
        let t0 = self.t;
        let n = self.y.len();
        let [k2, k3, k4] = &mut self.k;
        for i in 0..n {
            self.tmp[i] = self.y[i] + 0.5 * h * self.f[i];
        }
        sys.rhs(t0 + 0.5 * h, &self.tmp, k2);
        for i in 0..n {
            self.tmp[i] = self.y[i] + 0.5 * h * k2[i];
        }
        sys.rhs(t0 + 0.5 * h, &self.tmp, k3);
        for i in 0..n {
            self.tmp[i] = self.y[i] + h * k3[i];
        }
        sys.rhs(t0 + h, &self.tmp, k4);
        self.y_prev.copy_from_slice(&self.y);
        for i in 0..n {
            self.y[i] += h / 6.0 * (self.f[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        if self.y.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite { t: t0, h });
        }
        self.t_prev = t0;
        self.t = if lands { t_limit } else { t0 + h };
        std::mem::swap(&mut self.f, &mut self.f_prev);
        sys.rhs(self.t, &self.y, &mut self.f);
        self.stats.evaluations += 4;
        self.stats.steps += 1;
        Ok(())
    }

    fn dense_into(&mut self, _sys: &mut S, t: f64, out: &mut [f64]) {
        let h = self.t - self.t_prev;
        if h == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t_prev) / h;
        let (s2, s3) = (s * s, s * s * s);
        let (c00, c10, c01, c11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        for i in 0..out.len() {
            out[i] = c00 * self.y_prev[i]
                + c10 * h * self.f_prev[i]
                + c01 * self.y[i]
                + c11 * h * self.f[i];
        }
    }
}
