//! Extensible links (issue 17, `hfm_core::extensible`): the O(N) recursion
//! against the dense oracle (free, with joint springs, with the implicit
//! stage's damping), a link stretching on its spring is the damped
//! oscillator of the closed form, the energy balance closes with the axial
//! springs and dampers, stiffer springs approach the rigid chain, and the
//! error follows the tolerance for every method.

#[path = "common/oscillator.rs"]
mod oscillator;

use hfm_core::extensible::{dense, Axial, ExtensibleChain, ExtensibleSystem};
use hfm_core::integrate::{Mechanical, OdeSystem};
use hfm_core::{Chain, ChainParams, Method, Simulator, SolverOptions, State, Tolerances};
use oscillator::Oscillator;

/// A deterministic generator in [0, 1) (no dependency for tests).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

fn uneven(n: usize, rng: &mut Lcg, springs: bool) -> ExtensibleChain {
    let params = ChainParams {
        links: n,
        length: (0..n).map(|_| rng.range(0.02, 0.08)).collect(),
        mass: (0..n).map(|_| rng.range(0.005, 0.03)).collect(),
        damping: (0..n).map(|_| rng.range(0.0, 2e-4)).collect(),
        mass_at: 0.4,
        rod_inertia: true,
        ..ChainParams::default()
    };
    let mut chain = Chain::new(&params).unwrap();
    chain = chain
        .with_damping_rate(&(0..n).map(|_| rng.range(0.0, 1e-5)).collect::<Vec<_>>())
        .unwrap();
    if springs {
        let k: Vec<f64> = (0..n).map(|_| rng.range(0.0, 0.05)).collect();
        let q0: Vec<f64> = (0..n).map(|_| rng.range(-0.5, 0.5)).collect();
        chain = chain.with_springs(&k, &q0).unwrap();
    }
    let ka: Vec<f64> = (0..n).map(|_| rng.range(50.0, 5000.0)).collect();
    let ca: Vec<f64> = (0..n).map(|_| rng.range(0.0, 0.5)).collect();
    ExtensibleChain::new(chain, Axial::new(n, &ka, &ca).unwrap()).unwrap()
}

fn random_state(n: usize, rng: &mut Lcg) -> Vec<f64> {
    let mut y = Vec::with_capacity(4 * n);
    y.extend((0..n).map(|_| rng.range(-4.0, 4.0)));
    y.extend((0..n).map(|_| rng.range(-0.01, 0.03)));
    y.extend((0..n).map(|_| rng.range(-30.0, 30.0)));
    y.extend((0..n).map(|_| rng.range(-0.5, 0.5)));
    y
}

fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

/// The recursion equals the dense oracle (Jacobians and Cholesky) at random
/// states of uneven chains, N = 1..20, with and without joint springs.
#[test]
fn the_recursion_equals_the_dense_oracle() {
    let mut rng = Lcg(7);
    let mut worst = 0.0f64;
    for n in [1, 2, 3, 5, 8, 20] {
        for springs in [false, true] {
            for _ in 0..5 {
                let ext = uneven(n, &mut rng, springs);
                let y = random_state(n, &mut rng);
                let tau = rng.range(-0.3, 0.3);
                let mut sys = ExtensibleSystem::new(ext.clone(), tau);
                let mut acc = vec![0.0; 2 * n];
                sys.accel_into(&y, &mut acc);
                let oracle = dense::accel(&ext, &y, tau);
                worst = worst.max(relative_error(&acc, &oracle));
            }
        }
    }
    eprintln!("recursion vs dense oracle: {worst:e} relative");
    assert!(worst < 1e-10, "largest relative difference {worst:e}");
}

/// The implicit stage's solves: `(M + hg B)^-1 B v` and the stage map with
/// the damping at `v_star` equal the dense solves of the same matrices.
#[test]
fn the_damped_solves_equal_the_dense_ones() {
    let mut rng = Lcg(11);
    for n in [1, 3, 6] {
        let ext = uneven(n, &mut rng, true);
        let y = random_state(n, &mut rng);
        let (q, v) = y.split_at(2 * n);
        let hg = rng.range(1e-4, 1e-2);
        let dim = 2 * n;
        // B in (theta, s): T^T diag(b) T on the angles (dq = T omega), diag(c_a).
        let c = ext.chain();
        let mut b = vec![0.0; dim * dim];
        for k in 0..n {
            let bk = c.damping()[k];
            b[k * dim + k] += bk;
            if k > 0 {
                b[(k - 1) * dim + k - 1] += bk;
                b[k * dim + k - 1] -= bk;
                b[(k - 1) * dim + k] -= bk;
            }
            b[(n + k) * dim + n + k] = ext.axial().damping()[k];
        }
        let mut m = dense::mass_matrix(&ext, q);
        for (m, b) in m.iter_mut().zip(&b) {
            *m += hg * b;
        }
        let l = hfm_core::linalg::cholesky(&m, dim).unwrap();
        let mut rhs: Vec<f64> = (0..dim)
            .map(|r| (0..dim).map(|s| b[r * dim + s] * v[s]).sum())
            .collect();
        hfm_core::linalg::cholesky_solve(&l, dim, &mut rhs);
        let mut sys = ExtensibleSystem::new(ext.clone(), 0.1);
        let mut out = vec![0.0; dim];
        sys.damped_solve(q, v, hg, &mut out);
        let e = relative_error(&out, &rhs);
        assert!(e < 1e-10, "N = {n}: damped solve differs by {e:e}");
        // The stage map at v_stage = v_star + hg a is the acceleration there:
        // take a = Phi(v_star) and check the fixed point of one evaluation
        // against the dense acceleration at (q, v_star + hg a) with the
        // linear damping at v_star + hg a, i.e. (M + hg B) a = F - B v_star.
        let mut a = vec![0.0; dim];
        let v_star = v.to_vec();
        for _ in 0..200 {
            let v_stage: Vec<f64> = v_star.iter().zip(&a).map(|(v, a)| v + hg * a).collect();
            let mut next = vec![0.0; dim];
            sys.stage_accel(0.0, q, &v_stage, &v_star, hg, &mut next);
            a = next;
        }
        let v_stage: Vec<f64> = v_star.iter().zip(&a).map(|(v, a)| v + hg * a).collect();
        let mut y_stage = q.to_vec();
        y_stage.extend(&v_stage);
        let oracle = dense::accel(&ext, &y_stage, 0.1);
        let e = relative_error(&a, &oracle);
        assert!(
            e < 1e-9,
            "N = {n}: stage map's fixed point differs by {e:e}"
        );
    }
}

fn one_link(ka: f64, ca: f64) -> ExtensibleChain {
    let chain = Chain::new(&ChainParams {
        links: 1,
        length: vec![0.1],
        mass: vec![0.02],
        damping: vec![1e-4],
        ..ChainParams::default()
    })
    .unwrap();
    ExtensibleChain::new(chain, Axial::new(1, &[ka], &[ca]).unwrap()).unwrap()
}

fn opts(method: Method, tol: f64) -> SolverOptions {
    SolverOptions {
        method,
        tol: Tolerances {
            rtol: tol,
            atol: tol,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// A link at rest, stretched and let go without torque, oscillates along
/// itself as `m s'' + c_a s' + k_a s = 0` and never turns, at every
/// tolerance and method within 100 x rtol of the stretch.
#[test]
fn a_stretched_link_is_the_damped_oscillator() {
    let (ka, ca, m): (f64, f64, f64) = (200.0, 0.05, 0.02);
    let exact = Oscillator {
        w0: (ka / m).sqrt(),
        c: ca / m,
    };
    let s0 = 0.01;
    for method in [Method::Dop853, Method::Sdirk4, Method::Auto] {
        let mut last = f64::INFINITY;
        for tol in [1e-5, 1e-7, 1e-9, 1e-11] {
            let ext = one_link(ka, ca);
            let mut y0 = ext.straight(0.3);
            y0[1] = s0;
            let mut sim = ExtensibleSystem::simulator(ext, &y0, 0.0, &opts(method, tol)).unwrap();
            let mut worst = 0.0f64;
            for k in 1..=50 {
                let t = 0.01 * k as f64;
                sim.advance_to(t).unwrap();
                let [s, v] = exact.exact([s0, 0.0], t);
                let y = sim.y();
                worst = worst.max((y[1] - s).abs()).max((y[3] - v).abs() * 0.01);
                // Nothing turns it (rounding of the recursion aside).
                assert!(
                    (y[0] - 0.3).abs() < 1e-12 && y[2].abs() < 1e-12,
                    "turned: {y:?}"
                );
            }
            eprintln!("{method:?} {tol:e}: oscillator error {worst:e}");
            assert!(
                worst <= 100.0 * tol * s0 + 1e-14,
                "{method:?} at {tol:e}: error {worst:e}"
            );
            assert!(worst <= 2.0 * last, "{method:?}: tighter {tol:e} worse");
            last = worst;
        }
    }
}

/// The energy balance: `E(t) - E(0) = int (tau omega_1 - dissipation) dt` to
/// 1e-9 of the work done, with joint and axial damping, joint springs and
/// axial springs, on the explicit and the implicit method.
#[test]
fn the_energy_balance_closes() {
    let mut rng = Lcg(3);
    let ext = uneven(4, &mut rng, true);
    let tau = 0.04;
    for method in [Method::Dop853, Method::Sdirk4] {
        let y0 = ext.straight(0.0);
        let mut sim =
            ExtensibleSystem::simulator(ext.clone(), &y0, tau, &opts(method, 1e-12)).unwrap();
        let (dt, steps) = (2.5e-5, 8000);
        let mut power = vec![ext.power(&y0, tau)];
        let mut work_in = 0.0f64;
        for k in 1..=steps {
            sim.advance_to(k as f64 * dt).unwrap();
            power.push(ext.power(sim.y(), tau));
            work_in += (tau * sim.y()[8]).abs() * dt;
        }
        // Simpson's rule on the even number of intervals.
        let mut integral = power[0] + power[steps];
        for (k, p) in power.iter().enumerate().take(steps).skip(1) {
            integral += if k % 2 == 1 { 4.0 } else { 2.0 } * p;
        }
        integral *= dt / 3.0;
        let gained = ext.energy(sim.y()) - ext.energy(&y0);
        let e = (gained - integral).abs() / work_in;
        eprintln!("{method:?}: energy balance {e:e} of the work");
        assert!(e < 1e-9, "{method:?}: balance off by {e:e} of the work");
    }
}

/// As the axial springs stiffen, the TCP path approaches the rigid chain's
/// like `1 / k_a` (the static stretch under the centrifugal load).
#[test]
fn stiff_springs_approach_the_rigid_chain() {
    let rig = Chain::paper_rig();
    let mut rigid = Simulator::new(
        rig.clone(),
        &State::straight(3, 0.0),
        0.05,
        &opts(Method::Auto, 1e-11),
    )
    .unwrap();
    let mut reference = vec![];
    for k in 1..=30 {
        rigid.advance_to(0.01 * k as f64).unwrap();
        reference.push(hfm_core::dynamics::kinematics::tcp(&rig, rigid.y()));
    }
    let mut gaps = vec![];
    for ka in [1e4, 1e5, 1e6] {
        let ext = ExtensibleChain::new(rig.clone(), Axial::new(3, &[ka], &[0.5]).unwrap()).unwrap();
        let mut sim = ExtensibleSystem::simulator(
            ext.clone(),
            &ext.straight(0.0),
            0.05,
            &opts(Method::Auto, 1e-11),
        )
        .unwrap();
        let mut gap = 0.0f64;
        for (k, r) in reference.iter().enumerate() {
            sim.advance_to(0.01 * (k + 1) as f64).unwrap();
            let p = ext.tcp(&sim.y()[..6]);
            gap = gap.max(((p[0] - r[0]).powi(2) + (p[1] - r[1]).powi(2)).sqrt());
        }
        gaps.push(gap);
    }
    eprintln!("TCP gap to the rigid chain at k_a = 1e4, 1e5, 1e6 N/m: {gaps:?}");
    for w in gaps.windows(2) {
        let ratio = w[0] / w[1];
        assert!((5.0..20.0).contains(&ratio), "gaps {gaps:?}");
    }
    assert!(gaps[2] < 1e-4, "gaps {gaps:?}");
}

/// The TCP's error over 0.5 s follows the tolerance for every method on a
/// spinning extensible rig and an uneven 5-link chain: within 1000 x rtol x
/// the reach, tighter never worse, against a run at rtol 1e-12.
#[test]
fn the_error_follows_the_tolerance() {
    let mut rng = Lcg(5);
    let rig = ExtensibleChain::new(
        Chain::paper_rig(),
        Axial::new(3, &[300.0], &[0.05]).unwrap(),
    )
    .unwrap();
    for (ext, tau) in [(rig, 0.2), (uneven(5, &mut rng, false), 0.1)] {
        let n = ext.links();
        let path = |o: &SolverOptions| -> Vec<[f64; 2]> {
            let mut sim =
                ExtensibleSystem::simulator(ext.clone(), &ext.straight(0.0), tau, o).unwrap();
            (1..=50)
                .map(|k| {
                    sim.advance_to(0.01 * k as f64).unwrap();
                    ext.tcp(&sim.y()[..2 * n])
                })
                .collect()
        };
        let reference = path(&opts(Method::Dop853, 1e-12));
        let reach = ext.chain().reach();
        for method in [Method::Dop853, Method::Sdirk4, Method::Auto] {
            let mut last = f64::INFINITY;
            for tol in [1e-4, 1e-6, 1e-8, 1e-10] {
                let p = path(&opts(method, tol));
                let err = p
                    .iter()
                    .zip(&reference)
                    .map(|(a, b)| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt())
                    .fold(0.0, f64::max);
                eprintln!("N = {n} {method:?} rtol {tol:e}: TCP error {err:.2e} m");
                assert!(
                    err <= 1000.0 * tol * reach,
                    "N = {n} {method:?} {tol:e}: {err:e}"
                );
                assert!(
                    err <= last.max(1e-12),
                    "N = {n} {method:?}: {tol:e} worse ({err:e} > {last:e})"
                );
                last = err;
            }
        }
    }
}

/// Bad axial parameters name the field and the value; pegs are refused.
#[test]
fn bad_axial_parameters_are_named() {
    let e = Axial::new(3, &[100.0, -1.0, 100.0], &[]).unwrap_err();
    assert!(e.to_string().contains("axial_stiffness[1] = -1"), "{e}");
    let e = Axial::new(3, &[100.0], &[f64::NAN]).unwrap_err();
    assert!(e.to_string().contains("axial_damping[0]"), "{e}");
    let e = Axial::new(3, &[100.0, 1.0], &[]).unwrap_err();
    assert!(e.to_string().contains("axial_stiffness: 2 values"), "{e}");
    let among = Chain::paper_rig()
        .with_obstacles(
            &[hfm_core::contact::Peg::new(0.1, 0.0, 0.01)],
            hfm_core::contact::ContactModel::default(),
        )
        .unwrap();
    assert!(ExtensibleChain::new(among, Axial::new(3, &[100.0], &[]).unwrap()).is_err());
    let ext = one_link(100.0, 0.0);
    let sys = ExtensibleSystem::new(ext.clone(), 0.0);
    assert_eq!(sys.dim(), 4);
    assert!(ExtensibleSystem::simulator(ext, &[0.0; 3], 0.0, &SolverOptions::default()).is_err());
}

/// The O(N) kinetic energy equals `1/2 v^T M v` of the dense mass matrix.
#[test]
fn the_kinetic_energy_is_that_of_the_mass_matrix() {
    let mut rng = Lcg(13);
    for n in [1, 4, 12] {
        let ext = uneven(n, &mut rng, false);
        let y = random_state(n, &mut rng);
        let (q, v) = y.split_at(2 * n);
        let m = dense::mass_matrix(&ext, q);
        let quad: f64 = (0..2 * n)
            .map(|a| {
                (0..2 * n)
                    .map(|b| v[a] * m[a * 2 * n + b] * v[b])
                    .sum::<f64>()
            })
            .sum();
        let t = ext.kinetic_energy(&y);
        assert!(
            (t - 0.5 * quad).abs() <= 1e-12 * t,
            "N = {n}: {t} vs {}",
            0.5 * quad
        );
        assert!((t - dense::kinetic_energy(&ext, &y)).abs() <= 1e-12 * t);
    }
}

/// A scenario with an axial stiffness runs through `extensible::run`: to the
/// end of the first cycle, whose time approaches the rigid chain's as the
/// springs stiffen; the rigid route refuses it, naming the field.
#[test]
fn a_scenario_with_extensible_links_runs_to_its_first_cycle() {
    use hfm_core::{Scenario, Stop};
    let rigid = Scenario {
        torque: 0.05,
        stop: Stop::FirstCycle { max_duration: 5.0 },
        ..Scenario::default()
    };
    let rigid_end = hfm_core::run(&rigid, |_, _| {}).unwrap().end_time;
    let mut last = f64::INFINITY;
    for ka in [1e3, 1e4, 1e5] {
        let mut s = rigid.clone();
        s.chain.axial_stiffness = vec![ka];
        s.chain.axial_damping = vec![0.2];
        let e = hfm_core::run(&s, |_, _| {}).unwrap_err();
        assert!(e.to_string().contains("axial_stiffness = "), "{e}");
        let mut rows = 0;
        let mut tcp_last = [0.0; 2];
        let summary = hfm_core::extensible::run(&s, |ext, sample| {
            rows += 1;
            tcp_last = sample.tcp(ext);
        })
        .unwrap();
        assert_eq!(summary.end_reason, hfm_core::EndReason::FirstCycle);
        assert_eq!(summary.samples, rows);
        assert_eq!(summary.tcp_end, tcp_last);
        assert!((summary.phi_end - std::f64::consts::TAU).abs() < 1e-9);
        let gap = (summary.end_time - rigid_end).abs();
        eprintln!(
            "k_a = {ka:e} N/m: first cycle {:.6} s (rigid {rigid_end:.6} s)",
            summary.end_time
        );
        assert!(gap < 0.5 * last, "k_a = {ka}: gap {gap} after {last}");
        last = gap;
    }
    assert!(last < 1e-3, "first cycle {last} s from the rigid chain's");
}

/// The coverage of extensible links (`Chain::with_axial`): stiff springs
/// give the rigid chain's coverage and disk; soft ones reach past the rigid
/// reach, and the ideal disk is then the farthest traced TCP (MODEL.md).
#[test]
fn the_coverage_of_extensible_links() {
    use hfm_core::analysis::coverage_spec::{run_coverage, CoverageSpec};
    let spec = CoverageSpec {
        start_sets_deg: vec![vec![0.0], vec![0.0, 180.0]],
        grid: 80,
        ..CoverageSpec::default()
    };
    let solver = opts(Method::Auto, 1e-6);
    let rig = Chain::paper_rig();
    let rigid = run_coverage(&rig, None, &solver, &spec).unwrap();
    let stiff = rig.with_axial(&[1e6], &[0.05]).unwrap();
    let stiff = run_coverage(&stiff, None, &solver, &spec).unwrap();
    assert!(
        (stiff.disk_radius / rig.reach() - 1.0).abs() < 2e-3,
        "{}",
        stiff.disk_radius
    );
    for (a, b) in rigid.sets.iter().zip(&stiff.sets) {
        assert!(
            (a.coverage - b.coverage).abs() < 0.01,
            "{} vs {}",
            a.coverage,
            b.coverage
        );
        assert!(a.rigid_disk_coverage.is_none());
        let within = b.rigid_disk_coverage.unwrap();
        assert!(
            (a.coverage - within).abs() < 0.01,
            "{} vs {within}",
            a.coverage
        );
    }
    let soft = rig.with_axial(&[300.0], &[0.05]).unwrap();
    let soft = run_coverage(&soft, None, &solver, &spec).unwrap();
    eprintln!(
        "k_a 300 N/m: disk {:.4} m, coverage {:?}",
        soft.disk_radius,
        soft.sets
            .iter()
            .map(|s| (s.coverage, s.rigid_disk_coverage))
            .collect::<Vec<_>>()
    );
    assert!(soft.disk_radius > 1.3 * rig.reach(), "{}", soft.disk_radius);
    // Cells beyond the rigid reach are covered.
    let r = &soft.raster;
    let beyond = (0..r.size * r.size).filter(|&k| r.cells[k]).any(|k| {
        let p = r.center(k % r.size, k / r.size);
        p[0].hypot(p[1]) > 1.2 * rig.reach()
    });
    assert!(beyond, "nothing covered past the rigid reach");
    // The rigid simulator refuses the extensible chain rather than ignore it.
    let soft_chain = rig.with_axial(&[300.0], &[]).unwrap();
    assert!(Simulator::new(soft_chain, &State::straight(3, 0.0), 0.05, &solver).is_err());
}

/// Classical RK4 on the dense oracle ([`dense::accel`]): the state of the
/// extensible chain at `t_end` from `y0` under `tau`, independent of the
/// project's integrators and recursion.
fn oracle_state(ext: &ExtensibleChain, y0: &[f64], tau: f64, t_end: f64, steps: usize) -> Vec<f64> {
    let m = y0.len() / 2;
    let f = |y: &[f64]| -> Vec<f64> {
        let mut d = y[m..].to_vec();
        d.extend(dense::accel(ext, y, tau));
        d
    };
    let h = t_end / steps as f64;
    let mut y = y0.to_vec();
    let at = |y: &[f64], k: &[f64], c: f64| -> Vec<f64> {
        y.iter().zip(k).map(|(a, b)| a + c * b).collect()
    };
    for _ in 0..steps {
        let k1 = f(&y);
        let k2 = f(&at(&y, &k1, h / 2.0));
        let k3 = f(&at(&y, &k2, h / 2.0));
        let k4 = f(&at(&y, &k3, h));
        for i in 0..y.len() {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    y
}

/// The reach solver on extensible links: a target past the rigid reach
/// (0.18 m) is found, and at every solution's time the dense oracle, run
/// by classical RK4, puts the TCP on the target; the same target is
/// outside the rigid chain's ideal disk and unreachable for it.
#[test]
fn the_reach_solver_finds_targets_past_the_rigid_reach() {
    use hfm_core::analysis::path::{trace, TraceOptions};
    use hfm_core::analysis::reach::{reach, ReachOptions, ReachResult};
    let rig = Chain::paper_rig();
    let soft = rig.with_axial(&[300.0], &[0.05]).unwrap();
    let start = State::straight(3, 0.0);
    // A target on the path of 0.05 N m where it runs past 0.19 m.
    let path = trace(&soft, &start, 0.05, &TraceOptions::default()).unwrap();
    let k = (0..path.x.len())
        .find(|&k| path.x[k].hypot(path.y[k]) > 0.19)
        .expect("the path stays inside 0.19 m");
    let target = [path.x[k], path.y[k]];
    let opts = ReachOptions {
        torque_range: (0.0, 0.3),
        ..ReachOptions::default()
    };
    let ReachResult::Reached(sols) =
        reach(&soft, std::slice::from_ref(&start), target, &opts).unwrap()
    else {
        panic!("no torque reaches {target:?} with stretching links")
    };
    assert!(
        sols.iter().any(|s| (s.torque - 0.05).abs() < 1e-6),
        "{sols:?}"
    );
    let ext = ExtensibleChain::of(&soft).unwrap().unwrap();
    let y0 = ext.state(&start);
    for s in &sols {
        let y = oracle_state(&ext, &y0, s.torque, s.time, 40_000);
        let p = ext.tcp(&y[..6]);
        let miss = (p[0] - target[0]).hypot(p[1] - target[1]);
        eprintln!(
            "tau {:.9} N m at {:.6} s: oracle miss {miss:.2e} m",
            s.torque, s.time
        );
        assert!(
            miss < 1e-6,
            "tau {}: the oracle misses by {miss:e} m",
            s.torque
        );
    }
    let rigid = reach(&rig, &[start], target, &opts).unwrap();
    assert!(
        matches!(rigid, ReachResult::Unreachable { .. }),
        "{rigid:?}"
    );
}
