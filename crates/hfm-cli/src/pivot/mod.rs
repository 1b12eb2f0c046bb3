//! `hfm pivot`: the paper's hypothesis that a pivot reduces the
//! uncertainty (Sec. VII, future work), measured: the spread of open-loop
//! runs reaching a target after touching a peg against the free chain's at
//! the same target, for the pegs given or over a grid of peg positions.

mod render;

use crate::args::{list, num, parse_list, ChainArgs, List, SolverArgs};
use crate::common::{self, FlagName, ModelJson};
use crate::control_args::uncertainty_args;
use crate::exit::{Infeasible, UsageError};
use anyhow::Result;
use clap::Args;
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::pivot::{
    compare, peg_grid, search, PivotComparison, PivotSearch, PivotSpec,
};
use hfm_io::tables::pivot_search::write_pivot_search;
use hfm_io::OutputTarget;
use serde::Serialize;
use std::time::Instant;

uncertainty_args!(
    /// Parameter error and noise of `pivot` (the paper's Sec. VI by default).
    PivotUncertaintyArgs,
    hfm_core::control::noise::Uncertainty::paper()
);

use hfm_core::control::pivot::{DEFAULT_PEG_RADIUS, DEFAULT_SEARCH_STEP};

/// Does a pivot reduce the uncertainty? The spread of open-loop runs that
/// reach --target after touching a peg, against the free chain's.
///
/// Two arms run the same Monte Carlo (--runs runs, the paper's 5 % parameter
/// error and 2 % noise by default; run i of each arm draws from (--seed, i)):
/// the free chain with its earliest torque through the target, and the chain
/// among the pegs with the earliest torque whose nominal path touches a peg
/// before it reaches the target. Each reports the spread sqrt(var x + var y)
/// of the runs' nearest approaches to the target (up to twice the nominal
/// arrival) and of their TCP at the nominal arrival time; spread_ratio =
/// pivot / free (below 1: the pivot reduces the uncertainty).
/// With --search X0,X1,Y0,Y1 (m) one peg of --peg-radius is tried at each
/// position of a grid of --search-step over that rectangle (inside the disk),
/// one at a time; -o writes one CSV row per position and `hfm plot pivot`
/// draws them. Units are SI (m, s, N m).
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Examples: hfm pivot --target -0.07,0.1212 --obstacle -0.012,0.09,0.005; \
    hfm pivot --target -0.07,0.1212 --search -0.08,0.08,-0.08,0.12 --search-step 0.04 \
    -o search.csv --json && hfm plot pivot --input search.csv --target -0.07,0.1212 -o \
    pivot.png.\n\
    The CSV (with --search and -o): x,y,radius (m), torque (N m), arrival, pivot_onset (s), \
    nearest_median, nearest_spread, at_arrival_spread (m), spread_ratio; empty after radius \
    where the position has no pivoting torque.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 the free chain or every peg \
    position has no torque for the target."
)]
pub struct PivotArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    /// The target, m: x,y
    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          required = true, help_heading = "Pivot")]
    pub target: List,

    #[arg(long, value_name = "N", allow_negative_numbers = true, help_heading = "Pivot",
          help = format!("Runs per arm [default: {}]", hfm_core::control::spec::DEFAULT_RUNS))]
    pub runs: Option<usize>,

    /// Base seed of the runs [default: 0]
    #[arg(
        long,
        value_name = "N",
        allow_negative_numbers = true,
        help_heading = "Pivot"
    )]
    pub seed: Option<u64>,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Pivot",
          help = format!("Torques searched for the target, N m [default: {}]",
                         list(&[crate::reach::DEFAULT_RANGE.0, crate::reach::DEFAULT_RANGE.1])))]
    pub torque_range: Option<List>,

    #[arg(long, value_name = "N", help_heading = "Pivot",
          help = format!("Torques per sign in the reach solver's bracketing grid [default: {}]",
                         hfm_core::analysis::reach::DEFAULT_GRID))]
    pub bracket_count: Option<usize>,

    /// Search peg positions over this rectangle, m: x0,x1,y0,y1 (instead of --obstacle)
    #[arg(long, value_name = "X0,X1,Y0,Y1", value_parser = parse_list,
          allow_hyphen_values = true, conflicts_with = "obstacles", help_heading = "Search")]
    pub search: Option<List>,

    #[arg(long, value_name = "M", allow_negative_numbers = true, requires = "search",
          help_heading = "Search",
          help = format!("Grid step of the search, m [default: {}]", num(DEFAULT_SEARCH_STEP)))]
    pub search_step: Option<f64>,

    #[arg(long, value_name = "M", allow_negative_numbers = true, requires = "search",
          help_heading = "Search",
          help = format!("Radius of the searched peg, m [default: {}]", num(DEFAULT_PEG_RADIUS)))]
    pub peg_radius: Option<f64>,

    #[command(flatten)]
    pub uncertainty: PivotUncertaintyArgs,

    /// With --search: write one CSV row per peg position to this file; `-` is stdout
    #[arg(
        long,
        short,
        value_name = "FILE.csv",
        requires = "search",
        help_heading = "Output"
    )]
    pub output: Option<OutputTarget>,

    /// Print the result as one JSON document on stdout (else a summary on stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,

    #[command(flatten)]
    pub obstacles: crate::args::ObstacleArgs,
}

#[derive(Debug, Clone, Serialize)]
struct Parameters {
    #[serde(flatten)]
    model: ModelJson,
    target: [f64; 2],
    runs: usize,
    seed: u64,
    uncertainty: Uncertainty,
    torque_range: [f64; 2],
    bracket_count: usize,
    /// With --search.
    search: Option<[f64; 4]>,
    search_step: Option<f64>,
    peg_radius: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
struct Report {
    version: &'static str,
    command: &'static str,
    parameters: Parameters,
    /// Without --search: the free chain against the pegs given.
    comparison: Option<PivotComparison>,
    /// With --search.
    search: Option<PivotSearch>,
    output: Option<String>,
    threads: usize,
    wall_time: f64,
}

fn spec(a: &PivotArgs, setup: &common::Setup) -> Result<PivotSpec> {
    let (x, y) = common::pair(&a.target, "--target", "X,Y")?;
    let mut s = PivotSpec::new([x, y]);
    let mut names = vec![
        FlagName::new("target", "--target", "m").shown(list(&a.target.0)),
        FlagName::new("runs", "--runs", ""),
        FlagName::new("grid", "--bracket-count", ""),
    ];
    s.runs = a.runs.unwrap_or(s.runs);
    s.seed = a.seed.unwrap_or(s.seed);
    if let Some(r) = &a.torque_range {
        s.reach.torque_range = common::pair(r, "--torque-range", "LO,HI")?;
        names.push(FlagName::new("torque_range", "--torque-range", "N m").shown(list(&r.0)));
    }
    s.reach.grid = a.bracket_count.unwrap_or(s.reach.grid);
    s.reach.solver = setup.scenario.solver;
    s.uncertainty = a.uncertainty.resolve()?;
    s.validate().map_err(|e| common::spec_error(e, &names))?;
    Ok(s)
}

/// Run the subcommand.
pub fn run(a: &PivotArgs) -> Result<()> {
    let setup = common::setup_among(&a.chain, &a.solver, &a.obstacles)?;
    let spec = spec(a, &setup)?;
    let area = match &a.search {
        None if setup.scenario.obstacles.is_empty() => {
            return Err(UsageError(
                "pivot needs a peg: --obstacle X,Y,R (or [[obstacle]] in the scenario), \
                 or --search X0,X1,Y0,Y1 for a grid of positions"
                    .into(),
            )
            .into())
        }
        None => None,
        Some(v) => match v.0.as_slice() {
            &[x0, x1, y0, y1] => Some([x0, x1, y0, y1]),
            _ => {
                return Err(UsageError(format!(
                    "--search {}: needs 4 numbers X0,X1,Y0,Y1 (m)",
                    list(&v.0)
                ))
                .into())
            }
        },
    };
    let step = a.search_step.unwrap_or(DEFAULT_SEARCH_STEP);
    let radius = a.peg_radius.unwrap_or(DEFAULT_PEG_RADIUS);
    let pegs = match area {
        Some(r) => Some(
            peg_grid(&setup.chain, spec.target, r, step, radius).map_err(|e| {
                let names = [
                    FlagName::new("search_step", "--search-step", "m"),
                    FlagName::new("peg_radius", "--peg-radius", "m"),
                    FlagName::new("search_area", "--search", "m")
                        .shown(a.search.as_ref().map_or(String::new(), |v| list(&v.0))),
                ];
                common::spec_error(e, &names)
            })?,
        ),
        None => None,
    };
    common::check_outputs(a.json, &[("--output", a.output.as_ref())])?;
    let out = common::open(a.output.as_ref())?;
    let clock = Instant::now();
    let (comparison, found) = match &pegs {
        None => {
            let pb = common::spinner(&format!("{} runs per arm", spec.runs));
            let c = compare(&setup.chain, &setup.start, &spec);
            pb.finish_and_clear();
            (
                Some(c.map_err(|e| anyhow::Error::new(e).context("the pivot study failed"))?),
                None,
            )
        }
        Some(pegs) => {
            let pb = common::progress_bar(pegs.len() as u64, "peg positions");
            let contact = setup.scenario.contact;
            let s = search(&setup.chain, &setup.start, &spec, pegs, contact, &|k| {
                pb.set_position(k as u64)
            });
            pb.finish_and_clear();
            (
                None,
                Some(s.map_err(|e| anyhow::Error::new(e).context("the pivot search failed"))?),
            )
        }
    };
    if let Some(s) = &found {
        common::commit(out, |w| write_pivot_search(w, s))?;
    } else {
        drop(out);
    }
    let report = Report {
        version: common::VERSION,
        command: "pivot",
        parameters: Parameters {
            model: ModelJson::of(&setup.scenario),
            target: spec.target,
            runs: spec.runs,
            seed: spec.seed,
            uncertainty: spec.uncertainty,
            torque_range: [spec.reach.torque_range.0, spec.reach.torque_range.1],
            bracket_count: spec.reach.grid,
            search: area,
            search_step: area.map(|_| step),
            peg_radius: area.map(|_| radius),
        },
        comparison,
        search: found,
        output: a.output.as_ref().map(ToString::to_string),
        threads: rayon::current_num_threads(),
        wall_time: clock.elapsed().as_secs_f64(),
    };
    if a.json {
        common::print_json(&report)?;
    } else {
        common::eprint(&render::human(&report));
    }
    render::infeasible(&report).map_or(Ok(()), |m| Err(Infeasible(m).into()))
}
