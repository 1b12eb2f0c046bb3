//! The page's jobs, each one library call of hfm-core on a [`Setup`].

use crate::setup::{at_start, default_starts, setup, starts, Setup};
use hfm_core::analysis::coverage_spec::{run_coverage, CoverageResult};
use hfm_core::analysis::plan::PlanOptions;
use hfm_core::analysis::reach::{run_reach, torque_path, ReachRun, ReachSpec};
use hfm_core::analysis::{CoverageSpec, ReachOptions};
use hfm_core::contact::Peg;
use hfm_core::control::spec::{ControlSpec, MonteCarloSpec};
use hfm_core::dynamics::kinematics::joint_positions_into;
use hfm_core::{run_chain, Chain, Scenario, State, Stop};
use hfm_io::scenario::ScenarioFile;
use hfm_io::tables::cycle_path::write_path;
use serde::{Deserialize, Serialize};

/// The page's raster: cells across the ideal disk's diameter. The CLI's
/// default (400) is finer; the page refines up to this one so that a change
/// of the chain or the starts is answered within a second.
pub const PAGE_GRID: usize = 200;

/// The animation's frames per simulated second.
pub const FRAME_RATE: f64 = 240.0;

/// The defaults of every panel.
#[derive(Debug, Clone, Serialize)]
pub struct Defaults {
    /// The default scenario, as a scenario file.
    pub scenario: ScenarioFile,
    /// The default start set, deg.
    pub starts_deg: Vec<f64>,
    /// The reach search's options.
    pub reach: ReachOptions,
    /// The page's raster ([`PAGE_GRID`]).
    pub page_grid: usize,
    /// [`FRAME_RATE`].
    pub frame_rate: f64,
    /// The closed loop's spec, with the page's uncertainty
    /// ([`crate::control::default_uncertainty`]).
    pub control: ControlSpec,
    /// The Monte-Carlo study's size.
    pub monte_carlo: MonteCarloSpec,
    /// The planner's options (`hfm plan`'s defaults).
    pub plan: PlanOptions,
    /// The page's quick plan shape ([`quick_plan`]).
    pub quick_plan: PlanOptions,
}

/// A coarser plan search than `hfm plan`'s default (3 first torques per
/// sign, a switch every 0.04 s), offered in the page beside the default
/// (which the page selects since the search deepens its horizon).
pub fn quick_plan() -> PlanOptions {
    PlanOptions {
        first_grid: 3,
        switch_step: 0.04,
        ..PlanOptions::default()
    }
}

/// The defaults.
pub fn defaults() -> Defaults {
    Defaults {
        scenario: ScenarioFile::from_scenario(&Scenario::default()),
        starts_deg: default_starts(),
        reach: ReachOptions::default(),
        page_grid: PAGE_GRID,
        frame_rate: FRAME_RATE,
        control: ControlSpec {
            uncertainty: crate::control::default_uncertainty(),
            ..ControlSpec::default()
        },
        monte_carlo: MonteCarloSpec::default(),
        plan: PlanOptions::default(),
        quick_plan: quick_plan(),
    }
}

/// A scenario to check and draw.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioRequest {
    /// The scenario file (missing fields: the defaults).
    #[serde(default)]
    pub scenario: ScenarioFile,
    /// The start set, deg.
    #[serde(default = "default_starts")]
    pub starts_deg: Vec<f64>,
    /// A chosen torque, N m, and the index of its start: the file to export
    /// then runs that torque's first cycle from that start.
    #[serde(default)]
    pub chosen: Option<(f64, usize)>,
}

/// A scenario checked.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioAnswer {
    /// The scenario file, which `hfm simulate --scenario` accepts.
    pub toml: String,
    /// Radius of the ideal workspace (the chain's reach), m.
    pub reach: f64,
    /// Number of links.
    pub links: usize,
    /// The chain at each start: its joints from the motor axis to the TCP, m.
    pub starts: Vec<Vec<[f64; 2]>>,
    /// The pegs.
    pub obstacles: Vec<Peg>,
    /// Half-thickness of the links, m.
    pub link_radius: f64,
}

/// Check and draw a scenario.
pub fn scenario(r: &ScenarioRequest) -> Result<ScenarioAnswer, String> {
    let Setup {
        mut scenario,
        chain,
    } = setup(&r.scenario)?;
    let states = starts(&chain, &r.starts_deg)?;
    let drawn = states
        .iter()
        .map(|s| {
            let mut p = vec![[0.0; 2]; chain.links() + 1];
            joint_positions_into(&chain, &s.theta, &mut p);
            p
        })
        .collect();
    if let Some((torque, start)) = r.chosen {
        let s = states
            .get(start)
            .ok_or_else(|| format!("chosen: start {start} is not in the start set"))?;
        scenario.torque = torque;
        scenario.theta0 = s.theta.clone();
        scenario.omega0 = s.omega.clone();
        scenario.stop = Stop::FirstCycle {
            max_duration: ReachOptions::default().max_duration,
        };
        scenario.build().map_err(|e| e.to_string())?;
    }
    Ok(ScenarioAnswer {
        toml: ScenarioFile::from_scenario(&scenario).to_toml(),
        reach: chain.reach(),
        links: chain.links(),
        starts: drawn,
        obstacles: scenario.obstacles.clone(),
        link_radius: scenario.contact.link_radius,
    })
}

/// A target to reach (`hfm reach`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReachRequest {
    /// The scenario file.
    #[serde(default)]
    pub scenario: ScenarioFile,
    /// The start set, deg.
    #[serde(default = "default_starts")]
    pub starts_deg: Vec<f64>,
    /// The target and the search.
    pub spec: ReachSpec,
}

/// Every torque that reaches the target ([`run_reach`]).
pub fn reach(r: &ReachRequest) -> Result<ReachRun, String> {
    let s = setup(&r.scenario)?;
    let mut spec = r.spec;
    spec.options.solver = s.scenario.solver;
    let states = starts(&s.chain, &r.starts_deg)?;
    run_reach(&s.chain, &states, &spec).map_err(|e| e.to_string())
}

/// One torque's first cycle, to animate.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathRequest {
    /// The scenario file.
    #[serde(default)]
    pub scenario: ScenarioFile,
    /// The start set, deg.
    #[serde(default = "default_starts")]
    pub starts_deg: Vec<f64>,
    /// Index of the start in the set.
    #[serde(default)]
    pub start: usize,
    /// The constant motor torque, N m.
    pub torque: f64,
    /// The time cap of the first cycle (the reach search's options).
    #[serde(default)]
    pub options: ReachOptions,
    /// Also write the path as the CSV of `hfm reach -o` (t, x, y, r, phi).
    #[serde(default)]
    pub csv: bool,
}

/// The chain at [`FRAME_RATE`].
#[derive(Debug, Clone, Serialize)]
pub struct Frames {
    /// Frame times, s.
    pub t: Vec<f64>,
    /// Per frame, the joints from the motor axis to the TCP, `x0, y0, x1,
    /// y1, ...`, m.
    pub joints: Vec<Vec<f64>>,
}

/// The chain from `start` under `scenario`'s input (its torque or plan) for
/// `duration` (s), at [`FRAME_RATE`] ([`run_chain`]).
pub fn frames(
    chain: &Chain,
    start: &State,
    scenario: &mut Scenario,
    duration: f64,
) -> Result<Frames, String> {
    scenario.stop = Stop::Duration {
        duration: duration.max(1.0 / FRAME_RATE),
    };
    scenario.sample_interval = 1.0 / FRAME_RATE;
    let n = chain.links();
    let mut f = Frames {
        t: Vec::new(),
        joints: Vec::new(),
    };
    let mut p = vec![[0.0; 2]; n + 1];
    run_chain(chain.clone(), start, scenario, |c, s| {
        joint_positions_into(c, &s.y[..n], &mut p);
        f.t.push(s.t);
        f.joints.push(p.iter().flatten().copied().collect());
    })
    .map_err(|e| e.to_string())?;
    Ok(f)
}

/// A first cycle: the chain at [`FRAME_RATE`] and the TCP path.
#[derive(Debug, Clone, Serialize)]
pub struct PathAnswer {
    /// The chain.
    #[serde(flatten)]
    pub frames: Frames,
    /// The TCP path as the reach search traces it: times (s) and points (m).
    pub path_t: Vec<f64>,
    /// Its x, m.
    pub path_x: Vec<f64>,
    /// Its y, m.
    pub path_y: Vec<f64>,
    /// Whether the first cycle was completed within the cap.
    pub completed: bool,
    /// The path as CSV, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub csv: Option<String>,
}

/// Trace one torque's first cycle ([`torque_path`]) and the chain along it
/// ([`run_chain`]).
pub fn path(r: &PathRequest) -> Result<PathAnswer, String> {
    let (
        Setup {
            mut scenario,
            chain,
        },
        start,
    ) = at_start(&r.scenario, &r.starts_deg, r.start)?;
    let start = &start;
    let mut options = r.options;
    options.solver = scenario.solver;
    options.validate().map_err(|e| e.to_string())?;
    let path = torque_path(&chain, start, r.torque, &options).map_err(|e| e.to_string())?;
    let end = path.t.last().copied().unwrap_or(0.0);
    scenario.torque = r.torque;
    let frames = frames(&chain, start, &mut scenario, end)?;
    let csv = if r.csv {
        let mut w = Vec::new();
        write_path(&mut w, &path).map_err(|e| e.to_string())?;
        Some(String::from_utf8(w).map_err(|e| e.to_string())?)
    } else {
        None
    };
    Ok(PathAnswer {
        frames,
        completed: path.completed,
        path_t: path.t,
        path_x: path.x,
        path_y: path.y,
        csv,
    })
}

/// A coverage map (`hfm workspace`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoverageRequest {
    /// The scenario file.
    #[serde(default)]
    pub scenario: ScenarioFile,
    /// The start sets, the torques and the raster.
    #[serde(default)]
    pub spec: CoverageSpec,
}

/// A coverage map and the raster of its last start set.
#[derive(Debug, Clone, Serialize)]
pub struct CoverageAnswer {
    /// The figures, as `hfm workspace --json` reports them.
    pub figures: CoverageResult,
    /// Cells across the diameter.
    pub size: usize,
    /// Radius of the raster's disk, m.
    pub radius: f64,
    /// The covered cells, row-major from the bottom row (y = -radius) up, one
    /// character `0` or `1` per cell.
    pub cells: String,
}

/// The coverage of the spec's start sets ([`run_coverage`]).
pub fn coverage(r: &CoverageRequest) -> Result<CoverageAnswer, String> {
    let s = setup(&r.scenario)?;
    let figures =
        run_coverage(&s.chain, None, &s.scenario.solver, &r.spec).map_err(|e| e.to_string())?;
    let raster = &figures.raster;
    let cells = raster
        .cells
        .iter()
        .map(|&c| if c { '1' } else { '0' })
        .collect();
    Ok(CoverageAnswer {
        size: raster.size,
        radius: raster.radius,
        cells,
        figures,
    })
}
