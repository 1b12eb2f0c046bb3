//! The shared reference trajectory (`shared/reference/`), computed
//! independently of this project with a dense mass matrix and an 8th-order
//! Runge-Kutta at rtol 1e-12.

use hfm_core::{run, Scenario, Stop};
use std::path::PathBuf;

fn reference_rows() -> Option<Vec<Vec<f64>>> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/reference/n3_default_tau005.csv");
    let text = std::fs::read_to_string(&path).ok()?;
    Some(
        text.lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect(),
    )
}

#[test]
fn matches_shared_reference_n3_tau005() {
    let Some(rows) = reference_rows() else {
        // The reference lives beside the repository (shared/); CI has it.
        eprintln!("shared/reference not found: skipping");
        return;
    };
    let scenario = Scenario {
        torque: 0.05,
        stop: Stop::Duration { duration: 0.5 },
        sample_interval: 1e-3,
        ..Default::default()
    };
    let mut got = Vec::new();
    run(&scenario, |chain, s| {
        let p = s.tcp(chain);
        let mut row = vec![s.t, p[0], p[1]];
        row.extend_from_slice(s.y);
        got.push(row);
    })
    .unwrap();
    assert_eq!(got.len(), rows.len());
    let (mut pos, mut ang, mut rate) = (0.0f64, 0.0f64, 0.0f64);
    for (g, r) in got.iter().zip(&rows) {
        assert!((g[0] - r[0]).abs() < 1e-12, "time {} vs {}", g[0], r[0]);
        pos = pos.max((g[1] - r[1]).hypot(g[2] - r[2]));
        for k in 0..3 {
            ang = ang.max((g[3 + k] - r[3 + k]).abs());
            rate = rate.max((g[6 + k] - r[6 + k]).abs() / r[6 + k].abs().max(1.0));
        }
    }
    eprintln!("max TCP error {pos:.2e} m, angle {ang:.2e} rad, rate {rate:.2e}");
    assert!(pos < 1e-9, "TCP differs by {pos:e} m");
    assert!(ang < 1e-8, "angles differ by {ang:e} rad");
}
