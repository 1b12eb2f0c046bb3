//! The implicit methods' error estimates are honest (issue 12; SDIRK4 and
//! ESDIRK5; a spinning rig, a rope, a springy chain, a contact): on the
//! steps their controller takes, the estimate is not smaller than the actual local error
//! (from the step's start, against a run at rtol 1e-13), in the controller's
//! own weighted norm.

use hfm_core::integrate::{Dirk, Stepper};
use hfm_core::{
    Chain, ChainParams, ChainSystem, Method, Simulator, SolverOptions, State, Tolerances,
};

fn tight(method: Method) -> SolverOptions {
    SolverOptions {
        method,
        tol: Tolerances {
            rtol: 1e-13,
            atol: 1e-13,
            ..Default::default()
        },
        max_steps: 20_000_000,
        ..Default::default()
    }
}

/// The weighted RMS norm of the integrators (angles relative to 1 rad).
fn wnorm(e: &[f64], y0: &[f64], y1: &[f64], tol: f64) -> f64 {
    let n = e.len() / 2;
    let s: f64 = (0..e.len())
        .map(|i| {
            let mag = if i < n {
                1.0
            } else {
                y0[i].abs().max(y1[i].abs())
            };
            (e[i] / (tol + tol * mag)).powi(2)
        })
        .sum();
    (s / e.len() as f64).sqrt()
}

/// A constructor of an implicit integrator.
type NewDirk = fn(usize, Tolerances) -> Dirk;

/// The implicit methods checked, by name and constructor.
const METHODS: [(&str, NewDirk); 2] = [("sdirk4", Dirk::sdirk4), ("esdirk5", Dirk::esdirk5)];

/// Ratios actual / estimated local error of the method `dirk` over `steps`
/// steps from the state at `t_start` of a run under `tau`.
#[allow(clippy::too_many_arguments)]
fn ratios(
    dirk: NewDirk,
    chain: &Chain,
    tau: f64,
    t_start: f64,
    tol: f64,
    steps: usize,
    stiff: bool,
) -> Vec<f64> {
    let n = chain.links();
    let reference = if stiff {
        Method::Sdirk4
    } else {
        Method::Dop853
    };
    let mut sim = Simulator::new(
        chain.clone(),
        &State::straight(n, 0.0),
        tau,
        &tight(reference),
    )
    .unwrap();
    sim.advance_to(t_start).unwrap();
    let mut sys = ChainSystem::new(chain.clone(), tau);
    let tols = Tolerances {
        rtol: tol,
        atol: tol,
        ..Default::default()
    };
    let mut s = dirk(n, tols);
    s.restart(&mut sys, t_start, sim.y());
    let mut out = Vec::new();
    for _ in 0..steps {
        let (t0, y0) = (
            Stepper::<ChainSystem>::t(&s),
            Stepper::<ChainSystem>::y(&s).to_vec(),
        );
        s.step(&mut sys, t0 + 1.0).unwrap();
        let t1 = Stepper::<ChainSystem>::t(&s);
        let y1 = Stepper::<ChainSystem>::y(&s).to_vec();
        // From the step's start as it is (in contact, the compliant contact
        // penetrates a little: `Simulator::new` would refuse that start).
        let exact_sys = ChainSystem::new(chain.clone(), tau);
        let mut exact = Simulator::with_system(exact_sys, &y0, &tight(reference)).unwrap();
        exact.advance_to(t1 - t0).unwrap();
        let actual: Vec<f64> = y1.iter().zip(exact.y()).map(|(a, b)| a - b).collect();
        let est = wnorm(s.error_estimate(), &y0, &y1, tol);
        out.push(wnorm(&actual, &y0, &y1, tol) / est);
    }
    out
}

fn check(name: &str, r: &[f64]) {
    let worst = r.iter().cloned().fold(0.0, f64::max);
    let median = {
        let mut v = r.to_vec();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!("{name}: actual / estimated local error: median {median:.3}, worst {worst:.3}");
    assert!(
        worst <= 1.0,
        "{name}: the estimate claims less than the actual error ({worst:.3}x)"
    );
}

#[test]
fn estimate_bounds_the_local_error_on_the_spinning_rig() {
    let rig = Chain::paper_rig();
    for (name, dirk) in METHODS {
        for tol in [1e-4, 1e-6, 1e-8] {
            check(
                &format!("{name}, rig 0.2 N m at 0.5 s, rtol {tol:e}"),
                &ratios(dirk, &rig, 0.2, 0.5, tol, 40, false),
            );
        }
    }
}

#[test]
fn estimate_bounds_the_local_error_on_a_rope() {
    let rope = Chain::new(&ChainParams {
        links: 30,
        length: vec![0.006],
        mass: vec![0.0013],
        damping: vec![2e-4],
        ..Default::default()
    })
    .unwrap();
    for (name, dirk) in METHODS {
        for tol in [1e-4, 1e-6, 1e-8] {
            check(
                &format!("{name}, rope N = 30 at 0.1 s, rtol {tol:e}"),
                &ratios(dirk, &rope, 0.05, 0.1, tol, 40, true),
            );
        }
    }
}

/// Joint springs (issue 17): the 10-link chain with 0.02 N m/rad springs,
/// stiff through its joint damping, where `auto` runs the implicit method.
#[test]
fn estimate_bounds_the_local_error_on_a_springy_chain() {
    let chain = Chain::new(&ChainParams {
        links: 10,
        length: vec![0.018],
        mass: vec![0.0039],
        damping: vec![2e-4],
        ..Default::default()
    })
    .unwrap()
    .with_springs(&[0.02], &[])
    .unwrap();
    for (name, dirk) in METHODS {
        for tol in [1e-4, 1e-6, 1e-8] {
            check(
                &format!("{name}, springy 10-link chain at 0.2 s, rtol {tol:e}"),
                &ratios(dirk, &chain, 0.05, 0.2, tol, 40, true),
            );
        }
    }
}

/// Contact (issue 16): the rig against a peg (the `rig_peg` benchmark's
/// scene) from 0.3 s, where one link touches it (5.6 N) for about 20 ms, lets
/// go and touches again.
#[test]
fn estimate_bounds_the_local_error_in_contact() {
    let chain = Chain::paper_rig()
        .with_obstacles(
            &[hfm_core::contact::Peg::new(0.06, -0.06, 0.01)],
            hfm_core::contact::ContactModel::default(),
        )
        .unwrap();
    for (name, dirk) in METHODS {
        for tol in [1e-4, 1e-6, 1e-8] {
            check(
                &format!("{name}, rig around a peg at 0.3 s, rtol {tol:e}"),
                &ratios(dirk, &chain, 0.05, 0.3, tol, 40, true),
            );
        }
    }
}
