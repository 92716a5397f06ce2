//! A round-robin arbiter: `n` streams of the same beat shape into one.
//!
//! # Guarantee
//!
//! The output carries the beats of the inputs, each exactly once and each
//! input's in its own order, with one more field, `source` (unsigned,
//! `max(1, ceil(log2 n))` bits): the index of the input the beat came from.
//! Arbitration is per beat (`last` is carried, not used to hold a grant).
//!
//! * Round robin: the register `<name>_last` holds the index of the input
//!   whose beat transferred last (reset: `n - 1`, so input 0 comes first).
//!   When no beat is waiting on the output, the winner is the first valid
//!   input in the order `last + 1, last + 2, ..., last + n` (mod `n`). So after
//!   input `i` wins, every other input that is valid wins before `i` does
//!   again: an input waits for at most `n - 1` other beats, none starves.
//! * The output follows the AXI4-Stream rule: once the output is valid and
//!   not ready, the winner is locked (`<name>_locked`, `<name>_locked_sel`)
//!   and the output holds that beat until it transfers, even if an input of
//!   higher priority becomes valid meanwhile (its inputs must follow the
//!   rule too).
//! * Input `i`'s ready is 1 exactly when its beat transfers: `i` is the
//!   winner, valid, and the output is ready. The ready path is combinational
//!   (put a [`skid`] buffer after the arbiter to register it).
//!
//! [`skid`]: crate::blocks::skid::skid

use crate::blocks::stream::Stream;
use crate::module::{addr_bits, ModuleBuilder};
use crate::ty::Ty;
use crate::value::{mux, Val};

/// Merge `inputs` (at least one, all of the same beat shape and without a
/// field named `source`) into one stream by round robin (see the
/// [module doc](self)); registers are named `<name>_*`.
#[track_caller]
pub fn arbiter(m: &mut ModuleBuilder, name: &str, inputs: Vec<Stream>) -> Stream {
    let n = inputs.len() as u32;
    if n == 0 {
        m.error(format!("arbiter `{name}` has no input"));
        let (s, _) = Stream::new(m, &format!("{name}_out"), &Val::bool(false), &[], None, None);
        return s;
    }
    let layout = inputs[0].layout();
    for (i, s) in inputs.iter().enumerate() {
        if s.layout() != layout {
            m.error(format!("arbiter `{name}`: input {i}'s beat {:?} differs from input 0's {:?}", s.layout(), layout));
        }
    }
    if inputs[0].field("source").is_some() {
        m.error(format!("arbiter `{name}`: the inputs already have a field `source`"));
    }
    let k = addr_bits(n);
    let idx = |i: u32| Val::uint(k, i as u128);
    let last = m.reg(&format!("{name}_last"), Ty::u(k), Some((n - 1) as i128));
    let locked = m.reg(&format!("{name}_locked"), Ty::bit(), Some(0));
    let locked_sel = m.reg(&format!("{name}_locked_sel"), Ty::u(k), Some(0));
    let valids: Vec<Val> = inputs.iter().map(|s| s.valid.clone()).collect();
    // the round-robin choice for each value of `last`
    let choice = |l: u32| {
        let mut c = idx(l);
        for j in (1..=n).rev() {
            let i = (l + j) % n;
            c = mux(&valids[i as usize], &idx(i), &c);
        }
        c
    };
    let mut rr = choice(n - 1);
    for l in (0..n - 1).rev() {
        rr = mux(&last.q().equals(&idx(l)), &choice(l), &rr);
    }
    let sel = m.name(&format!("{name}_sel"), &mux(&locked.q(), &locked_sel.q(), &rr));
    let is: Vec<Val> = (0..n).map(|i| sel.equals(&idx(i))).collect();
    // the winner's valid, fields and flags
    let pick = |vals: Vec<Val>| {
        let mut v = vals[n as usize - 1].clone();
        for i in (0..n as usize - 1).rev() {
            v = mux(&is[i], &vals[i], &v);
        }
        v
    };
    let valid = m.name(&format!("{name}_valid"), &pick(valids.clone()));
    let mut fields: Vec<(String, Val)> = vec![];
    for (f, (fname, _)) in layout.fields.iter().enumerate() {
        let v = pick(inputs.iter().map(|s| s.fields[f].1.clone()).collect());
        fields.push((fname.clone(), v));
    }
    fields.push(("source".into(), sel.clone()));
    let user = layout.user.then(|| pick(inputs.iter().map(|s| s.user.clone().expect("same layout")).collect()));
    let last_flag = layout.last.then(|| pick(inputs.iter().map(|s| s.last.clone().expect("same layout")).collect()));
    let named: Vec<(&str, Val)> = fields.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let (out, out_ready) = Stream::new(m, &format!("{name}_out"), &valid, &named, user.as_ref(), last_flag.as_ref());
    let fire = &valid & &out_ready;
    m.set_next(&last, &sel);
    m.set_enable(&last, &fire);
    m.set_next(&locked, &(&valid & &!out_ready.clone()));
    m.set_next(&locked_sel, &sel);
    for (s, is_i) in inputs.into_iter().zip(&is) {
        s.set_ready(m, &(&fire & is_i));
    }
    out
}
