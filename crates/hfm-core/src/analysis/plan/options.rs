//! What the plan search takes and gives ([`super::find_plans`]): its
//! options, the objective that orders the plans, and the plans found.

use super::TorquePlan;
use crate::analysis::reach::ReachOptions;

/// What [`super::find_plans`] searches.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct PlanOptions {
    /// The second torque's search (torque range, grid, tolerance, solver).
    pub reach: ReachOptions,
    /// First torques per sign (geometric, as the reach grid).
    pub first_grid: usize,
    /// Random first torques added to the grid's (a random sign, a
    /// log-uniform magnitude over the grid's span), drawn from
    /// [`Self::search_seed`].
    pub random_firsts: usize,
    /// Seed of the random first torques.
    pub search_seed: u64,
    /// Step of the candidate switching times, s (a multiple of 1/250 s).
    pub switch_step: f64,
    /// Latest switching time, s.
    pub max_switch: f64,
    /// Which plan comes first.
    pub objective: Objective,
    /// Segments per plan, K (1..=[`MAX_SEGMENTS`]): up to
    /// [`Self::grid_segments`] on the grid, past it by continuation.
    pub segments: usize,
    /// The most segments searched on the grid (1..=[`GRID_SEGMENTS`]); a
    /// plan of more is continued from the grid's best plans one segment at
    /// a time (the homotopy from K to K + 1). `None`: [`GRID_SEGMENTS`] for
    /// the time objective, whose deepening horizon prunes the grid, 2 for
    /// the others, whose three-segment grid traces every path whole (over
    /// 10 minutes at the default grid): [`Self::grid_depth`].
    pub grid_segments: Option<usize>,
    /// Keep only plans whose TCP passes the target at most this fast, m/s
    /// (`None`: any speed).
    pub max_speed: Option<f64>,
    /// Keep only plans whose TCP never moves faster than this on the way to
    /// the target, from the start to the passage, m/s (`None`: any).
    pub max_path_speed: Option<f64>,
    /// Ramp every switch of the plans found over this long, s (a multiple of
    /// the control period: a raised-cosine staircase on the control grid,
    /// the last torque shot again; module `smooth`); `None`: steps.
    pub ramp: Option<f64>,
    /// The latest passage sought, s from the start: every last segment's
    /// path is traced at most to it (`None`: to the end of its first cycle,
    /// rest against a peg or 30 s; or deepened, see [`Self::deepen`]).
    pub horizon: Option<f64>,
    /// With the time objective and no [`Self::horizon`], search within
    /// horizons of [`DEEPEN_FIRST`] x the switching step, doubled until a
    /// plan is found (the earliest plan then lies within it as far as the
    /// brackets of the cut paths are those of the whole ones), then the
    /// whole paths: the plans listed are those passing within the horizon
    /// searched. `false`: the whole paths at once, every plan listed.
    pub deepen: bool,
}

/// The most segments a plan may have.
pub const MAX_SEGMENTS: usize = 8;
/// The most segments the grid may search ([`PlanOptions::grid_segments`],
/// its default): the grid's cost is its size to the power K - 1.
pub const GRID_SEGMENTS: usize = 3;

/// The first horizon of the deepening search, in units of the switching
/// step ([`PlanOptions::deepen`]).
pub const DEEPEN_FIRST: f64 = 2.0;

impl PlanOptions {
    /// The most segments searched on the grid ([`Self::grid_segments`],
    /// its default by the objective).
    pub fn grid_depth(&self) -> usize {
        self.grid_segments.unwrap_or(match self.objective {
            Objective::Time => GRID_SEGMENTS,
            Objective::Peak | Objective::Speed => 2,
        })
    }
}

/// Which of the plans found comes first (ties: the earliest passage).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Objective {
    /// The earliest passage through the target.
    #[default]
    Time,
    /// The smallest peak torque, max |tau| over the segments.
    Peak,
    /// The lowest TCP speed at the target (for grasping).
    Speed,
}

impl Objective {
    /// Its name, as the CLI and the JSON spell it.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Time => "time",
            Objective::Peak => "peak",
            Objective::Speed => "speed",
        }
    }

    /// The objective named `name` (`time`, `peak`, `speed`).
    pub fn parse(name: &str) -> Option<Self> {
        [Objective::Time, Objective::Peak, Objective::Speed]
            .into_iter()
            .find(|o| o.name() == name)
    }
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            reach: ReachOptions::default(),
            first_grid: 6,
            random_firsts: 0,
            search_seed: 0,
            switch_step: 0.02,
            max_switch: 0.2,
            objective: Objective::Time,
            segments: 2,
            grid_segments: None,
            max_speed: None,
            max_path_speed: None,
            ramp: None,
            horizon: None,
            deepen: true,
        }
    }
}

/// A plan through the target.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlanSolution {
    /// The plan; its last segment ends at the passage.
    pub plan: TorquePlan,
    /// When the TCP passes the target, s.
    pub passage_time: f64,
    /// How far from the target it passes, m (the search's own simulation).
    pub distance: f64,
    /// The largest |torque| of its segments, N m.
    pub peak_torque: f64,
    /// The TCP's speed at the passage, m/s.
    pub speed: f64,
    /// The largest TCP speed from the start to the passage, m/s
    /// ([`super::top_speed`]; computed when [`PlanOptions::max_path_speed`]
    /// bounds it, else `None`).
    pub top_speed: Option<f64>,
}

impl PlanSolution {
    /// `plan` passing `distance` (m) from the target at `passage_time` (s)
    /// at `speed` (m/s); its peak torque the largest |torque| of its
    /// segments, its top speed not yet computed.
    pub fn new(plan: TorquePlan, passage_time: f64, distance: f64, speed: f64) -> Self {
        let peak_torque = (plan.segments.iter())
            .map(|s| s.torque.abs())
            .fold(0.0, f64::max);
        Self {
            plan,
            passage_time,
            distance,
            peak_torque,
            speed,
            top_speed: None,
        }
    }
}

/// What [`super::find_plans`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanResult {
    /// Plans through the target, the first by the objective first.
    Planned(Vec<PlanSolution>),
    /// None: why, and the nearest passage seen (its plan, point and distance, m).
    Unreachable {
        /// Why.
        reason: String,
        /// The nearest passage of the search, if any path was traced.
        nearest: Option<(TorquePlan, [f64; 2], f64)>,
    },
}
