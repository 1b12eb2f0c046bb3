//! DOP853: the explicit Dormand-Prince 8(5,3) pair with its 7th-order dense
//! output and Hairer's stiffness test (Hairer-Norsett-Wanner I, Sec. II.10
//! and IV.2 of vol. II). Coefficients: [`super::dop853_tableau`].

use super::dop853_tableau::{A, C, D_DENSE, E3, E5, ROW_START};
use super::{
    clip_step, initial_step, min_step, OdeSystem, Stats, Stepper, Tolerances, FAC_MAX, SAFETY,
};
use crate::error::{Error, Result};

/// Exponents of the PI step-size controller (Gustafsson 1991; Hairer-Wanner
/// II, Eq. IV.2.43c): `h_new = h * safety * err^-ALPHA * err_old^BETA`, i.e.
/// `k_I = ALPHA - BETA = 0.04`, `k_P = BETA = 0.04`. dop853.f's
/// `ALPHA = 1/8 - 0.2 * 0.04`, `BETA = 0.04` rejected 17-30 % of the steps of
/// the spinning rig (its step sits on the stability boundary of the whip
/// oscillation); these reject 2-3.4 % there at the default rtol 1e-9, under 3 %
/// tighter and up to 12 % at 1e-3..1e-7, for about as many evaluations (README,
/// "Accuracy at every tolerance").
const ALPHA: f64 = 0.08;
const BETA: f64 = 0.04;

/// The DOP853 integrator; all memory is allocated in [`Dop853::new`].
#[derive(Debug, Clone)]
pub struct Dop853 {
    tol: Tolerances,
    n: usize,
    /// Leading angle components ([`OdeSystem::periodic`]).
    periodic: usize,
    /// Stage derivatives `k_0..k_15`, stage-major.
    k: Vec<f64>,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    y_new: Vec<f64>,
    y_stage: Vec<f64>,
    /// The stage-11 state (c = 1), for the stiffness test.
    y_last_stage: Vec<f64>,
    cont: Vec<f64>,
    t: f64,
    t_prev: f64,
    h: f64,
    h_last: f64,
    /// `k_0` holds `f(t, y)` (fresh after a restart).
    k0_fresh: bool,
    dense_ready: bool,
    stiff_count: u32,
    nonstiff_count: u32,
    stiff: bool,
    /// Error of the last accepted step, for the PI controller.
    err_old: f64,
    stats: Stats,
}

impl Dop853 {
    /// An integrator for systems of dimension `n`.
    pub fn new(n: usize, tol: Tolerances) -> Self {
        Self {
            tol,
            n,
            periodic: 0,
            k: vec![0.0; 16 * n],
            y: vec![0.0; n],
            y_prev: vec![0.0; n],
            y_new: vec![0.0; n],
            y_stage: vec![0.0; n],
            y_last_stage: vec![0.0; n],
            cont: vec![0.0; 8 * n],
            t: 0.0,
            t_prev: 0.0,
            h: 0.0,
            h_last: 0.0,
            k0_fresh: false,
            dense_ready: false,
            stiff_count: 0,
            nonstiff_count: 0,
            stiff: false,
            err_old: 1e-4,
            stats: Stats::default(),
        }
    }

    /// `Y_s = from + h sum_j a_sj k_j`, then `k_s = f(t0 + c_s h, Y_s)`,
    /// each term added in the tableau's order (the same bits as one axpy
    /// per term). For a dimension `DIM` known when compiling (the paper's
    /// rig: 6, see [`Dop853::step_of`]) the whole of `Y_s` is held in
    /// registers; otherwise (`DIM = 0`) pairs of components are.
    #[inline(always)]
    fn stage<S: OdeSystem, const DIM: usize>(
        &mut self,
        sys: &mut S,
        s: usize,
        t0: f64,
        h: f64,
        from: &[f64],
    ) {
        let n = if DIM > 0 { DIM } else { self.n };
        let row = &A[ROW_START[s]..ROW_START[s + 1]];
        let k = &self.k[..];
        let y = &mut self.y_stage[..n];
        if DIM > 0 {
            let mut acc = [0.0f64; DIM];
            acc.copy_from_slice(&from[..DIM]);
            for &(_, j, a) in row {
                let ha = h * a;
                let kj = &k[j * DIM..j * DIM + DIM];
                for c in 0..DIM {
                    acc[c] += ha * kj[c];
                }
            }
            y.copy_from_slice(&acc);
        } else {
            let mut i = 0;
            for (yc, fc) in y.chunks_exact_mut(2).zip(from.chunks_exact(2)) {
                let (mut y0, mut y1) = (fc[0], fc[1]);
                for &(_, j, a) in row {
                    let ha = h * a;
                    let kj = &k[j * n + i..j * n + i + 2];
                    y0 += ha * kj[0];
                    y1 += ha * kj[1];
                }
                yc[0] = y0;
                yc[1] = y1;
                i += 2;
            }
            if n % 2 == 1 {
                let mut acc = from[n - 1];
                for &(_, j, a) in row {
                    acc += h * a * k[j * n + n - 1];
                }
                y[n - 1] = acc;
            }
        }
        let (_, rest) = self.k.split_at_mut(s * n);
        sys.rhs(t0 + C[s] * h, &self.y_stage, &mut rest[..n]);
        self.stats.evaluations += 1;
    }

    /// Hairer's test: `h |lambda| ~ h |f(y_new) - f(Y_11)| / |y_new - Y_11| > 6.1`
    /// on 15 accepted steps with no run of 6 non-stiff steps between them.
    fn stiffness_test(&mut self, h: f64) {
        let n = self.n;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            num += (self.k[12 * n + i] - self.k[11 * n + i]).powi(2);
            den += (self.y_new[i] - self.y_last_stage[i]).powi(2);
        }
        if den > 0.0 && h * (num / den).sqrt() > 6.1 {
            self.nonstiff_count = 0;
            self.stiff_count += 1;
            if self.stiff_count >= 15 {
                self.stiff = true;
            }
        } else {
            self.nonstiff_count += 1;
            if self.nonstiff_count >= 6 {
                self.stiff_count = 0;
            }
        }
    }

    /// Forget the stiffness test's history (after `auto` found the step
    /// limited by an oscillation, not by a decaying mode).
    pub fn reset_stiffness(&mut self) {
        self.stiff = false;
        self.stiff_count = 0;
        self.nonstiff_count = 0;
    }

    /// Set the step size to try next (e.g. when taking over from another method).
    pub fn set_step(&mut self, h: f64) {
        self.h = h;
    }

    /// One step ([`Stepper::step`]) for the dimension `DIM`, or any with
    /// `DIM = 0`: with the loops' length known to the compiler, the paper's
    /// rig takes 248 us per first cycle instead of 270 (criterion
    /// `first_cycle`), bit for bit the same.
    #[inline(always)]
    fn step_of<S: OdeSystem, const DIM: usize>(&mut self, sys: &mut S, t_limit: f64) -> Result<()> {
        let n = if DIM > 0 { DIM } else { self.n };
        if !self.k0_fresh {
            // FSAL: the last step's f(t + h, y_new) is this step's k_0.
            let (head, tail) = self.k.split_at_mut(12 * n);
            head[..n].copy_from_slice(&tail[..n]);
        }
        self.k0_fresh = true;
        let mut rejected = false;
        let limit = self.tol.h_max.min(sys.step_limit(self.t, &self.y));
        loop {
            let h_try = self.h.min(limit);
            let (h, lands) = clip_step(self.t, h_try, t_limit);
            if h < min_step(self.t) {
                return Err(Error::StepUnderflow { t: self.t, h });
            }
            let t0 = self.t;
            let y0 = std::mem::take(&mut self.y);
            for s in 1..12 {
                self.stage::<S, DIM>(sys, s, t0, h, &y0);
                if s == 11 {
                    self.y_last_stage[..n].copy_from_slice(&self.y_stage[..n]);
                }
            }
            // The 8th-order solution (row 12 of A are the weights).
            self.stage::<S, DIM>(sys, 12, t0, h, &y0);
            self.y_new[..n].copy_from_slice(&self.y_stage[..n]);
            self.y = y0;
            // Error estimate: err = |h| e5^2 / sqrt(N (e5^2 + 0.01 e3^2)) (dop853.f).
            let (mut e5, mut e3) = (0.0, 0.0);
            for i in 0..n {
                let (mut s5, mut s3) = (0.0, 0.0);
                for j in 0..12 {
                    let kj = self.k[j * n + i];
                    s5 += E5[j] * kj;
                    s3 += E3[j] * kj;
                }
                let sc = self.tol.weight(i, self.periodic, self.y[i], self.y_new[i]);
                e5 += (s5 / sc).powi(2);
                e3 += (s3 / sc).powi(2);
            }
            let mut deno = e5 + 0.01 * e3;
            if deno <= 0.0 {
                deno = 1.0;
            }
            // An overflow anywhere in it is a rejection: `N deno` overflowed
            // at e5 ~ 4e307 .. 1e308, giving err = 0 and accepting a step
            // that blew up (a stage deep in a stiff contact: 1e289 rad/s,
            // issue 16's README example of `hfm reach` among a peg). The
            // formula itself is kept, so that every other step is bit for
            // bit what it was.
            let nd = n as f64 * deno;
            let err = h.abs() * e5 / nd.sqrt();
            let overflow = !(e5.is_finite() && e3.is_finite() && nd.is_finite());
            if overflow || !err.is_finite() || self.y_new.iter().any(|v| !v.is_finite()) {
                self.stats.rejected += 1;
                self.h = h * 0.25;
                if self.h < min_step(self.t) {
                    return Err(Error::NonFinite { t: self.t, h });
                }
                rejected = true;
                continue;
            }
            // PI step-size control (see ALPHA, BETA).
            let fac = SAFETY * err.max(1e-12).powf(-ALPHA) * self.err_old.powf(BETA);
            if err <= 1.0 {
                self.err_old = err.max(1e-4);
                self.stats.steps += 1;
                self.stiffness_test(h);
                self.t_prev = self.t;
                self.y_prev[..n].copy_from_slice(&self.y[..n]);
                self.y[..n].copy_from_slice(&self.y_new[..n]);
                self.t = if lands { t_limit } else { t0 + h };
                self.h_last = h;
                // No growth right after a rejection (Hairer-Norsett-Wanner I, Sec. II.4).
                let grow = if rejected { 1.0 } else { FAC_MAX };
                self.h = h * fac.clamp(1.0 / 3.0, grow);
                if lands && !rejected {
                    // A step shortened to land on t_limit says nothing against the longer one.
                    self.h = self.h.max(h_try);
                }
                self.k0_fresh = false;
                self.dense_ready = false;
                return Ok(());
            }
            self.stats.rejected += 1;
            rejected = true;
            // After a rejection only the plain I-controller, and no growth.
            self.h = h * (SAFETY * err.powf(-1.0 / 8.0)).clamp(1.0 / 3.0, 1.0);
        }
    }
}

impl<S: OdeSystem> Stepper<S> for Dop853 {
    fn name(&self) -> &'static str {
        "dop853"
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
    fn stiff(&self) -> bool {
        self.stiff
    }

    fn restart(&mut self, sys: &mut S, t: f64, y: &[f64]) {
        let n = self.n;
        self.periodic = sys.periodic();
        self.t = t;
        self.t_prev = t;
        self.y.copy_from_slice(y);
        sys.rhs(t, y, &mut self.k[..n]);
        self.stats.evaluations += 1;
        self.k0_fresh = true;
        self.dense_ready = false;
        if self.h <= 0.0 {
            self.h = match self.tol.h_init {
                Some(h) => h,
                None => {
                    let (f0, rest) = self.k.split_at_mut(n);
                    let (sy, sf) = rest.split_at_mut(n);
                    self.stats.evaluations += 1;
                    initial_step(sys, &self.tol, 8, t, y, f0, sy, &mut sf[..n])
                }
            };
        }
    }

    fn step(&mut self, sys: &mut S, t_limit: f64) -> Result<()> {
        if self.n == 6 {
            self.step_of::<S, 6>(sys, t_limit)
        } else {
            self.step_of::<S, 0>(sys, t_limit)
        }
    }

    fn dense_into(&mut self, sys: &mut S, t: f64, out: &mut [f64]) {
        let n = self.n;
        let h = self.h_last;
        if h == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        if !self.dense_ready {
            let y_prev = std::mem::take(&mut self.y_prev);
            for s in 13..16 {
                self.stage::<S, 0>(sys, s, self.t_prev, h, &y_prev);
            }
            self.y_prev = y_prev;
            let (c, k) = (&mut self.cont, &self.k);
            for i in 0..n {
                let d = self.y[i] - self.y_prev[i];
                let bspl = h * k[i] - d;
                c[i] = self.y_prev[i];
                c[n + i] = d;
                c[2 * n + i] = bspl;
                c[3 * n + i] = d - h * k[12 * n + i] - bspl;
                for (r, row) in D_DENSE.iter().enumerate() {
                    let mut s = 0.0;
                    for (j, &dj) in row.iter().enumerate() {
                        if dj != 0.0 {
                            s += dj * k[j * n + i];
                        }
                    }
                    c[(4 + r) * n + i] = h * s;
                }
            }
            self.dense_ready = true;
        }
        let s = (t - self.t_prev) / h;
        let s1 = 1.0 - s;
        let c = &self.cont;
        for i in 0..n {
            let at = |r: usize| c[r * n + i];
            out[i] = at(0)
                + s * (at(1)
                    + s1 * (at(2)
                        + s * (at(3) + s1 * (at(4) + s * (at(5) + s1 * (at(6) + s * at(7)))))));
        }
    }
}
