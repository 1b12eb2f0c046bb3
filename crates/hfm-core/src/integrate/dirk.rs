//! L-stable, stiffly accurate diagonally implicit Runge-Kutta methods with an
//! embedded estimate ([`super::dirk_tableau`]: SDIRK4, order 4, and
//! ESDIRK5(4)7L\[2\]SA2, order 5 with an explicit first stage), specialised to
//! mechanical systems whose stiffness is a linear damping.
//!
//! Each stage solves `Y_i = y* + h gamma f(Y_i)`. For `q' = v, v' = a(q, v)`
//! the position part is linear, `Q = q* + hg V`, and the unknown is the stage
//! acceleration `A`, with `V = v* + hg A`. The damping-implicit map
//! `Phi(A) = (M(Q) + hg B)^{-1} (F(Q, V(A)) - B v*)`
//! ([`super::Mechanical::stage_accel`], one O(N) articulated-body pass) has
//! the stage solution as its fixed point. It is solved by Newton's method on
//! `A - Phi(A) = 0`, whose Jacobian `I - Phi'(A)` is `(M + hg B)^{-1}` times the
//! Jacobian of the whole stage equation (inertia, centrifugal, configuration
//! and damping terms; Hairer-Wanner II, Sec. IV.8): each Newton system is
//! solved by GMRES ([`super::krylov`]) with products by directional
//! differences of `Phi`, one O(N) pass each. Since `Phi` takes the stiff
//! damping exactly, one or two products suffice, and the iteration converges
//! quadratically where the plain fixed-point iteration of `Phi` would crawl or
//! diverge (`h |dF/dv| / m ~ 1`). A stage is accepted when the last update is
//! below [`KAPPA`] in units of the tolerance, after a Newton step or with
//! the fixed-point update contracting by 10x (so the error left is below 1e-4
//! of the tolerance; at 1e-2 the ropes erred 4-9x more at the same steps). An
//! earlier version stopped its plain iteration on an estimate of 1e-2 of the
//! tolerance, and its iteration error, multiplied by the tableau's large
//! coefficients (`125/16`, `85/12`), added up to 100x the tolerance over a run.
//! ESDIRK5, whose coefficients are moderate, stops instead when the error left
//! after a contracting fixed-point update (`rho / (1 - rho)` times it) is below
//! the same 1e-4 of the tolerance ([`Tableau::stop_on_error_left`]): 15 % fewer
//! evaluations on the springy 10-link chain, at the same error.
//!
//! The embedded error estimate is filtered by `(I - hg J)^{-1}` with the full
//! Jacobian `J` at the step's end (Hairer-Wanner II, Sec. IV.8, Eq. 8.19), so
//! that stiff components do not inflate it (with only its damping part where
//! the fixed-point update contracts by 10x: the rest changes it by < 10 %).
//! For `J = [[0, I], [a_q, a_v]]` the filter is `z_q = e_q + hg z_v` with
//! `(I - hg a_v - hg^2 a_q) z_v = e_v + hg a_q e_q`, solved the same way
//! (SDIRK4 only: ESDIRK5's embedded method is L-stable, and its estimate is
//! scaled instead, [`Tableau::estimate_factor`]).
//! ESDIRK5's first stage is explicit: the state and acceleration at the
//! step's start, which the last (stiffly accurate) stage of the step before
//! gives. Dense output is the quintic (positions) and cubic (rates) Hermite
//! interpolant of the step ends.

use super::dirk_tableau::{Tableau, MAX_STAGES};
use super::krylov::{norm, Gmres};
use super::{
    clip_step, min_step, weighted_rms, Mechanical, Stats, Stepper, Tolerances, FAC_MIN, SAFETY,
};
use crate::error::{Error, Result};

/// Most Newton iterations per stage.
const MAX_ITER: u32 = 10;
/// A stage is converged when its last update, in units of the tolerance
/// (`hg dA` against the rates' weights, `hg^2 dA` against the angles'), is
/// below this.
const KAPPA: f64 = 1e-3;
/// Largest contraction per iteration of the plain fixed-point update
/// `A <- Phi(A)` at which it is used instead of a Newton step: there the
/// Newton correction `(I - Phi')^{-1}` differs from `I` by less than 10 %, and
/// the update costs one pass instead of one plus the GMRES products.
const RHO_FIXED_POINT: f64 = 0.1;
/// Relative residual at which GMRES stops (inexact Newton forcing term).
const ETA: f64 = 1e-2;
const FAC_MAX: f64 = 5.0;

/// A DIRK integrator; all memory is allocated in its constructor.
#[derive(Debug, Clone)]
pub struct Dirk {
    tab: Tableau,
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
    /// A perturbed iterate, for the directional differences of `Phi`.
    a_pert: Vec<f64>,
    /// `Phi` at the current iterate.
    phi: Vec<f64>,
    /// The iterate at which `phi` was last evaluated.
    phi_at: Vec<f64>,
    /// The Newton iterate of the stage being solved.
    iterate: Vec<f64>,
    /// Last observed contraction of the fixed-point update.
    rate: f64,
    /// `Phi` at the perturbed iterate `a_pert`.
    phi_p: Vec<f64>,
    /// The residual `Phi(A) - A`.
    res: Vec<f64>,
    err: Vec<f64>,
    filt: Vec<f64>,
    scratch: Vec<f64>,
    /// State and derivative scratch of size `2 n` for the filter's products.
    y_p: Vec<f64>,
    f_p: Vec<f64>,
    gmres: Gmres,
    t: f64,
    t_prev: f64,
    h: f64,
    h_last: f64,
    stats: Stats,
}

impl Dirk {
    /// SDIRK4 for mechanical systems with `n` coordinates (state `2 n`).
    pub fn sdirk4(n: usize, tol: Tolerances) -> Self {
        Self::with_tableau(n, tol, Tableau::sdirk4())
    }

    /// ESDIRK5(4)7L\[2\]SA2 for mechanical systems with `n` coordinates.
    pub fn esdirk5(n: usize, tol: Tolerances) -> Self {
        Self::with_tableau(n, tol, Tableau::esdirk5())
    }

    /// An integrator running the tableau `tab`.
    fn with_tableau(n: usize, tol: Tolerances, tab: Tableau) -> Self {
        let v = || vec![0.0; n];
        Self {
            tab,
            tol,
            n,
            periodic: 0,
            y: vec![0.0; 2 * n],
            y_prev: vec![0.0; 2 * n],
            a: v(),
            a_prev: v(),
            sv: vec![0.0; tab.stages * n],
            sa: vec![0.0; tab.stages * n],
            q_star: v(),
            v_star: v(),
            q_st: v(),
            v_st: v(),
            a_pert: v(),
            phi: v(),
            phi_at: v(),
            iterate: v(),
            rate: 0.0,
            phi_p: v(),
            res: v(),
            err: vec![0.0; 2 * n],
            filt: v(),
            scratch: vec![0.0; 2 * n],
            y_p: vec![0.0; 2 * n],
            f_p: vec![0.0; 2 * n],
            gmres: Gmres::new(n),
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

    /// The filtered error estimate `[e_q, e_v]` of the last step tried (the
    /// last accepted one right after [`Stepper::step`]), rad and rad/s.
    pub fn error_estimate(&self) -> &[f64] {
        &self.err
    }

    /// `phi = Phi(acc)` at the stage `(q*, v*)`: the damping-implicit stage
    /// acceleration of the iterate `acc` (module docs).
    #[allow(clippy::too_many_arguments)]
    fn stage_map<S: Mechanical>(
        sys: &mut S,
        t: f64,
        hg: f64,
        q_star: &[f64],
        v_star: &[f64],
        acc: &[f64],
        q_st: &mut [f64],
        v_st: &mut [f64],
        phi: &mut [f64],
    ) {
        for r in 0..acc.len() {
            v_st[r] = v_star[r] + hg * acc[r];
            q_st[r] = q_star[r] + hg * v_st[r];
        }
        sys.stage_accel(t, q_st, v_st, v_star, hg, phi);
    }

    /// Size of an update `d` of the stage acceleration in units of the
    /// tolerance: `hg d` against the rates, `hg^2 d` against the angles.
    fn update_norm(&self, d: &[f64], hg: f64) -> f64 {
        let n = self.n;
        let mut s = 0.0;
        for r in 0..n {
            let sq = self
                .tol
                .weight(r, self.periodic, self.q_st[r], self.q_st[r]);
            let sv = self.tol.scale(self.v_st[r], self.v_st[r]);
            s += (hg * d[r] / sv).powi(2) + (hg * hg * d[r] / sq).powi(2);
        }
        (s / (2 * n) as f64).sqrt()
    }

    /// Solve `(I - Phi'(acc)) x = b` by GMRES with products by directional
    /// differences of `Phi` about `acc`, where `self.phi = Phi(acc)`; `b` is
    /// `self.res` or (`b_in_res = false`) `self.filt`, the solution is left in
    /// `self.gmres.x`.
    fn newton_solve<S: Mechanical>(
        &mut self,
        sys: &mut S,
        t: f64,
        hg: f64,
        acc: &[f64],
        b_in_res: bool,
    ) {
        let n = self.n;
        let scale = 1.0 + norm(acc);
        let Self {
            gmres,
            res,
            filt,
            q_star,
            v_star,
            q_st,
            v_st,
            phi,
            phi_p,
            a_pert: pert,
            ..
        } = self;
        let b: &[f64] = if b_in_res { res } else { filt };
        let (m, _) = gmres.solve(b, ETA, |w, out| {
            let e = f64::EPSILON.sqrt() * scale / norm(w).max(f64::MIN_POSITIVE);
            for r in 0..n {
                pert[r] = acc[r] + e * w[r];
            }
            Self::stage_map(sys, t, hg, q_star, v_star, pert, q_st, v_st, phi_p);
            for r in 0..n {
                out[r] = w[r] - (phi_p[r] - phi[r]) / e;
            }
        });
        self.stats.evaluations += m as u64;
    }

    /// The predictor of stage `i`'s acceleration: for the first implicit
    /// stage, the acceleration extrapolated linearly from the last step; for
    /// the others, the quadratic (linear for the second) through the three
    /// points of `(0, a(t0))` and the implicit stages solved so far nearest to
    /// `c_i` in time.
    fn predict(&self, i: usize, h: f64, acc: &mut [f64]) {
        let n = self.n;
        let c = &self.tab.c;
        let first = self.tab.first_implicit();
        if i == first {
            let slope = if self.h_last > 0.0 {
                c[i] * h / self.h_last
            } else {
                0.0
            };
            for r in 0..n {
                acc[r] = self.a[r] + slope * (self.a[r] - self.a_prev[r]);
            }
            return;
        }
        // Points: index 0 is (0, a), index p > 0 is stage first + p - 1.
        let time = |p: usize| if p == 0 { 0.0 } else { c[first + p - 1] };
        let mut pts = [0usize; MAX_STAGES + 1];
        let count = i - first + 1;
        for (p, v) in pts.iter_mut().enumerate().take(count) {
            *v = p;
        }
        let pts = &mut pts[..count];
        pts.sort_by(|&p, &q| (time(p) - c[i]).abs().total_cmp(&(time(q) - c[i]).abs()));
        let pts = &pts[..pts.len().min(3)];
        let value = |p: usize, r: usize| {
            if p == 0 {
                self.a[r]
            } else {
                self.sa[(first + p - 1) * n + r]
            }
        };
        acc.iter_mut().for_each(|v| *v = 0.0);
        for &p in pts {
            // Lagrange weight of point p at c_i.
            let mut w = 1.0;
            for &q in pts {
                if q != p {
                    w *= (c[i] - time(q)) / (time(p) - time(q));
                }
            }
            for r in 0..n {
                acc[r] += w * value(p, r);
            }
        }
    }

    /// Solve stage `i` by Newton's method (module docs); `false` when the
    /// iteration does not converge.
    fn solve_stage<S: Mechanical>(&mut self, sys: &mut S, i: usize, t0: f64, h: f64) -> bool {
        let n = self.n;
        let hg = h * self.tab.gamma;
        let ts = t0 + self.tab.c[i] * h;
        let (q0, v0) = self.y.split_at(n);
        for r in 0..n {
            let (mut dq, mut dv) = (0.0, 0.0);
            for j in 0..i {
                dq += self.tab.a[i][j] * self.sv[j * n + r];
                dv += self.tab.a[i][j] * self.sa[j * n + r];
            }
            self.q_star[r] = q0[r] + h * dq;
            self.v_star[r] = v0[r] + h * dv;
        }
        let mut acc = std::mem::take(&mut self.iterate);
        self.predict(i, h, &mut acc);
        let mut converged = false;
        let mut prev = f64::INFINITY;
        let mut newton = self.rate > RHO_FIXED_POINT;
        let mut last_fixed_point = false;
        for it in 0..MAX_ITER {
            Self::stage_map(
                sys,
                ts,
                hg,
                &self.q_star,
                &self.v_star,
                &acc,
                &mut self.q_st,
                &mut self.v_st,
                &mut self.phi,
            );
            self.stats.evaluations += 1;
            self.stats.iterations += 1;
            for r in 0..n {
                self.res[r] = self.phi[r] - acc[r];
            }
            let size = self.update_norm(&self.res, hg);
            if !size.is_finite() {
                break;
            }
            if last_fixed_point {
                // The contraction of the fixed-point update just taken.
                self.rate = size / prev;
                if self.rate > RHO_FIXED_POINT {
                    newton = true;
                }
            } else if it > 1 && size > 0.5 * prev {
                break;
            }
            // The error left after taking the update: about `rho / (1 - rho)`
            // times its size for a fixed-point update contracting by `rho`
            // (Hairer-Wanner II, Sec. IV.8); bounded by `RHO_FIXED_POINT`
            // times it otherwise (the stop on the size alone).
            let contracting = last_fixed_point && self.rate < RHO_FIXED_POINT;
            let left = if self.tab.stop_on_error_left && contracting {
                size * self.rate / (1.0 - self.rate)
            } else {
                size * RHO_FIXED_POINT
            };
            if left <= KAPPA * RHO_FIXED_POINT {
                // The fixed-point update is below the tolerance: take it.
                self.phi_at.copy_from_slice(&acc);
                acc.copy_from_slice(&self.phi);
                converged = true;
                break;
            }
            prev = size;
            last_fixed_point = !newton;
            if newton {
                self.newton_solve(sys, ts, hg, &acc, true);
                for r in 0..n {
                    acc[r] += self.gmres.x[r];
                }
            } else {
                acc.copy_from_slice(&self.phi);
            }
        }
        if newton && converged {
            // Try the cheap update again at the next stage.
            self.rate = 0.5 * RHO_FIXED_POINT;
        }
        if converged {
            for r in 0..n {
                self.sa[i * n + r] = acc[r];
                self.sv[i * n + r] = self.v_star[r] + hg * acc[r];
            }
        }
        self.iterate = acc;
        converged
    }

    /// Filter the error estimate `self.err = (e_q, e_v)` by `(I - hg J)^{-1}`
    /// at the step's end `self.scratch` (module docs). `self.phi` must hold
    /// `Phi` of the last stage at `self.phi_at`, its last iterate.
    fn filter_error<S: Mechanical>(&mut self, sys: &mut S, t: f64, hg: f64) {
        let n = self.n;
        // Where the fixed-point update contracts by 10x or better, the terms
        // of J beyond the damping change the filtered estimate by less than
        // 10 % (the stage solve's own rule): the damping part alone, one pass.
        let full = self.rate > RHO_FIXED_POINT;
        let (e_q, e_v) = self.err.split_at(n);
        let eq_norm = norm(e_q);
        let mut b = std::mem::take(&mut self.filt);
        b.copy_from_slice(e_v);
        if full && eq_norm > 0.0 {
            // a_q e_q by a directional difference of the full right-hand side.
            let e = f64::EPSILON.sqrt() * (1.0 + norm(&self.scratch[..n])) / eq_norm;
            sys.rhs(t, &self.scratch, &mut self.f_p);
            self.y_p.copy_from_slice(&self.scratch);
            for r in 0..n {
                self.y_p[r] += e * e_q[r];
            }
            let mut base = std::mem::take(&mut self.res);
            base.copy_from_slice(&self.f_p[n..]);
            sys.rhs(t, &self.y_p, &mut self.f_p);
            for r in 0..n {
                b[r] += hg * (self.f_p[n + r] - base[r]) / e;
            }
            self.res = base;
            self.stats.evaluations += 2;
        }
        // (I - Phi') z_v = b - hg (M + hg B)^{-1} B b.
        sys.damped_solve(&self.scratch[..n], &b, hg, &mut self.res);
        self.stats.evaluations += 1;
        for r in 0..n {
            b[r] -= hg * self.res[r];
        }
        self.filt = b;
        if full {
            let at = std::mem::take(&mut self.phi_at);
            self.newton_solve(sys, t, hg, &at, false);
            self.phi_at = at;
        }
        let z_v: &[f64] = if full { &self.gmres.x } else { &self.filt };
        let (e_q, e_v) = self.err.split_at_mut(n);
        e_v.copy_from_slice(z_v);
        for (q, z) in e_q.iter_mut().zip(z_v) {
            *q += hg * z;
        }
    }
}

impl<S: Mechanical> Stepper<S> for Dirk {
    fn name(&self) -> &'static str {
        self.tab.name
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
        let limit = self.tol.h_max.min(sys.step_limit(self.t, &self.y));
        loop {
            let h_try = self.h.min(limit);
            let (h, lands) = clip_step(self.t, h_try, t_limit);
            if h < min_step(self.t) {
                return Err(Error::StepUnderflow { t: self.t, h });
            }
            let t0 = self.t;
            let mut ok = true;
            if self.tab.explicit_first {
                // The derivative at the step's start (the last stage of the
                // step before, or the restart's evaluation).
                self.sv[..n].copy_from_slice(&self.y[n..]);
                self.sa[..n].copy_from_slice(&self.a);
            }
            for i in self.tab.first_implicit()..self.tab.stages {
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
            let hg = h * self.tab.gamma;
            let stages = self.tab.stages;
            let last = (stages - 1) * n;
            let k = h * self.tab.estimate_factor;
            for r in 0..n {
                let v_new = self.sv[last + r];
                // q_{n+1} = q* + hg V_5 with q* of the last stage.
                self.scratch[r] = self.q_star[r] + hg * v_new;
                self.scratch[n + r] = v_new;
                let (mut eq, mut ev) = (0.0, 0.0);
                for j in 0..stages {
                    eq += self.tab.e[j] * self.sv[j * n + r];
                    ev += self.tab.e[j] * self.sa[j * n + r];
                }
                self.err[r] = k * eq;
                self.err[n + r] = k * ev;
            }
            if self.tab.filter {
                self.filter_error(sys, t0 + h, hg);
            }
            let err = weighted_rms(&self.tol, self.periodic, &self.err, &self.y, &self.scratch);
            if !err.is_finite() {
                self.stats.rejected += 1;
                self.h = h * 0.25;
                rejected = true;
                continue;
            }
            let fac = SAFETY
                * err
                    .max(1e-10)
                    .powf(-1.0 / f64::from(self.tab.embedded_order + 1));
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
