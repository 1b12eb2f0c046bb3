//! Extensible links on the CLI (`--axial-stiffness`, `--axial-damping`,
//! `[chain]` keys): `hfm simulate` runs them and writes the extensions, the
//! flags and the scenario file give the same run, `hfm export` writes slide
//! joints, `hfm reach` finds targets past the rigid reach, every other
//! command refuses them (exit 2, naming the flag's field), and bad values
//! are named.

mod support;

use support::{assert_ok, f, hfm, hfm_in, json_of, stderr};

/// The CSV of an extensible run: the extensions and their rates after the
/// angles and the rates; the TCP is `sum (L_k + s_k) u_k`, and the links
/// stretch outward under the centrifugal load (s > 0).
#[test]
fn simulate_writes_the_extensions() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = hfm_in(
        d,
        &[
            "simulate",
            "--axial-stiffness",
            "300",
            "--axial-damping",
            "0.05",
            "--torque",
            "0.1",
            "--duration",
            "0.3",
            "-o",
            "a.csv",
            "--json",
        ],
    );
    assert_ok(&o);
    let v = json_of(&o);
    assert_eq!(f(&v["scenario"]["chain"]["axial_stiffness"]), 300.0);
    let text = std::fs::read_to_string(d.join("a.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x,y,r,phi,theta_1,theta_2,theta_3,s_1,s_2,s_3,omega_1,omega_2,omega_3,\
         sdot_1,sdot_2,sdot_3,tau,energy"
    );
    let last: Vec<f64> = lines
        .last()
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    let (x, y) = (last[1], last[2]);
    let mut tcp = [0.0, 0.0];
    for k in 0..3 {
        let (th, s) = (last[5 + k], last[8 + k]);
        assert!(s > 0.0, "link {k} shortened: {s}");
        tcp[0] += (0.06 + s) * th.sin();
        tcp[1] -= (0.06 + s) * th.cos();
    }
    assert!((tcp[0] - x).abs() < 1e-12 && (tcp[1] - y).abs() < 1e-12);
    assert!(
        last[3] > 0.18,
        "the stretched chain reaches past 0.18 m: {}",
        last[3]
    );
    let end = &v["summary"]["tcp_end"];
    assert_eq!([f(&end[0]), f(&end[1])], [x, y]);
}

/// The scenario file's `axial_stiffness`, `axial_damping` give the run of the
/// flags, bit for bit.
#[test]
fn flags_and_scenario_file_give_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("ext.toml"),
        "[chain]\naxial_stiffness = [300.0, 500.0, 200.0]\naxial_damping = 0.05\n",
    )
    .unwrap();
    let run = |extra: &[&str], out: &str| {
        let mut args = vec!["simulate", "--until", "first-cycle", "--torque", "0.05"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["-o", out]);
        let o = hfm_in(d, &args);
        assert_ok(&o);
        std::fs::read_to_string(d.join(out)).unwrap()
    };
    let a = run(
        &[
            "--axial-stiffness",
            "300,500,200",
            "--axial-damping",
            "0.05",
        ],
        "a.csv",
    );
    let b = run(&["--scenario", "ext.toml"], "b.csv");
    assert_eq!(a, b);
}

/// `hfm export` writes a slide joint with the spring after each hinge, and
/// the keyframe's qpos interleaves them; URDF is refused.
#[test]
fn export_writes_slide_joints() {
    let o = hfm(&[
        "export",
        "--axial-stiffness",
        "300,500,200",
        "--axial-damping",
        "0.05",
        "--theta0",
        "0.1,0.2,0",
    ]);
    assert_ok(&o);
    let xml = String::from_utf8(o.stdout).unwrap();
    assert!(xml.contains(
        "<joint name=\"slide2\" type=\"slide\" axis=\"0 -1 0\" stiffness=\"500\" springref=\"0\" damping=\"0.05\"/>"
    ));
    assert!(xml.contains("qpos=\"0.1 0 0.1 0 -0.2 0\""), "{xml}");
    let o = hfm(&["export", "--format", "urdf", "--axial-stiffness", "300"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--axial-stiffness"), "{}", stderr(&o));
}

/// The commands that take rigid links only refuse extensible ones (exit 2)
/// before computing (sweep, workspace and reach trace them); bad values name the
/// field and the value.
#[test]
fn other_commands_refuse_and_bad_values_are_named() {
    for args in [
        vec!["workspace", "--grid", "20", "--segments", "2"],
        vec!["control", "--target", "0.1,0"],
        vec!["montecarlo", "--torque", "0.05", "--runs", "2"],
    ] {
        let mut a = args.clone();
        a.extend_from_slice(&["--axial-stiffness", "300"]);
        let o = hfm(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("axial"), "{args:?}: {}", stderr(&o));
    }
    let dir = tempfile::tempdir().unwrap();
    for (flags, needle) in [
        (
            vec!["--axial-stiffness", "300,-1,300"],
            "axial_stiffness[1] = -1",
        ),
        (
            vec!["--axial-stiffness", "300,300"],
            "axial_stiffness: 2 values",
        ),
        (vec!["--axial-damping", "0.1"], "axial_damping = 0.1"),
        (
            vec!["--axial-stiffness", "300", "--obstacle", "0.1,0,0.01"],
            "among pegs",
        ),
    ] {
        let mut a = vec!["simulate", "-o", "x.csv"];
        a.extend_from_slice(&flags);
        let o = hfm_in(dir.path(), &a);
        assert_eq!(o.status.code(), Some(2), "{flags:?}");
        assert!(stderr(&o).contains(needle), "{flags:?}: {}", stderr(&o));
        assert!(!dir.path().join("x.csv").exists(), "{flags:?} wrote a file");
    }
}

/// `hfm sweep` and `hfm workspace` trace extensible links: the stretched
/// chain's paths reach past the rigid reach, and the workspace's ideal disk
/// is the farthest traced TCP.
#[test]
fn sweep_and_workspace_trace_extensible_links() {
    let o = hfm(&[
        "sweep",
        "--axial-stiffness",
        "300",
        "--torques",
        "0.2",
        "--json",
    ]);
    assert_ok(&o);
    let o = hfm(&[
        "workspace",
        "--axial-stiffness",
        "300",
        "--axial-damping",
        "0.05",
        "--grid",
        "60",
        "--starts",
        "0",
        "--rtol",
        "1e-6",
        "--atol",
        "1e-6",
        "--json",
    ]);
    assert_ok(&o);
    let v = json_of(&o);
    assert!(f(&v["disk_radius"]) > 0.25, "{}", v["disk_radius"]);
    let set = &v["sets"][0];
    assert!(f(&set["rigid_disk_coverage"]) > 0.3, "{set}");
    let rigid = json_of(&hfm(&[
        "workspace",
        "--grid",
        "60",
        "--starts",
        "0",
        "--json",
    ]));
    assert!(rigid["sets"][0].get("rigid_disk_coverage").is_none());
    assert_eq!(f(&rigid["disk_radius"]), 0.18);
}

/// `hfm plot extensible` draws the coverage against the axial stiffness (a
/// small grid), and refuses a stiffness that is not positive before
/// computing.
#[test]
fn plot_extensible_draws_the_coverage_against_the_axial_stiffness() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = hfm_in(
        d,
        &[
            "plot",
            "extensible",
            "--sweep-axial-stiffness",
            "1000,1e5",
            "--grid",
            "40",
            "-o",
            "x.png",
        ],
    );
    assert_ok(&o);
    assert!(std::fs::metadata(d.join("x.png")).unwrap().len() > 10_000);
    assert!(
        stderr(&o).contains("the softest links reach 0.2"),
        "{}",
        stderr(&o)
    );
    for (flag, value) in [
        ("--sweep-axial-stiffness", "0,1000"),
        ("--sweep-axial-damping", "-1"),
    ] {
        let bad = hfm_in(d, &["plot", "extensible", flag, value, "-o", "bad.png"]);
        assert_eq!(bad.status.code(), Some(2), "{bad:?}");
        assert!(stderr(&bad).contains(flag), "{}", stderr(&bad));
        assert!(!d.join("bad.png").exists());
    }
}

/// `hfm reach` on extensible links: a target 0.192 m from the axis, past the
/// rigid reach (0.18 m), is reached by stretching links (the oracle check of
/// the solutions is the core's test `the_reach_solver_finds_targets_past_the_rigid_reach`);
/// the rigid chain says it lies outside its ideal disk (exit 3).
#[test]
fn reach_finds_a_target_past_the_rigid_reach() {
    let args = [
        "reach",
        "--target",
        "-0.15,0.12",
        "--torque-range",
        "0,0.3",
        "--json",
    ];
    let mut a = args.to_vec();
    a.extend_from_slice(&["--axial-stiffness", "300", "--axial-damping", "0.05"]);
    let o = hfm(&a);
    assert_ok(&o);
    let v = json_of(&o);
    assert_eq!(v["reachable"], true, "{v}");
    let tau = f(&v["chosen"]["torque"]);
    assert!((0.0..=0.3).contains(&tau), "{tau}");
    assert!(f(&v["chosen"]["radial_miss"]) < 1e-8, "{v}");
    let o = hfm(&args);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("ideal workspace"), "{}", stderr(&o));
}
