//! Positions, velocities and energies of the chain (paper Eq. 1, 4, 5, 6).

use super::joint_rate;
use crate::model::Chain;

/// Unit vector along a link at absolute angle `theta`: `u = (sin theta, -cos theta)` (Eq. 1).
#[inline]
pub fn direction(theta: f64) -> [f64; 2] {
    let (s, c) = crate::trig::sin_cos(theta);
    [s, -c]
}

/// Joint positions `P_0 = 0, P_k = P_{k-1} + L_k u(theta_k)` (Eq. 1), m;
/// `out` has `N + 1` entries, the last is the TCP.
pub fn joint_positions_into(chain: &Chain, theta: &[f64], out: &mut [[f64; 2]]) {
    out[0] = [0.0, 0.0];
    for k in 0..chain.links() {
        let [ux, uy] = direction(theta[k]);
        out[k + 1] = [
            out[k][0] + chain.length[k] * ux,
            out[k][1] + chain.length[k] * uy,
        ];
    }
}

/// The TCP `P_N`, m.
pub fn tcp(chain: &Chain, theta: &[f64]) -> [f64; 2] {
    let mut p = [0.0, 0.0];
    for k in 0..chain.links() {
        let [ux, uy] = direction(theta[k]);
        p[0] += chain.length[k] * ux;
        p[1] += chain.length[k] * uy;
    }
    p
}

/// The TCP velocity `dP_N/dt = sum_k L_k omega_k u'(theta_k)` (Eq. 4), m/s.
pub fn tcp_velocity(chain: &Chain, theta: &[f64], omega: &[f64]) -> [f64; 2] {
    let mut v = [0.0, 0.0];
    for k in 0..chain.links() {
        let (s, c) = crate::trig::sin_cos(theta[k]);
        v[0] += chain.length[k] * omega[k] * c;
        v[1] += chain.length[k] * omega[k] * s;
    }
    v
}

/// The point at the distance `at` (m) from the proximal joint of `link`
/// (counted from 0) along that link: `P_{k-1} + at u(theta_k)` (Eq. 1), m.
/// Where a point force of [`super::loads`] acts.
pub fn link_point(chain: &Chain, theta: &[f64], link: usize, at: f64) -> [f64; 2] {
    let mut p = [0.0, 0.0];
    for k in 0..=link {
        let lever = if k < link { chain.length[k] } else { at };
        let [ux, uy] = direction(theta[k]);
        p[0] += lever * ux;
        p[1] += lever * uy;
    }
    p
}

/// Velocity of [`link_point`]: `sum_{j<k} L_j omega_j u'(theta_j) + at omega_k
/// u'(theta_k)`, `u' = (cos, sin)` (Eq. 4), m/s. With it a load's power is `F . v`.
pub fn link_point_velocity(
    chain: &Chain,
    theta: &[f64],
    omega: &[f64],
    link: usize,
    at: f64,
) -> [f64; 2] {
    let mut v = [0.0, 0.0];
    for k in 0..=link {
        let lever = if k < link { chain.length[k] } else { at };
        let (s, c) = crate::trig::sin_cos(theta[k]);
        v[0] += lever * omega[k] * c;
        v[1] += lever * omega[k] * s;
    }
    v
}

/// Kinetic energy `T = sum_i 1/2 m_i |v_i|^2 + 1/2 J_i omega_i^2` (Eq. 5), J.
pub fn kinetic_energy(chain: &Chain, theta: &[f64], omega: &[f64]) -> f64 {
    let (mut vx, mut vy, mut e) = (0.0, 0.0, 0.0);
    for k in 0..chain.links() {
        let (s, c) = crate::trig::sin_cos(theta[k]);
        let w = omega[k];
        let (mx, my) = (vx + chain.lever[k] * w * c, vy + chain.lever[k] * w * s);
        e += 0.5 * chain.mass[k] * (mx * mx + my * my) + 0.5 * chain.inertia[k] * w * w;
        vx += chain.length[k] * w * c;
        vy += chain.length[k] * w * s;
    }
    e
}

/// Power dissipated in the joints, `2 D = sum_k b_k dq_k^2` (Eq. 6), plus
/// `sum_k b1_k |dq_k|^3` of a velocity-dependent damping, W.
pub fn dissipated_power(chain: &Chain, omega: &[f64]) -> f64 {
    (0..chain.links())
        .map(|k| {
            let dq = joint_rate(omega, k);
            (chain.damping[k] + chain.damping_rate[k] * dq.abs()) * dq * dq
        })
        .sum()
}

/// Polar coordinates of a point about the motor axis: radius (m) and the
/// angle `atan2(x, -y)`, measured from the -y axis (the straight chain), rad.
///
/// The angle is counter-clockwise positive, like `theta`: a straight chain at
/// angle `theta` has its TCP at polar angle `theta`.
#[inline]
pub fn polar(p: [f64; 2]) -> (f64, f64) {
    (p[0].hypot(p[1]), p[0].atan2(-p[1]))
}

/// Wrap an angle difference into (-pi, pi].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let r = a - tau * (a / tau).round();
    if r <= -std::f64::consts::PI {
        r + tau
    } else {
        r
    }
}
