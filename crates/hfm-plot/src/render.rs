//! Every figure is drawn once, as SVG; the bitmaps (PNG, the GIF's frames)
//! are that SVG rasterized by resvg, anti-aliased, with the same embedded
//! font, so that a PNG looks like its SVG. Figures are rendered in memory:
//! nothing is written until the whole image is there.

use crate::error::{PlotError, Result};
use crate::style::register_fonts;
use crate::{check_size, Figure, Format, Options};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// The family the figures' SVG text names (plotters writes the registered
/// family, `sans-serif`); resvg maps it to the embedded DejaVu Sans.
const FAMILY: &str = "DejaVu Sans";

/// Parser options with the embedded fonts only (no system font lookup).
fn svg_options() -> &'static resvg::usvg::Options<'static> {
    static OPTIONS: OnceLock<resvg::usvg::Options<'static>> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut o = resvg::usvg::Options {
            font_family: FAMILY.into(),
            ..Default::default()
        };
        let db = o.fontdb_mut();
        for bytes in [
            dejavu::sans::regular(),
            dejavu::sans::bold(),
            dejavu::sans::oblique(),
        ] {
            db.load_font_data(bytes.to_vec());
        }
        db.set_sans_serif_family(FAMILY);
        o
    })
}

/// Draw `draw` on an SVG canvas of `size` px filled white; the document.
pub(crate) fn svg_with(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
) -> Result<String> {
    register_fonts()?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(text)
}

/// Rasterize an SVG document onto a white canvas of its own size.
pub(crate) fn rasterize(svg: &str) -> Result<resvg::tiny_skia::Pixmap> {
    let tree = resvg::usvg::Tree::from_str(svg, svg_options())
        .map_err(|e| PlotError::Drawing(format!("rasterizing the SVG: {e}")))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or(
        PlotError::Drawing(format!(
            "rasterizing the SVG: no canvas of {} x {} px",
            size.width(),
            size.height()
        )),
    )?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    Ok(pixmap)
}

/// The PNG file of an SVG document.
pub(crate) fn png_of(svg: &str) -> Result<Vec<u8>> {
    rasterize(svg)?
        .encode_png()
        .map_err(|e| PlotError::Drawing(format!("encoding the PNG: {e}")))
}

/// Draw `draw` on a canvas of `size` px in `format`; the file's bytes.
pub(crate) fn bytes_with(
    format: Format,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
) -> Result<Vec<u8>> {
    let svg = svg_with(size, draw)?;
    match format {
        Format::Svg => Ok(svg.into_bytes()),
        Format::Png => png_of(&svg),
    }
}

/// The bytes of `fig` as a `format` file (SVG text, or its PNG rendering).
pub fn render<F: Figure>(fig: &F, format: Format, opts: &Options) -> Result<Vec<u8>> {
    let size = check_size(opts.size.unwrap_or_else(|| fig.default_size()))?;
    bytes_with(format, size, |root| fig.draw(root, opts))
}

/// Write `bytes` to `out`, naming the path if that fails.
pub(crate) fn write(out: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(out, bytes).map_err(|source| PlotError::Write {
        path: out.to_path_buf(),
        source,
    })
}

/// Draw `fig` to `out` (`.svg` or `.png`): rendered in memory, then written.
pub fn save<F: Figure>(fig: &F, out: impl AsRef<Path>, opts: &Options) -> Result<()> {
    let out = out.as_ref();
    let bytes = render(fig, Format::from_path(out)?, opts)?;
    write(out, &bytes)
}
