//! `hfm`: simulate single-actuator hyper-flexible manipulators.
//!
//! Errors are printed as one line, `error: <cause chain>`, and mapped to exit
//! codes ([`exit`]): 0 ok, 1 run-time failure, 2 bad input, 3 infeasible.
#![forbid(unsafe_code)]

mod args;
mod exit;
mod simulate;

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
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(&e),
    };
    let result = match &cli.command {
        Command::Simulate(a) => simulate::run(a),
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
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid usage");
            exit::print_error_line(first.strip_prefix("error: ").unwrap_or(first));
            ExitCode::from(exit::INPUT)
        }
    }
}
