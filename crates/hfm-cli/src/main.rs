//! `hfm`: simulate single-actuator hyper-flexible manipulators.
//!
//! Errors are printed as one line, `error: <cause chain>`, and mapped to exit
//! codes ([`exit`]): 0 ok, 1 run-time failure, 2 bad input, 3 infeasible.
#![forbid(unsafe_code)]

mod args;
mod common;
mod control;
mod control_args;
mod control_json;
mod converge;
mod design;
mod exit;
mod export;
mod flag_errors;
mod identify;
mod merge;
mod montecarlo;
mod outputs;
mod paper;
mod pivot;
mod plan;
mod plot;
mod reach;
mod render;
mod rig;
mod shard;
mod simulate;
mod sweep;
mod web;
mod workspace;

use clap::{Command as ClapCommand, CommandFactory, FromArgMatches, Parser, Subcommand};
use std::any::TypeId;
use std::process::ExitCode;

/// Simulate single-actuator hyper-flexible manipulators: a chain of N passive
/// links swung by one motor torque (SI units: m, kg, N m s/rad, rad, rad/s,
/// N m, s).
#[derive(Debug, Parser)]
#[command(name = "hfm", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Simulate(simulate::SimulateArgs),
    Sweep(sweep::SweepArgs),
    Workspace(workspace::WorkspaceArgs),
    Reach(reach::ReachArgs),
    Plan(plan::PlanArgs),
    Control(control::ControlArgs),
    Montecarlo(montecarlo::MonteCarloArgs),
    Design(design::DesignArgs),
    Merge(merge::MergeArgs),
    Pivot(pivot::PivotArgs),
    Identify(identify::IdentifyArgs),
    Converge(converge::ConvergeArgs),
    Export(export::ExportArgs),
    Paper(paper::PaperArgs),
    Plot(plot::PlotArgs),
    Rig(rig::RigArgs),
    Serve(web::ServeArgs),
    Web(web::WebArgs),
}

fn main() -> ExitCode {
    let parsed = numbers_may_be_negative(Cli::command())
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m));
    let cli = match parsed {
        Ok(cli) => cli,
        Err(e) => return clap_exit(&e),
    };
    if !matches!(cli.command, Command::Rig(_)) {
        // The rig stops its motor first and handles its own signals.
        exit::remove_temporaries_on_signals();
    }
    let result = match &cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Workspace(a) => workspace::run(a),
        Command::Reach(a) => reach::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Control(a) => control::run(a),
        Command::Montecarlo(a) => montecarlo::run(a),
        Command::Design(a) => design::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Pivot(a) => pivot::run(a),
        Command::Identify(a) => identify::run(a),
        Command::Converge(a) => converge::run(a),
        Command::Export(a) => export::run(a),
        Command::Paper(a) => paper::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Rig(a) => rig::run(a),
        Command::Serve(a) => web::run_serve(a),
        Command::Web(a) => web::run_web(a),
    };
    match result {
        Ok(()) => ExitCode::from(exit::OK),
        Err(e) => exit::report(&e),
    }
}

/// The command of a command line given after the program's name (a part
/// file's, for `hfm merge`), parsed as `main` parses its own.
fn parse_command(args: &[String]) -> Result<Command, clap::Error> {
    let matches = numbers_may_be_negative(Cli::command())
        .try_get_matches_from(std::iter::once("hfm".to_string()).chain(args.iter().cloned()))?;
    Ok(Cli::from_arg_matches(&matches)?.command)
}

/// Let every flag that takes numbers take a value that starts with `-`
/// (`--torque -inf`, `--links -1`, `--torque-range -0.3,0.3`), so a negative
/// value is refused by its flag's own check, by name, instead of being read
/// as an unknown flag. Flags that take paths or names keep the default, so
/// `-o --json` is still an error.
fn numbers_may_be_negative(cmd: ClapCommand) -> ClapCommand {
    let numeric = [
        TypeId::of::<f64>(),
        TypeId::of::<usize>(),
        TypeId::of::<u64>(),
        TypeId::of::<u32>(),
        TypeId::of::<u16>(),
        TypeId::of::<u8>(),
        TypeId::of::<i64>(),
        TypeId::of::<i32>(),
        TypeId::of::<args::List>(),
        TypeId::of::<hfm_core::analysis::Shard>(),
    ];
    cmd.mut_args(|a| {
        let takes_number = a.get_action().takes_values()
            && !a.is_positional()
            && numeric.iter().any(|t| a.get_value_parser().type_id() == *t);
        if takes_number {
            a.allow_hyphen_values(true)
        } else {
            a
        }
    })
    .mut_subcommands(numbers_may_be_negative)
}

/// Help and version go to stdout with success; usage errors become one
/// `error:` line and exit code 2.
fn clap_exit(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::from(exit::OK)
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            ExitCode::from(exit::INPUT)
        }
        _ => {
            // The message up to the first blank line (a missing argument is
            // named on the line after the first), as one line.
            let text = e.render().to_string();
            let message = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .collect::<Vec<_>>()
                .join(" ");
            let message = if message.is_empty() {
                "invalid usage"
            } else {
                &message
            };
            exit::print_error_line(message.strip_prefix("error: ").unwrap_or(message));
            ExitCode::from(exit::INPUT)
        }
    }
}
