//! Core and study errors as the CLI prints them: a bad field of a spec
//! becomes a usage error naming the flag that set it and the value as the
//! flag takes it.

use crate::exit::UsageError;
use hfm_core::text::short;

/// A study's error for the CLI: a bad field of a spec becomes a usage error
/// naming its flag (`--field-name VALUE: requirement`).
pub fn study_error(e: hfm_study::Error) -> anyhow::Error {
    match e {
        hfm_study::Error::InvalidSpec {
            field,
            value,
            requirement,
        } => UsageError(format!(
            "--{} {value}: {requirement}",
            field.replace('_', "-")
        ))
        .into(),
        // A size over the memory contract is the user's choice: name its flag.
        hfm_study::Error::Core {
            source: source @ hfm_core::Error::TooLarge { .. },
            ..
        } => option_error(source),
        other => other.into(),
    }
}

/// A core error for the CLI: an invalid option of a spec becomes a usage
/// error naming its flag (angles in degrees, as the flags take them).
pub fn option_error(e: hfm_core::Error) -> anyhow::Error {
    match e {
        hfm_core::Error::InvalidOption {
            field,
            value,
            requirement,
        } => {
            let (flag, value) = match field.strip_suffix("_angle") {
                Some(stem) => (format!("--{stem}-deg"), value.to_degrees()),
                None => (format!("--{}", field.replace('_', "-")), value),
            };
            UsageError(format!("{flag} {}: {requirement}", short(value))).into()
        }
        hfm_core::Error::Bound(m) => UsageError(format!("--bounds {m}")).into(),
        hfm_core::Error::TooLarge {
            field,
            value,
            bytes,
        } => too_large(
            &format!("--{}", field.replace('_', "-")),
            &short(value),
            bytes,
        ),
        other => other.into(),
    }
}

/// A size over the memory contract, as a usage error naming the flag.
fn too_large(flag: &str, value: &str, bytes: f64) -> anyhow::Error {
    use hfm_core::resources::{gib, MEMORY_LIMIT};
    UsageError(format!(
        "{flag} {value}: needs about {} of memory, over the limit of {}",
        gib(bytes),
        gib(MEMORY_LIMIT)
    ))
    .into()
}

/// How a spec's field is spelled on the command line, for its messages.
#[derive(Debug, Clone)]
pub struct FlagName {
    /// The spec's field (`hold_angle`).
    pub field: &'static str,
    /// The flag that set it (`--hold-deg`), or where else it came from.
    pub flag: String,
    /// The spec holds radians and the flag degrees.
    pub degrees: bool,
    /// The unit shown after the field's value when it bounds another field.
    pub unit: &'static str,
    /// The value as the flag spells it (a list), instead of the spec's number.
    pub shown: Option<String>,
    /// The flag takes a list: a bad element is named after the list.
    pub list: bool,
}

impl FlagName {
    /// `field` set by `flag`, in the spec's units.
    pub fn new(field: &'static str, flag: impl Into<String>, unit: &'static str) -> Self {
        Self {
            field,
            flag: flag.into(),
            degrees: false,
            unit,
            shown: None,
            list: false,
        }
    }

    /// `field` set by a list flag given as `given`: a bad element `v` prints
    /// `--flag GIVEN: V UNIT: requirement`.
    pub fn list(field: &'static str, flag: &str, given: String, unit: &'static str) -> Self {
        Self {
            list: true,
            ..Self::new(field, flag, unit).shown(given)
        }
    }

    /// `field` (rad) set by `flag` (deg).
    pub fn degrees(field: &'static str, flag: &str) -> Self {
        Self {
            degrees: true,
            ..Self::new(field, flag, "deg")
        }
    }

    /// The value as the flag spells it.
    pub fn shown(mut self, text: String) -> Self {
        self.shown = Some(text);
        self
    }

    fn value(&self, v: f64) -> String {
        match &self.shown {
            Some(text) => text.clone(),
            None if self.degrees => short(v.to_degrees()),
            None => short(v),
        }
    }
}

/// A core error for a command whose spec fields the table `names` maps to
/// its flags: an invalid field becomes a usage error naming the flag and the
/// value as the flag takes it (`--hold-deg 2: must lie above --engage-deg 5
/// deg`); fields not in the table fall back to [`option_error`].
pub fn spec_error(e: hfm_core::Error, names: &[FlagName]) -> anyhow::Error {
    let find = |f: &str| names.iter().find(|n| n.field == f);
    match e {
        hfm_core::Error::InvalidOption {
            field,
            value,
            requirement,
        } if find(field).is_some() => {
            let n = find(field).expect("found");
            if n.list {
                let unit = if n.unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", n.unit)
                };
                let given = n.value(value);
                return UsageError(format!(
                    "{} {given}: {}{unit}: {requirement}",
                    n.flag,
                    short(value)
                ))
                .into();
            }
            UsageError(format!("{} {}: {requirement}", n.flag, n.value(value))).into()
        }
        hfm_core::Error::TooLarge {
            field,
            value,
            bytes,
        } if find(field).is_some() => {
            let n = find(field).expect("found");
            too_large(&n.flag, &n.value(value), bytes)
        }
        hfm_core::Error::InvalidRelation {
            field,
            value,
            requirement,
            other,
            bound,
        } if !find(field).is_some_and(|n| n.list) => {
            let this = find(field).map_or_else(
                || format!("--{} {}", field.replace('_', "-"), short(value)),
                |n| format!("{} {}", n.flag, n.value(value)),
            );
            let that = find(other).map_or_else(
                || format!("{} {}", other.replace('_', " "), short(bound)),
                |n| format!("{} {} {}", n.flag, n.value(bound), n.unit),
            );
            UsageError(format!("{this}: {requirement} {}", that.trim_end())).into()
        }
        other => option_error(other),
    }
}
