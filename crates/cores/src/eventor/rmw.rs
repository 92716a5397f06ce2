//! One memory port of Eventor's vote execute unit: the read-modify-write of
//! evicted cache lines into the DSI in DRAM, and its share of the DSI's
//! clearing, through an AXI4 master `m_axi_dsi<p>_*`
//! ([`slamhdl_hdl::blocks::axi_adapter`]: 64-bit data, INCR bursts of at
//! most 16 beats, 8 outstanding per direction).
//!
//! # Guarantee
//!
//! * **Read-modify-write.** An eviction `(block, counts)` reads the block's
//!   32 bytes (one 4-beat request at `base + 32 block`), adds each voxel's
//!   count to its score **saturating at 65,535** (`min(score + count,
//!   65535)`, the named narrowing `quantize(u16, Floor, Saturate)`), and
//!   writes the 32 bytes back (all strobes), the write request issued with
//!   the first beat of data.
//! * **No vote is lost to a hazard, whatever the latency.** Every
//!   read-modify-write in flight (from its read request to its write
//!   response) holds its block in the hazard window ([`WINDOW`] entries);
//!   an eviction of a block in the window waits until it has left (its
//!   write response came back), so the read of the second always sees the
//!   first's write. Evictions are taken in order (a waiting one blocks the
//!   ones behind it). A block always goes to the same port (the unit's
//!   dispatch), so one window per port suffices.
//! * **Clearing.** `clear_go` (a pulse, only while the port is idle) makes
//!   the port write zeros (16-beat requests, all strobes) over its chunks
//!   of the DSI: chunk `j` is bytes `base + 128 j ..` (the last one
//!   shorter when the DSI is not a multiple of 128 bytes), port `p` of `P`
//!   takes the chunks `j = p, p + P, ..`; `clearing` is high until every
//!   write response of them has come back. No read-modify-write is taken
//!   while clearing.
//! * **Errors.** A read beat with RRESP other than OKAY or a write response
//!   with its error bit pulses `error`; the data is used as it came.
//! * **Addresses.** `base`'s low 5 bits are ignored (blocks are 32-byte
//!   aligned); addresses wrap at `2^32`.
//!
//! Registers (prefix `vr<p>_`): the window `vr<p>_wblk_<i>`, `vr<p>_wv_<i>`,
//! `vr<p>_head`, `vr<p>_tail`, `vr<p>_count`; the beat index `vr<p>_beat`;
//! the clearing `vr<p>_clr_*`.

use slamhdl_hdl::blocks::axi_adapter::{axi_adapter_master, AdapterConfig};
use slamhdl_hdl::blocks::fork::fork;
use slamhdl_hdl::blocks::mem_req::{MemConfig, MemRequests};
use slamhdl_hdl::blocks::stream::Stream;
use slamhdl_hdl::ir::MemStyle;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ModuleBuilder, Overflow, Round, Ty, Val};

use super::interface::{BlockLayout, EventorParams};
use super::loader::inc;

/// Read-modify-writes in flight per port (the hazard window's entries).
pub const WINDOW: u32 = 16;
/// Bytes of one clearing request (16 beats of 8 bytes).
pub const CLEAR_CHUNK: u64 = 128;

/// The adapter of every DSI port: 32-bit addresses, 64-bit data, requests
/// of up to 16 beats, bursts of up to 16, 8 outstanding.
pub fn adapter_config() -> AdapterConfig {
    AdapterConfig { mem: MemConfig { addr_width: 32, data_width: 64, len_bits: 4 }, max_burst: 16, max_outstanding: 8 }
}

/// The clearing share of port `port`: `(requests, beats, last request's
/// beats)`.
pub fn clear_share(lay: &BlockLayout, ports: u32, port: u32) -> (u64, u64, u64) {
    let beats = lay.bytes() / 8;
    let chunks = beats.div_ceil(16);
    let p = u64::from(port);
    let n = if p < chunks { (chunks - p).div_ceil(u64::from(ports)) } else { 0 };
    let tail = beats - 16 * (chunks - 1);
    let owns_tail = chunks > 0 && (chunks - 1) % u64::from(ports) == p;
    let last = if owns_tail { tail } else { 16 };
    let total = if n == 0 { 0 } else { 16 * (n - 1) + last };
    (n, total, last)
}

/// What a port tells the unit.
pub struct Port {
    /// Nothing in flight, not clearing.
    pub idle: Val,
    /// Clearing.
    pub clearing: Val,
    /// A read-modify-write issued this cycle.
    pub issued: Val,
    /// A slave error this cycle.
    pub error: Val,
}

/// Port `port` in `m`: takes `ev` (fields `block`, `counts`), the DSI at
/// `base` (32 bits) (see the [module doc](self)).
pub fn build(m: &mut ModuleBuilder, p: &EventorParams, port: u32, ev: Stream, base: &Val, clear_go: &Val) -> Port {
    let n = |s: &str| format!("vr{port}_{s}");
    let lay = BlockLayout::of(p);
    let bw = lay.block_bits();
    let cfg = adapter_config();
    let pw = super::pe_zi::bits_for(u64::from(WINDOW - 1));
    let cw = super::pe_zi::bits_for(u64::from(WINDOW));
    let blk_in = ev.field("block").expect("block").clone();
    let counts_in = ev.field("counts").expect("counts").clone();
    let block_addr = |b: &Val| {
        // base[31:5] + block, modulo 2^27, then the 5 zero bits
        let sum = &base.bits(5, 27) + &b.extend(Ty::u(bw.max(1)));
        concat(&[sum.bits(0, 27), Val::uint(5, 0)])
    };

    // the clearing
    let (reqs, beats, last_beats) = clear_share(&lay, p.vote.mem_ports, port);
    let clr = m.reg(&n("clr_active"), Ty::bit(), Some(0));
    let clr_reqs = m.reg(&n("clr_reqs"), Ty::u(32), Some(0));
    let clr_beats = m.reg(&n("clr_beats"), Ty::u(32), Some(0));
    let clr_resps = m.reg(&n("clr_resps"), Ty::u(32), Some(0));
    let clr_addr = m.reg(&n("clr_addr"), Ty::u(32), Some(0));

    // the hazard window
    let head = m.reg(&n("head"), Ty::u(pw), Some(0));
    let tail = m.reg(&n("tail"), Ty::u(pw), Some(0));
    let count = m.reg(&n("count"), Ty::u(cw), Some(0));
    let mut wblk = vec![];
    let mut wv = vec![];
    let mut hazard = Val::uint(1, 0);
    for i in 0..WINDOW {
        let b = m.reg(&n(&format!("wblk_{i}")), Ty::u(bw), Some(0));
        let v = m.reg(&n(&format!("wv_{i}")), Ty::bit(), Some(0));
        hazard = &hazard | &(&v.q() & &b.q().equals(&blk_in));
        wblk.push(b);
        wv.push(v);
    }
    let hazard = m.name(&n("hazard"), &hazard);
    let room = count.q().lt(&Val::uint(cw, u128::from(WINDOW)));
    let issue_valid = m.name(&n("issue_valid"), &(&(&ev.valid & &!&hazard) & &(&room & &!&clr.q())));
    let (issue, issue_ready) = Stream::new(m, &n("issue"), &issue_valid, &[("block", blk_in.clone()), ("counts", counts_in)], None, None);
    ev.set_ready(m, &(&issue_ready & &issue_valid));
    let issued = m.name(&n("issued"), &(&issue_valid & &issue_ready));
    let mut outs = fork(m, &n("fork"), issue, 2).into_iter();
    let (to_read, to_pend) = (outs.next().expect("two outputs"), outs.next().expect("two outputs"));
    let rd_addr = block_addr(to_read.field("block").expect("block"));
    let (read_req, rr) = Stream::new(m, &n("rreq"), &to_read.valid, &[("addr", rd_addr), ("len", Val::uint(4, 3))], None, None);
    to_read.set_ready(m, &rr);
    let pend = to_pend.fifo(m, &n("pend"), WINDOW, MemStyle::Distributed);

    // window: insert at issue, remove at each write response (in order)
    let wresp_fire = m.wire(&n("wresp_fire"), Ty::bit());
    let pop = &wresp_fire.v() & &!&clr.q();
    for i in 0..WINDOW {
        let at_tail = tail.q().equals(&Val::uint(pw, u128::from(i)));
        let at_head = head.q().equals(&Val::uint(pw, u128::from(i)));
        m.when(&(&issued & &at_tail), |m| {
            m.set(&wblk[i as usize], &blk_in);
            m.set(&wv[i as usize], &Val::uint(1, 1));
        })
        .elsewhen(&(&pop & &at_head), |m| m.set(&wv[i as usize], &Val::uint(1, 0)));
    }
    m.when(&issued, |m| m.set(&tail, &inc(&tail.q())));
    m.when(&pop, |m| m.set(&head, &inc(&head.q())));
    let cnext = (&(&count.q() + &mux(&issued, &Val::uint(1, 1), &Val::uint(1, 0))) - &mux(&pop, &Val::uint(1, 1), &Val::uint(1, 0))).bits(0, cw);
    m.set_next(&count, &cnext);

    // the adapter's streams, driven below
    let wreq_valid = m.wire(&n("wreq_valid"), Ty::bit());
    let wreq_addr = m.wire(&n("wreq_addr"), Ty::u(32));
    let wreq_len = m.wire(&n("wreq_len"), Ty::u(4));
    let wd_valid = m.wire(&n("wd_valid"), Ty::bit());
    let wd_data = m.wire(&n("wd_data"), Ty::u(64));
    let (write_req, wreq_ready) = Stream::new(m, &n("wreq"), &wreq_valid.v(), &[("addr", wreq_addr.v()), ("len", wreq_len.v())], None, None);
    let (write_data, wd_ready) =
        Stream::new(m, &n("wd"), &wd_valid.v(), &[("data", wd_data.v()), ("strb", Val::uint(8, 0xff))], None, None);
    let resp = axi_adapter_master(m, &format!("dsi{port}"), &cfg, MemRequests { read_req, write_req, write_data });

    // read data + the pending eviction -> the new scores
    let rd = resp.read_data;
    let rd_last = rd.last.clone().expect("read data has last");
    let beat = m.reg(&n("beat"), Ty::u(2), Some(0));
    let pv = pend.out.valid.clone();
    let counts = pend.out.field("counts").expect("counts").clone();
    let pblk = pend.out.field("block").expect("block").clone();
    let cb = mux(
        &beat.q().bit(1),
        &mux(&beat.q().bit(0), &counts.bits(48, 16), &counts.bits(32, 16)),
        &mux(&beat.q().bit(0), &counts.bits(16, 16), &counts.bits(0, 16)),
    );
    let data = rd.field("data").expect("data").clone();
    let mut scores = vec![];
    for i in (0..4u32).rev() {
        let s = &data.bits(16 * i, 16) + &cb.bits(4 * i, 4);
        scores.push(s.quantize(Ty::u(16), Round::Floor, Overflow::Saturate));
    }
    let new_data = m.name(&n("new_data"), &concat(&scores));
    let rmw_valid = &rd.valid & &pv;
    let first = beat.q().is_zero();
    // the beat goes to W; the first one also to AW (a filter on a fork)
    let (wbeat, wbeat_ready) = Stream::new(
        m,
        &n("wbeat"),
        &rmw_valid,
        &[("data", new_data), ("addr", block_addr(&pblk)), ("first", first)],
        None,
        None,
    );
    let rd_fire = m.name(&n("rd_fire"), &(&rd.valid & &(&wbeat_ready & &pv)));
    let rd_err = &rd_fire & &!&rd.field("resp").expect("resp").is_zero();
    rd.set_ready(m, &(&wbeat_ready & &pv));
    m.when(&rd_fire, |m| m.set(&beat, &mux(&rd_last, &Val::uint(2, 0), &inc(&beat.q()))));
    pend.out.set_ready(m, &(&rd_fire & &rd_last));
    let mut wo = fork(m, &n("wfork"), wbeat, 2).into_iter();
    let (to_w, to_aw) = (wo.next().expect("two outputs"), wo.next().expect("two outputs"));
    let is_first = to_aw.field("first").expect("first").clone();
    let aw_valid = &to_aw.valid & &is_first;
    let aw_addr = to_aw.field("addr").expect("addr").clone();

    // the clearing requests and data
    let clr_req_valid = &clr.q() & &!&clr_reqs.q().is_zero();
    let last_req = clr_reqs.q().equals(&Val::uint(32, 1));
    let clr_len = mux(&last_req, &Val::uint(4, u128::from(last_beats.max(1) - 1)), &Val::uint(4, 15));
    let clr_wd_valid = &clr.q() & &!&clr_beats.q().is_zero();

    // the write channels: the clearing's while clearing, else the RMW's
    m.assign(&wreq_valid, &mux(&clr.q(), &clr_req_valid, &aw_valid));
    m.assign(&wreq_addr, &mux(&clr.q(), &clr_addr.q(), &aw_addr));
    m.assign(&wreq_len, &mux(&clr.q(), &clr_len, &Val::uint(4, 3)));
    to_aw.set_ready(m, &mux(&is_first, &(&wreq_ready & &!&clr.q()), &Val::uint(1, 1)));
    m.assign(&wd_valid, &mux(&clr.q(), &clr_wd_valid, &to_w.valid));
    m.assign(&wd_data, &mux(&clr.q(), &Val::uint(64, 0), to_w.field("data").expect("data")));
    to_w.set_ready(m, &(&wd_ready & &!&clr.q()));

    // write responses: always taken
    let wr = resp.write_resp;
    let wr_fire = wr.valid.clone();
    let wr_err = &wr_fire & &wr.field("error").expect("error").clone();
    wr.set_ready(m, &Val::uint(1, 1));
    m.assign(&wresp_fire, &wr_fire);

    // the clearing's counters
    let clr_req_fire = &clr_req_valid & &wreq_ready;
    let clr_wd_fire = &clr_wd_valid & &wd_ready;
    let dec = |v: &Val| (v - &Val::uint(1, 1)).bits(0, 32);
    let step = Val::uint(32, u128::from(CLEAR_CHUNK) * u128::from(p.vote.mem_ports));
    m.when(clear_go, |m| {
        if reqs > 0 {
            m.set(&clr, &Val::uint(1, 1));
        }
        m.set(&clr_reqs, &Val::uint(32, u128::from(reqs)));
        m.set(&clr_beats, &Val::uint(32, u128::from(beats)));
        m.set(&clr_resps, &Val::uint(32, u128::from(reqs)));
        let start = (&concat(&[base.bits(5, 27), Val::uint(5, 0)]) + &Val::uint(32, u128::from(CLEAR_CHUNK) * u128::from(port))).bits(0, 32);
        m.set(&clr_addr, &start);
    })
    .otherwise(|m| {
        m.when(&clr_req_fire, |m| {
            m.set(&clr_reqs, &dec(&clr_reqs.q()));
            m.set(&clr_addr, &(&clr_addr.q() + &step).bits(0, 32));
        });
        m.when(&clr_wd_fire, |m| m.set(&clr_beats, &dec(&clr_beats.q())));
        m.when(&(&wr_fire & &clr.q()), |m| {
            m.set(&clr_resps, &dec(&clr_resps.q()));
            m.when(&clr_resps.q().equals(&Val::uint(32, 1)), |m| m.set(&clr, &Val::uint(1, 0)));
        });
    });

    let idle = &count.q().is_zero() & &!&clr.q();
    Port { idle, clearing: clr.q(), issued, error: &rd_err | &wr_err }
}
