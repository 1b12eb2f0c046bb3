//! CSV recordings: a header row, then one row per frame.
//!
//! Columns (names configurable with [`CsvOptions`]): a time column (`t`, s),
//! the TCP's `x`, `y` and optionally `z`, an optional torque column (`tau`,
//! N m), and any number of further markers as `LABEL_x`, `LABEL_y`
//! (optionally `LABEL_z`; the suffix may be upper case). Other columns are
//! ignored. Blank lines and lines starting with `#` are skipped. An empty
//! cell or `NaN` (any case) is a missing sample; a marker with any
//! coordinate missing in a frame is missing in all three.

use super::{Marker, Recording, Units};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// How to read a CSV recording. Column names match exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvOptions {
    /// Name of the time column (s). Default `t`. If the file has no such
    /// column, [`rate`](Self::rate) must be given and `t = i / rate`.
    pub time: String,
    /// Frame rate (Hz): checked against the time column if there is one,
    /// required if there is none. Default: none (taken from the time column).
    pub rate: Option<f64>,
    /// Name of the TCP's x column. Default `x`.
    pub x: String,
    /// Name of the TCP's y column. Default `y`.
    pub y: String,
    /// Name of the TCP's z column, used if present (z is 0 without it).
    /// Default `z`.
    pub z: Option<String>,
    /// Name of the torque column (N m), used if present. Default `tau`.
    pub torque: Option<String>,
    /// Label of the marker read from the x, y, z columns. Default `TCP`.
    pub label: String,
    /// Unit of the positions. Default metres.
    pub units: Units,
    /// Field separator. Default `,`.
    pub delimiter: char,
    /// Largest allowed deviation of a time step from the nominal step, as a
    /// fraction of that step. Default `1e-3`.
    pub time_tolerance: f64,
}

impl Default for CsvOptions {
    fn default() -> Self {
        CsvOptions {
            time: "t".into(),
            rate: None,
            x: "x".into(),
            y: "y".into(),
            z: Some("z".into()),
            torque: Some("tau".into()),
            label: super::observe::DEFAULT_MARKER.into(),
            units: Units::Metres,
            delimiter: ',',
            time_tolerance: 1e-3,
        }
    }
}

/// What is wrong with a CSV recording (the file and line are in
/// [`Error::RecordingCsv`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CsvProblem {
    /// The file has no header row.
    #[error("no header row")]
    NoHeader,
    /// The file has a header but no data rows.
    #[error("no data rows")]
    NoRows,
    /// Two columns have the same name.
    #[error("duplicate column `{0}`")]
    DuplicateColumn(String),
    /// Two markers have the same label.
    #[error("duplicate marker `{0}`")]
    DuplicateMarker(String),
    /// No time column and no rate given.
    #[error("no time column `{0}` and no rate given")]
    NoTime(String),
    /// Neither the TCP columns nor any `LABEL_x, LABEL_y` pair.
    #[error("no marker columns: expected `{x}`, `{y}` or `LABEL_x`, `LABEL_y`")]
    NoMarkers {
        /// The TCP's x column name.
        x: String,
        /// The TCP's y column name.
        y: String,
    },
    /// A marker column without its partner (`A_x` without `A_y`, or the
    /// TCP's `x` without `y`).
    #[error("column `{have}` has no partner column `{missing}`")]
    IncompleteMarker {
        /// The column that is there.
        have: String,
        /// The column that is missing.
        missing: String,
    },
    /// A row has the wrong number of fields.
    #[error("expected {expected} fields, found {found}")]
    FieldCount {
        /// Fields in the header.
        expected: usize,
        /// Fields in this row.
        found: usize,
    },
    /// A cell that is not a number (or not allowed to be missing).
    #[error("column `{column}`: bad value `{value}`: {reason}")]
    BadValue {
        /// The column.
        column: String,
        /// The cell's text.
        value: String,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// Time does not increase from one row to the next.
    #[error("row {row}: time {t} s does not increase (previous row: {previous} s)")]
    NonIncreasingTime {
        /// 1-based data row.
        row: usize,
        /// Its time.
        t: f64,
        /// The previous row's time.
        previous: f64,
    },
    /// A time step differs from the nominal step.
    #[error("row {row}: time step {dt} s differs from the nominal step {expected} s (non-uniform sampling)")]
    NonUniformTime {
        /// 1-based data row (the step is from the row before it).
        row: usize,
        /// The step.
        dt: f64,
        /// The nominal step: `1 / rate`, or the median step.
        expected: f64,
    },
    /// A single row and no rate given: the rate is unknown.
    #[error("a single row: give the rate to read it")]
    TooFewRows,
    /// The given rate is not positive and finite.
    #[error("rate {0} Hz is not positive and finite")]
    BadRate(f64),
    /// A rig record's row or content ([`super::rig_record`]).
    #[error("rig record: {0}")]
    RigRecord(String),
}

/// Read a CSV recording.
pub fn read_csv_recording(path: impl AsRef<Path>, options: &CsvOptions) -> Result<Recording> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| Error::ReadRecording {
        path: path.to_path_buf(),
        source,
    })?;
    parse_csv_recording(&text, path, options)
}

/// Parse the text of a CSV recording; `origin` names it in errors.
pub fn parse_csv_recording(
    text: &str,
    origin: impl AsRef<Path>,
    options: &CsvOptions,
) -> Result<Recording> {
    let path = origin.as_ref();
    parse(text, options).map_err(|(line, problem)| Error::RecordingCsv {
        path: PathBuf::from(path),
        line,
        problem,
    })
}

type Failure = (usize, CsvProblem);

/// Column indices of one marker.
struct MarkerColumns {
    label: String,
    x: usize,
    y: usize,
    z: Option<usize>,
}

fn unquote(s: &str) -> &str {
    let s = s.trim();
    s.strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .map_or(s, str::trim)
}

fn parse(text: &str, o: &CsvOptions) -> std::result::Result<Recording, Failure> {
    if let Some(rate) = o.rate {
        if !(rate.is_finite() && rate > 0.0) {
            return Err((0, CsvProblem::BadRate(rate)));
        }
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| {
            let l = l.trim();
            !l.is_empty() && !l.starts_with('#')
        });
    let (header_line, header) = lines.next().ok_or((0, CsvProblem::NoHeader))?;
    let names: Vec<&str> = header.split(o.delimiter).map(unquote).collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err((header_line, CsvProblem::DuplicateColumn(n.to_string())));
        }
    }
    let find = |name: &str| names.iter().position(|n| *n == name);
    let time = find(&o.time);
    if time.is_none() && o.rate.is_none() {
        return Err((header_line, CsvProblem::NoTime(o.time.clone())));
    }
    let torque = o.torque.as_deref().and_then(find);
    let markers = marker_columns(&names, o).map_err(|p| (header_line, p))?;

    let mut t = Vec::new();
    let mut lines_of_rows = Vec::new();
    let mut xyz: Vec<[Vec<f64>; 3]> = markers.iter().map(|_| Default::default()).collect();
    let mut tau = torque.map(|_| Vec::new());
    let scale = o.units.to_metres();
    for (line, row) in lines {
        let cells: Vec<&str> = row.split(o.delimiter).map(unquote).collect();
        if cells.len() != names.len() {
            return Err((
                line,
                CsvProblem::FieldCount {
                    expected: names.len(),
                    found: cells.len(),
                },
            ));
        }
        let cell = |i: usize| -> std::result::Result<f64, Failure> {
            number(cells[i]).map_err(|reason| {
                (
                    line,
                    CsvProblem::BadValue {
                        column: names[i].to_string(),
                        value: cells[i].to_string(),
                        reason,
                    },
                )
            })
        };
        if let Some(ti) = time {
            let v = cell(ti)?;
            if v.is_nan() {
                return Err((
                    line,
                    CsvProblem::BadValue {
                        column: names[ti].to_string(),
                        value: cells[ti].to_string(),
                        reason: "time must be given in every row",
                    },
                ));
            }
            if let Some(&previous) = t.last() {
                if v <= previous {
                    return Err((
                        line,
                        CsvProblem::NonIncreasingTime {
                            row: t.len() + 1,
                            t: v,
                            previous,
                        },
                    ));
                }
            }
            t.push(v);
        } else {
            t.push(f64::NAN); // filled in from the rate below
        }
        lines_of_rows.push(line);
        for (m, out) in markers.iter().zip(xyz.iter_mut()) {
            let mut p = [cell(m.x)?, cell(m.y)?, m.z.map_or(Ok(0.0), cell)?];
            if p.iter().any(|v| v.is_nan()) {
                p = [f64::NAN; 3];
            }
            for (c, v) in out.iter_mut().zip(p) {
                c.push(v * scale);
            }
        }
        if let (Some(ti), Some(tau)) = (torque, tau.as_mut()) {
            tau.push(cell(ti)?);
        }
    }
    if t.is_empty() {
        return Err((header_line, CsvProblem::NoRows));
    }

    let rate = match (time, o.rate) {
        (None, Some(rate)) => {
            for (i, v) in t.iter_mut().enumerate() {
                *v = i as f64 / rate;
            }
            rate
        }
        (Some(_), given) => {
            let n = t.len();
            // The nominal step: the median step, so that the row reported
            // is the one where the sampling goes wrong.
            let nominal = match given {
                Some(rate) => 1.0 / rate,
                None if n < 2 => return Err((lines_of_rows[0], CsvProblem::TooFewRows)),
                None => {
                    let mut dt: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
                    dt.sort_by(f64::total_cmp);
                    dt[dt.len() / 2]
                }
            };
            // A step of k nominal steps (k >= 2) is k - 1 missing samples (a
            // rig log's skipped deadlines): filled in below, not an error.
            let mut gaps: Vec<(usize, usize)> = Vec::new();
            for i in 1..n {
                let dt = t[i] - t[i - 1];
                let k = (dt / nominal).round();
                if (2.0..=MAX_GAP_STEPS).contains(&k)
                    && (dt - k * nominal).abs() <= o.time_tolerance * nominal
                {
                    gaps.push((i, k as usize - 1));
                    continue;
                }
                if (dt - nominal).abs() > o.time_tolerance * nominal {
                    return Err((
                        lines_of_rows[i],
                        CsvProblem::NonUniformTime {
                            row: i + 1,
                            dt,
                            expected: nominal,
                        },
                    ));
                }
            }
            if !gaps.is_empty() {
                fill_gaps(&mut t, &gaps, |prev, j| prev + j as f64 * nominal);
                for [x, y, z] in xyz.iter_mut() {
                    for v in [x, y, z] {
                        fill_gaps(v, &gaps, |_, _| f64::NAN);
                    }
                }
                // The command in force is held over the missing samples.
                if let Some(tau) = tau.as_mut() {
                    fill_gaps(tau, &gaps, |prev, _| prev);
                }
            }
            let n = t.len();
            // Uniform: the mean step is the best estimate of the rate.
            given.unwrap_or((n - 1) as f64 / (t[n - 1] - t[0]))
        }
        (None, None) => unreachable!("checked at the header"),
    };

    Ok(Recording {
        rate,
        t,
        markers: markers
            .into_iter()
            .zip(xyz)
            .map(|(m, [x, y, z])| Marker {
                label: m.label,
                x,
                y,
                z,
            })
            .collect(),
        torque: tau,
    })
}

/// The longest run of missing samples filled in, nominal steps; a longer
/// gap is non-uniform sampling.
const MAX_GAP_STEPS: f64 = 1000.0;

/// Insert `count` values before row `at` for each `(at, count)` of `gaps`
/// (in increasing `at`): `fill(previous value, j)` for j = 1..=count.
fn fill_gaps(v: &mut Vec<f64>, gaps: &[(usize, usize)], fill: impl Fn(f64, usize) -> f64) {
    let extra: usize = gaps.iter().map(|g| g.1).sum();
    let mut out = Vec::with_capacity(v.len() + extra);
    let mut next = gaps.iter().peekable();
    for (i, &x) in v.iter().enumerate() {
        if let Some(&&(at, count)) = next.peek() {
            if at == i {
                let prev = out.last().copied().unwrap_or(f64::NAN);
                out.extend((1..=count).map(|j| fill(prev, j)));
                next.next();
            }
        }
        out.push(x);
    }
    *v = out;
}

/// A cell's number: `NaN` for an empty cell or `NaN`, an error for text or
/// an infinity.
fn number(cell: &str) -> std::result::Result<f64, &'static str> {
    if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
        return Ok(f64::NAN);
    }
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err("not finite"),
        Err(_) => Err("not a number"),
    }
}

/// The markers' columns: the TCP's (if its x or y column is there), then
/// each `LABEL_x`/`LABEL_y` pair in the order of the x columns.
fn marker_columns(
    names: &[&str],
    o: &CsvOptions,
) -> std::result::Result<Vec<MarkerColumns>, CsvProblem> {
    let find = |name: &str| names.iter().position(|n| *n == name);
    let mut out = Vec::new();
    match (find(&o.x), find(&o.y)) {
        (Some(x), Some(y)) => out.push(MarkerColumns {
            label: o.label.clone(),
            x,
            y,
            z: o.z.as_deref().and_then(find),
        }),
        (Some(_), None) => {
            return Err(CsvProblem::IncompleteMarker {
                have: o.x.clone(),
                missing: o.y.clone(),
            })
        }
        (None, Some(_)) => {
            return Err(CsvProblem::IncompleteMarker {
                have: o.y.clone(),
                missing: o.x.clone(),
            })
        }
        (None, None) => {}
    }
    let taken: Vec<usize> = out
        .iter()
        .flat_map(|m| [Some(m.x), Some(m.y), m.z])
        .flatten()
        .collect();
    let partner = |label: &str, axis: char| {
        find(&format!("{label}_{axis}"))
            .or_else(|| find(&format!("{label}_{}", axis.to_ascii_uppercase())))
    };
    for (x, name) in names.iter().enumerate() {
        let Some(label) = name.strip_suffix("_x").or_else(|| name.strip_suffix("_X")) else {
            continue;
        };
        if label.is_empty() || taken.contains(&x) {
            continue;
        }
        let y = partner(label, 'y').ok_or_else(|| CsvProblem::IncompleteMarker {
            have: name.to_string(),
            missing: format!("{label}_y"),
        })?;
        if out.iter().any(|m| m.label == label) {
            return Err(CsvProblem::DuplicateMarker(label.to_string()));
        }
        out.push(MarkerColumns {
            label: label.to_string(),
            x,
            y,
            z: partner(label, 'z'),
        });
    }
    if out.is_empty() {
        return Err(CsvProblem::NoMarkers {
            x: o.x.clone(),
            y: o.y.clone(),
        });
    }
    Ok(out)
}
