//! A fit of the damping, frame and onsets to 2 recordings x 1 s at 1000 Hz
//! (with its intervals), with profile intervals and Huber's loss;
//! leave-one-out over 4 recordings; model selection N = 2..6 with
//! cross-validation on 2 recordings of a 4-link chain.
//!
//! Figures and machine: README, "Speed".

use criterion::{criterion_group, criterion_main, Criterion};
use hfm_core::control::noise::{gauss, rng_for};
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::identify::selection::{select_links, split_chain};
use hfm_core::identify::validation::cross_validate;
use hfm_core::identify::{
    identify, synthetic_recording, FitSpec, Loss, Observation, SyntheticRecording, TorqueInput,
};
use hfm_core::{Chain, Simulator, SolverOptions, State};
use std::hint::black_box;
use std::time::Duration;

fn record(chain: &Chain, tau: f64) -> Observation {
    let mut rng = rng_for(1, 0);
    let start = State::straight(3, 0.0);
    let mut sim = Simulator::new(chain.clone(), &start, tau, &SolverOptions::default()).unwrap();
    let (s, c) = 0.35f64.sin_cos();
    let (mut t, mut xy) = (Vec::new(), Vec::new());
    for i in 0..1000 {
        let ti = i as f64 / 1000.0;
        let p = if ti <= 0.03 {
            tcp(chain, &start.theta)
        } else {
            sim.advance_to(ti - 0.03).unwrap();
            tcp(chain, &sim.y()[..3])
        };
        t.push(ti);
        xy.push([
            c * p[0] - s * p[1] + 0.3 + 5e-4 * gauss(&mut rng),
            s * p[0] + c * p[1] - 0.1 + 5e-4 * gauss(&mut rng),
        ]);
    }
    Observation {
        t,
        xy,
        torque: TorqueInput::Constant(tau),
    }
}

fn benches(c: &mut Criterion) {
    let truth = Chain::paper_rig();
    let recs = [record(&truth, 0.03), record(&truth, 0.07)];
    let guess = truth.with_damping(&[2.1e-4]).unwrap();
    let spec = FitSpec {
        expected_noise: 5e-4,
        ..Default::default()
    };
    let mut g = c.benchmark_group("identify");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("2_recordings_1s_1kHz", |b| {
        b.iter(|| {
            black_box(
                identify(&guess, &State::straight(3, 0.0), &recs, &spec)
                    .unwrap()
                    .rms,
            )
        })
    });
    g.bench_function("2_recordings_profile_huber", |b| {
        let spec = FitSpec {
            profile: true,
            loss: Loss::Huber,
            ..spec.clone()
        };
        b.iter(|| {
            black_box(
                identify(&guess, &State::straight(3, 0.0), &recs, &spec)
                    .unwrap()
                    .rms,
            )
        })
    });
    let four: Vec<Observation> = [0.03, 0.05, 0.07, 0.09]
        .iter()
        .map(|&tau| record(&truth, tau))
        .collect();
    g.bench_function("cross_validate_4_recordings", |b| {
        b.iter(|| {
            black_box(
                cross_validate(&guess, &State::straight(3, 0.0), &four, &spec)
                    .unwrap()
                    .len(),
            )
        })
    });
    let chain4 = split_chain(&truth, 4).unwrap();
    let start4 = State::straight(4, 0.0);
    let of4: Vec<Observation> = [0.03, 0.07]
        .iter()
        .map(|&tau| {
            let r = SyntheticRecording::default();
            synthetic_recording(&chain4, &start4, tau, &r, 31, &SolverOptions::default()).unwrap()
        })
        .collect();
    g.bench_function("select_links_2_to_6_with_cv", |b| {
        b.iter(|| {
            black_box(
                select_links(&guess, &of4, &spec, &[2, 3, 4, 5, 6])
                    .unwrap()
                    .len(),
            )
        })
    });
    g.finish();
}

criterion_group!(identify_bench, benches);
criterion_main!(identify_bench);
