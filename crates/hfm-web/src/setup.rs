//! The page's scenario: the CLI's scenario file, applied to the defaults as
//! `hfm ... --scenario FILE` applies it, and its starts.

use hfm_core::analysis::starts::check_angles;
use hfm_core::{Chain, Scenario, State};
use hfm_io::scenario::ScenarioFile;

/// How the page's scenario is named in messages.
const ORIGIN: &str = "the page's scenario";

/// A scenario ready to run: the defaults with the file applied, and its
/// chain among its pegs.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The scenario.
    pub scenario: Scenario,
    /// Its chain, checked.
    pub chain: Chain,
}

/// The scenario of `file`, checked as the CLI checks a scenario file.
pub fn setup(file: &ScenarioFile) -> Result<Setup, String> {
    let scenario = file.to_scenario(ORIGIN).map_err(|e| e.to_string())?;
    let (chain, _) = scenario
        .chain_and_start()
        .and_then(|cs| scenario.solver.validate().map(|()| cs))
        .map_err(|e| format!("invalid scenario: {e}"))?;
    Ok(Setup { scenario, chain })
}

/// The starts at the angles `degrees` (all links at that angle, at rest), as
/// `--starts` gives them.
pub fn starts(chain: &Chain, degrees: &[f64]) -> Result<Vec<State>, String> {
    check_angles("starts_deg", degrees).map_err(|e| e.to_string())?;
    Ok(degrees
        .iter()
        .map(|d| State::straight(chain.links(), d.to_radians()))
        .collect())
}

/// The scenario of `file` and its start `index` of the set `degrees`.
pub fn at_start(
    file: &ScenarioFile,
    degrees: &[f64],
    index: usize,
) -> Result<(Setup, State), String> {
    let s = setup(file)?;
    let start = starts(&s.chain, degrees)?
        .into_iter()
        .nth(index)
        .ok_or_else(|| format!("start: {index} is not in the start set"))?;
    Ok((s, start))
}

/// The start set `[0]` deg, the CLI's default for `hfm reach`.
pub fn default_starts() -> Vec<f64> {
    vec![0.0]
}
