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

/// Gains per plan: the scale 0 of the tuning is the open loop (the same
/// distances as the open-loop Monte Carlo on the tuning seed), each scale's
/// median is that scale's own closed-loop Monte Carlo on the tuning plants,
/// the chosen scale has the least, and the tuning plants are none of the
/// evaluation's. On the least-peak plan through the core (small torques,
/// where the default gains overcorrect) the tuned loop does, out of sample,
/// at least as well as the better of open loop and the default gains, up to
/// a tenth.
#[test]
fn gains_are_tuned_per_plan_out_of_sample() {
    use hfm_core::analysis::plan::Objective;
    use hfm_core::control::plan::{run_plan_study, tune_gains, tuning_seed, GAIN_SCALES};
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let opts = PlanOptions {
        first_grid: 4,
        switch_step: 0.04,
        max_switch: 0.12,
        objective: Objective::Peak,
        ..PlanOptions::default()
    };
    let spec = PlanMonteCarloSpec {
        runs: 24,
        seed: 5,
        closed: true,
        ..PlanMonteCarloSpec::default()
    };
    let study = run_plan_study(
        &chain,
        &start,
        TARGET,
        &opts,
        Some(&PlanMonteCarloSpec {
            tune_gains: true,
            ..spec
        }),
    )
    .unwrap();
    let t = study.gain_tuning.as_ref().unwrap();
    let plan = hfm_core::analysis::plan::TorquePlan {
        segments: study.run.segments.clone().unwrap(),
    };
    let passage = study.run.passage_time.unwrap();
    assert_eq!(t.seed, tuning_seed(5));
    assert_ne!(t.seed, 5);
    assert_eq!(t.scales, GAIN_SCALES.to_vec());
    let again = tune_gains(&chain, &start, &plan, TARGET, passage, &spec).unwrap();
    assert_eq!(&again, t);
    let on_tuning = |closed: bool, scale: f64| {
        let s = PlanMonteCarloSpec {
            seed: t.seed,
            closed,
            gains: hfm_core::control::pid::Gains {
                kp: scale * spec.gains.kp,
                ki: scale * spec.gains.ki,
                kd: scale * spec.gains.kd,
            },
            ..spec
        };
        plan_monte_carlo(&chain, &start, &plan, TARGET, passage, &s).unwrap()
    };
    let open = on_tuning(false, 1.0);
    let zero = on_tuning(true, 0.0);
    for (a, b) in open.distances.iter().zip(&zero.distances) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    for (s, m) in t.scales.iter().zip(&t.medians) {
        assert_eq!(on_tuning(true, *s).distance.median.unwrap(), *m);
    }
    let chosen = t.scales.iter().position(|v| *v == t.scale).unwrap();
    assert!(t.medians.iter().all(|x| *x >= t.medians[chosen]));
    let eval = |closed: bool, gains| {
        let s = PlanMonteCarloSpec {
            closed,
            gains,
            ..spec
        };
        plan_monte_carlo(&chain, &start, &plan, TARGET, passage, &s)
            .unwrap()
            .distance
            .median
            .unwrap()
    };
    let tuned = study.monte_carlo.as_ref().unwrap().distance.median.unwrap();
    assert_eq!(tuned, eval(true, t.gains));
    let (open, default) = (eval(false, spec.gains), eval(true, spec.gains));
    eprintln!(
        "scale {}: tuned {:.2} mm, open {:.2} mm, default gains {:.2} mm",
        t.scale,
        1e3 * tuned,
        1e3 * open,
        1e3 * default
    );
    assert!(
        tuned <= 1.1 * open.min(default),
        "{tuned} vs {open}, {default}"
    );
    let bad = run_plan_study(
        &chain,
        &start,
        TARGET,
        &opts,
        Some(&PlanMonteCarloSpec {
            tune_gains: true,
            closed: false,
            ..spec
        }),
    )
    .unwrap_err();
    assert!(bad.to_string().contains("tune_gains"), "{bad}");
}
