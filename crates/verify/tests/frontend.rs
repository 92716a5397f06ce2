//! The SLAM front end (`slamhdl_cores::frontend`, `docs/brief.md`) on the
//! stream bench of the three engines against the golden models: the tile
//! corners with their descriptors, every pixel's descriptor, the
//! correlator results on `m_axis_matches` and, through the host port, every
//! word of the register map; random idle cycles and back-pressure.

use slamhdl_cosim::bench::BenchOptions;
use slamhdl_golden::brief;
use slamhdl_golden::pgm::GrayImage;
use slamhdl_verify::control_bench::bench_three_engines;
use slamhdl_verify::frontend::{design, golden, params, references, tb, vectors};

/// A textured test image: blobs and edges, so that FAST finds corners.
fn image(w: usize, h: usize, seed: u64) -> GrayImage {
    GrayImage::from_fn(w, h, |x, y| {
        let (xf, yf) = (x as f64, y as f64);
        let s = seed as f64;
        let v = 128.0 + 60.0 * ((xf * 0.7 + s).sin() * (yf * 0.5).cos()) + if (x / 5 + y / 4) % 3 == 0 { 50.0 } else { -30.0 };
        v.clamp(0.0, 255.0) as u8
    })
}

fn check(p: &slamhdl_cores::frontend::FrontendParams, img: &GrayImage, n_refs: usize, seeds: &[(u64, f64, f64)]) {
    let td = design(p);
    let spec = tb(&td);
    let pairs = p.fast.brief.clone().unwrap();
    let refs = references(img, &pairs, n_refs, 5);
    let g = golden(p, img, &refs);
    assert!(g.matches.iter().any(|m| m.is_some_and(|m| m.distance == 0)), "an exact match exists");
    assert!(g.matches.iter().any(|m| m.is_none()), "a core finds nothing");
    let v = vectors(p, img, &refs, 10 * (img.width * img.height) as u64 + 10_000);
    for &(seed, idle, stall) in seeds {
        let o = BenchOptions { max_cycles: 40 * (img.width * img.height) as u64 + 100_000, ..BenchOptions::schedule(seed, idle, stall) };
        let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &o);
        assert!(sim.0.is_pass(), "{seed}: sim: {}", sim.0);
        assert!(ver.0.is_pass(), "{seed}: verilator: {}", ver.0);
        assert!(ica.0.is_pass(), "{seed}: icarus: {}", ica.0);
    }
}

#[test]
fn a_wrong_expectation_fails() {
    // the bench sees every field: a wrong match beat, tile beat or map word fails
    let img = image(19, 15, 3);
    let p = params(19, 15, (6, 6), 3, false, 1, false);
    let td = design(&p);
    let spec = tb(&td);
    let pairs = p.fast.brief.clone().unwrap();
    let refs = references(&img, &pairs, 3, 2);
    let v = vectors(&p, &img, &refs, 100_000);
    let o = BenchOptions { max_cycles: 500_000, ..BenchOptions::schedule(1, 0.0, 0.0) };
    let run = |v: &slamhdl_cosim::StreamVectors| {
        let modes: Vec<_> = v.expected.iter().map(|e| slamhdl_cosim::dslsim::OutMode::Compare(e)).collect();
        slamhdl_cosim::dslsim::run_stream_with(&td.design, &spec, &v.inputs, &modes, Some(&v.status), slamhdl_cosim::dslsim::Extras::of(v), &o)
            .unwrap()
            .0
    };
    assert!(run(&v).is_pass(), "{}", run(&v));
    let flip = |b: &mut slamhdl_cosim::Beat, bit: u32| {
        let mut l = b.tdata.limbs();
        l[(bit / 64) as usize] ^= 1 << (bit % 64);
        b.tdata = slamhdl_cosim::Word::from_limbs(&l);
    };
    for (stream, beat, bit) in [(0usize, 2usize, 3u32), (0, 1, 150), (1, 1, 40), (1, 2, 7)] {
        let mut bad = v.clone();
        flip(&mut bad.expected[stream][beat], bit);
        assert!(!run(&bad).is_pass(), "stream {stream} beat {beat} bit {bit}: a wrong beat passed");
    }
    let mut bad = v.clone();
    // the first RES_STATUS word of a found result (bit 31) read back
    let step = bad
        .control
        .steps
        .iter_mut()
        .find_map(|s| match s {
            slamhdl_cosim::control::Step::Expect { value, .. } if value.low_u128() >> 31 == 1 => Some(value),
            _ => None,
        })
        .expect("a found result");
    *step = (step.low_u128() ^ 1).into();
    assert!(!run(&bad).is_pass(), "a wrong map word passed");
}

#[test]
fn a_frame_on_three_engines_with_stalls() {
    let img = image(41, 30, 1);
    let p = params(41, 30, (8, 8), 6, false, 3, true);
    check(&p, &img, 6, &[(1, 0.0, 0.0), (2, 0.3, 0.4)]);
}

#[test]
fn corners_only_and_one_core() {
    let img = image(23, 17, 2);
    for (cores, corners_only) in [(1u32, true), (4, true)] {
        let p = params(23, 17, (7, 5), cores, corners_only, 9, false);
        let td = design(&p);
        let spec = tb(&td);
        let pairs = p.fast.brief.clone().unwrap();
        // ROIs over the whole image: the best corner's descriptor
        let refs: Vec<_> = (0..cores as u64)
            .map(|k| slamhdl_golden::correlator::Reference {
                descriptor: brief::descriptor(&img, 8 + k as usize, 8, &pairs).unwrap(),
                roi: slamhdl_golden::correlator::Roi { x0: -3, y0: -2, width: 40, height: 40 },
            })
            .collect();
        let v = vectors(&p, &img, &refs, 100_000);
        let o = BenchOptions { max_cycles: 1_000_000, ..BenchOptions::schedule(4, 0.2, 0.2) };
        let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &o);
        assert!(sim.0.is_pass(), "{cores}: sim: {}", sim.0);
        assert!(ver.0.is_pass(), "{cores}: verilator: {}", ver.0);
        assert!(ica.0.is_pass(), "{cores}: icarus: {}", ica.0);
    }
}
