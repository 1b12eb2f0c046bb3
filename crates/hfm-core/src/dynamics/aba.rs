//! The planar articulated-body recursion (see the module docs of [`super`]).

use super::joint_rate;
use crate::model::Chain;

/// Preallocated scratch memory of the O(N) recursions: create once per chain
/// size, reuse for every evaluation (the hot path allocates nothing).
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Joint torques `Q_k` in joint coordinates, N m.
    pub(crate) torque: Vec<f64>,
    /// Articulated inertia of each body about its joint, `[A, B, C, M11, M12, M22]`.
    ia: Vec<[f64; 6]>,
    /// Articulated bias force of each body, `(n, fx, fy)`.
    pa: Vec<[f64; 3]>,
    /// `u_k = Q_k - S.p^A_k` and `1/D_k`.
    u: Vec<f64>,
    inv_d: Vec<f64>,
    /// Shift `d_k` from the parent's joint to this joint, and `c_k`.
    d: Vec<[f64; 2]>,
    c: Vec<[f64; 2]>,
    pub(crate) scratch_x: Vec<f64>,
    pub(crate) scratch_y: Vec<f64>,
}

impl Workspace {
    /// Scratch space for a chain of `n` links.
    pub fn new(n: usize) -> Self {
        Self {
            torque: vec![0.0; n],
            ia: vec![[0.0; 6]; n],
            pa: vec![[0.0; 3]; n],
            u: vec![0.0; n],
            inv_d: vec![0.0; n],
            d: vec![[0.0; 2]; n],
            c: vec![[0.0; 2]; n],
            scratch_x: vec![0.0; n],
            scratch_y: vec![0.0; n],
        }
    }

    /// Number of links this workspace serves.
    pub fn links(&self) -> usize {
        self.torque.len()
    }

    /// `Q_k = tau delta_k1 - b_k dq_k(omega)`.
    #[inline]
    pub(crate) fn set_damping_torques(&mut self, chain: &Chain, omega: &[f64], tau: f64) {
        for (k, q) in self.torque.iter_mut().enumerate() {
            *q = -chain.damping[k] * joint_rate(omega, k);
        }
        self.torque[0] += tau;
    }

    /// Solve `(M_q + h_arm B_q) ddq = Q - bias(theta, omega)` for the joint
    /// torques in `self.torque`, and write the absolute accelerations
    /// `alpha = T ddq`. `omega = None` means the chain at rest (no bias).
    pub(crate) fn recursion(
        &mut self,
        chain: &Chain,
        theta: &[f64],
        omega: Option<&[f64]>,
        h_arm: f64,
        alpha: &mut [f64],
    ) {
        let n = chain.links();
        assert!(
            theta.len() == n && alpha.len() == n && self.links() == n,
            "slice lengths must equal the number of links"
        );
        let w = |k: usize| omega.map_or(0.0, |o| o[k]);

        // Kinematics and rigid-body terms, outward.
        let (mut prev_ux, mut prev_uy, mut prev_l, mut prev_w) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..n {
            let (s, c) = theta[k].sin_cos();
            let (ux, uy) = (s, -c);
            let (m, lv, wk) = (chain.mass[k], chain.lever[k], w(k));
            let (rx, ry) = (lv * ux, lv * uy);
            self.ia[k] = [
                chain.inertia[k] + m * lv * lv,
                -m * ry,
                m * rx,
                m,
                0.0,
                m,
            ];
            let mw2 = -m * wk * wk;
            self.pa[k] = [0.0, mw2 * rx, mw2 * ry];
            let (dx, dy) = (prev_l * prev_ux, prev_l * prev_uy);
            self.d[k] = [dx, dy];
            self.c[k] = [-prev_w * prev_w * dx, -prev_w * prev_w * dy];
            (prev_ux, prev_uy, prev_l, prev_w) = (ux, uy, chain.length[k], wk);
        }

        // Articulated inertias and bias forces, inward.
        for k in (0..n).rev() {
            let [a, b, cc, m11, m12, m22] = self.ia[k];
            let dk = a + h_arm * chain.damping[k];
            let inv_d = 1.0 / dk;
            let u = self.torque[k] - self.pa[k][0];
            self.inv_d[k] = inv_d;
            self.u[k] = u;
            if k == 0 {
                break;
            }
            // I' = I^A - U U^T / D with U = (a, b, cc).
            let a2 = a - a * a * inv_d;
            let b2 = b - a * b * inv_d;
            let c2 = cc - a * cc * inv_d;
            let n11 = m11 - b * b * inv_d;
            let n12 = m12 - b * cc * inv_d;
            let n22 = m22 - cc * cc * inv_d;
            let [c1x, c1y] = self.c[k];
            let ud = u * inv_d;
            let p0 = self.pa[k][0] + b2 * c1x + c2 * c1y + a * ud;
            let p1 = self.pa[k][1] + n11 * c1x + n12 * c1y + b * ud;
            let p2 = self.pa[k][2] + n12 * c1x + n22 * c1y + cc * ud;
            let [dx, dy] = self.d[k];
            // X^T I' X and X^T p' onto the parent's joint.
            let col0 = [
                a2 - b2 * dy + c2 * dx,
                b2 - n11 * dy + n12 * dx,
                c2 - n12 * dy + n22 * dx,
            ];
            let parent = &mut self.ia[k - 1];
            parent[0] += col0[0] - dy * col0[1] + dx * col0[2];
            parent[1] += col0[1];
            parent[2] += col0[2];
            parent[3] += n11;
            parent[4] += n12;
            parent[5] += n22;
            let pp = &mut self.pa[k - 1];
            pp[0] += p0 - dy * p1 + dx * p2;
            pp[1] += p1;
            pp[2] += p2;
        }

        // Accelerations, outward: a' = X a_{k-1} + c_k, ddq = (u - U.a')/D.
        let (mut aw, mut ax, mut ay) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let [dx, dy] = self.d[k];
            let [cx, cy] = self.c[k];
            let (px, py) = (ax - dy * aw + cx, ay + dx * aw + cy);
            let [a, b, cc, ..] = self.ia[k];
            let ddq = (self.u[k] - (a * aw + b * px + cc * py)) * self.inv_d[k];
            aw += ddq;
            ax = px;
            ay = py;
            alpha[k] = aw;
        }
    }
}
