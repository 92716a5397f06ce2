//! The FAST detector: golden model, DSL simulator and Verilator agree on
//! every output beat, for real images, random images of odd sizes, several
//! frames with run-time thresholds, and every kind of framing error, with
//! random idle cycles and back-pressure; stall-free frames take exactly
//! `W*H - 1 + L` cycles from the first input to the last output beat.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_config::HardwareConfig;
use slamhdl_cosim::dslsim::{self, RunOptions};
use slamhdl_cosim::{build, test_cache_root, run_stream, Harness, StreamOutcome, StreamVectors};
use slamhdl_golden::fast_stream::{frame_beats, InBeat};
use slamhdl_golden::pgm::GrayImage;
use slamhdl_verify::{fast_config, fast_vectors, images, scratch};
use std::path::PathBuf;

struct Dut {
    g: slamhdl_gen::Generated,
    exe: PathBuf,
}

fn dut(cfg: &HardwareConfig) -> Dut {
    let g = slamhdl_gen::generate(cfg).unwrap_or_else(|e| panic!("{e}"));
    let dir = scratch(&format!("rtl_{}", cfg.name));
    let mut files = vec![];
    for (rel, bytes) in &g.rtl {
        if rel.ends_with(".v") {
            let p = dir.join(rel);
            std::fs::write(&p, bytes).unwrap();
            files.push(p);
        }
    }
    // the order of filelist.f: submodules first
    files.sort_by_key(|p| g.rtl_set.files.iter().position(|f| p.ends_with(f)));
    let exe = build(&Harness::Stream(g.tb.clone()), &files, &test_cache_root()).unwrap_or_else(|e| panic!("{e}"));
    Dut { g, exe }
}

/// Run both engines; return (DSL outcome, Verilator outcome).
fn both(d: &Dut, v: &StreamVectors, name: &str, seed: u64, idle: f64, stall: f64) -> (StreamOutcome, StreamOutcome) {
    let o = RunOptions { seed, idle, stall, max_cycles: 50_000_000, ..Default::default() };
    let dsl = dslsim::run_stream(&d.g.elaborated.design, &d.g.tb, v, &o).unwrap_or_else(|e| panic!("{e}"));
    let dir = scratch(&format!("vec_{name}_{seed}"));
    v.write_dir(&d.g.tb, &dir).unwrap();
    let fst = dir.join("fail.fst");
    let ver = run_stream(&d.exe, &dir, seed, idle, stall, Some(&fst), 50_000_000).unwrap_or_else(|e| panic!("{e}"));
    (dsl, ver)
}

fn assert_pass(what: &str, o: &StreamOutcome) {
    assert!(o.is_pass(), "{what}: {o}");
}

fn frame_cycles(o: &StreamOutcome) -> u64 {
    match o {
        StreamOutcome::Pass { first_in: Some(a), last_out: Some(b), .. } => b - a,
        other => panic!("no cycle figures: {other}"),
    }
}

fn latency(d: &Dut) -> u64 {
    match &d.g.elaborated.core {
        slamhdl_gen::CoreInfo::Fast(_, info) => info.latency as u64,
        _ => unreachable!("a FAST config"),
    }
}

#[test]
fn real_images_with_random_idle_and_back_pressure() {
    for (name, img) in images() {
        let cfg = fast_config(img.width as u32, img.height as u32);
        let d = dut(&cfg);
        let v = fast_vectors(&cfg, &d.g.tb, &frame_beats(&img, 0));
        assert!(v.expected[0].iter().any(|b| b.tdata.bit(12)), "{name}: the image has corners");
        // stall-free: exact throughput and latency
        let (dsl, ver) = both(&d, &v, &name, 1, 0.0, 0.0);
        assert_pass(&format!("{name} DSL sim, stall-free"), &dsl);
        assert_pass(&format!("{name} Verilator, stall-free"), &ver);
        let (w, h) = (img.width as u64, img.height as u64);
        let expect = w * h - 1 + latency(&d);
        assert_eq!(frame_cycles(&dsl), expect, "{name}: DSL sim frame cycles");
        assert_eq!(frame_cycles(&ver), expect, "{name}: Verilator frame cycles");
        assert!(expect <= w * h + latency(&d));
        // random idle cycles and back-pressure
        let (dsl, ver) = both(&d, &v, &name, 7, 0.2, 0.3);
        assert_pass(&format!("{name} DSL sim, idle 0.2 stall 0.3"), &dsl);
        assert_pass(&format!("{name} Verilator, idle 0.2 stall 0.3"), &ver);
    }
}

fn random_image(rng: &mut ChaCha8Rng, w: usize, h: usize) -> GrayImage {
    // smooth blobs plus noise: many corners of both polarities and many ties
    let mut px = vec![0u8; w * h];
    for y in 0..h {
        for x in 0..w {
            let base: i32 = if (x / 5 + y / 4) % 3 == 0 { 200 } else { 40 };
            px[y * w + x] = (base + rng.gen_range(-30..=30)).clamp(0, 255) as u8;
        }
    }
    GrayImage { width: w, height: h, pixels: px }
}

#[test]
fn odd_sizes_several_frames_and_run_time_thresholds() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    for &(w, h) in &[(7u32, 7u32), (23, 17), (97, 61)] {
        let cfg = fast_config(w, h);
        let d = dut(&cfg);
        let mut beats: Vec<InBeat> = vec![];
        for t in [0u8, 1, 35, 255, 20] {
            beats.extend(frame_beats(&random_image(&mut rng, w as usize, h as usize), t));
        }
        let v = fast_vectors(&cfg, &d.g.tb, &beats);
        assert_eq!(v.expected[0].len(), 5 * (w * h) as usize);
        for (seed, idle, stall) in [(3, 0.0, 0.0), (4, 0.5, 0.0), (5, 0.0, 0.5), (6, 0.3, 0.3)] {
            let (dsl, ver) = both(&d, &v, &format!("{w}x{h}"), seed, idle, stall);
            assert_pass(&format!("{w}x{h} DSL sim seed {seed}"), &dsl);
            assert_pass(&format!("{w}x{h} Verilator seed {seed}"), &ver);
        }
    }
}

/// Corrupt a clean sequence of frames with every kind of framing error.
fn corrupt(rng: &mut ChaCha8Rng, beats: &mut Vec<InBeat>) {
    for _ in 0..6 {
        let i = rng.gen_range(0..beats.len());
        match rng.gen_range(0..4) {
            0 => beats[i].tuser = true,                   // tuser in mid-frame
            1 => beats[i].tlast = !beats[i].tlast,        // early or missing tlast
            2 => {
                beats.remove(i);                          // a lost pixel: tlast comes late
            }
            _ => {
                let stray = InBeat { pixel: rng.gen(), tuser: false, tlast: false, threshold_port: 0 };
                beats.insert(i, stray);                   // a stray beat
            }
        }
    }
}

#[test]
fn framing_errors_drop_the_frame_and_are_counted() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    for &(w, h) in &[(9u32, 8u32), (31, 12)] {
        let cfg = fast_config(w, h);
        let d = dut(&cfg);
        for case in 0..4 {
            let mut beats: Vec<InBeat> = vec![];
            // a few stray beats after reset do not count
            beats.push(InBeat { pixel: 1, tuser: false, tlast: false, threshold_port: 0 });
            for t in [0u8, 12, 40, 0] {
                beats.extend(frame_beats(&random_image(&mut rng, w as usize, h as usize), t));
            }
            corrupt(&mut rng, &mut beats);
            let v = fast_vectors(&cfg, &d.g.tb, &beats);
            assert!(!v.status[0].is_zero(), "case {case}: the corruption is counted");
            let (dsl, ver) = both(&d, &v, &format!("err{w}x{h}_{case}"), 10 + case, 0.25, 0.25);
            assert_pass(&format!("{w}x{h} case {case} DSL sim"), &dsl);
            assert_pass(&format!("{w}x{h} case {case} Verilator"), &ver);
        }
    }
}

#[test]
fn a_wrong_expectation_is_caught_by_both_engines() {
    // The comparison can fail: flip one expected score bit of one beat.
    let cfg = fast_config(16, 12);
    let d = dut(&cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut v = fast_vectors(&cfg, &d.g.tb, &frame_beats(&random_image(&mut rng, 16, 12), 0));
    let k = v.expected[0].iter().position(|b| b.tdata.bit(12)).expect("a corner");
    v.expected[0][k].tdata ^= 1;
    let (dsl, ver) = both(&d, &v, "negative", 1, 0.1, 0.1);
    for (what, o) in [("DSL sim", dsl), ("Verilator", ver)] {
        match o {
            StreamOutcome::Mismatch { beat, .. } => assert_eq!(beat, k as u64, "{what}"),
            other => panic!("{what}: expected a mismatch at beat {k}, got {other}"),
        }
    }
}

fn tile_latency(d: &Dut) -> u64 {
    match &d.g.elaborated.core {
        slamhdl_gen::CoreInfo::Fast(_, info) => info.tile_latency.expect("tiles") as u64,
        _ => unreachable!("a FAST config"),
    }
}

#[test]
fn tiles_only_tops_for_grids_that_do_and_do_not_divide_the_image() {
    let mut rng = ChaCha8Rng::seed_from_u64(404);
    // (width, height, tile width, tile height)
    for &(w, h, tw, th) in &[
        (97u32, 61u32, 40u32, 40u32), // last column and row narrower
        (82, 30, 40, 10),             // last column has no candidate pixel
        (20, 14, 1, 1),               // one tile per pixel
        (33, 19, 33, 19),             // one tile
        (64, 48, 8, 5),
        (40, 12, 3, 40),              // tiles taller than the image
    ] {
        let mut cfg = slamhdl_verify::fast_config_tiles(w, h, tw, th);
        cfg.core.as_fast_mut().unwrap().fast.pixel_output = false;
        cfg.name = format!("tiles_{w}x{h}_{tw}x{th}");
        let d = dut(&cfg);
        assert_eq!(d.g.tb.out_streams.len(), 1);
        let mut beats = vec![];
        for t in [0u8, 9, 60] {
            beats.extend(frame_beats(&random_image(&mut rng, w as usize, h as usize), t));
        }
        let v = fast_vectors(&cfg, &d.g.tb, &beats);
        let grid_tiles = w.div_ceil(tw) * h.div_ceil(th);
        assert_eq!(v.expected[0].len(), 3 * grid_tiles as usize);
        assert!(v.expected[0].iter().any(|b| b.tdata != 0), "{w}x{h}: some tile has a corner");
        // one frame, stall-free: the last tile leaves W*H - 1 + L after the first pixel
        let one = fast_vectors(&cfg, &d.g.tb, &beats[..(w * h) as usize]);
        let (dsl, ver) = both(&d, &one, &cfg.name, 1, 0.0, 0.0);
        assert_pass(&format!("{} DSL sim stall-free", cfg.name), &dsl);
        assert_pass(&format!("{} Verilator stall-free", cfg.name), &ver);
        let expect = (w * h) as u64 - 1 + tile_latency(&d);
        assert_eq!(frame_cycles(&dsl), expect, "{}", cfg.name);
        assert_eq!(frame_cycles(&ver), expect, "{}", cfg.name);
        for (seed, idle, stall) in [(2, 0.3, 0.0), (3, 0.0, 0.7), (4, 0.3, 0.5)] {
            let (dsl, ver) = both(&d, &v, &cfg.name, seed, idle, stall);
            assert_pass(&format!("{} DSL sim seed {seed}", cfg.name), &dsl);
            assert_pass(&format!("{} Verilator seed {seed}", cfg.name), &ver);
        }
    }
}
