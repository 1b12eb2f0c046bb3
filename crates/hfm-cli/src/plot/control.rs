//! `hfm plot control` (Fig. 8): the closed loop against its desired path,
//! read from `hfm control -o` or an `hfm rig run` log, or run with the open
//! loop beside it.

use super::args::ControlArgs;
use super::{shown, target_of, torque_flag, Ctx, Figure};
use crate::common;
use anyhow::{Context, Result};
use hfm_core::control::Gains;
use hfm_core::text::short;
use hfm_io::tables::control_log::read_control_log;
use hfm_plot::{render, ControlView};
use hfm_study::figures as fig;
use hfm_study::paper::PAPER;

/// Run the kind.
pub fn run(a: &ControlArgs) -> Result<()> {
    let ctx = Ctx::new(&a.model, Some(&a.start))?;
    let target = a.target.as_ref().map(target_of).transpose()?;
    if let Some(t) = a.torque {
        torque_flag("--torque", t)?;
    }
    if let Some(t) = a.desired_torque {
        torque_flag("--desired-torque", t)?;
    }
    let out = Figure::open(&a.out, false)?;
    let format = out.format().expect("a still figure");
    let cap = ctx.caption();
    let radius = ctx.study.radius;
    if let Some(f) = &a.input {
        let rec = read_control_log(f).context("--input")?;
        // The feed-forward: the flag, the reach solution, or the first
        // tick's command (the PID engages only after a few degrees).
        let tau0 = match (a.torque, target) {
            (Some(t), _) => t,
            (None, Some(t)) => ctx.reached(t)?.torque,
            (None, None) => rec.ticks[0].command,
        };
        let tau_d = torque_flag("--desired-torque", a.desired_torque.unwrap_or(tau0))?;
        let desired =
            hfm_core::analysis::trace(&ctx.study.chain, &ctx.start, tau_d, &ctx.study.trace_opts())
                .context("tracing the desired path")?;
        let view = ControlView {
            closed: &rec,
            open: None,
            desired: &desired,
            target,
            radius,
            details: true,
        };
        let caption = format!(
            "{cap}; the run of {} ({} ticks), desired path of {} N m",
            shown(f),
            rec.ticks.len(),
            short(tau_d)
        );
        let bytes = render(&view, format, &ctx.opts(&a.out, caption))?;
        return out.write(&bytes, "");
    }
    let seed = a.seed.unwrap_or(PAPER.control_seed);
    let (tau0, tau_d) = match target {
        Some(t) => {
            let sol = ctx.reached(t)?;
            (
                a.torque.unwrap_or(sol.torque),
                a.desired_torque.unwrap_or(sol.torque),
            )
        }
        None => (
            a.torque.unwrap_or(PAPER.control.0),
            a.desired_torque.unwrap_or(PAPER.control.1),
        ),
    };
    let o = fig::control(&ctx.study, &ctx.start, tau0, tau_d, seed, target)
        .map_err(common::study_error)?;
    let view = ControlView {
        closed: &o.closed_record,
        open: Some(&o.open_record),
        desired: &o.desired,
        target,
        radius,
        details: true,
    };
    let g = Gains::DEFAULT;
    let caption = format!(
        "{cap}; feed-forward {} N m, desired path of {} N m; radial PID Kp {} Ki {} Kd {}, \
         250 Hz, 5 % parameter error, 2 % noise, seed {seed}",
        short(tau0),
        short(tau_d),
        short(g.kp),
        short(g.ki),
        short(g.kd)
    );
    let bytes = render(&view, format, &ctx.opts(&a.out, caption))?;
    let note = match o.closed.convergence_angle {
        Some(c) => format!(
            " (closed loop converged at {} deg)",
            short((c.to_degrees() * 10.0).round() / 10.0)
        ),
        None => " (closed loop did not converge)".into(),
    };
    out.write(&bytes, &note)
}
