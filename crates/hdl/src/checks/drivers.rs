//! Drivers: every signal has exactly the driver its kind says, ports are
//! consistent, domains exist and instances match the modules they instantiate.
//!
//! * a `Wire` (outputs included) is driven by exactly one [`Assign`](crate::ir::Assign);
//!   no assignment targets an `Input`, `Reg`, `MemRead` or `InstanceOutput`;
//! * an output port is a `Wire`; an `Input` is not an output;
//! * every `Reg` is the `q` of exactly one [`Register`](crate::ir::Register),
//!   and a register's `q` is a `Reg`;
//! * every `MemRead` is the data of exactly one read port, and a read port's
//!   data is a `MemRead`;
//! * every `InstanceOutput` is connected to exactly one instance output, and
//!   an instance output connects to an `InstanceOutput`;
//! * `ports` lists every input and output exactly once and nothing else;
//! * register, memory and instance domains exist, and are marked in
//!   `used_domains` (an instance uses the parent domains to which it maps a
//!   domain the child uses; without the design, every mapped domain);
//! * with the design at hand ([`check`] with `Some`): the instantiated module
//!   comes earlier in the design and has the stated name; every child input is
//!   connected exactly once with the child's width and signedness, only child
//!   outputs are connected, each at most once, to signals of the child's type;
//!   the instance maps every child domain.

use super::{module_loc, ty_str};
use crate::error::Diagnostic;
use crate::ir::{Design, Module, SignalId, SignalKind, SrcLoc};
use std::collections::HashMap;

/// Checks drivers of `m`; `ctx` is the design and the index of `m` in it,
/// which enables the instance checks.
pub fn check(m: &Module, ctx: Option<(&Design, usize)>, out: &mut Vec<Diagnostic>) {
    let ns = m.signals.len();
    let err = |out: &mut Vec<Diagnostic>, loc: SrcLoc, msg: String| out.push(Diagnostic::new(&m.name, loc, msg));
    let valid = |s: SignalId| (s.0 as usize) < ns;

    // Who drives what.
    let mut assigns: Vec<Vec<SrcLoc>> = vec![vec![]; ns];
    let mut regs: Vec<Vec<SrcLoc>> = vec![vec![]; ns];
    let mut reads: Vec<Vec<SrcLoc>> = vec![vec![]; ns];
    let mut inst_outs: Vec<Vec<SrcLoc>> = vec![vec![]; ns];

    for a in &m.assigns {
        if !valid(a.target) {
            err(out, a.loc, format!("assignment to signal #{}, which does not exist", a.target.0));
            continue;
        }
        let s = m.signal(a.target);
        if s.kind != SignalKind::Wire {
            err(
                out,
                a.loc,
                format!("assignment to `{}`, which is {} and cannot be assigned", s.name, kind_phrase(s.kind)),
            );
            // Reported here; do not count it as a second driver below.
            continue;
        }
        assigns[a.target.0 as usize].push(a.loc);
    }
    for r in &m.regs {
        if !valid(r.q) {
            err(out, r.loc, format!("register drives signal #{}, which does not exist", r.q.0));
            continue;
        }
        let s = m.signal(r.q);
        if s.kind != SignalKind::Reg {
            err(
                out,
                r.loc,
                format!("register drives `{}`, which is {}, not a register signal", s.name, kind_phrase(s.kind)),
            );
            continue;
        }
        regs[r.q.0 as usize].push(r.loc);
        if r.domain.0 as usize >= m.domains.len() {
            err(out, r.loc, format!("register `{}` is in clock domain #{}, which does not exist", s.name, r.domain.0));
        }
    }
    for mem in &m.mems {
        for (k, rp) in mem.reads.iter().enumerate() {
            if !valid(rp.data) {
                err(
                    out,
                    mem.loc,
                    format!(
                        "read port {k} of memory `{}` drives signal #{}, which does not exist",
                        mem.name, rp.data.0
                    ),
                );
                continue;
            }
            let s = m.signal(rp.data);
            if s.kind != SignalKind::MemRead {
                err(
                    out,
                    mem.loc,
                    format!(
                        "read port {k} of memory `{}` drives `{}`, which is {}, not read data",
                        mem.name,
                        s.name,
                        kind_phrase(s.kind)
                    ),
                );
                continue;
            }
            reads[rp.data.0 as usize].push(mem.loc);
        }
    }
    for inst in &m.instances {
        for (port, sig) in &inst.outputs {
            if !valid(*sig) {
                err(
                    out,
                    inst.loc,
                    format!(
                        "output `{port}` of instance `{}` drives signal #{}, which does not exist",
                        inst.name, sig.0
                    ),
                );
                continue;
            }
            let s = m.signal(*sig);
            if s.kind != SignalKind::InstanceOutput {
                err(
                    out,
                    inst.loc,
                    format!(
                        "output `{port}` of instance `{}` drives `{}`, which is {}, not an instance output",
                        inst.name,
                        s.name,
                        kind_phrase(s.kind)
                    ),
                );
                continue;
            }
            inst_outs[sig.0 as usize].push(inst.loc);
        }
        for (i, d) in inst.domains.iter().enumerate() {
            if d.0 as usize >= m.domains.len() {
                err(
                    out,
                    inst.loc,
                    format!(
                        "instance `{}` connects its domain {i} to domain #{}, which does not exist",
                        inst.name, d.0
                    ),
                );
            }
        }
    }

    // Domains in use must be marked in `used_domains` (the emitter gives
    // only those a clock and reset port).
    let marked = |d: usize| m.used_domains.get(d).copied().unwrap_or(false);
    let unmarked = |out: &mut Vec<Diagnostic>, loc: SrcLoc, what: String, d: usize| {
        if d < m.domains.len() && !marked(d) {
            err(
                out,
                loc,
                format!(
                    "{what} uses clock domain #{d} (`{}`), which `used_domains` does not mark as used",
                    m.domains[d].clock
                ),
            );
        }
    };
    for r in &m.regs {
        if valid(r.q) {
            unmarked(out, r.loc, format!("register `{}`", m.signal(r.q).name), r.domain.0 as usize);
        }
    }
    for mem in &m.mems {
        for p in &mem.ports {
            if (p.domain.0 as usize) < m.domains.len() {
                unmarked(out, p.loc, format!("port `{}` of memory `{}`", p.name, mem.name), p.domain.0 as usize);
            }
        }
    }
    for inst in &m.instances {
        let child_uses = |k: usize| match ctx {
            Some((d, _)) => match d.modules.get(inst.module) {
                Some(c) => c.used_domains.get(k).copied().unwrap_or(false),
                None => true,
            },
            None => true,
        };
        for (k, pd) in inst.domains.iter().enumerate() {
            if child_uses(k) {
                unmarked(out, inst.loc, format!("instance `{}`", inst.name), pd.0 as usize);
            }
        }
    }

    // Each signal against its kind.
    for (i, s) in m.signals.iter().enumerate() {
        let (what, drivers) = match s.kind {
            SignalKind::Input => {
                if s.output {
                    err(out, s.loc, format!("input `{}` is marked as an output", s.name));
                }
                continue;
            }
            SignalKind::Wire => ("assignments", &assigns[i]),
            SignalKind::Reg => ("registers", &regs[i]),
            SignalKind::MemRead => ("memory read ports", &reads[i]),
            SignalKind::InstanceOutput => ("instance outputs", &inst_outs[i]),
        };
        if s.output && s.kind != SignalKind::Wire {
            err(out, s.loc, format!("output `{}` is {}; an output port must be a wire", s.name, kind_phrase(s.kind)));
        }
        match drivers.len() {
            1 => {}
            0 => err(
                out,
                s.loc,
                format!(
                    "{} `{}` is undriven (no {what} drive it)",
                    if s.output { "output" } else { kind_noun(s.kind) },
                    s.name
                ),
            ),
            n => {
                let mut d = Diagnostic::new(
                    &m.name,
                    s.loc,
                    format!("{} `{}` is driven {n} times ({n} {what})", kind_noun(s.kind), s.name),
                );
                for l in drivers {
                    d = d.note(*l, "driven here");
                }
                out.push(d);
            }
        }
    }

    // Ports.
    let mut in_ports = vec![false; ns];
    for p in &m.ports {
        if !valid(*p) {
            err(out, module_loc(m), format!("port #{} does not exist", p.0));
            continue;
        }
        let s = m.signal(*p);
        if in_ports[p.0 as usize] {
            err(out, s.loc, format!("`{}` is listed twice in the port list", s.name));
        }
        in_ports[p.0 as usize] = true;
        if s.kind != SignalKind::Input && !s.output {
            err(out, s.loc, format!("`{}` is in the port list but is neither an input nor an output", s.name));
        }
    }
    for (i, s) in m.signals.iter().enumerate() {
        if (s.kind == SignalKind::Input || s.output) && !in_ports[i] {
            let dir = if s.kind == SignalKind::Input { "input" } else { "output" };
            err(out, s.loc, format!("{dir} `{}` is missing from the port list", s.name));
        }
    }

    // Instances against their modules.
    let Some((design, me)) = ctx else { return };
    for inst in &m.instances {
        let l = inst.loc;
        if inst.module >= me {
            err(
                out,
                l,
                format!(
                    "instance `{}` instantiates module #{}, which does not come before this module (#{me}) in the design",
                    inst.name, inst.module
                ),
            );
            continue;
        }
        let child = &design.modules[inst.module];
        if child.name != inst.module_name {
            err(
                out,
                l,
                format!(
                    "instance `{}` names module `{}` but instantiates `{}`",
                    inst.name, inst.module_name, child.name
                ),
            );
        }
        if inst.domains.len() != child.domains.len() {
            err(
                out,
                l,
                format!(
                    "instance `{}` maps {} clock domains but `{}` has {}",
                    inst.name,
                    inst.domains.len(),
                    child.name,
                    child.domains.len()
                ),
            );
        }
        let child_port = |name: &str| {
            child
                .ports
                .iter()
                .copied()
                .filter(|p| (p.0 as usize) < child.signals.len())
                .find(|&p| child.signal(p).name == name)
        };
        let mut seen: HashMap<&str, ()> = HashMap::new();
        for (port, e) in &inst.inputs {
            if seen.insert(port.as_str(), ()).is_some() {
                err(out, l, format!("instance `{}` connects input `{port}` more than once", inst.name));
                continue;
            }
            match child_port(port) {
                None => err(out, l, format!("instance `{}`: module `{}` has no port `{port}`", inst.name, child.name)),
                Some(p) => {
                    let cs = child.signal(p);
                    if cs.kind != SignalKind::Input {
                        err(
                            out,
                            l,
                            format!(
                                "instance `{}`: `{port}` of module `{}` is an output, not an input",
                                inst.name, child.name
                            ),
                        );
                    } else if let Some(x) = m.exprs.get(e.0 as usize) {
                        if x.ty != cs.ty {
                            err(
                                out,
                                l,
                                format!(
                                    "instance `{}`: input `{port}` of `{}` is {} but is connected to a {} value",
                                    inst.name,
                                    child.name,
                                    ty_str(cs.ty),
                                    ty_str(x.ty)
                                ),
                            );
                        }
                    }
                }
            }
        }
        for p in child.inputs() {
            let name = &child.signal(p).name;
            if !inst.inputs.iter().any(|(n, _)| n == name) {
                err(out, l, format!("instance `{}`: input `{name}` of `{}` is not connected", inst.name, child.name));
            }
        }
        let mut seen: HashMap<&str, ()> = HashMap::new();
        for (port, sig) in &inst.outputs {
            if seen.insert(port.as_str(), ()).is_some() {
                err(out, l, format!("instance `{}` connects output `{port}` more than once", inst.name));
                continue;
            }
            match child_port(port) {
                None => err(out, l, format!("instance `{}`: module `{}` has no port `{port}`", inst.name, child.name)),
                Some(p) => {
                    let cs = child.signal(p);
                    if !cs.output {
                        err(
                            out,
                            l,
                            format!(
                                "instance `{}`: `{port}` of module `{}` is an input, not an output",
                                inst.name, child.name
                            ),
                        );
                    } else if let Some(ps) = m.signals.get(sig.0 as usize) {
                        if ps.ty != cs.ty {
                            err(
                                out,
                                l,
                                format!(
                                    "instance `{}`: output `{port}` of `{}` is {} but `{}` is {}",
                                    inst.name,
                                    child.name,
                                    ty_str(cs.ty),
                                    ps.name,
                                    ty_str(ps.ty)
                                ),
                            );
                        }
                    }
                }
            }
        }
    }
}

fn kind_phrase(k: SignalKind) -> &'static str {
    match k {
        SignalKind::Input => "an input",
        SignalKind::Wire => "a wire",
        SignalKind::Reg => "a register",
        SignalKind::MemRead => "memory read data",
        SignalKind::InstanceOutput => "an instance output",
    }
}

fn kind_noun(k: SignalKind) -> &'static str {
    match k {
        SignalKind::Input => "input",
        SignalKind::Wire => "wire",
        SignalKind::Reg => "register",
        SignalKind::MemRead => "read data",
        SignalKind::InstanceOutput => "instance output",
    }
}
