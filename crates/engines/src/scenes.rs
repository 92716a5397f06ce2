//! The simulated datasets of the event-simulator scenes
//! (`configs/scenes/*.toml`, `slamhdl_events::scene`), cached: what the
//! tests of the Eventor engines run on. A scene's dataset (`events.txt`,
//! `groundtruth.txt`, `calib.txt`, `depth_gt.png`, as `slamhdl
//! simulate-events` writes it) is kept in `<cache>/<name>-<hash>/`, the
//! hash of the scene file's text, so an edited scene is simulated again.

use slamhdl_events::scene::{simulate, write_dataset, Scene};
use std::path::{Path, PathBuf};

/// The shipped scenes: `configs/scenes/*.toml` under `root`, sorted.
pub fn shipped(root: &Path) -> Result<Vec<PathBuf>, String> {
    let dir = root.join("configs/scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    Ok(v)
}

/// 64-bit FNV-1a.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The dataset directory of `scene`, simulated into `cache` unless it is
/// there already (written to a temporary directory and renamed, so a
/// concurrent or interrupted run leaves no partial dataset).
pub fn dataset(scene: &Path, cache: &Path) -> Result<PathBuf, String> {
    let text = std::fs::read_to_string(scene).map_err(|e| format!("{}: {e}", scene.display()))?;
    let name = scene.file_stem().map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    let dir = cache.join(format!("{name}-{:016x}", fnv(text.as_bytes())));
    if dir.join("events.txt").is_file() {
        return Ok(dir);
    }
    let s = Scene::from_str(scene, &text).map_err(|e| e.to_string())?;
    let out = simulate(&s);
    std::fs::create_dir_all(cache).map_err(|e| format!("{}: {e}", cache.display()))?;
    let tmp = cache.join(format!(".{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    write_dataset(&out, &tmp)?;
    if std::fs::rename(&tmp, &dir).is_err() {
        // another process got there first
        let _ = std::fs::remove_dir_all(&tmp);
        if !dir.join("events.txt").is_file() {
            return Err(format!("{}: could not store the dataset", dir.display()));
        }
    }
    Ok(dir)
}
