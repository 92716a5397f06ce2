//! The coalescing cache of Eventor's vote execute unit: block updates
//! ([`super::merge`]) accumulated on chip, per 32-byte DSI block, into
//! 4-bit vote counts, so that the votes a packet casts in one block cost
//! one read-modify-write of DRAM instead of one each.
//!
//! # Guarantee
//!
//! * **Lines.** `L = cache_lines` lines in block RAM, direct-mapped: line
//!   `block mod L` holds `{valid, tag = block / L, 16 counts of 4 bits}`.
//! * **An update** `(block, mask)` adds 1 to the count of each voxel of
//!   `mask`: into its line when the line holds that block and no count of
//!   `mask` is 15; otherwise the line's old content, if valid, leaves as an
//!   *eviction* `(block, counts)` and the line restarts with `mask` (so a
//!   count never exceeds 15 and no vote is lost). An update with `last`
//!   (an end token) changes nothing.
//! * **Hold.** With `hold` high the cache takes no update (flushes go on).
//! * **Flush.** With `flush` high (the unit's request: nothing more is
//!   coming, or a clear waits), the cache stops taking updates and evicts every valid line,
//!   in index order, until none is valid; then it takes updates again.
//! * **Every vote leaves exactly once**: the counts of the evictions sum,
//!   per voxel, to the votes of the updates taken, once every line has
//!   been flushed.
//! * **Rate.** One update per clock while the eviction queue has room; a
//!   flush takes one line per clock, up to `L` cycles.
//! * **Reset.** After reset the cache writes every line invalid (`L`
//!   cycles, `init` high) before taking anything, so it never trusts the
//!   block RAM's content.
//!
//! # Pipeline
//!
//! Stage 0 reads the line (block RAM, one cycle); stage 1 compares, writes
//! the new line and offers the eviction. An update in stage 1 whose line
//! was written in the cycle before reads it from the forwarding register
//! `vc_fwd_*`, not from the block RAM (read-first), so back-to-back
//! updates of one line never lose a vote. Stage 0 takes an operation only
//! when the eviction queue ([`EVICT_DEPTH`] entries) has two free entries
//! (one for stage 1's eviction, one for its own): evictions never stall the
//! pipeline.
//!
//! Registers (prefix `vc_`): `vc_init`, `vc_iidx` (the reset scan),
//! `vc_flushing`, `vc_fidx`, `vc_s1_*`, `vc_fwd_*`, `vc_valid_lines`.

use slamhdl_hdl::blocks::fifo::Fifo;
use slamhdl_hdl::blocks::stream::Stream;
use slamhdl_hdl::ir::MemStyle;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ModuleBuilder, Ty, Val};

use super::cp::bit_count;
use super::interface::{BlockLayout, EventorParams};

/// Entries of the eviction queue.
pub const EVICT_DEPTH: u32 = 16;

/// The cache's outputs.
pub struct Cache {
    /// Evictions: fields `block`, `counts` (64 bits: voxel `o` in bits
    /// `4 o + 3 .. 4 o`), from the eviction queue.
    pub evictions: Fifo,
    /// Updates taken this cycle (not end tokens).
    pub update_taken: Val,
    /// No valid line, nothing in stage 1, not flushing, not initialising.
    pub clean: Val,
}

/// The cache in `m`, taking `updates` (fields `block`, `mask`, `last`)
/// unless `hold`, flushing while `flush` (see the [module doc](self)).
pub fn build(m: &mut ModuleBuilder, p: &EventorParams, updates: Stream, hold: &Val, flush: &Val) -> (Cache, Val) {
    let lay = BlockLayout::of(p);
    let bw = lay.block_bits();
    let l = p.vote.cache_lines;
    let ib = l.trailing_zeros();
    let tb = bw.saturating_sub(ib).max(1);
    let lw = 1 + tb + 64;
    let mem = m.memory_styled("vc_lines", Ty::u(lw), l, MemStyle::Block);

    let init = m.reg("vc_init", Ty::bit(), Some(1));
    let iidx = m.reg("vc_iidx", Ty::u(ib), Some(0));
    let flushing = m.reg("vc_flushing", Ty::bit(), Some(0));
    let fidx = m.reg("vc_fidx", Ty::u(ib), Some(0));
    let vlw = ib + 1;
    let valid_lines = m.reg("vc_valid_lines", Ty::u(vlw), Some(0));

    // the eviction queue's room (its occupancy is a register)
    let ev_valid = m.wire("vc_ev_valid", Ty::bit());
    let ev_block = m.wire("vc_ev_block", Ty::u(bw));
    let ev_counts = m.wire("vc_ev_counts", Ty::u(64));
    let (ev, ev_ready) = Stream::new(m, "vc_ev", &ev_valid.v(), &[("block", ev_block.v()), ("counts", ev_counts.v())], None, None);
    // stage 0 takes an operation only with two free entries: the queue
    // never refuses an eviction, so its ready is not read
    m.unread(&ev_ready);
    let q = ev.fifo(m, "vc_evq", EVICT_DEPTH, MemStyle::Distributed);
    let room = q.occupancy.le(&Val::uint(q.occupancy.width(), u128::from(EVICT_DEPTH - 2)));
    let room = m.name("vc_room", &room);

    // stage 0: an update, a flush line or nothing
    let in_last = updates.last.clone().expect("updates have last");
    let blk_in = updates.field("block").expect("block").clone();
    let ext = |b: &Val| if b.width() < ib + tb { b.extend(Ty::u(ib + tb)) } else { b.clone() };
    let go = &!&init.q() & &room;
    let take_upd = m.name("vc_take", &(&(&(&go & &!&flushing.q()) & &!hold) & &updates.valid));
    let flush_start = m.name("vc_flush_start", &(&(&(&go & &!&flushing.q()) & &!&take_upd) & &(flush & &!&valid_lines.q().is_zero())));
    let flush_op = m.name("vc_flush_op", &(&(&go & &flushing.q()) & &!&valid_lines.q().is_zero()));
    let upd_ready = &(&!&init.q() & &room) & &(&!hold & &!&flushing.q());
    let upd_idx = ext(&blk_in).bits(0, ib);
    let s0_idx = mux(&flushing.q(), &fidx.q(), &upd_idx);
    let s0_read = &(&take_upd & &!&in_last) | &flush_op;
    let line = m.mem_read(&mem, "vc_rd", &s0_read, &s0_idx);

    // stage 1 registers
    let s1_upd = m.reg("vc_s1_upd", Ty::bit(), Some(0));
    let s1_fl = m.reg("vc_s1_flush", Ty::bit(), Some(0));
    let s1_idx = m.reg("vc_s1_idx", Ty::u(ib), Some(0));
    let s1_tag = m.reg("vc_s1_tag", Ty::u(tb), Some(0));
    let s1_mask = m.reg("vc_s1_mask", Ty::u(16), Some(0));
    m.set_next(&s1_upd, &(&take_upd & &!&in_last));
    m.set_next(&s1_fl, &flush_op);
    m.set_next(&s1_idx, &s0_idx);
    m.set_next(&s1_tag, &ext(&blk_in).bits(ib, tb));
    m.set_next(&s1_mask, updates.field("mask").expect("mask"));
    updates.set_ready(m, &upd_ready);

    // the flush scan
    let fidx_last = fidx.q().equals(&Val::uint(ib, u128::from(l - 1)));
    m.when(&flush_start, |m| {
        m.set(&flushing, &Val::uint(1, 1));
        m.set(&fidx, &Val::uint(ib, 0));
    })
    .elsewhen(&flush_op, |m| {
        m.set(&fidx, &fidx.q().wrapping_inc());
        m.when(&fidx_last, |m| m.set(&flushing, &Val::uint(1, 0)));
    });
    // the end of a flush: nothing valid left (updates wait while flushing,
    // so none can become valid again)
    m.when(&(&flushing.q() & &valid_lines.q().is_zero()), |m| m.set(&flushing, &Val::uint(1, 0)));

    // stage 1: the line, from the block RAM or the forwarding register
    let fwd_valid = m.reg("vc_fwd_valid", Ty::bit(), Some(0));
    let fwd_idx = m.reg("vc_fwd_idx", Ty::u(ib), Some(0));
    let fwd_line = m.reg("vc_fwd_line", Ty::u(lw), Some(0));
    let s1_any = &s1_upd.q() | &s1_fl.q();
    let use_fwd = &fwd_valid.q() & &fwd_idx.q().equals(&s1_idx.q());
    let cur = m.name("vc_line", &mux(&use_fwd, &fwd_line.q(), &line));
    let valid_l = cur.bit(64 + tb);
    let tag_l = cur.bits(64, tb);
    let counts = cur.bits(0, 64);
    let hit = &valid_l & &tag_l.equals(&s1_tag.q());
    let mut ovf = Val::uint(1, 0);
    let mut added = vec![];
    let mut fresh = vec![];
    for o in (0..16u32).rev() {
        let c = counts.bits(4 * o, 4);
        let b = s1_mask.q().bit(o);
        ovf = &ovf | &(&b & &c.all_ones());
        // c + b <= 15 whenever no count of the mask is 15 (the only case used)
        added.push((&c + &b).bits(0, 4));
        fresh.push(concat(&[Val::uint(3, 0), b]));
    }
    let ovf = m.name("vc_overflow", &(&hit & &ovf));
    let merge = &hit & &!&ovf;
    let new_counts = mux(&merge, &concat(&added), &concat(&fresh));
    let evict = m.name("vc_evict", &(&(&(&s1_upd.q() & &valid_l) & &!&merge) | &(&s1_fl.q() & &valid_l)));
    let new_line = mux(&s1_fl.q(), &Val::uint(lw, 0), &concat(&[Val::uint(1, 1), s1_tag.q(), new_counts]));
    m.assign(&ev_valid, &evict);
    m.assign(&ev_block, &ext(&concat(&[tag_l.clone(), s1_idx.q()])).bits(0, bw));
    m.assign(&ev_counts, &counts);

    // the write port: the reset scan, or stage 1
    let iidx_last = iidx.q().equals(&Val::uint(ib, u128::from(l - 1)));
    m.when(&init.q(), |m| {
        m.set(&iidx, &iidx.q().wrapping_inc());
        m.when(&iidx_last, |m| m.set(&init, &Val::uint(1, 0)));
    });
    let we = &init.q() | &s1_any;
    let waddr = mux(&init.q(), &iidx.q(), &s1_idx.q());
    let wdata = mux(&init.q(), &Val::uint(lw, 0), &new_line);
    m.mem_write(&mem, &we, &waddr, &wdata);
    m.set_next(&fwd_valid, &s1_any);
    m.set_next(&fwd_idx, &s1_idx.q());
    m.set_next(&fwd_line, &new_line);

    // valid lines: + a miss into an invalid line, - a flushed valid line
    let alloc = &s1_upd.q() & &!&valid_l;
    let freed = &s1_fl.q() & &valid_l;
    let vl = (&(&valid_lines.q() + &bit_count(&alloc, vlw)) - &bit_count(&freed, vlw)).bits(0, vlw);
    m.set_next(&valid_lines, &vl);

    let clean = &(&valid_lines.q().is_zero() & &!&s1_any) & &(&!&flushing.q() & &!&init.q());
    let clean = m.name("vc_clean", &clean);
    let update_taken = &take_upd & &!&in_last;
    (Cache { evictions: q, update_taken, clean }, flushing.q())
}
