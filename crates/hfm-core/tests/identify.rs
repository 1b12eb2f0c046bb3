//! Identification from synthetic motion-capture recordings (1000 Hz, marker
//! noise, unknown frame rotation and offset, unknown onset), generated here
//! by an independent path: the recording is sampled with `advance_to` landing
//! exactly on each frame, not with the dense output the fit uses.

use hfm_core::control::noise::{gauss, rng_for};
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::frame::FrameTransform;
use hfm_core::identify::{identify, DampingFit, FitSpec, Observation, TorqueInput};
use hfm_core::{Chain, Simulator, SolverOptions, State};

const PSI: f64 = 20.0 * std::f64::consts::PI / 180.0;
const OFFSET: [f64; 2] = [0.31, -0.12];
const ONSET: f64 = 0.03;

fn record(chain: &Chain, tau: f64, noise: f64, seed: u64, gaps: bool) -> Observation {
    let mut rng = rng_for(seed, (tau * 1e4) as u64);
    let n = chain.links();
    let start = State::straight(n, 0.0);
    let mut sim = Simulator::new(chain.clone(), &start, tau, &SolverOptions::default()).unwrap();
    let (s, c) = PSI.sin_cos();
    let (mut t, mut xy) = (Vec::new(), Vec::new());
    for i in 0..1000 {
        let ti = i as f64 / 1000.0;
        let p = if ti <= ONSET {
            tcp(chain, &start.theta)
        } else {
            sim.advance_to(ti - ONSET).unwrap();
            tcp(chain, &sim.y()[..n])
        };
        let q = [
            c * p[0] - s * p[1] + OFFSET[0],
            s * p[0] + c * p[1] + OFFSET[1],
        ];
        let occluded = gaps && (300..320).contains(&i);
        t.push(ti);
        xy.push(if occluded {
            [f64::NAN; 2]
        } else {
            [
                q[0] + noise * gauss(&mut rng),
                q[1] + noise * gauss(&mut rng),
            ]
        });
    }
    Observation {
        t,
        xy,
        torque: TorqueInput::Constant(tau),
    }
}

fn fit(seed: u64) -> hfm_core::identify::Fit {
    let truth = Chain::paper_rig();
    let recs = [
        record(&truth, 0.03, 5e-4, seed, true),
        record(&truth, 0.07, 5e-4, seed, false),
    ];
    // Start the fit from a damping 40 % off.
    let guess = truth.with_damping(&[2.1e-4]).unwrap();
    let spec = FitSpec {
        expected_noise: 5e-4,
        ..Default::default()
    };
    identify(&guess, &State::straight(3, 0.0), &recs, &spec).unwrap()
}

#[test]
fn recovers_damping_frame_and_onset_from_noisy_recordings() {
    let f = fit(1);
    let get = |name: &str| f.estimates.iter().find(|e| e.name == name).unwrap().clone();
    let b = get("damping");
    let psi = get("frame_rotation");
    eprintln!(
        "b = {:.5e} +- {:.2e}, psi = {:.4} deg +- {:.4}, onsets {:?}, rms {:.3} mm, {} iterations, warnings {:?}",
        b.value, b.std_error, psi.value.to_degrees(), psi.std_error.to_degrees(), f.onsets, f.rms * 1e3, f.iterations, f.warnings
    );
    assert!(
        (b.value - 1.5e-4).abs() < 0.02 * 1.5e-4,
        "damping {}",
        b.value
    );
    assert!(
        (psi.value - PSI).abs() < 0.5f64.to_radians(),
        "rotation {}",
        psi.value.to_degrees()
    );
    assert!((get("frame_x").value - OFFSET[0]).abs() < 1e-3);
    for o in &f.onsets {
        assert!((o - ONSET).abs() < 2e-3, "onset {o}");
    }
    assert!(f.converged && f.warnings.is_empty(), "{:?}", f.warnings);
    assert!((f.rms - 5e-4).abs() < 0.1 * 5e-4, "rms {}", f.rms);
}

/// Over repeated seeds the spread of the estimates matches their standard errors.
#[test]
fn standard_errors_match_the_scatter_over_seeds() {
    let fits: Vec<_> = (10..18).map(fit).collect();
    let b: Vec<f64> = fits.iter().map(|f| f.estimates[0].value).collect();
    let se: f64 = fits.iter().map(|f| f.estimates[0].std_error).sum::<f64>() / fits.len() as f64;
    let mean = b.iter().sum::<f64>() / b.len() as f64;
    let sd = (b.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (b.len() - 1) as f64).sqrt();
    let z: Vec<f64> = b.iter().map(|v| (v - 1.5e-4) / se).collect();
    eprintln!("damping over 8 seeds: sd {sd:.3e}, mean standard error {se:.3e}, z {z:?}");
    // With 8 samples the sample sd lies within a factor ~2 of the true one.
    assert!(sd < 2.5 * se && sd > 0.3 * se, "sd {sd:e} vs se {se:e}");
    assert!(z.iter().all(|z| z.abs() < 4.0));
}

/// A wrong model (wrong torque) shows up as a large residual and a warning.
#[test]
fn a_model_that_cannot_fit_warns() {
    let truth = Chain::paper_rig();
    let mut rec = record(&truth, 0.05, 5e-4, 3, false);
    rec.torque = TorqueInput::Constant(0.02);
    let spec = FitSpec {
        expected_noise: 5e-4,
        ..Default::default()
    };
    let f = identify(&truth, &State::straight(3, 0.0), &[rec.clone()], &spec).unwrap();
    eprintln!(
        "wrong torque: rms {:.2} mm, warnings {:?}",
        f.rms * 1e3,
        f.warnings
    );
    assert!(!f.warnings.is_empty());
    // Wrong number of links.
    let four = Chain::new(&hfm_core::ChainParams {
        links: 4,
        length: vec![0.045],
        mass: vec![0.00975],
        ..Default::default()
    })
    .unwrap();
    rec.torque = TorqueInput::Constant(0.05);
    let f = identify(
        &four,
        &State::straight(4, 0.0),
        &[rec],
        &FitSpec {
            damping: DampingFit::Common,
            ..spec.clone()
        },
    )
    .unwrap();
    eprintln!(
        "wrong N: rms {:.2} mm, warnings {:?}",
        f.rms * 1e3,
        f.warnings
    );
    assert!(!f.warnings.is_empty());
}

/// The paper fits 3-link models to rope recordings: a 12-link "rope" (the
/// rope-limit damping rule) recorded for 0.4 s, fitted by a 3-link model of
/// the same length and mass. The fit is imperfect (systematic residuals)
/// where the 12-link model itself fits to the noise.
#[test]
fn a_three_link_model_fitted_to_a_rope() {
    use hfm_core::analysis::converge::Rope;
    let rope = Rope::default();
    let fine = rope.chain(12).unwrap();
    let start30 = State::straight(12, 0.0);
    let mut sim = Simulator::new(fine.clone(), &start30, 0.05, &SolverOptions::default()).unwrap();
    let mut rng = rng_for(4, 0);
    let (mut t, mut xy) = (Vec::new(), Vec::new());
    for i in 0..400 {
        let ti = i as f64 / 1000.0;
        if ti > 0.0 {
            sim.advance_to(ti).unwrap();
        }
        let p = tcp(&fine, &sim.y()[..12]);
        t.push(ti);
        xy.push([p[0] + 5e-4 * gauss(&mut rng), p[1] + 5e-4 * gauss(&mut rng)]);
    }
    let rec = [Observation {
        t,
        xy,
        torque: TorqueInput::Constant(0.05),
    }];
    let spec = FitSpec {
        fit_frame: false,
        frame: Some(FrameTransform::IDENTITY),
        fit_onset: false,
        expected_noise: 5e-4,
        ..Default::default()
    };
    let three = identify(
        &rope.chain(3).unwrap(),
        &State::straight(3, 0.0),
        &rec,
        &spec,
    )
    .unwrap();
    let per_joint = identify(
        &rope.chain(3).unwrap(),
        &State::straight(3, 0.0),
        &rec,
        &FitSpec {
            damping: DampingFit::PerJoint,
            ..spec.clone()
        },
    )
    .unwrap();
    let exact = identify(&fine, &start30, &rec, &spec).unwrap();
    eprintln!(
        "rope of 12 links fitted with 3 links: rms {:.2} mm (b = {:.3e}), per joint {:.2} mm, with 12 links {:.3} mm",
        three.rms * 1e3, three.estimates[0].value, per_joint.rms * 1e3, exact.rms * 1e3
    );
    assert!((exact.rms - 5e-4).abs() < 0.1 * 5e-4, "{}", exact.rms);
    assert!(exact.warnings.is_empty(), "{:?}", exact.warnings);
    assert!(three.rms > 2.0 * exact.rms && !three.warnings.is_empty());
    assert!(per_joint.rms > 2.0 * exact.rms && !per_joint.warnings.is_empty());
}

#[test]
fn the_spec_names_its_bad_field_and_garbage_recordings_are_refused() {
    assert!(FitSpec::default().validate().is_ok());
    let field_of = |spec: FitSpec| match spec.validate() {
        Err(hfm_core::Error::InvalidOption { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let spec = FitSpec {
            expected_noise: bad,
            ..FitSpec::default()
        };
        assert_eq!(field_of(spec), "expected_noise", "{bad}");
    }
    let spec = FitSpec {
        frame: Some(FrameTransform::new(f64::NAN, [0.0, 0.0])),
        ..FitSpec::default()
    };
    assert_eq!(field_of(spec), "frame");

    // A cell of 1e308 (a corrupt file) is not a position: refused, naming it,
    // instead of a "converged" fit with an infinite residual.
    let truth = Chain::paper_rig();
    let mut rec = record(&truth, 0.05, 5e-4, 3, false);
    rec.xy[500][1] = 1e308;
    match identify(
        &truth,
        &State::straight(3, 0.0),
        &[rec],
        &FitSpec::default(),
    ) {
        Err(hfm_core::Error::InvalidOption { field, value, .. }) => {
            assert_eq!((field, value), ("xy", 1e308));
        }
        other => panic!("{:?}", other.map(|f| f.rms)),
    }
}

/// The rig with 0.005 N m/rad springs in joints 2 and 3, recorded at 0.03
/// and 0.07 N m with 0.5 mm noise: a fit of the stiffness with the damping,
/// the frame and the onsets, started 40 % off on both, recovers the stiffness
/// and the damping within 2 %; without springs in the chain the fit of a
/// stiffness is refused (it needs start values).
#[test]
fn recovers_the_joint_stiffness_with_the_damping() {
    let (k, b) = (0.005, 1.5e-4);
    let truth = Chain::paper_rig().with_springs(&[k], &[]).unwrap();
    let recs = [
        record(&truth, 0.03, 5e-4, 3, false),
        record(&truth, 0.07, 5e-4, 4, true),
    ];
    let guess = Chain::paper_rig()
        .with_damping(&[2.1e-4])
        .unwrap()
        .with_springs(&[0.6 * k], &[])
        .unwrap();
    let spec = FitSpec {
        stiffness: true,
        expected_noise: 5e-4,
        ..Default::default()
    };
    let f = identify(&guess, &State::straight(3, 0.0), &recs, &spec).unwrap();
    let get = |name: &str| f.estimates.iter().find(|e| e.name == name).unwrap().clone();
    let (ks, bs) = (get("stiffness"), get("damping"));
    eprintln!(
        "k = {:.5e} +- {:.2e}, b = {:.5e} +- {:.2e}, rms {:.3} mm, {} iterations",
        ks.value,
        ks.std_error,
        bs.value,
        bs.std_error,
        f.rms * 1e3,
        f.iterations
    );
    assert!((ks.value - k).abs() < 0.02 * k, "stiffness {}", ks.value);
    assert!((bs.value - b).abs() < 0.02 * b, "damping {}", bs.value);
    assert!(f.converged, "{:?}", f.warnings);
    assert_eq!(f.chain.springs().unwrap().stiffness()[1], ks.value);
    let free = identify(&Chain::paper_rig(), &State::straight(3, 0.0), &recs, &spec);
    assert!(free.unwrap_err().to_string().contains("stiffness"));
}

/// Over 200 seeded synthetic recordings, the 95 % intervals of the damping
/// cover the true value in 93-97 % of them (the level they claim; a binomial
/// count of 190 +- 3 in 200), and its Student-t interval is the estimate
/// +- t * se in the logarithm.
#[test]
fn the_95_percent_intervals_cover_the_true_damping_95_percent_of_the_time() {
    use rayon::prelude::*;
    let truth = Chain::paper_rig();
    let guess = truth.with_damping(&[2.1e-4]).unwrap();
    let spec = FitSpec {
        expected_noise: 5e-4,
        ..Default::default()
    };
    let covered: Vec<bool> = (0..200u64)
        .into_par_iter()
        .map(|seed| {
            let rec = record(&truth, 0.05, 5e-4, 1000 + seed, false);
            let f = identify(&guess, &State::straight(3, 0.0), &[rec], &spec).unwrap();
            let b = &f.estimates[0];
            assert_eq!(b.name, "damping");
            let [lo, hi] = b.interval.unwrap();
            assert!(lo < b.value && b.value < hi && b.identified);
            (lo..=hi).contains(&1.5e-4)
        })
        .collect();
    let n = covered.iter().filter(|c| **c).count();
    eprintln!("95 % intervals covering the true damping: {n} of 200");
    assert!((186..=194).contains(&n), "{n} of 200");
}

/// A chain that never moves (no torque) identifies neither its damping nor
/// its onset, and of the frame only where the marker sits: those are
/// reported as not identified, with the combinations the data fixes,
/// instead of huge standard errors.
#[test]
fn what_a_recording_cannot_identify_is_named_with_what_it_fixes() {
    let truth = Chain::paper_rig();
    let rec = record(&truth, 0.0, 5e-4, 7, false);
    let spec = FitSpec {
        expected_noise: 5e-4,
        ..Default::default()
    };
    let f = identify(&truth, &State::straight(3, 0.0), &[rec], &spec).unwrap();
    let get = |name: &str| f.estimates.iter().find(|e| e.name == name).unwrap().clone();
    eprintln!("{:#?}", f.unidentified);
    for name in ["damping", "onset_0"] {
        let e = get(name);
        assert!(
            !e.identified && e.interval.is_none() && e.std_error.is_infinite(),
            "{e:?}"
        );
    }
    let groups: Vec<&Vec<String>> = f.unidentified.iter().map(|g| &g.parameters).collect();
    assert!(
        groups
            .iter()
            .any(|g| g.contains(&"frame_rotation".to_string())),
        "{groups:?}"
    );
    // The marker's position is fixed by the data: the frame's combinations
    // that move it are identified, to about the noise over sqrt(frames).
    let frame = (f.unidentified.iter())
        .find(|g| g.parameters.contains(&"frame_x".to_string()))
        .unwrap();
    assert_eq!(
        frame.identified.len(),
        frame.parameters.len() - frame.flat.len()
    );
    for c in &frame.identified {
        assert!(c.std_error < 1e-4, "{c:?}");
    }
}

/// Held-out recordings are predicted to the marker noise by a right model
/// and far worse by a wrong one; leave-one-out cross-validation does the
/// same for every recording.
#[test]
fn held_out_recordings_are_predicted_to_the_noise_by_a_right_model() {
    use hfm_core::identify::validation::{cross_validate, predict};
    let truth = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let recs: Vec<Observation> = [0.03, 0.05, 0.07]
        .iter()
        .map(|&tau| record(&truth, tau, 5e-4, 21, false))
        .collect();
    let guess = truth.with_damping(&[2.1e-4]).unwrap();
    let spec = FitSpec {
        expected_noise: 5e-4,
        ..Default::default()
    };
    let fit = identify(&guess, &start, &recs[..2], &spec).unwrap();
    let p = predict(&fit, &start, &recs[2..], &spec).unwrap();
    eprintln!("fit rms {:.4} mm, held out {:?}", fit.rms * 1e3, p);
    assert!((p[0].rms - 5e-4).abs() < 0.1 * 5e-4, "{p:?}");
    assert!((p[0].onset - ONSET).abs() < 2e-3);
    // A wrong model (masses 10 % heavier, not fitted) fits its two
    // recordings 27 times the noise off and predicts the third worse still
    // (44 times).
    let heavy = guess.with_masses(&[0.013 * 1.1; 3]).unwrap();
    let wrong = identify(&heavy, &start, &recs[..2], &spec).unwrap();
    let q = predict(&wrong, &start, &recs[2..], &spec).unwrap();
    eprintln!(
        "wrong model: fit rms {:.3} mm, held out {:.3} mm",
        wrong.rms * 1e3,
        q[0].rms * 1e3
    );
    assert!(q[0].rms > wrong.rms && q[0].rms > 10.0 * 5e-4, "{q:?}");
    let folds = cross_validate(&guess, &start, &recs, &spec).unwrap();
    assert_eq!(folds.len(), 3);
    for f in &folds {
        assert!((f.held_out.rms - 5e-4).abs() < 0.1 * 5e-4, "{f:?}");
        let b = f.estimates.iter().find(|e| e.0 == "damping").unwrap().1;
        assert!((b - 1.5e-4).abs() < 0.02 * 1.5e-4, "{b}");
    }
    assert!(cross_validate(&guess, &start, &recs[..1], &spec).is_err());
}

/// Recordings of a 4-link chain: fitted with 2 to 6 equal links of the same
/// length and mass, the information criterion and the held-out error pick 4.
#[test]
fn model_selection_picks_the_number_of_links_the_recordings_were_made_with() {
    use hfm_core::identify::selection::{chosen, select_links, split_chain};
    let truth = split_chain(&Chain::paper_rig(), 4).unwrap();
    let recs: Vec<Observation> = [0.03, 0.07]
        .iter()
        .map(|&tau| record(&truth, tau, 5e-4, 31, false))
        .collect();
    let nominal = Chain::paper_rig().with_damping(&[2.1e-4]).unwrap();
    let spec = FitSpec {
        expected_noise: 5e-4,
        ..Default::default()
    };
    let models = select_links(&nominal, &recs, &spec, &[2, 3, 4, 5, 6]).unwrap();
    for m in &models {
        eprintln!(
            "N = {}: rms {:.3} mm, BIC {:.1}, held out {:.3} mm",
            m.links,
            m.rms * 1e3,
            m.bic,
            m.cv_rms.unwrap() * 1e3
        );
    }
    assert_eq!(chosen(&models).unwrap().links, 4);
    let best_cv = (models.iter())
        .min_by(|a, b| a.cv_rms.unwrap().total_cmp(&b.cv_rms.unwrap()))
        .unwrap();
    assert_eq!(best_cv.links, 4);
    let four = &models[2];
    assert!((four.rms - 5e-4).abs() < 0.1 * 5e-4, "{four:?}");
}

/// Recordings of a rope split into 4 (masses at the links' middles, inner
/// damping c N / L): the rope splits N = 2..6 pick 4; recordings of a fine
/// rope (N = 24) show what the data say of 3 links (the paper's choice).
#[test]
fn model_selection_of_a_rope_split_into_n() {
    use hfm_core::analysis::converge::Rope;
    use hfm_core::identify::selection::{chosen, select_split, Split};
    let rope = Rope::default();
    let recs = |n: usize| -> Vec<Observation> {
        let truth = rope.chain(n).unwrap();
        [0.03, 0.07]
            .iter()
            .map(|&tau| record(&truth, tau, 5e-4, 41, false))
            .collect()
    };
    // The nominal: the paper's rig with the damping 40 % off.
    let nominal = Chain::paper_rig().with_damping(&[2.1e-4]).unwrap();
    let spec = FitSpec {
        expected_noise: 5e-4,
        ..Default::default()
    };
    let models = select_split(&nominal, &recs(4), &spec, &[2, 3, 4, 5, 6], Split::Rope).unwrap();
    assert_eq!(chosen(&models).unwrap().links, 4);
    let four = &models[2];
    assert!((four.rms - 5e-4).abs() < 0.1 * 5e-4, "{four:?}");
    // The split's inner damping is c N / L of the fitted rope: the fitted
    // chain's inner joints scale with N.
    assert!((four.damping[1] / four.damping[0] - 9e-6 * 4.0 / 0.18 / 1.5e-4).abs() < 1e-9);
    let fine = select_split(&nominal, &recs(24), &spec, &[2, 3, 4, 5, 6], Split::Rope).unwrap();
    for m in &fine {
        eprintln!(
            "fine rope, N = {}: rms {:.3} mm, BIC {:.1}, held out {:.3} mm",
            m.links,
            m.rms * 1e3,
            m.bic,
            m.cv_rms.unwrap() * 1e3
        );
    }
    // Three links do not reproduce a fine rope: the residual is far above
    // the marker noise, and more links fit it better.
    assert!(fine[1].rms > 3.0 * 5e-4, "{:?}", fine[1]);
    assert!(fine[4].rms < fine[1].rms);
}
