//! Fonts, colours and sizes shared by every figure.

use crate::error::{PlotError, Result};
use plotters::style::{FontStyle, RGBColor};
use std::sync::OnceLock;

/// The font family every figure uses (registered by [`register_fonts`]).
pub(crate) const FONT: &str = "sans-serif";
/// Title text size, px.
pub(crate) const TITLE_PX: u32 = 24;
/// Caption (parameter line) text size, px.
pub(crate) const CAPTION_PX: u32 = 16;
/// Axis description size, px.
pub(crate) const AXIS_PX: u32 = 18;
/// Tick label size, px.
pub(crate) const TICK_PX: u32 = 15;
/// Legend text size, px.
pub(crate) const LEGEND_PX: u32 = 15;
/// Panel title size, px.
pub(crate) const PANEL_PX: u32 = 18;

/// Register the embedded DejaVu Sans (regular, bold, oblique) as plotters'
/// `"sans-serif"` family, once per process. Every figure function calls it;
/// call it yourself before drawing the `*_panel` functions on your own
/// drawing area. No system font library (fontconfig, freetype) is involved.
pub fn register_fonts() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
            (FontStyle::Oblique, dejavu::sans::oblique()),
            (FontStyle::Italic, dejavu::sans::oblique()),
        ]
        .into_iter()
        .all(|(style, bytes)| plotters::style::register_font(FONT, style, bytes).is_ok())
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// Categorical colours (Tableau 10), for series that have no order.
pub(crate) const CATEGORICAL: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The `i`-th categorical colour.
pub(crate) fn category(i: usize) -> RGBColor {
    CATEGORICAL[i % CATEGORICAL.len()]
}

/// Viridis, sampled at 0, 1/8, .., 1.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// A sequential colour for `u` in [0, 1]: viridis cut at 0.85, so that the
/// light end stays visible on white.
pub(crate) fn sequential(u: f64) -> RGBColor {
    let u = if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    } * 0.85;
    let x = u * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let w = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + w * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Light grey of the ideal-workspace rings and spokes.
pub(crate) const GRID: RGBColor = RGBColor(222, 222, 222);
/// The ideal-workspace circle.
pub(crate) const RIM: RGBColor = RGBColor(90, 90, 90);
/// Start markers.
pub(crate) const START: RGBColor = RGBColor(0, 150, 60);
/// Targets.
pub(crate) const TARGET: RGBColor = RGBColor(220, 20, 60);
/// Pegs (obstacles).
pub(crate) const PEG: RGBColor = RGBColor(120, 72, 32);
/// Filled workspace cells.
pub(crate) const COVERED: RGBColor = RGBColor(70, 130, 180);
