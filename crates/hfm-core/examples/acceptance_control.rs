//! Issue acceptance of the closed loop: two scenarios over 50 seeds with 5 %
//! parameter error, 2 % noise, 250 Hz. Prints median / 90th percentile of the
//! error and the convergence angle, closed vs open loop.
//!
//! cargo run --release -p hfm-core --example acceptance_control [-- KP KI]
use hfm_core::analysis::{reach, ReachOptions, ReachResult};
use hfm_core::control::evaluate::{evaluate, ControlScenario};
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::pid::{DEFAULT_ENGAGE_ANGLE, DEFAULT_HOLD_ANGLE};
use hfm_core::control::{Gains, LoopOptions};
use hfm_core::{Chain, State};

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let gains = Gains {
        kp: *args.first().unwrap_or(&Gains::DEFAULT.kp),
        ki: *args.get(1).unwrap_or(&Gains::DEFAULT.ki),
        kd: 0.0,
    };
    let chain = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let target = [0.1, 0.0];
    let ReachResult::Reached(s) = reach(
        &chain,
        std::slice::from_ref(&start),
        target,
        &ReachOptions::default(),
    )
    .unwrap() else {
        panic!()
    };
    let tau_a = s[0].torque;
    let base = |tau0: f64, desired: f64, tgt: Option<[f64; 2]>, watch: Option<f64>, seed: u64| {
        ControlScenario {
            nominal: chain.clone(),
            start: start.clone(),
            tau0,
            desired_torque: desired,
            gains,
            engage_angle: std::env::var("ENGAGE")
                .map(|v| v.parse::<f64>().unwrap().to_radians())
                .unwrap_or(DEFAULT_ENGAGE_ANGLE),
            hold_angle: std::env::var("HOLD")
                .map(|v| v.parse::<f64>().unwrap().to_radians())
                .unwrap_or(DEFAULT_HOLD_ANGLE),
            uncertainty: Uncertainty::paper(),
            seed,
            loop_options: LoopOptions {
                actuation: match std::env::var("PULSE") {
                    Ok(w) => hfm_core::control::Actuation::Impulse {
                        width: w.parse().unwrap(),
                    },
                    Err(_) => hfm_core::control::Actuation::Continuous,
                },
                rate: std::env::var("RATE")
                    .map(|v| v.parse().unwrap())
                    .unwrap_or(250.0),
                ..LoopOptions::default()
            },
            target: tgt,
            watch_angle: watch,
            threshold: 2e-3,
        }
    };
    for (name, mk) in [
        (
            "(a) reach (0.1, 0) m, feed-forward from reach",
            Box::new(|seed| base(tau_a, tau_a, Some(target), None, seed))
                as Box<dyn Fn(u64) -> ControlScenario>,
        ),
        (
            "(b) switch 0.04 -> 0.06 N m, error at 150 deg",
            Box::new(|seed| base(0.04, 0.06, None, Some(150f64.to_radians()), seed)),
        ),
    ] {
        let (mut ec, mut eo, mut cc, mut co, mut mc, mut mo) =
            (vec![], vec![], vec![], vec![], vec![], vec![]);
        for seed in 0..50 {
            let out = evaluate(&mk(seed)).unwrap();
            ec.push(out.closed.error_at_watch.unwrap().abs());
            eo.push(out.open.error_at_watch.unwrap().abs());
            cc.push(
                out.closed
                    .convergence_angle
                    .map_or(f64::NAN, f64::to_degrees),
            );
            co.push(out.open.convergence_angle.map_or(f64::NAN, f64::to_degrees));
            if let (Some(a), Some(b)) = (out.closed.miss_distance, out.open.miss_distance) {
                mc.push(a);
                mo.push(b);
            }
        }
        let conv = |v: &mut Vec<f64>| {
            let n = v.iter().filter(|x| x.is_nan()).count();
            let mut w: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
            if w.is_empty() {
                format!("never ({n}/50)")
            } else {
                format!("median {:.1} deg ({} of 50 never)", pct(&mut w, 0.5), n)
            }
        };
        println!("{name} [Kp {} Ki {}]", gains.kp, gains.ki);
        println!("  error: closed median {:.3} mm p90 {:.3} mm | open median {:.3} mm p90 {:.3} mm | ratio of medians {:.2}",
            pct(&mut ec, 0.5) * 1e3, pct(&mut ec, 0.9) * 1e3, pct(&mut eo, 0.5) * 1e3, pct(&mut eo, 0.9) * 1e3, pct(&mut eo, 0.5) / pct(&mut ec, 0.5));
        if !mc.is_empty() {
            println!("  miss distance: closed median {:.3} mm p90 {:.3} mm | open median {:.3} mm p90 {:.3} mm", pct(&mut mc, 0.5)*1e3, pct(&mut mc, 0.9)*1e3, pct(&mut mo, 0.5)*1e3, pct(&mut mo, 0.9)*1e3);
        }
        println!(
            "  convergence: closed {} | open {}",
            conv(&mut cc),
            conv(&mut co)
        );
    }
}
