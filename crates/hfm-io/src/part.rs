//! Part files: what one shard of a study writes (`hfm ... --shard I/N -o
//! FILE`) and `hfm merge` reads.
//!
//! A part file is one JSON document:
//!
//! ```json
//! { "format": "hfm-part", "format_version": 1, "hfm_version": "0.1.0",
//!   "command": "montecarlo", "args": ["montecarlo", "--runs", "64", ...],
//!   "study": "fnv1a64:5c0e...", "shard": {"index": 3, "count": 8},
//!   "items": 64, "results": [ ... ] }
//! ```
//!
//! `args` are the command line of the shard (after the program's name), so
//! that the merge runs the same command on the same inputs; `study` is a
//! fingerprint of the inputs as the shard resolved them (chain, start,
//! specs), so that a merge refuses parts of different studies, or a scenario
//! file changed between the shards and the merge; `results` are the shard's
//! items, in the command's own form (for `montecarlo`,
//! [`hfm_core::control::montecarlo::RunPart`]s). Numbers are written with the
//! shortest digits that read back to the same bits (serde_json with
//! `float_roundtrip`), so a merge is exact.

use crate::error::{Error, Result};
use hfm_core::analysis::Shard;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` of a part file.
pub const FORMAT: &str = "hfm-part";
/// The `format_version` this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// A part file; `R` is the command's results (`serde_json::Value` when read
/// before the command is known).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Part<R> {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`FORMAT_VERSION`].
    pub format_version: u32,
    /// The hfm that wrote it.
    pub hfm_version: String,
    /// The subcommand (`montecarlo`, `sweep`, ...).
    pub command: String,
    /// The shard's command line after the program's name.
    pub args: Vec<String>,
    /// Fingerprint of the resolved inputs ([`fingerprint`]).
    pub study: String,
    /// Which part.
    pub shard: Shard,
    /// How many items the whole study has.
    pub items: usize,
    /// The shard's results.
    pub results: R,
}

impl<R> Part<R> {
    /// The part of `shard` of a study of `items` items run by `command`
    /// (`args`: its command line after the program's name; empty from the
    /// Python package), with the fingerprint `study` of its inputs.
    pub fn new(
        command: &str,
        args: Vec<String>,
        study: String,
        shard: Shard,
        items: usize,
        results: R,
    ) -> Self {
        Part {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            hfm_version: env!("CARGO_PKG_VERSION").into(),
            command: command.into(),
            args,
            study,
            shard,
            items,
            results,
        }
    }
}

/// The fingerprint of a study's resolved inputs (chain, start, specs): that
/// of their Debug form, in which every number has all its digits.
pub fn fingerprint_of(inputs: &impl std::fmt::Debug) -> String {
    fingerprint(&format!("{inputs:?}"))
}

/// A stable fingerprint of `text` (the Debug form of a study's resolved
/// inputs): FNV-1a, 64 bits, in hex. Not cryptographic; it tells studies
/// apart, it does not guard against forgery.
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// Write `part` as JSON (compact, one line and a newline).
pub fn write_part<R: Serialize>(
    w: &mut impl std::io::Write,
    part: &Part<R>,
) -> std::io::Result<()> {
    serde_json::to_writer(&mut *w, part).map_err(std::io::Error::other)?;
    w.write_all(b"\n")
}

/// Read a part file, its results left as JSON.
pub fn read_part(path: &Path) -> Result<Part<serde_json::Value>> {
    let bad = |problem: String| Error::Part {
        path: path.to_path_buf(),
        problem,
    };
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read it ({e})")))?;
    parse_part(&text).map_err(bad)
}

/// Parse the text of a part (a file's, or the JSON of a Python dict):
/// its format and version, its keys, its results as `R` and its shard
/// checked; the problem on one line.
pub fn parse_part<R: for<'de> Deserialize<'de>>(
    text: &str,
) -> std::result::Result<Part<R>, String> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("not a part file: not JSON ({e})"))?;
    if value.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
        return Err(format!(
            "not a part file (no \"format\": \"{FORMAT}\"; parts are written by hfm ... --shard I/N -o FILE)"
        ));
    }
    let version = value.get("format_version").and_then(|v| v.as_u64());
    if version != Some(u64::from(FORMAT_VERSION)) {
        return Err(format!(
            "format_version {} is not the {FORMAT_VERSION} this hfm reads",
            version.map_or("missing".to_string(), |v| v.to_string())
        ));
    }
    let part: Part<R> =
        serde_json::from_value(value).map_err(|e| format!("a key is missing or wrong ({e})"))?;
    Shard::new(part.shard.index, part.shard.count)
        .map_err(|e| format!("its shard {}: {e}", part.shard))?;
    Ok(part)
}

/// Check that `parts` (each with the name the errors give it: its file) are
/// one whole study: the same command, inputs and number of shards, and
/// every shard once. The first problem found, on one line.
pub fn check_whole<R>(parts: &[(String, &Part<R>)]) -> std::result::Result<(), String> {
    let Some((first_name, first)) = parts.first() else {
        return Err("no parts given".into());
    };
    for (name, p) in &parts[1..] {
        let differ = |what: &str| {
            format!("{first_name} and {name} are parts of different studies: their {what} differ")
        };
        if p.command != first.command {
            return Err(differ("commands"));
        }
        if p.study != first.study {
            return Err(differ("inputs"));
        }
        if p.shard.count != first.shard.count || p.items != first.items {
            return Err(differ("numbers of shards"));
        }
    }
    let count = first.shard.count;
    let mut given: Vec<Option<&str>> = vec![None; count];
    for (name, p) in parts {
        if let Some(before) = given[p.shard.index].replace(name) {
            return Err(format!(
                "shard {} is given twice: {before} and {name}",
                p.shard
            ));
        }
    }
    let missing: Vec<String> = (0..count)
        .filter(|&i| given[i].is_none())
        .map(|i| format!("{i}/{count}"))
        .collect();
    match missing.len() {
        0 => Ok(()),
        1 => Err(format!(
            "1 of the {count} shards is missing: {}",
            missing[0]
        )),
        n => Err(format!(
            "{n} of the {count} shards are missing: {}",
            missing.join(", ")
        )),
    }
}

/// Read the results of a part as the command's type.
pub fn results_of<R: for<'de> Deserialize<'de>>(
    path: &Path,
    results: serde_json::Value,
) -> Result<R> {
    serde_json::from_value(results).map_err(|e| Error::Part {
        path: path.to_path_buf(),
        problem: format!("its results are not those of its command ({e})"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part() -> Part<Vec<f64>> {
        Part::new(
            "montecarlo",
            vec!["montecarlo".into(), "--runs".into(), "4".into()],
            fingerprint("study"),
            Shard::new(1, 2).unwrap(),
            4,
            // Numbers whose shortest digits need all 17.
            vec![0.1 + 0.2, 1.0 / 3.0, 2.0f64.sqrt(), 5e-324, -0.0],
        )
    }

    #[test]
    fn a_part_reads_back_with_every_bit_of_its_numbers() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.json");
        let mut text = Vec::new();
        write_part(&mut text, &part()).unwrap();
        std::fs::write(&path, &text).unwrap();
        let read = read_part(&path).unwrap();
        assert_eq!(read.shard, Shard::new(1, 2).unwrap());
        let r: Vec<f64> = results_of(&path, read.results).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&r), bits(&part().results));
    }

    #[test]
    fn what_is_not_a_part_is_named_with_its_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("q.json");
        for (text, says) in [
            ("{", "not JSON"),
            ("{\"a\": 1}", "not a part file"),
            (
                "{\"format\": \"hfm-part\", \"format_version\": 9}",
                "format_version 9",
            ),
            (
                "{\"format\": \"hfm-part\", \"format_version\": 1}",
                "a key is missing",
            ),
            (&shard_5_of_2(), "its shard 5/2"),
        ] {
            std::fs::write(&path, text).unwrap();
            let e = read_part(&path).unwrap_err().to_string();
            assert!(e.contains("q.json") && e.contains(says), "{text}: {e}");
        }
        let e = read_part(&dir.path().join("none.json"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("cannot read"), "{e}");
    }

    fn shard_5_of_2() -> String {
        let mut text = Vec::new();
        write_part(&mut text, &part()).unwrap();
        String::from_utf8(text)
            .unwrap()
            .replace("\"index\":1,\"count\":2", "\"index\":5,\"count\":2")
    }

    #[test]
    fn parts_of_one_whole_study_pass_and_the_first_problem_is_named() {
        let of = |i: usize, n: usize| Part {
            shard: Shard::new(i, n).unwrap(),
            ..part()
        };
        let named = |ps: &[Part<Vec<f64>>]| {
            let v: Vec<(String, &Part<Vec<f64>>)> = ps
                .iter()
                .enumerate()
                .map(|(k, p)| (format!("p{k}"), p))
                .collect();
            check_whole(&v)
        };
        assert_eq!(named(&[of(1, 3), of(0, 3), of(2, 3)]), Ok(()));
        assert_eq!(
            named(&[of(0, 3), of(2, 3)]),
            Err("1 of the 3 shards is missing: 1/3".into())
        );
        assert_eq!(
            named(&[of(0, 4)]),
            Err("3 of the 4 shards are missing: 1/4, 2/4, 3/4".into())
        );
        assert_eq!(
            named(&[of(0, 2), of(0, 2), of(1, 2)]),
            Err("shard 0/2 is given twice: p0 and p1".into())
        );
        let other = Part {
            study: fingerprint("other"),
            ..of(1, 2)
        };
        assert!(named(&[of(0, 2), other])
            .unwrap_err()
            .contains("their inputs differ"));
        assert!(named(&[of(0, 2), of(1, 3)])
            .unwrap_err()
            .contains("numbers of shards"));
        assert_eq!(named(&[]), Err("no parts given".into()));
    }

    #[test]
    fn the_fingerprint_tells_inputs_apart_and_is_stable() {
        assert_eq!(fingerprint(""), "fnv1a64:cbf29ce484222325");
        assert_ne!(
            fingerprint("Chain { m: 0.1 }"),
            fingerprint("Chain { m: 0.2 }")
        );
    }
}
