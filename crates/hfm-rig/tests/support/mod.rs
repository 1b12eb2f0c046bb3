//! Helpers of the rig test binaries.
#![allow(dead_code)]

use hfm_protocol::Message;
use hfm_rig::{RigConfig, UdpMocap, VirtualRig, VirtualRigConfig};
use std::time::{Duration, Instant};

/// Waits for `cond`, failing after `limit`.
pub fn wait_for(what: &str, limit: Duration, mut cond: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !cond() {
        assert!(t0.elapsed() < limit, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A virtual rig sending to a fresh local mocap source.
pub fn rig_with(tweak: impl FnOnce(&mut VirtualRigConfig)) -> (VirtualRig, UdpMocap) {
    let mocap = UdpMocap::bind("127.0.0.1:0").unwrap();
    let mut cfg = VirtualRigConfig::new(mocap.local_addr().unwrap());
    tweak(&mut cfg);
    (VirtualRig::spawn(cfg).unwrap(), mocap)
}

/// A loop tolerant of a loaded machine: long timeouts and watchdog.
pub fn tolerant(duration: f64) -> RigConfig {
    RigConfig {
        duration,
        tau_max: 0.5,
        watchdog: Duration::from_millis(2000),
        mocap_timeout: Duration::from_millis(300),
        startup_timeout: Duration::from_secs(5),
        max_unacked_ticks: 100,
        ..RigConfig::default()
    }
}

/// The board got torque 0 and Disable, and holds them.
pub fn assert_safe_stop(rig: &VirtualRig) {
    wait_for("Disable at the board", Duration::from_secs(5), || {
        rig.state().last_command == Some(Message::Disable)
    });
    let s = rig.state();
    assert_eq!(s.last_set_torque_unm, Some(0), "{s:?}");
    assert!(!s.enabled);
    assert_eq!(s.torque, 0.0);
}
