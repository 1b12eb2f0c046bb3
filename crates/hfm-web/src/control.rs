//! The page's closed loop: one run beside the open loop (`hfm control`) and
//! the Monte-Carlo bands of a torque (`hfm montecarlo`), on a start of the
//! page's start set.

use crate::setup::{at_start, default_starts};
use hfm_core::analysis::path::CyclePath;
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::results::{run_control, run_monte_carlo, LoopFigures, Spread};
use hfm_core::control::spec::{ControlSpec, MonteCarloSpec};
use hfm_core::control::LoopRecord;
use hfm_core::{Chain, State};
use hfm_io::scenario::ScenarioFile;
use serde::{Deserialize, Serialize};

/// Points of a drawn path at most (the records are much denser).
const MAX_POINTS: usize = 2000;

/// A closed-loop job of the page.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlRequest {
    /// The scenario file.
    #[serde(default)]
    pub scenario: ScenarioFile,
    /// The start set, deg.
    #[serde(default = "default_starts")]
    pub starts_deg: Vec<f64>,
    /// Index of the start in the set.
    #[serde(default)]
    pub start: usize,
    /// The controller, the loop, the uncertainty and the seed.
    #[serde(default)]
    pub spec: ControlSpec,
    /// With `Some`: a Monte-Carlo study of this size instead of one run.
    #[serde(default)]
    pub monte_carlo: Option<MonteCarloSpec>,
}

/// A path to draw: points, m.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Drawn {
    /// x, m.
    pub x: Vec<f64>,
    /// y, m.
    pub y: Vec<f64>,
}

impl Drawn {
    /// At most [`MAX_POINTS`] of `path`'s points, its ends kept.
    fn of(path: &CyclePath) -> Self {
        let n = path.len();
        let every = n.div_ceil(MAX_POINTS).max(1);
        let mut d = Self::default();
        for i in (0..n)
            .step_by(every)
            .chain((n > 0 && !(n - 1).is_multiple_of(every)).then_some(n - 1))
        {
            d.x.push(path.x[i]);
            d.y.push(path.y[i]);
        }
        d
    }
}

/// One loop run: its path and its torque per tick.
#[derive(Debug, Clone, Serialize)]
pub struct LoopDrawn {
    /// The figures, as `hfm control --json` reports them.
    pub figures: LoopFigures,
    /// The TCP path.
    pub path: Drawn,
    /// Tick times, s.
    pub t: Vec<f64>,
    /// Commanded torque per tick, N m.
    pub command: Vec<f64>,
    /// Applied torque per tick (with noise), N m.
    pub applied: Vec<f64>,
}

impl LoopDrawn {
    fn of(figures: LoopFigures, r: &LoopRecord) -> Self {
        Self {
            figures,
            path: r.path.as_ref().map(Drawn::of).unwrap_or_default(),
            t: r.ticks.iter().map(|k| k.t).collect(),
            command: r.ticks.iter().map(|k| k.command).collect(),
            applied: r.ticks.iter().map(|k| k.applied).collect(),
        }
    }
}

/// The closed loop beside the open loop.
#[derive(Debug, Clone, Serialize)]
pub struct ControlAnswer {
    /// The feed-forward torque, N m.
    pub torque: f64,
    /// The desired path.
    pub desired: Drawn,
    /// The closed loop.
    pub closed: LoopDrawn,
    /// The open loop, on the same plant and noise.
    pub open: LoopDrawn,
    /// |error at the watched angle| of the open loop over the closed loop's.
    pub error_ratio_open_closed: Option<f64>,
}

/// The bands of a Monte-Carlo study: per swept angle, the runs' mean TCP
/// and spread.
#[derive(Debug, Clone, Serialize)]
pub struct BandsAnswer {
    /// The feed-forward torque, N m.
    pub torque: f64,
    /// Mean TCP per angle, x, m (NaN, as null, where a run never got there).
    pub mean_x: Vec<f64>,
    /// Mean TCP per angle, y, m.
    pub mean_y: Vec<f64>,
    /// Spread per angle, m.
    pub spread: Vec<f64>,
    /// The spread's figures, as `hfm montecarlo --json` reports them.
    pub figures: Spread,
}

/// The page's default uncertainty for the closed loop: the paper's (5 %
/// parameter error, 2 % noise), as Monte-Carlo studies default to.
pub fn default_uncertainty() -> Uncertainty {
    MonteCarloSpec::uncertainty()
}

fn chain_and_start(r: &ControlRequest) -> Result<(Chain, State, ControlSpec), String> {
    let (s, start) = at_start(&r.scenario, &r.starts_deg, r.start)?;
    let mut spec = r.spec;
    spec.loop_options.solver = s.scenario.solver;
    spec.validate().map_err(|e| e.to_string())?;
    Ok((s.chain, start, spec))
}

/// One closed-loop run and the open loop ([`run_control`]).
pub fn control(r: &ControlRequest) -> Result<ControlAnswer, String> {
    let (chain, start, spec) = chain_and_start(r)?;
    let run = run_control(&chain, &start, &spec)
        .map_err(|e| e.to_string())?
        .map_err(|u| format!("unreachable: {}", u.reason))?;
    let o = &run.outcome;
    Ok(ControlAnswer {
        torque: run.prepared.tau0,
        desired: Drawn::of(&o.desired),
        closed: LoopDrawn::of(run.closed.clone(), &o.closed_record),
        open: LoopDrawn::of(run.open.clone(), &o.open_record),
        error_ratio_open_closed: run.error_ratio_open_closed,
    })
}

/// A Monte-Carlo study's bands ([`run_monte_carlo`]).
pub fn bands(r: &ControlRequest) -> Result<BandsAnswer, String> {
    let (chain, start, spec) = chain_and_start(r)?;
    let mc = r.monte_carlo.unwrap_or_default();
    mc.validate().map_err(|e| e.to_string())?;
    let run = run_monte_carlo(&chain, &start, &spec, &mc)
        .map_err(|e| e.to_string())?
        .map_err(|u| format!("unreachable: {}", u.reason))?;
    let b = &run.bands;
    Ok(BandsAnswer {
        torque: run.prepared.tau0,
        mean_x: b.mean.iter().map(|p| p[0]).collect(),
        mean_y: b.mean.iter().map(|p| p[1]).collect(),
        spread: b.spread.clone(),
        figures: run.spread.clone(),
    })
}
