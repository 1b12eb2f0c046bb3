//! The study layer against independent expectations: geometry of synthetic
//! paths, the spec's validation and formats, and a small reproduction whose
//! figures obey what the paper and physics say.

use hfm_core::analysis::CyclePath;
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::{Chain, SolverOptions};
use hfm_study::figures::{radii_within, snapshots};
use hfm_study::paper::{reproduce, PaperSpec};
use hfm_study::{Error, Study};
use std::f64::consts::PI;

/// A path on the spiral r = r0 + k phi, phi in 0..=2 pi, counter-clockwise.
fn spiral(r0: f64, k: f64) -> CyclePath {
    let phi: Vec<f64> = (0..=400).map(|i| 2.0 * PI * i as f64 / 400.0).collect();
    let r = |a: f64| r0 + k * a;
    CyclePath {
        torque: 0.05,
        t: phi.clone(),
        x: phi.iter().map(|&a| r(a) * a.sin()).collect(),
        y: phi.iter().map(|&a| -r(a) * a.cos()).collect(),
        phi,
        completed: true,
    }
}

#[test]
fn radii_within_a_window_of_spirals() {
    // r = 0.1 + 0.01 phi grows (smallest at phi = 0), r = 0.2 - 0.02 phi shrinks.
    let (mins, max) = radii_within(&[spiral(0.1, 0.01), spiral(0.2, -0.02)], PI);
    assert!((mins[0] - 0.1).abs() < 1e-12, "{mins:?}");
    assert!((mins[1] - (0.2 - 0.02 * PI)).abs() < 1e-12, "{mins:?}");
    assert!((max - 0.2).abs() < 1e-12);
}

#[test]
fn a_bad_spec_names_its_field() {
    let bad = [
        (
            PaperSpec {
                runs: 1,
                ..Default::default()
            },
            "runs",
        ),
        (
            PaperSpec {
                seeds: 0,
                ..Default::default()
            },
            "seeds",
        ),
        (
            PaperSpec {
                grid: 15,
                ..Default::default()
            },
            "grid",
        ),
        (
            PaperSpec {
                grid: 4001,
                ..Default::default()
            },
            "grid",
        ),
    ];
    for (spec, field) in bad {
        match spec.validate() {
            Err(Error::InvalidSpec { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{spec:?}: {other:?}"),
        }
    }
    assert!(PaperSpec::default().validate().is_ok());
}

#[test]
fn the_spec_reads_from_toml_and_json_with_defaults() {
    let s: PaperSpec = toml::from_str("runs = 10").unwrap();
    assert_eq!(
        s,
        PaperSpec {
            runs: 10,
            ..Default::default()
        }
    );
    let j: PaperSpec = serde_json::from_str(r#"{"grid": 120, "seeds": 4}"#).unwrap();
    assert_eq!((j.runs, j.seeds, j.grid), (50, 4, 120));
    assert!(
        toml::from_str::<PaperSpec>("run = 10").is_err(),
        "unknown keys are refused"
    );
}

#[test]
fn snapshots_end_on_the_reached_target() {
    let study = Study::new(Chain::paper_rig(), SolverOptions::default());
    let start = study.start(0.0);
    let target = [0.12, 0.04];
    let sol = hfm_study::figures::reach_target(&study, &start, target)
        .unwrap()
        .expect("the paper's rig reaches (0.12, 0.04) m");
    let m = snapshots(&study, &start, &sol).unwrap();
    assert_eq!((m.times.len(), m.frames.len()), (8, 8));
    let last = m.frames[7][3];
    // The reach solver's radial miss is below 1e-6 m at the target's angle.
    assert!(
        (last[0] - target[0]).hypot(last[1] - target[1]) < 1e-5,
        "{last:?}"
    );
    // The first frame is the start, straight down.
    let p0 = tcp(&study.chain, &start.theta);
    assert!((m.frames[0][3][0] - p0[0]).abs() < 1e-15 && (m.frames[0][3][1] - p0[1]).abs() < 1e-15);
}

#[test]
fn a_small_reproduction_matches_the_papers_claims() {
    let study = Study::new(Chain::paper_rig(), SolverOptions::default());
    let spec = PaperSpec {
        runs: 4,
        seeds: 2,
        grid: 64,
    };
    let run = reproduce(&study, &spec, &mut ()).unwrap();
    assert_eq!(run.claims.len(), 6);
    // Fig. 3: the paper's family does not cross over most of the first half-turn.
    assert!(run.fig3.window > 150f64.to_radians() && run.fig3.window <= PI);
    // Fig. 4: more starts cover more, and the one-start figure is the paper's order.
    let c = &run.coverage;
    assert!(c.per_start[0] > 0.5 && c.per_start[0] < c.coverage && c.coverage <= 1.0);
    // Fig. 7: +tau and -tau mirror each other: r(phi) agrees, x flips sign.
    let (neg, pos) = (&run.both_directions[3], &run.both_directions[4]);
    assert_eq!(neg.torque, -pos.torque);
    let (rn, rp) = (neg.at_angle(1.0).unwrap().0, pos.at_angle(1.0).unwrap().0);
    assert!((rn - rp).abs() < 1e-8, "{rn} vs {rp}");
    // The fit recovers the true damping from the synthetic recordings.
    let (b, b_true) = (run.fit.chain.damping()[0], study.chain.damping()[0]);
    assert!((b - b_true).abs() < 0.05 * b_true, "{b:e} vs {b_true:e}");
    assert_eq!(run.targets.len(), 2);
    assert!(
        run.targets.iter().all(|t| t.reached.is_some()),
        "{:?}",
        run.warnings
    );
}
