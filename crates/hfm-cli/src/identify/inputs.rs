//! From the flags of `hfm identify` to what the fit takes: the spec, the
//! torque source of each recording, the fixed frame and the base-plate
//! labels; the checks of the flags against the recordings, and the
//! recordings' problems named by the flag that fixes them.

use super::args::{self, FitArg, LossArg};
use super::IdentifyArgs;
use crate::args::{list, num, List};
use crate::common;
use crate::exit::{usage, UsageError};
use anyhow::Result;
use hfm_core::frame::FrameTransform;
use hfm_core::identify::{Bound, DampingFit, FitSpec, Loss};
use hfm_io::recording::{ObserveProblem, TorqueSource};

/// A recording's problem with the flag that fixes it.
pub(super) fn observe_error(e: hfm_io::Error) -> anyhow::Error {
    let hint = match &e {
        hfm_io::Error::Observe { problem, .. } => match problem {
            ObserveProblem::NoMarker { .. } => ": choose one with --marker",
            ObserveProblem::NoTorqueInC3d => ": give --torque instead of --torque-column",
            ObserveProblem::BaseMarker { .. } | ObserveProblem::BaseFrame { .. } => {
                " (--base-markers)"
            }
            ObserveProblem::Torque(_) => " (--torque)",
            ObserveProblem::TorqueOfRecord(_) => " (--torque or --torque-column)",
            _ => "",
        },
        _ => return e.into(),
    };
    UsageError(format!("{e}{hint}")).into()
}

/// The torque source of each recording.
pub(super) fn torque_sources(a: &IdentifyArgs) -> Result<Vec<TorqueSource>> {
    let n = a.recordings.len();
    match (&a.reading.torque, &a.reading.torque_column) {
        (Some(List(t)), _) => {
            if t.len() != 1 && t.len() != n {
                return Err(UsageError(format!(
                    "--torque {}: give one torque for all recordings or one per recording ({n})",
                    list(t)
                ))
                .into());
            }
            if let Some(v) = t.iter().find(|v| !v.is_finite()) {
                return Err(UsageError(format!("--torque: {v} N m is not finite")).into());
            }
            Ok((0..n)
                .map(|i| TorqueSource::Constant(if t.len() == 1 { t[0] } else { t[i] }))
                .collect())
        }
        (None, Some(col)) => Ok(vec![TorqueSource::Column(col.clone()); n]),
        // Rig records carry their commands (any other file is refused, named).
        (None, None) => Ok(vec![TorqueSource::Recorded; n]),
    }
}

/// The fixed frame of `--fix-frame PSI_DEG,OX,OY`.
pub(super) fn fixed_frame(a: &IdentifyArgs) -> Result<Option<FrameTransform>> {
    let Some(List(v)) = &a.fitted.fix_frame else {
        return Ok(None);
    };
    let &[d, ox, oy] = v.as_slice() else {
        return Err(UsageError(format!(
            "--fix-frame needs three values PSI_DEG,OX,OY, got {} ({})",
            v.len(),
            list(v)
        ))
        .into());
    };
    Ok(Some(FrameTransform::new(d.to_radians(), [ox, oy])))
}

/// A bound as the core takes it: the rotation in rad under its core name.
fn core_bound(b: &args::BoundArg) -> Bound {
    match b.name.as_str() {
        "frame_rotation_deg" => Bound {
            name: "frame_rotation".into(),
            lower: b.lower.to_radians(),
            upper: b.upper.to_radians(),
        },
        _ => Bound {
            name: b.name.clone(),
            lower: b.lower,
            upper: b.upper,
        },
    }
}

/// Flags -> spec; the spec's own check names its field, mapped to the flag.
pub(super) fn spec(
    a: &IdentifyArgs,
    setup: &common::Setup,
    guess: Option<FrameTransform>,
) -> Result<FitSpec> {
    let d = FitSpec::default();
    let spec = FitSpec {
        damping: match a.fitted.fit.unwrap_or(FitArg::Damping) {
            FitArg::Damping => DampingFit::Common,
            FitArg::DampingPerJoint => DampingFit::PerJoint,
        },
        damping_rate: a.fitted.fit_damping_rate,
        mass_scale: a.fitted.fit_mass_scale,
        stiffness: a.fitted.fit_stiffness,
        fit_frame: a.fitted.fix_frame.is_none(),
        frame: guess,
        fit_onset: !a.fitted.fix_onset && a.reading.torque.is_some(),
        expected_noise: a.fitted.expected_noise.unwrap_or(d.expected_noise),
        max_iterations: a.fitted.max_iterations.unwrap_or(d.max_iterations),
        solver: setup.scenario.solver,
        confidence: a.estimator.confidence.unwrap_or(d.confidence),
        delay: a.estimator.delay.unwrap_or(d.delay),
        fit_delay: a.estimator.fit_delay,
        bounds: a.estimator.bounds.iter().map(core_bound).collect(),
        loss: match a.estimator.loss.unwrap_or(LossArg::Squares) {
            LossArg::Squares => Loss::Squares,
            LossArg::Huber => Loss::Huber,
        },
        huber_threshold: a.estimator.huber_threshold.unwrap_or(d.huber_threshold),
        profile: a.estimator.profile,
    };
    spec.validate().map_err(|e| match e {
        hfm_core::Error::InvalidOption {
            field: "frame",
            value,
            requirement,
        } => UsageError(format!("--fix-frame: {value}: {requirement}")).into(),
        e => common::option_error(e),
    })?;
    Ok(spec)
}

/// The bounds name fitted parameters, and a delay is fitted where it is
/// not the onset: checked once the recordings are read, before the fit.
pub(super) fn check_fit_flags(
    a: &IdentifyArgs,
    chain: &hfm_core::Chain,
    obs: &[hfm_core::identify::Observation],
    spec: &FitSpec,
) -> Result<()> {
    use hfm_core::identify::TorqueInput;
    let constant = obs
        .iter()
        .all(|o| matches!(o.torque, TorqueInput::Constant(_)));
    if a.estimator.fit_delay && spec.fit_onset && constant {
        return Err(usage(
            "--fit-delay: the delay of constant torques is their onset (fitted per recording); \
             fit it with recorded torques (--torque-column, a rig record) or with --fix-onset",
        ));
    }
    let names: Vec<String> = hfm_core::identify::parameter_names(chain, obs, spec)
        .into_iter()
        .map(|n| match n.as_str() {
            "frame_rotation" => "frame_rotation_deg".to_string(),
            _ => n,
        })
        .collect();
    if let Some(b) = a.estimator.bounds.iter().find(|b| !names.contains(&b.name)) {
        return Err(UsageError(format!(
            "--bounds {}={},{}: {} is not a fitted parameter (fitted: {})",
            b.name,
            num(b.lower),
            num(b.upper),
            b.name,
            names.join(", ")
        ))
        .into());
    }
    Ok(())
}

pub(super) fn base_labels(a: &IdentifyArgs) -> Result<Option<[String; 3]>> {
    let Some(b) = &a.reading.base_markers else {
        return Ok(None);
    };
    match <[String; 3]>::try_from(b.clone()) {
        Ok(l) if l.iter().all(|l| !l.trim().is_empty()) => Ok(Some(l)),
        _ => Err(UsageError(format!(
            "--base-markers '{}': give three labels B1,B2,B3 (on the motor axis, on the +x axis, \
             on the +y side)",
            b.join(",")
        ))
        .into()),
    }
}
