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

#[test]
fn no_plan_exits_3_naming_the_nearest_passage() {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["plan", "--target", "0.3,0", "-o", "p.toml"];
    args.extend(COARSE);
    let o = hfm_in(dir.path(), &args);
    assert_eq!(o.status.code(), Some(3), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no two-segment plan") && err.contains("nearest"),
        "{err}"
    );
    assert!(!dir.path().join("p.toml").exists());
}
