//! `hfm workspace`: coverage of the ideal workspace by the reachable sets of
//! sets of start configurations (paper Fig. 4).

use crate::args::{list, num, parse_list, ChainArgs, List, SolverArgs};
use crate::common::{self, ModelJson, Start, StartJson, STARTS_HELP};
use anyhow::{Context, Result};
use clap::Args;
use hfm_core::analysis::{coverage, CoverageOptions, Raster, TorqueSpec, TraceOptions};
use hfm_io::{format_f64, OutputTarget};
use serde::Serialize;
use std::io::{self, Write};
use std::time::Instant;

/// The start sets of the paper's Fig. 4, deg.
pub const FIG4_SETS: [&[f64]; 3] = [&[0.0], &[0.0, 180.0], &[0.0, 90.0, 180.0, 270.0]];
/// The paper's simulated torque range, N m.
pub const DEFAULT_RANGE: (f64, f64) = (-0.3, 0.3);
/// Default size of the polar raster: radii x angles.
pub const DEFAULT_POLAR: (usize, usize) = (100, 360);

/// Coverage of the ideal workspace by the reachable sets of start
/// configurations (paper Fig. 4).
///
/// The coverage of the ideal workspace (the disk of radius sum L_k) is
/// the area of the union of the reachable sets of the start configurations,
/// over the disk's area.
///
/// The reachable set of a start is the region swept by its first-cycle paths
/// for the torques given. For a continuous range (--torque-range) the region
/// between adjacent paths is filled and the torques are refined until
/// adjacent paths lie within --tolerance-cells cells; a range containing 0
/// also covers the band out to the rim (the tau -> 0 limit). For an explicit
/// list (--torques) only the region between adjacent listed paths is filled.
/// By default the three start sets of the paper's Fig. 4 are reported
/// together: {0}, {0, 180} and {0, 90, 180, 270} deg.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "--starts may be repeated: each occurrence is one start set \
    (--starts 0 --starts 0,90,180,270). The rasters (--raster, --polar-raster) are \
    those of the LAST start set (by default the four-start set); polar angles are \
    measured from the -y axis, counter-clockwise, in deg. The scenario file gives the \
    chain, the start and the solver (and [run] max_duration); its [input] and other \
    [run] keys are not used.\n\
    Examples: hfm workspace --json; hfm workspace --starts 0 --grid 200 --raster cov.csv; \
    hfm workspace --torques -0.09,-0.02,0.02,0.09.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 infeasible."
)]
pub struct WorkspaceArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    #[arg(long, value_name = "DEG[,DEG..]", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with_all = ["theta0", "omega0"], help_heading = "Starts",
          help = format!("{STARTS_HELP}; one start set per occurrence [default: the sets of \
                          Fig. 4: 0; 0,180; 0,90,180,270, or the single start of \
                          --theta0/--omega0 or the scenario file's [start]]"))]
    pub starts: Vec<List>,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          conflicts_with = "torques", help_heading = "Torques",
          help = format!("Continuous torque range, N m [default: {},{}, the paper's \
                          simulations]", num(DEFAULT_RANGE.0), num(DEFAULT_RANGE.1)))]
    pub torque_range: Option<List>,

    /// Only these torques, N m, comma-separated (non-zero): the region
    /// between adjacent listed paths is filled, nothing is refined
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Torques")]
    pub torques: Option<List>,

    #[arg(long, value_name = "N", help_heading = "Accuracy",
          help = format!("Raster cells across the diameter of the disk [default: {}]",
                         CoverageOptions::default().grid))]
    pub grid: Option<usize>,

    #[arg(long, value_name = "X", allow_negative_numbers = true, help_heading = "Accuracy",
          help = format!("Refine a range until adjacent paths lie within X cells \
                          [default: {}]", num(CoverageOptions::default().tolerance_cells)))]
    pub tolerance_cells: Option<f64>,

    #[arg(long, value_name = "N", help_heading = "Accuracy",
          help = format!("Largest number of traced paths per family; beyond it the result \
                          is reported as not converged [default: {}]",
                         CoverageOptions::default().max_torques))]
    pub max_torques: Option<usize>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Accuracy",
          help = format!("Give up a first cycle after this simulated time, s [default: {}]",
                         num(common::ANALYSIS_MAX_DURATION)))]
    pub max_duration: Option<f64>,

    /// Write the Cartesian raster of the last start set as CSV, cells inside
    /// the disk: i, j (column from the left, row from the bottom), x, y (cell
    /// centre, m), covered (0/1); `-` is stdout
    #[arg(long, value_name = "FILE.csv", help_heading = "Output")]
    pub raster: Option<OutputTarget>,

    /// Write the polar raster of the last start set as CSV: r (m), phi_deg
    /// (cell centre, from -y, counter-clockwise), covered (0/1); `-` is stdout
    #[arg(long, value_name = "FILE.csv", help_heading = "Output")]
    pub polar_raster: Option<OutputTarget>,

    #[arg(long, value_name = "NR,NPHI", value_parser = parse_list, help_heading = "Output",
          help = format!("Cells of the polar raster: radii x angles [default: {},{}]",
                         DEFAULT_POLAR.0, DEFAULT_POLAR.1))]
    pub polar_size: Option<List>,

    /// Print the result as one JSON document on stdout (else a summary on
    /// stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,
}

const RANGE_METHOD: &str = "continuous range: the reachable set of a start is the region \
    swept by its first-cycle paths; adjacent paths (by |torque|) are joined at equal \
    normalized time and the strips between them filled on the raster; the torques are \
    refined by bisection until adjacent paths lie within tolerance_cells cells; when the \
    range contains 0 the limit tau -> 0 (the chain turning quasi-statically, its TCP on the \
    rim) joins the family, refinement stops at 1e-4 max|tau| and the band between the rim \
    and that path is filled";
const LIST_METHOD: &str = "torque list: only the listed torques; the region between \
    adjacent listed first-cycle paths of the same sign (by |torque|, joined at equal \
    normalized time) is filled on the raster, without refinement and without the rim";
const SYMMETRY_NOTE: &str = "starts with all links at one angle, at rest, are rotations of \
    the start at 0 and negative torques mirror positive ones: such families are traced once";

#[derive(Debug, Clone, Serialize)]
struct PerStartJson {
    start: usize,
    angle_deg: Option<f64>,
    coverage: f64,
}

#[derive(Debug, Clone, Serialize)]
struct SetJson {
    starts_deg: Vec<Option<f64>>,
    coverage: f64,
    per_start: Vec<PerStartJson>,
}

#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
enum TorqueJson {
    Range { lo: f64, hi: f64 },
    List { list: Vec<f64> },
}

#[derive(Debug, Clone, Serialize)]
struct Parameters {
    #[serde(flatten)]
    model: ModelJson,
    torque: TorqueJson,
    starts: Vec<StartJson>,
    grid: usize,
    tolerance_cells: f64,
    max_torques: usize,
    max_duration: f64,
}

#[derive(Debug, Clone, Serialize)]
struct Outputs {
    raster: Option<String>,
    polar_raster: Option<String>,
    polar_size: [usize; 2],
    /// Index of the start set the rasters show.
    raster_set: usize,
}

#[derive(Debug, Clone, Serialize)]
struct Report {
    version: &'static str,
    command: &'static str,
    sets: Vec<SetJson>,
    grid: usize,
    cell_size: f64,
    disk_radius: f64,
    torques_evaluated: usize,
    torques: Vec<f64>,
    converged: bool,
    symmetry: bool,
    method: &'static str,
    method_description: String,
    parameters: Parameters,
    outputs: Outputs,
    wall_time: f64,
}

/// Run the subcommand.
pub fn run(a: &WorkspaceArgs) -> Result<()> {
    let setup = common::setup(&a.chain, &a.solver)?;
    // The start sets, and the distinct starts they use.
    let mut starts: Vec<Start> = Vec::new();
    let mut sets: Vec<Vec<usize>> = Vec::new();
    let mut add = |group: Vec<Start>| {
        let idx = group
            .into_iter()
            .map(|s| {
                let found = starts
                    .iter()
                    .position(|t| t.angle_deg == s.angle_deg && t.state == s.state);
                found.unwrap_or_else(|| {
                    starts.push(s);
                    starts.len() - 1
                })
            })
            .collect();
        sets.push(idx);
    };
    if !a.starts.is_empty() {
        for List(d) in &a.starts {
            add(common::starts_at(&setup.chain, d, "--starts")?);
        }
    } else if setup.explicit_start {
        add(vec![Start {
            angle_deg: None,
            state: setup.start.clone(),
        }]);
    } else {
        for d in FIG4_SETS {
            add(common::starts_at(&setup.chain, d, "--starts")?);
        }
    }

    let (spec, torque_json) = match (&a.torques, &a.torque_range) {
        (Some(List(v)), _) => (
            TorqueSpec::List(v.clone()),
            TorqueJson::List { list: v.clone() },
        ),
        (None, r) => {
            let (lo, hi) = match r {
                Some(r) => common::pair(r, "--torque-range", "LO,HI")?,
                None => DEFAULT_RANGE,
            };
            (TorqueSpec::Range { lo, hi }, TorqueJson::Range { lo, hi })
        }
    };
    let polar_size = match &a.polar_size {
        None => DEFAULT_POLAR,
        Some(v) => {
            let (nr, np) = common::pair(v, "--polar-size", "NR,NPHI")?;
            let ok = |x: f64| x.fract() == 0.0 && (1.0..=100_000.0).contains(&x);
            if !(ok(nr) && ok(np)) {
                return Err(crate::exit::UsageError(format!(
                    "--polar-size {}: needs two whole numbers of cells in 1..=100000",
                    list(&v.0)
                ))
                .into());
            }
            (nr as usize, np as usize)
        }
    };
    let defaults = CoverageOptions::default();
    let opts = CoverageOptions {
        grid: a.grid.unwrap_or(defaults.grid),
        tolerance_cells: a.tolerance_cells.unwrap_or(defaults.tolerance_cells),
        max_torques: a.max_torques.unwrap_or(defaults.max_torques),
        trace: TraceOptions {
            solver: setup.scenario.solver,
            max_duration: common::max_duration(&setup, a.max_duration)?,
            ..defaults.trace
        },
        ..defaults
    };
    if !(8..=20_000).contains(&opts.grid) {
        return Err(crate::exit::UsageError(format!(
            "--grid {}: must lie in 8..=20000 cells",
            opts.grid
        ))
        .into());
    }
    if !(opts.tolerance_cells.is_finite() && opts.tolerance_cells > 0.0) {
        return Err(crate::exit::UsageError(format!(
            "--tolerance-cells {}: must be positive and finite",
            num(opts.tolerance_cells)
        ))
        .into());
    }
    match &spec {
        TorqueSpec::Range { lo, hi } if !(lo.is_finite() && hi.is_finite() && lo < hi) => {
            return Err(crate::exit::UsageError(format!(
                "--torque-range {},{}: needs finite LO < HI (N m)",
                num(*lo),
                num(*hi)
            ))
            .into());
        }
        TorqueSpec::List(l) => {
            if let Some(t) = l.iter().find(|t| !t.is_finite() || **t == 0.0) {
                return Err(crate::exit::UsageError(format!(
                    "--torques {}: {} N m cannot be used: the torques must be finite and \
                     non-zero (a zero torque has no first cycle)",
                    list(l),
                    num(*t)
                ))
                .into());
            }
        }
        _ => {}
    }
    if opts.max_torques < 2 {
        return Err(crate::exit::UsageError(format!(
            "--max-torques {}: must be at least 2",
            opts.max_torques
        ))
        .into());
    }
    common::check_outputs(
        a.json,
        &[
            ("--raster", a.raster.as_ref()),
            ("--polar-raster", a.polar_raster.as_ref()),
        ],
    )?;
    let raster_out = common::open(a.raster.as_ref())?;
    let polar_out = common::open(a.polar_raster.as_ref())?;

    let clock = Instant::now();
    let states: Vec<_> = starts.iter().map(|s| s.state.clone()).collect();
    let pb = common::spinner(&format!(
        "computing the reachable sets of {} start(s) on a {} x {} grid",
        starts.len(),
        opts.grid,
        opts.grid
    ));
    let cov = coverage(&setup.chain, &states, &spec, &opts);
    pb.finish_and_clear();
    let cov = cov.context("computing the coverage")?;
    let union_of = |set: &[usize]| {
        let mut r = Raster::new(cov.raster.size, cov.raster.radius);
        for &i in set {
            r.union(&cov.start_rasters[i]);
        }
        r
    };
    let set_json: Vec<SetJson> = sets
        .iter()
        .map(|set| SetJson {
            starts_deg: set.iter().map(|&i| starts[i].angle_deg).collect(),
            coverage: union_of(set).coverage(),
            per_start: set
                .iter()
                .map(|&i| PerStartJson {
                    start: i,
                    angle_deg: starts[i].angle_deg,
                    coverage: cov.per_start[i],
                })
                .collect(),
        })
        .collect();
    let raster_set = sets.len() - 1;
    let last = union_of(&sets[raster_set]);
    let wall = clock.elapsed().as_secs_f64();

    common::commit(raster_out, |w| {
        hfm_io::tables::raster::write_raster(w, &last)
    })?;
    common::commit(polar_out, |w| write_polar(w, &last, polar_size))?;

    let rim = matches!(spec, TorqueSpec::Range { lo, hi } if lo <= 0.0 && hi >= 0.0);
    let mut description = match spec {
        TorqueSpec::Range { .. } => RANGE_METHOD.to_owned(),
        TorqueSpec::List(_) => LIST_METHOD.to_owned(),
    };
    if matches!(spec, TorqueSpec::Range { .. }) && !rim {
        description.push_str(" (this range does not contain 0: no rim band)");
    }
    if cov.symmetry {
        description.push_str("; symmetry: ");
        description.push_str(SYMMETRY_NOTE);
    }
    let report = Report {
        version: common::VERSION,
        command: "workspace",
        sets: set_json,
        grid: cov.grid,
        cell_size: cov.raster.cell(),
        disk_radius: cov.raster.radius,
        torques_evaluated: cov.torques.len(),
        torques: cov.torques.clone(),
        converged: cov.converged,
        symmetry: cov.symmetry,
        method: cov.method,
        method_description: description,
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            torque: torque_json,
            starts: starts
                .iter()
                .enumerate()
                .map(|(i, s)| s.to_json(i))
                .collect(),
            grid: opts.grid,
            tolerance_cells: opts.tolerance_cells,
            max_torques: opts.max_torques,
            max_duration: opts.trace.max_duration,
        },
        outputs: Outputs {
            raster: a.raster.as_ref().map(ToString::to_string),
            polar_raster: a.polar_raster.as_ref().map(ToString::to_string),
            polar_size: [polar_size.0, polar_size.1],
            raster_set,
        },
        wall_time: wall,
    };
    if !report.converged {
        common::eprint(&format!(
            "warning: the torque refinement stopped at --max-torques {} before adjacent paths \
             were within {} cells: the coverage is a lower bound\n",
            opts.max_torques,
            num(opts.tolerance_cells)
        ));
    }
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&human(&report, &starts));
        Ok(())
    }
}

fn write_polar(w: &mut impl Write, r: &Raster, (nr, nphi): (usize, usize)) -> io::Result<()> {
    let cells = r.polar(nr, nphi);
    w.write_all(b"r,phi_deg,covered\n")?;
    for k in 0..nr {
        let rad = (k as f64 + 0.5) / nr as f64 * r.radius;
        for l in 0..nphi {
            let deg = (l as f64 + 0.5) / nphi as f64 * 360.0;
            let c = u8::from(cells[k * nphi + l]);
            writeln!(w, "{},{},{c}", format_f64(rad), format_f64(deg))?;
        }
    }
    Ok(())
}

fn human(r: &Report, starts: &[Start]) -> String {
    let torque = match &r.parameters.torque {
        TorqueJson::Range { lo, hi } => format!("torque range [{}, {}] N m", num(*lo), num(*hi)),
        TorqueJson::List { list: l } => format!("torques {} N m", list(l)),
    };
    let mut out = format!(
        "coverage of the ideal workspace (radius {} m), {torque}, {} x {} grid\n",
        num(r.disk_radius),
        r.grid,
        r.grid
    );
    for s in &r.sets {
        let names: Vec<String> = s
            .per_start
            .iter()
            .map(|p| starts[p.start].label())
            .collect();
        out.push_str(&format!(
            "  starts {{{}}}: {:.2} %",
            names.join(", "),
            100.0 * s.coverage
        ));
        if s.per_start.len() > 1 {
            let each: Vec<String> = s
                .per_start
                .iter()
                .map(|p| format!("{:.2}", 100.0 * p.coverage))
                .collect();
            out.push_str(&format!(" (each: {} %)", each.join(", ")));
        }
        out.push('\n');
    }
    out.push_str(&format!(
        "method {}: {} torques traced, {}, symmetry {}; {:.2} s\n",
        r.method,
        r.torques_evaluated,
        if r.converged {
            "converged"
        } else {
            "NOT converged"
        },
        if r.symmetry { "used" } else { "not used" },
        r.wall_time
    ));
    for (flag, o) in [
        ("raster", &r.outputs.raster),
        ("polar raster", &r.outputs.polar_raster),
    ] {
        if let Some(o) = o {
            out.push_str(&format!(
                "{flag} of start set {} written to {o}\n",
                r.outputs.raster_set
            ));
        }
    }
    out
}
