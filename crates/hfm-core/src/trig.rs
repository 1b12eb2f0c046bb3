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

/// Arguments below this magnitude take the Cody-Waite reduction; beyond
/// (and NaN) the standard library is used.
const REDUCTION_LIMIT: f64 = 823550.0;

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= REDUCTION_LIMIT {
        return x.sin_cos();
    }
    kernel(x)
}

/// `sin` and `cos` of every angle in `x` into `sin` and `cos`, equal bit for
/// bit to [`sin_cos`] of each. The loop has no branch, so the compiler
/// evaluates two (SSE2) or more angles per instruction; the rare argument
/// beyond the reduction's range is redone by the standard library afterwards.
///
/// # Panics
/// If the slices differ in length.
#[inline]
pub fn sin_cos_into(x: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    assert!(
        x.len() == sin.len() && x.len() == cos.len(),
        "slice lengths differ"
    );
    let mut reduced = true;
    for ((&x, s), c) in x.iter().zip(sin.iter_mut()).zip(cos.iter_mut()) {
        (*s, *c) = kernel(x);
        // False for NaN too.
        reduced &= x.abs() < REDUCTION_LIMIT;
    }
    if !reduced {
        for ((&x, s), c) in x.iter().zip(sin.iter_mut()).zip(cos.iter_mut()) {
            (*s, *c) = sin_cos(x);
        }
    }
}

/// The reduction and the kernels, without a branch: the quadrant is read
/// from the low bits of the rounding shift and applied by bit selection.
#[inline(always)]
fn kernel(x: f64) -> (f64, f64) {
    // Round to nearest by the 1.5 * 2^52 shift: `f64::round` is a library
    // call on the baseline x86-64 target; the shifted value's low bits are
    // the quadrant.
    const SHIFT: f64 = 6755399441055744.0;
    let shifted = x * INV_PIO2 + SHIFT;
    let quadrant = shifted.to_bits();
    let k = shifted - SHIFT;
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
    // Quadrant q: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s).
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin_bits = (sb & !swap) | (cb & swap);
    let cos_bits = (cb & !swap) | (sb & swap);
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits(sin_bits ^ sin_sign),
        f64::from_bits(cos_bits ^ cos_sign),
    )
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

    #[test]
    fn the_slice_pass_equals_the_scalar_bit_for_bit() {
        let mut x: Vec<f64> = (-40_000..40_000).map(|k| k as f64 * 0.0517).collect();
        // Quadrant boundaries, signed zeros, the reduction limit, NaN, infinities.
        for q in -9..=9 {
            let b = q as f64 * std::f64::consts::FRAC_PI_2;
            x.extend([b, b.next_up(), b.next_down()]);
        }
        x.extend([
            0.0,
            -0.0,
            823549.9,
            823550.0,
            -1e7,
            f64::NAN,
            f64::INFINITY,
            1e-310,
        ]);
        let (mut s, mut c) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        sin_cos_into(&x, &mut s, &mut c);
        for (i, &xi) in x.iter().enumerate() {
            let (se, ce) = sin_cos(xi);
            assert_eq!(s[i].to_bits(), se.to_bits(), "sin {xi:e}");
            assert_eq!(c[i].to_bits(), ce.to_bits(), "cos {xi:e}");
        }
        // Without an out-of-range lane, the fast path alone.
        let inner = &x[..80_000];
        let (mut s2, mut c2) = (vec![0.0; inner.len()], vec![0.0; inner.len()]);
        sin_cos_into(inner, &mut s2, &mut c2);
        assert_eq!(s2, s[..80_000]);
        assert_eq!(c2, c[..80_000]);
    }
}
