//! The multi-link model of the paper (Sec. III, assumptions 1-4, Eq. 1, 5, 6).
//!
//! A chain of `N` rigid, massless links joined by revolute joints, swung in the
//! horizontal plane by a motor at joint 1. Link `k` carries a point mass `m_k` at
//! the fraction `c` of its length (`c = 1/2`: the paper's assumption 4), and
//! optionally the rotational inertia of a uniform rod, `m_k L_k^2 / 12` about
//! that point. Joint `k` dissipates `1/2 b_k dq_k^2` (Eq. 6), with the joint
//! rate `dq_1 = omega_1`, `dq_k = omega_k - omega_{k-1}`.

use crate::error::{Error, Result};

/// Length of each link of the paper's rig, m (Sec. VI).
pub const PAPER_LENGTH: f64 = 0.06;
/// Mass of each link of the paper's rig, kg (Sec. VI).
pub const PAPER_MASS: f64 = 0.013;
/// Joint damping of the rig, N m s/rad: the paper's "11-18 kg m/s" read as
/// 1.1e-4..1.8e-4 N m s/rad (see `shared/MODEL.md` and `docs/design.md`).
pub const PAPER_DAMPING: f64 = 1.5e-4;
/// Number of links of the paper's multi-link rig.
pub const PAPER_LINKS: usize = 3;

/// The user-facing description of a chain: lists hold one value (all links)
/// or one per link. [`Chain::new`] validates it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct ChainParams {
    /// Number of links `N >= 1`.
    pub links: usize,
    /// Link lengths `L_k`, m.
    pub length: Vec<f64>,
    /// Link masses `m_k`, kg.
    pub mass: Vec<f64>,
    /// Joint damping `b_k`, N m s/rad (joint 1 is the motor shaft).
    pub damping: Vec<f64>,
    /// Position of the point mass along each link as a fraction of its length (0, 1].
    pub mass_at: f64,
    /// Give each link the rotational inertia of a uniform rod, `m L^2 / 12`
    /// about its mass point (off in the paper).
    pub rod_inertia: bool,
    /// Torsional spring stiffness per joint, N m/rad ([`Chain::with_springs`]:
    /// `N` values, the motor shaft first, or one value for every passive
    /// joint); empty (the default): no springs.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Vec::is_empty"))]
    pub stiffness: Vec<f64>,
    /// The springs' rest angles, relative, rad (the same layout; empty: 0).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Vec::is_empty"))]
    pub rest_angle: Vec<f64>,
    /// Axial stiffness of extensible links, N/m ([`crate::extensible`]: one
    /// value or one per link); empty (the default): rigid links. Such a
    /// chain is built by [`crate::extensible::ExtensibleChain::from_params`];
    /// [`Chain::new`] refuses it.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub axial_stiffness: Vec<f64>,
    /// Axial damping of extensible links, N s/m (the same layout; empty: 0).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub axial_damping: Vec<f64>,
}

impl Default for ChainParams {
    /// The paper's rig (Sec. VI, MODEL.md).
    fn default() -> Self {
        Self {
            links: PAPER_LINKS,
            length: vec![PAPER_LENGTH],
            mass: vec![PAPER_MASS],
            damping: vec![PAPER_DAMPING],
            mass_at: 0.5,
            rod_inertia: false,
            stiffness: Vec::new(),
            rest_angle: Vec::new(),
            axial_stiffness: Vec::new(),
            axial_damping: Vec::new(),
        }
    }
}

/// The most links a chain may have: a 100 000-link rope takes about 10 ms
/// per dynamics evaluation; beyond, a typo (`--links 1e13`) would exhaust
/// the memory before anything useful happens.
pub const MAX_LINKS: usize = 100_000;

/// A validated chain, laid out for the dynamics recursions.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub(crate) length: Vec<f64>,
    pub(crate) mass: Vec<f64>,
    /// Distance from joint `k` to the mass point of link `k`, `c L_k`, m.
    pub(crate) lever: Vec<f64>,
    /// Rotational inertia of link `k` about its mass point, kg m^2.
    pub(crate) inertia: Vec<f64>,
    pub(crate) damping: Vec<f64>,
    /// Velocity-dependent part of the joint damping, `b_k(dq) = b_k + b1_k |dq|`,
    /// N m s^2/rad^2 (zero unless set by [`Chain::with_damping_rate`]).
    pub(crate) damping_rate: Vec<f64>,
    pub(crate) mass_at: f64,
    /// The pegs around the chain and the contact law, if any
    /// ([`Chain::with_obstacles`]).
    pub(crate) obstacles: Option<std::sync::Arc<crate::contact::Obstacles>>,
    /// Torsional springs in the joints, if any ([`Chain::with_springs`]).
    pub(crate) springs: Option<std::sync::Arc<crate::dynamics::TorsionalSprings>>,
    /// Axial springs of extensible links, if any ([`Chain::with_axial`]).
    pub(crate) axial: Option<std::sync::Arc<crate::extensible::Axial>>,
}

/// One value for all `n` links, or one per link.
pub(crate) fn broadcast(field: &'static str, values: &[f64], n: usize) -> Result<Vec<f64>> {
    match values.len() {
        1 => Ok(vec![values[0]; n]),
        len if len == n => Ok(values.to_vec()),
        got => Err(Error::SizeMismatch {
            field,
            got,
            expected: n,
        }),
    }
}

/// The first value failing `ok`, as an error naming it.
pub(crate) fn check_each(
    field: &'static str,
    values: &[f64],
    ok: impl Fn(f64) -> bool,
    requirement: &'static str,
) -> Result<()> {
    match values.iter().position(|&v| !ok(v)) {
        Some(index) => Err(Error::InvalidParameter {
            field,
            index,
            value: values[index],
            requirement,
        }),
        None => Ok(()),
    }
}

impl Chain {
    /// Validate `params` and build the chain. Never panics on user input.
    pub fn new(params: &ChainParams) -> Result<Self> {
        let n = params.links;
        if n == 0 {
            return Err(Error::NoLinks);
        }
        if n > MAX_LINKS {
            return Err(Error::InvalidOption {
                field: "links",
                value: n as f64,
                requirement: "at most 100000 links (memory and time grow with N)",
            });
        }
        if let Some(&k) = params.axial_stiffness.first() {
            return Err(Error::InvalidOption {
                field: "axial_stiffness",
                value: k,
                requirement: "extensible links are only simulated so far (a run of a \
                              duration or to the first cycle); the other analyses take rigid links",
            });
        }
        if let Some(&c) = params.axial_damping.first() {
            return Err(Error::InvalidOption {
                field: "axial_damping",
                value: c,
                requirement: "needs extensible links (an axial stiffness)",
            });
        }
        let length = broadcast("length", &params.length, n)?;
        let mass = broadcast("mass", &params.mass, n)?;
        let damping = broadcast("damping", &params.damping, n)?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        check_each(
            "length",
            &length,
            positive,
            "must be positive and finite (m)",
        )?;
        check_each("mass", &mass, positive, "must be positive and finite (kg)")?;
        check_each(
            "damping",
            &damping,
            |v| v.is_finite() && v >= 0.0,
            "must be non-negative and finite (N m s/rad)",
        )?;
        let c = params.mass_at;
        if !(c.is_finite() && c > 0.0 && c <= 1.0) {
            return Err(Error::InvalidOption {
                field: "mass_at",
                value: c,
                requirement: "must lie in (0, 1] (fraction of the link length)",
            });
        }
        let lever = length.iter().map(|l| c * l).collect();
        let inertia = length
            .iter()
            .zip(&mass)
            .map(|(l, m)| {
                if params.rod_inertia {
                    m * l * l / 12.0
                } else {
                    0.0
                }
            })
            .collect();
        Self {
            length,
            mass,
            lever,
            inertia,
            damping_rate: vec![0.0; n],
            damping,
            mass_at: c,
            obstacles: None,
            springs: None,
            axial: None,
        }
        .with_springs(&params.stiffness, &params.rest_angle)
    }

    /// [`Chain::new`] that also takes extensible links: with a non-empty
    /// `axial_stiffness` the chain carries its axial springs
    /// ([`Chain::with_axial`]), for the analyses that trace extensible links
    /// (the first-cycle paths and the coverage).
    pub fn new_with_axial(params: &ChainParams) -> Result<Self> {
        let rigid = ChainParams {
            axial_stiffness: Vec::new(),
            axial_damping: Vec::new(),
            ..params.clone()
        };
        let chain = Self::new(&rigid)?;
        if params.axial_stiffness.is_empty() {
            if let Some(&c) = params.axial_damping.first() {
                return Err(Error::InvalidOption {
                    field: "axial_damping",
                    value: c,
                    requirement: "needs extensible links (an axial stiffness)",
                });
            }
            return Ok(chain);
        }
        chain.with_axial(&params.axial_stiffness, &params.axial_damping)
    }

    /// The same chain with extensible links: an axial spring of stiffness
    /// `stiffness` (N/m) and damping `damping` (N s/m) before each rod
    /// ([`crate::extensible`]). Only the first-cycle paths
    /// ([`crate::analysis::path::trace`]) and what is built on them (the
    /// coverage, the reach search) run such a chain; the rigid simulator
    /// refuses it.
    pub fn with_axial(&self, stiffness: &[f64], damping: &[f64]) -> Result<Self> {
        let axial = crate::extensible::Axial::new(self.links(), stiffness, damping)?;
        if self.obstacles.is_some() {
            return Err(Error::InvalidOption {
                field: "axial_stiffness",
                value: axial.stiffness()[0],
                requirement: "extensible links among pegs are not modelled",
            });
        }
        Ok(Self {
            axial: Some(std::sync::Arc::new(axial)),
            ..self.clone()
        })
    }

    /// The axial springs of extensible links, if the chain has them.
    pub fn axial(&self) -> Option<&crate::extensible::Axial> {
        self.axial.as_deref()
    }

    /// `Ok` for rigid links; for extensible ones the error naming
    /// `axial_stiffness` and what takes them instead (`requirement`): the
    /// jobs that run the rigid chain refuse a chain they would treat as rigid.
    pub fn require_rigid_links(&self, requirement: &'static str) -> Result<()> {
        match self.axial() {
            None => Ok(()),
            Some(a) => Err(Error::InvalidOption {
                field: "axial_stiffness",
                value: a.stiffness()[0],
                requirement,
            }),
        }
    }

    /// The same chain with rigid links.
    pub fn rigid(&self) -> Self {
        Self {
            axial: None,
            ..self.clone()
        }
    }

    /// The same chain among the pegs `pegs` with the contact law `contact`
    /// ([`crate::contact`]); no pegs: the free chain. Checks every peg and
    /// the law, naming the bad value.
    pub fn with_obstacles(
        mut self,
        pegs: &[crate::contact::Peg],
        contact: crate::contact::ContactModel,
    ) -> Result<Self> {
        contact.validate()?;
        for p in pegs {
            p.validate()?;
        }
        if let (Some(_), Some(p)) = (&self.axial, pegs.first()) {
            return Err(Error::InvalidOption {
                field: "obstacle",
                value: p.radius,
                requirement: "extensible links among pegs are not modelled",
            });
        }
        self.obstacles = (!pegs.is_empty()).then(|| {
            std::sync::Arc::new(crate::contact::Obstacles {
                pegs: pegs.to_vec(),
                contact,
            })
        });
        Ok(self)
    }

    /// The same chain without its pegs: the free chain.
    pub fn without_obstacles(&self) -> Self {
        Self {
            obstacles: None,
            ..self.clone()
        }
    }

    /// The same chain with torsional springs in its joints (the paper's
    /// future work: elastic manipulators): the joint torque `Q_k -= k_k (q_k -
    /// q0_k)` on the relative angles `q_1 = theta_1` (the motor shaft against
    /// the base), `q_k = theta_k - theta_{k-1}`, potential `V = 1/2 sum k_k
    /// (q_k - q0_k)^2`. Each list holds `N` values (every joint, the motor
    /// shaft first) or one value (every passive joint `2..N`, the motor
    /// shaft free); `rest_angle` may be empty (0). No stiffness, or only
    /// zeros: the chain without springs, computed exactly as before.
    pub fn with_springs(&self, stiffness: &[f64], rest_angle: &[f64]) -> Result<Self> {
        let n = self.links();
        let per_joint = |field: &'static str, v: &[f64]| -> Result<Vec<f64>> {
            match v.len() {
                0 => Ok(vec![0.0; n]),
                len if len == n => Ok(v.to_vec()),
                1 => Ok((0..n).map(|k| if k == 0 { 0.0 } else { v[0] }).collect()),
                got => Err(Error::SizeMismatch {
                    field,
                    got,
                    expected: n,
                }),
            }
        };
        check_each(
            "stiffness",
            stiffness,
            |v| v.is_finite() && v >= 0.0,
            "must be non-negative and finite (N m/rad)",
        )?;
        check_each(
            "rest_angle",
            rest_angle,
            f64::is_finite,
            "must be finite (rad)",
        )?;
        let k = per_joint("stiffness", stiffness)?;
        let q0 = per_joint("rest_angle", rest_angle)?;
        let springs = if k.iter().all(|&v| v == 0.0) {
            None
        } else {
            Some(std::sync::Arc::new(crate::dynamics::TorsionalSprings::new(
                n, &k, &q0,
            )?))
        };
        Ok(Self {
            springs,
            ..self.clone()
        })
    }

    /// Whether the chain's dynamics are invariant under a rotation about the
    /// motor axis and under the mirror `theta -> -theta` (the coverage's
    /// symmetry, [`mod@crate::analysis::coverage`]): no pegs, and no spring on
    /// the motor shaft (it ties link 1 to the base) nor a nonzero rest angle.
    pub fn is_symmetric(&self) -> bool {
        self.obstacles.is_none()
            && self.springs().is_none_or(|s| {
                s.stiffness()[0] == 0.0
                    && s.rest_angle()
                        .iter()
                        .zip(s.stiffness())
                        .all(|(&q, &k)| q == 0.0 || k == 0.0)
            })
    }

    /// The joints' springs, if the chain has any.
    pub fn springs(&self) -> Option<&crate::dynamics::TorsionalSprings> {
        self.springs.as_deref()
    }

    /// The pegs and the contact law, if the chain has pegs.
    pub fn obstacles(&self) -> Option<&crate::contact::Obstacles> {
        self.obstacles.as_deref()
    }

    /// The paper's three-link rig with the default damping.
    pub fn paper_rig() -> Self {
        Self::new(&ChainParams::default()).expect("the paper's rig is valid")
    }

    /// Number of links `N`.
    pub fn links(&self) -> usize {
        self.length.len()
    }
    /// Link lengths, m.
    pub fn lengths(&self) -> &[f64] {
        &self.length
    }
    /// Link masses, kg.
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }
    /// Joint damping, N m s/rad.
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }
    /// Rotational inertia of each link about its mass point, kg m^2.
    pub fn inertias(&self) -> &[f64] {
        &self.inertia
    }
    /// Mass position along each link, fraction of its length.
    pub fn mass_at(&self) -> f64 {
        self.mass_at
    }
    /// Total length `sum L_k`: the radius of the ideal workspace, m.
    pub fn reach(&self) -> f64 {
        self.length.iter().sum()
    }
    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// The same chain with every joint damping replaced by `b` (N m s/rad).
    pub fn with_damping(&self, damping: &[f64]) -> Result<Self> {
        let n = self.links();
        let damping = broadcast("damping", damping, n)?;
        check_each(
            "damping",
            &damping,
            |v| v.is_finite() && v >= 0.0,
            "must be non-negative and finite (N m s/rad)",
        )?;
        Ok(Self {
            damping,
            ..self.clone()
        })
    }

    /// The same chain with a velocity-dependent joint damping: the joint
    /// torque becomes `-(b_k + b1_k |dq_k|) dq_k` (the paper, Sec. VI: "the
    /// dissipation factor is a function of the velocity"). `b1` in N m s^2/rad^2.
    pub fn with_damping_rate(&self, b1: &[f64]) -> Result<Self> {
        let n = self.links();
        let damping_rate = broadcast("damping_rate", b1, n)?;
        check_each(
            "damping_rate",
            &damping_rate,
            |v| v.is_finite() && v >= 0.0,
            "must be non-negative and finite (N m s^2/rad^2)",
        )?;
        Ok(Self {
            damping_rate,
            ..self.clone()
        })
    }

    /// Velocity-dependent damping `b1_k`, N m s^2/rad^2.
    pub fn damping_rate(&self) -> &[f64] {
        &self.damping_rate
    }

    /// The same chain with new link masses (kg), keeping the mass position
    /// and, if present, the rod inertia scaled with the mass.
    pub fn with_masses(&self, mass: &[f64]) -> Result<Self> {
        let n = self.links();
        let mass = broadcast("mass", mass, n)?;
        check_each(
            "mass",
            &mass,
            |v| v.is_finite() && v > 0.0,
            "must be positive and finite (kg)",
        )?;
        let inertia = self
            .inertia
            .iter()
            .zip(mass.iter().zip(&self.mass))
            .map(|(j, (m_new, m_old))| j * m_new / m_old)
            .collect();
        Ok(Self {
            mass,
            inertia,
            ..self.clone()
        })
    }

    /// The dimensionless torque `tau* = tau m L^2 / b^2` (MODEL.md) of a chain
    /// with equal links and equal damping; `None` otherwise or when `b = 0`.
    pub fn dimensionless_torque(&self, tau: f64) -> Option<f64> {
        let (l, m, b) = (self.length[0], self.mass[0], self.damping[0]);
        let equal = self.length.iter().all(|&v| v == l)
            && self.mass.iter().all(|&v| v == m)
            && self.damping.iter().all(|&v| v == b);
        (equal && b > 0.0).then(|| tau * m * l * l / (b * b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_input_names_the_field_and_value() {
        let mut p = ChainParams {
            links: 0,
            ..Default::default()
        };
        assert_eq!(Chain::new(&p), Err(Error::NoLinks));
        p.links = 3;
        p.length = vec![0.06, -0.01, 0.06];
        let e = Chain::new(&p).unwrap_err();
        assert_eq!(
            e,
            Error::InvalidParameter {
                field: "length",
                index: 1,
                value: -0.01,
                requirement: "must be positive and finite (m)"
            }
        );
        assert!(e.to_string().contains("length[1] = -0.01"));
        p.length = vec![0.06];
        p.mass = vec![0.01, 0.02];
        assert!(matches!(
            Chain::new(&p),
            Err(Error::SizeMismatch {
                field: "mass",
                got: 2,
                expected: 3
            })
        ));
        p.mass = vec![0.013];
        p.damping = vec![f64::NAN];
        assert!(matches!(
            Chain::new(&p),
            Err(Error::InvalidParameter {
                field: "damping",
                ..
            })
        ));
        p.damping = vec![1e-4];
        p.mass_at = 0.0;
        assert!(matches!(
            Chain::new(&p),
            Err(Error::InvalidOption {
                field: "mass_at",
                ..
            })
        ));
    }

    #[test]
    fn paper_rig_matches_model_md() {
        let c = Chain::paper_rig();
        assert_eq!(c.links(), 3);
        assert!((c.reach() - 0.18).abs() < 1e-15);
        assert_eq!(c.damping(), &[1.5e-4; 3]);
    }
}
