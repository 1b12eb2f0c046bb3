//! One closed-loop first cycle at 250 Hz, and 50-run Monte-Carlo studies.
//!
//! Figures and machine: README, "Speed".

use criterion::{criterion_group, criterion_main, Criterion};
use hfm_core::analysis::{trace, TraceOptions};
use hfm_core::control::montecarlo::{Mode, MonteCarlo};
use hfm_core::control::noise::{rng_for, Uncertainty};
use hfm_core::control::pid::{DEFAULT_ENGAGE_ANGLE, DEFAULT_HOLD_ANGLE};
use hfm_core::control::{run_loop, Gains, LoopOptions, RadialPid};
use hfm_core::{Chain, State};
use std::hint::black_box;
use std::time::Duration;

fn benches(c: &mut Criterion) {
    let chain = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let desired = trace(&chain, &start, 0.06, &TraceOptions::default()).unwrap();
    let unc = Uncertainty::paper();
    c.bench_function("closed_loop_first_cycle_250Hz", |b| {
        b.iter(|| {
            let mut rng = rng_for(1, 0);
            let plant = unc.perturb(&chain, &mut rng).unwrap();
            let mut pid = RadialPid::new(0.04, &desired, Gains::DEFAULT, 1.0);
            let rec = run_loop(
                &plant,
                &start,
                &mut pid,
                0.04,
                &unc,
                &mut rng,
                None,
                &LoopOptions::default(),
            )
            .unwrap();
            black_box(rec.ticks.len())
        })
    });
    let mut g = c.benchmark_group("montecarlo_50");
    g.sample_size(20).measurement_time(Duration::from_secs(8));
    for (name, mode) in [
        ("open", Mode::Open),
        (
            "closed",
            Mode::Closed {
                gains: Gains::DEFAULT,
                desired: desired.clone(),
                engage_angle: DEFAULT_ENGAGE_ANGLE,
                hold_angle: DEFAULT_HOLD_ANGLE,
            },
        ),
    ] {
        let mc = MonteCarlo {
            runs: 50,
            seed: 7,
            uncertainty: unc,
            tau0: 0.04,
            mode,
            loop_options: LoopOptions::default(),
            watch: None,
            phi_step: 1f64.to_radians(),
            threshold: 2e-3,
            target: None,
        };
        g.bench_function(name, |b| {
            b.iter(|| black_box(mc.run(&chain, &start).unwrap().max_spread))
        });
    }
    g.finish();
}

criterion_group!(control, benches);
criterion_main!(control);
