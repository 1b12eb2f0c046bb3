//! GMRES for the Newton systems of the implicit method, matrix-free and
//! allocation-free (Saad and Schultz 1986; Saad, *Iterative Methods for Sparse
//! Linear Systems*, 2nd ed. 2003, Alg. 6.9 with Givens rotations).
//!
//! The systems are `(I - Phi') x = b`, where `Phi` is the damping-implicit
//! stage map of [`super::Mechanical::stage_accel`] and `Phi'` its Jacobian,
//! applied by directional differences. Because `Phi` already solves the stiff
//! damping exactly, `I - Phi'` is `I` plus a small perturbation (inertia,
//! centrifugal and configuration terms times `h gamma`) and GMRES needs one or
//! two products. No restart: at most [`MAX_KRYLOV`] products per solve.

/// Most Krylov vectors per solve.
pub(crate) const MAX_KRYLOV: usize = 8;

/// Scratch memory of one GMRES solve of dimension `n`.
#[derive(Debug, Clone)]
pub(crate) struct Gmres {
    n: usize,
    /// Orthonormal basis `v_0..v_m`, vector-major.
    basis: Vec<f64>,
    /// Upper Hessenberg matrix, column-major `(MAX_KRYLOV + 1) x MAX_KRYLOV`.
    hess: Vec<f64>,
    cs: [f64; MAX_KRYLOV],
    sn: [f64; MAX_KRYLOV],
    g: [f64; MAX_KRYLOV + 1],
    /// The solution of the last solve.
    pub(crate) x: Vec<f64>,
}

impl Gmres {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            basis: vec![0.0; (MAX_KRYLOV + 1) * n],
            hess: vec![0.0; (MAX_KRYLOV + 1) * MAX_KRYLOV],
            cs: [0.0; MAX_KRYLOV],
            sn: [0.0; MAX_KRYLOV],
            g: [0.0; MAX_KRYLOV + 1],
            x: vec![0.0; n],
        }
    }

    /// Solve `A x = b` from `x = 0` until `|b - A x| <= rel_tol |b|` or
    /// [`MAX_KRYLOV`] products; `apply(v, out)` writes `out = A v`. Returns
    /// the number of products and the residual reached relative to `|b|`.
    pub(crate) fn solve(
        &mut self,
        b: &[f64],
        rel_tol: f64,
        mut apply: impl FnMut(&[f64], &mut [f64]),
    ) -> (usize, f64) {
        let n = self.n;
        let beta = norm(b);
        self.x.iter_mut().for_each(|v| *v = 0.0);
        if beta == 0.0 || !beta.is_finite() {
            return (0, if beta == 0.0 { 0.0 } else { f64::INFINITY });
        }
        for (v, bi) in self.basis[..n].iter_mut().zip(b) {
            *v = bi / beta;
        }
        self.g = [0.0; MAX_KRYLOV + 1];
        self.g[0] = beta;
        let rows = MAX_KRYLOV + 1;
        let mut m = 0;
        let mut resid = 1.0;
        while m < MAX_KRYLOV {
            let (done, rest) = self.basis.split_at_mut((m + 1) * n);
            let w = &mut rest[..n];
            apply(&done[m * n..], w);
            // Modified Gram-Schmidt against v_0..v_m.
            let col = &mut self.hess[m * rows..(m + 1) * rows];
            for j in 0..=m {
                let vj = &done[j * n..(j + 1) * n];
                let hj: f64 = vj.iter().zip(w.iter()).map(|(a, b)| a * b).sum();
                col[j] = hj;
                for (wi, vi) in w.iter_mut().zip(vj) {
                    *wi -= hj * vi;
                }
            }
            let hn = norm(w);
            col[m + 1] = hn;
            if hn > 0.0 {
                w.iter_mut().for_each(|v| *v /= hn);
            }
            // Apply the earlier rotations, then one that zeroes col[m + 1].
            for j in 0..m {
                let (a, b) = (col[j], col[j + 1]);
                col[j] = self.cs[j] * a + self.sn[j] * b;
                col[j + 1] = -self.sn[j] * a + self.cs[j] * b;
            }
            let r = col[m].hypot(col[m + 1]);
            let (c, s) = if r == 0.0 {
                (1.0, 0.0)
            } else {
                (col[m] / r, col[m + 1] / r)
            };
            self.cs[m] = c;
            self.sn[m] = s;
            col[m] = r;
            col[m + 1] = 0.0;
            self.g[m + 1] = -s * self.g[m];
            self.g[m] *= c;
            m += 1;
            resid = self.g[m].abs() / beta;
            if resid <= rel_tol || hn == 0.0 || !resid.is_finite() {
                break;
            }
        }
        // Back substitution for y in R y = g, then x = V y.
        let mut y = [0.0; MAX_KRYLOV];
        for i in (0..m).rev() {
            let mut s = self.g[i];
            for j in i + 1..m {
                s -= self.hess[j * rows + i] * y[j];
            }
            let d = self.hess[i * rows + i];
            y[i] = if d != 0.0 { s / d } else { 0.0 };
        }
        for (j, yj) in y.iter().enumerate().take(m) {
            let vj = &self.basis[j * n..(j + 1) * n];
            for (xi, vi) in self.x.iter_mut().zip(vj) {
                *xi += yj * vi;
            }
        }
        (m, resid)
    }
}

pub(crate) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_nonsymmetric_system_against_its_product() {
        // A = I + E with a non-symmetric E: check A x = b by multiplying back.
        let n = 6;
        let a = |i: usize, j: usize| {
            let e = 0.3 * (((i * 7 + j * 3) % 5) as f64 - 2.0) / 2.0;
            if i == j {
                1.0 + e
            } else {
                e / (1.0 + (i as f64 - j as f64).abs())
            }
        };
        let b: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
        let mut g = Gmres::new(n);
        let (m, r) = g.solve(&b, 1e-12, |v, out| {
            for i in 0..n {
                out[i] = (0..n).map(|j| a(i, j) * v[j]).sum();
            }
        });
        assert!(m <= n && r <= 1e-12, "{m} products, residual {r}");
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| a(i, j) * g.x[j]).sum();
            assert!((ax - b[i]).abs() < 1e-10, "row {i}: {ax} vs {}", b[i]);
        }
    }
}
