//! The AXI4 adapter (`slamhdl_hdl::blocks::axi_adapter`) against the
//! plain-Rust reference of `slamhdl_verify::axi`:
//!
//! * the reference's burst split on examples and as properties (every beat
//!   once, in order, bursts of at most `max_burst` beats, none across 4 KB,
//!   each as long as the limits allow, the final flag on the last only);
//! * the stream bench of the DSL simulator, Verilator and Icarus (random
//!   idle cycles on every input, random back-pressure on every output,
//!   several seeds) on the test wrapper, for two configurations: every AR,
//!   AW, W, read-data and write-response beat as the reference says;
//! * a reactive AXI slave and block written here, run on the DSL simulator:
//!   the AXI source rules kept (a raised valid holds its payload until the
//!   handshake), at most `max_outstanding` bursts in flight per direction
//!   and the bound reached, no output depending on any input within a
//!   cycle, the transfers as the reference says; then the same inputs on
//!   Verilator and Icarus give the same outputs in every cycle.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_hdl::blocks::axi_adapter::AdapterConfig;
use slamhdl_hdl::blocks::mem_req::MemConfig;
use slamhdl_hdl::sim::Sim;
use slamhdl_verify::axi::{
    adapter_design, burst_tdata, data_tdata, random_scenario, reference, req_tdata, split, split_all, test_configs,
    vectors, Burst, Expected, Scenario,
};
use slamhdl_verify::dsl::three_engines;
use slamhdl_verify::streams::stream_three_engines;
use std::collections::{BTreeMap, VecDeque};

fn b(addr: u64, len: u32, fin: bool) -> Burst {
    Burst { addr, len, fin }
}

#[test]
fn the_reference_splits_at_4k_and_max_burst() {
    let d = AdapterConfig::default();
    // 3 beats of 8 bytes from 0xff8: one beat, then the next page
    assert_eq!(split(&d, 0xff8, 2), vec![b(0xff8, 0, false), b(0x1000, 1, true)]);
    // 40 beats from 0: 16 + 16 + 8
    assert_eq!(split(&d, 0, 39), vec![b(0, 15, false), b(0x80, 15, false), b(0x100, 7, true)]);
    // misaligned: the low bits are ignored
    assert_eq!(split(&d, 0x1003, 0), vec![b(0x1000, 0, true)]);
    // the top of the address space wraps to 0 in a new burst
    assert_eq!(split(&d, 0xffff_fff0, 3), vec![b(0xffff_fff0, 1, false), b(0, 1, true)]);
    // 256 beats from a page start: sixteen bursts of 16
    let s = split(&d, 0x2000, 255);
    assert_eq!(s.len(), 16);
    assert!(s.iter().all(|x| x.len == 15));
    // the small configuration: 32-bit data, bursts of up to 3
    let small = test_configs()[1];
    assert_eq!(split(&small, 0xff8, 4), vec![b(0xff8, 1, false), b(0x1000, 2, true)]);
    assert_eq!(split(&small, 0xfffff, 1), vec![b(0xffffc, 0, false), b(0, 0, true)]);
}

#[test]
fn the_reference_gives_one_write_response_per_request_with_any_error() {
    let cfg = AdapterConfig::default();
    // two requests: 20 beats (bursts 16 + 4), 1 beat
    let s = Scenario {
        writes: vec![(0, 19), (0x40, 0)],
        wdata: vec![(0..20).map(|i| (i, 0xff)).collect(), vec![(99, 0x0f)]],
        b: vec![2, 0, 0],
        ..Scenario::default()
    };
    let e = reference(&cfg, &s);
    assert_eq!(e.write_resp, vec![true, false]);
    assert_eq!(e.aw, vec![b(0, 15, false), b(0x80, 3, true), b(0x40, 0, true)]);
    let lasts: Vec<usize> = e.w.iter().enumerate().filter(|(_, w)| w.2).map(|(i, _)| i).collect();
    assert_eq!(lasts, vec![15, 19, 20]);
    // reads: last only at the request's end
    let s = Scenario {
        reads: vec![(0xff0, 3)],
        r: vec![vec![(1, 0), (2, 0)], vec![(3, 2), (4, 0)]],
        ..Scenario::default()
    };
    let e = reference(&cfg, &s);
    assert_eq!(e.read_data, vec![(1, 0, false), (2, 0, false), (3, 2, false), (4, 0, true)]);
}

proptest! {
    #[test]
    fn bursts_cover_the_request_in_order_within_the_limits(
        aw in prop_oneof![Just(12u32), Just(20u32), Just(32u32), Just(64u32)],
        dw in prop_oneof![Just(32u32), Just(64u32), Just(128u32)],
        max_burst in 1u32..=16,
        addr in any::<u64>(),
        len in 0u32..4096,
    ) {
        let cfg = AdapterConfig { mem: MemConfig { addr_width: aw, data_width: dw, len_bits: 12 }, max_burst, max_outstanding: 8 };
        let bytes = (dw / 8) as u64;
        let wrap = |a: u64| if aw == 64 { a } else { a & ((1u64 << aw) - 1) };
        let addr = wrap(addr);
        let s = split(&cfg, addr, len);
        let mut next = addr & !(bytes - 1);
        let mut beats = 0u64;
        for (i, x) in s.iter().enumerate() {
            prop_assert_eq!(x.addr, next);
            prop_assert!(x.len < max_burst);
            let end = x.addr + (x.len as u64 + 1) * bytes - 1;
            prop_assert_eq!(x.addr / 4096, end / 4096, "burst {:?} crosses 4 KB", x);
            prop_assert_eq!(x.fin, i + 1 == s.len());
            if !x.fin {
                // as long as the limits allow
                prop_assert!(x.len + 1 == max_burst || (end + 1).is_multiple_of(4096), "burst {:?} is short", x);
            }
            next = wrap(end.wrapping_add(1));
            beats += x.len as u64 + 1;
        }
        prop_assert_eq!(beats, len as u64 + 1);
    }
}

/// Idle and back-pressure settings of the stream-bench runs: none, light,
/// heavy, a nearly stuck output.
const RUNS: [(u64, f64, f64); 4] = [(1, 0.0, 0.0), (2, 0.3, 0.3), (3, 0.6, 0.7), (4, 0.05, 0.95)];

#[test]
fn the_adapter_matches_the_reference_on_three_engines() {
    for (i, cfg) in test_configs().iter().enumerate() {
        let td = adapter_design(cfg);
        for k in 0..2u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(100 + 10 * i as u64 + k);
            let s = random_scenario(cfg, &mut rng, 60, 60);
            let v = vectors(cfg, &s);
            let beats = |x: usize| v.expected[x].len();
            assert!(beats(3) > 500 && beats(2) > 500, "enough data: {} read, {} written", beats(3), beats(2));
            let runs: Vec<(u64, f64, f64)> = RUNS.iter().map(|&(seed, a, b)| (seed + 10 * k, a, b)).collect();
            let o = stream_three_engines(&td, &v, &runs);
            if i == 0 {
                // nothing stalled, R and B fed at once: one beat per cycle
                // on R and W (reads and writes in parallel)
                let slamhdl_cosim::StreamOutcome::Pass { first_in: Some(a), last_out: Some(z), .. } = o[0] else {
                    panic!("{}", o[0])
                };
                let most = beats(3).max(beats(2)) as u64;
                assert!(z - a <= most + 4, "{}: {most} beats in {} cycles", td.top(), z - a);
            }
        }
    }
}

/// A master that offers the next item with probability `p` and holds an
/// offered item until it is taken.
struct Master {
    items: VecDeque<u128>,
    p: f64,
    holding: bool,
}

impl Master {
    fn new(items: impl IntoIterator<Item = u128>) -> Master {
        Master { items: items.into_iter().collect(), p: 0.5, holding: false }
    }
    fn offer(&mut self, rng: &mut ChaCha8Rng) -> (bool, u128) {
        if !self.holding && !self.items.is_empty() && rng.gen_bool(self.p) {
            self.holding = true;
        }
        (self.holding, if self.holding { self.items[0] } else { 0 })
    }
    fn after(&mut self, taken: bool) {
        if self.holding && taken {
            self.items.pop_front();
            self.holding = false;
        }
    }
}

/// What a reactive run saw on the adapter's outputs.
#[derive(Default)]
struct Seen {
    out: Expected,
    max_reads: usize,
    max_writes: usize,
}

fn unpack_burst(cfg: &AdapterConfig, t: u128) -> Burst {
    let aw = cfg.mem.addr_width;
    Burst { addr: (t & ((1u128 << aw) - 1)) as u64, len: (t >> aw) as u32, fin: false }
}

fn unpack_data(cfg: &AdapterConfig, t: u128) -> (u128, u32) {
    let dw = cfg.mem.data_width;
    (t & ((1u128 << dw) - 1), (t >> dw) as u32)
}

/// Runs `s` on the DSL simulator with a block and an AXI slave written here
/// that react to the adapter (the slave answers a burst only after its AR,
/// or after its AW and all its W beats), checking the rules of the
/// [file doc](self) in every cycle. Returns the input rows, the outputs of
/// every cycle and what was seen.
#[allow(clippy::type_complexity)]
fn reactive_run(
    cfg: &AdapterConfig,
    s: &Scenario,
    seed: u64,
) -> (Vec<BTreeMap<String, u128>>, Vec<BTreeMap<String, u128>>, Seen) {
    let td = adapter_design(cfg);
    let mut sim = Sim::new(&td.design).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let ins: Vec<(String, slamhdl_hdl::sim::PortId)> =
        td.inputs.iter().map(|(n, _)| (n.clone(), sim.port(n).unwrap())).collect();
    let outs: Vec<(String, slamhdl_hdl::sim::PortId)> =
        td.outputs.iter().map(|(n, _)| (n.clone(), sim.port(n).unwrap())).collect();
    let widths: BTreeMap<String, u32> = td.inputs.iter().cloned().collect();
    let reset = sim.port("aresetn").unwrap();
    for (_, p) in &ins {
        sim.set(*p, 0);
    }
    sim.set(reset, 0);
    sim.step();
    sim.step();
    sim.set(reset, 1);

    let mut rd_req = Master::new(s.reads.iter().map(|&(a, l)| req_tdata(cfg, a, l)));
    let mut wr_req = Master::new(s.writes.iter().map(|&(a, l)| req_tdata(cfg, a, l)));
    let mut wr_data = Master::new(s.wdata.iter().flatten().map(|&(d, st)| data_tdata(cfg, d, st)));
    // the slave: R beats of accepted bursts, B of completed ones
    let mut r_bursts = s.r.iter();
    let mut r_beats = Master::new([]);
    let mut b_resps = s.b.iter();
    let mut b_out = Master::new([]);
    let (mut aw_count, mut w_bursts, mut b_given) = (0usize, 0usize, 0usize);
    let (mut reads_out, mut writes_out) = (0usize, 0usize);
    let mut prev: Option<BTreeMap<String, u128>> = None;
    let mut seen = Seen::default();
    let (mut rows, mut outputs) = (vec![], vec![]);
    let want = reference(cfg, s);
    let total = want.ar.len() + want.aw.len() + want.w.len() + want.read_data.len() + want.write_resp.len();
    let mut c = 0usize;
    while seen.out.ar.len()
        + seen.out.aw.len()
        + seen.out.w.len()
        + seen.out.read_data.len()
        + seen.out.write_resp.len()
        < total
    {
        assert!(c < 200_000, "seed {seed}: no progress");
        let phase = [0.2, 0.9, 0.6, 0.05][(c / 300) % 4];
        let slow = [0.9, 0.1, 0.5, 0.7][(c / 400) % 4];
        for m in [&mut rd_req, &mut wr_req, &mut wr_data] {
            m.p = phase;
        }
        r_beats.p = 1.0 - slow;
        b_out.p = 1.0 - slow;
        let mut row = BTreeMap::new();
        for (n, m) in [("rd_req", &mut rd_req), ("wr_req", &mut wr_req), ("wr_data", &mut wr_data)] {
            let (v, d) = m.offer(&mut rng);
            row.insert(format!("s_axis_{n}_tvalid"), v as u128);
            row.insert(format!("s_axis_{n}_tdata"), d);
        }
        let (rv, rt) = r_beats.offer(&mut rng);
        row.insert("s_axis_r_tvalid".into(), rv as u128);
        row.insert("s_axis_r_tdata".into(), rt >> 1);
        row.insert("s_axis_r_tlast".into(), rt & 1);
        let (bv, bt) = b_out.offer(&mut rng);
        row.insert("s_axis_b_tvalid".into(), bv as u128);
        row.insert("s_axis_b_tdata".into(), bt);
        for (n, p) in [("ar", slow), ("aw", slow), ("w", 0.5), ("rd_data", phase), ("wr_resp", phase)] {
            row.insert(format!("m_axis_{n}_tready"), rng.gen_bool(1.0 - p * 0.8) as u128);
        }
        for (n, p) in &ins {
            sim.set(*p, row[n]);
        }
        let o: BTreeMap<String, u128> = outs.iter().map(|(n, p)| (n.clone(), sim.get(*p))).collect();
        // no output depends on an input within the cycle
        for (n, p) in &ins {
            let w = widths[n];
            sim.set(*p, rng.gen::<u128>() & if w == 128 { u128::MAX } else { (1 << w) - 1 });
        }
        for (n, p) in &outs {
            assert_eq!(sim.get(*p), o[n], "seed {seed} cycle {c}: output `{n}` follows the inputs");
        }
        for (n, p) in &ins {
            sim.set(*p, row[n]);
        }
        // the AXI source rules: a valid that was not taken holds its payload
        if let Some(pv) = &prev {
            for ch in ["ar", "aw", "w"] {
                let k = |x: &str| format!("m_axis_{ch}_{x}");
                if pv[&k("tvalid")] == 1 && pv[&k("tready")] == 0 {
                    assert_eq!(o[&k("tvalid")], 1, "seed {seed} cycle {c}: {ch} valid dropped");
                    assert_eq!(o[&k("tdata")], pv[&k("tdata")], "seed {seed} cycle {c}: {ch} payload changed");
                    if ch == "w" {
                        assert_eq!(o[&k("tlast")], pv[&k("tlast")], "seed {seed} cycle {c}: wlast changed");
                    }
                }
            }
        }
        let fire = |ch: &str, input: bool| {
            let (v, r) = if input {
                (row[&format!("s_axis_{ch}_tvalid")], o[&format!("s_axis_{ch}_tready")])
            } else {
                (o[&format!("m_axis_{ch}_tvalid")], row[&format!("m_axis_{ch}_tready")])
            };
            v == 1 && r == 1
        };
        rd_req.after(fire("rd_req", true));
        wr_req.after(fire("wr_req", true));
        wr_data.after(fire("wr_data", true));
        if fire("r", true) {
            reads_out -= (row["s_axis_r_tlast"] == 1) as usize;
        }
        r_beats.after(fire("r", true));
        b_out.after(fire("b", true));
        if fire("b", true) {
            writes_out -= 1;
        }
        if fire("ar", false) {
            let x = unpack_burst(cfg, o["m_axis_ar_tdata"]);
            let beats = r_bursts.next().expect("an AR beyond the scenario's bursts");
            assert_eq!(beats.len(), x.len as usize + 1, "seed {seed} cycle {c}: AR {x:?} is not the reference's");
            for (i, &(d, resp)) in beats.iter().enumerate() {
                r_beats.items.push_back(data_tdata(cfg, d, resp) << 1 | (i == x.len as usize) as u128);
            }
            seen.out.ar.push(x);
            reads_out += 1;
        }
        if fire("aw", false) {
            seen.out.aw.push(unpack_burst(cfg, o["m_axis_aw_tdata"]));
            aw_count += 1;
            writes_out += 1;
        }
        if fire("w", false) {
            let (d, st) = unpack_data(cfg, o["m_axis_w_tdata"]);
            let last = o["m_axis_w_tlast"] == 1;
            seen.out.w.push((d, st, last));
            w_bursts += last as usize;
        }
        while b_given < aw_count.min(w_bursts) {
            b_out.items.push_back(*b_resps.next().expect("a B beyond the scenario's bursts") as u128);
            b_given += 1;
        }
        if fire("rd_data", false) {
            let (d, resp) = unpack_data(cfg, o["m_axis_rd_data_tdata"]);
            seen.out.read_data.push((d, resp, o["m_axis_rd_data_tlast"] == 1));
        }
        if fire("wr_resp", false) {
            seen.out.write_resp.push(o["m_axis_wr_resp_tdata"] == 1);
        }
        assert!(
            reads_out <= cfg.max_outstanding as usize,
            "seed {seed} cycle {c}: {reads_out} read bursts outstanding"
        );
        assert!(
            writes_out <= cfg.max_outstanding as usize,
            "seed {seed} cycle {c}: {writes_out} write bursts outstanding"
        );
        seen.max_reads = seen.max_reads.max(reads_out);
        seen.max_writes = seen.max_writes.max(writes_out);
        let mut p = o.clone();
        for ch in ["ar", "aw", "w"] {
            p.insert(format!("m_axis_{ch}_tready"), row[&format!("m_axis_{ch}_tready")]);
        }
        prev = Some(p);
        rows.push(row);
        outputs.push(o);
        sim.step();
        c += 1;
    }
    // the AR fields carry no final flag: compare without it
    let strip = |v: &[Burst]| v.iter().map(|x| Burst { fin: false, ..*x }).collect::<Vec<_>>();
    assert_eq!(strip(&seen.out.ar), strip(&want.ar), "seed {seed}: AR");
    assert_eq!(strip(&seen.out.aw), strip(&want.aw), "seed {seed}: AW");
    assert_eq!(seen.out.w, want.w, "seed {seed}: W");
    assert_eq!(seen.out.read_data, want.read_data, "seed {seed}: read data");
    assert_eq!(seen.out.write_resp, want.write_resp, "seed {seed}: write responses");
    (rows, outputs, seen)
}

#[test]
fn a_reactive_slave_sees_the_axi_rules_kept_and_the_outstanding_bound() {
    for (i, cfg) in test_configs().iter().enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(7 + i as u64);
        let s = random_scenario(cfg, &mut rng, 40, 40);
        assert_eq!(split_all(cfg, &s.reads).len(), s.r.len());
        let (rows, outputs, seen) = reactive_run(cfg, &s, 21 + i as u64);
        let n = cfg.max_outstanding as usize;
        assert_eq!((seen.max_reads, seen.max_writes), (n, n), "the bound is reached in both directions");
        // the same inputs on Verilator and Icarus give the same outputs
        let td = adapter_design(cfg);
        let mut cycle = outputs.into_iter();
        let compared = three_engines(&td, &rows, |_| cycle.next().unwrap());
        assert_eq!(compared, (rows.len() * td.outputs.len()) as u64);
    }
}

/// Yosys `synth_xilinx` of the adapter with its real bundle (default
/// configuration): no block RAM, no DSP, no latch; the burst information in
/// distributed RAM; flip-flops within the count of its registers (the five
/// skid buffers, two each of AR/AW {addr, len}, W {data, strb, last}, R
/// {data, resp, last}, B {resp} with their valid flags; the splitters; the
/// FIFOs' pointers, counts and read registers; the W beat counter and the
/// write error).
#[test]
fn the_adapter_in_yosys_is_registers_and_distributed_ram() {
    use slamhdl_verify::axi::bundle_design;
    let td = bundle_design(&AdapterConfig::default());
    let top = td.top();
    let r = slamhdl_verify::dsl::yosys(&td);
    println!("{top}: {}", r.to_json());
    assert_eq!((r.ramb36e1, r.ramb18e1, r.dsp48e1, r.latches), (0, 0, 0, 0), "{top}");
    assert!(r.lutram > 0, "{top}: the burst information is in distributed RAM");
    let skids = 2 * (2 * (32 + 8) + (64 + 8 + 1) + (64 + 2 + 1) + 2) + 5 * 2;
    let splitters = 2 * (1 + 32 + 8);
    let fifos = 3 * (3 * 4 + 1 + 4);
    let bound = skids + splitters + fifos + 4 + 1;
    assert!(r.ff <= bound, "{top}: {} flip-flops, at most {bound}", r.ff);
    // measured: 546 flip-flops, 806 LUT sites (Yosys 0.23; mostly the skid
    // buffers' muxes), 3 distributed-RAM cells, 39 CARRY4
    assert!(r.lut_total <= 900, "{top}: {} LUT sites", r.lut_total);
}

#[test]
fn burst_tdata_packs_addr_then_len() {
    let cfg = AdapterConfig::default();
    assert_eq!(burst_tdata(&cfg, &b(0x1234, 5, true)), 0x1234 | 5 << 32);
}

/// With every output ready and every input offering at once, the cycles of
/// the module doc's latencies on the DSL simulator: a read request taken in
/// cycle 0 has its bursts on AR in cycles 2 and 3; an R beat taken in cycle
/// t is read data in cycle t + 1; a write request taken in cycle 0 has its
/// AW in cycle 2, its write data taken from cycle 3 (when the burst's
/// length has passed its FIFO) and on W one cycle after it is taken; a B
/// response taken in cycle t is the write response in cycle t + 1.
#[test]
fn latencies_without_stalls_are_as_documented() {
    let cfg = AdapterConfig::default();
    let td = adapter_design(&cfg);
    let mut sim = Sim::new(&td.design).unwrap();
    for (n, _) in &td.inputs {
        sim.set_by_name(n, 0).unwrap();
    }
    sim.set_by_name("aresetn", 0).unwrap();
    sim.step();
    sim.step();
    sim.set_by_name("aresetn", 1).unwrap();
    for n in ["ar", "aw", "w", "rd_data", "wr_resp"] {
        sim.set_by_name(&format!("m_axis_{n}_tready"), 1).unwrap();
    }
    // 21 beats from 0x100: bursts of 16 and 5; one write beat at 0x2000
    let mut log: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    let (mut r_sent, mut b_sent, mut wd_sent) = (0, false, false);
    for c in 0..40usize {
        let g = |sim: &mut Sim, n: &str| sim.get_by_name(n).unwrap();
        sim.set_by_name("s_axis_rd_req_tvalid", (c == 0) as u128).unwrap();
        sim.set_by_name("s_axis_rd_req_tdata", req_tdata(&cfg, 0x100, 20)).unwrap();
        sim.set_by_name("s_axis_wr_req_tvalid", (c == 0) as u128).unwrap();
        sim.set_by_name("s_axis_wr_req_tdata", req_tdata(&cfg, 0x2000, 0)).unwrap();
        sim.set_by_name("s_axis_wr_data_tvalid", !wd_sent as u128).unwrap();
        sim.set_by_name("s_axis_wr_data_tdata", data_tdata(&cfg, 7, 0xff)).unwrap();
        // R beats of the first burst from cycle 8, B from cycle 10
        let r_on = (8..24).contains(&c) && r_sent < 16;
        sim.set_by_name("s_axis_r_tvalid", r_on as u128).unwrap();
        sim.set_by_name("s_axis_r_tlast", (r_sent == 15) as u128).unwrap();
        let b_on = c >= 10 && !b_sent;
        sim.set_by_name("s_axis_b_tvalid", b_on as u128).unwrap();
        if c == 0 {
            assert_eq!((g(&mut sim, "s_axis_rd_req_tready"), g(&mut sim, "s_axis_wr_req_tready")), (1, 1));
        }
        for (k, port) in [
            ("ar", "m_axis_ar_tvalid"),
            ("aw", "m_axis_aw_tvalid"),
            ("w", "m_axis_w_tvalid"),
            ("rd_data", "m_axis_rd_data_tvalid"),
            ("wr_resp", "m_axis_wr_resp_tvalid"),
        ] {
            if g(&mut sim, port) == 1 {
                log.entry(k).or_default().push(c);
            }
        }
        if r_on && g(&mut sim, "s_axis_r_tready") == 1 {
            log.entry("r_taken").or_default().push(c);
            r_sent += 1;
        }
        if b_on && g(&mut sim, "s_axis_b_tready") == 1 {
            log.entry("b_taken").or_default().push(c);
            b_sent = true;
        }
        if !wd_sent && g(&mut sim, "s_axis_wr_data_tready") == 1 {
            log.entry("wd_taken").or_default().push(c);
            wd_sent = true;
        }
        sim.step();
    }
    assert_eq!(log["ar"], vec![2, 3]);
    assert_eq!(log["aw"], vec![2]);
    assert_eq!(log["wd_taken"], vec![3]);
    assert_eq!(log["w"], vec![4]);
    let shifted: Vec<usize> = log["r_taken"].iter().map(|c| c + 1).collect();
    assert_eq!(log["rd_data"], shifted);
    assert_eq!(log["b_taken"], vec![10]);
    assert_eq!(log["wr_resp"], vec![11]);
}
