//! Eventor's proportional projection controller and data allocator (the
//! paper's "PP Controller" and "Data Allocator"): for each group of K planes
//! it loads their `phi` from Buf_P into the K PE_Zi, then sweeps the
//! packet's canonical points from Buf_I through the PE array, one point per
//! clock, and queues the votes for `m_axis_votes`.
//!
//! # Guarantee
//!
//! * **Taking a packet.** In state `IDLE` the controller takes a packet when
//!   Buf_I and Buf_P both hold one and its info item (from the CP) is
//!   there. For each group `g = 0, 1, .., ceil(dim_z / K) - 1`: state
//!   `PLOAD` reads planes `g K .. g K + K - 1` of Buf_P (one per clock, K
//!   cycles; planes past `dim_z - 1` read plane `dim_z - 1` and give no vote
//!   in the array), then state `SWEEP` reads Buf_I's items `0 .. len - 1`,
//!   one per clock while the vote queue has room. After the last group
//!   state `ENDTOK` issues the packet's end token, releasing Buf_I and
//!   Buf_P and taking the info item.
//! * **Coordinates.** Built with `coords`, each row also carries, per lane
//!   `k`, the voxel `x<k>`, `y<k>` of its vote and the row's first plane
//!   `z0` (lane `k` is plane `z0 + k`), for the vote execute unit
//!   ([`super::merge`]).
//! * **Votes.** Each point read gives, [`super::pe_zi::LATENCY`] + 1 cycles
//!   later, K lanes (valid bit and address) for planes `g K + k`; a lane
//!   row with at least one vote is queued, an empty one is dropped. The end
//!   token gives one queued row with no vote, `last` = 1, and the packet's
//!   info (the CP's drop counts and cycles, the PP's cycles).
//! * **Flow control by credits.** The vote queue is a FIFO of
//!   [`VOTE_FIFO_DEPTH`] rows. A credit counter starts at that depth, loses
//!   one per read issued (point or end token) and gains one per row taken
//!   from the queue or dropped: a read is issued only with a credit, so
//!   the queue never overflows and the PE array never stalls (`ce` = 1),
//!   while the queue's output follows the AXI4-Stream rules. With the
//!   output always ready, one point is read per clock.
//! * **Cycles.** The PP's cycles for a packet run from the cycle it is taken
//!   to the cycle its end token is issued, both included:
//!   `1 + G (K + len) + 1` with the output always ready (G groups).
//!
//! Registers (prefix `pp_`): `pp_state`, the plane base `pp_base`, the load
//! index `pp_j`, the array's plane `pp_z`, the read address `pp_addr`, the
//! K `phi` registers `pp_phi_<k>_*`, the credit counter `pp_credit`, the
//! cycle count `pp_cycles` and the delay lines `pp_tag_<k>`, `pp_tok_<k>`,
//! `pp_info_<k>`.

use slamhdl_hdl::blocks::fsm::Fsm;
use slamhdl_hdl::blocks::pingpong::PingPong;
use slamhdl_hdl::blocks::stream::Stream;
use slamhdl_hdl::ir::{Design, MemStyle};
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ModuleBuilder, Ty, Val};

use super::cp::{bit_count, delay};
use super::interface::EventorParams;
use super::pe_z0::COEF_TY;
use super::pe_zi::{self, bits_for};

/// Rows of the vote queue.
pub const VOTE_FIFO_DEPTH: u32 = 16;

/// The PP's output: the vote rows and, on the end row, the packet's info.
pub struct Pp {
    /// Rows: fields `lane<k>` (`1 + addr_bits` bits: valid, address) and
    /// `nonpositive_w`, `out_of_range`, `cp_cycles`, `pp_cycles`,
    /// `framing_error`; `last` on the end row.
    pub votes: Stream,
    /// In state `IDLE` with no read in flight and the queue empty.
    pub idle: Val,
}

/// The controller in the top `m`, reading `buf_i` and `buf_p` (whose inputs
/// it drives) and taking `info` (fields `nonpositive_w`, `out_of_range`,
/// `framing_error`, `cycles`) once per packet.
pub fn build(m: &mut ModuleBuilder, p: &EventorParams, pe_array: &Design, buf_i: &PingPong, buf_p: &PingPong, info: Stream, coords: bool) -> Pp {
    let k_n = p.pe_count;
    let dim_z = p.dsi.dim_z;
    let zb = p.dsi.z_bits();
    let bw = bits_for(u64::from(dim_z + k_n));
    let mut fsm = Fsm::new(m, "pp", &["idle", "pload", "sweep", "endtok"], "idle");
    let (in_idle, in_pload, in_sweep, in_endtok) = (fsm.is("idle"), fsm.is("pload"), fsm.is("sweep"), fsm.is("endtok"));
    let base = m.reg("pp_base", Ty::u(bw), Some(0));
    let jw = bits_for(u64::from(k_n - 1));
    let j = m.reg("pp_j", Ty::u(jw), Some(0));
    let z = m.reg("pp_z", Ty::u(zb), Some(0));
    let aw = buf_i.read_addr.ty().width;
    let addr = m.reg("pp_addr", Ty::u(aw), Some(0));
    let cw = bits_for(u64::from(VOTE_FIFO_DEPTH));
    let credit = m.reg("pp_credit", Ty::u(cw), Some(i128::from(VOTE_FIFO_DEPTH)));
    let has_credit = m.name("pp_has_credit", &!credit.q().is_zero());

    let take = m.name("pp_take", &(&(&(&in_idle & &buf_i.frame_valid) & &buf_p.frame_valid) & &info.valid));

    // PLOAD: planes base + j, clamped to dim_z - 1
    let plane = &base.q() + &j.q();
    let top_plane = Val::uint(bw + 1, u128::from(dim_z - 1));
    let plane = mux(&plane.gt(&top_plane), &top_plane, &plane).bits(0, buf_p.read_addr.ty().width);
    let j_last = m.name("pp_j_last", &j.q().equals(&Val::uint(jw, u128::from(k_n - 1))));
    m.assign(&buf_p.read_enable, &in_pload);
    m.assign(&buf_p.read_addr, &plane);
    m.when(&take, |m| m.set(&j, &Val::uint(jw, 0)))
        .elsewhen(&in_pload, |m| m.set(&j, &mux(&j_last, &Val::uint(jw, 0), &j.q().wrapping_inc())));
    // the K phi registers: a shift chain, the newest plane enters at K - 1
    let mut phi: Vec<[Val; 4]> = vec![];
    let mut regs = vec![];
    for k in 0..k_n {
        let r = [
            m.reg(&format!("pp_phi_{k}_a"), COEF_TY, Some(0)),
            m.reg(&format!("pp_phi_{k}_bx"), COEF_TY, Some(0)),
            m.reg(&format!("pp_phi_{k}_by"), COEF_TY, Some(0)),
            m.reg(&format!("pp_phi_{k}_skip"), Ty::bit(), Some(0)),
        ];
        phi.push([r[0].q(), r[1].q(), r[2].q(), r[3].q()]);
        regs.push(r);
    }
    let skip_in = buf_p.read_user.clone().expect("Buf_P items carry the skip flag");
    for k in 0..k_n as usize {
        let src: [Val; 4] = if k + 1 < k_n as usize {
            phi[k + 1].clone()
        } else {
            [buf_p.read_data[0].1.clone(), buf_p.read_data[1].1.clone(), buf_p.read_data[2].1.clone(), skip_in.clone()]
        };
        for (r, v) in regs[k].iter().zip(src.iter()) {
            m.set_next(r, v);
            m.set_enable(r, &buf_p.read_valid);
        }
    }

    // SWEEP: the points, one per clock with a credit
    let len_w = buf_i.frame_len.width();
    let last_addr = (&buf_i.frame_len - &Val::uint(1, 1)).bits(0, len_w);
    let issue_read = m.name("pp_issue_read", &(&in_sweep & &has_credit));
    let sweep_end = m.name("pp_sweep_end", &(&issue_read & &addr.q().equals(&last_addr)));
    let next_base = &base.q() + &Val::uint(bits_for(u64::from(k_n)), u128::from(k_n));
    let last_group = m.name("pp_last_group", &next_base.ge(&Val::uint(bw, u128::from(dim_z))));
    m.assign(&buf_i.read_enable, &issue_read);
    m.assign(&buf_i.read_addr, &addr.q());
    m.when(&sweep_end, |m| m.set(&addr, &Val::uint(aw, 0))).elsewhen(&issue_read, |m| m.set(&addr, &addr.q().wrapping_inc()));
    m.when(&take, |m| m.set(&base, &Val::uint(bw, 0)))
        .elsewhen(&(&sweep_end & &!&last_group), |m| m.set(&base, &next_base.bits(0, bw)));
    m.when(&(&in_pload & &j_last), |m| m.set(&z, &base.q().bits(0, zb)));

    // ENDTOK: the end token, releasing the packet
    let issue_tok = m.name("pp_issue_tok", &(&in_endtok & &has_credit));
    m.assign(&buf_i.release, &issue_tok);
    m.assign(&buf_p.release, &issue_tok);
    let cyc = m.reg("pp_cycles", Ty::u(32), Some(0));
    m.when(&take, |m| m.set(&cyc, &Val::uint(32, 0))).elsewhen(&!&in_idle, |m| m.set(&cyc, &cyc.q().wrapping_inc()));
    let pp_cycles = (&cyc.q() + &Val::uint(2, 2)).bits(0, 32);
    let f = |n: &str| info.field(n).unwrap_or_else(|| panic!("the info stream has field `{n}`")).clone();
    let tok_info = concat(&[f("framing_error"), pp_cycles, f("cycles"), f("out_of_range"), f("nonpositive_w")]);
    info.set_ready(m, &issue_tok);

    // the PE array on the point read one cycle ago
    let no_point = buf_i.read_user.clone().expect("Buf_I items have a user flag");
    let pt_valid = &buf_i.read_valid & &!&no_point;
    let mut inputs: Vec<(String, Val)> = vec![
        ("ce".into(), Val::uint(1, 1)),
        ("in_valid".into(), pt_valid),
        ("x0".into(), buf_i.read_data[0].1.clone()),
        ("y0".into(), buf_i.read_data[1].1.clone()),
        ("z".into(), z.q()),
    ];
    for (k, v) in phi.iter().enumerate() {
        for (n, x) in ["phi_a", "phi_bx", "phi_by", "skip"].iter().zip(v.iter()) {
            inputs.push((format!("{n}_{k}"), x.clone()));
        }
    }
    let refs: Vec<(&str, Val)> = inputs.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let pe = m.instance("pe_array", pe_array, &refs);
    let lat = buf_i.latency + pe_zi::LATENCY;
    // the voxel coordinates: on the rows with `coords`, else the address holds them
    let mut coord_fields = vec![];
    for k in 0..k_n {
        for (o, f) in [("vote_x", "x"), ("vote_y", "y")] {
            let v = pe.out(&format!("{o}_{k}"));
            if coords {
                coord_fields.push((format!("{f}{k}"), v));
            } else {
                m.unread(&v);
            }
        }
    }
    if coords {
        coord_fields.push(("z0".to_string(), delay(m, "pp_zrow", &z.q(), lat)));
    }
    let tag = delay(m, "pp_tag", &issue_read, lat);
    let tok = delay(m, "pp_tok", &issue_tok, lat);
    let tinfo = delay(m, "pp_info", &mux(&issue_tok, &tok_info, &Val::uint(tok_info.width(), 0)), lat);

    let mut lanes = vec![];
    let mut any = Val::uint(1, 0);
    for k in 0..k_n {
        let v = pe.out(&format!("vote_valid_{k}"));
        any = &any | &v;
        lanes.push((format!("lane{k}"), concat(&[v, pe.out(&format!("vote_addr_{k}"))])));
    }
    let any = m.name("pp_any_vote", &any);
    let push = m.name("pp_push", &(&(&tag & &any) | &tok));
    let dropped = m.name("pp_dropped", &(&tag & &!&any));
    let mut fields: Vec<(&str, Val)> = lanes.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    fields.push(("nonpositive_w", tinfo.bits(0, 16)));
    fields.push(("out_of_range", tinfo.bits(16, 16)));
    fields.push(("cp_cycles", tinfo.bits(32, 32)));
    fields.push(("pp_cycles", tinfo.bits(64, 32)));
    fields.push(("framing_error", tinfo.bits(96, 1)));
    for (n, v) in &coord_fields {
        fields.push((n.as_str(), v.clone()));
    }
    // the queue never refuses a row (credits), so its ready is not read
    let (rows, rows_ready) = Stream::new(m, "pp_rows", &push, &fields, None, Some(&tok));
    m.unread(&rows_ready);
    let q = rows.fifo(m, "pp_votes", VOTE_FIFO_DEPTH, MemStyle::Distributed);
    // the queue's output, passed through to see its handshake
    let names: Vec<(String, Val)> = q.out.fields.clone();
    let named: Vec<(&str, Val)> = names.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let (votes, ready) = Stream::new(m, "pp_out", &q.out.valid, &named, None, q.out.last.as_ref());
    let pop = m.name("pp_pop", &(&q.out.valid & &ready));
    q.out.set_ready(m, &ready);

    // credits: - issue + pop + dropped (at most one issue, one pop and one drop per cycle)
    let issue = &issue_read | &issue_tok;
    let up = &bit_count(&pop, cw + 1) + &bit_count(&dropped, cw + 1);
    let next = (&(&credit.q() + &up) - &bit_count(&issue, cw + 1)).bits(0, cw);
    m.set_next(&credit, &next);

    fsm.transition(m, "idle", &take, "pload");
    fsm.transition(m, "pload", &j_last, "sweep");
    fsm.transition(m, "sweep", &(&sweep_end & &last_group), "endtok");
    fsm.transition(m, "sweep", &sweep_end, "pload");
    fsm.transition(m, "endtok", &issue_tok, "idle");
    fsm.finish(m);
    let full = credit.q().equals(&Val::uint(cw, u128::from(VOTE_FIFO_DEPTH)));
    Pp { votes, idle: &in_idle & &full }
}
