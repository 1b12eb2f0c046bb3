//! The host's end of the serial link to the motor board (`docs/protocol.md`).
//!
//! [`BoardLink`] wraps any `Read + Write` byte stream: a serial port, or one
//! end of a pty pair in tests. Reads must time out on their own: configure
//! the port with a short read timeout (1 ms, see [`open_serial`]); the link
//! then polls until its own deadline. A read error of kind `TimedOut` or
//! `WouldBlock` means "no data yet".

use hfm_protocol::{encode, AckStatus, Counters, Decoder, Fault, Frame, Message, MAX_FRAME_LEN};
use std::io::{self, ErrorKind, Read, Write};
use std::time::{Duration, Instant};

/// Newest `Status` report of the board.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoardStatus {
    /// Output stage enabled.
    pub enabled: bool,
    /// Latched fault.
    pub fault: Fault,
    /// Supply voltage, mV.
    pub supply_mv: u16,
}

/// Newest `Telemetry` report of the board.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoardTelemetry {
    /// Encoder angle, micro-radian.
    pub angle_urad: i32,
    /// Motor rate, milli-radian per second.
    pub rate_mrad_s: i32,
    /// Motor current, mA.
    pub current_ma: i16,
}

/// Counts of a [`BoardLink`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkStats {
    /// Frames sent.
    pub sent: u64,
    /// Acks received (any status).
    pub acks: u64,
    /// Acks with a status other than `Ok`.
    pub nacks: u64,
    /// `Status` frames received.
    pub status: u64,
    /// `Telemetry` frames received.
    pub telemetry: u64,
    /// Frames of a host -> board type received (a wiring loop-back?).
    pub unexpected: u64,
}

/// The host's protocol endpoint over a byte stream `P`.
#[derive(Debug)]
pub struct BoardLink<P> {
    port: P,
    decoder: Decoder,
    next_seq: u16,
    last_ack: Option<(u16, AckStatus)>,
    status: Option<BoardStatus>,
    telemetry: Option<BoardTelemetry>,
    stats: LinkStats,
    buf: [u8; 256],
}

/// Opens a serial port for a [`BoardLink`]: 115200 baud 8N1, 1 ms read timeout.
pub fn open_serial(path: &str, baud: u32) -> serialport::Result<serialport::TTYPort> {
    serialport::new(path, baud)
        .timeout(Duration::from_millis(1))
        .open_native()
}

impl<P: Read + Write> BoardLink<P> {
    /// A link over `port`, first sequence number 1, fresh decoder.
    pub fn new(port: P) -> Self {
        Self {
            port,
            decoder: Decoder::new(),
            next_seq: 1,
            last_ack: None,
            status: None,
            telemetry: None,
            stats: LinkStats::default(),
            buf: [0; 256],
        }
    }

    /// Sends `message` with the next sequence number; returns that number.
    pub fn send(&mut self, message: &Message) -> io::Result<u16> {
        let seq = self.next_seq;
        self.next_seq = self.next_seq.wrapping_add(1);
        let mut wire = [0u8; MAX_FRAME_LEN];
        let n = encode(message, seq, &mut wire)
            .map_err(|e| io::Error::new(ErrorKind::InvalidInput, e))?;
        self.port.write_all(&wire[..n])?;
        self.stats.sent += 1;
        Ok(seq)
    }

    /// `SetTorque` of `tau` N m (rounded to µN m, saturated to `i32`).
    pub fn set_torque(&mut self, tau: f64) -> io::Result<u16> {
        self.send(&Message::SetTorque {
            torque_uNm: micro(tau),
        })
    }

    /// `SetTorquePulse`: `pulse` N m for `width` (rounded to µs, at most
    /// 65.535 ms), then `hold` N m, timed by the board.
    pub fn set_torque_pulse(&mut self, pulse: f64, width: Duration, hold: f64) -> io::Result<u16> {
        let width_us = width.as_micros().min(u16::MAX as u128) as u16;
        self.send(&Message::SetTorquePulse {
            pulse_uNm: micro(pulse),
            width_us,
            hold_uNm: micro(hold),
        })
    }

    /// `Enable`.
    pub fn enable(&mut self) -> io::Result<u16> {
        self.send(&Message::Enable)
    }

    /// `Disable`.
    pub fn disable(&mut self) -> io::Result<u16> {
        self.send(&Message::Disable)
    }

    /// `Heartbeat`.
    pub fn heartbeat(&mut self) -> io::Result<u16> {
        self.send(&Message::Heartbeat)
    }

    /// `ConfigureLimits`: largest `|torque|` (N m) and the watchdog period.
    pub fn configure_limits(&mut self, max_torque: f64, watchdog: Duration) -> io::Result<u16> {
        let max = (max_torque.abs() * 1e6).round().min(u32::MAX as f64) as u32;
        let wd = watchdog.as_millis().clamp(1, u16::MAX as u128) as u16;
        self.send(&Message::ConfigureLimits {
            max_torque_uNm: max,
            watchdog_ms: wd,
        })
    }

    /// Starts a session on a line an earlier host may have left in any state
    /// (killed mid-frame, stale replies queued): writes a `0x00`, which ends
    /// a partial frame at the board, then reads and drops what the board had
    /// sent, until a read finds nothing or `max` has passed. The decoder keeps
    /// a frame in progress (it completes normally) and its counters restart,
    /// so stale bytes count neither as replies nor as corrupt frames. Returns
    /// the bytes dropped.
    pub fn resync(&mut self, max: Duration) -> io::Result<usize> {
        self.port.write_all(&[hfm_protocol::DELIMITER])?;
        let deadline = Instant::now() + max;
        let mut dropped = 0;
        loop {
            let n = match self.port.read(&mut self.buf) {
                Ok(n) => n,
                Err(e) if is_no_data(&e) => 0,
                Err(e) => return Err(e),
            };
            for i in 0..n {
                let _ = self.decoder.push(self.buf[i]);
            }
            dropped += n;
            if n == 0 || Instant::now() >= deadline {
                break;
            }
        }
        self.decoder.reset_counters();
        self.decoder.reset_sequence();
        self.last_ack = None;
        Ok(dropped)
    }

    /// Reads and handles whatever arrives within `timeout` (at least one read);
    /// returns the frames received.
    pub fn poll(&mut self, timeout: Duration) -> io::Result<Vec<Frame>> {
        let mut out = Vec::new();
        self.read_until(Instant::now() + timeout, |f| {
            out.push(*f);
            false
        })?;
        Ok(out)
    }

    /// Reads until the `Ack` of `seq` arrives or `timeout` passes; other
    /// frames are handled on the way. `Ok(None)` on timeout.
    pub fn wait_ack(&mut self, seq: u16, timeout: Duration) -> io::Result<Option<AckStatus>> {
        let mut found = None;
        self.read_until(Instant::now() + timeout, |f| match f.message {
            Message::Ack { acked_seq, status } if acked_seq == seq => {
                found = Some(status);
                true
            }
            _ => false,
        })?;
        Ok(found)
    }

    /// Sends `message` and waits for its ack.
    pub fn request(
        &mut self,
        message: &Message,
        timeout: Duration,
    ) -> io::Result<Option<AckStatus>> {
        let seq = self.send(message)?;
        self.wait_ack(seq, timeout)
    }

    /// Reads until `deadline` or until `stop` returns true for a frame.
    fn read_until(
        &mut self,
        deadline: Instant,
        mut stop: impl FnMut(&Frame) -> bool,
    ) -> io::Result<()> {
        loop {
            let n = match self.port.read(&mut self.buf) {
                Ok(n) => n,
                Err(e) if is_no_data(&e) => 0,
                Err(e) => return Err(e),
            };
            let mut done = false;
            for i in 0..n {
                if let Some(frame) = self.decoder.push(self.buf[i]) {
                    self.handle(&frame);
                    if !done && stop(&frame) {
                        done = true;
                    }
                }
            }
            if done || Instant::now() >= deadline {
                return Ok(());
            }
            if n == 0 {
                // A port without its own read timeout returned nothing.
                std::thread::sleep(Duration::from_micros(100));
            }
        }
    }

    fn handle(&mut self, frame: &Frame) {
        match frame.message {
            Message::Ack { acked_seq, status } => {
                self.stats.acks += 1;
                if status != AckStatus::Ok {
                    self.stats.nacks += 1;
                }
                self.last_ack = Some((acked_seq, status));
            }
            Message::Status {
                enabled,
                fault,
                supply_mV,
            } => {
                self.stats.status += 1;
                self.status = Some(BoardStatus {
                    enabled,
                    fault,
                    supply_mv: supply_mV,
                });
            }
            Message::Telemetry {
                angle_urad,
                rate_mrad_s,
                current_mA,
            } => {
                self.stats.telemetry += 1;
                self.telemetry = Some(BoardTelemetry {
                    angle_urad,
                    rate_mrad_s,
                    current_ma: current_mA,
                });
            }
            _ => self.stats.unexpected += 1,
        }
    }

    /// The newest ack: (acked sequence number, status).
    pub fn last_ack(&self) -> Option<(u16, AckStatus)> {
        self.last_ack
    }

    /// The newest `Status`.
    pub fn status(&self) -> Option<BoardStatus> {
        self.status
    }

    /// The newest `Telemetry`.
    pub fn telemetry(&self) -> Option<BoardTelemetry> {
        self.telemetry
    }

    /// Sequence number the next frame will carry.
    pub fn next_seq(&self) -> u16 {
        self.next_seq
    }

    /// Message counts.
    pub fn stats(&self) -> LinkStats {
        self.stats
    }

    /// The decoder's counters (valid and dropped frames from the board).
    pub fn counters(&self) -> &Counters {
        self.decoder.counters()
    }

    /// Frames from the board dropped as corrupt (all decoder error counters).
    pub fn corrupt_frames(&self) -> u32 {
        self.decoder.counters().errors()
    }

    /// The underlying port.
    pub fn port_mut(&mut self) -> &mut P {
        &mut self.port
    }
}

/// A read that found no data (the port's own timeout, or a signal).
fn is_no_data(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
    )
}

/// N m -> µN m, rounded and saturated (NaN: 0).
fn micro(tau: f64) -> i32 {
    let unm = (tau * 1e6).round();
    if unm.is_nan() {
        0
    } else {
        unm as i32
    }
}
