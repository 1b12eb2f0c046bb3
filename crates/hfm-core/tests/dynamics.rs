//! The O(N) recursion against the dense Lagrangian oracle, inverse dynamics,
//! and the damping solve, on random states (property tests); with loads
//! (joint torques, point forces) too, whose generalized forces the oracle
//! derives by virtual work.

use hfm_core::dynamics::{self, dense, Loads, Workspace};
use hfm_core::{Chain, ChainParams};
use proptest::prelude::*;

fn random_chain(n: usize, seed: &[f64], rod: bool) -> Chain {
    let pick = |i: usize, lo: f64, hi: f64| lo + (hi - lo) * seed[i % seed.len()];
    Chain::new(&ChainParams {
        links: n,
        length: (0..n).map(|i| pick(3 * i, 0.01, 0.1)).collect(),
        mass: (0..n).map(|i| pick(3 * i + 1, 0.001, 0.05)).collect(),
        damping: (0..n).map(|i| pick(3 * i + 2, 0.0, 5e-4)).collect(),
        mass_at: pick(7, 0.2, 1.0),
        rod_inertia: rod,
        ..ChainParams::default()
    })
    .unwrap()
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Random loads on a chain of `n` links: joint torques up to 0.05 N m, and
/// point forces up to 1 N at a fraction of their link's length. Each force
/// is `(link pick, fraction along the link, f_x, f_y)`.
fn random_loads(chain: &Chain, torques: &[f64], forces: &[(f64, f64, f64, f64)]) -> Loads {
    let n = chain.links();
    let mut loads = Loads::new(n);
    loads.joint_torques_mut().copy_from_slice(&torques[..n]);
    for &(pick, frac, fx, fy) in forces {
        let link = ((pick * n as f64) as usize).min(n - 1);
        loads.add_point_force(link, frac * chain.lengths()[link], [fx, fy]);
    }
    loads
}

fn force_specs() -> impl Strategy<Value = Vec<(f64, f64, f64, f64)>> {
    prop::collection::vec(
        (0.0f64..1.0, 0.0f64..=1.0, -1.0f64..1.0, -1.0f64..1.0),
        0..6,
    )
}

/// The largest residual of the dense stage equations
/// `(M + hg B) a = tau e_1 + g - B w* - C(theta, w)`, each row relative to
/// the size of its terms: what the O(N) stage solve must satisfy.
fn stage_residual(
    chain: &Chain,
    (theta, w, w_star): (&[f64], &[f64], &[f64]),
    tau: f64,
    g: &[f64],
    hg: f64,
    a: &[f64],
) -> f64 {
    let n = chain.links();
    let m = dense::mass_matrix(chain, theta);
    let c = dense::centrifugal(chain, theta, w);
    let b = dense::damping_matrix(chain);
    let mut worst = 0.0f64;
    for j in 0..n {
        let mut lhs = 0.0;
        let mut mag = c[j].abs() + tau.abs() + g[j].abs();
        let mut rhs = if j == 0 { tau } else { 0.0 } + g[j] - c[j];
        for k in 0..n {
            lhs += (m[j * n + k] + hg * b[j * n + k]) * a[k];
            rhs -= b[j * n + k] * w_star[k];
            mag += (m[j * n + k] * a[k]).abs() + (b[j * n + k] * w_star[k]).abs();
        }
        worst = worst.max((lhs - rhs).abs() / mag.max(f64::MIN_POSITIVE));
    }
    worst
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn recursion_with_loads_equals_dense_oracle(
        n in prop::sample::select(vec![1usize, 3, 10]),
        seed in prop::collection::vec(0.0f64..1.0, 16),
        angles in prop::collection::vec(-10.0f64..10.0, 10),
        rates in prop::collection::vec(-50.0f64..50.0, 10),
        tau in -0.3f64..0.3,
        torques in prop::collection::vec(-0.05f64..0.05, 10),
        forces in force_specs(),
        rod in any::<bool>(),
    ) {
        let chain = random_chain(n, &seed, rod);
        let (theta, omega) = (&angles[..n], &rates[..n]);
        let loads = random_loads(&chain, &torques, &forces);
        let mut ws = Workspace::new(n);
        let mut alpha = vec![0.0; n];
        dynamics::accel_with_loads_into(&chain, &mut ws, theta, omega, tau, &loads, &mut alpha);
        let oracle = dense::accel_with_loads(&chain, theta, omega, tau, &loads);
        prop_assert!(max_rel(&alpha, &oracle) < 1e-10, "{:?} vs {:?}", alpha, oracle);
        // The same workspace serves the free chain again afterwards.
        dynamics::accel_into(&chain, &mut ws, theta, omega, tau, &mut alpha);
        let free = dense::accel(&chain, theta, omega, tau);
        prop_assert!(max_rel(&alpha, &free) < 1e-10, "{:?} vs {:?}", alpha, free);
    }

    #[test]
    fn implicit_stage_solve_with_loads_matches_dense(
        n in prop::sample::select(vec![1usize, 3, 10]),
        seed in prop::collection::vec(0.0f64..1.0, 16),
        angles in prop::collection::vec(-4.0f64..4.0, 10),
        rates in prop::collection::vec(-30.0f64..30.0, 10),
        star in prop::collection::vec(-30.0f64..30.0, 10),
        hg in 0.0f64..1e-2,
        tau in -0.3f64..0.3,
        torques in prop::collection::vec(-0.05f64..0.05, 10),
        forces in force_specs(),
    ) {
        // (M + hg B) a = tau e1 + G - B w* - C(theta, w_stage), G by virtual work.
        let chain = random_chain(n, &seed, false);
        let (theta, w, w_star) = (&angles[..n], &rates[..n], &star[..n]);
        let loads = random_loads(&chain, &torques, &forces);
        let mut ws = Workspace::new(n);
        let mut a = vec![0.0; n];
        dynamics::implicit_accel_with_loads_into(
            &chain, &mut ws, theta, w, w_star, tau, &loads, hg, &mut a,
        );
        let g = dense::generalized_forces(&chain, theta, &loads);
        let r = stage_residual(&chain, (theta, w, w_star), tau, &g, hg, &a);
        prop_assert!(r <= 1e-11, "relative residual {r:e}");
    }

    #[test]
    fn inverse_dynamics_with_loads_inverts_forward(
        n in 1usize..=20,
        seed in prop::collection::vec(0.0f64..1.0, 16),
        angles in prop::collection::vec(-4.0f64..4.0, 20),
        rates in prop::collection::vec(-30.0f64..30.0, 20),
        tau in -0.3f64..0.3,
        torques in prop::collection::vec(-0.05f64..0.05, 20),
        forces in force_specs(),
    ) {
        // The passive chain moving under the loads needs only the motor torque.
        let chain = random_chain(n, &seed, false);
        let (theta, omega) = (&angles[..n], &rates[..n]);
        let loads = random_loads(&chain, &torques, &forces);
        let mut ws = Workspace::new(n);
        let mut alpha = vec![0.0; n];
        dynamics::accel_with_loads_into(&chain, &mut ws, theta, omega, tau, &loads, &mut alpha);
        let mut q = vec![0.0; n];
        dynamics::inverse_dynamics_with_loads_into(
            &chain, &mut ws, theta, omega, &alpha, &loads, &mut q,
        );
        let mut plain = vec![0.0; n];
        dynamics::inverse_dynamics_into(&chain, &mut ws, theta, omega, &alpha, &mut plain);
        let scale = plain.iter().fold(tau.abs(), |m, v| m.max(v.abs())).max(1e-6);
        prop_assert!((q[0] - tau).abs() < 1e-9 * scale, "motor: {} vs {tau}", q[0]);
        for k in 1..n {
            prop_assert!(q[k].abs() < 1e-9 * scale, "joint {k}: {}", q[k]);
        }
    }

    #[test]
    fn recursion_equals_dense_oracle(
        n in 1usize..=50,
        seed in prop::collection::vec(0.0f64..1.0, 16),
        angles in prop::collection::vec(-10.0f64..10.0, 50),
        rates in prop::collection::vec(-50.0f64..50.0, 50),
        tau in -0.3f64..0.3,
        rod in any::<bool>(),
    ) {
        let chain = random_chain(n, &seed, rod);
        let (theta, omega) = (&angles[..n], &rates[..n]);
        let mut ws = Workspace::new(n);
        let mut alpha = vec![0.0; n];
        dynamics::accel_into(&chain, &mut ws, theta, omega, tau, &mut alpha);
        let oracle = dense::accel(&chain, theta, omega, tau);
        // The mass matrix of a long random chain is ill-conditioned; compare
        // the residual of the oracle's equations, which is what both solve.
        let m = dense::mass_matrix(&chain, theta);
        let c = dense::centrifugal(&chain, theta, omega);
        let b = dense::damping_matrix(&chain);
        let mut scale = 0.0f64;
        let mut worst = 0.0f64;
        for j in 0..n {
            let mut lhs = c[j];
            let mut mag = c[j].abs();
            for k in 0..n {
                lhs += m[j * n + k] * alpha[k] + b[j * n + k] * omega[k];
                mag += (m[j * n + k] * alpha[k]).abs() + (b[j * n + k] * omega[k]).abs();
            }
            let rhs = if j == 0 { tau } else { 0.0 };
            worst = worst.max((lhs - rhs).abs());
            scale = scale.max(mag);
        }
        prop_assert!(worst <= 1e-12 * scale, "residual {worst:e} of {scale:e}");
        if n <= 10 {
            prop_assert!(max_rel(&alpha, &oracle) < 1e-9, "{:?} vs {:?}", alpha, oracle);
        }
    }

    #[test]
    fn inverse_dynamics_inverts_forward(
        n in 1usize..=30,
        seed in prop::collection::vec(0.0f64..1.0, 16),
        angles in prop::collection::vec(-4.0f64..4.0, 30),
        rates in prop::collection::vec(-30.0f64..30.0, 30),
        tau in -0.3f64..0.3,
    ) {
        let chain = random_chain(n, &seed, false);
        let (theta, omega) = (&angles[..n], &rates[..n]);
        let mut ws = Workspace::new(n);
        let mut alpha = vec![0.0; n];
        dynamics::accel_into(&chain, &mut ws, theta, omega, tau, &mut alpha);
        let mut q = vec![0.0; n];
        dynamics::inverse_dynamics_into(&chain, &mut ws, theta, omega, &alpha, &mut q);
        let scale = tau.abs().max(1e-6);
        prop_assert!((q[0] - tau).abs() < 1e-9 * scale.max(q.iter().fold(0.0, |m: f64, v| m.max(v.abs()))));
        for k in 1..n {
            prop_assert!(q[k].abs() < 1e-9 * scale.max(1.0), "joint {k}: {}", q[k]);
        }
    }

    #[test]
    fn implicit_stage_solve_matches_dense(
        n in 1usize..=20,
        seed in prop::collection::vec(0.0f64..1.0, 16),
        angles in prop::collection::vec(-4.0f64..4.0, 20),
        rates in prop::collection::vec(-30.0f64..30.0, 20),
        star in prop::collection::vec(-30.0f64..30.0, 20),
        hg in 0.0f64..1e-2,
        tau in -0.3f64..0.3,
    ) {
        // (M + hg B) a = tau e1 - B w* - C(theta, w_stage), solved densely.
        let chain = random_chain(n, &seed, false);
        let (theta, w, ws_) = (&angles[..n], &rates[..n], &star[..n]);
        let mut ws = Workspace::new(n);
        let mut a = vec![0.0; n];
        dynamics::implicit_accel_into(&chain, &mut ws, theta, w, ws_, tau, hg, &mut a);
        let r = stage_residual(&chain, (theta, w, ws_), tau, &vec![0.0; n], hg, &a);
        prop_assert!(r <= 1e-11, "relative residual {r:e}");
    }
}

#[test]
fn kinetic_energy_is_half_omega_m_omega() {
    let chain = random_chain(7, &[0.3, 0.9, 0.1, 0.5, 0.7, 0.2, 0.4, 0.8], true);
    let theta = [0.1, -0.7, 2.0, 0.3, -1.1, 0.9, 4.0];
    let omega = [3.0, -1.0, 7.0, 0.5, -4.0, 2.0, 1.0];
    let m = dense::mass_matrix(&chain, &theta);
    let quad: f64 = (0..7)
        .map(|j| {
            (0..7)
                .map(|k| 0.5 * omega[j] * m[j * 7 + k] * omega[k])
                .sum::<f64>()
        })
        .sum();
    let e = dynamics::kinematics::kinetic_energy(&chain, &theta, &omega);
    assert!((e - quad).abs() < 1e-14 * quad);
}

/// The paper's rig and the ropes of the benchmarks: the recursion equals the
/// oracle's accelerations to 1e-12 relative (well-conditioned mass matrices).
#[test]
fn recursion_equals_oracle_to_1e12_on_the_project_chains() {
    let mut worst = 0.0f64;
    for n in [1usize, 2, 3, 5, 10, 20, 50] {
        let chain = Chain::new(&ChainParams {
            links: n,
            length: vec![0.18 / n as f64],
            mass: vec![0.039 / n as f64],
            ..Default::default()
        })
        .unwrap();
        let mut ws = Workspace::new(n);
        let mut alpha = vec![0.0; n];
        for s in 0..50 {
            let theta: Vec<f64> = (0..n)
                .map(|k| ((s * 7 + k * 13) as f64 * 0.37).sin() * 2.0)
                .collect();
            let omega: Vec<f64> = (0..n)
                .map(|k| ((s * 3 + k * 5) as f64 * 0.91).cos() * 40.0)
                .collect();
            dynamics::accel_into(&chain, &mut ws, &theta, &omega, 0.05, &mut alpha);
            let oracle = dense::accel(&chain, &theta, &omega, 0.05);
            worst = worst.max(max_rel(&alpha, &oracle));
        }
    }
    eprintln!("max relative difference to the oracle: {worst:.2e}");
    assert!(worst < 1e-12, "{worst:e}");
}

/// The velocity-dependent damping `b(dq) = b0 + b1 |dq|` enters the recursion,
/// the oracle and the inverse dynamics alike.
#[test]
fn velocity_dependent_damping_matches_the_oracle() {
    let chain = random_chain(6, &[0.2, 0.8, 0.5, 0.1, 0.9, 0.3, 0.6, 0.4], false)
        .with_damping_rate(&[1e-6, 3e-6, 0.0, 2e-6, 5e-6, 1e-6])
        .unwrap();
    let theta = [0.3, -0.4, 1.2, 0.1, -2.0, 0.5];
    let omega = [30.0, -10.0, 45.0, 5.0, -60.0, 12.0];
    let mut ws = Workspace::new(6);
    let mut alpha = vec![0.0; 6];
    dynamics::accel_into(&chain, &mut ws, &theta, &omega, 0.07, &mut alpha);
    let oracle = dense::accel(&chain, &theta, &omega, 0.07);
    assert!(max_rel(&alpha, &oracle) < 1e-10, "{alpha:?} vs {oracle:?}");
    let plain = random_chain(6, &[0.2, 0.8, 0.5, 0.1, 0.9, 0.3, 0.6, 0.4], false);
    let mut a0 = vec![0.0; 6];
    dynamics::accel_into(&plain, &mut ws, &theta, &omega, 0.07, &mut a0);
    assert!(max_rel(&a0, &alpha) > 1e-4, "b1 must change the motion");
    let mut q = vec![0.0; 6];
    dynamics::inverse_dynamics_into(&chain, &mut ws, &theta, &omega, &alpha, &mut q);
    assert!(
        (q[0] - 0.07).abs() < 1e-10 && q[1..].iter().all(|v| v.abs() < 1e-10),
        "{q:?}"
    );
}
