//! # hfm-io
//!
//! The file edge of **hfm**: scenario files (TOML) mapped onto
//! [`hfm_core::Scenario`], streaming CSV output of a run, atomic output files,
//! JSON run summaries, and motion-capture recordings (CSV or C3D) read into a
//! [`Recording`] ([`recording`]), and the CSV tables of the commands with their
//! readers ([`tables`]). It never prints; errors name the file, the key or
//! the value ([`Error`]).
//!
//! ```
//! let file = hfm_io::parse_scenario("[chain]\nlength = [0.05, 0.06, 0.07]\n", "inline").unwrap();
//! let scenario = file.to_scenario("inline").unwrap();
//! assert_eq!(scenario.chain.length, vec![0.05, 0.06, 0.07]);
//! let text = hfm_io::scenario_to_toml(&scenario);
//! assert_eq!(hfm_io::parse_scenario(&text, "again").unwrap().to_scenario("again").unwrap(), scenario);
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod calibration;
pub mod csv;
pub mod error;
pub mod export;
pub mod fitted;
pub mod output;
pub mod part;
pub mod plan;
pub mod recording;
pub mod scenario;
pub mod summary;
pub mod tables;
pub mod temporaries;

pub use csv::{csv_header, csv_header_extensible, csv_header_with_contacts, format_f64, CsvWriter};
pub use error::{Error, Result};
pub use output::{Output, OutputTarget};
pub use recording::{
    parse_c3d, parse_csv_recording, read_c3d, read_csv_recording, read_recording, C3dProblem,
    CsvOptions, CsvProblem, Marker, Recording, Units,
};
pub use scenario::{
    load_scenario, load_toml, parse_scenario, parse_toml, scenario_to_toml, PerLink, ScenarioFile,
    Until, DEFAULT_MAX_DURATION,
};
pub use summary::RunReport;
