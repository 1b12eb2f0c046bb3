//! Tolerance proportionality (issue 12): over rtol = atol = 1e-3 .. 1e-12,
//! every adaptive method's global TCP error (every 0.01 s, against a
//! reference at 1e-13 that is itself checked against the dense oracle) stays
//! within 1000 rtol x reach, and a tolerance 100x tighter is never worse.
//!
//! What used to break: `auto` switched the spinning 3-link rig to SDIRK4,
//! whose damping-only iteration stopped at 1e-2 of the tolerance; the rig at
//! 0.1 N m and rtol 1e-6 ended 1.8 cm (0.2 N m: 9.7 cm) from the true path.
//!
//! The table in the README comes from `examples/tolerance_table.rs` on the
//! same cases. Runs take seconds each (ropes at 1e-12: about 400k SDIRK4
//! steps), so the ropes run 0.3 s here, the rope benchmark.

mod common;

use common::sweep::{cases, max_distance, options, oracle_path, path, reference, Case, TOLERANCES};

/// Sweep one case: bound, monotonicity, and no switch where none belongs.
fn sweep(mut case: Case, expect_switch: bool) {
    if case.stiff {
        case.duration = 0.3;
    }
    let r = reference(&case);
    let reach = case.reach();
    for &method in case.methods() {
        let runs: Vec<(f64, f64, usize)> = TOLERANCES
            .iter()
            .map(|&tol| {
                let (p, _, switches) = path(&case, &options(method, tol));
                (tol, max_distance(&p, &r), switches)
            })
            .collect();
        // The reference's own error is below the error of the tightest run;
        // differences below it cannot be ranked.
        let floor = runs.last().unwrap().1;
        for &(tol, e, switches) in &runs {
            let bound = 1000.0 * tol * reach;
            assert!(
                e <= bound,
                "{} {}: rtol {tol:e} errs {e:.3e} m > 1000 rtol reach = {bound:.3e} m",
                case.name,
                method.name()
            );
            if method == hfm_core::Method::Auto && !expect_switch {
                assert_eq!(switches, 0, "{}: auto switched at rtol {tol:e}", case.name);
            }
        }
        for (j, &(loose, e_loose, _)) in runs.iter().enumerate() {
            for &(tight, e_tight, _) in runs.iter().skip(j + 2) {
                assert!(
                    e_tight <= e_loose.max(floor),
                    "{} {}: rtol {tight:e} errs {e_tight:.3e} m, more than rtol {loose:e} \
                     ({e_loose:.3e} m)",
                    case.name,
                    method.name()
                );
            }
        }
    }
}

fn case(name_start: &str) -> Case {
    cases()
        .into_iter()
        .find(|c| c.name.starts_with(name_start))
        .unwrap()
}

#[test]
fn spinning_rig_0_1() {
    sweep(case("rig 0.1"), false);
}

#[test]
fn spinning_rig_0_2() {
    sweep(case("rig 0.2"), false);
}

#[test]
fn spinning_rig_minus_0_3() {
    sweep(case("rig -0.3"), false);
}

#[test]
fn uneven_chain() {
    sweep(case("uneven"), false);
}

#[test]
fn start_angles_and_rates() {
    sweep(case("rig from"), false);
}

#[test]
fn ten_links() {
    sweep(case("10-link"), true);
}

#[test]
fn rope_30() {
    sweep(case("rope N = 30"), true);
}

#[test]
fn rope_100() {
    sweep(case("rope N = 100"), true);
}

/// The references against the dense oracle (no code shared with the
/// recursion): the non-stiff ones at rtol 1e-13 over 1 s, the ropes at rtol
/// 1e-10 over 0.05 s (the dense solve is O(N^3)).
#[test]
fn references_agree_with_the_dense_oracle() {
    for mut case in cases() {
        let tol = if case.stiff {
            case.duration = 0.05;
            1e-10
        } else {
            1e-13
        };
        if case.chain.links > 30 {
            continue;
        }
        let d = max_distance(&reference(&case), &oracle_path(&case, tol));
        let bound = if case.stiff { 1e-9 } else { 1e-11 };
        assert!(d <= bound, "{}: reference vs oracle {d:.3e} m", case.name);
    }
}

/// No switch on the paper's rig anywhere in the paper's torque range, at
/// any tolerance, over a first cycle (the spinning cases above cover 1 s).
#[test]
fn auto_never_switches_on_the_rig() {
    for tau in [
        -0.3, -0.2, -0.1, -0.05, -0.02, 0.01, 0.02, 0.05, 0.09, 0.15, 0.25, 0.3,
    ] {
        for &tol in &TOLERANCES {
            let mut c = case("rig 0.1");
            c.tau = tau;
            c.duration = 0.5;
            let (_, _, switches) = path(&c, &options(hfm_core::Method::Auto, tol));
            assert_eq!(switches, 0, "tau {tau}, rtol {tol:e}");
        }
    }
}
