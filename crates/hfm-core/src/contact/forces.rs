//! The pegs as loads of the chain ([`AppliedForces`]): the contact forces,
//! the modes whose borders are the force's corners in time, and the step
//! limit that keeps a link from passing through a peg between two steps.

use super::pegs::{closest, Pegs};
use crate::dynamics::{kinematics, AppliedForces, Loads};
use crate::error::Result;

/// What a link-peg pair is doing: apart, pressed by the spring-damper, or
/// overlapping but released by the clamp (the damper would pull). The
/// contact force is smooth within each mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Mode {
    Apart,
    Pressing,
    Released,
}

impl Pegs {
    /// Each pair's mode at `(theta, omega)` into `out` ([`Mode`]).
    fn modes_into(&mut self, theta: &[f64], omega: &[f64], out: &mut [Mode]) {
        self.kinematics(theta, omega);
        self.each_pair(theta, |i, _, c| {
            out[i] = match c {
                None => Mode::Apart,
                Some(c) if c.law > 0.0 => Mode::Pressing,
                Some(_) => Mode::Released,
            }
        });
    }

    /// How far `(theta, omega)` lies inside the modes `modes`, m: the least
    /// over the pairs of the distance to the border of its mode (the
    /// penetration, and the law's force over `k`). Positive while every pair
    /// keeps its mode; it falls through zero where one changes, which is
    /// where the contact force has a corner.
    fn margin(&mut self, theta: &[f64], omega: &[f64], modes: &[Mode]) -> f64 {
        let k = self.model.stiffness;
        self.kinematics(theta, omega);
        let mut least = f64::INFINITY;
        self.each_pair(theta, |i, delta, c| {
            let x = c.map_or(0.0, |c| c.law / k);
            let m = match modes[i] {
                Mode::Apart => -delta,
                Mode::Pressing => delta.min(x),
                Mode::Released => delta.min(-x),
            };
            least = least.min(m);
        });
        least
    }
}

impl AppliedForces for Pegs {
    fn apply(&mut self, _t: f64, theta: &[f64], omega: &[f64], loads: &mut Loads) {
        self.kinematics(theta, omega);
        self.each_contact(theta, |c| {
            loads.add_point_force(c.link, c.at, c.force_vector());
        });
    }

    fn active(&self) -> bool {
        !self.pegs.is_empty()
    }

    fn corner_margin(&mut self, theta: &[f64], omega: &[f64]) -> f64 {
        let modes = std::mem::take(&mut self.modes);
        let m = self.margin(theta, omega, &modes);
        self.modes = modes;
        m
    }

    fn commit_corners(&mut self, theta: &[f64], omega: &[f64]) {
        let mut modes = std::mem::take(&mut self.modes);
        self.modes_into(theta, omega, &mut modes);
        self.modes = modes;
    }

    fn check_start(&mut self, theta: &[f64]) -> Result<()> {
        self.check_start_state(theta)
    }

    /// No step may carry a link farther than half its clearance to a peg
    /// plus the peg's (and the link's) radius: `h <= (g + R + rho) / (2
    /// v_k)`, with `v_k = sum_{j<=k} L_j |omega_j|` a bound on the speed of
    /// every point of link `k`. A link thus cannot cross a peg between two
    /// evaluations, and the step is never cut to nothing as a contact nears.
    fn step_limit(&mut self, _t: f64, theta: &[f64], omega: &[f64]) -> f64 {
        kinematics::joint_positions_into(&self.chain, theta, &mut self.joints);
        let rho = self.model.link_radius;
        let mut v = 0.0;
        let mut limit = f64::INFINITY;
        for link in 0..self.chain.links() {
            let l = self.chain.length[link];
            v += l * omega[link].abs();
            if v <= 0.0 {
                continue;
            }
            let u = kinematics::direction(theta[link]);
            for peg in &self.pegs {
                let (_, _, d) = closest(self.joints[link], u, l, [peg.x, peg.y]);
                let gap = (d - peg.radius - rho).max(0.0);
                limit = limit.min(0.5 * (gap + peg.radius + rho) / v);
            }
        }
        limit
    }
}
