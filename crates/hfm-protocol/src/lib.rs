//! Serial protocol between the hfm host and the motor board (Arduino DUE + H-bridge).
//!
//! A frame is a COBS-encoded payload followed by a `0x00` delimiter. The payload is
//!
//! ```text
//! [version u8][type u8][seq u16 LE][body ...][CRC-16/CCITT-FALSE u16 LE over version..body]
//! ```
//!
//! `no_std`, no allocation: [`encode`] writes into a caller buffer, [`Decoder`] holds a
//! fixed buffer. The byte layouts and the watchdog/safety rules are in `docs/protocol.md`.
//!
//! ```
//! use hfm_protocol::{encode, Decoder, Frame, Message, MAX_FRAME_LEN};
//!
//! let mut wire = [0u8; MAX_FRAME_LEN];
//! let n = encode(&Message::SetTorque { torque_uNm: 1500 }, 1, &mut wire).unwrap();
//! assert_eq!(wire[n - 1], 0x00);
//!
//! let mut decoder: Decoder = Decoder::new();
//! let frames: Vec<Frame> = decoder.feed(&wire[..n]).collect();
//! assert_eq!(frames, [Frame { seq: 1, message: Message::SetTorque { torque_uNm: 1500 } }]);
//! assert_eq!(decoder.counters().frames_ok, 1);
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

#[cfg(any(test, feature = "std"))]
extern crate std;

pub mod board;
pub mod cobs;
mod crc;
mod decoder;
mod message;

pub use crc::crc16;
pub use decoder::{Counters, Decoder, Frames};
pub use message::{msg_type, AckStatus, BodyError, Fault, Message, MAX_BODY_LEN};

/// Protocol version carried in every payload.
pub const VERSION: u8 = 2;
/// Payload header: version, type, sequence.
pub const HEADER_LEN: usize = 4;
/// CRC trailer length.
pub const CRC_LEN: usize = 2;
/// Smallest payload (empty body).
pub const MIN_PAYLOAD_LEN: usize = HEADER_LEN + CRC_LEN;
/// Largest payload (largest body).
pub const MAX_PAYLOAD_LEN: usize = HEADER_LEN + MAX_BODY_LEN + CRC_LEN;
/// Largest COBS-encoded payload, without the delimiter: the default [`Decoder`] buffer.
pub const MAX_ENCODED_LEN: usize = cobs::max_encoded_len(MAX_PAYLOAD_LEN);
/// Largest frame on the wire, delimiter included: a sufficient [`encode`] buffer.
pub const MAX_FRAME_LEN: usize = MAX_ENCODED_LEN + 1;
/// Frame delimiter.
pub const DELIMITER: u8 = 0x00;
/// Board watchdog period until `ConfigureLimits` changes it, ms.
pub const DEFAULT_WATCHDOG_MS: u16 = 50;

/// A decoded, verified frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Frame {
    /// Sender's sequence number.
    pub seq: u16,
    /// The message.
    pub message: Message,
}

/// [`encode`] failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncodeError {
    /// The output buffer is too short; `needed` bytes are required.
    BufferTooSmall {
        /// Required length, delimiter included.
        needed: usize,
    },
}

impl core::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::BufferTooSmall { needed } => {
                write!(f, "output buffer too small: {needed} bytes needed")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for EncodeError {}

/// Builds the unencoded payload (header, body, CRC) into `out`; returns its length.
pub fn encode_payload(message: &Message, seq: u16, out: &mut [u8; MAX_PAYLOAD_LEN]) -> usize {
    out[0] = VERSION;
    out[1] = message.type_code();
    out[2..4].copy_from_slice(&seq.to_le_bytes());
    let body = message.write_body(&mut out[HEADER_LEN..HEADER_LEN + MAX_BODY_LEN]);
    let n = HEADER_LEN + body;
    let crc = crc16(&out[..n]);
    out[n..n + CRC_LEN].copy_from_slice(&crc.to_le_bytes());
    n + CRC_LEN
}

/// Encodes `message` with sequence number `seq` as a complete frame (COBS data and the
/// trailing `0x00`) into `out`; returns the number of bytes written. `out` of
/// [`MAX_FRAME_LEN`] bytes always suffices. On error `out` is unchanged.
pub fn encode(message: &Message, seq: u16, out: &mut [u8]) -> Result<usize, EncodeError> {
    let mut payload = [0u8; MAX_PAYLOAD_LEN];
    let len = encode_payload(message, seq, &mut payload);
    let payload = &payload[..len];
    let needed = cobs::encoded_len(payload) + 1;
    if out.len() < needed {
        return Err(EncodeError::BufferTooSmall { needed });
    }
    let n = cobs::encode(payload, out).ok_or(EncodeError::BufferTooSmall { needed })?;
    out[n] = DELIMITER;
    Ok(n + 1)
}

/// Why a frame was dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// The COBS data was malformed.
    Cobs,
    /// The frame did not fit the decoder buffer.
    TooLong,
    /// The payload is shorter than header + CRC, or the body length does not match the type.
    BadLength,
    /// The CRC did not match.
    Crc,
    /// The version byte is not [`VERSION`].
    BadVersion,
    /// The message type is not defined.
    UnknownType,
    /// A field holds an undefined value (see [`BodyError::BadValue`]).
    BadValue,
    /// The sequence number is not newer than the last accepted one.
    OutOfOrder,
}

/// A dropped frame: the reason, and the sender's sequence number when the header was
/// intact (CRC passed), so the board can answer `Ack { status: BadMessage }`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DecodeError {
    /// Reason.
    pub kind: ErrorKind,
    /// Sequence number from a CRC-verified header, else `None`.
    pub seq: Option<u16>,
}

impl core::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "frame dropped: {:?}", self.kind)?;
        if let Some(seq) = self.seq {
            write!(f, " (seq {seq})")?;
        }
        Ok(())
    }
}

#[cfg(feature = "std")]
impl std::error::Error for DecodeError {}

/// Verifies and parses an unencoded payload (after COBS decoding). Does not check the
/// sequence order; [`Decoder`] does.
pub fn decode_payload(payload: &[u8]) -> Result<Frame, DecodeError> {
    let err = |kind, seq| DecodeError { kind, seq };
    if payload.len() < MIN_PAYLOAD_LEN {
        return Err(err(ErrorKind::BadLength, None));
    }
    let (data, crc) = payload.split_at(payload.len() - CRC_LEN);
    if crc16(data) != u16::from_le_bytes([crc[0], crc[1]]) {
        return Err(err(ErrorKind::Crc, None));
    }
    let seq = u16::from_le_bytes([data[2], data[3]]);
    if data[0] != VERSION {
        return Err(err(ErrorKind::BadVersion, Some(seq)));
    }
    let message = Message::parse(data[1], &data[HEADER_LEN..]).map_err(|e| {
        let kind = match e {
            BodyError::UnknownType => ErrorKind::UnknownType,
            BodyError::BadLength => ErrorKind::BadLength,
            BodyError::BadValue => ErrorKind::BadValue,
        };
        err(kind, Some(seq))
    })?;
    Ok(Frame { seq, message })
}

#[cfg(test)]
mod tests;
