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
//!
//! Inside a design, blocks pass [`Stream`] values to each other: `valid`, the
//! typed fields (fixed-point fraction bits kept), optional `user` and `last`
//! flags, and a `ready` that the consumer drives. Ports only exist at the
//! top: [`StreamIn::into_stream`] turns a slave port into a stream and
//! [`StreamOut::connect`] sends a stream out of a master port. The blocks on
//! streams are `skid` (registered both ways), `stage` (a valid/ready pipeline
//! register), `fifo`, `arbiter`, `fork` and `join`, each in its own module.

use crate::ir::{StreamField, StreamInfo, StreamRole};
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
    names: Vec<String>,
}

impl StreamIn {
    /// The port as a stream inside the design: its consumer drives
    /// `tready` through [`Stream::set_ready`].
    pub fn into_stream(self) -> Stream {
        let fields = self.names.into_iter().zip(self.fields).collect();
        Stream { valid: self.valid, fields, user: self.user, last: self.last, ready: self.ready }
    }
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
        role: StreamRole::default(),
    });
    StreamIn { valid, ready, fields: vals, user, last, names: fields.iter().map(|f| f.name.clone()).collect() }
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
        role: StreamRole::default(),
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

    /// Send `s` out of this port: `tvalid`, `tdata` (the stream's fields in
    /// order, each fitting the port's field type), `tuser` and `tlast` (which
    /// the stream must have exactly when the port has them), and the
    /// stream's ready is the port's `tready`.
    #[track_caller]
    pub fn connect(self, m: &mut ModuleBuilder, s: Stream) {
        let values: Vec<Val> = s.fields.iter().map(|(_, v)| v.clone()).collect();
        self.drive(m, &s.valid, &values, s.user.as_ref(), s.last.as_ref());
        let ready = self.ready.clone();
        s.set_ready(m, &ready);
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

/// The shape of a stream's beat: its fields (in order) and whether it has
/// the `user` and `last` flags.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Field names and types.
    pub fields: Vec<(String, Ty)>,
    /// Whether the beat has a `user` flag.
    pub user: bool,
    /// Whether the beat has a `last` flag.
    pub last: bool,
}

impl Layout {
    /// Bits of a packed beat: every field, then `user` and `last`.
    pub fn width(&self) -> u32 {
        self.fields.iter().map(|(_, t)| t.width).sum::<u32>() + self.user as u32 + self.last as u32
    }

    /// The raw bits of a beat (fields from bit 0 up, in order, then `user`,
    /// then `last`), as an unsigned value of [`Layout::width`] bits.
    #[track_caller]
    pub fn pack(&self, fields: &[Val], user: Option<&Val>, last: Option<&Val>) -> Val {
        let mut parts: Vec<Val> = vec![];
        if let Some(l) = last {
            parts.push(l.clone());
        }
        if let Some(u) = user {
            parts.push(u.clone());
        }
        for v in fields.iter().rev() {
            parts.push(v.bits(0, v.width()));
        }
        concat(&parts)
    }

    /// The fields, `user` and `last` of packed bits (the inverse of
    /// [`Layout::pack`]), each with its type.
    #[track_caller]
    pub fn unpack(&self, bits: &Val) -> (Vec<(String, Val)>, Option<Val>, Option<Val>) {
        let mut lsb = 0;
        let mut fields = vec![];
        for (n, t) in &self.fields {
            let b = bits.bits(lsb, t.width);
            let v = if t.signed { b.as_signed() } else { b };
            fields.push((n.clone(), if t.frac > 0 { v.with_frac(t.frac) } else { v }));
            lsb += t.width;
        }
        let user = self.user.then(|| bits.bit(lsb));
        let last = self.last.then(|| bits.bit(lsb + self.user as u32));
        (fields, user, last)
    }
}

/// A stream inside a design: a beat (`valid`, typed fields, optional `user`
/// and `last` flags) from its producer and a `ready` from its consumer. A
/// beat transfers on a clock edge where `valid` and `ready` are both 1. The
/// blocks on streams keep the AXI4-Stream rule on their outputs (a raised
/// `valid` holds its beat until it transfers) when their inputs keep it. A
/// producer may also offer a beat only in the cycles where a registered
/// ready (the skid buffer's) is 1, as the FAST top does; a `valid` that
/// depends on its own ready through logic is a combinational loop, which the
/// checks reject.
///
/// The producer builds the stream with [`Stream::new`], which returns the
/// ready for it to read; exactly one consumer takes it by value and drives
/// the ready with [`Stream::set_ready`] (a stream whose ready is never
/// driven is an undriven-wire error of the checks).
#[derive(Debug)]
pub struct Stream {
    /// `valid`, from the producer.
    pub valid: Val,
    /// The fields, named, in order, with their types.
    pub fields: Vec<(String, Val)>,
    /// The `user` flag, if the beat has one.
    pub user: Option<Val>,
    /// The `last` flag, if the beat has one.
    pub last: Option<Val>,
    ready: Sig,
}

impl Stream {
    /// A stream of `valid` and `fields` (plus flags) whose ready is a wire
    /// `<name>_ready`, returned for the producer to read.
    #[track_caller]
    pub fn new(
        m: &mut ModuleBuilder,
        name: &str,
        valid: &Val,
        fields: &[(&str, Val)],
        user: Option<&Val>,
        last: Option<&Val>,
    ) -> (Stream, Val) {
        if valid.width() != 1 {
            m.error(format!("valid of stream `{name}` is a {}, must be one bit", valid.ty()));
        }
        for f in user.iter().chain(last.iter()) {
            if f.width() != 1 {
                m.error(format!("a flag of stream `{name}` is a {}, must be one bit", f.ty()));
            }
        }
        for (i, (n, _)) in fields.iter().enumerate() {
            if fields[..i].iter().any(|(k, _)| k == n) {
                m.error(format!("stream `{name}` has two fields named `{n}`"));
            }
        }
        let ready = m.wire(&format!("{name}_ready"), Ty::bit());
        let r = ready.v();
        let fields = fields.iter().map(|(n, v)| (n.to_string(), v.clone())).collect();
        (Stream { valid: valid.clone(), fields, user: user.cloned(), last: last.cloned(), ready }, r)
    }

    /// The field named `name`, if there is one.
    pub fn field(&self, name: &str) -> Option<&Val> {
        self.fields.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// The field values, in order.
    pub fn values(&self) -> Vec<Val> {
        self.fields.iter().map(|(_, v)| v.clone()).collect()
    }

    /// The beat's shape.
    pub fn layout(&self) -> Layout {
        Layout {
            fields: self.fields.iter().map(|(n, v)| (n.clone(), v.ty())).collect(),
            user: self.user.is_some(),
            last: self.last.is_some(),
        }
    }

    /// The beat's raw bits ([`Layout::pack`]).
    #[track_caller]
    pub fn pack(&self) -> Val {
        self.layout().pack(&self.values(), self.user.as_ref(), self.last.as_ref())
    }

    /// Consume the stream: its ready is `ready` (one bit, which may depend
    /// on `valid` but must not make `valid` depend on itself).
    #[track_caller]
    pub fn set_ready(self, m: &mut ModuleBuilder, ready: &Val) {
        m.assign(&self.ready, ready);
    }

    /// The same handshake with new fields, computed combinationally from the
    /// old ones by `f` (flags kept); the ready passes straight through. The
    /// new stream's ready wire is `<name>_ready`.
    #[track_caller]
    pub fn map(self, m: &mut ModuleBuilder, name: &str, f: impl FnOnce(&[(String, Val)]) -> Vec<(String, Val)>) -> Stream {
        let new = f(&self.fields);
        let named: Vec<(&str, Val)> = new.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
        let (out, ready) = Stream::new(m, name, &self.valid, &named, self.user.as_ref(), self.last.as_ref());
        self.set_ready(m, &ready);
        out
    }
}
