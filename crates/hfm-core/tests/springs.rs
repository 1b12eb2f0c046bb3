//! A chain with torsional springs in its joints (`Chain::with_springs`,
//! `ChainParams::stiffness`): the route every command takes gives the spring
//! loads exactly, a link on a spring is the damped oscillator of the closed
//! form at every tolerance and method, the error of a stiff springy chain
//! follows the tolerance, and the layout rules and checks hold.

use hfm_core::dynamics::kinematics;
use hfm_core::dynamics::TorsionalSprings;
use hfm_core::{Chain, ChainParams, ChainSystem, Method, Simulator, SolverOptions, State};

fn params(n: usize, k: &[f64], q0: &[f64]) -> ChainParams {
    ChainParams {
        links: n,
        length: vec![0.18 / n as f64],
        mass: vec![0.039 / n as f64],
        damping: vec![1e-4],
        stiffness: k.to_vec(),
        rest_angle: q0.to_vec(),
        ..ChainParams::default()
    }
}

/// The chain's own springs are the [`TorsionalSprings`] load, bit for bit
/// (same states, same steps), and a chain with only zero stiffness is the
/// chain without springs.
#[test]
fn the_chains_springs_are_the_spring_load_exactly() {
    let (k, q0) = ([0.0, 2e-3, 1e-3], [0.0, 0.3, -0.2]);
    let springy = Chain::new(&params(3, &k, &q0)).unwrap();
    let plain = Chain::new(&params(3, &[], &[])).unwrap();
    let start = State::straight(3, 0.0);
    let opts = SolverOptions::default();
    let mut a = Simulator::new(springy, &start, 0.05, &opts).unwrap();
    let load = TorsionalSprings::new(3, &k, &q0).unwrap();
    let sys = ChainSystem::new(plain.clone(), 0.05).with_forces(load);
    let mut b = Simulator::with_chain(sys, &start, &opts).unwrap();
    a.advance_to(1.0).unwrap();
    b.advance_to(1.0).unwrap();
    assert_eq!(a.y(), b.y());
    assert_eq!(a.stats(), b.stats());

    let zeros = Chain::new(&params(3, &[0.0], &[0.5])).unwrap();
    assert!(zeros.springs().is_none());
    let mut c = Simulator::new(zeros, &start, 0.05, &opts).unwrap();
    let mut d = Simulator::new(plain, &start, 0.05, &opts).unwrap();
    c.advance_to(1.0).unwrap();
    d.advance_to(1.0).unwrap();
    assert_eq!(c.y(), d.y());
}

/// One link on a spring at the motor shaft under a constant torque from
/// rest: `I theta'' + b theta' + k theta = tau` with `I = m (c L)^2`, whose
/// solution is `tau / k (1 - e^{-z w t} (cos w_d t + z w / w_d sin w_d t))`.
/// Every method at rtol 1e-5..1e-11 stays within 100 x rtol of the angle
/// scale `tau / k` over 1 s (some 20 periods), and tighter is never worse.
#[test]
fn a_link_on_a_spring_is_the_damped_oscillator() {
    let (l, m, b, k, tau) = (0.06, 0.013, 1.5e-4, 0.05, 0.01);
    let chain = Chain::new(&ChainParams {
        links: 1,
        length: vec![l],
        mass: vec![m],
        damping: vec![b],
        stiffness: vec![k],
        ..ChainParams::default()
    })
    .unwrap();
    let inertia = m * (0.5 * l) * (0.5 * l);
    let w = (k / inertia).sqrt();
    let z = b / (2.0 * (k * inertia).sqrt());
    let wd = w * (1.0 - z * z).sqrt();
    let exact = |t: f64| {
        tau / k * (1.0 - (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin()))
    };
    let scale = tau / k;
    for method in [Method::Auto, Method::Dop853, Method::Sdirk4] {
        let mut last = f64::INFINITY;
        for tol in [1e-5, 1e-7, 1e-9, 1e-11] {
            let mut sim = Simulator::new(
                chain.clone(),
                &State::straight(1, 0.0),
                tau,
                &SolverOptions::with_tolerance(method, tol),
            )
            .unwrap();
            let mut err = 0.0f64;
            for i in 1..=50 {
                let t = i as f64 * 0.02;
                sim.advance_to(t).unwrap();
                err = err.max((sim.y()[0] - exact(t)).abs());
            }
            eprintln!(
                "{} rtol {tol:e}: {:.2e} of tau/k",
                method.name(),
                err / scale
            );
            assert!(
                err < 100.0 * tol * scale,
                "{} rtol {tol:e}: {err:e} rad",
                method.name()
            );
            assert!(
                err <= last.max(1e-13 * scale),
                "{} rtol {tol:e}: {err:e} after {last:e}",
                method.name()
            );
            last = err;
        }
    }
}

/// A stiff springy chain (10 links of a 0.18 m rope with 0.02 N m/rad in
/// every passive joint, joint periods down to a few ms) swung at 0.05 N m
/// for 0.5 s: the TCP error against a DOP853 run at rtol 1e-13 stays within
/// 1000 x rtol x the reach at rtol 1e-4..1e-10 for every method, and a
/// tighter tolerance is never worse.
#[test]
fn the_error_follows_the_tolerance_with_springs() {
    let chain = Chain::new(&params(10, &[0.02], &[])).unwrap();
    let start = State::straight(10, 0.0);
    let times = [0.1, 0.2, 0.3, 0.4, 0.5];
    let path = |method: Method, tol: f64| -> (Vec<[f64; 2]>, u64) {
        let mut sim = Simulator::new(
            chain.clone(),
            &start,
            0.05,
            &SolverOptions::with_tolerance(method, tol),
        )
        .unwrap();
        let p = times
            .iter()
            .map(|&t| {
                sim.advance_to(t).unwrap();
                kinematics::tcp(&chain, &sim.y()[..10])
            })
            .collect();
        (p, sim.stats().steps)
    };
    let (truth, _) = path(Method::Dop853, 1e-13);
    for method in [Method::Dop853, Method::Sdirk4, Method::Auto] {
        let mut last = f64::INFINITY;
        for tol in [1e-4, 1e-6, 1e-8, 1e-10] {
            let (p, steps) = path(method, tol);
            let err = p
                .iter()
                .zip(&truth)
                .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
                .fold(0.0, f64::max);
            eprintln!("{} rtol {tol:e}: {err:.2e} m, {steps} steps", method.name());
            assert!(
                err < 1000.0 * tol * chain.reach(),
                "{} rtol {tol:e}: {err:e} m",
                method.name()
            );
            assert!(
                err <= last.max(1e-12),
                "{} rtol {tol:e}: {err:e} m after {last:e}",
                method.name()
            );
            last = err;
        }
    }
}

/// The layout: one value is every passive joint (the motor shaft free), `N`
/// values every joint; for one link, one value is the motor shaft. Bad
/// sizes and values are refused naming the field.
#[test]
fn the_spring_layout_and_its_checks() {
    let c = Chain::new(&params(3, &[0.01], &[0.2])).unwrap();
    let s = c.springs().unwrap();
    assert_eq!(s.stiffness(), &[0.0, 0.01, 0.01]);
    assert_eq!(s.rest_angle(), &[0.0, 0.2, 0.2]);
    assert!(!c.is_symmetric(), "a rest angle breaks the mirror symmetry");
    let c = Chain::new(&params(3, &[0.01], &[])).unwrap();
    assert!(c.is_symmetric());
    let c = Chain::new(&params(3, &[0.03, 0.01, 0.02], &[])).unwrap();
    assert_eq!(c.springs().unwrap().stiffness(), &[0.03, 0.01, 0.02]);
    assert!(
        !c.is_symmetric(),
        "a spring at the motor shaft ties link 1 to the base"
    );
    let c = Chain::new(&params(1, &[0.01], &[])).unwrap();
    assert_eq!(c.springs().unwrap().stiffness(), &[0.01]);
    for (k, q0, needle) in [
        (vec![0.01, 0.02], vec![], "stiffness: 2 values"),
        (vec![-0.01], vec![], "stiffness[0] = -0.01"),
        (vec![f64::INFINITY], vec![], "stiffness[0] = inf"),
        (vec![0.01], vec![f64::NAN], "rest_angle[0] = NaN"),
        (vec![0.01], vec![0.0, 0.1], "rest_angle: 2 values"),
    ] {
        let e = Chain::new(&params(3, &k, &q0)).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
    }
}
