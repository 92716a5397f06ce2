//! Property: random legal traffic (random valid and ready timing, W beats
//! ahead of or behind their AW, any options) never trips a rule, every read
//! returns what a plain byte array updated in serve order holds, and the
//! final image equals that array.

mod common;

use common::drive;
use proptest::prelude::*;
use slamhdl_dram::{Dram, DramOptions, MasterOut, MemImage};

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn chance(&mut self, p: f64) -> bool {
        ((self.next() >> 11) as f64 / (1u64 << 53) as f64) < p
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

#[derive(Clone)]
struct Burst {
    addr: u64,
    beats: u32,
    data: Vec<[u64; 2]>,
    strb: Vec<u16>,
}

/// One port's random master.
struct Master {
    rng: Rng,
    p_valid: f64,
    p_ready: f64,
    reads: Vec<Burst>,
    writes: Vec<Burst>,
    ar_next: usize,
    ar_on: bool,
    aw_next: usize,
    aw_on: bool,
    w_next: usize,
    w_beat: u32,
    w_on: bool,
    r_next: usize,
    r_beat: usize,
    got: Vec<Vec<[u64; 2]>>,
    aw_cycle: Vec<u64>,
    wlast_cycle: Vec<u64>,
    ar_cycle: Vec<u64>,
    b_count: usize,
    out: MasterOut,
}

fn burst(rng: &mut Rng, mem: u64, db: u64, mask: [u64; 2], strb_mask: u16) -> Burst {
    let mut beats = 1 + rng.below(16) as u32;
    let addr = rng.below(mem / db) * db;
    // Stay inside the memory and the 4 KB page.
    let page_end = (addr | 0xfff) + 1;
    let room = ((page_end.min(mem) - addr) / db) as u32;
    beats = beats.min(room);
    let data = (0..beats)
        .map(|_| [rng.next() & mask[0], rng.next() & mask[1]])
        .collect();
    let strb = (0..beats)
        .map(|_| {
            if rng.chance(0.5) {
                strb_mask
            } else {
                rng.next() as u16 & strb_mask
            }
        })
        .collect();
    Burst {
        addr,
        beats,
        data,
        strb,
    }
}

impl Master {
    /// The outputs of this cycle, then the state after its handshakes.
    fn cycle(&mut self, c: u64, s: &slamhdl_dram::SlaveOut, axsize: u8) -> MasterOut {
        let m = &mut self.out;
        if !self.ar_on && self.ar_next < self.reads.len() && self.rng.chance(self.p_valid) {
            let b = &self.reads[self.ar_next];
            self.ar_on = true;
            m.araddr = b.addr;
            m.arlen = (b.beats - 1) as u8;
            m.arsize = axsize;
            m.arburst = 1;
            m.arcache = self.rng.next() as u8 & 0xf;
        }
        if !self.aw_on && self.aw_next < self.writes.len() && self.rng.chance(self.p_valid) {
            let b = &self.writes[self.aw_next];
            self.aw_on = true;
            m.awaddr = b.addr;
            m.awlen = (b.beats - 1) as u8;
            m.awsize = axsize;
            m.awburst = 1;
            m.awprot = self.rng.next() as u8 & 7;
        }
        if !self.w_on && self.w_next < self.writes.len() && self.rng.chance(self.p_valid) {
            let b = &self.writes[self.w_next];
            self.w_on = true;
            m.wdata = b.data[self.w_beat as usize];
            m.wstrb = b.strb[self.w_beat as usize];
            m.wlast = u8::from(self.w_beat + 1 == b.beats);
        }
        m.arvalid = u8::from(self.ar_on);
        m.awvalid = u8::from(self.aw_on);
        m.wvalid = u8::from(self.w_on);
        m.rready = u8::from(self.rng.chance(self.p_ready));
        m.bready = u8::from(self.rng.chance(self.p_ready));
        let out = *m;
        if self.ar_on && s.arready == 1 {
            self.ar_on = false;
            self.ar_cycle.push(c);
            self.ar_next += 1;
        }
        if self.aw_on && s.awready == 1 {
            self.aw_on = false;
            self.aw_cycle.push(c);
            self.aw_next += 1;
        }
        if self.w_on && s.wready == 1 {
            self.w_on = false;
            self.w_beat += 1;
            if self.w_beat == self.writes[self.w_next].beats {
                self.wlast_cycle.push(c);
                self.w_next += 1;
                self.w_beat = 0;
            }
        }
        if s.rvalid == 1 && out.rready == 1 {
            assert!(self.r_next < self.ar_cycle.len(), "an R beat before its AR");
            self.got[self.r_next].push(s.rdata);
            self.r_beat += 1;
            assert_eq!(
                s.rlast == 1,
                self.r_beat as u32 == self.reads[self.r_next].beats
            );
            if s.rlast == 1 {
                self.r_next += 1;
                self.r_beat = 0;
            }
        }
        if s.bvalid == 1 && out.bready == 1 {
            self.b_count += 1;
        }
        out
    }

    fn done(&self) -> bool {
        self.r_next == self.reads.len() && self.b_count == self.writes.len()
    }
}

fn run_case(seed: u64, ports: usize, dw: u32, stalls: bool, spc: u32, block: u64, limit: u32) {
    let mut rng = Rng(seed);
    let mem = 8192u64;
    let db = u64::from(dw / 8);
    let mask = match dw {
        32 => [0xffff_ffff, 0],
        64 => [u64::MAX, 0],
        _ => [u64::MAX, u64::MAX],
    };
    let strb_mask = ((1u32 << db) - 1) as u16;
    let p = |rng: &mut Rng| {
        if stalls {
            rng.below(60) as f64 / 100.0
        } else {
            0.0
        }
    };
    let opts = DramOptions {
        ports,
        data_width: dw,
        seed: rng.next(),
        slots_per_cycle: spc,
        block_bytes: block.max(db),
        max_outstanding_reads: limit,
        max_outstanding_writes: limit,
        read_latency: rng.below(50),
        write_latency: rng.below(30),
        ar_stall_prob: p(&mut rng),
        aw_stall_prob: p(&mut rng),
        w_stall_prob: p(&mut rng),
        read_extra_prob: p(&mut rng),
        read_extra_max: 1 + rng.below(20),
        write_extra_prob: p(&mut rng),
        write_extra_max: 1 + rng.below(20),
        ..Default::default()
    };
    let mut img = MemImage::zeroed(0, mem as usize);
    for b in &mut img.bytes {
        *b = rng.next() as u8;
    }
    let initial = img.clone();
    let mut masters: Vec<Master> = (0..ports)
        .map(|_| {
            let nr = rng.below(12) as usize;
            let nw = rng.below(12) as usize;
            let reads: Vec<Burst> = (0..nr)
                .map(|_| burst(&mut rng, mem, db, mask, strb_mask))
                .collect();
            let writes = (0..nw)
                .map(|_| burst(&mut rng, mem, db, mask, strb_mask))
                .collect();
            Master {
                rng: Rng(rng.next()),
                p_valid: 0.2 + rng.below(80) as f64 / 100.0,
                p_ready: 0.2 + rng.below(80) as f64 / 100.0,
                got: vec![Vec::new(); reads.len()],
                reads,
                writes,
                ar_next: 0,
                ar_on: false,
                aw_next: 0,
                aw_on: false,
                w_next: 0,
                w_beat: 0,
                w_on: false,
                r_next: 0,
                r_beat: 0,
                aw_cycle: Vec::new(),
                wlast_cycle: Vec::new(),
                ar_cycle: Vec::new(),
                b_count: 0,
                out: MasterOut::default(),
            }
        })
        .collect();
    let mut d = Dram::new(opts.clone(), img).unwrap();
    let axsize = opts.axsize();
    let mut n = 0;
    while !masters.iter().all(|m| m.done()) {
        n += 1;
        assert!(n < 20_000, "the traffic did not finish");
        drive(&mut d, 1, |c, p, s| masters[p].cycle(c, s, axsize))
            .unwrap_or_else(|v| panic!("{v}"));
    }
    assert!(d.quiescent());
    // The reference: requests in serve order (join cycle, port, reads
    // before writes) applied to a plain byte array.
    let mut events = Vec::new();
    for (p, m) in masters.iter().enumerate() {
        for (i, &c) in m.ar_cycle.iter().enumerate() {
            events.push((c, p, 0, i));
        }
        for i in 0..m.writes.len() {
            events.push((m.aw_cycle[i].max(m.wlast_cycle[i]), p, 1, i));
        }
    }
    events.sort();
    let mut reference = initial.bytes.clone();
    for (_, p, kind, i) in events {
        let m = &masters[p];
        if kind == 0 {
            let b = &m.reads[i];
            for (k, got) in m.got[i].iter().enumerate() {
                let a = (b.addr + k as u64 * db) as usize;
                let mut want = [0u8; 16];
                want[..db as usize].copy_from_slice(&reference[a..a + db as usize]);
                let want = [
                    u64::from_le_bytes(want[..8].try_into().unwrap()),
                    u64::from_le_bytes(want[8..].try_into().unwrap()),
                ];
                assert_eq!(*got, want, "port {p} read {i} beat {k} at {a:#x}");
            }
        } else {
            let b = &m.writes[i];
            for k in 0..b.beats as usize {
                let a = (b.addr + k as u64 * db) as usize;
                let mut bytes = [0u8; 16];
                bytes[..8].copy_from_slice(&b.data[k][0].to_le_bytes());
                bytes[8..].copy_from_slice(&b.data[k][1].to_le_bytes());
                for j in 0..db as usize {
                    if b.strb[k] >> j & 1 == 1 {
                        reference[a + j] = bytes[j];
                    }
                }
            }
        }
    }
    let want = MemImage {
        base: 0,
        bytes: reference,
    };
    if let Some(diff) = d.image().first_difference(&want) {
        panic!("{diff}");
    }
    let c = d.counters();
    for (p, m) in masters.iter().enumerate() {
        assert_eq!(c.ports[p].read_bursts as usize, m.reads.len());
        assert_eq!(c.ports[p].write_bursts as usize, m.writes.len());
        let beats: u32 = m.writes.iter().map(|b| b.beats).sum();
        assert_eq!(c.ports[p].write_beats, u64::from(beats));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_legal_traffic_matches_the_reference(
        seed in any::<u64>(),
        ports in 1usize..=4,
        dw in prop::sample::select(vec![32u32, 64, 128]),
        stalls in any::<bool>(),
        spc in 1u32..=2,
        block in prop::sample::select(vec![16u64, 32, 64]),
        limit in 1u32..=8,
    ) {
        run_case(seed, ports, dw, stalls, spc, block, limit);
    }
}
