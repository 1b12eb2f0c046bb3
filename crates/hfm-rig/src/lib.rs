//! # hfm-rig
//!
//! The physical rig of **hfm**: a single motor swinging a chain of passive
//! links, observed by a motion-capture system (Vicon, 1000 Hz) that streams
//! the tip (TCP) marker and three base-plate markers to the host's 250 Hz
//! loop.
//!
//! The serial link to the motor board ([`board`], `docs/protocol.md`), a
//! virtual board + mocap for tests and demos ([`virtual_rig`]), and the host's
//! real-time loop with its safety stops ([`run`]); see `docs/rig.md`.
//!
//! The motion-capture input ([`mocap`]): the frame type, a
//! [`MocapSource`] trait, a UDP source and sender speaking the datagram format
//! of `docs/mocap.md`, a replay source over an [`hfm_io::Recording`], and the
//! mocap-to-model [`FrameTransform`]. No async runtime: plain
//! [`std::net::UdpSocket`] and threads.
//!
//! ```
//! use hfm_rig::{encode_datagram, parse_datagram, FrameTransform, MocapFrame};
//! let f = MocapFrame { frame: 7, t: 0.007, markers: [Some([0.31, -0.30, 0.0]), None, None, None] };
//! // Every datagram carries its sender's stream id (here 42).
//! let d = parse_datagram(&encode_datagram(42, &f)).unwrap();
//! assert_eq!((d.stream, d.frame), (42, f));
//! // Base plate: BASE1 on the motor axis at (0.31, -0.12), BASE2 along the model's +x.
//! let tf = FrameTransform::from_base_markers([0.31, -0.12, 0.0], [0.41, -0.12, 0.0], [0.31, 0.0, 0.0]).unwrap();
//! let [x, y] = tf.to_model(f.tcp().unwrap());
//! assert!(x.abs() < 1e-12 && (y + 0.18).abs() < 1e-12);
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod board;
pub mod claim;
pub mod error;
pub mod mocap;
pub mod run;
pub mod summary;
pub mod virtual_rig;

pub use board::{open_serial, BoardLink, BoardStatus, BoardTelemetry, LinkStats};
pub use claim::{ClaimError, TargetClaim};
pub use error::RigError;
pub use run::{max_rate_for_baud, RigConfig, RigLoop, DEFAULT_MAX_FOREIGN, LOG_HEADER, MAX_RATE};
pub use summary::{RigSummary, JITTER_BINS, JITTER_BIN_US};
pub use virtual_rig::{Corruption, RigState, VirtualRig, VirtualRigConfig};

pub use mocap::{
    encode_datagram, parse_datagram, Datagram, DatagramError, ForeignDatagrams, FrameError,
    FrameTransform, MocapError, MocapFrame, MocapSender, MocapSource, ReplayMocap, UdpMocap,
    UdpMocapSender, UdpStats, BASE1, BASE2, BASE3, DATAGRAM_LEN, MARKER_SLOTS, TCP,
};
