//! `hfm serve` and `hfm web`: the interactive page (crates/hfm-web), served
//! from the binary or written as static files.

mod assets;
mod http;
mod serve;

pub use serve::{run_serve, ServeArgs};

use crate::common;
use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// Write the interactive page as static files, for any web host.
///
/// The page runs the engine (hfm-core compiled to WebAssembly) in the
/// browser: click a target, get every constant torque that reaches it, watch
/// the chain swing. It needs no network once loaded. Serve the folder over
/// HTTP (browsers do not run WebAssembly workers from file://), e.g.
/// `python3 -m http.server -d DIR`, or use `hfm serve`.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Example: hfm web --out site && python3 -m http.server -d site\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input."
)]
pub struct WebArgs {
    /// The folder to write the page into (created if missing; files of the
    /// same names are replaced)
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,

    /// Print the list of files written as one JSON document on stdout
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct WebReport {
    version: &'static str,
    command: &'static str,
    out: String,
    files: Vec<&'static str>,
    bytes: usize,
}

/// Run `hfm web`.
pub fn run_web(a: &WebArgs) -> Result<()> {
    assets::check_engine().map_err(anyhow::Error::msg)?;
    let staging = common::out_folder(&a.out)?;
    for f in &assets::ASSETS {
        std::fs::write(staging.path().join(f.name), f.bytes)
            .with_context(|| format!("cannot write {}", f.name))?;
    }
    for f in &assets::ASSETS {
        std::fs::rename(staging.path().join(f.name), a.out.join(f.name))
            .with_context(|| format!("cannot move {} into {}", f.name, a.out.display()))?;
    }
    drop(staging);
    let report = WebReport {
        version: common::VERSION,
        command: "web",
        out: a.out.display().to_string(),
        files: assets::ASSETS.iter().map(|f| f.name).collect(),
        bytes: assets::total_bytes(),
    };
    if a.json {
        common::print_json(&report)
    } else {
        common::eprint(&format!(
            "wrote the page ({} files, {:.0} kB) into {}; serve it over HTTP, e.g. \
             python3 -m http.server -d {}\n",
            report.files.len(),
            report.bytes as f64 / 1e3,
            report.out,
            report.out
        ));
        Ok(())
    }
}
