//! Two-segment torque plans (`analysis::plan`): they reach points of the
//! unreachable core that no constant torque reaches, every plan found passes
//! the target when re-simulated independently (DOP853, rtol 1e-12), a target
//! on a known two-segment path is reached again, a one-segment plan is the
//! reach solver's torque, and bad plans are refused naming the field.

use hfm_core::analysis::plan::{
    miss_distance, plan_two, PlanOptions, PlanResult, Segment, TorquePlan, CONTROL_RATE,
};
use hfm_core::analysis::{reach, ReachOptions, ReachResult};
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::{Chain, SolverOptions, State};

/// A coarse search, enough for the tests (the default is finer).
fn coarse() -> PlanOptions {
    PlanOptions {
        first_grid: 4,
        switch_step: 0.04,
        max_switch: 0.12,
        ..PlanOptions::default()
    }
}

fn plans(target: [f64; 2]) -> Vec<hfm_core::analysis::plan::PlanSolution> {
    plans_with(target, &coarse())
}

/// Every plan of the coarse search, no deepening horizon.
fn all_plans(target: [f64; 2]) -> Vec<hfm_core::analysis::plan::PlanSolution> {
    let opts = PlanOptions {
        deepen: false,
        ..coarse()
    };
    plans_with(target, &opts)
}

fn plans_with(target: [f64; 2], opts: &PlanOptions) -> Vec<hfm_core::analysis::plan::PlanSolution> {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let found = hfm_core::analysis::plan::find_plans(&chain, &start, target, opts).unwrap();
    match found {
        PlanResult::Planned(p) => p,
        PlanResult::Unreachable { reason, .. } => panic!("{target:?}: {reason}"),
    }
}

/// (0, 0.03) m lies in the core no constant torque reaches (the reach
/// solver says so); two segments reach it, and the earliest plans pass it
/// within 1e-8 m when re-simulated at rtol 1e-12, with the switching time on
/// the 250 Hz grid and the torques within +-0.3 N m.
#[test]
fn two_segments_reach_the_unreachable_core() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let target = [0.0, 0.03];
    let one = reach(
        &chain,
        std::slice::from_ref(&start),
        target,
        &ReachOptions::default(),
    )
    .unwrap();
    assert!(matches!(one, ReachResult::Unreachable { .. }), "{one:?}");
    let found = plans(target);
    assert!(found
        .windows(2)
        .all(|w| w[0].passage_time <= w[1].passage_time));
    for p in found.iter().take(3) {
        p.plan.validate((-0.3, 0.3)).unwrap();
        let ts = p.plan.segments[0].end;
        assert!(
            ((ts * CONTROL_RATE).round() - ts * CONTROL_RATE).abs() < 1e-9,
            "{ts}"
        );
        let miss = miss_distance(&chain, &start, &p.plan, target).unwrap();
        eprintln!(
            "{:?} at {:.4} s: miss {miss:.2e} m",
            p.plan.segments, p.passage_time
        );
        assert!(miss < 1e-8, "{:?}: misses by {miss:e} m", p.plan);
    }
}

/// The TCP of a known plan (0.1 N m for 0.08 s, then -0.2 N m) 0.04 s after
/// the switch is a target the search reaches again.
#[test]
fn a_point_of_a_known_two_segment_path_is_reached_again() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let known = TorquePlan {
        segments: vec![
            Segment {
                start: 0.0,
                end: 0.08,
                torque: 0.1,
            },
            Segment {
                start: 0.08,
                end: 0.12,
                torque: -0.2,
            },
        ],
    };
    let sim =
        hfm_core::analysis::plan::play(&chain, &start, &known, &SolverOptions::default(), 0.12)
            .unwrap();
    let target = tcp(&chain, &sim.y()[..3]);
    let found = plans(target);
    let miss = miss_distance(&chain, &start, &found[0].plan, target).unwrap();
    assert!(miss < 1e-8, "{:?}: {miss:e} m", found[0].plan);
}

/// A one-segment plan of the reach solver's torque passes the target.
#[test]
fn a_one_segment_plan_is_the_reach_torque() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let target = [0.1, 0.0];
    let ReachResult::Reached(s) = reach(
        &chain,
        std::slice::from_ref(&start),
        target,
        &ReachOptions::default(),
    )
    .unwrap() else {
        panic!("reachable by a constant torque")
    };
    let plan = TorquePlan::constant(s[0].torque, s[0].time);
    let miss = miss_distance(&chain, &start, &plan, target).unwrap();
    assert!(miss < 1e-7, "{miss:e} m");
    // The planner with one segment finds the same torques and times.
    let opts = PlanOptions {
        segments: 1,
        ..PlanOptions::default()
    };
    let PlanResult::Planned(p) =
        hfm_core::analysis::plan::find_plans(&chain, &start, target, &opts).unwrap()
    else {
        panic!("one segment reaches it")
    };
    assert_eq!(p.len(), s.len());
    let mut want: Vec<(f64, f64)> = s.iter().map(|x| (x.time, x.torque)).collect();
    want.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (got, (time, torque)) in p.iter().zip(want) {
        assert_eq!(got.plan.segments.len(), 1);
        assert_eq!(
            (got.passage_time, got.plan.segments[0].torque),
            (time, torque)
        );
    }
}

/// Three segments: every plan found switches twice on the control grid
/// and passes the target re-simulated at rtol 1e-12 (a coarse grid).
#[test]
fn three_segment_plans_pass_the_target() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let target = [0.0, 0.03];
    let opts = PlanOptions {
        segments: 3,
        first_grid: 2,
        switch_step: 0.04,
        max_switch: 0.08,
        ..PlanOptions::default()
    };
    let PlanResult::Planned(p) =
        hfm_core::analysis::plan::find_plans(&chain, &start, target, &opts).unwrap()
    else {
        panic!("three segments reach it")
    };
    for s in p.iter().take(3) {
        let g = &s.plan.segments;
        assert_eq!(g.len(), 3);
        assert!(g[0].end == g[1].start && g[1].end == g[2].start && g[0].end < g[1].end);
        s.plan.validate((-0.3, 0.3)).unwrap();
        let miss = miss_distance(&chain, &start, &s.plan, target).unwrap();
        assert!(miss < 1e-8, "{:?}: {miss:e}", s.plan);
    }
}

/// Bad plans are refused naming the field.
#[test]
fn bad_plans_are_refused() {
    let seg = |start, end, torque| Segment { start, end, torque };
    for (segments, field) in [
        (vec![], "segments"),
        (vec![seg(0.1, 0.2, 0.1)], "segments.start"),
        (
            vec![seg(0.0, 0.1, 0.1), seg(0.2, 0.3, 0.1)],
            "segments.start",
        ),
        (vec![seg(0.0, 0.0, 0.1)], "segments.end"),
        (vec![seg(0.0, 0.1, 0.5)], "segments.torque"),
        (vec![seg(0.0, 0.1, f64::NAN)], "segments.torque"),
    ] {
        let e = TorquePlan { segments }.validate((-0.3, 0.3)).unwrap_err();
        assert!(e.to_string().contains(field), "{e}");
    }
    let e = plan_two(
        &Chain::paper_rig(),
        &State::straight(3, 0.0),
        [0.0, 0.03],
        &PlanOptions {
            switch_step: 0.005,
            ..PlanOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("switch_step"), "{e}");
    let e = plan_two(
        &Chain::paper_rig(),
        &State::straight(3, 0.0),
        [0.0, 0.03],
        &PlanOptions {
            first_grid: 1,
            ..PlanOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("first_grid"), "{e}");
}

/// A scenario with a plan (`hfm simulate --plan`) switches the torque at the
/// plan's times: its samples follow `play` to 1e-9 m at rtol 1e-11 (the run
/// ends its steps at the switch, `play` lands there by `advance_to`), the
/// sampled torque switches after 0.08 s, and a plan with a first-cycle stop
/// is refused.
#[test]
fn a_scenario_plays_its_plan() {
    use hfm_core::{run, Scenario, Stop};
    let plan = TorquePlan {
        segments: vec![
            Segment {
                start: 0.0,
                end: 0.08,
                torque: 0.1,
            },
            Segment {
                start: 0.08,
                end: 0.2,
                torque: -0.2,
            },
        ],
    };
    let solver = SolverOptions::with_tolerance(hfm_core::Method::Dop853, 1e-11);
    let scenario = Scenario {
        plan: Some(plan.clone()),
        stop: Stop::Duration { duration: 0.2 },
        sample_interval: 0.01,
        solver,
        ..Scenario::default()
    };
    let mut samples = Vec::new();
    run(&scenario, |c, s| samples.push((s.t, s.tcp(c), s.torque))).unwrap();
    let chain = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    for &(t, p, tau) in &samples {
        if t > 0.0 {
            let sim = hfm_core::analysis::plan::play(&chain, &start, &plan, &solver, t).unwrap();
            let q = tcp(&chain, &sim.y()[..3]);
            assert!(
                (p[0] - q[0]).hypot(p[1] - q[1]) < 1e-9,
                "t = {t}: {p:?} vs {q:?}"
            );
        }
        let expected = if t <= 0.08 + 1e-12 { 0.1 } else { -0.2 };
        assert_eq!(tau, expected, "torque at {t}");
    }
    let bad = Scenario {
        plan: Some(plan),
        stop: Stop::FirstCycle { max_duration: 1.0 },
        ..Scenario::default()
    };
    assert!(run(&bad, |_, _| {})
        .unwrap_err()
        .to_string()
        .contains("plan"));
}

/// The objectives order the same plans: the first by `peak` has the
/// smallest peak torque, the first by `speed` the lowest TCP speed at the
/// target; each plan's speed is that of the plan played independently
/// (DOP853 at rtol 1e-12) to its passage.
#[test]
fn the_objectives_choose_the_least_peak_and_the_slowest_passage() {
    use hfm_core::analysis::plan::{play, Objective};
    use hfm_core::dynamics::kinematics::tcp_velocity;
    use hfm_core::Method;
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let target = [0.0, 0.03];
    let by = |objective| {
        let opts = PlanOptions {
            objective,
            deepen: false,
            ..coarse()
        };
        match plan_two(&chain, &start, target, &opts).unwrap() {
            PlanResult::Planned(p) => p,
            PlanResult::Unreachable { reason, .. } => panic!("{reason}"),
        }
    };
    let (time, peak, speed) = (
        by(Objective::Time),
        by(Objective::Peak),
        by(Objective::Speed),
    );
    assert_eq!(time.len(), peak.len());
    assert!(peak.iter().all(|p| p.peak_torque >= peak[0].peak_torque));
    assert!(speed.iter().all(|p| p.speed >= speed[0].speed));
    assert!(peak[0].peak_torque < 0.5 * time[0].peak_torque);
    assert!(speed[0].speed < 0.5 * time[0].speed);
    let tight = SolverOptions::with_tolerance(Method::Dop853, 1e-12);
    for p in [&time[0], &speed[0]] {
        let s = play(&chain, &start, &p.plan, &tight, p.passage_time).unwrap();
        let at = State::from_vector(s.y());
        let [vx, vy] = tcp_velocity(&chain, &at.theta, &at.omega);
        let v = vx.hypot(vy);
        assert!(
            (v - p.speed).abs() < 1e-5 * v.max(1.0),
            "{v} vs {}",
            p.speed
        );
        let peak = p
            .plan
            .segments
            .iter()
            .map(|s| s.torque.abs())
            .fold(0.0, f64::max);
        assert_eq!(peak, p.peak_torque);
    }
}

/// The sampled path of a plan follows `play` (the same integrator state at
/// each sample time, within the dense output's accuracy) and reaches the
/// target at the passage time.
#[test]
fn a_plans_path_follows_its_play_and_passes_the_target() {
    use hfm_core::analysis::plan::{plan_path, play};
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let p = &plans([0.0, 0.03])[0];
    let solver = SolverOptions::default();
    let until = p.plan.segments.last().unwrap().end;
    let path = plan_path(&chain, &start, &p.plan, &solver, until, 1e-4).unwrap();
    assert!((path.t.last().unwrap() - until).abs() < 1e-12);
    for &i in &[path.len() / 3, 2 * path.len() / 3] {
        let s = play(&chain, &start, &p.plan, &solver, path.t[i]).unwrap();
        let q = tcp(&chain, &State::from_vector(s.y()).theta);
        let d = (q[0] - path.x[i]).hypot(q[1] - path.y[i]);
        assert!(d < 1e-6, "sample {i}: {d}");
    }
    let near = (0..path.len())
        .map(|i| (path.x[i] - 0.0).hypot(path.y[i] - 0.03))
        .fold(f64::INFINITY, f64::min);
    assert!(near < 2e-4, "{near}");
}

/// A bound on the TCP's speed at the passage keeps the plans at most that
/// fast (the same plans as unbounded, filtered); below the slowest there is
/// none, and the reason gives the slowest speed; a bad bound names the field.
#[test]
fn a_speed_bound_keeps_the_slower_plans() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let target = [0.0, 0.03];
    let all = all_plans(target);
    let mut speeds: Vec<f64> = all.iter().map(|p| p.speed).collect();
    speeds.sort_by(f64::total_cmp);
    let bound = speeds[speeds.len() / 2];
    let opts = PlanOptions {
        max_speed: Some(bound),
        deepen: false,
        ..coarse()
    };
    let PlanResult::Planned(kept) = plan_two(&chain, &start, target, &opts).unwrap() else {
        panic!("no plan under {bound} m/s");
    };
    assert!(kept.iter().all(|p| p.speed <= bound));
    assert_eq!(kept.len(), all.iter().filter(|p| p.speed <= bound).count());
    let opts = PlanOptions {
        max_speed: Some(0.5 * speeds[0]),
        deepen: false,
        ..coarse()
    };
    match plan_two(&chain, &start, target, &opts).unwrap() {
        PlanResult::Unreachable { reason, .. } => {
            assert!(reason.contains("speed bound"), "{reason}");
            assert!(reason.contains(&format!("{:.4}", speeds[0])), "{reason}");
        }
        PlanResult::Planned(p) => panic!("{} plans under {} m/s", p.len(), 0.5 * speeds[0]),
    }
    let opts = PlanOptions {
        max_speed: Some(-1.0),
        ..coarse()
    };
    let e = plan_two(&chain, &start, target, &opts).unwrap_err();
    assert!(e.to_string().contains("max_speed"), "{e}");
}

/// The deepening search (the time objective's default) finds the earliest
/// plan of the whole search: for targets across the disk, in and out of the
/// core, its first plan is the exhaustive search's first (the same first
/// segment, the second torque to 1e-6 and the passage to 1e-8 s), every plan it lists is one the
/// exhaustive search lists too, and each passes within the horizon it
/// reports. An explicit horizon keeps the plans passing before it; a bad one
/// names the field.
#[test]
fn the_deepening_search_finds_the_earliest_plan() {
    use hfm_core::analysis::plan::run_plan;
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    // The same plan: the same first segment, the second torque within the
    // root solve's tolerance (the brackets differ where the paths are cut).
    let same = |p: &hfm_core::analysis::plan::PlanSolution,
                q: &hfm_core::analysis::plan::PlanSolution| {
        let (a, b) = (&p.plan.segments, &q.plan.segments);
        a[0] == b[0]
            && (a[1].torque - b[1].torque).abs() < 1e-6 * b[1].torque.abs()
            && (p.passage_time - q.passage_time).abs() < 1e-8
    };
    for target in [[0.0, 0.03], [0.02, -0.01], [-0.05, 0.1], [0.0, -0.17]] {
        let run = run_plan(&chain, &start, target, &coarse()).unwrap();
        let h = run.horizon.expect("the time objective deepens");
        let all = all_plans(target);
        assert!(
            same(&run.plans[0], &all[0]),
            "{target:?}: {:?} at {} s, the whole search's first {:?} at {} s",
            run.plans[0].plan,
            run.plans[0].passage_time,
            all[0].plan,
            all[0].passage_time
        );
        assert!(run.plans.len() <= all.len());
        for p in &run.plans {
            assert!(p.passage_time <= h, "{} after {h}", p.passage_time);
            assert!(all.iter().any(|q| same(p, q)), "{:?}", p.plan);
        }
        eprintln!(
            "{target:?}: {} of {} plans within {h} s, first at {} s",
            run.plans.len(),
            all.len(),
            run.plans[0].passage_time
        );
    }
    let target = [0.0, 0.03];
    let all = all_plans(target);
    let opts = PlanOptions {
        horizon: Some(0.3),
        ..coarse()
    };
    let within = plans_with(target, &opts);
    assert!(within.iter().all(|p| p.passage_time <= 0.3));
    let expected = all.iter().filter(|p| p.passage_time <= 0.3).count();
    assert!(
        within.len() >= expected * 9 / 10 && !within.is_empty(),
        "{} of {expected}",
        within.len()
    );
    let opts = PlanOptions {
        horizon: Some(-1.0),
        ..coarse()
    };
    let e = plan_two(&chain, &start, target, &opts).unwrap_err();
    assert!(e.to_string().contains("horizon"), "{e}");
}

/// A bound on the TCP's speed along the whole path: each plan's top speed
/// is that of the plan played independently (DOP853 at rtol 1e-12, the
/// state at 400 times up to the passage: never above it by more than the
/// sampling, below it within 2 %; at rtol 1e-12 the same to 0.1 %), the bounded search keeps exactly the
/// plans of the whole search at most that fast, and below the least there
/// is none, the reason naming it; a bad bound names the field.
#[test]
fn a_bound_on_the_speed_along_the_path() {
    use hfm_core::analysis::plan::{play, top_speed};
    use hfm_core::dynamics::kinematics::tcp_velocity;
    use hfm_core::Method;
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let target = [0.0, 0.03];
    let everything = PlanOptions {
        deepen: false,
        max_path_speed: Some(1e6),
        ..coarse()
    };
    let all = plans_with(target, &everything);
    assert_eq!(all.len(), all_plans(target).len());
    let tight = SolverOptions::with_tolerance(Method::Dop853, 1e-12);
    for p in all.iter().take(2) {
        let top = p.top_speed.unwrap();
        assert!(
            top >= p.speed - 1e-9,
            "{top} below the passage's {}",
            p.speed
        );
        let sampled = (0..=400)
            .map(|i| {
                let t = p.passage_time * i as f64 / 400.0;
                let y = if t > 0.0 {
                    State::from_vector(play(&chain, &start, &p.plan, &tight, t).unwrap().y())
                } else {
                    start.clone()
                };
                let [vx, vy] = tcp_velocity(&chain, &y.theta, &y.omega);
                vx.hypot(vy)
            })
            .fold(0.0, f64::max);
        assert!(sampled <= top * (1.0 + 1e-6), "{sampled} > {top}");
        assert!(sampled >= 0.98 * top, "{sampled} < {top}");
        let again = top_speed(&chain, &start, &p.plan, &tight, p.passage_time).unwrap();
        // Other steps, other samples: the same maximum to the sampling.
        assert!((again - top).abs() < 1e-3 * top, "{again} vs {top}");
    }
    let mut tops: Vec<f64> = all.iter().map(|p| p.top_speed.unwrap()).collect();
    tops.sort_by(f64::total_cmp);
    let bound = tops[tops.len() / 2];
    let kept = plans_with(
        target,
        &PlanOptions {
            max_path_speed: Some(bound),
            ..everything
        },
    );
    assert_eq!(kept.len(), tops.iter().filter(|s| **s <= bound).count());
    assert!(kept.iter().all(|p| p.top_speed.unwrap() <= bound));
    let opts = PlanOptions {
        max_path_speed: Some(0.5 * tops[0]),
        ..everything
    };
    match plan_two(&chain, &start, target, &opts).unwrap() {
        PlanResult::Unreachable { reason, .. } => {
            assert!(reason.contains("path's speed bound"), "{reason}");
            assert!(reason.contains(&format!("{:.4}", tops[0])), "{reason}");
        }
        PlanResult::Planned(p) => panic!("{} plans under {}", p.len(), 0.5 * tops[0]),
    }
    let opts = PlanOptions {
        max_path_speed: Some(0.0),
        ..coarse()
    };
    let e = plan_two(&chain, &start, target, &opts).unwrap_err();
    assert!(e.to_string().contains("max_path_speed"), "{e}");
}

/// More segments than the grid by continuation (the homotopy from K to
/// K + 1): the plans of 3 and 4 segments continued from a two-segment grid
/// have that many segments, switch on the 250 Hz grid within the torque
/// limits, keep the first segment of a grid plan, and pass the target
/// within 1e-8 m re-simulated independently at rtol 1e-12; the slowest
/// passage of each level is slower than the grid's. Bad sizes name the
/// field.
#[test]
fn plans_of_more_segments_by_continuation() {
    use hfm_core::analysis::plan::Objective;
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let target = [0.0, 0.03];
    let grid = PlanOptions {
        objective: Objective::Speed,
        ..coarse()
    };
    // Past two segments on the grid is continued by default for speed.
    assert_eq!(grid.grid_depth(), 2);
    assert_eq!(coarse().grid_depth(), 3);
    let two = plans_with(target, &grid);
    let mut slowest = two[0].speed;
    for k in [3, 4] {
        let opts = PlanOptions {
            segments: k,
            grid_segments: Some(2),
            ..grid
        };
        let found = plans_with(target, &opts);
        assert!(found.windows(2).all(|w| w[0].speed <= w[1].speed));
        for p in found.iter().take(3) {
            assert_eq!(p.plan.segments.len(), k);
            p.plan.validate((-0.3, 0.3)).unwrap();
            for s in &p.plan.segments[1..] {
                let ticks = s.start * CONTROL_RATE;
                assert!((ticks - ticks.round()).abs() < 1e-9, "{}", s.start);
            }
            assert!(two.iter().any(|q| q.plan.segments[0] == p.plan.segments[0]));
            let miss = miss_distance(&chain, &start, &p.plan, target).unwrap();
            assert!(miss < 1e-8, "{:?}: misses by {miss:e} m", p.plan);
        }
        eprintln!(
            "{k} segments: {} plans, the slowest passage {:.4} m/s (grid of 2: {:.4})",
            found.len(),
            found[0].speed,
            two[0].speed
        );
        assert!(found[0].speed < slowest, "{} !< {slowest}", found[0].speed);
        slowest = found[0].speed;
    }
    for (segments, grid_segments, field) in [
        (9, Some(3), "segments"),
        (4, Some(0), "grid_segments"),
        (4, Some(4), "grid_segments"),
    ] {
        let opts = PlanOptions {
            segments,
            grid_segments,
            ..coarse()
        };
        let e = hfm_core::analysis::plan::find_plans(&chain, &start, target, &opts).unwrap_err();
        assert!(e.to_string().contains(field), "{e}");
    }
}

/// Ramped switches (`PlanOptions::ramp`): a ramp of one tick is the step
/// itself (the same plans, to the root solve's tolerance); with a ramp of
/// 5 ticks the plans stay on the control grid, change the torque by at most
/// pi |b - a| / (2 n) per tick between ramps' ends, reach every switch's
/// new torque on the ramp's last tick, and pass the target within 1e-8 m
/// re-simulated independently; a ramp off the grid names the field.
#[test]
fn ramped_switches_smooth_the_plan_and_still_pass() {
    use hfm_core::analysis::plan::staircase;
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let target = [0.0, 0.03];
    let steps = plans(target);
    let one_tick = plans_with(
        target,
        &PlanOptions {
            ramp: Some(1.0 / CONTROL_RATE),
            ..coarse()
        },
    );
    assert_eq!(one_tick.len(), steps.len());
    for (a, b) in one_tick.iter().zip(&steps) {
        assert_eq!(a.plan.segments.len(), b.plan.segments.len());
        assert!((a.passage_time - b.passage_time).abs() < 1e-8);
    }
    let ramp = 5.0 / CONTROL_RATE;
    let smooth = plans_with(
        target,
        &PlanOptions {
            ramp: Some(ramp),
            ..coarse()
        },
    );
    assert!(!smooth.is_empty());
    for p in smooth.iter().take(3) {
        p.plan.validate((-0.3, 0.3)).unwrap();
        let s = &p.plan.segments;
        for x in &s[1..] {
            let k = x.start * CONTROL_RATE;
            assert!((k - k.round()).abs() < 1e-9, "{}", x.start);
        }
        // 1 + 5 segments: the first torque, the ramp's 5 ticks (the last of
        // them the new torque, held to the passage).
        assert_eq!(s.len(), 6, "{s:?}");
        let (a, b) = (s[0].torque, s[5].torque);
        let bound = std::f64::consts::PI * (b - a).abs() / (2.0 * 5.0) + 1e-12;
        assert!(s
            .windows(2)
            .all(|w| (w[1].torque - w[0].torque).abs() <= bound));
        let rebuilt = staircase(&[(0.0, a), (s[1].start, b)], 5, s[5].end);
        assert_eq!(&rebuilt, &p.plan);
        let miss = miss_distance(&chain, &start, &p.plan, target).unwrap();
        assert!(miss < 1e-8, "{:?}: {miss:e} m", p.plan);
    }
    eprintln!(
        "ramp {ramp} s: {} plans, first passing at {} s (steps: {} s)",
        smooth.len(),
        smooth[0].passage_time,
        steps[0].passage_time
    );
    let opts = PlanOptions {
        ramp: Some(0.005),
        ..coarse()
    };
    let e = hfm_core::analysis::plan::find_plans(&chain, &start, target, &opts).unwrap_err();
    assert!(e.to_string().contains("ramp"), "{e}");
}

/// Random first torques (`PlanOptions::random_firsts`): the search with
/// them lists every plan of the grid alone and more, its earliest passage
/// is no later, each of its first plans passes within 1e-8 m re-simulated,
/// the same seed repeats the search and another draws other torques.
#[test]
fn random_first_torques_add_plans() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    let target = [0.0, 0.03];
    let grid = all_plans(target);
    let with = |seed| PlanOptions {
        random_firsts: 4,
        search_seed: seed,
        deepen: false,
        ..coarse()
    };
    let more = plans_with(target, &with(1));
    assert!(more.len() > grid.len(), "{} vs {}", more.len(), grid.len());
    for p in &grid {
        assert!(more.iter().any(|q| q.plan == p.plan), "{:?}", p.plan);
    }
    assert!(more[0].passage_time <= grid[0].passage_time);
    for p in more.iter().take(3) {
        let miss = miss_distance(&chain, &start, &p.plan, target).unwrap();
        assert!(miss < 1e-8, "{:?}: {miss:e} m", p.plan);
    }
    assert_eq!(plans_with(target, &with(1)), more);
    assert_ne!(plans_with(target, &with(2)), more);
}

/// A target outside the ideal disk is unreachable at once, saying so; a
/// target that is not finite names the field.
#[test]
fn a_target_beyond_the_disk_is_refused_at_once() {
    let (chain, start) = (Chain::paper_rig(), State::straight(3, 0.0));
    match hfm_core::analysis::plan::find_plans(&chain, &start, [0.3, 0.0], &coarse()).unwrap() {
        PlanResult::Unreachable { reason, .. } => {
            assert!(reason.contains("outside the ideal workspace"), "{reason}")
        }
        PlanResult::Planned(p) => panic!("{} plans beyond the disk", p.len()),
    }
    let e = hfm_core::analysis::plan::find_plans(&chain, &start, [f64::NAN, 0.0], &coarse())
        .unwrap_err();
    assert!(e.to_string().contains("target"), "{e}");
}
