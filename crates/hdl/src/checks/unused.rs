//! Unused signals (warnings, returned separately from the errors; the caller
//! decides the policy).
//!
//! An expression is *used* if an assignment, a register (next value or
//! enable), a memory port or an instance input refers to it, or if it is an
//! operand of a used expression. A signal is *read* if a used expression
//! `Sig(s)` refers to it. Every signal that is not read and is not an output
//! port is reported — inputs, wires, registers, memory read data and instance
//! outputs alike — and so is a memory without read ports. A wire whose only
//! reader is another unused wire is *not* reported (its reader is): each
//! warning points at the end of a dead chain. Signals the description
//! declares unread on purpose (`ModuleBuilder::unread`) are not reported.

use crate::error::Diagnostic;
use crate::ir::{ExprId, Module, Op, SignalId, SignalKind};

/// The unused signals and memories of `m`, as warnings, except the
/// signals in `allowed`.
pub fn check(m: &Module, allowed: &[SignalId]) -> Vec<Diagnostic> {
    let ne = m.exprs.len();
    let mut live = vec![false; ne];
    let mut mark = |e: ExprId| {
        if (e.0 as usize) < ne {
            live[e.0 as usize] = true;
        }
    };
    for a in &m.assigns {
        mark(a.value);
    }
    for r in &m.regs {
        mark(r.next);
        if let Some(e) = r.enable {
            mark(e);
        }
    }
    for mem in &m.mems {
        for w in &mem.writes {
            mark(w.enable);
            mark(w.addr);
            mark(w.data);
            if let Some(st) = w.strobe {
                mark(st);
            }
        }
        for r in &mem.reads {
            mark(r.enable);
            mark(r.addr);
        }
    }
    for inst in &m.instances {
        for (_, e) in &inst.inputs {
            mark(*e);
        }
    }
    let mut read = vec![false; m.signals.len()];
    for i in (0..ne).rev() {
        if !live[i] {
            continue;
        }
        match &m.exprs[i].op {
            Op::Sig(s) => {
                if let Some(r) = read.get_mut(s.0 as usize) {
                    *r = true;
                }
            }
            op => {
                for o in Module::operands(op) {
                    if (o.0 as usize) < i {
                        live[o.0 as usize] = true;
                    }
                }
            }
        }
    }

    let mut out = Vec::new();
    for (i, s) in m.signals.iter().enumerate() {
        if s.output || read[i] || allowed.contains(&SignalId(i as u32)) {
            continue;
        }
        let what = match s.kind {
            SignalKind::Input => "input",
            SignalKind::Wire => "wire",
            SignalKind::Reg => "register",
            SignalKind::MemRead => "memory read data",
            SignalKind::InstanceOutput => "instance output",
        };
        out.push(Diagnostic::new(&m.name, s.loc, format!("{what} `{}` is never read", s.name)).as_warning());
    }
    for mem in &m.mems {
        if mem.reads.is_empty() {
            out.push(Diagnostic::new(
                &m.name,
                mem.loc,
                format!("memory `{}` is never read (it has no read port)", mem.name),
            )
            .as_warning());
        }
    }
    out
}
