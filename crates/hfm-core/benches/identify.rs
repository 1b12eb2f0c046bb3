//! A fit of the damping, frame and onsets to 2 recordings x 1 s at 1000 Hz.
//!
//! Figures and machine: README, "Speed".

use criterion::{criterion_group, criterion_main, Criterion};
use hfm_core::control::noise::{gauss, rng_for};
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::identify::{identify, FitSpec, Observation, TorqueInput};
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
    g.finish();
}

criterion_group!(identify_bench, benches);
criterion_main!(identify_bench);
