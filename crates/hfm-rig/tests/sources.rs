//! Issue 15: the host steers only by its own rig's mocap stream, and a
//! plausibility monitor stops a run whose measurements the model cannot
//! explain. Against the virtual rig, in real time; each wait a generous
//! deadline, each timing printed.

use hfm_core::control::monitor::{MonitorSpec, PlausibilityMonitor};
use hfm_core::control::noise::{rng_for, Uncertainty};
use hfm_core::control::OpenLoop;
use hfm_core::{Chain, SolverOptions, State};
use hfm_rig::{
    BoardLink, MocapFrame, MocapSource, ReplayMocap, RigConfig, RigError, RigLoop, UdpMocap,
    UdpMocapSender, VirtualRig, VirtualRigConfig,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

mod support;
use support::{assert_safe_stop, tolerant};

/// One real-time loop at a time in this binary.
static REAL_TIME: Mutex<()> = Mutex::new(());

#[test]
fn a_stale_rig_and_a_fresh_rig_on_one_port_end_in_a_safe_stop() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut mocap = UdpMocap::bind("127.0.0.1:0").unwrap();
    let addr = mocap.local_addr().unwrap();
    // A rig left running from an earlier test: its frame numbers are ahead.
    let stale = VirtualRig::spawn(VirtualRigConfig::new(addr)).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let mut fresh = VirtualRig::spawn(VirtualRigConfig::new(addr)).unwrap();
    let mut link = BoardLink::new(fresh.take_host_port().unwrap());
    let mut log = Vec::new();
    let t0 = Instant::now();
    let err = RigLoop::new(tolerant(30.0))
        .run(
            &mut link,
            &mut mocap,
            &mut OpenLoop { tau0: 0.05 },
            &mut log,
        )
        .unwrap_err();
    let took = t0.elapsed();
    eprintln!(
        "stale + fresh rig: stopped after {:.1} ms: {err}",
        took.as_secs_f64() * 1e3
    );
    let RigError::ForeignMocap {
        count,
        locked,
        other,
    } = &err
    else {
        panic!("{err}")
    };
    assert!(*count > 3 && locked.addr != other.addr, "{err}");
    let text = err.to_string();
    assert!(text.contains(&locked.addr.to_string()) && text.contains(&other.addr.to_string()));
    assert!(took < Duration::from_millis(1500), "{took:?}");
    assert_safe_stop(&fresh);
    assert_eq!(
        stale.state().commands,
        0,
        "the stale rig's board is not touched"
    );
}

/// The open loop at 0.01 N m under `cfg` until it stops with an error,
/// while the thread `feeder` sends to the host's port; then the feeder is
/// told (`done`) and joined. The error and when the loop stopped.
fn slow_run_to_error(
    cfg: RigConfig,
    link: &mut BoardLink<serialport::TTYPort>,
    mocap: &mut UdpMocap,
    done: &AtomicBool,
    feeder: std::thread::JoinHandle<()>,
) -> (RigError, Instant) {
    let mut log = Vec::new();
    let err = RigLoop::new(cfg)
        .run(link, mocap, &mut OpenLoop { tau0: 0.01 }, &mut log)
        .unwrap_err();
    let stopped = Instant::now();
    done.store(true, Ordering::SeqCst);
    feeder.join().unwrap();
    (err, stopped)
}

#[test]
fn a_replay_injected_mid_run_stops_the_run() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut mocap = UdpMocap::bind("127.0.0.1:0").unwrap();
    let addr = mocap.local_addr().unwrap();
    let mut rig = VirtualRig::spawn(VirtualRigConfig::new(addr)).unwrap();
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    // After 0.3 s a replay of the committed recording starts on the port.
    let started = Arc::new(Mutex::new(None::<Instant>));
    let done = Arc::new(AtomicBool::new(false));
    let replay = {
        let (started, done) = (Arc::clone(&started), Arc::clone(&done));
        std::thread::spawn(move || {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../examples/recordings/rig_tau0.05.csv");
            let rec = hfm_io::read_recording(path, &hfm_io::CsvOptions::default()).unwrap();
            let mut src = ReplayMocap::new(&rec, "TCP", [None; 3], 1.0).unwrap();
            std::thread::sleep(Duration::from_millis(300));
            let tx = UdpMocapSender::new(addr).unwrap();
            *started.lock().unwrap() = Some(Instant::now());
            while !done.load(Ordering::SeqCst) && !src.is_finished() {
                if let Some(f) = src.next_frame(Duration::from_millis(5)).unwrap() {
                    // Far ahead in numbers: a receiver without the lock
                    // would take these and drop the rig's as stale.
                    let f = MocapFrame {
                        frame: f.frame + 1_000_000,
                        ..f
                    };
                    tx.send(&f).unwrap();
                }
            }
        })
    };
    let (err, stopped) = slow_run_to_error(tolerant(5.0), &mut link, &mut mocap, &done, replay);
    assert!(matches!(err, RigError::ForeignMocap { .. }), "{err}");
    let since = stopped.duration_since(started.lock().unwrap().expect("the replay started"));
    eprintln!(
        "replay injected mid-run: stopped {:.1} ms after its first datagram",
        since.as_secs_f64() * 1e3
    );
    // Four datagrams at 1 kHz and one tick; generous on a loaded machine.
    assert!(since < Duration::from_millis(500), "{since:?}");
    assert_safe_stop(&rig);
}

/// The host loop on `plant` with a monitor of the paper's rig (stated
/// error `param_error`), open loop at `tau0` to the end of the first cycle.
fn monitored_run(
    plant: Chain,
    tau0: f64,
) -> (hfm_rig::RigSummary, Result<(), RigError>, VirtualRig) {
    let mut mocap = UdpMocap::bind("127.0.0.1:0").unwrap();
    let mut cfg = VirtualRigConfig::new(mocap.local_addr().unwrap());
    cfg.chain = plant;
    cfg.mocap_noise = 5e-4;
    let mut rig = VirtualRig::spawn(cfg).unwrap();
    let mut link = BoardLink::new(rig.take_host_port().unwrap());
    let nominal = Chain::paper_rig();
    let spec = MonitorSpec {
        measurement_noise_abs: 5e-4,
        ..MonitorSpec::default()
    };
    let monitor = PlausibilityMonitor::new(
        &nominal,
        &State::straight(3, 0.0),
        tau0,
        &spec,
        &SolverOptions::default(),
    )
    .unwrap();
    let cfg = RigConfig {
        end_after_swept: Some(std::f64::consts::TAU * tau0.signum()),
        // The real defaults: a run on a stalled machine stops on its own.
        mocap_timeout: Duration::from_millis(20),
        ..tolerant(5.0)
    };
    let mut log = Vec::new();
    let (summary, result) = RigLoop::new(cfg).with_monitor(monitor).run_report(
        &mut link,
        &mut mocap,
        &mut OpenLoop { tau0 },
        &mut log,
    );
    (summary, result, rig)
}

#[test]
fn the_monitor_stops_a_plant_far_outside_the_stated_error() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let nominal = Chain::paper_rig();
    let masses: Vec<f64> = nominal.masses().iter().map(|m| 1.6 * m).collect();
    let damping: Vec<f64> = nominal.damping().iter().map(|b| 2.0 * b).collect();
    let heavy = nominal
        .with_masses(&masses)
        .unwrap()
        .with_damping(&damping)
        .unwrap();
    // A run the machine stalled past the mocap timeout is run again.
    let mut attempts = 0;
    let (summary, err, rig) = loop {
        attempts += 1;
        let (summary, result, rig) = monitored_run(heavy.clone(), 0.1);
        let err = result.unwrap_err();
        if matches!(err, RigError::MocapTimeout { .. }) && attempts < 5 {
            continue;
        }
        break (summary, err, rig);
    };
    let RigError::Implausible {
        t,
        deviation,
        bound,
        ..
    } = err
    else {
        panic!("{err}")
    };
    eprintln!(
        "heavy plant: stopped at t = {t:.3} s ({:.1} mm > {:.1} mm), {} ticks",
        deviation * 1e3,
        bound * 1e3,
        summary.ticks
    );
    assert!(t < 0.2, "{t}");
    assert_safe_stop(&rig);
}

#[test]
fn the_monitor_lets_plants_within_the_stated_error_run() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let u = Uncertainty {
        param_error: 0.05,
        ..Uncertainty::default()
    };
    for (seed, tau0) in [(1u64, 0.05), (2, 0.1), (3, -0.2)] {
        let plant = u
            .perturb(&Chain::paper_rig(), &mut rng_for(seed, 0))
            .unwrap();
        // A run the machine stalled (deadlines missed, or the mocap timeout)
        // is run again: only a run served in time is evidence.
        let mut attempts = 0;
        loop {
            attempts += 1;
            let (summary, result, _rig) = monitored_run(plant.clone(), tau0);
            let stalled =
                summary.missed > 0 || matches!(result, Err(RigError::MocapTimeout { .. }));
            if stalled && attempts < 5 {
                continue;
            }
            result.unwrap_or_else(|e| panic!("seed {seed}, {tau0} N m: {e} ({summary:?})"));
            assert!(summary.completed);
            eprintln!(
                "plant within 5 % (seed {seed}, {tau0} N m): completed, monitor peak {:.0} % of the bound",
                100.0 * summary.monitor_peak.unwrap()
            );
            break;
        }
    }
}

/// A still chain's frame `n` (model frame = mocap frame), with the TCP
/// if `tcp`.
fn still_frame(n: u64, tcp: bool) -> MocapFrame {
    MocapFrame {
        frame: n,
        t: n as f64 * 1e-3,
        markers: [
            tcp.then_some([0.0, -0.18, 0.0]),
            Some([0.0, 0.0, 0.0]),
            Some([0.1, 0.0, 0.0]),
            Some([0.0, 0.1, 0.0]),
        ],
    }
}

#[test]
fn a_stream_of_only_unusable_frames_is_a_mocap_loss() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    // After 0.3 s of good frames the sender keeps sending at 1 kHz, but
    // only repeats of its last frame number, or frames without the TCP.
    for (what, unusable) in [
        (
            "duplicated frames",
            (|_n: u64| still_frame(300, true)) as fn(u64) -> MocapFrame,
        ),
        ("frames without the TCP", |n| still_frame(n, false)),
    ] {
        let mut mocap = UdpMocap::bind("127.0.0.1:0").unwrap();
        let addr = mocap.local_addr().unwrap();
        // The rig's own stream goes elsewhere: this sender is the only one.
        let sink = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
        let mut rig = VirtualRig::spawn(VirtualRigConfig::new(sink.local_addr().unwrap())).unwrap();
        let mut link = BoardLink::new(rig.take_host_port().unwrap());
        let last_good = Arc::new(Mutex::new(None::<Instant>));
        let done = Arc::new(AtomicBool::new(false));
        let sender = {
            let (last_good, done) = (Arc::clone(&last_good), Arc::clone(&done));
            std::thread::spawn(move || {
                let tx = UdpMocapSender::new(addr).unwrap();
                let t0 = Instant::now();
                let mut n = 1;
                while !done.load(Ordering::SeqCst) && t0.elapsed() < Duration::from_secs(10) {
                    if n <= 300 {
                        tx.send(&still_frame(n, true)).unwrap();
                        *last_good.lock().unwrap() = Some(Instant::now());
                    } else {
                        tx.send(&unusable(n)).unwrap();
                    }
                    n += 1;
                    std::thread::sleep(Duration::from_millis(1));
                }
            })
        };
        let cfg = RigConfig {
            mocap_timeout: Duration::from_millis(50),
            ..tolerant(5.0)
        };
        let (err, stopped) = slow_run_to_error(cfg, &mut link, &mut mocap, &done, sender);
        assert!(
            matches!(err, RigError::MocapTimeout { .. }),
            "{what}: {err}"
        );
        let after = stopped.duration_since(last_good.lock().unwrap().unwrap());
        eprintln!(
            "{what} only: mocap loss {:.1} ms after the last usable frame (timeout 50 ms)",
            after.as_secs_f64() * 1e3
        );
        assert!(after >= Duration::from_millis(50), "{what}: {after:?}");
        assert!(after < Duration::from_millis(500), "{what}: {after:?}");
        assert!(mocap.stats().stale > 0 || what.contains("TCP"));
        assert_safe_stop(&rig);
    }
}
