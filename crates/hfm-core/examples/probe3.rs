use hfm_core::*;
fn main() {
    let chain = Chain::paper_rig();
    let opts = SolverOptions::default();
    let mut sim = Simulator::new(chain.clone(), &State::straight(3, 0.0), 0.05, &opts).unwrap();
    let mut rej = 0;
    for _ in 0..400 { sim.step(1.0).unwrap(); let s = sim.stats(); print!("{:.2e}{} ", sim.t()-sim.t_prev(), if s.rejected>rej {"R"} else {""}); rej = s.rejected; if sim.t() >= 1.0 { break; } }
    println!();
}
