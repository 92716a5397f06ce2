//! Locating the shared library (cdylib) that serves the C ABI and the VPI
//! tasks, building it when needed.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use crate::DramError;

/// The module name for `vvp -M<dir> -m<name>`; `vpi_module_dir` holds
/// `<name>.vpi`.
pub const VPI_MODULE: &str = "slamhdl_dram";

/// The directory of `slamhdl_dram.h`.
pub fn include_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("include")
}

/// The path of the built cdylib (`libslamhdl_dram.so`). The first call
/// runs `cargo build -p slamhdl-dram --release --lib
/// --message-format=json --target-dir <target>/dram-lib` (`$CARGO` when
/// set, else `cargo`; `<target>` is `$CARGO_TARGET_DIR` or the workspace's
/// `target/`) and takes the path from cargo's artifact message; the result
/// is cached for the process. The target directory of its own keeps this
/// build from replacing the artifacts of the build that is running (a test
/// binary, whose doctests link the workspace's `slamhdl_dram` rlib). Link
/// with `-L<dir> -lslamhdl_dram -Wl,-rpath,<dir>`.
pub fn library() -> Result<PathBuf, DramError> {
    static LIB: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    LIB.get_or_init(build).clone().map_err(DramError::Build)
}

fn build() -> Result<PathBuf, String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let out = Command::new(&cargo)
        .args([
            "build",
            "-p",
            "slamhdl-dram",
            "--release",
            "--lib",
            "--message-format=json",
        ])
        .arg("--manifest-path")
        .arg(&manifest)
        .arg("--target-dir")
        .arg(target_dir().join("dram-lib"))
        .output()
        .map_err(|e| format!("running {}: {e}", cargo.to_string_lossy()))?;
    if !out.status.success() {
        return Err(format!(
            "cargo build failed ({}):\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        if v["reason"] != "compiler-artifact" || v["target"]["name"] != "slamhdl_dram" {
            continue;
        }
        let files = v["filenames"].as_array().cloned().unwrap_or_default();
        if let Some(f) = files.iter().filter_map(|f| f.as_str()).find(|f| {
            let n = Path::new(f)
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("");
            n.starts_with("libslamhdl_dram") && (n.ends_with(".so") || n.ends_with(".dylib"))
        }) {
            return Ok(PathBuf::from(f));
        }
    }
    Err("cargo's messages name no cdylib artifact of slamhdl_dram".into())
}

/// `$CARGO_TARGET_DIR`, or the workspace's `target/`.
fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"),
    }
}

/// A directory holding `slamhdl_dram.vpi` (a copy of the library, replaced
/// atomically), for `vvp -M<dir> -mslamhdl_dram`. Cached like `library`.
pub fn vpi_module_dir() -> Result<PathBuf, DramError> {
    static DIR: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    DIR.get_or_init(|| {
        let lib = library().map_err(|e| e.to_string())?;
        let dir = lib.parent().unwrap().join("slamhdl-dram-vpi");
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let tmp = dir.join(format!(".{VPI_MODULE}.vpi.{}", std::process::id()));
        std::fs::copy(&lib, &tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
        let dst = dir.join(format!("{VPI_MODULE}.vpi"));
        std::fs::rename(&tmp, &dst).map_err(|e| format!("{}: {e}", dst.display()))?;
        Ok(dir)
    })
    .clone()
    .map_err(DramError::Build)
}
