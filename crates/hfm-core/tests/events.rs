//! Events located on the dense output: crossing times of a known motion,
//! direction filtering, terminal stops, several crossings in one step, and
//! the first cycle as an event.

#[path = "common/oscillator.rs"]
mod oscillator;

use hfm_core::{Chain, Direction, Event, EventHit, Method, Simulator, SolverOptions, State};
use oscillator::Oscillator;
use std::f64::consts::{FRAC_PI_2, PI};

/// `x = exp(-c t / 2) cos(w_d t)`: from `[1, -c/2]`, zeros at
/// `t_k = (pi/2 + k pi) / w_d`, falling for even `k`, rising for odd.
const SYS: Oscillator = Oscillator { w0: 5.0, c: 0.4 };
const Y0: [f64; 2] = [1.0, -0.2];

fn zero(k: usize) -> f64 {
    (FRAC_PI_2 + k as f64 * PI) / SYS.damped_frequency()
}

fn tight() -> SolverOptions {
    SolverOptions::with_tolerance(Method::Dop853, 1e-12)
}

/// Every crossing up to `t_end`, stepping one step at a time.
fn crossings(sim: &mut Simulator<Oscillator>, t_end: f64) -> Vec<EventHit> {
    let mut hits = Vec::new();
    while sim.t() < t_end {
        sim.step(t_end).unwrap();
        hits.extend_from_slice(sim.events_in_step());
    }
    hits
}

#[test]
fn crossings_of_a_known_motion_are_located_to_1e_10_s() {
    let mut sim = Simulator::with_system(SYS, &Y0, &tight()).unwrap();
    sim.add_event(Event::new(|_t, y: &[f64]| y[0]));
    let hits = crossings(&mut sim, 3.0);
    let expected: Vec<f64> = (0..).map(zero).take_while(|&t| t < 3.0).collect();
    assert_eq!(hits.len(), expected.len(), "{hits:?}");
    for (k, (hit, t)) in hits.iter().zip(&expected).enumerate() {
        assert!((hit.t - t).abs() < 1e-10, "zero {k}: {} vs {t}", hit.t);
        assert_eq!(hit.rising, k % 2 == 1, "zero {k}");
        assert!(!hit.terminal);
    }
}

#[test]
fn only_crossings_in_the_asked_direction_count() {
    for (direction, parity) in [(Direction::Rising, 1), (Direction::Falling, 0)] {
        let mut sim = Simulator::with_system(SYS, &Y0, &tight()).unwrap();
        sim.add_event(Event::new(|_t, y: &[f64]| y[0]).direction(direction));
        let hits = crossings(&mut sim, 3.0);
        let expected: Vec<f64> = (0..)
            .map(zero)
            .take_while(|&t| t < 3.0)
            .enumerate()
            .filter(|(k, _)| k % 2 == parity)
            .map(|(_, t)| t)
            .collect();
        assert_eq!(hits.len(), expected.len(), "{direction:?}: {hits:?}");
        for (hit, t) in hits.iter().zip(&expected) {
            assert!((hit.t - t).abs() < 1e-10, "{direction:?}: {} vs {t}", hit.t);
            assert_eq!(hit.rising, direction == Direction::Rising);
        }
    }
}

#[test]
fn a_terminal_event_stops_the_run_at_the_crossing() {
    let mut sim = Simulator::with_system(SYS, &Y0, &tight()).unwrap();
    let id = sim.add_event(
        Event::new(|_t, y: &[f64]| y[0])
            .direction(Direction::Falling)
            .terminal(true),
    );
    let hit = sim.advance_until(3.0).unwrap().expect("x falls through 0");
    assert_eq!((hit.event, hit.terminal), (id, true));
    assert!((hit.t - zero(0)).abs() < 1e-10, "{} vs {}", hit.t, zero(0));
    // The simulator stands at the event, in the state of the exact motion.
    assert_eq!(sim.t(), hit.t);
    let exact = SYS.exact(Y0, hit.t);
    assert!(sim.y()[0].abs() < 1e-10 && (sim.y()[1] - exact[1]).abs() < 1e-9);
    // The dense output still covers the step up to the cut.
    let t_mid = 0.5 * (sim.t_prev() + sim.t());
    let mid = SYS.exact(Y0, t_mid);
    assert!((sim.dense_state(t_mid)[0] - mid[0]).abs() < 1e-10);
    // Going on, the same crossing is not found again: the next ones are the
    // falling zeros t_2, t_4 (< 3 s).
    for k in [2, 4] {
        let next = sim.advance_until(3.0).unwrap().expect("a falling zero");
        assert!(
            (next.t - zero(k)).abs() < 1e-10,
            "{} vs {}",
            next.t,
            zero(k)
        );
    }
    assert!(zero(6) > 3.0);
    assert_eq!(sim.advance_until(3.0).unwrap(), None);
    assert_eq!(sim.t(), 3.0);
}

#[test]
fn crossings_in_one_step_come_in_time_order_and_a_terminal_one_cuts_the_rest() {
    // RK4 steps of 0.1 s: the step [0.3, 0.4] holds x = 0 (t_0 = 0.3145 s)
    // and the two time events, which are added in reverse order.
    let opts = SolverOptions {
        method: Method::Rk4,
        step: 0.1,
        ..Default::default()
    };
    for terminal_at_033 in [false, true] {
        let mut sim = Simulator::with_system(SYS, &Y0, &opts).unwrap();
        let late = sim.add_event(Event::new(|t, _y: &[f64]| t - 0.36));
        let early = sim.add_event(Event::new(|t, _y: &[f64]| t - 0.33).terminal(terminal_at_033));
        let x = sim.add_event(Event::new(|_t, y: &[f64]| y[0]));
        sim.advance_to(0.3).unwrap();
        sim.step(1.0).unwrap();
        let hits = sim.events_in_step();
        let order: Vec<usize> = hits.iter().map(|h| h.event).collect();
        if terminal_at_033 {
            assert_eq!(order, [x, early]);
            assert!((sim.t() - 0.33).abs() < 1e-14);
            // The next step starts at the cut and finds the later event.
            sim.step(1.0).unwrap();
            let hits = sim.events_in_step();
            assert_eq!(hits.len(), 1);
            assert_eq!(hits[0].event, late);
            assert!((hits[0].t - 0.36).abs() < 1e-14);
        } else {
            assert_eq!(order, [x, early, late]);
            assert!((hits[1].t - 0.33).abs() < 1e-14 && (hits[2].t - 0.36).abs() < 1e-14);
            // RK4 at w h = 0.5 errs ~ t w^5 h^4 / 120 ~ 1e-3 in x, 2e-4 s in time.
            let off = (hits[0].t - zero(0)).abs();
            assert!(off < 1e-3, "x = 0 at {} vs {}", hits[0].t, zero(0));
            assert!((sim.t() - 0.4).abs() < 1e-14);
        }
    }
}

#[test]
fn first_cycle_as_an_event_is_first_cycle_in_step() {
    let rig = Chain::paper_rig();
    for method in [Method::Auto, Method::Sdirk4, Method::Rk4] {
        let opts = SolverOptions {
            method,
            ..Default::default()
        };
        for tau in [0.02, 0.05, -0.1, 0.3] {
            let start = State::straight(3, 0.4);
            let mut plain = Simulator::new(rig.clone(), &start, tau, &opts).unwrap();
            let t_plain = loop {
                plain.step(10.0).unwrap();
                if let Some(t) = plain.first_cycle_in_step(tau.signum()) {
                    break t;
                }
            };
            let mut sim = Simulator::new(rig.clone(), &start, tau, &opts).unwrap();
            sim.add_event(Event::first_cycle(tau.signum()));
            let hit = sim.advance_until(10.0).unwrap().expect("a first cycle");
            assert_eq!(hit.t, t_plain, "{} at {tau} N m", method.name());
            assert!(hit.rising && hit.terminal);
            // Cut there, the simulator's own polar angle has swept 2 pi.
            assert_eq!(sim.t(), t_plain);
            let swept = tau.signum() * sim.phi();
            assert!((swept - 2.0 * PI).abs() < 1e-9, "{swept}");
        }
    }
}

/// Regression (this branch): when `auto` switched to the implicit method in
/// the very step that a terminal event cut, the new integrator's restart
/// cleared the cut and `advance_until` ran past the event.
#[test]
fn a_terminal_event_in_the_step_where_auto_switches_still_stops_the_run() {
    let stiff = Oscillator { w0: 100.0, c: 1e5 };
    let opts = SolverOptions::with_tolerance(Method::Auto, 1e-8);
    let y0 = [1.0, 0.0];
    // Where the switch happens, stepping without events.
    let mut probe = Simulator::with_system(stiff, &y0, &opts).unwrap();
    let (t0, t1) = loop {
        probe.step(1.0).unwrap();
        if !probe.switches().is_empty() {
            break (probe.t_prev(), probe.t());
        }
    };
    // The same steps with a terminal event inside that one.
    let t_event = t0 + 0.5 * (t1 - t0);
    let mut sim = Simulator::with_system(stiff, &y0, &opts).unwrap();
    sim.add_event(Event::new(move |t, _y: &[f64]| t - t_event).terminal(true));
    let hit = sim.advance_until(1.0).unwrap().expect("the event");
    assert!((hit.t - t_event).abs() < 1e-15, "{} vs {t_event}", hit.t);
    assert_eq!(sim.t(), hit.t);
    assert_eq!(sim.switches().len(), 1, "auto switched in that step");
    let exact = stiff.exact(y0, hit.t);
    assert!((sim.y()[0] - exact[0]).abs() < 1e-8);
}
