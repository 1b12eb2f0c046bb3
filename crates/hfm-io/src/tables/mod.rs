//! The CSV tables the commands write and `hfm plot --input` reads back, one
//! module per format with its writer and its reader: the constant-torque
//! family ([`sweep`]), the coverage raster ([`raster`]), the identification
//! overlay ([`overlay`]), the control log ([`control_log`]), the Monte-Carlo
//! bands ([`bands`]), one first-cycle path ([`cycle_path`]) and a search over
//! peg positions ([`pivot_search`]). Numbers are
//! written with [`crate::format_f64`] (shortest digits that round-trip), so a
//! table read back holds the very numbers computed.

pub mod bands;
pub mod control_log;
pub mod cycle_path;
pub mod overlay;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod pivot_search;
pub mod raster;
pub mod records;
pub mod sweep;
pub mod targets;

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// A CSV table by column name: `#` lines and blank lines are skipped, an
/// empty cell reads as NaN.
#[derive(Debug, Clone)]
pub(crate) struct Table {
    pub(crate) names: Vec<String>,
    pub(crate) rows: Vec<Vec<String>>,
    /// The line of the file (1-based) of each row, for messages.
    lines: Vec<usize>,
    path: PathBuf,
}

impl Table {
    /// Read `path`, which must have the `required` columns.
    pub(crate) fn read(path: &Path, required: &[&str]) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::ReadTable {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path, required)
    }

    pub(crate) fn parse(text: &str, path: &Path, required: &[&str]) -> Result<Self> {
        let mut lines = text
            .lines()
            .map(str::trim)
            .enumerate()
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (_, header) = lines
            .next()
            .ok_or_else(|| Self::bad_at(path, "the file is empty".into()))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_owned()).collect();
        for r in required {
            if !names.iter().any(|n| n == r) {
                return Err(Self::bad_at(
                    path,
                    format!("no column {r:?} (expected {})", required.join(",")),
                ));
            }
        }
        let (lines, rows) = lines
            .map(|(i, l)| (i + 1, l.split(',').map(|s| s.trim().to_owned()).collect()))
            .unzip();
        Ok(Self {
            names,
            rows,
            lines,
            path: path.to_path_buf(),
        })
    }

    fn bad_at(path: &Path, problem: String) -> Error {
        Error::Table {
            path: path.to_path_buf(),
            problem,
        }
    }

    /// An error about this table.
    pub(crate) fn bad(&self, problem: String) -> Error {
        Self::bad_at(&self.path, problem)
    }

    /// The index of a column (a required one: 0 if absent).
    pub(crate) fn col(&self, name: &str) -> usize {
        self.names.iter().position(|n| n == name).unwrap_or(0)
    }

    /// The index of an optional column.
    pub(crate) fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The number in data row `row` (0-based), column `col`; NaN if empty.
    pub(crate) fn num(&self, row: usize, col: usize) -> Result<f64> {
        let cell = self.rows[row].get(col).map(String::as_str).unwrap_or("");
        if cell.is_empty() {
            return Ok(f64::NAN);
        }
        cell.parse().map_err(|_| {
            self.bad(format!(
                "data row {}: {:?} in column {} is not a number",
                row + 1,
                cell,
                self.names[col]
            ))
        })
    }

    /// The number in data row `row`, column `col`, which must be finite:
    /// an empty cell, NaN or an infinity is an error naming the line of the
    /// file and the column.
    pub(crate) fn finite(&self, row: usize, col: usize) -> Result<f64> {
        let v = self.num(row, col)?;
        if v.is_finite() {
            return Ok(v);
        }
        let cell = self.rows[row].get(col).map(String::as_str).unwrap_or("");
        let what = if cell.is_empty() {
            "an empty cell".to_owned()
        } else {
            format!("{cell:?}")
        };
        Err(self.bad(format!(
            "line {}, column {}: {what} is not a finite number",
            self.lines[row], self.names[col]
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 14: `hfm plot paths --input` drew a sweep CSV with NaN and inf
    /// rows and reported success; the reader now names the file's line
    /// (counting the header and comments) and the column.
    #[test]
    fn a_sweep_with_nan_or_inf_names_the_line_and_column() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("family.csv");
        for (cell, line, col, shown) in [
            ("NaN", 4, "x", "\"NaN\""),
            ("inf", 4, "x", "\"inf\""),
            ("", 4, "x", "an empty cell"),
        ] {
            std::fs::write(
                &f,
                format!(
                    "# a comment\ntorque,start,t,x,y,r,phi\n0.05,0,0,0,-0.18,0.18,0\n\
                     0.05,0,0.01,{cell},-0.17,0.17,0.1\n"
                ),
            )
            .unwrap();
            let e = sweep::read_sweep(&f).unwrap_err();
            assert!(e.is_input());
            let msg = e.to_string();
            assert!(msg.contains("family.csv"), "{msg}");
            assert!(
                msg.contains(&format!("line {line}, column {col}: {shown}")),
                "{msg}"
            );
        }
        std::fs::write(
            &f,
            "torque,start,t,x,y,r,phi\n0.05,0,0,0,-0.18,0.18,0\n0.05,0,-inf,0,0,0,0\n",
        )
        .unwrap();
        let msg = sweep::read_sweep(&f).unwrap_err().to_string();
        assert!(msg.contains("line 3, column t"), "{msg}");
    }
}
