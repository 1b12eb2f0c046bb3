//! The rig record of `hfm rig run --record`: every mocap frame with its
//! source timestamp and the host time it was taken, and every torque command
//! with the host time it was sent, so that a run is identified at the mocap's
//! rate with the delay between the clocks estimated (`hfm identify
//! RECORD.csv --fit-delay`).
//!
//! Columns ([`RECORD_HEADER`]): `kind` (`frame` or `command`), `t_host` (s
//! on the host's monotonic clock, from the run's first tick), `t_source` (s,
//! the mocap's own clock), `frame` (its number), `x`, `y` (the TCP marker in
//! the mocap frame, m; empty when occluded), `tau` (N m, commands only).
//!
//! **The clocks.** A frame's source time stamps its exposure; the host
//! takes it `latency` later on its own clock: `t_host = t_source + c +
//! latency`. The offset is estimated as `c^ = min (t_host - t_source)` over
//! the frames (the least-delayed one), and a command sent at host time `h`
//! is placed at `h - c^` on the mocap's clock. What is left, the delay the
//! fit estimates, is the command's way to the motor plus the smallest
//! frame latency. Times are given from the first frame's source time.

use super::observe::{Observed, RecordingSummary, TorqueSummary};
use super::{Marker, Recording};
use crate::error::{Error, Result};
use hfm_core::identify::{Observation, TorqueInput};
use std::path::Path;

/// The header row of a rig record.
pub const RECORD_HEADER: &str = "kind,t_host,t_source,frame,x,y,tau";

/// The row of a mocap frame: host time `t_host`, source time `t_source` (s),
/// frame number, the TCP in the mocap frame (m; `None` when occluded).
pub fn frame_row(t_host: f64, t_source: f64, frame: u64, tcp: Option<[f64; 2]>) -> String {
    match tcp {
        Some([x, y]) => format!("frame,{t_host:.7},{t_source:.7},{frame},{x:.7},{y:.7},"),
        None => format!("frame,{t_host:.7},{t_source:.7},{frame},,,"),
    }
}

/// The row of a torque command sent at host time `t_host` (s): `tau` N m.
pub fn command_row(t_host: f64, tau: f64) -> String {
    format!("command,{t_host:.7},,,,,{tau:.7}")
}

/// Whether `text` is a rig record: its first row that is not a `#`
/// comment is [`RECORD_HEADER`].
pub fn is_rig_record(text: &str) -> bool {
    (text.lines().map(str::trim))
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .is_some_and(|l| l == RECORD_HEADER)
}

/// Whether the file at `path` is a rig record (reads up to its first row
/// that is not a comment).
pub fn sniff(path: &Path) -> std::io::Result<bool> {
    use std::io::BufRead;
    let mut reader = std::io::BufReader::new(std::fs::File::open(path)?);
    let mut line = Vec::new();
    loop {
        line.clear();
        if reader.read_until(b'\n', &mut line)? == 0 {
            return Ok(false);
        }
        let text = String::from_utf8_lossy(&line);
        let t = text.trim();
        if !t.is_empty() && !t.starts_with('#') {
            return Ok(t == RECORD_HEADER);
        }
    }
}

/// A rig record read.
#[derive(Debug, Clone)]
pub struct RigRecord {
    /// The frames' source times from the first frame, s.
    pub t: Vec<f64>,
    /// The TCP per frame, m (NaN when occluded).
    pub xy: Vec<[f64; 2]>,
    /// The commands' times on the mocap's clock from the first frame, s.
    pub command_t: Vec<f64>,
    /// The commands, N m.
    pub command_tau: Vec<f64>,
    /// The estimated clock offset `min (t_host - t_source)`, s.
    pub clock_offset: f64,
}

fn bad(path: &Path, line: usize, message: String) -> Error {
    Error::RecordingCsv {
        path: path.to_path_buf(),
        line,
        problem: super::CsvProblem::RigRecord(message),
    }
}

/// Parse the rig record `text` (from `path`, for messages).
pub fn parse_rig_record(text: &str, path: &Path) -> Result<RigRecord> {
    let mut frames: Vec<(f64, f64, u64, [f64; 2])> = Vec::new();
    let mut commands: Vec<(f64, f64)> = Vec::new();
    let mut header = false;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if !header {
            if line != RECORD_HEADER {
                return Err(bad(
                    path,
                    i + 1,
                    format!("the header must be {RECORD_HEADER}"),
                ));
            }
            header = true;
            continue;
        }
        let c: Vec<&str> = line.split(',').collect();
        if c.len() != 7 {
            return Err(bad(path, i + 1, format!("{} cells, expected 7", c.len())));
        }
        let num = |k: usize, what: &str| -> Result<f64> {
            let v: f64 = c[k]
                .trim()
                .parse()
                .map_err(|_| bad(path, i + 1, format!("{what} '{}' is not a number", c[k])))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(path, i + 1, format!("{what} {v} is not finite")))
            }
        };
        match c[0] {
            "frame" => {
                let n: u64 = c[3]
                    .trim()
                    .parse()
                    .map_err(|_| bad(path, i + 1, format!("frame number '{}'", c[3])))?;
                let xy = if c[4].trim().is_empty() || c[5].trim().is_empty() {
                    [f64::NAN; 2]
                } else {
                    [num(4, "x")?, num(5, "y")?]
                };
                frames.push((num(1, "t_host")?, num(2, "t_source")?, n, xy));
            }
            "command" => commands.push((num(1, "t_host")?, num(6, "tau")?)),
            other => {
                return Err(bad(
                    path,
                    i + 1,
                    format!("kind '{other}' is not frame or command"),
                ))
            }
        }
    }
    // A frame taken twice (a repeated datagram) counts once; in source order.
    frames.sort_by(|a, b| a.1.total_cmp(&b.1));
    frames.dedup_by(|a, b| a.2 == b.2 || a.1 == b.1);
    commands.sort_by(|a, b| a.0.total_cmp(&b.0));
    commands.dedup_by(|a, b| a.0 == b.0);
    if frames.len() < 3 || commands.is_empty() {
        return Err(bad(
            path,
            0,
            format!(
                "a rig record needs at least 3 frames and a command ({} frames, {} commands)",
                frames.len(),
                commands.len()
            ),
        ));
    }
    let offset = (frames.iter())
        .map(|f| f.0 - f.1)
        .fold(f64::INFINITY, f64::min);
    let s0 = frames[0].1;
    Ok(RigRecord {
        t: frames.iter().map(|f| f.1 - s0).collect(),
        xy: frames.iter().map(|f| f.3).collect(),
        command_t: commands.iter().map(|c| c.0 - offset - s0).collect(),
        command_tau: commands.iter().map(|c| c.1).collect(),
        clock_offset: offset,
    })
}

/// The rig record at `path` (its text `text`) as an observation of its TCP
/// under its commands.
pub fn observe_rig_record(text: &str, path: &Path) -> Result<Observed> {
    let r = parse_rig_record(text, path)?;
    let n = r.t.len();
    let duration = r.t[n - 1] - r.t[0];
    let marker = Marker {
        label: "TCP".into(),
        x: r.xy.iter().map(|p| p[0]).collect(),
        y: r.xy.iter().map(|p| p[1]).collect(),
        z: r.xy
            .iter()
            .map(|p| if p[0].is_nan() { f64::NAN } else { 0.0 })
            .collect(),
    };
    let missing = marker.missing();
    let min = r.command_tau.iter().copied().fold(f64::INFINITY, f64::min);
    let max = r
        .command_tau
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let summary = RecordingSummary {
        file: path.display().to_string(),
        format: "rig-record",
        marker: "TCP".into(),
        frames: n,
        missing,
        rate: if duration > 0.0 {
            (n - 1) as f64 / duration
        } else {
            0.0
        },
        t_first: 0.0,
        duration,
        torque: TorqueSummary::Commands {
            count: r.command_tau.len(),
            min,
            max,
            clock_offset: r.clock_offset,
        },
        z_span: 0.0,
    };
    let recording = Recording {
        rate: summary.rate,
        t: r.t.clone(),
        markers: vec![marker],
        torque: None,
    };
    Ok(Observed {
        summary,
        observation: Observation {
            t: r.t,
            xy: r.xy,
            torque: TorqueInput::Commands {
                t: r.command_t,
                tau: r.command_tau,
            },
        },
        recording,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_read_back_with_the_clock_offset_removed() {
        // Source clock 100 s ahead of the host's; frames reach the host 2..5
        // ms after their exposure; commands at host 0.010 and 0.014 s.
        let mut text = format!("# a run\n{RECORD_HEADER}\n");
        for k in 0..5u64 {
            let s = 100.0 + 0.001 * k as f64;
            let late = 0.002 + 0.001 * (k % 4) as f64;
            let tcp = (k != 2).then_some([0.1 * k as f64, -0.2]);
            text += &frame_row(s - 100.0 + late, s, 7 + k, tcp);
            text.push('\n');
        }
        text += &command_row(0.010, 0.05);
        text.push('\n');
        text += &command_row(0.014, -0.03);
        text.push('\n');
        assert!(is_rig_record(&text));
        let r = parse_rig_record(&text, Path::new("r.csv")).unwrap();
        assert!((r.clock_offset - (-100.0 + 0.002)).abs() < 1e-9);
        assert_eq!(r.t.len(), 5);
        assert!((r.t[4] - 0.004).abs() < 1e-9);
        assert!(r.xy[2][0].is_nan());
        // Host 0.010 s is source 100.008 s, 0.008 s after the first frame.
        assert!((r.command_t[0] - 0.008).abs() < 1e-9, "{:?}", r.command_t);
        assert_eq!(r.command_tau, vec![0.05, -0.03]);
        let o = observe_rig_record(&text, Path::new("r.csv")).unwrap();
        assert_eq!(o.summary.missing, 1);
        assert!(matches!(o.observation.torque, TorqueInput::Commands { .. }));
    }

    #[test]
    fn a_bad_row_is_named_with_its_line() {
        let text = format!("{RECORD_HEADER}\nframe,0.1,0.1,1,0.1,x,\n");
        let e = parse_rig_record(&text, Path::new("r.csv")).unwrap_err();
        assert!(e.to_string().starts_with("r.csv:2: rig record: y"), "{e}");
        assert!(!is_rig_record("t,x,y\n0,1,2\n"));
    }
}
