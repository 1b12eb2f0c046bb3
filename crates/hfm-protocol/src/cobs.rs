//! Consistent Overhead Byte Stuffing (Cheshire & Baker 1999).
//!
//! The encoded form contains no `0x00`, so `0x00` can delimit frames. The encoder emits the
//! minimal form: a block that ends exactly at the end of the input after 254 non-zero bytes
//! gets no extra trailing `0x01` code. The decoder accepts both forms.

/// Worst-case encoded length of `n` payload bytes (without the frame delimiter).
pub const fn max_encoded_len(n: usize) -> usize {
    n + n / 254 + 1
}

/// Exact encoded length of `src` (without the frame delimiter).
pub fn encoded_len(src: &[u8]) -> usize {
    let mut len = 1;
    let mut code = 1u8;
    for (i, &b) in src.iter().enumerate() {
        // A data byte, or for a zero the code byte of the next block.
        len += 1;
        if b == 0 {
            code = 1;
        } else {
            code += 1;
            if code == 0xFF && i + 1 < src.len() {
                len += 1;
                code = 1;
            }
        }
    }
    len
}

/// COBS-encodes `src` into `dst` (no delimiter). Returns the encoded length, or `None` if
/// `dst` is shorter than [`encoded_len`]`(src)`; `dst` is then left unchanged.
pub fn encode(src: &[u8], dst: &mut [u8]) -> Option<usize> {
    let len = encoded_len(src);
    let dst = dst.get_mut(..len)?;
    let mut code_idx = 0;
    let mut out = 1;
    let mut code = 1u8;
    for (i, &b) in src.iter().enumerate() {
        if b == 0 {
            dst[code_idx] = code;
            code_idx = out;
            out += 1;
            code = 1;
        } else {
            dst[out] = b;
            out += 1;
            code += 1;
            if code == 0xFF && i + 1 < src.len() {
                dst[code_idx] = code;
                code_idx = out;
                out += 1;
                code = 1;
            }
        }
    }
    dst[code_idx] = code;
    debug_assert_eq!(out, len);
    Some(out)
}

/// COBS decoding failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CobsError {
    /// A `0x00` inside the encoded data.
    ZeroByte,
    /// A code byte points past the end of the data.
    Truncated,
}

/// Decodes `buf` (no delimiter) in place; returns the decoded length. The decoded bytes are
/// `buf[..len]`. An empty input decodes to an empty output.
pub fn decode_in_place(buf: &mut [u8]) -> Result<usize, CobsError> {
    let len = buf.len();
    let mut r = 0;
    let mut w = 0;
    while r < len {
        let code = buf[r];
        if code == 0 {
            return Err(CobsError::ZeroByte);
        }
        r += 1;
        let n = usize::from(code) - 1;
        if r + n > len {
            return Err(CobsError::Truncated);
        }
        if buf[r..r + n].contains(&0) {
            return Err(CobsError::ZeroByte);
        }
        // w < r always (each block reads one code byte, writes at most one zero).
        buf.copy_within(r..r + n, w);
        w += n;
        r += n;
        if code != 0xFF && r < len {
            buf[w] = 0;
            w += 1;
        }
    }
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::vec;
    use std::vec::Vec;

    fn enc(src: &[u8]) -> Vec<u8> {
        let mut dst = vec![0u8; max_encoded_len(src.len())];
        let n = encode(src, &mut dst).unwrap();
        assert_eq!(n, encoded_len(src));
        assert!(n <= max_encoded_len(src.len()));
        dst.truncate(n);
        assert!(!dst.contains(&0), "encoded data holds a zero: {dst:?}");
        dst
    }

    fn dec(src: &[u8]) -> Result<Vec<u8>, CobsError> {
        let mut buf = src.to_vec();
        let n = decode_in_place(&mut buf)?;
        buf.truncate(n);
        Ok(buf)
    }

    fn round_trip(src: &[u8]) -> Vec<u8> {
        let e = enc(src);
        assert_eq!(dec(&e).unwrap(), src);
        e
    }

    #[test]
    fn empty() {
        assert_eq!(round_trip(&[]), [0x01]);
    }

    #[test]
    fn paper_and_wikipedia_examples() {
        assert_eq!(round_trip(&[0x00]), [0x01, 0x01]);
        assert_eq!(round_trip(&[0x00, 0x00]), [0x01, 0x01, 0x01]);
        assert_eq!(round_trip(&[0x00, 0x11, 0x00]), [0x01, 0x02, 0x11, 0x01]);
        assert_eq!(
            round_trip(&[0x11, 0x22, 0x00, 0x33]),
            [0x03, 0x11, 0x22, 0x02, 0x33]
        );
        assert_eq!(
            round_trip(&[0x11, 0x22, 0x33, 0x44]),
            [0x05, 0x11, 0x22, 0x33, 0x44]
        );
        assert_eq!(
            round_trip(&[0x11, 0x00, 0x00, 0x00]),
            [0x02, 0x11, 0x01, 0x01, 0x01]
        );
    }

    #[test]
    fn zeros_everywhere() {
        for n in 0..600 {
            let src = vec![0u8; n];
            let e = round_trip(&src);
            assert_eq!(e, vec![0x01; n + 1]);
        }
    }

    fn nonzero(n: usize, start: u8) -> Vec<u8> {
        (0..n)
            .map(|i| ((i + usize::from(start)) % 255 + 1) as u8)
            .collect()
    }

    #[test]
    fn run_of_254_nonzero() {
        let src = nonzero(254, 0);
        let e = round_trip(&src);
        assert_eq!(e.len(), 255);
        assert_eq!(e[0], 0xFF);
        // The non-minimal form with a trailing 0x01 decodes the same.
        let mut long = e.clone();
        long.push(0x01);
        assert_eq!(dec(&long).unwrap(), src);
        // 254 non-zero bytes then a zero.
        let mut z = src.clone();
        z.push(0);
        let e = round_trip(&z);
        assert_eq!(e.len(), 257);
        assert_eq!(&e[255..], [0x01, 0x01]);
    }

    #[test]
    fn run_of_255_nonzero() {
        let src = nonzero(255, 3);
        let e = round_trip(&src);
        assert_eq!(e.len(), 257);
        assert_eq!(e[0], 0xFF);
        assert_eq!(e[255], 0x02);
    }

    #[test]
    fn mixed_lengths_round_trip() {
        let mut x: u32 = 0x1234_5678;
        for n in 0..1200 {
            let src: Vec<u8> = (0..n)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 17;
                    x ^= x << 5;
                    // Mostly non-zero, to exercise long runs.
                    if x.is_multiple_of(50) {
                        0
                    } else {
                        x as u8 | 1
                    }
                })
                .collect();
            round_trip(&src);
        }
    }

    #[test]
    fn encode_short_buffer() {
        let mut dst = [0xAAu8; 4];
        assert_eq!(encode(&[1, 2, 3, 4], &mut dst), None);
        assert_eq!(dst, [0xAA; 4]);
        assert_eq!(encode(&[1, 2, 3], &mut dst), Some(4));
    }

    #[test]
    fn decode_errors() {
        assert_eq!(dec(&[0x05, 0x11, 0x22]), Err(CobsError::Truncated));
        assert_eq!(dec(&[0x03, 0x00, 0x22]), Err(CobsError::ZeroByte));
        assert_eq!(dec(&[0x00]), Err(CobsError::ZeroByte));
        assert_eq!(dec(&[0xFF]), Err(CobsError::Truncated));
        assert_eq!(dec(&[]), Ok(vec![]));
    }
}
