//! Eventor's canonical projection controller (the paper's "CP Controller"):
//! takes a packet's `H'` from Buf_H and its events from Buf_E, streams the
//! events through PE_Z0 at one per clock and stores the kept canonical
//! points in Buf_I, with the packet's drop counts and CP cycles beside it.
//!
//! # Guarantee
//!
//! * **Taking a packet.** In state `IDLE` the controller takes a packet when
//!   Buf_H and Buf_E both hold one, Buf_I's producer bank is free (its input
//!   ready, a register) and the info FIFO has room. It then reads `H'`
//!   (state `HLOAD`, one cycle, Buf_H released), reads Buf_E's items at
//!   addresses `0 .. len - 1` one per clock (state `RUN`, Buf_E released
//!   with the last read), and waits for the last result (state `DRAIN`,
//!   [`super::pe_z0::LATENCY`] + 1 cycles).
//! * **Buf_I.** Every kept event (`keep`) is pushed as `(x0, y0)` in event
//!   order; the packet's final item has `last`: the last event's point if it
//!   is kept, else an item with `user` = 1 (no point). Buf_I's input ready
//!   cannot fall while a packet runs (its bank was free when the packet was
//!   taken and only this controller writes it), so PE_Z0 never stalls
//!   (`ce` = 1).
//! * **Info.** With the final item, one info item: `nonpositive_w` and
//!   `out_of_range` (the packet's drop counts, 16 bits: a packet has at most
//!   [`super::interface::MAX_PACKET_SIZE`] events), `framing_error` (the
//!   packet was cut short: its no-event item has `x` = raw 1) and `cycles` (the CP's
//!   cycles for the packet, from the cycle it is taken to the cycle its final
//!   item is stored, both included: `len + pe_z0::LATENCY + 3`).
//!
//! Registers (prefix `cp_`): `cp_state`, `cp_addr`, the held `H'` `cp_h00`
//! .. `cp_h22`, the counts `cp_nonpositive_w`, `cp_out_of_range`, the
//! cycle count `cp_cycles` and the end-of-packet delay line `cp_end_<k>`.

use slamhdl_hdl::blocks::fsm::Fsm;
use slamhdl_hdl::blocks::pingpong::PingPong;
use slamhdl_hdl::blocks::stream::Stream;
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{ModuleBuilder, Ty, Val};

use super::pe_z0::{self, COEF_TY, H_PORTS};

/// The CP's outputs.
pub struct Cp {
    /// To Buf_I: `x0`, `y0`, `user` (no point), `last`.
    pub points: Stream,
    /// To the info FIFO: `nonpositive_w`, `out_of_range` (u16),
    /// `framing_error` (bit), `cycles` (u32).
    pub info: Stream,
    /// In state `IDLE`.
    pub idle: Val,
}

/// `v` delayed by `n` clocks through registers `<name>_<k>` reset to 0.
pub(crate) fn delay(m: &mut ModuleBuilder, name: &str, v: &Val, n: u32) -> Val {
    let mut cur = v.clone();
    for k in 0..n {
        let r = m.reg(&format!("{name}_{k}"), v.ty(), Some(0));
        m.set_next(&r, &cur);
        cur = r.q();
    }
    cur
}

/// A bit as an unsigned value of `w` bits (a 0-or-1 increment).
pub(crate) fn bit_count(b: &Val, w: u32) -> Val {
    (&Val::uint(w, 0) + b).bits(0, w)
}

/// The controller in the top `m`, reading `buf_h` and `buf_e` (whose three
/// inputs it drives), with `bufi_ready` and `info_ready` the ready of the
/// streams it returns.
pub fn build(m: &mut ModuleBuilder, pe_z0: &Design, buf_h: &PingPong, buf_e: &PingPong) -> Cp {
    let mut fsm = Fsm::new(m, "cp", &["idle", "hload", "run", "drain"], "idle");
    let (in_idle, in_hload, in_run) = (fsm.is("idle"), fsm.is("hload"), fsm.is("run"));
    let aw = buf_e.read_addr.ty().width;
    let addr = m.reg("cp_addr", Ty::u(aw), Some(0));
    // Buf_I's and the info FIFO's readiness: wires read here, driven by
    // the streams' consumers through the ready wires of Stream::new
    let bufi_ready = m.wire("cp_bufi_free", Ty::bit());
    let info_ready = m.wire("cp_info_free", Ty::bit());
    let take = m.name(
        "cp_take",
        &(&(&(&in_idle & &buf_h.frame_valid) & &buf_e.frame_valid) & &(&bufi_ready.v() & &info_ready.v())),
    );

    // H': read at the take, held while the packet runs
    m.assign(&buf_h.read_enable, &take);
    m.assign(&buf_h.read_addr, &Val::uint(buf_h.read_addr.ty().width, 0));
    m.assign(&buf_h.release, &(&in_hload & &buf_h.read_valid));
    let mut h = vec![];
    for (j, name) in H_PORTS.iter().enumerate() {
        let r = m.reg(&format!("cp_{name}"), COEF_TY, Some(0));
        m.set_next(&r, &buf_h.read_data[j].1);
        m.set_enable(&r, &buf_h.read_valid);
        h.push(r.q());
    }

    // the events: addresses 0 .. len - 1, one per clock
    let len_w = buf_e.frame_len.width();
    let last_addr = (&buf_e.frame_len - &Val::uint(1, 1)).bits(0, len_w);
    let last_issue = m.name("cp_last_issue", &(&in_run & &addr.q().equals(&last_addr)));
    m.assign(&buf_e.read_enable, &in_run);
    m.assign(&buf_e.read_addr, &addr.q());
    m.assign(&buf_e.release, &last_issue);
    m.when(&take, |m| m.set(&addr, &Val::uint(aw, 0))).elsewhen(&in_run, |m| m.set(&addr, &addr.q().wrapping_inc()));

    let x = buf_e.read_data[0].1.clone();
    let y = buf_e.read_data[1].1.clone();
    let no_event = buf_e.read_user.clone().expect("Buf_E items have a user flag");
    let ev_valid = &buf_e.read_valid & &!&no_event;
    let framing = m.reg("cp_framing_error", Ty::bit(), Some(0));
    m.when(&take, |m| m.set(&framing, &Val::uint(1, 0)))
        .elsewhen(&(&(&buf_e.read_valid & &no_event) & &x.bits(0, 1)), |m| m.set(&framing, &Val::uint(1, 1)));
    let mut inputs: Vec<(&str, Val)> = vec![("ce", Val::uint(1, 1)), ("valid", ev_valid), ("x", x), ("y", y)];
    for (j, name) in H_PORTS.iter().enumerate() {
        inputs.push((name, h[j].clone()));
    }
    let pe = m.instance("pe_z0", pe_z0, &inputs);
    let end_out = delay(m, "cp_end", &last_issue, buf_e.latency + pe_z0::LATENCY);
    let end_out = m.name("cp_end_out", &end_out);
    let valid_out = pe.out("valid_out");
    let keep = m.name("cp_keep", &(&valid_out & &pe.out("keep")));

    // the packet's counts, this cycle's included
    let npw = m.reg("cp_nonpositive_w", Ty::u(16), Some(0));
    let oor = m.reg("cp_out_of_range", Ty::u(16), Some(0));
    let cyc = m.reg("cp_cycles", Ty::u(32), Some(0));
    let npw_now = (&npw.q() + &bit_count(&(&valid_out & &pe.out("nonpositive_w")), 16)).bits(0, 16);
    let oor_now = (&oor.q() + &bit_count(&(&valid_out & &pe.out("out_of_range")), 16)).bits(0, 16);
    let zero16 = Val::uint(16, 0);
    m.when(&take, |m| {
        m.set(&npw, &zero16);
        m.set(&oor, &zero16);
        m.set(&cyc, &Val::uint(32, 0));
    })
    .otherwise(|m| {
        m.set(&npw, &npw_now);
        m.set(&oor, &oor_now);
        m.when(&!&in_idle, |m| m.set(&cyc, &cyc.q().wrapping_inc()));
    });

    let no_point = &end_out & &!&keep;
    let (points, pr) = Stream::new(
        m,
        "cp_points",
        &(&keep | &end_out),
        &[("x0", pe.out("x0")), ("y0", pe.out("y0"))],
        Some(&no_point),
        Some(&end_out),
    );
    m.assign(&bufi_ready, &pr);
    let cycles = (&cyc.q() + &Val::uint(2, 2)).bits(0, 32);
    let (info, ir) = Stream::new(
        m,
        "cp_info",
        &end_out,
        &[("nonpositive_w", npw_now), ("out_of_range", oor_now), ("framing_error", framing.q()), ("cycles", cycles)],
        None,
        None,
    );
    m.assign(&info_ready, &ir);

    fsm.transition(m, "idle", &take, "hload");
    fsm.goto(m, "hload", "run");
    fsm.transition(m, "run", &last_issue, "drain");
    fsm.transition(m, "drain", &end_out, "idle");
    fsm.finish(m);
    Cp { points, info, idle: in_idle }
}
