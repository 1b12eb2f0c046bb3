//! `hfm rig`: the physical rig. `virtual` runs a simulated board + mocap
//! behind a pty and UDP; `run` drives a board (real or virtual) open loop at
//! 250 Hz from live mocap; `ports` lists serial ports.
//!
//! Ctrl-C ends the process at once; for `run` the board's watchdog then
//! zeroes the torque within its period (50 ms by default).

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use hfm_core::control::OpenLoop;
use hfm_rig::{open_serial, BoardLink, RigConfig, RigLoop, UdpMocap, VirtualRig, VirtualRigConfig};
use std::io::Write;
use std::net::{SocketAddr, ToSocketAddrs};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Drive the physical rig (or a virtual one): serial board link + UDP mocap.
#[derive(Debug, Args)]
pub struct RigArgs {
    #[command(subcommand)]
    command: RigCommand,
}

#[derive(Debug, Subcommand)]
enum RigCommand {
    /// Run a virtual board (pty) and mocap stream (UDP) on the paper's chain.
    Virtual(VirtualArgs),
    /// Run the host loop: open-loop torque, CSV log, safety stops.
    Run(RunArgs),
    /// List serial ports.
    Ports,
}

#[derive(Debug, Args)]
struct VirtualArgs {
    /// Where to send mocap datagrams (udp://HOST:PORT or HOST:PORT).
    #[arg(long, default_value = "udp://127.0.0.1:51001")]
    mocap: String,
    /// Stop after this many seconds (default: until Ctrl-C).
    #[arg(long)]
    duration: Option<f64>,
    /// Fraction of outgoing serial bytes to corrupt (fault injection).
    #[arg(long, default_value_t = 0.0)]
    corrupt: f64,
    /// Stop acknowledging after this many seconds (fault injection).
    #[arg(long)]
    stop_acks_after: Option<f64>,
    /// Stop mocap after this many seconds (fault injection).
    #[arg(long)]
    stop_mocap_after: Option<f64>,
}

#[derive(Debug, Args)]
struct RunArgs {
    /// Serial port of the board (e.g. /dev/ttyACM0, or the pty of `hfm rig virtual`).
    #[arg(long)]
    serial: String,
    /// Serial baud rate.
    #[arg(long, default_value_t = 115_200)]
    baud: u32,
    /// Local address to receive mocap on (udp://HOST:PORT).
    #[arg(long, default_value = "udp://127.0.0.1:51001")]
    mocap: String,
    /// Open-loop torque, N m.
    #[arg(long)]
    torque: f64,
    /// Run length, s.
    #[arg(long, default_value_t = 1.0)]
    duration: f64,
    /// Control rate, Hz.
    #[arg(long, default_value_t = 250.0)]
    rate: f64,
    /// Torque limit, N m.
    #[arg(long, default_value_t = 1.0)]
    tau_max: f64,
    /// Stop if no mocap frame for this long, ms.
    #[arg(long, default_value_t = 20.0)]
    mocap_timeout_ms: f64,
    /// Stop if the TCP radius exceeds this, m.
    #[arg(long, default_value_t = f64::INFINITY)]
    r_max: f64,
    /// CSV log (t,x,y,r,phi,tau_cmd,acked,late).
    #[arg(long)]
    log: PathBuf,
}

fn udp_addr(s: &str) -> Result<SocketAddr> {
    let s = s.strip_prefix("udp://").unwrap_or(s);
    s.to_socket_addrs()
        .with_context(|| format!("bad UDP address '{s}'"))?
        .next()
        .with_context(|| format!("no address for '{s}'"))
}

fn secs(v: Option<f64>, flag: &str) -> Result<Option<Duration>> {
    v.map(|s| {
        Duration::try_from_secs_f64(s).with_context(|| format!("{flag}: {s} is not a duration"))
    })
    .transpose()
}

/// Runs `hfm rig ...`.
pub fn run(a: &RigArgs) -> Result<()> {
    match &a.command {
        RigCommand::Virtual(v) => run_virtual(v),
        RigCommand::Run(r) => run_loop(r),
        RigCommand::Ports => {
            let ports = serialport::available_ports().context("listing serial ports")?;
            if ports.is_empty() {
                println!("no serial ports found");
            }
            for p in ports {
                println!("{}\t{:?}", p.port_name, p.port_type);
            }
            Ok(())
        }
    }
}

fn run_virtual(v: &VirtualArgs) -> Result<()> {
    if !(0.0..=1.0).contains(&v.corrupt) {
        bail!("--corrupt must be in [0, 1], got {}", v.corrupt);
    }
    let target = udp_addr(&v.mocap)?;
    let mut cfg = VirtualRigConfig::new(target);
    cfg.corrupt_fraction = v.corrupt;
    cfg.stop_acks_after = secs(v.stop_acks_after, "--stop-acks-after")?;
    cfg.stop_mocap_after = secs(v.stop_mocap_after, "--stop-mocap-after")?;
    let duration = secs(v.duration, "--duration")?;
    let mut rig = VirtualRig::spawn(cfg)?;
    rig.release_host_port();
    println!("serial: {}", rig.port_path().unwrap_or("?"));
    println!("mocap:  udp://{target}");
    std::io::stdout().flush()?;
    let t0 = Instant::now();
    loop {
        std::thread::sleep(Duration::from_millis(100));
        if rig.is_finished() {
            break;
        }
        if duration.is_some_and(|d| t0.elapsed() >= d) {
            break;
        }
    }
    let s = rig.stop();
    println!(
        "commands {} acks {} mocap frames {} watchdog trips {} corrupt host frames {}",
        s.commands, s.acks_sent, s.mocap_frames, s.watchdog_trips, s.host_frame_errors
    );
    if let Some(e) = s.error {
        bail!("virtual rig failed: {e}");
    }
    Ok(())
}

fn run_loop(r: &RunArgs) -> Result<()> {
    let port = open_serial(&r.serial, r.baud)
        .with_context(|| format!("opening serial port {}", r.serial))?;
    let mut board = BoardLink::new(port);
    let addr = udp_addr(&r.mocap)?;
    let mut mocap = UdpMocap::bind(addr).with_context(|| format!("binding mocap to {addr}"))?;
    let mut file = std::io::BufWriter::new(
        std::fs::File::create(&r.log).with_context(|| format!("creating {}", r.log.display()))?,
    );
    let cfg = RigConfig {
        rate: r.rate,
        duration: r.duration,
        tau_max: r.tau_max,
        mocap_timeout: Duration::try_from_secs_f64(r.mocap_timeout_ms / 1e3)
            .context("--mocap-timeout-ms")?,
        radius_limits: (0.0, r.r_max),
        ..RigConfig::default()
    };
    let summary = RigLoop::new(cfg).run(
        &mut board,
        &mut mocap,
        &mut OpenLoop { tau0: r.torque },
        &mut file,
    )?;
    println!(
        "ticks {} missed {} acked {} corrupt frames {} lateness mean {:.0} us p99 <= {} us max {} us",
        summary.ticks,
        summary.missed,
        summary.acked,
        summary.corrupt_frames,
        summary.mean_late_us,
        summary.late_quantile_us(0.99),
        summary.max_late_us
    );
    println!("log: {}", r.log.display());
    Ok(())
}
