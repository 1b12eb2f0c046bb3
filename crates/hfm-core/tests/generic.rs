//! The generic simulator on a system that is not the chain: a damped
//! harmonic oscillator with its exact solution, through every method.

#[path = "common/oscillator.rs"]
mod oscillator;

use hfm_core::{Method, Simulator, SolverOptions};
use oscillator::Oscillator;

/// Largest error of `[x, v]` against the exact solution at 0.1 s intervals
/// up to `t_end`, relative to the start amplitude (1).
fn worst_error(sys: Oscillator, o: &SolverOptions, t_end: f64) -> (f64, Simulator<Oscillator>) {
    let y0 = [1.0, 0.0];
    let mut sim = Simulator::with_system(sys, &y0, o).unwrap();
    let mut worst = 0.0f64;
    for k in 1..=(t_end * 10.0).round() as usize {
        let t = k as f64 * 0.1;
        sim.advance_to(t).unwrap();
        let exact = sys.exact(y0, t);
        let y = sim.y();
        worst = worst.max(
            (y[0] - exact[0])
                .abs()
                .max((y[1] - exact[1]).abs() / sys.w0),
        );
    }
    (worst, sim)
}

#[test]
fn adaptive_methods_err_as_the_tolerance_asks() {
    let sys = Oscillator { w0: 5.0, c: 0.4 };
    for method in [Method::Dop853, Method::Sdirk4, Method::Auto] {
        let (coarse, _) = worst_error(sys, &SolverOptions::with_tolerance(method, 1e-6), 4.0);
        let (fine, sim) = worst_error(sys, &SolverOptions::with_tolerance(method, 1e-9), 4.0);
        // Within 10x the tolerance (the global error of a run of 4 periods).
        assert!(coarse < 1e-5, "{method:?}: {coarse:e} at rtol 1e-6");
        assert!(fine < 1e-8, "{method:?}: {fine:e} at rtol 1e-9");
        // 1000x tighter tolerance, at least 100x smaller error.
        assert!(fine < coarse / 100.0, "{method:?}: {coarse:e} -> {fine:e}");
        assert_eq!(sim.t(), 4.0);
    }
}

#[test]
fn rk4_converges_with_order_four() {
    let sys = Oscillator { w0: 5.0, c: 0.4 };
    let with_step = |step: f64| SolverOptions {
        method: Method::Rk4,
        step,
        ..Default::default()
    };
    let (e1, _) = worst_error(sys, &with_step(1e-2), 4.0);
    let (e2, _) = worst_error(sys, &with_step(5e-3), 4.0);
    let ratio = e1 / e2;
    assert!((12.0..20.0).contains(&ratio), "halving h: {e1:e} -> {e2:e}");
}

#[test]
fn auto_goes_implicit_on_a_stiff_oscillator_and_stays_accurate() {
    // Modes -0.1 and -1e5 1/s: DOP853 alone would need h < 6e-5 s.
    let sys = Oscillator { w0: 100.0, c: 1e5 };
    let (err, sim) = worst_error(sys, &SolverOptions::with_tolerance(Method::Auto, 1e-8), 5.0);
    assert!(err < 1e-7, "{err:e}");
    assert!(sim.switched_at().is_some(), "no switch: {:?}", sim.stats());
    assert!(sim.stats().steps < 5_000, "{:?}", sim.stats());
}

#[test]
fn the_dense_output_stays_right_in_the_steps_where_auto_switches() {
    // Every step's dense output, inside the step, against the exact
    // solution - also in the step after which `auto` decided to switch
    // (the switch is made when the next step starts).
    let sys = Oscillator { w0: 100.0, c: 1e5 };
    let y0 = [1.0, 0.0];
    let mut sim =
        Simulator::with_system(sys, &y0, &SolverOptions::with_tolerance(Method::Auto, 1e-8))
            .unwrap();
    let (mut worst, mut switching_steps) = (0.0f64, 0);
    while sim.t() < 2.0 {
        let (before, t0) = (sim.switches().len(), sim.t());
        sim.step(2.0).unwrap();
        let t1 = sim.t();
        let switched = sim.switches().len() > before;
        for u in [0.25, 0.5, 0.75] {
            let t = t0 + u * (t1 - t0);
            let exact = sys.exact(y0, t);
            let x = sim.dense_state(t)[0];
            worst = worst.max((x - exact[0]).abs());
        }
        switching_steps += usize::from(switched);
    }
    assert!(switching_steps >= 1, "no switch: {:?}", sim.stats());
    // 100x the tolerance (measured 2.7e-10; before the deferred switch the
    // switching step's samples erred 4.8e-6).
    assert!(worst < 1e-6, "dense output errs {worst:e}");
}

#[test]
fn a_state_of_the_wrong_size_is_an_error() {
    let sys = Oscillator { w0: 1.0, c: 0.0 };
    let e = Simulator::with_system(sys, &[1.0], &SolverOptions::default()).unwrap_err();
    assert!(matches!(
        e,
        hfm_core::Error::SizeMismatch {
            field: "y0",
            got: 1,
            expected: 2
        }
    ));
}
