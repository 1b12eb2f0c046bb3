//! What a plan shape covers (`analysis::plan::plan_coverage`): K = 1 is the
//! constant torques' coverage exactly; the K = 2 map contains it, and points
//! it adds are reached again by the independent plan search ([`plan_two`])
//! with the miss re-simulated at rtol 1e-12; the map turns with the start;
//! bad options are refused naming the field.

use hfm_core::analysis::coverage::{coverage, TorqueSpec};
use hfm_core::analysis::plan::{
    miss_distance, plan_coverage, plan_two, PlanCoverageOptions, PlanOptions, PlanResult, PlanShape,
};
use hfm_core::analysis::CoverageOptions;
use hfm_core::{Chain, Error, State};

/// A small map: grid 60, a coarse grid of first segments.
fn small(segments: usize) -> PlanCoverageOptions {
    PlanCoverageOptions {
        shape: PlanShape {
            segments,
            first_grid: 3,
            switch_step: 0.04,
            max_switch: 0.08,
            ..PlanShape::default()
        },
        coverage: CoverageOptions {
            grid: 60,
            ..CoverageOptions::default()
        },
        ..PlanCoverageOptions::default()
    }
}

#[test]
fn one_segment_is_the_constant_torque_coverage() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let opts = small(1);
    let k1 = plan_coverage(&chain, std::slice::from_ref(&start), &opts, &|| {}).unwrap();
    let spec = TorqueSpec::Range { lo: -0.3, hi: 0.3 };
    let c = coverage(&chain, &[start], &spec, &opts.coverage).unwrap();
    assert_eq!(k1.raster, c.raster);
    assert_eq!(
        (k1.coverage, k1.single, k1.switch_states),
        (c.coverage, c.coverage, 0)
    );
    // The constant torques leave the core around the motor axis (paper rig).
    assert!(k1.core_radius > 0.04, "{}", k1.core_radius);
}

/// Cells the two-segment map adds to the constant torques' map, near the
/// axis and across the disk, are reached by the independent search: a plan
/// through the cell's centre, re-simulated at rtol 1e-12.
#[test]
fn cells_the_second_segment_adds_are_reached_by_a_plan() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let opts = small(2);
    let k2 = plan_coverage(&chain, std::slice::from_ref(&start), &opts, &|| {}).unwrap();
    let k1 = plan_coverage(&chain, std::slice::from_ref(&start), &small(1), &|| {}).unwrap();
    assert!(
        k2.coverage > k1.coverage + 0.2,
        "{} {}",
        k2.coverage,
        k1.coverage
    );
    assert!(k2.core_radius < 0.01, "{}", k2.core_radius);
    let g = opts.coverage.grid;
    let added: Vec<[f64; 2]> = (0..g * g)
        .filter(|&c| k2.raster.cells[c] && !k1.raster.cells[c])
        .map(|c| k2.raster.center(c % g, c / g))
        .collect();
    // Every added cell is covered in K = 2, none in K = 1.
    assert!(added.iter().all(|p| !k1.raster.covered_at(*p)));
    let search = PlanOptions {
        first_grid: 4,
        switch_step: 0.04,
        max_switch: 0.12,
        ..PlanOptions::default()
    };
    // The added cell nearest the axis, and one half way out.
    let r = |p: &[f64; 2]| p[0].hypot(p[1]);
    let nearest = *added.iter().min_by(|a, b| r(a).total_cmp(&r(b))).unwrap();
    let mid = *added
        .iter()
        .min_by(|a, b| (r(a) - 0.09).abs().total_cmp(&(r(b) - 0.09).abs()))
        .unwrap();
    for target in [nearest, mid] {
        match plan_two(&chain, &start, target, &search).unwrap() {
            PlanResult::Planned(p) => {
                let miss = miss_distance(&chain, &start, &p[0].plan, target).unwrap();
                assert!(miss < 1e-6, "{target:?}: {miss}");
            }
            PlanResult::Unreachable { reason, .. } => panic!("{target:?}: {reason}"),
        }
    }
}

/// The map of the start at 90 deg is that of the start at 0 turned by 90
/// deg (a quarter turn maps the raster's cells onto each other), up to the
/// cells that rounding puts on either side of a path.
#[test]
fn the_map_turns_with_the_start() {
    let chain = Chain::paper_rig();
    let mut opts = small(2);
    opts.shape.max_switch = 0.04;
    opts.torque_range = (-0.02, 0.02);
    let at = |deg: f64| {
        let s = State::straight(3, deg.to_radians());
        plan_coverage(&chain, &[s], &opts, &|| {}).unwrap()
    };
    let (a, b) = (at(0.0), at(90.0));
    assert!(a.symmetry && b.symmetry);
    let g = opts.coverage.grid;
    // A quarter turn counter-clockwise: (x, y) -> (-y, x).
    let (mut differ, mut inside) = (0, 0);
    for j in 0..g {
        for i in 0..g {
            if !a.raster.in_disk(i, j) {
                continue;
            }
            inside += 1;
            let (ti, tj) = (g - 1 - j, i);
            differ += usize::from(a.raster.cells[j * g + i] != b.raster.cells[tj * g + ti]);
        }
    }
    assert!(a.coverage < 0.99, "{}", a.coverage);
    assert!(differ * 100 <= inside, "{differ} of {inside} cells differ");
}

#[test]
fn bad_options_name_the_field() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let field = |o: PlanCoverageOptions| match plan_coverage(
        &chain,
        std::slice::from_ref(&start),
        &o,
        &|| {},
    ) {
        Err(Error::InvalidOption { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    assert_eq!(field(small(4)), "segments");
    assert_eq!(field(small(0)), "segments");
    let mut o = small(2);
    o.shape.switch_step = 0.05;
    assert_eq!(field(o), "switch_step");
    let mut o = small(2);
    o.shape.max_last = f64::INFINITY;
    assert_eq!(field(o), "max_last");
    let mut o = small(2);
    o.shape.last_floor = 1.0;
    assert_eq!(field(o), "last_floor");
    let mut o = small(2);
    o.shape.first_grid = 1;
    assert_eq!(field(o), "first_grid");
}

/// The robust coverage (the strips between close paths alone, and the
/// constant torques' map) lies between the constant torques' coverage and
/// the map's; refining for it (`robust`) raises it and loses no cell.
#[test]
fn the_robust_coverage_lies_between_the_constant_torques_and_the_map() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let fast = small(2);
    let mut tight = small(2);
    tight.shape.robust = true;
    let a = plan_coverage(&chain, std::slice::from_ref(&start), &fast, &|| {}).unwrap();
    let b = plan_coverage(&chain, std::slice::from_ref(&start), &tight, &|| {}).unwrap();
    for m in [&a, &b] {
        assert!(
            m.single <= m.robust_coverage && m.robust_coverage <= m.coverage,
            "{m:?}"
        );
        for (r, c) in m.robust_rasters[0]
            .cells
            .iter()
            .zip(&m.start_rasters[0].cells)
        {
            assert!(!r | c, "a robust cell is covered");
        }
    }
    assert!(
        b.robust_coverage >= a.robust_coverage,
        "{} {}",
        b.robust_coverage,
        a.robust_coverage
    );
    assert!(a
        .raster
        .cells
        .iter()
        .zip(&b.raster.cells)
        .all(|(x, y)| !x | y));
}
