//! `hfm serve`: the page from the binary on a local HTTP server.

use super::assets;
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
    let server = tiny_http::Server::http((a.address, a.port)).map_err(|e| {
        UsageError(format!(
            "--port {}: cannot listen on {}:{} ({e})",
            a.port, a.address, a.port
        ))
    })?;
    let url = match server.server_addr().to_ip() {
        Some(addr) => format!("http://{addr}/"),
        None => format!("http://{}:{}/", a.address, a.port),
    };
    common::eprint(&format!(
        "serving the page at {url} ({:.0} kB; Ctrl-C stops)\n",
        assets::total_bytes() as f64 / 1e3
    ));
    if a.open {
        open_browser(&url);
    }
    for request in server.incoming_requests() {
        let response = match (request.method(), assets::at(request.url())) {
            (tiny_http::Method::Get | tiny_http::Method::Head, Some(f)) => {
                tiny_http::Response::from_data(f.bytes)
                    .with_header(header("Content-Type", f.content_type))
                    .with_header(header("Cache-Control", "no-cache"))
            }
            (tiny_http::Method::Get | tiny_http::Method::Head, None) => {
                tiny_http::Response::from_data(&b"not found\n"[..]).with_status_code(404)
            }
            _ => tiny_http::Response::from_data(&b"method not allowed\n"[..])
                .with_status_code(405)
                .with_header(header("Allow", "GET, HEAD")),
        };
        // A browser that went away is not an error of the server.
        let _ = request.respond(response);
    }
    Ok(())
}

fn header(name: &str, value: &str) -> tiny_http::Header {
    tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("ASCII header")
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
