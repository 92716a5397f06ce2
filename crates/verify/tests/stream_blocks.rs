//! The stream blocks, each on its own: the DSL simulator, Verilator and
//! Icarus pass the same stream bench (random idle cycles on the inputs,
//! random back-pressure on the outputs, several seeds) against expected
//! beats computed here in plain Rust: the skid buffer and the pipeline
//! stages pass every beat once and in order, the fork gives every beat to
//! every output once, the join pairs the k-th beats of its inputs.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_cosim::{Beat, StreamOutcome, StreamVectors};
use slamhdl_verify::streams::{fork_design, join_design, mac_design, skid_design, stream_three_engines, FORK_OUTPUTS};

/// Idle and back-pressure settings of the stream-bench runs: none, light,
/// heavy, and a nearly stuck output.
const RUNS: [(u64, f64, f64); 4] = [(1, 0.0, 0.0), (2, 0.3, 0.3), (3, 0.6, 0.7), (4, 0.05, 0.95)];

fn mask(w: u32) -> u128 {
    if w == 128 {
        u128::MAX
    } else {
        (1u128 << w) - 1
    }
}

/// `tdata` of raw field values (each masked to its width), the first at
/// bit 0.
fn pack(fields: &[(u128, u32)]) -> u128 {
    let mut lsb = 0;
    let mut t = 0u128;
    for &(v, w) in fields {
        t |= (v & mask(w)) << lsb;
        lsb += w;
    }
    t
}

fn no_stall_cycles(o: &StreamOutcome) -> u64 {
    match o {
        StreamOutcome::Pass { first_in: Some(a), last_out: Some(b), .. } => b - a,
        other => panic!("no cycle figures: {other}"),
    }
}

#[test]
fn skid_buffer_passes_every_beat_once_in_order_at_full_width() {
    let td = skid_design();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let n = 400;
    let beats: Vec<Beat> = (0..n)
        .map(|_| Beat::new(rng.gen::<u128>()).with_tuser(rng.gen_bool(0.3)).with_tlast(rng.gen_bool(0.3)))
        .collect();
    let v = StreamVectors { inputs: vec![beats.clone()], expected: vec![beats], status: vec![] };
    let o = stream_three_engines(&td, &v, &RUNS);
    // one beat per clock, one cycle of latency, when nothing stalls
    assert_eq!(no_stall_cycles(&o[0]), n as u64, "{}", o[0]);
}

#[test]
fn fork_gives_every_beat_to_every_output_once() {
    let td = fork_design();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let beats: Vec<Beat> = (0..400)
        .map(|_| Beat::new(pack(&[(rng.gen::<u128>(), 10), (rng.gen::<u128>(), 5)])).with_tuser(rng.gen_bool(0.4)))
        .collect();
    let v = StreamVectors { inputs: vec![beats.clone()], expected: vec![beats; FORK_OUTPUTS.len()], status: vec![] };
    stream_three_engines(&td, &v, &RUNS);
}

#[test]
fn join_pairs_the_kth_beats_of_its_inputs() {
    let td = join_design();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let n = 400;
    let (mut a, mut b, mut c, mut out) = (vec![], vec![], vec![], vec![]);
    for _ in 0..n {
        let (x, y, z) = (rng.gen_range(0..256u128), rng.gen_range(0..256u128), rng.gen_range(0..32u128));
        let (user, last) = (rng.gen_bool(0.5), rng.gen_bool(0.2));
        a.push(Beat::new(x).with_tuser(user).with_tlast(last));
        b.push(Beat::new(y));
        c.push(Beat::new(z));
        out.push(Beat::new(pack(&[(x, 8), (y, 8), (z, 5)])).with_tuser(user).with_tlast(last));
    }
    let v = StreamVectors { inputs: vec![a, b, c], expected: vec![out], status: vec![] };
    stream_three_engines(&td, &v, &RUNS);
}

#[test]
fn a_pipeline_of_valid_ready_stages_computes_a_times_b_plus_c() {
    let td = mac_design();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = 600;
    let (mut ins, mut outs) = (vec![], vec![]);
    for i in 0..n {
        let (a, b, c): (i8, u8, i8) = (rng.gen(), rng.gen(), rng.gen());
        let last = i % 7 == 6;
        ins.push(Beat::new(pack(&[(a as u8 as u128, 8), (b as u128, 8), (c as u8 as u128, 8)])).with_tlast(last));
        // a is sQ4.4 (raw / 16), c an integer: y = a * b + c in sQ14.4
        let y = a as i64 * b as i64 + c as i64 * 16;
        outs.push(Beat::new(y as u128 & mask(18)).with_tlast(last));
    }
    let v = StreamVectors { inputs: vec![ins], expected: vec![outs], status: vec![] };
    let o = stream_three_engines(&td, &v, &RUNS);
    // two stages: one beat per clock, latency 2
    assert_eq!(no_stall_cycles(&o[0]), n as u64 + 1, "{}", o[0]);
}
