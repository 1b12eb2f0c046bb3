//! BoardLink, VirtualRig and RigLoop end to end over a pty pair and UDP.
//! No tight timing: every wait is a generous deadline on a condition.

use hfm_core::control::OpenLoop;
use hfm_protocol::{encode, AckStatus, Decoder, Fault, Message, MAX_FRAME_LEN};
use hfm_rig::{BoardLink, Corruption, MocapSource, RigConfig, RigError, RigLoop, LOG_HEADER};
use serialport::{SerialPort, TTYPort};
use std::io::{Read, Write};
use std::time::{Duration, Instant};

mod support;
use support::{assert_safe_stop, rig_with, tolerant, wait_for};

#[test]
fn board_link_sequences_acks_and_counts_corruption() {
    let (mut board_end, mut host_end) = TTYPort::pair().unwrap();
    board_end.set_timeout(Duration::from_millis(1)).unwrap();
    host_end.set_timeout(Duration::from_millis(1)).unwrap();
    let mut link = BoardLink::new(host_end);
    let s1 = link.enable().unwrap();
    let s2 = link.set_torque(0.25).unwrap();
    let s3 = link
        .configure_limits(0.5, Duration::from_millis(40))
        .unwrap();
    let s4 = link.heartbeat().unwrap();
    let s5 = link.disable().unwrap();
    assert!(s1 < s2 && s2 < s3 && s3 < s4 && s4 < s5);

    let mut dec: Decoder = Decoder::new();
    let mut got = Vec::new();
    let mut buf = [0u8; 256];
    let t0 = Instant::now();
    while got.len() < 5 && t0.elapsed() < Duration::from_secs(5) {
        if let Ok(n) = board_end.read(&mut buf) {
            got.extend(dec.feed(&buf[..n]).map(|f| (f.seq, f.message)));
        }
    }
    assert_eq!(
        got,
        [
            (s1, Message::Enable),
            (
                s2,
                Message::SetTorque {
                    torque_uNm: 250_000
                }
            ),
            (
                s3,
                Message::ConfigureLimits {
                    max_torque_uNm: 500_000,
                    watchdog_ms: 40
                }
            ),
            (s4, Message::Heartbeat),
            (s5, Message::Disable),
        ]
    );

    // A corrupted frame, then a good ack.
    let mut wire = [0u8; MAX_FRAME_LEN];
    let n = encode(
        &Message::Ack {
            acked_seq: s2,
            status: AckStatus::Ok,
        },
        1,
        &mut wire,
    )
    .unwrap();
    let mut bad = wire[..n].to_vec();
    bad[3] ^= 0x40;
    board_end.write_all(&bad).unwrap();
    let n = encode(
        &Message::Ack {
            acked_seq: s2,
            status: AckStatus::RejectedLimit,
        },
        2,
        &mut wire,
    )
    .unwrap();
    board_end.write_all(&wire[..n]).unwrap();
    let status = link.wait_ack(s2, Duration::from_secs(5)).unwrap();
    assert_eq!(status, Some(AckStatus::RejectedLimit));
    assert_eq!(link.corrupt_frames(), 1);
    assert_eq!(link.stats().acks, 1);
    // Nothing more: a timeout, not an error.
    assert_eq!(link.wait_ack(99, Duration::from_millis(10)).unwrap(), None);
}

#[test]
fn virtual_rig_moves_acks_and_streams_mocap() {
    let (mut rig, mut mocap) = rig_with(|_| {});
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    // A long watchdog: this test is about motion, not timing.
    let st = link
        .request(
            &Message::ConfigureLimits {
                max_torque_uNm: 1_000_000,
                watchdog_ms: 2000,
            },
            Duration::from_secs(2),
        )
        .unwrap();
    assert_eq!(st, Some(AckStatus::Ok));
    assert_eq!(
        link.request(&Message::Enable, Duration::from_secs(2))
            .unwrap(),
        Some(AckStatus::Ok)
    );
    let (mut rmin, mut rmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut frames = 0;
    let t0 = Instant::now();
    // At least 0.3 s at ~250 Hz; longer only if a loaded machine starved us.
    while t0.elapsed() < Duration::from_millis(300)
        || (t0.elapsed() < Duration::from_secs(10)
            && (frames <= 10 || rmax - rmin <= 1e-4 || link.stats().acks <= 10))
    {
        link.set_torque(0.2).unwrap();
        link.poll(Duration::from_millis(4)).unwrap();
        while let Some(f) = mocap.next_frame(Duration::ZERO).unwrap() {
            let tf = f.frame_transform().unwrap();
            let [x, y] = tf.to_model(f.tcp().unwrap());
            let r = x.hypot(y);
            rmin = rmin.min(r);
            rmax = rmax.max(r);
            frames += 1;
        }
    }
    assert!(frames > 10, "only {frames} mocap frames");
    assert!(rmax - rmin > 1e-4, "radius did not change: {rmin}..{rmax}");
    assert!(link.stats().acks > 10, "acks: {:?}", link.stats());
    assert_eq!(link.stats().nacks, 0);
    let s = rig.state();
    assert!(s.enabled && (s.torque - 0.2).abs() < 1e-9, "{s:?}");
    assert!(s.error.is_none());
    let s = rig.stop();
    assert!(s.error.is_none(), "{s:?}");
}

#[test]
fn virtual_rig_watchdog_zeroes_torque() {
    let (mut rig, _mocap) = rig_with(|_| {});
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    assert_eq!(
        link.request(&Message::Enable, Duration::from_secs(2))
            .unwrap(),
        Some(AckStatus::Ok)
    );
    link.set_torque(0.3).unwrap();
    // Then silence: the 50 ms watchdog must fire.
    wait_for("watchdog", Duration::from_secs(10), || {
        let s = rig.state();
        !s.enabled && s.watchdog_trips >= 1
    });
    let s = rig.state();
    assert_eq!(s.torque, 0.0);
    assert_eq!(s.fault, Some(Fault::Watchdog));
    // The board reported it.
    wait_for("status frame", Duration::from_secs(5), || {
        link.poll(Duration::from_millis(5)).unwrap();
        link.status().is_some()
    });
    let st = link.status().unwrap();
    assert!(!st.enabled);
    assert_eq!(st.fault, Fault::Watchdog);
    // A torque command while disabled is refused.
    let seq = link.set_torque(0.1).unwrap();
    let mut ack = None;
    wait_for("ack", Duration::from_secs(5), || {
        ack = link.wait_ack(seq, Duration::from_millis(5)).unwrap();
        ack.is_some()
    });
    assert_eq!(ack, Some(AckStatus::RejectedDisabled));
    assert_eq!(rig.state().torque, 0.0);
}

fn run_open_loop(rate: f64) {
    let _timed = TIMED.lock().unwrap_or_else(|e| e.into_inner());
    let (mut rig, mut mocap) = rig_with(|_| {});
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    let mut log = Vec::new();
    let cfg = RigConfig {
        rate,
        ..tolerant(0.3)
    };
    let summary = RigLoop::new(cfg)
        .run(&mut link, &mut mocap, &mut OpenLoop { tau0: 0.2 }, &mut log)
        .unwrap();
    let text = String::from_utf8(log).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(LOG_HEADER));
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() >= 5, "{} rows", rows.len());
    // Every deadline on the grid k / rate is in the log: a row per tick
    // served, one per run of deadlines skipped (`skipped` = its length).
    let mut k = 0u64;
    let (mut skipped, mut skip_rows) = (0, 0);
    for row in &rows {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), 12, "{row}");
        let t: f64 = cells[0].parse().unwrap();
        assert!((t - k as f64 / rate).abs() < 1e-6, "{row}");
        let run: u64 = cells[11].parse().unwrap();
        if run > 0 {
            skipped += run;
            skip_rows += 1;
            k += run;
            assert!(cells[2].is_empty() && cells[10].is_empty(), "{row}");
        } else {
            k += 1;
            assert!(cells[2].parse::<f64>().is_ok(), "{row}");
        }
    }
    assert_eq!(k, (0.3 * rate).round() as u64 + 1);
    assert_eq!(skipped, summary.missed);
    assert_eq!(rows.len() as u64, summary.ticks + skip_rows);
    assert!(
        skip_rows <= summary.ticks,
        "runs of skips alternate with ticks"
    );
    assert!(summary.acked > 0);
    eprintln!(
        "{rate} Hz: ticks {} missed {} ({:.2} %) acked {} mean late {:.0} us p50 {} us p99 {} us max {} us",
        summary.ticks,
        summary.missed,
        100.0 * summary.missed_fraction(),
        summary.acked,
        summary.mean_late_us,
        summary.late_quantile_us(0.5),
        summary.late_quantile_us(0.99),
        summary.max_late_us
    );
    // The run ended with torque 0 + Disable.
    assert_safe_stop(&rig);
}

#[test]
fn rig_loop_open_loop_250hz() {
    run_open_loop(250.0);
}

#[test]
fn rig_loop_open_loop_1000hz() {
    run_open_loop(1000.0);
}

/// Real-time tests that measure time take turns (the others may overlap).
static TIMED: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn rig_loop_stops_on_mocap_timeout() {
    let _timed = TIMED.lock().unwrap_or_else(|e| e.into_inner());
    // The bound holds for a process the OS runs on time: an attempt whose
    // loop itself ran more than 1 ms late (a loaded machine) says nothing
    // and is repeated, up to five times.
    for attempt in 0..5 {
        let (mut rig, mut mocap) =
            rig_with(|c| c.stop_mocap_after = Some(Duration::from_millis(300)));
        let mut link = BoardLink::new(rig.take_host_port().unwrap());
        let mut log = Vec::new();
        // Only the mocap timeout (the default 20 ms) may end this run.
        let cfg = RigConfig {
            max_unacked_ticks: 5000,
            mocap_timeout: Duration::from_millis(20),
            ..tolerant(30.0)
        };
        let period = 1.0 / cfg.rate;
        let (summary, result) = RigLoop::new(cfg).run_report(
            &mut link,
            &mut mocap,
            &mut OpenLoop { tau0: 0.1 },
            &mut log,
        );
        let err = result.unwrap_err();
        assert!(matches!(err, RigError::MocapTimeout { .. }), "{err}");
        assert!(err.to_string().contains("mocap timeout"));
        assert_safe_stop(&rig);
        assert!(String::from_utf8(log).unwrap().lines().count() > 1);
        // Timed on the board's clock: from the last frame sent to the torque
        // at zero, at most the timeout plus one tick (the bound; the
        // loop watches the gap between ticks too), plus the virtual board's
        // own 1 ms read period.
        let s = rig.state();
        assert_eq!(
            s.watchdog_trips, 0,
            "the host, not the watchdog, must zero it"
        );
        let gap = s.zeroed_at.unwrap() - s.last_frame_sent_at.unwrap();
        eprintln!(
            "mocap stop -> zero torque: {:.2} ms (loop lateness max {} us)",
            gap * 1e3,
            summary.max_late_us
        );
        assert!(gap > 0.020, "zeroed before the timeout: {gap} s");
        if gap <= 0.020 + period + 1e-3 {
            return;
        }
        assert!(
            summary.max_late_us > 1000,
            "zero torque {:.2} ms after the last frame on a loop never late by 1 ms",
            gap * 1e3
        );
        eprintln!("attempt {attempt}: the machine was loaded; again");
    }
    panic!("five attempts on a loaded machine: the bound was never checked");
}

#[test]
fn rig_loop_stops_when_acks_stop() {
    let (mut rig, mut mocap) = rig_with(|c| c.stop_acks_after = Some(Duration::from_millis(300)));
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    let mut log = Vec::new();
    let cfg = RigConfig {
        max_unacked_ticks: 25,
        mocap_timeout: Duration::from_secs(10),
        ..tolerant(30.0)
    };
    let err = RigLoop::new(cfg)
        .run(&mut link, &mut mocap, &mut OpenLoop { tau0: 0.1 }, &mut log)
        .unwrap_err();
    assert!(matches!(err, RigError::AckTimeout { .. }), "{err}");
    assert!(err.to_string().contains("stopped acknowledging"));
    // The board still receives (only its acks are gone).
    assert_safe_stop(&rig);
}

/// A port that keeps a copy of every byte written to it.
struct Tap<P> {
    port: P,
    written: Vec<u8>,
}

impl<P: Read> Read for Tap<P> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.port.read(buf)
    }
}

impl<P: Write> Write for Tap<P> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.port.write(buf)?;
        self.written.extend_from_slice(&buf[..n]);
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.port.flush()
    }
}

fn assert_counted(errors: u64, c: Corruption, side: &str) {
    assert!(c.frames > 0, "{side}: nothing corrupted");
    assert!(
        errors + c.delimiters >= c.frames && errors <= c.frames + c.zeros,
        "{side}: {errors} decoder errors for {c:?}"
    );
}

#[test]
fn rig_loop_survives_serial_corruption() {
    // 5 % of the frames both ways have a flipped bit.
    let (mut rig, mut mocap) = rig_with(|c| c.corrupt_fraction = 0.05);
    let port = Tap {
        port: rig.take_host_port().unwrap(),
        written: Vec::new(),
    };
    let mut link = BoardLink::new(port);
    let mut log = Vec::new();
    let mut lo = OpenLoop { tau0: 0.2 };
    let summary = RigLoop::new(tolerant(0.6))
        .run(&mut link, &mut mocap, &mut lo, &mut log)
        .unwrap();
    assert!(summary.acked > 0);
    assert!(summary.acked < summary.ticks, "{summary:?}");
    // Let the board finish reading, then stop it.
    wait_for("Disable at the board", Duration::from_secs(5), || {
        rig.state().last_command == Some(Message::Disable)
    });
    let s = rig.stop();
    // Every corrupt frame counted, both ways.
    assert_counted(summary.corrupt_frames as u64, s.corrupted_out, "host");
    assert_counted(s.host_frame_errors as u64, s.corrupted_in, "board");
    // None acted on: every torque the board applied is one the host sent,
    // with its sequence number.
    let mut dec: Decoder = Decoder::new();
    let sent: std::collections::HashSet<(u16, i32)> = dec
        .feed(&link.port_mut().written)
        .filter_map(|f| match f.message {
            Message::SetTorque { torque_uNm } => Some((f.seq, torque_uNm)),
            _ => None,
        })
        .collect();
    let applied = rig.applied_commands();
    assert!(!applied.is_empty());
    for a in &applied {
        assert!(sent.contains(a), "applied {a:?}, never sent");
    }
    eprintln!(
        "corruption: host counted {} of {:?}; board counted {} of {:?}; {} torques applied, {} sent",
        summary.corrupt_frames,
        s.corrupted_out,
        s.host_frame_errors,
        s.corrupted_in,
        applied.len(),
        sent.len()
    );
}

#[test]
fn rig_loop_stops_at_radius_limit() {
    let (mut rig, mut mocap) = rig_with(|_| {});
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    let mut log = Vec::new();
    let cfg = RigConfig {
        radius_limits: (0.0, 0.01),
        ..tolerant(5.0)
    };
    let err = RigLoop::new(cfg)
        .run(&mut link, &mut mocap, &mut OpenLoop { tau0: 0.1 }, &mut log)
        .unwrap_err();
    assert!(matches!(err, RigError::RadiusLimit { .. }), "{err}");
    assert_safe_stop(&rig);
}

#[test]
fn rig_loop_over_the_pty_path() {
    // As `hfm rig run` does: open the virtual rig's pty by its path.
    let (mut rig, mut mocap) = rig_with(|_| {});
    rig.release_host_port();
    let path = rig.port_path().unwrap().to_string();
    let port = hfm_rig::open_serial(&path, 115_200).unwrap();
    let mut link = BoardLink::new(port);
    let mut log = Vec::new();
    let summary = RigLoop::new(tolerant(0.2))
        .run(&mut link, &mut mocap, &mut OpenLoop { tau0: 0.2 }, &mut log)
        .unwrap();
    assert!(summary.ticks > 0 && summary.acked > 0, "{summary:?}");
    assert_safe_stop(&rig);
}

#[test]
fn virtual_rig_noise_drops_and_latency() {
    // The chain at rest (no host): the TCP stays at (0, -0.18) m, so the
    // frames show the injected noise alone.
    let sigma = 1e-3;
    let (mut rig, mut mocap) = rig_with(|c| {
        c.mocap_noise = sigma;
        c.frame_drop = 0.5;
        c.mocap_latency = Duration::from_millis(30);
    });
    let t0 = Instant::now();
    let mut first_at = None;
    let mut pts = Vec::new();
    let mut numbers = Vec::new();
    while t0.elapsed() < Duration::from_millis(600) {
        if let Some(f) = mocap.next_frame(Duration::from_millis(5)).unwrap() {
            first_at.get_or_insert(t0.elapsed());
            let tf = f.frame_transform().unwrap();
            pts.push(tf.to_model(f.tcp().unwrap()));
            numbers.push(f.frame);
        }
    }
    let s = rig.stop();
    // Latency: nothing before 30 ms.
    assert!(
        first_at.unwrap() >= Duration::from_millis(30),
        "{first_at:?}"
    );
    // Drops: about half of the frames captured, and gaps in the numbering.
    let captured = s.mocap_frames + s.frames_dropped;
    let kept = s.mocap_frames as f64 / captured as f64;
    assert!((kept - 0.5).abs() < 0.1, "kept {kept} of {captured}");
    assert!(numbers.windows(2).any(|w| w[1] > w[0] + 1));
    // Noise: zero mean, standard deviation sigma per axis (n > 100).
    let n = pts.len() as f64;
    assert!(n > 100.0, "{n} frames");
    for (axis, truth) in [(0, 0.0), (1, -0.18)] {
        let mean = pts.iter().map(|p| p[axis]).sum::<f64>() / n;
        let sd = (pts.iter().map(|p| (p[axis] - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        // 5 standard errors of the mean and of the deviation.
        assert!(
            (mean - truth).abs() < 5.0 * sigma / n.sqrt(),
            "axis {axis}: mean {mean}"
        );
        assert!(
            (sd / sigma - 1.0).abs() < 5.0 / (2.0 * n).sqrt(),
            "axis {axis}: sd {sd}"
        );
    }
}

#[test]
fn rig_loop_clamps_the_torque_to_its_limit() {
    let (mut rig, mut mocap) = rig_with(|_| {});
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    let mut log = Vec::new();
    // The controller asks for 10 N m; the limit is 0.5 N m.
    let summary = RigLoop::new(tolerant(0.1))
        .run(
            &mut link,
            &mut mocap,
            &mut OpenLoop { tau0: 10.0 },
            &mut log,
        )
        .unwrap();
    assert_eq!(summary.last_tau, 0.5);
    wait_for("Disable at the board", Duration::from_secs(5), || {
        rig.state().last_command == Some(Message::Disable)
    });
    let applied = rig.applied_commands();
    assert!(applied.len() > 5);
    assert!(
        applied.iter().all(|&(_, t)| t == 500_000 || t == 0),
        "{applied:?}"
    );
}

/// The virtual rig among a peg: a constant torque from rest traces the same
/// path in space whenever the first command arrives, so every mocap TCP must
/// lie on the core's path among the peg (within 1 mm: the rig's ticks and
/// frames, no noise by default), and the peg must have changed it: some
/// frames lie far from the free chain's path.
#[test]
fn virtual_rig_among_a_peg_follows_the_cores_path_among_it() {
    use hfm_core::analysis::{trace, verify::nearest_on_path, TraceOptions};
    use hfm_core::contact::{ContactModel, Peg};
    let peg = Peg::new(0.06, -0.06, 0.01);
    let pegged = hfm_core::Chain::paper_rig()
        .with_obstacles(&[peg], ContactModel::default())
        .unwrap();
    let (mut rig, mut mocap) = rig_with(|c| c.chain = pegged.clone());
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    let limits = Message::ConfigureLimits {
        max_torque_uNm: 1_000_000,
        watchdog_ms: 2000,
    };
    assert_eq!(
        link.request(&limits, Duration::from_secs(2)).unwrap(),
        Some(AckStatus::Ok)
    );
    assert_eq!(
        link.request(&Message::Enable, Duration::from_secs(2))
            .unwrap(),
        Some(AckStatus::Ok)
    );
    let mut points = Vec::new();
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_millis(600) {
        link.set_torque(0.05).unwrap();
        link.poll(Duration::from_millis(4)).unwrap();
        while let Some(f) = mocap.next_frame(Duration::ZERO).unwrap() {
            points.push(f.frame_transform().unwrap().to_model(f.tcp().unwrap()));
        }
    }
    assert!(rig.stop().error.is_none());
    assert!(points.len() > 50, "only {} frames", points.len());
    let start = hfm_core::State::straight(3, 0.0);
    let opts = TraceOptions {
        duration: Some(2.0),
        max_spacing: 1e-4,
        ..TraceOptions::default()
    };
    let among = trace(&pegged, &start, 0.05, &opts).unwrap();
    let free = trace(&hfm_core::Chain::paper_rig(), &start, 0.05, &opts).unwrap();
    let (mut on, mut off_free) = (0.0f64, 0.0f64);
    for &p in &points {
        on = on.max(nearest_on_path(&among, p).0);
        off_free = off_free.max(nearest_on_path(&free, p).0);
    }
    assert!(on < 1e-3, "a frame {on} m off the path among the peg");
    assert!(off_free > 5e-3, "the peg changed nothing ({off_free} m)");
}
