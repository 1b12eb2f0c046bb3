//! The planar articulated-body recursion (see the module docs of [`super`]).

use super::loads::{spatial_forces_into, Loads};
use crate::model::Chain;

/// What the inward pass leaves for the outward pass, per body.
#[derive(Debug, Clone, Copy, Default)]
struct Body {
    /// `U = I^A S`: the first column of the articulated inertia.
    u_col: [f64; 3],
    /// `1 / D`.
    inv_d: f64,
    /// `u = Q - S.p^A`.
    u: f64,
    /// Shift `d_k` from the parent's joint to this joint, m.
    d: [f64; 2],
    /// Velocity-product acceleration `c_k` of this joint point, m/s^2.
    c: [f64; 2],
}

/// Preallocated scratch memory of the O(N) recursions: create once per chain
/// size, reuse for every evaluation (the hot path allocates nothing).
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Joint torques `Q_k` in joint coordinates, N m.
    pub(crate) torque: Vec<f64>,
    bodies: Vec<Body>,
    pub(crate) scratch_x: Vec<f64>,
    pub(crate) scratch_y: Vec<f64>,
    /// External spatial forces `(n, f_x, f_y)` per body about its joint
    /// point, N m and N ([`super::loads`]).
    pub(crate) ext: Vec<[f64; 3]>,
    /// `sin theta_k`, `cos theta_k` of the evaluation in progress.
    sin: Vec<f64>,
    cos: Vec<f64>,
}

impl Workspace {
    /// Scratch space for a chain of `n` links.
    pub fn new(n: usize) -> Self {
        Self {
            torque: vec![0.0; n],
            bodies: vec![Body::default(); n],
            scratch_x: vec![0.0; n],
            scratch_y: vec![0.0; n],
            ext: vec![[0.0; 3]; n],
            sin: vec![0.0; n],
            cos: vec![0.0; n],
        }
    }

    /// Number of links this workspace serves.
    pub fn links(&self) -> usize {
        self.torque.len()
    }

    /// `Q_k = tau delta_k1 - b_k dq_k(omega) - b1_k |dq_k(w)| dq_k(w)`: the
    /// linear damping at the rates `omega`, the velocity-dependent part at `w`.
    #[inline]
    pub(crate) fn set_damping_torques(
        &mut self,
        chain: &Chain,
        omega: &[f64],
        w: Option<&[f64]>,
        tau: f64,
    ) {
        // One pass; `omega[k] - prev` is `joint_rate` (`x - 0.0 == x` for k = 0).
        let n = self.torque.len();
        let (b, b1, omega) = (&chain.damping[..n], &chain.damping_rate[..n], &omega[..n]);
        let torque = &mut self.torque[..n];
        let mut prev = 0.0;
        match w {
            None => {
                for k in 0..n {
                    let o = omega[k];
                    torque[k] = -b[k] * (o - prev);
                    prev = o;
                }
            }
            Some(w) => {
                let w = &w[..n];
                let mut prev_w = 0.0;
                for k in 0..n {
                    let (o, wk) = (omega[k], w[k]);
                    let mut q = -b[k] * (o - prev);
                    if b1[k] != 0.0 {
                        let dq = wk - prev_w;
                        q -= b1[k] * dq.abs() * dq;
                    }
                    torque[k] = q;
                    prev = o;
                    prev_w = wk;
                }
            }
        }
        self.torque[0] += tau;
    }

    /// Add the loads: their joint torques to `Q`, their point forces to the
    /// external spatial forces that [`Workspace::recursion`] takes with
    /// `LOADED = true`.
    #[inline]
    pub(crate) fn add_loads(&mut self, theta: &[f64], loads: &Loads) {
        for (q, l) in self.torque.iter_mut().zip(loads.joint_torques()) {
            *q += l;
        }
        spatial_forces_into(theta, loads, &mut self.ext);
    }

    /// Solve `(M_q + h_arm B_q) ddq = Q - bias(theta, omega)` for the joint
    /// torques in `self.torque`, and write the absolute accelerations
    /// `alpha = T ddq`. `omega = None` means the chain at rest (no bias).
    /// With `LOADED` the external forces in `self.ext` enter the bias,
    /// `p_k = v_k x* I_k v_k - f_k` (Featherstone 2008, Sec. 7.3: the
    /// external forces `f^x` of the articulated-body algorithm's first pass); without,
    /// the code is that of the free chain.
    ///
    /// The links' directions are computed first, in one pass; the inward
    /// pass carries the children's articulated inertia in registers, the
    /// outward pass reads what it stored.
    #[inline]
    pub(crate) fn recursion<const LOADED: bool>(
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
        if let Some(o) = omega {
            assert_eq!(o.len(), n, "slice lengths must equal the number of links");
        }
        // All directions first, in one branch-free (vectorised) pass.
        crate::trig::sin_cos_into(theta, &mut self.sin[..n], &mut self.cos[..n]);
        if h_arm == 0.0 {
            self.passes::<LOADED, false>(chain, omega, h_arm, alpha);
        } else {
            self.passes::<LOADED, true>(chain, omega, h_arm, alpha);
        }
    }

    /// The two passes of [`Workspace::recursion`], on the directions in
    /// `self.sin`, `self.cos`. Without `ARMATURE` (`h_arm = 0`) the reduced
    /// inertia `I^A - U U^T / D` has an exactly zero first row and column
    /// (`D = S.U`: the joint transmits no torque beyond `Q_k`) and the
    /// reduced bias's moment `S.p' = Q_k`; the code uses both identities
    /// instead of computing them with rounding.
    #[inline(always)]
    fn passes<const LOADED: bool, const ARMATURE: bool>(
        &mut self,
        chain: &Chain,
        omega: Option<&[f64]>,
        h_arm: f64,
        alpha: &mut [f64],
    ) {
        let n = chain.links();
        let w = |k: usize| omega.map_or(0.0, |o| o[k]);
        let (length, mass, lever, inertia, damping) = (
            &chain.length[..n],
            &chain.mass[..n],
            &chain.lever[..n],
            &chain.inertia[..n],
            &chain.damping[..n],
        );
        let bodies = &mut self.bodies[..n];
        let torque = &self.torque[..n];
        let (sin, cos) = (&self.sin[..n], &self.cos[..n]);
        // Not even the slice's bounds check for the free chain.
        let ext: &[[f64; 3]] = if LOADED { &self.ext[..n] } else { &[] };

        // Inward: articulated inertia [A, B, C, M11, M12, M22] and bias of the
        // subtree beyond joint k, shifted onto joint k (the carry).
        let mut carry = [0.0f64; 6];
        let mut carry_p = [0.0f64; 3];
        for k in (0..n).rev() {
            let (ux, uy) = (sin[k], -cos[k]);
            let (m, lv, wk) = (mass[k], lever[k], w(k));
            let (rx, ry) = (lv * ux, lv * uy);
            let (d, c) = if k > 0 {
                let (sp, cp) = (sin[k - 1], cos[k - 1]);
                let lp = length[k - 1];
                let wp = w(k - 1);
                let (dx, dy) = (lp * sp, -lp * cp);
                ([dx, dy], [-wp * wp * dx, -wp * wp * dy])
            } else {
                ([0.0; 2], [0.0; 2])
            };
            let a = carry[0] + inertia[k] + m * lv * lv;
            let b = carry[1] - m * ry;
            let cc = carry[2] + m * rx;
            let (m11, m12, m22) = (carry[3] + m, carry[4], carry[5] + m);
            let mw2 = -m * wk * wk;
            let mut p = [carry_p[0], carry_p[1] + mw2 * rx, carry_p[2] + mw2 * ry];
            if LOADED {
                let [en, ex, ey] = ext[k];
                p = [p[0] - en, p[1] - ex, p[2] - ey];
            }
            let inv_d = 1.0 / (a + h_arm * damping[k]);
            let u = torque[k] - p[0];
            bodies[k] = Body {
                u_col: [a, b, cc],
                inv_d,
                u,
                d,
                c,
            };
            if k == 0 {
                break;
            }
            // I' = I^A - U U^T / D, p' = p^A + I' c + U u / D.
            let (bd, cd) = (b * inv_d, cc * inv_d);
            let (a2, b2, c2) = if ARMATURE {
                let ad = a * inv_d;
                (a - a * ad, b - b * ad, cc - cc * ad)
            } else {
                (0.0, 0.0, 0.0)
            };
            let n11 = m11 - b * bd;
            let n12 = m12 - b * cd;
            let n22 = m22 - cc * cd;
            let [cx, cy] = c;
            let ud = u * inv_d;
            let p0 = if ARMATURE {
                p[0] + b2 * cx + c2 * cy + a * ud
            } else {
                torque[k]
            };
            let p1 = p[1] + n11 * cx + n12 * cy + b * ud;
            let p2 = p[2] + n12 * cx + n22 * cy + cc * ud;
            // X^T I' X and X^T p' onto the parent's joint.
            let [dx, dy] = d;
            let (col0, col1, col2) = if ARMATURE {
                let col1 = b2 - n11 * dy + n12 * dx;
                let col2 = c2 - n12 * dy + n22 * dx;
                (a2 - b2 * dy + c2 * dx, col1, col2)
            } else {
                (0.0, n12 * dx - n11 * dy, n22 * dx - n12 * dy)
            };
            let a_next = if ARMATURE {
                col0 - dy * col1 + dx * col2
            } else {
                dx * col2 - dy * col1
            };
            carry = [a_next, col1, col2, n11, n12, n22];
            carry_p = [p0 - dy * p1 + dx * p2, p1, p2];
        }

        // Outward: a' = X a_{k-1} + c_k, ddq = (u - U.a')/D, a_k = a' + S ddq.
        let (mut aw, mut ax, mut ay) = (0.0, 0.0, 0.0);
        for (body, al) in bodies.iter().zip(alpha.iter_mut()) {
            let [dx, dy] = body.d;
            let [cx, cy] = body.c;
            ax += -dy * aw + cx;
            ay += dx * aw + cy;
            let [a, b, cc] = body.u_col;
            aw += (body.u - (a * aw + b * ax + cc * ay)) * body.inv_d;
            *al = aw;
        }
    }
}
