//! Loads beyond the motor torque and the joint damping: torques in the
//! joints and forces at points of the links (springs, contacts, a hand
//! pushing a link). A user describes them by implementing [`AppliedForces`];
//! [`crate::ChainSystem::with_forces`] attaches them to the chain, and the
//! O(N) recursion ([`super::accel_with_loads_into`]) takes them in.
//!
//! # How the loads enter the equations
//!
//! A joint torque `Q_k` (joint coordinates: `Q_1` at the motor, `Q_k` between
//! links `k-1` and `k`) adds to the joint's torque in the recursion, like the
//! motor torque and the damping. A force `F` (world frame, N) at the point
//! `x = O_k + s u(theta_k)` of link `k` (`O_k = P_{k-1}` its proximal joint,
//! `0 <= s <= L_k`) is the planar spatial force about `O_k`
//!
//! ```text
//!   f_k = (n, F_x, F_y),   n = (x - O_k) x F = s (u_x F_y - u_y F_x),
//! ```
//!
//! and enters the bias force of body `k` with a minus sign,
//! `p_k = v_k x* I_k v_k - f_k` (Featherstone, *Rigid Body Dynamics
//! Algorithms*, 2008, Sec. 7.3: the external forces `f^x` of the
//! articulated-body algorithm's first pass, here already expressed about the
//! body's joint point in world-aligned axes, so no transform is needed).
//!
//! The dense oracle ([`super::dense::generalized_forces`]) derives the same
//! loads independently, by virtual work in absolute angles: the generalized
//! force of `F` on `theta_j` is `F . dx/dtheta_j`, i.e. `L_j u'(theta_j) . F`
//! for `j < k`, `s u'(theta_k) . F` for `j = k`, 0 beyond, and joint torques
//! map to absolute angles as `Q_abs_j = Q_j - Q_{j+1}` (since
//! `q_j = theta_j - theta_{j-1}`).
//!
//! # Example: springs in the joints and a wall at `x = 0.1` m
//!
//! ```
//! use hfm_core::dynamics::{kinematics, AppliedForces, Loads, TorsionalSprings};
//! use hfm_core::{Chain, ChainSystem, Simulator, SolverOptions, State};
//!
//! let chain = Chain::paper_rig();
//! let mut springs = TorsionalSprings::new(3, &[1e-3], &[0.0])?;
//! let tip = chain.clone();
//! // A stiff penalty contact pushing the TCP back from the wall (N/m).
//! let loads = move |t: f64, theta: &[f64], omega: &[f64], loads: &mut Loads| {
//!     springs.apply(t, theta, omega, loads);
//!     let p = kinematics::link_point(&tip, theta, 2, 0.06);
//!     if p[0] > 0.1 {
//!         loads.add_point_force(2, 0.06, [-50.0 * (p[0] - 0.1), 0.0]);
//!     }
//! };
//! let sys = ChainSystem::new(chain, 0.05).with_forces(loads);
//! let mut sim = Simulator::with_chain(sys, &State::straight(3, 0.0), &SolverOptions::default())?;
//! sim.advance_to(0.2)?;
//! # Ok::<(), hfm_core::Error>(())
//! ```

use crate::error::Result;
use crate::model::{broadcast, check_each, Chain};

/// A force applied at a point of a link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// The link, counted from 0 at the motor.
    pub link: usize,
    /// Distance of the point from the link's proximal joint along the
    /// link, m (`0 <= at <= L_k`).
    pub at: f64,
    /// The force in the world frame (x right, y up), N.
    pub force: [f64; 2],
}

/// The loads of one evaluation: joint torques and point forces. Allocated
/// once per chain and reused: [`Loads::clear`] keeps the capacity, so that
/// adding up to as many point forces as the last evaluation allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct Loads {
    joint: Vec<f64>,
    points: Vec<PointForce>,
}

impl Loads {
    /// No loads on a chain of `n` links.
    pub fn new(n: usize) -> Self {
        Self {
            joint: vec![0.0; n],
            points: Vec::new(),
        }
    }

    /// Number of links.
    pub fn links(&self) -> usize {
        self.joint.len()
    }

    /// Zero every joint torque and remove every point force.
    pub fn clear(&mut self) {
        self.joint.fill(0.0);
        self.points.clear();
    }

    /// The joint torques `Q_k`, N m (joint coordinates: index 0 is the
    /// motor shaft, index `k` joins links `k-1` and `k`; positive `Q_k`
    /// turns link `k` counter-clockwise relative to link `k-1`).
    pub fn joint_torques(&self) -> &[f64] {
        &self.joint
    }

    /// The joint torques, to write into.
    pub fn joint_torques_mut(&mut self) -> &mut [f64] {
        &mut self.joint
    }

    /// Add the force `force` (N, world frame) at the distance `at` (m) from
    /// the proximal joint of `link` (counted from 0).
    ///
    /// # Panics
    /// If `link` is not a link of the chain (a programming error of the
    /// [`AppliedForces`] implementation).
    pub fn add_point_force(&mut self, link: usize, at: f64, force: [f64; 2]) {
        assert!(
            link < self.joint.len(),
            "point force on link {link} of a chain of {} links",
            self.joint.len()
        );
        self.points.push(PointForce { link, at, force });
    }

    /// The point forces.
    pub fn point_forces(&self) -> &[PointForce] {
        &self.points
    }
}

/// Loads that depend on time and state, evaluated once per right-hand-side
/// evaluation (every stage of every step; allocate nothing in `apply`).
///
/// Closures `FnMut(t, theta, omega, &mut Loads)` implement it.
pub trait AppliedForces {
    /// `false` only for [`NoForces`]: the chain's right-hand side then skips
    /// the loads entirely (the free chain costs what it did before loads).
    const ACTIVE: bool = true;
    /// Add the loads at time `t` (s), link angles `theta` (rad) and rates
    /// `omega` (rad/s) to `loads`, which arrives cleared.
    fn apply(&mut self, t: f64, theta: &[f64], omega: &[f64], loads: &mut Loads);
    /// The longest step the loads allow from `(t, theta, omega)`, s
    /// ([`crate::integrate::OdeSystem::step_limit`]): loads that switch on
    /// abruptly (contacts) keep a step from jumping over them. None by default.
    fn step_limit(&mut self, _t: f64, _theta: &[f64], _omega: &[f64]) -> f64 {
        f64::INFINITY
    }
    /// Whether these loads act at all now (`false`: the chain's right-hand
    /// side skips them, as for [`NoForces`]; e.g. a chain without pegs).
    fn active(&self) -> bool {
        Self::ACTIVE
    }
    /// For loads with corners in time (a contact beginning or releasing):
    /// how far `(theta, omega)` lies inside the modes of the last
    /// [`AppliedForces::commit_corners`], positive while every mode holds
    /// and falling through zero at a corner, so that the simulator cuts the
    /// step there ([`crate::integrate::OdeSystem::corner_margin`]). Infinite
    /// (no corners) by default.
    fn corner_margin(&mut self, _theta: &[f64], _omega: &[f64]) -> f64 {
        f64::INFINITY
    }
    /// Record the modes at `(theta, omega)`, where a step starts.
    fn commit_corners(&mut self, _theta: &[f64], _omega: &[f64]) {}
    /// Check a start state (e.g. no link inside a peg).
    fn check_start(&mut self, _theta: &[f64]) -> Result<()> {
        Ok(())
    }
}

/// Loads that may be absent (a chain's pegs, when it has any).
impl<F: AppliedForces> AppliedForces for Option<F> {
    fn apply(&mut self, t: f64, theta: &[f64], omega: &[f64], loads: &mut Loads) {
        if let Some(f) = self {
            f.apply(t, theta, omega, loads);
        }
    }
    fn step_limit(&mut self, t: f64, theta: &[f64], omega: &[f64]) -> f64 {
        self.as_mut()
            .map_or(f64::INFINITY, |f| f.step_limit(t, theta, omega))
    }
    fn active(&self) -> bool {
        self.as_ref().is_some_and(|f| f.active())
    }
    fn corner_margin(&mut self, theta: &[f64], omega: &[f64]) -> f64 {
        self.as_mut()
            .map_or(f64::INFINITY, |f| f.corner_margin(theta, omega))
    }
    fn commit_corners(&mut self, theta: &[f64], omega: &[f64]) {
        if let Some(f) = self {
            f.commit_corners(theta, omega);
        }
    }
    fn check_start(&mut self, theta: &[f64]) -> Result<()> {
        self.as_mut().map_or(Ok(()), |f| f.check_start(theta))
    }
}

/// Two kinds of loads at once (a chain's springs and its pegs): both act,
/// the step obeys both limits and both sets of corners.
impl<A: AppliedForces, B: AppliedForces> AppliedForces for (A, B) {
    const ACTIVE: bool = A::ACTIVE || B::ACTIVE;
    fn apply(&mut self, t: f64, theta: &[f64], omega: &[f64], loads: &mut Loads) {
        self.0.apply(t, theta, omega, loads);
        self.1.apply(t, theta, omega, loads);
    }
    fn step_limit(&mut self, t: f64, theta: &[f64], omega: &[f64]) -> f64 {
        self.0
            .step_limit(t, theta, omega)
            .min(self.1.step_limit(t, theta, omega))
    }
    fn active(&self) -> bool {
        self.0.active() || self.1.active()
    }
    fn corner_margin(&mut self, theta: &[f64], omega: &[f64]) -> f64 {
        self.0
            .corner_margin(theta, omega)
            .min(self.1.corner_margin(theta, omega))
    }
    fn commit_corners(&mut self, theta: &[f64], omega: &[f64]) {
        self.0.commit_corners(theta, omega);
        self.1.commit_corners(theta, omega);
    }
    fn check_start(&mut self, theta: &[f64]) -> Result<()> {
        self.0.check_start(theta)?;
        self.1.check_start(theta)
    }
}

impl<F: FnMut(f64, &[f64], &[f64], &mut Loads)> AppliedForces for F {
    fn apply(&mut self, t: f64, theta: &[f64], omega: &[f64], loads: &mut Loads) {
        self(t, theta, omega, loads)
    }
}

/// No loads: the free chain of the paper.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoForces;

impl AppliedForces for NoForces {
    const ACTIVE: bool = false;
    fn apply(&mut self, _t: f64, _theta: &[f64], _omega: &[f64], _loads: &mut Loads) {}
}

/// Linear torsional springs in the joints: `Q_k = -k_k (q_k - q0_k)` on the
/// relative angles `q_1 = theta_1`, `q_k = theta_k - theta_{k-1}`.
#[derive(Debug, Clone, PartialEq)]
pub struct TorsionalSprings {
    stiffness: Vec<f64>,
    rest: Vec<f64>,
}

impl TorsionalSprings {
    /// Springs of stiffness `k` (N m/rad) with rest angles `q0` (rad) on a
    /// chain of `n` links; each list holds one value (all joints) or `n`.
    pub fn new(n: usize, stiffness: &[f64], rest: &[f64]) -> Result<Self> {
        let expand = |field: &'static str, v: &[f64]| -> Result<Vec<f64>> {
            let out = broadcast(field, v, n)?;
            check_each(field, &out, f64::is_finite, "must be finite")?;
            Ok(out)
        };
        Ok(Self {
            stiffness: expand("stiffness", stiffness)?,
            rest: expand("rest_angle", rest)?,
        })
    }

    /// Relative angle `q_k` of joint `k` (rad).
    #[inline]
    fn relative(theta: &[f64], k: usize) -> f64 {
        if k == 0 {
            theta[0]
        } else {
            theta[k] - theta[k - 1]
        }
    }

    /// Stiffness per joint `k_k`, N m/rad (joint 1 is the motor shaft).
    pub fn stiffness(&self) -> &[f64] {
        &self.stiffness
    }

    /// Rest angle per joint `q0_k` (relative), rad.
    pub fn rest_angle(&self) -> &[f64] {
        &self.rest
    }

    /// The spring torque `-k_k (q_k - q0_k)` of joint `k` at the absolute
    /// angles `theta`, N m (joint coordinates).
    #[inline]
    pub(crate) fn torque(&self, theta: &[f64], k: usize) -> f64 {
        -(self.stiffness[k] * (Self::relative(theta, k) - self.rest[k]))
    }

    /// The springs' potential energy `1/2 sum_k k_k (q_k - q0_k)^2`, J.
    pub fn potential_energy(&self, theta: &[f64]) -> f64 {
        (0..self.stiffness.len())
            .map(|k| {
                let e = Self::relative(theta, k) - self.rest[k];
                0.5 * self.stiffness[k] * e * e
            })
            .sum()
    }
}

impl AppliedForces for TorsionalSprings {
    fn apply(&mut self, _t: f64, theta: &[f64], _omega: &[f64], loads: &mut Loads) {
        for (k, q) in loads.joint_torques_mut().iter_mut().enumerate() {
            *q += self.torque(theta, k);
        }
    }
}

/// Sum the point forces of `loads` per link as planar spatial forces about
/// each link's proximal joint: `ext[k] += (s u(theta_k) x F, F_x, F_y)`
/// (module docs).
pub(crate) fn spatial_forces_into(theta: &[f64], loads: &Loads, ext: &mut [[f64; 3]]) {
    ext.fill([0.0; 3]);
    for p in loads.point_forces() {
        let (s, c) = crate::trig::sin_cos(theta[p.link]);
        let [fx, fy] = p.force;
        // u = (sin, -cos): s u x F = s (sin F_y + cos F_x).
        let e = &mut ext[p.link];
        e[0] += p.at * (s * fy + c * fx);
        e[1] += fx;
        e[2] += fy;
    }
}

/// The loads as generalized forces in joint coordinates, N m: `G_k = Q_k +`
/// the moment about joint `k` of every point force on links `k..N`, summed
/// inward by the force transform `X^T` of [`super`] (Featherstone 2008,
/// Ch. 2, planar vectors): the outer links' resultant `F`, acting at `O_{k+1}`, has the
/// moment `n + d_{k+1} x F` about `O_k`. `ext` is scratch of `N` entries.
pub(crate) fn joint_forces_into(
    chain: &Chain,
    theta: &[f64],
    loads: &Loads,
    ext: &mut [[f64; 3]],
    out: &mut [f64],
) {
    spatial_forces_into(theta, loads, ext);
    let (mut n_out, mut fx_out, mut fy_out) = (0.0, 0.0, 0.0);
    for k in (0..chain.links()).rev() {
        let (s, c) = crate::trig::sin_cos(theta[k]);
        let l = chain.length[k];
        // Moment about O_k of the outer links' resultant, which acts at O_{k+1}.
        n_out += l * (s * fy_out + c * fx_out) + ext[k][0];
        fx_out += ext[k][1];
        fy_out += ext[k][2];
        out[k] = loads.joint_torques()[k] + n_out;
    }
}
