//! A stream FIFO: `depth` beats in a memory, with an occupancy output.
//!
//! # Guarantee
//!
//! The FIFO holds at most `depth` beats (`depth >= 1`, any value, not only
//! powers of two) and passes every beat it accepts exactly once, in the
//! order accepted; fields keep their types (fixed-point fraction bits
//! included) and the `user` and `last` flags travel with their beat.
//!
//! * The input's ready is `occupancy < depth`, a function of registers only:
//!   no combinational path from the output's ready (nor from anything else)
//!   to the input's ready. A full FIFO takes no beat even in a cycle where one
//!   leaves.
//! * The output's valid and beat are registers: the beat is the memory's
//!   synchronous read data, whose read is issued when the memory holds a beat
//!   and the output is empty or being read. A beat accepted at a clock edge
//!   can leave at the second edge after it (latency 2 through an empty FIFO);
//!   with the output always ready, one beat leaves per clock.
//! * `occupancy` (unsigned, `ceil(log2(depth + 1))` bits) is the number of
//!   beats held: accepted and not yet taken at the output, counting the one
//!   presented there.
//!
//! The memory is `depth` words of the packed beat ([`Layout::pack`]) with the
//! given [`MemStyle`] (block or distributed RAM, or the synthesiser's choice).
//! Registers for a FIFO named `n`: `n_wr_ptr`, `n_rd_ptr`, `n_count` (beats in
//! the memory) and `n_out_valid`, all reset to 0; the memory `n_mem` and its
//! read data `n_rdata`. A read never hits the word written in the same cycle
//! (reads only address words already written), so the read-first rule of the
//! memory never matters.
//!
//! [`Layout::pack`]: crate::blocks::stream::Layout::pack

use crate::blocks::stream::Stream;
use crate::ir::MemStyle;
use crate::module::{addr_bits, ModuleBuilder};
use crate::ty::Ty;
use crate::value::{mux, Val};

/// A FIFO's output stream and occupancy.
#[derive(Debug)]
pub struct Fifo {
    /// The beats, in order.
    pub out: Stream,
    /// Beats held (see the [module doc](self)).
    pub occupancy: Val,
}

/// Bits of a count `0 ..= n`.
fn count_bits(n: u32) -> u32 {
    (32 - n.leading_zeros()).max(1)
}

/// `ptr + 1`, wrapping to 0 after `depth - 1`.
#[track_caller]
fn next_ptr(ptr: &Val, depth: u32) -> Val {
    let w = ptr.width();
    mux(&ptr.equals(&Val::uint(w, (depth - 1) as u128)), &Val::uint(w, 0), &(ptr + &Val::uint(1, 1)).bits(0, w))
}

/// A FIFO named `name` of `depth` beats in memory of style `style`, fed by
/// `input` (see the [module doc](self)).
#[track_caller]
pub fn fifo(m: &mut ModuleBuilder, name: &str, depth: u32, style: MemStyle, input: Stream) -> Fifo {
    let layout = input.layout();
    if depth == 0 {
        m.error(format!("FIFO `{name}` has depth 0"));
    }
    if layout.width() == 0 {
        m.error(format!("FIFO `{name}`: the stream has neither fields nor flags"));
    }
    let depth = depth.max(1);
    let aw = addr_bits(depth);
    let cw = count_bits(depth);
    let wr_ptr = m.reg(&format!("{name}_wr_ptr"), Ty::u(aw), Some(0));
    let rd_ptr = m.reg(&format!("{name}_rd_ptr"), Ty::u(aw), Some(0));
    let count = m.reg(&format!("{name}_count"), Ty::u(cw), Some(0));
    let out_valid = m.reg(&format!("{name}_out_valid"), Ty::bit(), Some(0));
    let mem = m.memory_styled(&format!("{name}_mem"), Ty::u(layout.width().max(1)), depth, style);

    let occupancy = m.name(&format!("{name}_occupancy"), &(&count.q() + &out_valid.q()).bits(0, cw));
    let in_ready = occupancy.not_equals(&Val::uint(cw, depth as u128));
    let in_ready = m.name(&format!("{name}_in_ready"), &in_ready);
    let push = m.name(&format!("{name}_push"), &(&input.valid & &in_ready));
    let nonempty = !count.q().is_zero();
    // the read port's enable needs the output's ready, which exists once the
    // output stream (built from the read data) does: a wire, driven below
    let fetch_w = m.wire(&format!("{name}_fetch"), Ty::bit());
    let rdata = m.mem_read(&mem, &format!("{name}_rdata"), &fetch_w.v(), &rd_ptr.q());
    let (fields, user, last) = layout.unpack(&rdata);
    let named: Vec<(&str, Val)> = fields.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let (out, out_ready) = Stream::new(m, &format!("{name}_out"), &out_valid.q(), &named, user.as_ref(), last.as_ref());
    let pop = &out_valid.q() & &out_ready;
    let fetch = &nonempty & &(&!out_valid.q() | &pop);
    m.assign(&fetch_w, &fetch);
    let fetch = fetch_w.v();

    m.mem_write(&mem, &push, &wr_ptr.q(), &input.pack());
    m.set_next(&wr_ptr, &next_ptr(&wr_ptr.q(), depth));
    m.set_enable(&wr_ptr, &push);
    m.set_next(&rd_ptr, &next_ptr(&rd_ptr.q(), depth));
    m.set_enable(&rd_ptr, &fetch);
    // count: + push - fetch (both, or neither: unchanged)
    let up = (&count.q() + &Val::uint(1, 1)).bits(0, cw);
    let down = (&count.q() - &Val::uint(1, 1)).bits(0, cw);
    let next_count = mux(&push, &mux(&fetch, &count.q(), &up), &mux(&fetch, &down, &count.q()));
    m.set_next(&count, &next_count);
    m.set_next(&out_valid, &(&fetch | &(&out_valid.q() & &!pop)));
    input.set_ready(m, &in_ready);
    Fifo { out, occupancy }
}

impl Stream {
    /// This stream through a [`fifo`] of `depth` beats.
    #[track_caller]
    pub fn fifo(self, m: &mut ModuleBuilder, name: &str, depth: u32, style: MemStyle) -> Fifo {
        fifo(m, name, depth, style, self)
    }
}
