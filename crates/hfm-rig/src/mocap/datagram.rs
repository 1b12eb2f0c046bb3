//! The UDP datagram of one frame (layout in `docs/mocap.md`), version 2:
//!
//! | offset | size | field                                              |
//! |-------:|-----:|----------------------------------------------------|
//! | 0      | 4    | magic `HFMM`                                       |
//! | 4      | 1    | version (`2`)                                      |
//! | 5      | 1    | flags: bit k = marker slot k valid; bits 4-7 = 0   |
//! | 6      | 1    | marker count (`4`: TCP, BASE1, BASE2, BASE3)       |
//! | 7      | 1    | reserved (`0`, ignored)                            |
//! | 8      | 8    | stream id, u64 LE (chosen by the sender at start, not 0) |
//! | 16     | 8    | frame number, u64 LE                               |
//! | 24     | 8    | timestamp (s), f64 LE                              |
//! | 32     | 96   | 4 x (x, y, z) f64 LE (m); NaN in an invalid slot   |
//!
//! 128 bytes in all. Version 1 (120 bytes, no stream id) is refused with
//! [`DatagramError::OldVersion`]: a receiver could not tell two senders apart.

use super::{MocapFrame, MARKER_SLOTS};

/// The magic bytes opening every datagram.
pub const MAGIC: [u8; 4] = *b"HFMM";
/// The datagram version this crate writes and reads.
pub const VERSION: u8 = 2;
/// Bytes before the marker coordinates.
const HEADER_LEN: usize = 32;
/// Length of a datagram (bytes).
pub const DATAGRAM_LEN: usize = HEADER_LEN + MARKER_SLOTS * 3 * 8;

/// A parsed datagram: the sender's stream and the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Datagram {
    /// The stream id the sender chose when it started (never 0).
    pub stream: u64,
    /// The frame.
    pub frame: MocapFrame,
}

/// Why a datagram is not a valid frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DatagramError {
    /// The first four bytes are not `HFMM`.
    #[error("bad magic {0:02x?} (expected \"HFMM\")")]
    BadMagic([u8; 4]),
    /// A version other than [`VERSION`].
    #[error("unsupported version {0} (expected {VERSION})")]
    BadVersion(u8),
    /// Version 1: a sender older than this receiver.
    #[error(
        "version 1 datagram from a sender older than this host: version {VERSION} adds the \
         sender's stream id, without which two senders cannot be told apart; update the \
         bridge (docs/mocap.md)"
    )]
    OldVersion,
    /// A stream id of 0 (reserved: a sender must choose one).
    #[error("stream id 0 (a sender picks a non-zero id when it starts)")]
    NoStream,
    /// The wrong number of bytes.
    #[error("datagram of {got} bytes (expected {expected})")]
    BadLength {
        /// Bytes expected.
        expected: usize,
        /// Bytes received.
        got: usize,
    },
    /// A marker count other than 4.
    #[error("marker count {0} (expected {MARKER_SLOTS})")]
    BadMarkerCount(u8),
    /// Flag bits set beyond the marker slots.
    #[error("reserved flag bits set: {0:#04x}")]
    BadFlags(u8),
    /// A non-finite timestamp or coordinate of a valid marker.
    #[error("non-finite {0}")]
    NonFinite(&'static str),
}

/// Encode a frame of stream `stream` as a datagram of [`DATAGRAM_LEN`]
/// bytes. An occluded slot (or one with a non-finite coordinate) is sent
/// invalid, coordinates NaN.
pub fn encode_datagram(stream: u64, frame: &MocapFrame) -> [u8; DATAGRAM_LEN] {
    let mut buf = [0u8; DATAGRAM_LEN];
    buf[0..4].copy_from_slice(&MAGIC);
    buf[4] = VERSION;
    buf[6] = MARKER_SLOTS as u8;
    buf[8..16].copy_from_slice(&stream.to_le_bytes());
    buf[16..24].copy_from_slice(&frame.frame.to_le_bytes());
    buf[24..32].copy_from_slice(&frame.t.to_le_bytes());
    let mut flags = 0u8;
    for (k, m) in frame.markers.iter().enumerate() {
        let p = m
            .filter(|p| p.iter().all(|v| v.is_finite()))
            .inspect(|_| flags |= 1 << k)
            .unwrap_or([f64::NAN; 3]);
        for (j, v) in p.iter().enumerate() {
            let at = HEADER_LEN + (3 * k + j) * 8;
            buf[at..at + 8].copy_from_slice(&v.to_le_bytes());
        }
    }
    buf[5] = flags;
    buf
}

fn u64_at(buf: &[u8], at: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&buf[at..at + 8]);
    u64::from_le_bytes(b)
}

fn f64_at(buf: &[u8], at: usize) -> f64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&buf[at..at + 8]);
    f64::from_le_bytes(b)
}

/// Parse a datagram; checks, in order: length of the fixed header, magic,
/// version, marker count, total length, flags, stream id, finiteness.
pub fn parse_datagram(buf: &[u8]) -> Result<Datagram, DatagramError> {
    if buf.len() < 8 {
        return Err(DatagramError::BadLength {
            expected: DATAGRAM_LEN,
            got: buf.len(),
        });
    }
    let magic = [buf[0], buf[1], buf[2], buf[3]];
    if magic != MAGIC {
        return Err(DatagramError::BadMagic(magic));
    }
    match buf[4] {
        VERSION => {}
        1 => return Err(DatagramError::OldVersion),
        v => return Err(DatagramError::BadVersion(v)),
    }
    if usize::from(buf[6]) != MARKER_SLOTS {
        return Err(DatagramError::BadMarkerCount(buf[6]));
    }
    if buf.len() != DATAGRAM_LEN {
        return Err(DatagramError::BadLength {
            expected: DATAGRAM_LEN,
            got: buf.len(),
        });
    }
    let flags = buf[5];
    if flags >> MARKER_SLOTS != 0 {
        return Err(DatagramError::BadFlags(flags));
    }
    let stream = u64_at(buf, 8);
    if stream == 0 {
        return Err(DatagramError::NoStream);
    }
    let frame_no = u64_at(buf, 16);
    let t = f64_at(buf, 24);
    if !t.is_finite() {
        return Err(DatagramError::NonFinite("timestamp"));
    }
    let mut markers = [None; MARKER_SLOTS];
    for (k, m) in markers.iter_mut().enumerate() {
        if flags & (1 << k) == 0 {
            continue;
        }
        let p: [f64; 3] = std::array::from_fn(|j| f64_at(buf, HEADER_LEN + (3 * k + j) * 8));
        if !p.iter().all(|v| v.is_finite()) {
            return Err(DatagramError::NonFinite("marker coordinate"));
        }
        *m = Some(p);
    }
    Ok(Datagram {
        stream,
        frame: MocapFrame {
            frame: frame_no,
            t,
            markers,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const STREAM: u64 = 0x1122_3344_5566_7788;

    fn sample() -> MocapFrame {
        MocapFrame {
            frame: 0x0102_0304_0506_0708,
            t: 12.345,
            markers: [
                Some([0.1, -0.2, 0.003]),
                None,
                Some([-1.5e-3, 2.0, 0.0]),
                Some([f64::MIN_POSITIVE, -0.0, 1e6]),
            ],
        }
    }

    fn parsed() -> Datagram {
        Datagram {
            stream: STREAM,
            frame: sample(),
        }
    }

    #[test]
    fn round_trip_and_layout() {
        let f = sample();
        let buf = encode_datagram(STREAM, &f);
        assert_eq!(buf.len(), 128);
        assert_eq!(&buf[0..4], b"HFMM");
        assert_eq!(buf[4], 2);
        assert_eq!(buf[5], 0b1101);
        assert_eq!(buf[6], 4);
        assert_eq!(buf[7], 0);
        assert_eq!(buf[8..16], [0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11]);
        assert_eq!(buf[16..24], [8, 7, 6, 5, 4, 3, 2, 1]);
        assert_eq!(buf[24..32], 12.345f64.to_le_bytes());
        assert_eq!(buf[32..40], 0.1f64.to_le_bytes());
        assert!(f64_at(&buf, 32 + 24).is_nan());
        let back = parse_datagram(&buf).unwrap();
        assert_eq!(back, parsed());
        assert_eq!(
            back.frame.markers[3].unwrap()[1].to_bits(),
            (-0.0f64).to_bits()
        );
    }

    #[test]
    fn non_finite_marker_is_sent_invalid() {
        let mut f = sample();
        f.markers[0] = Some([f64::NAN, 0.0, 0.0]);
        let back = parse_datagram(&encode_datagram(STREAM, &f)).unwrap();
        assert_eq!(back.frame.markers[0], None);
    }

    #[test]
    fn a_version_1_datagram_is_refused_as_old() {
        // Version 1: 120 bytes, the frame number at 8, no stream id.
        let mut v1 = [0u8; 120];
        v1[0..4].copy_from_slice(b"HFMM");
        v1[4] = 1;
        v1[5] = 0b0001;
        v1[6] = 4;
        let e = parse_datagram(&v1).unwrap_err();
        assert_eq!(e, DatagramError::OldVersion);
        let text = e.to_string();
        assert!(
            text.contains("version 1") && text.contains("stream id"),
            "{text}"
        );
    }

    #[test]
    fn bad_datagrams_rejected() {
        let good = encode_datagram(STREAM, &sample());
        let with = |at: usize, v: u8| {
            let mut b = good;
            b[at] = v;
            b
        };
        assert_eq!(
            parse_datagram(&with(0, b'X')),
            Err(DatagramError::BadMagic(*b"XFMM"))
        );
        assert_eq!(
            parse_datagram(&with(4, 3)),
            Err(DatagramError::BadVersion(3))
        );
        assert_eq!(
            parse_datagram(&with(6, 3)),
            Err(DatagramError::BadMarkerCount(3))
        );
        assert_eq!(
            parse_datagram(&with(5, 0x10)),
            Err(DatagramError::BadFlags(0x10))
        );
        assert_eq!(
            parse_datagram(&good[..127]),
            Err(DatagramError::BadLength {
                expected: 128,
                got: 127
            })
        );
        let mut long = good.to_vec();
        long.push(0);
        assert_eq!(
            parse_datagram(&long),
            Err(DatagramError::BadLength {
                expected: 128,
                got: 129
            })
        );
        assert_eq!(
            parse_datagram(&good[..3]),
            Err(DatagramError::BadLength {
                expected: 128,
                got: 3
            })
        );
        assert_eq!(
            parse_datagram(b""),
            Err(DatagramError::BadLength {
                expected: 128,
                got: 0
            })
        );
        let mut b = good;
        b[8..16].fill(0);
        assert_eq!(parse_datagram(&b), Err(DatagramError::NoStream));
        // Reserved byte is ignored.
        assert_eq!(parse_datagram(&with(7, 0xff)).unwrap(), parsed());
        // NaN timestamp, NaN in a valid slot.
        let mut b = good;
        b[24..32].copy_from_slice(&f64::NAN.to_le_bytes());
        assert_eq!(
            parse_datagram(&b),
            Err(DatagramError::NonFinite("timestamp"))
        );
        let mut b = good;
        b[32..40].copy_from_slice(&f64::INFINITY.to_le_bytes());
        assert_eq!(
            parse_datagram(&b),
            Err(DatagramError::NonFinite("marker coordinate"))
        );
        // Garbage in an invalid slot is ignored.
        let mut b = good;
        b[56..64].copy_from_slice(&f64::INFINITY.to_le_bytes());
        assert_eq!(parse_datagram(&b).unwrap(), parsed());
    }
}
