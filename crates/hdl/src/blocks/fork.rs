//! Fork: one stream to `n`, every output must take every beat.
//!
//! # Guarantee
//!
//! Each output carries every input beat exactly once, in order, with the
//! input's fields and flags. The outputs take a beat independently: output
//! `i` is valid while the input is valid and `i` has not taken the current
//! beat yet (the register `<name>_taken<i>`, reset to 0); the input's beat
//! is consumed (input ready) in the cycle where every output has taken it or
//! is taking it, and an output that took it early is not offered it again.
//! The input's ready depends combinationally on the outputs' readies. Each
//! output follows the AXI4-Stream rule when the input does.

use crate::blocks::stream::Stream;
use crate::module::ModuleBuilder;
use crate::ty::Ty;
use crate::value::{mux, Val};

/// Copy `input` to `n` (at least 1) output streams named `<name>_out<i>`
/// (see the [module doc](self)).
#[track_caller]
pub fn fork(m: &mut ModuleBuilder, name: &str, input: Stream, n: usize) -> Vec<Stream> {
    if n == 0 {
        m.error(format!("fork `{name}` has no output"));
    }
    let fields: Vec<(&str, Val)> = input.fields.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let mut outs = vec![];
    let mut taken = vec![];
    let mut valids = vec![];
    let mut readies = vec![];
    for i in 0..n {
        let t = m.reg(&format!("{name}_taken{i}"), Ty::bit(), Some(0));
        let valid = &input.valid & &!t.q();
        let (s, ready) = Stream::new(m, &format!("{name}_out{i}"), &valid, &fields, input.user.as_ref(), input.last.as_ref());
        outs.push(s);
        taken.push(t);
        valids.push(valid);
        readies.push(ready);
    }
    let mut all = Val::bool(true);
    for (t, r) in taken.iter().zip(&readies) {
        all = &all & &(&t.q() | r);
    }
    let all = m.name(&format!("{name}_in_ready"), &all);
    for ((t, v), r) in taken.iter().zip(&valids).zip(&readies) {
        m.set_next(t, &mux(&all, &Val::bool(false), &(&t.q() | &(v & r))));
    }
    input.set_ready(m, &all);
    outs
}
