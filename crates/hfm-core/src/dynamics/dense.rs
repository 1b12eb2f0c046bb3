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
//!
//! Loads ([`super::loads`]) add their generalized forces `G` to the right-hand
//! side, derived here by virtual work ([`generalized_forces`]).

use super::loads::Loads;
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
    solve_forward(chain, theta, omega, tau, None)
}

/// Forward dynamics under loads: `alpha = M^{-1}(tau e_1 + G - C - B omega)`
/// with `G` = [`generalized_forces`].
pub fn accel_with_loads(
    chain: &Chain,
    theta: &[f64],
    omega: &[f64],
    tau: f64,
    loads: &Loads,
) -> Vec<f64> {
    let g = generalized_forces(chain, theta, loads);
    solve_forward(chain, theta, omega, tau, Some(&g))
}

/// The loads' generalized forces on the absolute angles, N m, by the
/// principle of virtual work (Goldstein, *Classical Mechanics*, 3rd ed.,
/// Sec. 1.4, `Q_j = sum_i F_i . dr_i/dq_j`): `G_j = sum F . dx/dtheta_j` over the point forces,
/// with `dx/dtheta_j = L_j u'(theta_j)` for a point beyond link `j`,
/// `s u'(theta_k)` on link `k = j` itself, 0 before it; and a joint torque
/// `Q_k` on `q_k = theta_k - theta_{k-1}` does the work `Q_k (d theta_k - d
/// theta_{k-1})`, so `G_j += Q_j - Q_{j+1}`.
pub fn generalized_forces(chain: &Chain, theta: &[f64], loads: &Loads) -> Vec<f64> {
    let n = chain.links();
    let q = loads.joint_torques();
    let mut g: Vec<f64> = (0..n)
        .map(|j| q[j] - if j + 1 < n { q[j + 1] } else { 0.0 })
        .collect();
    for p in loads.point_forces() {
        for j in 0..=p.link {
            let lever = if j < p.link { chain.length[j] } else { p.at };
            let du = [theta[j].cos(), theta[j].sin()];
            g[j] += lever * (du[0] * p.force[0] + du[1] * p.force[1]);
        }
    }
    g
}

/// `alpha = M^{-1}(tau e_1 + G - C - B omega)`, `G` the extra generalized forces.
fn solve_forward(
    chain: &Chain,
    theta: &[f64],
    omega: &[f64],
    tau: f64,
    extra: Option<&[f64]>,
) -> Vec<f64> {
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
            input - c[j] - damp + extra.map_or(0.0, |g| g[j])
        })
        .collect();
    let l = crate::linalg::cholesky(&m, n).expect("the mass matrix is positive definite");
    crate::linalg::cholesky_solve(&l, n, &mut r);
    r
}

/// The chain as an ODE for the integrators, through the dense formulation
/// only (no code shared with the recursion): the oracle that the tolerance
/// sweeps integrate to check a tight run of the recursion. It allocates on
/// every call; it is for tests, not for speed.
#[derive(Debug, Clone)]
pub struct DenseSystem {
    chain: Chain,
    tau: f64,
}

impl DenseSystem {
    /// The chain under the constant motor torque `tau` (N m).
    pub fn new(chain: Chain, tau: f64) -> Self {
        Self { chain, tau }
    }

    /// `(M(theta) + hg B) x = r`, solved by Cholesky.
    fn solve_damped(&self, theta: &[f64], hg: f64, r: &mut [f64]) {
        let n = self.chain.links();
        let mut m = mass_matrix(&self.chain, theta);
        let b = damping_matrix(&self.chain);
        for (mi, bi) in m.iter_mut().zip(&b) {
            *mi += hg * bi;
        }
        let l = crate::linalg::cholesky(&m, n).expect("M + hg B is positive definite");
        crate::linalg::cholesky_solve(&l, n, r);
    }
}

impl crate::integrate::OdeSystem for DenseSystem {
    fn dim(&self) -> usize {
        2 * self.chain.links()
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.chain.links();
        let (theta, omega) = y.split_at(n);
        dy[..n].copy_from_slice(omega);
        dy[n..].copy_from_slice(&accel(&self.chain, theta, omega, self.tau));
    }
    fn periodic(&self) -> usize {
        self.chain.links()
    }
}

impl crate::integrate::Mechanical for DenseSystem {
    /// `(M + hg B) a = tau e_1 - C(q, v_stage) - B v_star` (linear damping only).
    fn stage_accel(
        &mut self,
        _t: f64,
        q: &[f64],
        v_stage: &[f64],
        v_star: &[f64],
        hg: f64,
        a: &mut [f64],
    ) {
        let n = self.chain.links();
        assert!(
            self.chain.damping_rate.iter().all(|&b1| b1 == 0.0),
            "the dense stage solve takes linear damping only"
        );
        let c = centrifugal(&self.chain, q, v_stage);
        let b = damping_matrix(&self.chain);
        for j in 0..n {
            let damp: f64 = (0..n).map(|k| b[j * n + k] * v_star[k]).sum();
            a[j] = if j == 0 { self.tau } else { 0.0 } - c[j] - damp;
        }
        self.solve_damped(q, hg, a);
    }
    fn damped_solve(&mut self, q: &[f64], v: &[f64], hg: f64, out: &mut [f64]) {
        let n = self.chain.links();
        let b = damping_matrix(&self.chain);
        for j in 0..n {
            out[j] = (0..n).map(|k| b[j * n + k] * v[k]).sum();
        }
        self.solve_damped(q, hg, out);
    }
}
