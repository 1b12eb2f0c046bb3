//! Coulomb friction at the pegs (`ContactModel::friction`), checked on an
//! incline of forces: a passive strut pressed on a peg at an angle `alpha`
//! off the surface's normal sticks (creeps at the regularised law's speed,
//! predicted from the geometry alone) inside the friction cone, `tan alpha
//! < mu`, and slips outside it; and the friction's work joins the energy
//! balance.

use hfm_core::contact::{Contact, ContactModel, Peg, Pegs};
use hfm_core::dynamics::kinematics::{self, dissipated_power, kinetic_energy};
use hfm_core::{Chain, ChainParams, Method, Simulator, SolverOptions, State};

const L: f64 = 0.06;
const PEG_RADIUS: f64 = 0.01;

/// Two links of the rig: the motor's link and a passive strut.
fn two_links() -> Chain {
    Chain::new(&ChainParams {
        links: 2,
        length: vec![L; 2],
        mass: vec![0.013; 2],
        damping: vec![1.5e-4; 2],
        mass_at: 0.5,
        rod_inertia: false,
        ..ChainParams::default()
    })
    .unwrap()
}

/// The start: link 1 straight down, the strut along +x, its tip at
/// `(L, -L)`; and a peg whose surface touches the tip with the normal there
/// at `alpha` (rad) off the strut's axis, so that a torque `tau > 0` pushes
/// the strut into the peg along a line `alpha` off the normal.
fn incline(alpha: f64) -> (State, Peg) {
    let start = State {
        theta: vec![0.0, std::f64::consts::FRAC_PI_2],
        omega: vec![0.0, 0.0],
    };
    let (s, c) = alpha.sin_cos();
    let peg = Peg::new(L + PEG_RADIUS * c, -L - PEG_RADIUS * s, PEG_RADIUS);
    (start, peg)
}

/// The angle between the strut's axis (towards its joint) and the contact
/// normal, from the configuration alone.
fn angle_off_normal(theta: &[f64], c: &Contact) -> f64 {
    let [ux, uy] = kinematics::direction(theta[1]);
    let cos = -(ux * c.normal[0] + uy * c.normal[1]);
    let sin = -(ux * c.normal[1] - uy * c.normal[0]);
    sin.atan2(cos)
}

fn model(mu: f64) -> ContactModel {
    ContactModel {
        friction: mu,
        ..ContactModel::default()
    }
}

/// The strut's tip after `t` s pressed at 0.01 N m, and the one contact.
fn press(alpha: f64, mu: f64, t: f64) -> (Vec<f64>, Vec<Contact>, [f64; 2]) {
    let chain = two_links();
    let (start, peg) = incline(alpha);
    let among = chain.clone().with_obstacles(&[peg], model(mu)).unwrap();
    let opts = SolverOptions::with_tolerance(Method::Auto, 1e-9);
    let mut sim = Simulator::new(among, &start, 0.01, &opts).unwrap();
    sim.advance_to(t).unwrap();
    let y = sim.y().to_vec();
    let mut pegs = Pegs::new(&chain, &[peg], model(mu)).unwrap();
    let contacts = pegs.contacts(&y[..2], &y[2..]);
    let tip = kinematics::tcp(&chain, &y[..2]);
    (y, contacts, tip)
}

/// Inside the cone (`tan alpha = mu / 2`) the strut holds: quasi-static,
/// the contact force of a passive strut lies along it, so friction over
/// normal force is `tan alpha`, and the regularised law then creeps at
/// `v_s atanh(tan alpha / mu)` (5.5e-5 m/s here) - which the simulated slip
/// matches to 0.1 % (the strut's inertia and joint damping, neglected by the
/// quasi-static argument, account for 1e-5), with alpha measured from the configuration reached.
/// Over 0.3 s the tip moves less than 30 micrometres.
#[test]
fn inside_the_friction_cone_the_strut_sticks() {
    let mu: f64 = 0.5;
    let alpha = (0.5 * mu).atan();
    let (_, peg) = incline(alpha);
    let (y, contacts, tip) = press(alpha, mu, 0.3);
    assert_eq!(contacts.len(), 1, "{contacts:?}");
    let c = contacts[0];
    let a = angle_off_normal(&y[..2], &c).abs();
    let expected = ContactModel::default().stiction_speed * (a.tan() / mu).atanh();
    assert!(
        (c.slip.abs() - expected).abs() < 1e-3 * expected,
        "slip {:e} m/s, the quasi-static creep {expected:e} m/s (alpha {a})",
        c.slip
    );
    assert!(
        (c.friction.abs() / c.force - a.tan()).abs() < 1e-3 * a.tan(),
        "friction {} N over normal {} N, tan alpha {}",
        c.friction,
        c.force,
        a.tan()
    );
    let moved = (tip[0] - L).hypot(tip[1] + L);
    assert!(moved < 3e-5, "the tip moved {moved:e} m");
    // Still on the peg's surface, within the spring's penetration.
    let d = (tip[0] - peg.x).hypot(tip[1] - peg.y);
    assert!((d - PEG_RADIUS).abs() < 1e-6, "{d}");
}

/// Outside the cone (`tan alpha = 1.5 mu`) and without friction the strut
/// slips off the peg: within 0.1 s the tip has moved millimetres.
#[test]
fn outside_the_friction_cone_the_strut_slips() {
    for (mu, alpha) in [(0.5, (0.75f64).atan()), (0.0, (0.25f64).atan())] {
        let (_, _, tip) = press(alpha, mu, 0.1);
        let moved = (tip[0] - L).hypot(tip[1] + L);
        assert!(moved > 1e-3, "mu {mu}: the tip moved only {moved:e} m");
    }
}

/// No friction is exactly the frictionless law: a zero coefficient adds
/// zero to every force, whatever the stiction speed.
#[test]
fn zero_friction_is_the_frictionless_law() {
    let alpha = 0.2;
    let (a, _, _) = press(alpha, 0.0, 0.05);
    let chain = two_links();
    let (start, peg) = incline(alpha);
    let slow = ContactModel {
        stiction_speed: 1.0,
        ..ContactModel::default()
    };
    let among = chain.with_obstacles(&[peg], slow).unwrap();
    let opts = SolverOptions::with_tolerance(Method::Auto, 1e-9);
    let mut sim = Simulator::new(among, &start, 0.01, &opts).unwrap();
    sim.advance_to(0.05).unwrap();
    assert_eq!(sim.y(), &a[..]);
}

/// The energy balance of the rig striking and wrapping around a peg with
/// friction 0.3, integrated on each step's dense output: `T + V_contact`
/// changes by the motor's work less the joints' and the contacts'
/// dissipation (now with the friction's) to 10 x the tolerance of the work
/// done, and the friction did a part of the contacts' work.
#[test]
fn energy_balance_closes_with_the_friction_work() {
    let chain = Chain::paper_rig();
    let (tau, tol, mu) = (0.05, 1e-8, 0.3);
    let peg = Peg::new(0.06, -0.06, 0.01);
    let among = chain.clone().with_obstacles(&[peg], model(mu)).unwrap();
    let mut pegs = Pegs::new(&chain, &[peg], model(mu)).unwrap();
    let opts = SolverOptions::with_tolerance(Method::Dop853, tol);
    let mut sim = Simulator::new(among, &State::straight(3, 0.0), tau, &opts).unwrap();
    let energy = |y: &[f64], pegs: &mut Pegs| {
        kinetic_energy(&chain, &y[..3], &y[3..]) + pegs.potential_energy(&y[..3])
    };
    let e0 = energy(sim.y(), &mut pegs);
    let (mut work, mut scale, mut friction_work) = (0.0, 0.0, 0.0);
    let mut probe = pegs.clone();
    while sim.t() < 0.3 {
        sim.step(0.3).unwrap();
        let (t0, t1) = (sim.t_prev(), sim.t());
        // Gauss-Legendre, 5 points on 8 panels per step.
        let panels = 8;
        let (x, w) = gauss5();
        for p in 0..panels {
            let (a, b) = (
                t0 + (t1 - t0) * p as f64 / panels as f64,
                t0 + (t1 - t0) * (p + 1) as f64 / panels as f64,
            );
            for (xi, wi) in x.iter().zip(w) {
                let t = 0.5 * (a + b) + 0.5 * (b - a) * xi;
                let y = sim.dense_state(t);
                let (theta, omega) = y.split_at(3);
                let pc = probe.dissipated_power(theta, omega);
                assert!(pc >= -1e-12, "contact power {pc} W < 0");
                let pm = tau * omega[0];
                let dt = 0.5 * (b - a) * wi;
                work += (pm - dissipated_power(&chain, omega) - pc) * dt;
                scale += pm.abs() * dt;
                let pf: f64 = probe
                    .contacts(theta, omega)
                    .iter()
                    .map(|c| -c.friction * c.slip)
                    .sum();
                assert!(pf >= 0.0, "friction power {pf} W < 0");
                friction_work += pf * dt;
            }
        }
    }
    let change = energy(sim.y(), &mut pegs) - e0;
    let gap = (change - work).abs();
    eprintln!(
        "dE {change:e} J, work {work:e} J, friction {friction_work:e} J, gap {:.1e} of {scale:e}",
        gap / scale
    );
    assert!(
        friction_work > 0.01 * scale,
        "the friction did little work: {friction_work:e} J of {scale:e}"
    );
    assert!(
        gap < 10.0 * tol * scale,
        "dE = {change:e} J, work = {work:e} J (friction {friction_work:e}), gap {:.1e} of {scale:e}",
        gap / scale
    );
}

/// The nodes and weights of 5-point Gauss-Legendre on [-1, 1].
fn gauss5() -> ([f64; 5], [f64; 5]) {
    let a = (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
    let b = (5.0 + 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
    let wa = (322.0 + 13.0 * 70f64.sqrt()) / 900.0;
    let wb = (322.0 - 13.0 * 70f64.sqrt()) / 900.0;
    ([-b, -a, 0.0, a, b], [wb, wa, 128.0 / 225.0, wa, wb])
}

/// A negative coefficient or a stiction speed that is not positive is
/// refused, naming the field.
#[test]
fn bad_friction_is_refused() {
    for (mu, vs, field) in [
        (-0.1, 1e-4, "friction"),
        (f64::NAN, 1e-4, "friction"),
        (0.3, 0.0, "stiction_speed"),
    ] {
        let m = ContactModel {
            friction: mu,
            stiction_speed: vs,
            ..ContactModel::default()
        };
        let e = m.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}
