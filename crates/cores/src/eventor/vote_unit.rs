//! Eventor's vote execute unit (Li et al., DAC 2022, `000_634bd837200f18e6.txt`,
//! "Proportional Projection Module": Buf_V and the vote execute unit): the
//! PP's vote rows become saturating 16-bit increments of the DSI in DRAM,
//! through `mem_ports` AXI4 masters. `docs/eventor-rtl.md` says why it is
//! built this way (the memory model's slots, not arithmetic, set the rate).
//!
//! ```text
//! vote rows ─► merge ─► coalescing cache ─► eviction queue ─► dispatch ─┬─► port 0 (hazard window, RMW, clear) ─► m_axi_dsi0
//!              (one update per block          (4-bit counts per voxel)   ├─► port 1 ─► m_axi_dsi1
//!               a row touches)                                           └─► ..
//! ```
//!
//! * [`super::merge`]: a row's K votes, one update per 32-byte block
//!   (`BlockLayout`), one per clock.
//! * [`super::cache`]: direct-mapped lines of 16 4-bit counts; a conflict
//!   or a full count evicts a line; a flush evicts them all.
//! * Dispatch: block `b` goes to port `(b mod 16) mod P` (for P = 1, 2, 4:
//!   `b mod P`), so a block always meets its own earlier writes in one
//!   port's hazard window.
//! * [`super::rmw`]: per port, the read-modify-write with its hazard
//!   window, and its share of the clearing.
//!
//! # Guarantee
//!
//! * **The DSI** at `base`: once the unit is idle, every score is
//!   `min(s0 + votes, 65535)`, `s0` its value after the last clear (0), for
//!   every vote of every row taken, whatever the memory's latency and
//!   back-pressure.
//! * **Clearing** (`clear`, a pulse, remembered until taken): from the
//!   pulse on, the cache takes no update; it is flushed, and once every
//!   vote taken before the pulse is in memory (the cache clean, nothing
//!   queued or in flight) every port writes zeros over its chunks; updates
//!   are taken again when every port's clearing is acknowledged, so no
//!   read-modify-write can pass it. So the votes taken before the pulse are
//!   cleared and those after it kept, whatever the timing; rows arriving
//!   meanwhile wait.
//! * **Flush**: when `upstream_idle` (nothing more is coming: the front end
//!   holds no packet) and the merger holds no row, the cache is flushed, so
//!   the DSI in memory is complete when the unit is idle.
//! * **Validity maps** (`clear = "map"`): a clear zeroes every port's
//!   block validity map instead of writing the DSI (see [`super::rmw`]);
//!   a block not written since the last clear reads as all 0 through the
//!   maps, which the ports write to `map_base` when nothing more is
//!   coming (the merger and the cache empty, `upstream_idle`, no clear
//!   pending, the port's queue empty). The unit is not idle until they are
//!   written; once idle, the DSI read back with the maps
//!   (`slamhdl_emvs::dsi_memory`) is the scores above.
//! * **End tokens** pass the merger and are taken by the cache like
//!   updates: `token_taken` pulses when a packet's end token is taken, all
//!   its updates taken before it.

use slamhdl_hdl::blocks::stream::Stream;
use slamhdl_hdl::ir::MemStyle;
use slamhdl_hdl::{ModuleBuilder, Ty, Val};

use super::interface::EventorParams;
use super::{cache, merge, rmw};

/// Entries of each port's eviction FIFO.
pub const PORT_FIFO_DEPTH: u32 = 4;

/// The unit's outputs.
pub struct VoteUnit {
    /// The merger took a row this cycle.
    pub row_taken: Val,
    /// The merger's update stream's handshake with the cache, for counting:
    /// an end token taken (its info fields are `token_info`).
    pub token_taken: Val,
    /// The end token's info fields ([`merge::INFO_FIELDS`]), valid with
    /// `token_taken`.
    pub token_info: Vec<(String, Val)>,
    /// Block updates taken by the cache this cycle (0 or 1).
    pub update_taken: Val,
    /// Read-modify-writes issued this cycle, summed over the ports.
    pub rmw_issued: Val,
    /// Slave errors this cycle, summed over the ports.
    pub errors: Val,
    /// A clear is pending (waiting for the votes before it) or running.
    pub clearing: Val,
    /// The unit holds nothing: no row, no valid line, nothing queued or in
    /// flight, not clearing, every validity map written (map mode).
    pub idle: Val,
    /// A clearing started this cycle.
    pub clear_taken: Val,
}

/// Width of a count of 0 ..= `n` events per cycle.
fn count_width(n: u32) -> u32 {
    super::pe_zi::bits_for(u64::from(n))
}

/// The unit in `m`: `rows` from the PP (see [`merge`]), the DSI at `base`,
/// the validity maps at `map_base` (`clear = "map"` only; unused
/// otherwise), `clear` a pulse, `upstream_idle` high when no more rows are
/// coming.
pub fn build(
    m: &mut ModuleBuilder,
    p: &EventorParams,
    rows: Stream,
    base: &Val,
    map_base: &Val,
    clear: &Val,
    upstream_idle: &Val,
) -> VoteUnit {
    let ports = p.vote.mem_ports;
    let mg = merge::build(m, p, rows);
    let clearing_w = m.wire("vu_clearing", Ty::bit());
    let idle_w = m.wire("vu_idle", Ty::bit());
    let upd = mg.updates;
    let upd_last = upd.last.clone().expect("updates have last");
    let token_info: Vec<(String, Val)> =
        merge::INFO_FIELDS.iter().map(|n| (n.to_string(), upd.field(n).expect("info field").clone())).collect();
    // the handshake of the updates, seen here
    let (upd2, upd_ready) = {
        let named: Vec<(&str, Val)> = vec![("block", upd.field("block").expect("block").clone()), ("mask", upd.field("mask").expect("mask").clone())];
        Stream::new(m, "vu_upd", &upd.valid, &named, None, Some(&upd_last))
    };
    let upd_valid = upd.valid.clone();
    upd.set_ready(m, &upd_ready);
    let token_taken = m.name("vu_token_taken", &(&(&upd_valid & &upd_ready) & &upd_last));
    let clear_pending = m.reg("vu_clear_pending", Ty::bit(), Some(0));
    let flush = m.name("vu_flush", &(&(upstream_idle & &mg.idle) | &clear_pending.q()));
    let hold = &clearing_w.v() | &clear_pending.q();
    let (c, _flushing) = cache::build(m, p, upd2, &hold, &flush);

    // dispatch: block b to port (b mod 16) mod P
    let ev = c.evictions.out;
    let blk = ev.field("block").expect("block").clone();
    let sel = |port: u32| -> Val {
        if ports == 1 {
            return Val::uint(1, 1);
        }
        let lowb = if blk.width() >= 4 { blk.bits(0, 4) } else { blk.extend(Ty::u(4)) };
        let mut any = Val::uint(1, 0);
        for i in 0..16u32 {
            if i % ports == port {
                any = &any | &lowb.equals(&Val::uint(4, u128::from(i)));
            }
        }
        any
    };
    let mut ready_any = Val::uint(1, 0);
    let mut port_outs = vec![];
    let fields: Vec<(String, Val)> = ev.fields.clone();
    for port in 0..ports {
        let s = m.name(&format!("vu_to{port}"), &sel(port));
        let named: Vec<(&str, Val)> = fields.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
        let (to, r) = Stream::new(m, &format!("vu_ev{port}"), &(&ev.valid & &s), &named, None, None);
        ready_any = &ready_any | &(&s & &r);
        port_outs.push(to.fifo(m, &format!("vu_pq{port}"), PORT_FIFO_DEPTH, MemStyle::Distributed));
    }
    let ev_nonempty = !&c.evictions.occupancy.is_zero();
    ev.set_ready(m, &ready_any);

    // clear: remembered, taken once every vote before it is in memory
    let drained_w = m.wire("vu_drained", Ty::bit());
    let clear_taken = m.name("vu_clear_taken", &(&clear_pending.q() & &drained_w.v()));
    m.when(clear, |m| m.set(&clear_pending, &Val::uint(1, 1))).elsewhen(&clear_taken, |m| m.set(&clear_pending, &Val::uint(1, 0)));
    let mut clearing = Val::uint(1, 0);
    let mut all_idle = Val::uint(1, 1);
    let cw = count_width(ports);
    let mut issued = Val::uint(cw, 0);
    let mut errors = Val::uint(cw, 0);
    let mut dirty = Val::uint(1, 0);
    // map mode: nothing more is coming to any port but what its queue holds
    let quiet_above = &(&(&c.clean & &!&ev_nonempty) & &(upstream_idle & &mg.idle)) & &!&(&clear_pending.q() | clear);
    for (port, q) in port_outs.into_iter().enumerate() {
        let q_empty = q.occupancy.is_zero();
        let wb_ok = &quiet_above & &q_empty;
        let io = rmw::build(m, p, port as u32, q.out, base, map_base, &clear_taken, &wb_ok);
        clearing = &clearing | &io.clearing;
        dirty = &dirty | &io.dirty;
        all_idle = &all_idle & &(&io.idle & &q_empty);
        issued = (&issued + &io.issued).bits(0, cw);
        errors = (&errors + &io.error).bits(0, cw);
    }
    m.assign(&clearing_w, &clearing);
    let drained = &(&c.clean & &!&ev_nonempty) & &(&all_idle & &!&clearing);
    m.assign(&drained_w, &drained);
    // map mode: not idle until every port's map is in memory
    let idle = &(&(&mg.idle & &drained_w.v()) & &!&clear_pending.q()) & &!&dirty;
    m.assign(&idle_w, &idle);
    VoteUnit {
        row_taken: mg.taken,
        token_taken,
        token_info,
        update_taken: c.update_taken,
        rmw_issued: issued,
        errors,
        clearing: &clearing_w.v() | &clear_pending.q(),
        idle: idle_w.v(),
        clear_taken,
    }
}
