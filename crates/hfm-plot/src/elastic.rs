//! The workspace against the joints' stiffness (the paper's future work,
//! Sec. VII: "hyperflexible elastic manipulators"): the coverage of each
//! start set as torsional springs of growing stiffness are put in the passive
//! joints, one line per start set and rest angle, with the limp chain's
//! coverage as a dashed level.

use crate::error::{PlotError, Result};
use crate::frame::{self, Axes, Key, KeyKind};
use crate::style;
use crate::{save, Figure, Options};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Opacity of the limp chain's levels (lighter than the swept lines).
const LIMP_ALPHA: f64 = 0.55;

/// One line of [`ElasticView`]: a start set at one rest angle.
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticSeries {
    /// Legend label, e.g. the start set.
    pub label: String,
    /// Index of the start set (its colour).
    pub set: usize,
    /// The springs' rest angle, rad.
    pub rest_angle: f64,
    /// A dashed line (another rest angle, or another measure), else solid.
    pub dashed: bool,
    /// `(stiffness N m/rad, coverage in [0, 1])`, stiffness positive.
    pub points: Vec<(f64, f64)>,
}

/// The data of [`elastic_figure`].
#[derive(Debug, Clone, Copy)]
pub struct ElasticView<'a> {
    /// The lines.
    pub series: &'a [ElasticSeries],
    /// The limp chain's coverage per start set (drawn as dashed levels).
    pub limp: &'a [(String, f64)],
    /// What the x axis sweeps.
    pub axis: ElasticAxis,
}

/// The stiffness an [`ElasticView`] sweeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElasticAxis {
    /// Torsional springs in the passive joints, N m/rad (the levels: the limp chain).
    Joints,
    /// Axial springs of extensible links, N/m (the levels: the rigid chain).
    Axial,
}

impl ElasticAxis {
    fn x_desc(self) -> &'static str {
        match self {
            Self::Joints => "log10 of the stiffness in joints 2..N (N m/rad)",
            Self::Axial => "log10 of the links' axial stiffness (N/m)",
        }
    }
    fn title(self) -> &'static str {
        match self {
            Self::Joints => "Workspace against the joints' stiffness",
            Self::Axial => "Workspace against the links' axial stiffness",
        }
    }
    fn levels(self) -> &'static str {
        match self {
            Self::Joints => "limp",
            Self::Axial => "rigid",
        }
    }
}

impl Figure for ElasticView<'_> {
    fn default_size(&self) -> (u32, u32) {
        (1100, 720)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        let ks: Vec<f64> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
            .collect();
        if ks.is_empty() {
            return Err(PlotError::NoData {
                what: "elastic_figure: no stiffness",
            });
        }
        if let Some(&k) = ks.iter().find(|k| !(k.is_finite() && **k > 0.0)) {
            return Err(PlotError::InvalidOption {
                field: "stiffness",
                value: k,
                requirement: "must be positive and finite on a log axis",
            });
        }
        let lo = ks.iter().copied().fold(f64::INFINITY, f64::min).log10();
        let hi = ks.iter().copied().fold(f64::NEG_INFINITY, f64::max).log10();
        let pad = 0.05 * (hi - lo).max(1.0);
        let title = opts.title_or(self.axis.title());
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let mut keys = Vec::new();
        for (i, (label, _)) in self.limp.iter().enumerate() {
            keys.push(Key::new(
                format!("{label}, {}", self.axis.levels()),
                style::category(i).mix(LIMP_ALPHA),
                KeyKind::Dashed(2),
            ));
        }
        for s in self.series {
            let kind = if s.dashed {
                KeyKind::Dashed(3)
            } else {
                KeyKind::Line(3)
            };
            keys.push(Key::new(s.label.clone(), style::category(s.set), kind));
        }
        let plot = frame::legend_footer(&body, &keys)?;
        let mut c = frame::chart(
            &plot,
            &Axes {
                x: (lo - pad, hi + pad),
                y: (0.0, 100.0),
                x_desc: self.axis.x_desc(),
                y_desc: "coverage (%)",
                equal: false,
                grid: true,
                ticks: (8, 6),
            },
        )?;
        let (x0, x1) = (lo - pad, hi + pad);
        for (i, (_, v)) in self.limp.iter().enumerate() {
            let col = style::category(i).mix(LIMP_ALPHA);
            c.draw_series(DashedLineSeries::new(
                vec![(x0, 100.0 * v), (x1, 100.0 * v)],
                4,
                5,
                col.stroke_width(2),
            ))?;
        }
        for s in self.series {
            let col = style::category(s.set);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|&(k, v)| (k.log10(), 100.0 * v))
                .collect();
            if !s.dashed {
                c.draw_series(LineSeries::new(pts.clone(), col.stroke_width(3)))?;
            } else {
                c.draw_series(DashedLineSeries::new(
                    pts.clone(),
                    12,
                    6,
                    col.stroke_width(3),
                ))?;
            }
            c.draw_series(
                pts.iter()
                    .map(|&p| Circle::new(p, 5, col.filled()).into_dyn()),
            )?;
        }
        Ok(())
    }
}

/// Draw [`ElasticView`] to `out` (.svg or .png).
pub fn elastic_figure(view: &ElasticView, out: impl AsRef<Path>, opts: &Options) -> Result<()> {
    save(view, out, opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stiffness_that_is_not_positive_is_refused() {
        let series = [ElasticSeries {
            label: "start 0".into(),
            set: 0,
            rest_angle: 0.0,
            dashed: false,
            points: vec![(0.0, 0.6), (0.1, 0.4)],
        }];
        let view = ElasticView {
            series: &series,
            limp: &[],
            axis: ElasticAxis::Joints,
        };
        let e = crate::render(&view, crate::Format::Svg, &Options::default()).unwrap_err();
        assert!(e.to_string().contains("stiffness"), "{e}");
    }
}
