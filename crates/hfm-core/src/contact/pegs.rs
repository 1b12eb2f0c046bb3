//! The pegs on one chain: where each link touches each peg and the normal
//! force of the contact law ([`super::forces`] makes them loads of the
//! chain, [`super::report`] reports them).

use super::forces::Mode;
use super::model::{damping_ratio, ContactModel, Peg};
use crate::dynamics::{self, kinematics, Loads, Workspace};
use crate::error::Result;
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
    /// Slip speed of the link's material point along the tangent `t =
    /// (-n_y, n_x)`, m/s.
    pub slip: f64,
    /// Friction force on the link along `t`, N: `-mu f tanh(slip / v_s)`
    /// (0 without friction).
    pub friction: f64,
}

impl Contact {
    /// The contact's force on the link, N: the normal force along the
    /// normal plus the friction along the tangent.
    pub fn force_vector(&self) -> [f64; 2] {
        let [nx, ny] = self.normal;
        [
            self.force * nx - self.friction * ny,
            self.force * ny + self.friction * nx,
        ]
    }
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

/// The pegs acting on one chain: what [`crate::ChainSystem::with_forces`]
/// takes. Holds its own scratch, so evaluations allocate nothing.
#[derive(Debug, Clone)]
pub struct Pegs {
    pub(super) chain: Chain,
    pub(super) pegs: Vec<Peg>,
    pub(super) model: ContactModel,
    zeta: f64,
    pub(super) joints: Vec<[f64; 2]>,
    speeds: Vec<[f64; 2]>,
    ws: Workspace,
    unit: Loads,
    zeros: Vec<f64>,
    accel: Vec<f64>,
    /// Each pair's mode where the current step began.
    pub(super) modes: Vec<Mode>,
}

/// The closest point of the segment `a + s u`, `0 <= s <= l`, to `c`:
/// `(s, point, distance)`.
#[inline]
pub(super) fn closest(a: [f64; 2], u: [f64; 2], l: f64, c: [f64; 2]) -> (f64, [f64; 2], f64) {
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
    pub(super) fn kinematics(&mut self, theta: &[f64], omega: &[f64]) {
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
    pub(super) fn at_rest(&mut self, theta: &[f64]) {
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
    pub(super) fn each_pair(
        &mut self,
        theta: &[f64],
        mut f: impl FnMut(usize, f64, Option<Contact>),
    ) {
        let rho = self.model.link_radius;
        let k = self.model.stiffness;
        let (mu, v_s) = (self.model.friction, self.model.stiction_speed);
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
                let slip = v[1] * normal[0] - v[0] * normal[1];
                let friction = if mu > 0.0 {
                    -mu * force * (slip / v_s).tanh()
                } else {
                    0.0
                };
                let contact = Contact {
                    link,
                    peg: pi,
                    at,
                    normal,
                    penetration,
                    rate,
                    force,
                    law: k * penetration + c_damp * rate,
                    slip,
                    friction,
                };
                f(link * np + pi, penetration, Some(contact));
            }
        }
    }

    /// Hand every touching link-peg pair to `f`.
    pub(super) fn each_contact(&mut self, theta: &[f64], mut f: impl FnMut(Contact)) {
        self.each_pair(theta, |_, _, c| {
            if let Some(c) = c {
                f(c)
            }
        });
    }
}
