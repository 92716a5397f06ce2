//! A valid/ready pipeline stage: a pipeline that stalls stage by stage.
//!
//! # Guarantee
//!
//! The stage is one register of the beat (`<name>_<field>`, `<name>_user`,
//! `<name>_last`; no reset) and one of its valid (`<name>_valid`, reset to
//! 0). The output's valid and beat are those registers. The input is ready
//! when the stage is empty or its beat is being taken
//! (`!valid | out_ready`), and the stage loads whenever it is ready. So a
//! stalled output stalls this stage only; a bubble (an empty stage) is
//! filled while the stages after it are stalled; every beat passes exactly
//! once and in order, one per clock when nothing stalls, with a latency of
//! one cycle. The ready path from the output to the input is combinational
//! (one AND/OR per stage); put a [`skid`] buffer in a long chain to cut it.
//!
//! A pipeline is written as combinational steps ([`Stream::map`]) between
//! stages:
//!
//! ```
//! # use slamhdl_hdl::{ModuleBuilder, Ty, Val};
//! # use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field};
//! let mut m = ModuleBuilder::new("mac");
//! let fields = [Field::new("a", Ty::sq(4, 4)), Field::new("b", Ty::u(8)), Field::new("c", Ty::s(8))];
//! let s = stream_in(&mut m, "in", &fields, false, false).into_stream();
//! let p = s
//!     .map(&mut m, "mul", |f| vec![("p".into(), &f[0].1 * &f[1].1), ("c".into(), f[2].1.clone())])
//!     .stage(&mut m, "s1")
//!     .map(&mut m, "add", |f| vec![("y".into(), &f[0].1 + &f[1].1)])
//!     .stage(&mut m, "s2");
//! let out = stream_out(&mut m, "out", &[Field::new("y", p.fields[0].1.ty())], false, false);
//! out.connect(&mut m, p);
//! m.finish().unwrap();
//! ```
//!
//! [`skid`]: crate::blocks::skid::skid

use crate::blocks::stream::Stream;
use crate::module::{ModuleBuilder, Reg};
use crate::ty::Ty;
use crate::value::{mux, Val};

/// `input` through a pipeline stage named `name` (see the
/// [module doc](self)); the output stream's ready wire is `<name>_out_ready`.
#[track_caller]
pub fn stage(m: &mut ModuleBuilder, name: &str, input: Stream) -> Stream {
    let valid = m.reg(&format!("{name}_valid"), Ty::bit(), Some(0));
    let mut parts: Vec<(String, Val)> = input.fields.clone();
    parts.extend(input.user.iter().map(|u| ("user".to_string(), u.clone())));
    parts.extend(input.last.iter().map(|l| ("last".to_string(), l.clone())));
    let regs: Vec<Reg> = parts.iter().map(|(n, v)| m.reg(&format!("{name}_{n}"), v.ty(), None)).collect();
    let nf = input.fields.len();
    let named: Vec<(&str, Val)> = input.fields.iter().zip(&regs).map(|((n, _), r)| (n.as_str(), r.q())).collect();
    let mut flags = regs[nf..].iter().map(|r| r.q());
    let user = input.user.as_ref().and_then(|_| flags.next());
    let last = input.last.as_ref().and_then(|_| flags.next());
    let (out, out_ready) = Stream::new(m, &format!("{name}_out"), &valid.q(), &named, user.as_ref(), last.as_ref());
    let in_ready = m.name(&format!("{name}_in_ready"), &(&!valid.q() | &out_ready));
    for (r, (_, v)) in regs.iter().zip(&parts) {
        m.set_next(r, v);
        m.set_enable(r, &in_ready);
    }
    m.set_next(&valid, &mux(&in_ready, &input.valid, &valid.q()));
    input.set_ready(m, &in_ready);
    out
}

impl Stream {
    /// This stream through a pipeline [`stage`] named `name`.
    #[track_caller]
    pub fn stage(self, m: &mut ModuleBuilder, name: &str) -> Stream {
        stage(m, name, self)
    }
}
