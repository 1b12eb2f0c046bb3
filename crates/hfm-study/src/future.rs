//! "Future work, tried": the paper's closing hypothesis (Sec. VII) - "by
//! allowing the center part of the HFM to collide with the environment, the
//! workspace can be increased, while reducing uncertainty" - put to three
//! tests with one peg (docs/obstacles.md): the workspace with and without
//! it, a target of the free chain's unreachable core reached round it, and
//! the spread of open-loop runs that pivot on it against the free chain's;
//! and the paper's other line of future work, elastic manipulators: the
//! workspace of the chain with torsional springs in its passive joints.

use crate::context::Study;
use crate::error::{During, Result};
use crate::paper::{Claim, Progress};
use hfm_core::analysis::coverage::TorqueSpec;
use hfm_core::analysis::{reach, run_coverage, CoverageSpec, ReachOptions, ReachResult};
use hfm_core::contact::{ContactModel, Peg};
use hfm_core::control::pivot::{compare, Outcome, PivotComparison, PivotSpec};
use serde::Serialize;

/// The fixed choices of the three tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FuturePresets {
    /// The peg `(x, y, R)`, m: above the base, where the middle link strikes it.
    pub peg: [f64; 3],
    /// Raster cells across the diameter of the coverage.
    pub grid: usize,
    /// rtol = atol of every run (contact runs are long; 1e-6 errs far below a cell).
    pub tol: f64,
    /// A target of the free chain's unreachable core, m.
    pub core_target: [f64; 2],
    /// Torques per sign of the reach solver's grid for it.
    pub core_grid: usize,
    /// The pivot study's target, m: behind the peg as seen from the base.
    pub pivot_target: [f64; 2],
    /// The joint springs of the elastic study, `(stiffness N m/rad, rest
    /// angle rad)` in every passive joint.
    pub springs: [(f64, f64); 5],
    /// The axial springs of the extensible study, `(stiffness N/m, damping N
    /// s/m)` in every link.
    pub axial: [(f64, f64); 3],
}

/// The presets (the README's measurements, at a coarser coverage grid).
pub const FUTURE: FuturePresets = FuturePresets {
    peg: [-0.012, 0.09, 0.005],
    grid: 100,
    tol: 1e-6,
    core_target: [0.0, 0.03],
    core_grid: 12,
    pivot_target: [-0.07, 0.1212],
    springs: [
        (0.01, 0.0),
        (0.03, 0.0),
        (0.1, 0.0),
        (0.03, 1.0),
        (0.1, 1.0),
    ],
    axial: [(300.0, 0.05), (1000.0, 0.05), (1e4, 0.05)],
};

/// Number of steps [`future_work`] reports to its [`Progress`].
pub const FUTURE_STEPS: u64 = 5;

/// The workspace of one elastic chain.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ElasticCoverage {
    /// Spring stiffness in every passive joint, N m/rad.
    pub stiffness: f64,
    /// Their rest angle (relative), rad.
    pub rest_angle: f64,
    /// Coverage from the start at 0 deg, torques in [-0.3, 0.3] N m.
    pub coverage: f64,
}

/// The workspace of one chain with extensible links.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ExtensibleCoverage {
    /// Axial stiffness of every link, N/m.
    pub axial_stiffness: f64,
    /// Their damping, N s/m.
    pub axial_damping: f64,
    /// Radius of the ideal disk (the farthest traced TCP), m.
    pub disk_radius: f64,
    /// Coverage of that disk from the start at 0 deg, torques in [-0.3, 0.3] N m.
    pub coverage: f64,
    /// Coverage of the rigid disk (the chain's reach) from the same start.
    pub rigid_disk_coverage: f64,
}

/// The three results.
#[derive(Debug, Clone, Serialize)]
pub struct FutureWork {
    /// The peg.
    pub peg: Peg,
    /// Coverage from the start at 0 deg, torques in [-0.3, 0.3] N m: free, among the peg,
    /// robust among the peg, opened and shadowed by it.
    pub coverage: [f64; 5],
    /// Torques that reach the core target among the peg (none for the free chain).
    pub core_torques: Vec<f64>,
    /// Why the free chain does not reach the core target.
    pub core_free_reason: Option<String>,
    /// The pivot study.
    pub pivot: PivotComparison,
    /// The elastic study: the free chain's coverage with each of
    /// [`FuturePresets::springs`].
    pub elastic: Vec<ElasticCoverage>,
    /// The extensible study: the free chain's coverage with each of
    /// [`FuturePresets::axial`].
    pub extensible: Vec<ExtensibleCoverage>,
    /// The three claims beside this run's values.
    pub claims: Vec<Claim>,
}

fn pct(v: f64) -> String {
    format!("{:.2} %", 100.0 * v)
}

/// Run the three tests on `study`'s chain with `runs` Monte-Carlo runs per arm.
pub fn future_work(study: &Study, runs: usize, progress: &mut dyn Progress) -> Result<FutureWork> {
    let f = FUTURE;
    let peg = Peg::new(f.peg[0], f.peg[1], f.peg[2]);
    let free = study.chain.without_obstacles();
    let pegged = (free.clone())
        .with_obstacles(&[peg], ContactModel::default())
        .during("placing the peg")?;
    let mut solver = study.solver;
    solver.tol.rtol = f.tol;
    solver.tol.atol = f.tol;
    let start = study.start(0.0);

    progress.start("future work: the workspace with a peg");
    let spec = CoverageSpec {
        start_sets_deg: vec![vec![0.0]],
        torques: TorqueSpec::Range { lo: -0.3, hi: 0.3 },
        grid: f.grid,
        ..CoverageSpec::default()
    };
    let cov = run_coverage(&pegged, None, &solver, &spec).during("the coverage among the peg")?;
    let set = &cov.sets[0];
    let without = set.without_pegs.expect("a coverage among pegs compares");
    let coverage = [
        without.coverage,
        set.coverage,
        set.robust_coverage.unwrap_or(f64::NAN),
        without.opened,
        without.shadowed,
    ];
    progress.finish("future work: the workspace with a peg");

    progress.start("future work: reaching the free chain's core");
    let o = ReachOptions {
        grid: f.core_grid,
        solver,
        ..ReachOptions::default()
    };
    let starts = std::slice::from_ref(&start);
    let core_free_reason = match reach(&free, starts, f.core_target, &o).during("reach, free")? {
        ReachResult::Unreachable { reason, .. } => Some(reason),
        ReachResult::Reached(_) => None,
    };
    let core_torques = match reach(&pegged, starts, f.core_target, &o).during("reach, peg")? {
        ReachResult::Reached(s) => s.iter().map(|s| s.torque).collect(),
        ReachResult::Unreachable { .. } => vec![],
    };
    progress.finish("future work: reaching the free chain's core");

    progress.start("future work: the spread about a pivot");
    let mut ps = PivotSpec::new(f.pivot_target);
    ps.runs = runs;
    ps.reach.solver = solver;
    let pivot = compare(&pegged, &start, &ps).during("the pivot study")?;
    progress.finish("future work: the spread about a pivot");

    progress.start("future work: elastic joints");
    let mut elastic = Vec::new();
    for &(k, q0) in &f.springs {
        let springy = free.with_springs(&[k], &[q0]).during("the springs")?;
        let cov =
            run_coverage(&springy, None, &solver, &spec).during("the coverage with springs")?;
        elastic.push(ElasticCoverage {
            stiffness: k,
            rest_angle: q0,
            coverage: cov.sets[0].coverage,
        });
    }
    progress.finish("future work: elastic joints");

    progress.start("future work: extensible links");
    let mut extensible = Vec::new();
    for &(k, c) in &f.axial {
        let stretchy = free.with_axial(&[k], &[c]).during("the axial springs")?;
        let cov = run_coverage(&stretchy, None, &solver, &spec)
            .during("the coverage with extensible links")?;
        extensible.push(ExtensibleCoverage {
            axial_stiffness: k,
            axial_damping: c,
            disk_radius: cov.disk_radius,
            coverage: cov.sets[0].coverage,
            rigid_disk_coverage: cov.sets[0].rigid_disk_coverage.unwrap_or(f64::NAN),
        });
    }
    progress.finish("future work: extensible links");

    let arm = |o: &Outcome| {
        o.arm()
            .map(|a| (a.approach.nearest_spread, a.approach.at_arrival_spread))
    };
    let spread = match (arm(&pivot.free), arm(&pivot.pivot)) {
        (Some(fr), Some(pv)) => format!(
            "at ({}, {}) m, {runs} runs: nearest-approach spread {:.2} mm free, {:.2} mm pivoting \
             (ratio {:.2}); at the arrival time {:.2} mm vs {:.2} mm",
            f.pivot_target[0],
            f.pivot_target[1],
            1e3 * fr.0,
            1e3 * pv.0,
            pv.0 / fr.0,
            1e3 * fr.1,
            1e3 * pv.1
        ),
        _ => "no arm to compare (a torque was not found)".into(),
    };
    let claims = vec![
        Claim {
            claim: "a peg as pivot point increases the workspace",
            paper: "\"the workspace can be increased\" (future work)",
            hfm: format!(
                "coverage from start 0: {} free, {} with the peg (robust {}); it opens {}, \
                 shadows {}",
                pct(coverage[0]),
                pct(coverage[1]),
                pct(coverage[2]),
                pct(coverage[3]),
                pct(coverage[4])
            ),
        },
        Claim {
            claim: "reach a point the free chain cannot",
            paper: "(reaching among obstacles, Sec. I)",
            hfm: format!(
                "({}, {}) m: {}; {} torque(s) with the peg{}",
                f.core_target[0],
                f.core_target[1],
                if core_free_reason.is_some() {
                    "unreachable free"
                } else {
                    "reachable free"
                },
                core_torques.len(),
                core_torques
                    .first()
                    .map_or(String::new(), |t| format!(", e.g. {t:.4} N m"))
            ),
        },
        Claim {
            claim: "a pivot reduces the uncertainty",
            paper: "\"while reducing uncertainty\" (future work)",
            hfm: spread,
        },
        Claim {
            claim: "elastic joints change the workspace",
            paper: "\"hyperflexible elastic manipulators\" (future work)",
            hfm: format!(
                "coverage from start 0 with springs in joints 2..N: {} free; {}",
                pct(coverage[0]),
                elastic
                    .iter()
                    .map(|e| format!(
                        "{} with {} N m/rad{}",
                        pct(e.coverage),
                        e.stiffness,
                        if e.rest_angle != 0.0 {
                            format!(" curled {} rad", e.rest_angle)
                        } else {
                            String::new()
                        }
                    ))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        },
        Claim {
            claim: "extensible links enlarge the workspace",
            paper: "\"elastic manipulators which can also elongate to increase the workspace\" \
                    (future work)",
            hfm: format!(
                "from start 0, rigid links cover {} of the {} m disk; {}",
                pct(coverage[0]),
                hfm_core::text::short(free.reach()),
                extensible
                    .iter()
                    .map(|e| format!(
                        "with {} N/m they reach {:.3} m and cover {} of that disk ({} of the rigid one)",
                        hfm_core::text::short(e.axial_stiffness),
                        e.disk_radius,
                        pct(e.coverage),
                        pct(e.rigid_disk_coverage)
                    ))
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        },
    ];
    Ok(FutureWork {
        peg,
        coverage,
        core_torques,
        core_free_reason,
        pivot,
        elastic,
        extensible,
        claims,
    })
}
