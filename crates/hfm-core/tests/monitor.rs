//! The plausibility monitor (`control::monitor`) on simulated loops: it must
//! not stop a plant within the stated parameter error (50 seeded runs of the
//! paper's uncertainty, closed and open loop, both actuations), and it must
//! stop one that differs by far more, a stuck motor, and a wrong body.

use hfm_core::control::monitor::{MonitorSpec, PlausibilityMonitor, Verdict};
use hfm_core::control::noise::{rng_for, Uncertainty};
use hfm_core::control::spec::desired_path;
use hfm_core::control::{run_loop, Actuation, Controller, LoopOptions, OpenLoop, RadialPid, Tick};
use hfm_core::{Chain, SolverOptions, State};

/// Feeds the ticks of a loop to a monitor of the nominal model; the first
/// verdict that trips, and the largest ratio deviation / bound.
fn monitor_ticks(
    nominal: &Chain,
    start: &State,
    tau0: f64,
    ticks: &[Tick],
    spec: &MonitorSpec,
    lo: &LoopOptions,
) -> (Option<Verdict>, f64) {
    let mut m =
        PlausibilityMonitor::new(nominal, start, tau0, spec, &SolverOptions::default()).unwrap();
    for tick in ticks {
        let v = m.observe(tick.t, tick.measured.tcp).unwrap();
        if v.tripped {
            return (Some(v), m.peak_ratio());
        }
        m.command(
            tick.t,
            tick.command,
            lo.actuation,
            tau0,
            lo.tau_max,
            lo.rate,
        )
        .unwrap();
    }
    (None, m.peak_ratio())
}

fn loop_options(actuation: Actuation) -> LoopOptions {
    LoopOptions {
        actuation,
        ..LoopOptions::default()
    }
}

/// The spec a user states for the paper's uncertainty: 5 % parameter error,
/// 2 % relative measurement noise.
fn paper_spec(u: &Uncertainty) -> MonitorSpec {
    MonitorSpec {
        param_error: u.param_error,
        measurement_noise: u.measurement_noise,
        measurement_noise_abs: u.measurement_noise_abs,
        ..MonitorSpec::default()
    }
}

/// No parameter error, 0.5 mm mocap noise; its monitor; the paper's loop.
fn mocap_noise_only() -> (Uncertainty, MonitorSpec, LoopOptions) {
    let u = Uncertainty {
        measurement_noise_abs: 5e-4,
        ..Uncertainty::default()
    };
    (u, paper_spec(&u), loop_options(Actuation::Continuous))
}

/// One loop on `plant` (closed with the radial PID, or open), its ticks.
fn run(
    nominal: &Chain,
    plant: &Chain,
    tau0: f64,
    closed: bool,
    u: &Uncertainty,
    seed: u64,
    lo: &LoopOptions,
) -> Vec<Tick> {
    let start = State::straight(nominal.links(), 0.0);
    let mut ctl: Box<dyn Controller> = if closed {
        let desired = desired_path(nominal, &start, tau0, lo).unwrap();
        Box::new(RadialPid::new(
            tau0,
            &desired,
            Default::default(),
            lo.tau_max,
        ))
    } else {
        Box::new(OpenLoop { tau0 })
    };
    let mut rng = rng_for(seed, 1);
    let rec = run_loop(plant, &start, ctl.as_mut(), tau0, u, &mut rng, None, lo).unwrap();
    assert!(rec.completed, "seed {seed}: the first cycle completes");
    rec.ticks
}

#[test]
fn no_false_stop_within_the_stated_error_over_50_seeded_runs() {
    let nominal = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let u = Uncertainty::paper();
    let spec = paper_spec(&u);
    let torques = [0.02, 0.05, 0.1, 0.2, -0.08];
    let mut peaks = Vec::new();
    for seed in 0..50u64 {
        let tau0 = torques[seed as usize % torques.len()];
        let closed = seed % 2 == 0;
        let actuation = if seed % 4 == 1 {
            Actuation::Impulse { width: 1e-3 }
        } else {
            Actuation::Continuous
        };
        let lo = loop_options(actuation);
        let plant = u.perturb(&nominal, &mut rng_for(seed, 0)).unwrap();
        let ticks = run(&nominal, &plant, tau0, closed, &u, seed, &lo);
        let (trip, peak) = monitor_ticks(&nominal, &start, tau0, &ticks, &spec, &lo);
        assert!(
            trip.is_none(),
            "seed {seed} ({tau0} N m, closed {closed}, {actuation:?}): a false stop {trip:?}"
        );
        peaks.push(peak);
    }
    peaks.sort_by(f64::total_cmp);
    eprintln!(
        "monitor peak deviation/bound over 50 runs within 5 %: median {:.3}, max {:.3}",
        peaks[25], peaks[49]
    );
}

#[test]
fn a_plant_far_outside_the_stated_error_is_stopped() {
    let nominal = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let (u, spec, lo) = mocap_noise_only();
    // Every mass 60 % heavier and the damping doubled: 12-20 times the
    // stated 5 % error.
    let masses: Vec<f64> = nominal.masses().iter().map(|m| 1.6 * m).collect();
    let damping: Vec<f64> = nominal.damping().iter().map(|b| 2.0 * b).collect();
    let heavy = nominal
        .with_masses(&masses)
        .unwrap()
        .with_damping(&damping)
        .unwrap();
    for (tau0, closed) in [(0.05, true), (0.1, false), (0.2, true)] {
        let ticks = run(&nominal, &heavy, tau0, closed, &u, 7, &lo);
        let (trip, _) = monitor_ticks(&nominal, &start, tau0, &ticks, &spec, &lo);
        let trip = trip.unwrap_or_else(|| panic!("{tau0} N m: the heavy plant is not stopped"));
        eprintln!(
            "heavy plant, {tau0} N m, closed {closed}: stopped at t = {:.3} s ({:.1} mm > {:.1} mm)",
            trip.t,
            trip.deviation * 1e3,
            trip.bound * 1e3
        );
    }
}

#[test]
fn a_stuck_motor_and_a_wrong_body_are_stopped_within_a_tenth_of_a_second() {
    let nominal = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let (u, spec, lo) = mocap_noise_only();
    let tau0 = 0.1;
    // Stuck motor: the loop commands 0.1 N m, the chain hangs still.
    let mut ticks = run(&nominal, &nominal, tau0, false, &u, 3, &lo);
    let rest = ticks[0].measured.tcp;
    for t in &mut ticks {
        t.measured.tcp = rest;
    }
    let (trip, _) = monitor_ticks(&nominal, &start, tau0, &ticks, &spec, &lo);
    let trip = trip.expect("a stuck motor is stopped");
    assert!(trip.t < 0.1, "stuck motor stopped only at {} s", trip.t);
    eprintln!("stuck motor: stopped at t = {:.3} s", trip.t);
    // Wrong body: the frames of another chain, already swinging (a run of
    // 0.02 N m from 0.2 s on).
    let other = run(&nominal, &nominal, 0.02, false, &u, 4, &lo);
    let mut ticks = run(&nominal, &nominal, tau0, false, &u, 3, &lo);
    assert!(other.len() > ticks.len() + 50);
    for (t, o) in ticks.iter_mut().zip(other.iter().skip(50)) {
        t.measured.tcp = o.measured.tcp;
    }
    let (trip, _) = monitor_ticks(&nominal, &start, tau0, &ticks, &spec, &lo);
    let trip = trip.expect("a wrong body is stopped");
    assert!(trip.t < 0.1, "wrong body stopped only at {} s", trip.t);
    eprintln!("wrong body: stopped at t = {:.3} s", trip.t);
    // A marker that slips 3 cm half-way through the first cycle.
    let mut ticks = run(&nominal, &nominal, tau0, true, &u, 5, &lo);
    let half = ticks[ticks.len() / 2].t;
    for t in ticks.iter_mut().filter(|t| t.t >= half) {
        t.measured.tcp[0] += 0.03;
    }
    let (trip, _) = monitor_ticks(&nominal, &start, tau0, &ticks, &spec, &lo);
    let trip = trip.expect("a slipped marker is stopped");
    assert!(
        trip.t >= half && trip.t < half + 0.05,
        "slipped marker (at {half} s) stopped at {} s",
        trip.t
    );
    eprintln!(
        "slipped marker (3 cm at {half:.3} s of a {:.3} s cycle): stopped at t = {:.3} s",
        ticks.last().unwrap().t,
        trip.t
    );
}

#[test]
fn bad_monitor_options_are_named() {
    let nominal = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    for (spec, field) in [
        (
            MonitorSpec {
                param_error: 1.0,
                ..MonitorSpec::default()
            },
            "param_error",
        ),
        (
            MonitorSpec {
                floor: 0.0,
                ..MonitorSpec::default()
            },
            "floor",
        ),
        (
            MonitorSpec {
                trip_ticks: 0,
                ..MonitorSpec::default()
            },
            "trip_ticks",
        ),
        (
            MonitorSpec {
                timing: f64::NAN,
                ..MonitorSpec::default()
            },
            "timing",
        ),
    ] {
        let e = PlausibilityMonitor::new(&nominal, &start, 0.1, &spec, &SolverOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
    // One model per mass and damping and the gain: 3 + 3 + 1 + the nominal.
    let m = PlausibilityMonitor::new(
        &nominal,
        &start,
        0.1,
        &MonitorSpec::default(),
        &SolverOptions::default(),
    )
    .unwrap();
    assert_eq!(m.models(), 8);
}
