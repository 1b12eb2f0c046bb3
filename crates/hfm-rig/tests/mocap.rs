//! UDP loopback, timeouts and replay of the committed sample recording.

use hfm_rig::{
    DatagramError, FrameTransform, MocapError, MocapFrame, MocapSource, ReplayMocap, UdpMocap,
    UdpMocapSender, BASE1, TCP,
};
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn frame(n: u64) -> MocapFrame {
    let x = n as f64 * 1e-3;
    MocapFrame {
        frame: n,
        t: n as f64 / 1000.0,
        markers: [
            Some([x, -0.2, 0.0]),
            Some([0.0, 0.0, 0.0]),
            (!n.is_multiple_of(7)).then_some([0.1, 0.0, 0.0]),
            None,
        ],
    }
}

#[test]
fn udp_loopback_in_order_with_stale_dropped() {
    let mut rx = UdpMocap::bind("127.0.0.1:0").unwrap();
    let addr = rx.local_addr().unwrap();
    let sender = std::thread::spawn(move || {
        let tx = UdpMocapSender::new(addr).unwrap();
        for n in 1..=200 {
            tx.send(&frame(n)).unwrap();
        }
        tx.send(&frame(100)).unwrap(); // stale: dropped
        tx.send(&frame(200)).unwrap(); // duplicate: dropped
        tx.send(&frame(201)).unwrap();
    });
    let mut got = Vec::new();
    while let Some(f) = rx.next_frame(Duration::from_secs(2)).unwrap() {
        got.push(f);
        if f.frame == 201 {
            break;
        }
    }
    sender.join().unwrap();
    assert!(got.windows(2).all(|w| w[0].frame < w[1].frame));
    assert_eq!(got.last().map(|f| f.frame), Some(201));
    let stats = rx.stats();
    assert_eq!(stats.received, got.len() as u64);
    assert_eq!(stats.received + stats.skipped, 201, "{stats:?}");
    assert_eq!(stats.stale, 2, "{stats:?}");
    assert_eq!(stats.malformed, 0);
    for f in &got {
        assert_eq!(*f, frame(f.frame));
    }
    // Loopback at this volume loses nothing in practice.
    assert_eq!(got.len(), 201, "{stats:?}");
}

#[test]
fn udp_malformed_is_an_error_and_source_stays_usable() {
    let mut rx = UdpMocap::bind("127.0.0.1:0").unwrap();
    let tx = UdpMocapSender::new(rx.local_addr().unwrap()).unwrap();
    tx.send_raw(b"NOPE and some more bytes").unwrap();
    let mut bad_version = hfm_rig::encode_datagram(tx.stream(), &frame(1));
    bad_version[4] = 9;
    tx.send_raw(&bad_version).unwrap();
    tx.send(&frame(5)).unwrap();
    let t = Duration::from_secs(2);
    assert!(matches!(
        rx.next_frame(t),
        Err(MocapError::Datagram(DatagramError::BadMagic(m))) if &m == b"NOPE"
    ));
    assert!(matches!(
        rx.next_frame(t),
        Err(MocapError::Datagram(DatagramError::BadVersion(9)))
    ));
    assert_eq!(rx.next_frame(t).unwrap(), Some(frame(5)));
    assert_eq!(rx.stats().malformed, 2);
}

#[test]
fn udp_latest_takes_the_newest_queued() {
    let mut rx = UdpMocap::bind("127.0.0.1:0").unwrap();
    let tx = UdpMocapSender::new(rx.local_addr().unwrap()).unwrap();
    for n in 10..20 {
        tx.send(&frame(n)).unwrap();
    }
    // Wait for the first, then drain.
    assert_eq!(
        rx.next_frame(Duration::from_secs(2))
            .unwrap()
            .map(|f| f.frame),
        Some(10)
    );
    std::thread::sleep(Duration::from_millis(20));
    assert_eq!(rx.latest().unwrap().map(|f| f.frame), Some(19));
    assert_eq!(rx.latest().unwrap(), None);
}

#[test]
fn udp_timeout_returns_none() {
    let mut rx = UdpMocap::bind("127.0.0.1:0").unwrap();
    let timeout = Duration::from_millis(50);
    let start = Instant::now();
    assert_eq!(rx.next_frame(timeout).unwrap(), None);
    let waited = start.elapsed();
    // It blocks in recv for the timeout (no early return, no spinning);
    // the upper bound is generous on a shared machine.
    assert!(waited >= Duration::from_millis(45), "{waited:?}");
    assert!(waited < Duration::from_secs(2), "{waited:?}");
    // Zero timeout: an immediate poll.
    let start = Instant::now();
    assert_eq!(rx.next_frame(Duration::ZERO).unwrap(), None);
    assert!(start.elapsed() < Duration::from_millis(500));
}

#[test]
fn udp_locks_to_the_first_sender_and_counts_the_others() {
    let mut rx = UdpMocap::bind("127.0.0.1:0").unwrap();
    let addr = rx.local_addr().unwrap();
    let first = UdpMocapSender::new(addr).unwrap();
    let second = UdpMocapSender::new(addr).unwrap();
    assert_ne!(first.stream(), second.stream());
    let t = Duration::from_secs(2);
    first.send(&frame(1)).unwrap();
    assert_eq!(rx.next_frame(t).unwrap(), Some(frame(1)));
    assert_eq!(rx.foreign(), None);
    // The second sender's frames are dropped even with higher numbers;
    // the first one's still come through.
    for n in [1000, 1001, 1002] {
        second.send(&frame(n)).unwrap();
    }
    first.send(&frame(2)).unwrap();
    assert_eq!(rx.next_frame(t).unwrap(), Some(frame(2)));
    let f = rx.foreign().unwrap();
    assert_eq!(f.count, 3);
    let first_addr: std::net::SocketAddr = (addr.ip(), first.local_addr().unwrap().port()).into();
    assert_eq!(f.locked.addr, first_addr);
    assert_eq!(f.locked.stream, Some(first.stream()));
    assert_eq!(f.first.stream, Some(second.stream()));
    assert_eq!(rx.stats().foreign, 3);
    assert_eq!(rx.stats().stale, 0);
    // Only the stale, duplicated frames of the locked stream: no frame, so
    // a loop's mocap timeout runs.
    first.send(&frame(2)).unwrap();
    first.send(&frame(1)).unwrap();
    assert_eq!(rx.next_frame(Duration::from_millis(50)).unwrap(), None);
    assert_eq!(rx.stats().stale, 2);
    let text = f.locked.to_string();
    assert!(
        text.contains("stream") && text.contains("127.0.0.1"),
        "{text}"
    );
}

#[test]
fn udp_pinned_to_a_sender_refuses_everyone_else() {
    let rx = UdpMocap::bind("127.0.0.1:0").unwrap();
    let addr = rx.local_addr().unwrap();
    let wanted = UdpMocapSender::new(addr).unwrap();
    let other = UdpMocapSender::new(addr).unwrap();
    let pinned = (addr.ip(), wanted.local_addr().unwrap().port()).into();
    let mut rx = rx.lock_to(pinned);
    let t = Duration::from_secs(2);
    other.send(&frame(50)).unwrap();
    wanted.send(&frame(3)).unwrap();
    assert_eq!(rx.next_frame(t).unwrap(), Some(frame(3)));
    let f = rx.foreign().unwrap();
    assert_eq!((f.count, f.first.stream), (1, Some(other.stream())));
    assert_eq!(rx.sender().unwrap().stream, Some(wanted.stream()));
}

fn sample_recording() -> hfm_io::Recording {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/recordings/rig_tau0.05.csv");
    hfm_io::read_recording(path, &hfm_io::CsvOptions::default()).unwrap()
}

#[test]
fn replay_sample_recording_fast() {
    let rec = sample_recording();
    let mut src = ReplayMocap::new(&rec, "TCP", [None; 3], f64::INFINITY).unwrap();
    let mut frames = Vec::new();
    while let Some(f) = src.next_frame(Duration::ZERO).unwrap() {
        frames.push(f);
    }
    assert!(src.is_finished());
    assert_eq!(frames.len(), 600);
    assert_eq!(frames[0].t, 0.0);
    assert!((frames[599].t - 0.599).abs() < 1e-12);
    assert!(frames.iter().enumerate().all(|(i, f)| f.frame == i as u64));
    assert!(frames
        .iter()
        .all(|f| f.markers[BASE1..].iter().all(Option::is_none)));
    // Occluded from t = 0.300 to 0.314 s: 15 frames.
    let gaps: Vec<u64> = frames
        .iter()
        .filter(|f| f.tcp().is_none())
        .map(|f| f.frame)
        .collect();
    assert_eq!(gaps, (300..=314).collect::<Vec<_>>());
    let p = frames[0].markers[TCP].unwrap();
    assert_eq!(p, [0.37159, -0.28924, 0.0]);
    // The file's frame: rotation 20 deg, origin (0.31, -0.12); at rest the
    // chain hangs straight down the model's -y axis.
    let tf = FrameTransform::new(20f64.to_radians(), [0.31, -0.12]);
    let m = tf.to_model(p);
    assert!(m[0].abs() < 0.003 && (m[1] + 0.18).abs() < 0.003, "{m:?}");
    assert_eq!(src.next_frame(Duration::from_millis(1)).unwrap(), None);
}

#[test]
fn replay_at_10x_takes_the_scaled_duration() {
    let rec = sample_recording();
    let mut src = ReplayMocap::new(&rec, "tcp", [None; 3], 10.0).unwrap();
    let expected = rec.duration() / 10.0; // about 60 ms
    let start = Instant::now();
    let mut n = 0;
    while !src.is_finished() {
        if src
            .next_frame(Duration::from_millis(100))
            .unwrap()
            .is_some()
        {
            n += 1;
        }
    }
    let took = start.elapsed().as_secs_f64();
    assert_eq!(n, 600);
    // No upper bound: the machine is shared.
    assert!(
        took >= 0.5 * expected,
        "took {took} s, expected about {expected} s"
    );
}

#[test]
fn replay_short_timeout_returns_none_then_the_frame() {
    let rec = sample_recording();
    let mut src = ReplayMocap::new(&rec, "TCP", [None; 3], 0.01).unwrap(); // 1 ms -> 100 ms
    assert_eq!(src.next_frame(Duration::ZERO).unwrap().unwrap().frame, 0);
    assert_eq!(src.next_frame(Duration::from_millis(5)).unwrap(), None);
    let f = src.next_frame(Duration::from_secs(2)).unwrap().unwrap();
    assert_eq!(f.frame, 1);
}

#[test]
fn replay_rejects_bad_labels_and_speed() {
    let rec = sample_recording();
    assert!(matches!(
        ReplayMocap::new(&rec, "TCP", [Some("BASE1"), None, None], 1.0),
        Err(MocapError::UnknownMarker { label, available }) if label == "BASE1" && available == "TCP"
    ));
    for speed in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            ReplayMocap::new(&rec, "TCP", [None; 3], speed),
            Err(MocapError::BadSpeed(_))
        ));
    }
}
