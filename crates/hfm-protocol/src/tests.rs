//! Crate-level tests: framing, decoder behaviour, fuzzing.

use super::*;
use std::vec;
use std::vec::Vec;

/// The protocol version byte.
const V: u8 = VERSION;

fn frame_bytes(message: &Message, seq: u16) -> Vec<u8> {
    let mut out = [0u8; MAX_FRAME_LEN];
    let n = encode(message, seq, &mut out).unwrap();
    out[..n].to_vec()
}

fn decode_all<const N: usize>(decoder: &mut Decoder<N>, bytes: &[u8]) -> Vec<Frame> {
    decoder.feed(bytes).collect()
}

fn all_messages() -> Vec<Message> {
    vec![
        Message::SetTorque { torque_uNm: 0 },
        Message::SetTorque { torque_uNm: -1500 },
        Message::SetTorque {
            torque_uNm: i32::MIN,
        },
        Message::SetTorque {
            torque_uNm: i32::MAX,
        },
        Message::SetTorquePulse {
            pulse_uNm: -70_000,
            width_us: 1000,
            hold_uNm: 50_000,
        },
        Message::SetTorquePulse {
            pulse_uNm: i32::MIN,
            width_us: u16::MAX,
            hold_uNm: i32::MAX,
        },
        Message::Enable,
        Message::Disable,
        Message::Heartbeat,
        Message::ConfigureLimits {
            max_torque_uNm: 200,
            watchdog_ms: DEFAULT_WATCHDOG_MS,
        },
        Message::ConfigureLimits {
            max_torque_uNm: u32::MAX,
            watchdog_ms: u16::MAX,
        },
        Message::Ack {
            acked_seq: 0xBEEF,
            status: AckStatus::Ok,
        },
        Message::Ack {
            acked_seq: 0,
            status: AckStatus::RejectedDisabled,
        },
        Message::Ack {
            acked_seq: 1,
            status: AckStatus::RejectedLimit,
        },
        Message::Ack {
            acked_seq: u16::MAX,
            status: AckStatus::BadMessage,
        },
        Message::Status {
            enabled: true,
            fault: Fault::None,
            supply_mV: 12_000,
        },
        Message::Status {
            enabled: false,
            fault: Fault::Watchdog,
            supply_mV: 0,
        },
        Message::Status {
            enabled: false,
            fault: Fault::Overcurrent,
            supply_mV: u16::MAX,
        },
        Message::Status {
            enabled: false,
            fault: Fault::Undervoltage,
            supply_mV: 9_100,
        },
        Message::Telemetry {
            angle_urad: 3_141_593,
            rate_mrad_s: -2_500,
            current_mA: -750,
        },
        Message::Telemetry {
            angle_urad: 0,
            rate_mrad_s: 0,
            current_mA: 0,
        },
        Message::Telemetry {
            angle_urad: i32::MIN,
            rate_mrad_s: i32::MAX,
            current_mA: i16::MIN,
        },
    ]
}

#[test]
fn round_trip_every_message() {
    let mut decoder: Decoder = Decoder::new();
    let mut types = Vec::new();
    for (i, m) in all_messages().iter().enumerate() {
        let seq = 1000 + i as u16;
        let bytes = frame_bytes(m, seq);
        assert!(bytes.len() <= MAX_FRAME_LEN);
        assert_eq!(bytes.last(), Some(&0));
        assert!(!bytes[..bytes.len() - 1].contains(&0));
        let frames = decode_all(&mut decoder, &bytes);
        assert_eq!(frames, [Frame { seq, message: *m }]);
        // Also through the payload-level API.
        let mut payload = [0u8; MAX_PAYLOAD_LEN];
        let n = encode_payload(m, seq, &mut payload);
        assert_eq!(n, MIN_PAYLOAD_LEN + m.body_len());
        assert_eq!(
            decode_payload(&payload[..n]),
            Ok(Frame { seq, message: *m })
        );
        types.push(m.type_code());
    }
    types.sort_unstable();
    types.dedup();
    assert_eq!(types.len(), 9, "every message type is covered");
    assert_eq!(decoder.counters().frames_ok, all_messages().len() as u32);
    assert_eq!(decoder.counters().errors(), 0);
}

#[test]
fn direction_and_sizes() {
    for m in all_messages() {
        assert_eq!(
            m.is_host_to_board(),
            matches!(
                m,
                Message::SetTorque { .. }
                    | Message::SetTorquePulse { .. }
                    | Message::Enable
                    | Message::Disable
                    | Message::Heartbeat
                    | Message::ConfigureLimits { .. }
            )
        );
    }
    for m in all_messages() {
        // Payloads are shorter than 254 bytes: COBS adds exactly one byte, plus the delimiter.
        assert_eq!(frame_bytes(&m, 0x1234).len(), m.body_len() + 8, "{m:?}");
    }
    assert_eq!(MAX_PAYLOAD_LEN, 16);
    assert_eq!(MAX_ENCODED_LEN, 17);
    assert_eq!(MAX_FRAME_LEN, 18);
}

/// The worked example of docs/protocol.md.
#[test]
fn worked_example() {
    let set = frame_bytes(&Message::SetTorque { torque_uNm: 1500 }, 1);
    let mut payload = [0u8; MAX_PAYLOAD_LEN];
    let n = encode_payload(&Message::SetTorque { torque_uNm: 1500 }, 1, &mut payload);
    let enable = frame_bytes(&Message::Enable, 0);
    let tel = frame_bytes(
        &Message::Telemetry {
            angle_urad: 3_141_593,
            rate_mrad_s: -2_500,
            current_mA: -750,
        },
        7,
    );
    assert_eq!(crc16(&payload[..n - 2]), 0x4F98);
    assert_eq!(enable, [0x03, 0x02, 0x02, 0x01, 0x03, 0xC8, 0x07, 0x00]);
    assert_eq!(
        tel,
        [
            0x04, 0x02, 0x83, 0x07, 0x04, 0xD9, 0xEF, 0x2F, 0x09, 0x3C, 0xF6, 0xFF, 0xFF, 0x12,
            0xFD, 0xE6, 0x7E, 0x00
        ]
    );
    assert_eq!(
        &payload[..n],
        [0x02, 0x01, 0x01, 0x00, 0xDC, 0x05, 0x00, 0x00, 0x98, 0x4F]
    );
    assert_eq!(
        set,
        [0x04, 0x02, 0x01, 0x01, 0x03, 0xDC, 0x05, 0x01, 0x03, 0x98, 0x4F, 0x00]
    );
}

#[test]
fn encode_buffer_too_small() {
    let m = Message::Telemetry {
        angle_urad: 1,
        rate_mrad_s: 2,
        current_mA: 3,
    };
    let needed = frame_bytes(&m, 5).len();
    let mut out = vec![0xAAu8; needed - 1];
    assert_eq!(
        encode(&m, 5, &mut out),
        Err(EncodeError::BufferTooSmall { needed })
    );
    assert!(out.iter().all(|&b| b == 0xAA));
    let mut out = vec![0u8; needed];
    assert_eq!(encode(&m, 5, &mut out), Ok(needed));
}

#[test]
fn byte_by_byte_equals_slices() {
    let mut stream = Vec::new();
    for (i, m) in all_messages().iter().enumerate() {
        stream.extend(frame_bytes(m, i as u16));
    }
    let mut a: Decoder = Decoder::new();
    let by_byte: Vec<Frame> = stream.iter().filter_map(|&b| a.push(b)).collect();
    let mut b: Decoder = Decoder::new();
    let mut by_chunk = Vec::new();
    for chunk in stream.chunks(7) {
        by_chunk.extend(b.feed(chunk));
    }
    assert_eq!(by_byte, by_chunk);
    assert_eq!(by_byte.len(), all_messages().len());
    assert_eq!(a.counters(), b.counters());
}

#[test]
fn early_drop_leaves_remainder() {
    let mut stream = frame_bytes(&Message::Enable, 1);
    let second = frame_bytes(&Message::Heartbeat, 2);
    stream.extend(&second);
    let mut d: Decoder = Decoder::new();
    let mut it = d.feed(&stream);
    assert_eq!(it.next().map(|f| f.seq), Some(1));
    assert_eq!(it.remainder(), &second[..]);
}

#[test]
fn empty_frames_ignored() {
    let mut d: Decoder = Decoder::new();
    let mut stream = vec![0, 0, 0];
    stream.extend(frame_bytes(&Message::Heartbeat, 3));
    stream.extend([0, 0]);
    assert_eq!(decode_all(&mut d, &stream).len(), 1);
    assert_eq!(d.counters().errors(), 0);
}

#[test]
fn corrupted_byte_caught_next_frame_decodes() {
    let m = Message::Telemetry {
        angle_urad: 123_456,
        rate_mrad_s: -42,
        current_mA: 300,
    };
    let good = frame_bytes(&m, 2);
    let next = frame_bytes(&Message::Heartbeat, 3);
    for i in 0..good.len() - 1 {
        for flip in [0x01u8, 0x10, 0x80, 0xFF] {
            let mut bad = good.clone();
            bad[i] ^= flip;
            let mut d: Decoder = Decoder::new();
            let mut stream = bad.clone();
            stream.extend(&next);
            let frames = decode_all(&mut d, &stream);
            let c = d.counters();
            if bad[i] == 0 {
                // The flip made a delimiter: the frame splits in two bad pieces.
                assert!(c.errors() >= 1, "byte {i} flip {flip:#x}: {c:?}");
            } else {
                assert_eq!(
                    c.crc_errors + c.cobs_errors,
                    1,
                    "byte {i} flip {flip:#x}: {c:?}"
                );
                assert_eq!(c.errors(), 1);
            }
            assert_eq!(
                frames,
                [Frame {
                    seq: 3,
                    message: Message::Heartbeat
                }]
            );
        }
    }
}

#[test]
fn truncated_frame_then_new_frame() {
    let a = frame_bytes(
        &Message::ConfigureLimits {
            max_torque_uNm: 250,
            watchdog_ms: 50,
        },
        10,
    );
    let b = frame_bytes(&Message::SetTorque { torque_uNm: 77 }, 11);
    let c = frame_bytes(&Message::Heartbeat, 12);
    for cut in 1..a.len() - 1 {
        // `a` lost its tail and delimiter: `a[..cut] + b` is one bad frame, `c` decodes.
        let mut stream = a[..cut].to_vec();
        stream.extend(&b);
        stream.extend(&c);
        let mut d: Decoder = Decoder::new();
        let frames = decode_all(&mut d, &stream);
        assert_eq!(frames.last().map(|f| f.seq), Some(12), "cut {cut}");
        assert_eq!(frames.len(), 1, "cut {cut}: {frames:?}");
        assert_eq!(d.counters().errors(), 1, "cut {cut}: {:?}", d.counters());
        // A sender that also writes a 0x00 before each frame loses nothing but `a`.
        let mut stream = a[..cut].to_vec();
        stream.push(0);
        stream.extend(&b);
        stream.extend(&c);
        let mut d: Decoder = Decoder::new();
        let seqs: Vec<u16> = decode_all(&mut d, &stream).iter().map(|f| f.seq).collect();
        assert_eq!(seqs, [11, 12], "cut {cut}");
        assert_eq!(d.counters().errors(), 1);
    }
}

#[test]
fn out_of_order_and_duplicates_dropped() {
    let mut d: Decoder = Decoder::new();
    let mut stream = Vec::new();
    for seq in [10u16, 10, 9, 11, 5, 12, 12] {
        stream.extend(frame_bytes(&Message::SetTorque { torque_uNm: 1 }, seq));
    }
    let seqs: Vec<u16> = decode_all(&mut d, &stream).iter().map(|f| f.seq).collect();
    assert_eq!(seqs, [10, 11, 12]);
    assert_eq!(d.counters().out_of_order, 4);
    assert_eq!(d.counters().frames_ok, 3);
    assert_eq!(d.last_seq(), Some(12));
    // Out-of-order frames report their seq.
    let dup = frame_bytes(&Message::Heartbeat, 12);
    let mut last = None;
    for &b in &dup {
        last = d.push_result(b).or(last);
    }
    assert_eq!(
        last,
        Some(Err(DecodeError {
            kind: ErrorKind::OutOfOrder,
            seq: Some(12)
        }))
    );
    // A new session.
    d.reset_sequence();
    assert_eq!(
        decode_all(&mut d, &frame_bytes(&Message::Enable, 0)).len(),
        1
    );
}

#[test]
fn sequence_wrap_around() {
    let mut d: Decoder = Decoder::new();
    let mut stream = Vec::new();
    for seq in [65534u16, 65535, 0, 65535, 1, 2] {
        stream.extend(frame_bytes(&Message::Heartbeat, seq));
    }
    let seqs: Vec<u16> = decode_all(&mut d, &stream).iter().map(|f| f.seq).collect();
    assert_eq!(seqs, [65534, 65535, 0, 1, 2]);
    assert_eq!(d.counters().out_of_order, 1);
    // Jumps forward up to 32767 are accepted, 32768 is not.
    let mut d: Decoder = Decoder::new();
    let mut stream = Vec::new();
    // 99 = 32867 + 32768 (mod 2^16): exactly half the ring ahead counts as behind.
    for seq in [100u16, 100 + 32767, 99, 100 + 32767 + 1] {
        stream.extend(frame_bytes(&Message::Heartbeat, seq));
    }
    let seqs: Vec<u16> = decode_all(&mut d, &stream).iter().map(|f| f.seq).collect();
    assert_eq!(seqs, [100, 100 + 32767, 100 + 32768]);
    assert_eq!(d.counters().out_of_order, 1);
}

#[test]
fn oversize_frames_counted() {
    let mut d: Decoder = Decoder::new();
    let mut stream = vec![0x55u8; 100];
    stream.push(0);
    stream.extend(vec![0x01u8; MAX_ENCODED_LEN + 1]);
    stream.push(0);
    stream.extend(frame_bytes(&Message::Heartbeat, 1));
    let frames = decode_all(&mut d, &stream);
    assert_eq!(frames.len(), 1);
    assert_eq!(d.counters().too_long, 2);
    assert_eq!(d.counters().errors(), 2);
    // Exactly MAX_ENCODED_LEN bytes fit.
    let mut d: Decoder = Decoder::new();
    let mut stream = vec![0x01u8; MAX_ENCODED_LEN];
    stream.push(0);
    decode_all(&mut d, &stream);
    assert_eq!(d.counters().too_long, 0);
    assert_eq!(d.counters().crc_errors, 1);
}

/// COBS-frames a hand-made payload (correct CRC appended).
fn raw_frame(data: &[u8]) -> Vec<u8> {
    let mut payload = data.to_vec();
    payload.extend(crc16(data).to_le_bytes());
    let mut out = vec![0u8; cobs::max_encoded_len(payload.len()) + 1];
    let n = cobs::encode(&payload, &mut out).unwrap();
    out.truncate(n);
    out.push(0);
    out
}

#[test]
fn intact_but_invalid_frames_counted() {
    let mut d: Decoder<64> = Decoder::new();
    type Case = (&'static [u8], fn(&Counters) -> u32, Option<u16>);
    let cases: [Case; 8] = [
        (&[V + 1, msg_type::ENABLE, 1, 0], |c| c.bad_version, Some(1)),
        (&[V, 0x7F, 2, 0], |c| c.unknown_type, Some(2)),
        (&[V, 0x00, 3, 0], |c| c.unknown_type, Some(3)),
        (
            &[V, msg_type::SET_TORQUE, 4, 0, 1, 2, 3],
            |c| c.bad_length,
            Some(4),
        ),
        (&[V, msg_type::ENABLE, 5, 0, 9], |c| c.bad_length, Some(5)),
        (
            &[V, msg_type::STATUS, 6, 0, 2, 0, 0, 0],
            |c| c.bad_value,
            Some(6),
        ),
        (&[V, msg_type::ACK, 7, 0, 0, 0, 4], |c| c.bad_value, Some(7)),
        (&[V, msg_type::ENABLE, 8], |c| c.bad_length, None),
    ];
    for (data, counter, seq) in cases {
        let before = counter(d.counters());
        let mut result = None;
        for b in raw_frame(data) {
            result = d.push_result(b).or(result);
        }
        let err = result.unwrap().unwrap_err();
        assert_eq!(err.seq, seq, "{data:?}");
        assert_eq!(counter(d.counters()), before + 1, "{data:?}: {err:?}");
    }
    // Too long body of a known type, valid CRC.
    let mut long = vec![V, msg_type::TELEMETRY, 9, 0];
    long.extend([7u8; 30]);
    assert!(decode_all(&mut d, &raw_frame(&long)).is_empty());
    assert_eq!(d.counters().bad_length, 4);
    // A raw frame with the right layout is accepted (and did not bump any error).
    let frames = decode_all(
        &mut d,
        &raw_frame(&[V, msg_type::STATUS, 10, 0, 1, 3, 0x10, 0x27]),
    );
    assert_eq!(
        frames,
        [Frame {
            seq: 10,
            message: Message::Status {
                enabled: true,
                fault: Fault::Undervoltage,
                supply_mV: 10_000
            }
        }]
    );
    assert_eq!(d.counters().errors(), 9);
    assert_eq!(d.counters().out_of_order, 0);
    // Too-short payload and an empty one.
    assert_eq!(decode_payload(&[]).unwrap_err().kind, ErrorKind::BadLength);
}

struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn message(&mut self) -> Message {
        let x = self.next();
        let y = self.next();
        match x % 9 {
            0 => Message::SetTorque {
                torque_uNm: y as i32,
            },
            8 => Message::SetTorquePulse {
                pulse_uNm: y as i32,
                width_us: (x >> 8) as u16,
                hold_uNm: (y >> 32) as i32,
            },
            1 => Message::Enable,
            2 => Message::Disable,
            3 => Message::Heartbeat,
            4 => Message::ConfigureLimits {
                max_torque_uNm: y as u32,
                watchdog_ms: (y >> 32) as u16,
            },
            5 => Message::Ack {
                acked_seq: y as u16,
                status: AckStatus::from_u8((y >> 16) as u8 % 4).unwrap(),
            },
            6 => Message::Status {
                enabled: y & 1 == 1,
                fault: Fault::from_u8((y >> 8) as u8 % 4).unwrap(),
                supply_mV: (y >> 16) as u16,
            },
            _ => Message::Telemetry {
                angle_urad: y as i32,
                rate_mrad_s: (y >> 32) as i32,
                current_mA: (x >> 16) as i16,
            },
        }
    }
}

/// Independent reference: plain COBS decode, bitwise CRC, header fields.
fn reference_check(encoded: &[u8]) -> Option<(u16, u8)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < encoded.len() {
        let code = encoded[i] as usize;
        if code == 0 || i + code > encoded.len() {
            return None;
        }
        out.extend(&encoded[i + 1..i + code]);
        i += code;
        if code != 0xFF && i < encoded.len() {
            out.push(0);
        }
    }
    if out.len() < 6 {
        return None;
    }
    let (data, crc) = out.split_at(out.len() - 2);
    let mut c: u16 = 0xFFFF;
    for &b in data {
        c ^= u16::from(b) << 8;
        for _ in 0..8 {
            c = if c & 0x8000 != 0 {
                (c << 1) ^ 0x1021
            } else {
                c << 1
            };
        }
    }
    (c == u16::from_le_bytes([crc[0], crc[1]]) && data[0] == VERSION)
        .then(|| (u16::from_le_bytes([data[2], data[3]]), data[1]))
}

#[test]
fn fuzz_never_panics_never_accepts_bad_crc() {
    let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
    let mut d: Decoder = Decoder::new();
    let mut pending = Vec::new(); // wire bytes since the last delimiter
    let mut seq: u16 = 0;
    let (mut clean_sent, mut clean_got, mut accepted_corrupt) = (0u32, 0u32, 0u32);
    let mut expect_clean: Option<Frame> = None;
    let iterations = 100_000;
    for _ in 0..iterations {
        let mut bytes = Vec::new();
        let mode = rng.below(4);
        match mode {
            0 => {
                // Random bytes, zeros common enough to make short frames.
                for _ in 0..rng.below(40) {
                    let b = rng.next() as u8;
                    bytes.push(if b < 24 { 0 } else { b });
                }
            }
            1 | 2 => {
                // A valid frame with 1..=4 random bit flips (delimiter included) or truncated.
                seq = seq.wrapping_add(1 + rng.below(3) as u16);
                let mut f = frame_bytes(&rng.message(), seq);
                if mode == 1 {
                    // Distinct bits, so the flips never cancel out.
                    let mut bits: Vec<u64> = Vec::new();
                    while bits.len() < 1 + rng.below(4) as usize {
                        let bit = rng.below(8 * f.len() as u64);
                        if !bits.contains(&bit) {
                            bits.push(bit);
                        }
                    }
                    for bit in bits {
                        f[(bit / 8) as usize] ^= 1 << (bit % 8);
                    }
                } else {
                    f.truncate(rng.below(f.len() as u64) as usize);
                }
                bytes = f;
            }
            _ => {
                // A clean frame after a flushing delimiter: must decode.
                seq = seq.wrapping_add(1);
                let m = rng.message();
                bytes.push(0);
                bytes.extend(frame_bytes(&m, seq));
                expect_clean = Some(Frame { seq, message: m });
                clean_sent += 1;
            }
        }
        for &b in &bytes {
            let got = d.push(b);
            if b != 0 {
                pending.push(b);
                assert!(got.is_none());
                continue;
            }
            if let Some(frame) = got {
                let (ref_seq, ref_type) = reference_check(&pending)
                    .unwrap_or_else(|| panic!("accepted a frame failing the CRC: {pending:02X?}"));
                assert_eq!((ref_seq, ref_type), (frame.seq, frame.message.type_code()));
                assert!(pending.len() <= MAX_ENCODED_LEN);
                if Some(frame) == expect_clean {
                    clean_got += 1;
                }
                // Intact means: the wire bytes are exactly the encoding of the frame (e.g. a
                // frame that lost only its delimiter, ended by the next 0x00). Anything else
                // accepted is a CRC-16 collision of corrupted data.
                let canonical = frame_bytes(&frame.message, frame.seq);
                if canonical[..canonical.len() - 1] != pending[..] {
                    std::println!("CRC collision: {pending:02X?} -> {frame:?}");
                    accepted_corrupt += 1;
                }
            }
            pending.clear();
        }
        expect_clean = None;
    }
    let c = *d.counters();
    std::println!(
        "fuzz: {iterations} iterations, clean {clean_got}/{clean_sent}, \
         corrupted-but-CRC-valid accepted {accepted_corrupt}, {c:?}"
    );
    assert!(accepted_corrupt <= 3, "{accepted_corrupt}");
    assert!(
        clean_got >= clean_sent - clean_sent / 100,
        "{clean_got}/{clean_sent}"
    );
    assert!(c.crc_errors > 0 && c.cobs_errors > 0 && c.too_long > 0 && c.bad_length > 0);
}

#[test]
fn fuzz_small_buffer_and_slices() {
    // Random slices through `feed` into a too-small decoder: nothing panics, nothing decodes
    // that is not intact.
    let mut rng = XorShift(12345);
    let mut d: Decoder<8> = Decoder::new();
    let mut data = [0u8; 64];
    for _ in 0..20_000 {
        for b in data.iter_mut() {
            *b = rng.next() as u8;
        }
        let n = rng.below(64) as usize;
        let decoded = d.feed(&data[..n]).count();
        assert_eq!(decoded, 0, "random bytes decoded");
    }
    let mut d: Decoder<0> = Decoder::new();
    assert_eq!(
        decode_all(&mut d, &frame_bytes(&Message::Enable, 1)).len(),
        0
    );
    assert_eq!(d.counters().too_long, 1);
}
