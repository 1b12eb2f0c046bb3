//! The model of the recordings as a least-squares problem: the fitted
//! coordinates ([`Layout`]), the chain, frame, onsets and delay they stand
//! for, the residuals (measured minus predicted marker positions) and their
//! Jacobian.
//!
//! A marker position in the mocap frame is `R(psi) p(t) + o`, `p` the
//! model's TCP. The chain rests in its start until the motor acts: a
//! constant torque from the recording's onset `t0` plus the delay `d`; a
//! recorded command `u_k` stamped `c_k` (the torque clock) acts on
//! `[c_k + d, c_{k+1} + d)` of the mocap clock, from `max(t0, c_0 + d)` on
//! (torque samples are commands stamped with the sample times). The
//! physical coordinates' columns of the Jacobian are central differences
//! of whole simulations; the frame's and the onsets' are analytic
//! (`dp/dpsi = R'(psi) p`, `dp/dt0 = -R(psi) v`).

use super::{DampingFit, FitSpec, Observation, TorqueInput};
use crate::dynamics::kinematics::{tcp, tcp_velocity};
use crate::error::Result;
use crate::model::Chain;
use crate::simulator::{Simulator, SolverOptions};
use crate::state::State;

/// Model TCP positions and velocities at a recording's samples, m and m/s.
pub(super) type ModelSamples = (Vec<[f64; 2]>, Vec<[f64; 2]>);

/// The fitted coordinates, in this order: damping (`n_damp`, logarithms),
/// damping rate, mass scale (logarithm), stiffness scale (logarithm),
/// delay (s), frame (rotation rad, offset m), onsets (s).
pub(super) struct Layout {
    pub(super) n_damp: usize,
    pub(super) rate: bool,
    pub(super) mass: bool,
    pub(super) stiff: bool,
    pub(super) delay: bool,
    pub(super) frame: bool,
    pub(super) onsets: usize,
}

impl Layout {
    pub(super) fn of(nominal: &Chain, recs: &[Observation], spec: &FitSpec) -> Self {
        Self {
            n_damp: match spec.damping {
                DampingFit::Common => 1,
                DampingFit::PerJoint => nominal.links(),
                DampingFit::Fixed => 0,
            },
            rate: spec.damping_rate,
            mass: spec.mass_scale,
            stiff: spec.stiffness,
            delay: spec.fit_delay,
            frame: spec.fit_frame,
            onsets: if spec.fit_onset { recs.len() } else { 0 },
        }
    }
    /// The coordinates that need new simulations (finite differences).
    pub(super) fn physical(&self) -> usize {
        self.n_damp
            + usize::from(self.rate)
            + usize::from(self.mass)
            + usize::from(self.stiff)
            + usize::from(self.delay)
    }
    pub(super) fn frame_base(&self) -> usize {
        self.physical()
    }
    pub(super) fn onset_base(&self) -> usize {
        self.physical() + 3 * usize::from(self.frame)
    }
    pub(super) fn len(&self) -> usize {
        self.onset_base() + self.onsets
    }
    fn rate_index(&self) -> usize {
        self.n_damp
    }
    fn delay_index(&self) -> usize {
        self.physical() - 1
    }
}

/// One fitted coordinate as a named parameter.
#[derive(Debug, Clone)]
pub(super) struct Coordinate {
    /// The estimate's name.
    pub(super) name: String,
    /// Whether the coordinate is the parameter's logarithm (value =
    /// `scale exp(x)`), else the value itself.
    pub(super) log: bool,
    /// The value at `x = 0` of a logarithmic coordinate (1 otherwise).
    pub(super) scale: f64,
}

impl Coordinate {
    /// The parameter's value at coordinate `x`.
    pub(super) fn value(&self, x: f64) -> f64 {
        if self.log {
            self.scale * x.exp()
        } else {
            x
        }
    }
    /// The coordinate of the value `v` (a logarithm's of `v <= 0` is -inf).
    pub(super) fn coordinate(&self, v: f64) -> f64 {
        if self.log {
            (v / self.scale).ln()
        } else {
            v
        }
    }
}

pub(super) struct Problem<'a> {
    pub(super) nominal: &'a Chain,
    pub(super) start: &'a State,
    pub(super) recs: &'a [Observation],
    pub(super) spec: &'a FitSpec,
    pub(super) layout: Layout,
    pub(super) fixed_frame: (f64, f64, f64),
    pub(super) fixed_onsets: Vec<f64>,
}

impl<'a> Problem<'a> {
    pub(super) fn new(
        nominal: &'a Chain,
        start: &'a State,
        recs: &'a [Observation],
        spec: &'a FitSpec,
    ) -> Self {
        Self {
            nominal,
            start,
            recs,
            spec,
            layout: Layout::of(nominal, recs, spec),
            fixed_frame: spec
                .frame
                .map_or((0.0, 0.0, 0.0), |f| (f.rotation, f.offset[0], f.offset[1])),
            // Commands carry their own times: the chain rests until the first acts.
            fixed_onsets: (recs.iter())
                .map(|o| match o.torque {
                    TorqueInput::Commands { .. } => f64::NEG_INFINITY,
                    _ => o.t[0],
                })
                .collect(),
        }
    }

    /// The coordinates' names and scales, in the layout's order.
    pub(super) fn coordinates(&self) -> Vec<Coordinate> {
        let l = &self.layout;
        let lin = |name: String| Coordinate {
            name,
            log: false,
            scale: 1.0,
        };
        let mut c = Vec::with_capacity(l.len());
        let b0 = self.nominal.damping();
        if l.n_damp == 1 {
            let equal = b0.iter().all(|&b| b == b0[0]);
            c.push(Coordinate {
                name: if equal { "damping" } else { "damping_scale" }.into(),
                log: true,
                scale: if equal { b0[0] } else { 1.0 },
            });
        } else {
            for k in 0..l.n_damp {
                c.push(Coordinate {
                    name: format!("damping_{}", k + 1),
                    log: true,
                    scale: 1.0,
                });
            }
        }
        if l.rate {
            c.push(lin("damping_rate".into()));
        }
        if l.mass {
            c.push(Coordinate {
                name: "mass_scale".into(),
                log: true,
                scale: 1.0,
            });
        }
        if l.stiff {
            // One value when every sprung joint has the same nominal stiffness.
            let sprung: Vec<f64> = (self.nominal.springs().iter())
                .flat_map(|sp| sp.stiffness().iter().copied())
                .filter(|&v| v > 0.0)
                .collect();
            let equal = sprung.iter().all(|&v| v == sprung[0]);
            c.push(Coordinate {
                name: if equal {
                    "stiffness"
                } else {
                    "stiffness_scale"
                }
                .into(),
                log: true,
                scale: if equal { sprung[0] } else { 1.0 },
            });
        }
        if l.delay {
            c.push(lin("delay".into()));
        }
        if l.frame {
            for name in ["frame_rotation", "frame_x", "frame_y"] {
                c.push(lin(name.into()));
            }
        }
        for r in 0..l.onsets {
            c.push(lin(format!("onset_{r}")));
        }
        c
    }

    pub(super) fn chain_of(&self, x: &[f64]) -> Result<Chain> {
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

    /// The damping rate's coordinate, if fitted.
    pub(super) fn rate_of(&self, x: &[f64]) -> Option<f64> {
        self.layout.rate.then(|| x[self.layout.rate_index()])
    }

    pub(super) fn delay_of(&self, x: &[f64]) -> f64 {
        if self.layout.delay {
            x[self.layout.delay_index()]
        } else {
            self.spec.delay
        }
    }

    pub(super) fn frame_of(&self, x: &[f64]) -> (f64, f64, f64) {
        if self.layout.frame {
            let k = self.layout.frame_base();
            (x[k], x[k + 1], x[k + 2])
        } else {
            self.fixed_frame
        }
    }

    pub(super) fn onset_of(&self, x: &[f64], r: usize) -> f64 {
        if self.layout.onsets > 0 {
            x[self.layout.onset_base() + r]
        } else {
            self.fixed_onsets[r]
        }
    }

    /// When the motor acts in recording `r` (the recording's clock, s): its
    /// onset, or when its first command acts.
    pub(super) fn acts_at(&self, x: &[f64], r: usize) -> f64 {
        let t0 = self.onset_of(x, r);
        match &self.recs[r].torque {
            TorqueInput::Commands { t, .. } => t0.max(t[0] + self.delay_of(x)),
            _ => t0,
        }
    }

    /// Residuals (measured - predicted, x and y of every valid sample), and
    /// the model positions/velocities per recording.
    pub(super) fn residuals(&self, x: &[f64]) -> Result<(Vec<f64>, Vec<ModelSamples>)> {
        let chain = self.chain_of(x)?;
        let (psi, ox, oy) = self.frame_of(x);
        let delay = self.delay_of(x);
        let mut r = Vec::new();
        let mut models = Vec::with_capacity(self.recs.len());
        for (ri, obs) in self.recs.iter().enumerate() {
            let t0 = self.onset_of(x, ri);
            let (pos, vel) = simulate_at(&chain, self.start, obs, t0, delay, &self.spec.solver)?;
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

    /// The Jacobian of the residuals (row-major, m x p); the columns of
    /// `fixed` coordinates are left zero (no simulations for them).
    pub(super) fn jacobian(
        &self,
        x: &[f64],
        r0: &[f64],
        models: &[ModelSamples],
        fixed: &[bool],
    ) -> Result<Vec<f64>> {
        let l = &self.layout;
        let p = l.len();
        let m = r0.len();
        let mut j = vec![0.0; m * p];
        // Physical parameters: central differences of whole simulations.
        for k in (0..l.physical()).filter(|&k| !fixed[k]) {
            let rate = l.rate && k == l.rate_index();
            // 1e-4 in a logarithm, or of the delay in s (a tenth of a
            // millisecond moves the torque's switches smoothly).
            let h = if rate {
                1e-3 * x[k].abs().max(1e-7)
            } else {
                1e-4
            };
            let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
            xp[k] += h;
            xm[k] -= h;
            if rate {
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
        let base = l.frame_base();
        let mut row = 0;
        for (ri, obs) in self.recs.iter().enumerate() {
            let (pos, vel) = &models[ri];
            for (i, mp) in obs.xy.iter().enumerate() {
                if mp[0].is_nan() || mp[1].is_nan() {
                    continue;
                }
                let pm = pos[i];
                if l.frame {
                    // d(-R p)/dpsi = -R' p, R' = [[-s, -c], [c, -s]].
                    j[row * p + base] = -(-s * pm[0] - c * pm[1]);
                    j[(row + 1) * p + base] = -(c * pm[0] - s * pm[1]);
                    j[row * p + base + 1] = -1.0;
                    j[(row + 1) * p + base + 2] = -1.0;
                }
                if l.onsets > 0 {
                    let k = l.onset_base() + ri;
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

/// The torque commands of a recording: (times on the torque clock, values).
fn commands(obs: &Observation) -> Option<(&[f64], &[f64])> {
    match &obs.torque {
        TorqueInput::Constant(_) => None,
        TorqueInput::Samples(v) => Some((&obs.t, v)),
        TorqueInput::Commands { t, tau } => Some((t, tau)),
    }
}

/// Model TCP positions and velocities at the recording's times: at rest
/// until the torque acts (onset `t0`, delay `delay`, s; module docs).
pub(super) fn simulate_at(
    chain: &Chain,
    start: &State,
    obs: &Observation,
    t0: f64,
    delay: f64,
    solver: &SolverOptions,
) -> Result<ModelSamples> {
    let n = chain.links();
    let p_rest = tcp(chain, &start.theta);
    let frames = obs.t.len();
    let (mut pos, mut vel) = (Vec::with_capacity(frames), Vec::with_capacity(frames));
    let cmds = commands(obs);
    // When the motor acts (mocap clock), and the command then in force.
    let (rest_end, mut k, tau0) = match (&obs.torque, cmds) {
        (TorqueInput::Constant(tau), _) => (t0 + delay, 0, *tau),
        (_, Some((c, u))) => {
            let rest_end = t0.max(c[0] + delay);
            let k = c.partition_point(|&ck| ck + delay <= rest_end).max(1) - 1;
            (rest_end, k, u[k])
        }
        (_, None) => unreachable!("commands of a non-constant torque"),
    };
    let s_end = obs.t.last().copied().unwrap_or(rest_end) - rest_end;
    if s_end <= 0.0 {
        return Ok((vec![p_rest; frames], vec![[0.0; 2]; frames]));
    }
    let mut sim = Simulator::new(chain.clone(), start, tau0, solver)?;
    for &t in &obs.t {
        let s = t - rest_end;
        if s <= 0.0 {
            pos.push(p_rest);
            vel.push([0.0; 2]);
            continue;
        }
        // The switches of the torque up to s: landed on exactly.
        let mut limit = s_end;
        if let Some((c, u)) = cmds {
            while k + 1 < c.len() && c[k + 1] + delay - rest_end <= s {
                k += 1;
                sim.advance_to(c[k] + delay - rest_end)?;
                sim.set_torque(u[k])?;
            }
            if k + 1 < c.len() {
                limit = c[k + 1] + delay - rest_end;
            }
        }
        while sim.t() < s {
            sim.step(limit)?;
        }
        let (c, y) = sim.dense_view(s);
        pos.push(tcp(c, &y[..n]));
        vel.push(tcp_velocity(c, &y[..n], &y[n..]));
    }
    Ok((pos, vel))
}

pub(super) fn rotate(psi: f64, p: [f64; 2]) -> [f64; 2] {
    let (s, c) = psi.sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1]]
}
