//! Uncertainty about a pivot (`hfm_core::control::pivot`): the arms and
//! their measures checked where the answer is known without the code -
//! runs without any uncertainty replay the nominal path, which passes the
//! target, so every run's nearest approach is the path's own miss and every
//! spread is zero (to rounding); the pivoting arm's nominal path touches the peg before
//! the target, the free arm's never does.

use hfm_core::contact::{ContactModel, Peg};
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::pivot::{compare, peg_grid, search, PivotSpec};
use hfm_core::{Chain, State};

fn spec(runs: usize, uncertainty: Uncertainty) -> PivotSpec {
    let mut s = PivotSpec::new([-0.07, 0.1212]);
    s.runs = runs;
    s.uncertainty = uncertainty;
    s.reach.grid = 16;
    s.reach.solver.tol.rtol = 1e-6;
    s.reach.solver.tol.atol = 1e-6;
    s
}

fn pegged() -> Chain {
    Chain::paper_rig()
        .with_obstacles(&[Peg::new(-0.012, 0.09, 0.005)], ContactModel::default())
        .unwrap()
}

#[test]
fn without_uncertainty_every_run_is_the_nominal_path() {
    let start = State::straight(3, 0.0);
    let c = compare(&pegged(), &start, &spec(3, Uncertainty::default())).unwrap();
    let (free, pivot) = (c.free.arm().unwrap(), c.pivot.arm().unwrap());
    assert!(free.approach.pivot_onset.is_none());
    let onset = pivot.approach.pivot_onset.unwrap();
    assert!(
        onset < pivot.approach.arrival,
        "{onset} {}",
        pivot.approach.arrival
    );
    for a in [free, pivot] {
        let p = &a.approach;
        // The nominal path passes the target (reach tolerance 1e-8 m); the
        // runs' paths are sampled every 0.5 mm, whose chords err by
        // s^2 / (8 R) ~ 1e-6 m on the rig's curvature.
        assert!(p.nearest.p90.unwrap() < 1e-5, "{p:?}");
        assert!(p.at_arrival.p90.unwrap() < 1e-5, "{p:?}");
        // Identical points: zero up to the rounding of their mean.
        assert!(
            p.nearest_spread < 1e-15 && p.at_arrival_spread < 1e-15,
            "{p:?}"
        );
        assert_eq!(p.nearest.runs, 3);
    }
}

#[test]
fn with_the_papers_uncertainty_the_runs_spread() {
    let start = State::straight(3, 0.0);
    let c = compare(&pegged(), &start, &spec(6, Uncertainty::paper())).unwrap();
    for a in [c.free.arm().unwrap(), c.pivot.arm().unwrap()] {
        let p = &a.approach;
        assert!(p.nearest_spread > 1e-5 && p.nearest_spread < 0.05, "{p:?}");
        assert!(p.at_arrival_spread > 1e-5, "{p:?}");
    }
    let r = c.spread_ratio.unwrap();
    let ratio = c.pivot.arm().unwrap().approach.nearest_spread
        / c.free.arm().unwrap().approach.nearest_spread;
    assert_eq!(r, ratio);
}

#[test]
fn the_search_grid_and_a_peg_holding_the_start() {
    let chain = Chain::paper_rig();
    let pegs = peg_grid(&chain, [-0.07, 0.1212], [-0.2, 0.2, -0.2, 0.2], 0.1, 0.005).unwrap();
    // 5 x 5 positions; inside the disk (|p| + 0.005 < 0.18): the centre, the
    // four at 0.1 on the axes, and none on the diagonals (0.141 + 0.005 ok).
    let inside: Vec<_> = pegs.iter().map(|p| (p.x, p.y)).collect();
    assert_eq!(inside.len(), 9, "{inside:?}");
    assert!(peg_grid(&chain, [0.0, 0.1], [0.0, 0.1, 0.0, 0.1], 0.0, 0.005).is_err());
    // A peg on the hanging chain holds the start: reported, not fatal.
    let start = State::straight(3, 0.0);
    let held = [Peg::new(0.0, -0.1, 0.005)];
    let s = search(
        &chain,
        &start,
        &spec(2, Uncertainty::default()),
        &held,
        ContactModel::default(),
        &|_| {},
    )
    .unwrap();
    assert_eq!(s.trials.len(), 1);
    assert!(s.trials[0].pivot.arm().is_none());
    assert_eq!((s.pivoting, s.reducing, s.best), (0, 0, None));
    assert!(s.free.arm().is_some());
}
