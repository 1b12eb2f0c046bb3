//! `hfm simulate`: one run at a constant torque, the trajectory as CSV.

use crate::args::{dflt, num, scenario_from, validate, ChainArgs, ObstacleArgs, SolverArgs};
use crate::exit::UsageError;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::text::short;
use hfm_core::{RunSummary, Scenario, Stop};
use hfm_io::{CsvWriter, OutputTarget, RunReport, DEFAULT_MAX_DURATION};
use std::io::{self, Write};
use std::time::{Duration, Instant};

/// When a run ends, as `--until` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum UntilArg {
    /// The TCP's polar angle has advanced by 2 pi in the direction of the
    /// torque (MODEL.md)
    FirstCycle,
}

fn default_duration() -> String {
    match dflt().stop {
        Stop::Duration { duration } => num(duration),
        Stop::FirstCycle { .. } => "first cycle".into(),
    }
}

/// Simulate the chain swung by a constant motor torque and write its
/// trajectory as CSV.
///
/// Columns: t (s), x, y, r (m, TCP), phi (rad, TCP polar angle swept since the
/// start), theta_1..theta_N (rad), omega_1..omega_N (rad/s), tau (N m),
/// energy (J, kinetic); among pegs (--obstacle) also contacts (touching
/// link-peg pairs) and max_normal_force (N); with extensible links
/// (--axial-stiffness) s_1..s_N (m, the springs' extensions) after the
/// angles and sdot_1..sdot_N (m/s) after the rates. Units are SI throughout: m, kg, N m s/rad, rad, rad/s,
/// N m, s. Values come from the defaults (the paper's rig: N = 3, L = 0.06 m,
/// m = 0.013 kg, b = 1.5e-4 N m s/rad), then the --scenario file, then the
/// flags.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Lists are comma-separated and may start with a minus sign: \
    --theta0 -0.5,0.2,0. The paper's damping \"11-18 kg m/s\" is read as \
    1.1e-4..1.8e-4 N m s/rad.\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input, 3 infeasible."
)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    #[arg(long, value_name = "T", allow_negative_numbers = true, help_heading = "Run",
          help = format!("Constant motor torque, N m (positive: counter-clockwise) [default: {}]",
                         num(dflt().torque)))]
    pub torque: Option<f64>,

    /// Play a torque plan instead of a constant torque (a file of `hfm plan
    /// -o`: `[[segments]]` start, end, s; torque, N m; the last torque held)
    #[arg(long, value_name = "FILE.toml", conflicts_with_all = ["torque", "until"],
          help_heading = "Run")]
    pub plan: Option<std::path::PathBuf>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, conflicts_with = "until",
          help_heading = "Run", help = format!("Simulated time, s [default: {}]", default_duration()))]
    pub duration: Option<f64>,

    /// End the run at an event instead of after --duration
    #[arg(long, value_enum, value_name = "EVENT", help_heading = "Run")]
    pub until: Option<UntilArg>,

    #[arg(long, value_name = "S", allow_negative_numbers = true, conflicts_with = "duration",
          help_heading = "Run",
          help = format!("Give up a first-cycle run after this simulated time, s [default: {}]",
                         num(DEFAULT_MAX_DURATION)))]
    pub max_duration: Option<f64>,

    #[arg(long, value_name = "DT", allow_negative_numbers = true, help_heading = "Run",
          help = format!("Sampling interval of the CSV, s [default: {}]",
                         num(dflt().sample_interval)))]
    pub sample_interval: Option<f64>,

    /// Write the CSV to this file (replaced only when the run succeeds);
    /// `-` is stdout [default: -]
    #[arg(long, short, value_name = "FILE.csv", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Print the run summary as one JSON document on stdout (the CSV must
    /// then go to a file)
    #[arg(long, help_heading = "Output")]
    pub json: bool,

    #[command(flatten)]
    pub solver: SolverArgs,

    #[command(flatten)]
    pub obstacles: ObstacleArgs,
}

impl SimulateArgs {
    /// Defaults, then the scenario file, then the flags.
    pub fn scenario(&self) -> Result<Scenario> {
        let mut s = scenario_from(&self.chain, &self.solver)?;
        self.obstacles.apply(&mut s);
        if let Some(t) = self.torque {
            s.torque = t;
        }
        if let Some(path) = &self.plan {
            let plan = hfm_io::plan::load_plan(path)?;
            s.torque = plan.segments.first().map_or(s.torque, |g| g.torque);
            s.plan = Some(plan);
        }
        if let Some(d) = self.duration {
            s.stop = Stop::Duration { duration: d };
        }
        match (self.until, self.max_duration, s.stop) {
            (Some(UntilArg::FirstCycle), cap, stop) => {
                let max_duration = cap.unwrap_or(match stop {
                    Stop::FirstCycle { max_duration } => max_duration,
                    Stop::Duration { .. } => DEFAULT_MAX_DURATION,
                });
                s.stop = Stop::FirstCycle { max_duration };
            }
            (None, Some(max_duration), Stop::FirstCycle { .. }) => {
                s.stop = Stop::FirstCycle { max_duration };
            }
            (None, Some(_), Stop::Duration { .. }) => {
                return Err(UsageError(
                    "--max-duration caps a first-cycle run: add --until first-cycle".into(),
                )
                .into());
            }
            (None, None, _) => {}
        }
        if let Some(dt) = self.sample_interval {
            s.sample_interval = dt;
        }
        Ok(s)
    }
}

/// Run the subcommand.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let scenario = args.scenario()?;
    let extensible = !scenario.chain.axial_stiffness.is_empty();
    if extensible {
        hfm_core::extensible::build(&scenario)
            .map(drop)
            .context("invalid scenario")?;
    } else {
        validate(&scenario)?;
    }
    let target = args.output.clone().unwrap_or(OutputTarget::Stdout);
    if args.json && target.is_stdout() {
        return Err(UsageError(
            "--json prints the summary on stdout, so the CSV needs a file: add --output FILE.csv"
                .into(),
        )
        .into());
    }

    let start = Instant::now();
    let out = target.open()?;
    let links = scenario.chain.links;
    let (summary, csv) = if extensible {
        let mut csv = CsvWriter::extensible(out, links);
        let summary = hfm_core::extensible::run(&scenario, |ext, s| csv.push_extensible(ext, s));
        (summary, csv)
    } else {
        let mut csv = if scenario.obstacles.is_empty() {
            CsvWriter::new(out, links)
        } else {
            CsvWriter::with_contacts(out, links)
        };
        let summary = hfm_core::run(&scenario, |chain, s| csv.push(chain, s));
        (summary, csv)
    };
    let summary = summary.context("the simulation failed")?;
    let wall = start.elapsed();
    let written = csv.finish().map_err(|source| hfm_io::Error::Write {
        target: target.to_string(),
        action: "write",
        source,
    });
    if summary.end_reason == hfm_core::EndReason::MaxDuration {
        // Not what was asked: no file, and a run-time failure with advice.
        drop(written);
        return Err(anyhow::anyhow!(
            "the first cycle did not end within --max-duration {} s (phi reached {} deg of 360); \
             raise --max-duration, or run a fixed time with --duration",
            short(summary.end_time),
            short(summary.phi_end.abs().to_degrees())
        ));
    }
    match written.and_then(|out| out.commit()) {
        Ok(()) => {}
        // The reader went away (`hfm simulate | head`): not our failure.
        Err(e) if e.is_broken_pipe() => return Ok(()),
        Err(e) => return Err(e.into()),
    }

    if args.json {
        let mut report = RunReport::new(&scenario, &summary);
        report.output = Some(target.to_string());
        report.wall_time = wall.as_secs_f64();
        let json = report.to_json()?;
        let mut stdout = io::stdout().lock();
        match stdout
            .write_all(json.as_bytes())
            .and_then(|()| stdout.flush())
        {
            Err(e) if e.kind() != io::ErrorKind::BrokenPipe => {
                return Err(e).context("cannot write the JSON summary to stdout")
            }
            _ => {}
        }
    } else {
        let text = human_summary(&scenario, &summary, &target, wall);
        let _ = io::stderr().write_all(text.as_bytes());
    }
    Ok(())
}

fn human_summary(s: &Scenario, r: &RunSummary, target: &OutputTarget, wall: Duration) -> String {
    let reason = match r.end_reason {
        hfm_core::EndReason::Duration => "duration reached",
        hfm_core::EndReason::FirstCycle => "first cycle completed",
        hfm_core::EndReason::MaxDuration => "max duration reached before the first cycle ended",
    };
    let requested = s.solver.method.name();
    let method = if r.switches.is_empty() {
        if requested == r.method {
            r.method.clone()
        } else {
            format!("{requested} ({})", r.method)
        }
    } else {
        let list: Vec<String> = r
            .switches
            .iter()
            .map(|w| format!("to {} at t = {:.6} s", w.to.name(), w.t))
            .collect();
        format!("{requested}, switched {}", list.join(", "))
    };
    let st = &r.stats;
    let mut out = format!(
        "simulated {} links {} until t = {} s ({reason})\n\
         method {method}: {} steps, {} rejected, {} evaluations, {} implicit iterations\n\
         TCP at the end ({:.6}, {:.6}) m, phi {:.6} rad; {} samples to {target}\n",
        s.chain.links,
        match &s.plan {
            Some(p) => format!("under the plan {}", hfm_io::plan::describe(p)),
            None => format!("at {} N m", short(s.torque)),
        },
        short(r.end_time),
        st.steps,
        st.rejected,
        st.evaluations,
        st.iterations,
        r.tcp_end[0],
        r.tcp_end[1],
        r.phi_end,
        r.samples,
    );
    if let Some(c) = &r.contacts {
        out.push_str(&format!(
            "{} peg{}: {} contact onsets, largest normal force {:.4} N, deepest penetration {:.3e} m\n",
            s.obstacles.len(),
            if s.obstacles.len() == 1 { "" } else { "s" },
            c.events,
            c.max_force,
            c.max_penetration
        ));
    }
    out.push_str(&format!("wall time {:.3} s\n", wall.as_secs_f64()));
    out
}
