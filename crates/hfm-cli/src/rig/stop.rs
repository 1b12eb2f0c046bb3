//! Stop requests of `hfm rig run` / `hfm rig virtual`: SIGINT (Ctrl-C),
//! SIGTERM and SIGHUP set a flag the loop looks at on every pass of its wait
//! for a deadline (`hfm_rig::RigLoop`), so it is acted on within one tick: torque
//! 0 + Disable, the log flushed, exit 130. A second signal while the flag is set
//! ends the process at once (exit 130), should the loop be stuck; the board's
//! watchdog then stops the motor.

use anyhow::{Context, Result};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// The signals that request a safe stop.
pub const STOP_SIGNALS: [i32; 3] = [
    signal_hook::consts::SIGINT,
    signal_hook::consts::SIGTERM,
    signal_hook::consts::SIGHUP,
];

/// A flag set by [`STOP_SIGNALS`]; a second one ends the process (exit 130).
pub fn stop_flag() -> Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in STOP_SIGNALS {
        // First the shutdown (it sees the flag before this signal sets it).
        signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&stop))
            .context("installing the stop-signal handler")?;
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .context("installing the stop-signal handler")?;
    }
    Ok(stop)
}
