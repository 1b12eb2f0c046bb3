//! What the pegs do, for reports and tests: the contacts, the contact
//! state, the onsets, the contact energy and dissipation, and the check of
//! a start state.

use super::pegs::{Contact, Pegs};
use crate::error::{Error, Result};
use crate::model::Chain;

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

impl Pegs {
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

    /// The power the contacts dissipate, `sum (f - k delta) delta' - f_t
    /// v_t`, W (never negative: `c delta'^2` while the damper acts, `-k
    /// delta delta'` while the law is clamped at zero force, and the
    /// friction's `mu f v_t tanh(v_t / v_s)`). With it the power balance
    /// reads `d(T + V_contact)/dt = tau w_1 - P_joints - P_contacts`.
    pub fn dissipated_power(&mut self, theta: &[f64], omega: &[f64]) -> f64 {
        let k = self.model.stiffness;
        self.kinematics(theta, omega);
        let mut p = 0.0;
        self.each_contact(theta, |c| {
            p += (c.force - k * c.penetration) * c.rate - c.friction * c.slip
        });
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

/// Check every start of `starts` against the pegs of `chain` (none for a
/// free chain), before anything is traced: the first link inside a peg is
/// named ([`Pegs::check_start_state`]).
pub fn check_starts(chain: &Chain, starts: &[crate::state::State]) -> Result<()> {
    if let Some(mut pegs) = Pegs::of(chain) {
        for s in starts {
            pegs.check_start_state(&s.theta)?;
        }
    }
    Ok(())
}

/// When the path of `tau` (N m) from `start` first touches a peg, s (at the
/// end of the step where it does; steps among pegs are short against the
/// path, [`crate::integrate::OdeSystem::step_limit`]), if it does by `until` (s).
/// `None` for a free chain.
pub fn first_contact(
    chain: &Chain,
    start: &crate::state::State,
    tau: f64,
    solver: &crate::simulator::SolverOptions,
    until: f64,
) -> Result<Option<f64>> {
    let Some(mut pegs) = Pegs::of(chain) else {
        return Ok(None);
    };
    let mut sim = crate::simulator::Simulator::new(chain.clone(), start, tau, solver)?;
    while sim.t() < until {
        sim.step(until)?;
        let y = sim.y();
        let n = y.len() / 2;
        if pegs.state(&y[..n], &y[n..]).contacts > 0 {
            return Ok(Some(sim.t()));
        }
    }
    Ok(None)
}
