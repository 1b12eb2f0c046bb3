//! Families, coverage and reach (paper Sec. IV), checked against independent
//! simulations, refinement and the figures of MODEL.md.

use hfm_core::analysis::*;
use hfm_core::{Chain, Method, SolverOptions, State, Tolerances};

fn rig() -> Chain {
    Chain::paper_rig()
}

/// Distance from `target` to the path of `tau`, traced independently at a
/// tighter tolerance and finer sampling than the solver uses.
fn independent_miss(chain: &Chain, start: &State, tau: f64, target: [f64; 2]) -> f64 {
    let opts = TraceOptions {
        solver: SolverOptions {
            method: Method::Dop853,
            tol: Tolerances {
                rtol: 1e-12,
                atol: 1e-12,
                ..Default::default()
            },
            ..Default::default()
        },
        max_spacing: 2e-6,
        ..Default::default()
    };
    let p = trace(chain, start, tau, &opts).unwrap();
    (0..p.len())
        .map(|i| (p.x[i] - target[0]).hypot(p.y[i] - target[1]))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn reach_finds_the_torque_of_a_known_path() {
    let chain = rig();
    let start = State::straight(3, 0.0);
    for (tau, deg) in [(0.047, 100.0), (0.02, 60.0), (-0.08, 140.0), (0.2, 20.0)] {
        // A target on the path of `tau`, at polar angle `deg` (first passage).
        let p = trace(&chain, &start, tau, &TraceOptions::default()).unwrap();
        let (r, _) = p.at_angle(f64::to_radians(deg)).unwrap();
        let a = tau.signum() * f64::to_radians(deg);
        let target = [r * a.sin(), -r * a.cos()];
        let ReachResult::Reached(sols) = reach(
            &chain,
            std::slice::from_ref(&start),
            target,
            &ReachOptions::default(),
        )
        .unwrap() else {
            panic!("tau {tau}: target {target:?} not reached");
        };
        let best = sols
            .iter()
            .min_by(|a, b| (a.torque - tau).abs().total_cmp(&(b.torque - tau).abs()))
            .unwrap();
        assert!(
            (best.torque - tau).abs() < 1e-3 * tau.abs(),
            "tau {tau}: found {}",
            best.torque
        );
        for s in &sols {
            assert!(s.distance < 1e-7, "{s:?}");
            let miss = independent_miss(&chain, &start, s.torque, target);
            assert!(miss < 1e-4, "tau {}: independent miss {miss:e} m", s.torque);
        }
    }
}

#[test]
fn unreachable_targets_say_why_and_where_is_nearest() {
    let chain = rig();
    let start = [State::straight(3, 0.0)];
    let o = ReachOptions::default();
    match reach(&chain, &start, [0.0, 0.3], &o).unwrap() {
        ReachResult::Unreachable { reason, nearest } => {
            assert!(reason.contains("outside the ideal workspace"), "{reason}");
            let n = nearest.unwrap();
            assert!((n.distance - 0.12).abs() < 1e-12);
        }
        r => panic!("{r:?}"),
    }
    match reach(&chain, &start, [0.01, 0.0], &o).unwrap() {
        ReachResult::Unreachable { reason, nearest } => {
            assert!(reason.contains("core"), "{reason}");
            assert!(nearest.unwrap().distance > 0.04);
        }
        r => panic!("{r:?}"),
    }
    // Beyond the torque range: a point reached only by torques above 0.09 N m.
    let p = trace(&chain, &start[0], 0.25, &TraceOptions::default()).unwrap();
    let (r, _) = p.at_angle(1.0).unwrap();
    let target = [r * 1f64.sin(), -r * 1f64.cos()];
    let narrow = ReachOptions {
        torque_range: (0.02, 0.09),
        ..o
    };
    assert!(matches!(
        reach(&chain, &start, target, &narrow).unwrap(),
        ReachResult::Unreachable { .. }
    ));
}

#[test]
fn constant_torque_paths_do_not_cross_in_the_first_half_turn() {
    let chain = rig();
    let torques: Vec<f64> = (0..8).map(|i| 0.02 + 0.01 * i as f64).collect();
    let members = sweep(
        &chain,
        &[State::straight(3, 0.0)],
        &torques,
        &TraceOptions::default(),
    )
    .unwrap();
    let c = crossings(&members, 1e-3 * chain.reach());
    assert_eq!(c.len(), 7);
    let window = non_intersecting_window(&c).to_degrees();
    eprintln!("non-intersecting window for 0.02..0.09 N m: 0..{window:.1} deg");
    assert!(window > 150.0 && window < 200.0, "{window}");
    // Minimum radii fall from ~8 to ~6 cm over 0.02..0.09 N m (Fig. 6: 6-16 cm).
    let s = summarize(&members);
    let (r_lo, r_hi) = (s.last().unwrap().min_radius.r, s[0].min_radius.r);
    assert!(
        r_lo > 0.055 && r_lo < 0.065 && r_hi > 0.07 && r_hi < 0.08,
        "{r_lo} {r_hi}"
    );
    assert!(s.windows(2).all(|w| w[1].cycle_time < w[0].cycle_time));
}

fn cov(starts_deg: &[f64], grid: usize, tol: f64) -> Coverage {
    let starts: Vec<State> = starts_deg
        .iter()
        .map(|d| State::straight(3, d.to_radians()))
        .collect();
    let opts = CoverageOptions {
        grid,
        tolerance_cells: tol,
        ..Default::default()
    };
    coverage(
        &rig(),
        &starts,
        &TorqueSpec::Range { lo: -0.3, hi: 0.3 },
        &opts,
    )
    .unwrap()
}

#[test]
fn coverage_matches_model_md_and_is_converged() {
    let one = cov(&[0.0], 400, 2.0);
    let four = cov(&[0.0, 90.0, 180.0, 270.0], 400, 2.0);
    let four_fine = cov(&[0.0, 90.0, 180.0, 270.0], 800, 1.0);
    let one_fine = cov(&[0.0], 800, 1.0);
    eprintln!(
        "coverage: one start {:.4} (fine {:.4}), four starts {:.4} (fine {:.4}), {} torques",
        one.coverage,
        one_fine.coverage,
        four.coverage,
        four_fine.coverage,
        four.torques.len()
    );
    assert!(one.converged && four.converged);
    // MODEL.md: an independent calculation gives 63-67 % and 89-92 %.
    assert!(
        one.coverage > 0.62 && one.coverage < 0.68,
        "{}",
        one.coverage
    );
    assert!(
        four.coverage > 0.88 && four.coverage < 0.93,
        "{}",
        four.coverage
    );
    // Doubling the grid and the torque density moves it by < 0.5 points.
    assert!((four.coverage - four_fine.coverage).abs() < 0.005);
    assert!((one.coverage - one_fine.coverage).abs() < 0.005);
    assert!(four.symmetry);
}

#[test]
fn symmetric_shortcut_equals_direct_computation() {
    // A start that is not at rest is computed directly (no symmetry); with a
    // negligible rate it must give what the rotated canonical family gives.
    let chain = rig();
    let opts = CoverageOptions {
        grid: 200,
        ..Default::default()
    };
    let spec = TorqueSpec::Range { lo: -0.3, hi: 0.3 };
    let alpha = 1.1f64;
    let sym = coverage(&chain, &[State::straight(3, alpha)], &spec, &opts).unwrap();
    let mut nudged = State::straight(3, alpha);
    nudged.omega[2] = 1e-12;
    let direct = coverage(&chain, &[nudged], &spec, &opts).unwrap();
    assert!(sym.symmetry && !direct.symmetry);
    let d = (sym.coverage - direct.coverage).abs();
    assert!(
        d < 0.003,
        "symmetric {} vs direct {}",
        sym.coverage,
        direct.coverage
    );
    let same = sym
        .raster
        .cells
        .iter()
        .zip(&direct.raster.cells)
        .filter(|(a, b)| a == b)
        .count();
    assert!(same as f64 > 0.995 * sym.raster.cells.len() as f64);
}

#[test]
fn a_torque_list_covers_less_than_its_range() {
    let chain = rig();
    let starts = [State::straight(3, 0.0)];
    let opts = CoverageOptions {
        grid: 200,
        ..Default::default()
    };
    let list = coverage(
        &chain,
        &starts,
        &TorqueSpec::List(vec![0.02, 0.05, 0.09]),
        &opts,
    )
    .unwrap();
    let range = coverage(
        &chain,
        &starts,
        &TorqueSpec::Range { lo: 0.02, hi: 0.09 },
        &opts,
    )
    .unwrap();
    assert_eq!(list.method, "torque-list");
    assert!(list.coverage < range.coverage + 1e-9 && list.coverage > 0.5 * range.coverage);
    assert!(coverage(&chain, &starts, &TorqueSpec::List(vec![0.0]), &opts).is_err());
}

/// The rope limit: the TCP path converges as the rope is split into more links.
#[test]
fn rope_paths_converge_in_the_number_of_links() {
    use hfm_core::analysis::converge::{converge, Rope};
    let solver = hfm_core::SolverOptions {
        tol: Tolerances {
            rtol: 1e-7,
            atol: 1e-7,
            ..Default::default()
        },
        ..Default::default()
    };
    let links = [2usize, 3, 5, 10, 20, 50, 100];
    let rows = converge(&Rope::default(), &links, 0.05, 0.3, 1e-3, &solver).unwrap();
    for r in &rows {
        eprintln!(
            "N = {:3}: to N = 100: path {:.2e} m, at equal time {:.2e} m, inner b {:.2e}, {} steps",
            r.links, r.path_distance, r.max_distance, r.inner_damping, r.steps
        );
    }
    let d: Vec<f64> = rows.iter().map(|r| r.path_distance).collect();
    assert_eq!(d[6], 0.0);
    // From 5 links on, each refinement brings the path closer to the finest one.
    assert!(d[2..6].windows(2).all(|w| w[1] < w[0]), "{d:?}");
    assert!(d[5] < 0.1 * d[2], "{d:?}");
}

/// A rope with bending stiffness `EI` = 1e-4 N m^2: each split carries the
/// spring `EI N / L` in its inner joints and none at the motor shaft, and its
/// TCP path converges in N as the limp rope's does.
#[test]
fn a_stiff_rope_converges_in_the_number_of_links() {
    use hfm_core::analysis::converge::{converge, Rope};
    let rope = Rope {
        bending_stiffness: 1e-4,
        ..Rope::default()
    };
    let c = rope.chain(10).unwrap();
    let k = c.springs().unwrap().stiffness();
    assert_eq!(k[0], 0.0);
    assert!(k[1..]
        .iter()
        .all(|&v| (v - 1e-4 * 10.0 / 0.18).abs() < 1e-15));
    assert!(Rope::default().chain(10).unwrap().springs().is_none());
    let solver = hfm_core::SolverOptions {
        tol: Tolerances {
            rtol: 1e-7,
            atol: 1e-7,
            ..Default::default()
        },
        ..Default::default()
    };
    let links = [5usize, 10, 20, 50, 100];
    let rows = converge(&rope, &links, 0.05, 0.3, 1e-3, &solver).unwrap();
    let d: Vec<f64> = rows.iter().map(|r| r.path_distance).collect();
    eprintln!("{d:?}");
    assert!(d[..4].windows(2).all(|w| w[1] < w[0]), "{d:?}");
    assert!(d[3] < 0.2 * d[0], "{d:?}");
    assert_eq!(rows[1].inner_stiffness, rope.inner_stiffness(10));
}

/// A heavily damped chain under a small torque range turns so slowly at the
/// range's smallest torques (1e-4 of the largest) that their first cycle
/// outlasts max_duration: they are left to the band along the rim, and the
/// map is the one traced with a cap long enough for every cycle.
#[test]
fn a_slow_chain_leaves_its_slowest_torques_to_the_rim_band() {
    let chain = rig().with_damping(&[1e-3]).unwrap();
    let solver = SolverOptions::default();
    let spec = |max_duration| CoverageSpec {
        grid: 60,
        start_sets_deg: vec![vec![0.0]],
        torques: TorqueSpec::Range { lo: -0.1, hi: 0.1 },
        max_duration,
        ..Default::default()
    };
    let capped = run_coverage(&chain, None, &solver, &spec(600.0)).unwrap();
    let long = run_coverage(&chain, None, &solver, &spec(5000.0)).unwrap();
    assert_eq!((capped.truncated_paths, long.truncated_paths), (1, 0));
    assert!((capped.sets[0].coverage - long.sets[0].coverage).abs() < 1e-3);
    assert!(capped.sets[0].coverage > 0.3, "{}", capped.sets[0].coverage);
}
