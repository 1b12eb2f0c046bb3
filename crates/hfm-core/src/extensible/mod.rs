//! Extensible links (issue 17): each link a rigid rod behind an axial spring,
//! the paper's second line of future work ("hyperflexible elastic
//! manipulators which can also elongate").
//!
//! # The model
//!
//! Link `k` starts at the joint `P_{k-1}` (`P_0` the motor axis). Along its
//! direction `u_k = u(theta_k) = (sin theta_k, -cos theta_k)` lies first an
//! axial spring of extension `s_k` (rest length zero), then the link's rigid
//! rod of length `L_k`, whose point mass `m_k` sits `c L_k` from the rod's
//! start:
//!
//! ```text
//!   rod start  O_k = P_{k-1} + s_k u_k,
//!   mass       x_k = P_{k-1} + (s_k + c L_k) u_k,
//!   next joint P_k = P_{k-1} + (s_k + L_k) u_k,     TCP = P_N.
//! ```
//!
//! The spring carries the axial force `-k_a s_k - c_a ds_k/dt` (N; stiffness
//! `k_a` in N/m, damping `c_a` in N s/m, per link). Everything else is the
//! chain's: the motor torque on joint 1, the joint damping on the relative
//! rates (linear and rate-dependent), the joint springs if the chain has
//! them.
//!
//! **Why the spring sits at the link's proximal end.** Every axial degree of
//! freedom then moves its own link's mass: a spring behind the rod (at its
//! distal end) would leave the last link's extension without any mass beyond
//! it, a first-order coordinate the second-order recursion cannot carry. With
//! the rod in front, the mass keeps its place on the rod (`c L_k` from where
//! the rod begins, as in the paper), and as `k_a -> inf` (`s -> 0`) the
//! model becomes the paper's rigid chain (tested).
//!
//! # Coordinates and equations
//!
//! `q = (theta_1..theta_N, s_1..s_N)`, `v = dq/dt`, the state `y = (q, v)`.
//! Lagrange's equations with
//!
//! ```text
//!   T = 1/2 sum_i m_i |dx_i/dt|^2 + 1/2 sum_i J_i omega_i^2,
//!   V = 1/2 sum_k k_a,k s_k^2 (+ the joint springs' energy),
//! ```
//!
//! are solved in O(N) by the articulated-body recursion with a two-degree-of-
//! freedom joint per link (a revolute joint and a prismatic one along `u_k`;
//! Featherstone 2008, Sec. 7.3 and 4.4 for multi-degree-of-freedom joints):
//! [`Workspace`]. [`dense`] builds `M(q)` and the velocity-product terms from
//! the mass points' Jacobians and solves them by Cholesky: the test oracle.

pub mod dense;
mod recursion;
mod run;
mod system;

pub use recursion::Workspace;
pub use run::{build, run, ExtensibleSample};
pub use system::ExtensibleSystem;

use crate::error::{Error, Result};
use crate::model::{broadcast, check_each, Chain, ChainParams};

/// The axial springs of the links: stiffness `k_a` (N/m) and damping `c_a`
/// (N s/m) per link.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Axial {
    stiffness: Vec<f64>,
    damping: Vec<f64>,
}

impl Axial {
    /// Axial springs on `n` links: `stiffness` (N/m, positive) and `damping`
    /// (N s/m, non-negative; empty: none), each one value for every link or
    /// one per link.
    pub fn new(n: usize, stiffness: &[f64], damping: &[f64]) -> Result<Self> {
        let stiffness = broadcast("axial_stiffness", stiffness, n)?;
        check_each(
            "axial_stiffness",
            &stiffness,
            |k| k.is_finite() && k > 0.0,
            "must be positive and finite (N/m)",
        )?;
        let damping = if damping.is_empty() {
            vec![0.0; n]
        } else {
            broadcast("axial_damping", damping, n)?
        };
        check_each(
            "axial_damping",
            &damping,
            |c| c.is_finite() && c >= 0.0,
            "must be non-negative and finite (N s/m)",
        )?;
        Ok(Self { stiffness, damping })
    }

    /// Stiffness per link `k_a`, N/m.
    pub fn stiffness(&self) -> &[f64] {
        &self.stiffness
    }

    /// Damping per link `c_a`, N s/m.
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }

    /// The springs' potential energy `1/2 sum k_a s^2`, J.
    pub fn potential_energy(&self, s: &[f64]) -> f64 {
        self.stiffness
            .iter()
            .zip(s)
            .map(|(k, s)| 0.5 * k * s * s)
            .sum()
    }
}

/// A chain whose links stretch: the chain (lengths, masses, damping, joint
/// springs) and its links' axial springs.
#[derive(Debug, Clone)]
pub struct ExtensibleChain {
    chain: Chain,
    axial: Axial,
}

impl ExtensibleChain {
    /// The chain with axial springs in its links. A chain among pegs is
    /// refused: the contact geometry of a stretching link is not modelled.
    pub fn new(chain: Chain, axial: Axial) -> Result<Self> {
        if chain.obstacles().is_some() {
            return Err(Error::InvalidOption {
                field: "axial_stiffness",
                value: axial.stiffness[0],
                requirement: "extensible links among pegs are not modelled",
            });
        }
        if axial.stiffness.len() != chain.links() {
            return Err(Error::SizeMismatch {
                field: "axial_stiffness",
                got: axial.stiffness.len(),
                expected: chain.links(),
            });
        }
        Ok(Self { chain, axial })
    }

    /// The chain of `params` if it has extensible links (a non-empty
    /// `axial_stiffness`), else `None`.
    pub fn from_params(params: &ChainParams) -> Result<Option<Self>> {
        if params.axial_stiffness.is_empty() {
            return Ok(None);
        }
        Self::of(&Chain::new_with_axial(params)?)
    }

    /// The extensible chain of a chain that carries axial springs
    /// ([`Chain::with_axial`]), else `None`.
    pub fn of(chain: &Chain) -> Result<Option<Self>> {
        chain
            .axial()
            .map(|a| Self::new(chain.rigid(), a.clone()))
            .transpose()
    }

    /// The state `y = (theta, s, omega, s')` of the start `start` (its
    /// angles and rates) with the springs unstretched, at rest.
    pub fn state(&self, start: &crate::state::State) -> Vec<f64> {
        let n = self.links();
        let mut y = vec![0.0; 4 * n];
        y[..n].copy_from_slice(&start.theta);
        y[2 * n..3 * n].copy_from_slice(&start.omega);
        y
    }

    /// The chain (its rest geometry, masses, damping and joint springs).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The axial springs.
    pub fn axial(&self) -> &Axial {
        &self.axial
    }

    /// Number of links `N` (`2 N` coordinates).
    pub fn links(&self) -> usize {
        self.chain.links()
    }

    /// The state `y = (theta, s, omega, ds/dt)` of the chain at rest, straight
    /// at the angle `theta0` (rad), with unstretched springs.
    pub fn straight(&self, theta0: f64) -> Vec<f64> {
        let n = self.links();
        let mut y = vec![0.0; 4 * n];
        y[..n].iter_mut().for_each(|t| *t = theta0);
        y
    }

    /// The TCP `P_N` at the coordinates `q = (theta, s)`, m.
    pub fn tcp(&self, q: &[f64]) -> [f64; 2] {
        let n = self.links();
        let mut p = [0.0, 0.0];
        for k in 0..n {
            let (sn, cs) = crate::trig::sin_cos(q[k]);
            let l = self.chain.length[k] + q[n + k];
            p[0] += l * sn;
            p[1] -= l * cs;
        }
        p
    }

    /// The TCP `P_N` (m) and its velocity (m/s) at the state `y`:
    /// `dP_N/dt = sum_k ((s_k + L_k) omega_k u'_k + s'_k u_k)`.
    pub fn tcp_and_velocity(&self, y: &[f64]) -> ([f64; 2], [f64; 2]) {
        let n = self.links();
        let (mut p, mut v) = ([0.0, 0.0], [0.0, 0.0]);
        for k in 0..n {
            let (sn, cs) = crate::trig::sin_cos(y[k]);
            let l = self.chain.length[k] + y[n + k];
            let (w, r) = (y[2 * n + k], y[3 * n + k]);
            p[0] += l * sn;
            p[1] -= l * cs;
            v[0] += l * w * cs + r * sn;
            v[1] += l * w * sn - r * cs;
        }
        (p, v)
    }

    /// The total energy `T + V` at the state `y`, J.
    pub fn energy(&self, y: &[f64]) -> f64 {
        let n = self.links();
        let springs = self
            .chain
            .springs()
            .map_or(0.0, |s| s.potential_energy(&y[..n]));
        self.kinetic_energy(y) + self.axial.potential_energy(&y[n..2 * n]) + springs
    }

    /// The kinetic energy at the state `y`, in O(N): each mass point's
    /// velocity `dx_i/dt = sum_{k<i} ((s_k + L_k) omega_k u'_k + s'_k u_k) +
    /// (s_i + c L_i) omega_i u'_i + s'_i u_i` from the running sum, J.
    pub fn kinetic_energy(&self, y: &[f64]) -> f64 {
        let n = self.links();
        let c = &self.chain;
        let (mut jx, mut jy) = (0.0, 0.0);
        let mut t = 0.0;
        for k in 0..n {
            let (sn, cs) = crate::trig::sin_cos(y[k]);
            let (s, w, r) = (y[n + k], y[2 * n + k], y[3 * n + k]);
            // u = (sn, -cs), u' = (cs, sn).
            let (rx, ry) = (r * sn, -r * cs);
            let lm = s + c.lever[k];
            let (vx, vy) = (jx + lm * w * cs + rx, jy + lm * w * sn + ry);
            t += 0.5 * (c.mass[k] * (vx * vx + vy * vy) + c.inertia[k] * w * w);
            let l = s + c.length[k];
            jx += l * w * cs + rx;
            jy += l * w * sn + ry;
        }
        t
    }

    /// The power of the motor minus the dissipation at the state `y` under
    /// the torque `tau`: `tau omega_1 - sum b(dq) dq^2 - sum c_a (ds/dt)^2`, W
    /// (the energy balance `dE/dt`).
    pub fn power(&self, y: &[f64], tau: f64) -> f64 {
        let n = self.links();
        let (omega, rate) = (&y[2 * n..3 * n], &y[3 * n..]);
        let joints = crate::dynamics::kinematics::dissipated_power(&self.chain, omega);
        let axial: f64 = (self.axial.damping.iter().zip(rate))
            .map(|(c, r)| c * r * r)
            .sum();
        tau * omega[0] - joints - axial
    }
}
