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
use crate::value::{concat, mux, Val};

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
    /// `tdata` for the field values (each must fit its field's type exactly),
    /// zero-padded; `None`, with an error, when the number of values is wrong.
    #[track_caller]
    fn pack(&self, m: &mut ModuleBuilder, values: &[Val]) -> Option<Val> {
        if values.len() != self.fields.len() {
            m.error(format!("stream has {} fields, {} values given", self.fields.len(), values.len()));
            return None;
        }
        let mut parts = vec![];
        let mut used = 0;
        for (f, v) in self.fields.iter().zip(values).rev() {
            parts.push(v.extend(f.ty).bits(0, f.ty.width));
            used += f.ty.width;
        }
        if used < self.width {
            parts.insert(0, Val::uint(self.width - used, 0));
        }
        Some(concat(&parts))
    }

    /// Drive `tuser` and `tlast`, which must be given exactly when the stream
    /// has them.
    #[track_caller]
    fn drive_flags(&self, m: &mut ModuleBuilder, user: Option<&Val>, last: Option<&Val>) {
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

    /// Drive the stream: `valid`, the field values (each must fit its field's
    /// type exactly), and `tuser` / `tlast` when the stream has them.
    #[track_caller]
    pub fn drive(&self, m: &mut ModuleBuilder, valid: &Val, values: &[Val], user: Option<&Val>, last: Option<&Val>) {
        m.assign(&self.valid, valid);
        let Some(data) = self.pack(m, values) else { return };
        m.assign(&self.data, &data);
        self.drive_flags(m, user, last);
    }
}

/// A two-entry output buffer (main register and skid register) in front of a
/// master stream, so that the pipeline feeding it never sees `tready`
/// combinationally: the pipeline may push a beat whenever
/// [`OutSlice::accepting`] is 1, which is a register (`!skid_valid`).
///
/// `tvalid` and the beat come from the main register. A beat pushed while the
/// main register is full and not being read goes to the skid register, and
/// the buffer then stops accepting until the receiver has taken it. Order is
/// kept and no beat is lost or sent twice; with `tready` always 1 one beat
/// leaves per clock, with the latency of one register.
pub struct OutSlice {
    out: StreamOut,
    main_valid: crate::module::Reg,
    skid_valid: crate::module::Reg,
    main: crate::module::Reg,
    skid: crate::module::Reg,
    name: String,
}

impl OutSlice {
    /// The buffer of stream `out`, with registers named `<name>_*`.
    #[track_caller]
    pub fn new(m: &mut ModuleBuilder, name: &str, out: StreamOut) -> OutSlice {
        let w = out.width + 2;
        let main_valid = m.reg(&format!("{name}_valid"), Ty::bit(), Some(0));
        let skid_valid = m.reg(&format!("{name}_skid_valid"), Ty::bit(), Some(0));
        let main = m.reg(&format!("{name}_beat"), Ty::u(w), None);
        let skid = m.reg(&format!("{name}_skid_beat"), Ty::u(w), None);
        OutSlice { out, main_valid, skid_valid, main, skid, name: name.to_string() }
    }

    /// Whether a beat may be pushed in this cycle (a register).
    #[track_caller]
    pub fn accepting(&self) -> Val {
        !self.skid_valid.q()
    }

    /// Connect the pipeline: when `push` is 1 (only allowed while
    /// [`OutSlice::accepting`]), the beat of `valid`, `values`, `user` and
    /// `last` enters the buffer if `valid` is 1.
    #[track_caller]
    pub fn connect(&self, m: &mut ModuleBuilder, push: &Val, valid: &Val, values: &[Val], user: Option<&Val>, last: Option<&Val>) {
        let Some(data) = self.out.pack(m, values) else { return };
        let flag = |f: Option<&Val>| f.cloned().unwrap_or_else(|| Val::bool(false));
        let parts = [flag(user), flag(last), data];
        let beat = m.name(&format!("{}_in", self.name), &concat(&parts));
        let incoming = m.name(&format!("{}_push", self.name), &(push & valid));
        let ready = self.out.ready.clone();
        let pop = &self.main_valid.q() & &ready;
        let main_free = &!self.main_valid.q() | &pop;
        // skid full: it moves to main as soon as main is free
        let from_skid = &self.skid_valid.q() & &main_free;
        // skid empty: an incoming beat goes to main if it is free, else to skid
        let to_main = &(&!self.skid_valid.q() & &incoming) & &main_free;
        let to_skid = &(&!self.skid_valid.q() & &incoming) & &!main_free.clone();
        m.set_next(&self.main, &mux(&from_skid, &self.skid.q(), &beat));
        m.set_enable(&self.main, &(&from_skid | &to_main));
        m.set_next(&self.skid, &beat);
        m.set_enable(&self.skid, &to_skid);
        let main_valid_next = mux(&(&from_skid | &to_main), &Val::bool(true), &(&self.main_valid.q() & &!pop.clone()));
        m.set_next(&self.main_valid, &main_valid_next);
        m.set_next(&self.skid_valid, &mux(&from_skid, &Val::bool(false), &(&self.skid_valid.q() | &to_skid)));
        // drive the stream from the main register
        let w = self.out.width;
        let q = self.main.q();
        m.assign(&self.out.valid, &self.main_valid.q());
        m.assign(&self.out.data, &q.bits(0, w));
        let (q_user, q_last) = (q.bit(w + 1), q.bit(w));
        self.out.drive_flags(m, user.map(|_| &q_user), last.map(|_| &q_last));
    }
}
