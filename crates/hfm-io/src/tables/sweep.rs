//! The constant-torque family in long form: one row per sample,
//! `torque,start,t,x,y,r,phi` (`hfm sweep -o`), read back as family members.

use super::Table;
use crate::error::Result;
use crate::format_f64;
use hfm_core::analysis::{CyclePath, Member};
use std::collections::HashMap;
use std::io::{self, Write};
use std::path::Path;

/// Write the members' paths.
pub fn write_sweep(w: &mut impl Write, members: &[Member]) -> io::Result<()> {
    w.write_all(b"torque,start,t,x,y,r,phi\n")?;
    let mut line = String::new();
    for m in members {
        let p: &CyclePath = &m.path;
        let (tau, start) = (format_f64(p.torque), m.start.to_string());
        for i in 0..p.len() {
            line.clear();
            line.push_str(&tau);
            line.push(',');
            line.push_str(&start);
            for v in [p.t[i], p.x[i], p.y[i], p.r(i), p.phi[i]] {
                line.push(',');
                line.push_str(&format_f64(v));
            }
            line.push('\n');
            w.write_all(line.as_bytes())?;
        }
    }
    Ok(())
}

/// Read the paths back, one member per (torque, start), in the order of the file.
pub fn read_sweep(path: &Path) -> Result<Vec<Member>> {
    let names = ["torque", "start", "t", "x", "y", "phi"];
    let csv = Table::read(path, &names)?;
    let c: Vec<usize> = names.iter().map(|n| csv.col(n)).collect();
    let mut members: Vec<Member> = Vec::new();
    let mut index: HashMap<(u64, u64), usize> = HashMap::new();
    for i in 0..csv.rows.len() {
        // Every cell finite: a NaN or an infinity is no path (issue 14: a
        // NaN row was drawn as a gap and reported as success).
        let v: Vec<f64> = c.iter().map(|&k| csv.finite(i, k)).collect::<Result<_>>()?;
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
        return Err(csv.bad("no data rows".into()));
    }
    Ok(members)
}
