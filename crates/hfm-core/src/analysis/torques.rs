//! Sets of constant torques: an explicit list or a range.

use crate::error::{Error, Result};

/// Spacing of a torque range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Spacing {
    /// Evenly spaced.
    #[default]
    Lin,
    /// Evenly spaced in `log |tau|` (the range must not contain 0).
    Log,
}

impl Spacing {
    /// The spacing's name as the CLI and the spec files spell it.
    pub fn name(self) -> &'static str {
        match self {
            Spacing::Lin => "lin",
            Spacing::Log => "log",
        }
    }
}

/// Which torques (N m) a family uses; in TOML `torques = { list = [0.02,
/// 0.05] }` or `[torques.range]` with `lo`, `hi`, `count`, `spacing`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum TorqueSet {
    /// Exactly these torques.
    List(Vec<f64>),
    /// `count` torques from `lo` to `hi` inclusive.
    Range {
        /// Lower end, N m.
        lo: f64,
        /// Upper end, N m.
        hi: f64,
        /// Number of torques (>= 2, or 1 when `lo == hi`).
        count: usize,
        /// Spacing.
        spacing: Spacing,
    },
}

fn bad(field: &'static str, value: f64, requirement: &'static str) -> Error {
    Error::InvalidOption {
        field,
        value,
        requirement,
    }
}

impl TorqueSet {
    /// The torques, N m, in the order given (lists) or ascending (ranges).
    pub fn torques(&self) -> Result<Vec<f64>> {
        match self {
            TorqueSet::List(v) => {
                if v.is_empty() {
                    return Err(bad("torques", 0.0, "the list must not be empty"));
                }
                if let Some(&t) = v.iter().find(|t| !t.is_finite()) {
                    return Err(bad("torques", t, "must be finite (N m)"));
                }
                Ok(v.clone())
            }
            &TorqueSet::Range {
                lo,
                hi,
                count,
                spacing,
            } => {
                if !lo.is_finite() || !hi.is_finite() {
                    return Err(bad(
                        "torque_range",
                        if lo.is_finite() { hi } else { lo },
                        "must be finite (N m)",
                    ));
                }
                if lo > hi {
                    return Err(bad(
                        "torque_range",
                        lo,
                        "the lower end must not exceed the upper end",
                    ));
                }
                if count == 0 || (count == 1 && lo != hi) {
                    return Err(bad(
                        "count",
                        count as f64,
                        "must be at least 2 for a range (1 when lo = hi)",
                    ));
                }
                if count == 1 {
                    return Ok(vec![lo]);
                }
                let u = |i: usize| i as f64 / (count - 1) as f64;
                match spacing {
                    Spacing::Lin => Ok((0..count).map(|i| lo + (hi - lo) * u(i)).collect()),
                    Spacing::Log => {
                        if lo <= 0.0 && hi >= 0.0 {
                            return Err(bad(
                                "torque_range",
                                if lo == 0.0 { lo } else { hi },
                                "log spacing needs a range on one side of 0 (use lin, or two ranges)",
                            ));
                        }
                        let (a, b) = (lo.abs().ln(), hi.abs().ln());
                        let s = lo.signum();
                        Ok((0..count).map(|i| s * (a + (b - a) * u(i)).exp()).collect())
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_lists() {
        let r = TorqueSet::Range {
            lo: -0.3,
            hi: 0.3,
            count: 3,
            spacing: Spacing::Lin,
        };
        assert_eq!(r.torques().unwrap(), vec![-0.3, 0.0, 0.3]);
        let r = TorqueSet::Range {
            lo: 0.01,
            hi: 1.0,
            count: 3,
            spacing: Spacing::Log,
        };
        let t = r.torques().unwrap();
        assert!((t[1] - 0.1).abs() < 1e-15 && (t[2] - 1.0).abs() < 1e-15);
        let r = TorqueSet::Range {
            lo: -1.0,
            hi: -0.01,
            count: 3,
            spacing: Spacing::Log,
        };
        assert!((r.torques().unwrap()[1] + 0.1).abs() < 1e-15);
        assert!(TorqueSet::Range {
            lo: -0.1,
            hi: 0.1,
            count: 3,
            spacing: Spacing::Log
        }
        .torques()
        .is_err());
        assert!(TorqueSet::Range {
            lo: 0.2,
            hi: 0.1,
            count: 3,
            spacing: Spacing::Lin
        }
        .torques()
        .is_err());
        assert!(TorqueSet::List(vec![]).torques().is_err());
        assert!(TorqueSet::List(vec![f64::NAN]).torques().is_err());
    }
}
