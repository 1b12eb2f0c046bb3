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
