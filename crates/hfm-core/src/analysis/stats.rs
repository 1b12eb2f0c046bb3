//! Order statistics of the studies' samples (Monte Carlo, seeds of the
//! closed loop): percentiles interpolated linearly between order statistics
//! (Hyndman and Fan, *Sample quantiles in statistical packages*, 1996,
//! definition 7, the default of R and numpy), the median, and the summary of
//! a sample in which some runs have no value.

/// The `p`-quantile (`0 <= p <= 1`) of an ascending sample, linear between
/// order statistics; `None` if the sample is empty.
pub fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let x = p * (sorted.len() - 1) as f64;
    let i = x.floor() as usize;
    let j = (i + 1).min(sorted.len() - 1);
    Some(sorted[i] + (x - i as f64) * (sorted[j] - sorted[i]))
}

/// The median of the finite values, NaN if there are none.
pub fn median(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The mean of points in the plane and their spread `sqrt(var x + var y)`
/// (sample variances, `n - 1`; 0 for one point), m: the paper's measure of
/// the Monte-Carlo bands (Sec. VI). NaN for no points.
pub fn mean_and_spread(points: &[[f64; 2]]) -> ([f64; 2], f64) {
    let m = points.len() as f64;
    if points.is_empty() {
        return ([f64::NAN; 2], f64::NAN);
    }
    let mx = points.iter().map(|p| p[0]).sum::<f64>() / m;
    let my = points.iter().map(|p| p[1]).sum::<f64>() / m;
    let var = if points.len() > 1 {
        points
            .iter()
            .map(|p| (p[0] - mx).powi(2) + (p[1] - my).powi(2))
            .sum::<f64>()
            / (m - 1.0)
    } else {
        0.0
    };
    ([mx, my], var.sqrt())
}

/// Median and 10/90 % percentiles of the runs that have a value, and how
/// many have none (never converged, never passed the target's angle).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Distribution {
    /// Median of the values.
    pub median: Option<f64>,
    /// 10 % percentile.
    pub p10: Option<f64>,
    /// 90 % percentile.
    pub p90: Option<f64>,
    /// Runs without a (finite) value.
    pub never: usize,
    /// All runs.
    pub runs: usize,
}

impl Distribution {
    /// Of one optional value per run.
    pub fn of(values: impl IntoIterator<Item = Option<f64>>) -> Self {
        let (mut have, mut never) = (Vec::new(), 0);
        for v in values {
            match v {
                Some(x) if x.is_finite() => have.push(x),
                _ => never += 1,
            }
        }
        have.sort_by(f64::total_cmp);
        Self {
            median: percentile(&have, 0.5),
            p10: percentile(&have, 0.1),
            p90: percentile(&have, 0.9),
            never,
            runs: have.len() + never,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_match_numpys_linear_definition() {
        // numpy.percentile([1, 2, 3, 4, 5], [50, 10, 90]) = 3, 1.4, 4.6.
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.5), Some(3.0));
        assert!((percentile(&v, 0.1).unwrap() - 1.4).abs() < 1e-12);
        assert!((percentile(&v, 0.9).unwrap() - 4.6).abs() < 1e-12);
        assert_eq!(percentile(&[2.0], 0.9), Some(2.0));
        assert_eq!(percentile(&[], 0.5), None);
    }

    #[test]
    fn median_skips_non_finite_values() {
        assert_eq!(median([3.0, f64::NAN, 1.0, 2.0]), 2.0);
        assert_eq!(median([4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median([f64::INFINITY]).is_nan());
    }

    #[test]
    fn distribution_counts_runs_without_a_value() {
        let d = Distribution::of([Some(2.0), None, Some(f64::NAN), Some(1.0), Some(3.0)]);
        assert_eq!((d.never, d.runs), (2, 5));
        assert_eq!(d.median, Some(2.0));
        assert!((d.p10.unwrap() - 1.2).abs() < 1e-12);
    }
}
