//! The torque whose first-cycle path passes through a target (paper Sec. IV:
//! "for any given desired point, the desired input torque can be calculated").
//!
//! For a start and a torque sign, the target's polar angle `phi_t` is measured
//! from the start's TCP in the direction of the torque. The signed distance
//! `g(tau) = r_tau(phi_t) - r_target`, with `r_tau(phi_t)` the radius at which the
//! path first reaches that angle (located on the dense output), is positive for
//! small torques (the path stays near the rim) and falls as the torque bends
//! the chain more. Its sign changes are bracketed on a grid of torques and each
//! is solved by the Illinois method. Where several torques or starts reach the
//! target, all are listed.
//!
//! Among pegs the paths may stop, reverse or wrap, and the polar angle no
//! longer orders them: [`super::reach_pegs`] brackets the signed distance of
//! the target from each path's nearest approach instead.

use super::path::{start_polar, trace, CyclePath, TraceOptions};
use super::verify::{choose, verify, Prefer, Verification};
use crate::dynamics::kinematics::polar;
use crate::error::{Error, Result};
use crate::extensible::{ExtensibleChain, ExtensibleSystem};
use crate::integrate::event::illinois;
use crate::integrate::Mechanical;
use crate::model::Chain;
use crate::simulator::{Method, Simulator, SolverOptions, TcpPolar};
use crate::state::State;
use std::f64::consts::TAU;

/// Options of the reach solver.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ReachOptions {
    /// Smallest and largest torque tried, N m (both signs allowed).
    pub torque_range: (f64, f64),
    /// Torques per sign in the bracketing grid.
    pub grid: usize,
    /// Radial tolerance of the solution, m.
    pub tolerance: f64,
    /// Integrator options.
    pub solver: SolverOptions,
    /// Give up a first cycle after this simulated time, s.
    pub max_duration: f64,
}

/// Default torques per sign of the bracketing grid.
pub const DEFAULT_GRID: usize = 24;
/// Default radial tolerance of a solution, m.
pub const DEFAULT_TOLERANCE: f64 = 1e-8;

/// The paper's torque range, N m: the motor's +-0.3 N m (Sec. VI).
pub const DEFAULT_TORQUE_RANGE: (f64, f64) = (-0.3, 0.3);

impl ReachOptions {
    /// Check the options, naming the bad field.
    pub fn validate(&self) -> Result<()> {
        let (lo, hi) = self.torque_range;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(Error::InvalidOption {
                field: "torque_range",
                value: lo,
                requirement: "needs finite lo < hi (N m)",
            });
        }
        if self.grid < 2 {
            return Err(Error::InvalidOption {
                field: "grid",
                value: self.grid as f64,
                requirement: "must be at least 2",
            });
        }
        for (field, v, requirement) in [
            (
                "tolerance",
                self.tolerance,
                "must be positive and finite (m)",
            ),
            (
                "max_duration",
                self.max_duration,
                "must be positive and finite (s)",
            ),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidOption {
                    field,
                    value: v,
                    requirement,
                });
            }
        }
        self.solver.validate()
    }
}

/// Check a target point, m: both coordinates finite (the bad one named).
pub fn validate_target(target: [f64; 2]) -> Result<()> {
    match target.into_iter().find(|v| !v.is_finite()) {
        Some(value) => Err(Error::InvalidOption {
            field: "target",
            value,
            requirement: "the coordinates must be finite (m)",
        }),
        None => Ok(()),
    }
}

impl Default for ReachOptions {
    fn default() -> Self {
        Self {
            torque_range: DEFAULT_TORQUE_RANGE,
            grid: DEFAULT_GRID,
            tolerance: DEFAULT_TOLERANCE,
            solver: SolverOptions::default(),
            max_duration: 600.0,
        }
    }
}

/// One torque that reaches the target.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Solution {
    /// Index of the start configuration.
    pub start: usize,
    /// Motor torque, N m.
    pub torque: f64,
    /// Time of arrival, s.
    pub time: f64,
    /// Polar angle swept at arrival, rad (signed like the torque).
    pub phi: f64,
    /// Radial miss at the target's polar angle, m.
    pub distance: f64,
}

/// The point of a traced path nearest to an unreachable target.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Nearest {
    /// Index of the start configuration.
    pub start: usize,
    /// Torque of that path, N m.
    pub torque: f64,
    /// The point, m.
    pub point: [f64; 2],
    /// Its distance to the target, m.
    pub distance: f64,
}

/// The answer of [`reach`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ReachResult {
    /// Torques that reach the target (at least one).
    Reached(Vec<Solution>),
    /// No torque in the range reaches the target.
    Unreachable {
        /// Why, in words.
        reason: String,
        /// The nearest point found on the paths of the range.
        nearest: Option<Nearest>,
    },
}

/// Radius (m), time (s) and TCP (m) where the path first reaches `sign * phi = angle`,
/// or `None` when the first cycle ends first. Extensible links (an axial
/// stiffness) run on their own system, from the start with the springs
/// unstretched, as [`trace`] does.
fn radius_at(
    chain: &Chain,
    start: &State,
    tau: f64,
    angle: f64,
    opts: &ReachOptions,
) -> Result<Option<(f64, f64, [f64; 2])>> {
    if let Some(ext) = ExtensibleChain::of(chain)? {
        let y0 = ext.state(start);
        let sim = ExtensibleSystem::simulator(ext, &y0, tau, &opts.solver)?;
        return radius_on(sim, tau.signum(), angle, opts.max_duration);
    }
    let sim = Simulator::new(chain.clone(), start, tau, &opts.solver)?;
    radius_on(sim, tau.signum(), angle, opts.max_duration)
}

/// [`radius_at`] on the simulator `sim` of any system with a TCP.
fn radius_on<S: Mechanical + TcpPolar>(
    mut sim: Simulator<S>,
    sign: f64,
    angle: f64,
    max_duration: f64,
) -> Result<Option<(f64, f64, [f64; 2])>> {
    while sim.t() < max_duration {
        sim.step(max_duration)?;
        if let Some(t) = sim.angle_in_step(sign, angle) {
            let (sys, y) = sim.dense_with_system(t);
            let p = sys.tcp_at(y);
            return Ok(Some((polar(p).0, t, p)));
        }
        if sim.first_cycle_in_step(sign).is_some() {
            return Ok(None);
        }
    }
    Ok(None)
}

/// The magnitudes of the bracketing grid for one torque `sign`: `grid`
/// values spaced logarithmically over the part of `range` (N m) of that
/// sign, from `1e-3` of its top where the range reaches zero; `None` where
/// the range has no torque of that sign.
pub(super) fn magnitudes(sign: f64, (lo, hi): (f64, f64), grid: usize) -> Option<Vec<f64>> {
    let (a, b) = if sign > 0.0 {
        (lo.max(0.0), hi)
    } else {
        ((-hi).max(0.0), -lo)
    };
    if b <= 0.0 || b <= a {
        return None;
    }
    let floor = if a > 0.0 { a } else { 1e-3 * b };
    // The ends exactly (exp(ln b) may round past the limit: 0.30000000000000004).
    Some(
        (0..grid)
            .map(|i| match i {
                0 => floor,
                i if i == grid - 1 => b,
                _ => (floor.ln() + (b.ln() - floor.ln()) * i as f64 / (grid - 1) as f64).exp(),
            })
            .collect(),
    )
}

/// The torques (N m) that bring the TCP through `target` (m) in the first
/// cycle from any of `starts`.
pub fn reach(
    chain: &Chain,
    starts: &[State],
    target: [f64; 2],
    opts: &ReachOptions,
) -> Result<ReachResult> {
    validate_target(target)?;
    opts.validate()?;
    let (lo, hi) = opts.torque_range;
    let (r_t, a_t) = polar(target);
    let reach = chain.reach();
    // Stretching links reach past the rigid reach: no disk bounds them a
    // priori (their ideal disk is the farthest traced TCP, MODEL terms in
    // docs/extensible.md), so only the search says whether a target is hit.
    if r_t >= reach && chain.axial().is_none() {
        let a = a_t;
        return Ok(ReachResult::Unreachable {
            reason: format!(
                "the target lies {:.4} m from the motor axis, outside the ideal workspace of radius {:.4} m",
                r_t, reach
            ),
            nearest: Some(Nearest {
                start: 0,
                torque: 0.0,
                point: [reach * a.sin(), -reach * a.cos()],
                distance: r_t - reach,
            }),
        });
    }
    if chain.obstacles().is_some() {
        return super::reach_pegs::reach_pegs(chain, starts, target, opts);
    }
    let mut solutions = Vec::new();
    let mut nearest: Option<Nearest> = None;
    for (si, start) in starts.iter().enumerate() {
        let a0 = start_polar(chain, start).1;
        for sign in [1.0, -1.0] {
            let Some(mags) = magnitudes(sign, (lo, hi), opts.grid) else {
                continue;
            };
            let angle = (sign * (a_t - a0)).rem_euclid(TAU);
            let k = opts.grid;
            let eval = |m: &f64| radius_at(chain, start, sign * m, angle, opts);
            #[cfg(feature = "parallel")]
            let values: Vec<_> = {
                use rayon::prelude::*;
                mags.par_iter().map(eval).collect::<Result<Vec<_>>>()?
            };
            #[cfg(not(feature = "parallel"))]
            let values: Vec<_> = mags.iter().map(eval).collect::<Result<Vec<_>>>()?;
            for (m, v) in mags.iter().zip(&values) {
                if let Some((r, _, p)) = v {
                    let d = (p[0] - target[0]).hypot(p[1] - target[1]);
                    if nearest.as_ref().is_none_or(|n| d < n.distance) {
                        nearest = Some(Nearest {
                            start: si,
                            torque: sign * m,
                            point: *p,
                            distance: d,
                        });
                    }
                    let _ = r;
                }
            }
            for i in 0..k - 1 {
                let (Some((r0, ..)), Some((r1, ..))) = (values[i], values[i + 1]) else {
                    continue;
                };
                let (g0, g1) = (r0 - r_t, r1 - r_t);
                if g0 == 0.0 || g0 * g1 < 0.0 || (g1 == 0.0 && i + 1 == k - 1) {
                    let mut fail = None;
                    let mut g = |m: f64| match radius_at(chain, start, sign * m, angle, opts) {
                        Ok(Some((r, ..))) => r - r_t,
                        Ok(None) => g1,
                        Err(e) => {
                            fail = Some(e);
                            g1
                        }
                    };
                    // Illinois on the torque magnitude; the bracket shrinks to
                    // where |g| is below the tolerance.
                    let m = solve(&mut g, (mags[i], g0), (mags[i + 1], g1), opts.tolerance);
                    if let Some(e) = fail {
                        return Err(e);
                    }
                    if let Some((r, t, _)) = radius_at(chain, start, sign * m, angle, opts)? {
                        solutions.push(Solution {
                            start: si,
                            torque: sign * m,
                            time: t,
                            phi: sign * angle,
                            distance: (r - r_t).abs(),
                        });
                    }
                }
            }
        }
    }
    if solutions.is_empty() {
        let core = nearest.as_ref().is_some_and(|n| polar(n.point).0 > r_t);
        let reason = if core {
            format!(
                "no torque in [{lo}, {hi}] N m bends the chain enough: the target (r = {r_t:.4} m) lies inside the unreachable core of this range"
            )
        } else if chain.axial().is_some() {
            format!(
                "no torque in [{lo}, {hi}] N m stretches the links to the target (r = {r_t:.4} m): every path passes inside it at its polar angle"
            )
        } else {
            format!(
                "no torque in [{lo}, {hi}] N m reaches the target (r = {r_t:.4} m): it lies between the rim and the paths of the smallest torques"
            )
        };
        return Ok(ReachResult::Unreachable { reason, nearest });
    }
    Ok(ReachResult::Reached(solutions))
}

/// Illinois on `g` over the bracket, to `|g| <= tol` or a bracket of 1e-14 relative.
pub(super) fn solve(g: &mut impl FnMut(f64) -> f64, a: (f64, f64), b: (f64, f64), tol: f64) -> f64 {
    let mut best = if a.1.abs() < b.1.abs() { a } else { b };
    let r = illinois(
        |m| {
            let v = g(m);
            if v.abs() < best.1.abs() {
                best = (m, v);
            }
            if v.abs() <= tol {
                0.0
            } else {
                v
            }
        },
        a,
        b,
        1e-14 * a.0.abs().max(b.0.abs()),
    );
    if best.1.abs() <= tol {
        best.0
    } else {
        r
    }
}

/// A reach job: the target, the search and the choice among the solutions,
/// with the one home of their defaults ([`ReachOptions::default`]) and their
/// validation by field name. The CLI's `reach` and the Python package build
/// it; the chain, its starts and nothing else come from elsewhere.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ReachSpec {
    /// The target, m (required: there is no default target).
    pub target: [f64; 2],
    /// The search.
    #[cfg_attr(feature = "serde", serde(default))]
    pub options: ReachOptions,
    /// Which solution to choose when several reach the target.
    #[cfg_attr(feature = "serde", serde(default))]
    pub prefer: Prefer,
    /// Re-simulate the chosen torque with this method and measure the miss
    /// ([`verify`]); `None`: no check.
    #[cfg_attr(feature = "serde", serde(default))]
    pub verify: Option<Method>,
}

impl ReachSpec {
    /// The job for `target` (m) with every other field at its default.
    pub fn new(target: [f64; 2]) -> Self {
        Self {
            target,
            options: ReachOptions::default(),
            prefer: Prefer::default(),
            verify: None,
        }
    }

    /// Check every field, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        validate_target(self.target)?;
        self.options.validate()
    }
}

/// The answer of [`run_reach`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ReachRun {
    /// The solutions, or why there are none.
    pub result: ReachResult,
    /// Index of the chosen solution (by [`ReachSpec::prefer`]).
    pub chosen: Option<usize>,
    /// The independent check of the chosen torque, if asked for.
    pub verification: Option<Verification>,
}

impl ReachRun {
    /// The solutions (none if unreachable).
    pub fn solutions(&self) -> &[Solution] {
        match &self.result {
            ReachResult::Reached(s) => s,
            ReachResult::Unreachable { .. } => &[],
        }
    }

    /// The chosen solution.
    pub fn chosen_solution(&self) -> Option<&Solution> {
        self.chosen.map(|i| &self.solutions()[i])
    }
}

/// Solve `spec` on `chain` from `starts`, choose a solution and verify it
/// if asked.
pub fn run_reach(chain: &Chain, starts: &[State], spec: &ReachSpec) -> Result<ReachRun> {
    spec.validate()?;
    let result = reach(chain, starts, spec.target, &spec.options)?;
    let chosen = match &result {
        ReachResult::Reached(s) => Some(choose(s, spec.prefer)),
        ReachResult::Unreachable { .. } => None,
    };
    let mut run = ReachRun {
        result,
        chosen,
        verification: None,
    };
    if let (Some(method), Some(c)) = (spec.verify, run.chosen_solution()) {
        let o = &spec.options;
        run.verification = Some(verify(
            chain,
            &starts[c.start],
            c.torque,
            spec.target,
            (method, &o.solver, o.max_duration),
        )?);
    }
    Ok(run)
}

/// The first-cycle path of a solution, traced with the search's solver and
/// cap at the default sample spacing.
pub fn solution_path(
    chain: &Chain,
    starts: &[State],
    spec: &ReachSpec,
    s: &Solution,
) -> Result<CyclePath> {
    torque_path(chain, &starts[s.start], s.torque, &spec.options)
}

/// The first-cycle path of the constant torque `tau` (N m) from `start`,
/// traced as the reach search traces it (its solver and time cap).
pub fn torque_path(chain: &Chain, start: &State, tau: f64, o: &ReachOptions) -> Result<CyclePath> {
    let opts = TraceOptions {
        solver: o.solver,
        max_duration: o.max_duration,
        ..TraceOptions::default()
    };
    trace(chain, start, tau, &opts)
}

#[cfg(test)]
mod tests {
    use super::magnitudes;

    /// The grid's ends are the range's own values, never past the torque
    /// limit (exp(ln 0.3) is 0.30000000000000004), and it increases.
    #[test]
    fn the_grid_ends_on_the_limits() {
        for (sign, range) in [(1.0, (-0.3, 0.3)), (-1.0, (-0.3, 0.3)), (1.0, (0.07, 0.29))] {
            let m = magnitudes(sign, range, 24).unwrap();
            let top = if sign > 0.0 { range.1 } else { -range.0 };
            assert_eq!(*m.last().unwrap(), top);
            assert!(m.windows(2).all(|w| w[0] < w[1]), "{m:?}");
            if range.0 > 0.0 {
                assert_eq!(m[0], range.0);
            }
        }
    }
}
