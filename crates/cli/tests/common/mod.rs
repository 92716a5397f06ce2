//! What the tests that run the hardware engines through the binary share.

use std::path::{Path, PathBuf};
use std::process::Command;

/// `slamhdl --quiet` with the tests' Verilator cache (shared with the other
/// tests, so each model is built once).
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_slamhdl"));
    c.env("SLAMHDL_VERILATOR_CACHE", slamhdl_cosim::test_cache_root());
    c.arg("--quiet");
    c
}

/// A fresh, empty scratch directory `name` under the target's test tmpdir.
pub fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
