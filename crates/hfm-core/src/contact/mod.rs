//! Obstacles: round pegs fixed in the plane that the links touch, slide
//! along and wrap around (the paper's future work, Sec. VI: "leverage
//! obstacles in the environment" as pivot points).
//!
//! # The contact formulation, and why
//!
//! Each link is a segment (a capsule of half-thickness `rho` with
//! [`ContactModel::link_radius`]); each peg a disk of radius `R`. A link
//! touches a peg where the closest point of its axis to the peg's centre
//! lies nearer than `R + rho`; the **penetration** is `delta = R + rho - d`.
//! The contact is **compliant**: along the normal `n` (from the peg's centre
//! to that point) it pushes with
//!
//! ```text
//!   f = max(0, k delta + c delta'),   c = 2 zeta sqrt(k m_eff) w(delta),
//! ```
//!
//! a Kelvin-Voigt spring-damper that never pulls (Hunt and Crossley, *J. Appl.
//! Mech.* 42, 1975, discuss this law and its clamp), acting as a point force
//! on the link ([`crate::dynamics::loads`]), so the O(N) recursion carries
//! it. `m_eff = 1 / (n . J M^-1 J^T n)` is the chain's effective mass at the
//! contact point along the normal, computed by the same recursion, so that
//! the damping ratio `zeta` means what it says for any chain and contact
//! point; `zeta` follows from the chosen coefficient of restitution `e`
//! ([`damping_ratio`], exact for the one-mass impact with the clamp). The
//! weight `w` fades the damper in over the first [`BLEND_DEPTH`] = 10 nm of
//! penetration as `s (2 - s)`, `s = delta / BLEND_DEPTH`, so that the force
//! is continuous when a contact begins.
//!
//! Why compliant rather than event-driven: several links may touch several
//! pegs at once, the chain wraps (contacts appear and slide along a link),
//! and the integrators already give error control, dense output and events;
//! a compliant law needs no complementarity solver and no restart at every
//! onset and release. The price: the contact penetrates a little (`f / k`:
//! 1e-6 m at 10 N with the default `k` = 1e7 N/m) and a contact that cannot
//! pull always rebounds a little: at critical damping (`zeta = 1`, the
//! default) a free body leaves at `e^-2 = 0.135` of its approach speed, and
//! `e -> 0` would need `zeta -> infinity`, an unboundedly stiff damper. The
//! rigid limit is approached as `k` grows (tested: the path converges).
//!
//! Three more pieces make it sound:
//! - **Steps end at corners.** The force has corners in time where a contact
//!   begins, where the clamp releases the link and where it presses again;
//!   a step across a corner errs more than its estimate says. [`Pegs`]
//!   reports the distance to the next corner
//!   ([`crate::dynamics::AppliedForces::corner_margin`]) and the simulator
//!   ends the step there, so the error follows the tolerance with contacts
//!   as without (tested).
//! - **No tunnelling.** A penalty force acts only where a stage of the
//!   integrator lands in contact; a long step could carry a link through a
//!   thin peg unseen. [`Pegs`] bounds the step ([`crate::integrate::OdeSystem::step_limit`])
//!   by the time any point of a link needs to cross half its clearance plus
//!   the peg's radius.
//! - **The energy balance** reads `d(T + V_c)/dt = tau w_1 - P_joints -
//!   P_contacts` with `V_c = sum 1/2 k delta^2` ([`Pegs::potential_energy`])
//!   and `P_contacts = sum (f - k delta) delta' >= 0`
//!   ([`Pegs::dissipated_power`]); tested to the integration tolerance.
//!
//! # Friction
//!
//! Optional Coulomb friction (`mu` = [`ContactModel::friction`], 0 by
//! default) acts along the tangent `t = (-n_y, n_x)` against the slip `v_t`
//! of the link's material point at the contact, regularised:
//!
//! ```text
//!   f_t = -mu f tanh(v_t / v_s),   v_s = ContactModel::stiction_speed (1e-4 m/s)
//! ```
//!
//! Beyond a few `v_s` it is Coulomb's sliding friction `mu f`; below, it
//! grows smoothly through zero. Why regularised rather than a stick
//! constraint: the law stays a smooth function of the state (no new corners,
//! no stick/slip events, no complementarity), so the integrators keep their
//! order and error control, and it is the law of the compliant simulators
//! this one stands beside (Drake's TAMSI, Castro et al., *IEEE RA-L* 2020,
//! with its default stiction tolerance 1e-4 m/s; MuJoCo's soft contacts
//! also creep). The price: a contact held inside the friction cone
//! (tangential load `f_t < mu f`) does not stick exactly but creeps at
//! `v_s atanh(f_t / (mu f))`, and outside the cone it slips (both tested on
//! an incline of forces). The slope `mu f / v_s` makes the equations stiff
//! while a contact creeps; the implicit method takes it. The friction's
//! power `-f_t v_t >= 0` joins the dissipation.

mod forces;
mod model;
mod pegs;
mod report;

pub use model::{damping_ratio, restitution_of, ContactModel, Obstacles, Peg, MIN_RESTITUTION};
pub use pegs::{Contact, Pegs, BLEND_DEPTH};
pub use report::{check_starts, first_contact, ContactState, Touching};
