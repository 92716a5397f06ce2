//! The AXI4 adapter closed-loop against the DRAM model, on the three
//! engines: the adapter with its real bundle `m_axi_mem_*` (the generator's
//! testbench description finds it in the IR) serves read and write
//! requests of 1 to 256 beats, some across 4 KB pages, with the model's
//! random back-pressure and extra latency and the bench's random idle and
//! stall; the read data is the initial image's, every strobed byte written
//! lands in the final image, and the DSL simulator, Verilator and Icarus
//! agree on every figure.

use slamhdl_cosim::memory::MemoryVectors;
use slamhdl_cosim::{BenchOptions, Beat, StreamOutcome, StreamVectors};
use slamhdl_dram::{DramOptions, MemImage};
use slamhdl_cosim::vectors::Word;
use slamhdl_hdl::blocks::axi_adapter::AdapterConfig;
use slamhdl_hdl::blocks::mem_req::MemConfig;
use slamhdl_verify::axi::{bundle_design, data_tdata, req_tdata, split_all};
use slamhdl_verify::control_bench::bench_three_engines;

/// A fixed pseudo-random byte sequence.
fn noise(seed: u64, n: usize) -> Vec<u8> {
    let mut x = seed | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect()
}

/// A data beat's `tdata`: the data with `resp` or `strb` above it (wider
/// than 128 bits at 128-bit data).
fn data_word(cfg: &AdapterConfig, d: u128, x: u32) -> Word {
    if cfg.mem.data_width < 128 {
        return Word::from(data_tdata(cfg, d, x));
    }
    Word::from_limbs(&[d as u64, (d >> 64) as u64, u64::from(x)])
}

/// Runs the adapter of `cfg` with its real bundle against the DRAM model:
/// `reads` and `writes` as `(address, beats)`, reads below `0x3000`, writes
/// above, so that the expected beats do not depend on the schedule.
fn closed_loop(cfg: &AdapterConfig, reads: &[(u64, u32)], writes: &[(u64, u32)]) -> Vec<slamhdl_cosim::Captured> {
    let td = bundle_design(cfg);
    let spec = slamhdl_gen::tb_spec(td.design.top());
    assert_eq!(spec.axi.len(), 1, "the generator's testbench finds the AXI4 bundle");
    assert!(spec.sideband.is_empty() && spec.status.is_empty(), "{spec:?}");
    let bytes = (cfg.mem.data_width / 8) as u64;
    let initial = MemImage { base: 0, bytes: noise(7, 0x6000) };
    let word = |img: &MemImage, a: u64| {
        let mut b = [0u8; 16];
        b[..bytes as usize].copy_from_slice(&img.bytes[a as usize..(a + bytes) as usize]);
        u128::from_le_bytes(b)
    };
    let mut rd = vec![];
    for &(a, beats) in reads {
        for i in 0..u64::from(beats) {
            let d = word(&initial, a + bytes * i);
            rd.push(Beat::from_word(data_word(cfg, d, 0)).with_tlast(i + 1 == u64::from(beats)));
        }
    }
    let mut expected = initial.clone();
    let mut wdata = vec![];
    let total: usize = writes.iter().map(|w| w.1 as usize).sum();
    let data = noise(11, 16 * total);
    let strobes = noise(13, 2 * total);
    let mut k = 0;
    for &(a, beats) in writes {
        for i in 0..u64::from(beats) {
            let mut b = [0u8; 16];
            b[..bytes as usize].copy_from_slice(&data[16 * k..16 * k + bytes as usize]);
            let d = u128::from_le_bytes(b);
            let all = (1u32 << bytes) - 1;
            let st = if k % 3 == 0 { all } else { u32::from(u16::from_le_bytes([strobes[2 * k], strobes[2 * k + 1]])) & all };
            for j in 0..bytes {
                if st >> j & 1 == 1 {
                    expected.bytes[(a + bytes * i + j) as usize] = (d >> (8 * j)) as u8;
                }
            }
            wdata.push(Beat::from_word(data_word(cfg, d, st)));
            k += 1;
        }
    }
    let reqs = |v: &[(u64, u32)]| v.iter().map(|&(a, n)| Beat::new(req_tdata(cfg, a, n - 1))).collect::<Vec<_>>();
    let v = StreamVectors {
        inputs: vec![reqs(reads), reqs(writes), wdata],
        expected: vec![rd, vec![Beat::new(0); writes.len()]],
        memory: Some(MemoryVectors { initial, expected: Some(expected) }),
        ..Default::default()
    };
    let random = DramOptions {
        ar_stall_prob: 0.25,
        aw_stall_prob: 0.25,
        w_stall_prob: 0.2,
        read_extra_prob: 0.2,
        read_extra_max: 15,
        write_extra_prob: 0.2,
        write_extra_max: 9,
        ..DramOptions::default()
    };
    // the bursts the adapter must issue, from the plain-Rust reference
    let coded = |v: &[(u64, u32)]| v.iter().map(|&(a, n)| (a, n - 1)).collect::<Vec<_>>();
    let (read_bursts, write_bursts) = (split_all(cfg, &coded(reads)).len() as u64, split_all(cfg, &coded(writes)).len() as u64);
    let mut caps = vec![];
    for (seed, idle, stall, dram) in [(1, 0.0, 0.0, DramOptions::default()), (2, 0.3, 0.3, random.clone()), (3, 0.1, 0.6, random)] {
        let o = BenchOptions { seed, idle, stall, max_cycles: 200_000, dram, ..BenchOptions::default() };
        let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &o);
        let what = format!("{} bits, seed {seed}", cfg.mem.data_width);
        assert!(matches!(ver.0, StreamOutcome::Pass { .. }), "{what}: {}", ver.0);
        assert_eq!(sim.0, ver.0, "{what}: the DSL simulator and Verilator disagree");
        assert_eq!(ica.0, ver.0, "{what}: Icarus and Verilator disagree");
        assert_eq!(sim.1.dram, ver.1.dram, "{what}");
        assert_eq!(ica.1.dram, ver.1.dram, "{what}");
        let c = &ver.1.dram.as_ref().unwrap().counters.ports[0];
        let (rb, wb): (u32, u32) = (reads.iter().map(|r| r.1).sum(), writes.iter().map(|w| w.1).sum());
        assert_eq!((c.read_beats, c.write_beats), (u64::from(rb), u64::from(wb)), "{what}");
        assert_eq!((c.read_bursts, c.write_bursts), (read_bursts, write_bursts), "{what}");
        caps.push(ver.1);
    }
    caps
}

#[test]
fn adapter_and_dram_agree_on_three_engines() {
    let cfg = AdapterConfig::default();
    let reads: &[(u64, u32)] = &[(0x0f80, 40), (0x0008, 1), (0x2000, 16), (0x2ff0, 2), (0x0100, 256), (0x1ff8, 17)];
    let writes: &[(u64, u32)] = &[(0x3fc0, 20), (0x4100, 64), (0x5000, 7), (0x3008, 1), (0x4ff0, 33)];
    let caps = closed_loop(&cfg, reads, writes);
    // bursts of at most 16 beats, none across a 4 KB page, worked out by
    // hand: 0xf80+40 is 16 (to 0x1000) + 16 + 8; 0x2ff0+2 ends at the page;
    // 0x1ff8+17 is 1 + 16
    for c in &caps {
        assert_eq!(c.dram.as_ref().unwrap().counters.ports[0].read_bursts, 3 + 1 + 1 + 1 + 16 + 2);
    }
}

#[test]
fn adapter_at_128_bits_and_dram_agree_on_three_engines() {
    // 16-byte beats: data beats of 130 (resp) and 144 (strb) bits in the bench
    let cfg = AdapterConfig { mem: MemConfig { addr_width: 32, data_width: 128, len_bits: 8 }, max_burst: 16, max_outstanding: 4 };
    let reads: &[(u64, u32)] = &[(0x0f00, 40), (0x0010, 1), (0x2000, 16), (0x2fe0, 2), (0x0100, 200)];
    let writes: &[(u64, u32)] = &[(0x3f80, 20), (0x4100, 64), (0x5000, 7), (0x4fe0, 33)];
    closed_loop(&cfg, reads, writes);
}
