//! One first-cycle path: one row per sample, `t,x,y,r,phi` (`hfm reach -o`,
//! the chosen torque's path).

use super::Table;
use crate::error::Result;
use crate::format_f64;
use hfm_core::analysis::CyclePath;
use std::io::{self, Write};
use std::path::Path;

/// Write the path's samples (`r` is the TCP's distance from the motor axis).
pub fn write_path(w: &mut impl Write, p: &CyclePath) -> io::Result<()> {
    w.write_all(b"t,x,y,r,phi\n")?;
    for i in 0..p.len() {
        writeln!(
            w,
            "{},{},{},{},{}",
            format_f64(p.t[i]),
            format_f64(p.x[i]),
            format_f64(p.y[i]),
            format_f64(p.r(i)),
            format_f64(p.phi[i])
        )?;
    }
    Ok(())
}

/// Read a path back. The file holds neither the torque nor whether the
/// first cycle completed: the path gets `torque` and `completed = true`.
pub fn read_path(path: &Path, torque: f64) -> Result<CyclePath> {
    let names = ["t", "x", "y", "phi"];
    let csv = Table::read(path, &names)?;
    let c: Vec<usize> = names.iter().map(|n| csv.col(n)).collect();
    let mut p = CyclePath {
        torque,
        t: Vec::with_capacity(csv.rows.len()),
        x: Vec::with_capacity(csv.rows.len()),
        y: Vec::with_capacity(csv.rows.len()),
        phi: Vec::with_capacity(csv.rows.len()),
        completed: true,
    };
    for i in 0..csv.rows.len() {
        p.t.push(csv.num(i, c[0])?);
        p.x.push(csv.num(i, c[1])?);
        p.y.push(csv.num(i, c[2])?);
        p.phi.push(csv.num(i, c[3])?);
    }
    Ok(p)
}
