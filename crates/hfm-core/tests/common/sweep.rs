//! The tolerance sweep of issue 12, shared by `tests/tolerance.rs` (the
//! assertions) and `examples/tolerance_table.rs` (the README's table): cases,
//! sampled TCP paths and their references.

#![allow(dead_code)]

use hfm_core::dynamics::dense::DenseSystem;
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::integrate::{Dirk, Dop853, Stepper};
use hfm_core::{Chain, ChainParams, Method, Simulator, SolverOptions, State, Stats, Tolerances};

/// Sampling interval of the compared paths, s.
pub const SAMPLE: f64 = 0.01;
/// The tolerances swept (rtol = atol).
pub const TOLERANCES: [f64; 10] = [
    1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12,
];

/// One chain, start and torque.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: &'static str,
    pub chain: ChainParams,
    pub theta0: Vec<f64>,
    pub omega0: Vec<f64>,
    pub tau: f64,
    pub duration: f64,
    /// Stiff: the explicit method is not swept (its step would shrink as N^-4).
    pub stiff: bool,
}

impl Case {
    pub fn chain(&self) -> Chain {
        Chain::new(&self.chain).unwrap()
    }
    pub fn state(&self) -> State {
        State::from_lists(self.chain.links, &self.theta0, &self.omega0).unwrap()
    }
    /// The chain's reach, m.
    pub fn reach(&self) -> f64 {
        self.chain().reach()
    }
    /// The methods swept on this case.
    pub fn methods(&self) -> &'static [Method] {
        if self.stiff {
            &[Method::Auto, Method::Sdirk4, Method::Esdirk5]
        } else {
            &[
                Method::Auto,
                Method::Dop853,
                Method::Sdirk4,
                Method::Esdirk5,
            ]
        }
    }
}

fn rig() -> ChainParams {
    ChainParams::default()
}

fn rope(n: usize) -> ChainParams {
    ChainParams {
        links: n,
        length: vec![0.18 / n as f64],
        mass: vec![0.039 / n as f64],
        damping: vec![2e-4],
        ..Default::default()
    }
}

/// The cases: the spinning rig at 0.1-0.3 N m (both signs), uneven chains,
/// start angles and rates, a 10-link chain, ropes N = 30 and 100.
pub fn cases() -> Vec<Case> {
    let case = |name, chain, theta0: &[f64], omega0: &[f64], tau, duration, stiff| Case {
        name,
        chain,
        theta0: theta0.to_vec(),
        omega0: omega0.to_vec(),
        tau,
        duration,
        stiff,
    };
    vec![
        case("rig 0.1 N m", rig(), &[0.0], &[0.0], 0.1, 1.0, false),
        case("rig 0.2 N m", rig(), &[0.0], &[0.0], 0.2, 1.0, false),
        case("rig -0.3 N m", rig(), &[0.0], &[0.0], -0.3, 1.0, false),
        case(
            "uneven 3-link 0.15 N m",
            ChainParams {
                length: vec![0.08, 0.05, 0.04],
                mass: vec![0.02, 0.01, 0.005],
                damping: vec![2e-4, 1e-4, 1.5e-4],
                mass_at: 0.4,
                ..Default::default()
            },
            &[0.0],
            &[0.0],
            0.15,
            1.0,
            false,
        ),
        case(
            "rig from (0.5, -1, 2) rad, (3, -5, 8) rad/s, 0.05 N m",
            rig(),
            &[0.5, -1.0, 2.0],
            &[3.0, -5.0, 8.0],
            0.05,
            1.0,
            false,
        ),
        case(
            "10-link chain 0.02 N m",
            ChainParams {
                links: 10,
                length: vec![0.018],
                mass: vec![0.0039],
                damping: vec![1e-4],
                ..Default::default()
            },
            &[0.0],
            &[0.0],
            0.02,
            1.0,
            false,
        ),
        case(
            "rope N = 30, 0.05 N m",
            rope(30),
            &[0.0],
            &[0.0],
            0.05,
            1.0,
            true,
        ),
        case(
            "rope N = 100, 0.05 N m",
            rope(100),
            &[0.0],
            &[0.0],
            0.05,
            1.0,
            true,
        ),
    ]
}

pub fn options(method: Method, tol: f64) -> SolverOptions {
    SolverOptions {
        method,
        tol: Tolerances {
            rtol: tol,
            atol: tol,
            ..Default::default()
        },
        max_steps: 20_000_000,
        ..Default::default()
    }
}

/// The TCP every [`SAMPLE`] s from the dense output (as `hfm simulate`
/// samples), and the run's counters.
pub fn path(case: &Case, opts: &SolverOptions) -> (Vec<[f64; 2]>, Stats, usize) {
    let chain = case.chain();
    let n = chain.links();
    let mut sim = Simulator::new(chain, &case.state(), case.tau, opts).unwrap();
    let count = (case.duration / SAMPLE).round() as usize;
    let mut out = vec![tcp(sim.chain(), &case.state().theta)];
    let mut k = 1;
    while k <= count {
        sim.step(case.duration).unwrap();
        while k <= count && k as f64 * SAMPLE <= sim.t() * (1.0 + 1e-15) {
            let (c, y) = sim.dense_view(k as f64 * SAMPLE);
            out.push(tcp(c, &y[..n]));
            k += 1;
        }
    }
    (out, sim.stats(), sim.switches().len())
}

/// The same path through the dense oracle (no code shared with the
/// recursion), by DOP853 or (stiff cases) SDIRK4 at the tolerance `tol`.
pub fn oracle_path(case: &Case, tol: f64) -> Vec<[f64; 2]> {
    let chain = case.chain();
    let n = chain.links();
    let mut sys = DenseSystem::new(chain.clone(), case.tau);
    let tols = options(Method::Auto, tol).tol;
    let y0 = case.state().to_vector();
    let count = (case.duration / SAMPLE).round() as usize;
    fn run<S: Stepper<DenseSystem>>(
        s: &mut S,
        sys: &mut DenseSystem,
        y0: &[f64],
        chain: &Chain,
        count: usize,
        t_end: f64,
    ) -> Vec<[f64; 2]> {
        let n = chain.links();
        s.restart(sys, 0.0, y0);
        let mut out = vec![tcp(chain, &y0[..n])];
        let mut y = vec![0.0; 2 * n];
        let mut k = 1;
        while k <= count {
            s.step(sys, t_end).unwrap();
            while k <= count && k as f64 * SAMPLE <= s.t() * (1.0 + 1e-15) {
                s.dense_into(sys, k as f64 * SAMPLE, &mut y);
                out.push(tcp(chain, &y[..n]));
                k += 1;
            }
        }
        out
    }
    if case.stiff {
        run(
            &mut Dirk::sdirk4(n, tols),
            &mut sys,
            &y0,
            &chain,
            count,
            case.duration,
        )
    } else {
        run(
            &mut Dop853::new(2 * n, tols),
            &mut sys,
            &y0,
            &chain,
            count,
            case.duration,
        )
    }
}

/// The reference: the recursion at rtol = atol = 1e-13 (DOP853, or SDIRK4
/// for the stiff cases), itself checked against the dense oracle.
pub fn reference(case: &Case) -> Vec<[f64; 2]> {
    let method = if case.stiff {
        Method::Sdirk4
    } else {
        Method::Dop853
    };
    path(case, &options(method, 1e-13)).0
}

/// Largest distance between two sampled paths, m.
pub fn max_distance(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
        .fold(0.0, f64::max)
}
