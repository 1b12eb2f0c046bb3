use hfm_core::*;
fn traj(rtol: f64, atol: f64, method: Method) -> (Vec<[f64;2]>, RunSummary) {
    let sc = Scenario { stop: Stop::Duration { duration: 1.0 }, solver: SolverOptions { method, tol: Tolerances { rtol, atol, ..Default::default() }, ..Default::default() }, ..Default::default() };
    let mut v = Vec::new();
    let s = run(&sc, |c, s| v.push(s.tcp(c))).unwrap();
    (v, s)
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let best = traj(1e-14, 1e-14, Method::Dop853).0;
    for a in args[1..].chunks(2) {
        let (rtol, atol) = (a[0].parse().unwrap(), a[1].parse().unwrap());
        let (v, s) = traj(rtol, atol, Method::Dop853);
        let worst = v.iter().zip(&best).map(|(a, b)| (a[0]-b[0]).hypot(a[1]-b[1])).fold(0.0, f64::max);
        println!("rtol {rtol:e} atol {atol:e}: max TCP err over 1 s {worst:.2e} m; stats {:?}", s.stats);
    }
}
