//! A plausibility monitor for a loop on a real plant: the measured TCP
//! against the model's prediction under the commanded torque.
//!
//! The model (the nominal chain that planned the run) is integrated
//! alongside the plant, from the same start, under the torques the loop
//! commands, applied as the loop applies them ([`Actuation::segments`]).
//! Beside it run *sensitivity models*: the nominal chain with one parameter
//! raised by the stated relative error `e` (each mass, each joint damping,
//! and the motor's torque gain; for chains longer than
//! [`MAX_SINGLE_PARAMETERS`] links the masses and the dampings in
//! [`PARAMETER_BLOCKS`] contiguous blocks each). At a tick at time `t` the
//! bound on the distance of the measured TCP from the model's is
//!
//! ```text
//! B(t) = factor * sum_i |p_i(t) - p_0(t)|     (parameter error)
//!      + |v_0(t)| * timing                     (latency of frame and command)
//!      + floor + 3 sqrt(2) (sigma_rel |p_0(t)| + sigma_abs)   (measurement)
//! ```
//!
//! The first term is the first-order worst case over the box of parameter
//! errors `|dtheta_i| <= e |theta_i|`: to first order the TCP moves by
//! `sum_i dp/dtheta_i dtheta_i`, whose length is at most
//! `sum_i |dp/dtheta_i| e |theta_i| ~ sum_i |p_i - p_0|` (triangle
//! inequality); `factor` (default 3) covers the second-order terms as the
//! paths part. The second is the model TCP's speed (from its last two
//! ticks) times the timing uncertainty between the plant and the model (the
//! measurement's age plus the command's transit; default one period). The
//! third is a floor plus three standard deviations of the measurement noise
//! per axis, summed over the two axes. The monitor *trips* when the measured
//! TCP is farther than `B` from the model's for `trip_ticks` consecutive
//! ticks (default 5): a wrong body, a slipped marker, a stuck motor, or a
//! model wrong by far more than the stated error.

use super::spec::invalid;
use super::Actuation;
use crate::dynamics::kinematics::tcp;
use crate::error::Result;
use crate::model::Chain;
use crate::simulator::{Simulator, SolverOptions};
use crate::state::State;

/// Chains up to this many links get one sensitivity model per mass and per
/// damping; longer ones get [`PARAMETER_BLOCKS`] blocks of each.
pub const MAX_SINGLE_PARAMETERS: usize = 8;
/// Contiguous blocks of masses (and of dampings) on a long chain.
pub const PARAMETER_BLOCKS: usize = 4;
/// The loosest tolerance the models run at (rtol = atol): their integration
/// error stays far below the millimetre bounds.
pub const MONITOR_TOLERANCE: f64 = 1e-7;

/// Options of a [`PlausibilityMonitor`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MonitorSpec {
    /// Relative error of every model parameter (masses, dampings, torque
    /// gain) the plant may have: the paper's 5 %.
    pub param_error: f64,
    /// Safety factor on the first-order parameter term.
    pub factor: f64,
    /// Timing uncertainty between plant and model, s.
    pub timing: f64,
    /// Smallest bound, m.
    pub floor: f64,
    /// Relative measurement noise (standard deviation per coordinate).
    pub measurement_noise: f64,
    /// Absolute measurement noise, m per axis.
    pub measurement_noise_abs: f64,
    /// Consecutive ticks beyond the bound that trip the monitor.
    pub trip_ticks: u32,
}

impl Default for MonitorSpec {
    fn default() -> Self {
        Self {
            param_error: 0.05,
            factor: 3.0,
            timing: 4e-3,
            floor: 5e-3,
            measurement_noise: 0.0,
            measurement_noise_abs: 0.0,
            trip_ticks: 5,
        }
    }
}

impl MonitorSpec {
    /// Check the values, naming the bad one.
    pub fn validate(&self) -> Result<()> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        let s = self;
        if !(0.0..1.0).contains(&s.param_error) {
            invalid(
                "param_error",
                s.param_error,
                "must lie in [0, 1) (relative)",
            )?;
        }
        if !positive(s.factor) {
            invalid("factor", s.factor, "must be positive and finite")?;
        }
        if !non_negative(s.timing) {
            invalid(
                "timing",
                s.timing,
                "must be non-negative and finite (a duration)",
            )?;
        }
        if !positive(s.floor) {
            invalid("floor", s.floor, "must be positive and finite (m)")?;
        }
        if !non_negative(s.measurement_noise) {
            let why = "must be non-negative and finite (relative)";
            invalid("measurement_noise", s.measurement_noise, why)?;
        }
        if !non_negative(s.measurement_noise_abs) {
            let why = "must be non-negative and finite (m)";
            invalid("measurement_noise_abs", s.measurement_noise_abs, why)?;
        }
        if self.trip_ticks == 0 {
            invalid("trip_ticks", 0.0, "must be at least 1")?;
        }
        Ok(())
    }
}

/// What the monitor saw at a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// Time, s.
    pub t: f64,
    /// Distance of the measured TCP from the model's, m.
    pub deviation: f64,
    /// The bound `B(t)`, m.
    pub bound: f64,
    /// Consecutive ticks beyond the bound, this one included.
    pub over: u32,
    /// Whether `over` reached the spec's `trip_ticks`.
    pub tripped: bool,
}

/// One model: the chain integrated under `gain` times the commanded torque.
struct Model {
    sim: Simulator,
    gain: f64,
}

impl Model {
    /// The TCP now, m.
    fn tip(&self) -> [f64; 2] {
        let c = self.sim.chain();
        tcp(c, &self.sim.y()[..c.links()])
    }
}

/// The monitor (module docs). Feed it every tick: [`Self::observe`] with the
/// measurement, then [`Self::command`] with the torque sent.
pub struct PlausibilityMonitor {
    spec: MonitorSpec,
    models: Vec<Model>,
    /// The commanded torque from now on: (until, torque), the last held.
    segments: [(f64, f64); 2],
    prev: Option<(f64, [f64; 2])>,
    over: u32,
    peak: f64,
}

impl std::fmt::Debug for PlausibilityMonitor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlausibilityMonitor")
            .field("spec", &self.spec)
            .field("models", &self.models.len())
            .field("over", &self.over)
            .field("peak", &self.peak)
            .finish()
    }
}

/// Contiguous index blocks covering `0..n`: one index each up to
/// [`MAX_SINGLE_PARAMETERS`], else [`PARAMETER_BLOCKS`] blocks.
fn blocks(n: usize) -> Vec<std::ops::Range<usize>> {
    if n <= MAX_SINGLE_PARAMETERS {
        (0..n).map(|i| i..i + 1).collect()
    } else {
        let k = PARAMETER_BLOCKS;
        (0..k).map(|b| b * n / k..(b + 1) * n / k).collect()
    }
}

impl PlausibilityMonitor {
    /// The monitor of `model` starting at `start` at time 0 under torque
    /// `tau0` until the first [`Self::command`], integrated with `solver` at no tighter
    /// than [`MONITOR_TOLERANCE`].
    pub fn new(
        model: &Chain,
        start: &State,
        tau0: f64,
        spec: &MonitorSpec,
        solver: &SolverOptions,
    ) -> Result<Self> {
        spec.validate()?;
        let mut opts = *solver;
        opts.tol.rtol = opts.tol.rtol.max(MONITOR_TOLERANCE);
        opts.tol.atol = opts.tol.atol.max(MONITOR_TOLERANCE);
        let e = spec.param_error;
        let mut chains = vec![(model.clone(), 1.0)];
        if e > 0.0 {
            let scaled = |v: &[f64], r: &std::ops::Range<usize>| -> Vec<f64> {
                v.iter()
                    .enumerate()
                    .map(|(i, &x)| if r.contains(&i) { x * (1.0 + e) } else { x })
                    .collect()
            };
            for r in blocks(model.links()) {
                chains.push((model.with_masses(&scaled(model.masses(), &r))?, 1.0));
                if model.damping()[r.clone()].iter().any(|&b| b != 0.0) {
                    chains.push((model.with_damping(&scaled(model.damping(), &r))?, 1.0));
                }
            }
            chains.push((model.clone(), 1.0 + e));
        }
        let models = chains
            .into_iter()
            .map(|(c, gain)| {
                Ok(Model {
                    sim: Simulator::new(c, start, gain * tau0, &opts)?,
                    gain,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            spec: *spec,
            models,
            segments: [(f64::INFINITY, tau0); 2],
            prev: None,
            over: 0,
            peak: 0.0,
        })
    }

    /// Number of models (the nominal one and the sensitivity models).
    pub fn models(&self) -> usize {
        self.models.len()
    }

    /// The largest `deviation / bound` seen so far.
    pub fn peak_ratio(&self) -> f64 {
        self.peak
    }

    /// Advances the models to `t` (s) under the torque in force; a time
    /// they have passed leaves them where they are.
    fn advance(&mut self, t: f64) -> Result<()> {
        let [(end_first, first), (_, then)] = self.segments;
        for m in &mut self.models {
            if m.sim.t() < end_first.min(t) {
                m.sim.set_torque(m.gain * first)?;
                m.sim.advance_to(end_first.min(t))?;
            }
            if m.sim.t() < t {
                m.sim.set_torque(m.gain * then)?;
                m.sim.advance_to(t)?;
            }
        }
        Ok(())
    }

    /// Advances the models to `t` under the torque in force and compares
    /// `measured` (the TCP, model frame, m) with the model's TCP. Call it
    /// with fresh measurements only: a measurement older than the models
    /// is compared with them where they are.
    pub fn observe(&mut self, t: f64, measured: [f64; 2]) -> Result<Verdict> {
        self.advance(t)?;
        let dist = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        let p0 = self.models[0].tip();
        let parameters: f64 = self.models[1..].iter().map(|m| dist(m.tip(), p0)).sum();
        let s = &self.spec;
        let speed = match self.prev {
            Some((tp, pp)) if t > tp => dist(p0, pp) / (t - tp),
            _ => 0.0,
        };
        let r0 = p0[0].hypot(p0[1]);
        let noise =
            3.0 * std::f64::consts::SQRT_2 * (s.measurement_noise * r0 + s.measurement_noise_abs);
        let bound = s.factor * parameters + speed * s.timing + s.floor + noise;
        let deviation = dist(measured, p0);
        self.prev = Some((t, p0));
        self.over = if deviation > bound { self.over + 1 } else { 0 };
        self.peak = self.peak.max(deviation / bound);
        Ok(Verdict {
            t,
            deviation,
            bound,
            over: self.over,
            tripped: self.over >= s.trip_ticks,
        })
    }

    /// The torque the loop commanded at `t`, applied as `actuation` applies
    /// it (see [`Actuation::segments`]); it holds until the next command.
    /// The models run to `t` under the torque before.
    pub fn command(
        &mut self,
        t: f64,
        command: f64,
        actuation: Actuation,
        feed_forward: f64,
        tau_max: f64,
        rate: f64,
    ) -> Result<()> {
        self.advance(t)?;
        self.segments = actuation.segments(t, command, feed_forward, tau_max, rate);
        Ok(())
    }
}
