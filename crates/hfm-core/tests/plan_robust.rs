//! A plan on uncertain plants (`control::plan`): without error or noise the
//! 250 Hz loop plays the plan as the search simulated it (open loop, and
//! tracking, whose error then stays zero); with the paper's uncertainty the
//! passages spread by millimetres, the same under the same seed.

use hfm_core::analysis::plan::{plan_two, PlanOptions, PlanResult, PlanSolution};
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::plan::{plan_monte_carlo, PlanMonteCarloSpec};
use hfm_core::{Chain, State};

const TARGET: [f64; 2] = [0.0, 0.03];

fn earliest() -> PlanSolution {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let opts = PlanOptions {
        first_grid: 4,
        switch_step: 0.04,
        max_switch: 0.12,
        ..PlanOptions::default()
    };
    match plan_two(&chain, &start, TARGET, &opts).unwrap() {
        PlanResult::Planned(p) => p[0].clone(),
        PlanResult::Unreachable { reason, .. } => panic!("{reason}"),
    }
}

#[test]
fn without_uncertainty_the_loop_plays_the_plan_through_the_target() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let p = earliest();
    for closed in [false, true] {
        let spec = PlanMonteCarloSpec {
            runs: 2,
            closed,
            uncertainty: Uncertainty::default(),
            ..PlanMonteCarloSpec::default()
        };
        let r = plan_monte_carlo(&chain, &start, &p.plan, TARGET, p.passage_time, &spec).unwrap();
        assert_eq!(r.distances.len(), 2);
        for d in &r.distances {
            assert!(*d < 1e-6, "closed {closed}: {d}");
        }
        assert!(r.spread < 1e-9, "{}", r.spread);
    }
}

#[test]
fn with_the_papers_uncertainty_passages_spread_by_millimetres_deterministically() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let p = earliest();
    let spec = PlanMonteCarloSpec {
        runs: 20,
        seed: 7,
        ..PlanMonteCarloSpec::default()
    };
    let a = plan_monte_carlo(&chain, &start, &p.plan, TARGET, p.passage_time, &spec).unwrap();
    let b = plan_monte_carlo(&chain, &start, &p.plan, TARGET, p.passage_time, &spec).unwrap();
    assert_eq!(a, b);
    let median = a.distance.median.unwrap();
    assert!(median > 1e-4 && a.max_distance < 0.05, "{a:?}");
    assert!(a.spread > 1e-4 && a.spread < 0.05, "{}", a.spread);
    let other = PlanMonteCarloSpec { seed: 8, ..spec };
    let c = plan_monte_carlo(&chain, &start, &p.plan, TARGET, p.passage_time, &other).unwrap();
    assert_ne!(a.distances, c.distances);
}

#[test]
fn bad_options_name_the_field() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let p = earliest();
    let field = |spec: PlanMonteCarloSpec, t: f64| match plan_monte_carlo(
        &chain, &start, &p.plan, TARGET, t, &spec,
    ) {
        Err(hfm_core::Error::InvalidOption { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    let d = PlanMonteCarloSpec::default();
    assert_eq!(field(PlanMonteCarloSpec { runs: 0, ..d }, 0.1), "runs");
    assert_eq!(field(d, f64::NAN), "passage_time");
    assert_eq!(
        field(PlanMonteCarloSpec { margin: -1.0, ..d }, 0.1),
        "margin"
    );
}

/// `plan_pair` (`hfm control --plan`): the nominal passage time found from
/// the plan's path is the search's; without uncertainty both loops pass
/// the target; with it, each side is the first run of the Monte Carlo of
/// its mode (the same plant and noise), and the two sides share the plant.
#[test]
fn a_plan_pair_is_the_first_run_of_each_monte_carlo() {
    use hfm_core::control::plan::plan_pair;
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let p = earliest();
    let exact = PlanMonteCarloSpec {
        uncertainty: Uncertainty::default(),
        ..PlanMonteCarloSpec::default()
    };
    let pair = plan_pair(&chain, &start, &p.plan, TARGET, &exact).unwrap();
    assert!(
        (pair.passage_time - p.passage_time).abs() < 1e-3,
        "{} vs {}",
        pair.passage_time,
        p.passage_time
    );
    assert!(pair.nominal_distance < 1e-6, "{}", pair.nominal_distance);
    assert!(pair.open.distance < 1e-6 && pair.closed.distance < 1e-6);
    let spec = PlanMonteCarloSpec {
        seed: 7,
        ..PlanMonteCarloSpec::default()
    };
    let pair = plan_pair(&chain, &start, &p.plan, TARGET, &spec).unwrap();
    for (closed, side) in [(false, &pair.open), (true, &pair.closed)] {
        let one = PlanMonteCarloSpec {
            runs: 1,
            closed,
            ..spec
        };
        let mc =
            plan_monte_carlo(&chain, &start, &p.plan, TARGET, pair.passage_time, &one).unwrap();
        assert_eq!(mc.distances[0], side.distance, "closed {closed}");
    }
    assert!(pair.open.distance > 1e-4, "{}", pair.open.distance);
    assert_ne!(pair.plant.masses(), chain.masses());
    // The ticks: every tick of the 250 Hz loop up to the passage plus the margin.
    let ticks = pair.closed.record.ticks.len() as f64;
    assert!(
        (ticks - (pair.passage_time + spec.margin) * 250.0).abs() <= 2.0,
        "{ticks}"
    );
}
