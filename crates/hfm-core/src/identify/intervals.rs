//! Confidence intervals and identifiability of a least-squares fit.
//!
//! At the optimum `x` of `sum r_i(x)^2` (m residuals, p parameters) with
//! Jacobian `J`, the linearized covariance is `s^2 (J^T J)^{-1}`, `s^2 =
//! sum r^2 / (m - p)` (Seber and Wild 1989, Sec. 2.1 and 5.1). The interval
//! of level `1 - alpha` of parameter k is `x_k +- t_{1-alpha/2, m-p} sd_k`
//! with Student's t quantile; for a parameter fitted in its logarithm the
//! interval is taken there and mapped back (positive and asymmetric).
//!
//! **Identifiability.** `J^T J` is scaled to unit diagonal, `C = D^{-1/2}
//! J^T J D^{-1/2}`, and decomposed, `C = V diag(lambda) V^T` (cyclic
//! Jacobi). A direction with `lambda_k < IDENTIFIABLE_RATIO lambda_max` is
//! one the data cannot fix: along it the cost is flat to rounding. A
//! parameter with more than 1 % of its weight in such directions is
//! reported as not identified (unbounded interval) instead of a huge
//! standard error, and the combinations of its group that the data does fix
//! (the directions of the group orthogonal to the flat ones) are reported
//! with their standard errors, from the pseudo-inverse `C^+` (the flat
//! directions dropped), as mujoco.sysid reports infinite bounds for
//! unidentifiable directions.

/// Default confidence level of the intervals.
pub const DEFAULT_CONFIDENCE: f64 = 0.95;
/// A direction of the scaled information matrix whose eigenvalue is below
/// this fraction of the largest is not identified (a condition number of
/// `J` above about 3e4: the cost changes by less than 1e-9 of the best
/// direction's change along it).
pub const IDENTIFIABLE_RATIO: f64 = 1e-9;

/// The quantile `t` with `P(T <= t) = prob` of Student's t distribution with
/// `df` degrees of freedom (`df` = infinity: the normal distribution), by
/// bisection and Newton on [`t_cdf`].
pub fn student_t_quantile(prob: f64, df: f64) -> f64 {
    if !(prob > 0.0 && prob < 1.0) || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    if prob < 0.5 {
        return -student_t_quantile(1.0 - prob, df);
    }
    if prob == 0.5 {
        return 0.0;
    }
    // Bracket, then bisect to the last bit (the CDF is monotone).
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while t_cdf(hi, df) < prob {
        lo = hi;
        hi *= 2.0;
        if hi > 1e300 {
            return f64::INFINITY;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if t_cdf(mid, df) < prob {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `P(T <= t)` for Student's t with `df` degrees of freedom:
/// `1 - I_{df/(df+t^2)}(df/2, 1/2) / 2` for `t >= 0` (Abramowitz and Stegun
/// 26.7.1), the normal distribution's `Phi(t)` for infinite `df`.
pub fn t_cdf(t: f64, df: f64) -> f64 {
    if df.is_infinite() {
        return 0.5 * erfc(-t / std::f64::consts::SQRT_2);
    }
    let x = df / (df + t * t);
    let tail = 0.5 * incomplete_beta(0.5 * df, 0.5, x);
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The regularized incomplete beta function `I_x(a, b)` by its continued
/// fraction (modified Lentz; Press et al., Numerical Recipes, 3rd ed.,
/// Sec. 6.4), using the symmetry `I_x(a, b) = 1 - I_{1-x}(b, a)` where the
/// fraction converges slowly.
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_fraction(a, b, x) / a
    } else {
        1.0 - ln_front.exp() * beta_fraction(b, a, 1.0 - x) / b
    }
}

fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    // One Lentz step with the partial numerator `aa`: the factor by which
    // the fraction's value changes.
    let mut step = |aa: f64| {
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        d * c
    };
    for m in 1..10_000 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        h *= step(m * (b - m) * x / ((qam + m2) * (a + m2)));
        let del = step(-(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)));
        h *= del;
        if (del - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

/// `ln Gamma(x)`, x > 0: the Lanczos approximation (g = 7, 9 terms; relative
/// error below 1e-15), with the reflection formula below 0.5.
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The complementary error function (Numerical Recipes' `erfcc`, relative
/// error below 1.2e-7 everywhere: enough for a quantile used only for an
/// infinite number of degrees of freedom).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let ans = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 {
        ans
    } else {
        2.0 - ans
    }
}

/// Eigenvalues and eigenvectors of the symmetric matrix `a` (n x n,
/// row-major) by cyclic Jacobi rotations (Golub and Van Loan 2013, Sec.
/// 8.5): `(values, vectors)`, the vectors as the columns of a row-major n x n
/// matrix, the values descending.
pub fn symmetric_eigen(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut m = a.to_vec();
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| m[i * n + j] * m[i * n + j])
            .sum();
        let scale: f64 = (0..n).map(|i| m[i * n + i] * m[i * n + i]).sum();
        if off <= 1e-30 * scale || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = m[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (m[q * n + q] - m[p * n + p]) / (2.0 * apq);
                let sign = if theta >= 0.0 { 1.0 } else { -1.0 };
                let t = sign / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (mkp, mkq) = (m[k * n + p], m[k * n + q]);
                    m[k * n + p] = c * mkp - s * mkq;
                    m[k * n + q] = s * mkp + c * mkq;
                }
                for k in 0..n {
                    let (mpk, mqk) = (m[p * n + k], m[q * n + k]);
                    m[p * n + k] = c * mpk - s * mqk;
                    m[q * n + k] = s * mpk + c * mqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| m[j * n + j].total_cmp(&m[i * n + i]));
    let values = order.iter().map(|&i| m[i * n + i]).collect();
    let mut vectors = vec![0.0; n * n];
    for (col, &i) in order.iter().enumerate() {
        for k in 0..n {
            vectors[k * n + col] = v[k * n + i];
        }
    }
    (values, vectors)
}

/// A combination of fitted parameters the data determines: `sum c_k x_k`
/// over the fitted coordinates (the logarithm for a parameter fitted in
/// it), with its value and standard error.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Combination {
    /// The parameters' names and coefficients (the largest of magnitude 1).
    pub coefficients: Vec<(String, f64)>,
    /// Its value at the optimum.
    pub value: f64,
    /// Its standard error.
    pub std_error: f64,
}

/// Parameters the data cannot identify one by one.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Unidentified {
    /// The parameters of the group.
    pub parameters: Vec<String>,
    /// The flat directions, each as coefficients on the group's fitted
    /// coordinates (the largest of magnitude 1): moving along one leaves
    /// the fit unchanged.
    pub flat: Vec<Vec<f64>>,
    /// The smallest eigenvalue of the scaled information matrix over the
    /// largest.
    pub eigenvalue_ratio: f64,
    /// The combinations of the group that the data does fix.
    pub identified: Vec<Combination>,
}

/// The covariance of the fitted coordinates and what is not identified.
#[derive(Debug, Clone)]
pub struct Assessment {
    /// The covariance `s^2 (J^T J)^+` (row-major p x p), the flat directions
    /// dropped.
    pub covariance: Vec<f64>,
    /// Whether each parameter is identified.
    pub identified: Vec<bool>,
    /// The groups of parameters not identified.
    pub unidentified: Vec<Unidentified>,
}

/// Assess the information matrix `a = J^T J` (p x p) at the optimum `x`
/// with residual variance `s2`; `names` name the fitted coordinates.
pub fn assess(a: &[f64], p: usize, s2: f64, x: &[f64], names: &[String]) -> Assessment {
    let d: Vec<f64> = (0..p).map(|i| a[i * p + i].max(1e-300).sqrt()).collect();
    let c: Vec<f64> = (0..p * p).map(|k| a[k] / (d[k / p] * d[k % p])).collect();
    let (values, vectors) = symmetric_eigen(&c, p);
    let lmax = values.first().copied().unwrap_or(0.0).max(1e-300);
    let flat: Vec<usize> = (0..p)
        .filter(|&k| values[k] < IDENTIFIABLE_RATIO * lmax)
        .collect();
    let vec_of = |k: usize| -> Vec<f64> { (0..p).map(|i| vectors[i * p + k]).collect() };
    // Pseudo-inverse of C over the directions that are identified.
    let mut cplus = vec![0.0; p * p];
    for k in (0..p).filter(|k| !flat.contains(k)) {
        let v = vec_of(k);
        for i in 0..p {
            for j in 0..p {
                cplus[i * p + j] += v[i] * v[j] / values[k];
            }
        }
    }
    let covariance: Vec<f64> = (0..p * p)
        .map(|k| s2 * cplus[k] / (d[k / p] * d[k % p]))
        .collect();
    let weight: Vec<f64> = (0..p)
        .map(|i| flat.iter().map(|&k| vectors[i * p + k].powi(2)).sum())
        .collect();
    let identified: Vec<bool> = weight.iter().map(|&w| w < 0.01).collect();
    // Group the flat directions by the parameters they move.
    let mut groups: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    for &k in &flat {
        let support: Vec<usize> = (0..p)
            .filter(|&i| vectors[i * p + k].abs() > 0.05)
            .collect();
        match groups
            .iter_mut()
            .find(|(s, _)| s.iter().any(|i| support.contains(i)))
        {
            Some((s, ks)) => {
                for i in support {
                    if !s.contains(&i) {
                        s.push(i);
                    }
                }
                s.sort_unstable();
                ks.push(k);
            }
            None => groups.push((support, vec![k])),
        }
    }
    let unit = |v: Vec<f64>| {
        let m = v.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
        v.into_iter().map(|x| x / m).collect::<Vec<f64>>()
    };
    let unidentified = groups
        .into_iter()
        .map(|(support, ks)| {
            // The group's directions orthogonal to its flat ones (in the
            // scaled coordinates): Gram-Schmidt on its unit vectors.
            let mut basis: Vec<Vec<f64>> = ks.iter().map(|&k| vec_of(k)).collect();
            let mut fixed: Vec<Vec<f64>> = Vec::new();
            for &i in &support {
                let mut w = vec![0.0; p];
                w[i] = 1.0;
                for b in &basis {
                    let dot: f64 = w.iter().zip(b).map(|(x, y)| x * y).sum();
                    w.iter_mut().zip(b).for_each(|(x, y)| *x -= dot * y);
                }
                let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
                if norm > 1e-6 {
                    w.iter_mut().for_each(|x| *x /= norm);
                    basis.push(w.clone());
                    fixed.push(w);
                }
            }
            let identified = fixed
                .into_iter()
                .map(|w| {
                    // sum w_i z_i with z = D^(1/2) x.
                    let coef: Vec<f64> = (0..p).map(|i| w[i] * d[i]).collect();
                    let var: f64 = (0..p)
                        .flat_map(|i| (0..p).map(move |j| (i, j)))
                        .map(|(i, j)| w[i] * w[j] * cplus[i * p + j])
                        .sum::<f64>()
                        * s2;
                    let m = coef.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
                    Combination {
                        coefficients: (support.iter())
                            .map(|&i| (names[i].clone(), coef[i] / m))
                            .collect(),
                        value: (0..p).map(|i| coef[i] / m * x[i]).sum(),
                        std_error: var.max(0.0).sqrt() / m,
                    }
                })
                .collect();
            Unidentified {
                parameters: support.iter().map(|&i| names[i].clone()).collect(),
                flat: (ks.iter())
                    .map(|&k| {
                        let v = vec_of(k);
                        // In the fitted coordinates: dz = D^(1/2) dx.
                        unit(support.iter().map(|&i| v[i] / d[i]).collect())
                    })
                    .collect(),
                eigenvalue_ratio: ks
                    .iter()
                    .map(|&k| values[k] / lmax)
                    .fold(f64::INFINITY, f64::min),
                identified,
            }
        })
        .collect();
    Assessment {
        covariance,
        identified,
        unidentified,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn student_t_quantiles_match_the_tables() {
        // Abramowitz and Stegun, Table 26.10 (two-sided 5 % and 1 %).
        let cases = [
            (0.975, 1.0, 12.706_204_736),
            (0.975, 2.0, 4.302_652_730),
            (0.975, 10.0, 2.228_138_852),
            (0.975, 30.0, 2.042_272_456),
            (0.995, 5.0, 4.032_142_984),
            (0.975, f64::INFINITY, 1.959_963_985),
        ];
        for (p, df, t) in cases {
            let q = student_t_quantile(p, df);
            assert!((q - t).abs() < 2e-6 * t, "t({p}, {df}) = {q}, table {t}");
            assert!((student_t_quantile(1.0 - p, df) + q).abs() < 1e-12);
        }
        assert!(student_t_quantile(1.5, 3.0).is_nan());
    }

    #[test]
    fn jacobi_diagonalizes_a_symmetric_matrix() {
        let a = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 1.0];
        let (l, v) = symmetric_eigen(&a, 3);
        assert!(l[0] >= l[1] && l[1] >= l[2]);
        // A v = lambda v, and V orthonormal.
        for k in 0..3 {
            for i in 0..3 {
                let av: f64 = (0..3).map(|j| a[i * 3 + j] * v[j * 3 + k]).sum();
                assert!((av - l[k] * v[i * 3 + k]).abs() < 1e-12);
            }
        }
        let trace: f64 = l.iter().sum();
        assert!((trace - 8.0).abs() < 1e-12);
    }

    #[test]
    fn a_flat_direction_is_named_with_what_the_data_fixes() {
        // Residuals r_i = u_i (x0 + x1) + w_i x2: only x0 + x1 is fixed.
        let (u, w) = ([1.0, 2.0, -1.0, 0.5], [0.3, -1.0, 2.0, 1.0]);
        let mut a = [0.0; 9];
        for i in 0..4 {
            let row = [u[i], u[i], w[i]];
            for j in 0..3 {
                for k in 0..3 {
                    a[j * 3 + k] += row[j] * row[k];
                }
            }
        }
        let names: Vec<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
        let x = [0.7, 0.1, -0.4];
        let s = assess(&a, 3, 0.01, &x, &names);
        assert_eq!(s.identified, [false, false, true]);
        let g = &s.unidentified[0];
        assert_eq!(g.parameters, ["a", "b"]);
        assert!(
            (g.flat[0][0] * g.flat[0][1] + 1.0).abs() < 1e-9,
            "{:?}",
            g.flat
        );
        let fixed = &g.identified[0];
        let (ca, cb) = (fixed.coefficients[0].1, fixed.coefficients[1].1);
        assert!((ca - cb).abs() < 1e-9 && (ca.abs() - 1.0).abs() < 1e-9);
        assert!((fixed.value - ca * 0.8).abs() < 1e-12);
        // Its variance: that of the least-squares fit in (x0 + x1, x2).
        let (suu, sww, suw) = (
            u.iter().map(|v| v * v).sum::<f64>(),
            w.iter().map(|v| v * v).sum::<f64>(),
            u.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>(),
        );
        let var = 0.01 * sww / (suu * sww - suw * suw);
        assert!((fixed.std_error - var.sqrt()).abs() < 1e-9 * var.sqrt());
        let var_c = 0.01 * suu / (suu * sww - suw * suw);
        assert!((s.covariance[8] - var_c).abs() < 1e-9 * var_c);
    }
}
