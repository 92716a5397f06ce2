//! The double buffer (`slamhdl_hdl::blocks::pingpong`) on the stream bench
//! of the DSL simulator, Verilator and Icarus (random idle cycles on the
//! input, random back-pressure on the output, several seeds): frames of
//! random lengths `1 ..= depth` (exactly `depth` included) are filled from
//! the input stream and each held frame is read forward, then backward,
//! and streamed out before it is released; the expected beats and the final
//! overflow come from the plain-Rust reference
//! (`slamhdl_verify::pingpong::expected_output`), never from the RTL. Depth
//! 1, 5 and 64, block and distributed RAM, read latency 1 and 2; frames
//! longer than `depth` (overflow); the block's sequential read-out (each
//! frame once, in order); the two sides overlapping at full rate;
//! every output in every cycle (ready, `frame_valid`, `frame_len`, the read
//! port, `overflow`) against a per-cycle model
//! (`slamhdl_verify::pingpong::PingPongCycleModel`) on the three engines;
//! and a block-RAM instance of 1024 x 32 bits in Yosys.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_cosim::{Beat, StreamOutcome, StreamVectors, Word};
use slamhdl_hdl::ir::MemStyle;
use slamhdl_verify::dsl::yosys;
use slamhdl_verify::dsl::three_engines;
use slamhdl_verify::pingpong::{
    expected_output, expected_read_out, pingpong_design, pingpong_designs, pingpong_ports_design, pingpong_stream_design,
    PingPongCycleModel,
};
use std::collections::BTreeMap;
use slamhdl_verify::streams::stream_three_engines;

/// Idle and back-pressure settings of the stream-bench runs: none, light,
/// heavy, and a nearly stuck output.
const RUNS: [(u64, f64, f64); 4] = [(1, 0.0, 0.0), (2, 0.3, 0.3), (3, 0.6, 0.7), (4, 0.05, 0.95)];

/// A random item: `x` (u12) at bit 0, `q` (sQ3.5 raw) at bit 12, `tuser`
/// at bit 20.
fn item(rng: &mut ChaCha8Rng) -> u128 {
    rng.gen_range(0..1u128 << 21)
}

fn beat(item: u128, last: bool) -> Beat {
    Beat::new(item & ((1 << 20) - 1)).with_tuser(item >> 20 & 1 == 1).with_tlast(last)
}

/// The bench vectors of `frames`: the input beats (`tlast` on each frame's
/// last item), the reference's output beats and final overflow.
fn vectors(frames: &[Vec<u128>], depth: usize) -> (StreamVectors, usize) {
    let inputs: Vec<Beat> =
        frames.iter().flat_map(|f| f.iter().enumerate().map(move |(i, &v)| beat(v, i + 1 == f.len()))).collect();
    let (out, overflow) = expected_output(frames, depth);
    let expected: Vec<Beat> = out.iter().map(|&(v, l)| beat(v, l)).collect();
    let n = expected.len();
    (StreamVectors { inputs: vec![inputs], expected: vec![expected], status: vec![Word::from(overflow), Word::ZERO], ..Default::default() }, n)
}

/// `count` frames of random lengths `1 ..= depth`, the first of length
/// `depth` and one in five of length `depth`.
fn random_frames(rng: &mut ChaCha8Rng, depth: usize, count: usize) -> Vec<Vec<u128>> {
    (0..count)
        .map(|k| {
            let n = if k == 0 || rng.gen_bool(0.2) { depth } else { rng.gen_range(1..=depth) };
            (0..n).map(|_| item(rng)).collect()
        })
        .collect()
}

#[test]
fn frames_are_read_twice_in_order_on_three_engines() {
    for (depth, style, latency) in pingpong_designs() {
        let td = pingpong_design(depth, style, latency);
        let mut rng = ChaCha8Rng::seed_from_u64(depth as u64 * 10 + latency as u64);
        let count = match depth {
            1 => 60,
            5 => 50,
            _ => 12,
        };
        let frames = random_frames(&mut rng, depth as usize, count);
        assert!(frames.iter().any(|f| f.len() == depth as usize) && frames.iter().all(|f| !f.is_empty()));
        let (v, n) = vectors(&frames, depth as usize);
        let o = stream_three_engines(&td, &v, &RUNS);
        eprintln!("{}: {} frames, {} beats out: {}", td.top(), frames.len(), n, o[0]);
    }
}

#[test]
fn frames_longer_than_depth_keep_their_first_items_and_set_overflow() {
    let depth = 5;
    let td = pingpong_design(depth, MemStyle::Distributed, 2);
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut frames = random_frames(&mut rng, depth as usize, 20);
    frames[7] = (0..13).map(|_| item(&mut rng)).collect();
    frames[12] = (0..6).map(|_| item(&mut rng)).collect();
    let (v, _) = vectors(&frames, depth as usize);
    assert_eq!(v.status, vec![Word::from(true), Word::ZERO]);
    stream_three_engines(&td, &v, &RUNS[..2]);
}

fn cycles(o: &StreamOutcome) -> u64 {
    match o {
        StreamOutcome::Pass { first_in: Some(a), last_out: Some(b), .. } => b - a,
        other => panic!("no cycle figures: {other}"),
    }
}

#[test]
fn the_producer_fills_one_bank_while_the_consumer_reads_the_other() {
    // 8 frames of 64: without stalls the consumer reads 128 items per frame
    // while the producer fills the next one (64 cycles), so the run takes
    // about 8 x 128 cycles of reading plus one frame's filling; run one
    // after the other it would take 8 x (64 + 128)
    let depth = 64;
    let td = pingpong_design(depth, MemStyle::Block, 1);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let frames: Vec<Vec<u128>> = (0..8).map(|_| (0..depth).map(|_| item(&mut rng)).collect()).collect();
    let (v, _) = vectors(&frames, depth as usize);
    let o = stream_three_engines(&td, &v, &RUNS[..1]);
    let c = cycles(&o[0]);
    eprintln!("8 frames of 64, read twice: {c} cycles from the first input to the last output");
    assert!(c < 8 * 128 + 64 + 16, "{c} cycles: the two sides do not overlap (one after the other: 8 x 192)");
}

#[test]
fn a_block_ram_double_buffer_of_1024_x_32_is_two_ramb36_in_yosys() {
    // two banks of 1K x 32 = 64 Kib: two RAMB36 (1K x 36 each, or 2K x 18
    // cascaded), nothing in LUTs or flip-flops
    let td = pingpong_ports_design(1024, 32, MemStyle::Block, 2);
    let r = yosys(&td);
    eprintln!("{}: {r:?}", td.top());
    assert_eq!(r.ramb36e1 * 2 + r.ramb18e1, 4, "{} RAMB36, {} RAMB18", r.ramb36e1, r.ramb18e1);
    assert_eq!(r.lutram_luts, 0);
    assert_eq!(r.latches, 0);
    assert!(r.ff < 100, "{} flip-flops: memory bits in registers?", r.ff);
}

/// Random inputs of the per-cycle check, chosen with a model of the buffer
/// so that reads stay within the held frame (other addresses are
/// unspecified): items offered with chance 0.6, `last` with chance `p_last`
/// (frames longer than `depth` included), reads with chance 0.7, releases
/// with chance `p_release`.
fn cycle_rows(depth: u32, latency: u32, width: u32, (p_last, p_release): (f64, f64), n: usize, seed: u64) -> Vec<BTreeMap<String, u128>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut model = PingPongCycleModel::new(depth, latency);
    (0..n)
        .map(|_| {
            let addr = model.frame_len().map(|l| rng.gen_range(0..l as u128)).unwrap_or(0);
            let row: BTreeMap<String, u128> = [
                ("s_axis_in_tvalid", rng.gen_bool(0.6) as u128),
                ("s_axis_in_tdata", rng.gen_range(0..1u128 << width)),
                ("s_axis_in_tlast", rng.gen_bool(p_last) as u128),
                ("read_enable", rng.gen_bool(0.7) as u128),
                ("read_addr", addr),
                ("frame_release", rng.gen_bool(p_release) as u128),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
            model.cycle(&row);
            row
        })
        .collect()
}

#[test]
fn every_output_every_cycle_matches_the_cycle_model_on_three_engines() {
    // ready, frame_valid, frame_len, read_valid, read_data and overflow in
    // every cycle: the stall rule, the hand-over at `last`, the release,
    // the read latency; depth 5 (frames up to 12 items: overflow) and the
    // 1024 x 32 block-RAM instance
    for (depth, width, style, latency, p) in
        [(5u32, 8u32, MemStyle::Distributed, 1u32, (0.25, 0.15)), (1024, 32, MemStyle::Block, 2, (0.01, 0.004))]
    {
        let td = pingpong_ports_design(depth, width, style, latency);
        let rows = cycle_rows(depth, latency, width, p, 8000, depth as u64);
        let mut model = PingPongCycleModel::new(depth, latency);
        let mut seen = (0u64, 0u64, 0u64);
        let mut overflow = false;
        let compared = three_engines(&td, &rows, |r| {
            let o = model.cycle(r);
            seen.0 += (o["read_valid"] == 1) as u64;
            seen.1 += (o["s_axis_in_tready"] == 0 && r["s_axis_in_tvalid"] == 1) as u64;
            seen.2 += (o["frame_valid"] == 1 && r["frame_release"] == 1) as u64;
            overflow |= o["overflow"] == 1;
            o
        });
        eprintln!("{}: {compared} values compared, {} reads, {} stalled offers, {} releases", td.top(), seen.0, seen.1, seen.2);
        assert!(seen.0 > 500 && seen.1 > 50 && seen.2 > 10, "{}: {seen:?}", td.top());
        assert_eq!(overflow, depth == 5, "{}: overflow", td.top());
    }
}

#[test]
fn the_sequential_read_out_streams_each_frame_once_in_order() {
    for (depth, style, latency) in [(1, MemStyle::Distributed, 1), (5, MemStyle::Block, 2), (64, MemStyle::Distributed, 2)] {
        let td = pingpong_stream_design(depth, style, latency);
        let mut rng = ChaCha8Rng::seed_from_u64(depth as u64 + 100);
        let mut frames = random_frames(&mut rng, depth as usize, if depth == 64 { 12 } else { 40 });
        frames[3] = (0..depth as usize + 3).map(|_| item(&mut rng)).collect();
        let inputs: Vec<Beat> =
            frames.iter().flat_map(|f| f.iter().enumerate().map(move |(i, &v)| beat(v, i + 1 == f.len()))).collect();
        let (out, overflow) = expected_read_out(&frames, depth as usize);
        assert!(overflow);
        let expected: Vec<Beat> = out.iter().map(|&(v, l)| beat(v, l)).collect();
        let v = StreamVectors { inputs: vec![inputs], expected: vec![expected], status: vec![Word::from(true)], ..Default::default() };
        let o = stream_three_engines(&td, &v, &RUNS);
        eprintln!("{}: {}", td.top(), o[0]);
    }
    // full rate: 8 frames of 64 in about 8 x 64 cycles plus one frame's filling
    let td = pingpong_stream_design(64, MemStyle::Block, 2);
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let frames: Vec<Vec<u128>> = (0..8).map(|_| (0..64).map(|_| item(&mut rng)).collect()).collect();
    let inputs: Vec<Beat> =
        frames.iter().flat_map(|f| f.iter().enumerate().map(move |(i, &v)| beat(v, i + 1 == f.len()))).collect();
    let (out, _) = expected_read_out(&frames, 64);
    let expected: Vec<Beat> = out.iter().map(|&(v, l)| beat(v, l)).collect();
    let v = StreamVectors { inputs: vec![inputs], expected: vec![expected], status: vec![Word::ZERO], ..Default::default() };
    let c = cycles(&stream_three_engines(&td, &v, &RUNS[..1])[0]);
    eprintln!("read-out, 8 frames of 64: {c} cycles from the first input to the last output");
    assert!(c < 8 * 64 + 64 + 16, "{c} cycles");
}
