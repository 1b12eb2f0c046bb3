//! Synthetic recordings for demonstrations, tests and benchmarks of the fit.

use super::{Observation, TorqueInput};
use crate::dynamics::kinematics::tcp;
use crate::error::Result;
use crate::model::Chain;
use crate::simulator::{Simulator, SolverOptions};
use crate::state::State;

/// How [`synthetic_recording`] records: a mocap frame rotated by `rotation`
/// (rad) and shifted by `offset` (m), the torque switched on at `onset` (s),
/// `frames` samples at `rate` (Hz), Gaussian marker noise `noise` (m per axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticRecording {
    /// Frame rate, Hz.
    pub rate: f64,
    /// Number of frames.
    pub frames: usize,
    /// Rotation of the mocap frame, rad.
    pub rotation: f64,
    /// Offset of the mocap frame, m.
    pub offset: [f64; 2],
    /// Torque onset, s.
    pub onset: f64,
    /// Marker noise per axis, m.
    pub noise: f64,
    /// The noise stream of [`crate::control::noise::rng_for`] (`None`: one per
    /// torque, `tau * 1e4`).
    pub stream: Option<u64>,
}

impl Default for SyntheticRecording {
    /// 1000 Hz for 1 s, 20 deg rotation, offset (0.31, -0.12) m, 30 ms onset, 0.5 mm noise.
    fn default() -> Self {
        Self {
            rate: 1000.0,
            frames: 1000,
            rotation: 20f64.to_radians(),
            offset: [0.31, -0.12],
            onset: 0.03,
            noise: 5e-4,
            stream: None,
        }
    }
}

/// A recording of `chain` from `start` under the constant torque `tau` (N m),
/// sampled by landing exactly on each frame (`advance_to`), for demonstrations
/// and benchmarks of the fit. Noise from [`crate::control::noise::rng_for`]`(seed, stream)`
/// ([`SyntheticRecording::stream`]).
pub fn synthetic_recording(
    chain: &Chain,
    start: &State,
    tau: f64,
    spec: &SyntheticRecording,
    seed: u64,
    solver: &SolverOptions,
) -> Result<Observation> {
    use crate::control::noise::{gauss, rng_for};
    let n = chain.links();
    let mut rng = rng_for(seed, spec.stream.unwrap_or((tau * 1e4) as u64));
    let mut sim = Simulator::new(chain.clone(), start, tau, solver)?;
    let (s, c) = spec.rotation.sin_cos();
    let (mut t, mut xy) = (
        Vec::with_capacity(spec.frames),
        Vec::with_capacity(spec.frames),
    );
    for i in 0..spec.frames {
        let ti = i as f64 / spec.rate;
        let p = if ti <= spec.onset {
            tcp(chain, &start.theta)
        } else {
            sim.advance_to(ti - spec.onset)?;
            tcp(chain, &sim.y()[..n])
        };
        t.push(ti);
        xy.push([
            c * p[0] - s * p[1] + spec.offset[0] + spec.noise * gauss(&mut rng),
            s * p[0] + c * p[1] + spec.offset[1] + spec.noise * gauss(&mut rng),
        ]);
    }
    Ok(Observation {
        t,
        xy,
        torque: TorqueInput::Constant(tau),
    })
}
