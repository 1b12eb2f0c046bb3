//! A batch of reach targets ([`super::reach::run_reach`] for each, `hfm
//! reach --targets`): the same search, the same starts and options, many
//! targets; the targets are the items of a shard ([`super::shard`]).

use super::reach::{run_reach, ReachRun, ReachSpec};
use super::shard::{in_order, Item, Shard};
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::state::State;

/// The largest number of targets of one batch.
pub const MAX_TARGETS: usize = 1_000_000;

/// Check a batch: at least one target and at most [`MAX_TARGETS`], each a
/// valid target of `spec` (whose own target is not used).
pub fn validate_batch(spec: &ReachSpec, targets: &[[f64; 2]]) -> Result<()> {
    if targets.is_empty() || targets.len() > MAX_TARGETS {
        return Err(Error::InvalidOption {
            field: "targets",
            value: targets.len() as f64,
            requirement: "a batch holds 1 to 1000000 targets",
        });
    }
    for &t in targets {
        ReachSpec { target: t, ..*spec }.validate()?;
    }
    Ok(())
}

/// Every target of `targets` solved by [`run_reach`] with the search of
/// `spec` (its own target is not used), in order; `done` is called after
/// each target (for progress).
pub fn reach_batch(
    chain: &Chain,
    starts: &[State],
    spec: &ReachSpec,
    targets: &[[f64; 2]],
    done: &(dyn Fn() + Sync),
) -> Result<Vec<ReachRun>> {
    let items = reach_batch_part(chain, starts, spec, targets, Shard::WHOLE, done)?;
    Ok(items.into_iter().map(|i| i.value).collect())
}

/// Shard `shard` of [`reach_batch`]: the targets `i` with `i mod N = I`.
pub fn reach_batch_part(
    chain: &Chain,
    starts: &[State],
    spec: &ReachSpec,
    targets: &[[f64; 2]],
    shard: Shard,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<Item<ReachRun>>> {
    validate_batch(spec, targets)?;
    (shard.items(targets.len()))
        .map(|index| {
            let one = ReachSpec {
                target: targets[index],
                ..*spec
            };
            let value = run_reach(chain, starts, &one)?;
            done();
            Ok(Item { index, value })
        })
        .collect()
}

/// The batch from `items`, which hold each of the `count` targets once
/// (from any number of shards of [`reach_batch_part`]): the same, bit for
/// bit, as [`reach_batch`].
pub fn reach_batch_merged(count: usize, items: Vec<Item<ReachRun>>) -> Result<Vec<ReachRun>> {
    in_order(count, items, "the reach targets")
}

/// One target of a batch as one flat row (the CSV of `hfm reach --targets
/// -o`, Python's table): the target, whether it is reached, the chosen
/// solution, the independent check and, if unreachable, the nearest point.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct TargetRow {
    /// Index of the target in the batch.
    pub index: usize,
    /// The target, m.
    pub x: f64,
    /// The target, m.
    pub y: f64,
    /// Its distance from the motor axis, m.
    pub r: f64,
    /// Its polar angle from -y, counter-clockwise, deg in [0, 360).
    pub angle_deg: f64,
    /// Whether a torque of the range reaches it.
    pub reachable: bool,
    /// How many torques reach it.
    pub solutions: usize,
    /// The chosen solution's start (index).
    pub start: Option<usize>,
    /// Its torque, N m.
    pub torque: Option<f64>,
    /// Its time of arrival, s.
    pub time: Option<f64>,
    /// Its polar angle swept at arrival, deg.
    pub phi_deg: Option<f64>,
    /// Its radial miss at the target's polar angle, m.
    pub radial_miss: Option<f64>,
    /// The independent re-simulation's miss, m (with verification).
    pub verify_miss: Option<f64>,
    /// Unreachable: the nearest point found, m.
    pub nearest_x: Option<f64>,
    /// Unreachable: the nearest point found, m.
    pub nearest_y: Option<f64>,
    /// Unreachable: its distance to the target, m.
    pub nearest_distance: Option<f64>,
}

/// The columns of [`TargetRow`], in order.
pub const TARGET_COLUMNS: [&str; 16] = [
    "index",
    "x",
    "y",
    "r",
    "angle_deg",
    "reachable",
    "solutions",
    "start",
    "torque",
    "time",
    "phi_deg",
    "radial_miss",
    "verify_miss",
    "nearest_x",
    "nearest_y",
    "nearest_distance",
];

impl TargetRow {
    /// The row of target `index` at `target` (m) answered by `run`.
    pub fn of(index: usize, [x, y]: [f64; 2], run: &ReachRun) -> Self {
        let chosen = run.chosen_solution();
        let nearest = match &run.result {
            super::reach::ReachResult::Unreachable { nearest, .. } => nearest.as_ref(),
            super::reach::ReachResult::Reached(_) => None,
        };
        TargetRow {
            index,
            x,
            y,
            r: x.hypot(y),
            angle_deg: x.atan2(-y).rem_euclid(std::f64::consts::TAU).to_degrees(),
            reachable: chosen.is_some(),
            solutions: run.solutions().len(),
            start: chosen.map(|c| c.start),
            torque: chosen.map(|c| c.torque),
            time: chosen.map(|c| c.time),
            phi_deg: chosen.map(|c| c.phi.to_degrees()),
            radial_miss: chosen.map(|c| c.distance),
            verify_miss: run.verification.as_ref().map(|v| v.miss),
            nearest_x: nearest.map(|n| n.point[0]),
            nearest_y: nearest.map(|n| n.point[1]),
            nearest_distance: nearest.map(|n| n.distance),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_batch_answers_each_target_as_one_search_does_and_its_shards_merge_into_it() {
        let chain = Chain::paper_rig();
        let starts = [State::straight(3, 0.0)];
        let spec = ReachSpec::new([0.0, 0.0]);
        // Reachable, in the third of the disk a start at rest misses, out of
        // the disk, reachable.
        let targets = [[0.05, -0.1], [0.05, 0.1], [0.6, 0.0], [-0.1, -0.05]];
        let batch = reach_batch(&chain, &starts, &spec, &targets, &|| {}).unwrap();
        for (t, run) in targets.iter().zip(&batch) {
            let one = run_reach(&chain, &starts, &ReachSpec::new(*t)).unwrap();
            assert_eq!(&one, run, "{t:?}");
        }
        assert!(batch[0].chosen.is_some() && batch[3].chosen.is_some());
        assert!(batch[1].chosen.is_none() && batch[2].chosen.is_none());
        let mut items = Vec::new();
        for i in [2, 0, 1] {
            let s = Shard::new(i, 3).unwrap();
            items.extend(reach_batch_part(&chain, &starts, &spec, &targets, s, &|| {}).unwrap());
        }
        assert_eq!(reach_batch_merged(targets.len(), items).unwrap(), batch);
        let e = validate_batch(&spec, &[]).unwrap_err();
        assert!(e.is_input(), "{e}");
        let e = validate_batch(&spec, &[[0.1, f64::NAN]]).unwrap_err();
        assert!(e.to_string().contains("target"), "{e}");
    }
}
