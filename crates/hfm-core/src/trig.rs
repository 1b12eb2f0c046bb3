//! `sin` and `cos` of one angle with one shared argument reduction: the
//! recursions need both for every link, and this halves their cost against
//! two calls into the system library.
//!
//! Argument reduction by `pi/2` in three parts (Cody and Waite, *Software
//! Manual for the Elementary Functions*, 1980) and the polynomial kernels of
//! fdlibm (Sun Microsystems, `k_sin.c`, `k_cos.c`, `e_rem_pio2.c`); accurate to
//! about one ulp for `|x| < 2^19 pi/2`, beyond which the standard library is used.
#![allow(clippy::excessive_precision, clippy::unreadable_literal)]

const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
const PIO2_1: f64 = 1.57079632673412561417e+00;
const PIO2_2: f64 = 6.07710050630396597660e-11;
const PIO2_3: f64 = 2.02226624871116645580e-21;
const S: [f64; 6] = [
    -1.66666666666666324348e-01,
    8.33333333332248946124e-03,
    -1.98412698298579493134e-04,
    2.75573137070700676789e-06,
    -2.50507602534068634195e-08,
    1.58969099521155010221e-10,
];
const C: [f64; 6] = [
    4.16666666666666019037e-02,
    -1.38888888888741095749e-03,
    2.48015872894767294178e-05,
    -2.75573143513906633035e-07,
    2.08757232129817482790e-09,
    -1.13596475577881948265e-11,
];

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= 823550.0 {
        return x.sin_cos();
    }
    // Round to nearest by the 1.5 * 2^52 shift: `f64::round` is a library
    // call on the baseline x86-64 target.
    const SHIFT: f64 = 6755399441055744.0;
    let k = (x * INV_PIO2 + SHIFT) - SHIFT;
    // r = x - k pi/2, with the error of the reduction kept to ~1e-30.
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let z = r * r;
    let (z2, z4) = (z * z, z * z * z * z);
    // Estrin's scheme: the same polynomials as Horner's, with a shorter chain.
    let ps = (S[0] + z * S[1]) + z2 * (S[2] + z * S[3]) + z4 * (S[4] + z * S[5]);
    let s = r + r * z * ps;
    let pc = (C[0] + z * C[1]) + z2 * (C[2] + z * C[3]) + z4 * (C[4] + z * C[5]);
    let p = z2 * pc;
    // cos r = 1 - z/2 + p, summed so that the rounding of 1 - z/2 is recovered.
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + p);
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_the_standard_library() {
        let mut worst = 0.0f64;
        let mut x = -2000.0f64;
        while x < 2000.0 {
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
            x += 0.000731;
        }
        assert!(worst < 4.0 * f64::EPSILON, "max difference {worst:e}");
        for x in [0.0, -0.0, 1e-300, 1e6, -3e7, f64::MAX] {
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() < 4.0 * f64::EPSILON, "{x}");
            assert!((c - x.cos()).abs() < 4.0 * f64::EPSILON, "{x}");
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
    }
}
