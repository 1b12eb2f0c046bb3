//! `hfm plot elastic`: Fig. 4's coverage of the chain against the stiffness
//! of springs in its passive joints (the paper's future work), one line per
//! start set and rest angle, the limp chain's coverage as dashed levels.

use super::args::{ModelArgs, OutArgs, SweptCoverageArgs};
use super::{opts, Ctx, Figure};
use crate::args::{list, parse_list, List};
use crate::common;
use crate::exit::usage;
use anyhow::Result;
use clap::Args;
use hfm_core::text::short;
use hfm_plot::{ElasticAxis, ElasticSeries, ElasticView};
use hfm_study::elastic::elastic;

/// The default stiffness values of `hfm plot elastic`, N m/rad.
pub const ELASTIC_STIFFNESS: [f64; 6] = [0.001, 0.003, 0.01, 0.03, 0.1, 0.3];

/// The coverage against the joints' stiffness.
#[derive(Debug, Clone, Args)]
pub struct ElasticArgs {
    #[arg(long, value_name = "K[,K..]", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Figure",
          help = format!("Spring stiffness in every passive joint, N m/rad, positive (they \
                          replace --stiffness) [default: {}]", list(&ELASTIC_STIFFNESS)))]
    pub sweep_stiffness: Option<List>,

    /// The springs' rest angles, rad, relative: one line per value and start set
    /// [default: 0]
    #[arg(long, value_name = "Q[,Q..]", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Figure")]
    pub sweep_rest_angle: Option<List>,

    #[command(flatten)]
    pub coverage: SweptCoverageArgs,

    #[command(flatten)]
    pub out: OutArgs,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// The start sets' labels, in [`hfm_study::elastic::ElasticRow::coverage`]'s order.
const SETS: [&str; 3] = ["start 0", "starts 0, 180", "starts 0, 90, 180, 270"];

/// Draw the figure.
pub fn run(a: &ElasticArgs) -> Result<()> {
    let ctx = Ctx::new(&a.model, None)?;
    let ks = a
        .sweep_stiffness
        .as_ref()
        .map_or(ELASTIC_STIFFNESS.to_vec(), |l| l.0.clone());
    if let Some(k) = ks.iter().find(|k| !(k.is_finite() && **k > 0.0)) {
        return Err(usage(format!(
            "--sweep-stiffness {}: must be positive and finite (N m/rad; the limp chain is drawn \
             as the dashed levels)",
            short(*k)
        )));
    }
    let rests = a
        .sweep_rest_angle
        .as_ref()
        .map_or(vec![0.0], |l| l.0.clone());
    if let Some(q) = rests.iter().find(|q| !q.is_finite()) {
        return Err(usage(format!(
            "--sweep-rest-angle {q}: must be finite (rad)"
        )));
    }
    let (lo, hi, grid) = a.coverage.range()?;
    let out = Figure::open(&a.out, false)?;
    let run = |k: &[f64], q: f64| elastic(&ctx.study, k, q, lo, hi, grid);
    let limp = run(&[0.0], 0.0).map_err(common::study_error)?[0];
    let mut series = Vec::new();
    for &q in &rests {
        let rows = run(&ks, q).map_err(common::study_error)?;
        for (set, name) in SETS.iter().enumerate() {
            series.push(ElasticSeries {
                label: if q == 0.0 {
                    (*name).to_string()
                } else {
                    format!("{name}, rest angle {} rad", short(q))
                },
                set,
                rest_angle: q,
                dashed: q != 0.0,
                points: rows
                    .iter()
                    .map(|r| (r.stiffness, r.coverage[set]))
                    .collect(),
            });
        }
    }
    let levels: Vec<(String, f64)> = (SETS.iter().zip(limp.coverage))
        .map(|(n, c)| ((*n).to_string(), c))
        .collect();
    let caption = format!(
        "{}; springs replaced by the swept ones; torque range [{}, {}] N m, grid {grid}",
        ctx.caption(),
        short(lo),
        short(hi)
    );
    let view = ElasticView {
        series: &series,
        limp: &levels,
        axis: ElasticAxis::Joints,
    };
    let bytes = hfm_plot::render(
        &view,
        out.format().expect("a still figure"),
        &opts(&a.out, caption),
    )?;
    let best = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(0.0, f64::max);
    out.write(
        &bytes,
        &format!(
            " (limp {:.1} % from start 0; best {:.1} %)",
            100.0 * limp.coverage[0],
            100.0 * best
        ),
    )
}
