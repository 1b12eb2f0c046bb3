//! The chain under loads, integrated: two closed-form cases (a pendulum with
//! a torsional spring, a tip mass pushed sideways) and the energy balance
//! with springs, a moving point force, the motor and the damping.
//!
//! The chain lies in the horizontal plane (MODEL.md: no gravity); where a
//! case needs gravity it is applied as a load, the force `(0, -m g)` at the
//! mass point.

use hfm_core::dynamics::kinematics::{self, dissipated_power, kinetic_energy};
use hfm_core::dynamics::{self, AppliedForces, Loads, TorsionalSprings, Workspace};
use hfm_core::{
    Chain, ChainParams, ChainSystem, Direction, Event, Method, Simulator, SolverOptions, State,
};
use std::f64::consts::PI;

const G: f64 = 9.81;

fn one_link(mass_at: f64, rod_inertia: bool, damping: f64) -> Chain {
    Chain::new(&ChainParams {
        links: 1,
        length: vec![0.06],
        mass: vec![0.013],
        damping: vec![damping],
        mass_at,
        rod_inertia,
        ..ChainParams::default()
    })
    .unwrap()
}

/// A pendulum of one link with a torsional spring `k` at the motor, swinging
/// a little about `theta = 0`: `w^2 = (k + m g c L) / (J + m (c L)^2)`.
#[test]
fn spring_pendulum_swings_with_the_small_oscillation_period() {
    let chain = one_link(0.5, true, 0.0);
    let (m, l, c) = (0.013, 0.06, 0.5);
    let k = 2e-3;
    let j = m * l * l / 12.0;
    let w = ((k + m * G * c * l) / (j + m * (c * l).powi(2))).sqrt();
    let mut spring = TorsionalSprings::new(1, &[k], &[0.0]).unwrap();
    let loads = move |t: f64, theta: &[f64], omega: &[f64], loads: &mut Loads| {
        spring.apply(t, theta, omega, loads);
        loads.add_point_force(0, c * l, [0.0, -m * G]);
    };
    let sys = ChainSystem::new(chain, 0.0).with_forces(loads);
    // An amplitude of 1e-4 rad shifts the period by ~ theta0^2 / 16 ~ 1e-9.
    let start = State::from_lists(1, &[1e-4], &[0.0]).unwrap();
    let mut sim = Simulator::with_chain(
        sys,
        &start,
        &SolverOptions::with_tolerance(Method::Dop853, 1e-12),
    )
    .unwrap();
    sim.add_event(Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Rising));
    let mut ups = Vec::new();
    while ups.len() < 6 {
        sim.step(10.0).unwrap();
        ups.extend(sim.events_in_step().iter().map(|h| h.t));
    }
    let period = (ups[5] - ups[0]) / 5.0;
    let exact = 2.0 * PI / w;
    assert!((period / exact - 1.0).abs() < 1e-8, "{period} vs {exact} s");
}

/// A point mass at the tip (`c = 1`) under gravity and a constant horizontal
/// force `F` at the tip comes to rest at `tan theta = F / (m g)`.
#[test]
fn tip_mass_pushed_sideways_settles_at_tan_theta_f_over_mg() {
    let (m, l, f) = (0.013, 0.06, 0.05);
    // Critically damped about the equilibrium: b = 2 sqrt(k_eff m L^2).
    let k_eff = (f * f + (m * G).powi(2)).sqrt() * l;
    let b = 2.0 * (k_eff * m * l * l).sqrt();
    let chain = one_link(1.0, false, b);
    let push = move |_t: f64, _theta: &[f64], _omega: &[f64], loads: &mut Loads| {
        loads.add_point_force(0, l, [f, -m * G]);
    };
    let equilibrium = (f / (m * G)).atan();
    // The recursion: no acceleration at rest there, a restoring one beside.
    let mut ws = Workspace::new(1);
    let mut loads = Loads::new(1);
    let mut alpha = [0.0];
    for (theta, sign) in [
        (equilibrium, 0.0),
        (equilibrium + 1e-3, -1.0),
        (equilibrium - 1e-3, 1.0),
    ] {
        loads.clear();
        push(0.0, &[theta], &[0.0], &mut loads);
        dynamics::accel_with_loads_into(&chain, &mut ws, &[theta], &[0.0], 0.0, &loads, &mut alpha);
        if sign == 0.0 {
            assert!(alpha[0].abs() < 1e-12 * G / l, "{}", alpha[0]);
        } else {
            assert!(alpha[0] * sign > 0.0, "{} at {theta}", alpha[0]);
        }
    }
    // The integrated motion from rest at theta = 0 settles there.
    let sys = ChainSystem::new(chain, 0.0).with_forces(push);
    let start = State::straight(1, 0.0);
    for method in [Method::Dop853, Method::Sdirk4] {
        let mut sim = Simulator::with_chain(
            sys.clone(),
            &start,
            &SolverOptions::with_tolerance(method, 1e-10),
        )
        .unwrap();
        sim.advance_to(3.0).unwrap();
        let off = sim.y()[0] - equilibrium;
        assert!(
            off.abs() < 1e-9,
            "{}: theta - theta* = {off:e}",
            method.name()
        );
    }
}

/// A force on link 2 (of 3) at 0.7 of its length that turns with time.
fn moving_force(t: f64) -> [f64; 2] {
    [0.02 * (7.0 * t).sin(), 0.015 * (5.0 * t).cos()]
}

const AT: f64 = 0.7 * 0.06;

/// `d(T + V)/dt = tau w_1 - sum b dq^2 + F . v_F` (MODEL.md's power balance
/// with the springs' potential `V` and the moving force's power), integrated
/// along the run by 5-point Gauss-Legendre on each step's dense output.
#[test]
fn energy_balance_closes_with_springs_and_a_moving_force() {
    let chain = Chain::paper_rig();
    let springs = TorsionalSprings::new(3, &[2e-3, 1e-3, 5e-4], &[0.0, 0.3, -0.2]).unwrap();
    let tau = 0.05;
    let nodes = [
        (-0.906_179_845_938_664, 0.236_926_885_056_189),
        (-0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.0, 0.568_888_888_888_889),
        (0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.906_179_845_938_664, 0.236_926_885_056_189),
    ];
    // The balance closes to 10x the tolerance, relative to the work done.
    for (method, rtol) in [
        (Method::Dop853, 1e-11),
        (Method::Sdirk4, 1e-9),
        (Method::Auto, 1e-11),
    ] {
        let closure = 10.0 * rtol;
        let mut s = springs.clone();
        let forces = move |t: f64, theta: &[f64], omega: &[f64], loads: &mut Loads| {
            s.apply(t, theta, omega, loads);
            loads.add_point_force(1, AT, moving_force(t));
        };
        let sys = ChainSystem::new(chain.clone(), tau).with_forces(forces);
        let start = State::straight(3, 0.0);
        let mut sim =
            Simulator::with_chain(sys, &start, &SolverOptions::with_tolerance(method, rtol))
                .unwrap();
        let energy = |y: &[f64]| {
            kinetic_energy(&chain, &y[..3], &y[3..]) + springs.potential_energy(&y[..3])
        };
        let power = |t: f64, y: &[f64]| {
            let (theta, omega) = y.split_at(3);
            let [fx, fy] = moving_force(t);
            let v = kinematics::link_point_velocity(&chain, theta, omega, 1, AT);
            tau * omega[0] - dissipated_power(&chain, omega) + fx * v[0] + fy * v[1]
        };
        let e0 = energy(sim.y());
        let (mut work, mut scale) = (0.0, 0.0);
        while sim.t() < 0.4 {
            sim.step(0.4).unwrap();
            let (t0, t1) = (sim.t_prev(), sim.t());
            for (x, w) in nodes {
                let t = 0.5 * (t0 + t1) + 0.5 * (t1 - t0) * x;
                let p = power(t, sim.dense_state(t));
                work += 0.5 * (t1 - t0) * w * p;
                scale += 0.5 * (t1 - t0) * w * p.abs();
            }
        }
        let change = energy(sim.y()) - e0;
        let gap = (change - work).abs();
        assert!(
            gap < closure * scale,
            "{}: dE = {change:e} J, work = {work:e} J, gap {:.1e} of {scale:e}",
            method.name(),
            gap / scale
        );
    }
}

/// Where a load acts: the point at `L_k` of link `k` is joint `k + 1`, and
/// the point's velocity is the time derivative of its position (central
/// differences along `theta(t) = theta + omega t`).
#[test]
fn link_points_sit_on_the_links_and_move_with_them() {
    let chain = Chain::paper_rig();
    let theta = [0.3, -1.2, 2.5];
    let omega = [4.0, -7.0, 11.0];
    let mut joints = [[0.0; 2]; 4];
    kinematics::joint_positions_into(&chain, &theta, &mut joints);
    let h = 1e-6;
    for link in 0..3 {
        let end = kinematics::link_point(&chain, &theta, link, 0.06);
        assert!((end[0] - joints[link + 1][0]).abs() < 1e-16);
        assert!((end[1] - joints[link + 1][1]).abs() < 1e-16);
        let at = 0.37 * 0.06;
        let moved = |dt: f64| {
            let th: Vec<f64> = theta.iter().zip(&omega).map(|(a, w)| a + w * dt).collect();
            kinematics::link_point(&chain, &th, link, at)
        };
        let (ahead, behind) = (moved(h), moved(-h));
        let v = kinematics::link_point_velocity(&chain, &theta, &omega, link, at);
        for i in 0..2 {
            let fd = (ahead[i] - behind[i]) / (2.0 * h);
            assert!(
                (v[i] - fd).abs() < 1e-7 * v[i].abs().max(1.0),
                "{v:?} vs {fd}"
            );
        }
    }
}
