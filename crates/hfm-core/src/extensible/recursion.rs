//! The O(N) articulated-body recursion of the extensible chain ([`super`]).
//!
//! Planar spatial vectors `(w, v_x, v_y)` and `(n, f_x, f_y)` are referred
//! to the joint point `P_{k-1}` of body `k` (the rod of link `k`), with
//! world-aligned axes. The joint between body `k - 1` and body `k` turns
//! about `P_{k-1}` and slides along `u_k`: its motion subspace there is
//!
//! ```text
//!   S_k = [[1, 0], [0, u_x], [0, u_y]],   joint rates (dq_k, ds_k/dt).
//! ```
//!
//! The accelerations are the classical ones of the body-fixed point at the
//! reference point. The mass point lies `rho_k = (s_k + c L_k) u_k` from
//! `P_{k-1}`, so body `k`'s inertia about it and its velocity-product bias
//! are those of the rigid chain with `rho_k` for `c L_k`:
//!
//! ```text
//!   I_k = [[J_k + m rho.rho, -m rho_y, m rho_x], [-m rho_y, m, 0], [m rho_x, 0, m]],
//!   b_k = (0, -m omega_k^2 rho_k).
//! ```
//!
//! The shift to the parent's reference point is `d_k = P_{k-1} - P_{k-2} =
//! (s_{k-1} + L_{k-1}) u_{k-1}`, and the joint's velocity-product
//! acceleration holds the parent's centripetal term and the Coriolis term of
//! sliding along a turning direction (the body-fixed point at `P_{k-1}`
//! moves as `a = a_P + s'' u_k + 2 s' omega_k u'_k`):
//!
//! ```text
//!   c_k = (0, -omega_{k-1}^2 d_k + 2 (ds_k/dt) omega_k u'_k),   u' = (cos theta, sin theta).
//! ```
//!
//! Backward pass (`k = N..1`): `U = I^A S` (3 x 2), `D = S^T U + h_arm
//! diag(b_k, c_a,k)` (2 x 2), `u = Q_k - S^T p^A`, `I^A_{k-1} += X^T (I^A -
//! U D^-1 U^T) X`, `p^A_{k-1} += X^T (p^A + I' c_k + U D^-1 u)`; forward pass:
//! `a' = X a_{k-1} + c_k`, `ddq = D^-1 (u - U^T a')`, `a_k = a' + S ddq`
//! (Featherstone 2008, Table 7.1 with multi-degree-of-freedom joints).
//! `h_arm` is the implicit integrators' `h gamma` (zero for the plain
//! dynamics), as for the rigid chain ([`crate::dynamics::implicit_accel_into`]).

use super::ExtensibleChain;

/// What the inward pass leaves for the outward pass, per body.
#[derive(Debug, Clone, Copy, Default)]
struct Body {
    /// Direction `u_k` of the slider.
    dir: [f64; 2],
    /// The columns of `U = I^A S`.
    col: [[f64; 3]; 2],
    /// `D^-1`, symmetric: `[d00, d01, d11]`.
    dinv: [f64; 3],
    /// `u = Q - S^T p^A`.
    u: [f64; 2],
    /// Shift `d_k` from the parent's joint point, m.
    d: [f64; 2],
    /// Velocity-product acceleration `c_k` (linear part), m/s^2.
    c: [f64; 2],
}

/// Preallocated scratch memory of the recursion: create once per chain size,
/// reuse for every evaluation (the hot path allocates nothing).
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Joint forces `Q_k = (torque about P_{k-1}, N m; axial force, N)`.
    force: Vec<[f64; 2]>,
    bodies: Vec<Body>,
    sin: Vec<f64>,
    cos: Vec<f64>,
}

/// `X^T I X` of the symmetric `I = [A, B, C, M11, M12, M22]` for the shift `d`.
#[inline]
fn shift_inertia(i: [f64; 6], [dx, dy]: [f64; 2]) -> [f64; 6] {
    let [a, b, c, m11, m12, m22] = i;
    let col1 = b - dy * m11 + dx * m12;
    let col2 = c - dy * m12 + dx * m22;
    let col0 = a - dy * b + dx * c;
    [col0 - dy * col1 + dx * col2, col1, col2, m11, m12, m22]
}

/// `I v` of the symmetric `I = [A, B, C, M11, M12, M22]`.
#[inline]
fn times(i: &[f64; 6], v: [f64; 3]) -> [f64; 3] {
    let [a, b, c, m11, m12, m22] = *i;
    [
        a * v[0] + b * v[1] + c * v[2],
        b * v[0] + m11 * v[1] + m12 * v[2],
        c * v[0] + m12 * v[1] + m22 * v[2],
    ]
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Workspace {
    /// Scratch space for a chain of `n` links.
    pub fn new(n: usize) -> Self {
        Self {
            force: vec![[0.0; 2]; n],
            bodies: vec![Body::default(); n],
            sin: vec![0.0; n],
            cos: vec![0.0; n],
        }
    }

    /// The joint forces at the coordinates `q` under the torque `tau`: the
    /// motor torque, the joint springs and the axial springs at `q`, the
    /// linear joint and axial damping at the rates `v`, the rate-dependent
    /// joint damping at `w`.
    pub(crate) fn set_forces(
        &mut self,
        ext: &ExtensibleChain,
        q: &[f64],
        v: &[f64],
        w: &[f64],
        tau: f64,
    ) {
        let n = ext.links();
        let c = &ext.chain;
        let (theta, s) = q.split_at(n);
        let (omega, rate) = v.split_at(n);
        let springs = c.springs();
        for k in 0..n {
            let dq = crate::dynamics::joint_rate(omega, k);
            let dw = crate::dynamics::joint_rate(&w[..n], k);
            let mut torque = -c.damping[k] * dq - c.damping_rate[k] * dw.abs() * dw;
            if let Some(sp) = springs {
                torque += sp.torque(theta, k);
            }
            let axial = -ext.axial.stiffness[k] * s[k] - ext.axial.damping[k] * rate[k];
            self.force[k] = [torque, axial];
        }
        self.force[0][0] += tau;
    }

    /// The joint forces `B v` (the damping's, positive): for
    /// `(M + h_arm B)^-1 B v`.
    pub(crate) fn set_damping_forces(&mut self, ext: &ExtensibleChain, v: &[f64]) {
        let n = ext.links();
        let (omega, rate) = v.split_at(n);
        for k in 0..n {
            let dq = crate::dynamics::joint_rate(omega, k);
            self.force[k] = [ext.chain.damping[k] * dq, ext.axial.damping[k] * rate[k]];
        }
    }

    /// Solve `(M(q) + h_arm B) ddq = Q - bias(q, v)` for the joint forces set
    /// before, and write the accelerations `(alpha, s'')` (absolute angular,
    /// rad/s^2, and axial, m/s^2) into `acc`. `v = None` is the chain at
    /// rest (no bias).
    ///
    /// # Panics
    /// If a slice length differs from `2 N`.
    pub(crate) fn recursion(
        &mut self,
        ext: &ExtensibleChain,
        q: &[f64],
        v: Option<&[f64]>,
        h_arm: f64,
        acc: &mut [f64],
    ) {
        let n = ext.links();
        assert!(
            q.len() == 2 * n && acc.len() == 2 * n && self.bodies.len() == n,
            "slice lengths must be twice the number of links"
        );
        let c = &ext.chain;
        let (theta, s) = q.split_at(n);
        crate::trig::sin_cos_into(theta, &mut self.sin, &mut self.cos);
        let rate = |k: usize| v.map_or(0.0, |v| v[k]);
        let mut carry = [0.0f64; 6];
        let mut carry_p = [0.0f64; 3];
        for k in (0..n).rev() {
            let (ux, uy) = (self.sin[k], -self.cos[k]);
            let (m, wk, sdot) = (c.mass[k], rate(k), rate(n + k));
            let rho = s[k] + c.lever[k];
            let (rx, ry) = (rho * ux, rho * uy);
            let d = if k > 0 {
                let l = s[k - 1] + c.length[k - 1];
                [l * self.sin[k - 1], -l * self.cos[k - 1]]
            } else {
                [0.0; 2]
            };
            let wp = if k > 0 { rate(k - 1) } else { 0.0 };
            // u'_k = (cos, sin) = (-u_y, u_x).
            let cor = 2.0 * sdot * wk;
            let cv = [-wp * wp * d[0] - cor * uy, -wp * wp * d[1] + cor * ux];
            let ia = [
                carry[0] + c.inertia[k] + m * rho * rho,
                carry[1] - m * ry,
                carry[2] + m * rx,
                carry[3] + m,
                carry[4],
                carry[5] + m,
            ];
            let mw2 = m * wk * wk;
            let p = [carry_p[0], carry_p[1] - mw2 * rx, carry_p[2] - mw2 * ry];
            let s1 = [0.0, ux, uy];
            let col0 = [ia[0], ia[1], ia[2]];
            let col1 = times(&ia, s1);
            let d00 = col0[0] + h_arm * c.damping[k];
            let d01 = col1[0];
            let d11 = dot(s1, col1) + h_arm * ext.axial.damping[k];
            let det = d00 * d11 - d01 * d01;
            let dinv = [d11 / det, -d01 / det, d00 / det];
            let [f0, f1] = self.force[k];
            let u = [f0 - p[0], f1 - (ux * p[1] + uy * p[2])];
            self.bodies[k] = Body {
                dir: [ux, uy],
                col: [col0, col1],
                dinv,
                u,
                d,
                c: cv,
            };
            if k == 0 {
                break;
            }
            // W = U D^-1 (3 x 2): I' = I^A - W U^T, p' = p + I' c + W u.
            let w0: [f64; 3] = std::array::from_fn(|r| col0[r] * dinv[0] + col1[r] * dinv[1]);
            let w1: [f64; 3] = std::array::from_fn(|r| col0[r] * dinv[1] + col1[r] * dinv[2]);
            let red = |r: usize, q: usize| w0[r] * col0[q] + w1[r] * col1[q];
            let ip = [
                ia[0] - red(0, 0),
                ia[1] - red(0, 1),
                ia[2] - red(0, 2),
                ia[3] - red(1, 1),
                ia[4] - red(1, 2),
                ia[5] - red(2, 2),
            ];
            let ic = times(&ip, [0.0, cv[0], cv[1]]);
            let pp: [f64; 3] = std::array::from_fn(|r| p[r] + ic[r] + w0[r] * u[0] + w1[r] * u[1]);
            carry = shift_inertia(ip, d);
            carry_p = [pp[0] - d[1] * pp[1] + d[0] * pp[2], pp[1], pp[2]];
        }
        // Outward.
        let (mut aw, mut ax, mut ay) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let b = self.bodies[k];
            let a1 = [aw, ax - b.d[1] * aw + b.c[0], ay + b.d[0] * aw + b.c[1]];
            let r0 = b.u[0] - dot(b.col[0], a1);
            let r1 = b.u[1] - dot(b.col[1], a1);
            let q0 = b.dinv[0] * r0 + b.dinv[1] * r1;
            let q1 = b.dinv[1] * r0 + b.dinv[2] * r1;
            aw = a1[0] + q0;
            ax = a1[1] + b.dir[0] * q1;
            ay = a1[2] + b.dir[1] * q1;
            acc[k] = aw;
            acc[n + k] = q1;
        }
    }
}
