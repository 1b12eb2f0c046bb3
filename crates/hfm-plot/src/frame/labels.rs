//! Text styles in the figures' font and the tick labels of the axes: the
//! shortest decimals that keep an axis's labels distinct, and "nice" tick
//! steps.

use crate::style::FONT;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// A text style of the figures' font.
pub(crate) fn text(px: u32) -> TextStyle<'static> {
    TextStyle::from((FONT, px).into_font()).color(&BLACK)
}

/// A bold text style.
pub(crate) fn bold(px: u32) -> TextStyle<'static> {
    TextStyle::from((FONT, px, FontStyle::Bold).into_font()).color(&BLACK)
}

/// A tick label: the shortest of up to 4 decimals, no `-0`.
pub(crate) fn tick(v: &f64) -> String {
    tick_with(*v, 4)
}

/// The fewest decimals (at least those of [`tick`]'s 4 where needed, at
/// most 12) at which the tick labels of an axis over `range` with about
/// `count` ticks are all distinct (issue 14: a torque axis printed 0.0044
/// twice).
pub(crate) fn tick_decimals(range: (f64, f64), count: usize) -> usize {
    let keys = RangedCoordf64::from(range.0..range.1).key_points(count);
    (0..=12)
        .find(|&d| {
            let labels: Vec<String> = keys.iter().map(|v| tick_with(*v, d)).collect();
            labels.windows(2).all(|w| w[0] != w[1])
        })
        .map_or(12, |d| d.max(keys_decimals(&keys)))
}

/// The decimals [`tick`] would show for these values (up to 4), so that
/// axes that were distinct keep their look.
fn keys_decimals(keys: &[f64]) -> usize {
    keys.iter()
        .map(|v| tick(v).split_once('.').map_or(0, |(_, f)| f.len()))
        .max()
        .unwrap_or(0)
}

/// A tick label with up to `decimals` decimals, trailing zeros dropped, no `-0`.
pub(crate) fn tick_with(v: f64, decimals: usize) -> String {
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// A "nice" step (1, 2 or 5 times a power of ten) near `span / count`.
pub(crate) fn nice_step(span: f64, count: f64) -> f64 {
    let raw = (span / count).abs().max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(&-0.0), "0");
        assert_eq!(tick(&2.5), "2.5");
        assert_eq!(tick(&10.0), "10");
        assert_eq!(nice_step(18.0, 3.5), 5.0);
    }
}
