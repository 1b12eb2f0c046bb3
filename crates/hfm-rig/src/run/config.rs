//! The loop's options ([`RigConfig`]) and the limits and defaults behind
//! them: the highest rate (also per serial baud rate), the attempts at the
//! setup and stop requests, the spin before a deadline, the foreign
//! datagrams tolerated.

use crate::mocap::FrameTransform;
use hfm_core::control::Actuation;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

/// Options of a [`RigLoop`](super::RigLoop).
#[derive(Debug, Clone)]
pub struct RigConfig {
    /// Control rate, Hz.
    pub rate: f64,
    /// Longest run, s (the run ends earlier at [`Self::end_after_swept`]).
    pub duration: f64,
    /// End the run once the measured polar angle has swept this far, rad,
    /// signed like the motion (`2 pi sign(tau0)`: the first cycle).
    pub end_after_swept: Option<f64>,
    /// A target point in the model frame, m: the summary reports the
    /// smallest distance of the measured TCP path (its segments) to it.
    pub target: Option<[f64; 2]>,
    /// Torque limit (host clamp and `ConfigureLimits`), N m.
    pub tau_max: f64,
    /// Board watchdog sent with `ConfigureLimits`.
    pub watchdog: Duration,
    /// Longest gap between usable mocap frames.
    pub mocap_timeout: Duration,
    /// How long to wait for the first mocap frame.
    pub startup_timeout: Duration,
    /// Allowed TCP radius band (model frame), m.
    pub radius_limits: (f64, f64),
    /// How long a tick waits for the ack of its `SetTorque` (at most half a
    /// period is used).
    pub ack_wait: Duration,
    /// Consecutive ticks without any ack before the loop stops.
    pub max_unacked_ticks: u32,
    /// Mocap -> model frame; `None`: from the base markers of the first frame.
    pub transform: Option<FrameTransform>,
    /// Set (e.g. by a Ctrl-C handler) to stop the run safely at the next tick.
    pub stop: Option<Arc<AtomicBool>>,
    /// The last part of the wait before a deadline spent spinning (yielding)
    /// instead of sleeping; zero: sleep only.
    pub spin: Duration,
    /// How a command reaches the motor. `Impulse { width }` (the paper's
    /// torque impulses, as `hfm_core::control::run_loop` applies them): the
    /// correction `tau - feed_forward` goes out as a pulse of `width` seconds
    /// at the start of the tick, scaled by `period / width` (the same angular
    /// impulse) and clamped to `tau_max`, in one `SetTorquePulse` whose hold
    /// torque is `feed_forward`: the board times the pulse (at most 65.5 ms).
    pub actuation: Actuation,
    /// The feed-forward torque the impulses return to, N m.
    pub feed_forward: f64,
    /// Datagrams from a second mocap sender tolerated before the run stops
    /// ([`RigError::ForeignMocap`](crate::error::RigError::ForeignMocap)).
    pub max_foreign: u64,
}

impl Default for RigConfig {
    fn default() -> Self {
        Self {
            rate: 250.0,
            duration: 1.0,
            end_after_swept: None,
            target: None,
            tau_max: 1.0,
            watchdog: Duration::from_millis(50),
            mocap_timeout: Duration::from_millis(20),
            startup_timeout: Duration::from_millis(500),
            radius_limits: (0.0, f64::INFINITY),
            ack_wait: Duration::from_millis(2),
            max_unacked_ticks: 10,
            transform: None,
            stop: None,
            spin: Duration::from_micros(DEFAULT_SPIN_US),
            actuation: Actuation::Continuous,
            feed_forward: 0.0,
            max_foreign: DEFAULT_MAX_FOREIGN,
        }
    }
}

/// Default of [`RigConfig::max_foreign`]: a stray datagram or two is noted,
/// a stream is a fault.
pub const DEFAULT_MAX_FOREIGN: u64 = 3;

/// Highest control rate, Hz. A tick's own work (mocap drain, command, up to
/// half a period waiting for the ack, a flushed log row) takes about 0.1-0.5
/// ms: at 2 kHz the loop missed 23-30 % of its deadlines on a 2-core VM, and
/// at 10 kHz the acks came later than half its 100 µs period, so 10 ticks
/// without one (1 ms) stopped it. A serial line may carry less:
/// [`max_rate_for_baud`].
pub const MAX_RATE: f64 = 2_000.0;

/// Bytes the board sends per tick: `Ack` (11) + `Telemetry` (18).
pub const BOARD_BYTES_PER_TICK: f64 = 29.0;

/// Bytes per second of the board's `Status` reports beyond the ticks'
/// (12 bytes at 10 Hz).
pub const BOARD_STATUS_BYTES_PER_S: f64 = 120.0;

/// The highest rate a serial line of `baud` (8N1: 10 bits a byte) carries:
/// the board's replies, the larger direction, fill it at
/// `(baud / 10 - 120) / 29` Hz (393 Hz at 115200 baud), capped at
/// [`MAX_RATE`].
pub fn max_rate_for_baud(baud: u32) -> f64 {
    ((f64::from(baud) / 10.0 - BOARD_STATUS_BYTES_PER_S) / BOARD_BYTES_PER_TICK)
        .clamp(0.0, MAX_RATE)
}

/// Attempts at the final `Disable`, 20 ms each.
pub const STOP_ATTEMPTS: usize = 3;

/// Default of [`RigConfig::spin`], µs: about a sleep's overshoot here.
pub const DEFAULT_SPIN_US: u64 = 300;

/// Attempts at each setup request (`ConfigureLimits`, `Enable`), 100 ms each.
pub const SETUP_ATTEMPTS: usize = 5;
