//! The chain's configuration at chosen times of a constant-torque run: the
//! frames of the snapshot figures (paper Figs. 10, 11) and of the animations.

use crate::dynamics::kinematics::joint_positions_into;
use crate::error::{Error, Result};
use crate::model::Chain;
use crate::simulator::{Simulator, SolverOptions};
use crate::state::State;

/// The joint positions `P_0 .. P_N` (m, Eq. 1) of `chain` from `start` under
/// the constant torque `tau` (N m) at each of the non-decreasing `times` (s):
/// the simulator lands exactly on every time.
pub fn frames_at(
    chain: &Chain,
    start: &State,
    tau: f64,
    times: &[f64],
    solver: &SolverOptions,
) -> Result<Vec<Vec<[f64; 2]>>> {
    let n = chain.links();
    let mut sim = Simulator::new(chain.clone(), start, tau, solver)?;
    let mut last = 0.0;
    times
        .iter()
        .map(|&t| {
            if !(t.is_finite() && t >= last) {
                return Err(Error::InvalidOption {
                    field: "times",
                    value: t,
                    requirement: "must be finite, non-negative and non-decreasing (s)",
                });
            }
            last = t;
            sim.advance_to(t)?;
            let mut out = vec![[0.0; 2]; n + 1];
            joint_positions_into(chain, &sim.y()[..n], &mut out);
            Ok(out)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_at_rest_stays_straight_down_and_links_keep_their_length() {
        let chain = Chain::paper_rig();
        let start = State::straight(3, 0.0);
        let f = frames_at(&chain, &start, 0.0, &[0.0, 0.1], &SolverOptions::default()).unwrap();
        for (k, p) in f[1].iter().enumerate() {
            assert!(p[0].abs() < 1e-15 && (p[1] + 0.06 * k as f64).abs() < 1e-15);
        }
        let g = frames_at(&chain, &start, 0.05, &[0.2], &SolverOptions::default()).unwrap();
        for k in 0..3 {
            let (a, b) = (g[0][k], g[0][k + 1]);
            assert!(((b[0] - a[0]).hypot(b[1] - a[1]) - 0.06).abs() < 1e-14);
        }
    }

    #[test]
    fn decreasing_times_are_refused_by_name() {
        let chain = Chain::paper_rig();
        let e = frames_at(
            &chain,
            &State::straight(3, 0.0),
            0.05,
            &[0.2, 0.1],
            &SolverOptions::default(),
        );
        assert!(e.unwrap_err().to_string().contains("times"));
    }
}
