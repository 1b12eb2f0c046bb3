//! Identification of the damping (and, optionally, masses and a
//! velocity-dependent damping) from recorded TCP positions (paper Sec. VI:
//! "applying known torques into the system, recording the TCP trajectory and
//! performing curve fitting with simulations results").
//!
//! The model of a recording: the chain at rest in `start` until the motor
//! switches on at the recording's time `t0`, then the known torque. A marker
//! position in the motion-capture frame is `R(psi) p_model(t - t0) + o`. The
//! residuals are measured minus predicted positions (x, y) of every valid
//! sample; missing samples (NaN) are skipped. The fit is Levenberg-Marquardt
//! (Marquardt's diagonal scaling, Nocedal-Wright 2006, Sec. 10.3): the
//! physical parameters' columns of the Jacobian by central differences of
//! whole simulations, the frame and onset columns analytically
//! (`dp/dpsi = R'(psi) p`, `dp/dt0 = -R(psi) v`). Damping and masses are fitted
//! in logarithms (positive, and relative steps). Standard errors and
//! correlations come from `s^2 (J^T J)^{-1}` at the optimum, `s^2` the residual
//! variance.

use crate::dynamics::kinematics::{tcp, tcp_velocity};
use crate::error::{Error, Result};
use crate::frame::FrameTransform;
use crate::model::Chain;
use crate::simulator::{Simulator, SolverOptions};
use crate::state::State;

pub mod intervals;
pub mod report;
pub mod selection;
pub mod validation;

/// The motor torque of a recording.
#[derive(Debug, Clone, PartialEq)]
pub enum TorqueInput {
    /// A constant torque from the onset on, N m.
    Constant(f64),
    /// The torque at each sample time (recording time), held until the next, N m.
    Samples(Vec<f64>),
}

/// One recording: sample times (s), marker positions in the mocap frame (m;
/// NaN where missing) and the torque.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// Sample times, s, increasing.
    pub t: Vec<f64>,
    /// TCP marker positions (x, y), m.
    pub xy: Vec<[f64; 2]>,
    /// The torque.
    pub torque: TorqueInput,
}

/// Default expected marker noise per axis, m: a good rig's mocap (0.5 mm).
pub const DEFAULT_EXPECTED_NOISE: f64 = 5e-4;
/// A fit fails ([`Fit::failed`]) when it did not converge and its residual
/// RMS is more than this many times the expected noise.
pub const FAIL_RATIO: f64 = 10.0;
/// Largest distance of a marker from the mocap origin, m: beyond it a value
/// is not a position (a corrupt cell or file).
pub const MAX_MARKER_DISTANCE: f64 = 1e3;
/// Default largest number of Levenberg-Marquardt iterations.
pub const DEFAULT_MAX_ITERATIONS: usize = 50;

/// How the damping is fitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum DampingFit {
    /// One common factor on the nominal damping of every joint (one value
    /// for every joint when the nominal ones are equal).
    Common,
    /// One value per joint.
    PerJoint,
    /// Not fitted: the chain's damping as given (e.g. to predict a held-out
    /// recording from a fit, [`validation`]).
    Fixed,
}

/// What to fit: the spec of `hfm identify` (the recordings and the chain's
/// start values aside).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct FitSpec {
    /// Damping: common or per joint.
    pub damping: DampingFit,
    /// Also fit a common velocity-dependent damping `b1` (`b = b0 + b1 |dq|`).
    pub damping_rate: bool,
    /// Also fit a common scale of the masses.
    pub mass_scale: bool,
    /// Also fit a common scale of the joint springs' stiffness (a rope's
    /// bending stiffness); the chain's springs are the start values.
    pub stiffness: bool,
    /// Fit the rotation and offset of the mocap frame; otherwise use `frame`.
    pub fit_frame: bool,
    /// The frame if not fitted, or the start guess (`None`: the identity
    /// when fixed, a search on a 10 deg grid when fitted).
    pub frame: Option<FrameTransform>,
    /// Fit each recording's torque onset; otherwise it is the first sample time.
    pub fit_onset: bool,
    /// Expected marker noise per axis, m: the fit-quality warning (RMS above
    /// 3 times it) and the failure rule ([`Fit::failed`]).
    pub expected_noise: f64,
    /// Largest number of iterations (0: evaluate the start values only).
    pub max_iterations: usize,
    /// Integrator options of the simulations.
    pub solver: SolverOptions,
    /// The level of the confidence intervals, in (0, 1).
    pub confidence: f64,
}

impl Default for FitSpec {
    fn default() -> Self {
        Self {
            damping: DampingFit::Common,
            damping_rate: false,
            mass_scale: false,
            stiffness: false,
            fit_frame: true,
            frame: None,
            fit_onset: true,
            expected_noise: DEFAULT_EXPECTED_NOISE,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            solver: SolverOptions::default(),
            confidence: intervals::DEFAULT_CONFIDENCE,
        }
    }
}

impl FitSpec {
    /// Check every field: the error names the field and its value.
    pub fn validate(&self) -> Result<()> {
        if !(self.expected_noise.is_finite() && self.expected_noise > 0.0) {
            return Err(Error::InvalidOption {
                field: "expected_noise",
                value: self.expected_noise,
                requirement: "must be positive and finite (m)",
            });
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(Error::InvalidOption {
                field: "confidence",
                value: self.confidence,
                requirement: "must lie strictly between 0 and 1 (e.g. 0.95)",
            });
        }
        if let Some(f) = self.frame {
            let bad = [f.rotation, f.offset[0], f.offset[1]]
                .into_iter()
                .find(|v| !v.is_finite());
            if let Some(v) = bad {
                return Err(Error::InvalidOption {
                    field: "frame",
                    value: v,
                    requirement: "rotation and offset must be finite",
                });
            }
        }
        self.solver.validate()
    }
}

/// A fitted parameter.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Estimate {
    /// Name (`damping`, `damping_3`, `damping_rate`, `mass_scale`, `stiffness`,
    /// `stiffness_scale`, `frame_rotation`, `frame_x`,
    /// `frame_y`, `onset_0`, ..).
    pub name: String,
    /// Value (SI units; rad for the rotation).
    pub value: f64,
    /// Standard error, same units (infinite if not identified).
    pub std_error: f64,
    /// The confidence interval ([`FitSpec::confidence`]; Student's t, in
    /// the logarithm for damping, masses and stiffness), same units;
    /// `None` if the data cannot identify the parameter
    /// ([`intervals`]).
    pub interval: Option<[f64; 2]>,
    /// Whether the data identifies it (else see [`Fit::unidentified`]).
    pub identified: bool,
}

/// The result of a fit.
#[derive(Debug, Clone)]
pub struct Fit {
    /// Estimates with standard errors.
    pub estimates: Vec<Estimate>,
    /// Correlation matrix of the estimates (row-major), in the fitted
    /// (logarithmic for damping and masses) parameters.
    pub correlation: Vec<f64>,
    /// RMS of all residuals (per axis), m.
    pub rms: f64,
    /// RMS per recording, m.
    pub rms_per_recording: Vec<f64>,
    /// Lag-1 autocorrelation of the residuals per recording (~0 for a good fit).
    pub autocorrelation: Vec<f64>,
    /// Iterations taken.
    pub iterations: usize,
    /// Whether the fit converged.
    pub converged: bool,
    /// The fitted chain.
    pub chain: Chain,
    /// The fitted (or fixed) mocap frame.
    pub frame: FrameTransform,
    /// The fitted onsets, s.
    pub onsets: Vec<f64>,
    /// The model's positions in the mocap frame at every sample (overlay).
    pub predicted: Vec<Vec<[f64; 2]>>,
    /// Warnings (poor fit, no convergence).
    pub warnings: Vec<String>,
    /// The level of the intervals.
    pub confidence: f64,
    /// The groups of parameters the data cannot identify one by one, with
    /// the combinations it does fix.
    pub unidentified: Vec<intervals::Unidentified>,
}

impl Fit {
    /// Whether the fit failed: it did not converge and its residual RMS
    /// exceeds [`FAIL_RATIO`] times the expected noise (m).
    pub fn failed(&self, expected_noise: f64) -> bool {
        !self.converged && self.rms > FAIL_RATIO * expected_noise
    }
}

/// Model TCP positions and velocities at a recording's samples, m and m/s.
type ModelSamples = (Vec<[f64; 2]>, Vec<[f64; 2]>);

/// Parameter layout.
struct Layout {
    n_damp: usize,
    rate: bool,
    mass: bool,
    stiff: bool,
    frame: bool,
    onsets: usize,
}

impl Layout {
    fn physical(&self) -> usize {
        self.n_damp + usize::from(self.rate) + usize::from(self.mass) + usize::from(self.stiff)
    }
    fn len(&self) -> usize {
        self.physical() + 3 * usize::from(self.frame) + self.onsets
    }
}

struct Problem<'a> {
    nominal: &'a Chain,
    start: &'a State,
    recs: &'a [Observation],
    spec: &'a FitSpec,
    layout: Layout,
    fixed_frame: (f64, f64, f64),
    fixed_onsets: Vec<f64>,
}

/// Model TCP positions and velocities at the recording's times.
fn simulate_at(
    chain: &Chain,
    start: &State,
    obs: &Observation,
    t0: f64,
    solver: &SolverOptions,
) -> Result<ModelSamples> {
    let n = chain.links();
    let p_rest = tcp(chain, &start.theta);
    let mut pos = Vec::with_capacity(obs.t.len());
    let mut vel = Vec::with_capacity(obs.t.len());
    let tau_at = |i: usize| match &obs.torque {
        TorqueInput::Constant(t) => *t,
        TorqueInput::Samples(v) => v[i],
    };
    let first = obs.t.iter().position(|&t| t > t0);
    let Some(first) = first else {
        return Ok((vec![p_rest; obs.t.len()], vec![[0.0; 2]; obs.t.len()]));
    };
    let tau0 = match &obs.torque {
        TorqueInput::Constant(t) => *t,
        TorqueInput::Samples(_) => tau_at(first.saturating_sub(1)),
    };
    let mut sim = Simulator::new(chain.clone(), start, tau0, solver)?;
    let s_end = obs.t.last().copied().unwrap_or(t0) - t0;
    for (i, &t) in obs.t.iter().enumerate() {
        let s = t - t0;
        if s <= 0.0 {
            pos.push(p_rest);
            vel.push([0.0; 2]);
            continue;
        }
        match &obs.torque {
            TorqueInput::Constant(_) => {
                while sim.t() < s {
                    sim.step(s_end)?;
                }
            }
            TorqueInput::Samples(_) => {
                // Sample-and-hold: the torque of sample i-1 acts until t_i.
                sim.advance_to(s)?;
            }
        }
        let (c, y) = sim.dense_view(s);
        pos.push(tcp(c, &y[..n]));
        vel.push(tcp_velocity(c, &y[..n], &y[n..]));
        if let TorqueInput::Samples(_) = obs.torque {
            sim.set_torque(tau_at(i))?;
        }
    }
    Ok((pos, vel))
}

fn rotate(psi: f64, p: [f64; 2]) -> [f64; 2] {
    let (s, c) = psi.sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1]]
}

impl Problem<'_> {
    fn chain_of(&self, x: &[f64]) -> Result<Chain> {
        let l = &self.layout;
        let n = self.nominal.links();
        let damping: Vec<f64> = match l.n_damp {
            0 => self.nominal.damping().to_vec(),
            1 => (self.nominal.damping().iter())
                .map(|b| b * x[0].exp())
                .collect(),
            _ => x[..n].iter().map(|v| v.exp()).collect(),
        };
        let mut k = l.n_damp;
        let mut chain = self.nominal.with_damping(&damping)?;
        if l.rate {
            chain = chain.with_damping_rate(&[x[k].max(0.0)])?;
            k += 1;
        }
        if l.mass {
            let s = x[k].exp();
            let m: Vec<f64> = self.nominal.masses().iter().map(|m| m * s).collect();
            chain = chain.with_masses(&m)?;
            k += 1;
        }
        if l.stiff {
            if let Some(sp) = self.nominal.springs() {
                let s = x[k].exp();
                let stiffness: Vec<f64> = sp.stiffness().iter().map(|v| v * s).collect();
                chain = chain.with_springs(&stiffness, sp.rest_angle())?;
            }
        }
        Ok(chain)
    }

    fn frame_of(&self, x: &[f64]) -> (f64, f64, f64) {
        if self.layout.frame {
            let k = self.layout.physical();
            (x[k], x[k + 1], x[k + 2])
        } else {
            self.fixed_frame
        }
    }

    fn onset_of(&self, x: &[f64], r: usize) -> f64 {
        if self.layout.onsets > 0 {
            x[self.layout.physical() + 3 * usize::from(self.layout.frame) + r]
        } else {
            self.fixed_onsets[r]
        }
    }

    /// Residuals (measured - predicted), and the model positions/velocities per recording.
    fn residuals(&self, x: &[f64]) -> Result<(Vec<f64>, Vec<ModelSamples>)> {
        let chain = self.chain_of(x)?;
        let (psi, ox, oy) = self.frame_of(x);
        let mut r = Vec::new();
        let mut models = Vec::with_capacity(self.recs.len());
        for (ri, obs) in self.recs.iter().enumerate() {
            let t0 = self.onset_of(x, ri);
            let (pos, vel) = simulate_at(&chain, self.start, obs, t0, &self.spec.solver)?;
            for (m, p) in obs.xy.iter().zip(&pos) {
                if m[0].is_nan() || m[1].is_nan() {
                    continue;
                }
                let q = rotate(psi, *p);
                r.push(m[0] - (q[0] + ox));
                r.push(m[1] - (q[1] + oy));
            }
            models.push((pos, vel));
        }
        Ok((r, models))
    }

    /// The Jacobian of the residuals (row-major, m x p).
    fn jacobian(&self, x: &[f64], r0: &[f64], models: &[ModelSamples]) -> Result<Vec<f64>> {
        let p = self.layout.len();
        let m = r0.len();
        let mut j = vec![0.0; m * p];
        // Physical parameters: central differences of whole simulations.
        for k in 0..self.layout.physical() {
            let h = if self.layout.rate && k == self.layout.n_damp {
                1e-3 * x[k].abs().max(1e-7)
            } else {
                1e-4
            };
            let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
            xp[k] += h;
            xm[k] -= h;
            if self.layout.rate && k == self.layout.n_damp {
                xm[k] = xm[k].max(0.0);
            }
            let dh = xp[k] - xm[k];
            let (rp, _) = self.residuals(&xp)?;
            let (rm, _) = self.residuals(&xm)?;
            for i in 0..m {
                j[i * p + k] = (rp[i] - rm[i]) / dh;
            }
        }
        // Frame and onsets: analytic.
        let (psi, _, _) = self.frame_of(x);
        let (s, c) = psi.sin_cos();
        let base = self.layout.physical();
        let mut row = 0;
        for (ri, obs) in self.recs.iter().enumerate() {
            let (pos, vel) = &models[ri];
            for (i, mp) in obs.xy.iter().enumerate() {
                if mp[0].is_nan() || mp[1].is_nan() {
                    continue;
                }
                let pm = pos[i];
                if self.layout.frame {
                    // d(-R p)/dpsi = -R' p, R' = [[-s, -c], [c, -s]].
                    j[row * p + base] = -(-s * pm[0] - c * pm[1]);
                    j[(row + 1) * p + base] = -(c * pm[0] - s * pm[1]);
                    j[row * p + base + 1] = -1.0;
                    j[(row + 1) * p + base + 2] = -1.0;
                }
                if self.layout.onsets > 0 {
                    let k = base + 3 * usize::from(self.layout.frame) + ri;
                    // d(-R p(t - t0))/dt0 = R v.
                    let v = rotate(psi, vel[i]);
                    j[row * p + k] = v[0];
                    j[(row + 1) * p + k] = v[1];
                }
                row += 2;
            }
        }
        Ok(j)
    }
}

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

fn sum_sq(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// A first guess of the onset: shortly before the TCP first moves 1 mm (or
/// three times the expected noise) from where it rests.
fn onset_guess(obs: &Observation, noise: f64) -> f64 {
    let valid: Vec<(f64, [f64; 2])> = obs
        .t
        .iter()
        .zip(&obs.xy)
        .filter(|(_, p)| !p[0].is_nan() && !p[1].is_nan())
        .map(|(t, p)| (*t, *p))
        .collect();
    let Some(&(t_first, _)) = valid.first() else {
        return obs.t.first().copied().unwrap_or(0.0);
    };
    let k = valid.len().min(10);
    let rest = [
        valid[..k].iter().map(|v| v.1[0]).sum::<f64>() / k as f64,
        valid[..k].iter().map(|v| v.1[1]).sum::<f64>() / k as f64,
    ];
    let limit = (3.0 * noise).max(1e-3);
    valid
        .iter()
        .find(|(_, p)| (p[0] - rest[0]).hypot(p[1] - rest[1]) > limit)
        .map_or(t_first, |(t, _)| (t - 0.005).max(t_first))
}

/// Fit `spec`'s parameters of `nominal` (started from `start`) to the recordings.
pub fn identify(
    nominal: &Chain,
    start: &State,
    recs: &[Observation],
    spec: &FitSpec,
) -> Result<Fit> {
    spec.validate()?;
    if recs.is_empty() {
        return Err(Error::InvalidOption {
            field: "recordings",
            value: 0.0,
            requirement: "at least one recording is needed",
        });
    }
    for obs in recs {
        if obs.t.len() != obs.xy.len() || obs.t.len() < 3 {
            return Err(Error::InvalidOption {
                field: "recording",
                value: obs.t.len() as f64,
                requirement: "needs at least 3 samples, and one position per time",
            });
        }
        if let Some(v) = obs
            .xy
            .iter()
            .flatten()
            .find(|v| !v.is_nan() && (v.is_infinite() || v.abs() > MAX_MARKER_DISTANCE))
        {
            return Err(Error::InvalidOption {
                field: "xy",
                value: *v,
                requirement:
                    "a marker coordinate must be within 1 km of the mocap origin (NaN = missing)",
            });
        }
        if let TorqueInput::Samples(v) = &obs.torque {
            if v.len() != obs.t.len() {
                return Err(Error::SizeMismatch {
                    field: "torque",
                    got: v.len(),
                    expected: obs.t.len(),
                });
            }
        }
        if let Some(i) = obs
            .t
            .windows(2)
            .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(Error::InvalidOption {
                field: "t",
                value: obs.t[i + 1],
                requirement: "sample times must increase",
            });
        }
    }
    let n = nominal.links();
    let n_damp = match spec.damping {
        DampingFit::Common => 1,
        DampingFit::PerJoint => n,
        DampingFit::Fixed => 0,
    };
    let layout = Layout {
        n_damp,
        rate: spec.damping_rate,
        mass: spec.mass_scale,
        stiff: spec.stiffness,
        frame: spec.fit_frame,
        onsets: if spec.fit_onset { recs.len() } else { 0 },
    };
    let fixed_onsets: Vec<f64> = recs.iter().map(|o| o.t[0]).collect();
    let problem = Problem {
        nominal,
        start,
        recs,
        spec,
        layout,
        fixed_frame: spec
            .frame
            .map_or((0.0, 0.0, 0.0), |f| (f.rotation, f.offset[0], f.offset[1])),
        fixed_onsets,
    };
    let l = &problem.layout;
    let p = l.len();
    let mut x = vec![0.0; p];
    let b0 = nominal.damping();
    if l.n_damp == 1 {
        if b0.iter().any(|&b| b <= 0.0) {
            return Err(Error::InvalidOption {
                field: "damping",
                value: b0.iter().copied().fold(f64::INFINITY, f64::min),
                requirement: "the start values of a fitted damping must be positive",
            });
        }
    } else {
        for k in 0..l.n_damp {
            x[k] = b0[k].max(1e-12).ln();
        }
    }
    if l.stiff && nominal.springs().is_none() {
        return Err(Error::InvalidOption {
            field: "stiffness",
            value: 0.0,
            requirement: "fitting the stiffness needs the chain's springs as start values \
                          (give a positive stiffness)",
        });
    }
    let frame_base = l.physical();
    if l.onsets > 0 {
        for (r, obs) in recs.iter().enumerate() {
            x[frame_base + 3 * usize::from(l.frame) + r] = onset_guess(obs, spec.expected_noise);
        }
    }
    if l.frame {
        // Start the frame: the given guess, or the best rotation on a 10 deg
        // grid with the offset solved in closed form.
        let (psi0, ox0, oy0) = match spec.frame {
            Some(f) => (f.rotation, f.offset[0], f.offset[1]),
            None => {
                let (_, models) = problem.residuals(&x)?;
                let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
                for step in 0..36 {
                    let psi = (step as f64 * 10.0 - 180.0).to_radians();
                    let (mut sx, mut sy, mut cnt) = (0.0, 0.0, 0.0);
                    for (obs, (pos, _)) in recs.iter().zip(&models) {
                        for (m, pm) in obs.xy.iter().zip(pos) {
                            if !m[0].is_nan() && !m[1].is_nan() {
                                let q = rotate(psi, *pm);
                                sx += m[0] - q[0];
                                sy += m[1] - q[1];
                                cnt += 1.0;
                            }
                        }
                    }
                    let (ox, oy) = (sx / cnt, sy / cnt);
                    let mut ss = 0.0;
                    for (obs, (pos, _)) in recs.iter().zip(&models) {
                        for (m, pm) in obs.xy.iter().zip(pos) {
                            if !m[0].is_nan() && !m[1].is_nan() {
                                let q = rotate(psi, *pm);
                                ss += (m[0] - q[0] - ox).powi(2) + (m[1] - q[1] - oy).powi(2);
                            }
                        }
                    }
                    if ss < best.0 {
                        best = (ss, psi, ox, oy);
                    }
                }
                (best.1, best.2, best.3)
            }
        };
        x[frame_base] = psi0;
        x[frame_base + 1] = ox0;
        x[frame_base + 2] = oy0;
    }

    // Levenberg-Marquardt.
    let (mut r, mut models) = problem.residuals(&x)?;
    let mut cost = sum_sq(&r);
    let mut lambda = 1e-3;
    let mut converged = false;
    let mut iterations = 0;
    let mut jac = problem.jacobian(&x, &r, &models)?;
    for it in 0..spec.max_iterations {
        iterations = it + 1;
        let m = r.len();
        let mut a = vec![0.0; p * p];
        let mut g = vec![0.0; p];
        for i in 0..m {
            let row = &jac[i * p..(i + 1) * p];
            for u in 0..p {
                g[u] += row[u] * r[i];
                for v in 0..=u {
                    a[u * p + v] += row[u] * row[v];
                }
            }
        }
        for u in 0..p {
            for v in 0..u {
                a[v * p + u] = a[u * p + v];
            }
        }
        let mut accepted = false;
        for _ in 0..20 {
            let mut damped = a.clone();
            for u in 0..p {
                damped[u * p + u] += lambda * a[u * p + u].max(1e-300);
            }
            let Some(lf) = crate::linalg::cholesky(&damped, p) else {
                lambda *= 10.0;
                continue;
            };
            let mut step: Vec<f64> = g.iter().map(|v| -v).collect();
            crate::linalg::cholesky_solve(&lf, p, &mut step);
            let x_new: Vec<f64> = x.iter().zip(&step).map(|(a, b)| a + b).collect();
            match problem.residuals(&x_new) {
                Ok((r_new, models_new)) if sum_sq(&r_new) < cost => {
                    let rel = (cost - sum_sq(&r_new)) / cost.max(1e-300);
                    x = x_new;
                    r = r_new;
                    models = models_new;
                    cost = sum_sq(&r);
                    lambda = (lambda / 3.0).max(1e-12);
                    accepted = true;
                    if rel < 1e-10 {
                        converged = true;
                    }
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        if !accepted {
            // No decrease along any damped step: at a minimum to rounding.
            converged = true;
        }
        jac = problem.jacobian(&x, &r, &models)?;
        if converged {
            break;
        }
    }

    let chain = problem.chain_of(&x)?;
    let frame = problem.frame_of(&x);
    let onsets: Vec<f64> = (0..recs.len()).map(|ri| problem.onset_of(&x, ri)).collect();
    // The estimates: (name, value, index into x, fitted in its logarithm).
    let mut params: Vec<(String, f64, usize, bool)> = Vec::new();
    if l.n_damp == 1 {
        let s = x[0].exp();
        let equal = b0.iter().all(|&b| b == b0[0]);
        let (name, value) = if equal {
            ("damping", s * b0[0])
        } else {
            ("damping_scale", s)
        };
        params.push((name.into(), value, 0, true));
    } else {
        for k in 0..l.n_damp {
            params.push((format!("damping_{}", k + 1), x[k].exp(), k, true));
        }
    }
    let mut k = l.n_damp;
    if l.rate {
        params.push(("damping_rate".into(), x[k], k, false));
        k += 1;
    }
    if l.mass {
        params.push(("mass_scale".into(), x[k].exp(), k, true));
        k += 1;
    }
    if let (true, Some(sp)) = (l.stiff, nominal.springs()) {
        let s = x[k].exp();
        // One value when every sprung joint has the same nominal stiffness.
        let sprung: Vec<f64> = sp
            .stiffness()
            .iter()
            .copied()
            .filter(|&v| v > 0.0)
            .collect();
        let (name, value) = if sprung.iter().all(|&v| v == sprung[0]) {
            ("stiffness", s * sprung[0])
        } else {
            ("stiffness_scale", s)
        };
        params.push((name.into(), value, k, true));
    }
    if l.frame {
        for (j, name) in ["frame_rotation", "frame_x", "frame_y"].iter().enumerate() {
            params.push((name.to_string(), x[frame_base + j], frame_base + j, false));
        }
    }
    if l.onsets > 0 {
        let base = frame_base + 3 * usize::from(l.frame);
        for ri in 0..recs.len() {
            params.push((format!("onset_{ri}"), x[base + ri], base + ri, false));
        }
    }

    // Covariance, intervals and identifiability at the optimum
    // (intervals.rs).
    let m = r.len();
    let mut a = vec![0.0; p * p];
    for i in 0..m {
        let row = &jac[i * p..(i + 1) * p];
        for u in 0..p {
            for v in 0..p {
                a[u * p + v] += row[u] * row[v];
            }
        }
    }
    let dof = m.saturating_sub(p).max(1);
    let s2 = cost / dof as f64;
    let mut coordinate = vec![String::new(); p];
    for (name, _, k, log) in &params {
        coordinate[*k] = if *log {
            format!("ln {name}")
        } else {
            name.clone()
        };
    }
    let assessed = intervals::assess(&a, p, s2, &x, &coordinate);
    let cov = &assessed.covariance;
    let sd: Vec<f64> = (0..p)
        .map(|u| match assessed.identified[u] {
            true => cov[u * p + u].max(0.0).sqrt(),
            false => f64::INFINITY,
        })
        .collect();
    let mut correlation = vec![0.0; p * p];
    for u in 0..p {
        for v in 0..p {
            correlation[u * p + v] = cov[u * p + v] / (sd[u] * sd[v]);
        }
    }
    let tq = intervals::student_t_quantile(0.5 + 0.5 * spec.confidence, dof as f64);
    let estimates: Vec<Estimate> = (params.into_iter())
        .map(|(name, value, k, log)| {
            let (std_error, interval) = match (assessed.identified[k], log) {
                (false, _) => (f64::INFINITY, None),
                (true, true) => (
                    value * sd[k],
                    Some([value * (-tq * sd[k]).exp(), value * (tq * sd[k]).exp()]),
                ),
                (true, false) => (sd[k], Some([value - tq * sd[k], value + tq * sd[k]])),
            };
            Estimate {
                name,
                value,
                std_error,
                interval,
                identified: assessed.identified[k],
            }
        })
        .collect();
    // Per recording: RMS, lag-1 autocorrelation, overlay.
    let (psi, ox, oy) = frame;
    let mut predicted = Vec::new();
    let (mut rms_per_recording, mut autocorrelation) = (Vec::new(), Vec::new());
    let mut offset = 0;
    for (obs, (pos, _)) in recs.iter().zip(&models) {
        predicted.push(
            pos.iter()
                .map(|q| {
                    let q = rotate(psi, *q);
                    [q[0] + ox, q[1] + oy]
                })
                .collect::<Vec<_>>(),
        );
        let valid = obs
            .xy
            .iter()
            .filter(|m| !m[0].is_nan() && !m[1].is_nan())
            .count();
        let rr = &r[offset..offset + 2 * valid];
        offset += 2 * valid;
        rms_per_recording.push((sum_sq(rr) / rr.len().max(1) as f64).sqrt());
        let ac = |axis: usize| {
            let v: Vec<f64> = rr.iter().skip(axis).step_by(2).copied().collect();
            let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
            let den: f64 = v.iter().map(|a| (a - mean).powi(2)).sum();
            let num: f64 = v.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum();
            if den > 0.0 {
                num / den
            } else {
                0.0
            }
        };
        autocorrelation.push(0.5 * (ac(0) + ac(1)));
    }
    let rms = (cost / m.max(1) as f64).sqrt();
    let worst = std::iter::once(("residual RMS", rms))
        .chain(estimates.iter().map(|e| ("estimate", e.value)))
        .find(|(_, v)| !v.is_finite());
    if let Some((what, value)) = worst {
        return Err(Error::FitDiverged { what, value });
    }
    let mut warnings = Vec::new();
    if l.rate && x[l.n_damp] < 0.0 {
        warnings.push(format!(
            "the velocity-dependent damping went negative ({:.3e}; the model clamps it at 0): the recordings do not support it, fit without it",
            x[l.n_damp]
        ));
    }
    if !converged {
        warnings.push(format!(
            "the fit did not converge in {iterations} iterations"
        ));
    }
    if rms > 3.0 * spec.expected_noise {
        warnings.push(format!(
            "residual RMS {:.3} mm is {:.1} times the expected marker noise ({:.3} mm): the model does not fit the recordings (wrong number of links, torque, start or frame?)",
            rms * 1e3,
            rms / spec.expected_noise,
            spec.expected_noise * 1e3
        ));
    }
    for g in &assessed.unidentified {
        warnings.push(format!(
            "the recordings do not identify {} one by one (a flat direction of the fit: \
             eigenvalue ratio {:.1e}); see unidentified for the combinations they fix",
            g.parameters.join(", "),
            g.eigenvalue_ratio
        ));
    }
    for (i, a) in autocorrelation.iter().enumerate() {
        if *a > 0.5 {
            warnings.push(format!(
                "recording {i}: the residuals are systematic (lag-1 autocorrelation {a:.2}; white noise gives ~0): the model misses part of the motion"
            ));
        }
    }
    Ok(Fit {
        estimates,
        correlation,
        rms,
        rms_per_recording,
        autocorrelation,
        iterations,
        converged,
        chain,
        frame: FrameTransform::new(psi, [ox, oy]),
        onsets,
        predicted,
        warnings,
        confidence: spec.confidence,
        unidentified: assessed.unidentified,
    })
}
