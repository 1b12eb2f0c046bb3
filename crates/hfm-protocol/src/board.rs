//! The board's side of the protocol as a state machine, without hardware: the
//! rules of `docs/protocol.md` ("Watchdog and safety") in one place, shared by
//! the reference firmware (`firmware/due`) and the virtual rig of `hfm-rig`.
//!
//! The caller feeds received bytes with the time ([`Board::on_byte`]), calls
//! [`Board::tick`] often (every millisecond), sends the replies it gets, and
//! drives the motor with [`Board::torque_uNm`] (zero whenever disabled).
//!
//! ```
//! use hfm_protocol::board::{Board, Event};
//! use hfm_protocol::{encode, AckStatus, Message, MAX_FRAME_LEN};
//!
//! let mut board = Board::new(1_000_000); // ceiling 1 N m
//! let mut wire = [0u8; MAX_FRAME_LEN];
//! let mut feed = |board: &mut Board, m: Message, seq: u16, now_us: u32| {
//!     let n = encode(&m, seq, &mut wire).unwrap();
//!     let mut last = None;
//!     for &b in &wire[..n] {
//!         last = board.on_byte(b, now_us).or(last);
//!     }
//!     last
//! };
//! feed(&mut board, Message::Enable, 1, 0);
//! let ev = feed(&mut board, Message::SetTorque { torque_uNm: 50_000 }, 2, 1_000).unwrap();
//! assert_eq!(ev.reply, Message::Ack { acked_seq: 2, status: AckStatus::Ok });
//! assert_eq!(board.torque_uNm(), 50_000);
//! // Silence for longer than the 50 ms watchdog: torque 0, disabled, Status sent.
//! assert!(board.tick(52_000).is_some());
//! assert_eq!(board.torque_uNm(), 0);
//! ```

use crate::{AckStatus, Decoder, ErrorKind, Fault, Frame, Message, DEFAULT_WATCHDOG_MS};

/// Longest interval between `Status` reports, µs (100 ms).
pub const STATUS_PERIOD_US: u32 = 100_000;

/// What a received frame did: the reply to send and, for an accepted
/// `SetTorque`, the torque now applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Event {
    /// The frame, if it was valid.
    pub command: Option<Frame>,
    /// Send this (an `Ack`).
    pub reply: Message,
    /// Sequence number and µN m of an accepted `SetTorque` (for a
    /// `SetTorquePulse`: its pulse torque).
    pub applied: Option<(u16, i32)>,
}

/// The board's protocol state. Times are microseconds on any wrapping `u32`
/// clock (it wraps after 71 minutes; intervals up to half of that are right).
#[derive(Debug, Clone)]
pub struct Board {
    decoder: Decoder,
    ceiling_unm: u32,
    max_torque_unm: u32,
    watchdog_ms: u16,
    enabled: bool,
    torque_unm: i32,
    fault: Fault,
    fed_at: u32,
    /// End of a running pulse (µs) and the torque after it.
    pulse: Option<(u32, i32)>,
    supply_mv: u16,
    condition: Option<Fault>,
    reported: Option<(bool, Fault, u32)>,
}

impl Board {
    /// The boot state: disabled, torque 0, no fault, the default watchdog,
    /// the limit at the firmware's compiled `ceiling_uNm`.
    #[allow(non_snake_case)]
    pub fn new(ceiling_uNm: u32) -> Self {
        Self {
            decoder: Decoder::new(),
            ceiling_unm: ceiling_uNm,
            max_torque_unm: ceiling_uNm,
            watchdog_ms: DEFAULT_WATCHDOG_MS,
            enabled: false,
            torque_unm: 0,
            fault: Fault::None,
            fed_at: 0,
            pulse: None,
            supply_mv: 0,
            condition: None,
            reported: None,
        }
    }

    /// The same with another boot watchdog period, ms (at least 1).
    pub fn with_watchdog(mut self, watchdog_ms: u16) -> Self {
        self.watchdog_ms = watchdog_ms.max(1);
        self
    }

    /// The torque to apply, µN m (0 while disabled).
    #[allow(non_snake_case)]
    pub fn torque_uNm(&self) -> i32 {
        if self.enabled {
            self.torque_unm
        } else {
            0
        }
    }

    /// Output stage enabled.
    pub fn enabled(&self) -> bool {
        self.enabled
    }

    /// Latched fault.
    pub fn fault(&self) -> Fault {
        self.fault
    }

    /// The decoder (its error counters).
    pub fn decoder(&self) -> &Decoder {
        &self.decoder
    }

    /// The supply voltage reported in `Status`, mV (0: not measured).
    pub fn set_supply_mv(&mut self, mv: u16) {
        self.supply_mv = mv;
    }

    /// A `Status` report of the current state.
    pub fn status(&self) -> Message {
        Message::Status {
            enabled: self.enabled,
            fault: self.fault,
            supply_mV: self.supply_mv,
        }
    }

    /// Feeds one received byte at time `now_us`; a completed frame gives the
    /// reply to send. Corrupt frames are counted by the decoder and answered
    /// with `BadMessage` only when their sequence number is known (CRC intact);
    /// out-of-order frames (stale or duplicated) are not answered.
    ///
    /// The sequence order is a session's, from `Enable` to the board's next
    /// disabling: a disabled board takes any sequence number, so a host that
    /// starts after another was killed (whatever that one's last frames were)
    /// or after garbage on the line is heard at once.
    pub fn on_byte(&mut self, byte: u8, now_us: u32) -> Option<Event> {
        let result = self.decoder.push_result(byte)?;
        let event = match result {
            Ok(frame) => Some(self.handle(&frame, now_us)),
            Err(e) if e.kind == ErrorKind::OutOfOrder => None,
            Err(e) => e.seq.map(|seq| Event {
                command: None,
                reply: Message::Ack {
                    acked_seq: seq,
                    status: AckStatus::BadMessage,
                },
                applied: None,
            }),
        };
        if !self.enabled {
            self.decoder.reset_sequence();
        }
        event
    }

    /// When the running `SetTorquePulse` pulse ends, µs (the caller may time
    /// the switch exactly; [`Self::tick`] at or after it makes it).
    pub fn pulse_end_us(&self) -> Option<u32> {
        self.pulse.map(|(end, _)| end)
    }

    /// Ends a pulse whose time has come, then runs the watchdog at `now_us`:
    /// when enabled and no valid command came for longer than the watchdog
    /// period, disables with torque 0 and fault `Watchdog`, and returns the
    /// `Status` to send.
    pub fn tick(&mut self, now_us: u32) -> Option<Message> {
        if let Some((end, hold)) = self.pulse {
            if (now_us.wrapping_sub(end) as i32) >= 0 {
                self.torque_unm = hold;
                self.pulse = None;
            }
        }
        let silent = now_us.wrapping_sub(self.fed_at);
        if self.enabled && silent > u32::from(self.watchdog_ms) * 1000 {
            self.disable();
            self.fault = Fault::Watchdog;
            self.reported = Some((self.enabled, self.fault, now_us));
            return Some(self.status());
        }
        None
    }

    /// The `Status` to send at `now_us`, if one is due: the first, on every
    /// change of `enabled` or `fault`, and at least every
    /// [`STATUS_PERIOD_US`] (docs/protocol.md).
    pub fn status_due(&mut self, now_us: u32) -> Option<Message> {
        let due = match self.reported {
            None => true,
            Some((enabled, fault, at)) => {
                enabled != self.enabled
                    || fault != self.fault
                    || now_us.wrapping_sub(at) >= STATUS_PERIOD_US
            }
        };
        due.then(|| {
            self.reported = Some((self.enabled, self.fault, now_us));
            self.status()
        })
    }

    /// A hardware condition (overcurrent, undervoltage) appeared (`Some`:
    /// disabled at once, torque 0, the fault latched; returns the `Status` to
    /// send) or went away (`None`: `Enable` is accepted again).
    pub fn set_hardware_fault(&mut self, condition: Option<Fault>) -> Option<Message> {
        let new = condition.is_some() && self.condition != condition;
        self.condition = condition;
        if let Some(f) = condition.filter(|_| new) {
            self.disable();
            self.fault = f;
            return Some(self.status());
        }
        None
    }

    fn disable(&mut self) {
        self.enabled = false;
        self.torque_unm = 0;
        self.pulse = None;
        self.decoder.reset_sequence();
    }

    /// A torque command (`pulse`: then `hold` after `width` µs), checked.
    fn command(
        &mut self,
        seq: u16,
        torque: i32,
        pulse: Option<(u16, i32)>,
        now_us: u32,
        applied: &mut Option<(u16, i32)>,
    ) -> AckStatus {
        let max = self.max_torque_unm;
        let within = |t: i32| t.unsigned_abs() <= max;
        if !self.enabled {
            AckStatus::RejectedDisabled
        } else if !within(torque) || pulse.is_some_and(|(_, hold)| !within(hold)) {
            // Never keep acting on an old value after refusing a new one.
            self.torque_unm = 0;
            self.pulse = None;
            AckStatus::RejectedLimit
        } else {
            self.torque_unm = torque;
            self.pulse = pulse.map(|(width, hold)| (now_us.wrapping_add(u32::from(width)), hold));
            *applied = Some((seq, torque));
            AckStatus::Ok
        }
    }

    fn handle(&mut self, frame: &Frame, now_us: u32) -> Event {
        let mut applied = None;
        let status = match frame.message {
            Message::SetTorque { torque_uNm } => {
                self.command(frame.seq, torque_uNm, None, now_us, &mut applied)
            }
            Message::SetTorquePulse {
                pulse_uNm,
                width_us,
                hold_uNm,
            } => {
                let pulse = (width_us > 0).then_some((width_us, hold_uNm));
                let first = if pulse.is_some() { pulse_uNm } else { hold_uNm };
                self.command(frame.seq, first, pulse, now_us, &mut applied)
            }
            Message::Enable => match self.condition {
                Some(_) => AckStatus::RejectedLimit,
                None => {
                    self.enabled = true;
                    self.torque_unm = 0;
                    self.fault = Fault::None;
                    AckStatus::Ok
                }
            },
            Message::Disable => {
                self.disable();
                AckStatus::Ok
            }
            Message::Heartbeat => AckStatus::Ok,
            Message::ConfigureLimits {
                max_torque_uNm,
                watchdog_ms,
            } => {
                if watchdog_ms == 0 || max_torque_uNm > self.ceiling_unm {
                    AckStatus::RejectedLimit
                } else {
                    self.max_torque_unm = max_torque_uNm;
                    self.watchdog_ms = watchdog_ms;
                    AckStatus::Ok
                }
            }
            // Board -> host types arriving here: a loop-back; refuse.
            _ => AckStatus::BadMessage,
        };
        if status == AckStatus::Ok {
            self.fed_at = now_us;
        }
        Event {
            command: Some(*frame),
            reply: Message::Ack {
                acked_seq: frame.seq,
                status,
            },
            applied,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{encode, MAX_FRAME_LEN};

    /// Feeds `m` as a frame; the last event.
    fn send(board: &mut Board, m: Message, seq: u16, now: u32) -> Option<Event> {
        let mut wire = [0u8; MAX_FRAME_LEN];
        let n = encode(&m, seq, &mut wire).unwrap();
        wire[..n]
            .iter()
            .fold(None, |last, &b| board.on_byte(b, now).or(last))
    }

    fn status_of(e: Option<Event>) -> AckStatus {
        match e.unwrap().reply {
            Message::Ack { status, .. } => status,
            other => panic!("not an ack: {other:?}"),
        }
    }

    #[test]
    fn the_rules_of_docs_protocol_md() {
        let mut b = Board::new(300_000);
        assert!(!b.enabled() && b.torque_uNm() == 0 && b.fault() == Fault::None);
        // Disabled: refused, nothing applied.
        let e = send(&mut b, Message::SetTorque { torque_uNm: 1000 }, 1, 0);
        assert_eq!(e.unwrap().applied, None);
        assert_eq!(status_of(e), AckStatus::RejectedDisabled);
        assert_eq!(
            status_of(send(&mut b, Message::Enable, 2, 0)),
            AckStatus::Ok
        );
        let e = send(
            &mut b,
            Message::SetTorque {
                torque_uNm: -20_000,
            },
            3,
            1000,
        );
        assert_eq!(e.unwrap().applied, Some((3, -20_000)));
        assert_eq!(b.torque_uNm(), -20_000);
        // Above the limit: refused and the output zeroed.
        let e = send(
            &mut b,
            Message::SetTorque {
                torque_uNm: 300_001,
            },
            4,
            2000,
        );
        assert_eq!(status_of(e), AckStatus::RejectedLimit);
        assert_eq!(b.torque_uNm(), 0);
        // Limits above the ceiling, or a zero watchdog: refused, nothing changed.
        let too_high = Message::ConfigureLimits {
            max_torque_uNm: 300_001,
            watchdog_ms: 40,
        };
        assert_eq!(
            status_of(send(&mut b, too_high, 5, 3000)),
            AckStatus::RejectedLimit
        );
        let zero_wd = Message::ConfigureLimits {
            max_torque_uNm: 100_000,
            watchdog_ms: 0,
        };
        assert_eq!(
            status_of(send(&mut b, zero_wd, 6, 3000)),
            AckStatus::RejectedLimit
        );
        let ok = Message::ConfigureLimits {
            max_torque_uNm: 100_000,
            watchdog_ms: 20,
        };
        assert_eq!(status_of(send(&mut b, ok, 7, 10000)), AckStatus::Ok);
        let e = send(
            &mut b,
            Message::SetTorque {
                torque_uNm: 100_001,
            },
            8,
            10_000,
        );
        assert_eq!(status_of(e), AckStatus::RejectedLimit);
        let e = send(
            &mut b,
            Message::SetTorque {
                torque_uNm: 100_000,
            },
            9,
            10_000,
        );
        assert_eq!(status_of(e), AckStatus::Ok);
        // Watchdog 20 ms after the last accepted command, not before.
        assert_eq!(b.tick(30_000), None);
        assert_eq!(
            b.tick(30_001),
            Some(Message::Status {
                enabled: false,
                fault: Fault::Watchdog,
                supply_mV: 0
            })
        );
        assert_eq!(b.torque_uNm(), 0);
        assert_eq!(b.tick(40000), None, "reported once");
        // Only Enable turns it back on; a restarted host may start at any seq.
        let e = send(&mut b, Message::SetTorque { torque_uNm: 1 }, 1, 41000);
        assert_eq!(status_of(e), AckStatus::RejectedDisabled);
        assert_eq!(
            status_of(send(&mut b, Message::Enable, 2, 41000)),
            AckStatus::Ok
        );
        assert_eq!(b.fault(), Fault::None);
    }

    #[test]
    fn watchdog_on_a_wrapping_clock_and_hardware_faults() {
        let mut b = Board::new(1_000_000);
        let t0 = u32::MAX - 10_000;
        send(&mut b, Message::Enable, 1, t0);
        send(&mut b, Message::SetTorque { torque_uNm: 5 }, 2, t0);
        assert_eq!(b.tick(t0.wrapping_add(50_000)), None);
        assert!(b.tick(t0.wrapping_add(50_001)).is_some());
        // Overcurrent: off at once; Enable refused while it lasts.
        send(&mut b, Message::Enable, 3, 0);
        send(&mut b, Message::SetTorque { torque_uNm: 5 }, 4, 0);
        assert!(b.set_hardware_fault(Some(Fault::Overcurrent)).is_some());
        assert_eq!((b.enabled(), b.torque_uNm()), (false, 0));
        assert_eq!(b.set_hardware_fault(Some(Fault::Overcurrent)), None);
        assert_eq!(
            status_of(send(&mut b, Message::Enable, 1, 1000)),
            AckStatus::RejectedLimit
        );
        assert_eq!(b.set_hardware_fault(None), None);
        assert_eq!(b.fault(), Fault::Overcurrent, "latched until Enable");
        assert_eq!(
            status_of(send(&mut b, Message::Enable, 2, 2000)),
            AckStatus::Ok
        );
        assert_eq!(b.fault(), Fault::None);
    }

    #[test]
    fn status_on_change_and_every_100_ms() {
        let mut b = Board::new(1_000_000);
        assert!(b.status_due(0).is_some(), "the first");
        assert_eq!(b.status_due(99000), None);
        assert!(b.status_due(100000).is_some(), "periodic");
        send(&mut b, Message::Enable, 1, 120000);
        let st = b.status_due(120000).unwrap();
        assert!(
            matches!(st, Message::Status { enabled: true, .. }),
            "on change"
        );
        assert_eq!(b.status_due(121000), None);
        // The watchdog's own Status counts as the report of that change.
        assert!(matches!(
            b.tick(171000),
            Some(Message::Status {
                enabled: false,
                fault: Fault::Watchdog,
                ..
            })
        ));
        assert_eq!(b.status_due(172000), None);
        assert!(b.status_due(271000).is_some());
    }

    #[test]
    fn torque_pulses_are_timed_by_the_board() {
        let mut b = Board::new(200_000);
        send(&mut b, Message::Enable, 1, 0);
        let pulse = |p: i32, w: u16, h: i32| Message::SetTorquePulse {
            pulse_uNm: p,
            width_us: w,
            hold_uNm: h,
        };
        let e = send(&mut b, pulse(90_000, 1000, 50_000), 2, 10_000);
        assert_eq!(status_of(e), AckStatus::Ok);
        assert_eq!(e.unwrap().applied, Some((2, 90_000)));
        assert_eq!((b.torque_uNm(), b.pulse_end_us()), (90_000, Some(11_000)));
        b.tick(10_999);
        assert_eq!(b.torque_uNm(), 90_000);
        b.tick(11_000);
        assert_eq!((b.torque_uNm(), b.pulse_end_us()), (50_000, None));
        // Width 0: the hold at once. A hold above the limit: refused, zero.
        send(&mut b, pulse(90_000, 0, 40_000), 3, 12_000);
        assert_eq!(b.torque_uNm(), 40_000);
        let e = send(&mut b, pulse(90_000, 1000, 200_001), 4, 13_000);
        assert_eq!(status_of(e), AckStatus::RejectedLimit);
        assert_eq!((b.torque_uNm(), b.pulse_end_us()), (0, None));
        // A new command, or Disable, ends a running pulse.
        send(&mut b, pulse(-90_000, 1000, -50_000), 5, 14_000);
        send(&mut b, Message::SetTorque { torque_uNm: 7 }, 6, 14_500);
        assert_eq!((b.torque_uNm(), b.pulse_end_us()), (7, None));
        send(&mut b, pulse(-90_000, 1000, -50_000), 7, 15_000);
        send(&mut b, Message::Disable, 8, 15_100);
        b.tick(16_000);
        assert_eq!((b.torque_uNm(), b.pulse_end_us()), (0, None));
    }

    /// The issue-14 lock-out: a host killed mid-run left the board's last
    /// sequence number at its own (here a `SetTorque` that arrived after the
    /// watchdog had disabled the board); every later host starting at seq 1
    /// got `ConfigureLimits: BadMessage`, for ever.
    #[test]
    fn a_new_host_is_heard_after_a_killed_one() {
        let mut b = Board::new(1_000_000);
        let limits = Message::ConfigureLimits {
            max_torque_uNm: 500_000,
            watchdog_ms: 50,
        };
        assert_eq!(status_of(send(&mut b, limits, 1, 0)), AckStatus::Ok);
        assert_eq!(
            status_of(send(&mut b, Message::Enable, 2, 0)),
            AckStatus::Ok
        );
        for seq in 3..1000u16 {
            send(&mut b, Message::SetTorque { torque_uNm: 10 }, seq, 1000);
        }
        // Killed: silence, the watchdog disables; one late frame still arrives.
        assert!(b.tick(60_000).is_some());
        let e = send(&mut b, Message::SetTorque { torque_uNm: 10 }, 1000, 61_000);
        assert_eq!(status_of(e), AckStatus::RejectedDisabled);
        // The next host starts again at 1, and again (a second run).
        for _run in 0..2 {
            assert_eq!(status_of(send(&mut b, limits, 1, 70_000)), AckStatus::Ok);
            assert_eq!(
                status_of(send(&mut b, Message::Enable, 2, 70_000)),
                AckStatus::Ok
            );
            let e = send(&mut b, Message::SetTorque { torque_uNm: 7 }, 3, 70_000);
            assert_eq!(e.unwrap().applied, Some((3, 7)));
            // ...and it ends with Disable (or is killed before it).
            send(&mut b, Message::Disable, 4, 70_000);
        }
        // A host killed without Disable while another starts: the newcomer's
        // frames are stale to the enabled board (not answered, the watchdog
        // is not fed), the watchdog ends the old session, a retry is heard.
        send(&mut b, Message::Enable, 10, 100_000);
        send(&mut b, Message::SetTorque { torque_uNm: 7 }, 11, 100_000);
        assert_eq!(send(&mut b, limits, 1, 120_000), None);
        assert!(b.tick(150_001).is_some(), "watchdog");
        assert_eq!(status_of(send(&mut b, limits, 2, 150_100)), AckStatus::Ok);
        // Within a session the order holds: a duplicate is dropped unanswered.
        send(&mut b, Message::Enable, 3, 150_200);
        let e = send(&mut b, Message::SetTorque { torque_uNm: 5 }, 4, 150_300);
        assert_eq!(status_of(e), AckStatus::Ok);
        assert_eq!(
            send(&mut b, Message::SetTorque { torque_uNm: 9 }, 4, 150_400),
            None
        );
        assert_eq!(b.torque_uNm(), 5);
    }

    /// Garbage and a truncated frame (a host killed mid-write) cost at most
    /// the frame they merge with; a frame after a delimiter is heard.
    #[test]
    fn the_board_resynchronises_after_garbage() {
        let mut b = Board::new(1_000_000);
        let mut x: u32 = 12345;
        for _ in 0..5000 {
            x = x.wrapping_mul(1_103_515_245).wrapping_add(12345);
            b.on_byte((x >> 16) as u8, 0);
        }
        let mut wire = [0u8; MAX_FRAME_LEN];
        let n = encode(&Message::Enable, 9, &mut wire).unwrap();
        for &byte in &wire[..n / 2] {
            assert!(b.on_byte(byte, 0).is_none());
        }
        // The next host writes a 0x00 first (as BoardLink does), then frames.
        b.on_byte(0, 0);
        let limits = Message::ConfigureLimits {
            max_torque_uNm: 100,
            watchdog_ms: 50,
        };
        assert_eq!(status_of(send(&mut b, limits, 1, 0)), AckStatus::Ok);
        assert_eq!(
            status_of(send(&mut b, Message::Enable, 2, 0)),
            AckStatus::Ok
        );
    }

    #[test]
    fn corrupt_frames_do_nothing() {
        let mut b = Board::new(1_000_000);
        send(&mut b, Message::Enable, 1, 0);
        let mut wire = [0u8; MAX_FRAME_LEN];
        let n = encode(&Message::SetTorque { torque_uNm: 7 }, 2, &mut wire).unwrap();
        for i in 0..n - 1 {
            for bit in 0..8 {
                let mut bad = wire;
                bad[i] ^= 1 << bit;
                let mut c = b.clone();
                let events = bad[..n].iter().filter_map(|&x| c.on_byte(x, 1000));
                for e in events {
                    assert_eq!(e.applied, None, "byte {i} bit {bit}");
                }
                assert_eq!(c.torque_uNm(), 0);
            }
        }
    }
}
