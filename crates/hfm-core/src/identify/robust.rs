//! Robust fitting: Huber's loss with a threshold in units of a robust
//! scale of the residuals, and the outliers (samples far beyond it, such as
//! a swapped or mislabelled marker).
//!
//! The scale is `sigma = 1.4826 median |r_i|` over every residual (x and y
//! of every sample; the median absolute deviation about zero, consistent
//! for Gaussian noise, Hampel 1974), the threshold `k = c sigma` with
//! `c = 1.345` by default (95 % efficiency at the normal, Huber 1981).
//! Huber's covariance of the estimates (Huber 1981, Sec. 7.6) is
//! `sum psi(r)^2 / (m - p) / (mean psi'(r))^2 (J^T J)^{-1}`,
//! `psi(r) = clamp(r, -k, k)`: for least squares it is `s^2 (J^T J)^{-1}`.

/// Huber's threshold in robust standard deviations (95 % efficiency).
pub const DEFAULT_HUBER_THRESHOLD: f64 = 1.345;
/// A sample is an outlier when a residual of it exceeds this many robust
/// standard deviations (for Gaussian noise one sample in about 10^6).
pub const OUTLIER_SIGMAS: f64 = 5.0;
/// The scale's consistency factor for Gaussian residuals, 1 / Phi^-1(3/4).
const MAD_FACTOR: f64 = 1.482_602_218_505_602;

/// A sample the robust fit set aside.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Outlier {
    /// Index of the recording.
    pub recording: usize,
    /// Index of the sample in it.
    pub sample: usize,
    /// Its time, s.
    pub t: f64,
    /// Measured minus fitted position (x, y), m.
    pub residual: [f64; 2],
}

/// What the robust fit found.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Robust {
    /// The robust standard deviation of the residuals, m per axis.
    pub scale: f64,
    /// Huber's threshold, m.
    pub threshold: f64,
    /// RMS of the residuals of the samples that are not outliers, m.
    pub rms_inliers: f64,
    /// The outliers, in recording and time order.
    pub outliers: Vec<Outlier>,
}

/// The robust standard deviation of residuals `r`: `1.4826 median |r|`.
pub fn scale(r: &[f64]) -> f64 {
    let mut a: Vec<f64> = r.iter().map(|v| v.abs()).collect();
    if a.is_empty() {
        return 0.0;
    }
    let mid = a.len() / 2;
    a.select_nth_unstable_by(mid, f64::total_cmp);
    let median = if !a.len().is_multiple_of(2) {
        a[mid]
    } else {
        let below = a[..mid].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (below + a[mid])
    };
    MAD_FACTOR * median
}

/// Huber's effective residual variance: `sum psi^2 / (m - p) / (mean psi')^2`.
pub(super) fn effective_variance(r: &[f64], k: f64, parameters: usize) -> f64 {
    let m = r.len();
    let dof = m.saturating_sub(parameters).max(1) as f64;
    let psi2: f64 = r.iter().map(|v| v.clamp(-k, k).powi(2)).sum();
    let inside = r.iter().filter(|v| v.abs() <= k).count() as f64 / m.max(1) as f64;
    psi2 / dof / inside.max(1e-12).powi(2)
}

/// The samples of residuals `r` (x, y pairs of the valid samples of
/// `recs`, in order) with a residual beyond `limit` (m).
pub(super) fn outliers(recs: &[super::Observation], r: &[f64], limit: f64) -> Vec<Outlier> {
    let mut out = Vec::new();
    let mut row = 0;
    for (ri, obs) in recs.iter().enumerate() {
        for (i, m) in obs.xy.iter().enumerate() {
            if m[0].is_nan() || m[1].is_nan() {
                continue;
            }
            let res = [r[row], r[row + 1]];
            if res[0].abs() > limit || res[1].abs() > limit {
                out.push(Outlier {
                    recording: ri,
                    sample: i,
                    t: obs.t[i],
                    residual: res,
                });
            }
            row += 2;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_of_gaussian_noise_is_its_deviation() {
        // A deterministic normal sample by the inverse CDF at midpoints:
        // the MAD scale must return its sigma to well under 1 %.
        let n = 20_001;
        let sigma = 3e-4;
        let r: Vec<f64> = (0..n)
            .map(|i| {
                let p = (i as f64 + 0.5) / n as f64;
                sigma * crate::identify::intervals::student_t_quantile(p, f64::INFINITY)
            })
            .collect();
        let s = scale(&r);
        assert!((s / sigma - 1.0).abs() < 2e-3, "{s}");
        // Outliers of any size move it little.
        let mut bad = r.clone();
        for v in bad.iter_mut().step_by(50) {
            *v = 0.05;
        }
        assert!((scale(&bad) / sigma - 1.0).abs() < 0.05);
    }

    #[test]
    fn effective_variance_is_s2_without_clipping() {
        let r = [1.0, -2.0, 0.5, 1.5, -1.0];
        let ss: f64 = r.iter().map(|v| v * v).sum();
        assert!((effective_variance(&r, 10.0, 2) - ss / 3.0).abs() < 1e-15);
    }
}
