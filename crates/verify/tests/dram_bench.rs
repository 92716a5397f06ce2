//! The DRAM model behind AXI4 master ports on the stream bench of the three
//! engines (`slamhdl_cosim::memory`): a design that copies, increments and
//! writes back memory regions with bursts of several lengths over two ports
//! gives the same final image, the same counters and the same cycle count
//! on the DSL simulator, Verilator and Icarus for the same seed; a
//! hand-computed case gives exactly the cycles the slot accounting
//! predicts; designs that break one AXI rule each are caught with the same
//! report on every engine; a wrong expected image is a memory mismatch.

use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::memory::MemoryVectors;
use slamhdl_cosim::{BenchOptions, Captured, StreamOutcome, StreamVectors};
use slamhdl_dram::{DramOptions, MemImage};
use slamhdl_verify::control_bench::bench_three_engines;
use slamhdl_verify::dram_bench::{copy_inc_design, copy_inc_tb, BadRule, Burst};

const DST: u64 = 0x800;

/// Bursts of the given lengths, back to back from `base` (8 bytes a beat).
fn bursts(base: u64, lens: &[u32]) -> Vec<Burst> {
    let mut at = base;
    lens.iter()
        .map(|&beats| {
            let b = Burst { src: at, beats };
            at += 8 * u64::from(beats);
            b
        })
        .collect()
}

/// An image of `size` bytes of a fixed pseudo-random pattern, and the image
/// after every burst copied `src -> src + DST` with each 64-bit word plus one.
fn images(size: usize, ports: &[Vec<Burst>]) -> (MemImage, MemImage) {
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    let bytes: Vec<u8> = (0..size)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x as u8
        })
        .collect();
    let initial = MemImage { base: 0, bytes };
    let mut expected = initial.clone();
    for b in ports.iter().flatten() {
        for i in 0..u64::from(b.beats) {
            let s = (b.src + 8 * i) as usize;
            let w = u64::from_le_bytes(initial.bytes[s..s + 8].try_into().unwrap()).wrapping_add(1);
            let d = s + DST as usize;
            expected.bytes[d..d + 8].copy_from_slice(&w.to_le_bytes());
        }
    }
    (initial, expected)
}

/// Pulse `start`, wait for `done`.
fn start_and_wait() -> ControlScript {
    ControlScript::new(vec![
        Step::set("start", 1),
        Step::wait(1),
        Step::set("start", 0),
        Step::until("done", 1, 0),
        Step::expect("resp_error", 0),
    ])
}

fn vectors(initial: MemImage, expected: MemImage) -> StreamVectors {
    StreamVectors { control: start_and_wait(), memory: Some(MemoryVectors { initial, expected: Some(expected) }), ..Default::default() }
}

fn opts(seed: u64, dram: DramOptions) -> BenchOptions {
    BenchOptions { seed, max_cycles: 200_000, dram, ..BenchOptions::default() }
}

fn agree(runs: &[(StreamOutcome, Captured); 3], what: &str) {
    let [sim, ver, ica] = runs;
    assert_eq!(sim.0, ver.0, "{what}: the DSL simulator and Verilator disagree");
    assert_eq!(ica.0, ver.0, "{what}: Icarus and Verilator disagree");
    assert_eq!(sim.1.dram, ver.1.dram, "{what}: the DRAM reports of the DSL simulator and Verilator differ");
    assert_eq!(ica.1.dram, ver.1.dram, "{what}: the DRAM reports of Icarus and Verilator differ");
}

#[test]
fn copy_increment_over_two_ports_agrees_on_three_engines() {
    let ports = vec![bursts(0x0, &[1, 3, 16, 7, 2, 16, 5]), bursts(0x1000, &[16, 4, 9, 1, 16, 2, 11])];
    let td = copy_inc_design(&ports, DST, BadRule::None);
    let spec = copy_inc_tb(&td, 2);
    let (initial, expected) = images(0x2000, &ports);
    let v = vectors(initial, expected);
    let random = DramOptions {
        ar_stall_prob: 0.3,
        aw_stall_prob: 0.2,
        w_stall_prob: 0.25,
        read_extra_prob: 0.3,
        read_extra_max: 12,
        write_extra_prob: 0.2,
        write_extra_max: 7,
        ..DramOptions::default()
    };
    let mut cycles = vec![];
    for (seed, dram) in [(1, DramOptions::default()), (2, random.clone()), (3, random.clone()), (4, random)] {
        let runs = bench_three_engines(&td, &spec, &v, &opts(seed, dram));
        agree(&runs, &format!("seed {seed}"));
        let (outcome, cap) = &runs[1];
        let StreamOutcome::Pass { cycles: c, .. } = outcome else { panic!("seed {seed}: {outcome}") };
        cycles.push(*c);
        let r = cap.dram.as_ref().expect("a DRAM report");
        assert!(r.result.ok, "seed {seed}: {:?}", r.result);
        for (p, list) in ports.iter().enumerate() {
            let beats: u64 = list.iter().map(|b| u64::from(b.beats)).sum();
            let pc = &r.counters.ports[p];
            assert_eq!((pc.read_bursts, pc.write_bursts), (list.len() as u64, list.len() as u64), "seed {seed} port {p}");
            assert_eq!((pc.read_bytes, pc.write_bytes), (8 * beats, 8 * beats), "seed {seed} port {p}");
        }
    }
    // random stalls and extra latency cost cycles, and different seeds differ
    assert!(cycles[1..].iter().all(|&c| c > cycles[0]), "{cycles:?}");
    assert_ne!(cycles[1], cycles[2], "{cycles:?}");
}

#[test]
fn one_burst_takes_the_hand_computed_cycles() {
    // One 16-beat burst copied from 0x0 to 0x800 on one port, default
    // timing (read latency 40, write latency 20, one 32-byte block a cycle):
    // cycle 0   the script drives start = 1; the design turns active at the edge
    // cycle 1   AR and AW handshake (ARREADY/AWREADY are 1: nothing outstanding)
    // 2..=5     the read's 4 blocks (0x00..0x7f) are served, S = 5
    // 41..=56   R beats, max(1 + 40, 5 + 1) = 41 first, one a cycle; each is a W beat
    // 57..=60   the write joins the queue at its last W beat (56), its 4 blocks served
    // 76        B = max(56 + 20, 60 + 1); the design takes it (BREADY = 1)
    // 77        done = 1: the script's `until` ends, nothing is in flight
    // 77 + 64   the last cycle of the drain: PASS cycles = 142, 8 slots used
    let ports = vec![bursts(0x0, &[16])];
    let td = copy_inc_design(&ports, DST, BadRule::None);
    let spec = copy_inc_tb(&td, 1);
    let (initial, expected) = images(0x1000, &ports);
    let runs = bench_three_engines(&td, &spec, &vectors(initial, expected), &opts(1, DramOptions::default()));
    agree(&runs, "one burst");
    let (outcome, cap) = &runs[0];
    assert!(matches!(outcome, StreamOutcome::Pass { cycles: 142, .. }), "{outcome}");
    let r = cap.dram.as_ref().unwrap();
    assert_eq!(r.counters.slots_used, 8);
    assert_eq!(r.counters.ports[0].read_latency_max, 40, "{:?}", r.counters);
}

#[test]
fn each_broken_rule_is_caught_the_same_way_on_three_engines() {
    let ports = vec![bursts(0x0, &[1, 3, 16])];
    let (initial, expected) = images(0x1000, &ports);
    // back-pressure on AR so that an ARVALID has to wait
    let stall = DramOptions { ar_stall_prob: 0.6, ..DramOptions::default() };
    for (bad, channel, rule) in [
        (BadRule::DropArvalid, "AR", "valid-held"),
        (BadRule::ChangeAraddr, "AR", "payload-stable"),
        (BadRule::WrongSize, "AR", "size"),
        (BadRule::FixedBurst, "AR", "burst-type"),
        (BadRule::EarlyWlast, "W", "wlast"),
    ] {
        let td = copy_inc_design(&ports, DST, bad);
        let spec = copy_inc_tb(&td, 1);
        let runs = bench_three_engines(&td, &spec, &vectors(initial.clone(), expected.clone()), &opts(5, stall.clone()));
        agree(&runs, &format!("{bad:?}"));
        match &runs[1].0 {
            StreamOutcome::AxiProtocol { port: 0, channel: c, rule: r, .. } => {
                assert_eq!((c.as_str(), r.as_str()), (channel, rule), "{bad:?}")
            }
            other => panic!("{bad:?}: {other}"),
        }
    }
}

#[test]
fn a_wrong_final_image_is_a_memory_mismatch_naming_the_first_byte() {
    let ports = vec![bursts(0x40, &[4])];
    let td = copy_inc_design(&ports, DST, BadRule::None);
    let spec = copy_inc_tb(&td, 1);
    let (initial, mut expected) = images(0x1000, &ports);
    let at = (0x40 + DST + 9) as usize;
    let right = expected.bytes[at];
    expected.bytes[at] ^= 0x5a;
    let runs = bench_three_engines(&td, &spec, &vectors(initial, expected), &opts(7, DramOptions::default()));
    agree(&runs, "wrong image");
    assert_eq!(
        runs[2].0,
        StreamOutcome::MemoryMismatch { address: at as u64, expected: Some(right ^ 0x5a), got: Some(right), seed: 7 }
    );
}
