//! Builds the page's engine, crates/hfm-web, for `wasm32-unknown-unknown`,
//! for `hfm serve` and `hfm web` to embed (`OUT_DIR/hfm_web.wasm`).
//!
//! A nested cargo with its own target folder (`<target>/web`: the outer
//! build holds the lock of its own), in release with fat LTO. Without the
//! wasm32 target (`rustup target add wasm32-unknown-unknown`) the binary is
//! built without the engine and `hfm serve` says how to get it; with
//! `HFM_WEB_REQUIRED=1` (CI) that is an error instead.

use std::env;
use std::path::{Path, PathBuf};
use std::process::Command;

const TARGET: &str = "wasm32-unknown-unknown";

fn main() {
    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let root = manifest
        .ancestors()
        .nth(2)
        .expect("crates/hfm-cli")
        .to_path_buf();
    let out_dir = PathBuf::from(env::var_os("OUT_DIR").expect("set by cargo"));
    for p in [
        "crates/hfm-web/src",
        "crates/hfm-web/Cargo.toml",
        "crates/hfm-core/src",
        "crates/hfm-core/Cargo.toml",
        "crates/hfm-io/src",
        "crates/hfm-io/Cargo.toml",
        "Cargo.lock",
    ] {
        println!("cargo:rerun-if-changed={}", root.join(p).display());
    }
    println!("cargo:rerun-if-env-changed=HFM_WEB_REQUIRED");
    let required = env::var("HFM_WEB_REQUIRED").is_ok_and(|v| v == "1");
    let wasm = out_dir.join("hfm_web.wasm");
    // `<target>/<profile>/build/hfm-cli-<hash>/out` -> `<target>/web`.
    let target_dir = out_dir.ancestors().nth(4).unwrap_or(&root).join("web");
    let missing = match build(&root, &target_dir) {
        Ok(built) => {
            std::fs::copy(&built, &wasm).expect("copy hfm_web.wasm into OUT_DIR");
            String::new()
        }
        Err(why) if required => panic!("HFM_WEB_REQUIRED=1: {why}"),
        Err(why) => {
            println!("cargo:warning=hfm serve / hfm web will not work: {why}");
            std::fs::write(&wasm, b"").expect("write OUT_DIR/hfm_web.wasm");
            why
        }
    };
    println!("cargo:rustc-env=HFM_WEB_MISSING={missing}");
}

fn build(root: &Path, target_dir: &Path) -> Result<PathBuf, String> {
    let cargo = env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let rustc = env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let sysroot = Command::new(&rustc)
        .args(["--print", "sysroot"])
        .output()
        .map_err(|e| format!("cannot run rustc ({e})"))?;
    let sysroot = PathBuf::from(String::from_utf8_lossy(&sysroot.stdout).trim());
    if !sysroot.join("lib/rustlib").join(TARGET).exists() {
        return Err(format!(
            "the {TARGET} target is not installed (rustup target add {TARGET}, then rebuild)"
        ));
    }
    let status = Command::new(cargo)
        .current_dir(root)
        .args([
            "build",
            "--release",
            "--locked",
            "-p",
            "hfm-web",
            "--target",
            TARGET,
        ])
        .arg("--target-dir")
        .arg(target_dir)
        .args(["--config", "profile.release.lto=true"])
        .args(["--config", "profile.release.codegen-units=1"])
        .args(["--config", "profile.release.strip=true"])
        // The outer build's settings are for the host, not for wasm.
        .env_remove("RUSTC_WORKSPACE_WRAPPER")
        .env_remove("RUSTC_WRAPPER")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET")
        .env_remove("CARGO_TARGET_DIR")
        // Cargo reads directives from a build script's stdout.
        .stdout(std::io::stderr())
        .status()
        .map_err(|e| format!("cannot run cargo ({e})"))?;
    if !status.success() {
        return Err(format!(
            "building crates/hfm-web for {TARGET} failed ({status})"
        ));
    }
    Ok(target_dir.join(TARGET).join("release/hfm_web.wasm"))
}
