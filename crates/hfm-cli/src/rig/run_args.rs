//! The flags of `hfm rig run` and their checks before anything runs.

use super::monitor_args::MonitorArgs;
use crate::args::{num, ChainArgs, SolverArgs};
use crate::control_args::ControllerArgs;
use crate::exit::UsageError;
use anyhow::Result;
use clap::Args;
use hfm_rig::{max_rate_for_baud, FrameTransform, MAX_RATE};
use std::path::PathBuf;

/// Run the host loop in real time on the rig's motor board.
///
/// Every tick (--rate, 250 Hz): the newest mocap frame of the TCP, in the
/// model frame (from the three base-plate markers of the first frame, or
/// --calibration), goes to the controller: the paper's radial PID around the
/// nominal first-cycle path of the feed-forward torque (as `hfm control`; the
/// feed-forward is --torque, or the one `hfm reach` finds for --target), or
/// with --open-loop the feed-forward torque alone. The command, clamped to
/// --tau-max, goes to the board; its acknowledgement is awaited for at most
/// half a tick. With --actuation impulse (the paper's) the correction goes out
/// as a pulse of --pulse-width at the start of the tick, scaled to the same
/// angular impulse, in one SetTorquePulse command: the board times the pulse
/// and returns to the feed-forward torque. The run ends at the end of the first cycle (the TCP's polar
/// angle has swept a full turn), after --duration, or at the first safety
/// stop. Units are SI (m, s, N m, rad) except where a flag says ms or deg.
#[derive(Debug, Args)]
#[command(
    after_help = "Safety: whatever ends the run (its end, an error, Ctrl-C, \
    a mocap gap longer than --mocap-timeout-ms, the TCP outside [--r-min, --r-max], \
    no acknowledgement for --max-unacked ticks, a refused command) the host sends torque 0 \
    and Disable. The board zeroes the torque itself if no valid command arrives within \
    --watchdog-ms. Mocap: the run locks to one sender (the first heard, or --mocap-source) and     stops when more than --max-foreign datagrams come from another (a second virtual rig, a     replay, a second bridge). Monitor: the measured TCP is compared tick by tick with the     model's prediction under the commanded torque; farther than the bound (from --model-error,     --monitor-floor, --monitor-timing-ms; docs/rig.md) for --monitor-ticks ticks stops the run     (a wrong body, a slipped marker, a stuck motor). The chain flags (and scenario file) describe the rig's chain: they give \
    the desired path and the reach solution, so they must match the chain on the rig (for \
    `hfm rig virtual`: give both the same flags).\n\
    Rate: --rate is at most what the serial line carries, (BAUD / 10 - 120) / 29 Hz \
    (the board's Ack + Telemetry, 29 bytes a tick, plus its Status reports: 393 Hz at the \
    default --baud 115200; give the line's real rate, e.g. --baud 1000000 on a USB port or a \
    pty, for more), and at most 2000 Hz (the host loop's own limit).\n\
    The log (--log) is written and flushed tick by tick, so a crash loses nothing recorded; \
    it is a recording for `hfm identify --torque-column tau_cmd`. Columns: t (s, the tick's \
    deadline k/rate), t_wall (s, when it ran), x, y, r (m, measured TCP, model frame), phi \
    (rad, swept since the first frame), r_desired, error (m, the PID's; empty when it has \
    none), tau_cmd (N m, the torque in force after the tick), acked (0/1), late_us (µs), \
    skipped (0: a tick; N > 0: a run of N deadlines no tick served, from t on, one row for \
    all; measurement empty). So the log has at most two rows per tick served, under any \
    load: at most 2 x rate x duration + 3 rows of at most 120 bytes (250 Hz: <= 60 kB/s). \
    An unusable --log path is refused before anything runs.\n\
    Stop: Ctrl-C, SIGTERM or SIGHUP is acted on within one tick: torque 0 and Disable \
    sent, the log complete up to the stop (kept), exit 130. A second signal ends the \
    process at once and leaves the motor to the board's watchdog.\n\
    Example, against a virtual rig: hfm rig virtual & then hfm rig run --serial /dev/pts/N \
    --target 0.1,0 --log run.csv.\n\
    Exit codes: 0 ok, 1 safety stop or run-time failure, 2 bad input, 3 the target is not \
    reachable, 130 interrupted (Ctrl-C, SIGTERM or SIGHUP)."
)]
pub struct RunArgs {
    #[command(flatten)]
    pub(super) chain: ChainArgs,

    #[command(flatten)]
    pub(super) controller: ControllerArgs,

    /// Apply the feed-forward torque alone (no PID)
    #[arg(long, help_heading = "Feed-forward")]
    pub(super) open_loop: bool,

    /// Play a torque plan (a file of `hfm plan -o`) instead of one torque:
    /// its torque at each tick, corrected by the radial PID tracking the
    /// plan's nominal path in time (or alone with --open-loop); the run lasts
    /// until the plan's last segment ends
    #[arg(long, value_name = "FILE.toml", help_heading = "Feed-forward",
          conflicts_with_all = ["torque", "target", "desired_torque"])]
    pub(super) plan: Option<std::path::PathBuf>,

    /// Serial port of the board (e.g. /dev/ttyACM0, or the pty `hfm rig
    /// virtual` prints)
    #[arg(long, value_name = "PORT", help_heading = "Rig")]
    pub(super) serial: String,

    /// Serial baud rate (it bounds --rate, see below)
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "BAUD",
        default_value_t = 115_200,
        help_heading = "Rig"
    )]
    pub(super) baud: u32,

    /// Local address the mocap datagrams arrive at (docs/mocap.md)
    #[arg(
        long,
        value_name = "udp://HOST:PORT",
        default_value = super::DEFAULT_MOCAP,
        help_heading = "Rig"
    )]
    pub(super) mocap: String,

    /// Mocap-to-model frame (TOML: rotation_deg = A, offset = [X, Y] in m: a
    /// model point p is seen at R(A) p + offset) [default: from the base
    /// markers of the first frame]
    #[arg(long, value_name = "FILE.toml", help_heading = "Rig")]
    pub(super) calibration: Option<PathBuf>,

    /// The tick log (CSV, written incrementally; see below). An existing
    /// file is kept unless --overwrite
    #[arg(long, value_name = "FILE.csv", help_heading = "Rig")]
    pub(super) log: PathBuf,

    /// Also write the rig record (CSV): every mocap frame with its source
    /// timestamp and host time, every command with its host time, for
    /// `hfm identify FILE.csv --fit-delay` at the mocap's rate. An existing
    /// file is kept unless --overwrite
    #[arg(long, value_name = "FILE.csv", help_heading = "Rig")]
    pub(super) record: Option<PathBuf>,

    /// Replace an existing --log (and --record) file
    #[arg(long, help_heading = "Rig")]
    pub(super) overwrite: bool,

    /// Stop if no mocap frame arrives for this long, ms
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "MS",
        default_value_t = 20.0,
        help_heading = "Safety"
    )]
    pub(super) mocap_timeout_ms: f64,

    /// How long to wait for the first mocap frame, ms
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "MS",
        default_value_t = 1000.0,
        help_heading = "Safety"
    )]
    pub(super) startup_timeout_ms: f64,

    /// Board watchdog: it zeroes the torque if no valid command arrives for
    /// this long, ms
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "MS",
        default_value_t = 50.0,
        help_heading = "Safety"
    )]
    pub(super) watchdog_ms: f64,

    /// Stop if the TCP comes closer to the motor axis than this, m
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "M",
        default_value_t = 0.0,
        help_heading = "Safety"
    )]
    pub(super) r_min: f64,

    /// Stop if the TCP is farther from the motor axis than this, m [default:
    /// 1.1 times the chain's length: a larger radius means a wrong marker or
    /// frame]
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "M",
        help_heading = "Safety"
    )]
    pub(super) r_max: Option<f64>,

    /// Stop after this many consecutive ticks without any acknowledgement
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "N",
        default_value_t = 10,
        help_heading = "Safety"
    )]
    pub(super) max_unacked: u32,

    /// Print the summary as one JSON document on stdout (else a table on
    /// stderr)
    #[arg(long, help_heading = "Output")]
    pub(super) json: bool,

    #[command(flatten)]
    pub(super) monitor: MonitorArgs,

    #[command(flatten)]
    pub(super) solver: SolverArgs,
}

/// The calibration file of `--calibration` (hfm-io's format).
pub(super) fn calibration(path: &PathBuf) -> Result<FrameTransform> {
    hfm_io::calibration::read_calibration(path)
        .map_err(|e| UsageError(format!("--calibration: {e}")).into())
}

/// The flags only a simulation uses.
pub(super) fn reject_simulation_flags(c: &ControllerArgs) -> Result<()> {
    let bad = |flag: &str, why: &str| -> Result<()> {
        Err(UsageError(format!("{flag}: not a rig option ({why})")).into())
    };
    if c.delay_ticks.is_some() {
        return bad("--delay-ticks", "the rig's delay is the real one");
    }
    if c.seed.is_some() {
        return bad(
            "--seed",
            "the rig has no simulated noise; `hfm rig virtual` takes it",
        );
    }
    Ok(())
}

/// `--baud`, `--rate` (what the line carries, [`max_rate_for_baud`]) and
/// `--max-unacked`, each refused by name.
pub(super) fn check_line(baud: u32, rate: f64, max_unacked: u32) -> Result<()> {
    if baud == 0 {
        return Err(UsageError("--baud 0: must be positive (bits per second)".into()).into());
    }
    if max_unacked == 0 {
        return Err(UsageError("--max-unacked 0: must be at least 1 tick".into()).into());
    }
    let max = max_rate_for_baud(baud);
    if rate > max {
        let why = if max >= MAX_RATE {
            format!("the host loop's limit is {} Hz", num(MAX_RATE))
        } else {
            format!(
                "--baud {baud} carries at most {max:.0} Hz of the board's 29-byte replies \
                 (give the line's real rate with --baud)"
            )
        };
        return Err(UsageError(format!("--rate {}: too high; {why}", num(rate))).into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calibration_files_parse_and_bad_ones_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("cal.toml");
        std::fs::write(&good, "rotation_deg = 90\noffset = [0.3, -0.1]\n").unwrap();
        let tf = calibration(&good).unwrap();
        let m = tf.to_mocap([0.05, 0.02]);
        let p = tf.to_model([m[0], m[1], 0.0]);
        assert!((p[0] - 0.05).abs() < 1e-15 && (p[1] - 0.02).abs() < 1e-15);
        // A model +x point at 90 deg is seen along mocap +y from the offset.
        let m = tf.to_mocap([1.0, 0.0]);
        assert!(
            (m[0] - 0.3).abs() < 1e-12 && (m[1] - 0.9).abs() < 1e-12,
            "{m:?}"
        );
        let bad = dir.path().join("bad.toml");
        std::fs::write(&bad, "rotation = 1\noffset = [0, 0]\n").unwrap();
        let e = calibration(&bad).unwrap_err().to_string();
        assert!(e.contains("--calibration") && e.contains("rotation"), "{e}");
    }
}
