//! The reach job's spec through JSON and TOML (the scenario files and the
//! Python package build it from text): every field survives, left-out fields
//! take their defaults, unknown ones are refused.

use hfm_core::analysis::verify::Prefer;
use hfm_core::analysis::{ReachOptions, ReachSpec};
use hfm_core::{Method, SolverOptions, Tolerances};

fn custom() -> ReachSpec {
    ReachSpec {
        target: [-0.1, 0.05],
        options: ReachOptions {
            torque_range: (-0.25, 0.125),
            grid: 12,
            tolerance: 1e-7,
            solver: SolverOptions {
                tol: Tolerances {
                    h_max: 1e-3,
                    ..SolverOptions::with_tolerance(Method::Dop853, 1e-10).tol
                },
                ..SolverOptions::with_tolerance(Method::Dop853, 1e-10)
            },
            max_duration: 12.5,
        },
        prefer: Prefer::LeastTorque,
        verify: Some(Method::Sdirk4),
    }
}

#[test]
fn reach_spec_round_trips_through_json_and_toml() {
    for spec in [custom(), ReachSpec::new([0.1, 0.0])] {
        let json = serde_json::to_string(&spec).unwrap();
        assert_eq!(
            serde_json::from_str::<ReachSpec>(&json).unwrap(),
            spec,
            "{json}"
        );
        let toml = toml::to_string(&spec).unwrap();
        assert_eq!(toml::from_str::<ReachSpec>(&toml).unwrap(), spec, "{toml}");
    }
    assert!(custom().validate().is_ok());
    // No step limit (infinity, which JSON cannot spell) is a left-out field.
    let json = serde_json::to_string(&ReachSpec::new([0.1, 0.0])).unwrap();
    assert!(!json.contains("h_max"), "{json}");
}

#[test]
fn left_out_fields_take_the_defaults_and_unknown_ones_are_refused() {
    let t: ReachSpec = toml::from_str("target = [0.1, 0.0]").unwrap();
    assert_eq!(t, ReachSpec::new([0.1, 0.0]));
    let t: ReachSpec =
        toml::from_str("target = [0.1, 0.0]\nprefer = \"least-torque\"\n[options]\ngrid = 8\n")
            .unwrap();
    assert_eq!(t.prefer, Prefer::LeastTorque);
    assert_eq!(t.options.grid, 8);
    assert_eq!(t.options.tolerance, ReachOptions::default().tolerance);
    for bad in [
        "target = [0.1, 0.0]\ntargt = 1",
        "target = [0.1, 0.0]\n[options]\ngird = 8",
        "prefer = \"earliest\"",
    ] {
        assert!(toml::from_str::<ReachSpec>(bad).is_err(), "{bad}");
    }
}
