//! The host's control loop on the rig ([`RigLoop`]).
//!
//! Every tick (monotonic clock, sleep until the deadline): newest mocap frame
//! -> model frame -> [`Controller`] -> clamp -> `SetTorque` -> wait briefly
//! for its ack -> one CSV row `t,x,y,r,phi,tau_cmd,acked,late`, flushed.
//! On any error or safety trip the loop sends `SetTorque 0` and `Disable`,
//! flushes the log and returns the reason.

use crate::board::BoardLink;
use crate::mocap::{FrameTransform, MocapError, MocapSource};
use hfm_core::control::{Controller, Measurement};
use hfm_core::dynamics::kinematics::wrap_angle;
use hfm_protocol::{AckStatus, Message};
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// Errors of the rig crate's serial, virtual-rig and loop code.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    /// Serial / pty / log I/O.
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
    /// Serial port setup.
    #[error("serial port: {0}")]
    Serial(#[from] serialport::Error),
    /// Motion capture.
    #[error(transparent)]
    Mocap(#[from] MocapError),
    /// The simulator of the virtual rig.
    #[error("simulator: {0}")]
    Sim(#[from] hfm_core::Error),
    /// A bad option.
    #[error("bad rig option: {0}")]
    Config(String),
    /// No usable mocap frame for longer than the timeout.
    #[error("mocap timeout: no TCP frame for {waited_ms:.1} ms (limit {limit_ms:.1} ms)")]
    MocapTimeout {
        /// Time since the last frame, ms.
        waited_ms: f64,
        /// The limit, ms.
        limit_ms: f64,
    },
    /// The TCP left the allowed radius band.
    #[error("TCP radius {r:.4} m outside [{min:.4}, {max:.4}] m")]
    RadiusLimit {
        /// Measured radius, m.
        r: f64,
        /// Lower limit, m.
        min: f64,
        /// Upper limit, m.
        max: f64,
    },
    /// No ack from the board for too many ticks.
    #[error("board stopped acknowledging: no ack for {ticks} ticks")]
    AckTimeout {
        /// Consecutive ticks without any ack.
        ticks: u32,
    },
    /// The board refused a command.
    #[error("board refused {command}: {status:?}")]
    Refused {
        /// The command.
        command: &'static str,
        /// The ack status.
        status: AckStatus,
    },
    /// The base markers do not define a frame.
    #[error("mocap frame: {0}")]
    Frame(#[from] crate::mocap::FrameError),
}

/// Options of a [`RigLoop`].
#[derive(Debug, Clone)]
pub struct RigConfig {
    /// Control rate, Hz.
    pub rate: f64,
    /// Run length, s.
    pub duration: f64,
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
    /// How long a tick waits for the ack of its `SetTorque`.
    pub ack_wait: Duration,
    /// Consecutive ticks without any ack before the loop stops.
    pub max_unacked_ticks: u32,
    /// Mocap -> model frame; `None`: from the base markers of the first frame.
    pub transform: Option<FrameTransform>,
}

impl Default for RigConfig {
    fn default() -> Self {
        Self {
            rate: 250.0,
            duration: 1.0,
            tau_max: 1.0,
            watchdog: Duration::from_millis(50),
            mocap_timeout: Duration::from_millis(20),
            startup_timeout: Duration::from_millis(500),
            radius_limits: (0.0, f64::INFINITY),
            ack_wait: Duration::from_millis(2),
            max_unacked_ticks: 10,
            transform: None,
        }
    }
}

/// Lateness histogram bin width, µs.
pub const JITTER_BIN_US: u64 = 100;
/// Number of lateness bins (the last one collects everything beyond).
pub const JITTER_BINS: usize = 51;

/// What a run did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RigSummary {
    /// Ticks run.
    pub ticks: u64,
    /// Ticks that started a full period or more after their deadline
    /// (the schedule then skips ahead).
    pub missed: u64,
    /// Ticks whose `SetTorque` ack arrived within `ack_wait`.
    pub acked: u64,
    /// Corrupt frames from the board (decoder errors).
    pub corrupt_frames: u32,
    /// Lateness of tick starts: bin `i` counts `[i, i+1) * JITTER_BIN_US` µs.
    pub jitter_hist: Vec<u64>,
    /// Largest lateness, µs.
    pub max_late_us: u64,
    /// Mean lateness, µs.
    pub mean_late_us: f64,
    /// The last torque commanded, N m.
    pub last_tau: f64,
}

impl RigSummary {
    /// Lateness (µs) below which `q` (0..1) of the ticks started, from the histogram.
    pub fn late_quantile_us(&self, q: f64) -> u64 {
        let total: u64 = self.jitter_hist.iter().sum();
        let want = (q * total as f64).ceil() as u64;
        let mut acc = 0;
        for (i, c) in self.jitter_hist.iter().enumerate() {
            acc += c;
            if acc >= want {
                return (i as u64 + 1) * JITTER_BIN_US;
            }
        }
        JITTER_BINS as u64 * JITTER_BIN_US
    }
}

/// The host loop. See the module docs.
#[derive(Debug, Clone)]
pub struct RigLoop {
    /// Options.
    pub config: RigConfig,
}

impl RigLoop {
    /// A loop with `config`.
    pub fn new(config: RigConfig) -> Self {
        Self { config }
    }

    /// Runs until `duration` or the first error; writes the CSV log to `log`.
    /// On error the board gets `SetTorque 0` + `Disable` before returning.
    pub fn run<P: Read + Write>(
        &self,
        board: &mut BoardLink<P>,
        mocap: &mut dyn MocapSource,
        controller: &mut dyn Controller,
        log: &mut dyn Write,
    ) -> Result<RigSummary, RigError> {
        let mut summary = RigSummary {
            jitter_hist: vec![0; JITTER_BINS],
            ..RigSummary::default()
        };
        let result = self.run_inner(board, mocap, controller, log, &mut summary);
        // Stop the motor whatever happened.
        let _ = board.set_torque(0.0);
        let _ = board.disable();
        let _ = board.poll(Duration::from_millis(2));
        let flushed = log.flush();
        summary.corrupt_frames = board.corrupt_frames();
        result?;
        flushed?;
        Ok(summary)
    }

    fn run_inner<P: Read + Write>(
        &self,
        board: &mut BoardLink<P>,
        mocap: &mut dyn MocapSource,
        controller: &mut dyn Controller,
        log: &mut dyn Write,
        summary: &mut RigSummary,
    ) -> Result<(), RigError> {
        let c = &self.config;
        let ok = c.rate.is_finite()
            && c.rate > 0.0
            && c.duration.is_finite()
            && c.duration >= 0.0
            && c.tau_max.is_finite()
            && c.tau_max >= 0.0;
        if !ok {
            return Err(RigError::Config(format!(
                "rate {} Hz, duration {} s, tau_max {} N m",
                c.rate, c.duration, c.tau_max
            )));
        }
        let period = Duration::from_secs_f64(1.0 / c.rate);
        let ack_timeout = Duration::from_millis(200);
        writeln!(log, "t,x,y,r,phi,tau_cmd,acked,late")?;
        // Board setup.
        let limits = Message::ConfigureLimits {
            max_torque_mNm: (c.tau_max * 1000.0).round() as u32,
            watchdog_ms: c.watchdog.as_millis().clamp(1, u16::MAX as u128) as u16,
        };
        for (name, msg) in [("ConfigureLimits", limits), ("Enable", Message::Enable)] {
            match board.request(&msg, ack_timeout)? {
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
        // First frame.
        let t0 = Instant::now();
        let first = loop {
            if let Some(f) = mocap.next_frame(Duration::from_millis(5))? {
                if f.tcp().is_some() && (c.transform.is_some() || f.base_markers().is_some()) {
                    break f;
                }
            }
            board.heartbeat()?;
            board.poll(Duration::ZERO)?;
            if t0.elapsed() > c.startup_timeout {
                return Err(RigError::MocapTimeout {
                    waited_ms: t0.elapsed().as_secs_f64() * 1e3,
                    limit_ms: c.startup_timeout.as_secs_f64() * 1e3,
                });
            }
        };
        let tf = match c.transform {
            Some(tf) => tf,
            None => FrameTransform::from_frame(&first)?,
        };
        let to_model = |f: &crate::mocap::MocapFrame| f.tcp().map(|p| tf.to_model(p));
        let mut xy = to_model(&first).expect("checked above");
        let mut last_frame_at = Instant::now();
        let mut raw_prev = xy[1].atan2(xy[0]);
        let mut phi = 0.0;
        controller.reset();
        let start = Instant::now();
        let n_ticks = (c.duration * c.rate).round() as u64;
        let mut unacked_ticks = 0u32;
        let mut acks_before = board.stats().acks;
        let mut late_sum = 0.0;
        let mut k: u64 = 0;
        while k < n_ticks {
            let deadline = start + period.mul_f64(k as f64);
            let now = Instant::now();
            if deadline > now {
                std::thread::sleep(deadline - now);
            }
            let woke = Instant::now();
            let late = woke.saturating_duration_since(deadline);
            let late_us = late.as_micros() as u64;
            let bin = ((late_us / JITTER_BIN_US) as usize).min(JITTER_BINS - 1);
            summary.jitter_hist[bin] += 1;
            summary.max_late_us = summary.max_late_us.max(late_us);
            late_sum += late_us as f64;
            summary.ticks += 1;
            let missed = late >= period;
            if missed {
                summary.missed += 1;
            }
            // Measurement.
            if let Some(f) = mocap.latest()? {
                if let Some(p) = to_model(&f) {
                    xy = p;
                    last_frame_at = woke;
                }
            }
            let gap = woke.saturating_duration_since(last_frame_at);
            if gap > c.mocap_timeout {
                return Err(RigError::MocapTimeout {
                    waited_ms: gap.as_secs_f64() * 1e3,
                    limit_ms: c.mocap_timeout.as_secs_f64() * 1e3,
                });
            }
            let r = xy[0].hypot(xy[1]);
            let raw = xy[1].atan2(xy[0]);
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
            let t = woke.duration_since(start).as_secs_f64();
            let m = Measurement { t, tcp: xy, r, phi };
            let (tau, _, _) = controller.update(&m);
            let tau = if tau.is_finite() {
                tau.clamp(-c.tau_max, c.tau_max)
            } else {
                0.0
            };
            summary.last_tau = tau;
            let seq = board.set_torque(tau)?;
            let ack = board.wait_ack(seq, c.ack_wait)?;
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
            writeln!(
                log,
                "{t:.6},{:.6},{:.6},{r:.6},{phi:.6},{tau:.4},{},{}",
                xy[0],
                xy[1],
                u8::from(ack.is_some()),
                u8::from(missed)
            )?;
            log.flush()?;
            k = if missed {
                // Skip the deadlines already passed.
                (woke.duration_since(start).as_secs_f64() * c.rate).floor() as u64 + 1
            } else {
                k + 1
            };
        }
        if summary.ticks > 0 {
            summary.mean_late_us = late_sum / summary.ticks as f64;
        }
        Ok(())
    }
}
