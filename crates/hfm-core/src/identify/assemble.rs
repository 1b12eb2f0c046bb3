//! From the optimum to the reported [`Fit`]: bounds by name into the
//! coordinates, the estimates with standard errors and intervals (cut at
//! their bounds), profile intervals, the robust fit's outliers, the
//! per-recording diagnostics and the warnings.

use super::lm::{Options, Solution};
use super::model::{rotate, Coordinate, Problem};
use super::{intervals, profile, robust, Bound, Estimate, Fit, TraceStep};
use crate::error::{Error, Result};
use crate::frame::FrameTransform;

/// The bounds of `bounds` (by name, in value units) on the coordinates.
pub(super) fn bounds(bounds: &[Bound], coords: &[Coordinate]) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut lower = vec![f64::NEG_INFINITY; coords.len()];
    let mut upper = vec![f64::INFINITY; coords.len()];
    for b in bounds {
        let Some(u) = coords.iter().position(|c| c.name == b.name) else {
            let names: Vec<&str> = coords.iter().map(|c| c.name.as_str()).collect();
            return Err(Error::Bound(format!(
                "{}: not a fitted parameter (fitted: {})",
                b.name,
                names.join(", ")
            )));
        };
        let c = &coords[u];
        if c.log && b.upper <= 0.0 {
            return Err(Error::Bound(format!(
                "{}: the upper bound {} must be positive (the parameter is positive)",
                b.name, b.upper
            )));
        }
        let lo = if c.log && b.lower <= 0.0 {
            f64::NEG_INFINITY
        } else {
            c.coordinate(b.lower)
        };
        lower[u] = lower[u].max(lo);
        upper[u] = upper[u].min(c.coordinate(b.upper));
    }
    Ok((lower, upper))
}

fn sum_sq(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// The fit at the optimum `sol` of `problem` (run with `o`; `threshold` the
/// last robust pass's Huber threshold, m).
pub(super) fn fit(
    problem: &Problem,
    coords: &[Coordinate],
    sol: Solution,
    o: &Options,
    threshold: Option<f64>,
) -> Result<Fit> {
    let spec = problem.spec;
    let recs = problem.recs;
    let x = &sol.x;
    let p = x.len();
    let r = &sol.r;
    let m = r.len();
    let fixed: Vec<bool> = (0..p).map(|u| o.lower[u] == o.upper[u]).collect();
    let free: Vec<usize> = (0..p).filter(|&u| !fixed[u]).collect();
    let q = free.len();
    // The information matrix of the free coordinates and the residual
    // variance (Huber's effective one for a robust fit, robust.rs).
    let mut a = vec![0.0; q * q];
    for i in 0..m {
        let row = &sol.jac[i * p..(i + 1) * p];
        for (iu, &u) in free.iter().enumerate() {
            for (iv, &v) in free.iter().enumerate() {
                a[iu * q + iv] += row[u] * row[v];
            }
        }
    }
    let dof = m.saturating_sub(q).max(1);
    let s2 = match o.huber {
        Some(k) => robust::effective_variance(r, k, q),
        None => sum_sq(r) / dof as f64,
    };
    let coordinate_names: Vec<String> = (free.iter())
        .map(|&u| {
            let c = &coords[u];
            if c.log {
                format!("ln {}", c.name)
            } else {
                c.name.clone()
            }
        })
        .collect();
    let xf: Vec<f64> = free.iter().map(|&u| x[u]).collect();
    let assessed = intervals::assess(&a, q, s2, &xf, &coordinate_names);
    let mut sd = vec![0.0; p];
    let mut identified = vec![true; p];
    let mut correlation = vec![0.0; p * p];
    for (iu, &u) in free.iter().enumerate() {
        identified[u] = assessed.identified[iu];
        sd[u] = match identified[u] {
            true => assessed.covariance[iu * q + iu].max(0.0).sqrt(),
            false => f64::INFINITY,
        };
    }
    for (iu, &u) in free.iter().enumerate() {
        for (iv, &v) in free.iter().enumerate() {
            correlation[u * p + v] = assessed.covariance[iu * q + iv] / (sd[u] * sd[v]);
        }
    }
    for u in (0..p).filter(|&u| fixed[u]) {
        correlation[u * p + u] = 1.0;
    }
    let tq = intervals::student_t_quantile(0.5 + 0.5 * spec.confidence, dof as f64);
    // Profile intervals of the damping coordinates, on request.
    let mut profiles = vec![None; p];
    if spec.profile {
        for u in (0..problem.layout.n_damp).filter(|&u| !fixed[u] && identified[u]) {
            profiles[u] = Some(profile::interval(problem, &sol, u, o, s2, tq, sd[u])?);
        }
    }
    let estimates: Vec<Estimate> = (coords.iter().enumerate())
        .map(|(u, c)| {
            let value = c.value(x[u]);
            // The interval in the coordinate, cut at the bounds, mapped.
            let (std_error, interval) = if fixed[u] {
                (0.0, Some([value, value]))
            } else if !identified[u] {
                (f64::INFINITY, None)
            } else {
                let lo = (x[u] - tq * sd[u]).max(o.lower[u]);
                let hi = (x[u] + tq * sd[u]).min(o.upper[u]);
                let se = if c.log { value * sd[u] } else { sd[u] };
                (se, Some([c.value(lo), c.value(hi)]))
            };
            Estimate {
                name: c.name.clone(),
                value,
                std_error,
                interval,
                identified: identified[u],
                at_bound: x[u] <= o.lower[u] || x[u] >= o.upper[u],
                profile: profiles[u].map(|[lo, hi]: [f64; 2]| [c.value(lo), c.value(hi)]),
            }
        })
        .collect();
    let trace: Vec<TraceStep> = (sol.trace.iter())
        .map(|s| TraceStep {
            iteration: s.iteration,
            cost: s.cost,
            rms: s.rms,
            lambda: s.lambda,
            values: (coords.iter().enumerate())
                .map(|(u, c)| c.value(s.x[u]))
                .collect(),
        })
        .collect();
    // Per recording: RMS, lag-1 autocorrelation, overlay.
    let (psi, ox, oy) = problem.frame_of(x);
    let mut predicted = Vec::new();
    let (mut rms_per_recording, mut autocorrelation) = (Vec::new(), Vec::new());
    let mut offset = 0;
    for (obs, (pos, _)) in recs.iter().zip(&sol.models) {
        predicted.push(
            pos.iter()
                .map(|q| {
                    let q = rotate(psi, *q);
                    [q[0] + ox, q[1] + oy]
                })
                .collect::<Vec<_>>(),
        );
        let valid = obs
            .xy
            .iter()
            .filter(|m| !m[0].is_nan() && !m[1].is_nan())
            .count();
        let rr = &r[offset..offset + 2 * valid];
        offset += 2 * valid;
        rms_per_recording.push((sum_sq(rr) / rr.len().max(1) as f64).sqrt());
        let ac = |axis: usize| {
            let v: Vec<f64> = rr.iter().skip(axis).step_by(2).copied().collect();
            let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
            let den: f64 = v.iter().map(|a| (a - mean).powi(2)).sum();
            let num: f64 = v.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum();
            if den > 0.0 {
                num / den
            } else {
                0.0
            }
        };
        autocorrelation.push(0.5 * (ac(0) + ac(1)));
    }
    let rms = (sum_sq(r) / m.max(1) as f64).sqrt();
    let robust = threshold.map(|k| {
        let scale = robust::scale(r);
        let outliers = robust::outliers(recs, r, robust::OUTLIER_SIGMAS * scale);
        let inliers: Vec<f64> = {
            let mut keep = vec![true; m];
            let mut row = 0;
            for (ri, obs) in recs.iter().enumerate() {
                for (i, mp) in obs.xy.iter().enumerate() {
                    if mp[0].is_nan() || mp[1].is_nan() {
                        continue;
                    }
                    if outliers.iter().any(|o| o.recording == ri && o.sample == i) {
                        keep[row] = false;
                        keep[row + 1] = false;
                    }
                    row += 2;
                }
            }
            (r.iter().zip(keep))
                .filter(|(_, k)| *k)
                .map(|(v, _)| *v)
                .collect()
        };
        robust::Robust {
            scale,
            threshold: k,
            rms_inliers: (sum_sq(&inliers) / inliers.len().max(1) as f64).sqrt(),
            outliers,
        }
    });
    let worst = std::iter::once(("residual RMS", rms))
        .chain(estimates.iter().map(|e| ("estimate", e.value)))
        .find(|(_, v)| !v.is_finite());
    if let Some((what, value)) = worst {
        return Err(Error::FitDiverged { what, value });
    }
    let judged = robust.as_ref().map_or(rms, |r| r.rms_inliers);
    let mut warnings = Vec::new();
    if let Some(rate) = problem.rate_of(x).filter(|v| *v < 0.0) {
        warnings.push(format!(
            "the velocity-dependent damping went negative ({rate:.3e}; the model clamps it at 0): the recordings do not support it, fit without it"
        ));
    }
    if !sol.converged {
        warnings.push(format!(
            "the fit did not converge in {} iterations",
            sol.iterations
        ));
    }
    if judged > 3.0 * spec.expected_noise {
        warnings.push(format!(
            "residual RMS {:.3} mm is {:.1} times the expected marker noise ({:.3} mm): the model does not fit the recordings (wrong number of links, torque, start or frame?)",
            judged * 1e3,
            judged / spec.expected_noise,
            spec.expected_noise * 1e3
        ));
    }
    if let Some(rb) = robust.as_ref().filter(|rb| !rb.outliers.is_empty()) {
        warnings.push(format!(
            "{} sample(s) are outliers (a residual beyond {} robust standard deviations, {:.3} mm): see outliers",
            rb.outliers.len(),
            robust::OUTLIER_SIGMAS,
            1e3 * robust::OUTLIER_SIGMAS * rb.scale
        ));
    }
    for e in estimates.iter().filter(|e| e.at_bound && e.std_error > 0.0) {
        warnings.push(format!(
            "{} ended on its bound ({}): the data would move it further, its interval is cut there",
            e.name, e.value
        ));
    }
    for g in &assessed.unidentified {
        warnings.push(format!(
            "the recordings do not identify {} one by one (a flat direction of the fit: \
             eigenvalue ratio {:.1e}); see unidentified for the combinations they fix",
            g.parameters.join(", "),
            g.eigenvalue_ratio
        ));
    }
    for (i, a) in autocorrelation.iter().enumerate() {
        if *a > 0.5 {
            warnings.push(format!(
                "recording {i}: the residuals are systematic (lag-1 autocorrelation {a:.2}; white noise gives ~0): the model misses part of the motion"
            ));
        }
    }
    Ok(Fit {
        estimates,
        correlation,
        rms,
        rms_per_recording,
        autocorrelation,
        iterations: sol.iterations,
        converged: sol.converged,
        chain: problem.chain_of(x)?,
        frame: FrameTransform::new(psi, [ox, oy]),
        onsets: (0..recs.len()).map(|ri| problem.acts_at(x, ri)).collect(),
        predicted,
        warnings,
        confidence: spec.confidence,
        unidentified: assessed.unidentified,
        delay: problem.delay_of(x),
        trace,
        robust,
    })
}
