//! `slamhdl brief` and `slamhdl match` on their engines (issue 12): the
//! golden models and the generated RTL give the same descriptors, tile
//! corners and matches on every image of `data/images/` (Verilator, with
//! random idle cycles and back-pressure; the DSL simulator on the smallest
//! image and on random images of odd sizes), and tracking an image into a
//! shifted copy of itself finds the shifted position for at least 90% of the
//! trackable references, for several shifts (the table is printed).

use slamhdl_config::{ConfigFile, HardwareConfig};
use slamhdl_engines::frontend::{self, FrontendRequest};
use slamhdl_engines::Engine;
use slamhdl_golden::pgm::{read_pgm, GrayImage};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn config() -> HardwareConfig {
    match slamhdl_config::parse_file_for_run(&root().join("configs/slam_frontend_vga.toml")).unwrap() {
        ConfigFile::Hardware(c) => c,
        _ => panic!("a hardware config"),
    }
}

fn images() -> Vec<(String, GrayImage)> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("data/images"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "pgm"))
        .collect();
    v.sort();
    assert!(v.len() >= 5, "{v:?}");
    v.iter().map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), read_pgm(p).unwrap())).collect()
}

fn request(engine: Engine, descriptors: bool, work: &str, schedule: (u64, f64, f64)) -> FrontendRequest {
    FrontendRequest { schedule, ..FrontendRequest::new(config(), engine, descriptors, slamhdl_cosim::test_cache_root(), scratch(work)) }
}

/// `img` moved by `(dx, dy)`: pixel `(x, y)` is the source's `(x - dx, y - dy)`,
/// the uncovered border 128.
fn shifted(img: &GrayImage, dx: i32, dy: i32) -> GrayImage {
    GrayImage::from_fn(img.width, img.height, |x, y| {
        let (sx, sy) = (x as i64 - dx as i64, y as i64 - dy as i64);
        if sx >= 0 && sy >= 0 && (sx as usize) < img.width && (sy as usize) < img.height {
            img.get(sx as usize, sy as usize)
        } else {
            128
        }
    })
}

/// A random image of `w x h` with structure (blocks, noise).
fn random_image(w: usize, h: usize, seed: u64) -> GrayImage {
    let mut s = seed | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let blocks: Vec<u8> = (0..64).map(|_| next() as u8).collect();
    GrayImage::from_fn(w, h, |x, y| blocks[(x / 5 + 7 * (y / 4)) % 64].wrapping_add((next() % 24) as u8))
}

/// The engine's descriptors of every pixel, tile corners, and the matches of
/// `refs` equal the golden model's.
fn same_as_golden(engine: Engine, name: &str, img: &GrayImage, schedule: (u64, f64, f64)) {
    let g = frontend::run(&request(Engine::Golden, true, &format!("g_{name}"), schedule), img, &[]).unwrap();
    // references: the strongest tile corners, searched in the same image
    let cands: Vec<_> = g
        .tiles
        .iter()
        .filter(|t| t.found)
        .map(|t| slamhdl_golden::correlator::Candidate { x: t.x, y: t.y, score: t.score, descriptor: t.descriptor })
        .collect();
    let refs: Vec<_> = slamhdl_golden::correlator::select_references(&cands, img.width as u32, 20, 31).into_iter().map(|(_, r)| r).collect();
    let want = frontend::run(&request(Engine::Golden, true, &format!("g_{name}"), schedule), img, &refs).unwrap();
    let got = frontend::run(&request(engine, true, &format!("{}_{name}", engine.name()), schedule), img, &refs)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(got.tiles, want.tiles, "{name}: tile corners on {}", engine.name());
    assert_eq!(got.matches, want.matches, "{name}: matches on {}", engine.name());
    let (gd, wd) = (got.descriptors.unwrap(), want.descriptors.unwrap());
    assert_eq!(gd.len(), wd.len());
    if let Some(i) = (0..gd.len()).find(|&i| gd[i] != wd[i]) {
        panic!("{name}: pixel ({}, {}): {} gives {:?}, golden {:?}", i % img.width, i / img.width, engine.name(), gd[i], wd[i]);
    }
    let stats = got.stats.expect("a hardware run");
    eprintln!("{name} on {}: {} cycles from the first pixel", engine.name(), stats.cycles);
}

#[test]
fn every_image_on_verilator_with_stalls_equals_golden() {
    for (k, (name, img)) in images().iter().enumerate() {
        same_as_golden(Engine::Verilator, name, img, (k as u64 + 1, 0.1, 0.2));
    }
}

#[test]
fn the_dsl_simulator_on_the_smallest_image_and_odd_sizes() {
    let imgs = images();
    let (name, small) = imgs.iter().min_by_key(|(_, i)| i.width * i.height).unwrap();
    same_as_golden(Engine::Sim, name, small, (3, 0.2, 0.2));
    for (w, h, seed) in [(9usize, 9usize, 1u64), (37, 23, 2), (61, 47, 3)] {
        let img = random_image(w, h, seed);
        let name = format!("random_{w}x{h}");
        same_as_golden(Engine::Sim, &name, &img, (seed, 0.3, 0.3));
        same_as_golden(Engine::Verilator, &name, &img, (seed, 0.3, 0.3));
    }
}

/// Tracking into a shifted copy (must-show 2): the share of trackable
/// references found at their shifted position.
#[test]
fn tracking_a_shifted_image() {
    let req = request(Engine::Golden, false, "track", (1, 0.0, 0.0));
    let mut table = String::from("| image | shift | references | trackable | correct | share |\n| --- | --- | --- | --- | --- | --- |\n");
    for (name, img) in images() {
        for (dx, dy) in [(3, -2), (-8, 5), (0, 8), (7, 7), (-5, -6)] {
            let b = shifted(&img, dx, dy);
            let (refs, matches) = frontend::track(&req, &img, &b, 31).unwrap();
            let (w, h) = (img.width as i64, img.height as i64);
            // copied area of frame 2: x in max(dx, 0) ..= w - 1 + min(dx, 0)
            let inside = |x: i64, y: i64| {
                x - 4 >= (dx as i64).max(0) && x + 4 <= w - 1 + (dx as i64).min(0) && y - 4 >= (dy as i64).max(0) && y + 4 <= h - 1 + (dy as i64).min(0)
            };
            let (mut trackable, mut correct) = (0, 0);
            for (&(rx, ry), m) in refs.iter().zip(&matches) {
                let (tx, ty) = (rx as i64 + dx as i64, ry as i64 + dy as i64);
                if !inside(tx, ty) {
                    continue;
                }
                trackable += 1;
                if m.is_some_and(|m| (m.x as i64, m.y as i64) == (tx, ty)) {
                    correct += 1;
                }
            }
            let share = correct as f64 / trackable.max(1) as f64;
            table += &format!("| {name} | ({dx}, {dy}) | {} | {trackable} | {correct} | {:.0}% |\n", refs.len(), 100.0 * share);
            assert!(trackable >= 10, "{name} ({dx}, {dy}): only {trackable} trackable references");
            assert!(share >= 0.9, "{name} ({dx}, {dy}): {correct} of {trackable} found\n{table}");
        }
    }
    eprintln!("{table}");
}

/// Must-show 4: a stall-free VGA frame with 20 cores takes `W*H + L` cycles
/// from its first pixel to its last output beat, `L` as reported.
#[test]
fn a_vga_frame_takes_wh_plus_l_cycles() {
    let img = images().into_iter().find(|(n, _)| n == "coffee_vga").expect("coffee_vga").1;
    assert_eq!((img.width, img.height), (640, 480));
    let r = frontend::run(&request(Engine::Verilator, false, "rate", (1, 0.0, 0.0)), &img, &[]).unwrap();
    let s = r.stats.unwrap();
    let wh = (img.width * img.height) as u64;
    eprintln!("VGA, 20 cores: {} cycles = W*H + {}, reported L = {}", s.cycles, s.cycles - wh, s.latency);
    assert_eq!(s.cycles, wh + u64::from(s.latency), "the reported latency is the measured one");
}
