//! The dense Lagrangian formulation (paper Eq. 5-7), written term by term: the
//! test oracle of the O(N) recursion. O(N^2) memory, O(N^3) time.
//!
//! ```text
//!   M(theta) alpha + C(theta, omega) + B omega = tau e_1,
//!   M_jk = a_jk cos(theta_j - theta_k) + J_j delta_jk,
//!   C_j  = sum_k a_jk sin(theta_j - theta_k) omega_k^2,
//!   a_jk = sum_i m_i l_ij l_ik,  l_ij = L_j (j < i), c L_i (j = i), 0 (j > i),
//!   B = d^2 D / domega^2:  B_jj = b_j + b_{j+1},  B_{j,j+1} = B_{j+1,j} = -b_{j+1}.
//! ```

use crate::model::Chain;

/// Lever of angle `j` on the mass of link `i`: `dp_i/dtheta_j = l_ij u'(theta_j)`.
fn lever(chain: &Chain, i: usize, j: usize) -> f64 {
    use std::cmp::Ordering::*;
    match j.cmp(&i) {
        Less => chain.length[j],
        Equal => chain.lever[i],
        Greater => 0.0,
    }
}

/// The configuration-independent coefficients `a_jk`, row-major N x N.
pub fn coefficients(chain: &Chain) -> Vec<f64> {
    let n = chain.links();
    let mut a = vec![0.0; n * n];
    for j in 0..n {
        for k in 0..n {
            a[j * n + k] = (0..n)
                .map(|i| chain.mass[i] * lever(chain, i, j) * lever(chain, i, k))
                .sum();
        }
    }
    a
}

/// The mass matrix `M(theta)`, row-major N x N, kg m^2.
pub fn mass_matrix(chain: &Chain, theta: &[f64]) -> Vec<f64> {
    let n = chain.links();
    let mut m = coefficients(chain);
    for j in 0..n {
        for k in 0..n {
            m[j * n + k] *= (theta[j] - theta[k]).cos();
        }
        m[j * n + j] += chain.inertia[j];
    }
    m
}

/// The centrifugal vector `C(theta, omega)`, N m.
pub fn centrifugal(chain: &Chain, theta: &[f64], omega: &[f64]) -> Vec<f64> {
    let n = chain.links();
    let a = coefficients(chain);
    (0..n)
        .map(|j| {
            (0..n)
                .map(|k| a[j * n + k] * (theta[j] - theta[k]).sin() * omega[k] * omega[k])
                .sum()
        })
        .collect()
}

/// The damping matrix `B` in absolute angles, row-major N x N, N m s/rad.
pub fn damping_matrix(chain: &Chain) -> Vec<f64> {
    let n = chain.links();
    let b = &chain.damping;
    let mut m = vec![0.0; n * n];
    for j in 0..n {
        m[j * n + j] = b[j] + if j + 1 < n { b[j + 1] } else { 0.0 };
        if j + 1 < n {
            m[j * n + j + 1] = -b[j + 1];
            m[(j + 1) * n + j] = -b[j + 1];
        }
    }
    m
}

/// Forward dynamics by the dense formulation: `alpha = M^{-1}(tau e_1 - C - B omega)`.
pub fn accel(chain: &Chain, theta: &[f64], omega: &[f64], tau: f64) -> Vec<f64> {
    let n = chain.links();
    let m = mass_matrix(chain, theta);
    let c = centrifugal(chain, theta, omega);
    let b = damping_matrix(chain);
    // Velocity-dependent damping: joint k's torque b1_k |dq_k| dq_k acts on
    // theta_k (+) and theta_{k-1} (-), like the linear part.
    let rate = |k: usize| {
        if k == 0 {
            omega[0]
        } else {
            omega[k] - omega[k - 1]
        }
    };
    let quad = |k: usize| chain.damping_rate[k] * rate(k).abs() * rate(k);
    let mut r: Vec<f64> = (0..n)
        .map(|j| {
            let damp: f64 = (0..n).map(|k| b[j * n + k] * omega[k]).sum::<f64>() + quad(j)
                - if j + 1 < n { quad(j + 1) } else { 0.0 };
            let input = if j == 0 { tau } else { 0.0 };
            input - c[j] - damp
        })
        .collect();
    let l = crate::linalg::cholesky(&m, n).expect("the mass matrix is positive definite");
    crate::linalg::cholesky_solve(&l, n, &mut r);
    r
}
