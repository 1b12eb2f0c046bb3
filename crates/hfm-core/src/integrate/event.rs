//! Root finding of event functions on the dense output.

/// Find `t` in `[t0, t1]` with `g(t) = 0`, given `g(t0) = g0` and
/// `g(t1) = g1` of opposite signs (or `g1 = 0`), by the Illinois variant of
/// regula falsi (Dowell and Jarratt, BIT 11, 1971): superlinear, and always
/// bracketed. Stops when the bracket is below `t_tol`.
pub fn illinois(
    mut g: impl FnMut(f64) -> f64,
    (mut a, mut ga): (f64, f64),
    (mut b, mut gb): (f64, f64),
    t_tol: f64,
) -> f64 {
    if gb == 0.0 {
        return b;
    }
    if ga == 0.0 {
        return a;
    }
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= t_tol {
            break;
        }
        let c = (a * gb - b * ga) / (gb - ga);
        let c = if c.is_finite() && c > a.min(b) && c < a.max(b) {
            c
        } else {
            0.5 * (a + b)
        };
        let gc = g(c);
        if gc == 0.0 {
            return c;
        }
        if (gc > 0.0) == (gb > 0.0) {
            b = c;
            gb = gc;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    // Return the end with the smaller residual's side that is past the root.
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_of_smooth_functions() {
        let r = illinois(|t: f64| t.cos(), (0.0, 1.0), (3.0, 3f64.cos()), 1e-14);
        assert!((r - std::f64::consts::FRAC_PI_2).abs() < 1e-13);
        let r = illinois(|t: f64| t.powi(3) - 2.0, (0.0, -2.0), (2.0, 6.0), 1e-14);
        assert!((r - 2f64.cbrt()).abs() < 1e-13);
    }
}
