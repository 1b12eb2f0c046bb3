//! The spec of a sweep (paper Fig. 3, 6; `hfm sweep`, Python `hfm.sweep`):
//! a family of constant-torque first-cycle paths from rest starts, with the
//! one home of its defaults and its validation by field name, and
//! [`run_sweep`], the one call that gives every figure the front-ends report:
//! each path's cycle time and smallest radius, where adjacent paths cross and
//! the non-intersecting window.

use super::family::{
    crossings, non_intersecting_window, summarize, sweep_part as family_part, Member,
};
use super::path::{TraceOptions, DEFAULT_MAX_DURATION, DEFAULT_MAX_SPACING};
use super::shard::{in_order, Item, Shard};
use super::starts::{check_angles, StartConfig};
use super::torques::{Spacing, TorqueSet};
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::SolverOptions;
use crate::state::State;

/// The default torque range, N m: the paper's experimental torques.
pub const DEFAULT_TORQUE_RANGE: (f64, f64) = (0.02, 0.09);
/// The default number of torques in the range.
pub const DEFAULT_COUNT: usize = 8;
/// The default start angles, deg.
pub const DEFAULT_STARTS_DEG: &[f64] = &[0.0];
/// The noise threshold of the crossing analysis, relative to the chain's
/// reach: radii closer than this at equal polar angle are not ordered.
pub const CROSSING_NOISE: f64 = 1e-3;

/// A sweep: which torques, from which starts, traced how far.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SweepSpec {
    /// The torques, N m (positive: counter-clockwise).
    pub torques: TorqueSet,
    /// Start configurations: all links at each angle, deg, at rest.
    pub starts_deg: Vec<f64>,
    /// Trace each path for this long, s (`None`: to the end of its first
    /// cycle).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub duration: Option<f64>,
    /// Give up a first cycle after this simulated time, s.
    pub max_duration: f64,
    /// Largest distance between consecutive samples of a path, m.
    pub max_spacing: f64,
}

impl Default for SweepSpec {
    fn default() -> Self {
        Self {
            torques: TorqueSet::Range {
                lo: DEFAULT_TORQUE_RANGE.0,
                hi: DEFAULT_TORQUE_RANGE.1,
                count: DEFAULT_COUNT,
                spacing: Spacing::default(),
            },
            starts_deg: DEFAULT_STARTS_DEG.to_vec(),
            duration: None,
            max_duration: DEFAULT_MAX_DURATION,
            max_spacing: DEFAULT_MAX_SPACING,
        }
    }
}

fn positive(field: &'static str, v: f64, requirement: &'static str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidOption {
            field,
            value: v,
            requirement,
        })
    }
}

impl SweepSpec {
    /// Check every field, naming the first bad one (the CLI maps the field to
    /// its flag); returns the torques, N m.
    pub fn validate(&self) -> Result<Vec<f64>> {
        let torques = self.torques.torques()?;
        check_angles("starts_deg", &self.starts_deg)?;
        if let Some(d) = self.duration {
            positive("duration", d, "must be positive and finite (s)")?;
        } else if torques.contains(&0.0) {
            // Its sign gives the direction of the first cycle.
            return Err(match self.torques {
                TorqueSet::List(_) => Error::InvalidOption {
                    field: "torques",
                    value: 0.0,
                    requirement: "cannot end a first cycle (its sign gives the direction): \
                                  leave it out or give a duration",
                },
                TorqueSet::Range { count, .. } => Error::InvalidOption {
                    field: "count",
                    value: count as f64,
                    requirement: "the range holds torque 0 N m, which cannot end a first cycle \
                                  (its sign gives the direction): use an even count for a range \
                                  symmetric about 0, or give a duration",
                },
            });
        }
        positive(
            "max_duration",
            self.max_duration,
            "must be positive and finite (s)",
        )?;
        positive(
            "max_spacing",
            self.max_spacing,
            "must be positive and finite (m)",
        )?;
        Ok(torques)
    }

    /// Check that tracing `paths` paths (torques x starts) of a chain of
    /// reach `reach` m fits the memory contract ([`crate::resources`]);
    /// the field named is `max_spacing` when one path alone is the problem,
    /// else the torques' (`count` of a range, `torques` of a list).
    pub fn check_memory(&self, reach: f64, paths: usize) -> Result<()> {
        let per_path = crate::resources::path_samples(reach, self.max_spacing)
            * crate::resources::PATH_SAMPLE_BYTES;
        let total = paths as f64 * per_path;
        let (field, value) = match self.torques {
            _ if per_path > crate::resources::MEMORY_LIMIT / 8.0 => {
                ("max_spacing", self.max_spacing)
            }
            TorqueSet::Range { count, .. } => ("count", count as f64),
            TorqueSet::List(ref t) => ("torques", t.len() as f64),
        };
        crate::resources::within_limit(field, value, total)
    }
}

/// The smallest radius of a path and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MinRadiusFigures {
    /// Radius, m.
    pub r: f64,
    /// Time, s.
    pub t: f64,
    /// Polar angle swept, rad.
    pub phi: f64,
    /// Polar angle swept, deg.
    pub phi_deg: f64,
    /// TCP position, m.
    pub x: f64,
    /// TCP position, m.
    pub y: f64,
}

/// One path of the family.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PathFigures {
    /// Motor torque, N m.
    pub torque: f64,
    /// Index of the start.
    pub start: usize,
    /// End of the first cycle (or of the fixed duration), s.
    pub cycle_time: f64,
    /// Whether the first cycle completed within the cap.
    pub completed: bool,
    /// Number of samples of the path.
    pub samples: usize,
    /// The smallest radius.
    pub min_radius: MinRadiusFigures,
}

/// Where two adjacent paths (by |torque|, one start and sign) first cross.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CrossingFigures {
    /// Index of the start.
    pub start: usize,
    /// The two torques, N m (ascending magnitude).
    pub torques: [f64; 2],
    /// Polar angle swept where they first cross, rad (`None`: never in the cycle).
    pub phi: Option<f64>,
    /// The same, deg.
    pub phi_deg: Option<f64>,
}

/// The polar angles `[0, to]` over which no adjacent pair crosses (the
/// paper's "effective workspace").
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct WindowFigures {
    /// Start of the window, deg (always 0).
    pub from_deg: f64,
    /// End of the window, deg.
    pub to_deg: f64,
    /// End of the window, rad.
    pub to_rad: f64,
    /// Whether a crossing limits the window (else it is the whole turn).
    pub limited_by_crossing: bool,
    /// Number of adjacent pairs compared.
    pub pairs: usize,
}

/// Everything a sweep reports; the serialized fields are the figures, the
/// others say what was traced.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SweepResult {
    /// The starts, in index order.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub starts: Vec<StartConfig>,
    /// The torques, N m, in the spec's order.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub torques: Vec<f64>,
    /// The crossing analysis' noise threshold, m.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub crossing_noise: f64,
    /// The traced paths, grouped by start, in torque order.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub members: Vec<Member>,
    /// Each path's figures, in the order of `members`.
    pub paths: Vec<PathFigures>,
    /// Each adjacent pair's first crossing.
    pub crossings: Vec<CrossingFigures>,
    /// The non-intersecting window.
    pub non_intersecting_window: WindowFigures,
}

/// Trace the spec's family on `chain` with `solver`: from `start` if given
/// (an explicit state replacing the spec's rest starts), else from the
/// spec's start angles.
pub fn run_sweep(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &SweepSpec,
) -> Result<SweepResult> {
    run_sweep_with_progress(chain, start, solver, spec, &|| {})
}

/// [`run_sweep`], calling `traced` after each path (from the worker threads).
pub fn run_sweep_with_progress(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &SweepSpec,
    traced: &(dyn Fn() + Sync),
) -> Result<SweepResult> {
    let items = sweep_part(chain, start, solver, spec, Shard::WHOLE, traced)?;
    sweep_merged(chain, start, solver, spec, items)
}

/// What a sweep traces: its starts, torques and trace options, checked.
fn planned(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &SweepSpec,
) -> Result<(Vec<StartConfig>, Vec<f64>, TraceOptions)> {
    let torques = spec.validate()?;
    solver.validate()?;
    let starts: Vec<StartConfig> = match start {
        Some(s) => vec![StartConfig::explicit(0, s)],
        None => (spec.starts_deg.iter().enumerate())
            .map(|(i, &d)| StartConfig::at_angle(chain, i, d))
            .collect(),
    };
    let opts = TraceOptions {
        solver: *solver,
        duration: spec.duration,
        max_duration: spec.max_duration,
        max_spacing: spec.max_spacing,
    };
    spec.check_memory(chain.reach(), torques.len() * starts.len())?;
    Ok((starts, torques, opts))
}

/// The paths of `shard` of the sweep (a part for [`sweep_merged`]), each
/// with its index, calling `traced` after each.
pub fn sweep_part(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &SweepSpec,
    shard: Shard,
    traced: &(dyn Fn() + Sync),
) -> Result<Vec<Item<Member>>> {
    let (starts, torques, opts) = planned(chain, start, solver, spec)?;
    let states: Vec<State> = starts.iter().map(StartConfig::state).collect();
    let members = family_part(chain, &states, &torques, &opts, shard, traced)?;
    Ok(shard
        .items(states.len() * torques.len())
        .zip(members)
        .map(|(index, value)| Item { index, value })
        .collect())
}

/// The sweep from `items`, which hold each of its paths once (from any
/// number of shards of [`sweep_part`]): the same, every number bit for bit,
/// as [`run_sweep`].
pub fn sweep_merged(
    chain: &Chain,
    start: Option<&State>,
    solver: &SolverOptions,
    spec: &SweepSpec,
    items: Vec<Item<Member>>,
) -> Result<SweepResult> {
    let (starts, torques, _) = planned(chain, start, solver, spec)?;
    let members = in_order(starts.len() * torques.len(), items, "the sweep's paths")?;
    let crossing_noise = CROSSING_NOISE * chain.reach();
    let cross = crossings(&members, crossing_noise);
    let window = non_intersecting_window(&cross);
    let paths = summarize(&members)
        .into_iter()
        .zip(&members)
        .map(|(s, m)| PathFigures {
            torque: s.torque,
            start: s.start,
            cycle_time: s.cycle_time,
            completed: s.completed,
            samples: m.path.len(),
            min_radius: MinRadiusFigures {
                r: s.min_radius.r,
                t: s.min_radius.t,
                phi: s.min_radius.phi,
                phi_deg: s.min_radius.phi.to_degrees(),
                x: s.min_radius.x,
                y: s.min_radius.y,
            },
        })
        .collect();
    Ok(SweepResult {
        non_intersecting_window: WindowFigures {
            from_deg: 0.0,
            to_deg: window.to_degrees(),
            to_rad: window,
            limited_by_crossing: cross.iter().any(|c| c.phi.is_some()),
            pairs: cross.len(),
        },
        crossings: cross
            .into_iter()
            .map(|c| CrossingFigures {
                start: c.start,
                torques: c.torques,
                phi: c.phi,
                phi_deg: c.phi.map(f64::to_degrees),
            })
            .collect(),
        paths,
        starts,
        torques,
        crossing_noise,
        members,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(spec: &SweepSpec) -> &'static str {
        match spec.validate() {
            Err(Error::InvalidOption { field, .. }) => field,
            other => panic!("expected an invalid option, got {other:?}"),
        }
    }

    #[test]
    fn the_default_is_valid_and_the_papers_torques() {
        let t = SweepSpec::default().validate().unwrap();
        assert_eq!(t.len(), DEFAULT_COUNT);
        assert_eq!((t[0], t[7]), DEFAULT_TORQUE_RANGE);
    }

    #[test]
    fn a_bad_value_of_each_field_is_named() {
        let d = SweepSpec::default();
        let range = |lo, hi, count, spacing| TorqueSet::Range {
            lo,
            hi,
            count,
            spacing,
        };
        let cases: Vec<(SweepSpec, &str)> = vec![
            (
                SweepSpec {
                    torques: TorqueSet::List(vec![0.02, f64::NAN]),
                    ..d.clone()
                },
                "torques",
            ),
            (
                SweepSpec {
                    torques: TorqueSet::List(vec![0.02, 0.0]),
                    ..d.clone()
                },
                "torques",
            ),
            (
                SweepSpec {
                    torques: range(0.3, 0.1, 4, Spacing::Lin),
                    ..d.clone()
                },
                "torque_range",
            ),
            (
                SweepSpec {
                    torques: range(-0.1, 0.1, 4, Spacing::Log),
                    ..d.clone()
                },
                "torque_range",
            ),
            (
                SweepSpec {
                    torques: range(0.02, 0.09, 1, Spacing::Lin),
                    ..d.clone()
                },
                "count",
            ),
            (
                SweepSpec {
                    torques: range(-0.1, 0.1, 3, Spacing::Lin),
                    ..d.clone()
                },
                "count",
            ),
            (
                SweepSpec {
                    starts_deg: vec![0.0, f64::INFINITY],
                    ..d.clone()
                },
                "starts_deg",
            ),
            (
                SweepSpec {
                    starts_deg: vec![],
                    ..d.clone()
                },
                "starts_deg",
            ),
            (
                SweepSpec {
                    duration: Some(-1.0),
                    ..d.clone()
                },
                "duration",
            ),
            (
                SweepSpec {
                    max_duration: 0.0,
                    ..d.clone()
                },
                "max_duration",
            ),
            (
                SweepSpec {
                    max_spacing: f64::NAN,
                    ..d.clone()
                },
                "max_spacing",
            ),
        ];
        for (spec, field) in &cases {
            assert_eq!(field_of(spec), *field, "{spec:?}");
        }
        // A duration lets a zero torque through (it needs no first cycle).
        let zero = SweepSpec {
            torques: range(-0.1, 0.1, 3, Spacing::Lin),
            duration: Some(0.1),
            ..d
        };
        assert!(zero.validate().is_ok());
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serde_round_trips_through_json_and_toml() {
        let spec = SweepSpec {
            torques: TorqueSet::Range {
                lo: -0.2,
                hi: -0.05,
                count: 7,
                spacing: Spacing::Log,
            },
            starts_deg: vec![0.0, 90.0],
            duration: Some(0.25),
            max_duration: 30.0,
            max_spacing: 1e-4,
        };
        for s in [spec.clone(), SweepSpec::default()] {
            let json = serde_json::to_string(&s).unwrap();
            assert_eq!(serde_json::from_str::<SweepSpec>(&json).unwrap(), s);
            let toml = toml::to_string(&s).unwrap();
            assert_eq!(toml::from_str::<SweepSpec>(&toml).unwrap(), s, "{toml}");
        }
        // Fields left out take their defaults.
        let t: SweepSpec = toml::from_str("starts_deg = [0, 180]").unwrap();
        assert_eq!(t.starts_deg, [0.0, 180.0]);
        assert_eq!(t.torques, SweepSpec::default().torques);
        assert!(toml::from_str::<SweepSpec>("count = 3").is_err());
    }
}
