//! The `hfm` binary, run as a user runs it.

use std::collections::HashMap;
use std::f64::consts::TAU;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run `hfm` with `args` in `dir`.
fn hfm_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the hfm binary runs")
}

fn hfm(args: &[&str]) -> Output {
    hfm_in(Path::new(env!("CARGO_MANIFEST_DIR")), args)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_ok(o: &Output) {
    assert!(
        o.status.success(),
        "exit {:?}, stderr: {}",
        o.status.code(),
        stderr(o)
    );
}

/// A CSV as columns by name.
struct Table {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn parse(text: &str) -> Table {
        let mut lines = text.lines();
        let names = lines
            .next()
            .expect("a header")
            .split(',')
            .map(str::to_owned)
            .collect::<Vec<_>>();
        let rows = lines
            .map(|l| {
                let row: Vec<f64> = l
                    .split(',')
                    .map(|v| v.parse().unwrap_or_else(|_| panic!("not a number: {v}")))
                    .collect();
                assert_eq!(row.len(), names.len(), "row {l}");
                row
            })
            .collect();
        Table { names, rows }
    }
    fn col(&self, name: &str) -> Vec<f64> {
        let i = self
            .names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.names));
        self.rows.iter().map(|r| r[i]).collect()
    }
    fn by_name(&self) -> HashMap<&str, Vec<f64>> {
        self.names
            .iter()
            .map(|n| (n.as_str(), self.col(n)))
            .collect()
    }
}

const REFERENCE_ARGS: &[&str] = &[
    "simulate",
    "--links",
    "3",
    "--length",
    "0.06",
    "--mass",
    "0.013",
    "--damping",
    "0.00015",
    "--mass-at",
    "0.5",
    "--torque",
    "0.05",
    "--duration",
    "0.5",
    "--theta0",
    "0.0",
    "--omega0",
    "0.0",
    "--sample-interval",
    "0.001",
];

#[test]
fn matches_the_shared_reference_through_the_cli() {
    let reference = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/reference/n3_default_tau005.csv");
    let Ok(text) = fs::read_to_string(&reference) else {
        eprintln!("{} not found: skipping", reference.display());
        return;
    };
    let want = Table::parse(&text);
    let dir = tempfile::tempdir().unwrap();
    let mut args = REFERENCE_ARGS.to_vec();
    args.extend(["--output", "OUT.csv"]);
    let o = hfm_in(dir.path(), &args);
    assert_ok(&o);
    assert!(
        o.stdout.is_empty(),
        "CSV went to a file, stdout stays empty"
    );
    let got = Table::parse(&fs::read_to_string(dir.path().join("OUT.csv")).unwrap());
    assert_eq!(got.rows.len(), want.rows.len());
    let (g, w) = (got.by_name(), want.by_name());
    for (t1, t2) in g["t"].iter().zip(&w["t"]) {
        assert!((t1 - t2).abs() < 1e-12, "time {t1} vs {t2}");
    }
    let mut pos = 0.0f64;
    for i in 0..want.rows.len() {
        pos = pos.max((g["x"][i] - w["x"][i]).hypot(g["y"][i] - w["y"][i]));
    }
    assert!(pos < 1e-9, "TCP differs from the reference by {pos:e} m");
    for k in 1..=3 {
        let (name, rate) = (format!("theta_{k}"), format!("omega_{k}"));
        for i in 0..want.rows.len() {
            let d = (g[name.as_str()][i] - w[name.as_str()][i]).abs();
            assert!(d < 1e-8, "{name} row {i} differs by {d:e} rad");
            let (a, b) = (g[rate.as_str()][i], w[rate.as_str()][i]);
            assert!(
                (a - b).abs() < 1e-6 * b.abs().max(1.0),
                "{rate} row {i}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn bad_input_exits_2_with_one_line_naming_the_value_and_keeps_the_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.csv");
    fs::write(&out, "precious\n").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--length", "0.06,abc"], "abc"),
        (&["--length", "0.06,-0.01,0.06"], "-0.01"),
        (&["--mass", "0"], "mass[0] = 0"),
        (&["--links", "0"], "N = 0"),
        (&["--theta0", "1,2"], "theta0"),
        (&["--rtol", "-1"], "rtol = -1"),
        (&["--sample-interval", "0"], "sample_interval = 0"),
        (&["--method", "euler"], "euler"),
        (&["--duration", "1", "--until", "first-cycle"], "--until"),
        (&["--max-duration", "3"], "--max-duration"),
        (&["--bogus"], "--bogus"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["simulate", "--output", "keep.csv"];
        args.extend_from_slice(extra);
        let o = hfm_in(dir.path(), &args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{extra:?}: not one line: {err}");
        assert!(err.starts_with("error: "), "{err}");
        assert!(
            err.contains(needle),
            "{extra:?}: {err} does not name {needle}"
        );
        assert!(o.stdout.is_empty());
        assert_eq!(fs::read_to_string(&out).unwrap(), "precious\n", "{extra:?}");
    }
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        1,
        "a temporary file was left behind"
    );
}

#[test]
fn run_time_failure_exits_1_and_keeps_the_output() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("keep.csv"), "precious\n").unwrap();
    let o = hfm_in(
        dir.path(),
        &["simulate", "--max-steps", "10", "--output", "keep.csv"],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("step budget of 10 steps"), "{err}");
    assert_eq!(
        fs::read_to_string(dir.path().join("keep.csv")).unwrap(),
        "precious\n"
    );
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn negative_values_and_lists_parse() {
    let o = hfm(&[
        "simulate",
        "--theta0",
        "-0.5,0.2,-0.1",
        "--omega0",
        "-1",
        "--torque",
        "-0.05",
        "--mass-at",
        "0.4",
        "--duration",
        "0.002",
        "--output",
        "-",
    ]);
    assert_ok(&o);
    let t = Table::parse(&String::from_utf8(o.stdout).unwrap());
    assert_eq!(t.col("theta_1")[0], -0.5);
    assert_eq!(t.col("theta_2")[0], 0.2);
    assert_eq!(t.col("theta_3")[0], -0.1);
    assert_eq!(t.col("omega_2")[0], -1.0);
    assert_eq!(t.col("tau")[0], -0.05);
}

#[test]
fn json_is_exactly_one_document_on_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let o = hfm_in(
        dir.path(),
        &["simulate", "--duration", "0.01", "--json", "-o", "run.csv"],
    );
    assert_ok(&o);
    let v: serde_json::Value =
        serde_json::from_slice(&o.stdout).expect("stdout is one JSON document");
    assert_eq!(v["summary"]["end_reason"], "duration");
    assert_eq!(v["summary"]["end_time"], 0.01);
    assert_eq!(v["summary"]["samples"], 11);
    assert_eq!(v["scenario"]["input"]["torque"], 0.05);
    assert_eq!(v["output"], "run.csv");
    let csv = Table::parse(&fs::read_to_string(dir.path().join("run.csv")).unwrap());
    assert_eq!(csv.rows.len(), 11);

    // The summary needs stdout to itself.
    for args in [
        &["simulate", "--json"][..],
        &["simulate", "--json", "-o", "-"][..],
    ] {
        let o = hfm_in(dir.path(), args);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("--output"), "{}", stderr(&o));
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn csv_goes_to_stdout_with_dash_or_by_default() {
    for args in [
        &["simulate", "--duration", "0.005", "--output", "-"][..],
        &["simulate", "--duration", "0.005"][..],
    ] {
        let o = hfm(args);
        assert_ok(&o);
        let text = String::from_utf8(o.stdout.clone()).unwrap();
        assert!(text.starts_with(
            "t,x,y,r,phi,theta_1,theta_2,theta_3,omega_1,omega_2,omega_3,tau,energy\n"
        ));
        let t = Table::parse(&text);
        assert_eq!(t.col("t"), vec![0.0, 0.001, 0.002, 0.003, 0.004, 0.005]);
        // The human summary goes to stderr.
        assert!(stderr(&o).contains("steps"), "{}", stderr(&o));
    }
}

#[test]
fn scenario_file_then_flags_override_it() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(
        dir.path().join("s.toml"),
        "[chain]\nlinks = 2\nlength = [0.05, 0.07]\nmass = 0.02\n\
         [input]\ntorque = 0.03\n[run]\nduration = 0.004\nsample_interval = 0.002\n",
    )
    .unwrap();
    let o = hfm_in(dir.path(), &["simulate", "--scenario", "s.toml"]);
    assert_ok(&o);
    let t = Table::parse(&String::from_utf8(o.stdout).unwrap());
    assert_eq!(t.names.len(), 5 + 2 * 2 + 2, "two links from the file");
    assert_eq!(t.col("t"), vec![0.0, 0.002, 0.004]);
    assert!((t.col("y")[0] + 0.12).abs() < 1e-15, "the file's lengths");
    assert_eq!(t.col("tau")[0], 0.03);

    let o = hfm_in(
        dir.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--torque",
            "-0.07",
            "--length",
            "0.1",
            "--duration",
            "0.002",
        ],
    );
    assert_ok(&o);
    let t = Table::parse(&String::from_utf8(o.stdout).unwrap());
    assert_eq!(
        t.col("t"),
        vec![0.0, 0.002],
        "--duration overrides the file"
    );
    assert_eq!(t.col("tau")[0], -0.07, "--torque overrides the file");
    assert!(
        (t.col("y")[0] + 0.2).abs() < 1e-15,
        "--length overrides the file"
    );
    assert_eq!(t.names.len(), 11, "the file's link count stays");

    // A bad file: exit 2, one line naming the key.
    fs::write(
        dir.path().join("bad.toml"),
        "[chain]\nlinks = 3\nlenght = 0.06\n",
    )
    .unwrap();
    let o = hfm_in(dir.path(), &["simulate", "--scenario", "bad.toml"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("bad.toml:3:1") && err.contains("lenght"),
        "{err}"
    );
    let o = hfm_in(dir.path(), &["simulate", "--scenario", "missing.toml"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("missing.toml"));
}

#[test]
fn until_first_cycle_ends_after_one_turn() {
    let dir = tempfile::tempdir().unwrap();
    for torque in ["0.05", "-0.05"] {
        let o = hfm_in(
            dir.path(),
            &[
                "simulate",
                "--until",
                "first-cycle",
                "--torque",
                torque,
                "--json",
                "-o",
                "fc.csv",
            ],
        );
        assert_ok(&o);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["summary"]["end_reason"], "first-cycle");
        let sign = torque.parse::<f64>().unwrap().signum();
        let phi_end = v["summary"]["phi_end"].as_f64().unwrap();
        assert!((phi_end - sign * TAU).abs() < 1e-9, "phi_end {phi_end}");
        let t = Table::parse(&fs::read_to_string(dir.path().join("fc.csv")).unwrap());
        let phi = t.col("phi");
        let last = *phi.last().unwrap();
        assert!((last - sign * TAU).abs() < 1e-9, "final phi {last}");
        let end = v["summary"]["end_time"].as_f64().unwrap();
        assert_eq!(*t.col("t").last().unwrap(), end);
        assert!(end < 60.0);
    }
}

#[test]
fn help_states_units_and_defaults() {
    let o = hfm(&["simulate", "--help"]);
    assert_ok(&o);
    let help = String::from_utf8(o.stdout).unwrap();
    for needle in [
        "N m s/rad",
        "rad/s",
        "N m",
        "kg",
        "[default: 3]",
        "[default: 0.06]",
        "[default: 0.013]",
        "1.1e-4..1.8e-4",
    ] {
        assert!(help.contains(needle), "help lacks {needle}");
    }
}

#[test]
fn closed_stdout_is_success() {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(["simulate", "--duration", "5", "--sample-interval", "1e-5"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 16];
    stdout.read_exact(&mut first).unwrap();
    drop(stdout);
    let o = child.wait_with_output().unwrap();
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        stderr(&o)
    );
    assert!(!stderr(&o).contains("error"), "{}", stderr(&o));
}
