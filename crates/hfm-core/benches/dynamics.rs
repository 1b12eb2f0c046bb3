//! One evaluation of the forward dynamics: O(N) recursion vs the dense oracle.
//!
//! Figures and machine: README, "Speed".

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use hfm_core::dynamics::{self, dense, Loads, Workspace};
use hfm_core::{Chain, ChainParams};
use std::hint::black_box;

fn chain(n: usize) -> Chain {
    Chain::new(&ChainParams {
        links: n,
        length: vec![0.18 / n as f64],
        mass: vec![0.039 / n as f64],
        ..Default::default()
    })
    .unwrap()
}

fn state(n: usize) -> (Vec<f64>, Vec<f64>) {
    let theta = (0..n).map(|k| 0.3 * (k as f64).sin()).collect();
    let omega = (0..n).map(|k| 10.0 * (0.7 * k as f64).cos()).collect();
    (theta, omega)
}

fn forward_dynamics(c: &mut Criterion) {
    let mut g = c.benchmark_group("accel_into");
    for n in [3usize, 10, 100, 1000] {
        let ch = chain(n);
        let (theta, omega) = state(n);
        let mut ws = Workspace::new(n);
        let mut alpha = vec![0.0; n];
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                dynamics::accel_into(
                    &ch,
                    &mut ws,
                    black_box(&theta),
                    black_box(&omega),
                    0.05,
                    &mut alpha,
                );
                black_box(&alpha);
            })
        });
    }
    g.finish();
    // The same with a joint torque on every joint and a point force on
    // every link (springs and contacts everywhere).
    let mut g = c.benchmark_group("accel_with_loads_into");
    for n in [3usize, 100] {
        let ch = chain(n);
        let (theta, omega) = state(n);
        let mut ws = Workspace::new(n);
        let mut alpha = vec![0.0; n];
        let mut loads = Loads::new(n);
        for k in 0..n {
            loads.joint_torques_mut()[k] = -1e-3 * theta[k];
            loads.add_point_force(k, 0.5 * ch.lengths()[k], [0.01, -0.02]);
        }
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                dynamics::accel_with_loads_into(
                    &ch,
                    &mut ws,
                    black_box(&theta),
                    black_box(&omega),
                    0.05,
                    black_box(&loads),
                    &mut alpha,
                );
                black_box(&alpha);
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("dense_oracle");
    for n in [3usize, 10, 100] {
        let ch = chain(n);
        let (theta, omega) = state(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                black_box(dense::accel(
                    &ch,
                    black_box(&theta),
                    black_box(&omega),
                    0.05,
                ))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, forward_dynamics);
criterion_main!(benches);
