//! The measurement model of the fit: bounds, Huber's loss against marker
//! swaps, a delay between the torque's clock and the mocap's, the
//! profile-likelihood interval, the optimisation trace. The recordings are
//! made here by an independent path (landing on every frame and on every
//! command with `advance_to`, not the fit's dense output).

use hfm_core::control::noise::{gauss, rng_for};
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::frame::FrameTransform;
use hfm_core::identify::{identify, Bound, DampingFit, FitSpec, Loss, Observation, TorqueInput};
use hfm_core::{Chain, Error, Simulator, SolverOptions, State};

const NOISE: f64 = 5e-4;

/// 1 s at 1000 Hz in the model frame of `chain` from rest: a constant
/// torque from 30 ms on.
fn constant(chain: &Chain, tau: f64, seed: u64) -> Observation {
    let n = chain.links();
    let start = State::straight(n, 0.0);
    let mut sim = Simulator::new(chain.clone(), &start, tau, &SolverOptions::default()).unwrap();
    let mut rng = rng_for(seed, (tau * 1e4) as u64);
    let (mut t, mut xy) = (Vec::new(), Vec::new());
    for i in 0..1000 {
        let ti = i as f64 / 1000.0;
        let p = if ti <= 0.03 {
            tcp(chain, &start.theta)
        } else {
            sim.advance_to(ti - 0.03).unwrap();
            tcp(chain, &sim.y()[..n])
        };
        t.push(ti);
        xy.push([
            p[0] + NOISE * gauss(&mut rng),
            p[1] + NOISE * gauss(&mut rng),
        ]);
    }
    Observation {
        t,
        xy,
        torque: TorqueInput::Constant(tau),
    }
}

fn fixed_frame() -> FitSpec {
    FitSpec {
        fit_frame: false,
        frame: Some(FrameTransform::IDENTITY),
        expected_noise: NOISE,
        ..FitSpec::default()
    }
}

fn damping(f: &hfm_core::identify::Fit) -> &hfm_core::identify::Estimate {
    f.estimates.iter().find(|e| e.name == "damping").unwrap()
}

#[test]
fn a_bound_holds_the_estimate_and_cuts_its_interval() {
    let truth = Chain::paper_rig();
    let recs = [constant(&truth, 0.05, 1), constant(&truth, 0.08, 1)];
    let free = identify(&truth, &State::straight(3, 0.0), &recs, &fixed_frame()).unwrap();
    let b = damping(&free);
    assert!(!b.at_bound);
    // An upper bound below the free estimate's interval: the fit ends on it.
    let cap = b.interval.unwrap()[0] * 0.9;
    let spec = FitSpec {
        bounds: vec![Bound {
            name: "damping".into(),
            lower: 0.0,
            upper: cap,
        }],
        ..fixed_frame()
    };
    let held = identify(&truth, &State::straight(3, 0.0), &recs, &spec).unwrap();
    let e = damping(&held);
    assert!(e.at_bound);
    assert!((e.value / cap - 1.0).abs() < 1e-12, "{} vs {cap}", e.value);
    assert!(e.interval.unwrap()[1] <= cap * (1.0 + 1e-12));
    assert!(held.rms > free.rms);
    assert!(held.warnings.iter().any(|w| w.contains("bound")));
    // Equal bounds fix the parameter: the onsets alone are fitted.
    let spec = FitSpec {
        bounds: vec![Bound {
            name: "damping".into(),
            lower: 1e-4,
            upper: 1e-4,
        }],
        ..fixed_frame()
    };
    let f = identify(&truth, &State::straight(3, 0.0), &recs, &spec).unwrap();
    assert_eq!(damping(&f).value, 1e-4);
    assert_eq!(damping(&f).std_error, 0.0);
    // Unknown names and reversed bounds are input errors naming the bound.
    for bad in [
        Bound {
            name: "dampin".into(),
            lower: 0.0,
            upper: 1.0,
        },
        Bound {
            name: "onset_0".into(),
            lower: 0.1,
            upper: 0.0,
        },
    ] {
        let spec = FitSpec {
            bounds: vec![bad.clone()],
            ..fixed_frame()
        };
        let e = identify(&truth, &State::straight(3, 0.0), &recs, &spec).unwrap_err();
        assert!(
            matches!(&e, Error::Bound(m) if m.contains(&bad.name)),
            "{e}"
        );
        assert!(e.is_input());
    }
}

#[test]
fn huber_loss_sets_marker_swaps_aside_and_lists_them() {
    let truth = Chain::paper_rig();
    let mut recs = [constant(&truth, 0.05, 2), constant(&truth, 0.08, 2)];
    // A marker swap: 15 frames of recording 1 at another marker 6 cm away.
    let swapped: Vec<usize> = (400..415).collect();
    for &i in &swapped {
        recs[1].xy[i][0] += 0.06;
        recs[1].xy[i][1] -= 0.02;
    }
    let start = State::straight(3, 0.0);
    let clean = identify(
        &truth,
        &start,
        &[constant(&truth, 0.05, 2), constant(&truth, 0.08, 2)],
        &fixed_frame(),
    )
    .unwrap();
    let squares = identify(&truth, &start, &recs, &fixed_frame()).unwrap();
    let spec = FitSpec {
        loss: Loss::Huber,
        ..fixed_frame()
    };
    let huber = identify(&truth, &start, &recs, &spec).unwrap();
    let (b_clean, b_sq, b_hu) = (
        damping(&clean).value,
        damping(&squares).value,
        damping(&huber).value,
    );
    let sd = damping(&clean).std_error;
    // Least squares is pulled away; Huber's stays with the clean fit.
    assert!(
        (b_sq - b_clean).abs() > 3.0 * sd,
        "{b_sq} vs {b_clean} +- {sd}"
    );
    assert!(
        (b_hu - b_clean).abs() < 0.5 * (b_sq - b_clean).abs(),
        "{b_hu} vs {b_clean}"
    );
    assert!(
        (b_hu - b_clean).abs() < 2.0 * sd,
        "{b_hu} vs {b_clean} +- {sd}"
    );
    let r = huber.robust.as_ref().unwrap();
    let found: Vec<(usize, usize)> = r.outliers.iter().map(|o| (o.recording, o.sample)).collect();
    let expected: Vec<(usize, usize)> = swapped.iter().map(|&i| (1, i)).collect();
    assert_eq!(found, expected);
    // The robust scale is the marker noise; the inliers' RMS too.
    assert!((r.scale / NOISE - 1.0).abs() < 0.1, "{}", r.scale);
    assert!(
        (r.rms_inliers / NOISE - 1.0).abs() < 0.1,
        "{}",
        r.rms_inliers
    );
    assert!(huber.warnings.iter().any(|w| w.contains("outliers")));
    // Without outliers Huber's fit is the least-squares one to a fraction of sd.
    let h_clean = identify(
        &truth,
        &start,
        &[constant(&truth, 0.05, 2), constant(&truth, 0.08, 2)],
        &spec,
    )
    .unwrap();
    assert!((damping(&h_clean).value - b_clean).abs() < 0.3 * sd);
    assert!(h_clean.robust.unwrap().outliers.is_empty());
}

/// A rig run: commands every 4 ms (250 Hz) on the host clock, a square
/// wave of torque, acting `delay` s later on the mocap clock; frames at
/// 1000 Hz. Landed on every frame and every command.
fn commanded(chain: &Chain, delay: f64, seed: u64) -> Observation {
    let n = chain.links();
    let start = State::straight(n, 0.0);
    let cmd_t: Vec<f64> = (0..250).map(|k| 0.02 + k as f64 * 0.004).collect();
    let cmd_u: Vec<f64> = (0..250)
        .map(|k| if (k / 40) % 2 == 0 { 0.06 } else { -0.03 })
        .collect();
    let acts = cmd_t[0] + delay;
    let mut sim =
        Simulator::new(chain.clone(), &start, cmd_u[0], &SolverOptions::default()).unwrap();
    let mut rng = rng_for(seed, 99);
    let (mut t, mut xy) = (Vec::new(), Vec::new());
    let mut k = 0;
    for i in 0..1100 {
        let ti = i as f64 / 1000.0;
        let p = if ti <= acts {
            tcp(chain, &start.theta)
        } else {
            while k + 1 < cmd_t.len() && cmd_t[k + 1] + delay <= ti {
                k += 1;
                sim.advance_to(cmd_t[k] + delay - acts).unwrap();
                sim.set_torque(cmd_u[k]).unwrap();
            }
            sim.advance_to(ti - acts).unwrap();
            tcp(chain, &sim.y()[..n])
        };
        t.push(ti);
        xy.push([
            p[0] + NOISE * gauss(&mut rng),
            p[1] + NOISE * gauss(&mut rng),
        ]);
    }
    Observation {
        t,
        xy,
        torque: TorqueInput::Commands {
            t: cmd_t,
            tau: cmd_u,
        },
    }
}

#[test]
fn a_delay_between_the_clocks_is_fitted_or_given() {
    let truth = Chain::paper_rig();
    let delay = 0.0123;
    let recs = [commanded(&truth, delay, 3)];
    let start = State::straight(3, 0.0);
    let spec = FitSpec {
        fit_onset: false,
        fit_delay: true,
        ..fixed_frame()
    };
    let f = identify(&truth, &start, &recs, &spec).unwrap();
    let d = f.estimates.iter().find(|e| e.name == "delay").unwrap();
    let [lo, hi] = d.interval.unwrap();
    assert!(lo < delay && delay < hi, "{lo} {delay} {hi}");
    assert!((d.value - delay).abs() < 2e-4, "{}", d.value);
    assert!(d.std_error < 1e-4);
    assert_eq!(f.delay, d.value);
    assert!((f.onsets[0] - (0.02 + d.value)).abs() < 1e-12);
    assert!((f.rms / NOISE - 1.0).abs() < 0.1, "{}", f.rms);
    let b = damping(&f);
    let [lo, hi] = b.interval.unwrap();
    assert!(lo < 1.5e-4 && 1.5e-4 < hi);
    // Given instead of fitted: the right delay fits to the noise, none does not.
    let given = |d: f64| {
        identify(
            &truth,
            &start,
            &recs,
            &FitSpec {
                fit_onset: false,
                delay: d,
                ..fixed_frame()
            },
        )
        .unwrap()
    };
    assert!((given(delay).rms / NOISE - 1.0).abs() < 0.1);
    assert!(given(0.0).rms > 2.0 * NOISE, "{}", given(0.0).rms);
    // A delay of constant torques with fitted onsets is the onset: refused.
    let spec = FitSpec {
        fit_delay: true,
        ..fixed_frame()
    };
    let e = identify(&truth, &start, &[constant(&truth, 0.05, 1)], &spec).unwrap_err();
    assert!(e.is_input(), "{e}");
}

#[test]
fn the_profile_interval_meets_its_definition() {
    let truth = Chain::paper_rig();
    let recs = [constant(&truth, 0.05, 4)];
    let start = State::straight(3, 0.0);
    let spec = FitSpec {
        profile: true,
        ..fixed_frame()
    };
    let f = identify(&truth, &start, &recs, &spec).unwrap();
    let b = damping(&f);
    let [plo, phi] = b.profile.unwrap();
    let [wlo, whi] = b.interval.unwrap();
    assert!(plo < b.value && b.value < phi);
    // Near-linear at this noise: close to the Student-t interval.
    let half = 0.5 * (whi - wlo);
    assert!(
        (plo - wlo).abs() < 0.2 * half && (phi - whi).abs() < 0.2 * half,
        "profile [{plo}, {phi}] vs t [{wlo}, {whi}]"
    );
    // The definition, checked by separate fits with the damping fixed at
    // each end: the residual sum of squares rises by s^2 t^2 there.
    let m = 2.0 * recs[0].t.len() as f64;
    let p = f.estimates.len() as f64;
    let ss = f.rms * f.rms * m;
    let s2 = ss / (m - p);
    let tq = hfm_core::identify::intervals::student_t_quantile(0.975, m - p);
    for end in [plo, phi] {
        let at = identify(
            &truth.with_damping(&[end]).unwrap(),
            &start,
            &recs,
            &FitSpec {
                damping: DampingFit::Fixed,
                ..fixed_frame()
            },
        )
        .unwrap();
        let rise = at.rms * at.rms * m - ss;
        assert!(
            (rise / (s2 * tq * tq) - 1.0).abs() < 0.02,
            "rise {rise} vs {}",
            s2 * tq * tq
        );
    }
}

#[test]
fn the_trace_starts_at_the_start_values_and_ends_at_the_estimates() {
    let truth = Chain::paper_rig();
    let recs = [constant(&truth, 0.05, 5)];
    let guess = truth.with_damping(&[3e-4]).unwrap();
    let f = identify(&guess, &State::straight(3, 0.0), &recs, &fixed_frame()).unwrap();
    let first = &f.trace[0];
    assert_eq!(first.iteration, 0);
    assert!((first.values[0] / 3e-4 - 1.0).abs() < 1e-12);
    let last = f.trace.last().unwrap();
    assert_eq!(last.iteration, f.iterations);
    for (v, e) in last.values.iter().zip(&f.estimates) {
        assert_eq!(*v, e.value);
    }
    assert!((last.rms - f.rms).abs() < 1e-15);
    assert!(f.trace.windows(2).all(|w| w[1].cost <= w[0].cost));
}
