//! The integrated motion against physics: a closed-form solution, the power
//! balance, symmetry, similarity, convergence under refinement, and the stiff
//! rope limit checked across two independent methods.

use hfm_core::dynamics::kinematics::{dissipated_power, kinetic_energy, tcp};
use hfm_core::{
    run, Chain, ChainParams, EndReason, Error, Method, Scenario, Simulator, SolverOptions, State,
    Stop,
};

fn opts(method: Method, rtol: f64) -> SolverOptions {
    SolverOptions::with_tolerance(method, rtol)
}

fn rope(n: usize) -> Chain {
    Chain::new(&ChainParams {
        links: n,
        length: vec![0.18 / n as f64],
        mass: vec![0.039 / n as f64],
        damping: vec![2e-4],
        ..Default::default()
    })
    .unwrap()
}

/// TCP path sampled every `dt` up to `t_end`, from the dense output.
fn tcp_path(
    chain: &Chain,
    state: &State,
    tau: f64,
    o: &SolverOptions,
    t_end: f64,
    dt: f64,
) -> Vec<[f64; 2]> {
    let scenario = Scenario {
        chain: params_of(chain),
        theta0: state.theta.clone(),
        omega0: state.omega.clone(),
        torque: tau,
        stop: Stop::Duration { duration: t_end },
        sample_interval: dt,
        solver: *o,
        ..Scenario::default()
    };
    let mut out = Vec::new();
    run(&scenario, |c, s| out.push(s.tcp(c))).unwrap();
    out
}

fn params_of(chain: &Chain) -> ChainParams {
    ChainParams {
        links: chain.links(),
        length: chain.lengths().to_vec(),
        mass: chain.masses().to_vec(),
        damping: chain.damping().to_vec(),
        mass_at: chain.mass_at(),
        rod_inertia: chain.inertias().iter().any(|&j| j > 0.0),
        ..ChainParams::default()
    }
}

fn max_distance(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
        .fold(0.0, f64::max)
}

/// One link: `I alpha = tau - b omega`, `I = m (cL)^2 + J`, so
/// `theta(t) = (tau/b) (t - (I/b)(1 - exp(-b t / I)))`.
#[test]
fn single_link_matches_closed_form() {
    for (rod, c) in [(false, 0.5), (true, 0.5), (false, 1.0), (true, 0.3)] {
        let (l, m, b, tau) = (0.1, 0.02, 3e-4, 0.01);
        let chain = Chain::new(&ChainParams {
            links: 1,
            length: vec![l],
            mass: vec![m],
            damping: vec![b],
            mass_at: c,
            rod_inertia: rod,
            ..ChainParams::default()
        })
        .unwrap();
        let inertia = m * (c * l).powi(2) + if rod { m * l * l / 12.0 } else { 0.0 };
        for method in [Method::Dop853, Method::Sdirk4] {
            let o = opts(method, 1e-11);
            let mut sim = Simulator::new(chain.clone(), &State::straight(1, 0.0), tau, &o).unwrap();
            for k in 1..=10 {
                let t = 0.2 * k as f64;
                sim.advance_to(t).unwrap();
                let decay = (-b * t / inertia).exp();
                let theta = tau / b * (t - inertia / b * (1.0 - decay));
                let omega = tau / b * (1.0 - decay);
                let y = sim.y();
                assert!(
                    (y[0] - theta).abs() < 1e-8 * theta.abs().max(1.0),
                    "{method:?} t={t}: {} vs {theta}",
                    y[0]
                );
                assert!(
                    (y[1] - omega).abs() < 1e-8 * omega.abs().max(1.0),
                    "{method:?} t={t}: {} vs {omega}",
                    y[1]
                );
            }
        }
    }
}

/// `dE/dt = tau omega_1 - sum b_k dq_k^2` integrated along the path: the change
/// of kinetic energy equals the motor's work minus the dissipated energy.
/// Both integrals by 5-point Gauss-Legendre on quarters of every step, from
/// the dense output. Returns the imbalance relative to the work done.
fn power_balance_error(chain: &Chain, tau: f64, o: &SolverOptions, t_end: f64) -> f64 {
    const NODES: [f64; 5] = [
        -0.906_179_845_938_664,
        -0.538_469_310_105_683_1,
        0.0,
        0.538_469_310_105_683_1,
        0.906_179_845_938_664,
    ];
    const WEIGHTS: [f64; 5] = [
        0.236_926_885_056_189_1,
        0.478_628_670_499_366_5,
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
    ];
    let n = chain.links();
    let mut sim = Simulator::new(chain.clone(), &State::straight(n, 0.0), tau, o).unwrap();
    let e0 = kinetic_energy(chain, &sim.y()[..n], &sim.y()[n..]);
    let (mut work, mut loss, mut scale) = (0.0, 0.0, 0.0);
    while sim.t() < t_end {
        sim.step(t_end).unwrap();
        let (a, b) = (sim.t_prev(), sim.t());
        for q in 0..4 {
            let (c0, c1) = (
                a + (b - a) * q as f64 / 4.0,
                a + (b - a) * (q + 1) as f64 / 4.0,
            );
            let h = 0.5 * (c1 - c0);
            for (x, w) in NODES.iter().zip(WEIGHTS) {
                let y = sim.dense_state(c0 + h * (1.0 + x)).to_vec();
                let p_in = tau * y[n];
                work += w * h * p_in;
                loss += w * h * dissipated_power(chain, &y[n..]);
                scale += w * h * p_in.abs();
            }
        }
    }
    let e1 = kinetic_energy(chain, &sim.y()[..n], &sim.y()[n..]);
    ((e1 - e0) - (work - loss)).abs() / scale
}

#[test]
fn power_balance_holds_along_trajectories() {
    let rig = Chain::paper_rig();
    let e = power_balance_error(&rig, 0.05, &SolverOptions::default(), 1.0);
    eprintln!("power balance, paper rig 1 s: {e:.2e}");
    assert!(
        e < 1e-9,
        "paper rig, default tolerances: relative imbalance {e:e}"
    );
    let e = power_balance_error(&rig, -0.2, &SolverOptions::default(), 0.5);
    assert!(e < 1e-9, "paper rig at -0.2 N m: relative imbalance {e:e}");
    // The implicit method on a stiff chain.
    let e = power_balance_error(&rope(20), 0.05, &opts(Method::Sdirk4, 1e-10), 0.2);
    eprintln!("power balance, 20-link rope sdirk4: {e:.2e}");
    assert!(e < 1e-7, "20-link rope, sdirk4: relative imbalance {e:e}");
}

/// Mirroring the start and the torque mirrors the path: `x -> -x`.
#[test]
fn mirrored_input_gives_mirrored_path() {
    let chain = Chain::paper_rig();
    let start = State::from_lists(3, &[0.3, -0.2, 0.9], &[1.0, 0.0, -2.0]).unwrap();
    let o = SolverOptions::default();
    let a = tcp_path(&chain, &start, 0.07, &o, 0.6, 1e-3);
    let b = tcp_path(&chain, &start.mirrored(), -0.07, &o, 0.6, 1e-3);
    let mirrored: Vec<[f64; 2]> = b.iter().map(|p| [-p[0], p[1]]).collect();
    let d = max_distance(&a, &mirrored);
    assert!(d < 1e-9, "mirror symmetry broken by {d:e} m");
}

/// Equal links: the path depends on `tau* = tau m L^2 / b^2` and N only, with
/// time in units of `m L^2 / b` and lengths in units of `L` (MODEL.md).
#[test]
fn equal_dimensionless_torque_gives_similar_paths() {
    let make = |l: f64, m: f64, b: f64| {
        Chain::new(&ChainParams {
            links: 4,
            length: vec![l],
            mass: vec![m],
            damping: vec![b],
            ..Default::default()
        })
        .unwrap()
    };
    let a = make(0.06, 0.013, 1.5e-4);
    let b = make(0.25, 0.4, 2e-3);
    let tau_a = 0.05;
    let tau_star = a.dimensionless_torque(tau_a).unwrap();
    let tau_b = tau_star * 2e-3 * 2e-3 / (0.4 * 0.25 * 0.25);
    assert!((b.dimensionless_torque(tau_b).unwrap() - tau_star).abs() < 1e-12 * tau_star);
    let (ta, tb) = (0.013 * 0.06 * 0.06 / 1.5e-4, 0.4 * 0.25 * 0.25 / 2e-3);
    let o = opts(Method::Auto, 1e-10);
    let steps = 200;
    let pa = tcp_path(
        &a,
        &State::straight(4, 0.0),
        tau_a,
        &o,
        1.0 * ta,
        ta / steps as f64,
    );
    let pb = tcp_path(
        &b,
        &State::straight(4, 0.0),
        tau_b,
        &o,
        1.0 * tb,
        tb / steps as f64,
    );
    let sa: Vec<[f64; 2]> = pa.iter().map(|p| [p[0] / 0.06, p[1] / 0.06]).collect();
    let sb: Vec<[f64; 2]> = pb.iter().map(|p| [p[0] / 0.25, p[1] / 0.25]).collect();
    let d = max_distance(&sa, &sb);
    eprintln!("similarity: {d:.2e} link lengths");
    assert!(d < 1e-7, "scaled paths differ by {d:e} link lengths");
}

/// The default tolerances give a TCP error below 1e-8 m over 1 s of the
/// paper's rig, against a run 10^4 times tighter.
#[test]
fn default_tolerances_meet_1e8_m_over_one_second() {
    let chain = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    for tau in [0.02, 0.05, 0.09, -0.3] {
        let a = tcp_path(&chain, &start, tau, &SolverOptions::default(), 1.0, 1e-3);
        let b = tcp_path(&chain, &start, tau, &opts(Method::Dop853, 1e-13), 1.0, 1e-3);
        let d = max_distance(&a, &b);
        eprintln!("tau = {tau}: TCP error over 1 s {d:.2e} m");
        assert!(d < 1e-8, "tau = {tau}: TCP error {d:e} m");
    }
}

/// The error shrinks with the tolerance (convergence under refinement).
#[test]
fn error_converges_with_tolerance() {
    let chain = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let truth = tcp_path(
        &chain,
        &start,
        0.05,
        &opts(Method::Dop853, 1e-14),
        0.5,
        1e-3,
    );
    let mut last = f64::INFINITY;
    for rtol in [1e-5, 1e-7, 1e-9, 1e-11] {
        let d = max_distance(
            &tcp_path(&chain, &start, 0.05, &opts(Method::Dop853, rtol), 0.5, 1e-3),
            &truth,
        );
        assert!(
            d < last / 10.0,
            "rtol {rtol:e}: error {d:e} did not fall 10x from {last:e}"
        );
        last = d;
    }
}

/// A 10-link rope is stiff: the explicit and the implicit methods, entirely
/// different algorithms, agree, and the automatic choice switches to ESDIRK5.
#[test]
fn stiff_rope_explicit_and_implicit_agree() {
    let chain = rope(10);
    let start = State::straight(10, 0.0);
    let explicit = tcp_path(
        &chain,
        &start,
        0.05,
        &opts(Method::Dop853, 1e-11),
        0.3,
        1e-3,
    );
    for method in [Method::Sdirk4, Method::Esdirk5] {
        let implicit = tcp_path(&chain, &start, 0.05, &opts(method, 1e-10), 0.3, 1e-3);
        let d = max_distance(&explicit, &implicit);
        let name = method.name();
        eprintln!("N = 10: dop853 vs {name} {d:.2e} m");
        assert!(d < 1e-7, "dop853 and {name} differ by {d:e} m");
    }
    let auto = Scenario {
        chain: params_of(&chain),
        stop: Stop::Duration { duration: 0.3 },
        ..Default::default()
    };
    let summary = run(&auto, |_, _| {}).unwrap();
    assert_eq!(summary.method, "esdirk5");
    assert!(summary.switched_at.is_some());
}

/// The rope limit at the accuracy the benchmarks use: TCP error <= 1e-5 m
/// against runs 100 times tighter.
#[test]
fn rope_limit_meets_1e5_m() {
    for (n, rtol) in [(30usize, 1e-8), (100, 1e-7)] {
        let chain = rope(n);
        let start = State::straight(n, 0.0);
        let fast = tcp_path(&chain, &start, 0.05, &opts(Method::Auto, rtol), 0.3, 1e-3);
        let fine = tcp_path(
            &chain,
            &start,
            0.05,
            &opts(Method::Sdirk4, rtol / 100.0),
            0.3,
            1e-3,
        );
        let d = max_distance(&fast, &fine);
        eprintln!("rope N = {n}, rtol {rtol:e}: TCP error {d:.2e} m");
        assert!(d < 1e-5, "N = {n}: TCP error {d:e} m");
    }
}

/// The paper's literal b = 11 N m s/rad runs (slowly turning chain): after
/// the fast transient the chain turns rigidly at omega = tau / b.
#[test]
fn literal_paper_damping_runs_and_turns_at_tau_over_b() {
    let scenario = Scenario {
        chain: ChainParams {
            damping: vec![11.0],
            ..Default::default()
        },
        stop: Stop::Duration { duration: 20.0 },
        sample_interval: 1.0,
        ..Default::default()
    };
    let mut last = Vec::new();
    let summary = run(&scenario, |_, s| last = s.y.to_vec()).unwrap();
    eprintln!("b = 11, 20 s: {:?}", summary.stats);
    assert!(summary.stats.steps < 10_000, "{:?}", summary.stats);
    for k in 0..3 {
        let w = last[3 + k];
        assert!((w - 0.05 / 11.0).abs() < 1e-9, "omega_{k} = {w}");
    }
}

/// An explicit method forced on a stiff chain stops at the step budget with
/// advice, instead of crawling.
#[test]
fn forced_explicit_on_stiff_chain_hits_the_budget() {
    let chain = rope(30);
    let o = SolverOptions {
        max_steps: 20_000,
        ..opts(Method::Dop853, 1e-8)
    };
    let mut sim = Simulator::new(chain, &State::straight(30, 0.0), 0.05, &o).unwrap();
    match sim.advance_to(0.3) {
        Err(Error::StepBudget { advice, .. }) => assert!(advice.contains("stiff")),
        other => panic!("expected the step budget, got {other:?}"),
    }
}

/// `advance_to` lands exactly on tick times and a torque change takes effect
/// at the tick; a piecewise run equals a one-piece run when the torque stays.
#[test]
fn advance_to_lands_on_ticks() {
    let chain = Chain::paper_rig();
    let o = SolverOptions::default();
    let mut sim = Simulator::new(chain.clone(), &State::straight(3, 0.0), 0.05, &o).unwrap();
    for k in 1..=250 {
        let t = k as f64 / 250.0;
        sim.advance_to(t).unwrap();
        assert_eq!(sim.t(), t);
        sim.set_torque(0.05).unwrap();
    }
    let one = tcp_path(&chain, &State::straight(3, 0.0), 0.05, &o, 1.0, 1.0);
    let p = tcp(&chain, &sim.y()[..3]);
    assert!((p[0] - one[1][0]).hypot(p[1] - one[1][1]) < 1e-9);
    // A torque step at a tick changes the motion from that tick on only.
    let mut a = Simulator::new(chain.clone(), &State::straight(3, 0.0), 0.05, &o).unwrap();
    a.advance_to(0.1).unwrap();
    let before = a.y().to_vec();
    a.set_torque(-0.05).unwrap();
    assert_eq!(a.y(), &before[..]);
    a.advance_to(0.2).unwrap();
    assert!(a.y()[3] < before[3], "the negative torque must slow link 1");
    assert!(a.advance_to(0.1).is_err());
}

/// The first cycle ends where the polar angle has swept 2 pi, found on the
/// dense output.
#[test]
fn first_cycle_ends_at_two_pi() {
    for tau in [0.05, -0.09] {
        let scenario = Scenario {
            torque: tau,
            stop: Stop::FirstCycle { max_duration: 5.0 },
            ..Default::default()
        };
        let mut phis = Vec::new();
        let s = run(&scenario, |_, s| phis.push(s.phi)).unwrap();
        assert_eq!(s.end_reason, EndReason::FirstCycle);
        assert!(
            (s.phi_end.abs() - std::f64::consts::TAU).abs() < 1e-9,
            "{}",
            s.phi_end
        );
        assert!((phis.last().unwrap().abs() - std::f64::consts::TAU).abs() < 1e-9);
        // The TCP first moves backwards (MODEL.md): phi dips against the torque.
        let dip = phis.iter().map(|p| p * tau.signum()).fold(0.0, f64::min);
        assert!(dip < 0.0, "no backward dip: {dip}");
    }
}
