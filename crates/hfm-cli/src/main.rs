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
mod exit;
mod export;
mod identify;
mod montecarlo;
mod paper;
mod plot;
mod reach;
mod render;
mod rig;
mod simulate;
mod sweep;
mod workspace;

use clap::{Parser, Subcommand};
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
    Control(control::ControlArgs),
    Montecarlo(montecarlo::MonteCarloArgs),
    Identify(identify::IdentifyArgs),
    Converge(converge::ConvergeArgs),
    Export(export::ExportArgs),
    Paper(paper::PaperArgs),
    Plot(plot::PlotArgs),
    Rig(rig::RigArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(&e),
    };
    let result = match &cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Workspace(a) => workspace::run(a),
        Command::Reach(a) => reach::run(a),
        Command::Control(a) => control::run(a),
        Command::Montecarlo(a) => montecarlo::run(a),
        Command::Identify(a) => identify::run(a),
        Command::Converge(a) => converge::run(a),
        Command::Export(a) => export::run(a),
        Command::Paper(a) => paper::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Rig(a) => rig::run(a),
    };
    match result {
        Ok(()) => ExitCode::from(exit::OK),
        Err(e) => exit::report(&e),
    }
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
