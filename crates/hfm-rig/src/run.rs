//! The host's control loop on the rig ([`RigLoop`]).
//!
//! Every tick (monotonic clock, sleep until the deadline): newest mocap frame
//! -> model frame -> [`Controller`] -> clamp -> `SetTorque` -> wait briefly
//! for its ack -> one CSV row of [`LOG_HEADER`], flushed. Ticks sit on the
//! grid `t = k / rate`; a tick that starts a period or more late serves the
//! newest deadline passed, and each run of deadlines it skipped gets one row
//! (`t` the first of them, `skipped` how many, the measurement empty), so the
//! log has at most two rows per tick served whatever the load (a recording
//! `hfm identify` reads, `--torque-column tau_cmd`). The rate is at most
//! [`MAX_RATE`]. On any error, safety trip or stop request (looked at while
//! waiting for a deadline too, so it is acted on within a tick) the loop sends
//! `SetTorque 0` and `Disable`, flushes the log and returns the reason.

use crate::board::BoardLink;
use crate::error::RigError;
use crate::mocap::{FrameTransform, MocapSource};
use crate::summary::{RigSummary, JITTER_BINS, JITTER_BIN_US};
use hfm_core::analysis::geometry::segment_distance;
use hfm_core::control::monitor::PlausibilityMonitor;
use hfm_core::control::{Actuation, Controller, Measurement};
use hfm_core::dynamics::kinematics::{polar, wrap_angle};
use hfm_protocol::{AckStatus, Message};
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Columns of the tick log: `t` the tick's deadline on the grid `k / rate`
/// (s from the first tick), `t_wall` when it ran (s, same origin), `x`, `y`,
/// `r`, `phi` the measured TCP in the model frame (m; `phi` the polar angle
/// swept since the first frame, rad), `r_desired` and `error` the
/// controller's (m, empty where it has none), `tau_cmd` the torque in force
/// after the tick (N m, to 0.1 µN m: the protocol carries µN m), `acked` 1 if the board acknowledged it within the
/// tick, `late_us` the tick's lateness (µs), `skipped` 0 for a tick served,
/// else the number of consecutive deadlines no tick served, from `t` on one
/// period apart (measurement columns empty, `tau_cmd` the held torque).
pub const LOG_HEADER: &str = "t,t_wall,x,y,r,phi,r_desired,error,tau_cmd,acked,late_us,skipped";

/// Options of a [`RigLoop`].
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
    /// ([`RigError::ForeignMocap`]).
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

/// The measured TCP: the newest frame, when it came, and the distance of
/// the path of all frames (not only the ticks') to the target.
struct Track {
    tf: FrameTransform,
    xy: [f64; 2],
    last_frame_at: Instant,
    /// Frames with the TCP taken so far.
    frames: u64,
    /// Datagrams from another sender tolerated ([`RigConfig::max_foreign`]).
    max_foreign: u64,
    target: Option<[f64; 2]>,
    miss: Option<f64>,
}

impl Track {
    fn new(tf: FrameTransform, xy: [f64; 2], c: &RigConfig) -> Self {
        let target = c.target;
        Self {
            tf,
            xy,
            last_frame_at: Instant::now(),
            frames: 0,
            max_foreign: c.max_foreign,
            target,
            miss: target.map(|t| (t[0] - xy[0]).hypot(t[1] - xy[1])),
        }
    }

    /// Takes every frame ready now; whether one had the TCP. A second
    /// sender beyond the tolerance is an error ([`check_sender`]).
    fn drain(&mut self, mocap: &mut dyn MocapSource) -> Result<bool, RigError> {
        let mut got = false;
        while let Some(f) = mocap.next_frame(Duration::ZERO)? {
            let Some(p) = f.tcp() else { continue };
            let xy = self.tf.to_model(p);
            if let (Some(t), Some(m)) = (self.target, self.miss.as_mut()) {
                *m = m.min(segment_distance(t, self.xy, xy));
            }
            self.xy = xy;
            self.frames += 1;
            got = true;
        }
        check_sender(mocap, self.max_foreign)?;
        if got {
            self.last_frame_at = Instant::now();
        }
        Ok(got)
    }
}

/// Stops the run if another mocap sender has sent more than `max_foreign`
/// datagrams ([`RigError::ForeignMocap`]).
fn check_sender(mocap: &dyn MocapSource, max_foreign: u64) -> Result<(), RigError> {
    match mocap.foreign() {
        Some(f) if f.count > max_foreign => Err(RigError::ForeignMocap {
            count: f.count,
            locked: f.locked,
            other: f.first,
        }),
        _ => Ok(()),
    }
}

/// The host loop. See the module docs.
#[derive(Debug)]
pub struct RigLoop {
    /// Options.
    pub config: RigConfig,
    /// The plausibility monitor, if any ([`Self::with_monitor`]).
    monitor: Option<PlausibilityMonitor>,
}

/// Writes an optional number, empty for `None`.
struct Cell(Option<f64>);

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(v) => write!(f, "{v:.6}"),
            None => Ok(()),
        }
    }
}

impl RigLoop {
    /// A loop with `config`.
    pub fn new(config: RigConfig) -> Self {
        Self {
            config,
            monitor: None,
        }
    }

    /// The same loop checking every tick's measurement against `monitor`
    /// (the model that planned the run, from the run's start state): the
    /// measured TCP beyond the monitor's bound for its number of ticks
    /// stops the run ([`RigError::Implausible`]).
    pub fn with_monitor(mut self, monitor: PlausibilityMonitor) -> Self {
        self.monitor = Some(monitor);
        self
    }

    /// Runs until `duration`, the end angle or the first error; writes the
    /// CSV log to `log`. Whatever ends it, the board gets `SetTorque 0` +
    /// `Disable` before this returns.
    pub fn run<P: Read + Write>(
        &mut self,
        board: &mut BoardLink<P>,
        mocap: &mut dyn MocapSource,
        controller: &mut dyn Controller,
        log: &mut dyn Write,
    ) -> Result<RigSummary, RigError> {
        let (summary, result) = self.run_report(board, mocap, controller, log);
        result.map(|()| summary)
    }

    /// As [`Self::run`], but the summary of what ran comes back also when
    /// the run ended with an error.
    pub fn run_report<P: Read + Write>(
        &mut self,
        board: &mut BoardLink<P>,
        mocap: &mut dyn MocapSource,
        controller: &mut dyn Controller,
        log: &mut dyn Write,
    ) -> (RigSummary, Result<(), RigError>) {
        let mut summary = RigSummary {
            jitter_hist: vec![0; JITTER_BINS],
            ..RigSummary::default()
        };
        let result = self.run_inner(board, mocap, controller, log, &mut summary);
        // Stop the motor whatever happened: torque 0, then Disable until the
        // board acknowledges it (a noisy line may eat a frame; the board's
        // watchdog is the last resort).
        let _ = board.set_torque(0.0);
        for _ in 0..STOP_ATTEMPTS {
            match board.request(&Message::Disable, Duration::from_millis(20)) {
                Ok(Some(_)) | Err(_) => break,
                Ok(None) => {}
            }
        }
        let flushed = log.flush();
        summary.corrupt_frames = board.corrupt_frames();
        summary.mocap_sender = mocap.sender();
        summary.foreign_datagrams = mocap.foreign().map_or(0, |f| f.count);
        summary.monitor_peak = self.monitor.as_ref().map(PlausibilityMonitor::peak_ratio);
        if summary.ticks > 0 {
            summary.mean_late_us /= summary.ticks as f64;
        }
        let result = result.and_then(|()| flushed.map_err(RigError::from));
        (summary, result)
    }

    fn check(&self) -> Result<(), RigError> {
        let c = &self.config;
        let ok = c.rate.is_finite()
            && c.rate > 0.0
            && c.rate <= MAX_RATE
            && c.duration.is_finite()
            && c.duration >= 0.0
            && c.tau_max.is_finite()
            && c.tau_max >= 0.0
            && c.end_after_swept.is_none_or(|a| a.is_finite() && a != 0.0)
            && match c.actuation {
                Actuation::Continuous => true,
                Actuation::Impulse { width } => {
                    width > 0.0 && width * c.rate <= 1.0 && width <= 0.065
                }
            };
        if ok {
            Ok(())
        } else {
            Err(RigError::Config(format!(
                "rate {} Hz (at most {MAX_RATE}), duration {} s, tau_max {} N m, end angle {:?} rad, {:?}",
                c.rate, c.duration, c.tau_max, c.end_after_swept, c.actuation
            )))
        }
    }

    fn stop_requested(&self) -> bool {
        self.config
            .stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::SeqCst))
    }

    /// Configure and enable the board, then wait for a frame that has the
    /// TCP (and the base markers, without a fixed transform).
    fn start<P: Read + Write>(
        &self,
        board: &mut BoardLink<P>,
        mocap: &mut dyn MocapSource,
    ) -> Result<(FrameTransform, [f64; 2]), RigError> {
        let c = &self.config;
        let ack_timeout = Duration::from_millis(100);
        let limits = Message::ConfigureLimits {
            max_torque_uNm: (c.tau_max * 1e6).round().min(u32::MAX as f64) as u32,
            watchdog_ms: c.watchdog.as_millis().clamp(1, u16::MAX as u128) as u16,
        };
        // Whatever an earlier host left on the line (killed mid-frame, stale
        // replies) is not this session's.
        board.resync(Duration::from_millis(100))?;
        for (name, msg) in [("ConfigureLimits", limits), ("Enable", Message::Enable)] {
            // Both are idempotent: retry over a noisy line.
            let mut answer = None;
            for _ in 0..SETUP_ATTEMPTS {
                if self.stop_requested() {
                    return Err(RigError::Interrupted);
                }
                answer = board.request(&msg, ack_timeout)?;
                if answer.is_some() {
                    break;
                }
            }
            match answer {
                Some(AckStatus::Ok) => {}
                Some(status) => {
                    return Err(RigError::Refused {
                        command: name,
                        status,
                    })
                }
                None => return Err(RigError::AckTimeout { ticks: 0 }),
            }
        }
        let t0 = Instant::now();
        loop {
            if self.stop_requested() {
                return Err(RigError::Interrupted);
            }
            let frame = mocap.next_frame(Duration::from_millis(5))?;
            check_sender(mocap, c.max_foreign)?;
            if let Some(f) = frame {
                if let Some(p) = f.tcp() {
                    let tf = match c.transform {
                        Some(tf) => Some(tf),
                        None if f.base_markers().is_some() => Some(f.frame_transform()?),
                        None => None,
                    };
                    if let Some(tf) = tf {
                        return Ok((tf, tf.to_model(p)));
                    }
                }
            }
            board.heartbeat()?;
            board.poll(Duration::ZERO)?;
            if t0.elapsed() > c.startup_timeout {
                return Err(RigError::mocap_timeout(t0.elapsed(), c.startup_timeout));
            }
        }
    }

    fn run_inner<P: Read + Write>(
        &mut self,
        board: &mut BoardLink<P>,
        mocap: &mut dyn MocapSource,
        controller: &mut dyn Controller,
        log: &mut dyn Write,
        summary: &mut RigSummary,
    ) -> Result<(), RigError> {
        self.check()?;
        // A copy: the monitor is borrowed mutably below.
        let config = self.config.clone();
        let c = &config;
        let period = Duration::from_secs_f64(1.0 / c.rate);
        let ack_wait = c.ack_wait.min(period / 2);
        writeln!(log, "{LOG_HEADER}")?;
        let (tf, xy) = self.start(board, mocap)?;
        let mut track = Track::new(tf, xy, c);
        let mut raw_prev = polar(xy).1;
        let mut phi = 0.0;
        controller.reset();
        let start = Instant::now();
        let n_ticks = (c.duration * c.rate).round() as u64 + 1;
        let mut unacked_ticks = 0u32;
        let mut acks_before = board.stats().acks;
        let mut tau = 0.0;
        let mut k: u64 = 0;
        // Frames the monitor has judged (it judges fresh frames only).
        let mut judged = 0;
        while k < n_ticks {
            let deadline = start + period.mul_f64(k as f64);
            // Sleep to the deadline, but look at the mocap when its timeout
            // would pass first: a gap is caught when it happens, not a tick later.
            loop {
                if self.stop_requested() {
                    return Err(RigError::Interrupted);
                }
                let now = Instant::now();
                if now >= deadline {
                    break;
                }
                let expires = track.last_frame_at + c.mocap_timeout;
                if now <= expires {
                    let until = deadline.min(expires + Duration::from_micros(50));
                    // Sleep to `spin` before the deadline, then yield-spin:
                    // a sleep overshoots by a scheduler slice.
                    match (until - now).checked_sub(c.spin) {
                        Some(d) if !d.is_zero() => std::thread::sleep(d),
                        _ => std::thread::yield_now(),
                    }
                    continue;
                }
                if !track.drain(mocap)? {
                    let gap = now.saturating_duration_since(track.last_frame_at);
                    return Err(RigError::mocap_timeout(gap, c.mocap_timeout));
                }
            }
            let woke = Instant::now();
            // Serve the newest deadline passed; one row for the run skipped.
            let newest = (woke.duration_since(start).as_secs_f64() * c.rate).floor() as u64;
            if newest > k {
                let run = newest.min(n_ticks) - k;
                writeln!(log, "{:.6},,,,,,,,{tau:.7},0,,{run}", k as f64 / c.rate)?;
                summary.missed += run;
                k = newest;
                if k >= n_ticks {
                    break;
                }
            }
            if self.stop_requested() {
                return Err(RigError::Interrupted);
            }
            let deadline = start + period.mul_f64(k as f64);
            let late_us = woke.saturating_duration_since(deadline).as_micros() as u64;
            let bin = ((late_us / JITTER_BIN_US) as usize).min(JITTER_BINS - 1);
            summary.jitter_hist[bin] += 1;
            summary.max_late_us = summary.max_late_us.max(late_us);
            summary.mean_late_us += late_us as f64;
            summary.ticks += 1;
            // Measurement.
            track.drain(mocap)?;
            let xy = track.xy;
            let gap = woke.saturating_duration_since(track.last_frame_at);
            if gap > c.mocap_timeout {
                return Err(RigError::mocap_timeout(gap, c.mocap_timeout));
            }
            let (r, raw) = polar(xy);
            phi += wrap_angle(raw - raw_prev);
            raw_prev = raw;
            let (rmin, rmax) = c.radius_limits;
            if !(r >= rmin && r <= rmax) {
                return Err(RigError::RadiusLimit {
                    r,
                    min: rmin,
                    max: rmax,
                });
            }
            summary.miss_distance = track.miss;
            let t = k as f64 / c.rate;
            let m = Measurement { t, tcp: xy, r, phi };
            let (command, r_desired, error) = controller.update(&m);
            tau = if command.is_finite() {
                command.clamp(-c.tau_max, c.tau_max)
            } else {
                0.0
            };
            summary.last_tau = tau;
            let sent_at = Instant::now();
            let seq = match c.actuation {
                Actuation::Continuous => board.set_torque(tau)?,
                Actuation::Impulse { width } => {
                    // The board times the pulse (a host-timed one would carry
                    // the serial latency's jitter).
                    let [(_, pulse), _] =
                        c.actuation
                            .segments(t, tau, c.feed_forward, c.tau_max, c.rate);
                    let width = Duration::from_secs_f64(width);
                    board.set_torque_pulse(pulse, width, c.feed_forward)?
                }
            };
            let ack = board.wait_ack(seq, ack_wait)?;
            match ack {
                Some(AckStatus::Ok) => summary.acked += 1,
                Some(status) => {
                    return Err(RigError::Refused {
                        command: "SetTorque",
                        status,
                    })
                }
                None => {}
            }
            let acks_now = board.stats().acks;
            if acks_now == acks_before {
                unacked_ticks += 1;
                if unacked_ticks >= c.max_unacked_ticks {
                    return Err(RigError::AckTimeout {
                        ticks: unacked_ticks,
                    });
                }
            } else {
                unacked_ticks = 0;
            }
            acks_before = acks_now;
            // The model's prediction, while the command is on its way, on
            // the clock of the run: the frame when it was taken, the command
            // when it was sent (not the tick grid: a late tick or a stalled
            // stream would shift them).
            if let Some(m) = self.monitor.as_mut() {
                let since = |at: Instant| at.saturating_duration_since(start).as_secs_f64();
                if track.frames > judged {
                    judged = track.frames;
                    let v = m.observe(since(track.last_frame_at), xy)?;
                    if v.tripped {
                        return Err(RigError::Implausible {
                            t: v.t,
                            deviation: v.deviation,
                            bound: v.bound,
                            ticks: v.over,
                        });
                    }
                }
                m.command(
                    since(sent_at),
                    tau,
                    c.actuation,
                    c.feed_forward,
                    c.tau_max,
                    c.rate,
                )?;
            }
            let t_wall = woke.duration_since(start).as_secs_f64();
            writeln!(
                log,
                "{t:.6},{t_wall:.6},{:.6},{:.6},{r:.6},{phi:.6},{},{},{tau:.7},{},{late_us},0",
                xy[0],
                xy[1],
                Cell(r_desired),
                Cell(error),
                u8::from(ack.is_some()),
            )?;
            log.flush()?;
            summary.swept = phi;
            summary.duration = t;
            if let Some(a) = c.end_after_swept {
                if a.signum() * phi >= a.abs() {
                    summary.completed = true;
                    break;
                }
            }
            k += 1;
        }
        Ok(())
    }
}
