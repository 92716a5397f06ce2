//! PE_Z0 on streams: [`pe_z0`] between an AXI4-Stream of events and an
//! AXI4-Stream of results, the back-pressure through a [`skid`] buffer (as
//! the FAST top does).
//!
//! # Ports
//!
//! * `s_axis_events`: fields `x`, `y` (`sQ9.7`; `tdata` bits 0..16 and
//!   16..32), no `tuser` / `tlast`;
//! * `h00` .. `h22` (`sQ11.21`): `H'`, sampled with each event when it is
//!   accepted (they may change from one event to the next);
//! * `m_axis_canonical`: one beat per event, in order, fields `x0`, `y0`
//!   (`sQ9.7`, 0 for a dropped event), `keep`, `nonpositive_w`,
//!   `out_of_range` (exactly one of them 1), `tdata` bits 0..16, 16..32, 32,
//!   33, 34 (40 bits with the padding).
//!
//! # Guarantee
//!
//! PE_Z0's pipeline advances on `ce`, which is the skid buffer's input
//! ready, a register: `s_axis_events_tready` is `ce`, an event enters in a
//! cycle with `ce` and `tvalid` 1, and a result is offered to the buffer
//! only in a cycle where the pipeline advances (`ce & valid_out`), so it
//! is taken exactly once. No combinational path runs from
//! `m_axis_canonical_tready` to `s_axis_events_tready` or from the input to
//! the output. With `tready` always 1, one event per clock, [`LATENCY`]
//! cycles from an event's handshake to its result's first offer. The
//! latency is declared, but the latency pass cannot compute it through the
//! skid buffer's feedback (it leaves such paths out); the stream test
//! (`verify/tests/eventor_pe_z0.rs`) measures it on three engines.
//!
//! [`skid`]: slamhdl_hdl::blocks::skid::skid

use slamhdl_hdl::blocks::skid::skid;
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field, Stream};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{ElabError, ModuleBuilder, Ty, Val};

use super::pe_z0::{self, COEF_TY, EVENT_TY, H_PORTS};

/// PE_Z0's latency and one cycle in the skid buffer.
pub const LATENCY: u32 = pe_z0::LATENCY + 1;

/// The fields of the result stream, in `tdata` order.
pub const RESULT_FIELDS: [(&str, Ty); 5] =
    [("x0", EVENT_TY), ("y0", EVENT_TY), ("keep", Ty::bit()), ("nonpositive_w", Ty::bit()), ("out_of_range", Ty::bit())];

/// The top `<prefix>_eventor_pe_z0_stream` (see the [module doc](self)).
pub fn build(prefix: &str) -> Result<Design, ElabError> {
    let core = pe_z0::build(prefix)?;
    let mut m = ModuleBuilder::new(&format!("{prefix}_eventor_pe_z0_stream"));
    m.set_doc("Eventor PE_Z0 between an event stream (x, y; H' on side inputs) and a result stream (X0, Y0, keep, drop reason) through a skid buffer.");
    m.set_latency(LATENCY);
    let ev = stream_in(&mut m, "events", &[Field::new("x", EVENT_TY), Field::new("y", EVENT_TY)], false, false).into_stream();
    let h: Vec<Val> = H_PORTS.iter().map(|n| m.input(n, COEF_TY)).collect();
    let fields: Vec<Field> = RESULT_FIELDS.iter().map(|(n, t)| Field::new(n, *t)).collect();
    let out = stream_out(&mut m, "canonical", &fields, false, false);
    let ce = m.wire("ce", Ty::bit());
    let mut ins: Vec<(&str, Val)> =
        vec![("ce", ce.v()), ("valid", ev.valid.clone()), ("x", ev.fields[0].1.clone()), ("y", ev.fields[1].1.clone())];
    ins.extend(H_PORTS.iter().zip(&h).map(|(n, v)| (*n, v.clone())));
    let pe = m.instance("u_pe_z0", &core, &ins);
    let valid = &ce.v() & &pe.out("valid_out");
    let values: Vec<(&str, Val)> = RESULT_FIELDS.iter().map(|(n, _)| (*n, pe.out(n))).collect();
    let (beats, ready) = Stream::new(&mut m, "results", &valid, &values, None, None);
    let buffered = skid(&mut m, "canonical", beats);
    out.connect(&mut m, buffered);
    ev.set_ready(&mut m, &ce.v());
    m.assign(&ce, &ready);
    m.finish()
}
