//! The pegs as loads on the chain ([`AppliedForces`]): where each link
//! touches each peg, the normal force of the contact law, the contact's
//! energy and dissipation, and the step limit that keeps a link from
//! passing through a peg between two steps.

use super::model::{damping_ratio, ContactModel, Peg};
use crate::dynamics::{self, kinematics, AppliedForces, Loads, Workspace};
use crate::error::{Error, Result};
use crate::model::Chain;

/// The penetration over which the contact's damper fades in, m: without it
/// the force would jump from 0 to `c delta'` at the onset, a discontinuity
/// inside a step. Small against the penetration of an impact (`v
/// sqrt(m_eff / k)`, 2e-5 m at 1 m/s on the paper's rig), so the
/// restitution stays the law's.
pub const BLEND_DEPTH: f64 = 1e-8;

/// One contact between a link and a peg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// The link, counted from 0 at the motor.
    pub link: usize,
    /// The peg, in the order given.
    pub peg: usize,
    /// Where along the link the contact acts, m from its proximal joint.
    pub at: f64,
    /// Unit normal from the peg's centre towards the link.
    pub normal: [f64; 2],
    /// Penetration `delta = R + rho - d`, m (positive in contact).
    pub penetration: f64,
    /// Rate of penetration, m/s.
    pub rate: f64,
    /// Normal force on the link, N (never negative: the contact cannot pull).
    pub force: f64,
    /// The spring-damper's force before the clamp, `k delta + c delta'`, N
    /// (negative where the clamp releases the link).
    pub law: f64,
}

/// What a link-peg pair is doing: apart, pressed by the spring-damper, or
/// overlapping but released by the clamp (the damper would pull). The
/// contact force is smooth within each mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Apart,
    Pressing,
    Released,
}

/// The damper's weight at the penetration `delta`: it rises from 0 to 1
/// over the first [`BLEND_DEPTH`] as `s (2 - s)`, `s = delta / BLEND_DEPTH`,
/// so the force is continuous where a contact begins, and smooth (C1) where
/// the weight reaches 1.
#[inline]
fn fade(delta: f64) -> f64 {
    if delta >= BLEND_DEPTH {
        1.0
    } else {
        let s = delta / BLEND_DEPTH;
        s * (2.0 - s)
    }
}

/// The contact state at one instant, as `hfm simulate` reports it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ContactState {
    /// How many link-peg pairs touch.
    pub contacts: usize,
    /// The largest normal force, N (0 without contact).
    pub max_force: f64,
    /// The largest penetration, m (0 without contact).
    pub max_penetration: f64,
}

/// What [`Pegs::touching_into`] found.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Touching {
    /// The contact state.
    pub state: ContactState,
    /// Pairs that began to touch.
    pub onsets: u64,
}

/// The pegs acting on one chain: what [`crate::ChainSystem::with_forces`]
/// takes. Holds its own scratch, so evaluations allocate nothing.
#[derive(Debug, Clone)]
pub struct Pegs {
    chain: Chain,
    pegs: Vec<Peg>,
    model: ContactModel,
    zeta: f64,
    joints: Vec<[f64; 2]>,
    speeds: Vec<[f64; 2]>,
    ws: Workspace,
    unit: Loads,
    zeros: Vec<f64>,
    accel: Vec<f64>,
    /// Each pair's mode where the current step began.
    modes: Vec<Mode>,
}

/// The closest point of the segment `a + s u`, `0 <= s <= l`, to `c`:
/// `(s, point, distance)`.
#[inline]
fn closest(a: [f64; 2], u: [f64; 2], l: f64, c: [f64; 2]) -> (f64, [f64; 2], f64) {
    let s = ((c[0] - a[0]) * u[0] + (c[1] - a[1]) * u[1]).clamp(0.0, l);
    let p = [a[0] + s * u[0], a[1] + s * u[1]];
    (s, p, ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt())
}

impl Pegs {
    /// The pegs `pegs` with the contact law `model` on `chain`.
    pub fn new(chain: &Chain, pegs: &[Peg], model: ContactModel) -> Result<Self> {
        model.validate()?;
        for p in pegs {
            p.validate()?;
        }
        let n = chain.links();
        Ok(Self {
            chain: chain.clone(),
            pegs: pegs.to_vec(),
            model,
            zeta: damping_ratio(model.restitution),
            joints: vec![[0.0; 2]; n + 1],
            speeds: vec![[0.0; 2]; n + 1],
            ws: Workspace::new(n),
            unit: Loads::new(n),
            zeros: vec![0.0; n],
            accel: vec![0.0; n],
            modes: vec![Mode::Apart; n * pegs.len()],
        })
    }

    /// The pegs of `chain` ([`Chain::with_obstacles`]), if it has any.
    pub fn of(chain: &Chain) -> Option<Self> {
        let o = chain.obstacles()?;
        Some(Self::new(chain, &o.pegs, o.contact).expect("validated by Chain::with_obstacles"))
    }

    /// The pegs.
    pub fn pegs(&self) -> &[Peg] {
        &self.pegs
    }

    /// The contact law.
    pub fn model(&self) -> &ContactModel {
        &self.model
    }

    /// The damping ratio of the normal spring-damper (from the restitution).
    pub fn damping_ratio(&self) -> f64 {
        self.zeta
    }

    /// Joint positions and velocities (Eq. 1, 4) into the scratch.
    fn kinematics(&mut self, theta: &[f64], omega: &[f64]) {
        kinematics::joint_positions_into(&self.chain, theta, &mut self.joints);
        self.speeds[0] = [0.0, 0.0];
        for k in 0..self.chain.links() {
            let (s, c) = crate::trig::sin_cos(theta[k]);
            let w = self.chain.length[k] * omega[k];
            self.speeds[k + 1] = [self.speeds[k][0] + w * c, self.speeds[k][1] + w * s];
        }
    }

    /// Joint positions into the scratch, the chain at rest (for the
    /// quantities that depend on the configuration only).
    fn at_rest(&mut self, theta: &[f64]) {
        kinematics::joint_positions_into(&self.chain, theta, &mut self.joints);
        self.speeds.fill([0.0, 0.0]);
    }

    /// The effective mass of the chain at `at` on `link` along `n`, kg:
    /// `1 / (n . J M^-1 J^T n)`, with `M^-1 J^T n` from the O(N) recursion at
    /// rest under the unit force `n` alone (no torque, no damping at rest),
    /// and `J a` the point's acceleration ([`kinematics::link_point_velocity`]
    /// is linear in the rates).
    fn effective_mass(&mut self, theta: &[f64], link: usize, at: f64, n: [f64; 2]) -> f64 {
        self.unit.clear();
        self.unit.add_point_force(link, at, n);
        dynamics::accel_with_loads_into(
            &self.chain,
            &mut self.ws,
            theta,
            &self.zeros,
            0.0,
            &self.unit,
            &mut self.accel,
        );
        let a = kinematics::link_point_velocity(&self.chain, theta, &self.accel, link, at);
        1.0 / (n[0] * a[0] + n[1] * a[1])
    }

    /// Hand every link-peg pair to `f` with its index (`link * pegs +
    /// peg`), its penetration `delta` (m; for a pair far apart, a bound
    /// below the true, negative value) and, when it touches, the contact
    /// (scratch kinematics must be fresh).
    fn each_pair(&mut self, theta: &[f64], mut f: impl FnMut(usize, f64, Option<Contact>)) {
        let rho = self.model.link_radius;
        let k = self.model.stiffness;
        let np = self.pegs.len();
        for link in 0..self.chain.links() {
            let a = self.joints[link];
            let l = self.chain.length[link];
            let u = kinematics::direction(theta[link]);
            for pi in 0..np {
                let peg = self.pegs[pi];
                let reach = peg.radius + rho;
                let c = [peg.x, peg.y];
                // Every point of the segment lies within l of its start.
                let far = ((a[0] - c[0]).powi(2) + (a[1] - c[1]).powi(2)).sqrt() - l;
                if far > reach {
                    f(link * np + pi, reach - far, None);
                    continue;
                }
                let (at, p, d) = closest(a, u, l, c);
                let penetration = reach - d;
                if penetration <= 0.0 {
                    f(link * np + pi, penetration, None);
                    continue;
                }
                let normal = if d > 1e-15 {
                    [(p[0] - c[0]) / d, (p[1] - c[1]) / d]
                } else {
                    [-u[1], u[0]]
                };
                // The point's velocity: its joint's plus at omega u'(theta),
                // i.e. the fraction at/l of the way to the next joint's.
                let (v0, v1) = (self.speeds[link], self.speeds[link + 1]);
                let frac = if l > 0.0 { at / l } else { 0.0 };
                let v = [
                    v0[0] + frac * (v1[0] - v0[0]),
                    v0[1] + frac * (v1[1] - v0[1]),
                ];
                let rate = -(v[0] * normal[0] + v[1] * normal[1]);
                let m = self.effective_mass(theta, link, at, normal);
                let c_damp = 2.0 * self.zeta * (k * m).sqrt() * fade(penetration);
                let force = (k * penetration + c_damp * rate).max(0.0);
                let contact = Contact {
                    link,
                    peg: pi,
                    at,
                    normal,
                    penetration,
                    rate,
                    force,
                    law: k * penetration + c_damp * rate,
                };
                f(link * np + pi, penetration, Some(contact));
            }
        }
    }

    /// Hand every touching link-peg pair to `f`.
    fn each_contact(&mut self, theta: &[f64], mut f: impl FnMut(Contact)) {
        self.each_pair(theta, |_, _, c| {
            if let Some(c) = c {
                f(c)
            }
        });
    }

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

    /// Every contact at `(theta, omega)` (allocates: for reports).
    pub fn contacts(&mut self, theta: &[f64], omega: &[f64]) -> Vec<Contact> {
        self.kinematics(theta, omega);
        let mut out = Vec::new();
        self.each_contact(theta, |c| out.push(c));
        out
    }

    /// The number of contacts, the largest normal force and penetration.
    pub fn state(&mut self, theta: &[f64], omega: &[f64]) -> ContactState {
        self.kinematics(theta, omega);
        let mut s = ContactState::default();
        self.each_contact(theta, |c| {
            s.contacts += 1;
            s.max_force = s.max_force.max(c.force);
            s.max_penetration = s.max_penetration.max(c.penetration);
        });
        s
    }

    /// Which pairs touch at `(theta, omega)` into `touching` (`links x
    /// pegs` flags, link-major), with the contact state and how many pairs
    /// began to touch since the flags were last written.
    pub fn touching_into(
        &mut self,
        theta: &[f64],
        omega: &[f64],
        touching: &mut [bool],
    ) -> Touching {
        self.kinematics(theta, omega);
        let mut out = Touching::default();
        self.each_pair(theta, |i, _, c| {
            let now = c.is_some();
            if now && !touching[i] {
                out.onsets += 1;
            }
            touching[i] = now;
            if let Some(c) = c {
                out.state.contacts += 1;
                out.state.max_force = out.state.max_force.max(c.force);
                out.state.max_penetration = out.state.max_penetration.max(c.penetration);
            }
        });
        out
    }

    /// The contact springs' energy `sum 1/2 k delta^2`, J.
    pub fn potential_energy(&mut self, theta: &[f64]) -> f64 {
        let half_k = 0.5 * self.model.stiffness;
        self.at_rest(theta);
        let mut e = 0.0;
        self.each_contact(theta, |c| e += half_k * c.penetration * c.penetration);
        e
    }

    /// The power the contacts dissipate, `sum (f - k delta) delta'`, W
    /// (never negative: `c delta'^2` while the damper acts, `-k delta delta'`
    /// while the law is clamped at zero force). With it the power balance
    /// reads `d(T + V_contact)/dt = tau w_1 - P_joints - P_contacts`.
    pub fn dissipated_power(&mut self, theta: &[f64], omega: &[f64]) -> f64 {
        let k = self.model.stiffness;
        self.kinematics(theta, omega);
        let mut p = 0.0;
        self.each_contact(theta, |c| p += (c.force - k * c.penetration) * c.rate);
        p
    }

    /// Check that no link starts inside a peg (deeper than 1e-9 m).
    pub fn check_start_state(&mut self, theta: &[f64]) -> Result<()> {
        self.at_rest(theta);
        let mut first = None;
        self.each_contact(theta, |c| {
            if c.penetration > 1e-9 && first.is_none() {
                first = Some(c);
            }
        });
        match first {
            None => Ok(()),
            Some(c) => Err(Error::StartInObstacle {
                link: c.link + 1,
                peg: c.peg + 1,
                depth: c.penetration,
            }),
        }
    }
}

impl AppliedForces for Pegs {
    fn apply(&mut self, _t: f64, theta: &[f64], omega: &[f64], loads: &mut Loads) {
        if self.pegs.is_empty() {
            return;
        }
        self.kinematics(theta, omega);
        self.each_contact(theta, |c| {
            loads.add_point_force(c.link, c.at, [c.force * c.normal[0], c.force * c.normal[1]]);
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
        if self.pegs.is_empty() {
            return f64::INFINITY;
        }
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
