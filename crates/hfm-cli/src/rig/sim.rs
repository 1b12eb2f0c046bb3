//! `hfm rig virtual`: a simulated board and mocap system.

use super::stop::stop_flag;
use super::{fraction, secs, udp_addr};
use crate::args::{num, ChainArgs, SolverArgs};
use crate::common;
use crate::control_args::uncertainty_args;
use anyhow::{bail, Context, Result};
use clap::Args;
use hfm_core::control::noise::{rng_for, Uncertainty};
use hfm_rig::{ClaimError, TargetClaim, VirtualRig, VirtualRigConfig};
use std::net::SocketAddr;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

uncertainty_args!(
    /// Plant error and noise of the virtual rig (none by default).
    VirtualUncertaintyArgs,
    hfm_core::control::noise::Uncertainty::default()
);

/// Run a virtual rig: a board speaking the protocol on a pseudo-terminal and
/// a mocap system streaming UDP datagrams, around the chain integrated in
/// real time under the commanded torque.
///
/// It prints `serial: /dev/pts/N` and `mocap: udp://HOST:PORT` on stdout, then
/// runs until --duration or Ctrl-C and prints what it did on stderr. The board
/// answers every valid command, refuses torques above its limit, and zeroes
/// the torque when no valid command arrives within its watchdog (50 ms unless
/// the host configures another). Mocap frames carry the TCP and the three
/// base-plate markers in a mocap frame rotated 0.3 rad and offset (0.31,
/// -0.12) m from the model frame. Units are SI except where a flag says ms.
#[derive(Debug, Args)]
#[command(
    after_help = "The plant is the chain of the flags (or scenario file) with every \
    mass and damping scaled by 1 + U(-E, E) for --param-error E, drawn from --seed exactly \
    as `hfm control` draws its plant: `hfm rig virtual --param-error 0.05 --seed 3` simulates \
    the plant of `hfm control --param-error 0.05 --seed 3`. The noises are drawn per mocap \
    frame (--measurement-noise, --mocap-noise) and per torque command (--torque-noise).\n\
    Example: hfm rig virtual --duration 60 --corrupt 0.05 --mocap udp://127.0.0.1:51001"
)]
pub struct VirtualArgs {
    #[command(flatten)]
    chain: ChainArgs,

    /// Pegs the simulated chain meets (the plant's surroundings)
    #[command(flatten)]
    obstacles: crate::args::ObstacleArgs,

    #[command(flatten)]
    uncertainty: VirtualUncertaintyArgs,

    /// Seed of the plant error, the noise and the fault injection
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "N",
        default_value_t = 0,
        help_heading = "Uncertainty"
    )]
    seed: u64,

    /// Where to send mocap datagrams; one virtual rig per address (a second
    /// one is refused) [default: udp://127.0.0.1:51001, or the next free
    /// port up to 51016 if another virtual rig sends there, said on stderr]
    #[arg(long, value_name = "udp://HOST:PORT", help_heading = "Rig")]
    mocap: Option<String>,

    /// Mocap frame rate, Hz
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "HZ",
        default_value_t = 1000.0,
        help_heading = "Rig"
    )]
    mocap_rate: f64,

    /// Torque ceiling of the board, N m
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "T",
        default_value_t = 1.0,
        help_heading = "Rig"
    )]
    max_torque: f64,

    /// Stop after this many seconds (> 0) [default: run until Ctrl-C]
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "S",
        help_heading = "Rig"
    )]
    duration: Option<f64>,

    /// Age of each mocap frame when it is sent, ms
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "MS",
        default_value_t = 0.0,
        help_heading = "Faults"
    )]
    latency_ms: f64,

    /// Fraction of mocap frames dropped
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "P",
        default_value_t = 0.0,
        help_heading = "Faults"
    )]
    drop: f64,

    /// Fraction of outgoing serial bytes with a flipped bit
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "P",
        default_value_t = 0.0,
        help_heading = "Faults"
    )]
    corrupt: f64,

    /// Stop acknowledging commands after this many seconds
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "S",
        help_heading = "Faults"
    )]
    stop_acks_after: Option<f64>,

    /// Stop sending mocap frames after this many seconds
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "S",
        help_heading = "Faults"
    )]
    stop_mocap_after: Option<f64>,

    #[command(flatten)]
    solver: SolverArgs,
}

/// Ports tried after the default one's, when other virtual rigs have it.
const SPARE_PORTS: u16 = 15;

/// The mocap target, claimed for this rig: `--mocap`'s (refused if another
/// virtual rig has it; `wanted` is its address and its text), or `first`
/// (the default) or the next free port after it.
fn claim_target(
    wanted: Option<(SocketAddr, &str)>,
    first: SocketAddr,
) -> Result<(SocketAddr, TargetClaim)> {
    let taken = |e: ClaimError, what: &str| -> anyhow::Error {
        match e {
            ClaimError::Taken { .. } => crate::exit::UsageError(format!(
                "{what}: {e}; stop that rig, or give both this one and `hfm rig run` another \
                 --mocap"
            ))
            .into(),
            ClaimError::Io { .. } => anyhow::Error::new(e).context("claiming the mocap target"),
        }
    };
    if let Some((target, s)) = wanted {
        let claim = TargetClaim::acquire(target).map_err(|e| taken(e, &format!("--mocap {s}")))?;
        return Ok((target, claim));
    }
    let mut holder = None;
    for k in 0..=SPARE_PORTS {
        let target = SocketAddr::new(first.ip(), first.port() + k);
        match TargetClaim::acquire(target) {
            Ok(claim) => {
                if let Some(e) = holder {
                    common::eprint(&format!(
                        "note: {e}; this one sends to udp://{target}: give the host `hfm rig \
                         run --mocap udp://{target}`\n"
                    ));
                }
                return Ok((target, claim));
            }
            Err(e @ ClaimError::Taken { .. }) => {
                holder.get_or_insert(e);
            }
            Err(e) => return Err(taken(e, "--mocap")),
        }
    }
    bail!(
        "udp://{first} and the next {SPARE_PORTS} ports are the mocap targets of other virtual \
         rigs; stop some, or give --mocap"
    )
}

/// Runs `hfm rig virtual`.
pub fn run(v: &VirtualArgs) -> Result<()> {
    let setup = common::setup_among(&v.chain, &v.solver, &v.obstacles)?;
    let u: Uncertainty = v.uncertainty.resolve()?;
    let wanted = v
        .mocap
        .as_deref()
        .map(|s| udp_addr(s, "--mocap").map(|a| (a, s)))
        .transpose()?;
    let default_target = udp_addr(super::DEFAULT_MOCAP, "--mocap")?;
    // The target is set once claimed, below.
    let mut cfg = VirtualRigConfig::new(default_target);
    // The plant of `hfm control --param-error E --seed S` (evaluate's draw).
    cfg.chain = u
        .perturb(&setup.chain, &mut rng_for(v.seed, 0))
        .context("perturbing the plant")?;
    cfg.start = setup.start.clone();
    cfg.solver = setup.scenario.solver;
    cfg.seed = v.seed;
    cfg.measurement_noise = u.measurement_noise;
    cfg.mocap_noise = u.measurement_noise_abs;
    cfg.torque_noise = u.torque_noise;
    cfg.mocap_rate = common::positive(v.mocap_rate, "--mocap-rate", "Hz")?;
    cfg.max_torque = common::positive(v.max_torque, "--max-torque", "N m")?;
    cfg.mocap_latency = secs(v.latency_ms, "--latency-ms", 1e-3)?;
    cfg.frame_drop = fraction(v.drop, "--drop")?;
    cfg.corrupt_fraction = fraction(v.corrupt, "--corrupt")?;
    cfg.stop_acks_after = v
        .stop_acks_after
        .map(|s| secs(s, "--stop-acks-after", 1.0))
        .transpose()?;
    cfg.stop_mocap_after = v
        .stop_mocap_after
        .map(|s| secs(s, "--stop-mocap-after", 1.0))
        .transpose()?;
    // As `hfm rig run`: a zero duration is refused, not a rig that ends at once.
    let duration = v
        .duration
        .map(|s| secs(common::positive(s, "--duration", "s")?, "--duration", 1.0))
        .transpose()?;
    let stop = stop_flag()?;
    // Checked last: every bad flag is refused before a target is taken.
    let (target, _claim) = claim_target(wanted, default_target)?;
    cfg.mocap_target = target;
    let mut rig = VirtualRig::spawn(cfg)?;
    rig.release_host_port();
    // A reader that took what it needed (`| head -1`) does not stop the rig.
    common::print_stdout(&format!(
        "serial: {}\nmocap: udp://{target}\n",
        rig.port_path().unwrap_or("?")
    ))?;
    let pegs = setup.scenario.obstacles.len();
    common::eprint(&format!(
        "virtual rig: {} links{}, mocap {} Hz; Ctrl-C stops\n",
        setup.chain.links(),
        if pegs > 0 {
            format!(" among {pegs} peg{}", if pegs == 1 { "" } else { "s" })
        } else {
            String::new()
        },
        num(v.mocap_rate)
    ));
    let t0 = Instant::now();
    while !rig.is_finished()
        && !stop.load(Ordering::SeqCst)
        && duration.is_none_or(|d| t0.elapsed() < d)
    {
        std::thread::sleep(Duration::from_millis(10));
    }
    let s = rig.stop();
    common::eprint(&format!(
        "commands {} acks {} mocap frames {} (dropped {}) watchdog trips {} corrupt host \
         frames {}\n",
        s.commands,
        s.acks_sent,
        s.mocap_frames,
        s.frames_dropped,
        s.watchdog_trips,
        s.host_frame_errors
    ));
    if let Some(e) = s.error {
        bail!("the virtual rig failed: {e}");
    }
    Ok(())
}
