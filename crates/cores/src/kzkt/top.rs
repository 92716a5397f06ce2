//! The `P - K Z K^T` array's top `<prefix>_kzkt` (Piat et al. 2018,
//! section 6.2; `docs/kzkt.md`): `pe_count` PEs ([`super::pe`]) on `P` in
//! block RAM, `K` and `Z` loaded by the host, the result written back in
//! place; the streams and control ports of [`super::interface`].
//!
//! ```text
//! s_axis_load ─► loader ─┬─► P banks (bank k: columns j = k mod pe_count) ◄── write-back
//!                        ├─► K banks (bank k: rows j = k mod pe_count, 64-bit K_j)   │
//!                        └─► Z registers                                             │
//!   sequencer: Phase I  (KZ_ic, rows r pe_count + k on PE k) ─► KZ banks             │
//!              Phase II (row i broadcast, column r pe_count + k on PE k) ─► PEs ─────┘
//! P banks ─► unload (row-major, mirrored in symmetric mode) ─► FIFO ─► m_axis_p
//! ```
//!
//! * Phase I: in clock `2 r + c`, PE `k` computes `KZ_ic` of row `i = r
//!   pe_count + k` from its own `K` bank (`x = K_i`, `y = (Z_0c, Z_1c)`);
//!   the two components of a row go into its `KZ` bank as one 64-bit word.
//! * Phase II, row `i` at a time: the row's `KZ_i` is read from bank `i mod
//!   pe_count` and broadcast; in each clock PE `k` takes column `j = r
//!   pe_count + k` (`x = KZ_i`, `y = K_j`, `p = P_ij`) and writes `out_ij`
//!   back to `P_ij`'s word [`WRITE_BACK`] clocks later. Every word is read
//!   once and written once, so the update in place has no hazard. The
//!   symmetric mode starts each row at its diagonal's slot and masks the PEs
//!   left of it.
//! * Each phase waits for its last write-back ([`WRITE_BACK`] clocks) before
//!   the next: Phase II reads what Phase I wrote. [`KzktParams::compute_cycles`]
//!   is the whole count.
//! * Every PE runs in lockstep: one sequencer, one address and one set of
//!   tags for all; a PE whose row or column is out of range (or left of the
//!   diagonal) gets `valid = 0` and writes nothing.

use slamhdl_hdl::blocks::counter::counter;
use slamhdl_hdl::blocks::fsm::Fsm;
use slamhdl_hdl::blocks::pipe::Pipe;
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field, Stream};
use slamhdl_hdl::ir::{Design, MemStyle, StreamRole};
use slamhdl_hdl::module::addr_bits;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Ty, Val};

use super::interface::{KzktParams, CONTROL_OUTPUTS, OUT_FIFO_DEPTH, WRITE_BACK};
use super::pe;

/// Bits of a value `0 ..= max`.
fn bits_for(max: u32) -> u32 {
    (32 - max.leading_zeros()).max(1)
}

/// A position `x` in `0 .. n` with `x mod pe_count`, `floor(x /
/// pe_count)` and `x C` kept in registers, so that no address needs a
/// multiplier or a divider.
struct Walk {
    x: Val,
    k: Val,
    s: Val,
    base: Val,
    /// `x = n - 1`.
    last: Val,
}

/// A walk named `name` that advances on `step` (wrapping to 0 after `n -
/// 1`) and returns to 0 on `clear`.
fn walk(m: &mut ModuleBuilder, name: &str, p: &KzktParams, step: &Val, clear: Option<&Val>) -> Walk {
    let (n, pes, c) = (p.n, p.pe_count, p.slots());
    let x = m.reg(&format!("{name}_x"), Ty::u(bits_for(n - 1)), Some(0));
    let k = m.reg(&format!("{name}_k"), Ty::u(bits_for(pes - 1)), Some(0));
    let s = m.reg(&format!("{name}_s"), Ty::u(bits_for(c - 1)), Some(0));
    let aw = addr_bits(p.bank_depth());
    let base = m.reg(&format!("{name}_base"), Ty::u(aw), Some(0));
    let last = x.q().equals(&Val::uint(bits_for(n - 1), u128::from(n - 1)));
    let k_last = k.q().equals(&Val::uint(bits_for(pes - 1), u128::from(pes - 1)));
    let zero = |w: u32| Val::uint(w, 0);
    let regs = [(&x, x.q().width()), (&k, k.q().width()), (&s, s.q().width()), (&base, aw)];
    let advance = |m: &mut ModuleBuilder| {
        m.when(&last, |m| {
            for (r, w) in regs {
                m.set(r, &zero(w));
            }
        })
        .otherwise(|m| {
            m.set(&x, &x.q().wrapping_inc());
            m.set(&base, &(&base.q() + &Val::uint(bits_for(c), u128::from(c))).bits(0, aw));
            m.when(&k_last, |m| {
                m.set(&k, &zero(k.q().width()));
                m.set(&s, &s.q().wrapping_inc());
            })
            .otherwise(|m| m.set(&k, &k.q().wrapping_inc()));
        });
    };
    match clear {
        Some(clear) => {
            m.when(clear, |m| {
                for (r, w) in regs {
                    m.set(r, &zero(w));
                }
            })
            .elsewhen(step, advance);
        }
        None => {
            m.when(step, advance);
        }
    }
    Walk { x: x.q(), k: k.q(), s: s.q(), base: base.q(), last }
}

/// `vals[sel]` (a mux chain; `sel` below `vals.len()`).
fn select(sel: &Val, vals: &[Val]) -> Val {
    let mut out = vals[0].clone();
    for (i, v) in vals.iter().enumerate().skip(1) {
        out = mux(&sel.equals(&Val::uint(sel.width(), i as u128)), v, &out);
    }
    out
}

/// Builds the top `<prefix>_kzkt` (see the [module doc](self) and
/// [`super::interface`]).
pub fn build(p: &KzktParams) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&p.top_name());
    m.set_doc(&format!(
        "P - K Z K^T (Piat et al. 2018, 6.2): n = {}, {} PEs, binary32 {:?}{}; P in {} block RAM banks, updated in place; load/unload by AXI4-Stream.",
        p.n,
        p.pe_count,
        p.mode,
        if p.symmetric { ", symmetric" } else { "" },
        p.pe_count
    ));
    if let Some(e) = p.check() {
        m.error(format!("kzkt: {e}"));
        return m.finish();
    }
    let pe_design = pe::build(&p.prefix, p.mode)?;
    let (n, pes, c) = (p.n, p.pe_count, p.slots());
    let depth = p.bank_depth();
    let aw = addr_bits(depth);
    let sw = bits_for(c - 1);
    let kw = bits_for(pes - 1);
    let one = Val::uint(1, 1);
    let zero1 = Val::uint(1, 0);
    // the PEs whose column (row) in the last slot is still below n
    let last_count = n - (c - 1) * pes;

    let start = m.input("start", Ty::bit());
    let unload = m.input("unload", Ty::bit());
    let load_p = m.input("load_p", Ty::bit());
    let load = stream_in(&mut m, "load", &[Field::new("word", Ty::u(32))], false, true).into_stream();
    m.set_stream_role(
        "s_axis_load",
        StreamRole {
            kind: "kzkt_load".into(),
            tuser: None,
            tlast: Some("a load frame's last word (Z_11): P (when load_p), K, Z row-major".into()),
        },
    );

    let mut ctl = Fsm::new(&mut m, "ctl", &["idle", "kz", "kz_drain", "update", "update_drain", "unload"], "idle");
    let idle = ctl.is("idle");
    let in_kz = ctl.is("kz");
    let in_update = ctl.is("update");
    let in_unload = ctl.is("unload");
    let in_drain = &ctl.is("kz_drain") | &ctl.is("update_drain");
    let computing = &(&in_kz | &ctl.is("kz_drain")) | &(&in_update | &ctl.is("update_drain"));

    // ---- the loader: P, K, Z from s_axis_load (in idle only)
    let frame_open = m.reg("load_open", Ty::bit(), Some(0));
    let seg = m.reg("load_seg", Ty::u(2), Some(0)); // 0 P, 1 K, 2 Z, 3 past Z_11
    let kc = m.reg("load_kc", Ty::bit(), Some(0));
    let zc = m.reg("load_zc", Ty::u(2), Some(0));
    let word = load.field("word").expect("word").clone();
    let tlast = load.last.clone().expect("the load stream has tlast");
    // the unload's words still on their way out (read, or in the FIFO)
    let occupancy = m.wire("out_occupancy", Ty::u(bits_for(OUT_FIFO_DEPTH)));
    let rd_pending = m.reg("out_rd_pending", Ty::bit(), Some(0));
    let out_pending = m.name("out_pending", &(&!&occupancy.v().is_zero() | &rd_pending.q()));
    // a frame waits for the unload's last word, and a command taken in a
    // clock takes no beat in it: the loader never writes what an update or
    // an unload reads, and frames and commands come in the host's order
    let busy_w = m.wire("busy_w", Ty::bit());
    let start_take = m.name("start_take", &(&start & &!&busy_w.v()));
    let unload_take = m.name("unload_take", &(&(&unload & &!&busy_w.v()) & &!&start));
    let load_ready = m.name("load_ready", &(&(&idle & &!&out_pending) & &!&(&start_take | &unload_take)));
    let beat = m.name("load_beat", &(&load.valid & &load_ready));
    let seg_now = mux(&frame_open.q(), &seg.q(), &mux(&load_p, &Val::uint(2, 0), &Val::uint(2, 1)));
    let seg_now = m.name("load_seg_now", &seg_now);
    let is_seg = |v: u128| seg_now.equals(&Val::uint(2, v));
    let (in_p, in_k, in_z) = (is_seg(0), is_seg(1), is_seg(2));
    let frame_end = m.name("load_end", &(&beat & &tlast));
    // the walks over rows (a) and columns (b): the load's P and K, the unload
    let col_step = m.wire("col_step", Ty::bit());
    let row_step = m.wire("row_step", Ty::bit());
    let row = walk(&mut m, "row", p, &row_step.v(), Some(&frame_end));
    let col = walk(&mut m, "col", p, &col_step.v(), Some(&frame_end));
    let p_beat = &beat & &in_p;
    let k_beat = &beat & &in_k;
    let z_beat = &beat & &in_z;
    let z_last = zc.q().equals(&Val::uint(2, 3));
    let complete = &in_z & &z_last;
    m.when(&frame_end, |m| {
        m.set(&frame_open, &zero1);
        m.set(&seg, &Val::uint(2, 0));
        m.set(&kc, &zero1);
        m.set(&zc, &Val::uint(2, 0));
    })
    .elsewhen(&beat, |m| {
        m.set(&frame_open, &one);
        m.set(&seg, &seg_now);
        m.when(&(&p_beat & &(&row.last & &col.last)), |m| m.set(&seg, &Val::uint(2, 1)));
        m.when(&k_beat, |m| {
            m.set(&kc, &!&kc.q());
            m.when(&(&kc.q() & &row.last), |m| m.set(&seg, &Val::uint(2, 2)));
        });
        m.when(&z_beat, |m| {
            m.set(&zc, &zc.q().wrapping_inc());
            m.when(&z_last, |m| m.set(&seg, &Val::uint(2, 3)));
        });
    });
    let k_lo = m.register("load_k_lo", &word, Some(&(&k_beat & &!kc.q())), None);
    let z: Vec<Val> = (0..4u128)
        .map(|q| {
            let en = &z_beat & &zc.q().equals(&Val::uint(2, q));
            m.register(&format!("z{}{}", q / 2, q % 2), &word, Some(&en), Some(0))
        })
        .collect();
    let k_we = &k_beat & &kc.q();
    let k_wdata = concat(&[word.clone(), k_lo.clone()]);
    load.set_ready(&mut m, &load_ready);

    // ---- the unload's issue (credits for the output FIFO)
    let pend = mux(&rd_pending.q(), &Val::uint(1, 1), &Val::uint(1, 0));
    let credit = (&occupancy.v() + &pend).lt(&Val::uint(bits_for(OUT_FIFO_DEPTH), u128::from(OUT_FIFO_DEPTH)));
    let u_issue = m.name("unload_issue", &(&in_unload & &credit));
    m.set_next(&rd_pending, &u_issue);
    let u_last = &row.last & &col.last;
    m.assign(&col_step, &(&p_beat | &u_issue));
    m.assign(&row_step, &(&(&p_beat & &col.last) | &(&(&k_beat & &kc.q()) | &(&u_issue & &col.last))));
    // symmetric: (a, b) with b < a is read from (b, a)
    let mirrored = if p.symmetric { col.x.lt(&row.x) } else { zero1.clone() };
    // P_ab's word: the load's and the unload's
    let straight_addr = (&row.base + &col.s).bits(0, aw);
    let mirror_addr = (&col.base + &row.s).bits(0, aw);
    let u_addr = mux(&mirrored, &mirror_addr, &straight_addr);
    let u_bank = mux(&mirrored, &row.k, &col.k);

    // ---- the sequencer
    let t1 = counter("kz_t", u128::from(2 * c - 1)).enable(&in_kz).build(&mut m);
    let r1 = if t1.width > 1 { t1.count.bits(1, t1.width - 1) } else { Val::uint(1, 0) };
    let c1 = t1.count.bits(0, 1);
    let drain = counter("drain", u128::from(WRITE_BACK - 1)).enable(&in_drain).build(&mut m);
    let r2 = m.reg("upd_r", Ty::u(sw), Some(0));
    let row_end = r2.q().equals(&Val::uint(sw, u128::from(c - 1)));
    let i_step = &in_update & &row_end;
    let rowi = walk(&mut m, "upd_row", p, &i_step, None);
    // the next row's first slot: its diagonal's in symmetric mode
    let next_s = mux(&rowi.k.equals(&Val::uint(kw, u128::from(pes - 1))), &rowi.s.wrapping_inc(), &rowi.s);
    let next_first = if p.symmetric { mux(&rowi.last, &Val::uint(sw, 0), &next_s) } else { Val::uint(sw, 0) };
    m.when(&in_update, |m| {
        m.when(&row_end, |m| m.set(&r2, &next_first)).otherwise(|m| m.set(&r2, &r2.q().wrapping_inc()));
    });
    let update_last = &i_step & &rowi.last;

    ctl.transition(&mut m, "idle", &start_take, "kz");
    ctl.transition(&mut m, "idle", &unload_take, "unload");
    ctl.transition(&mut m, "kz", &t1.wrap, "kz_drain");
    ctl.transition(&mut m, "kz_drain", &drain.wrap, "update");
    ctl.transition(&mut m, "update", &update_last, "update_drain");
    ctl.transition(&mut m, "update_drain", &drain.wrap, "idle");
    ctl.transition(&mut m, "unload", &(&u_issue & &u_last), "idle");
    let finished = &ctl.is("update_drain") & &drain.wrap;
    ctl.finish(&mut m);

    // ---- issue: addresses, masks, tags (stage 0), the PEs' operands (stage 1)
    let mut tags = Pipe::new("iss", &one);
    let k_raddr = mux(&in_update, &r2.q(), &r1);
    let k_ren = &in_kz | &in_update;
    let upd_addr = (&rowi.base + &r2.q()).bits(0, aw);
    let p_raddr = mux(&in_unload, &u_addr, &upd_addr);
    let p_ren = &in_update | &u_issue;
    let r1_last = r1.equals(&Val::uint(r1.width(), u128::from(c - 1)));
    let at_diag = r2.q().equals(&rowi.s);
    let st = |v: &Val| tags.at(v, 0);
    let (s_ph2, s_c, s_sel, s_paddr, s_r1) = (st(&in_update), st(&c1), st(&rowi.k), st(&upd_addr), st(&r1));
    let ph2_1 = tags.delay_to(&mut m, "phase", &s_ph2, 1).v;
    let c_1 = tags.delay_to(&mut m, "c", &s_c, 1).v;
    let sel_1 = tags.delay_to(&mut m, "kz_sel", &s_sel, 1).v;
    let ph2_w = tags.delay_to(&mut m, "phase", &s_ph2, WRITE_BACK).v;
    let c_w = tags.delay_to(&mut m, "c", &s_c, WRITE_BACK).v;
    let paddr_w = tags.delay_to(&mut m, "p_addr", &s_paddr, WRITE_BACK).v;
    let r1_w = tags.delay_to(&mut m, "kz_addr", &s_r1, WRITE_BACK).v;
    let ustate = |m: &mut ModuleBuilder, n: &str, v: &Val| m.register(n, v, None, Some(0));
    let u_valid_1 = ustate(&mut m, "unload_valid_d1", &u_issue);
    let u_last_1 = ustate(&mut m, "unload_last_d1", &(&u_issue & &u_last));
    let u_bank_1 = ustate(&mut m, "unload_bank_d1", &u_bank);

    let k_style = if p.k_in_block_ram() { MemStyle::Block } else { MemStyle::Distributed };
    let mut kz_data = vec![];
    let mut p_data = vec![];
    let mut pe_io = vec![];
    for k in 0..pes {
        let p_bank = m.memory_styled(&format!("p_bank{k}"), Ty::u(32), depth, MemStyle::Block);
        let k_bank = m.memory_styled(&format!("k_bank{k}"), Ty::u(64), c, k_style);
        let kz_bank = m.memory_styled(&format!("kz_bank{k}"), Ty::u(64), c, k_style);
        let kk = Val::uint(kw, u128::from(k));
        // K: written by the loader, read by both phases
        m.mem_write(&k_bank, &(&k_we & &row.k.equals(&kk)), &row.s, &k_wdata);
        let kd = m.mem_read(&k_bank, &format!("k{k}_rdata"), &k_ren, &k_raddr);
        let kzd = m.mem_read(&kz_bank, &format!("kz{k}_rdata"), &in_update, &rowi.s);
        let pd = m.mem_read(&p_bank, &format!("p{k}_rdata"), &p_ren, &p_raddr);
        kz_data.push(kzd);
        p_data.push(pd.clone());
        // the PE's mask at issue
        let in_range1 = if k < last_count { one.clone() } else { !&r1_last };
        let in_range2 = if k < last_count { one.clone() } else { !&row_end };
        // k >= i mod pe_count (always so for the last PE)
        let right_of_diag = if p.symmetric && k + 1 < pes { &!&at_diag | &rowi.k.le(&kk) } else { one.clone() };
        let valid0 = &(&in_kz & &in_range1) | &(&in_update & &(&in_range2 & &right_of_diag));
        let valid_1 = m.register(&format!("pe{k}_valid_d1"), &valid0, None, Some(0));
        pe_io.push((p_bank, kz_bank, kd, pd, valid_1));
    }
    if pes == 1 {
        // one bank: nothing to select
        m.unread(&sel_1);
        m.unread(&u_bank_1);
    }
    let kz_sel = select(&sel_1, &kz_data);
    let (kz_lo, kz_hi) = (kz_sel.bits(0, 32), kz_sel.bits(32, 32));
    let y0_z = mux(&c_1, &z[1], &z[0]);
    let y1_z = mux(&c_1, &z[3], &z[2]);
    for (k, (p_bank, kz_bank, kd, pd, valid_1)) in pe_io.into_iter().enumerate() {
        let (k_lo_d, k_hi_d) = (kd.bits(0, 32), kd.bits(32, 32));
        let inst = m.instance(
            &format!("pe{k}"),
            &pe_design,
            &[
                ("ce", one.clone()),
                ("valid", valid_1),
                ("phase", ph2_1.clone()),
                ("x0", mux(&ph2_1, &kz_lo, &k_lo_d)),
                ("x1", mux(&ph2_1, &kz_hi, &k_hi_d)),
                ("y0", mux(&ph2_1, &k_lo_d, &y0_z)),
                ("y1", mux(&ph2_1, &k_hi_d, &y1_z)),
                ("p", pd),
            ],
        );
        let (v, res) = (inst.out("valid_out"), inst.out("result"));
        // Phase I: the row's two components into one KZ word
        let lo_en = &(&v & &!&ph2_w) & &!&c_w;
        let lo = m.register(&format!("pe{k}_kz_lo"), &res, Some(&lo_en), None);
        let kz_we = &(&v & &!&ph2_w) & &c_w;
        m.mem_write(&kz_bank, &kz_we, &r1_w, &concat(&[res.clone(), lo]));
        // Phase II: out_ij back to P_ij; the loader writes in idle only
        let kk = Val::uint(kw, k as u128);
        let load_we = &p_beat & &col.k.equals(&kk);
        let wb_we = &v & &ph2_w;
        let we = &load_we | &wb_we;
        m.mem_write(&p_bank, &we, &mux(&load_we, &straight_addr, &paddr_w), &mux(&load_we, &word, &res));
    }

    // ---- the unload's read data into the output FIFO and m_axis_p
    let rd_word = select(&u_bank_1, &p_data);
    let (rd, rd_ready) = Stream::new(&mut m, "p_rd", &u_valid_1, &[("word", rd_word)], None, Some(&u_last_1));
    m.unread(&rd_ready); // the credits keep the FIFO from filling
    let fifo = rd.fifo(&mut m, "p_out", OUT_FIFO_DEPTH, MemStyle::Distributed);
    m.assign(&occupancy, &fifo.occupancy);
    let so = stream_out(&mut m, "p", &[Field::new("word", Ty::u(32))], false, true);
    let out_last = fifo.out.last.clone().expect("the FIFO keeps last");
    let out_fire = &fifo.out.valid & &so.ready;
    let out_done = m.name("unload_done", &(&out_fire & &out_last));
    so.connect(&mut m, fifo.out);
    m.set_stream_role(
        "m_axis_p",
        StreamRole { kind: "kzkt_p".into(), tuser: None, tlast: Some("P_n-1,n-1, the unload's last word (P row-major)".into()) },
    );
    let unloading = m.reg("unloading", Ty::bit(), Some(0));
    m.when(&unload_take, |m| m.set(&unloading, &one)).elsewhen(&out_done, |m| m.set(&unloading, &zero1));
    let busy = &(&!&idle | &frame_open.q()) | &out_pending;
    let busy = m.name("busy_now", &busy);
    m.assign(&busy_w, &busy);

    // ---- status and counters
    let reg32 = |m: &mut ModuleBuilder, n: &str| m.reg(n, Ty::u(32), Some(0));
    let done = m.reg("done_q", Ty::bit(), Some(0));
    m.set_next(&done, &finished);
    let cyc = reg32(&mut m, "compute_cycles_q");
    m.when(&start_take, |m| m.set(&cyc, &Val::uint(32, 1))).elsewhen(&computing, |m| m.set(&cyc, &cyc.q().wrapping_inc()));
    let updates = reg32(&mut m, "updates_done_q");
    m.when(&finished, |m| m.set(&updates, &updates.q().wrapping_inc()));
    let loads = reg32(&mut m, "loads_done_q");
    let errors = reg32(&mut m, "framing_errors_q");
    m.when(&frame_end, |m| {
        m.set(&loads, &loads.q().wrapping_inc());
        m.when(&!&complete, |m| m.set(&errors, &errors.q().wrapping_inc()));
    });
    let ld_cnt = reg32(&mut m, "load_count");
    let ld_now = mux(&frame_open.q(), &ld_cnt.q(), &Val::uint(32, 0));
    let last_load = reg32(&mut m, "last_load_cycles_q");
    m.when(&frame_end, |m| {
        m.set(&last_load, &ld_now.wrapping_inc());
        m.set(&ld_cnt, &Val::uint(32, 0));
    })
    .elsewhen(&(&beat | &frame_open.q()), |m| m.set(&ld_cnt, &ld_now.wrapping_inc()));
    let ul_cnt = reg32(&mut m, "unload_count");
    let last_unload = reg32(&mut m, "last_unload_cycles_q");
    m.when(&unload_take, |m| m.set(&ul_cnt, &Val::uint(32, 1))).elsewhen(&unloading.q(), |m| m.set(&ul_cnt, &ul_cnt.q().wrapping_inc()));
    m.when(&out_done, |m| m.set(&last_unload, &ul_cnt.q().wrapping_inc()));

    let outputs: Vec<(&str, Val)> = vec![
        ("busy", busy),
        ("done", done.q()),
        ("compute_cycles", cyc.q()),
        ("updates_done", updates.q()),
        ("loads_done", loads.q()),
        ("framing_errors", errors.q()),
        ("last_load_cycles", last_load.q()),
        ("last_unload_cycles", last_unload.q()),
    ];
    debug_assert!(outputs.iter().map(|o| o.0).eq(CONTROL_OUTPUTS.iter().map(|o| o.0)));
    for (name, v) in &outputs {
        m.output_val(name, v);
    }
    m.finish()
}
