//! Diagnostics of a fit's residuals beyond their RMS: their power spectrum
//! (white noise is flat; a peak is motion the model misses, at its
//! frequency) and the residuals over time per recording.

use super::{Fit, Observation};

/// Default length of Welch's segments, samples.
pub const DEFAULT_SEGMENT: usize = 256;

/// A one-sided power spectral density.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Spectrum {
    /// Frequencies, Hz (0 to the Nyquist frequency).
    pub frequency: Vec<f64>,
    /// Density per axis, m^2/Hz (the mean of the x and y densities).
    pub density: Vec<f64>,
}

/// Welch's estimate (Welch 1967) of the one-sided power spectral density
/// of `x` sampled at `rate` (Hz): segments of `segment` samples (fewer if
/// `x` is shorter) overlapping by half, each detrended to zero mean and
/// Hann-windowed, `P_k = 2 |sum_n w_n x_n e^{-2 pi i k n / L}|^2 / (rate
/// sum w_n^2)` (not doubled at 0 and the Nyquist frequency), averaged.
/// White noise of variance `s^2` has the density `2 s^2 / rate`. A direct
/// transform (`O(L^2)` per segment: a few hundred samples).
pub fn welch(x: &[f64], rate: f64, segment: usize) -> Spectrum {
    let l = segment.min(x.len()).max(2);
    let bins = l / 2 + 1;
    let frequency: Vec<f64> = (0..bins).map(|k| k as f64 * rate / l as f64).collect();
    if x.len() < 2 {
        return Spectrum {
            density: vec![0.0; bins],
            frequency,
        };
    }
    let w: Vec<f64> = (0..l)
        .map(|n| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * n as f64 / l as f64).cos())
        .collect();
    let u: f64 = w.iter().map(|v| v * v).sum();
    let (cos, sin): (Vec<f64>, Vec<f64>) = (0..l)
        .map(|n| {
            let a = 2.0 * std::f64::consts::PI * n as f64 / l as f64;
            (a.cos(), a.sin())
        })
        .unzip();
    let hop = (l / 2).max(1);
    let mut density = vec![0.0; bins];
    let mut segments = 0usize;
    let mut start = 0;
    let mut buf = vec![0.0; l];
    while start + l <= x.len() {
        let seg = &x[start..start + l];
        let mean = seg.iter().sum::<f64>() / l as f64;
        for n in 0..l {
            buf[n] = w[n] * (seg[n] - mean);
        }
        for (k, d) in density.iter_mut().enumerate() {
            let (mut re, mut im) = (0.0, 0.0);
            for (n, v) in buf.iter().enumerate() {
                let j = (k * n) % l;
                re += v * cos[j];
                im -= v * sin[j];
            }
            let edge = k == 0 || (l.is_multiple_of(2) && k == l / 2);
            *d += (if edge { 1.0 } else { 2.0 }) * (re * re + im * im) / (rate * u);
        }
        segments += 1;
        start += hop;
    }
    for d in &mut density {
        *d /= segments.max(1) as f64;
    }
    Spectrum { frequency, density }
}

/// The residuals (measured - fitted, m) of recording `obs` with its fitted
/// positions `predicted`; `None` where the marker is missing.
pub fn residuals(obs: &Observation, predicted: &[[f64; 2]]) -> Vec<Option<[f64; 2]>> {
    (obs.xy.iter().zip(predicted))
        .map(|(m, p)| (!m[0].is_nan() && !m[1].is_nan()).then(|| [m[0] - p[0], m[1] - p[1]]))
        .collect()
}

/// The residual spectrum of each recording of `fit` (Welch, segments of
/// `segment` samples; the rate from the median sample interval, a missing
/// sample counted as a zero residual).
pub fn residual_spectra(recs: &[Observation], fit: &Fit, segment: usize) -> Vec<Spectrum> {
    recs.iter()
        .zip(&fit.predicted)
        .map(|(obs, pred)| {
            let mut dt: Vec<f64> = obs.t.windows(2).map(|w| w[1] - w[0]).collect();
            dt.sort_by(f64::total_cmp);
            let rate = 1.0 / dt.get(dt.len() / 2).copied().unwrap_or(1.0);
            let res = residuals(obs, pred);
            let axis =
                |a: usize| -> Vec<f64> { res.iter().map(|r| r.map_or(0.0, |r| r[a])).collect() };
            let (sx, sy) = (
                welch(&axis(0), rate, segment),
                welch(&axis(1), rate, segment),
            );
            Spectrum {
                density: (sx.density.iter().zip(&sy.density))
                    .map(|(a, b)| 0.5 * (a + b))
                    .collect(),
                frequency: sx.frequency,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::noise::{gauss, rng_for};

    #[test]
    fn white_noise_is_flat_at_two_sigma_squared_over_rate() {
        let (rate, sigma) = (1000.0, 5e-4);
        let mut rng = rng_for(7, 1);
        let x: Vec<f64> = (0..20_000).map(|_| sigma * gauss(&mut rng)).collect();
        let s = welch(&x, rate, 256);
        let level = 2.0 * sigma * sigma / rate;
        let inner = &s.density[1..s.density.len() - 1];
        let mean = inner.iter().sum::<f64>() / inner.len() as f64;
        assert!((mean / level - 1.0).abs() < 0.03, "{mean} vs {level}");
        // Parseval: the density integrates to the variance.
        let df = s.frequency[1];
        let total: f64 = s.density.iter().sum::<f64>() * df;
        assert!((total / (sigma * sigma) - 1.0).abs() < 0.03, "{total}");
    }

    #[test]
    fn a_sine_peaks_at_its_frequency_with_its_power() {
        let (rate, f0, a) = (1000.0, 62.5, 2e-3);
        let x: Vec<f64> = (0..4096)
            .map(|n| a * (2.0 * std::f64::consts::PI * f0 * n as f64 / rate).sin())
            .collect();
        let s = welch(&x, rate, 256);
        let k = (s.density.iter().enumerate())
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(k, _)| k)
            .unwrap();
        assert_eq!(s.frequency[k], f0);
        // The sine's power a^2 / 2 is the density's integral.
        let total: f64 = s.density.iter().sum::<f64>() * s.frequency[1];
        assert!((total / (0.5 * a * a) - 1.0).abs() < 1e-2, "{total}");
    }
}
