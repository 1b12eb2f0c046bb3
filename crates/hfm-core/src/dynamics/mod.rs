//! Equations of motion of the chain (paper Eq. 5-7) and their O(N) solution.
//!
//! # The equations of motion
//!
//! With absolute link angles `theta_k`, `u(theta) = (sin theta, -cos theta)` and
//! `u'(theta) = (cos theta, sin theta)`, the mass of link `i` sits at
//! `p_i = sum_{k<i} L_k u(theta_k) + c L_i u(theta_i)` (Eq. 1). The kinetic energy
//! (Eq. 5, plus the optional rotational inertia `J_i`) is
//!
//! ```text
//!   T = 1/2 sum_i m_i |dp_i/dt|^2 + 1/2 sum_i J_i omega_i^2
//!     = 1/2 sum_{j,k} M_jk(theta) omega_j omega_k,
//!   M_jk = a_jk cos(theta_j - theta_k) + J_j delta_jk,
//!   a_jk = sum_i m_i l_ij l_ik,   l_ij = L_j (j < i), c L_i (j = i), 0 (j > i).
//! ```
//!
//! Lagrange's equation with the dissipation function `D` of Eq. 6 and the motor
//! torque `tau` as the generalized force on `theta_1` (Eq. 7) gives
//!
//! ```text
//!   sum_k M_jk alpha_k + sum_k a_jk sin(theta_j - theta_k) omega_k^2 + dD/domega_j = tau delta_j1,
//!   D = 1/2 sum_k b_k dq_k^2,   dq_1 = omega_1,  dq_k = omega_k - omega_{k-1}.
//! ```
//!
//! [`dense`] builds exactly these matrices and solves them by Cholesky in
//! O(N^3): it is the test oracle. [`accel_into`] solves the same equations in
//! O(N) by the articulated-body recursion (Featherstone, *Rigid Body Dynamics
//! Algorithms*, 2008, Sec. 7.3) written in joint coordinates `q`, where the
//! damping is diagonal: joint `k` carries the torque `Q_k = tau delta_k1 - b_k dq_k`.
//!
//! # The articulated-body recursion in the plane
//!
//! Planar spatial vectors are `(w, vx, vy)` for motion and `(n, fx, fy)` for
//! force, each referred to the joint point `O_k = P_{k-1}` of its body, with
//! world-aligned axes, so that the joint axis is always `S = (1, 0, 0)` and the
//! transform from `O_{k-1}` to `O_k = O_{k-1} + d_k` is a pure shift:
//!
//! ```text
//!   X_k = [[1, 0, 0], [-d_y, 1, 0], [d_x, 0, 1]]   (motion),   X_k^T (force).
//! ```
//!
//! Body `k` has the rigid inertia about `O_k` (mass offset `rho = c L_k u_k`)
//! and, with *classical* accelerations of `O_k`, the velocity-product terms
//!
//! ```text
//!   I_k = [[J_k + m rho.rho, -m rho_y, m rho_x], [-m rho_y, m, 0], [m rho_x, 0, m]],
//!   b_k = (0, -m omega_k^2 rho),        c_k = (0, -omega_{k-1}^2 d_k).
//! ```
//!
//! Backward pass (`k = N..1`, `I^A`, `p^A` start from `I_k`, `b_k`):
//!
//! ```text
//!   U = I^A S,  D = S.U + h_arm b_k,  u = Q_k - S.p^A,
//!   I^A_{k-1} += X^T (I^A - U U^T / D) X,
//!   p^A_{k-1} += X^T (p^A + (I^A - U U^T/D) c_k + U u / D),
//! ```
//!
//! forward pass (`a_0 = 0`): `a' = X_k a_{k-1} + c_k`, `ddq_k = (u - U.a')/D`,
//! `a_k = a' + S ddq_k`, and `alpha_k = a_k.w` is the absolute angular
//! acceleration. The armature term `h_arm b_k` is zero for the plain forward
//! dynamics; the implicit integrators set `h_arm = h gamma` to solve
//! `(M + h gamma B) x = r` in O(N) ([`implicit_accel_into`]).
//!
//! Loads beyond the motor torque (joint torques such as springs, point
//! forces on the links such as contacts) are described in [`loads`]; the
//! `*_with_loads_into` variants take them in, the others are the free chain.

mod aba;
pub mod dense;
pub mod kinematics;
pub mod loads;

pub use aba::Workspace;
pub use loads::{AppliedForces, Loads, NoForces, PointForce, TorsionalSprings};

use crate::model::Chain;

/// Joint rates `dq_1 = omega_1`, `dq_k = omega_k - omega_{k-1}` (Eq. 6).
#[inline]
pub fn joint_rate(omega: &[f64], k: usize) -> f64 {
    if k == 0 {
        omega[0]
    } else {
        omega[k] - omega[k - 1]
    }
}

/// Forward dynamics in O(N), allocation-free: the absolute angular
/// accelerations `alpha` (rad/s^2) of the chain at angles `theta` (rad) and
/// rates `omega` (rad/s) under the motor torque `tau` (N m).
///
/// # Panics
/// If a slice length differs from `chain.links()` (a programming error; the
/// validated entry points check sizes).
#[inline]
pub fn accel_into(
    chain: &Chain,
    ws: &mut Workspace,
    theta: &[f64],
    omega: &[f64],
    tau: f64,
    alpha: &mut [f64],
) {
    ws.set_damping_torques(chain, omega, Some(omega), tau);
    ws.recursion::<false>(chain, theta, Some(omega), 0.0, alpha);
}

/// [`accel_into`] with the `loads` (joint torques and point forces,
/// [`loads`]) acting besides the motor torque `tau` and the damping: the
/// joint torques add to `Q`, the point forces enter the bias of their body.
#[inline]
pub fn accel_with_loads_into(
    chain: &Chain,
    ws: &mut Workspace,
    theta: &[f64],
    omega: &[f64],
    tau: f64,
    loads: &Loads,
    alpha: &mut [f64],
) {
    ws.set_damping_torques(chain, omega, Some(omega), tau);
    ws.add_loads(theta, loads);
    ws.recursion::<true>(chain, theta, Some(omega), 0.0, alpha);
}

/// The stage solve of the implicit integrators, in O(N): with the damping
/// taken implicitly, it returns `alpha` solving
///
/// ```text
///   (M(theta) + h_gamma B) alpha = tau e_1 - B omega_star - c(theta, omega_stage),
/// ```
///
/// i.e. the acceleration at a stage whose rate is `omega_stage ~ omega_star +
/// h_gamma alpha`, where `B` is the damping matrix (diagonal `b_k` in joint
/// coordinates) and `c` the velocity-product terms. With `h_gamma = 0` and
/// `omega_star = omega_stage` it is [`accel_into`].
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn implicit_accel_into(
    chain: &Chain,
    ws: &mut Workspace,
    theta: &[f64],
    omega_stage: &[f64],
    omega_star: &[f64],
    tau: f64,
    h_gamma: f64,
    alpha: &mut [f64],
) {
    ws.set_damping_torques(chain, omega_star, Some(omega_stage), tau);
    ws.recursion::<false>(chain, theta, Some(omega_stage), h_gamma, alpha);
}

/// [`implicit_accel_into`] with the `loads` in `F`: they are the caller's,
/// evaluated at the stage `(theta, omega_stage)`, so that only the linear
/// joint damping is taken implicitly,
///
/// ```text
///   (M + h_gamma B) alpha = tau e_1 + G(loads) - B omega_star - c(theta, omega_stage),
/// ```
///
/// with `G` the loads' generalized forces. The stage iteration of
/// [`crate::integrate::Dirk`] converges on any state dependence of the loads.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn implicit_accel_with_loads_into(
    chain: &Chain,
    ws: &mut Workspace,
    theta: &[f64],
    omega_stage: &[f64],
    omega_star: &[f64],
    tau: f64,
    loads: &Loads,
    h_gamma: f64,
    alpha: &mut [f64],
) {
    ws.set_damping_torques(chain, omega_star, Some(omega_stage), tau);
    ws.add_loads(theta, loads);
    ws.recursion::<true>(chain, theta, Some(omega_stage), h_gamma, alpha);
}

/// `out = (M(theta) + h_gamma B)^{-1} B v` in O(N): the damping-filter solve of
/// the implicit integrators' error estimate (Hairer-Wanner II, Sec. IV.8).
#[inline]
pub fn damped_solve_into(
    chain: &Chain,
    ws: &mut Workspace,
    theta: &[f64],
    v: &[f64],
    h_gamma: f64,
    out: &mut [f64],
) {
    ws.set_damping_torques(chain, v, None, 0.0);
    for q in ws.torque.iter_mut() {
        *q = -*q;
    }
    ws.recursion::<false>(chain, theta, None, h_gamma, out);
}

/// Inverse dynamics: the joint torques `Q` (N m, joint coordinates: `Q_1` at the
/// motor, `Q_k` between links `k-1` and `k`) that produce the absolute
/// accelerations `alpha` at the state `(theta, omega)`, joint damping included.
/// For a motion of the passive chain `Q = (tau, 0, ..., 0)`. O(N).
///
/// It is written independently of the recursion, as d'Alembert's principle on
/// the mass points: the generalized force on `theta_j` is
/// `F_j = J_j alpha_j + sum_i m_i a_i . dp_i/dtheta_j` with
/// `dp_i/dtheta_j = l_ij u'(theta_j)`, and since `theta_j = sum_{k<=j} q_k`,
/// `Q_k = sum_{j>=k} F_j + b_k dq_k`.
pub fn inverse_dynamics_into(
    chain: &Chain,
    ws: &mut Workspace,
    theta: &[f64],
    omega: &[f64],
    alpha: &[f64],
    q_out: &mut [f64],
) {
    let n = chain.links();
    let (mut ax, mut ay) = (0.0, 0.0);
    for k in 0..n {
        let (s, c) = crate::trig::sin_cos(theta[k]);
        let (w, al) = (omega[k], alpha[k]);
        // Second derivative of l u(theta): l (alpha u'(theta) - omega^2 u(theta)).
        let (ex, ey) = (al * c - w * w * s, al * s + w * w * c);
        let lv = chain.lever[k];
        ws.scratch_x[k] = chain.mass[k] * (ax + lv * ex);
        ws.scratch_y[k] = chain.mass[k] * (ay + lv * ey);
        ax += chain.length[k] * ex;
        ay += chain.length[k] * ey;
    }
    let (mut fx_out, mut fy_out, mut suffix) = (0.0, 0.0, 0.0);
    for k in (0..n).rev() {
        let (s, c) = crate::trig::sin_cos(theta[k]);
        let (fx, fy) = (ws.scratch_x[k], ws.scratch_y[k]);
        let f_abs = chain.inertia[k] * alpha[k]
            + chain.lever[k] * (fx * c + fy * s)
            + chain.length[k] * (fx_out * c + fy_out * s);
        suffix += f_abs;
        let dq = joint_rate(omega, k);
        q_out[k] = suffix + (chain.damping[k] + chain.damping_rate[k] * dq.abs()) * dq;
        fx_out += fx;
        fy_out += fy;
    }
}

/// Inverse dynamics under loads: the joint torques `Q` (N m, joint
/// coordinates) that, added to the `loads`, produce the accelerations `alpha`
/// at `(theta, omega)`: [`inverse_dynamics_into`] minus the loads'
/// generalized forces in joint coordinates (each joint torque, plus the
/// moment about joint `k` of the point forces on links `k..N`). For a motion
/// of the passive chain under the loads, `Q = (tau, 0, ..., 0)`. O(N + P).
pub fn inverse_dynamics_with_loads_into(
    chain: &Chain,
    ws: &mut Workspace,
    theta: &[f64],
    omega: &[f64],
    alpha: &[f64],
    loads: &Loads,
    q_out: &mut [f64],
) {
    inverse_dynamics_into(chain, ws, theta, omega, alpha, q_out);
    let n = chain.links();
    let (ext, g) = (&mut ws.ext, &mut ws.scratch_x);
    loads::joint_forces_into(chain, theta, loads, ext, &mut g[..n]);
    for (q, g) in q_out.iter_mut().zip(g.iter()) {
        *q -= g;
    }
}
