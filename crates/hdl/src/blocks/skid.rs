//! A skid buffer: a two-entry stream buffer registered both ways.
//!
//! # Guarantee
//!
//! The output `valid` and beat come from registers (the main entry), and the
//! input `ready` is a register (`!skid_valid`): there is no combinational
//! path from the output's ready to the input's ready, nor from the input's
//! valid or beat to the output. A beat offered while the main entry is full
//! and not being read goes to the skid entry; the input then stops accepting
//! until the skid entry has moved to the main entry. Order is kept and no
//! beat is lost or sent twice. With the output ready always 1, one beat
//! passes per clock with a latency of one cycle; after back-pressure is
//! released it passes one beat per clock again. The buffer takes a beat in
//! every cycle where the input's valid and ready are 1, so a producer may
//! offer beats only when the (registered) ready is 1, without holding them.
//!
//! Registers, for a buffer named `n`: `n_valid` and `n_skid_valid` (reset to
//! 0), the main entry `n_<field>` and the skid entry `n_skid_<field>` per
//! field (no reset: datapath), and the flags in registers of their own
//! (`n_user`, `n_last`, `n_skid_user`, `n_skid_last`), so the fields may use
//! the full width of a value.

use crate::blocks::stream::Stream;
use crate::module::{ModuleBuilder, Reg};
use crate::value::{mux, Val};

/// The main and skid registers of one part of the beat.
struct Entry {
    main: Reg,
    skid: Reg,
    input: Val,
}

fn entry(m: &mut ModuleBuilder, name: &str, part: &str, input: &Val) -> Entry {
    let main = m.reg(&format!("{name}_{part}"), input.ty(), None);
    let skid = m.reg(&format!("{name}_skid_{part}"), input.ty(), None);
    Entry { main, skid, input: input.clone() }
}

/// Buffer `input` through a skid buffer whose registers are named `<name>_*`
/// (see the [module doc](self)); the output stream's ready wire is
/// `<name>_out_ready`.
#[track_caller]
pub fn skid(m: &mut ModuleBuilder, name: &str, input: Stream) -> Stream {
    let main_valid = m.reg(&format!("{name}_valid"), crate::Ty::bit(), Some(0));
    let skid_valid = m.reg(&format!("{name}_skid_valid"), crate::Ty::bit(), Some(0));
    let mut parts: Vec<(String, Val)> = input.fields.clone();
    if let Some(u) = &input.user {
        parts.push(("user".into(), u.clone()));
    }
    if let Some(l) = &input.last {
        parts.push(("last".into(), l.clone()));
    }
    let entries: Vec<Entry> = parts.iter().map(|(n, v)| entry(m, name, n, v)).collect();
    let nf = input.fields.len();
    let q: Vec<Val> = entries.iter().map(|e| e.main.q()).collect();
    let fields: Vec<(&str, Val)> = input.fields.iter().zip(&q).map(|(f, v)| (f.0.as_str(), v.clone())).collect();
    let mut flags = q[nf..].iter();
    let user = input.user.as_ref().and_then(|_| flags.next().cloned());
    let last = input.last.as_ref().and_then(|_| flags.next().cloned());
    let (out, out_ready) = Stream::new(m, &format!("{name}_out"), &main_valid.q(), &fields, user.as_ref(), last.as_ref());

    let in_ready = !skid_valid.q();
    let push = m.name(&format!("{name}_push"), &(&input.valid & &in_ready));
    let pop = &main_valid.q() & &out_ready;
    let main_free = &!main_valid.q() | &pop;
    // a full skid entry moves to main as soon as main is free; an incoming
    // beat (only while skid is empty) goes to main if it is free, else to skid
    let from_skid = &skid_valid.q() & &main_free;
    let to_main = &push & &main_free;
    let to_skid = &push & &!main_free.clone();
    let load_main = &from_skid | &to_main;
    for e in &entries {
        m.set_next(&e.main, &mux(&from_skid, &e.skid.q(), &e.input));
        m.set_enable(&e.main, &load_main);
        m.set_next(&e.skid, &e.input);
        m.set_enable(&e.skid, &to_skid);
    }
    m.set_next(&main_valid, &mux(&load_main, &Val::bool(true), &(&main_valid.q() & &!pop.clone())));
    m.set_next(&skid_valid, &mux(&from_skid, &Val::bool(false), &(&skid_valid.q() | &to_skid)));
    input.set_ready(m, &in_ready);
    out
}

impl Stream {
    /// This stream through a [`skid`] buffer named `name`.
    #[track_caller]
    pub fn skid(self, m: &mut ModuleBuilder, name: &str) -> Stream {
        skid(m, name, self)
    }
}
