//! `hfm rig virtual` as a process, for the rig test binaries.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::sync::Mutex;
use std::time::Duration;

/// Safety limits wide enough for a loaded machine, for runs whose timing is
/// not under test: a host stall then shows as missed deadlines, not as a
/// mocap-timeout or watchdog stop.
pub const TOLERANT: [&str; 6] = [
    "--mocap-timeout-ms",
    "500",
    "--watchdog-ms",
    "2000",
    "--max-unacked",
    "500",
];

/// Rig tests run one at a time: each is a real-time loop.
pub static REAL_TIME: Mutex<()> = Mutex::new(());

pub fn free_udp_port() -> u16 {
    let s = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    s.local_addr().unwrap().port()
}

/// `hfm rig virtual ARGS` on a fresh port; its serial path and mocap address.
pub struct VirtualProcess {
    pub child: Child,
    pub serial: String,
    pub mocap: String,
}

impl VirtualProcess {
    pub fn spawn(args: &[&str]) -> Self {
        let mocap = format!("udp://127.0.0.1:{}", free_udp_port());
        let mut child = Command::new(env!("CARGO_BIN_EXE_hfm"))
            .args(["rig", "virtual", "--duration", "60", "--mocap", &mocap])
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.as_mut().unwrap())
            .read_line(&mut line)
            .unwrap();
        let serial = line
            .strip_prefix("serial: ")
            .unwrap_or_else(|| panic!("first line: {line}"))
            .trim()
            .to_string();
        // Let it settle (its start competes with the loop for the two cores).
        std::thread::sleep(Duration::from_millis(300));
        Self {
            child,
            serial,
            mocap,
        }
    }

    pub fn run(&self, dir: &Path, args: &[&str]) -> Output {
        let log = dir.join("rig.csv");
        Command::new(env!("CARGO_BIN_EXE_hfm"))
            .args([
                "rig",
                "run",
                "--serial",
                &self.serial,
                "--mocap",
                &self.mocap,
            ])
            .args(["--log", log.to_str().unwrap(), "--overwrite"])
            .args(args)
            .output()
            .unwrap()
    }
}

impl Drop for VirtualProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
