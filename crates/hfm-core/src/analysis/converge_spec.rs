//! The spec of a rope-limit study (`hfm converge`, Python `hfm.converge`):
//! the rope, the splits, the run and optionally the three-link fit, with
//! every default written once, its check, and the one call that runs it.

use super::converge::{
    converge, ConvergenceRow, Rope, DEFAULT_DURATION, DEFAULT_INTERVAL, DEFAULT_SPLITS,
    DEFAULT_TOL, DEFAULT_TORQUE,
};
use super::rope_fit::{
    three_link_fit, ThreeLinkFit, ThreeLinkSpec, DEFAULT_NOISE, DEFAULT_RECORDING_LINKS,
};
use crate::error::{Error, Result};
use crate::simulator::{Method, SolverOptions};

/// The three-link fit of a study: a noisy recording of one split fitted by
/// a three-link model ([`three_link_fit`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ThreeLinkOptions {
    /// Links of the recorded split.
    pub recording_links: usize,
    /// Marker noise of the recording per axis, m.
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Also fit one damping per joint.
    pub per_joint: bool,
}

impl Default for ThreeLinkOptions {
    fn default() -> Self {
        Self {
            recording_links: DEFAULT_RECORDING_LINKS,
            noise: DEFAULT_NOISE,
            seed: 0,
            per_joint: false,
        }
    }
}

/// A rope-limit study.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ConvergeSpec {
    /// The rope.
    pub rope: Rope,
    /// Numbers of links to split it into (any order, repeats ignored); the
    /// largest is the reference.
    pub splits: Vec<usize>,
    /// Constant motor torque, N m.
    pub torque: f64,
    /// Simulated time from rest, s.
    pub duration: f64,
    /// Sampling interval of the compared TCP paths, s.
    pub sample_interval: f64,
    /// Integrator options (default: `auto` at rtol = atol = [`DEFAULT_TOL`]).
    pub solver: SolverOptions,
    /// The three-link fit, if any.
    pub three_link: Option<ThreeLinkOptions>,
}

impl Default for ConvergeSpec {
    fn default() -> Self {
        Self {
            rope: Rope::default(),
            splits: DEFAULT_SPLITS.to_vec(),
            torque: DEFAULT_TORQUE,
            duration: DEFAULT_DURATION,
            sample_interval: DEFAULT_INTERVAL,
            solver: SolverOptions::with_tolerance(Method::Auto, DEFAULT_TOL),
            three_link: None,
        }
    }
}

fn invalid(field: &'static str, value: f64, requirement: &'static str) -> Error {
    Error::InvalidOption {
        field,
        value,
        requirement,
    }
}

fn positive(field: &'static str, v: f64, requirement: &'static str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, requirement))
    }
}

fn non_negative(field: &'static str, v: f64, requirement: &'static str) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, requirement))
    }
}

impl ConvergeSpec {
    /// The splits sorted, without repeats.
    pub fn sorted_splits(&self) -> Vec<usize> {
        let mut s = self.splits.clone();
        s.sort_unstable();
        s.dedup();
        s
    }

    /// Check every field: the error names it (`rope_length`, `rope_mass`,
    /// `bending_damping`, `base_damping`, `bending_stiffness`, `splits`, `torque`, `duration`,
    /// `sample_interval`, `recording_links`, `noise`, or the solver's) and
    /// its value.
    pub fn validate(&self) -> Result<()> {
        let r = &self.rope;
        positive("rope_length", r.length, "must be positive and finite (m)")?;
        positive("rope_mass", r.mass, "must be positive and finite (kg)")?;
        non_negative(
            "bending_damping",
            r.bending_damping,
            "must be non-negative and finite (N m^2 s/rad)",
        )?;
        non_negative(
            "base_damping",
            r.base_damping,
            "must be non-negative and finite (N m s/rad)",
        )?;
        non_negative(
            "bending_stiffness",
            r.bending_stiffness,
            "must be non-negative and finite (N m^2)",
        )?;
        if self.splits.contains(&0) {
            return Err(invalid("splits", 0.0, "a split needs at least one link"));
        }
        let splits = self.sorted_splits();
        if splits.len() < 2 {
            let v = splits.first().map_or(0.0, |&n| n as f64);
            return Err(invalid(
                "splits",
                v,
                "give at least two different numbers of links",
            ));
        }
        if !self.torque.is_finite() {
            return Err(invalid("torque", self.torque, "must be finite (N m)"));
        }
        positive("duration", self.duration, "must be positive and finite (s)")?;
        positive(
            "sample_interval",
            self.sample_interval,
            "must be positive and finite (s)",
        )?;
        self.solver.validate()?;
        if let Some(t) = &self.three_link {
            if t.recording_links == 0 {
                return Err(invalid("recording_links", 0.0, "needs at least one link"));
            }
            non_negative("noise", t.noise, "must be non-negative and finite (m)")?;
        }
        // Every split must be a valid chain before any work.
        self.rope.chain(*splits.last().expect("two splits"))?;
        Ok(())
    }
}

/// What a rope-limit study gives.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ConvergeResult {
    /// The splits, sorted.
    pub splits: Vec<usize>,
    /// The reference split.
    pub finest: usize,
    /// One row per split.
    pub rows: Vec<ConvergenceRow>,
    /// The three-link fit, if asked.
    pub three_link_fit: Option<ThreeLinkFit>,
}

/// Run the study: [`converge`] over the splits, then the three-link fit.
/// `fitting` is called between the two (progress).
pub fn run_converge(spec: &ConvergeSpec, fitting: impl FnOnce()) -> Result<ConvergeResult> {
    spec.validate()?;
    let splits = spec.sorted_splits();
    let finest = *splits.last().expect("validated: two splits");
    let rows = converge(
        &spec.rope,
        &splits,
        spec.torque,
        spec.duration,
        spec.sample_interval,
        &spec.solver,
    )?;
    let three_link_fit = match &spec.three_link {
        Some(t) => {
            fitting();
            let fit = ThreeLinkSpec {
                links: t.recording_links,
                torque: spec.torque,
                duration: spec.duration,
                noise: t.noise,
                seed: t.seed,
                per_joint: t.per_joint,
                solver: spec.solver,
            };
            Some(three_link_fit(&spec.rope, &fit)?)
        }
        None => None,
    };
    Ok(ConvergeResult {
        splits,
        finest,
        rows,
        three_link_fit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(spec: &ConvergeSpec) -> &'static str {
        match spec.validate() {
            Err(Error::InvalidOption { field, .. }) => field,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn every_bad_field_is_named() {
        assert!(ConvergeSpec::default().validate().is_ok());
        let d = ConvergeSpec::default;
        let with_rope = |f: &dyn Fn(&mut Rope)| {
            let mut s = d();
            f(&mut s.rope);
            s
        };
        assert_eq!(field_of(&with_rope(&|r| r.length = -1.0)), "rope_length");
        assert_eq!(field_of(&with_rope(&|r| r.mass = 0.0)), "rope_mass");
        assert_eq!(
            field_of(&with_rope(&|r| r.bending_damping = f64::NAN)),
            "bending_damping"
        );
        assert_eq!(
            field_of(&with_rope(&|r| r.base_damping = -1.0)),
            "base_damping"
        );
        for splits in [vec![5], vec![5, 5], vec![0, 3]] {
            let s = ConvergeSpec { splits, ..d() };
            assert_eq!(field_of(&s), "splits");
        }
        let s = ConvergeSpec {
            torque: f64::INFINITY,
            ..d()
        };
        assert_eq!(field_of(&s), "torque");
        let s = ConvergeSpec {
            duration: 0.0,
            ..d()
        };
        assert_eq!(field_of(&s), "duration");
        let s = ConvergeSpec {
            sample_interval: -1e-3,
            ..d()
        };
        assert_eq!(field_of(&s), "sample_interval");
        let three = |t: ThreeLinkOptions| ConvergeSpec {
            three_link: Some(t),
            ..d()
        };
        let t = ThreeLinkOptions::default();
        let s = three(ThreeLinkOptions {
            recording_links: 0,
            ..t
        });
        assert_eq!(field_of(&s), "recording_links");
        let s = three(ThreeLinkOptions { noise: -1.0, ..t });
        assert_eq!(field_of(&s), "noise");
    }

    #[test]
    fn splits_are_sorted_and_the_finest_is_the_reference() {
        let spec = ConvergeSpec {
            splits: vec![5, 2, 5, 3],
            duration: 0.02,
            ..ConvergeSpec::default()
        };
        let r = run_converge(&spec, || {}).unwrap();
        assert_eq!((r.splits.clone(), r.finest), (vec![2, 3, 5], 5));
        assert_eq!(r.rows.iter().map(|r| r.links).collect::<Vec<_>>(), r.splits);
        let last = r.rows.last().unwrap();
        assert_eq!((last.max_distance, last.path_distance), (0.0, 0.0));
    }
}
