//! The CSV tables written and read back: every number survives (the writer
//! prints the shortest digits that round-trip), and a bad file is refused
//! with the file, the row and the column named.

use hfm_core::analysis::{CyclePath, Member, Raster};
use hfm_core::control::montecarlo::Bands;
use hfm_core::control::{Measurement, Tick};
use hfm_core::identify::{Fit, Observation, TorqueInput};
use hfm_io::tables::{bands, control_log, cycle_path, overlay, raster, sweep};
use std::path::Path;

fn write(
    dir: &Path,
    name: &str,
    f: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>,
) -> std::path::PathBuf {
    let mut buf = Vec::new();
    f(&mut buf).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, buf).unwrap();
    p
}

fn path(torque: f64, n: usize) -> CyclePath {
    let t: Vec<f64> = (0..n).map(|i| i as f64 / 7.0).collect();
    CyclePath {
        torque,
        x: t.iter().map(|t| (3.0 * t).sin() / 9.0).collect(),
        y: t.iter().map(|t| -(3.0 * t).cos() / 9.0).collect(),
        phi: t.iter().map(|t| 3.0 * t).collect(),
        t,
        completed: true,
    }
}

#[test]
fn a_sweep_reads_back_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let members = vec![
        Member {
            start: 0,
            path: path(0.05, 9),
        },
        Member {
            start: 1,
            path: path(-0.1 / 3.0, 5),
        },
    ];
    let p = write(dir.path(), "s.csv", |w| sweep::write_sweep(w, &members));
    let back = sweep::read_sweep(&p).unwrap();
    assert_eq!(back.len(), 2);
    for (a, b) in members.iter().zip(&back) {
        assert_eq!((a.start, a.path.torque), (b.start, b.path.torque));
        assert_eq!(
            (&a.path.t, &a.path.x, &a.path.y, &a.path.phi),
            (&b.path.t, &b.path.x, &b.path.y, &b.path.phi)
        );
    }
}

#[test]
fn a_raster_reads_back_with_its_size_and_radius() {
    let dir = tempfile::tempdir().unwrap();
    let mut r = Raster::new(40, 0.18);
    for (k, c) in r.cells.iter_mut().enumerate() {
        *c = k % 3 == 0;
    }
    let p = write(dir.path(), "r.csv", |w| raster::write_raster(w, &r));
    let back = raster::read_raster(&p).unwrap();
    assert_eq!(back.size, 40);
    assert!((back.radius - 0.18).abs() < 1e-14, "{}", back.radius);
    for j in 0..40 {
        for i in 0..40 {
            if r.in_disk(i, j) {
                assert_eq!(back.cells[j * 40 + i], r.cells[j * 40 + i], "cell {i},{j}");
            }
        }
    }
}

#[test]
fn an_overlay_reads_back_per_recording_with_missing_frames() {
    let dir = tempfile::tempdir().unwrap();
    let obs: Vec<Observation> = (0..2)
        .map(|r| Observation {
            t: vec![0.0, 0.001, 0.002],
            xy: vec![[0.1 * r as f64, -0.18], [f64::NAN, f64::NAN], [0.01, -0.17]],
            torque: TorqueInput::Constant(0.05),
        })
        .collect();
    let predicted = vec![vec![[0.0, -0.18], [0.005, -0.179], [0.011, -0.171]]; 2];
    let fit = Fit {
        estimates: vec![],
        correlation: vec![],
        rms: 0.0,
        rms_per_recording: vec![],
        autocorrelation: vec![],
        iterations: 0,
        converged: true,
        chain: hfm_core::Chain::paper_rig(),
        frame: hfm_core::frame::FrameTransform::IDENTITY,
        onsets: vec![],
        predicted: predicted.clone(),
        warnings: vec![],
        confidence: 0.95,
        unidentified: vec![],
        delay: 0.0,
        trace: vec![],
        robust: None,
    };
    let p = write(dir.path(), "o.csv", |w| {
        overlay::write_overlay(w, &obs, &fit)
    });
    let back = overlay::read_overlay(&p).unwrap();
    assert_eq!(back.len(), 2);
    assert_eq!((back[1].label.as_str(), back[1].t.len()), ("1", 3));
    assert!(
        back[0].measured[1][0].is_nan(),
        "a missing frame stays missing"
    );
    assert_eq!(back[0].fitted, predicted[0]);
}

fn tick(t: f64, command: f64) -> Tick {
    let tcp = [t, -0.18];
    let r = tcp[0].hypot(tcp[1]);
    Tick {
        t,
        tcp,
        r,
        phi: t,
        measured: Measurement { t, tcp, r, phi: t },
        r_desired: Some(0.17),
        error: Some(r - 0.17),
        command,
        applied: command,
    }
}

#[test]
fn a_control_log_and_a_rig_log_read_back_as_ticks() {
    let dir = tempfile::tempdir().unwrap();
    let ticks: Vec<Tick> = (0..5)
        .map(|k| tick(0.004 * k as f64, 0.05 + 1e-3 * k as f64))
        .collect();
    let p = write(dir.path(), "c.csv", |w| {
        control_log::write_ticks(w, &ticks, None)
    });
    let back = control_log::read_control_log(&p).unwrap();
    assert_eq!(back.ticks.len(), 5);
    for (a, b) in ticks.iter().zip(&back.ticks) {
        assert_eq!(
            (a.t, a.tcp, a.phi, a.command, a.r_desired),
            (b.t, b.tcp, b.phi, b.command, b.r_desired)
        );
    }
    // A rig log: the command is tau_cmd, a skipped deadline has no measurement.
    let rig = dir.path().join("rig.csv");
    std::fs::write(
        &rig,
        "t,x,y,phi,tau_cmd\n0,0,-0.18,0,0.05\n0.004,,,,0.05\n0.008,0.001,-0.18,0.01,0.051\n",
    )
    .unwrap();
    let back = control_log::read_control_log(&rig).unwrap();
    assert_eq!(back.ticks.len(), 2);
    assert_eq!(back.ticks[1].command, 0.051);
}

#[test]
fn bad_tables_name_the_file_the_row_and_the_column() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "torque,start,t,x,y,phi\n0.05,0,0,0,-0.18,0\n0.05,0,zero,0,-0.18,0\n",
    )
    .unwrap();
    let e = sweep::read_sweep(&bad).unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("bad.csv") && m.contains("data row 2") && m.contains("column t"),
        "{m}"
    );
    assert!(e.is_input());
    std::fs::write(&bad, "t,x,y\n0,0,0\n").unwrap();
    let m = control_log::read_control_log(&bad).unwrap_err().to_string();
    assert!(m.contains("no column \"phi\""), "{m}");
    let missing = raster::read_raster(&dir.path().join("missing.csv")).unwrap_err();
    assert!(missing.is_input() && missing.to_string().contains("missing.csv"));
}

#[test]
fn a_path_reads_back_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let p = path(-0.07, 9);
    let file = write(dir.path(), "p.csv", |w| cycle_path::write_path(w, &p));
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.starts_with("t,x,y,r,phi\n"), "{text}");
    assert_eq!(cycle_path::read_path(&file, -0.07).unwrap(), p);
}

#[test]
fn the_bands_read_back_bit_for_bit_without_the_angles_some_run_missed() {
    let dir = tempfile::tempdir().unwrap();
    let n = 6;
    let b = Bands {
        phi: (0..n).map(|k| -(k as f64).to_radians()).collect(),
        mean: (0..n)
            .map(|k| [0.1 / (k + 1) as f64, -0.03 * k as f64])
            .collect(),
        spread: (0..n)
            .map(|k| {
                if k == 4 {
                    f64::NAN
                } else {
                    1e-3 / 3.0 * k as f64
                }
            })
            .collect(),
        max_spread: 0.0,
        mean_spread: 0.0,
        runs: vec![],
    };
    let file = write(dir.path(), "b.csv", |w| {
        bands::write_bands(w, &b, 1.0, -1.0)
    });
    let back = bands::read_bands(&file).unwrap();
    let kept: Vec<usize> = (0..n).filter(|&k| k != 4).collect();
    assert_eq!(back.len(), kept.len());
    for (row, &k) in back.iter().zip(&kept) {
        assert_eq!(row.phi_deg, -(k as f64));
        assert_eq!(row.mean, b.mean[k]);
        assert_eq!(row.spread, b.spread[k]);
    }
    std::fs::write(
        dir.path().join("bad.csv"),
        "phi_deg,mean_x,mean_y,spread\n1,x,0,0\n",
    )
    .unwrap();
    let e = bands::read_bands(&dir.path().join("bad.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.csv") && e.contains("mean_x"), "{e}");
}
