//! What the flags of `hfm reach` ask for: the spec of a search, the
//! targets, the parameters as reported and the fingerprint of the inputs.

use super::render::Parameters;
use super::ReachArgs;
use crate::args::list;
use crate::common::{self, FlagName, ModelJson};
use crate::shard;
use anyhow::Result;
use hfm_core::analysis::reach::ReachSpec;
use hfm_core::analysis::verify::DEFAULT_VERIFY_METHOD;

/// The spec of the flags for the target `target` (given by `flag` as
/// `shown`), with the flag of each field for its messages.
pub(super) fn spec(
    a: &ReachArgs,
    setup: &common::Setup,
    (target, flag, shown): Target,
) -> Result<(ReachSpec, Vec<FlagName>)> {
    let mut s = ReachSpec::new(target);
    let mut names = vec![
        FlagName::new("target", flag, "m").shown(shown),
        FlagName::new("grid", "--bracket-count", ""),
        FlagName::new("tolerance", "--tolerance", "m"),
    ];
    let o = &mut s.options;
    if let Some(r) = &a.torque_range {
        o.torque_range = common::pair(r, "--torque-range", "LO,HI")?;
        names.push(FlagName::new("torque_range", "--torque-range", "N m").shown(list(&r.0)));
    }
    o.grid = a.bracket_count.unwrap_or(o.grid);
    o.tolerance = a.tolerance.unwrap_or(o.tolerance);
    o.solver = setup.scenario.solver;
    let cap = match (a.max_duration, setup.file_max_duration) {
        (Some(d), _) => Some((d, "--max-duration")),
        (None, Some(d)) => Some((d, "[run] max_duration of the scenario file")),
        (None, None) => None,
    };
    if let Some((d, flag)) = cap {
        o.max_duration = d;
        names.push(FlagName::new("max_duration", flag, "s"));
    }
    s.prefer = a.prefer.into();
    let method = a.solver.method.map_or(DEFAULT_VERIFY_METHOD, Into::into);
    s.verify = a.verify.then_some(method);
    s.validate().map_err(|e| common::spec_error(e, &names))?;
    Ok((s, names))
}

/// Check `targets` as the spec checks its target, each named by its flag.
pub(super) fn check_targets(targets: &[Target]) -> Result<()> {
    for (t, flag, shown) in targets {
        hfm_core::analysis::reach::validate_target(*t).map_err(|e| {
            common::spec_error(
                e,
                &[FlagName::new("target", *flag, "m").shown(shown.clone())],
            )
        })?;
    }
    Ok(())
}

/// A target, m, the flag that gives it and how it is shown in messages.
pub(super) type Target = ([f64; 2], &'static str, String);

/// The targets of `--target` (each named as given) or `--targets`.
pub(super) fn targets_of(a: &ReachArgs) -> Result<Vec<Target>> {
    match &a.targets {
        Some(path) => {
            let t = hfm_io::tables::targets::read_targets(path).map_err(|e| {
                crate::exit::usage(format!("--targets: {:#}", anyhow::Error::from(e)))
            })?;
            if t.is_empty() {
                return Err(crate::exit::usage(format!(
                    "--targets {}: the file holds no target (a header x,y and a row per target)",
                    path.display()
                )));
            }
            Ok((t.into_iter().enumerate())
                .map(|(i, t)| {
                    let shown = format!("{}, row {} ({})", path.display(), i + 1, list(&t));
                    (t, "--targets", shown)
                })
                .collect())
        }
        None => (a.target.iter())
            .map(|t| {
                let (x, y) = common::pair(t, "--target", "X,Y")?;
                Ok(([x, y], "--target", list(&t.0)))
            })
            .collect(),
    }
}

/// The parameters of a search (one target or a batch).
pub(super) fn parameters(
    setup: &common::Setup,
    starts: &[common::Start],
    spec: &ReachSpec,
) -> Parameters {
    let o = &spec.options;
    Parameters {
        model: ModelJson::of(&setup.scenario),
        starts: (starts.iter().enumerate())
            .map(|(i, s)| s.to_json(i))
            .collect(),
        torque_range: [o.torque_range.0, o.torque_range.1],
        prefer: spec.prefer.name(),
        bracket_count: o.grid,
        tolerance: o.tolerance,
        max_duration: o.max_duration,
    }
}

/// The fingerprint of a search's inputs: the chain, the starts, the
/// search and the targets (a part of another study is refused).
pub(super) fn study(
    setup: &common::Setup,
    states: &[hfm_core::State],
    spec: &ReachSpec,
    points: &[[f64; 2]],
) -> String {
    let search = (&spec.options, spec.prefer, spec.verify);
    shard::study_of(&(&setup.chain, states, search, points))
}
