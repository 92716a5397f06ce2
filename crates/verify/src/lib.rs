//! # slamhdl-verify: shared helpers of the verification suite
//!
//! The tests in `tests/` check every generated block against its golden
//! model (`slamhdl-golden`, which knows nothing of the DSL), on both engines:
//! the DSL's own simulator and Verilator running the emitted Verilog. This
//! library only turns golden-model results into bench vectors and finds the
//! project's files.

pub mod axi;
pub mod axi_lite;
pub mod control_bench;
pub mod dram_bench;
pub mod dsl;
pub mod eventor;
pub mod eventor_pe_zi;
pub mod eventor_top;
pub mod frontend;
pub mod kzkt;
pub mod pingpong;
pub mod streams;
pub mod vote_unit;
pub mod wide;

use slamhdl_config::{ConfigFile, HardwareConfig};
use slamhdl_golden::pgm::{read_pgm, GrayImage};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("workspace root exists")
}

/// Directories of real test images: the shipped `data/images/`, then, when
/// they exist, `../shared/data/images/` beside the checkout and every
/// directory listed in `SLAMHDL_TEST_IMAGES` (separated by `:`), so that
/// other images can be checked without changing the code.
pub fn image_dirs() -> Vec<PathBuf> {
    let mut dirs = vec![root().join("data/images")];
    let shared = root().join("../shared/data/images");
    if shared.is_dir() {
        dirs.push(shared);
    }
    if let Ok(extra) = std::env::var("SLAMHDL_TEST_IMAGES") {
        dirs.extend(extra.split(':').filter(|s| !s.is_empty()).map(PathBuf::from));
    }
    dirs
}

/// The real test images (binary PGM) of [`image_dirs`], sorted by name; an
/// image found twice under the same name with the same bytes is used once.
pub fn images() -> Vec<(String, GrayImage)> {
    let mut seen: std::collections::BTreeMap<String, (PathBuf, Vec<u8>)> = Default::default();
    for dir in image_dirs() {
        let Ok(rd) = std::fs::read_dir(&dir) else { continue };
        for e in rd {
            let p = e.expect("readable entry").path();
            if p.extension().is_none_or(|e| e != "pgm") {
                continue;
            }
            let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            let mut name = p.file_name().unwrap().to_string_lossy().to_string();
            if let Some((_, b)) = seen.get(&name) {
                if *b == bytes {
                    continue;
                }
                name = p.display().to_string();
            }
            seen.insert(name, (p, bytes));
        }
    }
    assert!(!seen.is_empty(), "no test images");
    seen.into_iter()
        .map(|(name, (p, _))| (name, read_pgm(&p).unwrap_or_else(|e| panic!("{e}"))))
        .collect()
}

/// A shipped hardware config by file name (e.g. `fast_vga.toml`).
pub fn config(file: &str) -> HardwareConfig {
    let p = root().join("configs").join(file);
    match slamhdl_config::parse_file(&p).unwrap_or_else(|e| panic!("{e}")) {
        ConfigFile::Hardware(c) => c,
        ConfigFile::NonHardware { .. } => panic!("{file} is not a hardware config"),
    }
}

/// The FAST config for an image size, with the rest of `fast_vga.toml` and
/// both output streams (per-pixel corners and tiles) so that every test
/// checks both.
pub fn fast_config(width: u32, height: u32) -> HardwareConfig {
    let mut c = config("fast_vga.toml").with_image_size(width, height).unwrap_or_else(|e| panic!("{e}"));
    c.name = format!("fast_{width}x{height}");
    let f = c.core.as_fast_mut().expect("fast_vga.toml is a FAST config");
    f.fast.pixel_output = true;
    f.tessellation.enabled = true;
    c
}

/// The same with another tile size.
pub fn fast_config_tiles(width: u32, height: u32, tw: u32, th: u32) -> HardwareConfig {
    let mut c = fast_config(width, height).with_tiles(tw as i64, th as i64).unwrap_or_else(|e| panic!("{e}"));
    c.name = format!("fast_{width}x{height}_t{tw}x{th}");
    c
}

pub use slamhdl_engines::fast::vectors as fast_vectors;

/// A scratch directory under the target directory, unique per test name.
pub fn scratch(name: &str) -> PathBuf {
    let d = root().join("target/verify").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// The checks of `tests/rtl_lint.rs` on Verilog files in `dir` (in
/// dependency order, `top` last): each module clean under `verilator
/// --lint-only -Wall +1364-2005ext+v` without waivers, the whole compiling
/// with `iverilog -g2005 -Wall` without a message, no latch after Yosys
/// `proc`.
pub fn lint_rtl(what: &str, dir: &Path, files: &[String], top: &str) {
    for (i, f) in files.iter().enumerate() {
        let module = f.trim_end_matches(".v");
        let out = Command::new("verilator")
            .current_dir(dir)
            .args(["--lint-only", "-Wall", "+1364-2005ext+v", "--top-module", module])
            .args(&files[..=i])
            .output()
            .expect("verilator is installed (scripts/setup)");
        assert!(
            out.status.success() && out.stderr.is_empty(),
            "{what}: verilator -Wall on {module}:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let out = Command::new("iverilog")
        .current_dir(dir)
        .args(["-g2005", "-Wall", "-o", "/dev/null", "-s", top])
        .args(files)
        .output()
        .expect("iverilog is installed (scripts/setup)");
    assert!(out.status.success(), "{what}: iverilog:\n{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("warning"), "{what}: iverilog warnings:\n{stderr}");
    let script = format!(
        "read_verilog {}; hierarchy -top {top}; proc; select -assert-none t:$dlatch t:$adlatch t:$dlatchsr t:$sr",
        files.join(" ")
    );
    let out = Command::new("yosys").current_dir(dir).args(["-q", "-p", &script]).output().expect("yosys is installed");
    assert!(
        out.status.success(),
        "{what}: latch check:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
