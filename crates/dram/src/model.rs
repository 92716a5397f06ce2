//! `Dram`: the closed-loop model, with a Moore-style cycle interface.
//!
//! # The per-cycle calling order (every engine)
//!
//! Cycle `c` is the time between two rising edges; cycle 0 ends at the first
//! `clock` call. An engine may start calling `clock` during the design's
//! reset or after it, but all engines must start at the same cycle for their
//! cycle numbers to agree; during reset the design's VALIDs must be low (and,
//! on Icarus, not X: rule R10). Each cycle, an engine:
//!
//! 1. sets the design's slave-side inputs of every port from
//!    `outputs(port)` (a function of the model's state only, so there is no
//!    combinational path from the design's outputs to these inputs);
//! 2. evaluates the design (its combinational logic settles);
//! 3. reads the design's AXI outputs of every port into a `MasterOut`;
//! 4. calls `clock(&masters)` (one `MasterOut` per port, port 0 first):
//!    a handshake happens on a channel when its VALID and READY are both
//!    high, READY being the value `outputs` gave in step 1; the model checks
//!    the rules, takes the handshakes, serves its DDR slots and advances to
//!    cycle `c + 1`;
//! 5. clocks the design (its registers take the same handshakes).
//!
//! # Timing rules
//!
//! * T1 `arready` is high unless the port has `max_outstanding_reads` reads
//!   outstanding (from the AR handshake to the handshake of its last R
//!   beat) or the cycle's random AR stall is drawn (`ar_stall_prob`).
//! * T2 `awready` is high unless the port has `max_outstanding_writes`
//!   writes outstanding (from the AW handshake to the B handshake) or the
//!   AW stall is drawn. `wready` is high unless the W stall is drawn, or the
//!   beat would start a new W burst while `max_outstanding_writes` W bursts
//!   are already waiting for their AW.
//! * T3 A request joins the queue in the cycle of its last handshake: a read
//!   at its AR handshake, a write when it has both its AW and its last W
//!   beat. The queue is ordered by that cycle, then by port index, then
//!   reads before writes. A request that joins in cycle `c` can be served
//!   from cycle `c + 1`.
//! * T4 Each cycle the DDR serves `slots_per_cycle` (1) blocks from the head
//!   of the queue: the head request's next block, in address order. A burst
//!   needs one slot for each distinct `block_bytes`-aligned (32-byte) block
//!   it touches; the head stays at the head until its last block is served.
//! * T5 A read samples memory, and a write updates it (bytes whose `wstrb`
//!   bit is set), when its block is served. So a request sees every write
//!   ahead of it in the queue, and AXI's ordering promises hold.
//! * T6 The first R beat of a read is valid from cycle
//!   `max(AR handshake + read_latency + extra, S + 1)`, `S` being the cycle
//!   its last block was served; its other beats follow one per cycle while
//!   `rready` is high, and the next read of the port starts no earlier than
//!   the cycle after the previous read's last beat. R beats of a port come in
//!   AR order; `rresp` is always OKAY.
//! * T7 B of a write is valid from cycle
//!   `max(last W beat + write_latency + extra, S + 1)`; Bs of a port come in
//!   AW order; `bresp` is always OKAY.
//! * T8 `extra` is 0, or with probability `read_extra_prob`
//!   (`write_extra_prob`) uniform in `1..=read_extra_max`
//!   (`write_extra_max`); it is drawn when the read (write) joins the queue.
//!   The stalls of cycle `c` are drawn at the end of cycle `c - 1` (at `new`
//!   for cycle 0). Every draw comes from a lane of its own per port, seeded
//!   from `seed` (`rng.rs`): the same seed and the same master give the same
//!   cycles on every engine.
//!
//! Rule violations (`check.rs`) stop the model: the first is kept and every
//! later `clock` returns it again.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::check::{check_hold, check_request, AddrReq, Limits, Rule, Violation};
use crate::counters::{Counters, PortCounters};
use crate::image::{Difference, MemImage};
use crate::options::DramOptions;
use crate::rng::{Lane, SplitMix};
use crate::signals::{bit, bytes_to_words, words_to_bytes, Channel, MasterOut, SlaveOut};
use crate::DramError;

struct ReadBurst {
    id: u64,
    beats: u32,
    ar_cycle: u64,
    extra: u64,
    data: Vec<[u64; 2]>,
    /// The beat valid from cycle, once the last block is served.
    first_beat: Option<u64>,
    next_beat: u32,
}

/// The oldest write burst of `q` that `open` accepts (one still missing
/// its AW, or its WLAST), or a new empty one at the back.
fn wburst(q: &mut VecDeque<WBurst>, open: impl Fn(&WBurst) -> bool) -> &mut WBurst {
    let i = match q.iter().position(open) {
        Some(i) => i,
        None => {
            q.push_back(WBurst { aw: None, beats: Vec::new(), last_cycle: None });
            q.len() - 1
        }
    };
    &mut q[i]
}

struct WBurst {
    aw: Option<AddrReq>,
    beats: Vec<([u64; 2], u16)>,
    last_cycle: Option<u64>,
}

struct WriteWait {
    id: u64,
    last_w: u64,
    extra: u64,
    b_cycle: Option<u64>,
}

enum Kind {
    Read,
    Write(Vec<([u64; 2], u16)>),
}

struct Request {
    id: u64,
    port: usize,
    kind: Kind,
    addr: u64,
    beats: u32,
    first_block: u64,
    nblocks: u64,
    next_block: u64,
}

struct Port {
    prev_m: MasterOut,
    prev_s: SlaveOut,
    ar_stall: bool,
    aw_stall: bool,
    w_stall: bool,
    ar_lane: SplitMix,
    aw_lane: SplitMix,
    w_lane: SplitMix,
    read_extra: SplitMix,
    write_extra: SplitMix,
    reads: VecDeque<ReadBurst>,
    wbursts: VecDeque<WBurst>,
    bq: VecDeque<WriteWait>,
    counters: PortCounters,
}

/// The DRAM model (module doc).
pub struct Dram {
    opts: DramOptions,
    mem: MemImage,
    cycle: u64,
    ports: Vec<Port>,
    queue: VecDeque<Request>,
    slots_used: u64,
    max_queue: u64,
    violation: Option<Violation>,
    next_id: u64,
}

/// The outcome of a run, as written to the result JSON (crate doc).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunResult {
    /// No violation, and the final image equals the expected one if given.
    pub ok: bool,
    pub cycles: u64,
    pub violation: Option<ViolationJson>,
    /// `None` when no expected image was given.
    pub image: Option<ImageCheck>,
    pub counters: Counters,
}

/// A violation in the result JSON.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ViolationJson {
    pub cycle: u64,
    pub port: usize,
    pub channel: String,
    pub rule: String,
    pub rule_number: u32,
    pub detail: String,
    /// The `Display` of the violation.
    pub message: String,
}

/// The final image against the expected one.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ImageCheck {
    pub equal: bool,
    pub first_difference: Option<DifferenceJson>,
    /// The `Display` of the difference, or "equal".
    pub message: String,
}

/// A difference in the result JSON; a value is `null` outside that image.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DifferenceJson {
    pub address: u64,
    pub got: Option<u8>,
    pub expected: Option<u8>,
}

impl From<&Violation> for ViolationJson {
    fn from(v: &Violation) -> Self {
        ViolationJson {
            cycle: v.cycle,
            port: v.port,
            channel: v.channel.name().to_string(),
            rule: v.rule.name().to_string(),
            rule_number: v.rule.number(),
            detail: v.detail.clone(),
            message: v.to_string(),
        }
    }
}

fn ar_of(m: &MasterOut) -> AddrReq {
    AddrReq {
        addr: m.araddr,
        len: m.arlen,
        size: m.arsize,
        burst: m.arburst,
        cache: m.arcache,
        prot: m.arprot,
    }
}

fn aw_of(m: &MasterOut) -> AddrReq {
    AddrReq {
        addr: m.awaddr,
        len: m.awlen,
        size: m.awsize,
        burst: m.awburst,
        cache: m.awcache,
        prot: m.awprot,
    }
}

impl Dram {
    /// A model serving `image` (the memory: its base and size) with `opts`
    /// (validated here).
    pub fn new(opts: DramOptions, image: MemImage) -> Result<Self, DramError> {
        opts.validate()?;
        if image.bytes.is_empty() {
            return Err(DramError::Image("the memory image is empty".into()));
        }
        let seed = opts.seed;
        let ports = (0..opts.ports)
            .map(|p| Port {
                prev_m: MasterOut::default(),
                prev_s: SlaveOut::default(),
                ar_stall: false,
                aw_stall: false,
                w_stall: false,
                ar_lane: SplitMix::new(seed, p, Lane::ArStall),
                aw_lane: SplitMix::new(seed, p, Lane::AwStall),
                w_lane: SplitMix::new(seed, p, Lane::WStall),
                read_extra: SplitMix::new(seed, p, Lane::ReadExtra),
                write_extra: SplitMix::new(seed, p, Lane::WriteExtra),
                reads: VecDeque::new(),
                wbursts: VecDeque::new(),
                bq: VecDeque::new(),
                counters: PortCounters::default(),
            })
            .collect();
        let mut d = Dram {
            opts,
            mem: image,
            cycle: 0,
            ports,
            queue: VecDeque::new(),
            slots_used: 0,
            max_queue: 0,
            violation: None,
            next_id: 0,
        };
        d.draw_stalls();
        Ok(d)
    }

    pub fn options(&self) -> &DramOptions {
        &self.opts
    }

    /// Number of ports.
    pub fn ports(&self) -> usize {
        self.opts.ports
    }

    /// The current cycle: the number of `clock` calls so far.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    /// The memory as it is now.
    pub fn image(&self) -> &MemImage {
        &self.mem
    }

    /// The final memory.
    pub fn into_image(self) -> MemImage {
        self.mem
    }

    /// The first violation, if any.
    pub fn violation(&self) -> Option<&Violation> {
        self.violation.as_ref()
    }

    /// Records a violation found outside the model (the VPI tasks' R10);
    /// the first one is kept.
    pub fn fail(&mut self, v: Violation) {
        if self.violation.is_none() {
            self.violation = Some(v);
        }
    }

    /// Whether nothing is in flight: no request queued, no R beat or B
    /// owed, no W beat waiting for its AW, on any port.
    pub fn quiescent(&self) -> bool {
        self.queue.is_empty()
            && self
                .ports
                .iter()
                .all(|p| p.reads.is_empty() && p.wbursts.is_empty() && p.bq.is_empty())
    }

    /// The counters so far (`counters.rs`).
    pub fn counters(&self) -> Counters {
        Counters {
            cycles: self.cycle,
            slots_used: self.slots_used,
            slots_idle: self.cycle * u64::from(self.opts.slots_per_cycle) - self.slots_used,
            max_queue: self.max_queue,
            ports: self.ports.iter().map(|p| p.counters.clone()).collect(),
        }
    }

    /// The result of the run so far, with the final image compared with
    /// `expected` if given.
    pub fn result(&self, expected: Option<&MemImage>) -> RunResult {
        let image = expected.map(|e| {
            let d: Option<Difference> = self.mem.first_difference(e);
            ImageCheck {
                equal: d.is_none(),
                first_difference: d.map(|d| DifferenceJson {
                    address: d.address,
                    got: d.got,
                    expected: d.expected,
                }),
                message: d.map_or_else(|| "equal".to_string(), |d| d.to_string()),
            }
        });
        RunResult {
            ok: self.violation.is_none() && image.as_ref().is_none_or_equal(),
            cycles: self.cycle,
            violation: self.violation.as_ref().map(ViolationJson::from),
            image,
            counters: self.counters(),
        }
    }

    fn outstanding_writes(p: &Port) -> usize {
        p.wbursts.iter().filter(|b| b.aw.is_some()).count() + p.bq.len()
    }

    /// What the model drives on `port` in the current cycle (a function of
    /// its state only). Panics if `port >= ports()`.
    pub fn outputs(&self, port: usize) -> SlaveOut {
        let p = &self.ports[port];
        let o = &self.opts;
        let mut s = SlaveOut {
            arready: u8::from(!p.ar_stall && p.reads.len() < o.max_outstanding_reads as usize),
            awready: u8::from(
                !p.aw_stall && Self::outstanding_writes(p) < o.max_outstanding_writes as usize,
            ),
            ..SlaveOut::default()
        };
        let open = p.wbursts.iter().any(|b| b.last_cycle.is_none());
        let ahead = p.wbursts.iter().filter(|b| b.aw.is_none()).count();
        s.wready = u8::from(!p.w_stall && (open || ahead < o.max_outstanding_writes as usize));
        if let Some(r) = p.reads.front() {
            if r.first_beat.is_some_and(|f| self.cycle >= f) {
                s.rvalid = 1;
                s.rdata = r.data[r.next_beat as usize];
                s.rlast = u8::from(r.next_beat + 1 == r.beats);
            }
        }
        if let Some(b) = p.bq.front() {
            if b.b_cycle.is_some_and(|f| self.cycle >= f) {
                s.bvalid = 1;
            }
        }
        s
    }

    /// The master's outputs with the bits beyond the data width cleared.
    fn sanitize(&self, m: &MasterOut) -> MasterOut {
        let mut m = *m;
        match self.opts.data_width {
            32 => {
                m.wdata = [m.wdata[0] & 0xffff_ffff, 0];
                m.wstrb &= 0xf;
            }
            64 => {
                m.wdata[1] = 0;
                m.wstrb &= 0xff;
            }
            _ => {}
        }
        m
    }

    /// One cycle (module doc, step 4): `masters[p]` is what port `p`'s
    /// master drives just before the rising edge. Panics if `masters.len()`
    /// is not `ports()`.
    pub fn clock(&mut self, masters: &[MasterOut]) -> Result<(), Violation> {
        if let Some(v) = &self.violation {
            return Err(v.clone());
        }
        assert_eq!(
            masters.len(),
            self.opts.ports,
            "Dram::clock: one MasterOut per port"
        );
        let c = self.cycle;
        let mut joined = Vec::new();
        for (p, m) in masters.iter().enumerate() {
            let s = self.outputs(p);
            let m = self.sanitize(m);
            if let Err(v) = self.port_cycle(p, &s, &m, &mut joined) {
                self.violation = Some(v.clone());
                return Err(v);
            }
        }
        self.serve(c);
        self.queue.extend(joined);
        self.max_queue = self.max_queue.max(self.queue.len() as u64);
        self.cycle += 1;
        self.draw_stalls();
        Ok(())
    }

    fn draw_stalls(&mut self) {
        let o = &self.opts;
        for p in &mut self.ports {
            p.ar_stall = p.ar_lane.chance(o.ar_stall_prob);
            p.aw_stall = p.aw_lane.chance(o.aw_stall_prob);
            p.w_stall = p.w_lane.chance(o.w_stall_prob);
        }
    }

    fn limits(&self) -> Limits {
        Limits {
            axsize: self.opts.axsize(),
            data_bytes: self.opts.data_bytes(),
            max_burst: self.opts.max_burst,
            mem_base: self.mem.base,
            mem_end: self.mem.end(),
        }
    }

    fn request(&mut self, port: usize, kind: Kind, r: &AddrReq) -> Request {
        let db = self.opts.data_bytes();
        let bb = self.opts.block_bytes;
        let beats = u32::from(r.len) + 1;
        let first_block = r.addr / bb;
        let last_block = (r.addr + u64::from(beats) * db - 1) / bb;
        self.next_id += 1;
        Request {
            id: self.next_id,
            port,
            kind,
            addr: r.addr,
            beats,
            first_block,
            nblocks: last_block - first_block + 1,
            next_block: 0,
        }
    }

    fn port_cycle(
        &mut self,
        port: usize,
        s: &SlaveOut,
        m: &MasterOut,
        joined: &mut Vec<Request>,
    ) -> Result<(), Violation> {
        let c = self.cycle;
        let viol = |channel: Channel, (rule, detail): (Rule, String)| Violation {
            cycle: c,
            port,
            channel,
            rule,
            detail,
        };
        let limits = self.limits();
        let o = self.opts.clone();
        let db = o.data_bytes();
        {
            let p = &self.ports[port];
            let (pm, ps) = (&p.prev_m, &p.prev_s);
            if let Some(e) = check_hold(
                "ar",
                bit(pm.arvalid),
                bit(ps.arready),
                &ar_of(pm),
                bit(m.arvalid),
                &ar_of(m),
            ) {
                return Err(viol(Channel::Ar, e));
            }
            if let Some(e) = check_hold(
                "aw",
                bit(pm.awvalid),
                bit(ps.awready),
                &aw_of(pm),
                bit(m.awvalid),
                &aw_of(m),
            ) {
                return Err(viol(Channel::Aw, e));
            }
            let w = |x: &MasterOut| (x.wdata, x.wstrb, bit(x.wlast));
            if let Some(e) = check_hold(
                "w",
                bit(pm.wvalid),
                bit(ps.wready),
                &w(pm),
                bit(m.wvalid),
                &w(m),
            ) {
                return Err(viol(Channel::W, e));
            }
        }
        let mut handshake = false;
        // AR
        if bit(m.arvalid) && bit(s.arready) {
            handshake = true;
            let r = ar_of(m);
            if let Some(e) = check_request("ar", &r, &limits) {
                return Err(viol(Channel::Ar, e));
            }
            let req = self.request(port, Kind::Read, &r);
            let p = &mut self.ports[port];
            let extra = p.read_extra.extra(o.read_extra_prob, o.read_extra_max);
            p.reads.push_back(ReadBurst {
                id: req.id,
                beats: req.beats,
                ar_cycle: c,
                extra,
                data: vec![[0; 2]; req.beats as usize],
                first_beat: None,
                next_beat: 0,
            });
            p.counters.read_bursts += 1;
            joined.push(req);
        }
        // AW
        if bit(m.awvalid) && bit(s.awready) {
            handshake = true;
            let r = aw_of(m);
            if let Some(e) = check_request("aw", &r, &limits) {
                return Err(viol(Channel::Aw, e));
            }
            let p = &mut self.ports[port];
            let len = usize::from(r.len) + 1;
            let b = wburst(&mut p.wbursts, |b| b.aw.is_none());
            b.aw = Some(r);
            let n = b.beats.len();
            match b.last_cycle {
                Some(lc) if n != len => {
                    return Err(viol(
                        Channel::W,
                        (
                            Rule::WLast,
                            format!(
                                "the W burst that came ahead of this AW has WLAST on beat {n} \
                                 (cycle {lc}), but awlen + 1 = {len}"
                            ),
                        ),
                    ))
                }
                None if n >= len => {
                    return Err(viol(
                        Channel::W,
                        (
                            Rule::WLast,
                            format!(
                                "the W burst that came ahead of this AW has {n} beats without \
                                 WLAST, but awlen + 1 = {len}"
                            ),
                        ),
                    ))
                }
                _ => {}
            }
        }
        // W
        if bit(m.wvalid) && bit(s.wready) {
            handshake = true;
            let p = &mut self.ports[port];
            let b = wburst(&mut p.wbursts, |b| b.last_cycle.is_none());
            b.beats.push((m.wdata, m.wstrb));
            let n = b.beats.len();
            let last = bit(m.wlast);
            let err = match b.aw {
                Some(aw) => {
                    let len = usize::from(aw.len) + 1;
                    if last && n != len {
                        Some(format!("WLAST on beat {n} of a {len}-beat burst"))
                    } else if !last && n == len {
                        Some(format!(
                            "no WLAST on beat {n}, the last of a {len}-beat burst"
                        ))
                    } else {
                        None
                    }
                }
                None if !last && n >= o.max_burst as usize => Some(format!(
                    "no WLAST on beat {n} (ahead of its AW), and max_burst = {}",
                    o.max_burst
                )),
                None => None,
            };
            if let Some(d) = err {
                return Err(viol(Channel::W, (Rule::WLast, d)));
            }
            if last {
                b.last_cycle = Some(c);
            }
            p.counters.write_beats += 1;
            p.counters.write_bytes += db;
        }
        // A write joins when it has its AW and its last W beat (only the
        // oldest burst can).
        let front_done = self.ports[port]
            .wbursts
            .front()
            .is_some_and(|b| b.aw.is_some() && b.last_cycle.is_some());
        if front_done {
            let b = self.ports[port].wbursts.pop_front().unwrap();
            let aw = b.aw.unwrap();
            let last_w = b.last_cycle.unwrap();
            let req = self.request(port, Kind::Write(b.beats), &aw);
            let p = &mut self.ports[port];
            let extra = p.write_extra.extra(o.write_extra_prob, o.write_extra_max);
            p.bq.push_back(WriteWait {
                id: req.id,
                last_w,
                extra,
                b_cycle: None,
            });
            p.counters.write_bursts += 1;
            joined.push(req);
        }
        let p = &mut self.ports[port];
        // R
        if bit(s.rvalid) && bit(m.rready) {
            handshake = true;
            let r = p.reads.front_mut().expect("rvalid without a read");
            if r.next_beat == 0 {
                let lat = c - r.ar_cycle;
                p.counters.read_latency_sum += lat;
                p.counters.read_latency_max = p.counters.read_latency_max.max(lat);
            }
            r.next_beat += 1;
            p.counters.read_beats += 1;
            p.counters.read_bytes += db;
            if r.next_beat == r.beats {
                p.reads.pop_front();
            }
        }
        // B
        if bit(s.bvalid) && bit(m.bready) {
            handshake = true;
            p.bq.pop_front();
        }
        if !handshake {
            p.counters.idle_cycles += 1;
        }
        p.prev_m = *m;
        p.prev_s = *s;
        Ok(())
    }

    fn serve(&mut self, c: u64) {
        let db = self.opts.data_bytes();
        let bb = self.opts.block_bytes;
        for _ in 0..self.opts.slots_per_cycle {
            let Some(r) = self.queue.front_mut() else {
                break;
            };
            let block = r.first_block + r.next_block;
            let (lo, hi) = (block * bb, (block + 1) * bb);
            let port = &mut self.ports[r.port];
            let beats_in = (0..r.beats).filter(|&i| {
                let a = r.addr + u64::from(i) * db;
                a >= lo && a < hi
            });
            match &r.kind {
                Kind::Read => {
                    let rb = port
                        .reads
                        .iter_mut()
                        .find(|x| x.id == r.id)
                        .expect("a queued read is outstanding");
                    let mut buf = [0u8; 16];
                    for i in beats_in {
                        self.mem
                            .read(r.addr + u64::from(i) * db, &mut buf[..db as usize]);
                        rb.data[i as usize] = bytes_to_words(&buf[..db as usize]);
                    }
                    port.counters.read_slots += 1;
                }
                Kind::Write(data) => {
                    for i in beats_in {
                        let (w, strb) = data[i as usize];
                        let bytes = words_to_bytes(w);
                        self.mem.write_strobed(
                            r.addr + u64::from(i) * db,
                            &bytes[..db as usize],
                            u64::from(strb),
                        );
                    }
                    port.counters.write_slots += 1;
                }
            }
            self.slots_used += 1;
            r.next_block += 1;
            if r.next_block == r.nblocks {
                let r = self.queue.pop_front().unwrap();
                let port = &mut self.ports[r.port];
                match r.kind {
                    Kind::Read => {
                        let rb = port.reads.iter_mut().find(|x| x.id == r.id).unwrap();
                        rb.first_beat =
                            Some((rb.ar_cycle + self.opts.read_latency + rb.extra).max(c + 1));
                    }
                    Kind::Write(_) => {
                        let w = port.bq.iter_mut().find(|x| x.id == r.id).unwrap();
                        w.b_cycle = Some((w.last_w + self.opts.write_latency + w.extra).max(c + 1));
                    }
                }
            }
        }
    }
}

trait NoneOrEqual {
    fn is_none_or_equal(&self) -> bool;
}

impl NoneOrEqual for Option<&ImageCheck> {
    /// No expected image, or the images are equal.
    fn is_none_or_equal(&self) -> bool {
        match self {
            Some(c) => c.equal,
            None => true,
        }
    }
}
