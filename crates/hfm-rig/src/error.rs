//! The errors of the rig crate.

use crate::mocap::MocapError;
use hfm_protocol::AckStatus;

/// Errors of the rig crate's serial, virtual-rig and loop code.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    /// Serial / pty / log I/O.
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
    /// Serial port setup.
    #[error("serial port: {0}")]
    Serial(#[from] serialport::Error),
    /// Motion capture.
    #[error(transparent)]
    Mocap(#[from] MocapError),
    /// The simulator of the virtual rig.
    #[error("simulator: {0}")]
    Sim(#[from] hfm_core::Error),
    /// A bad option.
    #[error("bad rig option: {0}")]
    Config(String),
    /// No usable mocap frame for longer than the timeout.
    #[error("mocap timeout: no TCP frame for {waited_ms:.1} ms (limit {limit_ms:.1} ms)")]
    MocapTimeout {
        /// Time since the last frame, ms.
        waited_ms: f64,
        /// The limit, ms.
        limit_ms: f64,
    },
    /// Datagrams from a second mocap sender: another rig, a replay or a
    /// second bridge is sending to the host's port.
    #[error(
        "a second mocap sender: the run is locked to {locked}, and {count} datagrams came \
         from {other} (another `hfm rig virtual`, a replay or a second bridge sending to this \
         port?)"
    )]
    ForeignMocap {
        /// Datagrams from other senders.
        count: u64,
        /// The sender the run is locked to.
        locked: crate::mocap::MocapSender,
        /// The first other sender.
        other: crate::mocap::MocapSender,
    },
    /// The measured TCP left the plausibility monitor's bound around the
    /// model's prediction.
    #[error(
        "implausible motion: at t = {t:.3} s the measured TCP was {:.1} mm from the model's \
         prediction under the commanded torque, beyond the bound {:.1} mm for {ticks} ticks (a \
         chain not at its start state when the run began, a wrong body, a slipped marker, a \
         stuck motor, or a model wrong by more than the stated error)",
        deviation * 1e3,
        bound * 1e3
    )]
    Implausible {
        /// Time of the tick, s.
        t: f64,
        /// Distance of the measured TCP from the prediction, m.
        deviation: f64,
        /// The bound, m.
        bound: f64,
        /// Consecutive ticks beyond it.
        ticks: u32,
    },
    /// The TCP left the allowed radius band.
    #[error("TCP radius {r:.4} m outside [{min:.4}, {max:.4}] m")]
    RadiusLimit {
        /// Measured radius, m.
        r: f64,
        /// Lower limit, m.
        min: f64,
        /// Upper limit, m.
        max: f64,
    },
    /// No ack from the board for too many ticks.
    #[error("board stopped acknowledging: no ack for {ticks} ticks")]
    AckTimeout {
        /// Consecutive ticks without any ack.
        ticks: u32,
    },
    /// The board refused a command.
    #[error("board refused {command}: {status:?}")]
    Refused {
        /// The command.
        command: &'static str,
        /// The ack status.
        status: AckStatus,
    },
    /// A stop was requested (Ctrl-C).
    #[error("interrupted: stop requested (Ctrl-C); torque 0 and Disable sent")]
    Interrupted,
    /// The base markers do not define a frame.
    #[error("mocap frame: {0}")]
    Frame(#[from] crate::mocap::FrameError),
}

impl RigError {
    /// [`RigError::MocapTimeout`] after `waited` against `limit`.
    pub fn mocap_timeout(waited: std::time::Duration, limit: std::time::Duration) -> Self {
        Self::MocapTimeout {
            waited_ms: waited.as_secs_f64() * 1e3,
            limit_ms: limit.as_secs_f64() * 1e3,
        }
    }
}
