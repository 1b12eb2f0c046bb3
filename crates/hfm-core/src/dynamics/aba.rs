//! The planar articulated-body recursion (see the module docs of [`super`]).

use super::loads::{spatial_forces_into, Loads};
use crate::model::Chain;

/// What the inward pass leaves for the outward pass, per body.
#[derive(Debug, Clone, Copy, Default)]
struct Body {
    /// The outward pass's affine map, already divided by `D`:
    /// `alpha_k = f_w w + f_x a_x + f_y a_y + f_1` in the parent's joint
    /// acceleration `(w, a_x, a_y)` ([`Workspace::passes`]).
    coef: [f64; 4],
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
        // The paper's rig with the passes' length known to the compiler
        // (unrolled: 86 -> 73 ns per evaluation, criterion `accel_into/3`).
        match (n, h_arm == 0.0) {
            (3, true) => self.passes::<LOADED, false, 3>(chain, omega, h_arm, alpha),
            (3, false) => self.passes::<LOADED, true, 3>(chain, omega, h_arm, alpha),
            (_, true) => self.passes::<LOADED, false, 0>(chain, omega, h_arm, alpha),
            (_, false) => self.passes::<LOADED, true, 0>(chain, omega, h_arm, alpha),
        }
    }

    /// The two passes of [`Workspace::recursion`], on the directions in
    /// `self.sin`, `self.cos`, written so that each link adds as short a
    /// chain of dependent operations as the algebra allows (the passes are
    /// sequential in the links; their cost is that chain's latency, not the
    /// number of operations).
    ///
    /// With `U = (a, b, c)` the first column of `I^A`, `r = (1, -d_y, d_x)`
    /// the shift onto the parent (`X^T v = (r.v, v_x, v_y)`), `g = U.r = a + g'`,
    /// `g' = c d_x - b d_y`, `e = U.c_k = b c_x + c c_y`, `s = u - e` and
    /// `kappa = h_arm b_k - g'`:
    ///
    /// ```text
    ///   I' r = I^A r - U g / D:  (I' r)_x = P + b kappa / D,  (I' r)_y = Q + c kappa / D,
    ///     P = M12 d_x - M11 d_y,  Q = M22 d_x - M12 d_y,
    ///   r.I' r = (d_x Q - d_y P) + (g h_arm b_k + g' kappa) / D,
    ///   I'_xx = M11 - b^2/D,  I'_xy = M12 - b c/D,  I'_yy = M22 - c^2/D,
    ///   p' = p^A + I^A c_k + U s / D,   r.p' = Q_k + (d_x X_y - d_y X_x) - kappa s / D,
    ///     X = p^A_xy + M c_k,
    ///   alpha_k = w_k = (kappa w + s - b a_x - c a_y) / D   (w, a_x, a_y of the parent),
    /// ```
    ///
    /// the last from `ddq = (u - U.a')/D`, `a' = X a_{k-1} + c_k`: one affine
    /// map per link whose coefficients the inward pass leaves in [`Body`].
    /// Without `ARMATURE` (`h_arm = 0`, `D = a`) the reduced inertia's first
    /// row is exactly zero and `S.p' = Q_k` (the joint transmits no torque
    /// beyond `Q_k`); the formulas use both identities instead of computing
    /// them with rounding. `LINKS` is the number of links where the caller
    /// knows it when compiling (the loops unrolled), else 0.
    #[inline(always)]
    fn passes<const LOADED: bool, const ARMATURE: bool, const LINKS: usize>(
        &mut self,
        chain: &Chain,
        omega: Option<&[f64]>,
        h_arm: f64,
        alpha: &mut [f64],
    ) {
        let n = if LINKS > 0 { LINKS } else { chain.links() };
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
            let [dx, dy] = d;
            let [cx, cy] = c;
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
            let hb = if ARMATURE { h_arm * damping[k] } else { 0.0 };
            let inv_d = 1.0 / if ARMATURE { a + hb } else { a };
            // Off the chain through the division: g', kappa, s.
            let g1 = cc * dx - b * dy;
            let kappa = if ARMATURE { hb - g1 } else { -g1 };
            let s = (torque[k] - p[0]) - (b * cx + cc * cy);
            let fw = kappa * inv_d;
            let (fx, fy) = (-b * inv_d, -cc * inv_d);
            let f1 = s * inv_d;
            bodies[k] = Body {
                coef: [fw, fx, fy, f1],
                d,
                c,
            };
            if k == 0 {
                break;
            }
            let pp = m12 * dx - m11 * dy;
            let qq = m22 * dx - m12 * dy;
            let shifted = dx * qq - dy * pp;
            let a_next = if ARMATURE {
                shifted + ((a + g1) * hb * inv_d + g1 * fw)
            } else {
                shifted + g1 * fw
            };
            carry = [
                a_next,
                pp + b * fw,
                qq + cc * fw,
                m11 + b * fx,
                m12 + b * fy,
                m22 + cc * fy,
            ];
            let xx = p[1] + m11 * cx + m12 * cy;
            let xy = p[2] + m12 * cx + m22 * cy;
            carry_p = [
                (torque[k] + (dx * xy - dy * xx)) - kappa * f1,
                xx + b * f1,
                xy + cc * f1,
            ];
        }

        // Outward: the affine map of each body on its parent's (w, a_x, a_y),
        // then the shift a' = X a_{k-1} + c_k of the linear part.
        let (mut aw, mut ax, mut ay) = (0.0, 0.0, 0.0);
        for (body, al) in bodies.iter().zip(alpha.iter_mut()) {
            let [fw, fx, fy, f1] = body.coef;
            let [dx, dy] = body.d;
            let [cx, cy] = body.c;
            let next = (fw * aw + fx * ax) + (fy * ay + f1);
            ax += cx - dy * aw;
            ay += cy + dx * aw;
            aw = next;
            *al = aw;
        }
    }
}
