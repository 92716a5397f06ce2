//! The double buffer (`slamhdl_hdl::blocks::pingpong`): a plain-Rust
//! reference of its behaviour and the test design that the three engines run.
//!
//! The reference ([`PingPongModel`]) is written from the block's documented
//! rules, not from its RTL: two banks, frames filled in the producer's bank
//! in order, handed over at their `last` item, the producer stalled while
//! its bank is held, the excess of a frame longer than `depth` dropped with
//! a sticky overflow. [`expected_output`] runs it with the test design's
//! consumer (each frame read forward, then backward).
//!
//! The test design ([`pingpong_design`]) fills frames from `s_axis_in`
//! (fields `x`: u12 and `q`: sQ3.5, `tuser`, `tlast`) and, on the consumer
//! side, reads each held frame twice, forward then backward, streaming the
//! items out of `m_axis_out` (same fields, `tuser` of the item, `tlast` at
//! the end of each pass) before releasing it. Reads are issued only with a
//! free place in a four-entry output FIFO (reads in flight counted), so the
//! output's back-pressure stalls the reads, never loses data. The sticky
//! `overflow` and `lost` (an item read while the FIFO was full, which the
//! credits exclude) are outputs (the bench's final status).

use crate::dsl::TestDesign;
use crate::streams::out_port;
use slamhdl_hdl::blocks::fifo::fifo;
use slamhdl_hdl::blocks::pingpong::pingpong;
use slamhdl_hdl::blocks::stream::{stream_in, Field, Stream};
use slamhdl_hdl::ir::MemStyle;
use slamhdl_hdl::{mux, ModuleBuilder, Ty, Val};
use std::collections::BTreeMap;

/// The double buffer as its documentation states it: which bank each side
/// holds, what each bank holds, the stall rule.
#[derive(Clone, Debug)]
pub struct PingPongModel {
    depth: usize,
    /// Items of each bank (the frame being filled, or the one held).
    banks: [Vec<u128>; 2],
    /// The bank holds a complete frame not yet released.
    full: [bool; 2],
    wr_bank: usize,
    rd_bank: usize,
    overflow: bool,
}

impl PingPongModel {
    /// Two empty banks of `depth` items; both sides on bank 0.
    pub fn new(depth: usize) -> PingPongModel {
        assert!(depth >= 1);
        PingPongModel { depth, banks: [vec![], vec![]], full: [false; 2], wr_bank: 0, rd_bank: 0, overflow: false }
    }
    /// The producer's ready: its bank is free.
    pub fn in_ready(&self) -> bool {
        !self.full[self.wr_bank]
    }
    /// Offer an item (`last` ending its frame): `false` (nothing happens)
    /// when the producer stalls; else the item is written, or dropped past
    /// `depth` items with the overflow set, and `last` hands the bank over.
    pub fn push(&mut self, item: u128, last: bool) -> bool {
        if !self.in_ready() {
            return false;
        }
        let b = &mut self.banks[self.wr_bank];
        if b.len() < self.depth {
            b.push(item);
        } else {
            self.overflow = true;
        }
        if last {
            self.full[self.wr_bank] = true;
            self.wr_bank ^= 1;
        }
        true
    }
    /// The frame held by the consumer side, if any (`frame_valid`, and its
    /// items: `frame_len` is their number).
    pub fn frame(&self) -> Option<&[u128]> {
        self.full[self.rd_bank].then(|| self.banks[self.rd_bank].as_slice())
    }
    /// Release the held frame (ignored without one).
    pub fn release(&mut self) {
        if self.full[self.rd_bank] {
            self.full[self.rd_bank] = false;
            self.banks[self.rd_bank].clear();
            self.rd_bank ^= 1;
        }
    }
    /// The banks that hold no frame.
    pub fn free_banks(&self) -> Vec<usize> {
        (0..2).filter(|&b| !self.full[b]).collect()
    }
    /// The producer's and the consumer's banks.
    pub fn banks(&self) -> (usize, usize) {
        (self.wr_bank, self.rd_bank)
    }
    /// Some frame had more than `depth` items.
    pub fn overflow(&self) -> bool {
        self.overflow
    }
}

/// The output of [`pingpong_stream_design`] (the block's sequential
/// read-out) for input frames: each frame once, as the reference buffer
/// holds it, `last` on its final item; and the final overflow.
pub fn expected_read_out(frames: &[Vec<u128>], depth: usize) -> (Vec<(u128, bool)>, bool) {
    let mut m = PingPongModel::new(depth);
    let mut out = vec![];
    let consume = |m: &mut PingPongModel, out: &mut Vec<(u128, bool)>| {
        let f = m.frame().expect("a held frame").to_vec();
        out.extend(f.iter().enumerate().map(|(i, &v)| (v, i + 1 == f.len())));
        m.release();
    };
    for f in frames {
        for (i, &v) in f.iter().enumerate() {
            while !m.push(v, i + 1 == f.len()) {
                consume(&mut m, &mut out);
            }
        }
    }
    while m.frame().is_some() {
        consume(&mut m, &mut out);
    }
    (out, m.overflow())
}

/// The test design's output for input frames (items, the last of each
/// frame ending it): each frame as the reference buffer holds it, read
/// forward then backward, as `(item, last)` with `last` at each pass's end;
/// and the final overflow. The consumer takes a frame whenever the producer
/// stalls and at the end, so the order does not depend on timing.
pub fn expected_output(frames: &[Vec<u128>], depth: usize) -> (Vec<(u128, bool)>, bool) {
    let mut m = PingPongModel::new(depth);
    let mut out = vec![];
    let consume = |m: &mut PingPongModel, out: &mut Vec<(u128, bool)>| {
        let f = m.frame().expect("a held frame").to_vec();
        let n = f.len();
        out.extend(f.iter().enumerate().map(|(i, &v)| (v, i + 1 == n)));
        out.extend(f.iter().rev().enumerate().map(|(i, &v)| (v, i + 1 == n)));
        m.release();
    };
    for f in frames {
        for (i, &v) in f.iter().enumerate() {
            let last = i + 1 == f.len();
            while !m.push(v, last) {
                consume(&mut m, &mut out);
            }
        }
    }
    while m.frame().is_some() {
        consume(&mut m, &mut out);
    }
    (out, m.overflow())
}

/// Places of the test design's output FIFO.
const OUT_FIFO: u32 = 4;

fn style_tag(style: MemStyle) -> &'static str {
    match style {
        MemStyle::Block => "bram",
        MemStyle::Distributed => "lutram",
        MemStyle::Auto => "auto",
    }
}

/// The test design (see the [module doc](self)): a double buffer of
/// `depth` items in `style` memory read with latency `latency`.
pub fn pingpong_design(depth: u32, style: MemStyle, latency: u32) -> TestDesign {
    let mut m = ModuleBuilder::new(&format!("pingpong{depth}_{}_l{latency}", style_tag(style)));
    let fields = [Field::new("x", Ty::u(12)), Field::new("q", Ty::sq(3, 5))];
    let s = stream_in(&mut m, "in", &fields, true, true).into_stream();
    let pp = pingpong(&mut m, "pp", depth, style, latency, s);
    let one = Val::uint(1, 1);
    let len = pp.frame_len.clone();
    let iw = 32 - (2 * depth).leading_zeros();
    let aw = pp.read_addr.ty().width;
    // i counts the reads of the held frame: 0 .. len - 1 forward, then
    // len .. 2 len - 1 at addresses len - 1 down to 0
    let i = m.reg("rd_i", Ty::u(iw), Some(0));
    let in_flight = m.reg("in_flight", Ty::u(3), Some(0));
    let occupancy = m.wire("out_occupancy", Ty::u(3));
    let credit = (&in_flight.q() + &occupancy.v()).lt(&Val::uint(3, OUT_FIFO as u128));
    let issue = m.name("issue", &(&pp.frame_valid & &credit));
    let next_i = &i.q() + &one;
    let forward = i.q().lt(&len);
    let back = (&len.shl(1) - &next_i).bits(0, aw);
    let addr = mux(&forward, &i.q().bits(0, aw), &back);
    let fin = next_i.equals(&len.shl(1));
    let end_pass = &next_i.equals(&len) | &fin;
    m.assign(&pp.read_enable, &issue);
    m.assign(&pp.read_addr, &addr);
    m.assign(&pp.release, &(&issue & &fin));
    m.set_next(&i, &mux(&fin, &Val::uint(iw, 0), &next_i.bits(0, iw)));
    m.set_enable(&i, &issue);
    let mut last = &issue & &end_pass;
    for k in 0..latency {
        last = m.register(&format!("rd_last{k}"), &last, None, Some(0));
    }
    let up = mux(&issue, &(&in_flight.q() + &one).bits(0, 3), &in_flight.q());
    let next_flight = mux(&pp.read_valid, &(&up - &one).bits(0, 3), &up);
    m.set_next(&in_flight, &next_flight);
    let named: Vec<(&str, Val)> = pp.read_data.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let (rd, rd_ready) = Stream::new(&mut m, "rd", &pp.read_valid, &named, pp.read_user.as_ref(), Some(&last));
    // the credits guarantee a place for every item read: `lost` (sticky)
    // would show one arriving at a full FIFO
    let lost = m.reg("lost_q", Ty::bit(), Some(0));
    m.set_next(&lost, &Val::bool(true));
    m.set_enable(&lost, &(&pp.read_valid & &!rd_ready));
    let f = fifo(&mut m, "out_q", OUT_FIFO, MemStyle::Distributed, rd);
    m.assign(&occupancy, &f.occupancy);
    m.output_val("overflow", &pp.overflow);
    m.output_val("lost", &lost.q());
    out_port(&mut m, "out", f.out);
    TestDesign::new(m)
}

/// The block's sequential read-out ([`PingPong::read_out`]) between
/// `s_axis_in` and `m_axis_out` (the fields and flags of
/// [`pingpong_design`]), `overflow` as an output.
///
/// [`PingPong::read_out`]: slamhdl_hdl::blocks::pingpong::PingPong::read_out
pub fn pingpong_stream_design(depth: u32, style: MemStyle, latency: u32) -> TestDesign {
    let mut m = ModuleBuilder::new(&format!("pingpong_seq{depth}_{}_l{latency}", style_tag(style)));
    let fields = [Field::new("x", Ty::u(12)), Field::new("q", Ty::sq(3, 5))];
    let s = stream_in(&mut m, "in", &fields, true, true).into_stream();
    let pp = pingpong(&mut m, "pp", depth, style, latency, s);
    m.output_val("overflow", &pp.overflow);
    let out = pp.read_out(&mut m, "seq");
    out_port(&mut m, "out", out);
    TestDesign::new(m)
}

/// The test designs of the suite: depth 1, 5 and 64, block and distributed
/// RAM, read latency 1 and 2.
pub fn pingpong_designs() -> Vec<(u32, MemStyle, u32)> {
    vec![
        (1, MemStyle::Distributed, 1),
        (1, MemStyle::Block, 2),
        (5, MemStyle::Block, 1),
        (5, MemStyle::Distributed, 2),
        (64, MemStyle::Block, 2),
        (64, MemStyle::Distributed, 1),
    ]
}

/// A double buffer of `depth` words of `width` bits in `style` memory read
/// with latency `latency`, whose consumer side is the top's ports
/// (`read_enable`, `read_addr`, `frame_release` in; `frame_valid`,
/// `frame_len`, `read_valid`, `read_data` (0 while `read_valid` is 0),
/// `overflow`, `s_axis_in_tready` out), for the per-cycle check and the
/// Yosys count.
pub fn pingpong_ports_design(depth: u32, width: u32, style: MemStyle, latency: u32) -> TestDesign {
    let mut m = ModuleBuilder::new(&format!("pingpong_ports{depth}x{width}_{}_l{latency}", style_tag(style)));
    let s = stream_in(&mut m, "in", &[Field::new("d", Ty::u(width))], false, true).into_stream();
    let pp = pingpong(&mut m, "pp", depth, style, latency, s);
    let en = m.input("read_enable", Ty::bit());
    let addr = m.input("read_addr", pp.read_addr.ty());
    let release = m.input("frame_release", Ty::bit());
    m.assign(&pp.read_enable, &en);
    m.assign(&pp.read_addr, &addr);
    m.assign(&pp.release, &release);
    m.output_val("frame_valid", &pp.frame_valid);
    m.output_val("frame_len", &pp.frame_len);
    m.output_val("read_valid", &pp.read_valid);
    let d = &pp.read_data[0].1;
    m.output_val("read_data", &mux(&pp.read_valid, d, &Val::uint(width, 0)));
    m.output_val("overflow", &pp.overflow);
    TestDesign::new(m)
}

/// The double buffer cycle by cycle, as its documentation states it, for
/// [`pingpong_ports_design`]: the outputs of a cycle from the state, then
/// the clock edge.
#[derive(Clone, Debug)]
pub struct PingPongCycleModel {
    depth: u32,
    aw: u32,
    latency: usize,
    mem: Vec<u128>,
    wr_bank: usize,
    wr_count: u32,
    rd_bank: usize,
    full: [bool; 2],
    len: [u32; 2],
    overflow: bool,
    /// Reads in the memory's pipeline (oldest last): `Some(item)` when valid.
    reads: Vec<Option<u128>>,
}

impl PingPongCycleModel {
    /// After reset, for a buffer of `depth` items read with `latency`.
    pub fn new(depth: u32, latency: u32) -> PingPongCycleModel {
        let aw = slamhdl_hdl::module::addr_bits(depth);
        PingPongCycleModel {
            depth,
            aw,
            latency: latency as usize,
            mem: vec![0; 2 << aw],
            wr_bank: 0,
            wr_count: 0,
            rd_bank: 0,
            full: [false; 2],
            len: [0; 2],
            overflow: false,
            reads: vec![None; latency as usize],
        }
    }
    /// The consumer's frame length, when it holds one.
    pub fn frame_len(&self) -> Option<u32> {
        self.full[self.rd_bank].then_some(self.len[self.rd_bank])
    }
    /// This cycle's outputs for the inputs `r` (by port name), then the edge.
    pub fn cycle(&mut self, r: &BTreeMap<String, u128>) -> BTreeMap<String, u128> {
        let ready = !self.full[self.wr_bank];
        let fv = self.full[self.rd_bank];
        let out = self.reads[self.latency - 1];
        let o: BTreeMap<String, u128> = [
            ("s_axis_in_tready", ready as u128),
            ("frame_valid", fv as u128),
            ("frame_len", self.len[self.rd_bank] as u128),
            ("read_valid", out.is_some() as u128),
            ("read_data", out.unwrap_or(0)),
            ("overflow", self.overflow as u128),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        // the edge: the read first (read-first memory), then the write
        let read = (r["read_enable"] == 1 && fv).then(|| self.mem[(self.rd_bank << self.aw) | r["read_addr"] as usize]);
        self.reads.insert(0, read);
        self.reads.truncate(self.latency);
        if r["s_axis_in_tvalid"] == 1 && ready {
            let room = self.wr_count < self.depth;
            if room {
                self.mem[(self.wr_bank << self.aw) | self.wr_count as usize] = r["s_axis_in_tdata"];
                self.wr_count += 1;
            } else {
                self.overflow = true;
            }
            if r["s_axis_in_tlast"] == 1 {
                self.full[self.wr_bank] = true;
                self.len[self.wr_bank] = self.wr_count;
                self.wr_bank ^= 1;
                self.wr_count = 0;
            }
        }
        if r["frame_release"] == 1 && fv {
            self.full[self.rd_bank] = false;
            self.rd_bank ^= 1;
        }
        o
    }
}

/// Every test design of the double buffer (for the lint checks).
pub fn all_designs() -> Vec<TestDesign> {
    let mut v: Vec<TestDesign> = pingpong_designs().into_iter().map(|(d, s, l)| pingpong_design(d, s, l)).collect();
    v.push(pingpong_stream_design(5, MemStyle::Block, 2));
    v.push(pingpong_stream_design(1, MemStyle::Distributed, 1));
    v.push(pingpong_ports_design(1024, 32, MemStyle::Block, 2));
    v.push(pingpong_ports_design(5, 8, MemStyle::Distributed, 1));
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_handed_over_in_order_and_the_producer_stalls_on_a_held_bank() {
        let mut m = PingPongModel::new(3);
        assert!(m.in_ready() && m.frame().is_none());
        assert!(m.push(1, false) && m.push(2, true));
        // bank 0 handed over, the producer goes on in bank 1
        assert_eq!(m.frame(), Some(&[1, 2][..]));
        assert_eq!(m.banks(), (1, 0));
        assert_eq!(m.free_banks(), vec![1]);
        assert!(m.push(3, true));
        // both full: the producer stalls, nothing changes
        assert!(!m.in_ready() && !m.push(4, true));
        assert_eq!(m.free_banks(), Vec::<usize>::new());
        assert_eq!(m.frame(), Some(&[1, 2][..]));
        m.release();
        assert_eq!(m.frame(), Some(&[3][..]));
        assert_eq!(m.banks(), (0, 1));
        assert!(m.push(4, true));
        m.release();
        assert_eq!(m.frame(), Some(&[4][..]));
        m.release();
        assert!(m.frame().is_none());
        m.release(); // ignored
        assert_eq!(m.free_banks(), vec![0, 1]);
        assert!(!m.overflow());
    }

    #[test]
    fn a_frame_longer_than_depth_keeps_its_first_items_and_sets_overflow() {
        let mut m = PingPongModel::new(2);
        for (v, l) in [(1, false), (2, false), (3, false), (4, true)] {
            assert!(m.push(v, l));
        }
        assert_eq!(m.frame(), Some(&[1, 2][..]));
        assert!(m.overflow());
        let mut d1 = PingPongModel::new(1);
        assert!(d1.push(7, true) && d1.push(8, false) && d1.push(9, true));
        assert_eq!(d1.frame(), Some(&[7][..]));
        d1.release();
        assert_eq!(d1.frame(), Some(&[8][..]));
        assert!(d1.overflow());
    }

    #[test]
    fn expected_output_reads_each_frame_forward_then_backward() {
        let (out, ov) = expected_output(&[vec![1, 2, 3], vec![4], vec![5, 6]], 3);
        let want = [(1, false), (2, false), (3, true), (3, false), (2, false), (1, true), (4, true), (4, true)];
        assert_eq!(&out[..8], &want);
        assert_eq!(&out[8..], &[(5, false), (6, true), (6, false), (5, true)]);
        assert!(!ov);
        let (out, ov) = expected_output(&[vec![1, 2, 3]], 2);
        assert_eq!(out, vec![(1, false), (2, true), (2, false), (1, true)]);
        assert!(ov);
    }
}
