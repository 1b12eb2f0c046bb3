//! The dominant eigenvalue of the Jacobian `J = df/dy`, from Jacobian-vector
//! products by finite differences: what `auto` asks before it trusts Hairer's
//! stiffness test, and what it asks to go back to the explicit method.
//!
//! Hairer's test (`h |lambda| > 6.1` on 15 steps, Hairer-Wanner II, Sec. IV.2)
//! says only that the explicit step sits on its stability boundary. That is
//! the case for a decaying fast mode, where an L-stable implicit method may
//! take far longer steps, and also for a fast *oscillation*, which the
//! implicit method must resolve just the same: the spinning 3-link rig
//! vibrates at `lambda ~ -230 +- 2200i` and gains nothing from an implicit
//! method. The estimate below tells the two apart.
//!
//! # Method
//!
//! Power iteration `x_{k+1} = J x_k / |J x_k|` with `J x ~ (f(y + e x) - f(y)) / e`.
//! Once the iterates lie in the dominant invariant subspace of dimension two
//! (a complex pair, or the two largest real eigenvalues), the unnormalised
//! products satisfy `J^2 x = p J x + q x`; `p, q` by least squares over all
//! components, and the dominant eigenvalue is the larger root of
//! `lambda^2 = p lambda + q` (the two-term recurrence of Wilkinson, *The
//! Algebraic Eigenvalue Problem*, 1965, Sec. 9.11).

use super::krylov::norm;
use super::OdeSystem;

/// Power iterations before the fit.
const ITERATIONS: usize = 16;

/// A complex eigenvalue `re + i im`, 1/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eigenvalue {
    /// Real part, 1/s.
    pub re: f64,
    /// Imaginary part (non-negative), 1/s.
    pub im: f64,
}

impl Eigenvalue {
    /// Modulus, 1/s.
    pub fn modulus(self) -> f64 {
        self.re.hypot(self.im)
    }
    /// A decaying mode that decays within a fraction of its period: within
    /// 45 deg of the negative real axis (`re < 0`, `|im| <= |re|`). Only
    /// such a mode is left out by an L-stable method without loss.
    pub fn dissipative(self) -> bool {
        self.re < 0.0 && self.im <= -self.re
    }
}

/// Scratch memory of [`dominant_eigenvalue`].
#[derive(Debug, Clone)]
pub struct SpectrumWork {
    x: Vec<f64>,
    jx: Vec<f64>,
    jjx: Vec<f64>,
    yp: Vec<f64>,
    f0: Vec<f64>,
    fp: Vec<f64>,
}

impl SpectrumWork {
    /// Scratch for systems of dimension `n`.
    pub fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Self {
            x: v(),
            jx: v(),
            jjx: v(),
            yp: v(),
            f0: v(),
            fp: v(),
        }
    }
}

/// `out = J x` at `(t, y)` with `f0 = f(t, y)`, by a forward difference.
#[allow(clippy::too_many_arguments)]
fn jac_vec<S: OdeSystem>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    f0: &[f64],
    x: &[f64],
    yp: &mut [f64],
    fp: &mut [f64],
    out: &mut [f64],
) {
    let ynorm = norm(y);
    let xnorm = norm(x).max(f64::MIN_POSITIVE);
    let e = f64::EPSILON.sqrt() * (1.0 + ynorm) / xnorm;
    for i in 0..y.len() {
        yp[i] = y[i] + e * x[i];
    }
    sys.rhs(t, yp, fp);
    for i in 0..y.len() {
        out[i] = (fp[i] - f0[i]) / e;
    }
}

/// The dominant eigenvalue of `df/dy` at `(t, y)` (see the module docs) and
/// the number of right-hand-side evaluations spent.
pub fn dominant_eigenvalue<S: OdeSystem>(
    sys: &mut S,
    work: &mut SpectrumWork,
    t: f64,
    y: &[f64],
) -> (Eigenvalue, u64) {
    let n = y.len();
    let w = work;
    sys.rhs(t, y, &mut w.f0);
    // A start with every component present, not aligned with any mode.
    for (i, xi) in w.x.iter_mut().enumerate() {
        *xi = 1.0 + 0.1 * ((i as f64) * 0.7548776662).sin();
    }
    let mut evals = 1;
    let mut step = |w: &mut SpectrumWork, from_x: bool| {
        let (src, dst) = if from_x {
            (&w.x, &mut w.jx)
        } else {
            (&w.jx, &mut w.jjx)
        };
        jac_vec(sys, t, y, &w.f0, src, &mut w.yp, &mut w.fp, dst);
    };
    for _ in 0..ITERATIONS {
        step(w, true);
        evals += 1;
        let s = norm(&w.jx);
        if !(s.is_finite() && s > 0.0) {
            return (Eigenvalue { re: 0.0, im: 0.0 }, evals);
        }
        for i in 0..n {
            w.x[i] = w.jx[i] / s;
        }
    }
    step(w, true);
    step(w, false);
    evals += 2;
    // Least squares for J^2 x = p J x + q x.
    let (mut a11, mut a12, mut a22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        let (u, v, z) = (w.jx[i], w.x[i], w.jjx[i]);
        a11 += u * u;
        a12 += u * v;
        a22 += v * v;
        r1 += u * z;
        r2 += v * z;
    }
    let det = a11 * a22 - a12 * a12;
    if det.abs() <= 1e-14 * a11 * a22 {
        // One dominant real eigenvalue: J x = lambda x already.
        let lambda = if a22 > 0.0 { a12 / a22 } else { 0.0 };
        return (
            Eigenvalue {
                re: lambda,
                im: 0.0,
            },
            evals,
        );
    }
    let p = (r1 * a22 - r2 * a12) / det;
    let q = (a11 * r2 - a12 * r1) / det;
    let disc = p * p + 4.0 * q;
    let ev = if disc >= 0.0 {
        let s = disc.sqrt();
        let (l1, l2) = (0.5 * (p + s), 0.5 * (p - s));
        Eigenvalue {
            re: if l1.abs() >= l2.abs() { l1 } else { l2 },
            im: 0.0,
        }
    } else {
        Eigenvalue {
            re: 0.5 * p,
            im: 0.5 * (-disc).sqrt(),
        }
    };
    (ev, evals)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `y' = A y` with a chosen spectrum.
    struct Linear(Vec<[f64; 4]>);
    impl OdeSystem for Linear {
        fn dim(&self) -> usize {
            4
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            for (r, row) in self.0.iter().enumerate() {
                dy[r] = row.iter().zip(y).map(|(a, b)| a * b).sum();
            }
        }
    }

    fn estimate(a: Vec<[f64; 4]>) -> Eigenvalue {
        let mut sys = Linear(a);
        let mut w = SpectrumWork::new(4);
        dominant_eigenvalue(&mut sys, &mut w, 0.0, &[0.1, -0.2, 0.3, 0.05]).0
    }

    #[test]
    fn finds_a_dominant_complex_pair() {
        // Block diag([[-2, 30], [-30, -2]], [[-1, 0], [0, -3]]): -2 +- 30i.
        let e = estimate(vec![
            [-2.0, 30.0, 0.0, 0.0],
            [-30.0, -2.0, 0.0, 0.0],
            [0.0, 0.0, -1.0, 0.0],
            [0.0, 0.0, 0.0, -3.0],
        ]);
        assert!(
            (e.re + 2.0).abs() < 1e-3 && (e.im - 30.0).abs() < 1e-3,
            "{e:?}"
        );
        assert!(!e.dissipative());
    }

    #[test]
    fn finds_a_dominant_real_eigenvalue() {
        // Eigenvalues -1000, -800 (close: slow power iteration), -1, -2.
        let e = estimate(vec![
            [-1000.0, 0.0, 0.0, 0.0],
            [0.0, -800.0, 0.0, 0.0],
            [0.0, 0.0, -1.0, 1.0],
            [0.0, 0.0, 0.0, -2.0],
        ]);
        assert!((e.re + 1000.0).abs() < 1e-2 && e.im == 0.0, "{e:?}");
        assert!(e.dissipative());
    }
}
