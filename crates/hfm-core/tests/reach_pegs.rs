//! The reach solver among pegs (`hfm_core::analysis::reach_pegs`), checked
//! against the free chain's solver (a different equation: the radius at the
//! target's polar angle) and against independent re-simulations at a tight
//! tolerance with the other integrator family.

use hfm_core::analysis::verify::verify;
use hfm_core::analysis::{reach, ReachOptions, ReachResult};
use hfm_core::contact::{ContactModel, Peg};
use hfm_core::{Chain, Method, SolverOptions, State};

/// The peg of the README's workspace study: above the base, where the middle
/// link strikes it on the way round.
fn pivot() -> Chain {
    Chain::paper_rig()
        .with_obstacles(&[Peg::new(-0.012, 0.09, 0.005)], ContactModel::default())
        .unwrap()
}

fn options(range: (f64, f64), grid: usize) -> ReachOptions {
    ReachOptions {
        torque_range: range,
        grid,
        ..ReachOptions::default()
    }
}

/// (0, 0.03) m lies in the free chain's unreachable core (r = 3 cm): no
/// constant torque of the range bends the free chain that far. The chain
/// folding round the peg gets there; each torque found is traced again with
/// the implicit method at rtol = atol = 1e-10 and must pass within 1e-6 m.
#[test]
fn a_peg_opens_a_target_in_the_free_chains_core() {
    let starts = [State::straight(3, 0.0)];
    let target = [0.0, 0.03];
    let o = options((0.04, 0.08), 6);
    let free = reach(&Chain::paper_rig(), &starts, target, &o).unwrap();
    assert!(
        matches!(&free, ReachResult::Unreachable { reason, .. } if reason.contains("core")),
        "{free:?}"
    );
    let ReachResult::Reached(sols) = reach(&pivot(), &starts, target, &o).unwrap() else {
        panic!("the peg should open the target");
    };
    assert!(!sols.is_empty());
    let mut tight = SolverOptions::default();
    tight.tol.rtol = 1e-10;
    tight.tol.atol = 1e-10;
    for s in &sols {
        assert!(s.distance <= 1e-6, "{s:?}");
        let v = verify(
            &pivot(),
            &starts[s.start],
            s.torque,
            target,
            (Method::Sdirk4, &tight, s.time + 0.05),
        )
        .unwrap();
        assert!(v.miss < 1e-6, "torque {}: miss {:e}", s.torque, v.miss);
        assert!(
            (v.closest_t - s.time).abs() < 1e-3,
            "{} vs {}",
            v.closest_t,
            s.time
        );
    }
}

/// A peg out of reach: the nearest-approach method must find the free
/// solver's torques, which solve `r_tau(phi_t) = r_t` instead.
#[test]
fn a_peg_out_of_reach_finds_the_free_solvers_torques() {
    let starts = [
        State::straight(3, 0.0),
        State::straight(3, 180f64.to_radians()),
    ];
    let target = [0.05, -0.1];
    let far = Chain::paper_rig()
        .with_obstacles(&[Peg::new(1.0, 1.0, 0.01)], ContactModel::default())
        .unwrap();
    let o = options((-0.3, 0.3), 12);
    let (ReachResult::Reached(a), ReachResult::Reached(b)) = (
        reach(&Chain::paper_rig(), &starts, target, &o).unwrap(),
        reach(&far, &starts, target, &o).unwrap(),
    ) else {
        panic!("reachable from both");
    };
    let key = |s: &hfm_core::analysis::Solution| (s.start, s.torque);
    let mut a: Vec<_> = a.iter().map(key).collect();
    let mut b: Vec<_> = b.iter().map(key).collect();
    a.sort_by(|x, y| x.partial_cmp(y).unwrap());
    b.sort_by(|x, y| x.partial_cmp(y).unwrap());
    assert!(!a.is_empty());
    // Every free solution is found among the far peg's (which may also find
    // passages the polar-angle bracketing skips: later minima of one path).
    for (s, t) in &a {
        assert!(
            b.iter()
                .any(|(s2, t2)| s2 == s && (t2 - t).abs() < 1e-6 * t.abs()),
            "free ({s}, {t}) not in {b:?}"
        );
    }
}

/// A target inside a peg cannot be reached; the answer says so.
#[test]
fn a_target_inside_a_peg_is_unreachable() {
    let starts = [State::straight(3, 0.0)];
    let r = reach(&pivot(), &starts, [-0.011, 0.091], &ReachOptions::default()).unwrap();
    match r {
        ReachResult::Unreachable { reason, nearest } => {
            assert!(reason.contains("inside peg 1"), "{reason}");
            assert!(nearest.is_none());
        }
        r => panic!("{r:?}"),
    }
}
