//! The control flags mapped to the core's [`ControlSpec`]: only what the user
//! gave is set, the rest keeps the spec's `Default`; the spec's `validate()`
//! checks it, and its errors name the flags through the table of the mapping.

use super::{ActuationArg, ControllerArgs, GainsPreset};
use crate::args::num;
use crate::common::{self, spec_error, FlagName, Setup};
use crate::exit::{Infeasible, UsageError};
use anyhow::Result;
use hfm_core::control::noise::Uncertainty;
use hfm_core::control::spec::{ControlSpec, FeedForward, Prepared, Unreachable};
use hfm_core::control::{Actuation, Gains, DEFAULT_PULSE_WIDTH};

/// A spec from the flags, with the flag of each field for its messages.
#[derive(Debug, Clone)]
pub struct Mapped {
    /// The spec.
    pub spec: ControlSpec,
    /// Spec field -> flag.
    pub names: Vec<FlagName>,
    /// The preset named by `--gains`, if any.
    pub preset: Option<&'static str>,
}

impl Mapped {
    /// Check the spec, naming the flags.
    pub fn validate(&self) -> Result<()> {
        self.spec
            .validate()
            .map_err(|e| self.error(e, "checking the control spec"))
    }

    /// A core error of this spec: an invalid field names its flag, anything
    /// else is a failure of `what`.
    pub fn error(&self, e: hfm_core::Error, what: &'static str) -> anyhow::Error {
        match e {
            hfm_core::Error::InvalidOption { .. }
            | hfm_core::Error::InvalidRelation { .. }
            | hfm_core::Error::TooLarge { .. } => spec_error(e, &self.names),
            other => anyhow::Error::new(other).context(what),
        }
    }

    /// Resolve the feed-forward torque (the reach solver's for a target:
    /// range -0.3..0.3 N m, earliest arrival, as `hfm reach` finds it), the
    /// desired torque and the watched angle. Unreachable: exit 3.
    pub fn prepare(&self, setup: &Setup) -> Result<Prepared> {
        let pb = self.spec.target().map(|t| {
            common::spinner(&format!(
                "searching the torque for ({}, {}) m",
                num(t[0]),
                num(t[1])
            ))
        });
        let result = self.spec.prepare(&setup.chain, &setup.start);
        if let Some(pb) = pb {
            pb.finish_and_clear();
        }
        result
            .map_err(|e| self.error(e, "searching the feed-forward torque"))?
            .map_err(|u| unreachable(&self.spec, u))
    }
}

/// The flags of the uncertainty as given.
#[derive(Debug, Clone, Copy)]
pub struct UncertaintyFlags {
    pub param_error: Option<f64>,
    pub noise: Option<f64>,
    pub torque_noise: Option<f64>,
    pub measurement_noise: Option<f64>,
    pub mocap_noise: Option<f64>,
}

impl UncertaintyFlags {
    /// `dflt` with the flags given; `names` learns which flag set each field.
    pub fn apply(&self, dflt: Uncertainty, names: &mut Vec<FlagName>) -> Uncertainty {
        let mut u = dflt;
        u.param_error = self.param_error.unwrap_or(u.param_error);
        if let Some(n) = self.noise {
            (u.torque_noise, u.measurement_noise) = (n, n);
        }
        u.torque_noise = self.torque_noise.unwrap_or(u.torque_noise);
        u.measurement_noise = self.measurement_noise.unwrap_or(u.measurement_noise);
        u.measurement_noise_abs = self.mocap_noise.unwrap_or(u.measurement_noise_abs);
        let or_noise = |own: Option<f64>, flag: &str| match (own, self.noise) {
            (None, Some(_)) => "--noise".to_owned(),
            _ => flag.to_owned(),
        };
        names.extend([
            FlagName::new("param_error", "--param-error", ""),
            FlagName::new(
                "torque_noise",
                or_noise(self.torque_noise, "--torque-noise"),
                "",
            ),
            FlagName::new(
                "measurement_noise",
                or_noise(self.measurement_noise, "--measurement-noise"),
                "",
            ),
            FlagName::new("measurement_noise_abs", "--mocap-noise", "m"),
        ]);
        u
    }
}

/// The spec of the controller flags on the setup's solver, with the
/// uncertainty of [`ControlSpec::default`] (the commands with uncertainty
/// flags set it with their `apply`).
pub fn map(a: &ControllerArgs, setup: &Setup) -> Result<Mapped> {
    let mut s = ControlSpec::default();
    let mut names = vec![
        FlagName::new("torque", "--torque", "N m"),
        FlagName::new("desired_torque", "--desired-torque", "N m"),
        FlagName::new("kp", "--kp", "N m/m"),
        FlagName::new("ki", "--ki", "N m/(m s)"),
        FlagName::new("kd", "--kd", "N m s/m"),
        FlagName::degrees("engage_angle", "--engage-deg"),
        FlagName::degrees("hold_angle", "--hold-deg"),
        FlagName::new("threshold", "--threshold", "m"),
        FlagName::degrees("watch_angle", "--watch-deg"),
        FlagName::new("rate", "--rate", "Hz"),
        FlagName::new("tau_max", "--tau-max", "N m"),
        FlagName::new("pulse_width", "--pulse-width", "s"),
    ];
    if let Some(t) = &a.target {
        let (x, y) = common::pair(t, "--target", "X,Y")?;
        s.feed_forward = FeedForward::Target([x, y]);
        names.push(FlagName::new("target", "--target", "m").shown(crate::args::list(&t.0)));
    } else if let Some(t) = a.torque {
        s.feed_forward = FeedForward::Torque(t);
    }
    s.desired_torque = a.desired_torque;
    let base = match a.gains {
        Some(GainsPreset::Paper) => Gains::PAPER,
        None => s.gains,
    };
    s.gains = Gains {
        kp: a.kp.unwrap_or(base.kp),
        ki: a.ki.unwrap_or(base.ki),
        kd: a.kd.unwrap_or(base.kd),
    };
    let rad = |deg: Option<f64>, dflt: f64| deg.map_or(dflt, f64::to_radians);
    s.engage_angle = rad(a.engage_deg, s.engage_angle);
    s.hold_angle = rad(a.hold_deg, s.hold_angle);
    s.watch_angle = rad(a.watch_deg, s.watch_angle);
    s.threshold = a.threshold.unwrap_or(s.threshold);
    s.seed = a.seed.unwrap_or(s.seed);
    let lo = &mut s.loop_options;
    lo.solver = setup.scenario.solver;
    lo.rate = a.rate.unwrap_or(lo.rate);
    lo.delay_ticks = a.delay_ticks.unwrap_or(lo.delay_ticks);
    lo.tau_max = a.tau_max.unwrap_or(lo.tau_max);
    lo.actuation = match (a.actuation, a.pulse_width) {
        (Some(ActuationArg::Impulse), w) => Actuation::Impulse {
            width: w.unwrap_or(DEFAULT_PULSE_WIDTH),
        },
        (_, Some(w)) => {
            let msg = format!("--pulse-width {w}: only with --actuation impulse");
            return Err(UsageError(msg).into());
        }
        (_, None) => lo.actuation,
    };
    const FILE: &str = "[run] max_duration of the scenario file";
    let duration = match (a.duration, a.max_duration, setup.file_max_duration) {
        (Some(d), ..) => Some((false, d, "--duration")),
        (None, Some(d), _) => Some((true, d, "--max-duration")),
        (None, None, Some(d)) => Some((true, d, FILE)),
        (None, None, None) => None,
    };
    if let Some((until_first_cycle, d, flag)) = duration {
        (lo.until_first_cycle, lo.duration) = (until_first_cycle, d);
        names.push(FlagName::new("duration", flag, "s"));
    }
    // The reach solver's cap is the analyses': the file's, else the spec's.
    if let Some(d) = setup.file_max_duration {
        s.reach_max_duration = d;
    }
    names.push(FlagName::new("reach_max_duration", FILE, "s"));
    Ok(Mapped {
        spec: s,
        names,
        preset: a.gains.map(|_| "paper"),
    })
}

/// The exit-3 error of a target that no torque of the range reaches.
pub fn unreachable(spec: &ControlSpec, u: Unreachable) -> anyhow::Error {
    let t = spec.target().expect("only a target can be unreachable");
    Infeasible(common::unreachable_message(
        t,
        &u.reason,
        u.nearest.as_ref(),
    ))
    .into()
}
