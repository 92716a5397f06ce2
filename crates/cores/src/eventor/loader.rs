//! Eventor's packet loader: the `s_axis_packets` stream (the beat layout of
//! [`super::interface`]) split into the three input buffers of the paper's
//! "Pipelined Workflow", Buf_H (`H'`), Buf_P (the `phi` table with the skip
//! flags) and Buf_E (the events). One beat per clock when the buffer the
//! beat goes to is free.
//!
//! # Guarantee
//!
//! * **Buf_H** gets one item per packet, the nine `H'` entries as fields
//!   `h00` .. `h22` (`sQ11.21`), with `last` (a frame of one item), when the
//!   ninth `H'` beat is accepted.
//! * **Buf_P** gets `dim_z` items per packet, plane 0 first: fields
//!   `phi_a`, `phi_bx`, `phi_by` (`sQ11.21`), `user` = the plane's skip bit,
//!   `last` on plane `dim_z - 1`; pushed with the plane's `phi_by` beat.
//! * **Buf_E** gets the packet's events in order, fields `x`, `y` (`sQ9.7`,
//!   `tdata[15:0]` and `tdata[31:16]`), `user` = 0, `last` on the event
//!   whose beat has `tlast`. A packet without events gets one item with
//!   `user` = 1 (no event) and `last` instead, so that no frame is empty;
//!   its `x` is raw 1 when the packet was cut short (a framing error), else
//!   0, so that the error reaches the counters with the packet.
//! * **Framing.** A `tlast` before the packet's last `phi_by` beat ends the
//!   packet early: the loader stops
//!   taking beats and completes the packet by itself (zeros for the missing
//!   `H'` and `phi` words, every plane from there on skipped, the no-event
//!   item in Buf_E), one item per clock, and then takes the next packet's
//!   first beat. Beats are taken only while `running` is 1.
//! * **Readiness.** `tready` is `running` and not completing a packet, and,
//!   on a beat that pushes an item, that buffer's input ready (a register
//!   of the double buffer): no combinational path from the output side.
//!
//! Registers (prefix `ld_`): the state `ld_state` (`H`, `MASK`, `PHI`,
//! `EVENTS`, `END`), the word index `ld_idx`, the word of a plane
//! `ld_sub`, the first eight `H'` words `ld_hbuf`, the skip mask `ld_mask`
//! (shifted right by one per plane), `ld_phi_a`, `ld_phi_bx`, and
//! `ld_pad` (completing a packet cut short).

use slamhdl_hdl::blocks::fsm::Fsm;
use slamhdl_hdl::blocks::stream::Stream;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ModuleBuilder, Ty, Val};

use super::interface::{mask_words, EventorParams, H_WORDS};
use super::pe_z0::{COEF_TY, EVENT_TY, H_PORTS};
use super::pe_zi::bits_for;

/// The loader's outputs: the three buffers' input streams and its flags.
pub struct Loaded {
    /// To Buf_H: one item of nine fields per packet.
    pub h: Stream,
    /// To Buf_P: one item per plane.
    pub phi: Stream,
    /// To Buf_E: the events, or one no-event item.
    pub events: Stream,
    /// Between packets (waiting for a packet's first beat).
    pub idle: Val,
}

/// The raw 32 bits of a word read as `sQ11.21`.
fn coef(word: &Val) -> Val {
    let v = word.as_signed().with_frac(COEF_TY.frac);
    debug_assert_eq!(v.ty(), COEF_TY);
    v
}

/// The loader of the top `m`, fed by `input` (field `word`, 32 bits, and
/// `last`); see the [module doc](self).
pub fn build(m: &mut ModuleBuilder, p: &EventorParams, input: Stream, running: &Val) -> Loaded {
    let dim_z = p.dsi.dim_z.max(1);
    let s_words = mask_words(dim_z);
    let iw = bits_for(u64::from((H_WORDS - 1).max(s_words - 1).max(dim_z - 1)));
    let mut fsm = Fsm::new(m, "ld", &["h", "mask", "phi", "events", "end"], "h");
    let idx = m.reg("ld_idx", Ty::u(iw), Some(0));
    let sub = m.reg("ld_sub", Ty::u(2), Some(0));
    let pad = m.reg("ld_pad", Ty::bit(), Some(0));
    let hbuf = m.reg("ld_hbuf", Ty::u(32 * (H_WORDS - 1)), Some(0));
    let mask_w = 32 * s_words;
    let mask = m.reg("ld_mask", Ty::u(mask_w), Some(0));
    let pa = m.reg("ld_phi_a", Ty::u(32), Some(0));
    let pbx = m.reg("ld_phi_bx", Ty::u(32), Some(0));

    let word = input.field("word").expect("the packet stream has a field `word`").clone();
    let tlast = input.last.clone().expect("the packet stream has tlast");
    let (in_h, in_mask, in_phi, in_ev, in_end) = (fsm.is("h"), fsm.is("mask"), fsm.is("phi"), fsm.is("events"), fsm.is("end"));
    let at = |v: u32| idx.q().equals(&Val::uint(iw, v.into()));
    let h_last_word = m.name("ld_h_last_word", &at(H_WORDS - 1));
    let mask_last = m.name("ld_mask_last", &at(s_words - 1));
    let last_plane = m.name("ld_last_plane", &at(dim_z - 1));
    let by_beat = m.name("ld_by_beat", &sub.q().equals(&Val::uint(2, 2)));
    let pad_q = pad.q();

    // the beat the loader works on: the input's, or a zero while padding
    let vb_valid = m.name("ld_vb_valid", &(&pad_q | &(&input.valid & running)));
    let zero32 = Val::uint(32, 0);
    let vb_word = m.name("ld_vb_word", &mux(&pad_q, &zero32, &word));
    let vb_last = m.name("ld_vb_last", &(&!&pad_q & &tlast));

    // Buf_H: the eight buffered words and this one
    let mut h_fields: Vec<(&str, Val)> = (0..H_WORDS - 1).map(|j| (H_PORTS[j as usize], coef(&hbuf.q().bits(32 * j, 32)))).collect();
    h_fields.push((H_PORTS[8], coef(&vb_word)));
    let h_valid = &(&vb_valid & &in_h) & &h_last_word;
    let one = Val::uint(1, 1);
    let (h, h_ready) = Stream::new(m, "ld_h", &h_valid, &h_fields, None, Some(&one));

    // Buf_P: a, bx, this word; skip = the mask's bit 0, or padding
    let skip = &mask.q().bit(0) | &pad_q;
    let p_valid = &(&vb_valid & &in_phi) & &by_beat;
    let p_fields = [("phi_a", coef(&pa.q())), ("phi_bx", coef(&pbx.q())), ("phi_by", coef(&vb_word))];
    let (phi, p_ready) = Stream::new(m, "ld_phi", &p_valid, &p_fields, Some(&skip), Some(&last_plane));

    // Buf_E: events, or the no-event item in state END
    let e_valid = &(&vb_valid & &in_ev) | &in_end;
    // the no-event item: x = 1 for a packet cut short (pad is still set)
    let end_x = concat(&[Val::uint(15, 0), pad_q.clone()]);
    let ex = mux(&in_end, &end_x, &vb_word.bits(0, 16)).as_signed().with_frac(EVENT_TY.frac);
    let ey = vb_word.bits(16, 16).as_signed().with_frac(EVENT_TY.frac);
    let e_last = &in_end | &vb_last;
    let (events, e_ready) = Stream::new(m, "ld_events", &e_valid, &[("x", ex), ("y", ey)], Some(&in_end), Some(&e_last));

    // whether the buffer this beat goes to takes it
    let ready_int = mux(
        &in_h,
        &(&!&h_last_word | &h_ready),
        &mux(&in_mask, &one, &mux(&in_phi, &(&!&by_beat | &p_ready), &(&in_ev & &e_ready))),
    );
    let ready_int = m.name("ld_ready_int", &ready_int);
    let vb_fire = m.name("ld_vb_fire", &(&vb_valid & &ready_int));
    input.set_ready(m, &(&(&(running & &!&pad_q) & &ready_int) & &!&in_end));

    let final_by = &by_beat & &last_plane;
    let early = &in_h | &(&in_mask | &(&in_phi & &!&final_by));
    let framing_error = m.name("ld_framing_error", &(&(&vb_fire & &vb_last) & &early));

    // the word index, the plane word, the buffers
    let idx0 = Val::uint(iw, 0);
    m.when(&vb_fire, |m| {
        m.when(&in_h, |m| {
            m.set(&idx, &mux(&h_last_word, &idx0, &idx.q().wrapping_inc()));
            m.when(&!&h_last_word, |m| m.set(&hbuf, &concat(&[vb_word.clone(), hbuf.q().bits(32, 32 * (H_WORDS - 2))])));
        })
        .elsewhen(&in_mask, |m| {
            m.set(&idx, &mux(&mask_last, &idx0, &idx.q().wrapping_inc()));
            let shifted = if s_words == 1 { vb_word.clone() } else { concat(&[vb_word.clone(), mask.q().bits(32, mask_w - 32)]) };
            m.set(&mask, &shifted);
        })
        .elsewhen(&in_phi, |m| {
            m.set(&sub, &mux(&by_beat, &Val::uint(2, 0), &sub.q().wrapping_inc()));
            m.when(&sub.q().equals(&Val::uint(2, 0)), |m| m.set(&pa, &vb_word));
            m.when(&sub.q().equals(&Val::uint(2, 1)), |m| m.set(&pbx, &vb_word));
            m.when(&by_beat, |m| {
                m.set(&idx, &mux(&last_plane, &idx0, &idx.q().wrapping_inc()));
                m.set(&mask, &mask.q().bits(1, mask_w - 1));
            });
        });
    });
    m.when(&framing_error, |m| m.set(&pad, &one));
    m.when(&(&in_end & &e_ready), |m| m.set(&pad, &Val::uint(1, 0)));

    fsm.transition(m, "h", &(&vb_fire & &h_last_word), "mask");
    fsm.transition(m, "mask", &(&vb_fire & &mask_last), "phi");
    let plane_done = &(&vb_fire & &final_by);
    fsm.transition(m, "phi", &(plane_done & &(&vb_last | &pad_q)), "end");
    fsm.transition(m, "phi", plane_done, "events");
    fsm.transition(m, "events", &(&vb_fire & &vb_last), "h");
    fsm.transition(m, "end", &e_ready, "h");
    let idle = &(&in_h & &idx.q().is_zero()) & &!&pad_q;
    fsm.finish(m);
    Loaded { h, phi, events, idle }
}
