//! Issue 14, the rig: bounded log growth under missed deadlines, a stop
//! request acted on within a tick, bounded rates, and a virtual board that
//! takes a new host after a killed one or garbage on the line.

use hfm_core::control::{Controller, Measurement, OpenLoop};
use hfm_protocol::{encode, Message, MAX_FRAME_LEN};
use hfm_rig::{
    max_rate_for_baud, BoardLink, RigConfig, RigError, RigLoop, UdpMocap, VirtualRig, MAX_RATE,
};
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

mod support;

fn rig() -> (VirtualRig, UdpMocap) {
    support::rig_with(|_| {})
}

/// Loop options that tolerate a loaded machine, and acks missing for long.
fn tolerant(duration: f64) -> RigConfig {
    RigConfig {
        max_unacked_ticks: 1000,
        ..support::tolerant(duration)
    }
}

/// The open loop, stalling `stall` in every update: a tick takes longer
/// than many periods, as a loaded machine (or `--rate 1e9`) makes it.
struct Stalling {
    stall: Duration,
    updates: u64,
}

impl Controller for Stalling {
    fn reset(&mut self) {}
    fn update(&mut self, _m: &Measurement) -> (f64, Option<f64>, Option<f64>) {
        self.updates += 1;
        std::thread::sleep(self.stall);
        (0.01, None, None)
    }
}

/// Issue 14: at `--rate 1e9` the loop wrote a "skipped" row per missed
/// deadline (1 GB in 8 s) and the writing itself made the next tick later.
/// Now a run of missed deadlines is one row: at most two rows per tick
/// served, whatever the rate and the load.
#[test]
fn missed_deadlines_are_one_row_per_run() {
    let (mut rig, mut mocap) = rig();
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    let mut log = Vec::new();
    let rate = MAX_RATE;
    let mut ctl = Stalling {
        stall: Duration::from_millis(5),
        updates: 0,
    };
    let summary = RigLoop::new(RigConfig {
        rate,
        ..tolerant(0.3)
    })
    .run(&mut link, &mut mocap, &mut ctl, &mut log)
    .unwrap();
    let text = String::from_utf8(log).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    // Each tick stalls 5 ms = 10 periods: most deadlines are missed.
    let deadlines = (0.3 * rate).round() as u64 + 1;
    assert!(summary.missed > deadlines / 2, "{summary:?}");
    assert_eq!(summary.ticks, ctl.updates);
    assert!(
        rows.len() as u64 <= 2 * summary.ticks + 1,
        "{} rows",
        rows.len()
    );
    // ...and every deadline is still accounted for, on the grid.
    let mut k = 0u64;
    for row in &rows {
        let cells: Vec<&str> = row.split(',').collect();
        let t: f64 = cells[0].parse().unwrap();
        assert!((t - k as f64 / rate).abs() < 1e-6, "{row} at deadline {k}");
        k += cells[11].parse::<u64>().unwrap().max(1);
    }
    assert_eq!(k, deadlines);
    assert!(text.len() < 200 * rows.len() + 100);
}

/// Issue 14: SIGTERM took 17.4 s to act on while the loop wrote skipped
/// rows. A stop request is acted on within one tick, wherever the loop is:
/// sleeping to a deadline, or in a tick far behind its grid.
#[test]
fn a_stop_request_is_acted_on_within_a_tick() {
    for (rate, stall) in [
        (250.0, Duration::ZERO),
        (MAX_RATE, Duration::from_millis(3)),
    ] {
        let (mut rig, mut mocap) = rig();
        let mut link = BoardLink::new(rig.take_host_port().unwrap());
        let stop = Arc::new(AtomicBool::new(false));
        let cfg = RigConfig {
            rate,
            stop: Some(Arc::clone(&stop)),
            ..tolerant(60.0)
        };
        let period = Duration::from_secs_f64(1.0 / rate);
        let (tx, rx) = std::sync::mpsc::channel();
        let setter = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(500));
            let at = Instant::now();
            stop.store(true, Ordering::SeqCst);
            tx.send(at).unwrap();
        });
        let mut ctl = Stalling { stall, updates: 0 };
        let mut log = Vec::new();
        let (_, result) = RigLoop::new(cfg).run_report(&mut link, &mut mocap, &mut ctl, &mut log);
        let returned = Instant::now();
        setter.join().unwrap();
        let set_at = rx.recv().unwrap();
        assert!(matches!(result, Err(RigError::Interrupted)), "{result:?}");
        // One tick (its period, or its own work: the stall and up to half a
        // period for the ack) plus the final SetTorque 0 + acked Disable
        // (on the virtual board, within its 1 ms read period) and slack for
        // a loaded machine's scheduling.
        let took = returned - set_at;
        let bound = period.max(stall + period / 2) + Duration::from_millis(60);
        eprintln!(
            "{rate} Hz: stop -> returned in {:.2} ms (bound {bound:?})",
            took.as_secs_f64() * 1e3
        );
        assert!(took <= bound, "{rate} Hz: {took:?} > {bound:?}");
        assert!(text_complete(&log));
        std::thread::sleep(Duration::from_millis(20));
        let s = rig.stop();
        assert_eq!(s.last_command, Some(Message::Disable), "{s:?}");
        assert_eq!(s.torque, 0.0);
    }
}

fn text_complete(log: &[u8]) -> bool {
    let text = std::str::from_utf8(log).unwrap();
    text.ends_with('\n') && text.lines().all(|l| l.split(',').count() == 12)
}

#[test]
fn rates_beyond_the_bound_are_refused() {
    let (mut rig, mut mocap) = rig();
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    for rate in [1e9, MAX_RATE * 1.001, f64::INFINITY, 0.0] {
        let err = RigLoop::new(RigConfig {
            rate,
            ..tolerant(0.3)
        })
        .run(
            &mut link,
            &mut mocap,
            &mut OpenLoop { tau0: 0.0 },
            &mut Vec::new(),
        )
        .unwrap_err();
        assert!(matches!(err, RigError::Config(_)), "{rate}: {err}");
    }
    // What 115200 baud 8N1 carries: 11520 bytes/s, of which the board's
    // Status reports take 12 bytes at 10 Hz and each tick 11 (Ack) + 18
    // (Telemetry): (11520 - 120) / 29 = 393.1 Hz.
    assert!((max_rate_for_baud(115_200) - 393.103).abs() < 1e-3);
    assert_eq!(max_rate_for_baud(0), 0.0);
    assert_eq!(max_rate_for_baud(u32::MAX), MAX_RATE);
}

/// Issue 14: after a host was killed mid-run, every later run on the same
/// virtual board failed with `board refused ConfigureLimits: BadMessage`.
/// A host killed mid-run (the board enabled, one frame cut short, no
/// Disable), then garbage on the line: the next run works, and the next.
#[test]
fn a_run_after_a_killed_host_and_garbage_succeeds() {
    let (mut rig, mut mocap) = rig();
    rig.release_host_port();
    let path = rig.port_path().unwrap().to_string();
    {
        let mut link = BoardLink::new(hfm_rig::open_serial(&path, 115_200).unwrap());
        assert!(link
            .request(
                &Message::ConfigureLimits {
                    max_torque_uNm: 500_000,
                    watchdog_ms: 50
                },
                Duration::from_millis(500)
            )
            .unwrap()
            .is_some());
        link.request(&Message::Enable, Duration::from_millis(500))
            .unwrap();
        for _ in 0..300 {
            link.set_torque(0.01).unwrap();
            std::thread::sleep(Duration::from_micros(500));
        }
        // Killed while the watchdog disables the board: late frames, then
        // half a frame.
        std::thread::sleep(Duration::from_millis(80));
        link.set_torque(0.01).unwrap();
        let mut wire = [0u8; MAX_FRAME_LEN];
        let n = encode(&Message::SetTorque { torque_uNm: 10_000 }, 777, &mut wire).unwrap();
        link.port_mut().write_all(&wire[..n / 2]).unwrap();
        // Garbage with no delimiter at its end.
        link.port_mut().write_all(&[0x55; 40]).unwrap();
        link.port_mut().flush().unwrap();
        std::thread::sleep(Duration::from_millis(20));
    }
    for run in 0..2 {
        let mut link = BoardLink::new(hfm_rig::open_serial(&path, 115_200).unwrap());
        let summary = RigLoop::new(tolerant(0.2))
            .run(
                &mut link,
                &mut mocap,
                &mut OpenLoop { tau0: 0.05 },
                &mut Vec::new(),
            )
            .unwrap_or_else(|e| panic!("run {run} after the killed host: {e}"));
        assert!(summary.ticks > 0 && summary.acked > 0, "{summary:?}");
    }
}
