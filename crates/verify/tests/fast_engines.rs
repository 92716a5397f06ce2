//! `slamhdl fast`'s three engines (golden model, DSL simulator, Verilator)
//! produce identical corner and tile files for every test image and for
//! random images of odd sizes whose tiles do not divide them. (Random idle
//! cycles and back-pressure on the same designs are in `fast_cosim.rs`.)

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_engines::fast::{corners_csv, run, tiles_csv, FastRequest};
use slamhdl_engines::Engine;
use slamhdl_golden::pgm::GrayImage;
use slamhdl_verify::{config, images, scratch};

fn files(img: &GrayImage, engine: Engine, name: &str) -> (String, String, Option<u64>) {
    let req = FastRequest {
        config: config("fast_vga.toml"),
        tiles: true,
        engine,
        cache_root: slamhdl_cosim::test_cache_root(),
        work_dir: scratch(&format!("engines_{name}_{}", engine.name())),
    };
    let r = run(&req, img).unwrap_or_else(|e| panic!("{name} on {}: {e}", engine.name()));
    (corners_csv(&r.corners), tiles_csv(r.tiles.as_ref().expect("tiles")), r.stats.map(|s| s.cycles))
}

fn check(name: &str, img: &GrayImage) {
    let (gc, gt, _) = files(img, Engine::Golden, name);
    assert!(gc.lines().count() > 1, "{name}: some corners");
    for e in [Engine::Sim, Engine::Verilator] {
        let (c, t, cycles) = files(img, e, name);
        assert!(c == gc, "{name}: {} corners differ from the golden model", e.name());
        assert!(t == gt, "{name}: {} tiles differ from the golden model", e.name());
        let (w, h) = (img.width as u64, img.height as u64);
        let cycles = cycles.expect("a hardware run has cycle figures");
        assert!(cycles <= w * h + 3 * w + 3 + 8, "{name}: {cycles} cycles");
    }
}

#[test]
fn three_engines_agree_on_real_images() {
    for (name, img) in images() {
        check(&name, &img);
    }
}

#[test]
fn three_engines_agree_on_random_images_of_odd_sizes() {
    let mut rng = ChaCha8Rng::seed_from_u64(61);
    for &(w, h) in &[(97usize, 61usize), (83, 47), (41, 9)] {
        let pixels = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let base: i32 = if (x / 6 + y / 5) % 2 == 0 { 180 } else { 60 };
                (base + rng.gen_range(-40..=40)).clamp(0, 255) as u8
            })
            .collect();
        check(&format!("random_{w}x{h}"), &GrayImage { width: w, height: h, pixels });
    }
}
