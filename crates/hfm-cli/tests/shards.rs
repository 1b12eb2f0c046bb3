//! `--shard I/N` and `hfm merge`: a study run in parts on any number of
//! processes and merged reports what the whole run reports, the same JSON
//! and the same output file, every number bit for bit; and a merge of parts
//! that are not one whole study is refused by name.

mod support;

use std::path::Path;
use support::{assert_ok, hfm_in, json_of, stderr};

/// The summary without what says how it ran (time, threads, output name).
fn figures(mut v: serde_json::Value) -> serde_json::Value {
    let o = v.as_object_mut().unwrap();
    for k in ["wall_time", "threads", "output"] {
        o.remove(k);
    }
    // A map names its raster among its outputs.
    if let Some(outputs) = o.get_mut("outputs").and_then(|x| x.as_object_mut()) {
        outputs.remove("raster");
    }
    v
}

/// Run `args` whole and in `count` shards, merge, and compare.
fn merged_is_whole(dir: &Path, args: &[&str], count: usize) {
    let whole_out = dir.join("whole.csv");
    let mut whole_args = args.to_vec();
    whole_args.extend(["-o", whole_out.to_str().unwrap(), "--json"]);
    let whole = hfm_in(dir, &whole_args);
    assert_ok(&whole);
    let mut parts = Vec::new();
    // The shards run in reverse order; the merge takes them in any order.
    for i in (0..count).rev() {
        let part = format!("part-{i}-of-{count}.json");
        let shard = format!("{i}/{count}");
        let mut a = args.to_vec();
        a.extend(["--shard", &shard, "-o", &part]);
        let o = hfm_in(dir, &a);
        assert_ok(&o);
        assert!(
            stderr(&o).contains(&format!("shard {shard}")),
            "{}",
            stderr(&o)
        );
        parts.push(part);
    }
    let mut m: Vec<&str> = vec!["merge"];
    m.extend(parts.iter().map(String::as_str));
    m.extend(["-o", "merged.csv", "--json"]);
    let merged = hfm_in(dir, &m);
    assert_ok(&merged);
    assert_eq!(
        figures(json_of(&merged)),
        figures(json_of(&whole)),
        "{args:?} in {count} shards"
    );
    assert_eq!(
        std::fs::read(dir.join("merged.csv")).unwrap(),
        std::fs::read(&whole_out).unwrap(),
        "{args:?} in {count} shards: the CSV"
    );
}

#[test]
fn a_sharded_monte_carlo_study_merges_into_the_whole_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    // The paper's closed loop with a target (approach figures), 13 runs:
    // shards of unequal size, and more shards than some have runs.
    let args = [
        "montecarlo",
        "--runs",
        "13",
        "--target",
        "0.1,0",
        "--seed",
        "7",
    ];
    for count in [1, 2, 5, 16] {
        merged_is_whole(dir.path(), &args, count);
    }
    merged_is_whole(
        dir.path(),
        &["montecarlo", "--mode", "open", "--runs", "6"],
        3,
    );
}

#[test]
fn a_sharded_sweep_merges_into_the_whole_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    // Two starts (items across starts), the crossings between paths of
    // different shards, and the paths CSV.
    let args = ["sweep", "--starts", "0,90", "--count", "5"];
    for count in [2, 3, 11] {
        merged_is_whole(dir.path(), &args, count);
    }
}

#[test]
fn a_sharded_workspace_map_merges_into_the_whole_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    // A bent start: a family per torque sign, one per shard or both in one;
    // the merge writes the raster (-o) and the polar raster of the parts'
    // command line.
    let args = [
        "workspace",
        "--grid",
        "80",
        "--theta0",
        "0.2,0.5,-0.3",
        "--polar-raster",
        "polar.csv",
    ];
    merged_is_whole(dir.path(), &args, 2);
    let polar = std::fs::read(dir.path().join("polar.csv")).unwrap();
    merged_is_whole(dir.path(), &args, 3);
    assert_eq!(std::fs::read(dir.path().join("polar.csv")).unwrap(), polar);
    // The paper's start sets: one family (rotated and mirrored).
    merged_is_whole(dir.path(), &["workspace", "--grid", "60"], 2);
    // Among pegs: the families among them and the free chain's (what the
    // pegs open and shadow); a list of torques, as paths among pegs cost far
    // more than free ones.
    let pegs = [
        "workspace",
        "--grid",
        "40",
        "--starts",
        "0",
        "--obstacle",
        "0.1,-0.1,0.015",
        "--torques",
        "-0.3,-0.1,0.1,0.3",
    ];
    merged_is_whole(dir.path(), &pegs, 3);
    // Maps of torque plans are not split, and say so.
    let a = [
        "workspace",
        "--grid",
        "40",
        "--segments",
        "2",
        "--shard",
        "0/2",
        "-o",
        "p.json",
    ];
    let o = hfm_in(dir.path(), &a);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--shard"), "{}", stderr(&o));
}

#[test]
fn a_sharded_batch_of_reach_targets_merges_into_the_whole_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    // Reachable and unreachable targets (in the disk and out of it), with
    // the independent check; the table as CSV.
    std::fs::write(
        dir.path().join("targets.csv"),
        "x,y\n0.05,-0.1\n0.05,0.1\n0.6,0\n-0.1,-0.05\n0.02,-0.12\n",
    )
    .unwrap();
    let args = ["reach", "--targets", "targets.csv", "--verify"];
    for count in [2, 3, 7] {
        merged_is_whole(dir.path(), &args, count);
    }
    // Repeated --target, and one target (its chosen path as the CSV).
    let two = ["reach", "--target", "0.05,-0.1", "--target", "-0.1,-0.05"];
    merged_is_whole(dir.path(), &two, 2);
    merged_is_whole(dir.path(), &["reach", "--target", "0.05,-0.1"], 2);
    // A file that changed between the shards and the merge is refused.
    let o = hfm_in(
        dir.path(),
        &[
            "reach",
            "--targets",
            "targets.csv",
            "--shard",
            "0/1",
            "-o",
            "p.json",
        ],
    );
    assert_ok(&o);
    std::fs::write(dir.path().join("targets.csv"), "x,y\n0.05,-0.1\n").unwrap();
    let o = hfm_in(dir.path(), &["merge", "p.json"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("other inputs"), "{}", stderr(&o));
}

#[test]
fn a_sharded_design_study_merges_into_the_whole_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "design",
        "--links",
        "2,3",
        "--profile",
        "uniform,tip-heavy",
        "--damping",
        "1e-4,3e-4",
        "--runs",
        "4",
        "--coverage-grid",
        "40",
    ];
    for count in [1, 3, 9] {
        merged_is_whole(dir.path(), &args, count);
    }
}

#[test]
fn the_design_study_names_a_bad_grid_value_by_its_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (args, says) in [
        (vec!["--links", "0"], "--links"),
        (vec!["--links", "-2"], "--links"),
        (vec!["--total-mass", "-0.1"], "--total-mass"),
        (vec!["--damping", "nan"], "--damping"),
        (vec!["--profile", "heavy"], "--profile"),
        (vec!["--runs", "1"], "--runs"),
        (vec!["--target", "0.1"], "--target"),
        (vec!["--coverage-grid", "3"], "--coverage-grid"),
    ] {
        let mut a = vec!["design"];
        a.extend(&args);
        a.extend(["-o", "d.csv"]);
        let o = hfm_in(dir.path(), &a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!dir.path().join("d.csv").exists());
    }
}

/// examples/slurm: the job array's shard arithmetic with a fake Slurm (an
/// array numbered from 10, four tasks), then its merge step.
#[test]
fn the_slurm_job_array_example_shards_and_merges_the_whole_study() {
    let dir = tempfile::tempdir().unwrap();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/slurm");
    let study = "montecarlo --runs 9 --seed 3";
    let bash = |script: &str, env: &[(&str, String)]| {
        let o = std::process::Command::new("bash")
            .arg(examples.join(script))
            .current_dir(dir.path())
            .env("HFM", env!("CARGO_BIN_EXE_hfm"))
            .env("HFM_ARGS", study)
            .envs(env.iter().map(|(k, v)| (*k, v.as_str())))
            .output()
            .unwrap();
        assert_ok(&o);
    };
    for task in 10..14 {
        bash(
            "montecarlo.sbatch",
            &[
                ("SLURM_ARRAY_TASK_ID", task.to_string()),
                ("SLURM_ARRAY_TASK_MIN", "10".into()),
                ("SLURM_ARRAY_TASK_COUNT", "4".into()),
            ],
        );
    }
    for shard in 0..4 {
        let part = dir.path().join(format!("parts/part-{shard}.json"));
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&part).unwrap()).unwrap();
        assert_eq!(v["shard"], serde_json::json!({"index": shard, "count": 4}));
    }
    bash("merge.sbatch", &[]);
    let merged: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).unwrap()).unwrap();
    let whole_args: Vec<&str> = study
        .split(' ')
        .chain(["--json", "-o", "whole.csv"])
        .collect();
    let whole = hfm_in(dir.path(), &whole_args);
    assert_ok(&whole);
    assert_eq!(figures(merged), figures(json_of(&whole)));
    assert_eq!(
        std::fs::read(dir.path().join("bands.csv")).unwrap(),
        std::fs::read(dir.path().join("whole.csv")).unwrap()
    );
}

#[test]
fn parts_that_are_not_one_whole_study_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), "[chain]\ndamping = 0.0002\n").unwrap();
    for i in 0..3 {
        let (shard, part) = (format!("{i}/3"), format!("p{i}.json"));
        let o = hfm_in(
            d,
            &[
                "montecarlo",
                "--runs",
                "6",
                "--scenario",
                "s.toml",
                "--shard",
                &shard,
                "-o",
                &part,
            ],
        );
        assert_ok(&o);
    }
    let o = hfm_in(
        d,
        &[
            "montecarlo",
            "--runs",
            "7",
            "--shard",
            "1/3",
            "-o",
            "other.json",
        ],
    );
    assert_ok(&o);
    let refused = |args: &[&str], says: &str| {
        let o = hfm_in(d, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(says), "{args:?}: {e}");
        assert_eq!(e.lines().count(), 1, "one line: {e}");
        assert!(!d.join("out.csv").exists(), "{args:?} wrote its output");
    };
    refused(
        &["merge", "p0.json", "p2.json", "-o", "out.csv"],
        "1 of the 3 shards is missing: 1/3",
    );
    refused(
        &[
            "merge", "p0.json", "p1.json", "p1.json", "p2.json", "-o", "out.csv",
        ],
        "shard 1/3 is given twice",
    );
    refused(
        &["merge", "p0.json", "other.json", "p2.json", "-o", "out.csv"],
        "parts of different studies",
    );
    refused(&["merge", "p0.json", "s.toml"], "s.toml: not a part file");
    refused(
        &["merge", "p0.json", "none.json"],
        "none.json: cannot read it",
    );
    // The scenario changed after the shards ran: the merge would mix studies.
    std::fs::write(d.join("s.toml"), "[chain]\ndamping = 0.0003\n").unwrap();
    refused(
        &["merge", "p0.json", "p1.json", "p2.json", "-o", "out.csv"],
        "computed from other inputs",
    );
    // The shard flag itself.
    refused(&["montecarlo", "--shard", "3/3", "-o", "x.json"], "--shard");
    refused(
        &["montecarlo", "--shard", "-1/3", "-o", "x.json"],
        "--shard",
    );
    refused(
        &["montecarlo", "--shard", "1/3"],
        "--shard writes its part to --output FILE",
    );
    refused(
        &[
            "merge",
            "p0.json",
            "p1.json",
            "p2.json",
            "-o",
            "/no/such/dir/out.csv",
        ],
        "/no/such/dir",
    );
}
