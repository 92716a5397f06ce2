//! AXI4-Stream ports.
//!
//! A stream named `pixels` becomes the ports `s_axis_pixels_tdata`, `_tvalid`,
//! `_tready` and, if asked for, `_tuser` (one bit) and `_tlast` for a slave
//! (input) stream, and `m_axis_pixels_*` for a master (output) stream, so that
//! Vivado's IP integrator infers the interfaces. `tdata` packs the fields, the
//! first field at bit 0, and is padded with zeros to a multiple of 8 bits as
//! AXI4-Stream requires.
//!
//! The handshake rule of AXI4-Stream applies: a beat transfers on a rising
//! edge where `tvalid` and `tready` are both 1; once a master raises `tvalid`
//! it holds the beat until it transfers.

use crate::ir::{StreamField, StreamInfo};
use crate::module::{ModuleBuilder, Sig};
use crate::ty::Ty;
use crate::value::{concat, Val};

/// A field of a stream's `tdata`.
#[derive(Clone, Debug)]
pub struct Field {
    /// Name (used in reports and testbenches).
    pub name: String,
    /// Type.
    pub ty: Ty,
}

impl Field {
    /// A field.
    pub fn new(name: &str, ty: Ty) -> Field {
        Field { name: name.to_string(), ty }
    }
}

fn layout(fields: &[Field]) -> (Vec<StreamField>, u32) {
    let mut lsb = 0;
    let mut out = vec![];
    for f in fields {
        out.push(StreamField { name: f.name.clone(), lsb, width: f.ty.width, signed: f.ty.signed, frac: f.ty.frac });
        lsb += f.ty.width;
    }
    (out, lsb.div_ceil(8).max(1) * 8)
}

/// A slave stream: the module receives beats.
pub struct StreamIn {
    /// `tvalid`.
    pub valid: Val,
    /// `tready`, to be driven by the module.
    pub ready: Sig,
    /// Field values, in declaration order.
    pub fields: Vec<Val>,
    /// `tuser`, if present.
    pub user: Option<Val>,
    /// `tlast`, if present.
    pub last: Option<Val>,
}

/// Declare a slave stream `s_axis_<name>_*`.
#[track_caller]
pub fn stream_in(m: &mut ModuleBuilder, name: &str, fields: &[Field], tuser: bool, tlast: bool) -> StreamIn {
    let p = format!("s_axis_{name}");
    let (lay, w) = layout(fields);
    let data = m.input(&format!("{p}_tdata"), Ty::u(w));
    let valid = m.input(&format!("{p}_tvalid"), Ty::bit());
    let ready = m.output(&format!("{p}_tready"), Ty::bit());
    let user = tuser.then(|| m.input(&format!("{p}_tuser"), Ty::bit()));
    let last = tlast.then(|| m.input(&format!("{p}_tlast"), Ty::bit()));
    let vals = fields
        .iter()
        .zip(&lay)
        .map(|(f, l)| {
            let bits = data.bits(l.lsb, l.width);
            let t = f.ty;
            let v = if t.signed { bits.as_signed() } else { bits };
            if t.frac > 0 { v.with_frac(t.frac) } else { v }
        })
        .collect();
    m.add_stream(StreamInfo {
        prefix: p.clone(),
        input: true,
        tdata_width: w,
        fields: lay,
        tuser: tuser.then(|| format!("{p}_tuser")),
        tlast: tlast.then(|| format!("{p}_tlast")),
    });
    StreamIn { valid, ready, fields: vals, user, last }
}

/// A master stream: the module sends beats.
pub struct StreamOut {
    /// `tready` from the receiver.
    pub ready: Val,
    valid: Sig,
    data: Sig,
    user: Option<Sig>,
    last: Option<Sig>,
    fields: Vec<Field>,
    width: u32,
}

/// Declare a master stream `m_axis_<name>_*`.
#[track_caller]
pub fn stream_out(m: &mut ModuleBuilder, name: &str, fields: &[Field], tuser: bool, tlast: bool) -> StreamOut {
    let p = format!("m_axis_{name}");
    let (lay, w) = layout(fields);
    let data = m.output(&format!("{p}_tdata"), Ty::u(w));
    let valid = m.output(&format!("{p}_tvalid"), Ty::bit());
    let ready = m.input(&format!("{p}_tready"), Ty::bit());
    let user = tuser.then(|| m.output(&format!("{p}_tuser"), Ty::bit()));
    let last = tlast.then(|| m.output(&format!("{p}_tlast"), Ty::bit()));
    m.add_stream(StreamInfo {
        prefix: p.clone(),
        input: false,
        tdata_width: w,
        fields: lay,
        tuser: tuser.then(|| format!("{p}_tuser")),
        tlast: tlast.then(|| format!("{p}_tlast")),
    });
    StreamOut { ready, valid, data, user, last, fields: fields.to_vec(), width: w }
}

impl StreamOut {
    /// Drive the stream: `valid`, the field values (each must fit its field's
    /// type exactly), and `tuser` / `tlast` when the stream has them.
    #[track_caller]
    pub fn drive(&self, m: &mut ModuleBuilder, valid: &Val, values: &[Val], user: Option<&Val>, last: Option<&Val>) {
        m.assign(&self.valid, valid);
        if values.len() != self.fields.len() {
            m.error(format!("stream has {} fields, {} values given", self.fields.len(), values.len()));
            return;
        }
        let mut parts = vec![];
        let mut used = 0;
        for (f, v) in self.fields.iter().zip(values).rev() {
            let exact = v.extend(f.ty);
            parts.push(exact.bits(0, f.ty.width));
            used += f.ty.width;
        }
        if used < self.width {
            parts.insert(0, Val::uint(self.width - used, 0));
        }
        m.assign(&self.data, &concat(&parts));
        match (&self.user, user) {
            (Some(s), Some(v)) => m.assign(s, v),
            (None, None) => {}
            _ => m.error("tuser given for a stream without it, or missing"),
        }
        match (&self.last, last) {
            (Some(s), Some(v)) => m.assign(s, v),
            (None, None) => {}
            _ => m.error("tlast given for a stream without it, or missing"),
        }
    }
}
