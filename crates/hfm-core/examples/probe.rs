use hfm_core::*;
use std::time::Instant;
fn rope(n: usize) -> ChainParams {
    ChainParams { links: n, length: vec![0.18 / n as f64], mass: vec![0.039 / n as f64], damping: vec![2e-4], mass_at: 0.5, rod_inertia: false }
}
fn go(p: &ChainParams, method: Method, rtol: f64, dur: f64, tau: f64) -> ([f64;2], Stats, f64, Option<f64>) {
    let chain = Chain::new(p).unwrap();
    let n = chain.links();
    let opts = SolverOptions { method, tol: Tolerances { rtol, atol: rtol, ..Default::default() }, max_steps: 50_000_000, ..Default::default() };
    let mut sim = Simulator::new(chain.clone(), &State::straight(n, 0.0), tau, &opts).unwrap();
    let t0 = Instant::now();
    sim.advance_to(dur).unwrap();
    let el = t0.elapsed().as_secs_f64();
    let p = dynamics::kinematics::tcp(&chain, &sim.y()[..n]);
    (p, sim.stats(), el, sim.switched_at())
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args[1].parse().unwrap();
    let method = match args[2].as_str() { "auto" => Method::Auto, "dop" => Method::Dop853, _ => Method::Sdirk4 };
    let rtol: f64 = args[3].parse().unwrap();
    let dur: f64 = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(0.3);
    let p = if n == 3 { ChainParams::default() } else { rope(n) };
    let (tcp, st, el, sw) = go(&p, method, rtol, dur, 0.05);
    println!("N={n} {:?} rtol={rtol:e}: tcp=({:.12},{:.12}) steps={} rej={} evals={} iters={} time={:.4}s switched={:?}", method, tcp[0], tcp[1], st.steps, st.rejected, st.evaluations, st.iterations, el, sw);
}
