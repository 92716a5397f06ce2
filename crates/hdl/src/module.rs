//! Building a module: signals, assignments, registers, memories, instances.
//!
//! A [`ModuleBuilder`] collects the description; [`ModuleBuilder::finish`]
//! lowers it to the IR, runs the checks and returns the [`Design`] (the module
//! and every module it instantiates) or every error found, each naming the
//! line of Rust that caused it.
//!
//! All registers and memories are clocked by a rising edge of their domain's
//! clock and reset synchronously by its active-low reset; domain 0 is `aclk` /
//! `aresetn`. A second domain can be declared with [`ModuleBuilder::domain`].

use crate::checks;
use crate::error::{Diagnostic, ElabError};
use crate::ir::{self, Design, Domain, DomainId, SignalId, SignalKind, SrcLoc, StreamInfo};
use crate::lower::Lowerer;
use crate::ty::{Ty, MAX_WIDTH};
use crate::value::{convert_exact, loss, NodeKind, Val};
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::atomic::{AtomicU64, Ordering};

static NEXT_UID: AtomicU64 = AtomicU64::new(1);

/// A signal of a module under construction.
#[derive(Clone, Debug)]
pub struct Sig {
    pub(crate) module: u64,
    pub(crate) id: SignalId,
    ty: Ty,
    name: Rc<str>,
}

impl Sig {
    /// Its current value, for use in expressions.
    #[track_caller]
    pub fn v(&self) -> Val {
        Val::mk(NodeKind::Sig { module: self.module, id: self.id }, self.ty, SrcLoc::caller())
    }
    /// Its type.
    pub fn ty(&self) -> Ty {
        self.ty
    }
    /// Its name.
    pub fn name(&self) -> &str {
        &self.name
    }
}

/// A register of a module under construction.
#[derive(Clone, Debug)]
pub struct Reg {
    sig: Sig,
    index: usize,
}

impl Reg {
    /// Its current (registered) value.
    #[track_caller]
    pub fn q(&self) -> Val {
        let l = SrcLoc::caller();
        Val::mk(NodeKind::Sig { module: self.sig.module, id: self.sig.id }, self.sig.ty, l)
    }
    /// Its type.
    pub fn ty(&self) -> Ty {
        self.sig.ty
    }
    /// Its signal.
    pub fn sig(&self) -> &Sig {
        &self.sig
    }
}

/// A memory of a module under construction.
#[derive(Clone, Debug)]
pub struct Mem {
    module: u64,
    index: usize,
    ty: Ty,
    depth: u32,
    addr_width: u32,
}

/// An instance ([`ModuleBuilder::instance`]): its outputs with the child's
/// types (fraction bits included) and the child's declared latency.
#[derive(Clone, Debug)]
pub struct Inst {
    name: String,
    module_name: String,
    parent: String,
    outputs: Vec<(String, Val)>,
    latency: Option<u32>,
    errors: Rc<RefCell<Vec<Diagnostic>>>,
}

impl Inst {
    /// The output `port`, typed as the child declares it. A name the child
    /// does not have is an elaboration error at the caller's line (and the
    /// value is a one-bit zero).
    #[track_caller]
    pub fn out(&self, port: &str) -> Val {
        let loc = SrcLoc::caller();
        match self.outputs.iter().find(|(n, _)| n == port) {
            Some((_, v)) => v.clone(),
            None => {
                let have: Vec<&str> = self.outputs.iter().map(|(n, _)| n.as_str()).collect();
                self.errors.borrow_mut().push(Diagnostic::new(
                    &self.parent,
                    loc,
                    format!(
                        "module `{}` has no output `{port}` (instance `{}`; its outputs: {})",
                        self.module_name,
                        self.name,
                        have.join(", ")
                    ),
                ));
                Val::uint(1, 0)
            }
        }
    }
    /// Every output, in port order, with its name.
    pub fn outputs(&self) -> &[(String, Val)] {
        &self.outputs
    }
    /// The child's declared latency ([`ModuleBuilder::set_latency`]).
    pub fn latency(&self) -> Option<u32> {
        self.latency
    }
    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The instantiated module's name (made unique per parameters, see
    /// [`ModuleBuilder::instance`]).
    pub fn module_name(&self) -> &str {
        &self.module_name
    }
}

/// A declared port of a memory ([`ModuleBuilder::mem_port`]).
#[derive(Clone, Debug)]
pub struct MemPortRef {
    module: u64,
    mem: usize,
    port: u32,
}

/// The write half of a memory access: `data` is written when `enable` is 1,
/// only in the byte lanes whose `strobe` bit is 1 when there is a strobe
/// (one bit per 8-bit lane, bit 0 for bits 7..0).
#[derive(Clone, Copy, Debug)]
pub struct WriteAccess<'a> {
    /// One bit.
    pub enable: &'a Val,
    /// The word to write.
    pub data: &'a Val,
    /// Byte-write enables (`width / 8` bits), or none for the whole word.
    pub strobe: Option<&'a Val>,
}

impl Mem {
    /// Word type.
    pub fn ty(&self) -> Ty {
        self.ty
    }
    /// Number of words.
    pub fn depth(&self) -> u32 {
        self.depth
    }
    /// Address width in bits.
    pub fn addr_width(&self) -> u32 {
        self.addr_width
    }
}

pub(crate) struct SigDecl {
    pub name: String,
    pub ty: Ty,
    pub kind: SignalKind,
    pub output: bool,
    pub loc: SrcLoc,
}

pub(crate) struct RegDecl {
    pub q: SignalId,
    pub domain: DomainId,
    pub next: Option<Val>,
    pub enable: Option<Val>,
    pub reset: Option<u128>,
    /// A named constant for the reset value (see `ir::Register::reset_name`).
    pub reset_name: Option<Val>,
    pub loc: SrcLoc,
}

pub(crate) struct MemDecl {
    pub name: String,
    pub ty: Ty,
    pub depth: u32,
    pub addr_width: u32,
    pub init: Option<Vec<u128>>,
    pub style: ir::MemStyle,
    pub ports: Vec<ir::MemPort>,
    /// (port, enable, address, data, strobe, location).
    pub writes: Vec<(u32, Val, Val, Val, Option<Val>, SrcLoc)>,
    /// (port, data signal, enable, address, location).
    pub reads: Vec<(u32, SignalId, Val, Val, SrcLoc)>,
    pub loc: SrcLoc,
}

pub(crate) struct InstDecl {
    pub name: String,
    pub module: usize,
    pub inputs: Vec<(String, Val)>,
    pub outputs: Vec<(String, SignalId)>,
    pub domains: Vec<DomainId>,
    pub loc: SrcLoc,
}

/// Describes one module.
pub struct ModuleBuilder {
    pub(crate) uid: u64,
    pub(crate) name: String,
    pub(crate) doc: String,
    pub(crate) domains: Vec<Domain>,
    pub(crate) signals: Vec<SigDecl>,
    pub(crate) ports: Vec<SignalId>,
    pub(crate) assigns: Vec<(SignalId, Val, SrcLoc)>,
    pub(crate) regs: Vec<RegDecl>,
    pub(crate) mems: Vec<MemDecl>,
    pub(crate) instances: Vec<InstDecl>,
    pub(crate) streams: Vec<StreamInfo>,
    pub(crate) axi_masters: Vec<ir::AxiInfo>,
    port_attrs: Vec<(String, String, String)>,
    pub(crate) latency: Option<u32>,
    pub(crate) submodules: Vec<ir::Module>,
    pub(crate) warnings: Vec<Diagnostic>,
    /// Signals left unread on purpose ([`ModuleBuilder::unread`]).
    pub(crate) unread: Vec<SignalId>,
    pub(crate) errors: Vec<Diagnostic>,
    pub(crate) proc: crate::procedural::Procedural,
    /// Named constants declared up front (their order is the order of the
    /// `localparam`s), e.g. the states of a state machine.
    pub(crate) named: Vec<Val>,
    /// Diagnostics of handles that outlive a call ([`Inst::out`]).
    late_errors: Rc<RefCell<Vec<Diagnostic>>>,
    tmp_counter: u32,
}

/// FNV-1a, 32 bits: a stable hash for module name suffixes.
fn fnv1a(bytes: &[u8]) -> u32 {
    bytes.iter().fold(0x811c_9dc5u32, |h, &b| (h ^ u32::from(b)).wrapping_mul(0x0100_0193))
}

/// Number of address bits for `depth` words (at least 1).
pub fn addr_bits(depth: u32) -> u32 {
    if depth <= 2 {
        1
    } else {
        32 - (depth - 1).leading_zeros()
    }
}

impl ModuleBuilder {
    /// A new, empty module named `name` with the default clock domain.
    pub fn new(name: &str) -> ModuleBuilder {
        ModuleBuilder {
            uid: NEXT_UID.fetch_add(1, Ordering::Relaxed),
            name: name.to_string(),
            doc: String::new(),
            domains: vec![Domain { clock: "aclk".into(), reset_n: "aresetn".into() }],
            signals: vec![],
            ports: vec![],
            assigns: vec![],
            regs: vec![],
            mems: vec![],
            instances: vec![],
            streams: vec![],
            axi_masters: vec![],
            port_attrs: vec![],
            latency: None,
            submodules: vec![],
            warnings: vec![],
            unread: vec![],
            errors: vec![],
            proc: Default::default(),
            named: vec![],
            late_errors: Default::default(),
            tmp_counter: 0,
        }
    }

    /// The module's name.
    pub fn module_name(&self) -> &str {
        &self.name
    }

    /// Declares that `v`, a signal of this module (an output of a library
    /// block or an instance that this design does not need), is left
    /// unread on purpose: the unused check does not warn about it, and the
    /// emitter gathers it into `unused_bits` as it does every unread bit.
    /// Anything but a signal of this module is an error at the caller's line.
    #[track_caller]
    pub fn unread(&mut self, v: &Val) {
        let loc = SrcLoc::caller();
        match &v.0.kind {
            NodeKind::Sig { module, id } if *module == self.uid => self.unread.push(*id),
            _ => self.errors.push(Diagnostic::new(&self.name, loc, "`unread` takes a signal of this module".to_string())),
        }
    }

    /// A one-line description, written in the emitted file's header.
    pub fn set_doc(&mut self, doc: &str) {
        self.doc = doc.to_string();
    }

    /// Declare the latency of the module's main path, in cycles (reported).
    pub fn set_latency(&mut self, cycles: u32) {
        self.latency = Some(cycles);
    }

    /// Record an elaboration error at the caller's location.
    #[track_caller]
    pub fn error(&mut self, message: impl Into<String>) {
        let loc = SrcLoc::caller();
        self.errors.push(Diagnostic::new(&self.name, loc, message));
    }

    /// Declare a second clock domain with its clock and active-low reset
    /// port names.
    pub fn domain(&mut self, clock: &str, reset_n: &str) -> DomainId {
        self.domains.push(Domain { clock: clock.into(), reset_n: reset_n.into() });
        DomainId(self.domains.len() as u32 - 1)
    }

    fn declare(&mut self, name: &str, ty: Ty, kind: SignalKind, output: bool, loc: SrcLoc) -> Sig {
        if ty.width == 0 || ty.width > MAX_WIDTH {
            self.errors.push(Diagnostic::new(
                &self.name,
                loc,
                format!("signal `{name}` has width {} (allowed 1..={MAX_WIDTH})", ty.width),
            ));
        }
        let id = SignalId(self.signals.len() as u32);
        self.signals.push(SigDecl { name: name.to_string(), ty, kind, output, loc });
        Sig { module: self.uid, id, ty, name: name.into() }
    }

    /// A fresh generated name `tmp_<hint>_<n>` (prefixed so it cannot clash
    /// with a DSL name).
    pub fn fresh_name(&mut self, hint: &str) -> String {
        self.tmp_counter += 1;
        format!("tmp_{hint}_{}", self.tmp_counter)
    }

    /// An input port.
    #[track_caller]
    pub fn input(&mut self, name: &str, ty: Ty) -> Val {
        let loc = SrcLoc::caller();
        let s = self.declare(name, ty, SignalKind::Input, false, loc);
        self.ports.push(s.id);
        Val::mk(NodeKind::Sig { module: s.module, id: s.id }, ty, loc)
    }

    /// An output port, to be driven with [`ModuleBuilder::assign`].
    #[track_caller]
    pub fn output(&mut self, name: &str, ty: Ty) -> Sig {
        let loc = SrcLoc::caller();
        let s = self.declare(name, ty, SignalKind::Wire, true, loc);
        self.ports.push(s.id);
        s
    }

    /// An output port of `value`'s type, driven by `value`.
    #[track_caller]
    pub fn output_val(&mut self, name: &str, value: &Val) {
        let loc = SrcLoc::caller();
        let s = self.declare(name, value.ty(), SignalKind::Wire, true, loc);
        self.ports.push(s.id);
        self.assigns.push((s.id, value.clone(), loc));
    }

    /// A wire, to be driven with [`ModuleBuilder::assign`].
    #[track_caller]
    pub fn wire(&mut self, name: &str, ty: Ty) -> Sig {
        let loc = SrcLoc::caller();
        self.declare(name, ty, SignalKind::Wire, false, loc)
    }

    pub(crate) fn wire_at(&mut self, name: &str, ty: Ty, loc: SrcLoc) -> Sig {
        self.declare(name, ty, SignalKind::Wire, false, loc)
    }

    /// Give `value` a name: a wire of its type driven by it. The name appears
    /// in the Verilog and in the simulator.
    #[track_caller]
    pub fn name(&mut self, name: &str, value: &Val) -> Val {
        let loc = SrcLoc::caller();
        let s = self.declare(name, value.ty(), SignalKind::Wire, false, loc);
        self.assigns.push((s.id, value.clone(), loc));
        Val::mk(NodeKind::Sig { module: s.module, id: s.id }, value.ty(), loc)
    }

    fn own(&mut self, s: &Sig, loc: SrcLoc) -> bool {
        if s.module != self.uid {
            self.errors.push(Diagnostic::new(
                &self.name,
                loc,
                format!("signal `{}` belongs to another module", s.name),
            ));
            return false;
        }
        true
    }

    /// Drive a wire or output with `value`. The value's type must fit the
    /// signal's (see [`Ty::contains`]); it is widened exactly. A value that
    /// would lose range or precision is an error at this line.
    #[track_caller]
    pub fn assign(&mut self, target: &Sig, value: &Val) {
        let loc = SrcLoc::caller();
        if !self.own(target, loc) {
            return;
        }
        let decl = &self.signals[target.id.0 as usize];
        if decl.kind != SignalKind::Wire {
            let msg = format!("`{}` is a {:?} and cannot be assigned", decl.name, decl.kind);
            self.errors.push(Diagnostic::new(&self.name, loc, msg));
            return;
        }
        if let Some(v) = self.fit(target.ty, value, &target.name, loc) {
            self.assigns.push((target.id, v, loc));
        }
    }

    pub(crate) fn fit_value(&mut self, ty: Ty, value: &Val, what: &str, loc: SrcLoc) -> Option<Val> {
        self.fit(ty, value, what, loc)
    }

    fn fit(&mut self, ty: Ty, value: &Val, what: &str, loc: SrcLoc) -> Option<Val> {
        if !ty.contains(&value.ty()) {
            let d = Diagnostic::new(
                &self.name,
                loc,
                format!(
                    "assigning a {} to `{what}` of type {ty} would lose {}; narrow it with quantize(ty, Round::.., Overflow::..) or bits()",
                    value.ty(),
                    loss(&value.ty(), &ty)
                ),
            )
            .note(value.loc(), "the value was built here");
            self.errors.push(d);
            return None;
        }
        Some(convert_exact(value, ty, loc))
    }

    /// A register of type `ty` in the default domain, with a synchronous reset
    /// value (raw bits of `ty`, e.g. `Some(0)`), or `None` for a datapath
    /// register without reset. Set its input with [`ModuleBuilder::set_next`].
    #[track_caller]
    pub fn reg(&mut self, name: &str, ty: Ty, reset: Option<i128>) -> Reg {
        let loc = SrcLoc::caller();
        self.reg_in(DomainId(0), name, ty, reset, loc)
    }

    /// A register in domain `domain`.
    #[track_caller]
    pub fn reg_in_domain(&mut self, domain: DomainId, name: &str, ty: Ty, reset: Option<i128>) -> Reg {
        let loc = SrcLoc::caller();
        self.reg_in(domain, name, ty, reset, loc)
    }

    fn reg_in(&mut self, domain: DomainId, name: &str, ty: Ty, reset: Option<i128>, loc: SrcLoc) -> Reg {
        let sig = self.declare(name, ty, SignalKind::Reg, false, loc);
        let reset = match reset {
            None => None,
            Some(r) if r < 0 && ty.width > 128 => {
                // The IR's reset value is zero-extended raw bits.
                self.errors.push(Diagnostic::new(
                    &self.name,
                    loc,
                    format!("reset value {r} of `{name}`: a register wider than 128 bits ({ty}) takes a non-negative reset value"),
                ));
                None
            }
            Some(r) if r >= ty.min_raw() && r <= ty.max_raw() => Some(r as u128 & crate::value::mask(ty.width)),
            Some(r) => {
                self.errors.push(Diagnostic::new(
                    &self.name,
                    loc,
                    format!("reset value {r} of `{name}` does not fit {ty} (raw range {}..={})", ty.min_raw(), ty.max_raw()),
                ));
                None
            }
        };
        if domain.0 as usize >= self.domains.len() {
            self.errors.push(Diagnostic::new(&self.name, loc, format!("register `{name}` uses an undeclared clock domain")));
        }
        self.regs.push(RegDecl { q: sig.id, domain, next: None, enable: None, reset, reset_name: None, loc });
        Reg { sig, index: self.regs.len() - 1 }
    }

    /// Write the reset value of `r` in the Verilog as the named constant
    /// `name` (a [`Val::named`] of the register's width and reset value),
    /// e.g. a state machine's reset state.
    #[track_caller]
    pub(crate) fn set_reset_name(&mut self, r: &Reg, name: &Val) {
        let loc = SrcLoc::caller();
        let decl = &self.regs[r.index];
        if decl.reset.is_none() || name.as_const() != decl.reset || name.width() != r.sig.ty.width {
            self.errors.push(Diagnostic::new(&self.name, loc, format!("`{}` does not name the reset value of `{}`", name.ty(), r.sig.name)));
            return;
        }
        self.regs[r.index].reset_name = Some(name.clone());
    }

    /// The value the register takes on the next clock edge (when enabled).
    #[track_caller]
    pub fn set_next(&mut self, r: &Reg, next: &Val) {
        let loc = SrcLoc::caller();
        if !self.own(&r.sig, loc) {
            return;
        }
        if self.regs[r.index].next.is_some() {
            self.errors.push(Diagnostic::new(&self.name, loc, format!("register `{}` is given a next value twice", r.sig.name)));
            return;
        }
        if let Some(v) = self.fit(r.sig.ty, next, &r.sig.name, loc) {
            self.regs[r.index].next = Some(v);
        }
    }

    /// A load enable for the register (one bit): it keeps its value when 0.
    #[track_caller]
    pub fn set_enable(&mut self, r: &Reg, enable: &Val) {
        let loc = SrcLoc::caller();
        if !self.own(&r.sig, loc) {
            return;
        }
        if enable.width() != 1 {
            self.errors.push(Diagnostic::new(&self.name, loc, format!("enable of `{}` is a {}, must be one bit", r.sig.name, enable.ty())));
            return;
        }
        self.regs[r.index].enable = Some(enable.clone());
    }

    /// A register named `name` holding `value` delayed by one cycle, loaded
    /// when `enable` is 1 (or always), with an optional reset value.
    #[track_caller]
    pub fn register(&mut self, name: &str, value: &Val, enable: Option<&Val>, reset: Option<i128>) -> Val {
        let loc = SrcLoc::caller();
        let r = self.reg_in(DomainId(0), name, value.ty(), reset, loc);
        self.regs[r.index].next = Some(value.clone());
        if let Some(e) = enable {
            if e.width() != 1 {
                self.errors.push(Diagnostic::new(&self.name, loc, format!("enable of `{name}` must be one bit")));
            } else {
                self.regs[r.index].enable = Some(e.clone());
            }
        }
        Val::mk(NodeKind::Sig { module: r.sig.module, id: r.sig.id }, r.sig.ty, loc)
    }

    /// A memory of `depth` words of type `ty` (block RAM when large enough;
    /// see the emitter for the inference template).
    #[track_caller]
    pub fn memory(&mut self, name: &str, ty: Ty, depth: u32) -> Mem {
        let loc = SrcLoc::caller();
        self.memory_at(name, ty, depth, None, loc)
    }

    /// A memory that synthesis must map to `style` (block or distributed RAM).
    #[track_caller]
    pub fn memory_styled(&mut self, name: &str, ty: Ty, depth: u32, style: ir::MemStyle) -> Mem {
        let loc = SrcLoc::caller();
        let m = self.memory_at(name, ty, depth, None, loc);
        self.mems[m.index].style = style;
        m
    }

    /// A memory (written like any other) whose words start as `contents`
    /// (raw values of `ty`, at most 128 bits wide): the FPGA's
    /// configuration loads them, as a ROM's; a word never written reads its
    /// initial value on every engine instead of an undefined one.
    #[track_caller]
    pub fn memory_init(&mut self, name: &str, ty: Ty, contents: &[u128]) -> Mem {
        let loc = SrcLoc::caller();
        if ty.width > 128 || contents.iter().any(|&c| c & !crate::value::mask(ty.width) != 0) {
            self.errors.push(Diagnostic::new(&self.name, loc, format!("memory `{name}`: an initial word does not fit {ty}")));
        }
        self.memory_at(name, ty, contents.len() as u32, Some(contents.to_vec()), loc)
    }

    /// A read-only memory with the given contents (raw values of `ty`).
    #[track_caller]
    pub fn rom(&mut self, name: &str, ty: Ty, contents: &[i128]) -> Mem {
        let loc = SrcLoc::caller();
        let mut init = Vec::with_capacity(contents.len());
        for (i, &c) in contents.iter().enumerate() {
            if c < ty.min_raw() || c > ty.max_raw() {
                self.errors.push(Diagnostic::new(&self.name, loc, format!("ROM `{name}` word {i} = {c} does not fit {ty}")));
            } else if c < 0 && ty.width > 128 {
                self.errors.push(Diagnostic::new(
                    &self.name,
                    loc,
                    format!("ROM `{name}` word {i} = {c}: words wider than 128 bits ({ty}) are non-negative raw values"),
                ));
            }
            init.push(c as u128 & crate::value::mask(ty.width));
        }
        self.memory_at(name, ty, contents.len() as u32, Some(init), loc)
    }

    fn memory_at(&mut self, name: &str, ty: Ty, depth: u32, init: Option<Vec<u128>>, loc: SrcLoc) -> Mem {
        if depth == 0 {
            self.errors.push(Diagnostic::new(&self.name, loc, format!("memory `{name}` has no words")));
        }
        let addr_width = addr_bits(depth.max(1));
        self.mems.push(MemDecl {
            name: name.to_string(),
            ty,
            depth,
            addr_width,
            init,
            style: ir::MemStyle::Auto,
            ports: vec![],
            writes: vec![],
            reads: vec![],
            loc,
        });
        Mem { module: self.uid, index: self.mems.len() - 1, ty, depth, addr_width }
    }

    fn check_addr(&mut self, mem: &Mem, addr: &Val, loc: SrcLoc) -> Option<Val> {
        if mem.module != self.uid {
            self.errors.push(Diagnostic::new(&self.name, loc, "memory belongs to another module"));
            return None;
        }
        let aty = Ty::u(mem.addr_width);
        self.fit(aty, addr, "address", loc)
    }

    /// A write port: `mem[addr] <= data` on a clock edge when `enable` is 1
    /// (declares a write port `w<k>` in the default clock domain).
    #[track_caller]
    pub fn mem_write(&mut self, mem: &Mem, enable: &Val, addr: &Val, data: &Val) {
        let loc = SrcLoc::caller();
        let Some(p) = self.port_at(mem, None, ir::PortKind::Write, DomainId(0), 1, ir::ReadMode::ReadFirst, loc) else {
            return;
        };
        self.write_at(&p, addr, WriteAccess { enable, data, strobe: None }, loc);
    }

    /// A synchronous read port: the returned value is `mem[addr]` as of the
    /// clock edge at which `enable` was 1 (one cycle of latency, read-first;
    /// declares a read port named `name` in the default clock domain).
    #[track_caller]
    pub fn mem_read(&mut self, mem: &Mem, name: &str, enable: &Val, addr: &Val) -> Val {
        let loc = SrcLoc::caller();
        match self.port_at(mem, Some(name), ir::PortKind::Read, DomainId(0), 1, ir::ReadMode::ReadFirst, loc) {
            Some(p) => self.read_at(&p, name, enable, addr, loc),
            None => self.dead_read(mem.ty, name, loc),
        }
    }

    /// Declares a port of `mem`: what it does, its clock domain, its read
    /// latency (1, or 2 with an output register after the block RAM, as
    /// UG901's template with the DOB register) and, for a read-write port,
    /// its read-during-write mode. Every declared port must then be used
    /// exactly as declared, once ([`port_write`](Self::port_write),
    /// [`port_read`](Self::port_read),
    /// [`port_read_write`](Self::port_read_write)); the
    /// [`checks::mem_ports`] pass reports a port unused, used for what it
    /// was not declared for, or written twice.
    #[track_caller]
    pub fn mem_port(
        &mut self,
        mem: &Mem,
        name: &str,
        kind: ir::PortKind,
        domain: DomainId,
        latency: u32,
        mode: ir::ReadMode,
    ) -> MemPortRef {
        let loc = SrcLoc::caller();
        self.port_at(mem, Some(name), kind, domain, latency, mode, loc)
            .unwrap_or(MemPortRef { module: mem.module, mem: mem.index, port: u32::MAX })
    }

    /// A write on a declared port: `mem[addr] <= data` (the lanes of the
    /// strobe) on a clock edge when `write.enable` is 1.
    #[track_caller]
    pub fn port_write(&mut self, port: &MemPortRef, addr: &Val, write: WriteAccess) {
        let loc = SrcLoc::caller();
        self.write_at(port, addr, write, loc);
    }

    /// A read on a declared port: the returned value is `mem[addr]` as of
    /// the clock edge at which `enable` was 1, the port's latency later.
    #[track_caller]
    pub fn port_read(&mut self, port: &MemPortRef, name: &str, enable: &Val, addr: &Val) -> Val {
        let loc = SrcLoc::caller();
        self.read_at(port, name, enable, addr, loc)
    }

    /// A read and a write at one address on a declared read-write port (a
    /// port of a true dual-port memory): when `enable` is 1 the port reads
    /// `mem[addr]`, and writes it when `write.enable` is 1 too; what the read
    /// returns in a cycle that writes is the port's [`ir::ReadMode`].
    #[track_caller]
    pub fn port_read_write(&mut self, port: &MemPortRef, name: &str, enable: &Val, addr: &Val, write: WriteAccess) -> Val {
        let loc = SrcLoc::caller();
        let v = self.read_at(port, name, enable, addr, loc);
        if enable.width() == 1 && write.enable.width() == 1 {
            let we = enable & write.enable;
            self.write_at(port, addr, WriteAccess { enable: &we, ..write }, loc);
        } else {
            self.errors.push(Diagnostic::new(&self.name, loc, "read-write port enables must be one bit"));
        }
        v
    }

    #[allow(clippy::too_many_arguments)]
    fn port_at(
        &mut self,
        mem: &Mem,
        name: Option<&str>,
        kind: ir::PortKind,
        domain: DomainId,
        latency: u32,
        mode: ir::ReadMode,
        loc: SrcLoc,
    ) -> Option<MemPortRef> {
        if mem.module != self.uid {
            self.errors.push(Diagnostic::new(&self.name, loc, "memory belongs to another module"));
            return None;
        }
        let md = &self.mems[mem.index];
        let k = md.ports.len();
        let name = name.map(str::to_string).unwrap_or_else(|| format!("w{k}"));
        if md.ports.iter().any(|p| p.name == name) {
            let msg = format!("memory `{}` already has a port named `{name}`", md.name);
            self.errors.push(Diagnostic::new(&self.name, loc, msg));
        }
        if !(1..=2).contains(&latency) || (latency != 1 && kind == ir::PortKind::Write) {
            let msg = format!("port `{name}` of memory `{}`: read latency {latency} (1 or 2; 1 for a write port)", md.name);
            self.errors.push(Diagnostic::new(&self.name, loc, msg));
        }
        if domain.0 as usize >= self.domains.len() {
            let msg = format!("port `{name}` of memory `{}` uses an undeclared clock domain", md.name);
            self.errors.push(Diagnostic::new(&self.name, loc, msg));
        }
        self.mems[mem.index].ports.push(ir::MemPort { name, kind, domain, latency, mode, loc });
        Some(MemPortRef { module: mem.module, mem: mem.index, port: k as u32 })
    }

    fn port_mem(&mut self, port: &MemPortRef, loc: SrcLoc) -> Option<Mem> {
        if port.module != self.uid || port.port == u32::MAX {
            if port.module != self.uid {
                self.errors.push(Diagnostic::new(&self.name, loc, "memory port belongs to another module"));
            }
            return None;
        }
        let md = &self.mems[port.mem];
        Some(Mem { module: self.uid, index: port.mem, ty: md.ty, depth: md.depth, addr_width: md.addr_width })
    }

    fn write_at(&mut self, port: &MemPortRef, addr: &Val, w: WriteAccess, loc: SrcLoc) {
        let Some(mem) = self.port_mem(port, loc) else { return };
        let Some(a) = self.check_addr(&mem, addr, loc) else { return };
        let mname = self.mems[mem.index].name.clone();
        let Some(d) = self.fit(mem.ty, w.data, &mname, loc) else { return };
        if w.enable.width() != 1 {
            self.errors.push(Diagnostic::new(&self.name, loc, "write enable must be one bit"));
            return;
        }
        let strobe = match w.strobe {
            None => None,
            Some(st) => {
                if mem.ty.width % 8 != 0 {
                    let msg = format!("memory `{mname}` has {}-bit words: byte-write enables need a multiple of 8", mem.ty.width);
                    self.errors.push(Diagnostic::new(&self.name, loc, msg));
                    return;
                }
                let Some(st) = self.fit(Ty::u(mem.ty.width / 8), st, "byte-write enables", loc) else { return };
                Some(st)
            }
        };
        self.mems[mem.index].writes.push((port.port, w.enable.clone(), a, d, strobe, loc));
    }

    fn dead_read(&mut self, ty: Ty, name: &str, loc: SrcLoc) -> Val {
        let s = self.declare(name, ty, SignalKind::MemRead, false, loc);
        Val::mk(NodeKind::Sig { module: s.module, id: s.id }, ty, loc)
    }

    fn read_at(&mut self, port: &MemPortRef, name: &str, enable: &Val, addr: &Val, loc: SrcLoc) -> Val {
        let Some(mem) = self.port_mem(port, loc) else { return self.dead_read(Ty::u(1), name, loc) };
        let decl = self.mems[mem.index].ports[port.port as usize].clone();
        let stage_name = if decl.latency == 2 { format!("{name}_ram") } else { name.to_string() };
        let s = self.declare(&stage_name, mem.ty, SignalKind::MemRead, false, loc);
        let mut v = Val::mk(NodeKind::Sig { module: s.module, id: s.id }, mem.ty, loc);
        if decl.latency == 2 {
            // UG901's output register: no reset, no enable, so that it packs
            // into the block RAM's DOB register.
            let r = self.reg_in(decl.domain, name, mem.ty, None, loc);
            self.regs[r.index].next = Some(v);
            v = Val::mk(NodeKind::Sig { module: r.sig.module, id: r.sig.id }, mem.ty, loc);
        }
        let Some(a) = self.check_addr(&mem, addr, loc) else { return v };
        if enable.width() != 1 {
            self.errors.push(Diagnostic::new(&self.name, loc, "read enable must be one bit"));
            return v;
        }
        self.mems[mem.index].reads.push((port.port, s.id, enable.clone(), a, loc));
        v
    }

    /// Instantiate `child` (a finished design; its top is instantiated) as
    /// `name`. `inputs` connects every input port of the child by name (a
    /// missing or unknown input is an error at the caller's line); the
    /// child's clock domains connect to this module's domains of the same
    /// index. Returns the instance: its outputs, as wires named
    /// `<name>_<port>` typed as the child's ports (fraction bits included;
    /// [`Inst::out`]), and the child's declared latency.
    ///
    /// Module names are made unique: a child module with the name of a
    /// different module already here (the same builder function with other
    /// parameters) is renamed `<name>_<hash>`, the hash (FNV-1a, 32 bits) of
    /// its IR, so the name is deterministic; identical modules are shared.
    #[track_caller]
    pub fn instance(&mut self, name: &str, child: &Design, inputs: &[(&str, Val)]) -> Inst {
        let loc = SrcLoc::caller();
        for w in &child.warnings {
            if !self.warnings.contains(w) {
                self.warnings.push(w.clone());
            }
        }
        // merge the child's modules (children first), renaming on a clash
        let mut renamed: Vec<(String, String)> = vec![];
        for m in &child.modules {
            let mut m = m.clone();
            for inst in &mut m.instances {
                if let Some((_, to)) = renamed.iter().find(|(from, _)| *from == inst.module_name) {
                    inst.module_name = to.clone();
                }
            }
            let original = m.name.clone();
            if self.submodules.iter().any(|s| s.name == m.name && *s != m) {
                m.name = format!("{original}_{:08x}", fnv1a(format!("{m:?}").as_bytes()));
            }
            match self.submodules.iter().find(|s| s.name == m.name) {
                Some(existing) if *existing == m => {}
                Some(_) => self.errors.push(Diagnostic::new(
                    &self.name,
                    loc,
                    format!("two different modules are named `{}`", m.name),
                )),
                None => self.submodules.push(m.clone()),
            }
            if m.name != original {
                renamed.push((original, m.name.clone()));
            }
        }
        let mut top = child.top().clone();
        if let Some((_, to)) = renamed.iter().find(|(from, _)| *from == top.name) {
            top.name = to.clone();
        }
        let module = self.submodules.iter().position(|s| s.name == top.name).unwrap_or(0);
        let mut ins = vec![];
        for pid in top.inputs() {
            let p = top.signal(pid);
            let ty = Ty::new(p.ty.signed, p.ty.width, 0);
            match inputs.iter().find(|(n, _)| *n == p.name) {
                Some((_, v)) if p.frac > 0 => {
                    // a fixed-point port: the value converts exactly to its type
                    let ty = Ty::new(p.ty.signed, p.ty.width, p.frac);
                    if let Some(c) = self.fit(ty, v, &format!("{name}.{}", p.name), loc) {
                        let bits = crate::value::reinterpret(&c, Ty::new(ty.signed, ty.width, 0), loc);
                        ins.push((p.name.clone(), bits));
                    }
                }
                Some((_, v)) => {
                    // the child's port has no binary point: the bits must fit its width
                    let vt = v.ty();
                    let bits = crate::value::reinterpret(v, Ty::new(vt.signed, vt.width, 0), loc);
                    if let Some(c) = self.fit(ty, &bits, &format!("{name}.{}", p.name), loc) {
                        ins.push((p.name.clone(), c));
                    }
                }
                None => self.errors.push(Diagnostic::new(
                    &self.name,
                    loc,
                    format!("input `{}` of instance `{name}` ({}) is not connected", p.name, top.name),
                )),
            }
        }
        for (n, _) in inputs {
            if !top.inputs().any(|p| top.signal(p).name == *n) {
                self.errors.push(Diagnostic::new(
                    &self.name,
                    loc,
                    format!("module `{}` has no input `{n}` (instance `{name}`)", top.name),
                ));
            }
        }
        let mut outs = vec![];
        let mut out_vals = vec![];
        for pid in top.outputs() {
            let p = top.signal(pid);
            let ty = Ty::new(p.ty.signed, p.ty.width, p.frac);
            let s = self.declare(&format!("{name}_{}", p.name), ty, SignalKind::InstanceOutput, false, loc);
            outs.push((p.name.clone(), s.id));
            out_vals.push((p.name.clone(), Val::mk(NodeKind::Sig { module: s.module, id: s.id }, ty, loc)));
        }
        let domains = (0..top.domains.len() as u32).map(DomainId).collect();
        self.instances.push(InstDecl { name: name.to_string(), module, inputs: ins, outputs: outs, domains, loc });
        Inst {
            name: name.to_string(),
            module_name: top.name.clone(),
            parent: self.name.clone(),
            outputs: out_vals,
            latency: top.latency,
            errors: self.late_errors.clone(),
        }
    }

    /// Record a stream interface (used by [`crate::blocks::stream`]).
    pub fn add_stream(&mut self, info: StreamInfo) {
        self.streams.push(info);
    }

    /// Record an AXI4 master bundle (used by [`crate::blocks::axi`]); a
    /// second bundle of the same name is an error at the caller's line.
    #[track_caller]
    pub fn add_axi_master(&mut self, info: ir::AxiInfo) {
        if self.axi_masters.iter().any(|a| a.name == info.name) {
            self.error(format!("two AXI4 master bundles named `{}`", info.name));
            return;
        }
        self.axi_masters.push(info);
    }

    /// An attribute `(* name = "value" *)` on port `port` (or the clock or
    /// reset port) in the Verilog (Vivado's interface attributes); `value`
    /// must not hold a double quote, and the port must exist by
    /// [`finish`](Self::finish).
    #[track_caller]
    pub fn port_attribute(&mut self, port: &str, name: &str, value: &str) {
        if value.contains('"') || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            self.error(format!("attribute `{name}` of port `{port}`: a name of letters, digits and `_`, a value without `\"`"));
            return;
        }
        self.port_attrs.push((port.into(), name.into(), value.into()));
    }

    /// States what the stream with port prefix `prefix` (e.g.
    /// `m_axis_tiles`) carries and what its flags mean. An unknown prefix,
    /// or a meaning for a flag the stream does not have, is an error at the
    /// caller's line.
    #[track_caller]
    pub fn set_stream_role(&mut self, prefix: &str, role: crate::ir::StreamRole) {
        let Some(s) = self.streams.iter_mut().find(|s| s.prefix == prefix) else {
            self.error(format!("no stream `{prefix}` to give a role"));
            return;
        };
        if (role.tuser.is_some() && s.tuser.is_none()) || (role.tlast.is_some() && s.tlast.is_none()) {
            let msg = format!("stream `{prefix}`: a meaning is given for a tuser or tlast it does not have");
            self.error(msg);
            return;
        }
        s.role = role;
    }

    /// Lower to the IR and check. Returns the design (instantiated modules
    /// first, this module last) or every error found.
    pub fn finish(mut self) -> Result<Design, ElabError> {
        self.lower_procedural();
        let mut errors = self.errors;
        errors.extend(self.late_errors.borrow_mut().drain(..));
        let name = self.name.clone();
        let mut lw = Lowerer::new(self.uid, &name);
        let mut m = ir::Module {
            name: self.name,
            doc: self.doc,
            domains: self.domains,
            signals: self
                .signals
                .iter()
                .map(|s| ir::Signal {
                    name: s.name.clone(),
                    ty: ir::BitTy { width: s.ty.width, signed: s.ty.signed },
                    frac: s.ty.frac,
                    kind: s.kind,
                    output: s.output,
                    loc: s.loc,
                })
                .collect(),
            ports: self.ports,
            streams: self.streams,
            axi_masters: self.axi_masters,
            port_attrs: self.port_attrs,
            latency: self.latency,
            ..Default::default()
        };
        for v in &self.named {
            lw.lower(v);
        }
        for (target, v, loc) in &self.assigns {
            let value = lw.lower(v);
            m.assigns.push(ir::Assign { target: *target, value, loc: *loc });
        }
        for r in &self.regs {
            let Some(next) = &r.next else {
                errors.push(Diagnostic::new(
                    &name,
                    r.loc,
                    format!("register `{}` is never given a next value", self.signals[r.q.0 as usize].name),
                ));
                continue;
            };
            let next = lw.lower(next);
            let enable = r.enable.as_ref().map(|e| lw.lower(e));
            let reset_name = r.reset_name.as_ref().and_then(|v| lw.lower_param(v));
            m.regs.push(ir::Register { q: r.q, domain: r.domain, next, enable, reset: r.reset, reset_name, loc: r.loc });
        }
        for mem in &self.mems {
            let writes = mem
                .writes
                .iter()
                .map(|(p, e, a, d, st, loc)| ir::WritePort {
                    port: *p,
                    enable: lw.lower(e),
                    addr: lw.lower(a),
                    data: lw.lower(d),
                    strobe: st.as_ref().map(|x| lw.lower(x)),
                    loc: *loc,
                })
                .collect();
            let reads = mem
                .reads
                .iter()
                .map(|(p, s, e, a, loc)| ir::ReadPort { port: *p, data: *s, enable: lw.lower(e), addr: lw.lower(a), loc: *loc })
                .collect();
            m.mems.push(ir::Memory {
                name: mem.name.clone(),
                width: mem.ty.width,
                depth: mem.depth,
                addr_width: mem.addr_width,
                ports: mem.ports.clone(),
                init: mem.init.clone(),
                writes,
                reads,
                style: mem.style,
                loc: mem.loc,
            });
        }
        for inst in &self.instances {
            let inputs = inst.inputs.iter().map(|(n, v)| (n.clone(), lw.lower(v))).collect();
            m.instances.push(ir::Instance {
                name: inst.name.clone(),
                module: inst.module,
                module_name: self.submodules.get(inst.module).map(|s| s.name.clone()).unwrap_or_default(),
                inputs,
                outputs: inst.outputs.clone(),
                domains: inst.domains.clone(),
                loc: inst.loc,
            });
        }
        let (exprs, params, lower_errors) = lw.into_parts();
        m.exprs = exprs;
        m.params = params;
        errors.extend(lower_errors);
        m.used_domains = (0..m.domains.len())
            .map(|d| {
                let d = DomainId(d as u32);
                d == DomainId(0)
                    || m.regs.iter().any(|r| r.domain == d)
                    || m.mems.iter().any(|x| x.ports.iter().any(|p| p.domain == d))
                    || m.instances.iter().any(|i| i.domains.contains(&d))
            })
            .collect();
        let mut warnings = self.warnings;
        warnings.extend(checks::unused_signals_except(&m, &self.unread));
        let mut design = Design { modules: self.submodules, warnings };
        design.modules.push(m);
        // Instance indices refer to positions in the merged module list.
        let names: Vec<String> = design.modules.iter().map(|x| x.name.clone()).collect();
        for md in &mut design.modules {
            for inst in &mut md.instances {
                if let Some(i) = names.iter().position(|n| *n == inst.module_name) {
                    inst.module = i;
                }
            }
        }
        if errors.is_empty() {
            errors.extend(checks::check_design(&design));
        }
        if errors.is_empty() {
            Ok(design)
        } else {
            Err(ElabError { diagnostics: errors })
        }
    }
}
