//! Numbers as text, one convention for every report, message and file of
//! hfm: the shortest digits that parse back to the same `f64`, plain
//! decimals for magnitudes in `[1e-4, 1e16)` (as Python prints them) and
//! zero, scientific notation outside (`1.5e-7`); `inf`, `-inf`, `NaN`.

use std::fmt::{self, Write};

/// Write `v` in the shortest round-tripping text (see the module docs).
#[inline]
pub fn write_f64<W: Write>(w: &mut W, v: f64) -> fmt::Result {
    let a = v.abs();
    // Both `{}` and `{:e}` print the shortest digits that round-trip.
    if a != 0.0 && a.is_finite() && !(1e-4..1e16).contains(&a) {
        write!(w, "{v:e}")
    } else {
        write!(w, "{v}")
    }
}

/// `v` in the shortest round-tripping text.
pub fn format_f64(v: f64) -> String {
    let mut s = String::new();
    let _ = write_f64(&mut s, v);
    s
}

/// `v` rounded to 7 significant digits, for messages and comments
/// (`0.1000000001` -> `0.1`).
pub fn short(v: f64) -> String {
    let rounded: f64 = format!("{v:.6e}").parse().unwrap_or(v);
    format_f64(rounded)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_and_rounded() {
        assert_eq!(format_f64(0.1), "0.1");
        assert_eq!(format_f64(1.5e-7), "1.5e-7");
        assert_eq!(format_f64(2e16), "2e16");
        assert_eq!(format_f64(0.0), "0");
        assert_eq!(format_f64(f64::NEG_INFINITY), "-inf");
        assert_eq!(short(0.1 + 0.2), "0.3");
        assert_eq!(short(-1.23456789e-9), "-1.234568e-9");
        for v in [0.1 + 0.2, 1e-300, 123456.789, -7e22] {
            assert_eq!(format_f64(v).parse::<f64>().unwrap(), v);
        }
    }
}
