//! `hfm design`: the design of the paper's rig measures what `hfm
//! workspace`, `hfm sweep` and `hfm montecarlo` measure on that rig, and a
//! design's torques follow its torque limit.

mod support;

use support::{assert_ok, hfm, json_of};

fn run(args: &[&str]) -> serde_json::Value {
    let o = hfm(args);
    assert_ok(&o);
    json_of(&o)
}

#[test]
fn the_papers_rig_as_a_design_measures_what_the_other_commands_measure() {
    // 3 links of 0.06 m and 0.013 kg, the paper's damping: the paper's rig.
    let d = run(&[
        "design",
        "--links",
        "3",
        "--profile",
        "uniform",
        "--runs",
        "6",
        "--seed",
        "4",
        "--json",
    ]);
    let row = &d["rows"][0];
    let ws = run(&[
        "workspace",
        "--grid",
        "100",
        "--max-torques",
        "400",
        "--json",
    ]);
    for (k, name) in [
        (0, "coverage"),
        (1, "coverage_two_starts"),
        (2, "coverage_four_starts"),
    ] {
        assert_eq!(row[name], ws["sets"][k]["coverage"], "{name}");
    }
    let sweep = run(&["sweep", "--json"]);
    assert_eq!(
        row["window_deg"],
        sweep["non_intersecting_window"]["to_deg"]
    );
    let mc = run(&["montecarlo", "--runs", "6", "--seed", "4", "--json"]);
    assert_eq!(row["spread"], mc["spread"]["max"]);
    assert_eq!(row["mean_spread"], mc["spread"]["mean"]);
    assert_eq!(row["feed_forward"], 0.05);
}

#[test]
fn a_designs_torques_scale_with_its_torque_limit() {
    // Half the limit: the sweep's torques and the feed-forward halve (the
    // paper's 0.02..0.09 and 0.05 N m times 0.15 / 0.3).
    let d = run(&[
        "design",
        "--links",
        "3",
        "--profile",
        "uniform",
        "--torque-limit",
        "0.15",
        "--runs",
        "4",
        "--json",
    ]);
    let row = &d["rows"][0];
    assert_eq!(row["feed_forward"], 0.025);
    let sweep = run(&["sweep", "--torque-range", "0.01,0.045", "--json"]);
    assert_eq!(
        row["window_deg"],
        sweep["non_intersecting_window"]["to_deg"]
    );
    let ws = run(&[
        "workspace",
        "--grid",
        "100",
        "--max-torques",
        "400",
        "--torque-range",
        "-0.15,0.15",
        "--json",
    ]);
    assert_eq!(row["coverage"], ws["sets"][0]["coverage"]);
}

#[test]
fn the_pareto_figure_is_written_and_a_bad_one_refused_before_the_study() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = support::hfm_in(
        d,
        &[
            "design",
            "--links",
            "2,3",
            "--profile",
            "uniform",
            "--runs",
            "3",
            "--figure",
            "front.png",
        ],
    );
    assert_ok(&o);
    assert_eq!(&std::fs::read(d.join("front.png")).unwrap()[1..4], b"PNG");
    let o = support::hfm_in(d, &["design", "--figure", "front.txt"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(support::stderr(&o).contains("--figure front.txt"));
    let o = support::hfm_in(
        d,
        &[
            "design", "--shard", "0/2", "-o", "p.json", "--figure", "f.svg",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(!d.join("p.json").exists());
}

#[test]
fn a_grid_file_is_the_flags_and_a_flag_replaces_its_value() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("study.toml"),
        "links = [2, 3]\nprofile = [\"uniform\", \"tip-heavy\"]\nruns = 3\ncoverage_grid = 40\n",
    )
    .unwrap();
    let rows = |o: &std::process::Output| {
        assert_ok(o);
        json_of(o)["rows"].clone()
    };
    let file = rows(&support::hfm_in(
        d,
        &["design", "--grid", "study.toml", "--json"],
    ));
    let flags = rows(&support::hfm_in(
        d,
        &[
            "design",
            "--links",
            "2,3",
            "--profile",
            "uniform,tip-heavy",
            "--runs",
            "3",
            "--coverage-grid",
            "40",
            "--json",
        ],
    ));
    assert_eq!(file, flags);
    let replaced = rows(&support::hfm_in(
        d,
        &["design", "--grid", "study.toml", "--links", "2", "--json"],
    ));
    assert_eq!(replaced.as_array().unwrap().len(), 2);
    std::fs::write(d.join("bad.toml"), "links = [2]\nlink = [3]\n").unwrap();
    let o = support::hfm_in(d, &["design", "--grid", "bad.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let e = support::stderr(&o);
    assert!(e.contains("bad.toml:2") && e.contains("link"), "{e}");
}
