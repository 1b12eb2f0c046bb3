//! The dense oracle of the extensible chain: `M(q)` and the velocity-product
//! terms built from the mass points' Jacobians, solved by Cholesky in
//! O(N^3). Independent of the recursion ([`super::Workspace`]); the tests
//! compare the two.
//!
//! With `ell_ik = s_k + L_k` for `k < i` and `s_i + c L_i` for `k = i`, the
//! mass point `x_i = sum_{k<=i} ell_ik u_k` has the Jacobian columns
//! `dx_i/dtheta_k = ell_ik u'_k` and `dx_i/ds_k = u_k` (`k <= i`), and
//!
//! ```text
//!   x_i'' = sum_{k<=i} (ell_ik alpha_k u'_k + s_k'' u_k) + gamma_i,
//!   gamma_i = sum_{k<=i} (2 s_k' omega_k u'_k - ell_ik omega_k^2 u_k).
//! ```
//!
//! d'Alembert's principle gives `M q'' = G - sum_i m_i J_i^T gamma_i` with
//! `M = sum_i m_i J_i^T J_i + diag(J)` and `G` the generalized forces: on
//! `theta_j` the joint torques `Q_j - Q_{j+1}` (relative to absolute
//! angles), on `s_j` the axial force.

use super::ExtensibleChain;
use crate::linalg::{cholesky, cholesky_solve};

/// `(u_k, u'_k)` of every link.
fn directions(theta: &[f64]) -> Vec<([f64; 2], [f64; 2])> {
    theta
        .iter()
        .map(|&t| {
            let (s, c) = t.sin_cos();
            ([s, -c], [c, s])
        })
        .collect()
}

/// `ell_ik`: the lever of coordinate `theta_k` at mass point `i` (`k <= i`).
fn lever(ext: &ExtensibleChain, s: &[f64], i: usize, k: usize) -> f64 {
    let c = ext.chain();
    if k < i {
        s[k] + c.length[k]
    } else {
        s[k] + c.lever[k]
    }
}

/// The kinetic energy at the state `y = (theta, s, omega, s')`, J.
pub fn kinetic_energy(ext: &ExtensibleChain, y: &[f64]) -> f64 {
    let n = ext.links();
    let (theta, s, omega, rate) = (&y[..n], &y[n..2 * n], &y[2 * n..3 * n], &y[3 * n..]);
    let dirs = directions(theta);
    let c = ext.chain();
    let mut t = 0.0;
    for i in 0..n {
        let mut v = [0.0, 0.0];
        for k in 0..=i {
            let (u, up) = dirs[k];
            let l = lever(ext, s, i, k);
            for r in 0..2 {
                v[r] += l * omega[k] * up[r] + rate[k] * u[r];
            }
        }
        t += 0.5 * c.mass[i] * (v[0] * v[0] + v[1] * v[1]);
        t += 0.5 * c.inertia[i] * omega[i] * omega[i];
    }
    t
}

/// The mass matrix `M(q)` (`2N x 2N`, row-major; coordinates `(theta, s)`).
pub fn mass_matrix(ext: &ExtensibleChain, q: &[f64]) -> Vec<f64> {
    let n = ext.links();
    let (theta, s) = q.split_at(n);
    let dirs = directions(theta);
    let c = ext.chain();
    let dim = 2 * n;
    let mut m = vec![0.0; dim * dim];
    let mut jac = vec![[0.0; 2]; dim];
    for i in 0..n {
        jac.iter_mut().for_each(|j| *j = [0.0; 2]);
        for k in 0..=i {
            let (u, up) = dirs[k];
            let l = lever(ext, s, i, k);
            jac[k] = [l * up[0], l * up[1]];
            jac[n + k] = u;
        }
        for a in 0..dim {
            for b in 0..dim {
                m[a * dim + b] += c.mass[i] * (jac[a][0] * jac[b][0] + jac[a][1] * jac[b][1]);
            }
        }
        m[i * dim + i] += c.inertia[i];
    }
    m
}

/// The accelerations `(alpha, s'')` at the state `y` under the motor torque
/// `tau`, every force of the model included (oracle of the recursion).
pub fn accel(ext: &ExtensibleChain, y: &[f64], tau: f64) -> Vec<f64> {
    let n = ext.links();
    let dim = 2 * n;
    let (q, v) = y.split_at(dim);
    let (theta, s) = q.split_at(n);
    let (omega, rate) = v.split_at(n);
    let dirs = directions(theta);
    let c = ext.chain();
    // Joint torques (relative) and axial forces.
    let mut torque = vec![0.0; n];
    let mut g = vec![0.0; dim];
    for k in 0..n {
        let dq = crate::dynamics::joint_rate(omega, k);
        torque[k] = -(c.damping[k] + c.damping_rate[k] * dq.abs()) * dq;
        if let Some(sp) = c.springs() {
            torque[k] += sp.torque(theta, k);
        }
        g[n + k] = -ext.axial().stiffness()[k] * s[k] - ext.axial().damping()[k] * rate[k];
    }
    torque[0] += tau;
    for j in 0..n {
        g[j] = torque[j] - if j + 1 < n { torque[j + 1] } else { 0.0 };
    }
    // Velocity-product terms.
    for i in 0..n {
        let mut gamma = [0.0, 0.0];
        for k in 0..=i {
            let (u, up) = dirs[k];
            let l = lever(ext, s, i, k);
            for r in 0..2 {
                gamma[r] += 2.0 * rate[k] * omega[k] * up[r] - l * omega[k] * omega[k] * u[r];
            }
        }
        for k in 0..=i {
            let (u, up) = dirs[k];
            let l = lever(ext, s, i, k);
            g[k] -= c.mass[i] * l * (up[0] * gamma[0] + up[1] * gamma[1]);
            g[n + k] -= c.mass[i] * (u[0] * gamma[0] + u[1] * gamma[1]);
        }
    }
    let m = mass_matrix(ext, q);
    let l = cholesky(&m, dim).expect("the mass matrix is positive definite");
    cholesky_solve(&l, dim, &mut g);
    g
}
