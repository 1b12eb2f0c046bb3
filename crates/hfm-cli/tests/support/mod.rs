//! What the CLI's test binaries share: running `hfm` and reading its output.
#![allow(dead_code)]

pub mod rig;

use std::path::Path;
use std::process::{Command, Output};

/// Run `hfm` with `args` in `dir`.
pub fn hfm_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hfm"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the hfm binary runs")
}

pub fn hfm(args: &[&str]) -> Output {
    hfm_in(Path::new(env!("CARGO_MANIFEST_DIR")), args)
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn assert_ok(o: &Output) {
    assert!(
        o.status.success(),
        "exit {:?}, stderr: {}",
        o.status.code(),
        stderr(o)
    );
}

pub fn json_of(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not one JSON document ({e}): {}",
            String::from_utf8_lossy(&o.stdout)
        )
    })
}

pub fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}
