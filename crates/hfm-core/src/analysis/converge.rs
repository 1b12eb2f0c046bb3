//! The rope limit (paper Sec. VI: "at the limit of N -> infinity we arrive at
//! the same physical model"): one rope of given length and mass split into N
//! equal links, and how its TCP path converges in N.
//!
//! **Damping rule.** A continuous rope dissipating `c kappa_dot^2` per unit
//! length (bending rate `kappa_dot`, `c` in N m^2 s/rad) splits into joints
//! `ds = L / N` apart with relative rates `dq = kappa_dot ds`; matching the
//! power `sum b dq^2 = sum c (dq / ds)^2 ds` gives `b = c / ds = c N / L` per
//! inner joint. The base joint is the motor shaft: its damping is the
//! bearing's, the same for every N.
//!
//! **Bending stiffness.** A rope of bending stiffness `EI` (N m^2) stores
//! `1/2 EI kappa^2` per unit length. The same split, with the discrete
//! curvature `kappa = dq / ds` at each inner joint, stores `1/2 (EI / ds)
//! dq^2`: a torsional spring `k = EI / ds = EI N / L` per inner joint, the
//! pseudo-rigid-body model of a planar elastic rod. The planar discrete
//! elastic rod of Bergou et al. (*ACM Trans. Graph.* 27, 2008) has the same
//! energy with `kappa = 2 tan(dq / 2) / ds`; the two agree to `dq^2 / 12`
//! relative (1 % at `dq` = 0.35 rad) and the same as `N` grows, since `dq`
//! falls as `1 / N`. hfm's springs are linear in the joint angle, so it takes
//! the first. The base joint has no spring: the motor shaft turns freely.

use super::geometry::polyline_distance;
use crate::error::{Error, Result};
use crate::model::{Chain, ChainParams};
use crate::run::{run_chain, Scenario, Stop};
use crate::simulator::SolverOptions;
use crate::state::State;

/// The default splits of a convergence study (`hfm converge`).
pub const DEFAULT_SPLITS: &[usize] = &[2, 3, 5, 10, 20, 50, 100];
/// The default torque of a convergence study, N m.
pub const DEFAULT_TORQUE: f64 = 0.05;
/// The default duration of a convergence study, s.
pub const DEFAULT_DURATION: f64 = 0.3;
/// The default sample interval of a convergence study, s.
pub const DEFAULT_INTERVAL: f64 = 1e-3;
/// The default tolerances of a convergence study (rtol = atol): the rope at
/// N = 100 is then within 5e-6 m of a 100 times tighter run.
pub const DEFAULT_TOL: f64 = 1e-7;

/// A rope to be split into links.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Rope {
    /// Total length, m.
    pub length: f64,
    /// Total mass, kg.
    pub mass: f64,
    /// Bending dissipation `c`, N m^2 s/rad (inner joints get `c N / L`).
    pub bending_damping: f64,
    /// Damping of the base joint (motor shaft), N m s/rad.
    pub base_damping: f64,
    /// Bending stiffness `EI`, N m^2 (inner joints get the spring `EI N /
    /// L`; 0, the default: a limp rope).
    pub bending_stiffness: f64,
}

impl Default for Rope {
    /// The paper's rig as a rope: 0.18 m, 0.039 kg, and `c` such that the
    /// three-link split has the default `b = 1.5e-4` on every joint.
    fn default() -> Self {
        Self {
            length: 0.18,
            mass: 0.039,
            bending_damping: 1.5e-4 * 0.18 / 3.0,
            base_damping: 1.5e-4,
            bending_stiffness: 0.0,
        }
    }
}

impl Rope {
    /// The rope split into `n` equal links with point masses at their middles.
    pub fn chain(&self, n: usize) -> Result<Chain> {
        if n == 0 {
            return Err(Error::NoLinks);
        }
        let mut damping = vec![self.bending_damping * n as f64 / self.length; n];
        damping[0] = self.base_damping;
        let stiffness = if self.bending_stiffness > 0.0 {
            vec![self.inner_stiffness(n)]
        } else {
            Vec::new()
        };
        Chain::new(&ChainParams {
            links: n,
            length: vec![self.length / n as f64],
            mass: vec![self.mass / n as f64],
            damping,
            mass_at: 0.5,
            rod_inertia: false,
            stiffness,
            ..ChainParams::default()
        })
    }

    /// The spring of each inner joint of the split into `n` links, N m/rad:
    /// `EI N / L`.
    pub fn inner_stiffness(&self, n: usize) -> f64 {
        self.bending_stiffness * n as f64 / self.length
    }
}

/// Serde's test for a value left out when zero.
#[cfg(feature = "serde")]
pub(crate) fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// How one split compares with the finest.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ConvergenceRow {
    /// Number of links.
    pub links: usize,
    /// Length of each link, m.
    pub link_length: f64,
    /// Mass of each link, kg.
    pub link_mass: f64,
    /// Joint damping of the inner joints, N m s/rad (`c N / L`).
    pub inner_damping: f64,
    /// Damping of the base joint, N m s/rad.
    pub base_damping: f64,
    /// Spring of the inner joints, N m/rad (`EI N / L`; absent for a limp rope).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "crate::analysis::converge::is_zero")
    )]
    pub inner_stiffness: f64,
    /// Hausdorff distance between its TCP path and the finest split's, as
    /// curves (time left out), m.
    pub path_distance: f64,
    /// Largest distance of its TCP from the finest split's at equal time, m.
    pub max_distance: f64,
    /// Distance at the end, m.
    pub end_distance: f64,
    /// Integrator steps taken.
    pub steps: u64,
}

/// The TCP path of each split under the torque `tau` (N m) from rest for
/// `duration` (s), sampled every `dt`, against the split with the most links.
pub fn converge(
    rope: &Rope,
    links: &[usize],
    tau: f64,
    duration: f64,
    dt: f64,
    solver: &SolverOptions,
) -> Result<Vec<ConvergenceRow>> {
    let finest = *links.iter().max().ok_or(Error::InvalidOption {
        field: "links",
        value: 0.0,
        requirement: "give at least one number of links",
    })?;
    let one = |&n: &usize| -> Result<(usize, Vec<[f64; 2]>, u64)> {
        let chain = rope.chain(n)?;
        let scenario = Scenario {
            torque: tau,
            stop: Stop::Duration { duration },
            sample_interval: dt,
            solver: *solver,
            ..Default::default()
        };
        let mut pts = Vec::new();
        let s = run_chain(chain, &State::straight(n, 0.0), &scenario, |c, s| {
            pts.push(s.tcp(c))
        })?;
        Ok((n, pts, s.stats.steps))
    };
    #[cfg(feature = "parallel")]
    let paths: Vec<_> = {
        use rayon::prelude::*;
        links.par_iter().map(one).collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let paths: Vec<_> = links.iter().map(one).collect::<Result<_>>()?;
    let reference = &paths
        .iter()
        .find(|p| p.0 == finest)
        .expect("finest is in the list")
        .1;
    Ok(paths
        .iter()
        .map(|(n, pts, steps)| {
            let d: Vec<f64> = pts
                .iter()
                .zip(reference)
                .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
                .collect();
            ConvergenceRow {
                links: *n,
                link_length: rope.length / *n as f64,
                link_mass: rope.mass / *n as f64,
                inner_damping: rope.bending_damping * *n as f64 / rope.length,
                inner_stiffness: rope.inner_stiffness(*n),
                base_damping: rope.base_damping,
                path_distance: hausdorff(pts, reference),
                max_distance: d.iter().copied().fold(0.0, f64::max),
                end_distance: *d.last().unwrap_or(&0.0),
                steps: *steps,
            }
        })
        .collect())
}

/// Symmetric Hausdorff distance of two polylines, m.
fn hausdorff(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let one = |x: &[[f64; 2]], y: &[[f64; 2]]| {
        x.iter()
            .map(|p| polyline_distance(*p, y.iter().copied()))
            .fold(0.0, f64::max)
    };
    if a.is_empty() || b.is_empty() {
        return f64::NAN;
    }
    one(a, b).max(one(b, a))
}
