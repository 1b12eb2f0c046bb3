//! Before the first tick: the check of the options, stop requests, and the
//! start of a run (configure and enable the board, wait for a usable first
//! mocap frame).

use super::config::{MAX_RATE, SETUP_ATTEMPTS};
use super::track::check_sender;
use super::RigLoop;
use crate::board::BoardLink;
use crate::error::RigError;
use crate::mocap::{FrameTransform, MocapSource};
use hfm_core::control::Actuation;
use hfm_protocol::{AckStatus, Message};
use std::io::{Read, Write};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

impl RigLoop {
    pub(super) fn check(&self) -> Result<(), RigError> {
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

    pub(super) fn stop_requested(&self) -> bool {
        self.config
            .stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::SeqCst))
    }

    /// Configure and enable the board, then wait for a frame that has the
    /// TCP (and the base markers, without a fixed transform).
    pub(super) fn start<P: Read + Write>(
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
}
