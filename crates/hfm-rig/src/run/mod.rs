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
//!
//! The parts: the options and limits (`config`), the setup before the first
//! tick (`setup`), the tick loop (`ticks`), the tracking of the measured TCP
//! (`track`) and the log's format (`tick_log`); this module has the loop's
//! entry points and the safe stop at the end of every run.

mod config;
mod record;
mod setup;
mod tick_log;
mod ticks;
mod track;

pub use config::{
    max_rate_for_baud, RigConfig, BOARD_BYTES_PER_TICK, BOARD_STATUS_BYTES_PER_S,
    DEFAULT_MAX_FOREIGN, DEFAULT_SPIN_US, MAX_RATE, SETUP_ATTEMPTS, STOP_ATTEMPTS,
};
pub use tick_log::LOG_HEADER;

use crate::board::BoardLink;
use crate::error::RigError;
use crate::mocap::MocapSource;
use crate::summary::{RigSummary, JITTER_BINS};
use hfm_core::control::monitor::PlausibilityMonitor;
use hfm_core::control::Controller;
use hfm_protocol::Message;
use std::io::{Read, Write};
use std::time::Duration;

/// The host loop. See the module docs.
pub struct RigLoop {
    /// Options.
    pub config: RigConfig,
    /// The plausibility monitor, if any ([`Self::with_monitor`]).
    monitor: Option<PlausibilityMonitor>,
    /// Where the rig record goes, if anywhere ([`Self::with_record`]).
    record: Option<Box<dyn Write + Send>>,
}

impl std::fmt::Debug for RigLoop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RigLoop")
            .field("config", &self.config)
            .field("monitor", &self.monitor)
            .field("record", &self.record.is_some())
            .finish()
    }
}

impl RigLoop {
    /// A loop with `config`.
    pub fn new(config: RigConfig) -> Self {
        Self {
            config,
            monitor: None,
            record: None,
        }
    }

    /// The same loop writing the rig record
    /// ([`hfm_io::recording::rig_record`]: every mocap frame with its
    /// source and host times, every command with its host time) to `out`.
    pub fn with_record(mut self, out: Box<dyn Write + Send>) -> Self {
        self.record = Some(out);
        self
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
}
