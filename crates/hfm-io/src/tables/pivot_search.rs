//! A search over peg positions (`hfm pivot --search ... -o`): one row per
//! position, `x,y,radius,torque,arrival,pivot_onset,nearest_median,
//! nearest_spread,at_arrival_spread,spread_ratio`; the columns after
//! `radius` are empty where the position has no pivoting torque.

use super::Table;
use crate::error::Result;
use crate::format_f64;
use hfm_core::control::pivot::PivotSearch;
use std::io::{self, Write};
use std::path::Path;

/// The columns, in order.
pub const COLUMNS: [&str; 10] = [
    "x",
    "y",
    "radius",
    "torque",
    "arrival",
    "pivot_onset",
    "nearest_median",
    "nearest_spread",
    "at_arrival_spread",
    "spread_ratio",
];

/// One position read back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PegRow {
    /// The peg `(x, y, R)`, m.
    pub peg: [f64; 3],
    /// Its spread over the free chain's (`None`: no pivoting torque).
    pub spread_ratio: Option<f64>,
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, format_f64)
}

/// Write the trials of `s`.
pub fn write_pivot_search(w: &mut impl Write, s: &PivotSearch) -> io::Result<()> {
    writeln!(w, "{}", COLUMNS.join(","))?;
    for t in &s.trials {
        let a = t.pivot.arm();
        let p = a.map(|a| &a.approach);
        let cells = [
            Some(t.peg.x),
            Some(t.peg.y),
            Some(t.peg.radius),
            a.map(|a| a.torque),
            p.map(|p| p.arrival),
            p.and_then(|p| p.pivot_onset),
            p.and_then(|p| p.nearest.median),
            p.map(|p| p.nearest_spread),
            p.map(|p| p.at_arrival_spread),
            t.spread_ratio,
        ];
        let row: Vec<String> = cells.into_iter().map(cell).collect();
        writeln!(w, "{}", row.join(","))?;
    }
    Ok(())
}

/// Read the positions back, in the order of the file.
pub fn read_pivot_search(path: &Path) -> Result<Vec<PegRow>> {
    let names = ["x", "y", "radius", "spread_ratio"];
    let csv = Table::read(path, &names)?;
    let c: Vec<usize> = names.iter().map(|n| csv.col(n)).collect();
    (0..csv.rows.len())
        .map(|i| {
            let ratio = csv.num(i, c[3])?;
            Ok(PegRow {
                peg: [csv.num(i, c[0])?, csv.num(i, c[1])?, csv.num(i, c[2])?],
                spread_ratio: ratio.is_finite().then_some(ratio),
            })
        })
        .collect()
}
