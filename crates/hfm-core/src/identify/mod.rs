//! Identification of the damping (and, optionally, masses, a
//! velocity-dependent damping, the joint springs and a delay) from recorded
//! TCP positions (paper Sec. VI: "applying known torques into the system,
//! recording the TCP trajectory and performing curve fitting with
//! simulations results").
//!
//! The model of a recording (`model.rs`): the chain at rest in `start` until
//! the motor acts (a constant torque from the recording's onset, recorded
//! commands from their times, both plus the delay), a marker position in
//! the motion-capture frame `R(psi) p_model(t) + o`. The residuals are
//! measured minus predicted positions (x, y) of every valid sample; missing
//! samples (NaN) are skipped. The fit (`lm.rs`) is Levenberg-Marquardt with
//! bounds and, optionally, Huber's loss ([`robust`]). Damping, masses and
//! stiffness are fitted in logarithms (positive, and relative steps).
//! Standard errors, intervals and correlations come from the Jacobian at
//! the optimum ([`intervals`]), profile-likelihood intervals of the damping
//! on request (`profile.rs`).

use crate::error::{Error, Result};
use crate::frame::FrameTransform;
use crate::model::Chain;
use crate::simulator::SolverOptions;
use crate::state::State;

mod assemble;
pub mod diagnostics;
pub mod intervals;
mod lm;
mod model;
mod profile;
pub mod report;
pub mod robust;
pub mod selection;
mod start;
mod synthetic;
pub mod validation;

pub use synthetic::{synthetic_recording, SyntheticRecording};

/// The motor torque of a recording.
#[derive(Debug, Clone, PartialEq)]
pub enum TorqueInput {
    /// A constant torque from the onset on, N m.
    Constant(f64),
    /// The torque at each sample time (recording time), held until the next, N m.
    Samples(Vec<f64>),
    /// Commands stamped on the torque's own clock (e.g. the rig host's):
    /// `tau[k]` (N m) from `t[k]` (s, increasing) plus the delay
    /// ([`FitSpec::delay`]) on the recording's clock until the next.
    Commands {
        /// Command times, s (the torque clock).
        t: Vec<f64>,
        /// Torques, N m.
        tau: Vec<f64>,
    },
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

/// The loss of the residuals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Loss {
    /// Least squares.
    #[default]
    Squares,
    /// Huber's loss ([`robust`]): residuals beyond a threshold count
    /// linearly, so that outliers (a swapped marker) do not bend the fit.
    Huber,
}

/// Bounds on a fitted parameter, in the units of its estimate (SI; rad for
/// the frame rotation); `lower == upper` fixes it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Bound {
    /// The estimate's name ([`Estimate::name`], e.g. `damping`, `delay`).
    pub name: String,
    /// Lower bound (may be -inf).
    pub lower: f64,
    /// Upper bound (may be inf).
    pub upper: f64,
}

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
#[derive(Debug, Clone, PartialEq)]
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
    /// Fit each recording's torque onset; otherwise it is the first sample
    /// time (recorded commands: their own times).
    pub fit_onset: bool,
    /// The delay from the torque's clock to the recording's, s: the given
    /// value, or the start value when fitted (`model.rs`).
    pub delay: f64,
    /// Fit the delay (one for all recordings).
    pub fit_delay: bool,
    /// Bounds on fitted parameters, by name.
    pub bounds: Vec<Bound>,
    /// The loss: least squares or Huber's.
    pub loss: Loss,
    /// Huber's threshold in robust standard deviations of the residuals
    /// ([`robust`]).
    pub huber_threshold: f64,
    /// Also find the profile-likelihood interval of every damping
    /// parameter (`profile.rs`).
    pub profile: bool,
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
            delay: 0.0,
            fit_delay: false,
            bounds: Vec::new(),
            loss: Loss::Squares,
            huber_threshold: robust::DEFAULT_HUBER_THRESHOLD,
            profile: false,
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
        if !self.delay.is_finite() {
            return Err(Error::InvalidOption {
                field: "delay",
                value: self.delay,
                requirement: "must be finite (s)",
            });
        }
        if !(self.huber_threshold.is_finite() && self.huber_threshold > 0.0) {
            return Err(Error::InvalidOption {
                field: "huber_threshold",
                value: self.huber_threshold,
                requirement: "must be positive and finite (robust standard deviations)",
            });
        }
        for b in &self.bounds {
            if b.lower.is_nan() || b.upper.is_nan() || b.lower > b.upper {
                return Err(Error::Bound(format!(
                    "{}: lower {} above upper {} (or not a number)",
                    b.name, b.lower, b.upper
                )));
            }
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
    /// Whether it ended on one of its bounds ([`FitSpec::bounds`]; its
    /// interval is then cut at the bound).
    pub at_bound: bool,
    /// The profile-likelihood interval at the same level, same units
    /// ([`FitSpec::profile`]: the damping parameters; an open side is
    /// infinite, `null` in JSON).
    pub profile: Option<[f64; 2]>,
}

/// One iteration of the optimisation.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TraceStep {
    /// Iteration (0: the start values).
    pub iteration: usize,
    /// The cost (sum of squares, or Huber's).
    pub cost: f64,
    /// RMS of the residuals per axis, m.
    pub rms: f64,
    /// Marquardt's damping parameter after it.
    pub lambda: f64,
    /// The estimates' values, in [`Fit::estimates`]' order and units.
    pub values: Vec<f64>,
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
    /// The fitted (or given) delay, s.
    pub delay: f64,
    /// The iterations, from the start values on (with Huber's loss, the
    /// least-squares start and each robust pass, iterations numbered on).
    pub trace: Vec<TraceStep>,
    /// The robust fit's scale and outliers (Huber's loss).
    pub robust: Option<robust::Robust>,
}

impl Fit {
    /// Whether the fit failed: it did not converge and its residual RMS
    /// exceeds [`FAIL_RATIO`] times the expected noise (m).
    pub fn failed(&self, expected_noise: f64) -> bool {
        !self.converged && self.rms_fitted() > FAIL_RATIO * expected_noise
    }

    /// The RMS the fit is judged by (m): of every sample, or of the
    /// inliers of a robust fit.
    pub fn rms_fitted(&self) -> f64 {
        self.robust.as_ref().map_or(self.rms, |r| r.rms_inliers)
    }
}

/// Check the recordings: lengths, finite positions, torque sizes, times.
fn check_recordings(recs: &[Observation]) -> Result<()> {
    if recs.is_empty() {
        return Err(Error::InvalidOption {
            field: "recordings",
            value: 0.0,
            requirement: "at least one recording is needed",
        });
    }
    let increasing = |t: &[f64]| {
        t.windows(2)
            .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    };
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
        match &obs.torque {
            TorqueInput::Constant(_) => {}
            TorqueInput::Samples(v) if v.len() != obs.t.len() => {
                return Err(Error::SizeMismatch {
                    field: "torque",
                    got: v.len(),
                    expected: obs.t.len(),
                });
            }
            TorqueInput::Samples(_) => {}
            TorqueInput::Commands { t, tau } => {
                if t.is_empty() || t.len() != tau.len() {
                    return Err(Error::SizeMismatch {
                        field: "torque commands",
                        got: tau.len(),
                        expected: t.len().max(1),
                    });
                }
                if let Some(i) = increasing(t) {
                    return Err(Error::InvalidOption {
                        field: "command times",
                        value: t[i + 1],
                        requirement: "command times must increase",
                    });
                }
                if let Some(v) = t.iter().chain(tau).find(|v| !v.is_finite()) {
                    return Err(Error::InvalidOption {
                        field: "torque commands",
                        value: *v,
                        requirement: "command times and torques must be finite",
                    });
                }
            }
        }
        if let Some(i) = increasing(&obs.t) {
            return Err(Error::InvalidOption {
                field: "t",
                value: obs.t[i + 1],
                requirement: "sample times must increase",
            });
        }
    }
    Ok(())
}

/// The names of the parameters `spec` fits of `nominal` to `recs`, in
/// the order of [`Fit::estimates`] (to check bounds before a fit).
pub fn parameter_names(nominal: &Chain, recs: &[Observation], spec: &FitSpec) -> Vec<String> {
    let start = State::straight(nominal.links(), 0.0);
    let problem = model::Problem::new(nominal, &start, recs, spec);
    problem.coordinates().into_iter().map(|c| c.name).collect()
}

/// `spec` without the bounds on parameters that `nominal` and `recs` do
/// not have (a fold of cross-validation has fewer onsets, another number
/// of links other joints).
pub(crate) fn spec_for(nominal: &Chain, recs: &[Observation], spec: &FitSpec) -> FitSpec {
    let names = parameter_names(nominal, recs, spec);
    FitSpec {
        bounds: (spec.bounds.iter())
            .filter(|b| names.contains(&b.name))
            .cloned()
            .collect(),
        ..spec.clone()
    }
}

/// Fit `spec`'s parameters of `nominal` (started from `start`) to the recordings.
pub fn identify(
    nominal: &Chain,
    start: &State,
    recs: &[Observation],
    spec: &FitSpec,
) -> Result<Fit> {
    spec.validate()?;
    check_recordings(recs)?;
    if spec.fit_delay
        && spec.fit_onset
        && recs
            .iter()
            .all(|r| matches!(r.torque, TorqueInput::Constant(_)))
    {
        return Err(Error::InvalidOption {
            field: "fit_delay",
            value: 1.0,
            requirement: "a delay of constant torques is their onsets: fit it with recorded \
                          torques, or fix the onsets",
        });
    }
    let problem = model::Problem::new(nominal, start, recs, spec);
    let l = &problem.layout;
    let p = l.len();
    let b0 = nominal.damping();
    if l.n_damp == 1 && b0.iter().any(|&b| b <= 0.0) {
        return Err(Error::InvalidOption {
            field: "damping",
            value: b0.iter().copied().fold(f64::INFINITY, f64::min),
            requirement: "the start values of a fitted damping must be positive",
        });
    }
    if l.stiff && nominal.springs().is_none() {
        return Err(Error::InvalidOption {
            field: "stiffness",
            value: 0.0,
            requirement: "fitting the stiffness needs the chain's springs as start values \
                          (give a positive stiffness)",
        });
    }
    let coords = problem.coordinates();
    let (lower, upper) = assemble::bounds(&spec.bounds, &coords)?;
    // Start values: the nominal chain, the onsets' guesses, then the frame.
    let mut x = vec![0.0; p];
    if l.n_damp > 1 {
        for k in 0..l.n_damp {
            x[k] = b0[k].max(1e-12).ln();
        }
    }
    if l.delay {
        x[l.physical() - 1] = spec.delay;
    }
    if l.onsets > 0 {
        for (r, obs) in recs.iter().enumerate() {
            x[l.onset_base() + r] = start::onset_guess(obs, spec.expected_noise);
        }
    }
    if l.frame {
        let (psi0, ox0, oy0) = match spec.frame {
            Some(f) => (f.rotation, f.offset[0], f.offset[1]),
            None => {
                let (_, models) = problem.residuals(&x)?;
                start::frame_on_grid(recs, &models)
            }
        };
        let k = l.frame_base();
        x[k..k + 3].copy_from_slice(&[psi0, ox0, oy0]);
    }
    for u in 0..p {
        x[u] = x[u].clamp(lower[u], upper[u]);
    }
    let mut options = lm::Options {
        max_iterations: spec.max_iterations,
        lower: &lower,
        upper: &upper,
        huber: None,
        trace: true,
    };
    let mut sol = lm::minimize(&problem, x, &options)?;
    let mut trace = sol.trace.clone();
    let mut threshold = None;
    if spec.loss == Loss::Huber {
        // Passes of Huber's fit, the threshold from the last pass's
        // residuals, until it settles (5 %) or after three passes.
        for _ in 0..3 {
            let k = spec.huber_threshold * robust::scale(&sol.r);
            if k <= 0.0 {
                break;
            }
            let settled = threshold.is_some_and(|t: f64| (k / t - 1.0).abs() < 0.05);
            threshold = Some(k);
            if settled {
                break;
            }
            options.huber = Some(k);
            let done = trace.last().map_or(0, |s| s.iteration);
            sol = lm::minimize(&problem, sol.x, &options)?;
            trace.extend(sol.trace.iter().skip(1).map(|s| lm::Iterate {
                iteration: done + s.iteration,
                ..s.clone()
            }));
        }
    }
    sol.trace = trace;
    assemble::fit(&problem, &coords, sol, &options, threshold)
}
