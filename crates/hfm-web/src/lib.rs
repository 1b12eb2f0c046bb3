//! The engine of hfm's interactive page (`hfm serve`, `hfm web`).
//!
//! The page sends one JSON request at a time, `{"op": "reach", ...}`, and gets
//! one JSON answer. Each request is answered by the same library call that
//! the CLI makes (`hfm reach`, `hfm workspace`, `hfm simulate`), on a scenario
//! given as the CLI's scenario file ([`hfm_io::scenario::ScenarioFile`], as
//! JSON), so that the page and the CLI agree to the last digit on the same
//! input.
//!
//! Compiled for `wasm32-unknown-unknown`, the requests go through a plain C
//! ABI ([`mod@ffi`]) and a small hand-written loader in the page: no
//! wasm-bindgen, no bundler. Compiled natively, [`handle`] answers the same
//! requests for the tests.

pub mod control;
pub mod ffi;
pub mod jobs;
pub mod plan;
pub mod setup;

use serde::Deserialize;

/// One request of the page.
#[derive(Debug, Deserialize)]
#[serde(tag = "op", rename_all = "kebab-case")]
pub enum Request {
    /// The defaults of every panel (written once, in hfm-core and hfm-io).
    Defaults,
    /// A scenario checked: its file text and its chain drawn at each start.
    Scenario(jobs::ScenarioRequest),
    /// Every constant torque whose first-cycle path passes through a target.
    Reach(jobs::ReachRequest),
    /// One torque's first cycle: frames of the chain and the TCP path.
    Path(jobs::PathRequest),
    /// The coverage of the ideal workspace by a start set, with its raster.
    Coverage(jobs::CoverageRequest),
    /// One closed-loop run beside the open loop.
    Control(control::ControlRequest),
    /// The Monte-Carlo bands of a torque.
    Bands(control::ControlRequest),
    /// A torque plan of K constant segments through a target.
    Plan(plan::PlanRequest),
}

/// Answer a request given as JSON: the answer as JSON, or the message of what
/// was wrong (one line, naming the bad field and value).
pub fn handle(request: &str) -> Result<String, String> {
    let request: Request =
        serde_json::from_str(request).map_err(|e| format!("bad request: {e}"))?;
    let answer = match request {
        Request::Defaults => serde_json::to_value(jobs::defaults()),
        Request::Scenario(r) => serde_json::to_value(jobs::scenario(&r)?),
        Request::Reach(r) => serde_json::to_value(jobs::reach(&r)?),
        Request::Path(r) => serde_json::to_value(jobs::path(&r)?),
        Request::Coverage(r) => serde_json::to_value(jobs::coverage(&r)?),
        Request::Control(r) => serde_json::to_value(control::control(&r)?),
        Request::Bands(r) => serde_json::to_value(control::bands(&r)?),
        Request::Plan(r) => serde_json::to_value(plan::plan(&r)?),
    };
    answer
        .and_then(|v| serde_json::to_string(&v))
        .map_err(|e| format!("could not write the answer: {e}"))
}
