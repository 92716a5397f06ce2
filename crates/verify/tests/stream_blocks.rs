//! The stream blocks, each on its own: the DSL simulator, Verilator and
//! Icarus pass the same stream bench (random idle cycles on the inputs,
//! random back-pressure on the outputs, several seeds) against expected
//! beats computed here in plain Rust: the skid buffer, the FIFOs and the
//! pipeline stages pass every beat once and in order, the fork gives every
//! beat to every output once, the join pairs the k-th beats of its inputs.
//! Then per-cycle models written here (a queue, a round-robin rule) fix
//! what happens in every cycle: the FIFO's occupancy and readies, and the
//! arbiter's grant order, and the per-stage stalls of the pipeline, checked
//! on the three engines with reactive masters and slaves (a master holds its
//! beat until it is taken). On the DSL simulator, the input readies of the
//! skid buffer and the FIFO are shown not to depend on the output ready
//! within a cycle, nor the skid buffer's output on its input.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_cosim::{Beat, StreamOutcome, StreamVectors, Word};
use slamhdl_hdl::ir::MemStyle;
use slamhdl_verify::dsl::three_engines;
use slamhdl_verify::streams::{
    arbiter_design, fifo_design, fork_design, join_design, mac_design, skid_design, stream_three_engines, ARB_INPUTS,
    FORK_OUTPUTS,
};
use std::collections::{BTreeMap, VecDeque};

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
    let v = StreamVectors { inputs: vec![beats.clone()], expected: vec![beats], status: vec![], ..Default::default() };
    let o = stream_three_engines(&td, &v, &RUNS);
    // one beat per clock, one cycle of latency, when nothing stalls
    assert_eq!(no_stall_cycles(&o[0]), n as u64, "{}", o[0]);
}

#[test]
fn fifos_pass_every_beat_once_in_order_and_end_empty() {
    for (depth, style) in [(5, MemStyle::Distributed), (16, MemStyle::Block)] {
        let td = fifo_design(depth, style);
        let mut rng = ChaCha8Rng::seed_from_u64(depth as u64);
        let n = 500;
        let beats: Vec<Beat> = (0..n)
            .map(|_| {
                let x = rng.gen_range(0..4096u128);
                let q = rng.gen_range(0..256u128); // sQ3.5 raw, two's complement
                Beat::new(pack(&[(x, 12), (q, 8)])).with_tuser(rng.gen_bool(0.5)).with_tlast(rng.gen_bool(0.1))
            })
            .collect();
        let v = StreamVectors { inputs: vec![beats.clone()], expected: vec![beats], status: vec![Word::ZERO], ..Default::default() };
        let o = stream_three_engines(&td, &v, &RUNS);
        // latency 2 through an empty FIFO, then one beat per clock
        assert_eq!(no_stall_cycles(&o[0]), n as u64 + 1, "depth {depth}: {}", o[0]);
    }
}

#[test]
fn fork_gives_every_beat_to_every_output_once() {
    let td = fork_design();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let beats: Vec<Beat> = (0..400)
        .map(|_| Beat::new(pack(&[(rng.gen::<u128>(), 10), (rng.gen::<u128>(), 5)])).with_tuser(rng.gen_bool(0.4)))
        .collect();
    let v = StreamVectors { inputs: vec![beats.clone()], expected: vec![beats; FORK_OUTPUTS.len()], status: vec![], ..Default::default() };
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
    let v = StreamVectors { inputs: vec![a, b, c], expected: vec![out], status: vec![], ..Default::default() };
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
    let v = StreamVectors { inputs: vec![ins], expected: vec![outs], status: vec![], ..Default::default() };
    let o = stream_three_engines(&td, &v, &RUNS);
    // two stages: one beat per clock, latency 2
    assert_eq!(no_stall_cycles(&o[0]), n as u64 + 1, "{}", o[0]);
}

// ---------------------------------------------------------------------------
// Per-cycle models, with masters that hold a beat until it is taken

/// A master of one input stream: it presents its items in order, each after
/// a random number of idle cycles (chance `p` to present in a cycle), and
/// holds it until its handshake.
struct Master {
    items: VecDeque<u128>,
    presenting: bool,
    p: f64,
}

impl Master {
    fn new(items: Vec<u128>, p: f64) -> Master {
        Master { items: items.into(), presenting: false, p }
    }
    /// This cycle's valid and item (a random value when not valid).
    fn offer(&mut self, rng: &mut ChaCha8Rng) -> (bool, u128) {
        if !self.presenting && !self.items.is_empty() && rng.gen_bool(self.p) {
            self.presenting = true;
        }
        match (self.presenting, self.items.front()) {
            (true, Some(&v)) => (true, v),
            _ => (false, rng.gen()),
        }
    }
    fn after(&mut self, ready: bool) {
        if self.presenting && ready {
            self.items.pop_front();
            self.presenting = false;
        }
    }
}

/// The FIFO as a queue: `depth` beats at most, counting the one presented
/// at the output; a beat accepted at an edge reaches the output register at
/// the second edge after it.
struct FifoModel {
    depth: usize,
    mem: VecDeque<u128>,
    out: Option<u128>,
}

impl FifoModel {
    /// Outputs of this cycle (item: tdata in bits 0..20, tuser bit 20, tlast
    /// bit 21), then the clock edge.
    fn cycle(&mut self, r: &BTreeMap<String, u128>) -> BTreeMap<String, u128> {
        let occupancy = self.mem.len() + self.out.is_some() as usize;
        let in_ready = occupancy < self.depth;
        let item = self.out.unwrap_or(0);
        let o: BTreeMap<String, u128> = [
            ("s_axis_in_tready", in_ready as u128),
            ("m_axis_out_tvalid", self.out.is_some() as u128),
            ("m_axis_out_tdata", item & mask(20)),
            ("m_axis_out_tuser", (item >> 20) & 1),
            ("m_axis_out_tlast", (item >> 21) & 1),
            ("occupancy", occupancy as u128),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        let pop = self.out.is_some() && r["m_axis_out_tready"] == 1;
        let push = r["s_axis_in_tvalid"] == 1 && in_ready;
        if !self.mem.is_empty() && (self.out.is_none() || pop) {
            self.out = self.mem.pop_front();
        } else if pop {
            self.out = None;
        }
        if push {
            let it = r["s_axis_in_tdata"] | r["s_axis_in_tuser"] << 20 | r["s_axis_in_tlast"] << 21;
            self.mem.push_back(it);
        }
        o
    }
}

#[test]
fn fifo_occupancy_and_readies_follow_a_queue_every_cycle() {
    for (depth, style) in [(5usize, MemStyle::Distributed), (16, MemStyle::Block)] {
        let td = fifo_design(depth as u32, style);
        let mut rng = ChaCha8Rng::seed_from_u64(40 + depth as u64);
        let items: Vec<u128> = (0..2000).map(|_| rng.gen::<u128>() & mask(22)).collect();
        let mut master = Master::new(items.clone(), 0.5);
        let mut model = FifoModel { depth, mem: VecDeque::new(), out: None };
        let (mut rows, mut got, mut seen_full, mut seen_empty) = (vec![], vec![], false, false);
        // phases of (chance to present, chance of output ready): fill, drain, mixed
        let phases = [(0.9, 0.2), (0.2, 0.9), (0.6, 0.6), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0), (0.8, 0.5)];
        for c in 0..6000 {
            let (pin, pout) = phases[(c / 150) % phases.len()];
            master.p = pin;
            let (valid, item) = master.offer(&mut rng);
            let ready_out = rng.gen_bool(pout);
            let row: BTreeMap<String, u128> = [
                ("s_axis_in_tvalid", valid as u128),
                ("s_axis_in_tdata", item & mask(20)),
                ("s_axis_in_tuser", (item >> 20) & 1),
                ("s_axis_in_tlast", (item >> 21) & 1),
                ("m_axis_out_tready", ready_out as u128),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
            let o = model.cycle(&row);
            seen_full |= o["occupancy"] == depth as u128;
            seen_empty |= o["occupancy"] == 0 && c > 100;
            if o["m_axis_out_tvalid"] == 1 && ready_out {
                got.push(o["m_axis_out_tdata"] | o["m_axis_out_tuser"] << 20 | o["m_axis_out_tlast"] << 21);
            }
            master.after(o["s_axis_in_tready"] == 1);
            rows.push(row);
        }
        assert!(seen_full && seen_empty, "depth {depth}: the stimulus fills and empties the FIFO");
        assert!(got.len() > 1000 && got[..] == items[..got.len()], "depth {depth}: the model loses or reorders");
        let mut model = FifoModel { depth, mem: VecDeque::new(), out: None };
        let compared = three_engines(&td, &rows, |r| model.cycle(r));
        assert_eq!(compared, 6 * rows.len() as u64);
    }
}

/// The round-robin rule: the winner is the locked input while a beat waits
/// on the output, else the first valid input after the last winner.
struct ArbiterModel {
    last: usize,
    locked: Option<usize>,
}

impl ArbiterModel {
    fn cycle(&mut self, r: &BTreeMap<String, u128>) -> BTreeMap<String, u128> {
        let n = ARB_INPUTS.len();
        let valid = |i: usize| r[&format!("s_axis_{}_tvalid", ARB_INPUTS[i])] == 1;
        let winner = self.locked.or_else(|| (1..=n).map(|j| (self.last + j) % n).find(|&i| valid(i)));
        let out_ready = r["m_axis_out_tready"] == 1;
        let mut o = BTreeMap::new();
        let (tvalid, tdata, tlast) = match winner {
            Some(i) => {
                assert!(valid(i), "a master dropped a presented beat");
                let x = r[&format!("s_axis_{}_tdata", ARB_INPUTS[i])];
                (1, x | (i as u128) << 8, r[&format!("s_axis_{}_tlast", ARB_INPUTS[i])])
            }
            None => (0, 0, 0),
        };
        o.insert("m_axis_out_tvalid".to_string(), tvalid);
        o.insert("m_axis_out_tdata".to_string(), tdata);
        o.insert("m_axis_out_tlast".to_string(), tlast);
        for (i, name) in ARB_INPUTS.iter().enumerate() {
            let fire = winner == Some(i) && out_ready;
            o.insert(format!("s_axis_{name}_tready"), fire as u128);
        }
        match winner {
            Some(i) if out_ready => {
                self.last = i;
                self.locked = None;
            }
            Some(i) => self.locked = Some(i),
            None => self.locked = None,
        }
        o
    }
}

#[test]
fn arbiter_grants_in_round_robin_order_every_cycle() {
    let td = arbiter_design();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let per_input = 1500;
    // busy, medium and rare masters
    let chances = [0.95, 0.5, 0.15];
    let mut masters: Vec<Master> = chances
        .iter()
        .map(|&p| Master::new((0..per_input).map(|_| rng.gen_range(0..512u128)).collect(), p))
        .collect();
    let sent: Vec<Vec<u128>> = masters.iter().map(|m| m.items.iter().copied().collect()).collect();
    let mut model = ArbiterModel { last: ARB_INPUTS.len() - 1, locked: None };
    let (mut rows, mut order) = (vec![], vec![]);
    for _ in 0..5000 {
        let mut row = BTreeMap::new();
        for (m, name) in masters.iter_mut().zip(ARB_INPUTS) {
            let (valid, item) = m.offer(&mut rng);
            row.insert(format!("s_axis_{name}_tvalid"), valid as u128);
            row.insert(format!("s_axis_{name}_tdata"), item & 0xff);
            row.insert(format!("s_axis_{name}_tlast"), item >> 8 & 1);
        }
        let ready = rng.gen_bool(0.7);
        row.insert("m_axis_out_tready".to_string(), ready as u128);
        let valids: Vec<bool> = ARB_INPUTS.iter().map(|n| row[&format!("s_axis_{n}_tvalid")] == 1).collect();
        let o = model.cycle(&row);
        if o["m_axis_out_tvalid"] == 1 && ready {
            order.push(((o["m_axis_out_tdata"] >> 8) as usize, o["m_axis_out_tdata"] & 0xff | o["m_axis_out_tlast"] << 8, valids));
        }
        for (m, name) in masters.iter_mut().zip(ARB_INPUTS) {
            m.after(o[&format!("s_axis_{name}_tready")] == 1);
        }
        rows.push(row);
    }
    // every input's beats exactly once, in order; no starvation: an input
    // waiting when another is granted is served within the next n - 1 grants
    let mut next = [0usize; 3];
    for (src, item, _) in &order {
        assert_eq!(*item, sent[*src][next[*src]], "input {src}, beat {}", next[*src]);
        next[*src] += 1;
    }
    assert!(next.iter().all(|&k| k > 300), "every input is served often: {next:?}");
    for w in order.windows(ARB_INPUTS.len()) {
        let (first, waiting) = (w[0].0, &w[0].2);
        for (j, &v) in waiting.iter().enumerate() {
            if v && j != first {
                assert!(w[1..].iter().any(|g| g.0 == j), "input {j} waited through {} grants", ARB_INPUTS.len() - 1);
            }
        }
    }
    let mut model = ArbiterModel { last: ARB_INPUTS.len() - 1, locked: None };
    let compared = three_engines(&td, &rows, |r| model.cycle(r));
    assert_eq!(compared, 6 * rows.len() as u64);
}

/// The input's ready of the skid buffer and of the FIFO is the same with the
/// output's ready at 0 and at 1 (no combinational path), and the skid
/// buffer's output (valid, beat) is the same whatever its input presents, in
/// every cycle of a random run on the DSL simulator.
#[test]
fn skid_and_fifo_readies_are_registered() {
    use slamhdl_hdl::sim::Sim;
    for td in [skid_design(), fifo_design(5, MemStyle::Distributed)] {
        let top = td.top();
        let mut sim = Sim::new(&td.design).unwrap();
        let p = |sim: &Sim, n: &str| sim.port(n).unwrap();
        let (in_valid, in_data, in_ready) = (p(&sim, "s_axis_in_tvalid"), p(&sim, "s_axis_in_tdata"), p(&sim, "s_axis_in_tready"));
        let (out_valid, out_data, out_ready) = (p(&sim, "m_axis_out_tvalid"), p(&sim, "m_axis_out_tdata"), p(&sim, "m_axis_out_tready"));
        let reset = p(&sim, "aresetn");
        sim.set(reset, 0);
        sim.step();
        sim.set(reset, 1);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut stalled, mut full) = (0, 0);
        for c in 0..3000 {
            let stall = (c / 100) % 2 == 0;
            let (v, d, r) = (rng.gen_bool(0.7), rng.gen::<u128>() & mask(20), !stall && rng.gen_bool(0.8));
            sim.set(in_valid, v as u128);
            sim.set(in_data, d);
            sim.set(out_ready, 0);
            let ready0 = sim.get(in_ready);
            sim.set(out_ready, 1);
            let ready1 = sim.get(in_ready);
            assert_eq!(ready0, ready1, "{top}: cycle {c}: the input's ready follows the output's ready");
            full += (ready0 == 0) as u32;
            if top == "stream_skid" {
                let out = (sim.get(out_valid), sim.get(out_data));
                sim.set(in_valid, !v as u128);
                sim.set(in_data, !d & mask(20));
                assert_eq!((sim.get(out_valid), sim.get(out_data)), out, "{top}: cycle {c}: the output follows the input");
                sim.set(in_valid, v as u128);
                sim.set(in_data, d);
            }
            sim.set(out_ready, r as u128);
            stalled += (sim.get(out_valid) == 1 && !r) as u32;
            sim.step();
        }
        assert!(stalled > 100 && full > 100, "{top}: the run stalls ({stalled}) and fills the buffer ({full})");
    }
}

/// The two-stage pipeline of `mac_design` as two slots: a stage takes a beat
/// when it is empty or its beat leaves in the same cycle.
struct MacModel {
    s1: Option<(i64, i64, bool)>,
    s2: Option<(i64, bool)>,
}

impl MacModel {
    fn cycle(&mut self, r: &BTreeMap<String, u128>) -> BTreeMap<String, u128> {
        let out_ready = r["m_axis_out_tready"] == 1;
        let s2_ready = self.s2.is_none() || out_ready;
        let s1_ready = self.s1.is_none() || s2_ready;
        let (y, last) = self.s2.unwrap_or((0, false));
        let o: BTreeMap<String, u128> = [
            ("s_axis_in_tready", s1_ready as u128),
            ("m_axis_out_tvalid", self.s2.is_some() as u128),
            ("m_axis_out_tdata", y as u128 & mask(18)),
            ("m_axis_out_tlast", last as u128),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        if s2_ready {
            self.s2 = self.s1.map(|(p, c, l)| (p + c * 16, l));
        }
        if s1_ready {
            self.s1 = (r["s_axis_in_tvalid"] == 1).then(|| {
                let t = r["s_axis_in_tdata"];
                let (a, b, c) = (t as u8 as i8 as i64, (t >> 8) as u8 as i64, (t >> 16) as u8 as i8 as i64);
                (a * b, c, r["s_axis_in_tlast"] == 1)
            });
        }
        o
    }
}

/// The pipeline stalls stage by stage: with the output stalled, a bubble in
/// the first stage is still filled (the input is ready while the second
/// stage holds a beat), checked in every cycle on the three engines.
#[test]
fn pipeline_stages_stall_one_by_one_every_cycle() {
    let td = mac_design();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let items: Vec<u128> = (0..3000).map(|_| rng.gen::<u128>() & mask(25)).collect();
    let mut master = Master::new(items, 0.5);
    let mut model = MacModel { s1: None, s2: None };
    let (mut rows, mut bubble_filled) = (vec![], 0);
    for c in 0..5000 {
        master.p = [0.3, 0.9, 0.6][(c / 200) % 3];
        let (valid, item) = master.offer(&mut rng);
        let ready = rng.gen_bool([0.9, 0.3, 0.6, 0.1][(c / 150) % 4]);
        let row: BTreeMap<String, u128> = [
            ("s_axis_in_tvalid", valid as u128),
            ("s_axis_in_tdata", item & mask(24)),
            ("s_axis_in_tlast", (item >> 24) & 1),
            ("m_axis_out_tready", ready as u128),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        let (s1_empty, s2_full) = (model.s1.is_none(), model.s2.is_some());
        let o = model.cycle(&row);
        bubble_filled += (s1_empty && s2_full && !ready && valid && o["s_axis_in_tready"] == 1) as u32;
        master.after(o["s_axis_in_tready"] == 1);
        rows.push(row);
    }
    assert!(bubble_filled > 50, "the stimulus fills bubbles behind a stalled stage ({bubble_filled})");
    let mut model = MacModel { s1: None, s2: None };
    let compared = three_engines(&td, &rows, |r| model.cycle(r));
    assert_eq!(compared, 4 * rows.len() as u64);
}
