//! The memory contract: a job checks what the sizes its user chose (links,
//! runs, torques, grid, angle step, rate, ...) would make it hold before it
//! allocates, and refuses with [`Error::TooLarge`] naming the field when that
//! is over [`MEMORY_LIMIT`]. The estimates count the arrays that grow with
//! the sizes (paths, ticks, bands, rasters), not the fixed overhead.

use crate::error::{Error, Result};

/// The most memory a job may plan to hold, bytes (4 GiB).
pub const MEMORY_LIMIT: f64 = 4.0 * GIB;

/// One gibibyte, bytes.
pub const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// Bytes held per recorded control tick ([`crate::control::Tick`]).
pub const TICK_BYTES: f64 = std::mem::size_of::<crate::control::Tick>() as f64;

/// Bytes per sample of a traced TCP path (time, x, y, polar angle).
pub const PATH_SAMPLE_BYTES: f64 = 4.0 * 8.0;

/// `Ok` when `bytes` (what `field` = `value` makes the job hold) is within
/// [`MEMORY_LIMIT`], else [`Error::TooLarge`]. A non-finite estimate counts
/// as too large.
pub fn within_limit(field: &'static str, value: f64, bytes: f64) -> Result<()> {
    if bytes <= MEMORY_LIMIT {
        Ok(())
    } else {
        Err(Error::TooLarge {
            field,
            value,
            bytes,
        })
    }
}

/// `bytes` as GiB for messages: `"12.5 GiB"`.
pub fn gib(bytes: f64) -> String {
    let g = bytes / GIB;
    if g >= 1e6 || !g.is_finite() {
        format!("{g:.3e} GiB")
    } else {
        format!("{g:.1} GiB")
    }
}

/// Samples of a first-cycle TCP path traced every `spacing` m by a chain of
/// reach `reach` m: one turn of the reach circle, with room for the spiral
/// in and out (twice that).
pub fn path_samples(reach: f64, spacing: f64) -> f64 {
    2.0 * std::f64::consts::TAU * reach / spacing + 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_is_inclusive_and_nan_is_too_large() {
        assert!(within_limit("x", 1.0, MEMORY_LIMIT).is_ok());
        let e = within_limit("count", 1e5, 2.0 * MEMORY_LIMIT).unwrap_err();
        assert_eq!(
            e.to_string(),
            "count = 100000: needs about 8.0 GiB of memory, over the limit of 4.0 GiB"
        );
        assert!(within_limit("x", 1.0, f64::NAN).is_err());
        assert!(within_limit("x", 1.0, f64::INFINITY).is_err());
    }

    #[test]
    fn a_path_of_the_rig_at_a_tenth_of_a_millimetre() {
        // 2 x 2 pi 0.18 m / 1e-4 m = 22619.5, plus the two ends.
        assert!((path_samples(0.18, 1e-4) - 22621.47).abs() < 0.01);
    }
}
