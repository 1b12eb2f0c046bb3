//! The spread about a pivot against the peg's position (the paper's future
//! work, Sec. VII; docs/obstacles.md "Uncertainty about a pivot"): each peg
//! position of a search at its place in the ideal disk, coloured by the
//! ratio of the spreads (pivot over the free chain) on a log scale, blue
//! where the pivot reduces the spread and red where it increases it; grey
//! where no torque that reaches the target touches that peg first.

use crate::error::{PlotError, Result};
use crate::frame::{self, cm, Key, KeyKind, Marker};
use crate::paths::check_radius;
use crate::style::{RIM, START, TARGET};
use crate::{save, Figure, Options};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One peg position of a search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PegSpread {
    /// The peg `(x, y, R)`, m.
    pub peg: [f64; 3],
    /// Its spread over the free chain's, `None` where it has no pivoting
    /// torque.
    pub ratio: Option<f64>,
}

/// The data of [`pivot_figure`].
#[derive(Debug, Clone, Copy)]
pub struct PivotView<'a> {
    /// Radius of the ideal workspace, m.
    pub radius: f64,
    /// The target, m.
    pub target: [f64; 2],
    /// The start's TCP, m.
    pub start: [f64; 2],
    /// The positions.
    pub trials: &'a [PegSpread],
}

/// The colour bar spans ratios `2^-SPAN .. 2^SPAN`.
const SPAN: f64 = 2.0;

/// Blue (ratio `2^-SPAN` and below) through white (1) to red (`2^SPAN` and
/// above), for `u` in `[0, 1]` along `log2 ratio` from `-SPAN` to `SPAN`.
fn diverging(u: f64) -> RGBColor {
    let u = u.clamp(0.0, 1.0);
    let (blue, red, white) = (
        (33.0, 102.0, 172.0),
        (178.0, 24.0, 43.0),
        (247.0, 247.0, 247.0),
    );
    let (a, b, w) = if u < 0.5 {
        (blue, white, u / 0.5)
    } else {
        (white, red, (u - 0.5) / 0.5)
    };
    let mix = |x: f64, y: f64| (x + w * (y - x)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn unit(ratio: f64) -> f64 {
    (ratio.log2() / SPAN + 1.0) / 2.0
}

impl Figure for PivotView<'_> {
    fn default_size(&self) -> (u32, u32) {
        (1040, 860)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        opts: &Options,
    ) -> Result<()> {
        check_radius(self.radius)?;
        if self.trials.is_empty() {
            return Err(PlotError::NoData {
                what: "pivot_figure: no peg position",
            });
        }
        let pivoting: Vec<f64> = self.trials.iter().filter_map(|t| t.ratio).collect();
        let reducing = pivoting.iter().filter(|&&r| r < 1.0).count();
        let title = opts.title_or(format!(
            "Spread about a pivot vs peg position: {reducing} of {} pivoting positions reduce it",
            pivoting.len()
        ));
        let body = frame::header(area, &title, opts.caption.as_deref())?;
        let (w, _) = body.dim_in_pixel();
        let (left, right) = body.split_horizontally(w.saturating_sub(250));
        let mut c = frame::disk_chart(&left, self.radius, true)?;
        frame::disk_decor(&mut c, 100.0 * self.radius)?;
        for t in self.trials {
            let p = cm([t.peg[0], t.peg[1]], opts.mirror);
            match t.ratio {
                Some(r) => {
                    c.draw_series(std::iter::once(
                        EmptyElement::at(p)
                            + Circle::new((0, 0), 9, diverging(unit(r)).filled())
                            + Circle::new((0, 0), 9, BLACK.stroke_width(1)),
                    ))?;
                }
                None => {
                    c.draw_series(std::iter::once(Circle::new(
                        p,
                        4,
                        RGBColor(160, 160, 160).filled(),
                    )))?;
                }
            }
        }
        frame::motor_axis(&mut c)?;
        frame::mark(
            &mut c,
            cm(self.start, opts.mirror),
            Marker::Start,
            START.to_rgba(),
        )?;
        frame::mark(
            &mut c,
            cm(self.target, opts.mirror),
            Marker::Target,
            TARGET.to_rgba(),
        )?;
        let keys = [
            Key::new(
                format!(
                    "ideal workspace, R = {} cm",
                    frame::tick(&(100.0 * self.radius))
                ),
                RIM,
                KeyKind::Line(2),
            ),
            Key::new("start", START, KeyKind::Marker(Marker::Start)),
            Key::new("target", TARGET, KeyKind::Marker(Marker::Target)),
            Key::new(
                "no pivoting torque",
                RGBColor(160, 160, 160),
                KeyKind::Marker(Marker::Dot(4)),
            ),
            Key::new("motor axis", BLACK, KeyKind::Motor),
        ];
        let y = frame::legend(&right, None, &keys, 14)?;
        let (_, h) = right.dim_in_pixel();
        let (_, bar) = right.split_vertically((y + 16).min(h as i32 / 2));
        frame::colorbar(
            &bar,
            -SPAN,
            SPAN,
            "log2 spread ratio, pivot / free",
            diverging,
        )?;
        Ok(())
    }
}

/// Draw the peg positions of a pivot search coloured by their spread ratio.
pub fn pivot_figure(out: impl AsRef<Path>, view: &PivotView, opts: &Options) -> Result<()> {
    save(view, out, opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_scale_is_white_at_one_and_saturates() {
        assert_eq!(diverging(unit(1.0)), RGBColor(247, 247, 247));
        assert_eq!(diverging(unit(0.25)), RGBColor(33, 102, 172));
        assert_eq!(diverging(unit(1e-3)), RGBColor(33, 102, 172));
        assert_eq!(diverging(unit(4.0)), RGBColor(178, 24, 43));
    }
}
