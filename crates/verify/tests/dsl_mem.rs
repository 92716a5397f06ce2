//! Memories: a latency-2 read (UG901's output register), byte-write enables
//! and a true dual-port memory (read-first and write-first ports). The DSL
//! simulator agrees each cycle with plain-Rust models of the memories written
//! here, on thousands of random cycles after every word has been written;
//! Verilator and Icarus agree with the simulator on the same vectors; and
//! Yosys `synth_xilinx` maps each to one block RAM.
//!
//! Read-during-write, as `slamhdl_hdl::ir::ReadPort` states it: a read of
//! the word that the same cycle writes returns the old word on a separate
//! read port (simple dual port) and on a read-first port, the new data on a
//! write-first port. Two ports of the true dual-port memory at one address
//! with one of them writing is undefined (UG473's collision), so the stimulus
//! moves port `b` to the neighbouring word in that case and the models have
//! no rule for it.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_verify::dsl::{mem_bytes_design, mem_latency2_design, mem_tdp_design, three_engines, yosys};
use std::collections::BTreeMap;

const CYCLES: usize = 5000;

type Row = BTreeMap<String, u128>;

fn row(pairs: &[(&str, u128)]) -> Row {
    pairs.iter().map(|(k, v)| (k.to_string(), *v)).collect()
}

/// An address: often in a window of 8 words (so reads meet writes of the
/// same word), else anywhere.
fn addr(rng: &mut ChaCha8Rng, bits: u32) -> u128 {
    if rng.gen_bool(0.5) {
        rng.gen_range(0..8)
    } else {
        rng.gen_range(0..1u128 << bits)
    }
}

fn word(rng: &mut ChaCha8Rng, bits: u32) -> u128 {
    slamhdl_verify::dsl::random_value(rng, bits)
}

#[test]
fn latency_2_read_agrees_with_a_two_stage_model_on_three_engines() {
    let td = mem_latency2_design();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut rows: Vec<Row> = (0..1024)
        .map(|i| row(&[("we", 1), ("waddr", i), ("wdata", word(&mut rng, 32)), ("re", 0), ("raddr", 0)]))
        .collect();
    for _ in 0..CYCLES {
        let r = row(&[
            ("we", rng.gen_bool(0.5) as u128),
            ("waddr", addr(&mut rng, 10)),
            ("wdata", word(&mut rng, 32)),
            ("re", rng.gen_bool(0.7) as u128),
            ("raddr", addr(&mut rng, 10)),
        ]);
        rows.push(r);
    }
    // the model: the words, the read register, the output register
    let mut words = vec![0u128; 1024];
    let (mut read, mut out, mut seen, mut seen2) = (0u128, 0u128, false, false);
    let mut same_word_reads = 0;
    let compared = three_engines(&td, &rows, |r| {
        let o = row(&[("rdata_o", if seen2 { out } else { 0 })]);
        out = read;
        if r["re"] == 1 {
            read = words[r["raddr"] as usize];
        }
        if r["we"] == 1 {
            if r["re"] == 1 && r["raddr"] == r["waddr"] {
                same_word_reads += 1;
            }
            words[r["waddr"] as usize] = r["wdata"];
        }
        seen2 = seen;
        seen |= r["re"] == 1;
        o
    });
    assert_eq!(compared, rows.len() as u64);
    assert!(same_word_reads > 20, "{same_word_reads} reads of the word being written");
}

#[test]
fn byte_write_enables_agree_with_a_lane_model_on_three_engines() {
    let td = mem_bytes_design();
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let mut rows: Vec<Row> = (0..512)
        .map(|i| {
            row(&[("we", 1), ("wstrb", 0xff), ("waddr", i), ("wdata", word(&mut rng, 64)), ("re", 0), ("raddr", 0)])
        })
        .collect();
    for _ in 0..CYCLES {
        let r = row(&[
            ("we", rng.gen_bool(0.6) as u128),
            ("wstrb", rng.gen_range(0..256)),
            ("waddr", addr(&mut rng, 9)),
            ("wdata", word(&mut rng, 64)),
            ("re", rng.gen_bool(0.7) as u128),
            ("raddr", addr(&mut rng, 9)),
        ]);
        rows.push(r);
    }
    // the model: eight byte arrays per word
    let mut bytes = vec![[0u8; 8]; 512];
    let (mut read, mut seen) = (0u128, false);
    let compared = three_engines(&td, &rows, |r| {
        let o = row(&[("rdata_o", if seen { read } else { 0 })]);
        if r["re"] == 1 {
            let b = bytes[r["raddr"] as usize];
            read = u64::from_le_bytes(b) as u128;
        }
        if r["we"] == 1 {
            let d = (r["wdata"] as u64).to_le_bytes();
            for (lane, x) in bytes[r["waddr"] as usize].iter_mut().enumerate() {
                if (r["wstrb"] >> lane) & 1 == 1 {
                    *x = d[lane];
                }
            }
        }
        seen |= r["re"] == 1;
        o
    });
    assert_eq!(compared, rows.len() as u64);
}

#[test]
fn true_dual_port_agrees_with_a_two_port_model_on_three_engines() {
    let td = mem_tdp_design();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let idle_a = [("a_en", 0), ("a_we", 0), ("a_addr", 0), ("a_wdata", 0), ("a_wstrb", 0)];
    // fill: port b (write-first: its read data is what it writes) writes
    // every word, port a is idle (a read-first read would return a word
    // never written, X in Icarus)
    let mut rows: Vec<Row> = (0..1024)
        .map(|i| {
            let mut r = row(&[("b_en", 1), ("b_we", 1), ("b_addr", i), ("b_wdata", word(&mut rng, 32))]);
            r.extend(row(&idle_a));
            r
        })
        .collect();
    let mut moved = 0;
    for _ in 0..CYCLES {
        let mut r = row(&[
            ("a_en", rng.gen_bool(0.7) as u128),
            ("a_we", rng.gen_bool(0.5) as u128),
            ("a_addr", addr(&mut rng, 10)),
            ("a_wdata", word(&mut rng, 32)),
            ("a_wstrb", rng.gen_range(0..16)),
            ("b_en", rng.gen_bool(0.7) as u128),
            ("b_we", rng.gen_bool(0.5) as u128),
            ("b_addr", addr(&mut rng, 10)),
            ("b_wdata", word(&mut rng, 32)),
        ]);
        // the undefined collision: move port b to the neighbouring word
        if r["a_en"] == 1 && r["b_en"] == 1 && r["a_addr"] == r["b_addr"] && (r["a_we"] == 1 || r["b_we"] == 1) {
            *r.get_mut("b_addr").unwrap() ^= 1;
            moved += 1;
        }
        rows.push(r);
    }
    assert!(moved > 50, "{moved} collisions avoided");
    let mut words = vec![0u32; 1024];
    let (mut qa, mut seen_a) = (0u32, false);
    let (mut rb, mut qb, mut seen_b, mut seen_b2) = (0u32, 0u32, false, false);
    let (mut a_rmw, mut b_wf) = (0, 0);
    let compared = three_engines(&td, &rows, |r| {
        let o = row(&[
            ("a_rdata_o", if seen_a { qa as u128 } else { 0 }),
            ("b_rdata_o", if seen_b2 { qb as u128 } else { 0 }),
        ]);
        let (aa, ba) = (r["a_addr"] as usize, r["b_addr"] as usize);
        let (a_on, b_on) = (r["a_en"] == 1, r["b_en"] == 1);
        let (a_w, b_w) = (a_on && r["a_we"] == 1, b_on && r["b_we"] == 1);
        // port a, read-first: the old word, also when it writes it
        if a_on {
            qa = words[aa];
            a_rmw += a_w as u32;
        }
        // port b, write-first, latency 2
        qb = rb;
        if b_w {
            rb = r["b_wdata"] as u32;
            b_wf += 1;
        } else if b_on {
            rb = words[ba];
        }
        if a_w {
            let mut lanes = words[aa].to_le_bytes();
            let d = (r["a_wdata"] as u32).to_le_bytes();
            for lane in 0..4 {
                if (r["a_wstrb"] >> lane) & 1 == 1 {
                    lanes[lane] = d[lane];
                }
            }
            words[aa] = u32::from_le_bytes(lanes);
        }
        if b_w {
            words[ba] = r["b_wdata"] as u32;
        }
        seen_a |= a_on;
        seen_b2 = seen_b;
        seen_b |= b_on;
        o
    });
    assert_eq!(compared, 2 * rows.len() as u64);
    assert!(a_rmw > 500 && b_wf > 500, "{a_rmw} read-first writes on a, {b_wf} write-first writes on b");
}

#[test]
fn each_memory_is_one_block_ram_in_yosys() {
    // 1K x 32 = 32 Kib: one RAMB36 (1K x 36); 512 x 64 with byte enables:
    // one RAMB36 in simple dual-port mode (512 x 72, eight byte-write
    // enables); 1K x 32 true dual port: one RAMB36 (two 1K x 36 ports)
    for td in [mem_latency2_design(), mem_bytes_design(), mem_tdp_design()] {
        let r = yosys(&td);
        let top = td.top();
        assert_eq!((r.ramb36e1, r.ramb18e1), (1, 0), "{top}: {} RAMB36, {} RAMB18", r.ramb36e1, r.ramb18e1);
        assert_eq!(r.lutram_luts, 0, "{top}: {} LUTs of distributed RAM", r.lutram_luts);
        assert_eq!(r.latches, 0, "{top}");
        // no memory bits left in flip-flops: the output registers, the
        // write-first forwarding and the `seen` flags only
        assert!(r.ff <= 72, "{top}: {} flip-flops", r.ff);
    }
}
