//! Join: `n` streams to one, a beat when every input has one.
//!
//! # Guarantee
//!
//! The output is valid when every input is valid; its beat is the fields of
//! input 0, then of input 1, and so on (names must differ across inputs), and
//! the `user` and `last` flags of input 0 (the other inputs must have none).
//! Every input's beat is consumed, all in the same cycle, exactly when the
//! output beat transfers, so the k-th output beat is made of the k-th beat of
//! every input. An input's ready depends combinationally on the other inputs'
//! valids and on the output's ready; no register is added.

use crate::blocks::stream::Stream;
use crate::module::ModuleBuilder;
use crate::value::Val;

/// Join `inputs` (at least one) into the stream `<name>_out` (see the
/// [module doc](self)).
#[track_caller]
pub fn join(m: &mut ModuleBuilder, name: &str, inputs: Vec<Stream>) -> Stream {
    if inputs.is_empty() {
        m.error(format!("join `{name}` has no input"));
    }
    for (i, s) in inputs.iter().enumerate().skip(1) {
        if s.user.is_some() || s.last.is_some() {
            m.error(format!("join `{name}`: input {i} has user or last flags; only input 0's are kept"));
        }
    }
    let mut valid = Val::bool(true);
    let mut fields: Vec<(String, Val)> = vec![];
    for s in &inputs {
        valid = &valid & &s.valid;
        fields.extend(s.fields.iter().cloned());
    }
    let valid = m.name(&format!("{name}_valid"), &valid);
    let named: Vec<(&str, Val)> = fields.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let (user, last) = inputs.first().map(|s| (s.user.clone(), s.last.clone())).unwrap_or((None, None));
    let (out, out_ready) = Stream::new(m, &format!("{name}_out"), &valid, &named, user.as_ref(), last.as_ref());
    let fire = m.name(&format!("{name}_fire"), &(&valid & &out_ready));
    for s in inputs {
        s.set_ready(m, &fire);
    }
    out
}
