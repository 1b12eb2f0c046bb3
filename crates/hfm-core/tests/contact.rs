//! The chain among pegs (`hfm_core::contact`), checked against closed forms
//! and balances: a link at rest pressed on a peg, a link striking a peg and
//! rebounding with the chosen restitution, the energy balance with the
//! contact work, the convergence to the rigid limit as the stiffness grows,
//! no tunnelling through a thin peg at a loose tolerance, and a peg out of
//! reach changing nothing.

use hfm_core::contact::{ContactModel, Peg, Pegs};
use hfm_core::dynamics::kinematics::{self, dissipated_power, kinetic_energy};
use hfm_core::{Chain, ChainParams, ChainSystem, Error, Method, Simulator, SolverOptions, State};

/// One link of the rig, damping `b` (N m s/rad).
fn one_link(b: f64) -> Chain {
    Chain::new(&ChainParams {
        links: 1,
        length: vec![0.06],
        mass: vec![0.013],
        damping: vec![b],
        mass_at: 0.5,
        rod_inertia: false,
        ..ChainParams::default()
    })
    .unwrap()
}

/// A peg that the single link, turning counter-clockwise, meets at `at`
/// (m) from the motor when its angle is `angle` (rad): the peg's surface
/// touches the link's axis there.
fn peg_ahead(angle: f64, at: f64, radius: f64) -> Peg {
    let [ux, uy] = kinematics::direction(angle);
    let (s, c) = angle.sin_cos();
    Peg::new(at * ux + radius * c, at * uy + radius * s, radius)
}

fn sim_with(
    chain: &Chain,
    pegs: &Pegs,
    tau: f64,
    start: &State,
    method: Method,
    tol: f64,
) -> Simulator {
    let among = chain
        .clone()
        .with_obstacles(pegs.pegs(), *pegs.model())
        .unwrap();
    Simulator::new(
        among,
        start,
        tau,
        &SolverOptions::with_tolerance(method, tol),
    )
    .unwrap()
}

/// The rig swung at 0.05 N m into a peg that its middle link strikes and
/// wraps around.
fn wrap_peg() -> Peg {
    Peg::new(0.06, -0.06, 0.01)
}

/// A link pressed on a peg by a constant torque comes to rest with the
/// torque balanced by the normal force's moment, `f s = tau`, and the
/// penetration of the spring, `delta = f / k`.
#[test]
fn a_link_at_rest_on_a_peg_balances_the_torque() {
    let chain = one_link(1.5e-4);
    let (tau, at) = (0.01, 0.04);
    let model = ContactModel::default();
    let mut pegs = Pegs::new(&chain, &[peg_ahead(0.5, at, 0.005)], model).unwrap();
    let mut sim = sim_with(
        &chain,
        &pegs,
        tau,
        &State::straight(1, 0.0),
        Method::Dop853,
        1e-10,
    );
    sim.advance_to(3.0).unwrap();
    let y = sim.y().to_vec();
    let contacts = pegs.contacts(&y[..1], &y[1..]);
    assert_eq!(contacts.len(), 1, "{contacts:?}");
    let c = contacts[0];
    assert!(y[1].abs() < 1e-9, "still turning at {} rad/s", y[1]);
    let moment = c.force * c.at;
    assert!(
        (moment - tau).abs() < 1e-8 * tau,
        "f s = {moment} N m, tau = {tau}"
    );
    assert!((c.at - at).abs() < 1e-6, "contact at {} m", c.at);
    let expected = tau / at / model.stiffness;
    assert!(
        (c.penetration - expected).abs() < 1e-6 * expected,
        "{} m",
        c.penetration
    );
    assert!(c.penetration < 1e-5);
}

/// A free-spinning link (no torque, no damping) strikes a peg: the rigid
/// impact about a fixed pivot reverses the rate times the restitution,
/// `w+ = -e w-`, whatever the link's inertia; the compliant law gives it
/// within 1 % (its damper fades in over the first micrometre).
#[test]
fn a_link_striking_a_peg_rebounds_with_the_restitution() {
    let chain = one_link(0.0);
    for e in [hfm_core::contact::MIN_RESTITUTION, 0.5, 0.9] {
        let model = ContactModel {
            restitution: e,
            ..ContactModel::default()
        };
        let pegs = Pegs::new(&chain, &[peg_ahead(0.5, 0.04, 0.005)], model).unwrap();
        let w0 = 10.0;
        let start = State {
            theta: vec![0.0],
            omega: vec![w0],
        };
        let mut sim = sim_with(&chain, &pegs, 0.0, &start, Method::Dop853, 1e-10);
        sim.advance_to(0.1).unwrap();
        let ratio = -sim.y()[1] / w0;
        eprintln!("e = {e}: rebound ratio {ratio}");
        assert!(
            (ratio - e).abs() < 0.01 * e,
            "e = {e}: rebound ratio {ratio}"
        );
    }
}

/// 5-point Gauss-Legendre of `f` on `[a, b]`: `(integral, integral of |f|)`.
fn gauss5(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    const NODES: [(f64, f64); 5] = [
        (-0.906_179_845_938_664, 0.236_926_885_056_189),
        (-0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.0, 0.568_888_888_888_889),
        (0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.906_179_845_938_664, 0.236_926_885_056_189),
    ];
    let (mut s, mut m) = (0.0, 0.0);
    for (x, w) in NODES {
        let p = f(0.5 * (a + b) + 0.5 * (b - a) * x);
        s += 0.5 * (b - a) * w * p;
        m += 0.5 * (b - a) * w * p.abs();
    }
    (s, m)
}

/// The integral of `f` on `[a, b]` by Gauss-Legendre, halving the interval
/// (at most `depth` times) until the halves agree with the whole to `rel`
/// of the integral of `|f|`: the contact power may have a corner inside a
/// step, where one rule errs.
fn integrate(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64, rel: f64, depth: u32) -> (f64, f64) {
    let whole = gauss5(f, a, b);
    let m = 0.5 * (a + b);
    let (l, r) = (gauss5(f, a, m), gauss5(f, m, b));
    if depth == 0 || (l.0 + r.0 - whole.0).abs() <= rel * (l.1 + r.1) + 1e-300 {
        return (l.0 + r.0, l.1 + r.1);
    }
    let (l, r) = (
        integrate(f, a, m, rel, depth - 1),
        integrate(f, m, b, rel, depth - 1),
    );
    (l.0 + r.0, l.1 + r.1)
}

/// `d(T + V_c)/dt = tau w_1 - P_joints - P_contacts` (`hfm_core::contact`),
/// integrated along the run on each step's dense output (adaptive
/// Gauss-Legendre) while the rig strikes and wraps around a peg: at every
/// tolerance (rtol 1e-6, 1e-8, 1e-10) the balance closes to 10 x the tolerance of the work done, so
/// the contact forces, their energy and their dissipation agree, and the
/// integrator follows them through the kinks (without the mode-change
/// event the gap at rtol 1e-11 is 1.7e-8, not 2e-12).
#[test]
fn energy_balance_closes_with_the_contact_work() {
    let chain = Chain::paper_rig();
    let tau = 0.05;
    for tol in [1e-6, 1e-8, 1e-10] {
        let mut pegs = Pegs::new(&chain, &[wrap_peg()], ContactModel::default()).unwrap();
        let start = State::straight(3, 0.0);
        let mut sim = sim_with(&chain, &pegs, tau, &start, Method::Dop853, tol);
        let energy = |y: &[f64], pegs: &mut Pegs| {
            kinetic_energy(&chain, &y[..3], &y[3..]) + pegs.potential_energy(&y[..3])
        };
        let e0 = energy(sim.y(), &mut pegs);
        let (mut work, mut scale, mut contact_work) = (0.0, 0.0, 0.0);
        let mut probe = pegs.clone();
        while sim.t() < 0.3 {
            sim.step(0.3).unwrap();
            let (t0, t1) = (sim.t_prev(), sim.t());
            let mut power = |t: f64| {
                let y = sim.dense_state(t);
                let (theta, omega) = y.split_at(3);
                let pc = probe.dissipated_power(theta, omega);
                assert!(pc >= -1e-12, "contact power {pc} W < 0");
                tau * omega[0] - dissipated_power(&chain, omega) - pc
            };
            let (w, m) = integrate(&mut power, t0, t1, 1e-2 * tol, 10);
            work += w;
            scale += m;
            let mut contact = |t: f64| {
                let y = sim.dense_state(t);
                probe.dissipated_power(&y[..3], &y[3..])
            };
            contact_work += integrate(&mut contact, t0, t1, 1e-2 * tol, 10).0;
        }
        let change = energy(sim.y(), &mut pegs) - e0;
        let gap = (change - work).abs();
        assert!(
            contact_work > 0.1 * scale,
            "the contacts did little work: {contact_work} J"
        );
        assert!(
            gap < 10.0 * tol * scale,
            "rtol {tol:e}: dE = {change:e} J, work = {work:e} J (contacts {contact_work:e}), \
             gap {:.1e} of {scale:e}",
            gap / scale
        );
    }
}

/// The TCP at 0.5 s of the wrap as the contact stiffens tenfold at a time:
/// the change shrinks each time (the compliant law approaches the rigid
/// limit), and the penetration falls with it.
#[test]
fn the_path_converges_to_the_rigid_limit_as_the_stiffness_grows() {
    let chain = Chain::paper_rig();
    let mut ends = Vec::new();
    let mut depth = Vec::new();
    for k in [1e5, 1e6, 1e7, 1e8] {
        let model = ContactModel {
            stiffness: k,
            ..ContactModel::default()
        };
        let mut pegs = Pegs::new(&chain, &[wrap_peg()], model).unwrap();
        let mut sim = sim_with(
            &chain,
            &pegs,
            0.05,
            &State::straight(3, 0.0),
            Method::Dop853,
            1e-9,
        );
        let mut deepest: f64 = 0.0;
        while sim.t() < 0.5 {
            sim.step(0.5).unwrap();
            let y = sim.y().to_vec();
            deepest = deepest.max(pegs.state(&y[..3], &y[3..]).max_penetration);
        }
        ends.push(kinematics::tcp(&chain, &sim.y()[..3]));
        depth.push(deepest);
    }
    let d: Vec<f64> = ends
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .collect();
    assert!(d[1] < 0.5 * d[0] && d[2] < 0.5 * d[1], "changes {d:?} m");
    assert!(
        depth.windows(2).all(|w| w[1] < 0.5 * w[0]),
        "penetrations {depth:?} m"
    );
}

/// At a loose tolerance the steps are long, yet no link passes through a
/// thin peg unseen: the step limit makes the run meet the peg as the tight
/// run does.
#[test]
fn no_step_jumps_over_a_thin_peg() {
    let chain = Chain::paper_rig();
    let peg = Peg::new(0.0, 0.15, 0.001);
    let mut touched = Vec::new();
    for tol in [1e-3, 1e-10] {
        let mut pegs = Pegs::new(&chain, &[peg], ContactModel::default()).unwrap();
        let mut sim = sim_with(
            &chain,
            &pegs,
            0.2,
            &State::straight(3, 0.0),
            Method::Dop853,
            tol,
        );
        let mut first = None;
        while sim.t() < 0.4 && first.is_none() {
            sim.step(0.4).unwrap();
            let y = sim.y().to_vec();
            if pegs.state(&y[..3], &y[3..]).contacts > 0 {
                first = Some(sim.t());
            }
        }
        touched.push(first.expect("the chain never met the peg"));
    }
    assert!(
        (touched[0] - touched[1]).abs() < 2e-3,
        "first contact at {touched:?} s"
    );
}

/// A peg out of the chain's reach changes nothing.
#[test]
fn a_peg_out_of_reach_changes_nothing() {
    let chain = Chain::paper_rig();
    let far = Pegs::new(&chain, &[Peg::new(0.5, 0.5, 0.01)], ContactModel::default()).unwrap();
    let start = State::straight(3, 0.0);
    let mut with = sim_with(&chain, &far, 0.1, &start, Method::Dop853, 1e-10);
    let opts = SolverOptions::with_tolerance(Method::Dop853, 1e-10);
    let mut free = Simulator::new(chain.clone(), &start, 0.1, &opts).unwrap();
    for t in [0.25, 0.5, 1.0] {
        with.advance_to(t).unwrap();
        free.advance_to(t).unwrap();
        let (a, b) = (
            kinematics::tcp(&chain, &with.y()[..3]),
            kinematics::tcp(&chain, &free.y()[..3]),
        );
        assert!(
            (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-8,
            "t = {t}: {a:?} vs {b:?}"
        );
    }
}

/// A start inside a peg is refused, naming the link and the peg.
#[test]
fn a_start_inside_a_peg_is_refused() {
    let chain = Chain::paper_rig();
    let mut pegs = Pegs::new(
        &chain,
        &[Peg::new(0.0, -0.1, 0.01)],
        ContactModel::default(),
    )
    .unwrap();
    match pegs.check_start_state(&[0.0; 3]) {
        Err(Error::StartInObstacle {
            link: 2, peg: 1, ..
        }) => {}
        other => panic!("{other:?}"),
    }
    assert!(Peg::new(0.0, 0.0, 0.0).validate().is_err());
    assert!(Peg::new(f64::NAN, 0.0, 0.01).validate().is_err());
    let bad = ContactModel {
        restitution: 0.05,
        ..ContactModel::default()
    };
    assert!(bad.validate().is_err());
}

/// The TCP while the rig strikes and wraps around a peg, without friction
/// and with friction 0.3, at 0.1..0.5 s (the contact lasts from 0.28 to
/// 0.45 s), against a run at rtol 1e-13: the error follows
/// the tolerance (within 1000 x rtol x the reach, and a tighter tolerance is
/// never worse), for the explicit method and for `auto`.
#[test]
fn the_error_follows_the_tolerance_among_pegs() {
    let chain = Chain::paper_rig();
    for mu in [0.0, 0.3] {
        let model = ContactModel {
            friction: mu,
            ..ContactModel::default()
        };
        let pegs = Pegs::new(&chain, &[wrap_peg()], model).unwrap();
        let start = State::straight(3, 0.0);
        let times = [0.1, 0.2, 0.3, 0.4, 0.5];
        let path = |method: Method, tol: f64| -> Vec<[f64; 2]> {
            let mut sim = sim_with(&chain, &pegs, 0.05, &start, method, tol);
            times
                .iter()
                .map(|&t| {
                    sim.advance_to(t).unwrap();
                    kinematics::tcp(&chain, &sim.y()[..3])
                })
                .collect()
        };
        let truth = path(Method::Dop853, 1e-13);
        for method in [Method::Dop853, Method::Auto] {
            let mut last = f64::INFINITY;
            for tol in [1e-4, 1e-6, 1e-8, 1e-10] {
                let err = path(method, tol)
                    .iter()
                    .zip(&truth)
                    .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
                    .fold(0.0, f64::max);
                eprintln!("mu {mu} {} rtol {tol:e}: {err:.2e} m", method.name());
                assert!(
                    err < 1000.0 * tol * chain.reach(),
                    "mu {mu} {} rtol {tol:e}: {err:e} m",
                    method.name()
                );
                assert!(
                    err <= last.max(1e-12),
                    "mu {mu} {} rtol {tol:e}: {err:e} m after {last:e}",
                    method.name()
                );
                last = err;
            }
        }
    }
}

/// A chain without pegs is the free chain, bit for bit: the same steps as
/// the chain under no loads at all.
#[test]
fn no_pegs_is_exactly_the_free_chain() {
    let chain = Chain::paper_rig()
        .with_obstacles(&[], ContactModel::default())
        .unwrap();
    assert!(chain.obstacles().is_none());
    let start = State::straight(3, 0.0);
    let opts = SolverOptions::default();
    let mut a = Simulator::new(chain.clone(), &start, 0.1, &opts).unwrap();
    let free = ChainSystem::new(chain, 0.1).with_forces(hfm_core::dynamics::NoForces);
    let mut b = Simulator::with_chain(free, &start, &opts).unwrap();
    a.advance_to(1.0).unwrap();
    b.advance_to(1.0).unwrap();
    assert_eq!(a.y(), b.y());
    assert_eq!(a.stats(), b.stats());
}

/// A start that puts a link inside a peg is refused when the simulator is
/// built.
#[test]
fn a_simulator_refuses_a_start_inside_a_peg() {
    let chain = Chain::paper_rig()
        .with_obstacles(&[Peg::new(0.0, -0.1, 0.01)], ContactModel::default())
        .unwrap();
    let err = Simulator::new(
        chain,
        &State::straight(3, 0.0),
        0.1,
        &SolverOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::StartInObstacle {
                link: 2,
                peg: 1,
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "link 2 starts inside obstacle 1 (1.000e-2 m deep): move the peg or the start"
    );
}

/// A regression: the rig at 6.2957e-3 N m among the peg of the README's
/// `hfm reach --target 0,0.03 --obstacle -0.012,0.09,0.005` example. At
/// t = 0.878 s DOP853 tried a 3.9 ms step whose stages went deep into the
/// peg; its error estimate overflowed inside `sqrt(N (e5 + 0.01 e3))` to
/// err = 0, the step that blew up (1e289 rad/s) was accepted, and the run
/// ended in a step-size underflow. Now the explicit run ends where the
/// implicit one does.
#[test]
fn an_overflowing_error_estimate_rejects_the_step() {
    let peg = Peg {
        x: -0.012,
        y: 0.09,
        radius: 0.005,
    };
    let chain = Chain::paper_rig()
        .with_obstacles(&[peg], ContactModel::default())
        .unwrap();
    // The README's case (default tolerance) and `hfm paper --future-work`'s
    // (the same target, rtol = atol = 1e-6), where e5 ~ 4e307 overflowed
    // in `N (e5 + 0.01 e3)` alone.
    for (tau, tol) in [
        (6.295683799610106e-3, None),
        (6.293919198704781e-3, Some(1e-6)),
    ] {
        let end = |method: Method| {
            let mut opts = SolverOptions {
                method,
                ..SolverOptions::default()
            };
            if let Some(t) = tol {
                (opts.tol.rtol, opts.tol.atol) = (t, t);
            }
            let mut sim =
                Simulator::new(chain.clone(), &State::straight(3, 0.0), tau, &opts).unwrap();
            sim.advance_to(1.0).unwrap();
            kinematics::tcp(&chain, &sim.y()[..3])
        };
        let (a, b) = (end(Method::Dop853), end(Method::Sdirk4));
        assert!(
            (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-3,
            "{tau}: {a:?} vs {b:?}"
        );
    }
}
