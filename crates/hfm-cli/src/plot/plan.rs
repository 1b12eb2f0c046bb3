//! `hfm plot plan`: a torque plan (a file of `hfm plan -o`), its TCP path
//! beside its torque over time, the passage through --target marked.

use super::args::{ModelArgs, OutArgs};
use super::{target_of, Ctx, Figure};
use crate::args::{num, parse_list, List};
use crate::exit::usage;
use anyhow::{Context, Result};
use clap::Args;
use hfm_core::analysis::plan::plan_path;
use hfm_plot::PlanView;

/// A torque plan's path and torque.
#[derive(Debug, Clone, Args)]
pub struct PlanPlotArgs {
    /// The plan: a file of `hfm plan -o` (`[[segments]]` tables)
    #[arg(long, value_name = "FILE.toml", help_heading = "Figure")]
    pub plan: std::path::PathBuf,

    /// Mark this target, m, and the path's nearest approach to it
    #[arg(long, value_name = "X,Y", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Figure")]
    pub target: Option<List>,

    /// Draw the path until this time, s [default: the plan's end]
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        help_heading = "Figure"
    )]
    pub until: Option<f64>,

    #[command(flatten)]
    pub out: OutArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Draw the figure.
pub fn run(a: &PlanPlotArgs) -> Result<()> {
    let ctx = Ctx::new(&a.model, None)?;
    let plan = hfm_io::plan::load_plan(&a.plan).context("--plan")?;
    plan.validate((f64::NEG_INFINITY, f64::INFINITY))
        .map_err(|e| usage(format!("--plan {}: {e}", a.plan.display())))?;
    let target = a.target.as_ref().map(target_of).transpose()?;
    let end = plan.segments.last().map_or(0.0, |s| s.end);
    let until = a.until.unwrap_or(end);
    if !(until.is_finite() && until > 0.0) {
        return Err(usage(format!(
            "--until {}: must be positive (s)",
            num(until)
        )));
    }
    let out = Figure::open(&a.out, false)?;
    let s = &ctx.study;
    let path = plan_path(&s.chain, &ctx.start, &plan, &s.solver, until, 2e-4)
        .context("playing the plan")?;
    let near = target.map(|t| path.nearest_approach(t));
    let caption = format!(
        "{}; {}{}",
        ctx.caption(),
        hfm_io::plan::describe(&plan),
        near.map_or(String::new(), |(_, d, t)| format!(
            "; nearest approach to the target {:.2e} m at {} s",
            d,
            num((t * 1e4).round() / 1e4)
        ))
    );
    let view = PlanView {
        plan: &plan,
        path: &path,
        target,
        passage_time: near.map(|n| n.2),
        radius: s.radius,
    };
    let bytes = hfm_plot::render(
        &view,
        out.format().expect("a still figure"),
        &ctx.opts(&a.out, caption),
    )?;
    out.write(&bytes, "")
}
