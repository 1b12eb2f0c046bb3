//! The CSV tables the commands write and `hfm plot --input` reads back, one
//! module per format with its writer and its reader: the constant-torque
//! family ([`sweep`]), the coverage raster ([`raster`]), the identification
//! overlay ([`overlay`]), the control log ([`control_log`]), the Monte-Carlo
//! bands ([`bands`]) and one first-cycle path ([`cycle_path`]). Numbers are
//! written with [`crate::format_f64`] (shortest digits that round-trip), so a
//! table read back holds the very numbers computed.

pub mod bands;
pub mod control_log;
pub mod cycle_path;
pub mod overlay;
pub mod raster;
pub mod sweep;

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// A CSV table by column name: `#` lines and blank lines are skipped, an
/// empty cell reads as NaN.
#[derive(Debug, Clone)]
pub(crate) struct Table {
    pub(crate) names: Vec<String>,
    pub(crate) rows: Vec<Vec<String>>,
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
            .filter(|l| !l.is_empty() && !l.starts_with('#'));
        let header = lines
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
        let rows = lines
            .map(|l| l.split(',').map(|s| s.trim().to_owned()).collect())
            .collect();
        Ok(Self {
            names,
            rows,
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
}
