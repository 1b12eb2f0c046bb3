//! The Monte-Carlo bands: one row per swept polar angle that every run
//! reached, `phi_deg,mean_x,mean_y,spread` (`hfm montecarlo -o`).

use super::Table;
use crate::error::Result;
use crate::format_f64;
use hfm_core::control::montecarlo::Bands;
use std::io::{self, Write};
use std::path::Path;

/// One row of the bands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandRow {
    /// Swept polar angle, deg, signed like the torque.
    pub phi_deg: f64,
    /// The mean TCP there, m.
    pub mean: [f64; 2],
    /// The spread `sqrt(var x + var y)` there, m.
    pub spread: f64,
}

/// Write the bands, sampled every `step_deg` of swept angle in the direction
/// `sign` of the torque; angles some run never reached are left out. The
/// angle is written as `k step_deg sign` (the step's own digits, not the
/// radians converted back).
pub fn write_bands(w: &mut impl Write, b: &Bands, step_deg: f64, sign: f64) -> io::Result<()> {
    w.write_all(b"phi_deg,mean_x,mean_y,spread\n")?;
    for k in 0..b.phi.len() {
        if !(b.spread[k].is_finite() && b.mean[k][0].is_finite() && b.mean[k][1].is_finite()) {
            continue;
        }
        writeln!(
            w,
            "{},{},{},{}",
            format_f64(k as f64 * step_deg * sign),
            format_f64(b.mean[k][0]),
            format_f64(b.mean[k][1]),
            format_f64(b.spread[k])
        )?;
    }
    Ok(())
}

/// Read the bands back, one row per angle in the order of the file.
pub fn read_bands(path: &Path) -> Result<Vec<BandRow>> {
    let names = ["phi_deg", "mean_x", "mean_y", "spread"];
    let csv = Table::read(path, &names)?;
    let c: Vec<usize> = names.iter().map(|n| csv.col(n)).collect();
    (0..csv.rows.len())
        .map(|i| {
            Ok(BandRow {
                phi_deg: csv.num(i, c[0])?,
                mean: [csv.num(i, c[1])?, csv.num(i, c[2])?],
                spread: csv.num(i, c[3])?,
            })
        })
        .collect()
}
