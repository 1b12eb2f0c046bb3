//! Torque plan files (`hfm plan -o plan.toml`): one `[[segments]]` table per
//! constant-torque piece, in order from `t = 0`.
//!
//! ```toml
//! [[segments]]
//! start = 0.0    # s
//! end = 0.08     # s
//! torque = 0.075 # N m
//! [[segments]]
//! start = 0.08
//! end = 0.1377
//! torque = -0.207
//! ```

use crate::error::{Error, Result};
use hfm_core::analysis::plan::TorquePlan;
use hfm_core::text::short;
use std::path::Path;

/// The plan as TOML (floats in shortest round-trip form), with a comment
/// line on top.
pub fn plan_to_toml(plan: &TorquePlan, comment: &str) -> String {
    let mut out = format!("# {comment}\n");
    for s in &plan.segments {
        out.push_str(&format!(
            "[[segments]]\nstart = {}  # s\nend = {}  # s\ntorque = {}  # N m\n",
            toml_float(s.start),
            toml_float(s.end),
            toml_float(s.torque)
        ));
    }
    out
}

fn toml_float(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) || !v.is_finite() {
        s
    } else {
        format!("{s}.0")
    }
}

/// Read a plan file; the error names the file, line and column.
pub fn load_plan(path: impl AsRef<Path>) -> Result<TorquePlan> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| Error::ReadTable {
        path: path.to_path_buf(),
        source,
    })?;
    parse_plan(&text, path)
}

/// Parse the text of a plan file; `origin` names it in errors.
pub fn parse_plan(text: &str, origin: impl AsRef<Path>) -> Result<TorquePlan> {
    toml::from_str(text).map_err(|e| {
        let at = e.span().map_or(0, |s| s.start);
        let before = &text[..at.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
        Error::Parse {
            path: origin.as_ref().to_path_buf(),
            line,
            column,
            message: e.message().split_whitespace().collect::<Vec<_>>().join(" "),
        }
    })
}

/// One line per segment, for messages: `0.075 N m for 0-0.08 s`.
pub fn describe(plan: &TorquePlan) -> String {
    (plan.segments.iter())
        .map(|s| {
            format!(
                "{} N m for {}-{} s",
                short(s.torque),
                short(s.start),
                short(s.end)
            )
        })
        .collect::<Vec<_>>()
        .join(", then ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use hfm_core::analysis::plan::Segment;

    #[test]
    fn a_plan_reads_back_to_the_same_bits() {
        let plan = TorquePlan {
            segments: vec![
                Segment {
                    start: 0.0,
                    end: 0.08,
                    torque: 0.075_356_592_945_287_45,
                },
                Segment {
                    start: 0.08,
                    end: 0.137_749_240_182_967_03,
                    torque: -0.3,
                },
            ],
        };
        let text = plan_to_toml(&plan, "test");
        assert_eq!(parse_plan(&text, "p.toml").unwrap(), plan);
        let e = parse_plan("[[segments]]\nstart = 0.0\nend = 1.0\n", "p.toml").unwrap_err();
        assert!(e.to_string().contains("torque"), "{e}");
        let e = parse_plan(
            "[[segments]]\nstart = 0.0\nend = 1.0\ntorque = 0.1\nx = 1\n",
            "p.toml",
        )
        .unwrap_err();
        assert!(e.to_string().contains("unknown field `x`"), "{e}");
    }
}
