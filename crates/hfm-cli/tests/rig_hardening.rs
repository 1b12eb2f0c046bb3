//! Issue 14, the rig, end to end: bad line flags refused by name before
//! anything runs, a stop signal acted on within a tick under load, and a
//! virtual board that takes the next host after a killed one.

mod support;

use hfm_protocol::{encode, Message, MAX_FRAME_LEN};
use hfm_rig::{VirtualRig, VirtualRigConfig};
use std::io::Write;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use support::rig::{free_udp_port, VirtualProcess, REAL_TIME, TOLERANT};
use support::{assert_ok, hfm, stderr};

/// Exit 2 and one `error:` line naming `flag` and `value`.
fn refused(args: &[&str], flag: &str, value: &str) {
    let t0 = Instant::now();
    let o = hfm(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains(flag) && err.contains(value), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    // Before connecting or computing anything.
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "{args:?} took {:?}",
        t0.elapsed()
    );
}

/// Issue 14: `--rate 1e9` ran (and wrote 1 GB of skipped rows), `--baud 0`
/// and `--max-unacked 0` were accepted, `rig virtual --duration 0` exited 0
/// at once while `rig run --duration 0` was refused, negative values of rig
/// virtual's flags gave clap's `unexpected argument '-1' found`, and
/// `--log /proc/x.csv` failed only after connecting.
#[test]
fn bad_rig_flags_are_refused_by_name_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.csv");
    let log = log.to_str().unwrap();
    // The port does not exist: a check made after connecting would exit 1.
    let run = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = ["rig", "run", "--serial", "/nonexistent/tty", "--log", log]
            .iter()
            .map(|s| s.to_string())
            .collect();
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let cases: &[(&[&str], &str, &str)] = &[
        (&["--rate", "1e9"], "--rate", "1000000000"),
        // 115200 baud carries (11520 - 120) / 29 = 393 ticks/s.
        (&["--rate", "400"], "--rate", "400"),
        (
            &["--rate", "20000", "--baud", "100000000"],
            "--rate",
            "20000",
        ),
        (&["--baud", "0"], "--baud", "0"),
        (&["--baud", "-1"], "--baud", "-1"),
        (&["--max-unacked", "0"], "--max-unacked", "0"),
        (&["--duration", "0"], "--duration", "0"),
        (&["--watchdog-ms", "-5"], "--watchdog-ms", "-5"),
        (&["--r-max", "-1"], "--r-max", "-1"),
    ];
    for (extra, flag, value) in cases {
        let args = run(extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, flag, value);
    }
    assert!(!dir.path().join("run.csv").exists(), "no log left behind");
    // An unusable log path: exit 2, the path named (the port is never opened).
    for bad in ["/proc/x.csv", "/nonexistent-dir/x.csv"] {
        refused(
            &["rig", "run", "--serial", "/nonexistent/tty", "--log", bad],
            "--log",
            bad,
        );
    }
    let adir = dir.path().to_str().unwrap();
    refused(
        &[
            "rig",
            "run",
            "--serial",
            "/nonexistent/tty",
            "--log",
            adir,
            "--overwrite",
        ],
        "--log",
        adir,
    );
    // The serial port fails after the log was created: no empty log is left.
    let o = hfm(&run(&[]).iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        !dir.path().join("run.csv").exists(),
        "no empty log left behind"
    );
    // rig virtual: as rig run, and negative values reach the check.
    for (flag, value) in [
        ("--duration", "0"),
        ("--duration", "-1"),
        ("--corrupt", "-0.1"),
        ("--max-torque", "-1"),
        ("--latency-ms", "-1"),
        ("--drop", "-0.5"),
        ("--mocap-rate", "-1000"),
        ("--stop-acks-after", "-1"),
    ] {
        refused(&["rig", "virtual", flag, value], flag, value);
    }
}

/// A stop signal is acted on within one tick while two CPU hogs load both
/// cores: torque 0 and Disable reach the board (not its watchdog), the log
/// is complete, exit 130. Issue 14: SIGTERM took 17.4 s at `--rate 1e9`.
#[test]
fn sigterm_and_sighup_stop_the_run_within_a_tick_under_load() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let hog = Arc::new(AtomicBool::new(true));
    let hogs: Vec<_> = (0..2)
        .map(|_| {
            let on = Arc::clone(&hog);
            std::thread::spawn(move || {
                let mut x = 0u64;
                while on.load(Ordering::Relaxed) {
                    x = std::hint::black_box(x.wrapping_mul(31).wrapping_add(7));
                }
            })
        })
        .collect();
    for signal in ["-TERM", "-HUP"] {
        let port = free_udp_port();
        let mut rig = VirtualRig::spawn(VirtualRigConfig::new(
            format!("127.0.0.1:{port}").parse().unwrap(),
        ))
        .unwrap();
        rig.release_host_port();
        let log = dir.path().join(format!("rig{signal}.csv"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_hfm"))
            .args(["rig", "run", "--serial", rig.port_path().unwrap()])
            .args(["--mocap", &format!("udp://127.0.0.1:{port}")])
            .args(["--open-loop", "--torque", "0.01", "--duration", "60"])
            // Tolerate the load: only the signal may end this run.
            .args(["--mocap-timeout-ms", "1000", "--watchdog-ms", "5000"])
            .args(["--max-unacked", "1000"])
            .args(["--log", log.to_str().unwrap()])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        while std::fs::read_to_string(&log).map_or(0, |s| s.lines().count()) <= 50 {
            assert!(t0.elapsed() < Duration::from_secs(30), "no log rows");
            std::thread::sleep(Duration::from_millis(20));
        }
        let sent = Instant::now();
        let kill = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            std::thread::sleep(Duration::from_millis(1));
        };
        let took = sent.elapsed();
        let mut err = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
        eprintln!(
            "{signal}: exit after {:.1} ms under load",
            took.as_secs_f64() * 1e3
        );
        assert_eq!(status.code(), Some(130), "{err}");
        assert!(err.contains("interrupted"), "{err}");
        // One 4 ms tick, the final SetTorque 0 + Disable (<= 3 x 20 ms), the
        // summary and exit, on cores the hogs share: well under a second.
        assert!(took < Duration::from_secs(1), "{signal}: {took:?}");
        std::thread::sleep(Duration::from_millis(20));
        let s = rig.stop();
        assert_eq!(s.last_command, Some(Message::Disable), "{s:?}");
        assert_eq!(s.last_set_torque_unm, Some(0));
        assert_eq!(s.watchdog_trips, 0, "the host, not the watchdog");
        let text = std::fs::read_to_string(&log).unwrap();
        assert!(text.ends_with('\n'));
        assert!(text.lines().all(|l| l.split(',').count() == 12));
    }
    hog.store(false, Ordering::Relaxed);
    for h in hogs {
        h.join().unwrap();
    }
}

/// Issue 14: after a host was SIGKILLed mid-run, every later run on the
/// same `hfm rig virtual` failed with `board refused ConfigureLimits:
/// BadMessage`. Here a host is killed mid-run, its late frames arrive after
/// the board's watchdog fired (one cut short, then garbage): the next two
/// runs succeed.
#[test]
fn the_next_run_succeeds_after_a_killed_host() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let v = VirtualProcess::spawn(&[]);
    let log = dir.path().join("killed.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(["rig", "run", "--serial", &v.serial, "--mocap", &v.mocap])
        .args(["--open-loop", "--torque", "0.01", "--duration", "60"])
        .args(["--log", log.to_str().unwrap()])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |s| s.lines().count()) <= 20 {
        assert!(t0.elapsed() < Duration::from_secs(30), "no log rows");
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // The board's watchdog (50 ms) fires; then the dead host's last frames.
    std::thread::sleep(Duration::from_millis(100));
    {
        let mut port = hfm_rig::open_serial(&v.serial, 115_200).unwrap();
        let mut wire = [0u8; MAX_FRAME_LEN];
        for seq in [900u16, 901] {
            let n = encode(&Message::SetTorque { torque_uNm: 10_000 }, seq, &mut wire).unwrap();
            port.write_all(&wire[..n]).unwrap();
        }
        let n = encode(&Message::SetTorque { torque_uNm: 10_000 }, 902, &mut wire).unwrap();
        port.write_all(&wire[..n / 2]).unwrap();
        port.write_all(&[0xA5; 30]).unwrap();
        port.flush().unwrap();
        std::thread::sleep(Duration::from_millis(50));
    }
    for run in 0..2 {
        // The chain still swings from the killed run: the plausibility
        // monitor would stop the run (it starts from rest); this test is
        // about the board, not the timing: wide mocap and watchdog limits,
        // so that a stall of the loaded machine (a 21 ms gap in CI) is not
        // taken for a fault.
        let run_args = [
            "--open-loop",
            "--torque",
            "0.01",
            "--duration",
            "0.3",
            "--no-monitor",
        ];
        let o = v.run(dir.path(), &[&run_args[..], &TOLERANT].concat());
        assert!(
            o.status.success(),
            "run {run} after the killed host: {}",
            stderr(&o)
        );
        assert_ok(&o);
    }
}
