//! An L-stable, stiffly accurate SDIRK method of order 4 with an embedded
//! order-3 estimate (Hairer-Wanner, *Solving ODEs II*, 2nd ed. 1996, Table IV.6.5),
//! specialised to mechanical systems whose stiffness is a linear damping.
//!
//! ```text
//!  1/4   | 1/4
//!  3/4   | 1/2        1/4
//!  11/20 | 17/50      -1/25      1/4
//!  1/2   | 371/1360   -137/2720  15/544   1/4
//!  1     | 25/24      -49/48     125/16   -85/12  1/4
//!  ------+-------------------------------------------
//!  b     | 25/24      -49/48     125/16   -85/12  1/4
//!  bhat  | 59/48      -17/96     225/32   -85/12  0
//! ```
//!
//! Each stage solves `Y_i = y* + h gamma f(Y_i)`. For `q' = v, v' = a(q, v)`
//! the position part is linear, `Q = q* + hg V`, and the unknown is the stage
//! acceleration `A`, with `V = v* + hg A`. The iteration
//! `(M(Q) + hg B) A_new = F(Q, V(A)) - B v*` ([`super::Mechanical::stage_accel`])
//! treats the damping - the stiff part - exactly and lags only the inertia and
//! centrifugal terms, which are not stiff; each iteration is one O(N)
//! articulated-body pass. The error estimate is filtered by
//! `(I - hg J_B)^{-1}` with the damping Jacobian `J_B` (Hairer-Wanner II, Sec.
//! IV.8), so the stiff components do not inflate it. Dense output is the
//! quintic (positions) and cubic (rates) Hermite interpolant of the step ends.

use super::{
    clip_step, min_step, weighted_rms, Mechanical, Stats, Stepper, Tolerances, FAC_MIN, SAFETY,
};
use crate::error::{Error, Result};

const GAMMA: f64 = 0.25;
const STAGES: usize = 5;
const C: [f64; STAGES] = [0.25, 0.75, 11.0 / 20.0, 0.5, 1.0];
const A: [[f64; STAGES]; STAGES] = [
    [0.25, 0.0, 0.0, 0.0, 0.0],
    [0.5, 0.25, 0.0, 0.0, 0.0],
    [17.0 / 50.0, -1.0 / 25.0, 0.25, 0.0, 0.0],
    [371.0 / 1360.0, -137.0 / 2720.0, 15.0 / 544.0, 0.25, 0.0],
    [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0, 0.25],
];
/// `b - bhat`: weights of the error estimate.
const E: [f64; STAGES] = [
    25.0 / 24.0 - 59.0 / 48.0,
    -49.0 / 48.0 + 17.0 / 96.0,
    125.0 / 16.0 - 225.0 / 32.0,
    0.0,
    0.25,
];
/// Largest iterations per stage, and the contraction demanded.
const MAX_ITER: u32 = 12;
const KAPPA: f64 = 0.01;
const FAC_MAX: f64 = 5.0;

/// The SDIRK4 integrator; all memory is allocated in [`Sdirk4::new`].
#[derive(Debug, Clone)]
pub struct Sdirk4 {
    tol: Tolerances,
    n: usize,
    /// Leading angle components ([`super::OdeSystem::periodic`]).
    periodic: usize,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    a: Vec<f64>,
    a_prev: Vec<f64>,
    sv: Vec<f64>,
    sa: Vec<f64>,
    q_star: Vec<f64>,
    v_star: Vec<f64>,
    q_st: Vec<f64>,
    v_st: Vec<f64>,
    a_new: Vec<f64>,
    err: Vec<f64>,
    filt: Vec<f64>,
    scratch: Vec<f64>,
    t: f64,
    t_prev: f64,
    h: f64,
    h_last: f64,
    stats: Stats,
}

impl Sdirk4 {
    /// An integrator for mechanical systems with `n` coordinates (state `2 n`).
    pub fn new(n: usize, tol: Tolerances) -> Self {
        let v = || vec![0.0; n];
        Self {
            tol,
            n,
            periodic: 0,
            y: vec![0.0; 2 * n],
            y_prev: vec![0.0; 2 * n],
            a: v(),
            a_prev: v(),
            sv: vec![0.0; STAGES * n],
            sa: vec![0.0; STAGES * n],
            q_star: v(),
            v_star: v(),
            q_st: v(),
            v_st: v(),
            a_new: v(),
            err: vec![0.0; 2 * n],
            filt: v(),
            scratch: vec![0.0; 2 * n],
            t: 0.0,
            t_prev: 0.0,
            h: 0.0,
            h_last: 0.0,
            stats: Stats::default(),
        }
    }

    /// Set the step size to try next (e.g. when taking over from another method).
    pub fn set_step(&mut self, h: f64) {
        self.h = h;
    }

    /// Solve stage `i`; `false` when the iteration does not contract.
    fn solve_stage<S: Mechanical>(&mut self, sys: &mut S, i: usize, t0: f64, h: f64) -> bool {
        let n = self.n;
        let hg = h * GAMMA;
        let (q0, v0) = self.y.split_at(n);
        for r in 0..n {
            let (mut dq, mut dv) = (0.0, 0.0);
            for j in 0..i {
                dq += A[i][j] * self.sv[j * n + r];
                dv += A[i][j] * self.sa[j * n + r];
            }
            self.q_star[r] = q0[r] + h * dq;
            self.v_star[r] = v0[r] + h * dv;
        }
        // Start from the last stage's acceleration (or the step's first).
        let guess = if i == 0 {
            &self.a[..]
        } else {
            &self.sa[(i - 1) * n..i * n]
        };
        let mut acc = std::mem::take(&mut self.a_new);
        acc.copy_from_slice(guess);
        let mut prev_norm = f64::INFINITY;
        let mut converged = false;
        for it in 0..MAX_ITER {
            for r in 0..n {
                self.v_st[r] = self.v_star[r] + hg * acc[r];
                self.q_st[r] = self.q_star[r] + hg * self.v_st[r];
            }
            let out = &mut self.scratch[..n];
            sys.stage_accel(t0 + C[i] * h, &self.q_st, &self.v_st, &self.v_star, hg, out);
            self.stats.evaluations += 1;
            self.stats.iterations += 1;
            // Size of the change in the stage values, in units of the tolerance.
            let mut s = 0.0;
            for r in 0..n {
                let d = out[r] - acc[r];
                let sq = self.tol.weight(r, self.periodic, self.q_st[r], self.q_st[r]);
                let sv = self.tol.scale(self.v_st[r], self.v_st[r]);
                s += (hg * d / sv).powi(2) + (hg * hg * d / sq).powi(2);
                acc[r] = out[r];
            }
            let norm = (s / (2 * n) as f64).sqrt();
            if !norm.is_finite() {
                break;
            }
            if norm <= 1e-3 * KAPPA {
                converged = true;
                break;
            }
            if it > 0 {
                let rate = norm / prev_norm;
                if rate >= 0.95 {
                    break;
                }
                if rate / (1.0 - rate) * norm <= KAPPA {
                    converged = true;
                    break;
                }
            }
            prev_norm = norm;
        }
        if converged {
            for r in 0..n {
                self.sa[i * n + r] = acc[r];
                self.sv[i * n + r] = self.v_star[r] + hg * acc[r];
            }
        }
        self.a_new = acc;
        converged
    }
}

impl<S: Mechanical> Stepper<S> for Sdirk4 {
    fn name(&self) -> &'static str {
        "sdirk4"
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
        let n = self.n;
        self.periodic = sys.periodic();
        self.t = t;
        self.t_prev = t;
        self.y.copy_from_slice(y);
        self.y_prev.copy_from_slice(y);
        sys.rhs(t, y, &mut self.scratch);
        self.stats.evaluations += 1;
        self.a.copy_from_slice(&self.scratch[n..]);
        self.a_prev.copy_from_slice(&self.a);
        self.h_last = 0.0;
        if self.h <= 0.0 {
            self.h = self.tol.h_init.unwrap_or(1e-4).min(self.tol.h_max);
        }
    }

    fn step(&mut self, sys: &mut S, t_limit: f64) -> Result<()> {
        let n = self.n;
        let mut rejected = false;
        let mut failures = 0;
        loop {
            let h_try = self.h.min(self.tol.h_max);
            let (h, lands) = clip_step(self.t, h_try, t_limit);
            if h < min_step(self.t) {
                return Err(Error::StepUnderflow { t: self.t, h });
            }
            let t0 = self.t;
            let mut ok = true;
            for i in 0..STAGES {
                if !self.solve_stage(sys, i, t0, h) {
                    ok = false;
                    break;
                }
            }
            if !ok {
                self.stats.rejected += 1;
                failures += 1;
                if failures > 30 {
                    return Err(Error::NewtonFailure { t: t0, h });
                }
                self.h = h * 0.3;
                rejected = true;
                continue;
            }
            // Stiffly accurate: y_{n+1} is the last stage.
            let hg = h * GAMMA;
            let last = (STAGES - 1) * n;
            for r in 0..n {
                let v_new = self.sv[last + r];
                // q_{n+1} = q* + hg V_5 with q* of the last stage.
                self.scratch[r] = self.q_star[r] + hg * v_new;
                self.scratch[n + r] = v_new;
                let (mut eq, mut ev) = (0.0, 0.0);
                for j in 0..STAGES {
                    eq += E[j] * self.sv[j * n + r];
                    ev += E[j] * self.sa[j * n + r];
                }
                self.err[r] = h * eq;
                self.err[n + r] = h * ev;
            }
            // Filter: z_v = (M + hg B)^{-1} M e_v = e_v - hg (M + hg B)^{-1} B e_v.
            sys.damped_solve(&self.scratch[..n], &self.err[n..], hg, &mut self.filt);
            self.stats.evaluations += 1;
            for r in 0..n {
                self.err[n + r] -= hg * self.filt[r];
                self.err[r] += hg * self.err[n + r];
            }
            let err = weighted_rms(&self.tol, self.periodic, &self.err, &self.y, &self.scratch);
            if !err.is_finite() {
                self.stats.rejected += 1;
                self.h = h * 0.25;
                rejected = true;
                continue;
            }
            let fac = SAFETY * err.max(1e-10).powf(-0.25);
            if err <= 1.0 {
                self.stats.steps += 1;
                self.t_prev = t0;
                self.y_prev.copy_from_slice(&self.y);
                self.y.copy_from_slice(&self.scratch);
                std::mem::swap(&mut self.a_prev, &mut self.a);
                self.a.copy_from_slice(&self.sa[last..last + n]);
                self.t = if lands { t_limit } else { t0 + h };
                self.h_last = h;
                let grow = if rejected { 1.0 } else { FAC_MAX };
                self.h = h * fac.clamp(FAC_MIN, grow);
                if lands && !rejected {
                    self.h = self.h.max(h_try);
                }
                return Ok(());
            }
            self.stats.rejected += 1;
            rejected = true;
            self.h = h * fac.max(FAC_MIN);
        }
    }

    fn dense_into(&mut self, _sys: &mut S, t: f64, out: &mut [f64]) {
        let n = self.n;
        let h = self.h_last;
        if h == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t_prev) / h;
        let (s2, s3) = (s * s, s * s * s);
        let (s4, s5) = (s3 * s, s3 * s2);
        // Quintic Hermite basis (value, slope, curvature at both ends).
        let h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5;
        let h1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5;
        let h2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5;
        let h3 = 0.5 * s3 - s4 + 0.5 * s5;
        let h4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5;
        let h5 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5;
        // Cubic Hermite basis (value, slope at both ends).
        let c00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let c10 = s3 - 2.0 * s2 + s;
        let c01 = -2.0 * s3 + 3.0 * s2;
        let c11 = s3 - s2;
        let (y0, y1) = (&self.y_prev, &self.y);
        for r in 0..n {
            let (q0, v0, a0) = (y0[r], y0[n + r], self.a_prev[r]);
            let (q1, v1, a1) = (y1[r], y1[n + r], self.a[r]);
            out[r] =
                h0 * q0 + h1 * h * v0 + h2 * h * h * a0 + h3 * h * h * a1 + h4 * h * v1 + h5 * q1;
            out[n + r] = c00 * v0 + c10 * h * a0 + c01 * v1 + c11 * h * a1;
        }
    }
}
