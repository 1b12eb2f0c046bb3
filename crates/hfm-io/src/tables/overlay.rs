//! The identification overlay: one row per frame,
//! `recording,t,x_measured,y_measured,x_fitted,y_fitted,residual`
//! (`hfm identify --overlay`), read back per recording.

use super::Table;
use crate::error::Result;
use crate::format_f64;
use hfm_core::identify::{Fit, Observation};
use std::io::{self, Write};
use std::path::Path;

/// One recording of an overlay: its label, times (s), measured and fitted
/// TCP positions (m; NaN where the marker was missing).
#[derive(Debug, Clone, PartialEq)]
pub struct OverlayRecording {
    /// The `recording` column.
    pub label: String,
    /// Times, s.
    pub t: Vec<f64>,
    /// Measured positions, m.
    pub measured: Vec<[f64; 2]>,
    /// Fitted positions, m.
    pub fitted: Vec<[f64; 2]>,
}

/// Write the recordings beside the fit's predictions.
pub fn write_overlay(w: &mut impl Write, obs: &[Observation], fit: &Fit) -> io::Result<()> {
    w.write_all(b"recording,t,x_measured,y_measured,x_fitted,y_fitted,residual\n")?;
    for (r, (o, pred)) in obs.iter().zip(&fit.predicted).enumerate() {
        for ((t, m), q) in o.t.iter().zip(&o.xy).zip(pred) {
            let present = !m[0].is_nan() && !m[1].is_nan();
            let cell = |v: f64| {
                if present {
                    format_f64(v)
                } else {
                    String::new()
                }
            };
            writeln!(
                w,
                "{r},{},{},{},{},{},{}",
                format_f64(*t),
                cell(m[0]),
                cell(m[1]),
                format_f64(q[0]),
                format_f64(q[1]),
                cell((m[0] - q[0]).hypot(m[1] - q[1]))
            )?;
        }
    }
    Ok(())
}

/// Read an overlay back, one entry per run of equal `recording` labels.
pub fn read_overlay(path: &Path) -> Result<Vec<OverlayRecording>> {
    let names = [
        "recording",
        "t",
        "x_measured",
        "y_measured",
        "x_fitted",
        "y_fitted",
    ];
    let csv = Table::read(path, &names)?;
    let c: Vec<usize> = names.iter().map(|n| csv.col(n)).collect();
    let mut out: Vec<OverlayRecording> = Vec::new();
    for r in 0..csv.rows.len() {
        let label = csv.rows[r].get(c[0]).cloned().unwrap_or_default();
        let v: Vec<f64> = c[1..]
            .iter()
            .map(|&k| csv.num(r, k))
            .collect::<Result<_>>()?;
        if out.last().is_none_or(|o| o.label != label) {
            out.push(OverlayRecording {
                label,
                t: vec![],
                measured: vec![],
                fitted: vec![],
            });
        }
        let o = out.last_mut().expect("pushed");
        o.t.push(v[0]);
        o.measured.push([v[1], v[2]]);
        o.fitted.push([v[3], v[4]]);
    }
    if out.is_empty() {
        return Err(csv.bad("no data rows".into()));
    }
    Ok(out)
}
