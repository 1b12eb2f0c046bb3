//! Motion-capture input: frames of the TCP and base-plate markers from a
//! live UDP stream ([`UdpMocap`]) or a recording ([`ReplayMocap`]), and the
//! transform into the model frame ([`FrameTransform`]).
//!
//! Every source yields [`MocapFrame`]s: a frame number, the source's
//! timestamp and four marker slots ([`TCP`], [`BASE1`], [`BASE2`], [`BASE3`]),
//! positions in metres in the mocap frame, `None` where a marker is occluded.

mod datagram;
mod replay;
mod udp;

pub use self::datagram::{
    encode_datagram, parse_datagram, Datagram, DatagramError, DATAGRAM_LEN, VERSION,
};
pub use self::replay::ReplayMocap;
pub use self::udp::{UdpMocap, UdpMocapSender, UdpStats};
pub use hfm_core::frame::{FrameError, FrameTransform, MIN_BASE_SEPARATION};

use std::net::SocketAddr;
use std::time::Duration;

/// Number of marker slots in a frame.
pub const MARKER_SLOTS: usize = 4;
/// Slot of the tip (TCP) marker.
pub const TCP: usize = 0;
/// Slot of base-plate marker 1: on the motor axis, the model origin.
pub const BASE1: usize = 1;
/// Slot of base-plate marker 2: on the model's +x axis seen from [`BASE1`].
pub const BASE2: usize = 2;
/// Slot of base-plate marker 3: off the BASE1-BASE2 line, on its +y side.
pub const BASE3: usize = 3;

/// One motion-capture frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MocapFrame {
    /// Frame number of the source (increasing).
    pub frame: u64,
    /// Timestamp on the source's clock (s).
    pub t: f64,
    /// Marker positions `[x, y, z]` (m, mocap frame) by slot ([`TCP`],
    /// [`BASE1`], [`BASE2`], [`BASE3`]); `None` = occluded / not tracked.
    pub markers: [Option<[f64; 3]>; MARKER_SLOTS],
}

impl MocapFrame {
    /// The TCP position, if seen.
    pub fn tcp(&self) -> Option<[f64; 3]> {
        self.markers[TCP]
    }

    /// The three base markers, if all are seen.
    pub fn base_markers(&self) -> Option<[[f64; 3]; 3]> {
        Some([
            self.markers[BASE1]?,
            self.markers[BASE2]?,
            self.markers[BASE3]?,
        ])
    }

    /// The model frame from this frame's base markers
    /// ([`FrameTransform::from_base_markers`]: origin BASE1, +x towards
    /// BASE2, BASE3 on the +y side).
    pub fn frame_transform(&self) -> Result<FrameTransform, FrameError> {
        let get = |slot: usize| self.markers[slot].ok_or(FrameError::Occluded(slot));
        FrameTransform::from_base_markers(get(BASE1)?, get(BASE2)?, get(BASE3)?)
    }
}

/// Errors of a motion-capture source. A source stays usable after an error
/// (a malformed datagram, say): call [`MocapSource::next_frame`] again.
#[derive(Debug, thiserror::Error)]
pub enum MocapError {
    /// Socket error.
    #[error("mocap socket: {0}")]
    Io(#[from] std::io::Error),
    /// A datagram that is not a valid frame.
    #[error("mocap datagram: {0}")]
    Datagram(#[from] DatagramError),
    /// A marker label not in the recording.
    #[error("marker `{label}` not in the recording (markers: {available})")]
    UnknownMarker {
        /// The label asked for.
        label: String,
        /// The recording's labels, comma separated.
        available: String,
    },
    /// A replay speed that is not positive.
    #[error("replay speed must be > 0 (f64::INFINITY = as fast as possible), got {0}")]
    BadSpeed(f64),
}

/// A mocap sender: where its datagrams come from and the stream id they
/// carry (`None`: not known yet, or a datagram that did not parse).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MocapSender {
    /// Source address and port of the datagrams.
    pub addr: SocketAddr,
    /// Their stream id.
    pub stream: Option<u64>,
}

impl std::fmt::Display for MocapSender {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.stream {
            Some(s) => write!(f, "{} (stream {s:016x})", self.addr),
            None => write!(f, "{}", self.addr),
        }
    }
}

/// Datagrams a live source dropped because they came from another sender
/// than the one it is locked to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ForeignDatagrams {
    /// How many so far.
    pub count: u64,
    /// The sender the source is locked to.
    pub locked: MocapSender,
    /// The first other sender heard.
    pub first: MocapSender,
}

/// A stream of motion-capture frames.
pub trait MocapSource {
    /// The next frame, waiting at most `timeout`; `Ok(None)` if none came in
    /// time (or the source is [finished](Self::is_finished)).
    fn next_frame(&mut self, timeout: Duration) -> Result<Option<MocapFrame>, MocapError>;

    /// Whether the source will yield no more frames (end of a replay).
    /// A live source never finishes.
    fn is_finished(&self) -> bool {
        false
    }

    /// The newest frame available now, without waiting: takes every frame
    /// that is ready (`next_frame(Duration::ZERO)` until `None`) and returns
    /// the last. A loop slower than the source uses this to stay current.
    fn latest(&mut self) -> Result<Option<MocapFrame>, MocapError> {
        let mut last = None;
        while let Some(f) = self.next_frame(Duration::ZERO)? {
            last = Some(f);
        }
        Ok(last)
    }

    /// Datagrams dropped because another sender sent them (a live source
    /// locked to one sender); `None` if there were none (or the source has
    /// a single sender by construction, as a replay).
    fn foreign(&self) -> Option<ForeignDatagrams> {
        None
    }

    /// The sender a live source is locked to (`None`: none heard yet, or
    /// not a live source).
    fn sender(&self) -> Option<MocapSender> {
        None
    }
}

impl<S: MocapSource + ?Sized> MocapSource for Box<S> {
    fn next_frame(&mut self, timeout: Duration) -> Result<Option<MocapFrame>, MocapError> {
        (**self).next_frame(timeout)
    }
    fn is_finished(&self) -> bool {
        (**self).is_finished()
    }
    fn latest(&mut self) -> Result<Option<MocapFrame>, MocapError> {
        (**self).latest()
    }
    fn foreign(&self) -> Option<ForeignDatagrams> {
        (**self).foreign()
    }
    fn sender(&self) -> Option<MocapSender> {
        (**self).sender()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_occluded_base_marker_is_named() {
        let (b1, b2) = ([0.0, 0.0, 0.0], [0.1, 0.0, 0.0]);
        let frame = MocapFrame {
            markers: [None, Some(b1), Some(b2), None],
            ..MocapFrame::default()
        };
        assert_eq!(frame.frame_transform(), Err(FrameError::Occluded(BASE3)));
        let seen = MocapFrame {
            markers: [None, Some(b1), Some(b2), Some([0.0, 0.1, 0.0])],
            ..MocapFrame::default()
        };
        assert_eq!(
            seen.frame_transform(),
            Ok(FrameTransform::new(0.0, [0.0, 0.0]))
        );
    }
}
