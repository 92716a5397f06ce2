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
//! * **Validity map** (`clear = "map"`, [`ClearMode::Map`]). The port
//!   keeps one bit per block it owns (block `b` is bit `b >> log2 P`;
//!   [`map_words`] 64-bit words `vr<p>_map` in block RAM): 1 = the block
//!   holds scores written since the last clear, 0 = its scores are all 0
//!   whatever DRAM holds. `clear_go` writes no DSI byte: the port zeroes
//!   its map (one word per cycle, [`map_words`] cycles, `clearing` high).
//!   An eviction whose bit is 0 is a *first touch*: no read request, its
//!   four write beats are its counts (scores `0 + count`), and it sets the
//!   bit; a bit of 1 is the read-modify-write above. First touches enter
//!   the hazard window like the others and their writes leave in eviction
//!   order (a first touch behind a read-modify-write waits for its read
//!   data). After reset the map is zeroed as by a clear (`clearing` low,
//!   the port not idle).
//! * **Map write-back.** When `wb_ok` (the unit above holds nothing for
//!   this port), the port is quiet and its map changed since it was last
//!   written (a clear, or a bit set: `dirty`), the port writes its map to
//!   `map_base[31:7] + 8 q map_words` (16-beat requests of consecutive
//!   words, word `w` at byte `8 w`; see [`map_words`]); no eviction is
//!   taken meanwhile.
//! * **Errors.** A read beat with RRESP other than OKAY or a write response
//!   with its error bit pulses `error`; the data is used as it came.
//! * **Addresses.** `base`'s low 5 bits are ignored (blocks are 32-byte
//!   aligned); addresses wrap at `2^32`.
//!
//! # The map's pipeline
//!
//! In map mode evictions pass one register stage `vr<p>_s1_*` before the
//! issue. In the cycle `t` an eviction enters it, its map word is read
//! (block RAM, read-first, one cycle of latency); at `t + 1` stage 1 tests
//! the bit in that word, or in the forwarding register `vr<p>_fwd_*` when
//! an issue in cycle `t` wrote the same word (that write lands at the edge
//! ending `t`, after the read-first read, so the RAM's word is stale). The
//! word is kept in `vr<p>_s1_word` while stage 1 waits (nothing else
//! writes the map meanwhile). The issue writes the word back with the bit
//! set, and the forwarding register takes it. So an eviction of block `b`
//! right behind another of `b` (it enters stage 1 in the cycle the first
//! issues) sees the bit set from the forwarding register; a later one
//! reads the RAM after the write. Stage 1 takes one eviction per clock
//! while the issue does; it takes none while clearing, zeroing the map at
//! reset or writing the map back.
//!
//! Registers (prefix `vr<p>_`): the window `vr<p>_wblk_<i>`, `vr<p>_wv_<i>`,
//! `vr<p>_head`, `vr<p>_tail`, `vr<p>_count`; the beat index `vr<p>_beat`;
//! the clearing (and the map's write-back) `vr<p>_clr_*`; map mode: the
//! map `vr<p>_map`, `vr<p>_s1_*`, `vr<p>_fwd_*`, `vr<p>_mclr`,
//! `vr<p>_minit`, `vr<p>_sidx`, `vr<p>_dirty`, `vr<p>_wb_ridx`.

use slamhdl_hdl::blocks::axi_adapter::{axi_adapter_master, AdapterConfig};
use slamhdl_hdl::blocks::fork::fork;
use slamhdl_hdl::blocks::mem_req::{MemConfig, MemRequests};
use slamhdl_hdl::blocks::stream::Stream;
use slamhdl_hdl::ir::MemStyle;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ModuleBuilder, Overflow, Round, Ty, Val};

use super::interface::{map_bytes_per_port, map_words, BlockLayout, ClearMode, EventorParams};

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
    /// Nothing in flight, not clearing, not zeroing or writing its map
    /// (the map may still be unwritten: `dirty`).
    pub idle: Val,
    /// Clearing.
    pub clearing: Val,
    /// A read-modify-write (or first touch) issued this cycle.
    pub issued: Val,
    /// A slave error this cycle.
    pub error: Val,
    /// Map mode: the map changed since it was last written to memory (0 in
    /// full mode).
    pub dirty: Val,
}

/// `v` as `w` bits (zero-extended, or its low bits).
fn fit(v: &Val, w: u32) -> Val {
    if v.width() > w {
        v.bits(0, w)
    } else {
        v.extend(Ty::u(w))
    }
}

/// Map mode's stage 1 and validity map (see the [module doc](self)); with
/// it, [`map_stage`] gives the evictions after stage 1: fields `block`,
/// `counts`, `fresh` (a first touch).
struct MapStage {
    /// The map's read port (the write-back's words).
    word: Val,
    /// Zeroing the map after a clear.
    clearing: Val,
    /// Stage 1 holds an eviction or the map is being zeroed.
    busy: Val,
    /// The map changed since it was last written.
    dirty: Val,
    /// The write-back starts.
    wb_go: Val,
}

/// The bulk write's state, as the map stage sees it.
struct Bulk<'a> {
    active: &'a Val,
    last_beat: &'a Val,
    beat_fire: &'a Val,
}

#[allow(clippy::too_many_arguments)]
fn map_stage(
    m: &mut ModuleBuilder,
    p: &EventorParams,
    port: u32,
    ev: Stream,
    bulk: &Bulk<'_>,
    issued: &Val,
    clear_go: &Val,
    quiet: &Val,
    wb_ok: &Val,
) -> (Stream, MapStage) {
    let n = |s: &str| format!("vr{port}_{s}");
    let lay = BlockLayout::of(p);
    let bw = lay.block_bits();
    let words = map_words(&lay, p.vote.mem_ports);
    let aw = super::pe_zi::bits_for(words - 1);
    let lp = p.vote.mem_ports.trailing_zeros();
    let mem = m.memory_styled(&n("map"), Ty::u(64), words as u32, MemStyle::Block);
    let mclr = m.reg(&n("mclr"), Ty::bit(), Some(0));
    let minit = m.reg(&n("minit"), Ty::bit(), Some(1));
    let sidx = m.reg(&n("sidx"), Ty::u(aw), Some(0));
    let dirty = m.reg(&n("dirty"), Ty::bit(), Some(0));
    let wb_ridx = m.reg(&n("wb_ridx"), Ty::u(aw), Some(0));
    let s1v = m.reg(&n("s1_valid"), Ty::bit(), Some(0));
    let s1blk = m.reg(&n("s1_block"), Ty::u(bw), Some(0));
    let s1cnt = m.reg(&n("s1_counts"), Ty::u(64), Some(0));
    let s1first = m.reg(&n("s1_first"), Ty::bit(), Some(0));
    let s1word = m.reg(&n("s1_word"), Ty::u(64), Some(0));
    let fwd_v = m.reg(&n("fwd_valid"), Ty::bit(), Some(0));
    let fwd_idx = m.reg(&n("fwd_idx"), Ty::u(aw), Some(0));
    let fwd_word = m.reg(&n("fwd_word"), Ty::u(64), Some(0));
    let scanning = m.name(&n("scanning"), &(&mclr.q() | &minit.q()));
    let blocked = &scanning | bulk.active;
    // block b: bit b >> log2 P of the map, in word (b >> log2 P) / 64
    let idx_of = |b: &Val| if bw > lp { b.bits(lp, bw - lp) } else { Val::uint(1, 0) };
    let widx_of = |b: &Val| {
        let i = idx_of(b);
        if i.width() > 6 {
            fit(&i.bits(6, i.width() - 6), aw)
        } else {
            Val::uint(aw, 0)
        }
    };
    let boff_of = |b: &Val| {
        let i = idx_of(b);
        fit(&i.bits(0, i.width().min(6)), 6)
    };

    // stage 0: take an eviction into stage 1 and read its word
    let blk_e = ev.field("block").expect("block").clone();
    let cnt_e = ev.field("counts").expect("counts").clone();
    let s1_ready = m.wire(&n("s1_take"), Ty::bit());
    let load = m.name(&n("load"), &(&(&ev.valid & &!&blocked) & &(&!&s1v.q() | &s1_ready.v())));
    ev.set_ready(m, &load);
    let wb_go = m.name(&n("wb_go"), &(&(&dirty.q() & quiet) & &(wb_ok & &!bulk.active)));
    let wb_rd = &(bulk.active & bulk.beat_fire) & &!bulk.last_beat;
    let rd_en = &(&load | &wb_go) | &wb_rd;
    let rd_addr = mux(&load, &widx_of(&blk_e), &mux(bulk.active, &wb_ridx.q(), &Val::uint(aw, 0)));
    let ram = m.mem_read(&mem, &n("map_rd"), &rd_en, &rd_addr);
    m.when(&wb_go, |m| m.set(&wb_ridx, &fit(&Val::uint(1, 1), aw))).elsewhen(&wb_rd, |m| m.set(&wb_ridx, &wb_ridx.q().wrapping_inc()));
    m.when(&load, |m| {
        m.set(&s1blk, &blk_e);
        m.set(&s1cnt, &cnt_e);
    });
    m.set_next(&s1first, &load);
    m.set_next(&s1v, &(&load | &(&s1v.q() & &!&s1_ready.v())));

    // stage 1: the word from the RAM, forwarded from the issue of the cycle before, or kept
    let s1_widx = widx_of(&s1blk.q());
    let s1_boff = boff_of(&s1blk.q());
    let use_fwd = &fwd_v.q() & &fwd_idx.q().equals(&s1_widx);
    let word = m.name(&n("s1_cur"), &mux(&s1first.q(), &mux(&use_fwd, &fwd_word.q(), &ram), &s1word.q()));
    m.set_next(&s1word, &word);
    let onehot: Vec<Val> = (0..64u32).rev().map(|i| s1_boff.equals(&Val::uint(6, u128::from(i)))).collect();
    let onehot = concat(&onehot);
    let fresh = m.name(&n("s1_fresh"), &(&word & &onehot).is_zero());
    let new_word = m.name(&n("s1_new_word"), &(&word | &onehot));
    let (s1, s1r) =
        Stream::new(m, &n("s1"), &s1v.q(), &[("block", s1blk.q()), ("counts", s1cnt.q()), ("fresh", fresh)], None, None);
    m.assign(&s1_ready, &s1r);

    // the map's write port: the zeroing scans, else the issue's bit
    let we = &scanning | issued;
    let waddr = mux(&scanning, &sidx.q(), &s1_widx);
    let wdata = mux(&scanning, &Val::uint(64, 0), &new_word);
    m.mem_write(&mem, &we, &waddr, &wdata);
    m.set_next(&fwd_v, &(issued & &!&scanning));
    m.set_next(&fwd_idx, &s1_widx);
    m.set_next(&fwd_word, &new_word);
    let sidx_last = sidx.q().equals(&Val::uint(aw, u128::from(words - 1)));
    m.when(clear_go, |m| {
        m.set(&mclr, &Val::uint(1, 1));
        m.set(&sidx, &Val::uint(aw, 0));
    })
    .elsewhen(&scanning, |m| {
        m.set(&sidx, &sidx.q().wrapping_inc());
        m.when(&sidx_last, |m| {
            m.set(&mclr, &Val::uint(1, 0));
            m.set(&minit, &Val::uint(1, 0));
        });
    });
    m.when(&(clear_go | issued), |m| m.set(&dirty, &Val::uint(1, 1))).elsewhen(&wb_go, |m| m.set(&dirty, &Val::uint(1, 0)));
    (s1, MapStage { word: ram, clearing: mclr.q(), busy: &scanning | &s1v.q(), dirty: dirty.q(), wb_go })
}

/// Port `port` in `m`: takes `ev` (fields `block`, `counts`), the DSI at
/// `base` (32 bits), in map mode the maps at `map_base` and `wb_ok` (the
/// unit holds nothing for the port; see the [module doc](self)).
#[allow(clippy::too_many_arguments)]
pub fn build(
    m: &mut ModuleBuilder,
    p: &EventorParams,
    port: u32,
    ev: Stream,
    base: &Val,
    map_base: &Val,
    clear_go: &Val,
    wb_ok: &Val,
) -> Port {
    let n = |s: &str| format!("vr{port}_{s}");
    let lay = BlockLayout::of(p);
    let bw = lay.block_bits();
    let cfg = adapter_config();
    let map = p.vote.clear == ClearMode::Map;
    let pw = super::pe_zi::bits_for(u64::from(WINDOW - 1));
    let cw = super::pe_zi::bits_for(u64::from(WINDOW));
    let block_addr = |b: &Val| {
        // base[31:5] + block, modulo 2^27, then the 5 zero bits
        let sum = &base.bits(5, 27) + &b.extend(Ty::u(bw.max(1)));
        concat(&[sum.bits(0, 27), Val::uint(5, 0)])
    };

    // the bulk write: the clearing (full mode) or the map's write-back (map mode)
    let clr = m.reg(&n("clr_active"), Ty::bit(), Some(0));
    let clr_reqs = m.reg(&n("clr_reqs"), Ty::u(32), Some(0));
    let clr_beats = m.reg(&n("clr_beats"), Ty::u(32), Some(0));
    let clr_resps = m.reg(&n("clr_resps"), Ty::u(32), Some(0));
    let clr_addr = m.reg(&n("clr_addr"), Ty::u(32), Some(0));
    let count = m.reg(&n("count"), Ty::u(cw), Some(0));

    // map mode: stage 1 and the map, and the wires it reads (the issue,
    // the bulk write's beats, the port quiet), driven below
    let (ev, ms, map_wires) = if map {
        let clr_wd_fire_w = m.wire(&n("clr_wd_fire"), Ty::bit());
        let issued_w = m.wire(&n("issued_w"), Ty::bit());
        let quiet_w = m.wire(&n("quiet"), Ty::bit());
        let last_bulk_beat = clr_beats.q().equals(&Val::uint(32, 1));
        let bulk = Bulk { active: &clr.q(), last_beat: &last_bulk_beat, beat_fire: &clr_wd_fire_w.v() };
        let (s1, ms) = map_stage(m, p, port, ev, &bulk, &issued_w.v(), clear_go, &quiet_w.v(), wb_ok);
        (s1, Some(ms), Some((issued_w, clr_wd_fire_w, quiet_w)))
    } else {
        (ev, None, None)
    };
    let blk_in = ev.field("block").expect("block").clone();
    let counts_in = ev.field("counts").expect("counts").clone();
    let fresh_in = ev.field("fresh").cloned();

    // the hazard window
    let head = m.reg(&n("head"), Ty::u(pw), Some(0));
    let tail = m.reg(&n("tail"), Ty::u(pw), Some(0));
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
    let mut issue_fields = vec![("block", blk_in.clone()), ("counts", counts_in)];
    if let Some(f) = &fresh_in {
        issue_fields.push(("fresh", f.clone()));
    }
    let (issue, issue_ready) = Stream::new(m, &n("issue"), &issue_valid, &issue_fields, None, None);
    ev.set_ready(m, &(&issue_ready & &issue_valid));
    let issued = m.name(&n("issued"), &(&issue_valid & &issue_ready));
    if let Some((w, _, _)) = &map_wires {
        m.assign(w, &issued);
    }
    let mut outs = fork(m, &n("fork"), issue, 2).into_iter();
    let (to_read, to_pend) = (outs.next().expect("two outputs"), outs.next().expect("two outputs"));
    let rd_addr = block_addr(to_read.field("block").expect("block"));
    // a first touch reads nothing
    let (rreq_valid, no_read) = match to_read.field("fresh") {
        Some(f) => (&to_read.valid & &!f, Some(f.clone())),
        None => (to_read.valid.clone(), None),
    };
    let (read_req, rr) = Stream::new(m, &n("rreq"), &rreq_valid, &[("addr", rd_addr), ("len", Val::uint(4, 3))], None, None);
    match &no_read {
        Some(f) => to_read.set_ready(m, &(&rr | f)),
        None => to_read.set_ready(m, &rr),
    }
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
    m.when(&issued, |m| m.set(&tail, &tail.q().wrapping_inc()));
    m.when(&pop, |m| m.set(&head, &head.q().wrapping_inc()));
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

    // read data (or, for a first touch, nothing) + the pending eviction -> the new scores
    let rd = resp.read_data;
    let rd_last = rd.last.clone().expect("read data has last");
    let beat = m.reg(&n("beat"), Ty::u(2), Some(0));
    let pv = pend.out.valid.clone();
    let counts = pend.out.field("counts").expect("counts").clone();
    let pblk = pend.out.field("block").expect("block").clone();
    let pfresh = pend.out.field("fresh").cloned();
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
    let (src_valid, new_data, beat_last) = match &pfresh {
        Some(f) => {
            // a first touch's scores are its counts
            let fresh_scores: Vec<Val> = (0..4u32).rev().map(|i| concat(&[Val::uint(12, 0), cb.bits(4 * i, 4)])).collect();
            let d = m.name(&n("beat_data"), &mux(f, &concat(&fresh_scores), &new_data));
            (&rd.valid | f, d, mux(f, &beat.q().all_ones(), &rd_last))
        }
        None => (rd.valid.clone(), new_data, rd_last.clone()),
    };
    let rmw_valid = &src_valid & &pv;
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
    let rd_resp = rd.field("resp").expect("resp").clone();
    let (rd_fire, beat_fire) = match &pfresh {
        Some(f) => {
            let rd_fire = m.name(&n("rd_fire"), &(&rd.valid & &(&(&wbeat_ready & &pv) & &!f)));
            rd.set_ready(m, &(&(&wbeat_ready & &pv) & &!f));
            (rd_fire, m.name(&n("beat_fire"), &(&src_valid & &(&wbeat_ready & &pv))))
        }
        None => {
            let rd_fire = m.name(&n("rd_fire"), &(&rd.valid & &(&wbeat_ready & &pv)));
            rd.set_ready(m, &(&wbeat_ready & &pv));
            (rd_fire.clone(), rd_fire)
        }
    };
    let rd_err = &rd_fire & &!&rd_resp.is_zero();
    m.when(&beat_fire, |m| m.set(&beat, &mux(&beat_last, &Val::uint(2, 0), &beat.q().wrapping_inc())));
    pend.out.set_ready(m, &(&beat_fire & &beat_last));
    let mut wo = fork(m, &n("wfork"), wbeat, 2).into_iter();
    let (to_w, to_aw) = (wo.next().expect("two outputs"), wo.next().expect("two outputs"));
    let is_first = to_aw.field("first").expect("first").clone();
    let aw_valid = &to_aw.valid & &is_first;
    let aw_addr = to_aw.field("addr").expect("addr").clone();

    // the bulk requests and data
    let (reqs, beats, last_beats) = match &ms {
        Some(_) => {
            let w = map_words(&lay, p.vote.mem_ports);
            (w / 16, w, 16)
        }
        None => clear_share(&lay, p.vote.mem_ports, port),
    };
    let clr_req_valid = &clr.q() & &!&clr_reqs.q().is_zero();
    let last_req = clr_reqs.q().equals(&Val::uint(32, 1));
    let clr_len = mux(&last_req, &Val::uint(4, u128::from(last_beats.max(1) - 1)), &Val::uint(4, 15));
    let clr_wd_valid = &clr.q() & &!&clr_beats.q().is_zero();
    let bulk_data = match &ms {
        Some(s) => s.word.clone(),
        None => Val::uint(64, 0),
    };

    // the write channels: the bulk write's while it runs, else the RMW's
    m.assign(&wreq_valid, &mux(&clr.q(), &clr_req_valid, &aw_valid));
    m.assign(&wreq_addr, &mux(&clr.q(), &clr_addr.q(), &aw_addr));
    m.assign(&wreq_len, &mux(&clr.q(), &clr_len, &Val::uint(4, 3)));
    to_aw.set_ready(m, &mux(&is_first, &(&wreq_ready & &!&clr.q()), &Val::uint(1, 1)));
    m.assign(&wd_valid, &mux(&clr.q(), &clr_wd_valid, &to_w.valid));
    m.assign(&wd_data, &mux(&clr.q(), &bulk_data, to_w.field("data").expect("data")));
    to_w.set_ready(m, &(&wd_ready & &!&clr.q()));

    // write responses: always taken
    let wr = resp.write_resp;
    let wr_fire = wr.valid.clone();
    let wr_err = &wr_fire & &wr.field("error").expect("error").clone();
    wr.set_ready(m, &Val::uint(1, 1));
    m.assign(&wresp_fire, &wr_fire);

    // the bulk write's counters
    let clr_req_fire = &clr_req_valid & &wreq_ready;
    let clr_wd_fire = &clr_wd_valid & &wd_ready;
    if let Some((_, w, _)) = &map_wires {
        m.assign(w, &clr_wd_fire);
    }
    let dec = |v: &Val| (v - &Val::uint(1, 1)).bits(0, 32);
    let (bulk_go, start, step) = match &ms {
        Some(s) => {
            let at = u128::from(map_bytes_per_port(&lay, p.vote.mem_ports)) * u128::from(port);
            let start = (&concat(&[map_base.bits(7, 25), Val::uint(7, 0)]) + &Val::uint(32, at)).bits(0, 32);
            (s.wb_go.clone(), start, Val::uint(32, u128::from(CLEAR_CHUNK)))
        }
        None => {
            let start =
                (&concat(&[base.bits(5, 27), Val::uint(5, 0)]) + &Val::uint(32, u128::from(CLEAR_CHUNK) * u128::from(port))).bits(0, 32);
            (clear_go.clone(), start, Val::uint(32, u128::from(CLEAR_CHUNK) * u128::from(p.vote.mem_ports)))
        }
    };
    m.when(&bulk_go, |m| {
        if reqs > 0 {
            m.set(&clr, &Val::uint(1, 1));
        }
        m.set(&clr_reqs, &Val::uint(32, u128::from(reqs)));
        m.set(&clr_beats, &Val::uint(32, u128::from(beats)));
        m.set(&clr_resps, &Val::uint(32, u128::from(reqs)));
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

    let mut idle = &count.q().is_zero() & &!&clr.q();
    if let Some(s) = &ms {
        idle = &idle & &!&s.busy;
    }
    if let Some((_, _, w)) = &map_wires {
        m.assign(w, &idle);
    }
    let (clearing, dirty) = match &ms {
        Some(s) => (s.clearing.clone(), s.dirty.clone()),
        None => (clr.q(), Val::uint(1, 0)),
    };
    Port { idle, clearing, issued, error: &rd_err | &wr_err, dirty }
}
