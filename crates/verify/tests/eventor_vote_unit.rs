//! The vote execute unit on three engines against the DRAM model (the DSL
//! simulator and Verilator under the model's defaults, the three under
//! random latency and back-pressure), its
//! final memory compared with the golden model's
//! (`slamhdl_emvs::dsi_memory::DsiLayout::execute_votes` on the same
//! initial image): hazards (1,000 votes to one voxel; alternating votes to
//! two voxels of one block; two blocks that share a cache line, so each
//! vote evicts the other and the read-modify-writes of one block follow
//! each other), the last voxel of the DSI, saturation from a preloaded
//! image, clearing, and random rows, with and without random memory
//! latency and back-pressure and random bench idle and stall.

use slamhdl_cores::eventor::interface::{ClearMode, EventorParams, VoteParams};
use slamhdl_cosim::{BenchOptions, StreamOutcome, StreamVectors};
use slamhdl_dram::DramOptions;
use slamhdl_verify::control_bench::{bench_three_engines, bench_two_engines};
use slamhdl_verify::vote_unit::{check_views, design, image, layout, map_image, tb, vectors, views, Row, DSI_BASE};

type Rows = Vec<Row>;

fn params(dx: u32, dy: u32, dz: u32, k: u32, ports: u32, lines: u32) -> EventorParams {
    let mut p = slamhdl_verify::eventor_top::params(dx, dy, dz, 64, k);
    p.vote = VoteParams { mem_ports: ports, cache_lines: lines, ..VoteParams::default() };
    p
}

fn random_dram() -> DramOptions {
    DramOptions {
        ar_stall_prob: 0.3,
        aw_stall_prob: 0.3,
        w_stall_prob: 0.3,
        read_extra_prob: 0.5,
        read_extra_max: 60,
        write_extra_prob: 0.5,
        write_extra_max: 40,
        ..DramOptions::default()
    }
}

/// Runs `v` under the default model on the DSL simulator and Verilator, and
/// under a random one (with bench idle cycles) on those and Icarus; every
/// engine must pass (its final image equal to the golden one) and agree
/// with the others on every DRAM figure and counter.
fn run(p: &EventorParams, v: &StreamVectors, tag: &str, what: &str) {
    run_checked(p, v, tag, what, &|_| Ok(()));
}

/// [`run`], and `check` on every engine's final image.
fn run_checked(p: &EventorParams, v: &StreamVectors, tag: &str, what: &str, check: &dyn Fn(&slamhdl_dram::MemImage) -> Result<(), String>) {
    let td = design(p, tag);
    let spec = tb(&td);
    for (seed, idle, stall, dram) in [(1, 0.0, 0.0, DramOptions::default()), (2, 0.3, 0.0, random_dram())] {
        let o = BenchOptions { seed, idle, stall, max_cycles: 2_000_000, dram, ..BenchOptions::default() };
        // Icarus (the slowest, four-state) on the random schedule only
        let runs: Vec<(&str, (StreamOutcome, slamhdl_cosim::Captured))> = if seed == 1 {
            let [sim, ver] = bench_two_engines(&td, &spec, v, &o);
            vec![("verilator", ver), ("sim", sim)]
        } else {
            let [sim, ver, ica] = bench_three_engines(&td, &spec, v, &o);
            vec![("verilator", ver), ("sim", sim), ("icarus", ica)]
        };
        let ver = &runs[0].1;
        for (name, r) in &runs {
            assert!(matches!(r.0, StreamOutcome::Pass { .. }), "{what}, seed {seed}, {name}: {}", r.0);
            assert_eq!(r.0, ver.0, "{what}, seed {seed}: {name} and Verilator disagree");
            assert_eq!(r.1.dram, ver.1.dram, "{what}, seed {seed}: {name}'s DRAM figures");
            assert_eq!(r.1.control, ver.1.control, "{what}, seed {seed}: {name}'s counters");
            let fin = r.1.dram.as_ref().and_then(|d| d.final_image.as_ref()).expect("a final image");
            check(fin).unwrap_or_else(|e| panic!("{what}, seed {seed}, {name}: {e}"));
        }
        let errors = ver.1.control.last().map(|c| c.1.to_u128());
        assert_eq!(errors, Some(Some(0)), "{what}: axi_errors");
    }
}

fn one(p: &EventorParams, x: u8, y: u8, z: u32) -> Row {
    let k = p.pe_count;
    let z0 = z - z % k;
    let mut lanes = vec![None; k as usize];
    lanes[(z - z0) as usize] = Some((x, y));
    (lanes, z0)
}

/// The design of the hazard and saturation tests: 16 x 12 x 8, K = 4, two
/// ports, 64 cache lines (one Verilator and Icarus build for all three).
fn small() -> EventorParams {
    params(16, 12, 8, 4, 2, 64)
}

/// 1,000 votes to one voxel (67 evictions of one block back to back).
fn a_thousand_votes_to_one_voxel() {
    let p = small();
    let rows: Rows = (0..1000).map(|_| one(&p, 5, 7, 6)).collect();
    let v = vectors(&p, &rows, 100, image(&p, &|_| 0), false);
    run(&p, &v, "small", "1,000 votes to (5, 7, 6)");
}

/// Two voxels of one block alternating, then two blocks on one cache line.
fn alternating_voxels_and_lines() {
    let p = small();
    // two voxels of one block (2 x 2 x 4 bricks), alternating
    let mut rows: Rows = (0..300).map(|i| one(&p, 4 + (i % 2) as u8, 2, 1)).collect();
    // two blocks on one cache line (block b and b + 64): every vote evicts the other
    let lay = layout(&p);
    let (b0, b1) = (lay.block_of(0, 0, 0), lay.block_of(0, 4, 4));
    assert_eq!((b1 - b0) % 64, 0, "the two blocks share a line of the 64-line cache");
    rows.extend((0..300).map(|i| if i % 2 == 0 { one(&p, 0, 0, 0) } else { one(&p, 0, 4, 4) }));
    let v = vectors(&p, &rows, 0, image(&p, &|i| (i * 7 % 251) as u8), false);
    run(&p, &v, "small", "alternating voxels and lines");
}

#[test]
fn last_voxel_and_odd_sizes_on_three_ports() {
    // 37 x 5 x 7 with K = 3: padded bricks; every lane of the last group
    let p = params(37, 5, 7, 3, 3, 64);
    let mut rows: Rows = vec![];
    for i in 0..40u8 {
        rows.push((vec![Some((36, 4)), None, None], 6));
        rows.push((vec![Some((36, 4)), Some((36 - i % 3, 4 - i % 2)), Some((36, 4))], 3));
        rows.push(one(&p, 36, 4, 6));
        rows.push((vec![Some((i % 37, i % 5)), Some(((i * 3) % 37, (i * 2) % 5)), Some((i % 37, 0))], 3));
    }
    let v = vectors(&p, &rows, 7, image(&p, &|i| (i % 13) as u8), false);
    run(&p, &v, "last", "the last voxel, 37 x 5 x 7, 3 ports");
}

/// Saturation from a preloaded image.
fn saturates_exactly_from_a_preloaded_image() {
    let p = small();
    let lay = layout(&p);
    // every score 65,530 (0xfffa): 10 votes to one voxel saturate, 5 reach 65,535 exactly
    let mut img = image(&p, &|i| if i % 2 == 0 { 0xfa } else { 0xff });
    let rel = (DSI_BASE - img.base) as usize;
    let at = |x, y, z| rel + lay.byte_offset(x, y, z);
    img.bytes[at(1, 1, 1)] = 0xfe; // 65,534: one vote to 65,535, the rest saturate
    let mut rows: Rows = vec![];
    for _ in 0..10 {
        rows.push(one(&p, 3, 3, 3));
        rows.push(one(&p, 1, 1, 1));
    }
    rows.extend((0..5).map(|_| one(&p, 9, 9, 5)));
    let v = vectors(&p, &rows, 3, img, false);
    run(&p, &v, "small", "saturation from 65,530");
}

/// The hazard and saturation cases, one after the other on one design (one
/// Verilator build).
#[test]
fn hazards_and_saturation() {
    a_thousand_votes_to_one_voxel();
    alternating_voxels_and_lines();
    saturates_exactly_from_a_preloaded_image();
}

/// A xorshift generator.
fn rng(seed: u64) -> impl FnMut() -> u64 {
    let mut x = seed | 1;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    }
}

#[test]
fn random_rows_after_a_clear() {
    // one port with planes-innermost bricks, four with the default bricks
    for (ports, k, lines, brick) in [(1, 4, 64, [1, 1, 16]), (4, 8, 128, [2, 2, 4])] {
        let mut p = params(24, 20, 16, k, ports, lines);
        p.vote.brick = brick;
        let mut r = rng(u64::from(ports) * 77);
        let mut rows: Rows = vec![];
        for _ in 0..400 {
            let z0 = (r() % u64::from(16 / k)) as u32 * k;
            let (cx, cy) = ((r() % 24) as u8, (r() % 20) as u8);
            let lanes = (0..k)
                .map(|_| (!r().is_multiple_of(4)).then(|| ((cx + (r() % 3) as u8).min(23), (cy + (r() % 2) as u8).min(19))))
                .collect();
            rows.push((lanes, z0));
        }
        // garbage everywhere: the clear must zero the whole DSI first
        let v = vectors(&p, &rows, 50, image(&p, &|i| (i * 31 % 256) as u8), true);
        run(&p, &v, &format!("random{ports}"), &format!("random rows after a clear, {ports} ports, K = {k}"));
    }
}

#[test]
fn map_clears_two_views_from_a_garbage_image() {
    // clear = "map": two views in one run, each after a clear; blocks of the first view read as 0 in the second
    // unless voted on again; garbage everywhere, the maps' region included
    let mut p = params(24, 20, 16, 8, 4, 128);
    p.vote.clear = ClearMode::Map;
    let mut r = rng(4242);
    let mut view = |n: usize, x0: u8| -> Rows {
        (0..n)
            .map(|_| {
                let z0 = (r() % 2) as u32 * 8;
                let (cx, cy) = (x0 + (r() % 14) as u8, (r() % 20) as u8);
                let lanes = (0..8).map(|_| (!r().is_multiple_of(4)).then(|| ((cx + (r() % 3) as u8).min(23), (cy + (r() % 2) as u8).min(19)))).collect();
                (lanes, z0)
            })
            .collect()
    };
    // the first view on x 0..16, the second on x 8..24: they overlap on x 8..16
    let vs = vec![view(300, 0), view(300, 8)];
    let initial = map_image(&p, &|i| (i * 37 % 256) as u8 | 1);
    let v = views(&p, &vs, 40, initial.clone());
    run_checked(&p, &v, "map", "two views after map clears, 4 ports, K = 8", &|fin| check_views(&p, &vs, &initial, fin));
}
