//! Whole runs: one first cycle of the paper's rig at the default accuracy;
//! the rig at 20 torques 0.01..0.3 N m for 1 s at rtol 1e-6 (the tolerance at
//! which hfm errs no more than MuJoCo's RK4 at dt = 1e-4, see
//! `scripts/bench_vs_mujoco.py`); the rope limit (N = 30, 100, 1000) for 0.3 s
//! at rtol 1e-5 (TCP error <= 1e-5 m, same script); the rig swung at 0.05
//! N m for 0.5 s into a peg its middle link strikes and wraps around (the
//! default contact law, rtol 1e-6 and the default 1e-9).
//!
//! Figures and machine: README, "Speed".

use criterion::{criterion_group, criterion_main, Criterion};
use hfm_core::{Chain, ChainParams, Method, Simulator, SolverOptions, State, Tolerances};
use std::hint::black_box;
use std::time::Duration;

fn first_cycle_time(chain: &Chain, tau: f64, opts: &SolverOptions) -> f64 {
    let n = chain.links();
    let mut sim = Simulator::new(chain.clone(), &State::straight(n, 0.0), tau, opts).unwrap();
    loop {
        sim.step(10.0).unwrap();
        if let Some(t) = sim.first_cycle_in_step(tau.signum()) {
            return t;
        }
    }
}

fn rope(n: usize) -> Chain {
    Chain::new(&ChainParams {
        links: n,
        length: vec![0.18 / n as f64],
        mass: vec![0.039 / n as f64],
        damping: vec![2e-4],
        ..Default::default()
    })
    .unwrap()
}

fn runs(c: &mut Criterion) {
    let rig = Chain::paper_rig();
    let opts = SolverOptions::default();
    c.bench_function("first_cycle/paper_rig_tau0.05", |b| {
        b.iter(|| black_box(first_cycle_time(&rig, black_box(0.05), &opts)))
    });
    let tol = |rtol: f64| SolverOptions {
        method: Method::Auto,
        tol: Tolerances {
            rtol,
            atol: rtol,
            ..Default::default()
        },
        ..Default::default()
    };
    let torques: Vec<f64> = (0..20)
        .map(|k| 0.01 * 30f64.powf(k as f64 / 19.0))
        .collect();
    let mut g = c.benchmark_group("rig_20_torques_1s");
    g.sample_size(20);
    g.bench_function("rtol1e-6", |b| {
        b.iter(|| {
            for &tau in &torques {
                let mut sim =
                    Simulator::new(rig.clone(), &State::straight(3, 0.0), tau, &tol(1e-6)).unwrap();
                sim.advance_to(1.0).unwrap();
                black_box(sim.y()[0]);
            }
        })
    });
    g.finish();
    let mut g = c.benchmark_group("rope_0.3s");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    // The loosest tolerance (of 5e-5, 2e-5, 1e-5, 5e-6) at which the TCP
    // stays within 1e-5 m of a run at rtol 1e-10 (1e-8 for N = 1000), every
    // 0.01 s: 5.1e-6, 2.6e-6 and 5.0e-6 m (N = 30 at 1e-5: 1.03e-5 m).
    for (n, rtol) in [(30usize, 5e-6), (100, 1e-5), (1000, 1e-5)] {
        let chain = rope(n);
        g.bench_function(format!("N{n}_rtol{rtol:e}"), |b| {
            b.iter(|| {
                let mut sim =
                    Simulator::new(chain.clone(), &State::straight(n, 0.0), 0.05, &tol(rtol))
                        .unwrap();
                sim.advance_to(0.3).unwrap();
                black_box(sim.y()[0])
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("rig_peg_0.5s");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    let among = rig
        .clone()
        .with_obstacles(
            &[hfm_core::contact::Peg::new(0.06, -0.06, 0.01)],
            hfm_core::contact::ContactModel::default(),
        )
        .unwrap();
    for (name, opts) in [
        ("rtol1e-6", tol(1e-6)),
        ("default", SolverOptions::default()),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut sim =
                    Simulator::new(among.clone(), &State::straight(3, 0.0), 0.05, &opts).unwrap();
                sim.advance_to(0.5).unwrap();
                black_box(sim.y()[0])
            })
        });
    }
    g.finish();
    // Joint springs (issue 17): a 10-link chain with 0.02 N m/rad in its
    // passive joints for 0.5 s at the default tolerance, and the 100-link
    // rope with the bending stiffness EI = 1e-4 N m^2 (k = EI N / L) for
    // 0.3 s at rtol 2e-5 (TCP error 1.9e-6 m against SDIRK4 at rtol 1e-10).
    let mut g = c.benchmark_group("springs");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    let springy10 = rope(10).with_springs(&[0.02], &[]).unwrap();
    let stiff100 = rope(100).with_springs(&[1e-4 * 100.0 / 0.18], &[]).unwrap();
    for (name, chain, opts, until) in [
        (
            "N10_k0.02_0.5s_default",
            &springy10,
            SolverOptions::default(),
            0.5,
        ),
        ("rope_N100_EI1e-4_0.3s_rtol2e-5", &stiff100, tol(2e-5), 0.3),
    ] {
        let n = chain.links();
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut sim =
                    Simulator::new(chain.clone(), &State::straight(n, 0.0), 0.05, &opts).unwrap();
                sim.advance_to(until).unwrap();
                black_box(sim.y()[0])
            })
        });
    }
    g.finish();
}

criterion_group!(benches, runs);
criterion_main!(benches);
