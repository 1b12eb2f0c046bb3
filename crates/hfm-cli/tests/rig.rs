//! `hfm rig run` end to end against a virtual rig: over a pty and loopback
//! UDP, with the virtual rig as a process (`hfm rig virtual`) or, where the
//! test must see the board's state, in this process.
//!
//! Its own test binary: cargo runs test binaries one after another, so these
//! real-time loops never share the CPU with the heavy tests of `cli.rs` (run
//! beside them, a 250 Hz loop missed most of its ticks and the closed loop
//! missed like the open one).

mod support;

use hfm_protocol::Message;
use hfm_rig::{VirtualRig, VirtualRigConfig};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use support::rig::{free_udp_port, VirtualProcess, REAL_TIME, TOLERANT};
use support::{assert_ok, f, hfm, json_of, stderr};

/// The miss distance of a run whose latency stayed within the assumption of
/// the offline band, one tick of delay on every tick: at most 2 % of the
/// deadlines skipped (each holds one command one tick longer). Retried up to
/// eight times on a fresh virtual rig when the machine stalled a process for
/// longer (more skips, or a 20 ms mocap gap that stopped the run).
fn rig_miss(dir: &Path, virtual_args: &[&str], run_args: &[&str]) -> f64 {
    for attempt in 0..8 {
        let v = VirtualProcess::spawn(virtual_args);
        let o = v.run(dir, run_args);
        // A stall of the host process beyond the mocap timeout (20 ms) or the
        // board's watchdog (50 ms; the board then refuses the next command as
        // disabled) is a run of missed deadlines, not a result.
        let err = stderr(&o);
        if o.status.code() == Some(1)
            && (err.contains("mocap timeout") || err.contains("RejectedDisabled"))
        {
            eprintln!(
                "attempt {attempt}: stopped by a stall ({}); again",
                err.lines().last().unwrap_or("")
            );
            continue;
        }
        assert_ok(&o);
        let j = json_of(&o);
        assert_eq!(j["completed"], true, "{j}");
        let missed = f(&j["timing"]["missed_fraction"]);
        if missed <= 0.02 {
            return f(&j["miss_distance"]);
        }
        eprintln!(
            "attempt {attempt}: {:.1} % of the deadlines skipped; again",
            missed * 1e2
        );
    }
    panic!("the rig loop was stalled in eight runs: no real-time comparison possible");
}

/// Acceptance: a closed-loop run to a target on the rig misses it by what the
/// offline `hfm control` run of the same scenario (same plant: --param-error
/// and --seed) predicts, within the change one tick of latency makes offline.
#[test]
#[ignore = "real-time acceptance, timing-sensitive: run on an idle machine with `cargo test --release -p hfm-cli --test rig -- --include-ignored`"]
fn closed_loop_rig_run_misses_like_the_offline_control_run() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let plant = ["--param-error", "0.1", "--seed", "1"];
    let target = "--target=0.12,0";
    let offline = |delay: &str| {
        let mut args = vec!["control", target, "--json", "--delay-ticks", delay];
        args.extend(plant);
        let o = hfm(&args);
        assert_ok(&o);
        let j = json_of(&o);
        (
            f(&j["closed"]["miss_distance"]),
            f(&j["open"]["miss_distance"]),
        )
    };
    let (closed0, open0) = offline("0");
    let (closed1, open1) = offline("1");
    let band = (closed1 - closed0).abs().max((open1 - open0).abs());
    let rig_closed = rig_miss(dir.path(), &plant, &[target, "--json"]);
    let rig_open = rig_miss(dir.path(), &plant, &[target, "--json", "--open-loop"]);
    eprintln!(
        "miss, mm: offline closed {:.4} (1-tick delay {:.4}) open {:.4}; rig closed {:.4} open {:.4}; \
         band {:.4}",
        closed0 * 1e3,
        closed1 * 1e3,
        open0 * 1e3,
        rig_closed * 1e3,
        rig_open * 1e3,
        band * 1e3
    );
    assert!(band > 0.0);
    assert!(
        (rig_closed - closed0).abs() <= band,
        "closed loop: rig {rig_closed} m vs offline {closed0} m (band {band} m)"
    );
    assert!(
        (rig_open - open0).abs() <= band,
        "open loop: rig {rig_open} m vs offline {open0} m (band {band} m)"
    );
    // The PID helps on the rig as it does offline.
    assert!(closed0 < open0 && rig_closed < rig_open);
}

/// The same with the paper's torque impulses: 1 ms pulses, each one
/// `SetTorquePulse` timed by the board.
#[test]
#[ignore = "real-time acceptance, timing-sensitive: run on an idle machine with `cargo test --release -p hfm-cli --test rig -- --include-ignored`"]
fn impulse_rig_run_misses_like_the_offline_control_run() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let plant = ["--param-error", "0.1", "--seed", "1"];
    let run = [
        "--target=0.12,0",
        "--actuation",
        "impulse",
        "--pulse-width",
        "1e-3",
    ];
    let offline = |delay: &str| {
        let mut args = vec!["control", "--json", "--delay-ticks", delay];
        args.extend(run);
        args.extend(plant);
        let o = hfm(&args);
        assert_ok(&o);
        f(&json_of(&o)["closed"]["miss_distance"])
    };
    let (closed0, closed1) = (offline("0"), offline("1"));
    let band = (closed1 - closed0).abs();
    let mut args = vec!["--json"];
    args.extend(run);
    let rig = rig_miss(dir.path(), &plant, &args);
    eprintln!(
        "impulses, miss, mm: offline {:.4} (1-tick delay {:.4}); rig {:.4}; band {:.4}",
        closed0 * 1e3,
        closed1 * 1e3,
        rig * 1e3,
        band * 1e3
    );
    assert!(band > 0.0);
    assert!(
        (rig - closed0).abs() <= band,
        "rig {rig} m vs offline {closed0} m (band {band} m)"
    );
}

/// Faults of the virtual rig, each against the real `hfm rig run`.
#[test]
fn rig_run_faults_stop_safely_with_a_clear_message() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let long = ["--open-loop", "--torque", "0.01", "--duration", "20"];
    // Acks stop: disable, exit 1, the reason named.
    let v = VirtualProcess::spawn(&["--stop-acks-after", "0.3"]);
    let o = v.run(dir.path(), &long);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.lines().last().unwrap().starts_with("error: "), "{err}");
    assert!(err.contains("stopped acknowledging"), "{err}");
    // Mocap stops.
    let v = VirtualProcess::spawn(&["--stop-mocap-after", "0.3"]);
    let o = v.run(dir.path(), &long);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("mocap timeout"), "{}", stderr(&o));
    // 5 % of the serial frames corrupted both ways: counted, the run completes.
    let v = VirtualProcess::spawn(&["--corrupt", "0.05"]);
    let mut args = vec![
        "--open-loop",
        "--torque",
        "0.03",
        "--duration",
        "0.5",
        "--json",
    ];
    args.extend(TOLERANT);
    let o = v.run(dir.path(), &args);
    assert_ok(&o);
    let j = json_of(&o);
    assert!(j["corrupt_frames"].as_u64().unwrap() > 0, "{j}");
    assert!(
        j["acked"].as_u64().unwrap() < j["ticks"].as_u64().unwrap(),
        "{j}"
    );
    // Bad input: exit 2 before touching the port.
    let o = hfm(&[
        "rig",
        "run",
        "--serial",
        "/nonexistent",
        "--log",
        "x.csv",
        "--delay-ticks",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--delay-ticks"));
    // An existing log is kept.
    let old = dir.path().join("old.csv");
    std::fs::write(&old, "a previous run\n").unwrap();
    let o = hfm(&[
        "rig",
        "run",
        "--serial",
        "/nonexistent",
        "--log",
        old.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--overwrite"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&old).unwrap(), "a previous run\n");
}

/// Ctrl-C: torque 0 and Disable reach the board (not its watchdog), the
/// process exits 130, and the log is complete up to the stop.
#[test]
fn ctrl_c_zeroes_the_torque_and_keeps_a_complete_log() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let port = free_udp_port();
    let mut rig = VirtualRig::spawn(VirtualRigConfig::new(
        format!("127.0.0.1:{port}").parse().unwrap(),
    ))
    .unwrap();
    rig.release_host_port();
    let log = dir.path().join("rig.csv");
    let child = Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(["rig", "run", "--serial", rig.port_path().unwrap()])
        .args(["--mocap", &format!("udp://127.0.0.1:{port}")])
        .args(["--open-loop", "--torque", "0.01", "--duration", "60"])
        .args(TOLERANT)
        .args(["--log", log.to_str().unwrap()])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut child = child;
    let t0 = Instant::now();
    while std::fs::read_to_string(&log).map_or(0, |s| s.lines().count()) <= 50 {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
            panic!("the run ended before the signal ({status}): {err}");
        }
        assert!(t0.elapsed() < Duration::from_secs(20), "no log rows");
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(rig.state().torque > 0.0);
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    std::thread::sleep(Duration::from_millis(20));
    let s = rig.stop();
    assert_eq!(s.last_command, Some(Message::Disable), "{s:?}");
    assert_eq!(s.last_set_torque_unm, Some(0));
    assert_eq!(s.torque, 0.0);
    assert_eq!(
        s.watchdog_trips, 0,
        "the host, not the watchdog, stopped it"
    );
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.ends_with('\n'));
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(rows.len() >= 50);
    // Every deadline on the grid: a row per tick, one per run of skips.
    let mut k = 0u64;
    for row in &rows {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), 12, "{row}");
        let t: f64 = cells[0].parse().unwrap();
        assert!((t - k as f64 / 250.0).abs() < 1e-6, "{row}");
        k += cells[11].parse::<u64>().unwrap().max(1);
    }
}

/// The tick log is a recording `hfm identify` reads: the damping it fits is
/// the virtual plant's (the log's times are the tick deadlines, while the
/// measurements lag them by up to a frame and the tick's lateness).
#[test]
fn identify_fits_the_virtual_plant_from_the_rig_log() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let v = VirtualProcess::spawn(&["--damping", "2e-4"]);
    let mut args = vec!["--open-loop", "--torque", "0.05", "--duration", "0.6"];
    args.extend(TOLERANT);
    let o = v.run(dir.path(), &args);
    assert_ok(&o);
    let log = dir.path().join("rig.csv");
    let o = hfm(&[
        "identify",
        log.to_str().unwrap(),
        "--torque-column",
        "tau_cmd",
        "--json",
    ]);
    assert_ok(&o);
    let j = json_of(&o);
    let b = j["estimates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "damping")
        .map(|p| f(&p["value"]))
        .unwrap_or_else(|| panic!("no damping in {j}"));
    eprintln!("damping fitted from the rig log: {b:.6e} (plant 2e-4)");
    assert!((b / 2e-4 - 1.0).abs() < 0.05, "fitted {b}");
    // And `hfm plot control` draws it (skipped rows and all).
    let png = dir.path().join("rig.png");
    let o = hfm(&[
        "plot",
        "control",
        "--input",
        log.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_ok(&o);
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
}

/// The rig record (`--record`) has every mocap frame (1000 Hz) with its
/// source timestamp and every command (250 Hz) with its host time:
/// `hfm identify RECORD --fit-delay` fits the plant's damping at the mocap's
/// rate and finds the delay the virtual rig puts between them (its frames'
/// latency, 6 ms, plus the serial link's and the plant thread's ~1 ms).
#[test]
fn identify_fits_the_damping_and_the_delay_from_a_rig_record() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let v = VirtualProcess::spawn(&[
        "--damping",
        "2e-4",
        "--latency-ms",
        "6",
        "--mocap-noise",
        "2e-4",
    ]);
    let record = dir.path().join("record.csv");
    let mut args = vec![
        "--open-loop",
        "--torque",
        "0.05",
        "--duration",
        "0.6",
        "--record",
        record.to_str().unwrap(),
        "--json",
    ];
    args.extend(TOLERANT);
    let o = v.run(dir.path(), &args);
    assert_ok(&o);
    assert_eq!(json_of(&o)["record"], record.to_str().unwrap());
    let text = std::fs::read_to_string(&record).unwrap();
    let frames = text.lines().filter(|l| l.starts_with("frame,")).count();
    let commands = text.lines().filter(|l| l.starts_with("command,")).count();
    // Up to 600 frames and 150 commands in 0.6 s: the virtual rig's loop
    // (a 1 ms read timeout) skips frame numbers when late, each frame keeping
    // its own timestamp.
    assert!(
        frames > 250 && commands > 120,
        "{frames} frames, {commands} commands"
    );
    let o = hfm(&[
        "identify",
        record.to_str().unwrap(),
        "--fit-delay",
        "--expected-noise",
        "2e-4",
        "--json",
    ]);
    assert_ok(&o);
    let j = json_of(&o);
    let est = |name: &str| {
        (j["estimates"].as_array().unwrap().iter())
            .find(|p| p["name"] == name)
            .map(|p| f(&p["value"]))
            .unwrap_or_else(|| panic!("no {name} in {j}"))
    };
    let (b, d) = (est("damping"), est("delay"));
    eprintln!(
        "from the rig record: damping {b:.6e} (plant 2e-4), delay {:.3} ms",
        1e3 * d
    );
    assert!((b / 2e-4 - 1.0).abs() < 0.03, "fitted {b}");
    // The frames' 6 ms plus the serial link and the plant thread's polling
    // (~1 ms idle; more on a loaded machine).
    assert!(d > 0.005 && d < 0.012, "delay {d}");
    assert_eq!(j["recordings"][0]["format"], "rig-record");
    assert_eq!(j["parameters"]["fit"]["onsets"], "recorded-commands");
    // A record with --torque is refused, named.
    let o = hfm(&["identify", record.to_str().unwrap(), "--torque", "0.05"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("rig record"), "{}", stderr(&o));
}

/// `hfm rig run --plan`: the virtual rig plays a torque plan, the command
/// of each tick the plan's torque at that tick (open loop), until the plan
/// ends; with the PID the commands follow the plan and differ from it by the
/// tracking's corrections; a plan beyond --tau-max is refused before the
/// hardware is touched.
#[test]
fn the_virtual_rig_plays_a_torque_plan() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.toml");
    std::fs::write(
        &plan,
        "[[segments]]\nstart = 0.0\nend = 0.08\ntorque = 0.1\n\n\
         [[segments]]\nstart = 0.08\nend = 0.2\ntorque = -0.2\n",
    )
    .unwrap();
    let at = |t: f64| if t < 0.08 { 0.1 } else { -0.2 };
    let p = plan.to_str().unwrap();
    for open in [true, false] {
        let mut args = vec!["--plan", p, "--tau-max", "0.3", "--json"];
        if open {
            args.push("--open-loop");
        }
        args.extend(TOLERANT);
        let mut done = None;
        for attempt in 0..4 {
            let v = VirtualProcess::spawn(&[]);
            let o = v.run(dir.path(), &args);
            if o.status.code() == Some(1) && stderr(&o).contains("mocap timeout") {
                eprintln!("attempt {attempt}: stalled; again");
                continue;
            }
            done = Some(o);
            break;
        }
        let o = done.expect("the rig loop was stalled in four runs");
        assert_ok(&o);
        let j = json_of(&o);
        assert_eq!(j["parameters"]["feed_forward"]["source"], "plan", "{j}");
        assert!((f(&j["duration"]) - 0.2).abs() < 0.01, "{j}");
        let text = std::fs::read_to_string(dir.path().join("rig.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (ct, cc) = (col("t"), col("tau_cmd"));
        let (mut rows, mut differ) = (0, 0);
        for row in lines {
            let cells: Vec<&str> = row.split(',').collect();
            let t: f64 = cells[ct].parse().unwrap();
            let tau: f64 = cells[cc].parse().unwrap();
            rows += 1;
            if open {
                assert!((tau - at(t)).abs() < 1e-6, "{row}");
            } else {
                assert!(tau.abs() <= 0.3 && (tau - at(t)).abs() < 0.3, "{row}");
                differ += usize::from((tau - at(t)).abs() > 1e-6);
            }
        }
        assert!(rows >= 45, "{rows} ticks");
        assert!(open || differ > 0, "the tracking never corrected the plan");
    }
    let log = dir.path().join("refused.csv");
    let o = hfm(&[
        "rig",
        "run",
        "--serial",
        "/dev/null-not-opened",
        "--plan",
        p,
        "--tau-max",
        "0.15",
        "--log",
        log.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert!(stderr(&o).contains("--plan"), "{}", stderr(&o));
    assert!(!log.exists(), "no log is left behind");
}
