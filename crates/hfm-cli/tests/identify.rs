//! `hfm identify`'s measurement model and report: bounds, Huber's loss on a
//! recording with a marker swap, a delay, profile intervals, `--report DIR`.
//! The sample recordings (examples/recordings) are 1 kHz synthetic
//! recordings of the paper's rig with b = 1.5e-4 N m s/rad, 0.5 mm noise,
//! onsets 30 and 45 ms.

mod support;

use std::path::PathBuf;
use support::{assert_ok, f, hfm, json_of, stderr};

fn sample(name: &str) -> String {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/recordings");
    root.join(name).display().to_string()
}

#[test]
fn bounds_hold_an_estimate_and_bad_ones_are_named() {
    let a = sample("rig_tau0.05.csv");
    let o = hfm(&[
        "identify",
        &a,
        "--torque",
        "0.05",
        "--bounds",
        "damping=0,1.4e-4",
        "--bounds",
        "frame_rotation_deg=-90,90",
        "--json",
    ]);
    assert_ok(&o);
    let v = json_of(&o);
    let b = &v["estimates"][0];
    assert_eq!(b["name"], "damping");
    assert_eq!(b["at_bound"], true);
    assert!((f(&b["value"]) - 1.4e-4).abs() < 1e-15, "{b}");
    assert!(f(&b["interval"][1]) <= 1.4e-4 * (1.0 + 1e-12));
    assert_eq!(v["estimates"][1]["at_bound"], false);
    // Unknown names list the fitted ones; a malformed bound names itself.
    for (bad, says) in [
        ("dampin=0,1", "fitted: damping, frame_rotation_deg"),
        ("damping=2,1", "lower bound is above the upper"),
        ("damping", "NAME=LO,HI"),
        ("delay=0,1", "delay is not a fitted parameter"),
    ] {
        let o = hfm(&["identify", &a, "--torque", "0.05", "--bounds", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(says), "{bad}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
    }
}

#[test]
fn huber_loss_lists_a_marker_swap_and_keeps_the_damping() {
    // The sample recording with 12 frames of another marker 4 cm away.
    let text = std::fs::read_to_string(sample("rig_tau0.08.csv")).unwrap();
    let mut rows = 0;
    let mut swapped = Vec::new();
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with('#') || l.starts_with('t') {
                return l.to_string();
            }
            rows += 1;
            let c: Vec<&str> = l.split(',').collect();
            if (200..212).contains(&(rows - 1)) && !c[1].is_empty() {
                swapped.push(rows - 1);
                let x: f64 = c[1].parse().unwrap();
                return format!("{},{:.5},{},{}", c[0], x + 0.04, c[2], c[3]);
            }
            l.to_string()
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("swap.csv");
    std::fs::write(&path, lines.join("\n")).unwrap();
    let p = path.display().to_string();
    let run = |extra: &[&str]| {
        let mut args = vec!["identify", &p, "--torque", "0.08", "--json"];
        args.extend_from_slice(extra);
        let o = hfm(&args);
        assert_ok(&o);
        json_of(&o)
    };
    let squares = run(&[]);
    let huber = run(&["--loss", "huber"]);
    let o = hfm(&[
        "identify",
        &sample("rig_tau0.08.csv"),
        "--torque",
        "0.08",
        "--json",
    ]);
    let clean = json_of(&o);
    let b = |v: &serde_json::Value| f(&v["estimates"][0]["value"]);
    let sd = f(&clean["estimates"][0]["std_error"]);
    // Least squares is pulled off the clean recording's fit; Huber's is not.
    assert!(
        (b(&squares) - b(&clean)).abs() > 3.0 * sd,
        "{} vs {} +- {sd}",
        b(&squares),
        b(&clean)
    );
    assert!(
        (b(&huber) - b(&clean)).abs() < 1.0 * sd,
        "{} vs {} +- {sd}",
        b(&huber),
        b(&clean)
    );
    let found: Vec<u64> = (huber["robust"]["outliers"].as_array().unwrap().iter())
        .map(|o| o["sample"].as_u64().unwrap())
        .collect();
    let expected: Vec<u64> = swapped.iter().map(|&i| i as u64).collect();
    assert_eq!(found, expected);
    assert!((f(&huber["robust"]["rms_inliers"]) / 5e-4 - 1.0).abs() < 0.1);
    assert_eq!(huber["parameters"]["fit"]["loss"], "huber");
    // The human summary lists them too.
    let o = hfm(&["identify", &p, "--torque", "0.08", "--loss", "huber"]);
    assert!(stderr(&o).contains("12 outlier(s)"), "{}", stderr(&o));
}

#[test]
fn a_delay_with_fixed_onsets_is_the_onset() {
    // With --fix-onset the torque acts at the first sample plus the delay:
    // the fitted delay is the recording's onset (30 ms).
    let a = sample("rig_tau0.05.csv");
    let o = hfm(&[
        "identify",
        &a,
        "--torque",
        "0.05",
        "--fix-onset",
        "--fit-delay",
        "--delay",
        "0.01",
        "--json",
    ]);
    assert_ok(&o);
    let v = json_of(&o);
    let d = (v["estimates"].as_array().unwrap().iter())
        .find(|e| e["name"] == "delay")
        .unwrap();
    assert_eq!(d["unit"], "s");
    assert!((f(&d["value"]) - 0.03).abs() < 1e-4, "{d}");
    assert!((f(&v["fitted"]["delay"]) - f(&d["value"])).abs() < 1e-15);
    // Given, not fitted: the onsets start from it.
    let o = hfm(&[
        "identify",
        &a,
        "--torque",
        "0.05",
        "--fix-onset",
        "--delay",
        "0.03",
        "--json",
    ]);
    let v = json_of(&o);
    assert!((f(&v["rms"]) / 5e-4 - 1.0).abs() < 0.1, "{}", v["rms"]);
    let o = hfm(&["identify", &a, "--torque", "0.05", "--fit-delay"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--fix-onset"), "{}", stderr(&o));
    let o = hfm(&["identify", &a, "--torque", "0.05", "--delay", "inf"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).starts_with("error: --delay"), "{}", stderr(&o));
}

#[test]
fn the_report_is_one_self_contained_page_with_its_figures() {
    let (a, b) = (sample("rig_tau0.05.csv"), sample("rig_tau0.08.csv"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let o = hfm(&[
        "identify",
        &a,
        &b,
        "--torque",
        "0.05,0.08",
        "--profile",
        "--cross-validate",
        "--select-links",
        "2,3",
        "--report",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_ok(&o);
    let v = json_of(&o);
    let files: Vec<&str> = (v["report"].as_array().unwrap().iter())
        .map(|f| f.as_str().unwrap())
        .collect();
    assert_eq!(files.len(), 5, "{files:?}");
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    // Self-contained: every figure embedded, nothing fetched.
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 4);
    assert!(!html.contains("http://") && !html.contains("https://") && !html.contains("<script"));
    for needle in [
        "damping",
        "frame_rotation_deg",
        "profile interval",
        "Optimisation trace",
        "Model selection",
        "left out",
        "3 (chosen)",
    ] {
        assert!(html.contains(needle), "{needle}");
    }
    // The profile interval of the JSON is the page's.
    let p = &v["estimates"][0]["profile"];
    assert!(f(&p[0]) < f(&v["estimates"][0]["value"]) && f(&v["estimates"][0]["value"]) < f(&p[1]));
    for png in ["fit.png", "spectrum.png", "correlation.png", "trace.png"] {
        let bytes = std::fs::read(out.join(png)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png}");
    }
    // No staging folder is left behind.
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 5, "{left:?}");
    // An unusable folder is bad input, found before the fit.
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = hfm(&[
        "identify",
        &a,
        "--torque",
        "0.05",
        "--report",
        file.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--report"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
}
