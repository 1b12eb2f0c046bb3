//! What the shooting of the continuation (module `homotopy`) and of the
//! ramps (module `smooth`) share: the secant on a whole simulation's
//! lateral distance, the integrator's failures that only mean "no answer"
//! for a candidate, and the TCP speed at a passage.

use crate::dynamics::kinematics::tcp_velocity;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::{Simulator, SolverOptions};
use crate::state::State;

/// The secant on `f` (a value, and what its evaluation found besides) from
/// the points `a` and `b` (`(x, f(x))`): each new `x` from the last two, at
/// most `iterations` of them; the first whose value and finding `done`
/// accepts, with its finding; `None` once the values are not finite or
/// equal, or `x` leaves `range`.
pub(super) fn secant<T>(
    mut f: impl FnMut(f64) -> Result<(f64, T)>,
    (mut a, mut b): ((f64, f64), (f64, f64)),
    (lo, hi): (f64, f64),
    iterations: usize,
    done: impl Fn(f64, &T) -> bool,
) -> Result<Option<(f64, T)>> {
    for _ in 0..iterations {
        if !(a.1.is_finite() && b.1.is_finite()) || a.1 == b.1 {
            return Ok(None);
        }
        let x = b.0 - b.1 * (b.0 - a.0) / (b.1 - a.1);
        if !(lo..=hi).contains(&x) {
            return Ok(None);
        }
        let (v, found) = f(x)?;
        if done(v, &found) {
            return Ok(Some((x, found)));
        }
        (a, b) = (b, (x, v));
    }
    Ok(None)
}

/// Whether `e` is the integrator giving up on a path (too stiff, too long,
/// not finite): for a candidate of a shooting iteration, no answer.
pub(super) fn integration_failed(e: &Error) -> bool {
    matches!(
        e,
        Error::StepUnderflow { .. }
            | Error::StepBudget { .. }
            | Error::NonFinite { .. }
            | Error::NewtonFailure { .. }
    )
}

/// The TCP's speed (m/s) `time` (s) after `from` under the torque `tau`
/// (N m): at a passage found from that state.
pub(super) fn passage_speed(
    chain: &Chain,
    from: &State,
    tau: f64,
    time: f64,
    solver: &SolverOptions,
) -> Result<f64> {
    let mut sim = Simulator::new(chain.clone(), from, tau, solver)?;
    sim.advance_to(time)?;
    let y = State::from_vector(sim.y());
    let [vx, vy] = tcp_velocity(chain, &y.theta, &y.omega);
    Ok(vx.hypot(vy))
}
