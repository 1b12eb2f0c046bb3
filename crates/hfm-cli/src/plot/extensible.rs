//! `hfm plot extensible`: Fig. 4's coverage against the axial stiffness of
//! extensible links (the paper's future work), one solid line per start set
//! for the ideal disk (the farthest traced TCP) and a dashed one for the
//! rigid disk, the rigid chain's coverage as light dashed levels.

use super::args::{ModelArgs, OutArgs, SweptCoverageArgs};
use super::{opts, Ctx, Figure};
use crate::args::{list, parse_list, List};
use crate::common;
use crate::exit::usage;
use anyhow::Result;
use clap::Args;
use hfm_core::text::short;
use hfm_plot::{ElasticAxis, ElasticSeries, ElasticView};
use hfm_study::elastic::{elastic, extensible};

/// The default axial stiffness values of `hfm plot extensible`, N/m.
pub const AXIAL_STIFFNESS: [f64; 5] = [300.0, 1000.0, 3000.0, 1e4, 1e5];

/// The default axial damping of `hfm plot extensible`, N s/m.
pub const AXIAL_DAMPING: f64 = 0.05;

/// The coverage against the links' axial stiffness.
#[derive(Debug, Clone, Args)]
pub struct ExtensibleArgs {
    #[arg(long, value_name = "KA[,KA..]", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Figure",
          help = format!("Axial stiffness of every link, N/m, positive [default: {}]",
                         list(&AXIAL_STIFFNESS)))]
    pub sweep_axial_stiffness: Option<List>,

    #[arg(long, value_name = "CA", allow_negative_numbers = true, help_heading = "Figure",
          help = format!("Axial damping of every link, N s/m [default: {}]", short(AXIAL_DAMPING)))]
    pub sweep_axial_damping: Option<f64>,

    #[command(flatten)]
    pub coverage: SweptCoverageArgs,

    #[command(flatten)]
    pub out: OutArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// The start sets' labels, in [`hfm_study::elastic::ExtensibleRow::coverage`]'s order.
const SETS: [&str; 3] = ["start 0", "starts 0, 180", "starts 0, 90, 180, 270"];

/// Draw the figure.
pub fn run(a: &ExtensibleArgs) -> Result<()> {
    let ctx = Ctx::new(&a.model, None)?;
    let ks = a
        .sweep_axial_stiffness
        .as_ref()
        .map_or(AXIAL_STIFFNESS.to_vec(), |l| l.0.clone());
    if let Some(k) = ks.iter().find(|k| !(k.is_finite() && **k > 0.0)) {
        return Err(usage(format!(
            "--sweep-axial-stiffness {}: must be positive and finite (N/m; the rigid chain is \
             drawn as the dashed levels)",
            short(*k)
        )));
    }
    let damping = a.sweep_axial_damping.unwrap_or(AXIAL_DAMPING);
    if !(damping.is_finite() && damping >= 0.0) {
        return Err(usage(format!(
            "--sweep-axial-damping {}: must be non-negative and finite (N s/m)",
            short(damping)
        )));
    }
    let (lo, hi, grid) = a.coverage.range()?;
    let out = Figure::open(&a.out, false)?;
    let rigid = elastic(&ctx.study, &[0.0], 0.0, lo, hi, grid).map_err(common::study_error)?[0];
    let rows = extensible(&ctx.study, &ks, damping, lo, hi, grid).map_err(common::study_error)?;
    let mut series = Vec::new();
    for (set, name) in SETS.iter().enumerate() {
        for (dashed, what) in [(false, "ideal disk"), (true, "rigid disk")] {
            series.push(ElasticSeries {
                label: format!("{name}, {what}"),
                set,
                rest_angle: 0.0,
                dashed,
                points: rows
                    .iter()
                    .map(|r| {
                        let c = if dashed {
                            r.rigid_disk_coverage[set]
                        } else {
                            r.coverage[set]
                        };
                        (r.axial_stiffness, c)
                    })
                    .collect(),
            });
        }
    }
    let levels: Vec<(String, f64)> = (SETS.iter().zip(rigid.coverage))
        .map(|(n, c)| ((*n).to_string(), c))
        .collect();
    let disks: Vec<String> = rows
        .iter()
        .map(|r| format!("{:.3} m", r.disk_radius))
        .collect();
    let caption = format!(
        "{}; axial damping {} N s/m; ideal disks {}; torque range [{}, {}] N m, grid {grid}",
        ctx.caption(),
        short(damping),
        disks.join(", "),
        short(lo),
        short(hi)
    );
    let view = ElasticView {
        series: &series,
        limp: &levels,
        axis: ElasticAxis::Axial,
    };
    let bytes = hfm_plot::render(
        &view,
        out.format().expect("a still figure"),
        &opts(&a.out, caption),
    )?;
    let widest = rows.iter().map(|r| r.disk_radius).fold(0.0, f64::max);
    out.write(
        &bytes,
        &format!(
            " (rigid {:.1} % from start 0; the softest links reach {:.3} m)",
            100.0 * rigid.coverage[0],
            widest
        ),
    )
}
