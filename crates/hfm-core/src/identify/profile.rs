//! Profile-likelihood intervals (Venzon and Moolgavkar 1988; Seber and
//! Wild 1989, Sec. 5.4): for a parameter `x_u`, the cost minimized over
//! every other parameter with `x_u` held, `S_p(v)`, and the interval
//! `{v : S_p(v) - S_min <= s^2 t^2_{1-alpha/2, m-p}}` (`s^2` the residual
//! variance at the optimum: the F-test of the hypothesis `x_u = v`). Where
//! the model is linear in its parameters this is the Student-t interval;
//! where it is not (the damping of a swinging chain, fitted in its
//! logarithm) it follows the cost's true shape and is asymmetric.
//!
//! Each side is bracketed from the linearized bound outwards (doubling the
//! distance up to 2^6 times; a side not closed within it is open, infinite)
//! and then found by the Illinois variant of regula falsi to 1e-3 of the
//! linearized half-width. Every `S_p(v)` is a Levenberg-Marquardt run from
//! the optimum with `x_u` fixed, which needs no simulations for the
//! Jacobian column of `x_u`.

use super::lm::{minimize, Options, Solution};
use super::model::Problem;
use crate::error::Result;

/// The profile interval of coordinate `u` (in coordinates): `s2` the
/// residual variance, `tq` the t quantile, `sd` the linearized standard
/// error of `x_u`.
#[allow(clippy::too_many_arguments)]
pub(super) fn interval(
    problem: &Problem,
    best: &Solution,
    u: usize,
    o: &Options,
    s2: f64,
    tq: f64,
    sd: f64,
) -> Result<[f64; 2]> {
    let rise = s2 * tq * tq;
    let xu = best.x[u];
    let half = tq * sd;
    if !(half.is_finite() && half > 0.0) {
        return Ok([f64::NEG_INFINITY, f64::INFINITY]);
    }
    // The excess of the profiled cost over the optimum's, minus the rise.
    let excess = |v: f64| -> Result<f64> {
        let mut lower = o.lower.to_vec();
        let mut upper = o.upper.to_vec();
        lower[u] = v;
        upper[u] = v;
        let mut x0 = best.x.clone();
        x0[u] = v;
        let held = Options {
            max_iterations: o.max_iterations,
            lower: &lower,
            upper: &upper,
            huber: o.huber,
            trace: false,
        };
        let s = minimize(problem, x0, &held)?;
        Ok(s.cost - best.cost - rise)
    };
    let mut sides = [0.0; 2];
    for (side, dir) in [(0, -1.0), (1, 1.0)] {
        let limit = if dir < 0.0 { o.lower[u] } else { o.upper[u] };
        let (mut a, mut fa) = (xu, -rise);
        let mut b = xu + dir * half;
        let mut fb;
        let mut doublings = 0;
        loop {
            if dir * (b - limit) >= 0.0 {
                b = limit;
            }
            fb = excess(b)?;
            if fb >= 0.0 || b == limit || doublings == 6 {
                break;
            }
            (a, fa) = (b, fb);
            b = xu + dir * half * 2f64.powi(doublings + 1);
            doublings += 1;
        }
        if fb < 0.0 {
            // Not closed: open towards the bound or beyond the search.
            sides[side] = if b == limit {
                limit
            } else {
                dir * f64::INFINITY
            };
            continue;
        }
        // Illinois regula falsi on [a, b], f(a) < 0 <= f(b).
        let (mut ka, mut kb) = (1.0, 1.0);
        for _ in 0..30 {
            let c = (a * fb * kb - b * fa * ka) / (fb * kb - fa * ka);
            if (b - a).abs() < 1e-3 * half {
                break;
            }
            let fc = excess(c)?;
            if fc < 0.0 {
                (a, fa) = (c, fc);
                ka = 1.0;
                kb *= 0.5;
            } else {
                (b, fb) = (c, fc);
                kb = 1.0;
                ka *= 0.5;
            }
        }
        sides[side] = if fa.abs() < fb.abs() { a } else { b };
    }
    Ok(sides)
}
