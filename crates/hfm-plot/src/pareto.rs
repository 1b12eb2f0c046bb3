//! A design study's Pareto front (`hfm design --figure`): every design as a
//! point of coverage against the closed loop's spread, coloured by its
//! number of links, the front joined by a line and its designs labelled.

use crate::error::{PlotError, Result};
use crate::frame::{self, Axes, Key, KeyKind};
use crate::style;
use crate::{save, Figure, Options};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One design of [`ParetoView`].
#[derive(Debug, Clone, PartialEq)]
pub struct DesignPoint {
    /// Coverage of the ideal disk, 0..1.
    pub coverage: f64,
    /// Largest Monte-Carlo spread, m (not finite: not drawn).
    pub spread: f64,
    /// Number of links (its colour).
    pub links: usize,
    /// Whether it is on the front.
    pub front: bool,
    /// Its label on the front (e.g. its index and profile).
    pub label: String,
}

/// The data of [`pareto_figure`].
#[derive(Debug, Clone, Copy)]
pub struct ParetoView<'a> {
    /// The designs.
    pub designs: &'a [DesignPoint],
}

impl Figure for ParetoView<'_> {
    fn default_size(&self) -> (u32, u32) {
        (1100, 760)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        let shown: Vec<&DesignPoint> = (self.designs.iter())
            .filter(|d| d.spread.is_finite() && d.coverage.is_finite())
            .collect();
        if shown.is_empty() {
            return Err(PlotError::NoData {
                what: "pareto_figure: no design with a spread",
            });
        }
        let mm = |d: &DesignPoint| 1e3 * d.spread;
        let s_max = shown.iter().map(|d| mm(d)).fold(0.0, f64::max);
        let c_min = shown
            .iter()
            .map(|d| 100.0 * d.coverage)
            .fold(100.0, f64::min);
        let title = opts.title_or("Design study: workspace against uncertainty");
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let mut links: Vec<usize> = shown.iter().map(|d| d.links).collect();
        links.sort_unstable();
        links.dedup();
        let mut keys: Vec<Key> = (links.iter().enumerate())
            .map(|(i, n)| Key::new(format!("{n} links"), style::category(i), KeyKind::Line(3)))
            .collect();
        keys.push(Key::new(
            "Pareto front".to_string(),
            BLACK,
            KeyKind::Line(2),
        ));
        let plot = frame::legend_footer(&body, &keys)?;
        let mut c = frame::chart(
            &plot,
            &Axes {
                x: (0.0, 1.1 * s_max.max(1e-6)),
                y: ((c_min - 5.0).max(0.0), 100.0),
                x_desc: "largest Monte-Carlo spread of the closed loop (mm)",
                y_desc: "coverage of the ideal disk from one start (%)",
                equal: false,
                grid: true,
                ticks: (8, 6),
            },
        )?;
        let mut front: Vec<(f64, f64)> = (shown.iter())
            .filter(|d| d.front)
            .map(|d| (mm(d), 100.0 * d.coverage))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        c.draw_series(LineSeries::new(front, BLACK.stroke_width(2)))?;
        for d in &shown {
            let i = links.iter().position(|&n| n == d.links).unwrap_or(0);
            let col = style::category(i);
            let p = (mm(d), 100.0 * d.coverage);
            let size = if d.front { 7 } else { 5 };
            c.draw_series(std::iter::once(Circle::new(p, size, col.filled())))?;
            if d.front {
                c.draw_series(std::iter::once(Text::new(
                    d.label.clone(),
                    p,
                    frame::text(style::LEGEND_PX),
                )))?;
            }
        }
        Ok(())
    }
}

/// Draw [`ParetoView`] to `out` (.svg or .png).
pub fn pareto_figure(view: &ParetoView, out: impl AsRef<Path>, opts: &Options) -> Result<()> {
    save(view, out, opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(coverage: f64, spread: f64, front: bool) -> DesignPoint {
        DesignPoint {
            coverage,
            spread,
            links: 3,
            front,
            label: "#1 uniform".into(),
        }
    }

    #[test]
    fn the_front_is_drawn_and_a_study_without_spreads_is_refused() {
        let designs = [
            point(0.7, 0.002, true),
            point(0.6, 0.003, false),
            point(0.8, f64::NAN, false),
        ];
        let svg = crate::render(
            &ParetoView { designs: &designs },
            crate::Format::Svg,
            &Options::default(),
        )
        .unwrap();
        let text = String::from_utf8(svg).unwrap();
        assert!(text.contains("#1 uniform") && text.contains("Pareto front"));
        let none = [point(0.8, f64::NAN, false)];
        let e = crate::render(
            &ParetoView { designs: &none },
            crate::Format::Svg,
            &Options::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("no design with a spread"), "{e}");
    }
}
