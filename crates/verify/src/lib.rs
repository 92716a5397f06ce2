//! # slamhdl-verify: shared helpers of the verification suite
//!
//! The tests in `tests/` check every generated block against its golden
//! model (`slamhdl-golden`, which knows nothing of the DSL), on both engines:
//! the DSL's own simulator and Verilator running the emitted Verilog. This
//! library only turns golden-model results into bench vectors and finds the
//! project's files.

use slamhdl_config::{ConfigFile, HardwareConfig};
use slamhdl_cosim::{Beat, StreamVectors};
use slamhdl_golden::fast_stream::{self, InBeat};
use slamhdl_golden::pgm::{read_pgm, GrayImage};
use std::path::{Path, PathBuf};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("workspace root exists")
}

/// The real test images shipped in `data/images/`, sorted by name.
pub fn images() -> Vec<(String, GrayImage)> {
    let dir = root().join("data/images");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("data/images exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "pgm"))
        .collect();
    v.sort();
    v.into_iter()
        .map(|p| {
            let img = read_pgm(&p).unwrap_or_else(|e| panic!("{e}"));
            (p.file_name().unwrap().to_string_lossy().to_string(), img)
        })
        .collect()
}

/// A shipped hardware config by file name (e.g. `fast_vga.toml`).
pub fn config(file: &str) -> HardwareConfig {
    let p = root().join("configs").join(file);
    match slamhdl_config::parse_file(&p).unwrap_or_else(|e| panic!("{e}")) {
        ConfigFile::Hardware(c) => c,
        ConfigFile::Scene { .. } => panic!("{file} is not a hardware config"),
    }
}

/// The FAST config for an image size, with the rest of `fast_vga.toml`.
pub fn fast_config(width: u32, height: u32) -> HardwareConfig {
    let mut c = config("fast_vga.toml").with_image_size(width, height).unwrap_or_else(|e| panic!("{e}"));
    c.name = format!("fast_{width}x{height}");
    c
}

/// Bench vectors of the FAST detector for a beat sequence, expected outputs
/// from the golden stream model.
pub fn fast_vectors(cfg: &HardwareConfig, beats: &[InBeat]) -> StreamVectors {
    let r = fast_stream::run(
        cfg.image.width as usize,
        cfg.image.height as usize,
        cfg.fast.arc_length,
        cfg.fast.threshold,
        beats,
    );
    let inputs = beats
        .iter()
        .map(|b| {
            Beat::new(b.pixel as u128)
                .with_tuser(b.tuser)
                .with_tlast(b.tlast)
                .with_sideband(vec![b.threshold_port as u128])
        })
        .collect();
    let expected = r
        .out
        .iter()
        .map(|o| Beat::new(o.tdata() as u128).with_tuser(o.tuser).with_tlast(o.tlast))
        .collect();
    StreamVectors { inputs: vec![inputs], expected: vec![expected], status: vec![r.framing_errors as u128] }
}

/// A scratch directory under the target directory, unique per test name.
pub fn scratch(name: &str) -> PathBuf {
    let d = root().join("target/verify").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}
