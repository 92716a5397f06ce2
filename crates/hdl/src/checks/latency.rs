//! Declared latency: a module's [`Module::latency`] (`set_latency`) against
//! the latency computed through its registers and instances.
//!
//! Each output's delay is the longest path, counted in clock edges, from any
//! input to it: a register adds 1 to the later of its next value and its
//! enable, an instance adds the child's declared latency to the latest of
//! its inputs, a combinational node takes the latest of its operands. The
//! module's computed latency is the smallest delay among the outputs that an
//! input reaches through at least one register or instance: the first clock
//! edge at which a beat's result is at an output. For a balanced pipeline
//! every output has that delay; for a tapped delay line such as the FAST
//! window (its newest column 2 edges after the input, its oldest 8) it is
//! the newest tap, which is what the window declares. Outputs reached
//! combinationally (a handshake's `ready`) are not the main path and are
//! left out.
//!
//! The delay cannot be computed through what has no structural latency, and
//! such signals are left out (they are not "from an input"): memory read
//! data (the age of the contents is the design's, not the structure's), the
//! outputs of an instance whose module declares no latency, and signals on
//! or after a feedback loop through registers (a counter, a register that
//! keeps its value through a multiplexer), whose delay is unbounded. When no
//! output is reached that way, nothing is checked. Otherwise a declared
//! latency other than the computed one is an error naming the module and
//! both numbers.

use super::module_loc;
use crate::error::Diagnostic;
use crate::ir::{Design, Module, Op, SignalKind};

/// What a signal's delay from the inputs is.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum D {
    /// Not reached from an input (or not computable).
    None,
    /// Reached after this many clock edges, at the latest.
    At(u32),
    /// On or after a feedback loop: unbounded.
    Loop,
}

fn later(a: D, b: D) -> D {
    match (a, b) {
        (D::At(x), D::At(y)) => D::At(x.max(y)),
        (D::At(x), _) | (_, D::At(x)) => D::At(x),
        _ => D::None,
    }
}

/// The latency computed for `m` (see the module doc); `child_latency` gives
/// the declared latency of the module an instance instantiates.
pub fn computed_latency(m: &Module, child_latency: &dyn Fn(usize) -> Option<u32>) -> Option<u32> {
    let ns = m.signals.len();
    let mut sig = vec![D::None; ns];
    for p in m.inputs() {
        sig[p.0 as usize] = D::At(0);
    }
    // a path longer than this went round a loop
    let bound: u32 = m.regs.len() as u32
        + m.instances.iter().map(|i| child_latency(i.module).unwrap_or(0)).sum::<u32>()
        + 1;
    let mut ex = vec![D::None; m.exprs.len()];
    loop {
        // expressions, operands first (they come earlier in the arena)
        for i in 0..m.exprs.len() {
            ex[i] = match &m.exprs[i].op {
                Op::Sig(s) => sig.get(s.0 as usize).copied().unwrap_or(D::None),
                op => Module::operands(op)
                    .iter()
                    .filter(|o| (o.0 as usize) < i)
                    .fold(D::None, |d, o| later(d, ex[o.0 as usize])),
            };
        }
        let e = |id: crate::ir::ExprId| ex.get(id.0 as usize).copied().unwrap_or(D::None);
        let mut next = sig.clone();
        for a in &m.assigns {
            if let Some(s) = next.get_mut(a.target.0 as usize) {
                *s = e(a.value);
            }
        }
        for r in &m.regs {
            let d = later(e(r.next), r.enable.map_or(D::None, e));
            if let Some(s) = next.get_mut(r.q.0 as usize) {
                *s = match d {
                    D::At(x) => D::At(x + 1),
                    other => other,
                };
            }
        }
        for inst in &m.instances {
            let d = match child_latency(inst.module) {
                Some(l) => match inst.inputs.iter().fold(D::None, |d, (_, x)| later(d, e(*x))) {
                    D::At(x) => D::At(x + l),
                    other => other,
                },
                None => D::None,
            };
            for (_, s) in &inst.outputs {
                if let Some(x) = next.get_mut(s.0 as usize) {
                    *x = d;
                }
            }
        }
        for (i, d) in next.iter_mut().enumerate() {
            if sig[i] == D::Loop || m.signals[i].kind == SignalKind::MemRead {
                *d = sig[i];
            } else if matches!(d, D::At(x) if *x > bound) {
                *d = D::Loop;
            }
        }
        if next == sig {
            break;
        }
        sig = next;
    }
    m.outputs()
        .filter_map(|o| match sig[o.0 as usize] {
            D::At(x) if x > 0 => Some(x),
            _ => None,
        })
        .min()
}

/// Appends a diagnostic to `out` when `m` declares a latency that differs
/// from the computed one; `ctx` is the design and `m`'s index in it, for the
/// latencies of instantiated modules (without it, instance outputs are not
/// reached).
pub fn check(m: &Module, ctx: Option<&Design>, out: &mut Vec<Diagnostic>) {
    let Some(declared) = m.latency else { return };
    let child = |k: usize| ctx.and_then(|d| d.modules.get(k)).and_then(|c| c.latency);
    if let Some(computed) = computed_latency(m, &child) {
        if computed != declared {
            out.push(Diagnostic::new(
                &m.name,
                module_loc(m),
                format!(
                    "module `{}` declares latency {declared}, but its registers and instances give {computed} from input to output",
                    m.name
                ),
            ));
        }
    }
}
