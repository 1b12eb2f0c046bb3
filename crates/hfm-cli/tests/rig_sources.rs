//! Issue 15 end to end: one virtual rig per mocap target, a host that
//! locks to one mocap sender and reports it, and refuses bad safety flags.

mod support;

use hfm_rig::{MocapFrame, UdpMocapSender};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use support::rig::{free_udp_port, VirtualProcess, REAL_TIME};
use support::{f, json_of, stderr};

/// `hfm rig virtual ARGS` with its lock files in `tmp`; the child and its
/// first two stdout lines.
fn virtual_in(tmp: &std::path::Path, args: &[&str]) -> (Child, Vec<String>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(["rig", "virtual", "--duration", "20"])
        .args(args)
        .env("TMPDIR", tmp)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut lines = Vec::new();
    for _ in 0..2 {
        let mut line = String::new();
        out.read_line(&mut line).unwrap();
        lines.push(line.trim().to_string());
    }
    (child, lines)
}

fn finish(mut c: Child) -> String {
    let _ = c.kill();
    let o = c.wait_with_output().unwrap();
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_second_virtual_rig_on_a_taken_target_is_refused_or_moved() {
    let tmp = tempfile::tempdir().unwrap();
    // Explicit target: the second rig is refused by the flag, naming the holder.
    let target = format!("udp://127.0.0.1:{}", free_udp_port());
    let (first, lines) = virtual_in(tmp.path(), &["--mocap", &target]);
    assert_eq!(lines[1], format!("mocap: {target}"));
    let o = Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(["rig", "virtual", "--duration", "1", "--mocap", &target])
        .env("TMPDIR", tmp.path())
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    let pid = first.id().to_string();
    assert!(
        err.contains("--mocap") && err.contains(&target) && err.contains(&pid),
        "{err}"
    );
    // The default target: the second rig takes the next port and says so.
    let (a, la) = virtual_in(tmp.path(), &[]);
    let (b, lb) = virtual_in(tmp.path(), &[]);
    assert_eq!(la[1], "mocap: udp://127.0.0.1:51001");
    assert_eq!(lb[1], "mocap: udp://127.0.0.1:51002");
    finish(a);
    let note = finish(b);
    assert!(note.contains("--mocap udp://127.0.0.1:51002"), "{note}");
    finish(first);
    // Its holder gone, the target is free again.
    let (again, l) = virtual_in(tmp.path(), &["--mocap", &target]);
    assert_eq!(l[1], format!("mocap: {target}"));
    finish(again);
}

/// Frames of a still chain far from the rig's, from a second sender.
fn intruder(to: std::net::SocketAddr, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        let tx = UdpMocapSender::new(to).unwrap();
        let mut n = 10_000_000;
        while !stop.load(Ordering::SeqCst) {
            let p = Some([0.05, -0.1, 0.0]);
            let f = MocapFrame {
                frame: n,
                t: n as f64 * 1e-3,
                markers: [
                    p,
                    Some([0.0; 3]),
                    Some([0.1, 0.0, 0.0]),
                    Some([0.0, 0.1, 0.0]),
                ],
            };
            let _ = tx.send(&f);
            n += 1;
            std::thread::sleep(Duration::from_millis(1));
        }
    })
}

#[test]
fn rig_run_locks_to_one_sender_and_reports_it() {
    let _rt = REAL_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let v = VirtualProcess::spawn(&[]);
    // A clean run: the sender it locked to and the monitor's peak.
    let o = v.run(dir.path(), &["--open-loop", "--torque", "0.05", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j = json_of(&o);
    let sender = j["mocap_sender"].as_str().unwrap();
    assert!(
        sender.starts_with("127.0.0.1:") && sender.contains("stream"),
        "{sender}"
    );
    assert_eq!(j["foreign_datagrams"], 0);
    let peak = f(&j["monitor_peak"]);
    assert!(peak > 0.0 && peak < 1.0, "{peak}");
    assert_eq!(f(&j["parameters"]["monitor"]["param_error"]), 0.05);
    eprintln!(
        "clean run: locked to {sender}, monitor peak {:.0} %",
        100.0 * peak
    );
    // A second sender joins: exit 1, both named.
    // The chain still swings from the first run: --no-monitor.
    let addr: std::net::SocketAddr = v.mocap.trim_start_matches("udp://").parse().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let t = intruder(addr, Arc::clone(&stop));
    let o = v.run(
        dir.path(),
        &["--open-loop", "--torque", "0.05", "--no-monitor"],
    );
    stop.store(true, Ordering::SeqCst);
    t.join().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("a second mocap sender") && err.matches("stream").count() >= 2,
        "{err}"
    );
    // Pinned to a sender that is not the rig: every rig datagram is foreign.
    let o = v.run(
        dir.path(),
        &[
            "--open-loop",
            "--torque",
            "0.05",
            "--no-monitor",
            "--mocap-source",
            "127.0.0.1:9",
        ],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("locked to 127.0.0.1:9"), "{err}");
}
