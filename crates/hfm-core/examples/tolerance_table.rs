//! The README's table "Accuracy at every tolerance": for each case, method and
//! tolerance (rtol = atol), the largest TCP distance over the run from the
//! reference (every 0.01 s), with steps, rejected steps and evaluations; and
//! each reference checked against the dense oracle.
//!
//! `cargo run --release -p hfm-core --example tolerance_table [-- --oracle]`

#[path = "../tests/common/sweep.rs"]
mod sweep;

use std::time::Instant;
use sweep::{cases, max_distance, options, oracle_path, path, reference, TOLERANCES};

fn main() {
    let oracle = std::env::args().any(|a| a == "--oracle");
    println!("| case | method | rtol = atol | TCP error, m | error / (rtol reach) | steps | rejected | evaluations | switches |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for case in cases() {
        let t0 = Instant::now();
        let r = reference(&case);
        eprintln!(
            "{}: reference in {:.2} s",
            case.name,
            t0.elapsed().as_secs_f64()
        );
        if oracle {
            let t0 = Instant::now();
            let tol = if case.stiff { 1e-11 } else { 1e-13 };
            let o = oracle_path(&case, tol);
            eprintln!(
                "{}: reference vs dense oracle (rtol {tol:e}) {:.2e} m ({:.1} s)",
                case.name,
                max_distance(&r, &o),
                t0.elapsed().as_secs_f64()
            );
        }
        for &method in case.methods() {
            for &tol in &TOLERANCES {
                let t0 = Instant::now();
                let (p, st, switches) = path(&case, &options(method, tol));
                let e = max_distance(&p, &r);
                println!(
                    "| {} | {} | {tol:.0e} | {e:.2e} | {:.3} | {} | {} | {} | {switches} |",
                    case.name,
                    method.name(),
                    e / (tol * case.reach()),
                    st.steps,
                    st.rejected,
                    st.evaluations,
                );
                eprintln!(
                    "  {} {tol:e}: {:.3} s",
                    method.name(),
                    t0.elapsed().as_secs_f64()
                );
            }
        }
    }
}
