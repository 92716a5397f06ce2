//! Checks on the IR before emission (and before simulation), one pass per
//! file:
//!
//! * [`widths`]: every node obeys its operator's width and signedness rule,
//!   and so do assignments, registers and memory ports; operands come earlier
//!   in the arena;
//! * [`drivers`]: every signal has exactly the driver its kind calls for,
//!   ports are consistent, instances match the modules they instantiate;
//! * [`loops`]: no combinational loops, also through instances (using each
//!   module's output → input combinational dependencies);
//! * [`names`]: names that Verilog-2005, SystemVerilog, Verilator and VHDL all
//!   accept, unique per module;
//! * [`latency`]: a declared latency equals the one computed through the
//!   registers and instances from input to output, where it can be computed;
//! * [`mem_ports`]: every memory has exactly the ports it declares (kinds,
//!   one writer and one reader per port, clock domain and latency per port);
//! * [`unused`]: unread signals — warnings, returned separately by
//!   [`unused_signals`].
//!
//! Every [`Diagnostic`] names the module, the source location of the offending
//! thing (a module or a clock domain has no location of its own in the IR, so
//! diagnostics about them carry the placeholder [`module_loc`]) and a message
//! naming the signal, memory or instance.

pub mod drivers;
pub(crate) mod graph;
pub mod keywords;
pub mod latency;
pub mod loops;
pub mod mem_ports;
pub mod names;
pub mod unused;
pub mod widths;

use crate::error::Diagnostic;
use crate::ir::{BitTy, Design, Module, Op, SrcLoc};

/// All error checks of one module on its own. Without the design, instances
/// are only checked for what the module itself states (their connections'
/// signals and expressions exist, the domains they map to exist), and loops
/// through instances are not seen: prefer [`check_design`].
pub fn check_module(m: &Module) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    widths::check(m, &mut out);
    drivers::check(m, None, &mut out);
    mem_ports::check(m, &mut out);
    latency::check(m, None, &mut out);
    loops::check(m, None, &mut out);
    names::check(m, &mut out);
    out
}

/// All error checks of every module of the design, with instances checked
/// against the modules they instantiate and loops traced through instances;
/// plus design-wide name uniqueness. An empty result means the design may be
/// emitted and simulated.
pub fn check_design(d: &Design) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    if d.modules.is_empty() {
        out.push(Diagnostic::new("", UNKNOWN_LOC, "the design has no modules"));
        return out;
    }
    let mut deps = Vec::with_capacity(d.modules.len());
    for (i, m) in d.modules.iter().enumerate() {
        widths::check(m, &mut out);
        drivers::check(m, Some((d, i)), &mut out);
        mem_ports::check(m, &mut out);
        latency::check(m, Some(d), &mut out);
        deps.push(loops::check(m, Some(&deps), &mut out));
        names::check(m, &mut out);
    }
    names::check_design(d, &mut out);
    out
}

/// Unused signals and memories of `m`, as warnings (see [`unused`]).
pub fn unused_signals(m: &Module) -> Vec<Diagnostic> {
    unused::check(m, &[])
}

/// As [`unused_signals`], without the signals in `allowed` (left unread on
/// purpose, [`crate::ModuleBuilder::unread`]).
pub fn unused_signals_except(m: &Module, allowed: &[crate::ir::SignalId]) -> Vec<Diagnostic> {
    unused::check(m, allowed)
}

/// The structural checks the simulator relies on ([`widths`] and [`drivers`]
/// of every module, with the design); names and loops are not needed (the
/// simulator finds loops itself, across the flattened hierarchy).
pub(crate) fn structural(d: &Design) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (i, m) in d.modules.iter().enumerate() {
        widths::check(m, &mut out);
        drivers::check(m, Some((d, i)), &mut out);
        mem_ports::check(m, &mut out);
    }
    out
}

/// The location used for things the IR gives no location (modules, domains).
pub const UNKNOWN_LOC: SrcLoc = SrcLoc { file: "<unknown>", line: 0, col: 0 };

/// Location of a module-level diagnostic: [`UNKNOWN_LOC`], as
/// [`Module`] has no source location.
pub fn module_loc(_m: &Module) -> SrcLoc {
    UNKNOWN_LOC
}

/// `u8` / `s12`.
pub(crate) fn ty_str(t: BitTy) -> String {
    format!("{}{}", if t.signed { 's' } else { 'u' }, t.width)
}

/// `expression #12 (Add)`.
pub(crate) fn expr_name(m: &Module, i: usize) -> String {
    let op = match m.exprs.get(i).map(|e| &e.op) {
        None => "?",
        Some(Op::Const(_)) => "Const",
        Some(Op::Sig(_)) => "Sig",
        Some(Op::Param(_)) => "Param",
        Some(Op::Not(_)) => "Not",
        Some(Op::Neg(_)) => "Neg",
        Some(Op::Add(..)) => "Add",
        Some(Op::Sub(..)) => "Sub",
        Some(Op::Mul(..)) => "Mul",
        Some(Op::And(..)) => "And",
        Some(Op::Or(..)) => "Or",
        Some(Op::Xor(..)) => "Xor",
        Some(Op::Cmp(..)) => "Cmp",
        Some(Op::Reduce(..)) => "Reduce",
        Some(Op::Slice(..)) => "Slice",
        Some(Op::Concat(..)) => "Concat",
        Some(Op::Ext(..)) => "Ext",
        Some(Op::Cast(..)) => "Cast",
        Some(Op::Mux(..)) => "Mux",
    };
    format!("expression #{i} ({op})")
}
