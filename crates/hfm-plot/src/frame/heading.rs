//! Titles: the figure's title block (bold title and the caption, wrapped to
//! the width) and the titles of panels.

use super::labels::{bold, text};
use crate::error::Result;
use crate::style::{self, CAPTION_PX, TITLE_PX};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Split `text` into lines that fit `width` px in `style`.
fn wrap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    width: u32,
) -> Vec<String> {
    let fits = |s: &str| {
        area.estimate_text_size(s, style)
            .map(|(w, _)| w <= width)
            .unwrap_or(true)
    };
    let mut out = Vec::new();
    for para in text.lines() {
        let mut line = String::new();
        for word in para.split_whitespace() {
            let candidate = if line.is_empty() {
                word.to_string()
            } else {
                format!("{line} {word}")
            };
            if fits(&candidate) || line.is_empty() {
                line = candidate;
            } else {
                out.push(std::mem::replace(&mut line, word.to_string()));
            }
        }
        out.push(line);
    }
    out
}

/// Draw a bold title and the caption (the parameters; wrapped to the width)
/// centred at the top of `area`; return the area below them.
pub(crate) fn header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    caption: Option<&str>,
) -> Result<DrawingArea<DB, Shift>> {
    let (w, _) = area.dim_in_pixel();
    let cap = text(CAPTION_PX).color(&RGBColor(60, 60, 60));
    let heading = bold(TITLE_PX);
    let width = w.saturating_sub(40);
    let titles = wrap(area, title, &heading, width);
    let lines = caption
        .map(|c| wrap(area, c, &cap, width))
        .unwrap_or_default();
    let title_h = (TITLE_PX as f64 * 1.35) as i32;
    let line_h = (CAPTION_PX as f64 * 1.4) as i32;
    let height = 10 + titles.len() as i32 * title_h + lines.len() as i32 * line_h + 8;
    let (top, rest) = area.split_vertically(height);
    let cx = w as i32 / 2;
    let centre = Pos::new(HPos::Center, VPos::Top);
    let mut y = 10;
    for t in titles {
        top.draw(&Text::new(t, (cx, y), heading.clone().pos(centre)))?;
        y += title_h;
    }
    for line in lines {
        top.draw(&Text::new(line, (cx, y), cap.clone().pos(centre)))?;
        y += line_h;
    }
    Ok(rest)
}

/// A panel title centred at the top of `area`; returns the area below.
pub(crate) fn panel_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>> {
    let (w, _) = area.dim_in_pixel();
    let h = (style::PANEL_PX as f64 * 1.6) as u32;
    let (top, rest) = area.split_vertically(h);
    top.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, 4),
        bold(style::PANEL_PX).pos(Pos::new(HPos::Center, VPos::Top)),
    ))?;
    Ok(rest)
}
