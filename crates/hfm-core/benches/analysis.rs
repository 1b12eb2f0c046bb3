//! The paper's analysis: workspace coverage (Fig. 4c), a single reach, and
//! sweeps; with 1 and 2 threads, and against grid size and N.
//!
//! Figures and machine: README, "Speed".

use criterion::{criterion_group, criterion_main, Criterion};
use hfm_core::analysis::*;
use hfm_core::{Chain, ChainParams, State};
use std::hint::black_box;
use std::time::Duration;

fn fig4c(grid: usize) -> f64 {
    let starts: Vec<State> = [0.0f64, 90.0, 180.0, 270.0]
        .iter()
        .map(|d| State::straight(3, d.to_radians()))
        .collect();
    let opts = CoverageOptions {
        grid,
        ..Default::default()
    };
    coverage(
        &Chain::paper_rig(),
        &starts,
        &TorqueSpec::Range { lo: -0.3, hi: 0.3 },
        &opts,
    )
    .unwrap()
    .coverage
}

fn chain(n: usize) -> Chain {
    Chain::new(&ChainParams {
        links: n,
        length: vec![0.18 / n as f64],
        mass: vec![0.039 / n as f64],
        ..Default::default()
    })
    .unwrap()
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("coverage");
    g.sample_size(10).measurement_time(Duration::from_secs(15));
    g.bench_function("fig4c_grid400_2threads", |b| {
        b.iter(|| black_box(fig4c(400)))
    });
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("fig4c_grid400_1thread", |b| {
        b.iter(|| one.install(|| black_box(fig4c(400))))
    });
    for grid in [200usize, 800] {
        g.bench_function(format!("fig4c_grid{grid}_2threads"), |b| {
            b.iter(|| black_box(fig4c(grid)))
        });
    }
    g.finish();

    let mut g = c.benchmark_group("reach");
    g.sample_size(20);
    let rig = Chain::paper_rig();
    let start = [State::straight(3, 0.0)];
    g.bench_function("single_target", |b| {
        b.iter(|| {
            black_box(
                reach(
                    &rig,
                    &start,
                    black_box([0.1, 0.0]),
                    &ReachOptions::default(),
                )
                .unwrap(),
            )
        })
    });
    g.finish();

    // A two-segment plan into the core no constant torque reaches (issue
    // 18: under 1 s on 2 threads): the default search, deepened.
    let mut g = c.benchmark_group("plan");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("k2_core_0_0.03", |b| {
        b.iter(|| {
            black_box(
                hfm_core::analysis::plan::find_plans(
                    &rig,
                    &start[0],
                    black_box([0.0, 0.03]),
                    &hfm_core::analysis::plan::PlanOptions::default(),
                )
                .unwrap(),
            )
        })
    });
    g.finish();

    let mut g = c.benchmark_group("sweep16");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    let torques: Vec<f64> = (0..16).map(|i| 0.02 + 0.005 * i as f64).collect();
    for n in [3usize, 10, 30] {
        let ch = chain(n);
        let st = [State::straight(n, 0.0)];
        g.bench_function(format!("N{n}"), |b| {
            b.iter(|| {
                black_box(
                    sweep(&ch, &st, &torques, &TraceOptions::default())
                        .unwrap()
                        .len(),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(analysis, benches);
criterion_main!(analysis);
