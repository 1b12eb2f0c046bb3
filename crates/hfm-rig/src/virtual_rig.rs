//! A virtual motor board + mocap system: the default chain integrated in
//! real time behind a pty (the board's serial port) and a UDP mocap stream.
//!
//! The thread owns the pty master. Host bytes go to the firmware's state
//! machine ([`hfm_protocol::board::Board`], shared with `firmware/due`), which
//! answers each accepted frame with an `Ack` (`docs/protocol.md`: out-of-limit
//! torque is refused with status 2 and zeroes the output) and runs the
//! watchdog; the thread advances the [`Simulator`] to the elapsed wall time every ~1 ms under the held
//! torque, and sends a [`MocapFrame`] per millisecond (TCP and the three base
//! markers placed with a [`FrameTransform`]).
//!
//! Optional imperfections: Gaussian noise on the TCP (relative and absolute,
//! as `hfm_core::control::run_loop` draws it) and on the applied torque,
//! mocap latency, dropped mocap frames, corrupted serial bytes, and faults
//! (acks or mocap stopping at a given time).

use crate::mocap::{FrameTransform, MocapFrame, UdpMocapSender, BASE1, BASE2, BASE3, TCP};
use hfm_core::control::noise::{gauss, rng_for, Rng};
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::{Chain, Simulator, SolverOptions, State};
use hfm_protocol::board::Board;
use hfm_protocol::{encode, Fault, Message, DEFAULT_WATCHDOG_MS, MAX_FRAME_LEN};
use rand::RngExt;
use serialport::{SerialPort, TTYPort};
use std::collections::VecDeque;
use std::io::{ErrorKind, Read, Write};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Options of a [`VirtualRig`].
#[derive(Debug, Clone)]
pub struct VirtualRigConfig {
    /// Where to send mocap datagrams.
    pub mocap_target: SocketAddr,
    /// Mocap frame rate, Hz.
    pub mocap_rate: f64,
    /// Pose of the model frame in the mocap frame.
    pub transform: FrameTransform,
    /// The simulated chain (the plant).
    pub chain: Chain,
    /// Its state when the rig starts (at rest, say).
    pub start: State,
    /// Integrator of the plant.
    pub solver: SolverOptions,
    /// Boot torque ceiling, N m (the firmware's compiled ceiling).
    pub max_torque: f64,
    /// Boot watchdog period.
    pub watchdog: Duration,
    /// Fraction (0..1) of serial frames, both ways, with one bit flipped:
    /// host -> board frames before the board decodes them (in one of their
    /// first 8 bytes, the shortest frame's length), board -> host frames as
    /// it sends them (in any byte, the delimiter included).
    pub corrupt_fraction: f64,
    /// Relative Gaussian noise on the TCP (each model-frame coordinate times
    /// `1 + sigma N(0, 1)`), as `hfm control --measurement-noise`.
    pub measurement_noise: f64,
    /// Absolute Gaussian noise on the TCP, m per axis (`--mocap-noise`).
    pub mocap_noise: f64,
    /// Relative Gaussian noise on each applied torque command.
    pub torque_noise: f64,
    /// Age of a mocap frame when it is sent.
    pub mocap_latency: Duration,
    /// Fraction (0..1) of mocap frames dropped.
    pub frame_drop: f64,
    /// Stop acknowledging commands after this time.
    pub stop_acks_after: Option<Duration>,
    /// Stop sending mocap frames after this time.
    pub stop_mocap_after: Option<Duration>,
    /// Seed of the fault-injection generator.
    pub seed: u64,
}

impl VirtualRigConfig {
    /// Defaults: 1000 Hz mocap to `mocap_target`, the paper's chain, 1 N m
    /// ceiling, 50 ms watchdog, no faults, a rotated and offset mocap frame.
    pub fn new(mocap_target: SocketAddr) -> Self {
        Self {
            mocap_target,
            mocap_rate: 1000.0,
            transform: FrameTransform::new(0.3, [0.31, -0.12]),
            chain: Chain::paper_rig(),
            start: State::straight(3, 0.0),
            solver: SolverOptions::default(),
            max_torque: 1.0,
            watchdog: Duration::from_millis(DEFAULT_WATCHDOG_MS as u64),
            corrupt_fraction: 0.0,
            measurement_noise: 0.0,
            mocap_noise: 0.0,
            torque_noise: 0.0,
            mocap_latency: Duration::ZERO,
            frame_drop: 0.0,
            stop_acks_after: None,
            stop_mocap_after: None,
            seed: 1,
        }
    }
}

/// What the serial corruption did in one direction. Every frame with a
/// flipped bit is one in `frames`; a flipped delimiter (`delimiters`) merges
/// that frame with the next, and a byte flipped to `0x00` (`zeros`) splits one,
/// so a receiver that counts every corrupt frame counts between
/// `frames - delimiters` and `frames + zeros` decoder errors.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Corruption {
    /// Frames with at least one flipped bit.
    pub frames: u64,
    /// Of those, frames whose delimiter was hit.
    pub delimiters: u64,
    /// Non-zero bytes flipped to `0x00`.
    pub zeros: u64,
}

impl Corruption {
    /// Notes a frame's byte flipped from `before` to `after`.
    fn note(&mut self, before: u8, after: u8) {
        self.frames += 1;
        if before == 0 {
            self.delimiters += 1;
        } else if after == 0 {
            self.zeros += 1;
        }
    }
}

/// What the virtual board is doing (a snapshot).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RigState {
    /// Output stage enabled.
    pub enabled: bool,
    /// Torque applied to the simulator, N m.
    pub torque: f64,
    /// Latched fault (`None` = no fault).
    pub fault: Option<Fault>,
    /// Times the watchdog fired.
    pub watchdog_trips: u64,
    /// Valid host frames received.
    pub commands: u64,
    /// The last valid host command.
    pub last_command: Option<Message>,
    /// The torque of the last `SetTorque` received, µN m.
    pub last_set_torque_unm: Option<i32>,
    /// Acks sent.
    pub acks_sent: u64,
    /// Mocap frames sent.
    pub mocap_frames: u64,
    /// Corrupt host frames (decoder errors).
    pub host_frame_errors: u32,
    /// Corruption injected into host -> board bytes.
    pub corrupted_in: Corruption,
    /// Corruption injected into board -> host bytes.
    pub corrupted_out: Corruption,
    /// Failed pty reads (no host connected).
    pub read_errors: u64,
    /// Dropped pty writes (no host, or nobody reading).
    pub write_errors: u64,
    /// Simulated time, s.
    pub sim_t: f64,
    /// Model-frame TCP radius now, m.
    pub radius: f64,
    /// When the last mocap frame was sent, s since the rig started.
    pub last_frame_sent_at: Option<f64>,
    /// When the applied torque last fell from non-zero to zero (a command,
    /// `Disable` or the watchdog), s since the rig started.
    pub zeroed_at: Option<f64>,
    /// Mocap frames dropped on purpose.
    pub frames_dropped: u64,
    /// Why the thread stopped, if it failed.
    pub error: Option<String>,
}

/// A running virtual rig. Dropping it stops the thread.
#[derive(Debug)]
pub struct VirtualRig {
    state: Arc<Mutex<RigState>>,
    applied: Arc<Mutex<Vec<(u16, i32)>>>,
    shutdown: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    host_port: Option<TTYPort>,
    port_path: Option<String>,
}

impl VirtualRig {
    /// Creates the pty pair and starts the thread.
    pub fn spawn(config: VirtualRigConfig) -> Result<Self, crate::RigError> {
        let (mut master, mut host) = TTYPort::pair()?;
        master.set_timeout(Duration::from_millis(1))?;
        host.set_timeout(Duration::from_millis(1))?;
        let port_path = host.name();
        let sender = UdpMocapSender::new(config.mocap_target)?;
        let chain = config.chain.clone();
        let sim = Simulator::new(chain, &config.start, 0.0, &config.solver)?;
        let rng = rng_for(config.seed, 1);
        let ceiling = (config.max_torque * 1e6)
            .round()
            .clamp(0.0, u32::MAX as f64) as u32;
        let watchdog_ms = config.watchdog.as_millis().clamp(1, u16::MAX as u128) as u16;
        let board = Board::new(ceiling).with_watchdog(watchdog_ms);
        let state = Arc::new(Mutex::new(RigState::default()));
        let applied = Arc::new(Mutex::new(Vec::with_capacity(1 << 16)));
        let shutdown = Arc::new(AtomicBool::new(false));
        let worker = Worker {
            config,
            master,
            sender,
            sim,
            state: Arc::clone(&state),
            shutdown: Arc::clone(&shutdown),
            board,
            seq: 0,
            torque: 0.0,
            level_unm: 0,
            rng,
            in_pos: 0,
            in_flip: None,
            applied: Arc::clone(&applied),
            queue: VecDeque::with_capacity(1024),
            local: RigState::default(),
        };
        let thread = std::thread::Builder::new()
            .name("virtual-rig".into())
            .spawn(move || worker.run())?;
        Ok(Self {
            state,
            applied,
            shutdown,
            thread: Some(thread),
            host_port: Some(host),
            port_path,
        })
    }

    /// The host's end of the pty (once). While the rig keeps it, it stays
    /// open, non-exclusive, so a process can open [`Self::port_path`].
    pub fn take_host_port(&mut self) -> Option<TTYPort> {
        self.host_port.take()
    }

    /// Closes the rig's copy of the host end, so that another process can
    /// open [`Self::port_path`] (serial ports are opened with an exclusive
    /// lock). Until a host opens it, the rig reads nothing and drops its output.
    pub fn release_host_port(&mut self) {
        self.host_port = None;
    }

    /// Path of the host's end of the pty (e.g. `/dev/pts/7`).
    pub fn port_path(&self) -> Option<&str> {
        self.port_path.as_deref()
    }

    /// A snapshot of the board state.
    pub fn state(&self) -> RigState {
        self.state.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// Every `SetTorque` the board acted on, in order: (its seq, µN m).
    pub fn applied_commands(&self) -> Vec<(u16, i32)> {
        self.applied.lock().map(|a| a.clone()).unwrap_or_default()
    }

    /// Whether the thread has ended (error, or after [`Self::stop`]).
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(|t| t.is_finished())
    }

    /// Stops the thread and waits for it; returns the final state.
    pub fn stop(&mut self) -> RigState {
        self.shutdown.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        self.state()
    }
}

impl Drop for VirtualRig {
    fn drop(&mut self) {
        self.stop();
    }
}

struct Worker {
    config: VirtualRigConfig,
    master: TTYPort,
    sender: UdpMocapSender,
    sim: Simulator,
    state: Arc<Mutex<RigState>>,
    shutdown: Arc<AtomicBool>,
    /// The firmware's protocol state machine.
    board: Board,
    seq: u16,
    /// Torque applied to the plant (the board's, with the torque noise), N m.
    torque: f64,
    /// The board's output the torque follows, µN m.
    level_unm: i32,
    rng: Rng,
    /// Position in the host frame being received, and the byte to flip.
    in_pos: usize,
    in_flip: Option<usize>,
    /// Every torque applied: (seq of its `SetTorque`, µN m).
    applied: Arc<Mutex<Vec<(u16, i32)>>>,
    /// Frames captured, waiting out the latency: (send time, frame).
    queue: VecDeque<(Instant, MocapFrame)>,
    local: RigState,
}

impl Worker {
    fn run(mut self) {
        let start = Instant::now();
        let frame_period = 1.0 / self.config.mocap_rate;
        let mut next_frame: u64 = 0;
        let mut buf = [0u8; 256];
        let result: Result<(), String> = (|| {
            while !self.shutdown.load(Ordering::SeqCst) {
                // Host bytes (the read waits at most 1 ms).
                match self.master.read(&mut buf) {
                    Ok(n) => {
                        // The plant runs under the old torque up to now: a
                        // command acts from when it arrives, not from the
                        // previous iteration.
                        self.advance(start)?;
                        for i in 0..n {
                            let b = self.corrupt_incoming(buf[i]);
                            self.byte(b, start)?;
                        }
                    }
                    Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => {}
                    Err(e) if e.kind() == ErrorKind::Interrupted => {}
                    // Hang-up: no host has the pty open (EIO / POLLHUP).
                    Err(_) => {
                        self.local.read_errors += 1;
                        std::thread::sleep(Duration::from_millis(1));
                    }
                }
                let now = Instant::now();
                // Plant (a pulse ending on the way switches exactly at its end).
                let t = self.advance(start)?;
                // Watchdog, then the regular Status reports (as the firmware).
                let now_us = us_since(start);
                if let Some(status) = self.board.tick(now_us) {
                    self.local.watchdog_trips += 1;
                    self.send(&status)?;
                }
                self.follow_board(false, start);
                if let Some(status) = self.board.status_due(now_us) {
                    self.send(&status)?;
                }
                // Mocap: one frame for the current state, numbers skip when late.
                let due = (t / frame_period) as u64;
                let mocap_on = self
                    .config
                    .stop_mocap_after
                    .is_none_or(|d| now.duration_since(start) < d);
                if due >= next_frame && mocap_on {
                    self.capture(due, t, now);
                    next_frame = due + 1;
                }
                while self.queue.front().is_some_and(|(at, _)| *at <= now) {
                    let (_, frame) = self.queue.pop_front().expect("checked");
                    // A send error (nobody listening yet) is not fatal.
                    if self.sender.send(&frame).is_ok() {
                        self.local.mocap_frames += 1;
                        self.local.last_frame_sent_at =
                            Some(Instant::now().duration_since(start).as_secs_f64());
                    }
                }
                self.local.enabled = self.board.enabled();
                self.local.torque = self.torque;
                self.local.fault = Some(self.board.fault()).filter(|f| *f != Fault::None);
                self.local.sim_t = self.sim.t();
                self.local.host_frame_errors = self.board.decoder().counters().errors();
                if let Ok(mut s) = self.state.lock() {
                    *s = self.local.clone();
                }
            }
            Ok(())
        })();
        if let Err(e) = result {
            self.local.error = Some(e);
        }
        self.local.enabled = false;
        if let Ok(mut s) = self.state.lock() {
            *s = self.local.clone();
        }
    }

    /// Integrates the plant to the wall time under the applied torque; the
    /// time, s. A `SetTorquePulse` pulse that ended meanwhile switches to its
    /// hold torque exactly at its end, as a board timer would.
    fn advance(&mut self, start: Instant) -> Result<f64, String> {
        let elapsed = start.elapsed();
        let t = elapsed.as_secs_f64();
        let now_us = elapsed.as_micros() as u32;
        if let Some(end_us) = self.board.pulse_end_us() {
            let ago = now_us.wrapping_sub(end_us) as i32;
            if ago >= 0 {
                self.run_plant_to((t - f64::from(ago) * 1e-6).max(self.sim.t()))?;
                self.board.tick(end_us);
                self.follow_board(false, start);
            }
        }
        self.run_plant_to(t)?;
        Ok(t)
    }

    /// The plant to time `t` (s) under the applied torque.
    fn run_plant_to(&mut self, t: f64) -> Result<(), String> {
        self.sim
            .set_torque(self.torque)
            .map_err(|e| e.to_string())?;
        self.sim.advance_to(t).map_err(|e| e.to_string())
    }

    /// Fault injection on a byte from the host (see `corrupt_fraction`).
    fn corrupt_incoming(&mut self, b: u8) -> u8 {
        if self.in_pos == 0 {
            let p = self.config.corrupt_fraction;
            self.in_flip = (p > 0.0 && self.rng.random_range(0.0..1.0) < p)
                .then(|| self.rng.random_range(0..8usize));
        }
        let mut out = b;
        if self.in_flip == Some(self.in_pos) {
            out ^= 1 << self.rng.random_range(0..8u32);
            self.local.corrupted_in.note(b, out);
        }
        // Frame boundaries as the host sent them.
        self.in_pos = if b == 0 { 0 } else { self.in_pos + 1 };
        out
    }

    /// Captures the plant's TCP as mocap frame `number` (with noise) and
    /// queues it for sending after the latency (or drops it).
    fn capture(&mut self, number: u64, t: f64, now: Instant) {
        let n = self.sim.chain().links();
        let p = tcp(self.sim.chain(), &self.sim.y()[..n]);
        self.local.radius = p[0].hypot(p[1]);
        if self.config.frame_drop > 0.0 && self.rng.random_range(0.0..1.0) < self.config.frame_drop
        {
            self.local.frames_dropped += 1;
            return;
        }
        let (rel, abs) = (self.config.measurement_noise, self.config.mocap_noise);
        let mut seen = p;
        if rel > 0.0 || abs > 0.0 {
            for c in seen.iter_mut() {
                *c = *c * (1.0 + rel * gauss(&mut self.rng)) + abs * gauss(&mut self.rng);
            }
        }
        let tf = &self.config.transform;
        let m = |q: [f64; 2]| {
            let v = tf.to_mocap(q);
            Some([v[0], v[1], 0.0])
        };
        let mut markers = [None; 4];
        markers[TCP] = m(seen);
        markers[BASE1] = m([0.0, 0.0]);
        markers[BASE2] = m([0.1, 0.0]);
        markers[BASE3] = m([0.0, 0.1]);
        let frame = MocapFrame {
            frame: number,
            t,
            markers,
        };
        self.queue
            .push_back((now + self.config.mocap_latency, frame));
    }

    /// Follows the board's output: a new accepted command (`fresh`) or a
    /// new output level (a pulse's end) gets its own torque noise; zero is
    /// exact. Notes when the torque falls to zero.
    fn follow_board(&mut self, fresh: bool, start: Instant) {
        let level = self.board.torque_uNm();
        let changed = level != self.level_unm;
        self.level_unm = level;
        let target = level as f64 * 1e-6;
        let torque = if target == 0.0 {
            0.0
        } else if fresh || changed {
            target * (1.0 + self.config.torque_noise * gauss(&mut self.rng))
        } else {
            self.torque
        };
        if torque == 0.0 && self.torque != 0.0 {
            self.local.zeroed_at = Some(start.elapsed().as_secs_f64());
        }
        self.torque = torque;
    }

    fn byte(&mut self, b: u8, start: Instant) -> Result<(), String> {
        let Some(event) = self.board.on_byte(b, us_since(start)) else {
            return Ok(());
        };
        if let Some(frame) = event.command {
            self.local.commands += 1;
            self.local.last_command = Some(frame.message);
            if let Message::SetTorque { torque_uNm } = frame.message {
                self.local.last_set_torque_unm = Some(torque_uNm);
            }
        }
        if let Some(a) = event.applied {
            if let Ok(mut log) = self.applied.lock() {
                log.push(a);
            }
        }
        self.follow_board(event.applied.is_some(), start);
        let acking = self
            .config
            .stop_acks_after
            .is_none_or(|d| start.elapsed() < d);
        if !acking {
            return Ok(());
        }
        self.local.acks_sent += 1;
        self.send(&event.reply)?;
        if event.applied.is_some() {
            // The motor shaft is joint 1: an ideal encoder.
            let n = self.sim.chain().links();
            let (theta, omega) = (self.sim.y()[0], self.sim.y()[n]);
            self.send(&Message::Telemetry {
                angle_urad: (theta * 1e6)
                    .round()
                    .clamp(i32::MIN as f64, i32::MAX as f64) as i32,
                rate_mrad_s: (omega * 1e3)
                    .round()
                    .clamp(i32::MIN as f64, i32::MAX as f64) as i32,
                current_mA: 0,
            })?;
        }
        Ok(())
    }

    fn send(&mut self, message: &Message) -> Result<(), String> {
        self.seq = self.seq.wrapping_add(1);
        let mut wire = [0u8; MAX_FRAME_LEN];
        let n = encode(message, self.seq, &mut wire).map_err(|e| e.to_string())?;
        let p = self.config.corrupt_fraction;
        if p > 0.0 && self.rng.random_range(0.0..1.0) < p {
            let b = &mut wire[self.rng.random_range(0..n)];
            let before = *b;
            *b ^= 1 << self.rng.random_range(0..8u32);
            self.local.corrupted_out.note(before, *b);
        }
        match self.master.write_all(&wire[..n]) {
            Ok(()) => Ok(()),
            // Nobody reads the pty (buffer full, or no host): drop, like a UART.
            Err(_) => {
                self.local.write_errors += 1;
                Ok(())
            }
        }
    }
}

/// Microseconds since `start` on the board's wrapping `u32` clock.
fn us_since(start: Instant) -> u32 {
    start.elapsed().as_micros() as u32
}
