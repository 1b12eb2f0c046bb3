//! `hfm plan`: a two-segment plan through a point of the unreachable core,
//! its JSON (`segments`, `passage_time`, `miss_distance`), its plan file
//! and `hfm simulate --plan` playing it; no plan exits 3 naming the nearest
//! passage.

mod support;

use support::{assert_ok, f, hfm_in, json_of};

const COARSE: [&str; 6] = [
    "--first-grid",
    "4",
    "--switch-step",
    "0.04",
    "--max-switch",
    "0.12",
];

#[test]
fn a_plan_reaches_the_core_and_is_written_as_a_plan_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let reach = hfm_in(d, &["reach", "--target", "0,0.03"]);
    assert_eq!(
        reach.status.code(),
        Some(3),
        "no constant torque: {reach:?}"
    );
    let mut args = vec!["plan", "--target", "0,0.03", "--json", "-o", "p.toml"];
    args.extend(COARSE);
    let o = hfm_in(d, &args);
    assert_ok(&o);
    let v = json_of(&o);
    assert_eq!(v["reachable"], true);
    let segs = v["segments"].as_array().unwrap();
    assert_eq!(segs.len(), 2);
    assert_eq!(f(&segs[0]["start"]), 0.0);
    assert_eq!(f(&segs[0]["end"]), f(&segs[1]["start"]));
    assert!(f(&segs[1]["end"]) == f(&v["passage_time"]));
    for s in segs {
        assert!(f(&s["torque"]).abs() <= 0.3);
    }
    assert!(f(&v["miss_distance"]) < 1e-8, "{v}");
    let text = std::fs::read_to_string(d.join("p.toml")).unwrap();
    let plan = hfm_io::plan::parse_plan(&text, "p.toml").unwrap();
    assert_eq!(plan.segments.len(), 2);
    assert_eq!(plan.segments[1].torque, f(&segs[1]["torque"]));
    // `hfm simulate --plan` plays it: at the passage time the TCP is at the target.
    let t = format!("{}", f(&v["passage_time"]));
    let run = hfm_in(
        d,
        &[
            "simulate",
            "--plan",
            "p.toml",
            "--duration",
            &t,
            "--rtol",
            "1e-10",
            "--atol",
            "1e-10",
            "--json",
            "-o",
            "run.csv",
        ],
    );
    assert_ok(&run);
    let r = json_of(&run);
    let end = &r["summary"]["tcp_end"];
    let miss = f(&end[0]).hypot(f(&end[1]) - 0.03);
    assert!(
        miss < 1e-6,
        "the played plan ends {miss:e} m from the target"
    );
    assert_eq!(r["plan"]["segments"].as_array().unwrap().len(), 2);
}

/// A search too small for the motor axis (small positive torques, one
/// switch, two second torques) is exit 3 naming the nearest passage; a
/// target outside the ideal disk is exit 3 at once, saying so; neither
/// writes the plan file.
#[test]
fn no_plan_exits_3_naming_the_nearest_passage() {
    let dir = tempfile::tempdir().unwrap();
    let small = [
        "plan",
        "--target",
        "0,0",
        "-o",
        "p.toml",
        "--first-grid",
        "2",
        "--switch-step",
        "0.04",
        "--max-switch",
        "0.04",
        "--bracket-count",
        "2",
        "--torque-range",
        "0,0.02",
    ];
    let o = hfm_in(dir.path(), &small);
    assert_eq!(o.status.code(), Some(3), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no 2-segment plan") && err.contains("nearest passage"),
        "{err}"
    );
    assert!(!dir.path().join("p.toml").exists());
    let mut args = vec!["plan", "--target", "0.3,0", "-o", "p.toml"];
    args.extend(COARSE);
    let o = hfm_in(dir.path(), &args);
    assert_eq!(o.status.code(), Some(3), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("outside the ideal workspace"), "{err}");
    assert!(!dir.path().join("p.toml").exists());
}

const MAP: [&str; 12] = [
    "workspace",
    "--segments",
    "2",
    "--starts",
    "0",
    "--grid",
    "60",
    "--first-grid",
    "3",
    "--switch-step",
    "0.04",
    "--max-switch",
];

/// `hfm workspace --segments 2`: the two-segment map contains the constant
/// torques' (reported beside it) and reaches the cells around the motor
/// axis; its raster is written with the cells it reports.
#[test]
fn the_two_segment_map_reports_and_writes_its_raster() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut args = MAP.to_vec();
    args.extend(["0.08", "--json", "--raster", "map.csv"]);
    let o = hfm_in(d, &args);
    assert_ok(&o);
    let v = json_of(&o);
    let set = &v["sets"][0];
    let (k2, k1) = (f(&set["coverage"]), f(&set["single"]));
    assert!(k2 > k1 + 0.2 && k2 <= 1.0, "{v}");
    assert!(f(&set["core_radius"]) < 0.01 && f(&set["single_core_radius"]) > 0.04);
    assert_eq!(v["shape"]["segments"], 2);
    assert_eq!(v["switch_states"], 6);
    // One start, K = 1 alone: the same figure as `hfm workspace`.
    let one = hfm_in(d, &["workspace", "--starts", "0", "--grid", "60", "--json"]);
    assert_ok(&one);
    assert_eq!(f(&json_of(&one)["sets"][0]["coverage"]), k1);
    let csv = std::fs::read_to_string(d.join("map.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    let covered = rows.iter().filter(|r| r.ends_with(",1")).count();
    assert!((covered as f64 / rows.len() as f64 - k2).abs() < 1e-12);
}

#[test]
fn bad_plan_map_flags_exit_2_naming_the_flag() {
    let cases: [(&[&str], &str); 4] = [
        (&["workspace", "--segments", "4"], "--segments 4"),
        (&["workspace", "--first-grid", "3"], "add --segments 2 or 3"),
        (
            &["workspace", "--segments", "2", "--torques", "-0.1,0.1"],
            "--torque-range, not --torques",
        ),
        (
            &["workspace", "--segments", "2", "--switch-step", "0.05"],
            "--switch-step 0.05",
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (args, says) in cases {
        let o = hfm_in(dir.path(), args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {o:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `hfm plan --runs N`: the chosen plan's Monte Carlo in the JSON, the same
/// under the same seed; `--closed` without `--runs` is refused.
#[test]
fn the_plans_monte_carlo_is_reported_and_seeded() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut args = vec![
        "plan", "--target", "0,0.03", "--json", "--runs", "6", "--seed", "2",
    ];
    args.extend(COARSE);
    let (a, b) = (hfm_in(d, &args), hfm_in(d, &args));
    assert_ok(&a);
    let (va, vb) = (json_of(&a), json_of(&b));
    let m = &va["monte_carlo"];
    assert_eq!(m, &vb["monte_carlo"]);
    assert_eq!(m["closed"], false);
    assert_eq!(m["distances"].as_array().unwrap().len(), 6);
    assert!(f(&m["spread"]) > 0.0 && f(&m["max_distance"]) < 0.05, "{m}");
    let o = hfm_in(d, &["plan", "--target", "0,0.03", "--closed"]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
}

/// `hfm plot plan` draws a plan file (PNG and SVG); a missing plan file
/// and a bad --until exit 2 without writing.
#[test]
fn a_plan_is_drawn_beside_its_torque() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("p.toml"),
        "[[segments]]\nstart = 0.0\nend = 0.08\ntorque = 0.1\n\n\
         [[segments]]\nstart = 0.08\nend = 0.2\ntorque = -0.2\n",
    )
    .unwrap();
    for out in ["p.png", "p.svg"] {
        let o = hfm_in(
            d,
            &[
                "plot", "plan", "--plan", "p.toml", "--target", "0,0.03", "-o", out,
            ],
        );
        assert_ok(&o);
        let bytes = std::fs::read(d.join(out)).unwrap();
        assert!(bytes.len() > 1000);
    }
    for (args, says) in [
        (vec!["--plan", "none.toml"], "--plan"),
        (vec!["--plan", "p.toml", "--until", "-1"], "--until -1"),
    ] {
        let mut all = vec!["plot", "plan", "-o", "bad.png"];
        all.extend(args);
        let o = hfm_in(d, &all);
        assert_eq!(o.status.code(), Some(2), "{o:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(says));
        assert!(!d.join("bad.png").exists());
    }
}

/// `hfm control --plan`: the plan as the feed-forward, closed beside open
/// loop. Without error or noise both pass the point the nominal plan
/// passes; with them both are reported from the same plant; the tick
/// CSVs are written; bad input is exit 2, named, with nothing written.
#[test]
fn control_plays_a_plan_closed_and_open_loop() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("p.toml"),
        "[[segments]]\nstart = 0.0\nend = 0.08\ntorque = 0.1\n\n\
         [[segments]]\nstart = 0.08\nend = 0.2\ntorque = -0.2\n",
    )
    .unwrap();
    // The point the nominal plan passes at 0.15 s (hfm simulate --plan).
    let o = hfm_in(
        d,
        &[
            "simulate",
            "--plan",
            "p.toml",
            "--duration",
            "0.15",
            "-o",
            "nominal.csv",
        ],
    );
    assert_ok(&o);
    let text = std::fs::read_to_string(d.join("nominal.csv")).unwrap();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .take(3)
        .map(|v| v.parse().unwrap())
        .collect();
    let target = format!("{},{}", last[1], last[2]);
    let o = hfm_in(
        d,
        &[
            "control",
            "--plan",
            "p.toml",
            "--target",
            &target,
            "--json",
            "-o",
            "closed.csv",
            "--open-output",
            "open.csv",
        ],
    );
    assert_ok(&o);
    let j = json_of(&o);
    assert!(
        (f(&j["passage_time"]) - 0.15).abs() < 2e-3,
        "{}",
        j["passage_time"]
    );
    for side in ["closed", "open"] {
        assert!(f(&j[side]["miss_distance"]) < 1e-4, "{side}: {}", j[side]);
    }
    let ticks = std::fs::read_to_string(d.join("closed.csv")).unwrap();
    assert!(ticks.starts_with("t,x,y,r,phi,r_desired,error,tau\n"));
    assert_eq!(
        ticks.lines().count() as u64,
        j["closed"]["ticks"].as_u64().unwrap() + 1
    );
    assert!(d.join("open.csv").exists());
    let o = hfm_in(
        d,
        &[
            "control",
            "--plan",
            "p.toml",
            "--target",
            &target,
            "--param-error",
            "0.05",
            "--noise",
            "0.02",
            "--seed",
            "3",
            "--json",
        ],
    );
    assert_ok(&o);
    let j = json_of(&o);
    assert!(f(&j["open"]["miss_distance"]) > 1e-4, "{}", j["open"]);
    assert_ne!(j["parameters"]["plant"]["masses"][0], 0.013);
    for (args, says) in [
        (vec!["--plan", "p.toml"], "--target"),
        (
            vec![
                "--plan",
                "p.toml",
                "--target",
                "0,0.03",
                "--tau-max",
                "0.15",
            ],
            "--plan",
        ),
        (vec!["--plan", "none.toml", "--target", "0,0.03"], "--plan"),
        (
            vec!["--plan", "p.toml", "--target", "0,0.03", "--torque", "0.1"],
            "--torque",
        ),
    ] {
        let mut all = vec!["control", "-o", "bad.csv"];
        all.extend(args);
        let o = hfm_in(d, &all);
        assert_eq!(o.status.code(), Some(2), "{o:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(says), "{o:?}");
        assert!(!d.join("bad.csv").exists());
    }
}

/// `--max-speed`: plans passing faster are dropped; none left is exit 3
/// saying the slowest speed found; a bad bound is exit 2 naming the flag.
#[test]
fn a_speed_bound_on_the_passage() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut args = vec!["plan", "--target", "0,0.03", "--json", "--all"];
    args.extend(COARSE);
    let o = hfm_in(d, &args);
    assert_ok(&o);
    let all = json_of(&o);
    let slowest = (all["plans"].as_array().unwrap().iter())
        .map(|p| f(&p["speed"]))
        .fold(f64::INFINITY, f64::min);
    let bound = format!("{}", 1.5 * slowest);
    let mut with = args.clone();
    with.extend(["--max-speed", &bound]);
    let o = hfm_in(d, &with);
    assert_ok(&o);
    let j = json_of(&o);
    for p in j["plans"].as_array().unwrap() {
        assert!(f(&p["speed"]) <= 1.5 * slowest);
    }
    let low = format!("{}", 0.5 * slowest);
    let mut none = args.clone();
    none.extend(["--max-speed", &low]);
    let o = hfm_in(d, &none);
    assert_eq!(o.status.code(), Some(3), "{o:?}");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("speed bound"),
        "{o:?}"
    );
    let mut bad = args.clone();
    bad.extend(["--max-speed", "-1"]);
    let o = hfm_in(d, &bad);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--max-speed"),
        "{o:?}"
    );
}

/// The deepening horizon: the default search reports the horizon it stopped
/// at and the same first plan as `--all` (which reports none), `--horizon`
/// keeps the plans passing before it, and a bad horizon or both flags are
/// exit 2 naming the flag.
#[test]
fn the_horizon_of_the_search() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |extra: &[&str]| coarse_plan(d, extra);
    let deep = json_of(&run(&[]));
    let all = json_of(&run(&["--all"]));
    let h = f(&deep["horizon"]);
    assert!(all["horizon"].is_null(), "{}", all["horizon"]);
    assert_eq!(deep["segments"][0], all["segments"][0]);
    assert!((f(&deep["passage_time"]) - f(&all["passage_time"])).abs() < 1e-8);
    assert!(deep["plans"].as_array().unwrap().len() <= all["plans"].as_array().unwrap().len());
    assert!((deep["plans"].as_array().unwrap().iter()).all(|p| f(&p["passage_time"]) <= h));
    let fixed = json_of(&run(&["--horizon", "0.3"]));
    assert_eq!(f(&fixed["horizon"]), 0.3);
    assert!((fixed["plans"].as_array().unwrap().iter()).all(|p| f(&p["passage_time"]) <= 0.3));
    for (bad, says) in [
        (vec!["--horizon", "-1"], "--horizon"),
        (vec!["--horizon", "0.3", "--all"], "--all"),
    ] {
        let o = run(&bad);
        assert_eq!(o.status.code(), Some(2), "{o:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(says), "{o:?}");
    }
}

/// `--tune-gains`: the JSON names the scales tried, their medians and the
/// gains chosen, and the Monte Carlo is that of the chosen scale (the same
/// as `--closed` alone when the default scale 1 wins, else different);
/// without `--closed` it is exit 2 naming the flag.
#[test]
fn tracking_gains_are_tuned_per_plan() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut args = vec![
        "plan",
        "--target",
        "0,0.03",
        "--objective",
        "peak",
        "--json",
        "--runs",
        "12",
        "--closed",
    ];
    args.extend(COARSE);
    let plain = json_of(&hfm_in(d, &args));
    assert!(plain["gain_tuning"].is_null());
    let mut tuned_args = args.clone();
    tuned_args.push("--tune-gains");
    let o = hfm_in(d, &tuned_args);
    assert_ok(&o);
    let tuned = json_of(&o);
    let g = &tuned["gain_tuning"];
    let scales = g["scales"].as_array().unwrap();
    let medians = g["medians"].as_array().unwrap();
    assert_eq!(scales.len(), medians.len());
    let scale = f(&g["scale"]);
    let least = medians.iter().map(f).fold(f64::INFINITY, f64::min);
    let at = scales.iter().position(|s| f(s) == scale).unwrap();
    assert_eq!(f(&medians[at]), least);
    assert!((f(&g["gains"]["kp"]) - 1.5 * scale).abs() < 1e-12, "{g}");
    let same = tuned["monte_carlo"] == plain["monte_carlo"];
    assert_eq!(same, scale == 1.0, "scale {scale}");
    let mut open = args.clone();
    open.retain(|a| *a != "--closed");
    open.push("--tune-gains");
    let o = hfm_in(d, &open);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--closed"),
        "{o:?}"
    );
}

/// `--max-path-speed`: every plan kept has its top speed under the bound;
/// below every plan's it is exit 3 naming the bound; a bad one is exit 2.
#[test]
fn a_speed_bound_along_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |extra: &[&str]| coarse_plan(d, extra);
    let o = run(&["--max-path-speed", "20"]);
    assert_ok(&o);
    let j = json_of(&o);
    assert_eq!(f(&j["parameters"]["max_path_speed"]), 20.0);
    let plans = j["plans"].as_array().unwrap();
    assert!(!plans.is_empty());
    for p in plans {
        assert!(f(&p["top_speed"]) <= 20.0 && f(&p["top_speed"]) >= f(&p["speed"]));
    }
    let o = run(&["--max-path-speed", "0.5"]);
    assert_eq!(o.status.code(), Some(3), "{o:?}");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("path's speed bound"),
        "{o:?}"
    );
    let o = run(&["--max-path-speed", "-2"]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--max-path-speed"),
        "{o:?}"
    );
}

/// `--segments 4 --grid-segments 2`: four-segment plans continued from the
/// two-segment grid, the chosen one passing within 1e-8 m re-simulated;
/// sizes out of range are exit 2 naming the flag.
#[test]
fn plans_of_more_segments_than_the_grid() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |extra: &[&str]| coarse_plan(d, extra);
    let o = run(&[
        "--segments",
        "4",
        "--grid-segments",
        "2",
        "--objective",
        "speed",
    ]);
    assert_ok(&o);
    let j = json_of(&o);
    assert_eq!(j["segments"].as_array().unwrap().len(), 4);
    assert_eq!(j["parameters"]["grid_segments"], 2);
    assert!(f(&j["miss_distance"]) < 1e-8, "{}", j["miss_distance"]);
    for (bad, says) in [
        (vec!["--segments", "9"], "--segments"),
        (
            vec!["--segments", "4", "--grid-segments", "4"],
            "--grid-segments",
        ),
    ] {
        let o = run(&bad);
        assert_eq!(o.status.code(), Some(2), "{o:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(says), "{o:?}");
    }
}

/// `--ramp`: the chosen plan's switch is a staircase of ramp/tick segments
/// on the control grid passing within 1e-8 m re-simulated; a ramp off the
/// grid is exit 2 naming the flag.
#[test]
fn ramped_switches() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |extra: &[&str]| coarse_plan(d, extra);
    let o = run(&["--ramp", "0.02"]);
    assert_ok(&o);
    let j = json_of(&o);
    assert_eq!(j["segments"].as_array().unwrap().len(), 6);
    assert_eq!(f(&j["parameters"]["ramp"]), 0.02);
    assert!(f(&j["miss_distance"]) < 1e-8, "{}", j["miss_distance"]);
    let o = run(&["--ramp", "0.005"]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--ramp"),
        "{o:?}"
    );
}

/// `hfm plan --target 0,0.03 --json` with the coarse search and `extra`
/// flags, in `d`.
fn coarse_plan(d: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["plan", "--target", "0,0.03", "--json"];
    args.extend(COARSE);
    args.extend(extra);
    hfm_in(d, &args)
}
