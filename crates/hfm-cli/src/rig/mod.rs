//! `hfm rig`: the physical rig. `run` drives a board (real or virtual) from
//! live mocap at 250 Hz, open loop or with the radial PID to a target;
//! `virtual` runs a simulated board + mocap behind a pty and UDP; `ports`
//! lists serial ports.

mod host;
mod log_file;
mod monitor_args;
mod report;
mod run_args;
mod sim;
mod stop;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use std::net::{SocketAddr, ToSocketAddrs};
use std::time::Duration;

/// Where mocap datagrams go (the virtual rig) and arrive (the host) unless
/// `--mocap` says otherwise.
const DEFAULT_MOCAP: &str = "udp://127.0.0.1:51001";

/// Drive the physical rig (or a virtual one): serial board link + UDP mocap.
#[derive(Debug, Args)]
pub struct RigArgs {
    #[command(subcommand)]
    command: RigCommand,
}

#[derive(Debug, Subcommand)]
enum RigCommand {
    /// Run the host loop in real time: the radial PID (or open loop) from
    /// live mocap, a tick log, safety stops.
    Run(Box<run_args::RunArgs>),
    /// Run a virtual board (pty) and mocap stream (UDP) on a simulated chain.
    Virtual(Box<sim::VirtualArgs>),
    /// List serial ports.
    Ports,
}

/// Runs `hfm rig ...`.
pub fn run(a: &RigArgs) -> Result<()> {
    match &a.command {
        RigCommand::Virtual(v) => sim::run(v),
        RigCommand::Run(r) => host::run(r),
        RigCommand::Ports => {
            let ports = serialport::available_ports().context("listing serial ports")?;
            let mut text = String::new();
            if ports.is_empty() {
                text.push_str("no serial ports found\n");
            }
            for p in ports {
                text.push_str(&format!("{}\t{:?}\n", p.port_name, p.port_type));
            }
            crate::common::print_stdout(&text)
        }
    }
}

/// A UDP address from `udp://HOST:PORT` or `HOST:PORT`.
fn udp_addr(s: &str, flag: &str) -> Result<SocketAddr> {
    let bare = s.strip_prefix("udp://").unwrap_or(s);
    let bad =
        || crate::exit::UsageError(format!("{flag} '{s}': not a UDP address (udp://HOST:PORT)"));
    bare.to_socket_addrs()
        .map_err(|_| bad())?
        .next()
        .ok_or_else(|| bad().into())
}

/// A duration from seconds, or a usage error naming the flag.
fn secs(v: f64, flag: &str, unit_scale: f64) -> Result<Duration> {
    Duration::try_from_secs_f64(v * unit_scale).map_err(|_| {
        crate::exit::UsageError(format!("{flag} {v}: must be a non-negative duration")).into()
    })
}

/// A fraction in [0, 1], or a usage error naming the flag.
fn fraction(v: f64, flag: &str) -> Result<f64> {
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(crate::exit::UsageError(format!("{flag} {v}: must lie in [0, 1]")).into())
    }
}
