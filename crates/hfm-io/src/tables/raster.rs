//! The coverage raster: one row per cell inside the disk, `i,j,x,y,covered`
//! (`hfm workspace --raster`), read back as a [`Raster`].

use super::Table;
use crate::error::Result;
use crate::format_f64;
use hfm_core::analysis::Raster;
use std::io::{self, Write};
use std::path::Path;

/// Write the cells inside the disk.
pub fn write_raster(w: &mut impl Write, r: &Raster) -> io::Result<()> {
    w.write_all(b"i,j,x,y,covered\n")?;
    for j in 0..r.size {
        for i in 0..r.size {
            if !r.in_disk(i, j) {
                continue;
            }
            let [x, y] = r.center(i, j);
            let c = u8::from(r.cells[j * r.size + i]);
            writeln!(w, "{i},{j},{},{},{c}", format_f64(x), format_f64(y))?;
        }
    }
    Ok(())
}

/// Write the raster resampled in polar form ([`Raster::polar`], `nr x nphi`
/// cells): `r,phi_deg,covered`, the cell centres' radius (m) and polar angle
/// (deg, from -y, counter-clockwise), radius by radius (`hfm workspace
/// --polar-raster`).
pub fn write_polar_raster(
    w: &mut impl Write,
    r: &Raster,
    (nr, nphi): (usize, usize),
) -> io::Result<()> {
    let cells = r.polar(nr, nphi);
    w.write_all(b"r,phi_deg,covered\n")?;
    for k in 0..nr {
        let rad = (k as f64 + 0.5) / nr as f64 * r.radius;
        for l in 0..nphi {
            let deg = (l as f64 + 0.5) / nphi as f64 * 360.0;
            let c = u8::from(cells[k * nphi + l]);
            writeln!(w, "{},{},{c}", format_f64(rad), format_f64(deg))?;
        }
    }
    Ok(())
}

/// Read a raster back: its size from the largest index, its radius from the
/// centre of the leftmost cell (`x = -R + (i + 1/2) 2R / size`).
pub fn read_raster(path: &Path) -> Result<Raster> {
    let csv = Table::read(path, &["i", "j", "x", "covered"])?;
    let (ci, cj, cx, cc) = (csv.col("i"), csv.col("j"), csv.col("x"), csv.col("covered"));
    let mut cells = Vec::with_capacity(csv.rows.len());
    let mut size = 0usize;
    for r in 0..csv.rows.len() {
        let (i, j, x, c) = (
            csv.num(r, ci)?,
            csv.num(r, cj)?,
            csv.num(r, cx)?,
            csv.num(r, cc)?,
        );
        if !(i >= 0.0 && j >= 0.0 && i.fract() == 0.0 && j.fract() == 0.0 && i < 1e5 && j < 1e5) {
            return Err(csv.bad(format!("data row {}: i, j must be cell indices", r + 1)));
        }
        let (i, j) = (i as usize, j as usize);
        size = size.max(i + 1).max(j + 1);
        cells.push((i, j, x, c != 0.0));
    }
    if cells.is_empty() {
        return Err(csv.bad("no data rows".into()));
    }
    let radius = cells
        .iter()
        .min_by_key(|c| c.0)
        .map_or(f64::NAN, |&(i, _, x, _)| {
            x / ((2 * i + 1) as f64 / size as f64 - 1.0)
        });
    if !(radius.is_finite() && radius > 0.0) {
        return Err(csv.bad("cannot infer the disk radius from the cell centres".into()));
    }
    let mut raster = Raster::new(size, radius);
    for (i, j, _, c) in cells {
        raster.cells[j * size + i] = c;
    }
    Ok(raster)
}
