//! The intermediate representation: what the checks, the Verilog emitter and
//! the simulator read.
//!
//! The IR works on plain bit vectors. Fixed-point types exist only in the DSL:
//! by the time a value reaches the IR, every alignment, extension and rounding
//! has been lowered to the primitive operators of [`Op`], whose width rules are
//! strict (see each variant) so that emitted Verilog never depends on
//! Verilog's context-determined widths or its signed/unsigned mixing rules.
//!
//! Expressions live in an arena per module ([`Module::exprs`]); an operand
//! always has a smaller index than the node using it.

/// Width and signedness of an IR value.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct BitTy {
    /// Number of bits, 1 ..= [`BitTy::MAX_WIDTH`] (4096): every operator,
    /// signal, register, memory word and port may have any width in that
    /// range (the widths check reports a wider one at its source line).
    pub width: u32,
    /// Whether the bits are read as two's complement (for `Ext`, comparisons
    /// and multiplication).
    pub signed: bool,
}

impl BitTy {
    /// The largest width of any IR value, in bits.
    pub const MAX_WIDTH: u32 = 4096;
    /// Unsigned of `width` bits.
    pub const fn u(width: u32) -> BitTy {
        BitTy { width, signed: false }
    }
    /// Signed of `width` bits.
    pub const fn s(width: u32) -> BitTy {
        BitTy { width, signed: true }
    }
}

pub use crate::loc::SrcLoc;

/// Index of a signal in [`Module::signals`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct SignalId(pub u32);

/// Index of an expression in [`Module::exprs`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct ExprId(pub u32);

/// Index of a named constant in [`Module::params`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct ParamId(pub u32);

/// A named constant of a module (a Verilog `localparam`).
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Param {
    /// Name in the emitted Verilog, unique in the module.
    pub name: String,
    /// Width in bits (unsigned).
    pub width: u32,
    /// Its raw bits, zero-extended to `width` (which may exceed 128).
    pub value: u128,
    /// Where it was first used.
    pub loc: SrcLoc,
}

/// Index of a clock domain in [`Module::domains`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct DomainId(pub u32);

/// A clock with its synchronous, active-low reset.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Domain {
    /// Clock input port name, e.g. `aclk`.
    pub clock: String,
    /// Synchronous active-low reset input port name, e.g. `aresetn`.
    pub reset_n: String,
}

/// What drives a signal.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum SignalKind {
    /// A module input port.
    Input,
    /// Driven by one continuous assignment (a module output port is a wire
    /// with [`Signal::output`] set).
    Wire,
    /// Driven by a register (see [`Register`]).
    Reg,
    /// Driven by a memory read port (registered read data).
    MemRead,
    /// Driven by an output port of a submodule instance.
    InstanceOutput,
}

/// A named signal.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Signal {
    /// Name in the emitted Verilog, unique in the module.
    pub name: String,
    /// Width and signedness.
    pub ty: BitTy,
    /// Fraction bits of its DSL type (fixed point; 0 for integers): not
    /// part of the hardware, kept so that an instance's outputs have the
    /// child's types.
    pub frac: u32,
    /// What drives it.
    pub kind: SignalKind,
    /// Whether it is a module output port.
    pub output: bool,
    /// Where it was declared.
    pub loc: SrcLoc,
}

/// The primitive operators. Unless said otherwise, operands have the node's
/// width and signedness, and the result wraps modulo `2^width`.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Op {
    /// A constant: its raw bits are the `u128`, zero-extended to the node's
    /// width (which may be wider than 128 bits). A constant with bits set
    /// above bit 127 is a `Concat` of 128-bit constants, and a negative
    /// constant wider than 128 bits is the `Ext` of a narrower signed one
    /// (as [`crate::Val::from_bits`] and [`crate::Val::sint`] build them).
    Const(u128),
    /// The current value of a signal.
    Sig(SignalId),
    /// A named constant: [`Module::params`]`[i]`, whose width is the node's
    /// (emitted as a Verilog `localparam`, so that the name, e.g. a state of
    /// a state machine, survives into the RTL).
    Param(ParamId),
    /// Bitwise not.
    Not(ExprId),
    /// Two's-complement negation.
    Neg(ExprId),
    /// Sum.
    Add(ExprId, ExprId),
    /// Difference.
    Sub(ExprId, ExprId),
    /// Product: operands of any widths and the same signedness; the result's
    /// width is the sum of theirs, so the product is exact.
    Mul(ExprId, ExprId),
    /// Bitwise and.
    And(ExprId, ExprId),
    /// Bitwise or.
    Or(ExprId, ExprId),
    /// Bitwise exclusive or.
    Xor(ExprId, ExprId),
    /// Comparison of two operands of the same width and signedness; the result
    /// is one unsigned bit.
    Cmp(CmpOp, ExprId, ExprId),
    /// Reduction of all bits of the operand to one unsigned bit.
    Reduce(ReduceOp, ExprId),
    /// Bits `lo .. lo + width` of the operand (unsigned result unless the node
    /// says otherwise; the bits are copied).
    Slice(ExprId, u32),
    /// Concatenation, most significant part first; the width is the sum.
    Concat(Vec<ExprId>),
    /// Zero extension (unsigned operand) or sign extension (signed operand) to
    /// the node's width, which is at least the operand's.
    Ext(ExprId),
    /// The same bits with the node's signedness (same width).
    Cast(ExprId),
    /// `if sel { a } else { b }`; `sel` is one bit.
    Mux(ExprId, ExprId, ExprId),
}

/// Comparison operators.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum CmpOp {
    /// Equal.
    Eq,
    /// Not equal.
    Ne,
    /// Less than.
    Lt,
    /// Less than or equal.
    Le,
    /// Greater than.
    Gt,
    /// Greater than or equal.
    Ge,
}

/// Reduction operators.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum ReduceOp {
    /// All bits set.
    And,
    /// Any bit set.
    Or,
    /// Odd number of bits set.
    Xor,
}

/// One node of the expression arena.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Expr {
    /// Operator and operands.
    pub op: Op,
    /// Result width and signedness.
    pub ty: BitTy,
    /// Where the DSL built it.
    pub loc: SrcLoc,
}

/// `signal = expr`, continuously.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Assign {
    /// The wire or output driven.
    pub target: SignalId,
    /// Its value; same width and signedness as the target.
    pub value: ExprId,
    /// Where the assignment was made.
    pub loc: SrcLoc,
}

/// A register: on each rising clock edge, `q <= reset` when reset is active
/// (if it has a reset value), else `q <= next` when `enable` is 1 (or always).
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Register {
    /// The signal holding the current value (kind [`SignalKind::Reg`]).
    pub q: SignalId,
    /// Clock domain.
    pub domain: DomainId,
    /// Next value; same type as `q`.
    pub next: ExprId,
    /// Load enable (one bit), or always.
    pub enable: Option<ExprId>,
    /// Synchronous reset value (raw bits, zero-extended to the register's
    /// width, which may exceed 128), or none (a datapath register).
    pub reset: Option<u128>,
    /// The named constant ([`Module::params`]) the Verilog writes for the
    /// reset value (it has the register's width and the reset value), e.g.
    /// a state machine's reset state; none for a literal.
    pub reset_name: Option<ParamId>,
    /// Where it was declared.
    pub loc: SrcLoc,
}

/// What a declared memory port does.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum PortKind {
    /// Reads only (one [`ReadPort`]).
    Read,
    /// Writes only (one [`WritePort`]).
    Write,
    /// Reads and writes at one address (one [`ReadPort`] and one
    /// [`WritePort`] with the same address expression): a port of a true
    /// dual-port block RAM.
    ReadWrite,
}

/// What a [`PortKind::ReadWrite`] port's read data holds after a cycle in
/// which the port writes (UG901's modes).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Default)]
pub enum ReadMode {
    /// The old contents of the word (the read happens before the write).
    #[default]
    ReadFirst,
    /// The written byte lanes take the written data, the others the old
    /// contents (the write happens before the read).
    WriteFirst,
}

/// A declared port of a memory: what it does, its clock domain, the latency
/// of its reads and its read-during-write mode. Every access
/// ([`WritePort`], [`ReadPort`]) names the port it uses; the
/// [`crate::checks::mem_ports`] pass checks that they match.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct MemPort {
    /// Port name (for diagnostics and comments).
    pub name: String,
    /// Read, write or both.
    pub kind: PortKind,
    /// Clock domain of the port.
    pub domain: DomainId,
    /// Read latency: 1 (the block RAM's read register) or 2 (plus an output
    /// register: a [`Register`] without reset or enable whose next value is
    /// the read data signal, which Vivado packs into the block RAM's DOB
    /// register). 1 for a write port.
    pub latency: u32,
    /// Read-during-write behaviour of a read-write port (read-first for the
    /// other kinds, where it does not apply).
    pub mode: ReadMode,
    /// Where it was declared.
    pub loc: SrcLoc,
}

/// A write access: on a rising edge, `mem[addr] <= data` when `enable` is 1,
/// only the byte lanes whose `strobe` bit is 1 when there is a strobe.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct WritePort {
    /// Index of the declared port ([`Memory::ports`]).
    pub port: u32,
    /// One bit.
    pub enable: ExprId,
    /// Unsigned, `addr_width` bits.
    pub addr: ExprId,
    /// `width` bits.
    pub data: ExprId,
    /// Byte-write enables (`width / 8` bits, bit `i` for bits `8i + 7 ..
    /// 8i`), or none (the whole word).
    pub strobe: Option<ExprId>,
    /// Where it was written.
    pub loc: SrcLoc,
}

/// A synchronous read access: on a rising edge, `data <= mem[addr]` when
/// `enable` is 1. A read of the address written in the same cycle by another
/// port returns the old contents in the simulator; in hardware that is
/// defined only for a separate write port of a simple dual-port memory
/// (read-first, as UG901's simple-dual-port template). On a read-write port
/// it follows the port's [`ReadMode`]. Two ports of a true dual-port memory
/// writing one word in the same cycle, or one writing a word the other
/// reads, is undefined (UG473's collisions; the simulator applies the writes
/// in port order and the read returns the old contents).
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct ReadPort {
    /// Index of the declared port ([`Memory::ports`]).
    pub port: u32,
    /// The registered read data (kind [`SignalKind::MemRead`]).
    pub data: SignalId,
    /// One bit.
    pub enable: ExprId,
    /// Unsigned, `addr_width` bits.
    pub addr: ExprId,
    /// Where it was read.
    pub loc: SrcLoc,
}

/// Which resource synthesis should use for a memory (the `ram_style`
/// attribute of Vivado and Yosys).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Default)]
pub enum MemStyle {
    /// The tool chooses.
    #[default]
    Auto,
    /// Block RAM.
    Block,
    /// Distributed RAM (LUTs).
    Distributed,
}

/// A memory: `depth` words of `width` bits, with declared ports.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Memory {
    /// Name of the Verilog array.
    pub name: String,
    /// Word width.
    pub width: u32,
    /// Number of words.
    pub depth: u32,
    /// Address width (`ceil(log2(depth))`, at least 1).
    pub addr_width: u32,
    /// Declared ports, each with its clock domain.
    pub ports: Vec<MemPort>,
    /// Initial contents (a ROM when there is no write port), or none (zero in
    /// the simulator, undefined in hardware); each word's raw bits
    /// zero-extended to the word width.
    pub init: Option<Vec<u128>>,
    /// Write accesses (at most one per port).
    pub writes: Vec<WritePort>,
    /// Read accesses (at most one per port).
    pub reads: Vec<ReadPort>,
    /// The resource to infer.
    pub style: MemStyle,
    /// Where it was declared.
    pub loc: SrcLoc,
}

/// A submodule instance.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Instance {
    /// Instance name.
    pub name: String,
    /// Index of the instantiated module in [`Design::modules`].
    pub module: usize,
    /// Name of the instantiated module (for emission).
    pub module_name: String,
    /// Input port name → driving expression (clock and reset ports excluded:
    /// they connect to the parent's domain of the same index).
    pub inputs: Vec<(String, ExprId)>,
    /// Output port name → parent signal (kind [`SignalKind::InstanceOutput`]).
    pub outputs: Vec<(String, SignalId)>,
    /// Child domain index → parent domain.
    pub domains: Vec<DomainId>,
    /// Where it was instantiated.
    pub loc: SrcLoc,
}

/// A field packed into a stream's `tdata`.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct StreamField {
    /// Field name.
    pub name: String,
    /// Least significant bit in `tdata`.
    pub lsb: u32,
    /// Width in bits.
    pub width: u32,
    /// Signed (two's complement).
    pub signed: bool,
    /// Fraction bits (fixed point), 0 for integers.
    pub frac: u32,
}

/// What a stream carries and what its `tuser` and `tlast` mark, stated by
/// the core that builds it ([`crate::ModuleBuilder::set_stream_role`]). The
/// generator writes it into `report.json` and the engines and vector writers
/// find a core's streams by it (never by a port-name suffix).
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct StreamRole {
    /// What one beat is, a name the core defines (e.g. `pixel`, `tile`);
    /// empty when not stated.
    pub kind: String,
    /// What `tuser` marks (e.g. `start of frame`), when the stream has it.
    pub tuser: Option<String>,
    /// What `tlast` marks (e.g. `end of line`), when the stream has it.
    pub tlast: Option<String>,
}

/// An AXI4-Stream interface of a module, for reports and testbenches.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct StreamInfo {
    /// Port prefix, e.g. `s_axis_pixels`.
    pub prefix: String,
    /// True for a slave (input) stream.
    pub input: bool,
    /// `tdata` width, a multiple of 8.
    pub tdata_width: u32,
    /// Fields of `tdata`; bits not in a field are zero.
    pub fields: Vec<StreamField>,
    /// Has `tuser` (one bit).
    pub tuser: Option<String>,
    /// Has `tlast`.
    pub tlast: Option<String>,
    /// What it carries and what its flags mean.
    pub role: StreamRole,
}

/// An AXI4 master bundle of a module (`crate::blocks::axi`), recorded so
/// that benches and the generator find its ports without parsing names.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct AxiInfo {
    /// The bundle's name, e.g. `mem` for the ports `m_axi_mem_*`.
    pub name: String,
    /// Port prefix including the final underscore, e.g. `m_axi_mem_`: the
    /// ports are this followed by the AXI4 signal name (`araddr`, ...).
    pub prefix: String,
    /// Width of `araddr` and `awaddr` in bits.
    pub addr_width: u32,
    /// Width of `rdata` and `wdata` in bits (32, 64 or 128); `wstrb` has
    /// one bit per byte of it.
    pub data_width: u32,
}

/// A module.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Module {
    /// Verilog module name.
    pub name: String,
    /// One-line description for the file header.
    pub doc: String,
    /// Clock domains (domain 0 is the default `aclk` / `aresetn`).
    pub domains: Vec<Domain>,
    /// All signals; ports are the inputs and the outputs, in `ports` order.
    pub signals: Vec<Signal>,
    /// Port order of the module (excluding clocks and resets, which come first).
    pub ports: Vec<SignalId>,
    /// Expression arena.
    pub exprs: Vec<Expr>,
    /// Named constants ([`Op::Param`]).
    pub params: Vec<Param>,
    /// Continuous assignments.
    pub assigns: Vec<Assign>,
    /// Registers.
    pub regs: Vec<Register>,
    /// Memories.
    pub mems: Vec<Memory>,
    /// Submodule instances.
    pub instances: Vec<Instance>,
    /// Stream interfaces.
    pub streams: Vec<StreamInfo>,
    /// AXI4 master bundles, in declaration order.
    pub axi_masters: Vec<AxiInfo>,
    /// Attributes of ports (and of the clock and reset ports), emitted as
    /// `(* NAME = "VALUE" *)` before the port: `(port, name, value)`, in
    /// the order given (Vivado's `X_INTERFACE_INFO` and
    /// `X_INTERFACE_PARAMETER`).
    pub port_attrs: Vec<(String, String, String)>,
    /// Latency in cycles of the module's main path, when it has one.
    pub latency: Option<u32>,
    /// Which domains are used by a register, memory or instance.
    pub used_domains: Vec<bool>,
}

impl Module {
    /// The signal with this id.
    pub fn signal(&self, id: SignalId) -> &Signal {
        &self.signals[id.0 as usize]
    }
    /// The expression with this id.
    pub fn expr(&self, id: ExprId) -> &Expr {
        &self.exprs[id.0 as usize]
    }
    /// Find a signal by name.
    pub fn find(&self, name: &str) -> Option<SignalId> {
        self.signals.iter().position(|s| s.name == name).map(|i| SignalId(i as u32))
    }
    /// Input ports, in port order.
    pub fn inputs(&self) -> impl Iterator<Item = SignalId> + '_ {
        self.ports.iter().copied().filter(|&p| self.signal(p).kind == SignalKind::Input)
    }
    /// Output ports, in port order.
    pub fn outputs(&self) -> impl Iterator<Item = SignalId> + '_ {
        self.ports.iter().copied().filter(|&p| self.signal(p).output)
    }
    /// The operands of an expression, in order.
    pub fn operands(op: &Op) -> Vec<ExprId> {
        match op {
            Op::Const(_) | Op::Sig(_) | Op::Param(_) => vec![],
            Op::Not(a) | Op::Neg(a) | Op::Reduce(_, a) | Op::Slice(a, _) | Op::Ext(a) | Op::Cast(a) => {
                vec![*a]
            }
            Op::Add(a, b)
            | Op::Sub(a, b)
            | Op::Mul(a, b)
            | Op::And(a, b)
            | Op::Or(a, b)
            | Op::Xor(a, b)
            | Op::Cmp(_, a, b) => vec![*a, *b],
            Op::Concat(v) => v.clone(),
            Op::Mux(s, a, b) => vec![*s, *a, *b],
        }
    }
}

/// A design: modules in dependency order (every instantiated module comes
/// before its parent), the top last.
#[derive(Clone, PartialEq, Eq, Debug, Default)]
pub struct Design {
    /// All modules.
    pub modules: Vec<Module>,
    /// Warnings of the elaboration (unused signals and the like), of every
    /// module.
    pub warnings: Vec<crate::error::Diagnostic>,
}

impl Design {
    /// The top module (the last one).
    pub fn top(&self) -> &Module {
        self.modules.last().expect("a design has at least one module")
    }
}
