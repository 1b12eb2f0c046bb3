//! Levenberg-Marquardt with Marquardt's diagonal scaling (Nocedal-Wright
//! 2006, Sec. 10.3), box bounds and Huber's loss.
//!
//! Bounds: a coordinate at a bound whose descent direction points out of
//! the box is held there for the iteration (an active set), the others
//! take the damped Gauss-Newton step of the reduced system, and the new
//! point is projected into the box; a coordinate with equal bounds is
//! fixed (a profile, [`super::profile`]).
//!
//! Huber's loss (Huber 1964) with threshold `k` per residual:
//! `rho(r) = r^2` for `|r| <= k`, `2 k |r| - k^2` beyond, minimized by
//! iteratively reweighted Gauss-Newton: the normal equations
//! `J^T W J`, gradient `J^T W r` with `w = min(1, k / |r|)` (the weights of
//! the current residuals), a step accepted when the robust cost decreases.

use super::model::{ModelSamples, Problem};
use crate::error::Result;

/// How [`minimize`] runs.
pub(super) struct Options<'a> {
    pub(super) max_iterations: usize,
    /// Bounds per coordinate (-inf/inf when free).
    pub(super) lower: &'a [f64],
    pub(super) upper: &'a [f64],
    /// Huber's threshold, m (per residual); `None`: least squares.
    pub(super) huber: Option<f64>,
    /// Record the iterations ([`Solution::trace`]).
    pub(super) trace: bool,
}

/// One iteration of the trace.
#[derive(Debug, Clone)]
pub(super) struct Iterate {
    pub(super) iteration: usize,
    /// The (robust) cost.
    pub(super) cost: f64,
    /// RMS of the residuals per axis, m.
    pub(super) rms: f64,
    /// Marquardt's damping after the iteration.
    pub(super) lambda: f64,
    pub(super) x: Vec<f64>,
}

/// The optimum found.
pub(super) struct Solution {
    pub(super) x: Vec<f64>,
    pub(super) r: Vec<f64>,
    pub(super) models: Vec<ModelSamples>,
    pub(super) jac: Vec<f64>,
    /// The (robust) cost at `x`.
    pub(super) cost: f64,
    pub(super) iterations: usize,
    pub(super) converged: bool,
    pub(super) trace: Vec<Iterate>,
}

/// Huber's cost of the residuals `r` with threshold `k` (least squares for `None`).
pub(super) fn cost(r: &[f64], k: Option<f64>) -> f64 {
    match k {
        None => r.iter().map(|v| v * v).sum(),
        Some(k) => r
            .iter()
            .map(|v| {
                let a = v.abs();
                if a <= k {
                    a * a
                } else {
                    2.0 * k * a - k * k
                }
            })
            .sum(),
    }
}

/// The weight of a residual in the reweighted normal equations.
pub(super) fn weight(r: f64, k: Option<f64>) -> f64 {
    match k {
        Some(k) if r.abs() > k => k / r.abs(),
        _ => 1.0,
    }
}

/// The weighted normal matrix `J^T W J` (p x p) and gradient `J^T W r`.
pub(super) fn normal_equations(
    jac: &[f64],
    r: &[f64],
    p: usize,
    k: Option<f64>,
) -> (Vec<f64>, Vec<f64>) {
    let mut a = vec![0.0; p * p];
    let mut g = vec![0.0; p];
    for (i, ri) in r.iter().enumerate() {
        let w = weight(*ri, k);
        let row = &jac[i * p..(i + 1) * p];
        for u in 0..p {
            let wu = w * row[u];
            g[u] += wu * ri;
            for v in 0..=u {
                a[u * p + v] += wu * row[v];
            }
        }
    }
    for u in 0..p {
        for v in 0..u {
            a[v * p + u] = a[u * p + v];
        }
    }
    (a, g)
}

/// Minimize the problem's (robust) cost from `x0` (inside the bounds).
pub(super) fn minimize(problem: &Problem, x0: Vec<f64>, o: &Options) -> Result<Solution> {
    let p = x0.len();
    let mut x = x0;
    let (mut r, mut models) = problem.residuals(&x)?;
    let mut cost_now = cost(&r, o.huber);
    let rms = |r: &[f64]| (r.iter().map(|v| v * v).sum::<f64>() / r.len().max(1) as f64).sqrt();
    let mut lambda = 1e-3;
    let mut converged = false;
    let mut iterations = 0;
    let mut trace = Vec::new();
    let mut record = |it: usize, c: f64, r: &[f64], lambda: f64, x: &[f64]| {
        if o.trace {
            trace.push(Iterate {
                iteration: it,
                cost: c,
                rms: rms(r),
                lambda,
                x: x.to_vec(),
            });
        }
    };
    record(0, cost_now, &r, lambda, &x);
    let fixed: Vec<bool> = (0..p).map(|u| o.lower[u] == o.upper[u]).collect();
    let mut jac = problem.jacobian(&x, &r, &models, &fixed)?;
    for it in 0..o.max_iterations {
        iterations = it + 1;
        let (a, g) = normal_equations(&jac, &r, p, o.huber);
        // The active set: held at a bound the descent -g leaves the box by.
        let free: Vec<usize> = (0..p)
            .filter(|&u| {
                let fixed = o.lower[u] == o.upper[u];
                let out_low = x[u] <= o.lower[u] && g[u] > 0.0;
                let out_high = x[u] >= o.upper[u] && g[u] < 0.0;
                !(fixed || out_low || out_high)
            })
            .collect();
        let q = free.len();
        if q == 0 {
            converged = true;
            break;
        }
        let mut accepted = false;
        for _ in 0..20 {
            let mut damped = vec![0.0; q * q];
            for (i, &u) in free.iter().enumerate() {
                for (j, &v) in free.iter().enumerate() {
                    damped[i * q + j] = a[u * p + v];
                }
                damped[i * q + i] += lambda * a[u * p + u].max(1e-300);
            }
            let Some(lf) = crate::linalg::cholesky(&damped, q) else {
                lambda *= 10.0;
                continue;
            };
            let mut step: Vec<f64> = free.iter().map(|&u| -g[u]).collect();
            crate::linalg::cholesky_solve(&lf, q, &mut step);
            let mut x_new = x.clone();
            for (i, &u) in free.iter().enumerate() {
                x_new[u] = (x[u] + step[i]).clamp(o.lower[u], o.upper[u]);
            }
            match problem.residuals(&x_new) {
                Ok((r_new, models_new)) if cost(&r_new, o.huber) < cost_now => {
                    let c_new = cost(&r_new, o.huber);
                    let rel = (cost_now - c_new) / cost_now.max(1e-300);
                    x = x_new;
                    r = r_new;
                    models = models_new;
                    cost_now = c_new;
                    lambda = (lambda / 3.0).max(1e-12);
                    accepted = true;
                    if rel < 1e-10 {
                        converged = true;
                    }
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        if !accepted {
            // No decrease along any damped step: at a minimum to rounding.
            converged = true;
        }
        record(iterations, cost_now, &r, lambda, &x);
        jac = problem.jacobian(&x, &r, &models, &fixed)?;
        if converged {
            break;
        }
    }
    Ok(Solution {
        x,
        r,
        models,
        jac,
        cost: cost_now,
        iterations,
        converged,
        trace,
    })
}
