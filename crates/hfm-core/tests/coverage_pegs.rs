//! Coverage among pegs (`hfm_core::analysis::coverage_pegs`), checked against
//! the free chain's method and against geometry that does not depend on the
//! simulation: what a chain whose base link is stopped by a peg can reach.

use hfm_core::analysis::coverage::{coverage, CoverageOptions, TorqueSpec};
use hfm_core::contact::{ContactModel, Peg};
use hfm_core::{Chain, SolverOptions, State, Tolerances};

fn options(grid: usize, max_duration: f64) -> CoverageOptions {
    let mut o = CoverageOptions {
        grid,
        ..Default::default()
    };
    o.trace.solver = SolverOptions {
        tol: Tolerances {
            rtol: 1e-6,
            atol: 1e-6,
            ..Default::default()
        },
        ..Default::default()
    };
    o.trace.max_duration = max_duration;
    o
}

/// A peg out of the chain's reach switches the method to the one among pegs
/// (no symmetry, no rim, filling only where adjacent paths are close) and
/// must give the free chain's coverage: the free method joins every pair of
/// adjacent paths, this one only close ones, so they agree only if the
/// closeness test fills what it should.
#[test]
fn a_peg_out_of_reach_gives_the_free_chains_coverage() {
    let free = Chain::paper_rig();
    let far = free
        .clone()
        .with_obstacles(&[Peg::new(1.0, 1.0, 0.01)], ContactModel::default())
        .unwrap();
    let starts = [State::straight(3, 0.0)];
    let spec = TorqueSpec::Range { lo: 0.03, hi: 0.3 };
    let o = options(120, 60.0);
    let a = coverage(&free, &starts, &spec, &o).unwrap();
    let b = coverage(&far, &starts, &spec, &o).unwrap();
    assert_eq!(a.method, "continuous-range");
    assert_eq!(b.method, "continuous-range-among-pegs");
    assert!(b.converged && b.discontinuities == 0 && b.blocked == 0.0);
    // Cells in the disk: about 11 300; 0.3 % is about 34 cells along the
    // boundary of the reachable set.
    assert!(
        (a.coverage - b.coverage).abs() < 3e-3,
        "free {} among a far peg {}",
        a.coverage,
        b.coverage
    );
    let robust = b.robust_rasters[0].coverage();
    assert!(
        (robust - b.coverage).abs() < 3e-3,
        "robust {robust} coverage {} free {}",
        b.coverage,
        a.coverage
    );
}

/// A peg inside the circle of the base link's tip stops the base link: under
/// a positive torque from the start hanging down, joint 2 stays on the arc
/// of radius L_1 up to the angle where link 1 touches the peg (57.5 deg from
/// -y for this peg), so the TCP stays within L_2 + L_3 of that arc. Every
/// covered cell must obey that bound (allowing the raster's cell and the
/// fill's tolerance); the free chain covers cells far beyond it, and no
/// covered cell lies inside the peg.
#[test]
fn a_peg_that_stops_the_base_link_shadows_what_geometry_says() {
    let (c, r) = ([0.05, -0.02], 0.01);
    let chain = Chain::paper_rig()
        .with_obstacles(&[Peg::new(c[0], c[1], r)], ContactModel::default())
        .unwrap();
    let starts = [State::straight(3, 0.0)];
    let spec = TorqueSpec::Range { lo: 0.05, hi: 0.3 };
    let grid = 100;
    let o = options(grid, 3.0);
    let cov = coverage(&chain, &starts, &spec, &o).unwrap();
    let free = coverage(&Chain::paper_rig(), &starts, &spec, &o).unwrap();
    // Where link 1 (length 0.06 from the origin) first touches the peg.
    let dir = c[0].atan2(-c[1]);
    let block = dir - (r / c[0].hypot(c[1])).asin();
    assert!((block.to_degrees() - 57.5).abs() < 0.1);
    let (l1, outer) = (0.06, 0.12);
    // Joint 2 anywhere on the arc from -90 deg (allowing the links to drag
    // the base link back) to the blocking angle.
    let dist_to_arc = |p: [f64; 2]| {
        (0..=2000)
            .map(|k| {
                let a = -std::f64::consts::FRAC_PI_2
                    + (block + std::f64::consts::FRAC_PI_2) * k as f64 / 2000.0;
                (p[0] - l1 * a.sin()).hypot(p[1] + l1 * a.cos())
            })
            .fold(f64::INFINITY, f64::min)
    };
    let raster = &cov.raster;
    let slack = raster.cell() * (0.5f64.sqrt() + o.tolerance_cells) + 1e-4;
    let (mut covered, mut beyond_free) = (0, 0);
    for j in 0..raster.size {
        for i in 0..raster.size {
            let p = raster.center(i, j);
            let k = j * raster.size + i;
            if raster.cells[k] {
                covered += 1;
                let d = dist_to_arc(p);
                assert!(d <= outer + slack, "cell {p:?} covered, {d} m from the arc");
                assert!(
                    (p[0] - c[0]).hypot(p[1] - c[1]) > r,
                    "cell {p:?} inside the peg"
                );
            } else if free.raster.cells[k] && dist_to_arc(p) > outer + slack {
                beyond_free += 1;
            }
            // The robust cells are covered cells.
            assert!(!cov.robust_rasters[0].cells[k] || raster.cells[k]);
        }
    }
    assert!(covered > 500, "{covered} cells covered");
    // The free chain reaches cells the pinned chain cannot (181 at this grid).
    assert!(beyond_free > 100, "{beyond_free} cells");
    let disk = std::f64::consts::PI * 0.18f64.powi(2);
    let peg_share = std::f64::consts::PI * r * r / disk;
    assert!(
        (cov.blocked - peg_share).abs() < 0.25 * peg_share,
        "blocked {} vs {peg_share}",
        cov.blocked
    );
}
