//! The control spec: validation by field, resolution of a target against
//! the reach solver and geometry, and the figures against physical
//! expectations (no error, no noise: the loop needs no correction).

use hfm_core::analysis::{reach, ReachOptions, ReachResult, ReachSpec};
use hfm_core::control::results::{run_control, run_monte_carlo};
use hfm_core::control::spec::{ControlSpec, FeedForward, MonteCarloSpec};
use hfm_core::control::{Actuation, LoopOptions};
use hfm_core::{Chain, Error, State};

fn field_of(spec: &ControlSpec) -> &'static str {
    named(spec.validate(), spec)
}

/// The field a validation names (and, for a relation, the value it names).
fn named(r: hfm_core::Result<()>, what: &impl std::fmt::Debug) -> &'static str {
    match r {
        Err(Error::InvalidOption { field, .. }) | Err(Error::InvalidRelation { field, .. }) => {
            field
        }
        other => panic!("{what:?} passed validation: {other:?}"),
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
    let bad = |f: fn(&mut ControlSpec)| {
        let mut s = d;
        f(&mut s);
        s
    };
    for (spec, field) in [
        (bad(|s| s.desired_torque = Some(0.0)), "desired_torque"),
        (bad(|s| s.desired_torque = Some(1.5)), "desired_torque"),
        (bad(|s| s.gains.kp = f64::NAN), "kp"),
        (bad(|s| s.gains.kd = -1.0), "kd"),
        (bad(|s| s.engage_angle = -0.1), "engage_angle"),
        (bad(|s| s.hold_angle = 7.0), "hold_angle"),
        (bad(|s| s.watch_angle = 0.0), "watch_angle"),
        (bad(|s| s.uncertainty.torque_noise = -0.1), "torque_noise"),
        (
            bad(|s| s.uncertainty.measurement_noise = f64::INFINITY),
            "measurement_noise",
        ),
        (
            bad(|s| s.uncertainty.measurement_noise_abs = f64::NAN),
            "measurement_noise_abs",
        ),
        (bad(|s| s.uncertainty.param_error = -0.5), "param_error"),
        (bad(|s| s.loop_options.tau_max = 0.0), "tau_max"),
        (bad(|s| s.loop_options.duration = f64::INFINITY), "duration"),
        (
            bad(|s| s.loop_options.actuation = Actuation::Impulse { width: 0.01 }),
            "pulse_width",
        ),
        (bad(|s| s.reach_max_duration = 0.0), "reach_max_duration"),
    ] {
        assert_eq!(field_of(&spec), field, "{spec:?}");
    }
    // A relation names the other field and its value.
    let e = bad(|s| s.feed_forward = FeedForward::Torque(2.0)).validate();
    assert_eq!(
        e,
        Err(Error::InvalidRelation {
            field: "torque",
            value: 2.0,
            requirement: "exceeds",
            other: "tau_max",
            bound: LoopOptions::default().tau_max,
        })
    );
    let e = bad(|s| s.hold_angle = s.engage_angle / 2.0).validate();
    assert!(
        matches!(e, Err(Error::InvalidRelation { other: "engage_angle", bound, .. })
            if bound == d.engage_angle),
        "{e:?}"
    );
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

#[test]
fn every_bad_field_of_a_reach_spec_is_named() {
    let d = ReachSpec::new([0.1, 0.0]);
    assert!(d.validate().is_ok());
    let bad = |f: fn(&mut ReachSpec)| {
        let mut s = d;
        f(&mut s);
        s
    };
    for (spec, field, value) in [
        (
            bad(|s| s.target = [0.1, f64::INFINITY]),
            "target",
            f64::INFINITY,
        ),
        (
            bad(|s| s.options.torque_range = (0.2, 0.1)),
            "torque_range",
            0.2,
        ),
        (
            bad(|s| s.options.torque_range = (f64::NAN, 0.1)),
            "torque_range",
            f64::NAN,
        ),
        (bad(|s| s.options.grid = 1), "grid", 1.0),
        (bad(|s| s.options.tolerance = 0.0), "tolerance", 0.0),
        (bad(|s| s.options.max_duration = -1.0), "max_duration", -1.0),
    ] {
        match spec.validate() {
            Err(Error::InvalidOption {
                field: f, value: v, ..
            }) => {
                assert_eq!(f, field, "{spec:?}");
                assert!(
                    v == value || (v.is_nan() && value.is_nan()),
                    "{spec:?}: {v}"
                );
            }
            other => panic!("{spec:?}: {other:?}"),
        }
    }
    let mut s = d;
    s.options.solver.tol.rtol = -1.0;
    assert_eq!(named(s.validate(), &s), "rtol");
}
