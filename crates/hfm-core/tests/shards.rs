//! Shards and merges: a study computed in parts, the parts written as JSON
//! and read back, and merged, is the study computed in one process, every
//! number bit for bit, whatever the number of parts.

use hfm_core::analysis::Shard;
use hfm_core::control::montecarlo::RunPart;
use hfm_core::control::results::{
    monte_carlo_merged, monte_carlo_part, run_monte_carlo, MonteCarloRun,
};
use hfm_core::control::spec::{ControlSpec, MonteCarloSpec};
use hfm_core::{Chain, Error, State};

/// Every number of a study's figures, exactly: Rust prints an f64 with the
/// shortest digits that read back to the same bits (and NaN as NaN, which
/// `PartialEq` would call unequal to itself).
fn bits(m: &MonteCarloRun) -> String {
    format!(
        "{:?} {:?} {:?} {:?} {:?}",
        m.bands, m.spread, m.convergence_angle_deg, m.miss_distance, m.approach
    )
}

/// Parts through JSON and back, as `hfm merge` reads them.
fn through_json(parts: Vec<RunPart>) -> Vec<RunPart> {
    let text = serde_json::to_string(&parts).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn a_monte_carlo_study_merged_from_shards_is_the_single_run_bit_for_bit() {
    let chain = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    // The paper's parameter error and noise.
    let spec = ControlSpec {
        uncertainty: MonteCarloSpec::uncertainty(),
        ..Default::default()
    };
    let mc = MonteCarloSpec {
        runs: 7,
        ..Default::default()
    };
    let whole = run_monte_carlo(&chain, &start, &spec, &mc)
        .unwrap()
        .unwrap();
    assert!(
        whole.spread.max > 1e-4,
        "the runs differ: {}",
        whole.spread.max
    );
    for count in [1, 2, 3, 7, 10] {
        let mut parts = Vec::new();
        // Parts arrive in any order.
        for i in (0..count).rev() {
            let shard = Shard::new(i, count).unwrap();
            let part = monte_carlo_part(&chain, &start, &spec, &mc, shard)
                .unwrap()
                .unwrap();
            assert_eq!(part.len(), shard.items(mc.runs).count());
            parts.extend(through_json(part));
        }
        let merged = monte_carlo_merged(&chain, &start, &spec, &mc, parts)
            .unwrap()
            .unwrap();
        assert_eq!(bits(&merged), bits(&whole), "{count} shards");
    }
}

#[test]
fn a_merge_of_parts_that_are_not_the_whole_study_is_refused() {
    let chain = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let spec = ControlSpec::default();
    let mc = MonteCarloSpec {
        runs: 4,
        closed: false,
        ..Default::default()
    };
    let part = |i| {
        monte_carlo_part(&chain, &start, &spec, &mc, Shard::new(i, 2).unwrap())
            .unwrap()
            .unwrap()
    };
    let merge = |parts| monte_carlo_merged(&chain, &start, &spec, &mc, parts).map(|_| ());
    let e = merge(part(0)).unwrap_err();
    assert_eq!(
        e,
        Error::Incomplete("the Monte-Carlo runs: item 1 of 4 is in no part".into())
    );
    assert!(e.is_input());
    let twice = [part(0), part(0), part(1)].concat();
    assert!(
        matches!(merge(twice), Err(Error::Incomplete(w)) if w.contains("item 0 is in two parts"))
    );
}

/// Every figure and cell of a coverage map.
fn coverage_bits(c: &hfm_core::analysis::CoverageResult) -> String {
    format!(
        "{:?} {:?} {} {} {:?}",
        c.sets, c.torques, c.converged, c.symmetry, c.raster.cells
    )
}

#[test]
fn a_coverage_merged_from_shards_of_its_families_is_the_single_run_bit_for_bit() {
    use hfm_core::analysis::coverage_spec::{coverage_items, coverage_merged, coverage_part};
    use hfm_core::analysis::{run_coverage, CoverageSpec, TorqueSpec};
    let chain = Chain::paper_rig();
    let solver = hfm_core::SolverOptions::default();
    let coarse = CoverageSpec {
        grid: 60,
        ..Default::default()
    };
    // A bent start that is not a rotation of the straight one (a family per
    // torque sign), the paper's start sets (one family, rotated and
    // mirrored) and a list that is not symmetric (two families).
    let bent = State {
        theta: vec![0.2, 0.5, -0.3],
        omega: vec![0.0; 3],
    };
    let uneven = CoverageSpec {
        torques: TorqueSpec::List(vec![-0.2, -0.05, 0.1, 0.3]),
        ..coarse.clone()
    };
    let cases = [
        (Some(&bent), &coarse, 2),
        (None, &coarse, 1),
        (None, &uneven, 2),
    ];
    for (start, spec, families) in cases {
        let whole = run_coverage(&chain, start, &solver, spec).unwrap();
        assert!(whole.sets[0].coverage > 0.1, "{:?}", whole.sets);
        assert_eq!(coverage_items(&chain, start, spec).unwrap(), families);
        for count in [1, 2, 3] {
            let mut items = Vec::new();
            for i in (0..count).rev() {
                let shard = Shard::new(i, count).unwrap();
                let part = coverage_part(&chain, start, &solver, spec, shard, &|| {}).unwrap();
                let text = serde_json::to_string(&part).unwrap();
                items.extend(serde_json::from_str::<Vec<_>>(&text).unwrap());
            }
            let merged = coverage_merged(&chain, start, &solver, spec, items).unwrap();
            assert_eq!(
                coverage_bits(&merged),
                coverage_bits(&whole),
                "{count} shards of {families} families"
            );
        }
    }
}

#[test]
fn a_coverage_among_pegs_merged_from_shards_is_the_single_run_bit_for_bit() {
    use hfm_core::analysis::coverage_spec::{coverage_items, coverage_merged, coverage_part};
    use hfm_core::analysis::{run_coverage, CoverageSpec};
    let chain = Chain::paper_rig()
        .with_obstacles(
            &[hfm_core::contact::Peg::new(0.1, -0.1, 0.015)],
            hfm_core::contact::ContactModel::default(),
        )
        .unwrap();
    let solver = hfm_core::SolverOptions::default();
    // A list of torques: paths among pegs cost far more than free ones.
    let spec = CoverageSpec {
        grid: 40,
        start_sets_deg: vec![vec![0.0], vec![0.0, 180.0]],
        torques: hfm_core::analysis::TorqueSpec::List(vec![-0.3, -0.1, 0.1, 0.3]),
        ..Default::default()
    };
    let whole = run_coverage(&chain, None, &solver, &spec).unwrap();
    let effect = whole.sets[0].without_pegs.unwrap();
    assert!(effect.opened + effect.shadowed > 0.0, "{effect:?}");
    // Two starts and two signs among the pegs, and the free chain's one
    // canonical family (its starts are rotations of each other).
    assert_eq!(coverage_items(&chain, None, &spec).unwrap(), 5);
    for count in [2, 5] {
        let mut parts = Vec::new();
        for i in 0..count {
            let shard = Shard::new(i, count).unwrap();
            let part = coverage_part(&chain, None, &solver, &spec, shard, &|| {}).unwrap();
            let text = serde_json::to_string(&part).unwrap();
            parts.extend(serde_json::from_str::<Vec<_>>(&text).unwrap());
        }
        let merged = coverage_merged(&chain, None, &solver, &spec, parts).unwrap();
        assert_eq!(
            coverage_bits(&merged),
            coverage_bits(&whole),
            "{count} shards"
        );
        let pegs = |c: &hfm_core::analysis::CoverageResult| {
            format!(
                "{:?}",
                (c.discontinuities, c.truncated_paths, c.blocked_fraction)
            )
        };
        assert_eq!(pegs(&merged), pegs(&whole));
    }
}
