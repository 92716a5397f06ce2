//! Shared by the integration tests: a deterministic generator, the small
//! simulated plane scene and its dataset directory.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use slamhdl_emvs::config::EmvsConfig;
use slamhdl_events::scene::{simulate, write_dataset, Scene, SimOutput};

/// A small deterministic pseudo-random sequence (xorshift).
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A small single-plane scene: a fronto-parallel plane at 1.5 m textured
/// with high-contrast blobs (value noise stretched 10x and clamped: sharp
/// edges of every orientation, flat insides, as EMVS likes), a 120 x 90 camera
/// translating diagonally (0.6 m in x, 0.3 m in y) in 0.5 s, so that only
/// edges along that diagonal lack parallax; 3 x 3 rays per pixel (without
/// supersampling, aliased edges cost a few percent of AbsRel).
pub const PLANE_SCENE: &str = r#"
[scene]
name = "test_plane"
seed = 11

[camera]
width = 120
height = 90
fx = 100.0
fy = 100.0

[trajectory]
kind = "linear"
duration = 0.5
rate_hz = 500
groundtruth_rate_hz = 200
start = [-0.3, -0.15, 0.0]
end = [0.3, 0.15, 0.0]

[render]
supersample = 3

[events]
contrast_threshold = 0.2

[[plane]]
point = [0.0, 0.0, 1.5]
normal = [0.0, 0.0, -1.0]
extent = [4.0, 3.0]
texture = "noise"
feature_size = 0.3
octaves = 1
contrast = 10.0
"#;

pub fn plane_sim() -> &'static SimOutput {
    static SIM: OnceLock<SimOutput> = OnceLock::new();
    SIM.get_or_init(|| {
        let scene = Scene::from_str(&Path::new(env!("CARGO_MANIFEST_DIR")).join("test_plane.toml"), PLANE_SCENE).unwrap();
        simulate(&scene)
    })
}

pub fn small_cfg() -> EmvsConfig {
    EmvsConfig { dim_x: 120, dim_y: 90, sensor_width: 120, sensor_height: 90, ..EmvsConfig::default() }
}

pub fn dataset() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        // Rewritten (atomically) by every run, so nothing accumulates.
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("slamhdl-emvs-plane-dataset");
        write_dataset(plane_sim(), &dir).unwrap();
        dir
    })
}

pub fn small_config_file(dir: &Path) -> PathBuf {
    let p = dir.join("emvs_small.toml");
    std::fs::write(&p, "[emvs]\ndim_x = 120\ndim_y = 90\nsensor_width = 120\nsensor_height = 90\n").unwrap();
    p
}

/// The plane scene seen through a lens with the Event Camera Dataset's
/// DAVIS240C-like radial-tangential distortion: its rectified coordinates
/// are not integers, so their `sQ9.7` rounding is exercised.
pub fn distorted_plane_sim() -> &'static SimOutput {
    static SIM: OnceLock<SimOutput> = OnceLock::new();
    SIM.get_or_init(|| {
        let text = PLANE_SCENE.replacen("[camera]\n", "[camera]\nk1 = -0.368\nk2 = 0.150\np1 = -0.0003\np2 = -0.0002\n", 1);
        assert!(text.contains("k1 = -0.368"));
        let scene = Scene::from_str(&Path::new(env!("CARGO_MANIFEST_DIR")).join("test_plane_distorted.toml"), &text).unwrap();
        simulate(&scene)
    })
}

/// The dataset directory of [`distorted_plane_sim`].
pub fn distorted_dataset() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("slamhdl-emvs-plane-distorted-dataset");
        write_dataset(distorted_plane_sim(), &dir).unwrap();
        dir
    })
}
