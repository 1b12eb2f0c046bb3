//! A reader for the 3-D point data of C3D files (<https://www.c3d.org>),
//! std only.
//!
//! The subset read:
//! - the header block (block 1): parameter block pointer (byte 1), key
//!   `0x50` (byte 2), number of points, analog words per frame, first and
//!   last frame, scale factor, data start block, analog samples per frame,
//!   frame rate;
//! - the parameter section: every group and parameter record (types -1 char,
//!   1 byte, 2 int16, 4 float, up to 255 dimensions); used are `POINT:USED`,
//!   `POINT:SCALE`, `POINT:RATE`, `POINT:DATA_START`, `POINT:FRAMES`,
//!   `POINT:LONG_FRAMES`, `POINT:UNITS`, `POINT:LABELS`, `POINT:LABELS2`,
//!   `POINT:LABELS3`, ... and `ANALOG:USED`, each falling back to the header
//!   where the header has the value;
//! - processor types 84 (Intel, little-endian IEEE), 85 (DEC: little-endian
//!   integers, VAX F floats) and 86 (MIPS/SGI, big-endian IEEE), from byte 4
//!   of the parameter section;
//! - 3-D point data as int16 (times `|scale|`, scale > 0) or float32
//!   (scale < 0), four words a point (x, y, z, residual/camera word; a
//!   negative residual is an invalid point and reads as `NaN`); the analog
//!   samples after each frame's points are skipped.
//!
//! Positions are converted to metres with `POINT:UNITS` (`mm`, `cm` or `m`;
//! `mm` if absent). Time is `i / rate` from 0. Analog data, events and the
//! residual values are not returned.

use super::{Marker, Recording};
use crate::error::{Error, Result};
use std::path::Path;
use thiserror::Error;

const BLOCK: usize = 512;
const KEY: u8 = 0x50;
const U16: u32 = u16::MAX as u32;

/// What is wrong with a C3D file (the file is in [`Error::C3d`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum C3dProblem {
    /// The file ends before a part that it declares.
    #[error("truncated: the {what} needs bytes {offset}..{end} but the file has {len} bytes")]
    Truncated {
        /// The part that is cut off.
        what: &'static str,
        /// Its first byte.
        offset: usize,
        /// One past its last byte.
        end: usize,
        /// The file's length.
        len: usize,
    },
    /// Byte 2 of the header is not the C3D key `0x50`.
    #[error("not a C3D file: header byte 2 is {found:#04x}, expected 0x50")]
    BadKey {
        /// The byte found.
        found: u8,
    },
    /// The parameter block pointer (byte 1) points at the header.
    #[error("bad parameter block pointer {0} (must be 2 or more)")]
    BadParameterBlock(u8),
    /// Byte 4 of the parameter section is not a known processor type.
    #[error("unknown processor type {0} (expected 84 Intel, 85 DEC or 86 MIPS)")]
    UnknownProcessor(u8),
    /// A record of the parameter section cannot be walked.
    #[error("parameter section at byte {offset}: {problem}")]
    BadParameterSection {
        /// Byte offset of the record in the file.
        offset: usize,
        /// What is wrong.
        problem: &'static str,
    },
    /// A parameter the reader needs has the wrong type, size or value.
    #[error("parameter {name}: {problem}")]
    BadParameter {
        /// `GROUP:NAME`.
        name: String,
        /// What is wrong.
        problem: String,
    },
    /// The point scale factor is zero or not finite.
    #[error("point scale factor {0} is zero or not finite")]
    BadScale(f64),
    /// The frame rate is not positive and finite.
    #[error("frame rate {0} Hz is not positive and finite")]
    BadRate(f64),
    /// `POINT:UNITS` is not a known length unit.
    #[error("unknown POINT:UNITS `{0}` (expected mm, cm or m)")]
    BadUnits(String),
    /// The data start block is inside the header or parameter section.
    #[error("data start block {data} is not after the parameter section (block {parameters})")]
    BadDataStart {
        /// The data start block (1-based).
        data: usize,
        /// The parameter block pointer.
        parameters: usize,
    },
    /// Neither 3-D points nor analog samples: the frames cannot be checked.
    #[error("no 3-D points and no analog data")]
    NoData,
    /// The declared sizes overflow.
    #[error("declared size overflows: {points} points, {analog} analog words, {frames} frames")]
    TooLarge {
        /// Points per frame.
        points: usize,
        /// Analog words per frame.
        analog: usize,
        /// Frames.
        frames: usize,
    },
}

/// Read a C3D file.
pub fn read_c3d(path: impl AsRef<Path>) -> Result<Recording> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| Error::ReadRecording {
        path: path.to_path_buf(),
        source,
    })?;
    parse_c3d(&bytes, path)
}

/// Decode the bytes of a C3D file; `origin` names it in errors.
pub fn parse_c3d(bytes: &[u8], origin: impl AsRef<Path>) -> Result<Recording> {
    decode(bytes).map_err(|problem| Error::C3d {
        path: origin.as_ref().to_path_buf(),
        problem,
    })
}

type R<T> = std::result::Result<T, C3dProblem>;

/// Byte order and float format of a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Processor {
    Intel,
    Dec,
    Mips,
}

impl Processor {
    fn i16(self, b: [u8; 2]) -> i16 {
        match self {
            Processor::Mips => i16::from_be_bytes(b),
            _ => i16::from_le_bytes(b),
        }
    }

    fn u16(self, b: [u8; 2]) -> u16 {
        self.i16(b) as u16
    }

    fn f32(self, b: [u8; 4]) -> f64 {
        match self {
            Processor::Intel => f64::from(f32::from_le_bytes(b)),
            Processor::Mips => f64::from(f32::from_be_bytes(b)),
            Processor::Dec => dec_f32(b),
        }
    }
}

/// A VAX F float: two little-endian 16-bit words, the first holding sign,
/// exponent (excess 128) and the high fraction bits; value
/// `0.1fff... * 2^(e - 128)`, i.e. the IEEE reading of the same bits / 4.
/// Exponent 0 is zero (or, with the sign set, the reserved operand: NaN).
fn dec_f32(b: [u8; 4]) -> f64 {
    let hi = u32::from(u16::from_le_bytes([b[0], b[1]]));
    let lo = u32::from(u16::from_le_bytes([b[2], b[3]]));
    let bits = (hi << 16) | lo;
    let negative = bits >> 31 == 1;
    let exp = ((bits >> 23) & 0xff) as i32;
    if exp == 0 {
        return if negative { f64::NAN } else { 0.0 };
    }
    let mantissa = 1.0 + f64::from(bits & 0x7f_ffff) / f64::from(1u32 << 23);
    let v = mantissa * 2f64.powi(exp - 129);
    if negative {
        -v
    } else {
        v
    }
}

/// Bounds-checked views of the file.
struct Bytes<'a>(&'a [u8]);

impl<'a> Bytes<'a> {
    fn get(&self, offset: usize, n: usize, what: &'static str) -> R<&'a [u8]> {
        let end = offset.checked_add(n);
        end.and_then(|end| self.0.get(offset..end))
            .ok_or(C3dProblem::Truncated {
                what,
                offset,
                end: end.unwrap_or(usize::MAX),
                len: self.0.len(),
            })
    }

    fn byte(&self, offset: usize, what: &'static str) -> R<u8> {
        Ok(self.get(offset, 1, what)?[0])
    }

    fn two(&self, offset: usize, what: &'static str) -> R<[u8; 2]> {
        let s = self.get(offset, 2, what)?;
        Ok([s[0], s[1]])
    }
}

fn two(s: &[u8]) -> [u8; 2] {
    [s[0], s[1]]
}

fn four(s: &[u8]) -> [u8; 4] {
    [s[0], s[1], s[2], s[3]]
}

/// One parameter record: its value's type, dimensions and bytes.
struct Param<'a> {
    group: i8,
    name: String,
    kind: i8,
    dims: Vec<usize>,
    data: &'a [u8],
}

struct Params<'a> {
    processor: Processor,
    groups: Vec<(i8, String)>,
    params: Vec<Param<'a>>,
}

impl<'a> Params<'a> {
    fn get(&self, group: &str, name: &str) -> Option<&Param<'a>> {
        let id = self.groups.iter().find(|(_, g)| g == group)?.0;
        self.params.iter().find(|p| p.group == id && p.name == name)
    }

    fn bad(group: &str, name: &str, problem: impl Into<String>) -> C3dProblem {
        C3dProblem::BadParameter {
            name: format!("{group}:{name}"),
            problem: problem.into(),
        }
    }

    /// The first value of a numeric parameter.
    fn number(&self, group: &str, name: &str) -> R<Option<f64>> {
        let Some(p) = self.get(group, name) else {
            return Ok(None);
        };
        let size = match p.kind {
            1 => 1,
            2 => 2,
            4 => 4,
            k => return Err(Self::bad(group, name, format!("type {k} is not numeric"))),
        };
        let Some(b) = p.data.get(..size) else {
            return Err(Self::bad(group, name, "has no value"));
        };
        Ok(Some(match p.kind {
            1 => f64::from(b[0]),
            2 => f64::from(self.processor.i16(two(b))),
            _ => self.processor.f32(four(b)),
        }))
    }

    /// A count up to `max`: an int16 read as unsigned (C3D counts go to
    /// 65535), a byte, or a float holding a whole number.
    fn count(&self, group: &str, name: &str, max: u32) -> R<Option<usize>> {
        let Some(p) = self.get(group, name) else {
            return Ok(None);
        };
        if p.kind == 2 {
            return match p.data.get(..2) {
                Some(b) => Ok(Some(usize::from(self.processor.u16(two(b))))),
                None => Err(Self::bad(group, name, "has no value")),
            };
        }
        match self.number(group, name)? {
            Some(v) if v >= 0.0 && v.fract() == 0.0 && v <= f64::from(max) => Ok(Some(v as usize)),
            Some(v) => Err(Self::bad(
                group,
                name,
                format!("{v} is not a count up to {max}"),
            )),
            None => Ok(None),
        }
    }

    /// The strings of a character parameter (dimensions: length, count...),
    /// trimmed of blanks and NULs.
    fn strings(&self, group: &str, name: &str) -> R<Option<Vec<String>>> {
        let Some(p) = self.get(group, name) else {
            return Ok(None);
        };
        if p.kind != -1 {
            return Err(Self::bad(
                group,
                name,
                format!("type {} is not text", p.kind),
            ));
        }
        let trim = |s: &[u8]| {
            String::from_utf8_lossy(s)
                .trim_matches(|c: char| c.is_whitespace() || c == '\0')
                .to_string()
        };
        let len = p.dims.first().copied().unwrap_or(p.data.len());
        if len == 0 {
            return Ok(Some(Vec::new()));
        }
        Ok(Some(p.data.chunks(len).map(trim).collect()))
    }
}

fn parse_params<'a>(b: &Bytes<'a>, start: usize, processor: Processor) -> R<Params<'a>> {
    let blocks = usize::from(b.byte(start + 2, "parameter section header")?);
    // A writer that leaves the block count 0: walk to the end of the file.
    let section_end = if blocks == 0 {
        usize::MAX
    } else {
        start + blocks * BLOCK
    };
    let mut out = Params {
        processor,
        groups: Vec::new(),
        params: Vec::new(),
    };
    let mut pos = start + 4;
    while pos < section_end {
        let head = b.get(pos, 2, "parameter record")?;
        let chars = head[0] as i8;
        let id = head[1] as i8;
        if chars == 0 {
            break; // end of the section
        }
        let chars = usize::from(chars.unsigned_abs());
        let name = b.get(pos + 2, chars, "parameter name")?;
        let name = String::from_utf8_lossy(name).trim().to_ascii_uppercase();
        let link = pos + 2 + chars;
        let next = processor.i16(b.two(link, "parameter record offset")?);
        match id {
            0 => {
                return Err(C3dProblem::BadParameterSection {
                    offset: pos,
                    problem: "record with group id 0",
                })
            }
            id if id < 0 => out.groups.push((id.saturating_neg(), name)),
            id => {
                let kind = b.byte(link + 2, "parameter type")? as i8;
                let ndims = usize::from(b.byte(link + 3, "parameter dimensions")?);
                let dims: Vec<usize> = b
                    .get(link + 4, ndims, "parameter dimensions")?
                    .iter()
                    .map(|&d| usize::from(d))
                    .collect();
                let size = match kind {
                    -1 | 1 => Some(1),
                    2 => Some(2),
                    4 => Some(4),
                    _ => None, // unknown type: kept without a value
                };
                let data = match size {
                    Some(size) => {
                        let n = dims
                            .iter()
                            .try_fold(size, |acc: usize, &d| acc.checked_mul(d))
                            .ok_or(C3dProblem::BadParameterSection {
                                offset: pos,
                                problem: "dimensions overflow",
                            })?;
                        b.get(link + 4 + ndims, n, "parameter value")?
                    }
                    None => &[],
                };
                out.params.push(Param {
                    group: id,
                    name,
                    kind,
                    dims,
                    data,
                });
            }
        }
        match next {
            0 => break, // the last record
            n if n < 0 => {
                return Err(C3dProblem::BadParameterSection {
                    offset: pos,
                    problem: "negative offset to the next record",
                })
            }
            n => pos = link + n as usize,
        }
    }
    Ok(out)
}

fn decode(bytes: &[u8]) -> R<Recording> {
    let b = Bytes(bytes);
    let header = b.get(0, BLOCK, "header block")?;
    if header[1] != KEY {
        return Err(C3dProblem::BadKey { found: header[1] });
    }
    let pblock = header[0];
    if pblock < 2 {
        return Err(C3dProblem::BadParameterBlock(pblock));
    }
    let pstart = (usize::from(pblock) - 1) * BLOCK;
    let processor = match b.byte(pstart + 3, "parameter section header")? {
        84 => Processor::Intel,
        85 => Processor::Dec,
        86 => Processor::Mips,
        other => return Err(C3dProblem::UnknownProcessor(other)),
    };
    let word = |w: usize| usize::from(processor.u16(two(&header[2 * (w - 1)..])));
    let float = |w: usize| processor.f32(four(&header[2 * (w - 1)..]));
    let (h_points, h_analog_words, h_first, h_last) = (word(2), word(3), word(4), word(5));
    let h_scale = float(7);
    let h_data_start = word(9);
    let analog_per_frame = word(10);
    let h_rate = float(11);

    let params = parse_params(&b, pstart, processor)?;
    let points = params.count("POINT", "USED", U16)?.unwrap_or(h_points);
    let scale = params.number("POINT", "SCALE")?.unwrap_or(h_scale);
    if scale == 0.0 || !scale.is_finite() {
        return Err(C3dProblem::BadScale(scale));
    }
    let rate = params.number("POINT", "RATE")?.unwrap_or(h_rate);
    if !(rate.is_finite() && rate > 0.0) {
        return Err(C3dProblem::BadRate(rate));
    }
    let data_start = match params.count("POINT", "DATA_START", U16)? {
        Some(d) if d > 0 => d,
        _ => h_data_start,
    };
    if data_start <= usize::from(pblock) {
        return Err(C3dProblem::BadDataStart {
            data: data_start,
            parameters: usize::from(pblock),
        });
    }
    let frames = match params.count("POINT", "LONG_FRAMES", u32::MAX)? {
        Some(n) => n,
        None => match params.count("POINT", "FRAMES", u32::MAX)? {
            Some(n) => n,
            None => (h_last + 1).saturating_sub(h_first),
        },
    };
    let analog_words = match params.count("ANALOG", "USED", U16)? {
        Some(channels) if analog_per_frame > 0 => channels * analog_per_frame,
        _ => h_analog_words,
    };
    let to_metres = match params.strings("POINT", "UNITS")? {
        None => 1e-3,
        Some(units) => {
            let u = units
                .first()
                .map_or("", String::as_str)
                .to_ascii_lowercase();
            match u.as_str() {
                "" | "mm" => 1e-3,
                "cm" => 1e-2,
                "m" => 1.0,
                _ => return Err(C3dProblem::BadUnits(units.join(" "))),
            }
        }
    };

    // Frame layout: `points` x 4 words, then `analog_words` words.
    let is_float = scale < 0.0;
    let word_size = if is_float { 4 } else { 2 };
    let too_large = C3dProblem::TooLarge {
        points,
        analog: analog_words,
        frames,
    };
    let point_bytes = points.checked_mul(4 * word_size).ok_or(too_large.clone())?;
    let frame_bytes = analog_words
        .checked_mul(word_size)
        .and_then(|a| a.checked_add(point_bytes))
        .ok_or(too_large.clone())?;
    if frame_bytes == 0 {
        return Err(C3dProblem::NoData);
    }
    let total = frame_bytes.checked_mul(frames).ok_or(too_large)?;
    let data = b.get((data_start - 1) * BLOCK, total, "3-D point data")?;
    let labels = labels(&params, points)?;

    let mut markers: Vec<Marker> = labels
        .into_iter()
        .map(|label| Marker {
            label,
            x: Vec::with_capacity(frames),
            y: Vec::with_capacity(frames),
            z: Vec::with_capacity(frames),
        })
        .collect();
    let unit = scale.abs() * to_metres;
    for frame in data.chunks_exact(frame_bytes) {
        let pts = frame.get(..point_bytes).unwrap_or_default();
        for (m, p) in markers.iter_mut().zip(pts.chunks_exact(4 * word_size)) {
            let (xyz, valid) = if is_float {
                let w = |i: usize| processor.f32(four(&p[4 * i..]));
                ([w(0), w(1), w(2)].map(|v| v * to_metres), w(3) >= 0.0)
            } else {
                let w = |i: usize| processor.i16(two(&p[2 * i..]));
                ([w(0), w(1), w(2)].map(|v| f64::from(v) * unit), w(3) >= 0)
            };
            let [x, y, z] = if valid { xyz } else { [f64::NAN; 3] };
            m.x.push(x);
            m.y.push(y);
            m.z.push(z);
        }
    }
    Ok(Recording {
        rate,
        t: (0..frames).map(|i| i as f64 / rate).collect(),
        markers,
        torque: None,
    })
}

/// `points` labels from `POINT:LABELS`, `LABELS2`, `LABELS3`, ...; a point
/// without one (or with a blank one) is called `M001`, `M002`, ...
fn labels(params: &Params, points: usize) -> R<Vec<String>> {
    let mut labels = Vec::with_capacity(points.min(1 << 16));
    for k in 1.. {
        if labels.len() >= points {
            break;
        }
        let name = if k == 1 {
            "LABELS".to_string()
        } else {
            format!("LABELS{k}")
        };
        match params.strings("POINT", &name)? {
            Some(more) => labels.extend(more),
            None => break,
        }
    }
    labels.truncate(points);
    while labels.len() < points {
        labels.push(String::new());
    }
    for (i, l) in labels.iter_mut().enumerate() {
        if l.is_empty() {
            *l = format!("M{:03}", i + 1);
        }
    }
    Ok(labels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dec_floats() {
        // IEEE bits with the exponent raised by 2, words swapped.
        let enc = |v: f32| {
            let bits = v.to_bits() + (2 << 23);
            let hi = (bits >> 16) as u16;
            let lo = bits as u16;
            let (h, l) = (hi.to_le_bytes(), lo.to_le_bytes());
            [h[0], h[1], l[0], l[1]]
        };
        for v in [1.0f32, -1.0, 0.5, 1000.0, -0.02, 3.25e-5, 123456.7] {
            assert_eq!(dec_f32(enc(v)), f64::from(v), "{v}");
        }
        assert_eq!(dec_f32([0, 0, 0, 0]), 0.0);
        assert!(dec_f32([0, 0x80, 0, 0]).is_nan());
        // Exponent 255 is a normal number in DEC (IEEE would say inf/NaN).
        assert!(dec_f32([0x80, 0x7f, 0, 0]).is_finite());
    }

    /// A minimal Intel file built by hand: 1 point, int16, 2 frames.
    fn tiny(units: &str) -> Vec<u8> {
        let mut f = vec![0u8; 3 * BLOCK];
        f[0] = 2;
        f[1] = KEY;
        f[2..4].copy_from_slice(&1u16.to_le_bytes()); // points
        f[6..8].copy_from_slice(&1u16.to_le_bytes()); // first frame
        f[8..10].copy_from_slice(&2u16.to_le_bytes()); // last frame
        f[12..16].copy_from_slice(&0.5f32.to_le_bytes()); // scale
        f[16..18].copy_from_slice(&3u16.to_le_bytes()); // data start
        f[20..24].copy_from_slice(&100f32.to_le_bytes()); // rate
        let p = BLOCK;
        f[p + 2] = 1;
        f[p + 3] = 84;
        let mut rec = Vec::new();
        // group POINT (id 1)
        rec.extend([5u8, (-1i8) as u8]);
        rec.extend(b"POINT");
        rec.extend(3i16.to_le_bytes());
        rec.push(0);
        // POINT:UNITS
        rec.extend([5u8, 1]);
        rec.extend(b"UNITS");
        let n = units.len() as u8;
        rec.extend((6 + i16::from(n)).to_le_bytes());
        rec.extend([(-1i8) as u8, 1, n]);
        rec.extend(units.as_bytes());
        rec.push(0);
        // POINT:LABELS (one label of 4 chars)
        rec.extend([6u8, 1]);
        rec.extend(b"LABELS");
        rec.extend(0i16.to_le_bytes());
        rec.extend([(-1i8) as u8, 2, 4, 1]);
        rec.extend(b" TCP");
        rec.push(0);
        f[p + 4..p + 4 + rec.len()].copy_from_slice(&rec);
        let d = 2 * BLOCK;
        for (i, w) in [10i16, -20, 30, 0, 1, 2, 3, -1].iter().enumerate() {
            f[d + 2 * i..d + 2 * i + 2].copy_from_slice(&w.to_le_bytes());
        }
        f
    }

    #[test]
    fn tiny_file() {
        let r = decode(&tiny("cm")).unwrap();
        assert_eq!(r.rate, 100.0);
        assert_eq!(r.t, vec![0.0, 0.01]);
        assert_eq!(r.markers.len(), 1);
        let m = &r.markers[0];
        assert_eq!(m.label, "TCP");
        let p = m.position(0).unwrap();
        for (a, b) in p.iter().zip([0.05, -0.1, 0.15]) {
            assert!((a - b).abs() < 1e-15, "{a} {b}");
        }
        assert_eq!(m.position(1), None);
        assert_eq!(
            decode(&tiny("in")).unwrap_err(),
            C3dProblem::BadUnits("in".into())
        );
    }

    #[test]
    fn walking_faults() {
        let mut f = tiny("m");
        f[BLOCK + 4 + 1] = 0; // group id 0
        assert!(matches!(
            decode(&f),
            Err(C3dProblem::BadParameterSection { .. })
        ));
        let mut f = tiny("m");
        f[BLOCK + 4 + 7..BLOCK + 4 + 9].copy_from_slice(&(-4i16).to_le_bytes());
        assert!(matches!(
            decode(&f),
            Err(C3dProblem::BadParameterSection { .. })
        ));
        let mut f = tiny("m");
        f[16..18].copy_from_slice(&2u16.to_le_bytes()); // data start on the parameters
        assert!(matches!(decode(&f), Err(C3dProblem::BadDataStart { .. })));
        let mut f = tiny("m");
        f[12..16].copy_from_slice(&0f32.to_le_bytes());
        assert_eq!(decode(&f).unwrap_err(), C3dProblem::BadScale(0.0));
        let mut f = tiny("m");
        f[0] = 1;
        assert_eq!(decode(&f).unwrap_err(), C3dProblem::BadParameterBlock(1));
    }
}
