//! The sampled-data loop, the radial PID and the Monte-Carlo study.

use hfm_core::analysis::{trace, TraceOptions};
use hfm_core::control::montecarlo::{Mode, MonteCarlo};
use hfm_core::control::noise::{rng_for, Uncertainty};
use hfm_core::control::*;
use hfm_core::{Chain, State};

fn rig() -> (Chain, State) {
    (Chain::paper_rig(), State::straight(3, 0.0))
}

#[test]
fn perfect_model_and_feed_forward_give_no_correction() {
    let (chain, start) = rig();
    let fine = TraceOptions {
        max_spacing: 1e-6,
        ..Default::default()
    };
    let desired = trace(&chain, &start, 0.05, &fine).unwrap();
    let mut pid = RadialPid::new(
        0.05,
        &desired,
        Gains {
            kp: 10.0,
            ki: 1.0,
            kd: 0.0,
        },
        1.0,
    );
    let mut rng = rng_for(1, 0);
    let rec = run_loop(
        &chain,
        &start,
        &mut pid,
        0.05,
        &Uncertainty::default(),
        &mut rng,
        None,
        &LoopOptions::default(),
    )
    .unwrap();
    assert!(rec.completed);
    let engaged = rec.ticks.iter().filter(|t| t.error.is_some()).count();
    assert!(engaged > 5, "the loop never engaged");
    for t in &rec.ticks {
        assert!(
            (t.command - 0.05).abs() < 1e-6 * 0.05,
            "t = {}: command {}",
            t.t,
            t.command
        );
        if let Some(e) = t.error {
            assert!(e.abs() < 1e-8, "t = {}: error {e}", t.t);
        }
    }
}

#[test]
fn the_loop_lands_on_tick_times() {
    let (chain, start) = rig();
    let mut c = OpenLoop { tau0: 0.05 };
    let opts = LoopOptions {
        rate: 250.0,
        ..Default::default()
    };
    let rec = run_loop(
        &chain,
        &start,
        &mut c,
        0.05,
        &Uncertainty::default(),
        &mut rng_for(0, 0),
        None,
        &opts,
    )
    .unwrap();
    for (k, t) in rec.ticks.iter().enumerate() {
        assert_eq!(t.t, k as f64 / 250.0);
    }
    // The open loop equals a plain simulation at the ticks.
    let path = trace(&chain, &start, 0.05, &TraceOptions::default()).unwrap();
    let last = rec.ticks.iter().rfind(|t| t.t <= path.end_time()).unwrap();
    let mut sim =
        hfm_core::Simulator::new(chain.clone(), &start, 0.05, &Default::default()).unwrap();
    sim.advance_to(last.t).unwrap();
    let p = hfm_core::dynamics::kinematics::tcp(&chain, &sim.y()[..3]);
    assert!((p[0] - last.tcp[0]).hypot(p[1] - last.tcp[1]) < 1e-9);
}

fn study(noise: f64, runs: usize, seed: u64) -> hfm_core::control::montecarlo::Bands {
    let (chain, start) = rig();
    MonteCarlo {
        runs,
        seed,
        uncertainty: Uncertainty {
            param_error: 0.05 * noise / 0.02,
            torque_noise: noise,
            measurement_noise: noise,
            measurement_noise_abs: 0.0,
        },
        tau0: 0.05,
        mode: Mode::Open,
        loop_options: LoopOptions::default(),
        watch: Some(150f64.to_radians()),
        phi_step: 1f64.to_radians(),
        threshold: 2e-3,
        target: None,
    }
    .run(&chain, &start)
    .unwrap()
}

#[test]
fn seeded_runs_are_reproducible_whatever_the_threads() {
    let a = study(0.02, 12, 99);
    let b = study(0.02, 12, 99);
    assert_eq!(a, b);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let c = one.install(|| study(0.02, 12, 99));
    assert_eq!(a, c);
    let d = study(0.02, 12, 100);
    assert_ne!(a.max_spread, d.max_spread);
}

#[test]
fn monte_carlo_bands_shrink_with_the_noise() {
    let s: Vec<f64> = [0.04, 0.02, 0.01, 0.0]
        .iter()
        .map(|&n| study(n, 20, 5).max_spread)
        .collect();
    eprintln!("max spread for noise 4/2/1/0 %: {s:?}");
    assert!(s[0] > s[1] && s[1] > s[2] && s[2] > s[3]);
    assert!(s[3] < 1e-12, "{}", s[3]);
    // Roughly proportional for small noise.
    assert!(s[1] / s[2] > 1.5 && s[1] / s[2] < 2.5);
}

/// The acceptance of the path switch (the paper's Fig. 8): feed-forward
/// of 0.04 N m, desired path of 0.06 N m, 50 seeds with 5 % parameter error and
/// 2 % noise at 250 Hz: the closed loop's median radial error at 150 deg is at
/// least 3x smaller than the open loop's under the same plants and noise.
#[test]
fn closed_loop_switches_paths_three_times_better_than_open() {
    use hfm_core::control::evaluate::{evaluate, ControlScenario};
    use hfm_core::control::pid::{DEFAULT_ENGAGE_ANGLE, DEFAULT_HOLD_ANGLE};
    let (chain, start) = rig();
    let (mut closed, mut open) = (Vec::new(), Vec::new());
    for seed in 0..50 {
        let out = evaluate(&ControlScenario {
            nominal: chain.clone(),
            start: start.clone(),
            tau0: 0.04,
            desired_torque: 0.06,
            gains: Gains::DEFAULT,
            engage_angle: DEFAULT_ENGAGE_ANGLE,
            hold_angle: DEFAULT_HOLD_ANGLE,
            uncertainty: Uncertainty::paper(),
            seed,
            loop_options: LoopOptions::default(),
            target: None,
            watch_angle: Some(150f64.to_radians()),
            threshold: 2e-3,
        })
        .unwrap();
        closed.push(out.closed.error_at_watch.unwrap().abs());
        open.push(out.open.error_at_watch.unwrap().abs());
    }
    closed.sort_by(f64::total_cmp);
    open.sort_by(f64::total_cmp);
    let (c, o) = (closed[25], open[25]);
    eprintln!("median error at 150 deg: closed {c:.2e} m, open {o:.2e} m");
    assert!(o > 3.0 * c, "closed {c:e} vs open {o:e}");
}
