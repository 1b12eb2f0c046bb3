//! Recordings -> observations, the base-plate frame (the rig's convention)
//! and the fitted scenario file, on the committed recordings.

use hfm_core::frame::FrameError;
use hfm_core::identify::report::estimates;
use hfm_core::identify::{identify, FitSpec, TorqueInput};
use hfm_core::{Chain, Scenario, State};
use hfm_io::fitted::{fitted_scenario_toml, FittedScenario};
use hfm_io::recording::{
    base_frame, observe, CsvOptions, ObserveProblem, TorqueSource, TorqueSummary,
};
use hfm_io::Error;
use std::path::PathBuf;

fn file(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn problem_of(e: Error) -> ObserveProblem {
    match e {
        Error::Observe { problem, .. } => problem,
        e => panic!("{e}"),
    }
}

#[test]
fn a_csv_recording_gives_its_marker_torque_and_summary() {
    let path = file("../../examples/recordings/rig_tau0.05.csv");
    let o = observe(
        &path,
        &CsvOptions::default(),
        "TCP",
        &TorqueSource::Constant(0.05),
    )
    .unwrap();
    let s = &o.summary;
    assert_eq!(
        (s.format, s.marker.as_str(), s.rate),
        ("csv", "TCP", 1000.0)
    );
    assert_eq!(s.frames, o.observation.t.len());
    assert_eq!(s.frames, o.observation.xy.len());
    // Occluded from 0.3 to 0.314 s: those frames are NaN and counted.
    let nan = o.observation.xy.iter().filter(|p| p[0].is_nan()).count();
    assert_eq!(s.missing, nan);
    assert!(nan > 0);
    assert_eq!(s.torque, TorqueSummary::Constant { value: 0.05 });
    assert_eq!(o.observation.torque, TorqueInput::Constant(0.05));
    assert_eq!(s.z_span, 0.0);

    let e = observe(
        &path,
        &CsvOptions::default(),
        "NOPE",
        &TorqueSource::Constant(0.05),
    );
    assert!(matches!(
        problem_of(e.unwrap_err()),
        ObserveProblem::NoMarker { .. }
    ));
    // The file's torque column: 0 before the onset, 0.05 N m after.
    let col = TorqueSource::Column("tau".into());
    let o = observe(&path, &CsvOptions::default(), "TCP", &col).unwrap();
    let column = TorqueSummary::Column {
        column: "tau".into(),
        min: 0.0,
        max: 0.05,
    };
    assert_eq!(o.summary.torque, column);
    assert!(matches!(o.observation.torque, TorqueInput::Samples(ref v) if v.len() == s.frames));
    let no_torque = CsvOptions {
        torque: None,
        ..CsvOptions::default()
    };
    let e = observe(&path, &no_torque, "TCP", &col).unwrap_err();
    assert_eq!(problem_of(e), ObserveProblem::NoTorqueColumn("tau".into()));
    let e = observe(
        &path,
        &CsvOptions::default(),
        "TCP",
        &TorqueSource::Constant(f64::NAN),
    );
    assert!(matches!(
        problem_of(e.unwrap_err()),
        ObserveProblem::Torque(_)
    ));
}

#[test]
fn the_base_plate_gives_the_rigs_frame() {
    let path = file("testdata/tcp_int.c3d");
    let t = TorqueSource::Constant(0.05);
    let o = observe(&path, &CsvOptions::default(), "TCP", &t).unwrap();
    assert_eq!(o.summary.format, "c3d");
    let labels = |a: &str, b: &str, c: &str| [a.to_string(), b.to_string(), c.to_string()];
    // make_c3d.py's triangle (mm): BASE1 (-31, 22), BASE2 (27, 19), BASE3
    // (0, -33.5), each vibrating by < 0.6 mm: origin BASE1, +x towards
    // BASE3, BASE2 on the +y side.
    let f = base_frame(&o, &path, &labels("BASE1", "BASE3", "BASE2")).unwrap();
    assert!(
        (f.offset[0] + 0.031).hypot(f.offset[1] - 0.022) < 1e-3,
        "{f:?}"
    );
    let rot = (-0.0555f64).atan2(0.031);
    assert!((f.rotation - rot).abs() < 0.02, "{f:?}");
    let e = base_frame(&o, &path, &labels("BASE1", "BASE2", "BASE3")).unwrap_err();
    assert!(matches!(
        problem_of(e),
        ObserveProblem::BaseFrame {
            source: FrameError::Mirrored,
            ..
        }
    ));
    let e = base_frame(&o, &path, &labels("BASE1", "BASE2", "NOPE")).unwrap_err();
    assert!(matches!(problem_of(e), ObserveProblem::BaseMarker { .. }));
}

#[test]
fn the_fit_spec_round_trips_through_toml_and_json() {
    let spec = FitSpec {
        expected_noise: 3e-4,
        max_iterations: 7,
        damping_rate: true,
        frame: Some(hfm_core::frame::FrameTransform::new(0.3, [0.31, -0.12])),
        ..FitSpec::default()
    };
    let text = toml::to_string(&spec).unwrap();
    assert_eq!(toml::from_str::<FitSpec>(&text).unwrap(), spec);
    // JSON has no infinity: a finite largest step (the default is none).
    let mut finite = spec;
    finite.solver.tol.h_max = 0.01;
    let json = serde_json::to_string(&finite).unwrap();
    assert_eq!(serde_json::from_str::<FitSpec>(&json).unwrap(), finite);
    // Missing keys take the defaults; unknown keys are refused.
    assert_eq!(toml::from_str::<FitSpec>("").unwrap(), FitSpec::default());
    assert!(toml::from_str::<FitSpec>("noise = 1").is_err());
}

#[test]
fn the_fitted_scenario_reads_back_with_the_fitted_chain() {
    let path = file("../../examples/recordings/rig_tau0.05.csv");
    let t = TorqueSource::Constant(0.05);
    let o = observe(&path, &CsvOptions::default(), "TCP", &t).unwrap();
    let base = Scenario::default();
    let chain = Chain::new(&base.chain).unwrap();
    let spec = FitSpec {
        max_iterations: 3,
        ..FitSpec::default()
    };
    let fit = identify(
        &chain,
        &State::straight(3, 0.0),
        std::slice::from_ref(&o.observation),
        &spec,
    )
    .unwrap();
    let recs = [o];
    let text = fitted_scenario_toml(&FittedScenario {
        base: &base,
        fit: &fit,
        recordings: &recs,
        estimates: &estimates(&fit),
        damping_rate: false,
        version: "test",
    });
    assert!(
        text.starts_with("# Fitted by `hfm identify` (hfm test)"),
        "{text}"
    );
    let back = hfm_io::parse_scenario(&text, "fitted")
        .unwrap()
        .to_scenario("fitted")
        .unwrap();
    assert_eq!(back.chain.damping, vec![fit.chain.damping()[0]]);
    assert_eq!(back.torque, 0.05);
    assert_eq!(back.sample_interval, 1e-3);
}

#[test]
fn calibration_files_round_trip_and_bad_ones_are_named() {
    use hfm_io::calibration::{calibration_toml, parse_calibration};
    for f in [
        hfm_core::frame::FrameTransform::new(0.1 + 0.2, [0.31, -0.12]),
        hfm_core::frame::FrameTransform::new(-3.0, [0.0, 1e-9]),
    ] {
        let text = calibration_toml(&f, "two\nlines");
        assert!(text.starts_with("# two\n# lines\n"), "{text}");
        let back = parse_calibration(&text, "t").unwrap();
        assert_eq!(back.offset, f.offset);
        assert!((back.rotation - f.rotation).abs() < 1e-15);
    }
    for (text, needle) in [
        ("rotation = 1\noffset = [0, 0]\n", "rotation"),
        ("rotation_deg = nan\noffset = [0, 0]\n", "finite"),
        ("rotation_deg = 1\n", "offset"),
    ] {
        let e = parse_calibration(text, "cal.toml").unwrap_err().to_string();
        assert!(e.contains("cal.toml") && e.contains(needle), "{e}");
    }
}
