//! The page's files, embedded in the binary: crates/hfm-web/page and the
//! engine built by build.rs.

/// One file of the page.
#[derive(Debug, Clone, Copy)]
pub struct Asset {
    /// Its name (and path under `/`).
    pub name: &'static str,
    /// Its media type.
    pub content_type: &'static str,
    /// Its bytes.
    pub bytes: &'static [u8],
}

macro_rules! page {
    ($name:literal, $type:expr) => {
        Asset {
            name: $name,
            content_type: $type,
            bytes: include_bytes!(concat!("../../../hfm-web/page/", $name)),
        }
    };
}

const JS: &str = "text/javascript; charset=utf-8";

/// Every file of the page; the first is served at `/`.
pub const ASSETS: [Asset; 10] = [
    page!("index.html", "text/html; charset=utf-8"),
    page!("style.css", "text/css; charset=utf-8"),
    page!("app.js", JS),
    page!("chart.js", JS),
    page!("panels.js", JS),
    page!("share.js", JS),
    page!("engine.js", JS),
    page!("view.js", JS),
    page!("worker.js", JS),
    Asset {
        name: "hfm_web.wasm",
        content_type: "application/wasm",
        bytes: include_bytes!(concat!(env!("OUT_DIR"), "/hfm_web.wasm")),
    },
];

/// The file at a request's path (`/` is the page).
pub fn at(path: &str) -> Option<&'static Asset> {
    let name = path.split(['?', '#']).next().unwrap_or("");
    let name = name.trim_start_matches('/');
    let name = if name.is_empty() { "index.html" } else { name };
    ASSETS.iter().find(|a| a.name == name)
}

/// The engine is in the binary, or why not.
pub fn check_engine() -> Result<(), String> {
    let wasm = ASSETS[ASSETS.len() - 1].bytes;
    if wasm.is_empty() {
        Err(format!(
            "this hfm was built without the page's engine: {}",
            env!("HFM_WEB_MISSING")
        ))
    } else {
        Ok(())
    }
}

/// Total size of the page, bytes.
pub fn total_bytes() -> usize {
    ASSETS.iter().map(|a| a.bytes.len()).sum()
}
