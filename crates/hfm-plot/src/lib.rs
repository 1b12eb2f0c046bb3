//! # hfm-plot
//!
//! The paper's figures for **hfm**, drawn with plotters on an embedded font
//! (DejaVu Sans through `ab_glyph`: no fontconfig, no freetype):
//!
//! | function | paper | shows |
//! | --- | --- | --- |
//! | [`paths_figure`] | Fig. 3 | first-cycle TCP paths of constant torques in the ideal-workspace disk |
//! | [`workspace_figure`], [`workspace_panel`] | Fig. 4 a/b/c | covered raster cells and the coverage |
//! | [`polar_figure`] | Figs. 6, 7 | paths in the r-phi plane with Monte-Carlo bands and the non-intersecting window |
//! | [`control_figure`] | Fig. 8 | closed loop vs desired (and open) path; radial error and torque |
//! | [`snapshots_figure`] | Figs. 1, 10, 11 | overlaid chain snapshots fading in time, TCP path, target |
//! | [`animation_gif`], [`frame_sequence`] | video | the chain following its path |
//! | [`fit_figure`] | identification | recorded vs fitted TCP, residuals over time |
//! | [`SpectrumView`], [`CorrelationView`], [`TraceView`] | identification | residual spectra, correlation matrix, optimisation trace |
//! | [`fit_report`] | identification | the HTML report of a fit with all of the above |
//! | [`pareto_figure`] | design study | coverage against spread of every design, the Pareto front |
//!
//! The output format follows the extension: `.svg` or `.png` (and `.gif`
//! for [`animation_gif`]). Cartesian views are in cm with equal aspect,
//! centred on the motor axis; polar angles are in degrees swept in the
//! direction of motion. Conventions are hfm-core's (MODEL.md): x right,
//! y up, positive torque counter-clockwise; [`Options::mirror`] draws the
//! paper's mirrored view instead.
//!
//! Every figure is also a value implementing [`Figure`], so it can be drawn
//! on any plotters drawing area (e.g. one cell of a larger layout).
//!
//! ```
//! use hfm_core::analysis::{trace, TraceOptions};
//! use hfm_core::{Chain, State};
//! use hfm_plot::{chain_caption, paths_figure, Options};
//!
//! let chain = Chain::paper_rig();
//! let start = State::straight(3, 0.0);
//! let paths: Vec<_> = [0.03, 0.09]
//!     .iter()
//!     .map(|&tau| trace(&chain, &start, tau, &TraceOptions::default()).unwrap())
//!     .collect();
//! let out = std::env::temp_dir().join("hfm_plot_doc_paths.svg");
//! paths_figure(&out, &paths, chain.reach(), &Options::with_caption(chain_caption(&chain)))?;
//! assert!(std::fs::read_to_string(&out)?.contains("0.09 N m"));
//! # std::fs::remove_file(&out)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The gallery example (`cargo run --release -p hfm-plot --example gallery`)
//! renders every figure from real hfm-core computations into `/tmp/gallery`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod control;
mod elastic;
mod error;
mod fit;
mod fit_diagnostics;
mod fit_report;
mod frame;
mod pareto;
mod paths;
mod pivot;
mod plan;
mod polar;
mod render;
mod snapshots;
mod style;
mod workspace;

pub use control::{control_figure, ControlView};
pub use elastic::{elastic_figure, ElasticAxis, ElasticSeries, ElasticView};
pub use error::{PlotError, Result};
pub use fit::{fit_caption, fit_figure, FitSeries, FitView};
pub use fit_diagnostics::{CorrelationView, SpectrumView, TraceView};
pub use fit_report::{fit_report, FitReportView};
pub use pareto::{pareto_figure, DesignPoint, ParetoView};
pub use paths::{paths_figure, PathsView};
pub use pivot::{pivot_figure, PegSpread, PivotView};
pub use plan::{plan_figure, PlanView};
pub use polar::{polar_figure, PolarSeries, PolarView};
pub use render::{render, save};
pub use snapshots::{
    animation_gif, animation_gif_bytes, frame_sequence, joint_positions, snapshots_figure,
    Animation, Snapshots,
};
pub use style::register_fonts;
pub use workspace::{start_tcp, workspace_figure, workspace_panel, WorkspacePanel, WorkspaceView};

use hfm_core::Chain;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// What every figure function accepts besides its data.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Options {
    /// Image size in px; `None`: the figure's own default.
    pub size: Option<(u32, u32)>,
    /// Replaces the figure's default title.
    pub title: Option<String>,
    /// Parameter line(s) under the title, e.g. [`chain_caption`]; wrapped to the width.
    pub caption: Option<String>,
    /// Draw `x -> -x`: the paper's figures, whose positive torque turns clockwise.
    pub mirror: bool,
    /// The scene's pegs `(x, y, R)`, m, drawn to scale in every Cartesian
    /// figure of the plane (paths, snapshots, animation frames, the control
    /// figure's plane); the workspace's panels carry their own.
    pub pegs: Vec<[f64; 3]>,
}

impl Options {
    /// Options with this caption.
    pub fn with_caption(caption: impl Into<String>) -> Self {
        Self {
            caption: Some(caption.into()),
            ..Self::default()
        }
    }

    /// The title: the user's, or the figure's default.
    pub(crate) fn title_or(&self, default: impl Into<String>) -> String {
        self.title.clone().unwrap_or_else(|| default.into())
    }
}

/// The output formats of the still figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics (text as `<text>`, paths as `<polyline>`).
    Svg,
    /// PNG bitmap.
    Png,
}

impl Format {
    /// The format named by `path`'s extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match ext.as_str() {
            "svg" => Ok(Format::Svg),
            "png" => Ok(Format::Png),
            _ => Err(PlotError::UnsupportedFormat {
                path: path.to_path_buf(),
                extension: ext,
                expected: ".svg or .png",
            }),
        }
    }

    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }
}

/// A figure that can be drawn on any plotters drawing area.
pub trait Figure {
    /// The image size used when [`Options::size`] is `None`, px.
    fn default_size(&self) -> (u32, u32);
    /// Draw the figure (title, caption, panels, legends) on `area`, which the
    /// caller has filled with the background. Call [`register_fonts`] first.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, opts: &Options)
        -> Result<()>;
}

pub(crate) fn check_size(size: (u32, u32)) -> Result<(u32, u32)> {
    for v in [size.0, size.1] {
        if !(16..=20_000).contains(&v) {
            return Err(PlotError::InvalidOption {
                field: "size",
                value: v as f64,
                requirement: "each side must lie in 16..=20000 px",
            });
        }
    }
    Ok(size)
}

/// The chain's parameters in one line, for [`Options::caption`]:
/// `N = 3, L = 6 cm, m = 13 g, b = 1.5e-4 N m s/rad` (lists where they differ),
/// and the joint springs if the chain has them.
pub fn chain_caption(chain: &Chain) -> String {
    fn list(v: &[f64], scale: f64, fmt: impl Fn(f64) -> String) -> String {
        if v.iter().all(|x| *x == v[0]) {
            fmt(v[0] * scale)
        } else {
            let items: Vec<String> = v.iter().map(|x| fmt(x * scale)).collect();
            format!("[{}]", items.join(", "))
        }
    }
    let g = |x: f64| format!("{}", (x * 1e4).round() / 1e4);
    let e = |x: f64| format!("{x:.2e}");
    let mut c = format!(
        "N = {}, L = {} cm, m = {} g, b = {} N m s/rad",
        chain.links(),
        list(chain.lengths(), 100.0, g),
        list(chain.masses(), 1000.0, g),
        list(chain.damping(), 1.0, e),
    );
    if let Some(s) = chain.springs() {
        c.push_str(&format!(
            ", springs k = {} N m/rad",
            list(s.stiffness(), 1.0, e)
        ));
        if s.rest_angle().iter().any(|&q| q != 0.0) {
            c.push_str(&format!(" at {} rad", list(s.rest_angle(), 1.0, g)));
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_follow_the_extension() {
        assert_eq!(
            Format::from_path(Path::new("a/b.SVG")).unwrap(),
            Format::Svg
        );
        assert_eq!(Format::from_path(Path::new("b.png")).unwrap(), Format::Png);
        assert!(matches!(
            Format::from_path(Path::new("b.jpg")),
            Err(PlotError::UnsupportedFormat { .. })
        ));
        assert!(Format::from_path(Path::new("noext")).is_err());
    }

    #[test]
    fn the_rig_caption_names_its_parameters() {
        let c = chain_caption(&Chain::paper_rig());
        assert_eq!(c, "N = 3, L = 6 cm, m = 13 g, b = 1.50e-4 N m s/rad");
        let springy = Chain::paper_rig().with_springs(&[0.1], &[1.0]).unwrap();
        assert_eq!(
            chain_caption(&springy),
            "N = 3, L = 6 cm, m = 13 g, b = 1.50e-4 N m s/rad, \
             springs k = [0.00e0, 1.00e-1, 1.00e-1] N m/rad at [0, 1, 1] rad"
        );
    }
}
