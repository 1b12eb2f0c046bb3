//! The control spec: validation by field, resolution of a target against
//! the reach solver and geometry, and the figures against physical
//! expectations (no error, no noise: the loop needs no correction).

use hfm_core::analysis::{reach, ReachOptions, ReachResult};
use hfm_core::control::results::{run_control, run_monte_carlo};
use hfm_core::control::spec::{ControlSpec, FeedForward, MonteCarloSpec};
use hfm_core::{Chain, Error, State};

fn field_of(spec: &ControlSpec) -> &'static str {
    match spec.validate() {
        Err(Error::InvalidOption { field, .. }) => field,
        other => panic!("{spec:?} passed validation: {other:?}"),
    }
}

#[test]
fn every_bad_field_is_named() {
    let d = ControlSpec::default();
    assert!(d.validate().is_ok());
    let cases: Vec<(ControlSpec, &str)> = vec![
        (
            ControlSpec {
                feed_forward: FeedForward::Torque(0.0),
                ..d
            },
            "torque",
        ),
        (
            ControlSpec {
                feed_forward: FeedForward::Target([f64::NAN, 0.0]),
                ..d
            },
            "target",
        ),
        (
            ControlSpec {
                desired_torque: Some(-0.06),
                ..d
            },
            "desired_torque",
        ),
        (
            ControlSpec {
                threshold: 0.0,
                ..d
            },
            "threshold",
        ),
        (
            ControlSpec {
                hold_angle: d.engage_angle,
                ..d
            },
            "hold_angle",
        ),
        (
            ControlSpec {
                watch_angle: 7.0,
                ..d
            },
            "watch_angle",
        ),
        (
            ControlSpec {
                feed_forward: FeedForward::Torque(2.0),
                ..d
            },
            "torque",
        ),
    ];
    for (spec, field) in &cases {
        assert_eq!(field_of(spec), *field, "{spec:?}");
    }
    let mut g = d;
    g.gains.ki = -1.0;
    assert_eq!(field_of(&g), "ki");
    let mut u = d;
    u.uncertainty.param_error = 1.0;
    assert_eq!(field_of(&u), "param_error");
    let mut r = d;
    r.loop_options.rate = 0.0;
    assert_eq!(field_of(&r), "rate");
    assert!(MonteCarloSpec {
        runs: 0,
        ..Default::default()
    }
    .validate()
    .is_err());
    assert!(MonteCarloSpec {
        phi_step_deg: 60.0,
        ..Default::default()
    }
    .validate()
    .is_err());
}

#[test]
fn a_target_resolves_to_the_earliest_reach_solution_and_its_polar_angle() {
    let chain = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let target = [0.12, 0.05];
    let spec = ControlSpec {
        feed_forward: FeedForward::Target(target),
        ..Default::default()
    };
    let p = spec.prepare(&chain, &start).unwrap().unwrap();
    let ReachResult::Reached(sols) = reach(
        &chain,
        std::slice::from_ref(&start),
        target,
        &ReachOptions::default(),
    )
    .unwrap() else {
        panic!("reachable")
    };
    let earliest = sols
        .iter()
        .min_by(|a, b| a.time.total_cmp(&b.time))
        .unwrap();
    assert_eq!(p.tau0, earliest.torque);
    assert_eq!(p.desired, p.tau0);
    // From the start straight down (polar angle 0), counter-clockwise to
    // (0.12, 0.05): atan2(x, -y) = 90 + 22.6 deg.
    let expected = (0.12f64).atan2(-0.05);
    assert!(
        (p.watch - expected).abs() < 1e-12,
        "{} vs {expected}",
        p.watch
    );
    let far = ControlSpec {
        feed_forward: FeedForward::Target([0.5, 0.0]),
        ..Default::default()
    };
    assert!(
        far.prepare(&chain, &start).unwrap().is_err(),
        "beyond the reach"
    );
}

#[test]
fn without_error_or_noise_the_loop_tracks_its_own_path() {
    let chain = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let run = run_control(&chain, &start, &ControlSpec::default())
        .unwrap()
        .unwrap();
    // The plant is the model and the desired path is the feed-forward's own:
    // the error at the watched angle is at the level of the integration.
    for f in [&run.closed, &run.open] {
        assert!(f.error_at_watch.unwrap().abs() < 1e-6, "{f:?}");
        assert_eq!(f.completed, Some(true));
    }
    assert!((run.closed.final_torque - 0.05).abs() < 1e-6 * 0.05);
    let quiet = ControlSpec {
        uncertainty: Default::default(),
        ..Default::default()
    };
    let mc = MonteCarloSpec {
        runs: 3,
        ..Default::default()
    };
    let m = run_monte_carlo(&chain, &start, &quiet, &mc)
        .unwrap()
        .unwrap();
    assert!(
        m.spread.max < 1e-12,
        "identical runs spread {}",
        m.spread.max
    );
    assert_eq!(m.convergence_angle_deg.unwrap().runs, 3);
    assert!(m.miss_distance.is_none());
}
