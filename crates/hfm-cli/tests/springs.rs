//! Joint springs on the CLI (`--stiffness`, `--rest-angle`, `[chain]`
//! keys): the flags and the scenario file give the same run, and `hfm plot
//! elastic` draws the coverage against the stiffness.

mod support;

use support::{assert_ok, f, hfm_in, json_of};

/// Joint springs from the flags and from `[chain] stiffness, rest_angle` give
/// the same run, and the JSON reports them under the scenario's chain.
#[test]
fn flags_and_scenario_file_give_the_same_springy_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("springs.toml"),
        "[chain]\nstiffness = [0.0, 0.01, 0.02]\nrest_angle = 0.3\n",
    )
    .unwrap();
    let a = hfm_in(
        d,
        &[
            "simulate",
            "--stiffness",
            "0,0.01,0.02",
            "--rest-angle",
            "0.3",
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
            "springs.toml",
            "--duration",
            "0.3",
            "-o",
            "b.csv",
        ],
    );
    assert_ok(&b);
    let c = hfm_in(d, &["simulate", "--duration", "0.3", "-o", "c.csv"]);
    assert_ok(&c);
    let read = |f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    assert_eq!(read("a.csv"), read("b.csv"));
    assert_ne!(read("a.csv"), read("c.csv"));
    let v = json_of(&a);
    let k: Vec<f64> = v["scenario"]["chain"]["stiffness"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    assert_eq!(k, vec![0.0, 0.01, 0.02]);
    assert_eq!(f(&v["scenario"]["chain"]["rest_angle"]), 0.3);
}

/// `hfm plot elastic` draws the coverage against the stiffness (a small
/// grid), and refuses a stiffness that is not positive before computing.
#[test]
fn plot_elastic_draws_the_coverage_against_the_stiffness() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = hfm_in(
        d,
        &[
            "plot",
            "elastic",
            "--sweep-stiffness",
            "0.01,0.3",
            "--sweep-rest-angle",
            "0,1",
            "--grid",
            "40",
            "-o",
            "e.png",
        ],
    );
    assert_ok(&o);
    assert!(std::fs::metadata(d.join("e.png")).unwrap().len() > 10_000);
    let bad = hfm_in(
        d,
        &[
            "plot",
            "elastic",
            "--sweep-stiffness",
            "0,0.1",
            "-o",
            "bad.png",
        ],
    );
    assert_eq!(bad.status.code(), Some(2), "{bad:?}");
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--sweep-stiffness 0"));
    assert!(!d.join("bad.png").exists());
}
