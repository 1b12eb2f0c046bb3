//! Streaming frame decoder with a fixed buffer.

use crate::{cobs, decode_payload, DecodeError, ErrorKind, Frame, DELIMITER, MAX_ENCODED_LEN};

/// Error and success counts of a [`Decoder`]. Counters wrap at `u32::MAX`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Frames returned.
    pub frames_ok: u32,
    /// CRC mismatches.
    pub crc_errors: u32,
    /// Malformed COBS data.
    pub cobs_errors: u32,
    /// Frames longer than the decoder buffer.
    pub too_long: u32,
    /// Intact frames of an undefined message type.
    pub unknown_type: u32,
    /// Payloads shorter than header + CRC, or with a body length not matching the type.
    pub bad_length: u32,
    /// Intact frames of another protocol version.
    pub bad_version: u32,
    /// Intact frames with an undefined field value (bool not 0/1, unknown status/fault).
    pub bad_value: u32,
    /// Intact frames whose sequence number was not newer than the last accepted one.
    pub out_of_order: u32,
}

impl Counters {
    /// Sum of all error counters.
    pub const fn errors(&self) -> u32 {
        self.crc_errors
            .wrapping_add(self.cobs_errors)
            .wrapping_add(self.too_long)
            .wrapping_add(self.unknown_type)
            .wrapping_add(self.bad_length)
            .wrapping_add(self.bad_version)
            .wrapping_add(self.bad_value)
            .wrapping_add(self.out_of_order)
    }

    fn count(&mut self, kind: ErrorKind) {
        let c = match kind {
            ErrorKind::Cobs => &mut self.cobs_errors,
            ErrorKind::TooLong => &mut self.too_long,
            ErrorKind::BadLength => &mut self.bad_length,
            ErrorKind::Crc => &mut self.crc_errors,
            ErrorKind::BadVersion => &mut self.bad_version,
            ErrorKind::UnknownType => &mut self.unknown_type,
            ErrorKind::BadValue => &mut self.bad_value,
            ErrorKind::OutOfOrder => &mut self.out_of_order,
        };
        *c = c.wrapping_add(1);
    }
}

/// Streaming decoder. `N` is the buffer size for the COBS data of one frame (delimiter
/// excluded); the default [`MAX_ENCODED_LEN`] holds every defined message.
///
/// Bytes are accumulated until a `0x00`; the frame is then decoded and verified. Bad
/// frames are counted in [`Counters`] and dropped; the decoder restarts after every
/// `0x00`, so it resynchronizes at the next delimiter after any error. Empty frames (two
/// `0x00` in a row) are ignored without counting: a sender may prefix a frame with `0x00`
/// to flush line noise. A frame is accepted only if its sequence number is newer than the
/// last accepted one (`(seq - last) as i16 > 0`, wrapping); the first frame after
/// construction or [`Decoder::reset_sequence`] is always newer.
#[derive(Debug, Clone)]
pub struct Decoder<const N: usize = MAX_ENCODED_LEN> {
    buf: [u8; N],
    len: usize,
    overflow: bool,
    last_seq: Option<u16>,
    counters: Counters,
}

impl<const N: usize> Default for Decoder<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Decoder<N> {
    /// An empty decoder that accepts any first sequence number.
    pub const fn new() -> Self {
        Self {
            buf: [0; N],
            len: 0,
            overflow: false,
            last_seq: None,
            counters: Counters {
                frames_ok: 0,
                crc_errors: 0,
                cobs_errors: 0,
                too_long: 0,
                unknown_type: 0,
                bad_length: 0,
                bad_version: 0,
                bad_value: 0,
                out_of_order: 0,
            },
        }
    }

    /// Feeds one byte; returns a frame when this byte completes a valid one.
    pub fn push(&mut self, byte: u8) -> Option<Frame> {
        self.push_result(byte)?.ok()
    }

    /// Feeds one byte; at a delimiter ending a non-empty frame, returns the frame or why it
    /// was dropped (already counted). Firmware uses the error's `seq` to answer
    /// `Ack { status: BadMessage }`.
    pub fn push_result(&mut self, byte: u8) -> Option<Result<Frame, DecodeError>> {
        if byte != DELIMITER {
            if self.len < N {
                self.buf[self.len] = byte;
                self.len += 1;
            } else {
                self.overflow = true;
            }
            return None;
        }
        let len = core::mem::replace(&mut self.len, 0);
        let overflow = core::mem::replace(&mut self.overflow, false);
        if len == 0 && !overflow {
            return None;
        }
        let result = self.finish(len, overflow);
        match result {
            Ok(_) => self.counters.frames_ok = self.counters.frames_ok.wrapping_add(1),
            Err(e) => self.counters.count(e.kind),
        }
        Some(result)
    }

    fn finish(&mut self, len: usize, overflow: bool) -> Result<Frame, DecodeError> {
        if overflow {
            return Err(DecodeError {
                kind: ErrorKind::TooLong,
                seq: None,
            });
        }
        let buf = &mut self.buf[..len];
        let n = cobs::decode_in_place(buf).map_err(|_| DecodeError {
            kind: ErrorKind::Cobs,
            seq: None,
        })?;
        let frame = decode_payload(&buf[..n])?;
        if let Some(last) = self.last_seq {
            if (frame.seq.wrapping_sub(last) as i16) <= 0 {
                return Err(DecodeError {
                    kind: ErrorKind::OutOfOrder,
                    seq: Some(frame.seq),
                });
            }
        }
        self.last_seq = Some(frame.seq);
        Ok(frame)
    }

    /// Iterates over the frames completed by `bytes`. Bytes are consumed as the iterator
    /// advances; if it is dropped early, [`Frames::remainder`] tells what was not fed.
    pub fn feed<'d, 'b>(&'d mut self, bytes: &'b [u8]) -> Frames<'d, 'b, N> {
        Frames {
            decoder: self,
            bytes,
        }
    }

    /// Counts so far.
    pub const fn counters(&self) -> &Counters {
        &self.counters
    }

    /// Zeroes the counters.
    pub fn reset_counters(&mut self) {
        self.counters = Counters::default();
    }

    /// Sequence number of the last accepted frame.
    pub const fn last_seq(&self) -> Option<u16> {
        self.last_seq
    }

    /// Forgets the last accepted sequence number: the next intact frame is accepted
    /// whatever its number (a new session).
    pub fn reset_sequence(&mut self) {
        self.last_seq = None;
    }

    /// Drops a partial frame and forgets the sequence number; counters are kept.
    pub fn reset(&mut self) {
        self.len = 0;
        self.overflow = false;
        self.last_seq = None;
    }
}

/// Iterator returned by [`Decoder::feed`].
#[derive(Debug)]
#[must_use = "bytes are only decoded while the iterator is advanced"]
pub struct Frames<'d, 'b, const N: usize> {
    decoder: &'d mut Decoder<N>,
    bytes: &'b [u8],
}

impl<'b, const N: usize> Frames<'_, 'b, N> {
    /// Bytes not yet fed to the decoder.
    pub fn remainder(&self) -> &'b [u8] {
        self.bytes
    }
}

impl<const N: usize> Iterator for Frames<'_, '_, N> {
    type Item = Frame;

    fn next(&mut self) -> Option<Frame> {
        while let Some((&b, rest)) = self.bytes.split_first() {
            self.bytes = rest;
            if let Some(frame) = self.decoder.push(b) {
                return Some(frame);
            }
        }
        None
    }
}
