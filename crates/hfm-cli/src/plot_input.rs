//! The `--input` files of `hfm plot`: the CSV outputs of other subcommands.

use crate::exit::usage;
use anyhow::Result;
use hfm_core::analysis::{CyclePath, Member, Raster};
use hfm_core::control::{LoopRecord, Measurement, Tick};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A CSV file by column name; empty cells are NaN.
struct Csv {
    names: Vec<String>,
    rows: Vec<Vec<String>>,
    path: PathBuf,
}

impl Csv {
    fn read(path: &Path, required: &[&str]) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| usage(format!("cannot read --input {}: {e}", path.display())))?;
        let mut lines = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'));
        let header = lines
            .next()
            .ok_or_else(|| usage(format!("--input {}: the file is empty", path.display())))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_owned()).collect();
        for r in required {
            if !names.iter().any(|n| n == r) {
                return Err(usage(format!(
                    "--input {}: no column {r:?} (expected {})",
                    path.display(),
                    required.join(",")
                )));
            }
        }
        let rows = lines
            .map(|l| l.split(',').map(|s| s.trim().to_owned()).collect())
            .collect();
        Ok(Self {
            names,
            rows,
            path: path.to_path_buf(),
        })
    }

    fn col(&self, name: &str) -> usize {
        self.names.iter().position(|n| n == name).unwrap_or(0)
    }

    fn num(&self, row: usize, col: usize) -> Result<f64> {
        let cell = self.rows[row].get(col).map(String::as_str).unwrap_or("");
        if cell.is_empty() {
            return Ok(f64::NAN);
        }
        cell.parse().map_err(|_| {
            usage(format!(
                "--input {}: data row {}: {:?} in column {} is not a number",
                self.path.display(),
                row + 1,
                cell,
                self.names[col]
            ))
        })
    }
}

/// `hfm sweep`'s long CSV as paths, in the order of the file.
pub fn read_sweep(path: &Path) -> Result<Vec<Member>> {
    let csv = Csv::read(path, &["torque", "start", "t", "x", "y", "phi"])?;
    let c: Vec<usize> = ["torque", "start", "t", "x", "y", "phi"]
        .iter()
        .map(|n| csv.col(n))
        .collect();
    let mut members: Vec<Member> = Vec::new();
    let mut index: HashMap<(u64, u64), usize> = HashMap::new();
    for i in 0..csv.rows.len() {
        let v: Vec<f64> = c.iter().map(|&k| csv.num(i, k)).collect::<Result<_>>()?;
        let key = (v[0].to_bits(), v[1].to_bits());
        let m = *index.entry(key).or_insert_with(|| {
            members.push(Member {
                start: v[1].max(0.0) as usize,
                path: CyclePath {
                    torque: v[0],
                    t: vec![],
                    x: vec![],
                    y: vec![],
                    phi: vec![],
                    completed: true,
                },
            });
            members.len() - 1
        });
        let p = &mut members[m].path;
        p.t.push(v[2]);
        p.x.push(v[3]);
        p.y.push(v[4]);
        p.phi.push(v[5]);
    }
    if members.is_empty() {
        return Err(usage(format!("--input {}: no data rows", path.display())));
    }
    Ok(members)
}

/// `hfm workspace --raster`'s CSV (cells inside the disk) as a raster.
pub fn read_raster(path: &Path) -> Result<Raster> {
    let csv = Csv::read(path, &["i", "j", "x", "covered"])?;
    let (ci, cj, cx, cc) = (csv.col("i"), csv.col("j"), csv.col("x"), csv.col("covered"));
    let mut cells = Vec::with_capacity(csv.rows.len());
    let mut size = 0usize;
    let mut radius = f64::NAN;
    for r in 0..csv.rows.len() {
        let (i, j, x, c) = (
            csv.num(r, ci)?,
            csv.num(r, cj)?,
            csv.num(r, cx)?,
            csv.num(r, cc)?,
        );
        if !(i >= 0.0 && j >= 0.0 && i.fract() == 0.0 && j.fract() == 0.0 && i < 1e5 && j < 1e5) {
            return Err(usage(format!(
                "--input {}: data row {}: i, j must be cell indices",
                path.display(),
                r + 1
            )));
        }
        let (i, j) = (i as usize, j as usize);
        size = size.max(i + 1).max(j + 1);
        cells.push((i, j, x, c != 0.0));
    }
    if cells.is_empty() {
        return Err(usage(format!("--input {}: no data rows", path.display())));
    }
    // x of a cell = -R + (i + 0.5) 2R / size: R from the leftmost cell.
    if let Some(&(i, _, x, _)) = cells.iter().min_by_key(|c| c.0) {
        radius = x / ((2 * i + 1) as f64 / size as f64 - 1.0);
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(usage(format!(
            "--input {}: cannot infer the disk radius from the cell centres",
            path.display()
        )));
    }
    let mut raster = Raster::new(size, radius);
    for (i, j, _, c) in cells {
        raster.cells[j * size + i] = c;
    }
    Ok(raster)
}

pub type Overlay = (String, Vec<f64>, Vec<[f64; 2]>, Vec<[f64; 2]>);

/// `hfm identify`'s overlay CSV, per recording.
pub fn read_overlay(path: &Path) -> Result<Vec<Overlay>> {
    let names = [
        "recording",
        "t",
        "x_measured",
        "y_measured",
        "x_fitted",
        "y_fitted",
    ];
    let csv = Csv::read(path, &names)?;
    let c: Vec<usize> = names.iter().map(|n| csv.col(n)).collect();
    let mut out: Vec<Overlay> = Vec::new();
    for r in 0..csv.rows.len() {
        let rec = csv.rows[r].get(c[0]).cloned().unwrap_or_default();
        let v: Vec<f64> = c[1..]
            .iter()
            .map(|&k| csv.num(r, k))
            .collect::<Result<_>>()?;
        if out.last().is_none_or(|o| o.0 != rec) {
            out.push((rec, vec![], vec![], vec![]));
        }
        let o = out.last_mut().expect("pushed");
        o.1.push(v[0]);
        o.2.push([v[1], v[2]]);
        o.3.push([v[3], v[4]]);
    }
    if out.is_empty() {
        return Err(usage(format!("--input {}: no data rows", path.display())));
    }
    Ok(out)
}

/// A closed-loop run as ticks: `hfm control -o` (t,x,y,r,phi,r_desired,error,tau)
/// or an `hfm rig run` log (t,...,tau_cmd,...; skipped deadlines, with an empty
/// measurement, are left out). The command column is `tau_cmd`, else `tau`.
pub fn read_control_log(path: &Path) -> Result<LoopRecord> {
    let csv = Csv::read(path, &["t", "x", "y", "phi"])?;
    let tau = ["tau_cmd", "tau"]
        .into_iter()
        .find(|n| csv.names.iter().any(|c| c == n))
        .ok_or_else(|| {
            usage(format!(
                "--input {}: no torque column (tau_cmd of `hfm rig run`, tau of `hfm control`)",
                path.display()
            ))
        })?;
    let col = |n: &str| csv.names.iter().position(|c| c == n);
    let (ct, cx, cy, cphi, ctau) = (
        csv.col("t"),
        csv.col("x"),
        csv.col("y"),
        csv.col("phi"),
        csv.col(tau),
    );
    let (crd, ce) = (col("r_desired"), col("error"));
    let mut ticks = Vec::with_capacity(csv.rows.len());
    for i in 0..csv.rows.len() {
        let (t, x, y, phi) = (
            csv.num(i, ct)?,
            csv.num(i, cx)?,
            csv.num(i, cy)?,
            csv.num(i, cphi)?,
        );
        if !(t.is_finite() && x.is_finite() && y.is_finite() && phi.is_finite()) {
            continue;
        }
        let opt = |c: Option<usize>| -> Result<Option<f64>> {
            Ok(match c {
                Some(c) => Some(csv.num(i, c)?).filter(|v| v.is_finite()),
                None => None,
            })
        };
        let command = csv.num(i, ctau)?;
        let r = x.hypot(y);
        let m = Measurement {
            t,
            tcp: [x, y],
            r,
            phi,
        };
        ticks.push(Tick {
            t,
            tcp: [x, y],
            r,
            phi,
            measured: m,
            r_desired: opt(crd)?,
            error: opt(ce)?,
            command,
            applied: command,
        });
    }
    if ticks.len() < 2 {
        return Err(usage(format!(
            "--input {}: fewer than two rows with a measurement",
            path.display()
        )));
    }
    Ok(LoopRecord {
        ticks,
        passage: None,
        completed: true,
        path: None,
    })
}
