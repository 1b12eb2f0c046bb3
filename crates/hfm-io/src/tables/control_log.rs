//! The control log: one row per control tick, `t,x,y,r,phi,r_desired,error,tau`
//! (`hfm control -o`, `--open-output`), read back as a [`LoopRecord`] - also
//! from an `hfm rig run` log, whose command column is `tau_cmd`.

use super::Table;
use crate::error::Result;
use crate::format_f64;
use hfm_core::control::{LoopRecord, Measurement, RadialPid, Tick};
use std::io::{self, Write};
use std::path::Path;

/// Write the ticks. For an open loop (`pid` given), `r_desired` and `error`
/// are what the PID would have seen at each tick in its engage..hold window.
pub fn write_ticks(w: &mut impl Write, ticks: &[Tick], pid: Option<&RadialPid>) -> io::Result<()> {
    w.write_all(b"t,x,y,r,phi,r_desired,error,tau\n")?;
    let opt = |v: Option<f64>| v.map(format_f64).unwrap_or_default();
    let mut held = false;
    for k in ticks {
        let (rd, e) = match pid {
            None => (k.r_desired, k.error),
            Some(p) => {
                let swept = p.tau0.signum() * k.measured.phi;
                held |= swept >= p.hold_angle;
                let rd = p.desired_radius(k.measured.phi);
                if held {
                    (rd, None)
                } else if swept >= p.engage_angle && rd.is_some() {
                    (rd, rd.map(|rd| k.measured.r - rd))
                } else {
                    (None, None)
                }
            }
        };
        writeln!(
            w,
            "{},{},{},{},{},{},{},{}",
            format_f64(k.t),
            format_f64(k.tcp[0]),
            format_f64(k.tcp[1]),
            format_f64(k.r),
            format_f64(k.phi),
            opt(rd),
            opt(e),
            format_f64(k.command)
        )?;
    }
    Ok(())
}

/// Read a control log or a rig log as ticks (rows without a measurement -
/// skipped deadlines of the rig - are left out). The command column is
/// `tau_cmd`, else `tau`.
pub fn read_control_log(path: &Path) -> Result<LoopRecord> {
    let csv = Table::read(path, &["t", "x", "y", "phi"])?;
    let tau = ["tau_cmd", "tau"]
        .into_iter()
        .find(|n| csv.find(n).is_some())
        .ok_or_else(|| {
            csv.bad("no torque column (tau_cmd of `hfm rig run`, tau of `hfm control`)".into())
        })?;
    let (ct, cx, cy, cphi, ctau) = (
        csv.col("t"),
        csv.col("x"),
        csv.col("y"),
        csv.col("phi"),
        csv.col(tau),
    );
    let (crd, ce) = (csv.find("r_desired"), csv.find("error"));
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
        return Err(csv.bad("fewer than two rows with a measurement".into()));
    }
    Ok(LoopRecord {
        ticks,
        passage: None,
        completed: true,
        path: None,
    })
}
