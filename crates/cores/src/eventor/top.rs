//! Eventor's accelerator without its vote execute unit (Li et al., DAC 2022,
//! `000_634bd837200f18e6.txt`: "Canonical Projection Module",
//! "Proportional Projection Module", "Pipelined Workflow"): packets in, the
//! votes out as a stream, bit for bit as `docs/eventor-quantization.md`.
//!
//! ```text
//! s_axis_packets ─► loader ─┬─► Buf_H ─┐
//!                           ├─► Buf_E ─┴─► CP controller ─► PE_Z0 ─► Buf_I ──┐
//!                           └─► Buf_P ────────────────────────────────────┐  │
//!                                        CP info FIFO (drop counts) ──────┤  │
//!                                        PP controller + data allocator ◄─┴──┘
//!                                          └─► K x PE_Zi ─► vote queue ─► m_axis_votes
//! ```
//!
//! Every buffer is a double buffer ([`slamhdl_hdl::blocks::pingpong`]): the
//! loader fills packet k + 2 while the CP controller runs packet k + 1 and
//! the PP controller packet k, so a packet costs the largest of the three
//! (the PP's, for any K below `dim_z`) plus the hand-over cycles.
//!
//! * [`super::loader`]: the packet stream into Buf_H (`H'`, one item of
//!   nine entries, distributed RAM), Buf_P (`phi` and skip per plane,
//!   `dim_z` items, block RAM) and Buf_E (the events, `packet_size` items,
//!   block RAM); framing errors.
//! * [`super::cp`]: the canonical projection controller, PE_Z0
//!   ([`super::pe_z0`], latency 23) at one event per clock, the kept points
//!   into Buf_I (`packet_size` items, block RAM) and the packet's drop counts
//!   into a four-entry info FIFO.
//! * [`super::pp`]: the proportional projection controller, the data
//!   allocator (K `phi` registers) and the PE array ([`super::pe_array`]),
//!   one point per clock against K planes, the vote queue with credits.
//! * Here: the ports ([`super::interface`]), `start`, and the counters,
//!   updated when a packet's end beat leaves (`done`).
//!
//! Counters wrap modulo `2^width`. `overflow` is Buf_E's sticky flag (set by
//! a packet of more than `packet_size` events, cleared only by reset).

use slamhdl_hdl::blocks::pingpong::pingpong;
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field, Stream};
use slamhdl_hdl::ir::{Design, MemStyle, StreamRole};
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Ty, Val};

use super::interface::{ClearMode, EventorParams, CONTROL_OUTPUTS, PACKET_BEAT_BITS, VOTES_CONTROL_OUTPUTS, VOTE_LANE_BITS};
use super::pe_array::{self, PeArrayParams};
use super::{cp, loader, merge, pe_z0, pe_zi, pp, vote_unit};

/// Entries of the FIFO of per-packet info between the CP and the PP (two
/// would do: one per Buf_I bank).
pub const INFO_FIFO_DEPTH: u32 = 4;

/// Figures of a configuration, for the report.
#[derive(Clone, Debug, PartialEq)]
pub struct EventorInfo {
    /// DSP48E1 slices of the products under Yosys: PE_Z0's 12 plus 4 per PE_Zi.
    pub dsp48e1: u32,
    /// CP cycles of a packet of `E` events: `E + cp_overhead`.
    pub cp_overhead: u32,
    /// PP cycles of a packet of `n` Buf_I items with the output always
    /// ready: `groups (K + n) + pp_overhead`.
    pub pp_overhead: u32,
    /// Groups of K planes per packet.
    pub groups: u32,
    /// Width of a vote address.
    pub addr_bits: u32,
}

/// The figures of `p`.
pub fn info(p: &EventorParams) -> EventorInfo {
    EventorInfo {
        dsp48e1: 12 + pe_zi::dsp_count() * p.pe_count,
        cp_overhead: pe_z0::LATENCY + 3,
        pp_overhead: 2,
        groups: p.groups(),
        addr_bits: p.dsi.addr_bits(),
    }
}

/// The front end shared by both tops: the packet stream, the loader, the
/// buffers, the CP and the PP.
struct Front {
    /// The PP's vote rows ([`pp::Pp::votes`]).
    rows: Stream,
    /// A packet is in the front end (a buffer holds one, a controller runs
    /// or a row waits).
    busy: Val,
    /// Buf_E's sticky overflow.
    overflow: Val,
}

/// The front end in `m`, the stream let in while `running`; `coords`: the
/// rows carry the voxel coordinates.
fn front(m: &mut ModuleBuilder, p: &EventorParams, running: &Val, coords: bool) -> Result<Front, ElabError> {
    let pe_z0 = pe_z0::build(&p.prefix)?;
    let pe_array = pe_array::build(&p.prefix, &PeArrayParams { pe: p.dsi, pe_count: p.pe_count })?;
    let packets = stream_in(m, "packets", &[Field::new("word", Ty::u(PACKET_BEAT_BITS))], false, true);
    m.set_stream_role(
        "s_axis_packets",
        StreamRole {
            kind: "eventor_packets".into(),
            tuser: None,
            tlast: Some("last beat of a packet (its last event, or its last phi_by beat without events)".into()),
        },
    );
    let ld = loader::build(m, p, packets.into_stream(), running);
    let buf_h = pingpong(m, "buf_h", 1, MemStyle::Distributed, 1, ld.h);
    let buf_p = pingpong(m, "buf_p", p.dsi.dim_z, MemStyle::Block, 1, ld.phi);
    let buf_e = pingpong(m, "buf_e", p.packet_size, MemStyle::Block, 1, ld.events);
    // Buf_H holds one item per frame and Buf_P exactly dim_z: their lengths
    // are known; only Buf_E can overflow (Buf_I takes at most one item per
    // Buf_E item)
    for v in [&buf_h.frame_len, &buf_h.overflow, &buf_p.frame_len, &buf_p.overflow] {
        m.unread(v);
    }
    let c = cp::build(m, &pe_z0, &buf_h, &buf_e);
    let buf_i = pingpong(m, "buf_i", p.packet_size, MemStyle::Block, 1, c.points);
    m.unread(&buf_i.overflow);
    let info = c.info.fifo(m, "cp_info", INFO_FIFO_DEPTH, MemStyle::Distributed);
    let info_nonempty = !info.occupancy.is_zero();
    let q = pp::build(m, p, &pe_array, &buf_i, &buf_p, info.out, coords);
    let busy = &!&ld.idle
        | &(&(&buf_h.frame_valid | &buf_e.frame_valid) | &(&(&buf_p.frame_valid | &buf_i.frame_valid) | &(&!&c.idle | &!&q.idle)));
    let busy = &busy | &info_nonempty;
    Ok(Front { rows: q.votes, busy, overflow: buf_e.overflow })
}

/// The per-packet counters of both tops, updated in a `done` cycle from the
/// end row's `info` (its [`merge::INFO_FIELDS`]); `votes_now` votes are
/// added in each cycle.
struct Counters {
    outputs: Vec<(&'static str, Val)>,
}

fn counters(m: &mut ModuleBuilder, start: &Val, done: &Val, info: &dyn Fn(&str) -> Val, votes_now: &Val, pause: &Val) -> Counters {
    let reg32 = |m: &mut ModuleBuilder, n: &str| m.reg(&format!("{n}_q"), Ty::u(32), Some(0));
    let packets_done = reg32(m, "packets_done");
    let npw_t = reg32(m, "nonpositive_w");
    let oor_t = reg32(m, "canonical_out_of_range");
    let frame_err = reg32(m, "framing_errors");
    let last_pkt = reg32(m, "last_packet_cycles");
    let last_cp = reg32(m, "last_cp_cycles");
    let last_pp = reg32(m, "last_pp_cycles");
    let pkt_cyc = reg32(m, "packet_cycles");
    let votes_t = m.reg("votes_q", Ty::u(48), Some(0));
    let zero = |w: u32| Val::uint(w, 0);
    let (npw, oor, cpc, ppc, fe) = (info("nonpositive_w"), info("out_of_range"), info("cp_cycles"), info("pp_cycles"), info("framing_error"));
    m.when(start, |m| {
        for r in [&packets_done, &npw_t, &oor_t, &frame_err, &last_pkt, &last_cp, &last_pp, &pkt_cyc] {
            m.set(r, &zero(32));
        }
        m.set(&votes_t, &zero(48));
    })
    .otherwise(|m| {
        m.set(&votes_t, &(&votes_t.q() + votes_now).bits(0, 48));
        m.when(&!pause, |m| m.set(&pkt_cyc, &pkt_cyc.q().wrapping_inc()));
        m.when(done, |m| {
            m.set(&packets_done, &packets_done.q().wrapping_inc());
            m.set(&npw_t, &(&npw_t.q() + &npw).bits(0, 32));
            m.set(&oor_t, &(&oor_t.q() + &oor).bits(0, 32));
            m.set(&frame_err, &(&frame_err.q() + &fe).bits(0, 32));
            m.set(&last_cp, &cpc);
            m.set(&last_pp, &ppc);
            m.set(&last_pkt, &pkt_cyc.q().wrapping_inc());
            m.set(&pkt_cyc, &zero(32));
        });
    });
    Counters {
        outputs: vec![
            ("packets_done", packets_done.q()),
            ("nonpositive_w", npw_t.q()),
            ("canonical_out_of_range", oor_t.q()),
            ("votes", votes_t.q()),
            ("framing_errors", frame_err.q()),
            ("last_packet_cycles", last_pkt.q()),
            ("last_cp_cycles", last_cp.q()),
            ("last_pp_cycles", last_pp.q()),
        ],
    }
}

/// The valid lanes of a row (K <= 32), a 6-bit count.
fn row_votes(rows: &Stream, p: &EventorParams) -> Val {
    let a = p.dsi.addr_bits();
    let mut votes_now = Val::uint(6, 0);
    for k in 0..p.pe_count {
        let l = rows.field(&format!("lane{k}")).expect("lane").bits(a, 1);
        votes_now = (&votes_now + &l).bits(0, 6);
    }
    votes_now
}

/// Builds the vote-stream top `<prefix>_eventor_votes` (see the [module
/// doc](self)): the accelerator without its vote execute unit, the votes
/// out on `m_axis_votes`.
pub fn build_votes(p: &EventorParams) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&p.votes_top_name());
    m.set_doc("Eventor (DAC 2022) without its vote execute unit: packet loader, Buf_H/E/P/I double buffers, CP controller + PE_Z0, PP controller + K PE_Zi; votes out as a stream.");
    if let Some(e) = p.check() {
        m.error(format!("Eventor: {e}"));
        return m.finish();
    }
    let start = m.input("start", Ty::bit());
    let running = m.reg("running", Ty::bit(), Some(0));
    m.when(&start, |m| m.set(&running, &Val::uint(1, 1)));
    let f = front(&mut m, p, &running.q(), false)?;
    let q = f.rows;

    // the output: each lane {valid, 0.., address} in 32 bits
    let a = p.dsi.addr_bits();
    let lanes: Vec<(String, Val)> = (0..p.pe_count)
        .map(|k| {
            let l = q.field(&format!("lane{k}")).expect("lane").clone();
            let word = concat(&[l.bits(a, 1), Val::uint(VOTE_LANE_BITS - 1 - a, 0), l.bits(0, a)]);
            (format!("lane{k}"), word)
        })
        .collect();
    let g = |n: &str| q.field(n).expect("info field").clone();
    let last = q.last.clone().expect("the vote rows have last");
    let valid = q.valid.clone();
    let votes_now = row_votes(&q, p);
    let info: Vec<(&str, Val)> = merge::INFO_FIELDS.iter().map(|n| (*n, g(n))).collect();
    let named: Vec<(&str, Val)> = lanes.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let (out, out_ready) = Stream::new(&mut m, "votes_out", &valid, &named, None, Some(&last));
    q.set_ready(&mut m, &out_ready);
    let fields: Vec<Field> = (0..p.pe_count).map(|k| Field::new(&format!("lane{k}"), Ty::u(VOTE_LANE_BITS))).collect();
    stream_out(&mut m, "votes", &fields, false, true).connect(&mut m, out);
    m.set_stream_role(
        "m_axis_votes",
        StreamRole {
            kind: "eventor_votes".into(),
            tuser: None,
            tlast: Some("a packet's end beat (no valid lane), one per packet".into()),
        },
    );

    // counters, updated as the end beat leaves
    let fire = m.name("votes_fire", &(&valid & &out_ready));
    let done = m.name("done_w", &(&fire & &last));
    let info_of = |n: &str| info.iter().find(|(k, _)| *k == n).map(|(_, v)| v.clone()).expect("info field");
    let now = mux(&fire, &votes_now, &Val::uint(6, 0));
    let c = counters(&mut m, &start, &done, &info_of, &now, &Val::uint(1, 0));
    let get = |n: &str| c.outputs.iter().find(|(k, _)| *k == n).map(|(_, v)| v.clone()).expect("counter");
    let mut outputs: Vec<(&str, Val)> = vec![("busy", f.busy), ("done", done)];
    for n in ["packets_done", "nonpositive_w", "canonical_out_of_range", "votes", "framing_errors"] {
        outputs.push((n, get(n)));
    }
    outputs.push(("overflow", f.overflow));
    for n in ["last_packet_cycles", "last_cp_cycles", "last_pp_cycles"] {
        outputs.push((n, get(n)));
    }
    debug_assert!(outputs.iter().map(|o| o.0).eq(VOTES_CONTROL_OUTPUTS.iter().map(|o| o.0)));
    for (n, v) in &outputs {
        m.output_val(n, v);
    }
    m.finish()
}

/// Builds the top `<prefix>_eventor` (see the [module doc](self)): packets
/// in, the DSI in DRAM through `mem_ports` AXI4 masters, control and
/// counters out.
pub fn build(p: &EventorParams) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&p.top_name());
    m.set_doc("Eventor (DAC 2022): packet loader, Buf_H/E/P/I double buffers, CP controller + PE_Z0, PP controller + K PE_Zi, vote execute unit (merge, coalescing cache, read-modify-write with hazard windows) into the DSI in DRAM through AXI4.");
    if let Some(e) = p.check() {
        m.error(format!("Eventor: {e}"));
        return m.finish();
    }
    let start = m.input("start", Ty::bit());
    let clear = m.input("clear", Ty::bit());
    let base = m.input("dsi_base", Ty::u(32));
    let map_base = m.input("map_base", Ty::u(32));
    if p.vote.clear != ClearMode::Map {
        m.unread(&map_base);
    }
    let running = m.reg("running", Ty::bit(), Some(0));
    m.when(&start, |m| m.set(&running, &Val::uint(1, 1)));
    let f = front(&mut m, p, &running.q(), true)?;
    let q = f.rows;
    let a = p.dsi.addr_bits();
    let votes_now = row_votes(&q, p);
    let rows_fire_votes = m.wire("rows_votes", Ty::u(6));
    // the rows as the merger takes them: v<k>, x<k>, y<k>, z0, the info
    let rows = q.map(&mut m, "vu_rows", |fs| {
        let mut out = vec![];
        for (n, v) in fs {
            if let Some(k) = n.strip_prefix("lane") {
                out.push((format!("v{k}"), v.bits(a, 1)));
            } else {
                out.push((n.clone(), v.clone()));
            }
        }
        out
    });
    let front_idle = !&f.busy;
    let vu = vote_unit::build(&mut m, p, rows, &base, &map_base, &clear, &front_idle);
    m.assign(&rows_fire_votes, &mux(&vu.row_taken, &votes_now, &Val::uint(6, 0)));

    let done = m.name("done_w", &vu.token_taken);
    let info_of = |n: &str| vu.token_info.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone()).expect("info field");
    // the packet cycles do not count clearing (keyframe_cycles does)
    let c = counters(&mut m, &start, &done, &info_of, &rows_fire_votes.v(), &vu.clearing);
    let get = |n: &str| c.outputs.iter().find(|(k, _)| *k == n).map(|(_, v)| v.clone()).expect("counter");

    // the vote unit's counters
    let zero = |w: u32| Val::uint(w, 0);
    let updates = m.reg("block_updates_q", Ty::u(48), Some(0));
    let rmws = m.reg("block_rmws_q", Ty::u(48), Some(0));
    let errors = m.reg("axi_errors_q", Ty::u(32), Some(0));
    let clear_cyc = m.reg("last_clear_cycles_q", Ty::u(32), Some(0));
    let flush_cyc = m.reg("flush_cycles_q", Ty::u(32), Some(0));
    let upd_inc = mux(&vu.update_taken, &Val::uint(1, 1), &Val::uint(1, 0));
    let unit_busy = !&vu.idle;
    m.when(&start, |m| {
        for r in [&updates, &rmws] {
            m.set(r, &zero(48));
        }
        m.set(&errors, &zero(32));
        m.set(&flush_cyc, &zero(32));
    })
    .otherwise(|m| {
        m.set(&updates, &(&updates.q() + &upd_inc).bits(0, 48));
        m.set(&rmws, &(&rmws.q() + &vu.rmw_issued).bits(0, 48));
        m.set(&errors, &(&errors.q() + &vu.errors).bits(0, 32));
        m.when(&(&front_idle & &(&unit_busy & &!&vu.clearing)), |m| m.set(&flush_cyc, &flush_cyc.q().wrapping_inc()));
    });
    m.when(&clear, |m| m.set(&clear_cyc, &Val::uint(32, 1))).elsewhen(&vu.clearing, |m| m.set(&clear_cyc, &clear_cyc.q().wrapping_inc()));

    let busy = &f.busy | &unit_busy;
    let mut outputs: Vec<(&str, Val)> = vec![("busy", busy), ("done", done)];
    for n in ["packets_done", "nonpositive_w", "canonical_out_of_range", "votes", "framing_errors"] {
        outputs.push((n, get(n)));
    }
    outputs.push(("overflow", f.overflow));
    for n in ["last_packet_cycles", "last_cp_cycles", "last_pp_cycles"] {
        outputs.push((n, get(n)));
    }
    outputs.push(("clearing", vu.clearing.clone()));
    outputs.push(("last_clear_cycles", clear_cyc.q()));
    outputs.push(("flush_cycles", flush_cyc.q()));
    outputs.push(("block_updates", updates.q()));
    outputs.push(("block_rmws", rmws.q()));
    outputs.push(("axi_errors", errors.q()));
    debug_assert!(outputs.iter().map(|o| o.0).eq(CONTROL_OUTPUTS.iter().map(|o| o.0)));
    for (n, v) in &outputs {
        m.output_val(n, v);
    }
    m.finish()
}
