//! The `hfm` binary, run as a user runs it.

use std::collections::HashMap;
use std::f64::consts::TAU;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

// The rig tests are their own test binary: tests/rig.rs.
mod support;

use support::{assert_ok, f, hfm, hfm_in, json_of, stderr};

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

#[test]
fn absurd_link_counts_are_bad_input_not_an_allocation_abort() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(
        dir.path().join("big.toml"),
        "[chain]\nlinks = 9999999999999\n",
    )
    .unwrap();
    for args in [
        &[
            "simulate",
            "--links",
            "9999999999999",
            "--duration",
            "0.001",
        ][..],
        &["simulate", "--links", "1000000000", "--duration", "0.001"][..],
        &["simulate", "--scenario", "big.toml", "--duration", "0.001"][..],
        &["export", "--links", "100001", "-o", "chain.xml"][..],
        &["sweep", "--links", "200000"][..],
    ] {
        let o = hfm_in(dir.path(), args);
        assert_one_line_error(&o, 2, "at most 100000 links", &format!("{args:?}"));
    }
    assert!(!dir.path().join("chain.xml").exists());
}

#[test]
fn rig_commands_take_a_closed_stdout_as_success() {
    use std::io::Read;
    use std::process::Stdio;
    // `hfm rig ports | true`: the reader is gone before the listing.
    let mut child = Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(["rig", "ports"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "ports: {:?} {}", o.status, stderr(&o));
    // `hfm rig virtual | head -c 8`: the rig keeps running to its end.
    let mut child = Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(["rig", "virtual", "--duration", "0.3"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 8];
    stdout.read_exact(&mut first).unwrap();
    assert_eq!(&first, b"serial: ");
    drop(stdout);
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "virtual: {:?} {}", o.status, stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
}

// ---- analysis subcommands: sweep, workspace, reach ----

/// stdout as exactly one JSON document.
/// Assert an error exit with one `error:` line on stderr naming `needle`
/// and nothing on stdout.
fn assert_one_line_error(o: &Output, code: i32, needle: &str, what: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "{what}: {err}");
    assert_eq!(err.lines().count(), 1, "{what}: not one line: {err}");
    assert!(err.starts_with("error: "), "{what}: {err}");
    assert!(err.contains(needle), "{what}: {err} does not name {needle}");
}

#[test]
fn sweep_writes_long_csv_with_monotone_cycle_times_and_the_crossing_window() {
    let dir = tempfile::tempdir().unwrap();
    // The defaults: the paper's experimental torques 0.02..0.09 N m, 8 of them.
    let o = hfm_in(dir.path(), &["sweep", "--json", "--output", "paths.csv"]);
    assert_ok(&o);
    let v = json_of(&o);
    let text = fs::read_to_string(dir.path().join("paths.csv")).unwrap();
    assert!(
        text.starts_with("torque,start,t,x,y,r,phi\n"),
        "{}",
        &text[..40]
    );
    let t = Table::parse(&text);
    let (tau, start, time, phi) = (t.col("torque"), t.col("start"), t.col("t"), t.col("phi"));
    assert!(start.iter().all(|&s| s == 0.0));
    let mut torques = tau.clone();
    torques.dedup();
    assert_eq!(torques.len(), 8);
    assert!((torques[0] - 0.02).abs() < 1e-15 && (torques[7] - 0.09).abs() < 1e-15);
    // Per path: time rises from 0, the path ends after one turn.
    let mut ends = Vec::new();
    for &k in &torques {
        let rows: Vec<usize> = (0..tau.len()).filter(|&i| tau[i] == k).collect();
        assert_eq!(time[rows[0]], 0.0);
        assert!(rows.windows(2).all(|w| time[w[1]] > time[w[0]]));
        let last = *rows.last().unwrap();
        assert!(
            (phi[last] - TAU).abs() < 1e-9,
            "phi at the end {}",
            phi[last]
        );
        ends.push(time[last]);
    }
    // More torque, shorter first cycle.
    assert!(ends.windows(2).all(|w| w[1] < w[0]), "{ends:?}");
    let paths = v["paths"].as_array().unwrap();
    assert_eq!(paths.len(), 8);
    for (p, end) in paths.iter().zip(&ends) {
        assert_eq!(p["completed"], true);
        // (serde_json's default float parsing may differ in the last bit.)
        assert!((f(&p["cycle_time"]) - end).abs() < 1e-15, "{p}");
        let r = f(&p["min_radius"]["r"]);
        assert!(r > 0.055 && r < 0.08, "min radius {r}");
        for key in ["t", "phi", "phi_deg", "x", "y"] {
            assert!(p["min_radius"][key].is_number(), "{key}");
        }
    }
    let crossings = v["crossings"].as_array().unwrap();
    assert_eq!(crossings.len(), 7);
    let w = f(&v["non_intersecting_window"]["to_deg"]);
    assert!(w > 150.0 && w < 200.0, "window {w} deg");
    let first = crossings
        .iter()
        .filter_map(|c| c["phi_deg"].as_f64())
        .fold(f64::INFINITY, f64::min);
    assert!((first - w).abs() < 1e-12, "{first} vs {w}");
    assert_eq!(v["non_intersecting_window"]["from_deg"], 0.0);
    assert_eq!(v["parameters"]["starts"][0]["angle_deg"], 0.0);
    assert!((f(&v["parameters"]["crossing_noise"]) - 1.8e-4).abs() < 1e-12);
    assert_eq!(v["parameters"]["torque_set"]["kind"], "range");
    assert!(f(&v["wall_time"]) >= 0.0);
    assert_eq!(v["output"], "paths.csv");
}

#[test]
fn sweep_ranges_may_start_with_a_minus_sign_and_log_spacing_rejects_zero() {
    let o = hfm(&[
        "sweep",
        "--torque-range",
        "-0.3,0.3",
        "--count",
        "4",
        "--starts",
        "-90,90",
        "--json",
    ]);
    assert_ok(&o);
    let v = json_of(&o);
    let torques: Vec<f64> = v["parameters"]["torques"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    assert_eq!(torques.len(), 4);
    assert_eq!(torques[0], -0.3);
    assert!((torques[1] + 0.1).abs() < 1e-12 && (torques[3] - 0.3).abs() < 1e-12);
    assert_eq!(v["paths"].as_array().unwrap().len(), 8);
    assert_eq!(v["parameters"]["starts"][0]["angle_deg"], -90.0);
    // One pair per start and sign.
    assert_eq!(v["crossings"].as_array().unwrap().len(), 4);
    // Without --output no CSV is written and stdout holds only the JSON.
    let o = hfm(&["sweep", "--torques", "-0.05,0.05", "--duration", "0.01"]);
    assert_ok(&o);
    assert!(o.stdout.is_empty());
    assert!(
        stderr(&o).contains("non-intersecting window"),
        "{}",
        stderr(&o)
    );

    let o = hfm(&["sweep", "--torque-range", "-0.3,0.3", "--spacing", "log"]);
    assert_one_line_error(&o, 2, "log", "log spacing over 0");
    assert!(stderr(&o).contains("-0.3,0.3"), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
}

#[test]
fn sweep_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["a.csv", "b.csv"] {
        let o = hfm_in(
            dir.path(),
            &[
                "sweep",
                "--torques",
                "0.05,0.07",
                "--starts",
                "0,180",
                "-o",
                name,
            ],
        );
        assert_ok(&o);
    }
    let a = fs::read(dir.path().join("a.csv")).unwrap();
    assert!(a.len() > 1000);
    assert_eq!(a, fs::read(dir.path().join("b.csv")).unwrap());
}

#[test]
fn workspace_one_start_reports_coverage_as_json_on_stdout_only() {
    let dir = tempfile::tempdir().unwrap();
    let o = hfm_in(
        dir.path(),
        &[
            "workspace",
            "--starts",
            "0",
            "--grid",
            "100",
            "--json",
            "--raster",
            "cart.csv",
            "--polar-raster",
            "polar.csv",
            "--polar-size",
            "20,36",
        ],
    );
    assert_ok(&o);
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    let v = json_of(&o);
    let sets = v["sets"].as_array().unwrap();
    assert_eq!(sets.len(), 1);
    let c = f(&sets[0]["coverage"]);
    // MODEL.md: one start, both torque signs, about 63-67 % (coarse grid here).
    assert!(c > 0.6 && c < 0.72, "coverage {c}");
    assert_eq!(sets[0]["per_start"].as_array().unwrap().len(), 1);
    assert!((f(&sets[0]["per_start"][0]["coverage"]) - c).abs() < 1e-15);
    assert_eq!(v["grid"], 100);
    assert_eq!(v["method"], "continuous-range");
    assert!(v["method_description"].as_str().unwrap().contains("rim"));
    assert_eq!(v["converged"], true);
    assert_eq!(v["symmetry"], true);
    let n = v["torques_evaluated"].as_u64().unwrap() as usize;
    assert!(n >= 16);
    assert_eq!(v["torques"].as_array().unwrap().len(), n);

    let cart = Table::parse(&fs::read_to_string(dir.path().join("cart.csv")).unwrap());
    assert_eq!(cart.names, ["i", "j", "x", "y", "covered"]);
    let covered = cart.col("covered");
    let share = covered.iter().sum::<f64>() / covered.len() as f64;
    assert!((share - c).abs() < 1e-12, "raster {share} vs {c}");
    let r_max = cart
        .col("x")
        .iter()
        .zip(cart.col("y"))
        .map(|(x, y)| x.hypot(y))
        .fold(0.0, f64::max);
    assert!(r_max <= 0.18);
    let polar = Table::parse(&fs::read_to_string(dir.path().join("polar.csv")).unwrap());
    assert_eq!(polar.names, ["r", "phi_deg", "covered"]);
    assert_eq!(polar.rows.len(), 20 * 36);
    assert_eq!(polar.col("phi_deg")[0], 5.0);
}

#[test]
fn workspace_defaults_to_the_three_start_sets_of_fig_4() {
    let o = hfm(&["workspace", "--grid", "100", "--json"]);
    assert_ok(&o);
    let v = json_of(&o);
    let sets = v["sets"].as_array().unwrap();
    assert_eq!(sets.len(), 3);
    let deg = |s: &serde_json::Value| -> Vec<f64> {
        s["starts_deg"].as_array().unwrap().iter().map(f).collect()
    };
    assert_eq!(deg(&sets[0]), [0.0]);
    assert_eq!(deg(&sets[1]), [0.0, 180.0]);
    assert_eq!(deg(&sets[2]), [0.0, 90.0, 180.0, 270.0]);
    let c: Vec<f64> = sets.iter().map(|s| f(&s["coverage"])).collect();
    assert!(c[0] < c[1] && c[1] < c[2], "{c:?}");
    assert!(c[2] > 0.85 && c[2] < 0.95, "{c:?}");
    assert_eq!(sets[2]["per_start"].as_array().unwrap().len(), 4);

    // An explicit list fills only between its paths: less than the range.
    let o = hfm(&[
        "workspace",
        "--starts",
        "0",
        "--grid",
        "100",
        "--torques",
        "-0.09,-0.02,0.02,0.09",
        "--json",
    ]);
    assert_ok(&o);
    let v = json_of(&o);
    assert_eq!(v["method"], "torque-list");
    let list = f(&v["sets"][0]["coverage"]);
    assert!(list > 0.2 && list < c[0], "{list} vs {}", c[0]);
}

/// The first sample of the CSV path of `torque` whose |phi| reaches `deg`.
fn point_on_path(dir: &Path, torque: &str, deg: f64) -> (f64, f64) {
    let o = hfm_in(dir, &["sweep", "--torques", torque, "-o", "one.csv"]);
    assert_ok(&o);
    let t = Table::parse(&fs::read_to_string(dir.join("one.csv")).unwrap());
    let (x, y, phi) = (t.col("x"), t.col("y"), t.col("phi"));
    let i = phi
        .iter()
        .position(|p| p.abs() >= deg.to_radians())
        .unwrap();
    (x[i], y[i])
}

#[test]
fn reach_gives_back_the_torque_of_a_sweep_path_and_verifies_it() {
    let dir = tempfile::tempdir().unwrap();
    for (torque, deg) in [(0.047, 100.0), (-0.08, 140.0)] {
        let (x, y) = point_on_path(dir.path(), &torque.to_string(), deg);
        let target = format!("{x},{y}");
        let o = hfm_in(
            dir.path(),
            &[
                "reach",
                "--target",
                &target,
                "--verify",
                "--json",
                "-o",
                "chosen.csv",
            ],
        );
        assert_ok(&o);
        let v = json_of(&o);
        assert_eq!(v["reachable"], true);
        let sols = v["solutions"].as_array().unwrap();
        assert!(!sols.is_empty());
        let chosen = &v["chosen"];
        let tau = f(&chosen["torque"]);
        assert!(
            (tau - torque).abs() < 1e-3 * torque.abs(),
            "{torque}: chosen {tau}, all {sols:?}"
        );
        // Earliest arrival by default.
        let earliest = sols
            .iter()
            .map(|s| f(&s["time"]))
            .fold(f64::INFINITY, f64::min);
        assert!((f(&chosen["time"]) - earliest).abs() < 1e-15);
        assert!((f(&chosen["phi_deg"]).abs() - deg).abs() < 1.0, "{chosen}");
        assert!(f(&chosen["radial_miss"]) < 1e-6);
        let miss = f(&v["verify"]["miss"]);
        assert!(miss < 1e-4, "verified miss {miss:e} m");
        assert_eq!(v["verify"]["method"], "dop853");
        assert_eq!(v["verify"]["ok"], true);
        let path = Table::parse(&fs::read_to_string(dir.path().join("chosen.csv")).unwrap());
        assert_eq!(path.names, ["t", "x", "y", "r", "phi"]);
        assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    }
}

#[test]
fn reach_parses_negative_targets_and_prefers_as_asked() {
    let o = hfm(&[
        "reach",
        "--target",
        "-0.1,-0.05",
        "--starts",
        "0,180",
        "--prefer",
        "least-torque",
    ]);
    assert_ok(&o);
    assert!(o.stdout.is_empty());
    let err = stderr(&o);
    assert!(err.contains("chosen (least-torque)"), "{err}");
    let o = hfm(&[
        "reach",
        "--target",
        "-0.1,-0.05",
        "--torque-range",
        "-0.3,-0.001",
        "--json",
    ]);
    assert_ok(&o);
    let v = json_of(&o);
    assert_eq!(v["parameters"]["torque_range"][0], -0.3);
    assert!(v["solutions"]
        .as_array()
        .unwrap()
        .iter()
        .all(|s| f(&s["torque"]) < 0.0));
}

#[test]
fn unreachable_target_exits_3_naming_why_and_the_nearest_point() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("keep.csv"), "precious\n").unwrap();
    let o = hfm_in(
        dir.path(),
        &["reach", "--target", "0,0.3", "-o", "keep.csv"],
    );
    assert_one_line_error(&o, 3, "outside the ideal workspace", "0,0.3");
    let err = stderr(&o);
    assert!(err.contains("nearest") && err.contains("0.12"), "{err}");
    assert!(o.stdout.is_empty());
    assert_eq!(
        fs::read_to_string(dir.path().join("keep.csv")).unwrap(),
        "precious\n"
    );
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);

    // With --json the document still goes to stdout.
    let o = hfm(&["reach", "--target", "0,0.3", "--json"]);
    assert_one_line_error(&o, 3, "not reachable", "0,0.3 --json");
    let v = json_of(&o);
    assert_eq!(v["reachable"], false);
    assert!(v["chosen"].is_null());
    assert!((f(&v["unreachable"]["nearest"]["distance"]) - 0.12).abs() < 1e-12);
    assert!(v["unreachable"]["reason"]
        .as_str()
        .unwrap()
        .contains("outside"));

    // Inside the core that no torque of the range bends the chain into.
    let o = hfm(&["reach", "--target", "0.01,0"]);
    assert_one_line_error(&o, 3, "core", "0.01,0");
}

#[test]
fn analysis_bad_input_exits_2_with_one_line_and_keeps_the_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let keep = dir.path().join("keep.csv");
    fs::write(&keep, "precious\n").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["sweep", "-o", "keep.csv", "--torque-range", "0.1"],
            "--torque-range",
        ),
        (
            &["sweep", "-o", "keep.csv", "--torque-range", "0.3,0.1"],
            "0.3,0.1",
        ),
        (&["sweep", "-o", "keep.csv", "--torques", "0.02,abc"], "abc"),
        (
            &[
                "sweep",
                "-o",
                "keep.csv",
                "--torques",
                "0.02",
                "--count",
                "3",
            ],
            "--count",
        ),
        (
            &[
                "sweep",
                "-o",
                "keep.csv",
                "--torque-range",
                "-0.3,0.3",
                "--count",
                "3",
            ],
            "torque 0",
        ),
        (
            &["sweep", "-o", "keep.csv", "--starts", "0", "--theta0", "1"],
            "--theta0",
        ),
        (&["sweep", "-o", "keep.csv", "--starts", "inf"], "inf"),
        (
            &["sweep", "-o", "keep.csv", "--duration", "-1"],
            "--duration -1",
        ),
        (&["sweep", "-o", "keep.csv", "--mass", "0"], "mass[0] = 0"),
        (&["sweep", "-o", "-", "--json"], "--output"),
        (
            &["workspace", "--raster", "keep.csv", "--grid", "3"],
            "--grid 3",
        ),
        (
            &["workspace", "--raster", "keep.csv", "--torques", "0.1,0"],
            "0 N m",
        ),
        (
            &[
                "workspace",
                "--raster",
                "keep.csv",
                "--tolerance-cells",
                "0",
            ],
            "--tolerance-cells",
        ),
        (
            &["workspace", "--raster", "keep.csv", "--polar-size", "10"],
            "--polar-size",
        ),
        (
            &["workspace", "--raster", "-", "--polar-raster", "-"],
            "stdout",
        ),
        (&["reach", "-o", "keep.csv", "--target", "0.1"], "--target"),
        (&["reach", "-o", "keep.csv", "--target", "x,0"], "'x'"),
        (&["reach", "-o", "keep.csv"], "--target"),
        (
            &[
                "reach",
                "-o",
                "keep.csv",
                "--target",
                "0.1,0",
                "--torque-range",
                "0.2,0.1",
            ],
            "0.2,0.1",
        ),
        (
            &[
                "reach", "-o", "keep.csv", "--target", "0.1,0", "--prefer", "latest",
            ],
            "latest",
        ),
        (
            &[
                "reach", "-o", "keep.csv", "--target", "0.1,0", "--rtol", "-1",
            ],
            "rtol = -1",
        ),
    ];
    for (args, needle) in cases {
        let o = hfm_in(dir.path(), args);
        assert_one_line_error(&o, 2, needle, &format!("{args:?}"));
        assert!(o.stdout.is_empty(), "{args:?}");
        assert_eq!(fs::read_to_string(&keep).unwrap(), "precious\n", "{args:?}");
    }
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        1,
        "a temporary file was left behind"
    );
}

#[test]
fn analysis_help_states_units_degrees_and_defaults() {
    for (cmd, needles) in [
        (
            "sweep",
            &[
                "DEGREES",
                "[default: 0.02,0.09",
                "[default: 8]",
                "[default: 600]",
                "N m",
            ][..],
        ),
        (
            "workspace",
            &[
                "DEGREES",
                "[default: -0.3,0.3",
                "[default: 400]",
                "0,90,180,270",
                "LAST",
            ][..],
        ),
        (
            "reach",
            &[
                "DEGREES",
                "[default: -0.3,0.3]",
                "earliest",
                "least-torque",
                "1e-12",
            ][..],
        ),
    ] {
        let o = hfm(&[cmd, "--help"]);
        assert_ok(&o);
        let help = String::from_utf8(o.stdout).unwrap();
        for needle in needles {
            assert!(help.contains(needle), "{cmd} --help lacks {needle}");
        }
    }
}

// ---- control subcommands: control, montecarlo ----

/// A CSV whose cells may be empty (`None`).
fn sparse_csv(text: &str) -> (Vec<String>, Vec<Vec<Option<f64>>>) {
    let mut lines = text.lines();
    let names: Vec<String> = lines
        .next()
        .expect("a header")
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| {
            let row: Vec<Option<f64>> = l
                .split(',')
                .map(|v| {
                    (!v.is_empty())
                        .then(|| v.parse().unwrap_or_else(|_| panic!("not a number: {v}")))
                })
                .collect();
            assert_eq!(row.len(), names.len(), "row {l}");
            row
        })
        .collect();
    (names, rows)
}

const TICK_HEADER: &str = "t,x,y,r,phi,r_desired,error,tau";

#[test]
fn control_without_noise_holds_the_feed_forward_and_prints_only_json() {
    let dir = tempfile::tempdir().unwrap();
    let o = hfm_in(
        dir.path(),
        &[
            "control",
            "--json",
            "-o",
            "closed.csv",
            "--open-output",
            "open.csv",
        ],
    );
    assert_ok(&o);
    assert!(stderr(&o).is_empty(), "stderr: {}", stderr(&o));
    let v = json_of(&o);
    assert_eq!(v["command"], "control");
    let tau0 = f(&v["parameters"]["feed_forward"]["torque"]);
    assert_eq!(tau0, 0.05);
    assert_eq!(v["parameters"]["feed_forward"]["source"], "torque");
    assert_eq!(f(&v["parameters"]["desired_torque"]), tau0);
    assert_eq!(f(&v["parameters"]["pid"]["kp"]), 1.5);
    assert_eq!(v["parameters"]["plant"]["masses"][0], 0.013);
    assert_eq!(v["closed"]["completed"], true);
    for name in ["closed.csv", "open.csv"] {
        let text = fs::read_to_string(dir.path().join(name)).unwrap();
        let (names, rows) = sparse_csv(&text);
        assert_eq!(names.join(","), TICK_HEADER);
        assert_eq!(rows.len() as f64, f(&v["closed"]["ticks"]), "{name}");
        let engaged = rows.iter().filter(|r| r[6].is_some()).count();
        assert!(
            engaged > 5,
            "{name}: the PID engaged on {engaged} ticks only"
        );
        for r in &rows {
            let tau = r[7].unwrap();
            assert!(
                (tau - tau0).abs() <= 1e-6 * tau0,
                "{name}: tau {tau} at t = {:?}",
                r[0]
            );
            if let Some(e) = r[6] {
                assert!(e.abs() < 1e-6, "{name}: error {e} m without noise");
            }
        }
    }
}

#[test]
fn control_switches_paths_better_than_the_open_loop() {
    let dir = tempfile::tempdir().unwrap();
    let o = hfm_in(
        dir.path(),
        &[
            "control",
            "--torque",
            "0.04",
            "--desired-torque",
            "0.06",
            "--json",
            "--open-output",
            "open.csv",
        ],
    );
    assert_ok(&o);
    let v = json_of(&o);
    assert_eq!(f(&v["parameters"]["watch"]["angle_deg"]), 150.0);
    let (closed, open) = (
        f(&v["closed"]["error_at_watch"]),
        f(&v["open"]["error_at_watch"]),
    );
    assert!(
        closed.abs() < open.abs(),
        "closed {closed} m vs open {open} m at 150 deg"
    );
    assert!(f(&v["error_ratio_open_closed"]) > 1.0);
    assert!(v["closed"]["miss_distance"].is_null());
    // The open loop holds its torque; the closed one corrected it.
    let (_, rows) = sparse_csv(&fs::read_to_string(dir.path().join("open.csv")).unwrap());
    assert!(rows.iter().all(|r| r[7] == Some(0.04)));
    assert!(f(&v["closed"]["final_torque"]) > 0.04);
    // People get a table on stderr and nothing on stdout.
    let o = hfm(&["control", "--torque", "0.04", "--desired-torque", "0.06"]);
    assert_ok(&o);
    assert!(o.stdout.is_empty());
    let err = stderr(&o);
    assert!(
        err.contains("error at 150 deg") && err.contains("open / closed"),
        "{err}"
    );
}

#[test]
fn control_at_a_target_takes_the_reach_torque_and_misses_by_little() {
    let o = hfm(&["control", "--target", "0.1,0", "--json"]);
    assert_ok(&o);
    let v = json_of(&o);
    let ff = &v["parameters"]["feed_forward"];
    assert_eq!(ff["source"], "reach");
    let miss = f(&v["closed"]["miss_distance"]);
    assert!(miss < 2e-3, "miss {miss} m");
    assert_eq!(v["parameters"]["watch"]["from"], "target");
    let r = json_of(&hfm(&["reach", "--target", "0.1,0", "--json"]));
    assert_eq!(f(&ff["torque"]), f(&r["chosen"]["torque"]));

    let o = hfm(&["control", "--target", "0,0.3"]);
    assert_one_line_error(&o, 3, "not reachable", "control 0,0.3");
    assert!(o.stdout.is_empty());
    let o = hfm(&["montecarlo", "--runs", "2", "--target", "0.01,0"]);
    assert_one_line_error(&o, 3, "not reachable", "montecarlo 0.01,0");
}

fn hfm_threads(dir: &Path, threads: &str, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .current_dir(dir)
        .output()
        .expect("the hfm binary runs")
}

#[test]
fn montecarlo_is_reproducible_whatever_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mut texts = Vec::new();
    for threads in ["1", "2"] {
        let file = format!("bands{threads}.csv");
        let o = hfm_threads(
            dir.path(),
            threads,
            &[
                "montecarlo",
                "--runs",
                "8",
                "--seed",
                "7",
                "--json",
                "-o",
                &file,
            ],
        );
        assert_ok(&o);
        let v = json_of(&o);
        assert_eq!(v["threads"].as_u64().unwrap().to_string(), threads);
        assert_eq!(v["parameters"]["runs"], 8);
        // The paper's Sec. VI by default.
        assert_eq!(f(&v["parameters"]["uncertainty"]["param_error"]), 0.05);
        assert_eq!(f(&v["parameters"]["uncertainty"]["torque_noise"]), 0.02);
        assert!(f(&v["spread"]["max"]) > 1e-4, "{}", v["spread"]);
        assert_eq!(f(&v["paper"]["max_spread_cm"]), 0.93);
        assert_eq!(v["convergence_angle_deg"]["runs"], 8);
        texts.push(fs::read(dir.path().join(&file)).unwrap());
    }
    assert!(
        texts[0] == texts[1],
        "the bands differ between 1 and 2 threads"
    );
    let t = Table::parse(std::str::from_utf8(&texts[0]).unwrap());
    assert_eq!(t.names.join(","), "phi_deg,mean_x,mean_y,spread");
    let phi = t.col("phi_deg");
    assert!(phi.len() > 300, "{} angles", phi.len());
    assert!(phi.windows(2).all(|w| (w[1] - w[0] - 1.0).abs() < 1e-9));
}

/// A torque so small that the closed loop reverses some runs before the
/// first band angle: the summary says there is no band (it printed a spread
/// of 0.0000 cm and a mean of NaN), and the JSON counts no angle.
#[test]
fn montecarlo_without_an_angle_every_run_reached_says_there_is_no_band() {
    let o = hfm(&[
        "montecarlo",
        "--torque",
        "0.002644449598180248",
        "--runs",
        "20",
    ]);
    assert_ok(&o);
    let text = stderr(&o);
    assert!(text.contains("TCP spread: no band"), "{text}");
    assert!(!text.contains("NaN"), "{text}");
    let j = json_of(&hfm(&[
        "montecarlo",
        "--torque",
        "0.002644449598180248",
        "--runs",
        "20",
        "--json",
    ]));
    assert_eq!(j["spread"]["angles"], 0);
}

#[test]
fn montecarlo_bands_vanish_without_noise_or_parameter_error() {
    let dir = tempfile::tempdir().unwrap();
    for mode in ["closed", "open"] {
        let o = hfm_in(
            dir.path(),
            &[
                "montecarlo",
                "--runs",
                "8",
                "--mode",
                mode,
                "--noise",
                "0",
                "--param-error",
                "0",
                "--json",
                "-o",
                "b.csv",
            ],
        );
        assert_ok(&o);
        let v = json_of(&o);
        assert!(f(&v["spread"]["max"]) < 1e-12, "{mode}: {}", v["spread"]);
        assert_eq!(v["convergence_angle_deg"].is_null(), mode == "open");
        let t = Table::parse(&fs::read_to_string(dir.path().join("b.csv")).unwrap());
        assert!(t.col("spread").iter().all(|&s| s < 1e-12), "{mode}");
    }
    // With a target the miss distances are reported.
    let o = hfm(&["montecarlo", "--runs", "4", "--target", "0.1,0", "--json"]);
    assert_ok(&o);
    let v = json_of(&o);
    assert_eq!(v["miss_distance"]["runs"], 4);
    assert!(f(&v["miss_distance"]["median"]) < 5e-3);
}

#[test]
fn control_bad_input_exits_2_with_one_line_and_keeps_the_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let keep = dir.path().join("keep.csv");
    fs::write(&keep, "precious\n").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["--actuation", "impulse", "--pulse-width", "0.01"],
            "--pulse-width 0.01",
        ),
        (&["--pulse-width", "0.001"], "--actuation impulse"),
        (&["--rate", "-1"], "--rate -1"),
        (&["--kp", "abc"], "abc"),
        (&["--ki", "-1"], "--ki -1"),
        (&["--gains", "best"], "best"),
        (&["--torque", "0"], "--torque 0"),
        (
            &["--torque", "0.04", "--desired-torque", "-0.06"],
            "--desired-torque -0.06",
        ),
        (&["--torque", "0.05", "--target", "0.1,0"], "--target"),
        (&["--target", "0.1"], "--target"),
        (&["--target", "0.1,0", "--watch-deg", "90"], "--watch-deg"),
        (&["--watch-deg", "0"], "--watch-deg 0"),
        (&["--hold-deg", "2"], "--hold-deg 2"),
        (&["--param-error", "1.5"], "--param-error 1.5"),
        (&["--noise", "-0.02"], "--noise -0.02"),
        (&["--mocap-noise", "nan"], "--mocap-noise"),
        (&["--tau-max", "0.01"], "--tau-max"),
        (&["--duration", "0"], "--duration 0"),
        (&["--delay-ticks", "-1"], "--delay-ticks"),
        (&["--mass", "0"], "mass[0] = 0"),
    ];
    let mc_cases: &[(&[&str], &str)] = &[
        (&["--runs", "0"], "--runs 0"),
        (&["--runs", "-2"], "--runs"),
        (&["--phi-step-deg", "0"], "--phi-step-deg 0"),
        (&["--mode", "half"], "half"),
        (&["--mode", "open", "--kp", "2"], "--kp"),
        (&["--engage-deg", "-10"], "--engage-deg"),
        (&["--rate", "-1"], "--rate -1"),
    ];
    for (cmd, list) in [("control", cases), ("montecarlo", mc_cases)] {
        for (extra, needle) in list {
            let mut args = vec![cmd, "-o", "keep.csv"];
            args.extend_from_slice(extra);
            let o = hfm_in(dir.path(), &args);
            assert_one_line_error(&o, 2, needle, &format!("{args:?}"));
            assert!(o.stdout.is_empty(), "{args:?}");
            assert_eq!(fs::read_to_string(&keep).unwrap(), "precious\n", "{args:?}");
        }
    }
    let o = hfm_in(dir.path(), &["control", "--json", "-o", "-"]);
    assert_one_line_error(&o, 2, "--output", "control --json -o -");
    let o = hfm_in(dir.path(), &["control", "-o", "-", "--open-output", "-"]);
    assert_one_line_error(&o, 2, "stdout", "two outputs on stdout");
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        1,
        "a temporary file was left behind"
    );
}

#[test]
fn control_help_states_units_degrees_and_defaults() {
    for (cmd, needles) in [
        (
            "control",
            &[
                "DEGREES",
                "N m/m",
                "N m/(m s)",
                "N m s/m",
                "--gains paper",
                "[default: 0.05]",
                "[default: 250]",
                "[default: 150]",
                "[default: 0.001]",
                "[default: 60",
                "0.04 --desired-torque 0.06",
            ][..],
        ),
        (
            "montecarlo",
            &[
                "DEGREES",
                "[default: 50]",
                "[default: 0.05]",
                "[default: 0.02]",
                "[default: closed]",
                "RAYON_NUM_THREADS",
                "0.93 cm",
                "0.2978 cm",
            ][..],
        ),
    ] {
        let o = hfm(&[cmd, "--help"]);
        assert_ok(&o);
        let help = String::from_utf8(o.stdout).unwrap();
        for needle in needles {
            assert!(help.contains(needle), "{cmd} --help lacks {needle}");
        }
    }
}

// ---- identification and the rope limit: identify, converge ----

/// A sample recording of `examples/recordings/` (see `make_recordings`).
fn sample(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/recordings")
        .join(name)
        .to_str()
        .unwrap()
        .to_owned()
}

fn c3d_sample() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../hfm-io/testdata/tcp_int.c3d")
        .to_str()
        .unwrap()
        .to_owned()
}

/// The estimate `name` of an identify document: (value, std error).
fn estimate(v: &serde_json::Value, name: &str) -> (f64, f64) {
    let e = v["estimates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == name)
        .unwrap_or_else(|| panic!("no estimate {name}: {}", v["estimates"]));
    (f(&e["value"]), e["std_error"].as_f64().unwrap_or(f64::NAN))
}

#[test]
fn identify_recovers_the_sample_recordings_and_writes_a_scenario_simulate_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (sample("rig_tau0.05.csv"), sample("rig_tau0.08.csv"));
    let o = hfm_in(
        dir.path(),
        &[
            "identify",
            &a,
            &b,
            "--torque",
            "0.05,0.08",
            "--json",
            "--scenario-out",
            "fit.toml",
            "--overlay",
            "overlay.csv",
            "--calibration-out",
            "cal.toml",
        ],
    );
    assert_ok(&o);
    assert!(stderr(&o).is_empty(), "no warnings: {}", stderr(&o));
    let v = json_of(&o);
    assert_eq!(v["command"], "identify");
    assert_eq!(v["calibration_out"], "cal.toml");
    // The rig's calibration file holds the fitted frame (to the last ulp:
    // serde_json's default float parser may round the JSON's digits off by one).
    let cal = hfm_io::calibration::read_calibration(dir.path().join("cal.toml")).unwrap();
    let frame = &v["fitted"]["frame"];
    assert!((cal.rotation - f(&frame["rotation_deg"]).to_radians()).abs() < 1e-15);
    assert!((cal.offset[0] - f(&frame["x"])).abs() < 1e-15);
    assert!((cal.offset[1] - f(&frame["y"])).abs() < 1e-15);
    let (damping, se) = estimate(&v, "damping");
    assert!(
        (damping - 1.5e-4).abs() < 0.02 * 1.5e-4,
        "damping {damping:e}"
    );
    assert!(se > 0.0 && se < 1e-6, "standard error {se:e}");
    let (psi, _) = estimate(&v, "frame_rotation_deg");
    assert!((psi - 20.0).abs() < 0.5, "rotation {psi} deg");
    assert!((estimate(&v, "frame_x").0 - 0.31).abs() < 1e-3);
    assert!((estimate(&v, "frame_y").0 + 0.12).abs() < 1e-3);
    assert!((estimate(&v, "onset_0").0 - 0.03).abs() < 2e-3);
    assert!((estimate(&v, "onset_1").0 - 0.045).abs() < 2e-3);
    assert_eq!(v["converged"], true);
    assert_eq!(v["failed"], false);
    assert_eq!(v["warnings"].as_array().unwrap().len(), 0);
    assert!((f(&v["rms"]) - 5e-4).abs() < 0.1 * 5e-4, "rms {}", v["rms"]);
    assert_eq!(v["rms_per_recording"].as_array().unwrap().len(), 2);
    assert_eq!(v["autocorrelation"].as_array().unwrap().len(), 2);
    let names = v["correlation"]["names"].as_array().unwrap();
    let matrix = v["correlation"]["matrix"].as_array().unwrap();
    assert_eq!(names.len(), 6);
    assert_eq!(matrix.len(), 6);
    assert!((f(&matrix[0][0]) - 1.0).abs() < 1e-9);
    assert_eq!(v["recordings"][0]["missing"], 15);
    assert_eq!(v["recordings"][1]["frames"], 600);
    assert_eq!(v["parameters"]["fit"]["frame_guess"]["source"], "grid");

    // The overlay: one row per frame, empty cells where the marker is missing.
    let text = fs::read_to_string(dir.path().join("overlay.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "recording,t,x_measured,y_measured,x_fitted,y_fitted,residual"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 1200);
    assert_eq!(rows.iter().filter(|r| r[2].is_empty()).count(), 15);
    let res: Vec<f64> = rows
        .iter()
        .filter(|r| !r[6].is_empty())
        .map(|r| r[6].parse().unwrap())
        .collect();
    let mean = res.iter().sum::<f64>() / res.len() as f64;
    assert!(mean > 2e-4 && mean < 1e-3, "mean residual {mean}");

    // The scenario file runs and carries the fitted damping.
    let toml = fs::read_to_string(dir.path().join("fit.toml")).unwrap();
    assert!(toml.contains("Not part of a scenario"), "{toml}");
    assert!(toml.contains("damping rate"), "{toml}");
    let o = hfm_in(
        dir.path(),
        &[
            "simulate",
            "--scenario",
            "fit.toml",
            "--json",
            "-o",
            "run.csv",
        ],
    );
    assert_ok(&o);
    let s = json_of(&o);
    assert_eq!(f(&s["scenario"]["chain"]["damping"]), damping);
    assert_eq!(s["scenario"]["input"]["torque"], 0.05);
}

#[test]
fn identify_with_the_torque_column_and_a_table_on_stderr() {
    let (a, b) = (sample("rig_tau0.05.csv"), sample("rig_tau0.08.csv"));
    let o = hfm(&["identify", &a, &b, "--torque-column", "tau", "--json"]);
    assert_ok(&o);
    let v = json_of(&o);
    let (damping, _) = estimate(&v, "damping");
    assert!(
        (damping - 1.5e-4).abs() < 0.02 * 1.5e-4,
        "damping {damping:e}"
    );
    assert!((estimate(&v, "frame_rotation_deg").0 - 20.0).abs() < 0.5);
    assert_eq!(v["parameters"]["fit"]["onsets"], "torque-column");
    assert!(v["estimates"]
        .as_array()
        .unwrap()
        .iter()
        .all(|e| !e["name"].as_str().unwrap().starts_with("onset")));
    assert_eq!(v["recordings"][0]["torque"]["kind"], "column");
    assert_eq!(v["recordings"][1]["torque"]["max"], 0.08);

    // Without --json: nothing on stdout, the table on stderr.
    let o = hfm(&[
        "identify",
        &a,
        "--torque",
        "0.05",
        "--fix-frame",
        "20,0.31,-0.12",
    ]);
    assert_ok(&o);
    assert!(o.stdout.is_empty());
    let err = stderr(&o);
    for needle in [
        "damping",
        "N m s/rad",
        "residual RMS",
        "autocorrelation",
        "converged",
    ] {
        assert!(err.contains(needle), "stderr lacks {needle}: {err}");
    }
    assert!(!err.contains("frame_rotation"), "the frame is fixed: {err}");
}

#[test]
fn identify_warns_on_a_poor_fit_and_fails_only_without_convergence() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("keep.toml"), "precious\n").unwrap();
    let a = sample("rig_tau0.05.csv");
    // A wrong torque: the fit converges to a poor model, warns, exits 0.
    let o = hfm_in(dir.path(), &["identify", &a, "--torque", "0.02", "--json"]);
    assert_ok(&o);
    let v = json_of(&o);
    assert!(f(&v["rms_over_noise"]) > 10.0);
    let err = stderr(&o);
    assert!(err.lines().count() >= 1, "{err}");
    assert!(
        err.lines().all(|l| l.starts_with("warning: ")),
        "only warnings on stderr: {err}"
    );
    assert!(err.contains("residual RMS"), "{err}");
    assert_eq!(v["warnings"].as_array().unwrap().len(), err.lines().count());

    // Not converged and far off: exit 3, one line, outputs kept.
    let o = hfm_in(
        dir.path(),
        &[
            "identify",
            &a,
            "--torque",
            "0.02",
            "--max-iterations",
            "1",
            "--scenario-out",
            "keep.toml",
        ],
    );
    assert_one_line_error(&o, 3, "the fit failed", "--max-iterations 1");
    assert!(stderr(&o).contains("--max-iterations"));
    assert_eq!(
        fs::read_to_string(dir.path().join("keep.toml")).unwrap(),
        "precious\n"
    );
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);

    // Parameters that cannot be told apart: a warning, not a failure.
    let o = hfm(&[
        "identify",
        &a,
        &sample("rig_tau0.08.csv"),
        "--torque",
        "0.05,0.08",
        "--fit-damping-rate",
        "--json",
    ]);
    assert_ok(&o);
    let v = json_of(&o);
    assert!((estimate(&v, "damping").0 - 1.5e-4).abs() < 0.02 * 1.5e-4);
    assert!(
        stderr(&o).contains("warning: the recordings do not identify damping_rate"),
        "{}",
        stderr(&o)
    );
    let rate = (v["estimates"].as_array().unwrap().iter())
        .find(|e| e["name"] == "damping_rate")
        .unwrap();
    assert_eq!(rate["identified"], false);
    assert!(rate["interval"].is_null() && rate["std_error"].is_null());
    assert_eq!(v["unidentified"][0]["parameters"][0], "damping_rate");
    let b = (v["estimates"].as_array().unwrap().iter())
        .find(|e| e["name"] == "damping")
        .unwrap();
    let [lo, hi] = [0, 1].map(|k| b["interval"][k].as_f64().unwrap());
    assert!(lo < 1.5e-4 && 1.5e-4 < hi && v["confidence"] == 0.95, "{b}");
}

#[test]
fn identify_validates_on_held_out_recordings_and_cross_validates() {
    let (a, b) = (sample("rig_tau0.05.csv"), sample("rig_tau0.08.csv"));
    let o = hfm(&[
        "identify",
        &a,
        "--torque",
        "0.05",
        "--validate",
        &b,
        "--validate-torque",
        "0.08",
        "--json",
    ]);
    assert_ok(&o);
    let v = json_of(&o);
    // The sample recordings have 0.5 mm noise and onsets 30 and 45 ms.
    let held = &v["validation"][0];
    assert!(
        (held["rms"].as_f64().unwrap() - 5e-4).abs() < 0.05 * 5e-4,
        "{held}"
    );
    assert!(
        (held["onset"].as_f64().unwrap() - 0.045).abs() < 1e-3,
        "{held}"
    );
    let o = hfm(&[
        "identify",
        &a,
        &b,
        "--torque",
        "0.05,0.08",
        "--cross-validate",
    ]);
    assert_ok(&o);
    let text = stderr(&o);
    assert_eq!(text.matches("left out ").count(), 2, "{text}");
    let o = hfm(&[
        "identify",
        &a,
        &b,
        "--torque",
        "0.05,0.08",
        "--cross-validate",
        "--json",
    ]);
    let v = json_of(&o);
    for f in v["cross_validation"].as_array().unwrap() {
        let rms = f["rms_held_out"].as_f64().unwrap();
        assert!((rms - 5e-4).abs() < 0.05 * 5e-4, "{f}");
    }
    // The sample recordings were made with 3 links: model selection says so.
    let o = hfm(&[
        "identify",
        &a,
        "--torque",
        "0.05",
        "--select-links",
        "2,3,4",
        "--json",
    ]);
    assert_ok(&o);
    let v = json_of(&o);
    assert_eq!(
        v["model_selection"]["chosen"], 3,
        "{}",
        v["model_selection"]
    );
    assert_eq!(v["model_selection"]["models"].as_array().unwrap().len(), 3);
}

#[test]
fn identify_reads_c3d_and_names_a_bad_marker() {
    let c3d = c3d_sample();
    // The C3D's motion is analytic, not a chain's: the fit cannot succeed,
    // but the file is read (200 frames, 8 occluded) and the base markers
    // give the frame's start value.
    let o = hfm(&[
        "identify",
        &c3d,
        "--torque",
        "0.05",
        "--base-markers",
        // The file's triangle is BASE1 (-31, 22) mm, BASE3 (0, -33.5) mm,
        // BASE2 (27, 19) mm: in the rig's convention (origin the first,
        // +x towards the second, the third on the +y side) the order
        // BASE1,BASE3,BASE2.
        "BASE1,BASE3,BASE2",
        "--max-iterations",
        "1",
        "--json",
    ]);
    assert_one_line_error(&o, 3, "the fit failed", "c3d");
    let v = json_of(&o);
    let r = &v["recordings"][0];
    assert_eq!(r["format"], "c3d");
    assert_eq!(r["marker"], "TCP");
    assert_eq!(r["frames"], 200);
    assert_eq!(r["missing"], 8);
    assert_eq!(r["rate"], 1000.0);
    let g = &v["parameters"]["fit"]["frame_guess"];
    assert_eq!(g["source"], "base-markers");
    // Origin: BASE1's mean position (it vibrates by 0.6 mm); +x towards
    // BASE3's, at atan2(-55.5, 31) = -60.8 deg.
    assert!((f(&g["x"]) + 0.031).hypot(f(&g["y"]) - 0.022) < 1e-3, "{g}");
    let rot = (-0.0555f64).atan2(0.031).to_degrees();
    assert!((f(&g["rotation_deg"]) - rot).abs() < 2.0, "{g}");
    assert_eq!(g["base_markers"][2], "BASE2");

    for (args, needle) in [
        (&["--torque", "0.05", "--marker", "NOPE"][..], "`NOPE`"),
        (
            &["--torque", "0.05", "--base-markers", "BASE1,BASE2,NOPE"][..],
            "`NOPE`",
        ),
        (
            &["--torque", "0.05", "--base-markers", "BASE1,BASE2"][..],
            "three labels",
        ),
        // The file's order seen mirrored: BASE3 on the -y side.
        (
            &["--torque", "0.05", "--base-markers", "BASE1,BASE2,BASE3"][..],
            "-y side",
        ),
        (&["--torque-column", "tau"][..], "C3D"),
    ] {
        let mut all = vec!["identify", c3d.as_str()];
        all.extend_from_slice(args);
        let o = hfm(&all);
        assert_one_line_error(&o, 2, needle, &format!("{args:?}"));
        assert!(o.stdout.is_empty());
    }
    let o = hfm(&["identify", &c3d, "--torque", "0.05", "--marker", "NOPE"]);
    assert!(stderr(&o).contains("TCP, BASE1"), "lists the labels");
}

#[test]
fn identify_bad_input_exits_2_with_one_line_and_keeps_the_outputs() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("keep.csv"), "precious\n").unwrap();
    fs::write(dir.path().join("bad.csv"), "t,x,y\n0,0.1,0\n0.001,abc,0\n").unwrap();
    let (a, b) = (sample("rig_tau0.05.csv"), sample("rig_tau0.08.csv"));
    let cases: &[(&[&str], &str)] = &[
        (&[&a, &b, "--torque", "0.05,0.08,0.1"], "one per recording"),
        (&[&a, "--torque", "0.05,abc"], "abc"),
        (&[&a], "--torque"),
        (
            &[&a, "--torque", "0.05", "--torque-column", "tau"],
            "--torque-column",
        ),
        (&["missing.csv", "--torque", "0.05"], "missing.csv"),
        (&["bad.csv", "--torque", "0.05"], "abc"),
        (&[&a, "--torque-column", "torque"], "`torque`"),
        (&[&a, "--torque", "0.05", "--marker", "TIP"], "`TIP`"),
        (
            &[&a, "--torque", "0.05", "--fix-frame", "20,0.3"],
            "--fix-frame",
        ),
        (
            &[
                &a,
                "--torque",
                "0.05",
                "--fix-frame",
                "20,0,0",
                "--base-markers",
                "A,B",
            ],
            "--base-markers",
        ),
        (
            &[&a, "--torque", "0.05", "--expected-noise", "0"],
            "--expected-noise 0",
        ),
        (
            &[&a, "--torque", "0.05", "--max-iterations", "0"],
            "--max-iterations 0",
        ),
        (&[&a, "--torque", "0.05", "--omega0", "1"], "--omega0"),
        (&[&a, "--torque", "0.05", "--units", "cm"], "cm"),
        (&[&a, "--torque", "0.05", "--damping", "0"], "damping"),
        (
            &[&a, "--torque", "0.05", "--json", "--overlay", "-"],
            "--overlay",
        ),
        (&[&a, "--torque", "0.05", "--time-column", "time"], "time"),
    ];
    for (args, needle) in cases {
        let mut all = vec!["identify", "--scenario-out", "keep.csv"];
        all.extend_from_slice(args);
        let o = hfm_in(dir.path(), &all);
        assert_one_line_error(&o, 2, needle, &format!("{args:?}"));
        assert!(o.stdout.is_empty(), "{args:?}");
        assert_eq!(
            fs::read_to_string(dir.path().join("keep.csv")).unwrap(),
            "precious\n",
            "{args:?}"
        );
    }
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        2,
        "a temporary file was left behind"
    );
}

#[test]
fn converge_paths_approach_the_finest_split() {
    let o = hfm(&["converge", "--splits", "10,3,20", "--json"]);
    assert_ok(&o);
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    let v = json_of(&o);
    let p = &v["parameters"];
    assert_eq!(p["rope"]["length"], 0.18);
    assert_eq!(p["rope"]["mass"], 0.039);
    assert_eq!(p["rope"]["base_damping"], 1.5e-4);
    assert_eq!(p["solver"]["rtol"], 1e-7);
    assert_eq!(p["torque"], 0.05);
    assert_eq!(p["duration"], 0.3);
    assert_eq!(p["finest"], 20);
    let rows = v["rows"].as_array().unwrap();
    let links: Vec<u64> = rows.iter().map(|r| r["links"].as_u64().unwrap()).collect();
    assert_eq!(links, vec![3, 10, 20], "sorted");
    let c = f(&p["rope"]["bending_damping"]);
    for r in rows {
        let n = f(&r["links"]);
        assert!((f(&r["inner_damping"]) - c * n / 0.18).abs() < 1e-15);
        assert_eq!(r["base_damping"], 1.5e-4);
        assert!((f(&r["link_length"]) - 0.18 / n).abs() < 1e-15);
    }
    // The 3-link split has the rig's damping on every joint.
    assert!((f(&rows[0]["inner_damping"]) - 1.5e-4).abs() < 1e-15);
    let d: Vec<f64> = rows.iter().map(|r| f(&r["path_distance"])).collect();
    assert_eq!(d[2], 0.0);
    assert!(d[0] > d[1] && d[1] > 0.0, "{d:?}");
    assert!(f(&rows[0]["max_distance"]) >= d[0]);
    assert!(rows.iter().all(|r| r["steps"].as_u64().unwrap() > 0));

    // Without --json: a table on stderr.
    let o = hfm(&["converge", "--splits", "2,3", "--duration", "0.05"]);
    assert_ok(&o);
    assert!(o.stdout.is_empty());
    assert!(stderr(&o).contains("path dist"), "{}", stderr(&o));
}

#[test]
fn converge_fits_a_three_link_model_to_a_rope() {
    let args = [
        "converge",
        "--splits",
        "3,10",
        "--fit-three-links",
        "--recording-links",
        "10",
        "--seed",
        "7",
        "--per-joint",
        "--json",
    ];
    let o = hfm(&args);
    assert_ok(&o);
    let v = json_of(&o);
    let t = &v["three_link_fit"];
    assert_eq!(t["recording"]["links"], 10);
    assert_eq!(t["recording"]["samples"], 301);
    assert_eq!(t["recording"]["noise"], 5e-4);
    assert_eq!(t["start_damping"][0], 1.5e-4);
    let common = &t["common"];
    assert_eq!(common["estimates"][0]["name"], "damping");
    assert_eq!(common["estimates"][0]["unit"], "N m s/rad");
    let b = f(&common["estimates"][0]["value"]);
    assert!(b > 0.0 && b < 1.5e-4, "{b:e}");
    assert_eq!(common["damping"].as_array().unwrap().len(), 3);
    // A 3-link model does not fit a rope to the noise; fitting helps.
    let rms = f(&common["rms"]);
    assert!(rms > 10.0 * 5e-4, "{rms}");
    assert!(rms < f(&t["start_rms"]));
    assert_eq!(t["scan"].as_array().unwrap().len(), 21);
    assert_eq!(t["per_joint"]["estimates"].as_array().unwrap().len(), 3);
    assert!(f(&t["per_joint"]["rms"]) < f(&t["start_rms"]));
    assert!(!common["warnings"].as_array().unwrap().is_empty());
    assert!(stderr(&o).contains("warning: 3-link fit"), "{}", stderr(&o));
    // Seeded: the same recording and fit again.
    let again = json_of(&hfm(&args));
    assert_eq!(again["three_link_fit"]["common"], *common);
}

#[test]
fn converge_bad_input_exits_2_with_one_line() {
    for (args, needle) in [
        (&["--splits", "5"][..], "at least two"),
        (&["--splits", "3,x"][..], "'x'"),
        (&["--splits", "0,3"][..], "'0'"),
        (&["--recording-links", "5"][..], "--fit-three-links"),
        (&["--rope-length", "-1"][..], "--rope-length -1"),
        (&["--bending-damping", "-1"][..], "--bending-damping -1"),
        (&["--fit-three-links", "--noise", "-1"][..], "--noise -1"),
        (
            &["--fit-three-links", "--recording-links", "0"][..],
            "--recording-links 0",
        ),
        (&["--duration", "0"][..], "--duration 0"),
        (&["--rtol", "2"][..], "rtol = 2"),
        (&["--links", "3"][..], "--links"),
    ] {
        let mut all = vec!["converge"];
        all.extend_from_slice(args);
        let o = hfm(&all);
        assert_one_line_error(&o, 2, needle, &format!("{args:?}"));
        assert!(o.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn identify_and_converge_help_state_units_rules_and_defaults() {
    for (cmd, needles) in [
        (
            "identify",
            &[
                "DEGREES",
                "N m s/rad",
                "x-y plane",
                "[default: 0.0005]",
                "[default: 50]",
                "[default: TCP]",
                "[default: damping]",
                "exit 3",
                "10 times",
                "origin = B1",
            ][..],
        ),
        (
            "converge",
            &[
                "[default: 0.18]",
                "[default: 0.039]",
                "[default: 0.00015]",
                "[default: 2,3,5,10,20,50,100]",
                "[default: 30]",
                "[default here: 1e-7",
                "c N / L",
                "--splits",
                "N m^2 s/rad",
            ][..],
        ),
    ] {
        let o = hfm(&[cmd, "--help"]);
        assert_ok(&o);
        let help = String::from_utf8(o.stdout).unwrap();
        for needle in needles {
            assert!(help.contains(needle), "{cmd} --help lacks {needle}");
        }
    }
}

// ---------------------------------------------------------------- paper, plot

const PAPER_FILES: &[&str] = &[
    "fig3_paths.png",
    "fig3_paths.svg",
    "fig4_workspace.png",
    "fig4_workspace.svg",
    "fig6_polar_bands.png",
    "fig6_polar_bands.svg",
    "fig7_polar_paths.png",
    "fig7_polar_paths.svg",
    "fig8_control.png",
    "fig8_control.svg",
    "fig10_snapshots_outer.png",
    "fig10_snapshots_outer.svg",
    "fig11_snapshots_inner.png",
    "fig11_snapshots_inner.svg",
    "fig_fit.png",
    "fig_fit.svg",
    "animation.gif",
    "report.md",
];

/// The one paper run of the suite: every file, the claims table, the JSON summary.
#[test]
fn paper_writes_every_figure_and_the_claims_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("new").join("paper");
    let o = hfm(&["paper", "--out", out.to_str().unwrap(), "--json"]);
    assert_ok(&o);
    for f in PAPER_FILES {
        let len = fs::metadata(out.join(f))
            .unwrap_or_else(|e| panic!("{f}: {e}"))
            .len();
        assert!(len > 0, "{f} is empty");
    }
    // Nothing left behind of the temporary directory.
    let extra: Vec<_> = fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| !PAPER_FILES.contains(&n.as_str()))
        .collect();
    assert!(extra.is_empty(), "unexpected files {extra:?}");
    let svg = fs::read_to_string(out.join("fig3_paths.svg")).unwrap();
    assert!(svg.contains("First-cycle TCP paths"), "no title in the SVG");
    for f in ["fig4_workspace.svg", "fig8_control.svg", "fig_fit.svg"] {
        assert!(fs::read_to_string(out.join(f)).unwrap().contains("<text"));
    }
    let md = fs::read_to_string(out.join("report.md")).unwrap();
    for row in [
        "| claim | paper | hfm |",
        "| constant-torque paths do not intersect (first half-turn) | Fig. 3",
        "| coverage, four start configurations, torque in [-0.3, 0.3] N m | about 84 % |",
        "| coverage, one start, both rotation directions | 61.9 % |",
        "| reachable radii over 0..180 deg for 0.02-0.09 N m | 6 to 16 cm |",
        "| closed loop closes after | about 130 deg |",
        "| TCP spread over 50 runs: max / mean | 0.93 cm (6.11 % of length) / 0.2978 cm |",
        "![](fig3_paths.png)",
        "Wall time:",
        "hfm 0.1.0",
    ] {
        assert!(md.contains(row), "report.md lacks {row:?}:\n{md}");
    }
    let j = json_of(&o);
    assert_eq!(j["command"], "paper");
    assert_eq!(j["claims"].as_array().unwrap().len(), 6);
    assert_eq!(j["files"].as_array().unwrap().len(), PAPER_FILES.len());
    assert!(f(&j["wall_time"]) > 0.0);
    // Progress on stderr, one line per step without a terminal: nine
    // computations, then nine figures drawn.
    let e = stderr(&o);
    assert!(e.contains("paper [1/18] fig3:"), "{e}");
    assert!(e.contains("paper [10/18] drew fig3_paths"), "{e}");
    assert!(e.contains("paper [18/18] drew fig_fit"), "{e}");
}

#[test]
fn plot_paths_runs_or_reads_a_sweep_csv() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("x.svg");
    let o = hfm(&[
        "plot",
        "paths",
        "--torques",
        "0.02,0.05,0.09",
        "--output",
        svg.to_str().unwrap(),
    ]);
    assert_ok(&o);
    let text = fs::read_to_string(&svg).unwrap();
    assert!(text.contains("First-cycle TCP paths") && text.contains("0.09 N m"));

    let csv = dir.path().join("family.csv");
    assert_ok(&hfm(&[
        "sweep",
        "--torques",
        "0.03,0.06",
        "-o",
        csv.to_str().unwrap(),
    ]));
    let png = dir.path().join("family.png");
    let o = hfm(&[
        "plot",
        "paths",
        "--input",
        csv.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_ok(&o);
    assert!(fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    assert!(stderr(&o).contains("2 paths"), "{}", stderr(&o));
}

#[test]
fn plot_workspace_reads_a_raster_and_fit_reads_an_overlay() {
    let dir = tempfile::tempdir().unwrap();
    let raster = dir.path().join("cart.csv");
    assert_ok(&hfm(&[
        "workspace",
        "--starts",
        "0",
        "--grid",
        "60",
        "--raster",
        raster.to_str().unwrap(),
    ]));
    let svg = dir.path().join("ws.svg");
    let o = hfm(&[
        "plot",
        "workspace",
        "--input",
        raster.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_ok(&o);
    assert!(stderr(&o).contains("coverage"), "{}", stderr(&o));

    let overlay = dir.path().join("overlay.csv");
    fs::write(
        &overlay,
        "recording,t,x_measured,y_measured,x_fitted,y_fitted,residual\n\
         0,0,0,-0.18,0,-0.18,0\n0,0.01,0.01,-0.179,0.011,-0.179,0.001\n\
         0,0.02,,,0.02,-0.178,\n1,0,0,-0.18,0,-0.18,0\n1,0.01,0.02,-0.17,0.02,-0.171,0.001\n",
    )
    .unwrap();
    let png = dir.path().join("fit.png");
    let o = hfm(&[
        "plot",
        "fit",
        "--input",
        overlay.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_ok(&o);
    assert!(stderr(&o).contains("2 recordings"), "{}", stderr(&o));
}

#[test]
fn plot_bad_kind_extension_or_input_exits_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_owned();
    assert_one_line_error(
        &hfm(&["plot", "histogram", "-o", &p("a.png")]),
        2,
        "histogram",
        "bad kind",
    );
    assert_one_line_error(
        &hfm(&["plot", "paths", "-o", &p("a.jpg")]),
        2,
        "jpg",
        "bad extension",
    );
    assert_one_line_error(
        &hfm(&["plot", "animation", "-o", &p("a.png")]),
        2,
        ".gif",
        "animation needs a gif",
    );
    assert_one_line_error(
        &hfm(&[
            "plot",
            "paths",
            "--input",
            &p("missing.csv"),
            "-o",
            &p("a.svg"),
        ]),
        2,
        "missing.csv",
        "missing input",
    );
    assert_one_line_error(
        &hfm(&["plot", "snapshots", "-o", &p("a.svg")]),
        2,
        "--target",
        "snapshots without a target",
    );
    // control --input needs a torque column.
    fs::write(
        dir.path().join("no_tau.csv"),
        "t,x,y,phi\n0,0,-0.18,0\n0.004,0,-0.18,0\n",
    )
    .unwrap();
    assert_one_line_error(
        &hfm(&[
            "plot",
            "control",
            "--input",
            &p("no_tau.csv"),
            "-o",
            &p("a.svg"),
        ]),
        2,
        "torque column",
        "control log without torque",
    );
    assert!(!dir.path().join("a.svg").exists() && !dir.path().join("a.jpg").exists());
}

#[test]
fn plot_control_reads_the_csv_of_hfm_control() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("closed.csv");
    let o = hfm(&["control", "--target=0.12,0", "-o", csv.to_str().unwrap()]);
    assert_ok(&o);
    let png = dir.path().join("closed.png");
    let o = hfm(&[
        "plot",
        "control",
        "--input",
        csv.to_str().unwrap(),
        "--target=0.12,0",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_ok(&o);
    assert!(fs::metadata(&png).unwrap().len() > 10_000);
}

#[test]
fn plot_animation_writes_a_gif_and_a_frame_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let o = hfm_in(
        dir.path(),
        &[
            "plot",
            "animation",
            "-o",
            "chain.gif",
            "--frames",
            "4",
            "--frames-dir",
            "frames",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let gif = fs::read(dir.path().join("chain.gif")).unwrap();
    assert!(gif.starts_with(b"GIF8"), "not a GIF");
    for k in 0..4 {
        let png = fs::read(dir.path().join(format!("frames/frame_{k:04}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "frame {k} is not a PNG");
    }
    assert!(!dir.path().join("frames/frame_0004.png").exists());
}

#[test]
fn export_writes_mjcf_and_urdf() {
    let dir = tempfile::tempdir().unwrap();
    let o = hfm_in(dir.path(), &["export", "-o", "rig.urdf", "--links", "4"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let urdf = fs::read_to_string(dir.path().join("rig.urdf")).unwrap();
    assert_eq!(urdf.matches("type=\"continuous\"").count(), 4);
    let o = hfm(&["export", "--format", "mjcf", "--torque", "-0.05"]);
    assert!(o.status.success());
    let xml = String::from_utf8(o.stdout).unwrap();
    assert!(xml.contains("<mujoco") && xml.contains("ctrl=\"-0.05\""));
    let o = hfm(&["export", "--links", "0"]);
    assert_eq!(o.status.code(), Some(2));
}

/// Issue 14: `plot paths -o nodir/f.png` failed after the computation with
/// exit 1 and a backend error without the path; `plot animation
/// --frames-dir FILE` likewise. Now exit 2, one line naming the path or the
/// flag, before any computation (checked with a run that would take long:
/// 400 torques), and nothing is left behind.
#[test]
fn plot_unusable_output_paths_exit_2_before_computing() {
    let dir = tempfile::tempdir().unwrap();
    let o = hfm_in(
        dir.path(),
        &["plot", "paths", "--count", "400", "-o", "nodir/f.png"],
    );
    assert_one_line_error(&o, 2, "nodir/f.png", "missing folder");
    fs::create_dir(dir.path().join("adir.svg")).unwrap();
    let o = hfm_in(
        dir.path(),
        &["plot", "paths", "--count", "400", "-o", "adir.svg"],
    );
    assert_one_line_error(&o, 2, "adir.svg", "a directory");
    fs::write(dir.path().join("file"), "keep").unwrap();
    let o = hfm_in(
        dir.path(),
        &["plot", "animation", "-o", "a.gif", "--frames-dir", "file"],
    );
    assert_one_line_error(&o, 2, "--frames-dir file", "frames-dir is a file");
    // No temporary file or partial figure left behind.
    let mut left: Vec<String> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["adir.svg", "file"]);
    assert_eq!(fs::read_to_string(dir.path().join("file")).unwrap(), "keep");
}

/// Issue 14: a sweep CSV with NaN or inf rows was drawn and reported as
/// "wrote f.png" (exit 0); now exit 2 naming the file, the line and the column.
#[test]
fn plot_paths_input_with_nan_or_inf_exits_2_naming_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    for (cell, col) in [("NaN", "x"), ("inf", "x"), ("-inf", "x")] {
        fs::write(
            dir.path().join("bad.csv"),
            format!(
                "torque,start,t,x,y,r,phi\n0.05,0,0,0,-0.18,0.18,0\n0.05,0,0.01,{cell},-0.17,0.17,0.1\n"
            ),
        )
        .unwrap();
        let o = hfm_in(
            dir.path(),
            &["plot", "paths", "--input", "bad.csv", "-o", "f.png"],
        );
        assert_one_line_error(&o, 2, &format!("bad.csv: line 3, column {col}"), cell);
        assert!(!dir.path().join("f.png").exists());
    }
}

/// Issue 14: `hfm plot KIND --help` printed every kind's flags (130 lines).
#[test]
fn plot_kind_help_lists_only_its_own_flags() {
    let help = |kind: &str| {
        let o = hfm(&["plot", kind, "--help"]);
        assert_ok(&o);
        String::from_utf8(o.stdout).unwrap()
    };
    let paths = help("paths");
    assert!(paths.contains("--torques") && paths.contains("--torque-range"));
    for other in [
        "--frames",
        "--grid",
        "--desired-torque",
        "--runs",
        "--target",
    ] {
        assert!(!paths.contains(other), "paths --help lists {other}");
    }
    let anim = help("animation");
    assert!(anim.contains("--frames-dir") && anim.contains("--torque "));
    for other in ["--torques", "--grid", "--input", "--runs", "--target"] {
        assert!(!anim.contains(other), "animation --help lists {other}");
    }
    let ws = help("workspace");
    assert!(
        ws.contains("--grid") && ws.contains("[default: 400]"),
        "{ws}"
    );
    assert!(!ws.contains("--start "), "workspace has fixed starts");
    assert_ne!(paths.lines().count(), anim.lines().count());
}

/// Issue 14: `plot control --input run.csv` printed the torque ticks 0.0044
/// twice and listed "applied (noisy)", a line it does not draw (the file
/// has one torque column). Read back from the SVG: the labels of each axis
/// are distinct numbers, and the legend names only what is drawn.
#[test]
fn plot_control_input_has_distinct_ticks_and_only_drawn_legend_entries() {
    let dir = tempfile::tempdir().unwrap();
    assert_ok(&hfm_in(
        dir.path(),
        &["control", "--target=0.12,0", "-o", "closed.csv"],
    ));
    let o = hfm_in(
        dir.path(),
        &[
            "plot",
            "control",
            "--input",
            "closed.csv",
            "--target=0.12,0",
            "-o",
            "c.svg",
        ],
    );
    assert_ok(&o);
    let svg = fs::read_to_string(dir.path().join("c.svg")).unwrap();
    // Every <text> with its x, anchor and content.
    let mut axes: std::collections::BTreeMap<(String, String), Vec<String>> = Default::default();
    for t in svg.split("<text").skip(1) {
        let attr = |name: &str| {
            t.find(&format!(" {name}=\""))
                .map(|i| {
                    let a = i + name.len() + 3;
                    t[a..a + t[a..].find('"').unwrap()].to_owned()
                })
                .unwrap_or_default()
        };
        let body = t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()].trim();
        if body.parse::<f64>().is_ok() && attr("text-anchor") == "end" {
            axes.entry((attr("x"), attr("text-anchor")))
                .or_default()
                .push(body.to_owned());
        }
    }
    assert!(axes.len() >= 2, "y axes found: {axes:?}");
    for (k, labels) in &axes {
        let mut seen = std::collections::HashSet::new();
        for l in labels {
            assert!(
                seen.insert(l),
                "axis at x = {} repeats {l}: {labels:?}",
                k.0
            );
        }
    }
    assert!(
        !svg.contains("applied (noisy)"),
        "legend lists an undrawn line"
    );
    assert!(svg.contains("closed loop") && svg.contains("desired"));
}

/// Issue 14: plot's messages printed raw floats (`-0.02000000000000001`);
/// they use hfm's one number format.
#[test]
fn plot_messages_use_the_short_number_format() {
    let dir = tempfile::tempdir().unwrap();
    let o = hfm_in(
        dir.path(),
        &["plot", "snapshots", "--target", "0.1,0", "-o", "s.svg"],
    );
    assert_ok(&o);
    let e = stderr(&o);
    let torque = e
        .split("(torque ")
        .nth(1)
        .and_then(|r| r.split(" N m").next())
        .unwrap_or_else(|| panic!("{e}"));
    let digits = torque.trim_start_matches('-').replace('.', "");
    assert!(digits.trim_start_matches('0').len() <= 7, "{e}");
    let o = hfm_in(
        dir.path(),
        &["plot", "animation", "--torque", "-inf", "-o", "a.gif"],
    );
    assert_one_line_error(&o, 2, "--torque -inf", "infinite torque");
}
