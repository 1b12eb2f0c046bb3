//! `--obstacle` and `[[obstacle]]` on the commands that simulate among pegs:
//! the flags and the scenario file give the same run, the JSON summary
//! counts the contacts, and the analyses take the pegs.

mod support;

use support::{assert_ok, f, hfm_in, json_of};

#[test]
fn flags_and_scenario_file_give_the_same_run_among_pegs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("pegs.toml"),
        "[[obstacle]]\nx = 0.06\ny = -0.06\nradius = 0.01\n\n[contact]\nrestitution = 0.5\nfriction = 0.2\n",
    )
    .unwrap();
    let a = hfm_in(
        d,
        &[
            "simulate",
            "--obstacle",
            "0.06,-0.06,0.01",
            "--restitution",
            "0.5",
            "--friction",
            "0.2",
            "--duration",
            "0.3",
            "-o",
            "a.csv",
            "--json",
        ],
    );
    assert_ok(&a);
    let b = hfm_in(
        d,
        &[
            "simulate",
            "--scenario",
            "pegs.toml",
            "--duration",
            "0.3",
            "-o",
            "b.csv",
        ],
    );
    assert_ok(&b);
    let (ta, tb) = (
        std::fs::read_to_string(d.join("a.csv")).unwrap(),
        std::fs::read_to_string(d.join("b.csv")).unwrap(),
    );
    assert!(ta
        .lines()
        .next()
        .unwrap()
        .ends_with(",contacts,max_normal_force"));
    assert_eq!(ta, tb);
    let v = json_of(&a);
    assert!(f(&v["summary"]["contacts"]["events"]) >= 1.0, "{v}");
    assert_eq!(f(&v["scenario"]["obstacle"][0]["x"]), 0.06);
    assert_eq!(f(&v["scenario"]["contact"]["restitution"]), 0.5);
    assert_eq!(f(&v["scenario"]["contact"]["friction"]), 0.2);
}

/// A peg in the way changes the sweep's first cycles; one out of reach
/// changes nothing.
#[test]
fn the_sweep_takes_the_pegs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |extra: &[&str]| {
        let mut args = vec!["sweep", "--torques", "0.05,0.2", "--json", "-o", "s.csv"];
        args.extend_from_slice(extra);
        let o = hfm_in(d, &args);
        assert_ok(&o);
        json_of(&o)
    };
    let free = run(&[]);
    let far = run(&["--obstacle", "0.5,0.5,0.01"]);
    let near = run(&["--obstacle", "0.06,-0.06,0.01"]);
    let key = |v: &serde_json::Value| v["paths"].to_string();
    assert_eq!(key(&free), key(&far));
    assert_ne!(key(&free), key(&near));
    assert!(free["parameters"].get("obstacle").is_none());
    assert_eq!(f(&near["parameters"]["obstacle"][0]["radius"]), 0.01);
    assert_eq!(f(&near["parameters"]["contact"]["stiffness"]), 1e7);
}

/// `hfm workspace --obstacle` maps the coverage among a peg: the method
/// among pegs, the share inside the peg, the free-area and robust coverage.
#[test]
fn workspace_among_a_peg_reports_the_free_and_robust_coverage() {
    let dir = tempfile::tempdir().unwrap();
    let out = hfm_in(
        dir.path(),
        &[
            "workspace",
            "--starts",
            "0",
            "--torque-range",
            "0.1,0.3",
            "--grid",
            "60",
            "--rtol",
            "1e-6",
            "--atol",
            "1e-6",
            "--obstacle",
            "-0.012,0.09,0.005",
            "--json",
        ],
    );
    assert_ok(&out);
    let v = json_of(&out);
    assert_eq!(v["method"], "continuous-range-among-pegs", "{v}");
    assert!(!v["symmetry"].as_bool().unwrap());
    // A 5 mm peg in a 0.18 m disk: 0.077 % of it, on a 60-cell grid roughly.
    let blocked = f(&v["blocked_fraction"]);
    assert!(blocked > 0.0 && blocked < 0.003, "{blocked}");
    let set = &v["sets"][0];
    let (c, free, robust) = (
        f(&set["coverage"]),
        f(&set["free_coverage"]),
        f(&set["robust_coverage"]),
    );
    assert!((free - c / (1.0 - blocked)).abs() < 1e-12);
    assert!(robust > 0.0 && robust <= c, "robust {robust} coverage {c}");
    // The free chain's coverage of the same set, and what the peg changes:
    // with - without = opened - shadowed, cell for cell.
    let w = &set["without_pegs"];
    let (free_c, opened, shadowed) = (f(&w["coverage"]), f(&w["opened"]), f(&w["shadowed"]));
    assert!((c - free_c - (opened - shadowed)).abs() < 1e-12, "{w}");
    assert!(opened > 0.0 && shadowed >= 0.0);
    assert!(v["method_description"]
        .as_str()
        .unwrap()
        .contains("among pegs"));
}

/// `hfm reach --obstacle` reaches a target of the free chain's core by
/// folding the chain round a peg; the free chain exits 3 on it.
#[test]
fn reach_among_a_peg_gets_into_the_free_chains_core() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "reach",
        "--target",
        "0,0.03",
        "--torque-range",
        "0.04,0.08",
        "--bracket-count",
        "6",
        "--json",
    ];
    let free = hfm_in(dir.path(), &args);
    assert_eq!(free.status.code(), Some(3));
    assert!(json_of(&free)["unreachable"]["reason"]
        .as_str()
        .unwrap()
        .contains("core"));
    let mut among = args.to_vec();
    among.extend(["--obstacle", "-0.012,0.09,0.005", "-o", "path.csv"]);
    let out = hfm_in(dir.path(), &among);
    assert_ok(&out);
    let v = json_of(&out);
    assert!(v["reachable"].as_bool().unwrap(), "{v}");
    let chosen = &v["chosen"];
    assert!(f(&chosen["radial_miss"]) < 1e-6, "{chosen}");
    assert!(f(&v["parameters"]["obstacle"][0]["radius"]) == 0.005);
    // The chosen path, written to -o, passes the target.
    let csv = std::fs::read_to_string(dir.path().join("path.csv")).unwrap();
    let miss = csv
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            c[1].hypot(c[2] - 0.03)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(miss < 2e-4, "{miss}");
}

/// `hfm pivot`: the free chain against the chain pivoting on a peg at one
/// target (both arms, the ratio of their spreads), a search over peg
/// positions written as CSV and drawn by `hfm plot pivot`, and its exits.
#[test]
fn pivot_compares_the_free_chain_with_a_pivot_and_searches_positions() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = [
        "pivot",
        "--target",
        "-0.07,0.1212",
        "--runs",
        "4",
        "--bracket-count",
        "10",
        "--rtol",
        "1e-6",
        "--atol",
        "1e-6",
        "--json",
    ];
    let mut one = base.to_vec();
    one.extend(["--obstacle", "-0.012,0.09,0.005"]);
    let out = hfm_in(d, &one);
    assert_ok(&out);
    let v = json_of(&out);
    let c = &v["comparison"];
    let (free, pivot) = (&c["free"]["ran"], &c["pivot"]["ran"]);
    assert!(free["approach"]["pivot_onset"].is_null(), "{c}");
    let onset = f(&pivot["approach"]["pivot_onset"]);
    assert!(onset < f(&pivot["approach"]["arrival"]));
    let ratio = f(&pivot["approach"]["nearest_spread"]) / f(&free["approach"]["nearest_spread"]);
    assert_eq!(f(&c["spread_ratio"]), ratio);
    assert_eq!(v["parameters"]["runs"], 4);

    // No peg at all: bad input. A target no pivoting torque serves: exit 3.
    let none = hfm_in(d, &base);
    assert_eq!(none.status.code(), Some(2));
    let mut mirror = one.clone();
    mirror[2] = "0.07,0.1212";
    assert_eq!(hfm_in(d, &mirror).status.code(), Some(3));

    let mut grid = base.to_vec();
    grid.extend([
        "--search",
        "-0.08,-0.04,-0.04,0.0",
        "--search-step",
        "0.04",
        "-o",
        "s.csv",
    ]);
    let out = hfm_in(d, &grid);
    assert!(matches!(out.status.code(), Some(0 | 3)), "{out:?}");
    let v = json_of(&out);
    let trials = v["search"]["trials"].as_array().unwrap();
    let csv = std::fs::read_to_string(d.join("s.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + trials.len());
    assert!(csv.starts_with("x,y,radius,torque,arrival,pivot_onset,"));
    let png = hfm_in(
        d,
        &[
            "plot",
            "pivot",
            "--input",
            "s.csv",
            "--target",
            "-0.07,0.1212",
            "-o",
            "p.png",
        ],
    );
    assert_ok(&png);
    assert!(std::fs::metadata(d.join("p.png")).unwrap().len() > 10_000);
}

/// `hfm paper --future-work` adds the five results as a section of its
/// report and its JSON (small Monte-Carlo and coverage of the paper's part;
/// the future-work part at its presets).
#[test]
fn paper_future_work_adds_its_results() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p");
    let o = hfm_in(
        dir.path(),
        &[
            "paper",
            "--future-work",
            "--runs",
            "4",
            "--seeds",
            "2",
            "--grid",
            "60",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
    );
    assert_ok(&o);
    let v = json_of(&o);
    let fw = &v["future_work"];
    let cov: Vec<f64> = fw["coverage"].as_array().unwrap().iter().map(f).collect();
    // Free, with the peg, robust, opened, shadowed: the peg opens the core.
    assert!(cov[1] > cov[0] && cov[3] > 0.2, "{cov:?}");
    assert!(fw["core_free_reason"].as_str().unwrap().contains("core"));
    assert!(!fw["core_torques"].as_array().unwrap().is_empty());
    assert!(fw["pivot"]["spread_ratio"].as_f64().is_some(), "{fw}");
    assert_eq!(fw["claims"].as_array().unwrap().len(), 5);
    // The extensible study: soft links reach past the rigid reach (0.18 m).
    let ext = fw["extensible"].as_array().unwrap();
    assert_eq!(ext.len(), 3, "{ext:?}");
    assert!(
        f(&ext[0]["disk_radius"]) > 0.25 && f(&ext[2]["disk_radius"]) < 0.2,
        "{ext:?}"
    );
    // The elastic study: straight springs shrink the workspace, the stiffer
    // the more; curled ones (1 rad) enlarge it beyond the limp chain's.
    let el: Vec<(f64, f64, f64)> = fw["elastic"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (f(&e["stiffness"]), f(&e["rest_angle"]), f(&e["coverage"])))
        .collect();
    assert_eq!(el.len(), 5, "{el:?}");
    assert!(
        el[0].2 < cov[0] && el[1].2 < el[0].2 && el[2].2 < el[1].2,
        "{el:?}"
    );
    assert!(el[4].1 == 1.0 && el[4].2 > cov[0], "{el:?}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Future work, tried"));
    assert!(md.contains("| a pivot reduces the uncertainty |"));
    assert!(md.contains("| elastic joints change the workspace |"));
    assert!(md.contains("| extensible links enlarge the workspace |"));
}
