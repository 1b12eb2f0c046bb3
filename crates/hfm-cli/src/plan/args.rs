//! The flags of `hfm plan`: the target and the torque limits, the search,
//! the Monte Carlo of the chosen plan, the outputs.

use crate::args::{num, parse_list, ChainArgs, List, SolverArgs};
use clap::Args;
use hfm_core::analysis::plan::PlanOptions;
use hfm_io::OutputTarget;

#[derive(Debug, Clone, Args)]
#[command(
    about = "Plan a torque that switches once to bring the TCP through a target",
    after_help = "The search: first torques (--first-grid per sign, geometric in the range), \
    switching times every --switch-step s up to --max-switch s (on the 250 Hz control grid), \
    and from each switch the second torque solved as the reach solver does among pegs (the \
    path's nearest approach to the target, bracketed and solved on the torque). Plans are \
    listed by --objective (the earliest passage by default); the first is chosen and re-simulated with DOP853 at rtol = \
    atol = 1e-12 (miss_distance). For the earliest passage the paths are first traced only to a \
    horizon (2 x --switch-step, doubled until a plan passes within it: JSON `horizon`, s), so \
    `plans` lists those passing within it; --all searches the whole paths.\n\
    Examples: hfm plan --target 0,0.03 --json; hfm plan --target 0,0 -o plan.toml.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 no plan found (the nearest is named)."
)]
pub struct PlanArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    /// The target, m: x,y in the plane of the chain
    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          required = true, help_heading = "Target")]
    pub target: List,

    #[arg(long, value_name = "LO,HI", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Target",
          help = format!("Torque limits, N m [default: {},{}]",
                         num(dflt().reach.torque_range.0), num(dflt().reach.torque_range.1)))]
    pub torque_range: Option<List>,

    #[arg(long, value_name = "N", help_heading = "Search",
          help = format!("First torques per sign [default: {}]", dflt().first_grid))]
    pub first_grid: Option<usize>,

    /// Random first torques added to the grid's (a random sign, a
    /// log-uniform magnitude over the grid's span) [default: 0]
    #[arg(long, value_name = "N", help_heading = "Search")]
    pub random_firsts: Option<usize>,

    /// Seed of the random first torques [default: 0]
    #[arg(
        long,
        value_name = "SEED",
        requires = "random_firsts",
        help_heading = "Search"
    )]
    pub search_seed: Option<u64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Search",
          help = format!("Step of the switching times, s, a multiple of 1/250 s [default: {}]",
                         num(dflt().switch_step)))]
    pub switch_step: Option<f64>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, help_heading = "Search",
          help = format!("Latest switching time, s [default: {}]", num(dflt().max_switch)))]
    pub max_switch: Option<f64>,

    #[arg(long, value_name = "K", help_heading = "Search",
          help = format!("Segments per plan, 1 to 8: 1 (a constant torque, as hfm reach), 2 or 3 \
                          on the grid (3: slower by the grid's size), more continued from the \
                          grid's best plans one segment at a time [default: {}]",
                         dflt().segments))]
    pub segments: Option<usize>,

    /// The most segments searched on the grid, 1 to 3; a plan of more
    /// --segments is continued from the grid's best plans [default: 3 for
    /// --objective time, 2 for peak and speed (their three-segment grid
    /// traces every path whole: minutes)]
    #[arg(long, value_name = "N", help_heading = "Search")]
    pub grid_segments: Option<usize>,

    /// Which plan is chosen: time (the earliest passage), peak (the smallest
    /// peak torque) or speed (the lowest TCP speed at the target, for
    /// grasping); ties go to the earliest [default: time]
    #[arg(long, value_name = "OBJECTIVE", help_heading = "Search")]
    pub objective: Option<String>,

    /// Keep only plans whose TCP passes the target at most this fast, m/s
    /// (none left: exit 3 with the slowest speed found) [default: any]
    #[arg(
        long,
        value_name = "M/S",
        allow_negative_numbers = true,
        help_heading = "Search"
    )]
    pub max_speed: Option<f64>,

    /// Keep only plans whose TCP never moves faster than this from the start
    /// to the passage, m/s (each plan replayed; none left: exit 3 with the
    /// least found) [default: any]
    #[arg(
        long,
        value_name = "M/S",
        allow_negative_numbers = true,
        help_heading = "Search"
    )]
    pub max_path_speed: Option<f64>,

    /// Smooth the switches: each becomes a raised-cosine ramp of this long,
    /// s, a multiple of 1/250 s (a staircase on the control grid, as the rig
    /// plays it), the last torque solved again to pass the target [default:
    /// steps]
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        help_heading = "Search"
    )]
    pub ramp: Option<f64>,

    /// The latest passage sought, s from the start: every last segment's
    /// path is traced at most to it [default: with --objective time, 2 x
    /// --switch-step doubled until a plan passes within it; else the whole
    /// first cycle]
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        help_heading = "Search",
        conflicts_with = "all"
    )]
    pub horizon: Option<f64>,

    /// Trace every last path to the end of its first cycle (rest against a
    /// peg, or 30 s) and list every plan found, also for --objective time
    /// (slower: no deepening horizon)
    #[arg(long, help_heading = "Search")]
    pub all: bool,

    #[arg(long, value_name = "N", help_heading = "Search",
          help = format!("Second torques per sign in the bracketing grid [default: {}]",
                         dflt().reach.grid))]
    pub bracket_count: Option<usize>,

    /// Monte Carlo of the chosen plan: this many runs on plants with the
    /// paper's 5 % parameter error and 2 % noise on torque and measurement,
    /// each measured by its nearest approach to the target
    #[arg(long, value_name = "N", help_heading = "Robustness")]
    pub runs: Option<usize>,

    /// Track the plan's nominal path with the radial PID in the Monte Carlo
    /// (else open loop)
    #[arg(long, requires = "runs", help_heading = "Robustness")]
    pub closed: bool,

    /// Choose the tracking gains for this plan first: the default gains
    /// scaled by 0, 1/16, .., 4 (0 = open loop), the scale of the least
    /// median nearest approach over --runs tuning plants of another seed;
    /// the Monte Carlo then runs with them (JSON `gain_tuning`)
    #[arg(long, requires = "closed", help_heading = "Robustness")]
    pub tune_gains: bool,

    /// Seed of the Monte Carlo's perturbations and noise [default: 0]
    #[arg(
        long,
        value_name = "SEED",
        requires = "runs",
        help_heading = "Robustness"
    )]
    pub seed: Option<u64>,

    /// Write the chosen plan as a plan file (TOML, `[[segments]]`); `-` is stdout
    #[arg(long, short, value_name = "FILE.toml", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Print the result as one JSON document on stdout (else a summary on stderr)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,

    #[command(flatten)]
    pub obstacles: crate::args::ObstacleArgs,
}

pub(super) fn dflt() -> PlanOptions {
    PlanOptions::default()
}
