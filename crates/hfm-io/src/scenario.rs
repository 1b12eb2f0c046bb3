//! Scenario files: a TOML layout of [`hfm_core::Scenario`] meant for people.
//!
//! ```toml
//! [chain]
//! links = 3
//! length = 0.06        # m, one value or one per link
//! mass = 0.013         # kg, one value or one per link
//! damping = 1.5e-4     # N m s/rad, one value or one per joint
//! mass_at = 0.5        # fraction of the link length
//! rod_inertia = false
//! stiffness = 0.01     # N m/rad, joint springs: one value (joints 2..N) or one per joint
//! rest_angle = 0.0     # rad, the springs' relative rest angles (the same layout)
//! axial_stiffness = 300 # N/m, extensible links (a spring before each rod): one value or one per link
//! axial_damping = 0.05 # N s/m, the same layout
//! [start]
//! theta0 = 0.0         # rad, one value or one per link
//! omega0 = 0.0         # rad/s, one value or one per link
//! [input]
//! torque = 0.05        # N m
//! [run]
//! duration = 0.5       # s   (or: until = "first-cycle", max_duration = 60.0)
//! sample_interval = 0.001
//! [solver]
//! method = "auto"      # auto | dop853 | sdirk4 | esdirk5 | rk4
//! rtol = 1e-10
//! atol = 1e-10
//! step = 1e-4          # s, rk4 only
//! max_steps = 2000000
//! h_max = 0.01         # s, largest adaptive step (default: none)
//! h_init = 1e-6        # s, first adaptive step (default: automatic)
//! [[obstacle]]         # a round peg; repeat the table for more
//! x = 0.06             # m, centre
//! y = -0.06            # m, centre
//! radius = 0.01        # m
//! [contact]            # the contact law (hfm_core::contact)
//! stiffness = 1e7      # N/m
//! restitution = 0.1353 # in [0.1353, 1)
//! link_radius = 0.0    # m, half-thickness of the links
//! friction = 0.0       # Coulomb coefficient (0: frictionless)
//! stiction_speed = 1e-4 # m/s, of the regularised friction law
//! ```
//!
//! Every key is optional; a missing key keeps the value of the scenario the
//! file is applied to ([`ScenarioFile::apply_to`]), by default the paper's
//! rig ([`Scenario::default`]). Unknown keys are errors. Values are checked
//! by the core when the scenario is built, not here.

use crate::error::{Error, Result};
use hfm_core::contact::Peg;
use hfm_core::{Method, Scenario, Stop};
use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt::{self, Write as _};
use std::path::Path;

/// Cap of a first-cycle run when none is given, s.
pub const DEFAULT_MAX_DURATION: f64 = 60.0;

/// One value for every link (or joint), or one per link: `0.06` or
/// `[0.05, 0.06, 0.07]` in a file.
#[derive(Debug, Clone, PartialEq)]
pub struct PerLink(pub Vec<f64>);

impl From<&[f64]> for PerLink {
    fn from(v: &[f64]) -> Self {
        PerLink(v.to_vec())
    }
}

impl Serialize for PerLink {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self.0.as_slice() {
            [one] => s.serialize_f64(*one),
            many => many.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for PerLink {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PerLink;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a list of numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<PerLink, E> {
                Ok(PerLink(vec![v]))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<PerLink, E> {
                Ok(PerLink(vec![v as f64]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<PerLink, E> {
                Ok(PerLink(vec![v as f64]))
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<PerLink, A::Error> {
                let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0));
                while let Some(v) = seq.next_element::<f64>()? {
                    out.push(v);
                }
                if out.is_empty() {
                    return Err(de::Error::invalid_length(0, &"at least one number"));
                }
                Ok(PerLink(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// `[chain]`: the links and joints.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainSection {
    /// Number of links `N`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub links: Option<usize>,
    /// Link lengths, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<PerLink>,
    /// Link masses, kg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<PerLink>,
    /// Joint damping, N m s/rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping: Option<PerLink>,
    /// Mass position along each link, fraction of its length.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_at: Option<f64>,
    /// Rotational inertia of a uniform rod on every link.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rod_inertia: Option<bool>,
    /// Torsional joint springs, N m/rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<PerLink>,
    /// The springs' rest angles (relative), rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rest_angle: Option<PerLink>,
    /// Axial stiffness of extensible links, N/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axial_stiffness: Option<PerLink>,
    /// Axial damping of extensible links, N s/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axial_damping: Option<PerLink>,
}

/// `[start]`: the start state.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSection {
    /// Start angles, rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta0: Option<PerLink>,
    /// Start rates, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega0: Option<PerLink>,
}

/// `[input]`: the motor.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSection {
    /// Constant motor torque, N m (positive: counter-clockwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque: Option<f64>,
}

/// How a run ends, as `[run] until` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Until {
    /// After `duration`.
    Duration,
    /// At the end of the first cycle, at the latest after `max_duration`.
    FirstCycle,
}

/// `[run]`: when to stop and how often to sample.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// When the run ends (default: after `duration`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub until: Option<Until>,
    /// Simulated time, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Cap of a first-cycle run, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_duration: Option<f64>,
    /// Sampling interval of the output, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_interval: Option<f64>,
}

/// `[solver]`: the integration.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    /// `auto`, `dop853`, `sdirk4`, `esdirk5` or `rk4`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<Method>,
    /// Relative tolerance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// Absolute tolerance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// Step of the fixed-step method, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// Step budget.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u64>,
    /// Largest adaptive step, s (default: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h_max: Option<f64>,
    /// First adaptive step, s (default: automatic).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h_init: Option<f64>,
}

/// `[contact]`: the contact law between the links and the pegs.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSection {
    /// N/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// Coefficient of restitution.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f64>,
    /// m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub link_radius: Option<f64>,
    /// Coulomb coefficient of friction.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiction_speed: Option<f64>,
}

impl ContactSection {
    fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// A parsed scenario file; see the module docs for the layout.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// `[chain]`.
    #[serde(default)]
    pub chain: ChainSection,
    /// `[start]`.
    #[serde(default)]
    pub start: StartSection,
    /// `[input]`.
    #[serde(default)]
    pub input: InputSection,
    /// `[run]`.
    #[serde(default)]
    pub run: RunSection,
    /// `[solver]`.
    #[serde(default)]
    pub solver: SolverSection,
    /// `[[obstacle]]`: the pegs (`x`, `y`, `radius`, m).
    #[serde(default, rename = "obstacle", skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<Peg>,
    /// `[contact]`.
    #[serde(default, skip_serializing_if = "ContactSection::is_empty")]
    pub contact: ContactSection,
}

/// Read and parse a scenario file.
pub fn load_scenario(path: impl AsRef<Path>) -> Result<ScenarioFile> {
    load_toml(path)
}

/// Read a TOML file into `T` (a scenario file, a design grid, ...): errors
/// name the file, the line and column, and the key.
pub fn load_toml<T: serde::de::DeserializeOwned>(path: impl AsRef<Path>) -> Result<T> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_toml(&text, path)
}

/// Parse the text of a scenario file; `origin` names it in errors.
pub fn parse_scenario(text: &str, origin: impl AsRef<Path>) -> Result<ScenarioFile> {
    parse_toml(text, origin)
}

/// Parse TOML text into `T`; `origin` names it in errors.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    origin: impl AsRef<Path>,
) -> Result<T> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = match e.span() {
            Some(span) => line_column(text, span.start),
            None => (0, 0),
        };
        let mut message = one_line(e.message());
        // A value of the wrong type: name its key (the parser names only the type).
        if let (true, Some(span)) = (message.starts_with("invalid "), e.span()) {
            if let Some(key) = key_at(text, span.start) {
                message = format!("{key}: {message}");
            }
        }
        Error::Parse {
            path: origin.as_ref().to_path_buf(),
            line,
            column,
            message,
        }
    })
}

/// The key whose value is at byte offset `at`, with its table: `[chain]
/// links` (for a scenario file's one-line `key = value` entries).
fn key_at(text: &str, at: usize) -> Option<String> {
    let before = &text[..at.min(text.len())];
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    let key = before[start..].split_once('=')?.0.trim();
    if key.is_empty() {
        return None;
    }
    let table = before[..start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['));
    Some(match table {
        Some(t) => format!("{} {key}", t.split('#').next().unwrap_or(t).trim()),
        None => key.to_string(),
    })
}

/// 1-based line and column (in characters) of byte offset `at`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

impl ScenarioFile {
    /// Overwrite the fields of `scenario` that the file gives; `origin`
    /// names the file in errors.
    ///
    /// `[run]`: `until = "first-cycle"` makes a first-cycle run capped at
    /// `max_duration` (default: the cap of `scenario` if it already is a
    /// first-cycle run, else [`DEFAULT_MAX_DURATION`]); `duration` makes a
    /// fixed-time run. `duration` with `until = "first-cycle"`, and
    /// `max_duration` without it, are errors.
    pub fn apply_to(&self, scenario: &mut Scenario, origin: impl AsRef<Path>) -> Result<()> {
        let conflict = |key, problem| Error::Conflict {
            path: origin.as_ref().to_path_buf(),
            key,
            problem,
        };
        let c = &self.chain;
        let p = &mut scenario.chain;
        set(&mut p.links, c.links);
        set_list(&mut p.length, &c.length);
        set_list(&mut p.mass, &c.mass);
        set_list(&mut p.damping, &c.damping);
        set(&mut p.mass_at, c.mass_at);
        set(&mut p.rod_inertia, c.rod_inertia);
        set_list(&mut p.stiffness, &c.stiffness);
        set_list(&mut p.rest_angle, &c.rest_angle);
        set_list(&mut p.axial_stiffness, &c.axial_stiffness);
        set_list(&mut p.axial_damping, &c.axial_damping);
        set_list(&mut scenario.theta0, &self.start.theta0);
        set_list(&mut scenario.omega0, &self.start.omega0);
        set(&mut scenario.torque, self.input.torque);

        let r = &self.run;
        match r.until {
            Some(Until::FirstCycle) => {
                if r.duration.is_some() {
                    return Err(conflict(
                        "duration",
                        "cannot be given with until = \"first-cycle\" (cap the run with max_duration)",
                    ));
                }
                let max_duration = r.max_duration.unwrap_or(match scenario.stop {
                    Stop::FirstCycle { max_duration } => max_duration,
                    Stop::Duration { .. } => DEFAULT_MAX_DURATION,
                });
                scenario.stop = Stop::FirstCycle { max_duration };
            }
            Some(Until::Duration) | None => {
                if r.max_duration.is_some() {
                    return Err(conflict(
                        "max_duration",
                        "needs until = \"first-cycle\" (a fixed-time run ends after duration)",
                    ));
                }
                if let Some(duration) = r.duration {
                    scenario.stop = Stop::Duration { duration };
                } else if r.until.is_some() {
                    if let Stop::FirstCycle { .. } = scenario.stop {
                        scenario.stop = Stop::default();
                    }
                }
            }
        }
        set(&mut scenario.sample_interval, r.sample_interval);

        let s = &self.solver;
        let o = &mut scenario.solver;
        set(&mut o.method, s.method);
        set(&mut o.tol.rtol, s.rtol);
        set(&mut o.tol.atol, s.atol);
        set(&mut o.step, s.step);
        set(&mut o.max_steps, s.max_steps);
        set(&mut o.tol.h_max, s.h_max);
        if s.h_init.is_some() {
            o.tol.h_init = s.h_init;
        }
        if !self.obstacles.is_empty() {
            scenario.obstacles.clone_from(&self.obstacles);
        }
        let c = &self.contact;
        set(&mut scenario.contact.stiffness, c.stiffness);
        set(&mut scenario.contact.restitution, c.restitution);
        set(&mut scenario.contact.link_radius, c.link_radius);
        set(&mut scenario.contact.friction, c.friction);
        set(&mut scenario.contact.stiction_speed, c.stiction_speed);
        Ok(())
    }

    /// The default scenario with this file applied.
    pub fn to_scenario(&self, origin: impl AsRef<Path>) -> Result<Scenario> {
        let mut s = Scenario::default();
        self.apply_to(&mut s, origin)?;
        Ok(s)
    }

    /// Every field of `scenario`, spelled as a file (an infinite `h_max` and
    /// an automatic `h_init` are left out: they are the defaults).
    pub fn from_scenario(scenario: &Scenario) -> Self {
        let c = &scenario.chain;
        let (until, duration, max_duration) = match scenario.stop {
            Stop::Duration { duration } => (None, Some(duration), None),
            Stop::FirstCycle { max_duration } => {
                (Some(Until::FirstCycle), None, Some(max_duration))
            }
        };
        let o = &scenario.solver;
        Self {
            chain: ChainSection {
                links: Some(c.links),
                length: Some(c.length.as_slice().into()),
                mass: Some(c.mass.as_slice().into()),
                damping: Some(c.damping.as_slice().into()),
                mass_at: Some(c.mass_at),
                rod_inertia: Some(c.rod_inertia),
                // Springs only when the chain has them (a run without them
                // reports as before).
                stiffness: (!c.stiffness.is_empty()).then(|| c.stiffness.as_slice().into()),
                rest_angle: (!c.rest_angle.is_empty()).then(|| c.rest_angle.as_slice().into()),
                axial_stiffness: (!c.axial_stiffness.is_empty())
                    .then(|| c.axial_stiffness.as_slice().into()),
                axial_damping: (!c.axial_damping.is_empty())
                    .then(|| c.axial_damping.as_slice().into()),
            },
            start: StartSection {
                theta0: Some(scenario.theta0.as_slice().into()),
                omega0: Some(scenario.omega0.as_slice().into()),
            },
            input: InputSection {
                torque: Some(scenario.torque),
            },
            run: RunSection {
                until,
                duration,
                max_duration,
                sample_interval: Some(scenario.sample_interval),
            },
            solver: SolverSection {
                method: Some(o.method),
                rtol: Some(o.tol.rtol),
                atol: Some(o.tol.atol),
                step: Some(o.step),
                max_steps: Some(o.max_steps),
                h_max: o.tol.h_max.is_finite().then_some(o.tol.h_max),
                h_init: o.tol.h_init,
            },
            obstacles: scenario.obstacles.clone(),
            // The law only matters among pegs (and a run without pegs
            // reports as before).
            contact: if scenario.obstacles.is_empty() {
                ContactSection::default()
            } else {
                let k = &scenario.contact;
                ContactSection {
                    stiffness: Some(k.stiffness),
                    restitution: Some(k.restitution),
                    link_radius: Some(k.link_radius),
                    friction: Some(k.friction),
                    stiction_speed: Some(k.stiction_speed),
                }
            },
        }
    }

    /// The file as TOML with the units in comments; [`parse_scenario`] reads
    /// it back to the same value (floats are written in shortest round-trip
    /// form).
    pub fn to_toml(&self) -> String {
        let mut w = TomlWriter::default();
        let c = &self.chain;
        w.table("chain");
        w.int("links", c.links.map(|v| v as u64), "");
        w.list("length", &c.length, "m, one value or one per link");
        w.list("mass", &c.mass, "kg, one value or one per link");
        w.list(
            "damping",
            &c.damping,
            "N m s/rad, one value or one per joint",
        );
        w.float("mass_at", c.mass_at, "fraction of the link length");
        if let Some(v) = c.rod_inertia {
            w.raw(
                "rod_inertia",
                &v.to_string(),
                "uniform-rod inertia m L^2 / 12",
            );
        }
        w.list(
            "stiffness",
            &c.stiffness,
            "N m/rad, joint springs: one value (joints 2..N) or one per joint",
        );
        w.list(
            "rest_angle",
            &c.rest_angle,
            "rad, the springs' relative rest angles",
        );
        w.list(
            "axial_stiffness",
            &c.axial_stiffness,
            "N/m, extensible links: one value or one per link",
        );
        w.list(
            "axial_damping",
            &c.axial_damping,
            "N s/m, extensible links: one value or one per link",
        );
        w.table("start");
        w.list(
            "theta0",
            &self.start.theta0,
            "rad, one value or one per link",
        );
        w.list(
            "omega0",
            &self.start.omega0,
            "rad/s, one value or one per link",
        );
        w.table("input");
        w.float(
            "torque",
            self.input.torque,
            "N m, positive: counter-clockwise",
        );
        let r = &self.run;
        w.table("run");
        if let Some(u) = r.until {
            let name = match u {
                Until::Duration => "duration",
                Until::FirstCycle => "first-cycle",
            };
            w.raw("until", &format!("\"{name}\""), "duration | first-cycle");
        }
        w.float("duration", r.duration, "s");
        w.float(
            "max_duration",
            r.max_duration,
            "s, cap of a first-cycle run",
        );
        w.float("sample_interval", r.sample_interval, "s");
        let s = &self.solver;
        w.table("solver");
        if let Some(m) = s.method {
            let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
            w.raw("method", &format!("\"{}\"", m.name()), &names.join(" | "));
        }
        w.float("rtol", s.rtol, "");
        w.float("atol", s.atol, "");
        w.float("step", s.step, "s, rk4 only");
        // TOML integers are i64; a larger budget is unlimited in practice.
        w.int("max_steps", s.max_steps.map(|v| v.min(i64::MAX as u64)), "");
        w.float("h_max", s.h_max, "s, largest adaptive step");
        w.float("h_init", s.h_init, "s, first adaptive step");
        for p in &self.obstacles {
            w.array_item("obstacle");
            w.float("x", Some(p.x), "m, centre");
            w.float("y", Some(p.y), "m, centre");
            w.float("radius", Some(p.radius), "m");
        }
        let c = &self.contact;
        w.table("contact");
        w.float("stiffness", c.stiffness, "N/m");
        w.float("restitution", c.restitution, "in [0.1353, 1)");
        w.float(
            "link_radius",
            c.link_radius,
            "m, half-thickness of the links",
        );
        w.float(
            "friction",
            c.friction,
            "Coulomb coefficient (0: frictionless)",
        );
        w.float(
            "stiction_speed",
            c.stiction_speed,
            "m/s, of the regularised friction law",
        );
        w.finish()
    }
}

/// `scenario` as a complete scenario file.
pub fn scenario_to_toml(scenario: &Scenario) -> String {
    ScenarioFile::from_scenario(scenario).to_toml()
}

fn set<T: Copy>(dst: &mut T, src: Option<T>) {
    if let Some(v) = src {
        *dst = v;
    }
}

fn set_list(dst: &mut Vec<f64>, src: &Option<PerLink>) {
    if let Some(PerLink(v)) = src {
        dst.clone_from(v);
    }
}

/// A float as TOML: shortest round-trip digits, always with a `.` or an
/// exponent so that it reads back as a float; `inf` and `nan` as TOML spells
/// them.
pub(crate) fn toml_float(v: f64) -> String {
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf" } else { "-inf" }.into();
    }
    let s = crate::csv::format_f64(v);
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        s + ".0"
    }
}

/// Writes only the tables that have keys.
#[derive(Default)]
struct TomlWriter {
    out: String,
    pending: Option<&'static str>,
}

impl TomlWriter {
    fn table(&mut self, name: &'static str) {
        self.pending = Some(name);
    }
    /// Start an item of an array of tables (`[[name]]`), written at once.
    fn array_item(&mut self, name: &'static str) {
        self.pending = None;
        if !self.out.is_empty() {
            self.out.push('\n');
        }
        let _ = writeln!(self.out, "[[{name}]]");
    }
    fn raw(&mut self, key: &str, value: &str, unit: &str) {
        if let Some(t) = self.pending.take() {
            if !self.out.is_empty() {
                self.out.push('\n');
            }
            let _ = writeln!(self.out, "[{t}]");
        }
        let _ = if unit.is_empty() {
            writeln!(self.out, "{key} = {value}")
        } else {
            writeln!(self.out, "{key} = {value}  # {unit}")
        };
    }
    fn float(&mut self, key: &str, v: Option<f64>, unit: &str) {
        if let Some(v) = v {
            self.raw(key, &toml_float(v), unit);
        }
    }
    fn int(&mut self, key: &str, v: Option<u64>, unit: &str) {
        if let Some(v) = v {
            self.raw(key, &v.to_string(), unit);
        }
    }
    fn list(&mut self, key: &str, v: &Option<PerLink>, unit: &str) {
        match v.as_ref().map(|p| p.0.as_slice()) {
            None => {}
            Some([one]) => self.raw(key, &toml_float(*one), unit),
            Some(many) => {
                let items: Vec<String> = many.iter().map(|&x| toml_float(x)).collect();
                self.raw(key, &format!("[{}]", items.join(", ")), unit);
            }
        }
    }
    fn finish(self) -> String {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hfm_core::ChainParams;

    fn parse(text: &str) -> Result<ScenarioFile> {
        parse_scenario(text, "test.toml")
    }

    #[test]
    fn empty_file_is_the_default_scenario() {
        let f = parse("").unwrap();
        assert_eq!(f, ScenarioFile::default());
        assert_eq!(f.to_scenario("test.toml").unwrap(), Scenario::default());
    }

    #[test]
    fn scalars_and_lists_are_both_accepted() {
        let f = parse(
            "[chain]\nlinks = 3\nlength = 0.06\nmass = [0.01, 0.02, 3]\ndamping = 2e-4\n\
             [start]\ntheta0 = [-0.5, 0.2, 0]\nomega0 = 1\n",
        )
        .unwrap();
        let s = f.to_scenario("test.toml").unwrap();
        assert_eq!(s.chain.length, vec![0.06]);
        assert_eq!(s.chain.mass, vec![0.01, 0.02, 3.0]);
        assert_eq!(s.chain.damping, vec![2e-4]);
        assert_eq!(s.theta0, vec![-0.5, 0.2, 0.0]);
        assert_eq!(s.omega0, vec![1.0]);
        // Untouched keys keep the defaults.
        assert_eq!(s.torque, Scenario::default().torque);
        assert_eq!(s.chain.mass_at, 0.5);
    }

    #[test]
    fn a_value_of_the_wrong_type_names_its_key() {
        let e = parse("[chain]\nlinks = \"three\"\n").unwrap_err();
        assert!(matches!(e, Error::Parse { line: 2, .. }), "{e:?}");
        assert!(e.to_string().contains("[chain] links: invalid type"), "{e}");
        let e = parse("[run]\nduration = 1\n[chain]\nlength = [0.1, \"x\"]\n").unwrap_err();
        assert!(
            e.to_string().contains("[chain] length: invalid type"),
            "{e}"
        );
    }

    #[test]
    fn unknown_key_is_an_error_naming_it() {
        let e = parse("[chain]\nlinks = 3\nlenght = 0.06\n").unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, Error::Parse { line: 3, .. }), "{e:?}");
        assert!(msg.contains("lenght"), "{msg}");
        assert!(!msg.contains('\n'), "{msg}");
        let e = parse("[chian]\nlinks = 3\n").unwrap_err();
        assert!(e.to_string().contains("chian"), "{e}");
        assert!(e.is_input());
    }

    #[test]
    fn wrong_types_name_the_value() {
        let e = parse("[chain]\nlength = \"long\"\n").unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("long") && msg.contains("a number or a list"),
            "{msg}"
        );
        let e = parse("[chain]\nlength = []\n").unwrap_err();
        assert!(e.to_string().contains("at least one number"), "{e}");
        let e = parse("[solver]\nmethod = \"euler\"\n").unwrap_err();
        assert!(e.to_string().contains("euler"), "{e}");
        let e = parse("[run]\nuntil = \"forever\"\n").unwrap_err();
        assert!(e.to_string().contains("forever"), "{e}");
        let e = parse("[chain]\nlinks = -1\n").unwrap_err();
        assert!(e.to_string().contains("-1"), "{e}");
    }

    #[test]
    fn run_section_stops() {
        let s = parse("[run]\nuntil = \"first-cycle\"\n")
            .unwrap()
            .to_scenario("t")
            .unwrap();
        assert_eq!(
            s.stop,
            Stop::FirstCycle {
                max_duration: DEFAULT_MAX_DURATION
            }
        );
        let s = parse("[run]\nuntil = \"first-cycle\"\nmax_duration = 5\n")
            .unwrap()
            .to_scenario("t")
            .unwrap();
        assert_eq!(s.stop, Stop::FirstCycle { max_duration: 5.0 });
        let s = parse("[run]\nduration = 2.5\n")
            .unwrap()
            .to_scenario("t")
            .unwrap();
        assert_eq!(s.stop, Stop::Duration { duration: 2.5 });
        let e = parse("[run]\nuntil = \"first-cycle\"\nduration = 1\n")
            .unwrap()
            .to_scenario("t")
            .unwrap_err();
        assert!(
            matches!(
                e,
                Error::Conflict {
                    key: "duration",
                    ..
                }
            ),
            "{e:?}"
        );
        let e = parse("[run]\nmax_duration = 1\n")
            .unwrap()
            .to_scenario("t")
            .unwrap_err();
        assert!(
            matches!(
                e,
                Error::Conflict {
                    key: "max_duration",
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("max_duration"));
    }

    #[test]
    fn round_trip_of_a_scenario() {
        let mut s = Scenario {
            chain: ChainParams {
                links: 4,
                length: vec![0.05, 0.06, 0.07, 1.0 / 3.0],
                mass: vec![0.013],
                damping: vec![1.1e-4, 1.8e-4, 1e-20, 0.0],
                mass_at: 0.45,
                rod_inertia: true,
                ..ChainParams::default()
            },
            theta0: vec![-0.5, 0.2, std::f64::consts::PI, 1e300],
            omega0: vec![-1.25],
            torque: -0.05,
            stop: Stop::FirstCycle { max_duration: 12.0 },
            sample_interval: 2.5e-4,
            ..Default::default()
        };
        s.solver.method = Method::Sdirk4;
        s.solver.tol.rtol = 1e-9;
        s.solver.tol.atol = 3e-12;
        s.solver.tol.h_max = 0.01;
        s.solver.tol.h_init = Some(1e-7);
        s.solver.step = 5e-5;
        s.solver.max_steps = 123_456;
        let text = scenario_to_toml(&s);
        let back = parse(&text).unwrap().to_scenario("t").unwrap();
        assert_eq!(back, s, "{text}");

        let d = Scenario::default();
        let text = scenario_to_toml(&d);
        assert!(text.contains("damping = 0.00015  # N m s/rad"), "{text}");
        assert!(!text.contains("h_max"), "{text}");
        assert_eq!(parse(&text).unwrap().to_scenario("t").unwrap(), d);
    }

    #[test]
    fn floats_read_back_as_floats() {
        for v in [
            1.0,
            -2.0,
            0.0,
            1e-7,
            1.5e-4,
            123456789.0,
            1e22,
            f64::MIN_POSITIVE,
        ] {
            let t = toml_float(v);
            let f: toml::Value = toml::from_str(&format!("x = {t}")).unwrap();
            assert_eq!(f["x"].as_float(), Some(v), "{t}");
        }
    }
}
