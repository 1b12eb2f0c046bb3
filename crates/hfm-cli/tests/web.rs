//! `hfm web` and `hfm serve`: the page's files from the binary, written or
//! served; and the page's engine (crates/hfm-web, natively) answering as the
//! CLI does on the same input. The page itself, in a browser, is tested by
//! tests/browser (Playwright in Debian's chromium).

mod support;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Command, Stdio};
use support::{assert_ok, f, hfm, hfm_in, json_of, stderr};

/// Why the binary has no engine (empty: it has one).
const MISSING: &str = env!("HFM_WEB_MISSING");
const PAGE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../hfm-web/page");

#[test]
fn hfm_web_writes_the_page_and_its_engine() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("site");
    let o = hfm(&["web", "--out", out.to_str().unwrap(), "--json"]);
    if !MISSING.is_empty() {
        // Built without the wasm32 target: says so and how to get it.
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).contains("rustup target add wasm32-unknown-unknown"));
        return;
    }
    assert_ok(&o);
    let j = json_of(&o);
    let files: Vec<&str> = j["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(files.contains(&"index.html") && files.contains(&"hfm_web.wasm"));
    for name in [
        "index.html",
        "app.js",
        "chart.js",
        "panels.js",
        "share.js",
        "view.js",
        "engine.js",
        "worker.js",
        "style.css",
    ] {
        let written = std::fs::read(out.join(name)).unwrap();
        assert_eq!(
            written,
            std::fs::read(format!("{PAGE}/{name}")).unwrap(),
            "{name}"
        );
    }
    let wasm = std::fs::read(out.join("hfm_web.wasm")).unwrap();
    assert_eq!(&wasm[..4], b"\0asm");
    assert!(f(&j["bytes"]) < 2e6, "the page is {} bytes", j["bytes"]);
    // Nothing but the page is left in the folder (no staging folder).
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), files.len());
}

#[test]
fn hfm_web_refuses_an_out_that_is_a_file_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("taken"), b"x").unwrap();
    let o = hfm_in(dir.path(), &["web", "--out", "taken"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--out taken"), "{}", stderr(&o));
    assert_eq!(std::fs::read(dir.path().join("taken")).unwrap(), b"x");
}

/// One GET (HTTP/1.0: the body as it is, not chunked): the status line and
/// headers, and the body.
fn get(addr: &str, path: &str) -> (String, Vec<u8>) {
    let mut s = TcpStream::connect(addr).unwrap();
    write!(s, "GET {path} HTTP/1.0\r\nHost: {addr}\r\n\r\n").unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a header");
    (
        String::from_utf8_lossy(&raw[..split]).into_owned(),
        raw[split + 4..].to_vec(),
    )
}

/// A server stopped when the test ends, passed or failed.
struct Server(std::process::Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn hfm_serve_serves_the_page_on_a_free_port() {
    let mut server = Server(
        Command::new(env!("CARGO_BIN_EXE_hfm"))
            .args(["serve", "--port", "0"])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let child = &mut server.0;
    let mut line = String::new();
    BufReader::new(child.stderr.as_mut().unwrap())
        .read_line(&mut line)
        .unwrap();
    if !MISSING.is_empty() {
        assert!(
            line.contains("rustup target add wasm32-unknown-unknown"),
            "{line}"
        );
        assert_eq!(child.wait().unwrap().code(), Some(1));
        return;
    }
    let addr = line
        .split("http://")
        .nth(1)
        .and_then(|s| s.split('/').next())
        .unwrap_or_else(|| panic!("no address in: {line}"))
        .to_string();
    let (head, body) = get(&addr, "/");
    assert!(head.contains(" 200 "), "{head}");
    assert!(head.contains("text/html"), "{head}");
    assert_eq!(body, std::fs::read(format!("{PAGE}/index.html")).unwrap());
    let (head, body) = get(&addr, "/hfm_web.wasm?v=1");
    assert!(head.contains("application/wasm"), "{head}");
    assert_eq!(&body[..4], b"\0asm");
    let (head, _) = get(&addr, "/../Cargo.toml");
    assert!(head.contains(" 404 "), "{head}");
    // A browser keeps connections open and idle; a new one is answered all
    // the same (tiny_http, used before, could queue it behind them).
    let idle: Vec<TcpStream> = (0..12)
        .map(|_| TcpStream::connect(&addr).unwrap())
        .collect();
    let mut s = TcpStream::connect(&addr).unwrap();
    s.set_read_timeout(Some(std::time::Duration::from_secs(5)))
        .unwrap();
    write!(s, "HEAD /app.js HTTP/1.1\r\nHost: {addr}\r\n\r\n").unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw)
        .expect("an answer while 12 connections are idle");
    let head = String::from_utf8_lossy(&raw);
    assert!(head.starts_with("HTTP/1.1 200 OK\r\n"), "{head}");
    let length = std::fs::metadata(format!("{PAGE}/app.js")).unwrap().len();
    assert!(
        head.contains(&format!("Content-Length: {length}\r\n")),
        "{head}"
    );
    assert!(head.ends_with("\r\n\r\n"), "HEAD has no body: {head}");
    drop(idle);
}

#[test]
fn hfm_serve_names_a_port_in_use() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    let o = hfm(&["serve", "--port", &port]);
    if MISSING.is_empty() {
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("--port {port}")),
            "{}",
            stderr(&o)
        );
    }
}

/// The page's engine, asked as the page asks.
fn page(request: serde_json::Value) -> serde_json::Value {
    let answer = hfm_web::handle(&request.to_string()).unwrap_or_else(|e| panic!("{e}"));
    serde_json::from_str(&answer).unwrap()
}

/// The chain flags of [`four_links`].
const CHAIN4: [&str; 8] = [
    "--links",
    "4",
    "--length",
    "0.05",
    "--mass",
    "0.01",
    "--damping",
    "2e-4",
];

/// The page's scenario for the chain flags `--links 4 --length 0.05
/// --mass 0.01 --damping 2e-4`.
fn four_links() -> serde_json::Value {
    serde_json::json!({"chain": {"links": 4, "length": 0.05, "mass": 0.01, "damping": 2e-4}})
}

#[test]
fn the_page_finds_the_torques_of_hfm_reach() {
    let cases: [(serde_json::Value, Vec<&str>); 2] = [
        (
            serde_json::json!({"op": "reach", "spec": {"target": [0.05, -0.1]}}),
            vec!["reach", "--target", "0.05,-0.1"],
        ),
        (
            serde_json::json!({"op": "reach", "scenario": four_links(), "starts_deg": [0, 90],
                               "spec": {"target": [-0.15, 0.05],
                                        "options": {"torque_range": [-0.2, 0.25]}}}),
            [
                &[
                    "reach",
                    "--target",
                    "-0.15,0.05",
                    "--starts",
                    "0,90",
                    "--torque-range",
                    "-0.2,0.25",
                ][..],
                &CHAIN4[..],
            ]
            .concat(),
        ),
    ];
    for (request, args) in cases {
        let cli = json_of(&hfm(&[&args[..], &["--json"]].concat()));
        let ours = page(request);
        let solutions = ours["result"]["Reached"].as_array().expect("reached");
        let theirs = cli["solutions"].as_array().unwrap();
        assert_eq!(solutions.len(), theirs.len(), "{args:?}");
        for (a, b) in solutions.iter().zip(theirs) {
            assert_eq!(a["torque"], b["torque"], "{args:?}");
            assert_eq!(a["time"], b["time"], "{args:?}");
            assert_eq!(a["start"], b["start"], "{args:?}");
        }
        assert_eq!(ours["chosen"], cli["chosen_index"], "{args:?}");
    }
}

#[test]
fn the_page_maps_the_coverage_of_hfm_workspace() {
    let workspace = ["workspace", "--starts", "0,180", "--grid", "120"];
    let range = ["--torque-range", "-0.2,0.25", "--json"];
    let cli = json_of(&hfm(&[&workspace[..], &CHAIN4, &range].concat()));
    let ours = page(
        serde_json::json!({"op": "coverage", "scenario": four_links(),
        "spec": {"start_sets_deg": [[0, 180]], "grid": 120,
                 "torques": {"range": {"lo": -0.2, "hi": 0.25}}}}),
    );
    assert_eq!(
        ours["figures"]["sets"][0]["coverage"],
        cli["sets"][0]["coverage"]
    );
    assert_eq!(
        ours["figures"]["torques_evaluated"],
        cli["torques_evaluated"]
    );
    // The raster: one character per cell, as many covered as the coverage says.
    let cells = ours["cells"].as_str().unwrap();
    assert_eq!(cells.len(), 120 * 120);
    let covered = cells.bytes().filter(|&c| c == b'1').count();
    assert!(covered > 0 && covered < cells.len());
}

#[test]
fn the_pages_scenario_file_runs_the_chosen_first_cycle_in_hfm_simulate() {
    let ours = page(
        serde_json::json!({"op": "scenario", "scenario": four_links(),
        "starts_deg": [0, 90], "chosen": [0.04, 1]}),
    );
    assert_eq!(ours["links"], 4);
    assert_eq!(ours["starts"].as_array().unwrap().len(), 2);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), ours["toml"].as_str().unwrap()).unwrap();
    let run = json_of(&hfm_in(
        dir.path(),
        &["simulate", "--scenario", "s.toml", "-o", "r.csv", "--json"],
    ));
    let first_cycle = [
        "--theta0",
        "1.5707963267948966",
        "--torque",
        "0.04",
        "--until",
        "first-cycle",
    ];
    let out = ["-o", "c.csv", "--json"];
    let cli = json_of(&hfm_in(
        dir.path(),
        &[&["simulate"][..], &CHAIN4, &first_cycle, &out].concat(),
    ));
    assert_eq!(run["summary"], cli["summary"]);
}

#[test]
fn the_page_is_told_what_is_wrong_in_one_line() {
    for (request, needle) in [
        (
            r#"{"op": "reach", "spec": {"target": [0.05, -0.1], "options": {"grid": 1}}}"#,
            "grid",
        ),
        (
            r#"{"op": "reach", "starts_deg": [], "spec": {"target": [0.1, 0]}}"#,
            "starts_deg",
        ),
        (
            r#"{"op": "coverage", "scenario": {"chain": {"links": 0}}}"#,
            "N = 0",
        ),
        (r#"{"op": "fly"}"#, "fly"),
        ("not json", "bad request"),
    ] {
        let e = hfm_web::handle(request).expect_err(request);
        assert!(e.contains(needle) && !e.contains('\n'), "{request}: {e}");
    }
}

#[test]
fn the_pages_closed_loop_and_bands_are_those_of_hfm_control_and_hfm_montecarlo() {
    let defaults = page(serde_json::json!({"op": "defaults"}));
    let mut spec = defaults["control"].clone();
    spec["feed_forward"] = serde_json::json!({"torque": 0.04});
    spec["seed"] = serde_json::json!(7);
    spec["watch_angle"] = serde_json::json!(1.0);
    let request = serde_json::json!({"op": "control", "scenario": four_links(),
        "starts_deg": [0, 90], "start": 1, "spec": spec});
    let ours = page(request.clone());
    let flags = [
        &CHAIN4[..],
        &[
            "--theta0",
            "1.5707963267948966",
            "--torque",
            "0.04",
            "--seed",
            "7",
        ],
        &[
            "--param-error",
            "0.05",
            "--noise",
            "0.02",
            "--watch-deg",
            "57.29577951308232",
        ],
    ]
    .concat();
    let cli = json_of(&hfm(&[&["control"][..], &flags, &["--json"]].concat()));
    for side in ["closed", "open"] {
        assert_eq!(ours[side]["figures"], cli[side], "{side}");
    }
    let mut request = request;
    request["op"] = serde_json::json!("bands");
    request["monte_carlo"] = serde_json::json!({"runs": 12, "closed": false});
    let ours = page(request);
    let cli = json_of(&hfm(&[
        &["montecarlo"][..],
        &flags,
        &["--runs", "12", "--mode", "open", "--json"],
    ]
    .concat()));
    assert!(f(&cli["spread"]["max"]) > 0.0);
    assert_eq!(ours["figures"], cli["spread"]);
}

#[test]
fn the_pages_torque_plan_is_the_one_of_hfm_plan() {
    let shape = [
        "--first-grid",
        "2",
        "--switch-step",
        "0.08",
        "--max-switch",
        "0.16",
    ];
    let cli = json_of(&hfm(&[
        &["plan", "--target", "0,0.02"][..],
        &shape,
        &["--json"],
    ]
    .concat()));
    assert_eq!(cli["reachable"], true);
    let ours = page(serde_json::json!({"op": "plan", "target": [0.0, 0.02],
        "options": {"first_grid": 2, "switch_step": 0.08, "max_switch": 0.16}}));
    for key in [
        "segments",
        "passage_time",
        "miss_distance",
        "plans",
        "horizon",
    ] {
        assert_eq!(ours["run"][key], cli[key], "{key}");
    }
    // The chain is drawn to a quarter past the passage.
    let t = ours["frames"]["t"].as_array().unwrap();
    assert!(f(t.last().unwrap()) >= 1.25 * f(&cli["passage_time"]) - 1e-9);
    // The plan file it exports reads back (hfm-io) as the CLI's segments.
    let text = ours["toml"].as_str().unwrap();
    let plan = hfm_io::plan::parse_plan(text, "page.toml").unwrap();
    let segments: serde_json::Value = serde_json::to_value(&plan.segments).unwrap();
    assert_eq!(segments, cli["segments"]);
}
