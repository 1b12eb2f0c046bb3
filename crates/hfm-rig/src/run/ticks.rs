//! The tick loop of a run: sleep to each deadline (watching the mocap and
//! stop requests meanwhile), one row for each run of skipped deadlines, then
//! measurement, safety checks, controller, command, ack, monitor and the
//! tick's log row.

use super::tick_log::{Cell, LOG_HEADER};
use super::track::Track;
use super::RigLoop;
use crate::board::BoardLink;
use crate::error::RigError;
use crate::mocap::MocapSource;
use crate::summary::{RigSummary, JITTER_BINS, JITTER_BIN_US};
use hfm_core::control::{Actuation, Controller, Measurement};
use hfm_core::dynamics::kinematics::{polar, wrap_angle};
use hfm_protocol::AckStatus;
use std::io::{Read, Write};
use std::time::{Duration, Instant};

impl RigLoop {
    pub(super) fn run_inner<P: Read + Write>(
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
        if let Some(out) = self.record.take() {
            track.record = Some(super::record::Recorder::new(out, start)?);
        }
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
            if let Some(r) = track.record.as_mut() {
                r.command(sent_at, tau)?;
            }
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
        if let Some(r) = track.record.as_mut() {
            r.flush()?;
        }
        Ok(())
    }
}
