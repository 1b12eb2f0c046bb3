//! `hfm serve`: the page from the binary on a local HTTP server.

use super::{assets, http};
use crate::common;
use crate::exit::UsageError;
use anyhow::Result;
use clap::Args;
use std::net::IpAddr;

/// Serve the interactive page on this machine and print its address.
///
/// The page runs the engine (hfm-core compiled to WebAssembly) in the
/// browser: click a target, get every constant torque that reaches it,
/// watch the chain swing, see the reachable region, export the scenario.
/// The files are embedded in this binary; nothing is fetched from the
/// network. Ctrl-C stops the server.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Examples: hfm serve --open; hfm serve --port 0 (any free port; \
    the address is printed on stderr).\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input (e.g. a port in use)."
)]
pub struct ServeArgs {
    /// TCP port; 0 picks a free one
    #[arg(long, value_name = "PORT", default_value_t = 8080)]
    pub port: u16,

    /// Address to listen on (127.0.0.1: this machine only)
    #[arg(long, value_name = "IP", default_value = "127.0.0.1")]
    pub address: IpAddr,

    /// Open the page in the default browser
    #[arg(long)]
    pub open: bool,
}

/// Run `hfm serve`.
pub fn run_serve(a: &ServeArgs) -> Result<()> {
    assets::check_engine().map_err(anyhow::Error::msg)?;
    let listener = std::net::TcpListener::bind((a.address, a.port)).map_err(|e| {
        UsageError(format!(
            "--port {}: cannot listen on {}:{} ({e})",
            a.port, a.address, a.port
        ))
    })?;
    let url = format!("http://{}/", listener.local_addr()?);
    common::eprint(&format!(
        "serving the page at {url} ({:.0} kB; Ctrl-C stops)\n",
        assets::total_bytes() as f64 / 1e3
    ));
    if a.open {
        open_browser(&url);
    }
    match http::serve(listener, page_file)? {}
}

/// The page's file at `path`, or 404.
fn page_file(path: &str) -> http::Reply {
    match assets::at(path) {
        Some(f) => http::Reply {
            status: 200,
            content_type: f.content_type,
            body: f.bytes,
            headers: &["Cache-Control: no-cache"],
        },
        None => http::Reply {
            status: 404,
            content_type: "text/plain",
            body: b"not found\n",
            headers: &[],
        },
    }
}

/// Open `url` in the desktop's browser; a failure only warns.
fn open_browser(url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else if cfg!(windows) {
        "explorer"
    } else {
        "xdg-open"
    };
    if let Err(e) = std::process::Command::new(opener).arg(url).spawn() {
        common::eprint(&format!(
            "warning: --open: could not start {opener} ({e}); open {url} yourself\n"
        ));
    }
}
