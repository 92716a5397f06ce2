//! Names: what the emitted Verilog, Verilator and a Vivado mixed-language
//! (VHDL) project all accept.
//!
//! Every signal, named constant, memory, instance, module and clock/reset port name
//!
//! * matches `^[A-Za-z][A-Za-z0-9_]*$`, contains no `__` (reserved by
//!   Verilator for its own names, and illegal in VHDL) and is at most
//!   [`MAX_NAME_LEN`] characters;
//! * is not a reserved word of Verilog-2005, SystemVerilog-2017 or the C++
//!   words Verilator rejects ([`super::keywords`]);
//! * does not start with `tmp_` or `unused_`, prefixes reserved for the names
//!   the emitter generates.
//!
//! Module, port and clock/reset names are also seen by VHDL, so they must not
//! be VHDL reserved words (compared case-insensitively) nor end in `_`.
//!
//! Uniqueness: signals, named constants, memories, instances and clock/reset ports share one
//! namespace per module (a clock or reset name may be shared by several
//! domains, but not used both as a clock and as a reset); ports, clocks and
//! resets are unique case-insensitively (VHDL); module names are unique in the
//! design case-insensitively (VHDL, and file names on case-insensitive file
//! systems).

use super::keywords::reserved;
use super::module_loc;
use crate::error::Diagnostic;
use crate::ir::{Design, Module, SrcLoc};
use std::collections::HashMap;

/// Longest accepted name.
pub const MAX_NAME_LEN: usize = 96;

/// Prefixes reserved for generated names.
pub const RESERVED_PREFIXES: &[&str] = &["tmp_", "unused_"];

/// What is wrong with `name` on its own, if anything (the end of a sentence
/// starting with the name); `port_like` adds the VHDL rules.
pub fn name_problem(name: &str, port_like: bool) -> Option<String> {
    let mut chars = name.chars();
    match chars.next() {
        None => return Some("is empty".into()),
        Some(c) if !c.is_ascii_alphabetic() => {
            return Some("must start with a letter (A-Z or a-z)".into());
        }
        _ => {}
    }
    if let Some(c) = name.chars().find(|c| !(c.is_ascii_alphanumeric() || *c == '_')) {
        return Some(format!("contains {c:?}; only letters, digits and `_` are allowed"));
    }
    if name.contains("__") {
        return Some("contains `__` (reserved by Verilator, illegal in VHDL)".into());
    }
    if name.len() > MAX_NAME_LEN {
        return Some(format!("is {} characters long; at most {MAX_NAME_LEN} are allowed", name.len()));
    }
    if let Some(why) = reserved(name, port_like) {
        return Some(format!("is {why}"));
    }
    if let Some(p) = RESERVED_PREFIXES.iter().find(|p| name.starts_with(**p)) {
        return Some(format!("starts with `{p}`, a prefix reserved for generated names"));
    }
    if port_like && name.ends_with('_') {
        return Some("ends with `_` (illegal in VHDL, which sees module and port names)".into());
    }
    None
}

/// Checks the names of `m` (not the uniqueness of its name in a design).
pub fn check<'a>(m: &'a Module, out: &mut Vec<Diagnostic>) {
    let push = |out: &mut Vec<Diagnostic>, loc: SrcLoc, what: &str, name: &str, port_like: bool| {
        if let Some(p) = name_problem(name, port_like) {
            out.push(Diagnostic::new(&m.name, loc, format!("{what} name `{name}` {p}")));
        }
    };
    push(out, module_loc(m), "module", &m.name, true);

    let is_port: Vec<bool> = {
        let mut v = vec![false; m.signals.len()];
        for p in &m.ports {
            if let Some(x) = v.get_mut(p.0 as usize) {
                *x = true;
            }
        }
        v
    };

    // One namespace: name -> (where, what).
    let mloc = module_loc(m);
    let mut space: HashMap<&str, (SrcLoc, &'static str)> = HashMap::new();
    let mut unique = |out: &mut Vec<Diagnostic>, name: &'a str, loc: SrcLoc, desc: &'static str| {
        if let Some((l0, d0)) = space.get(name) {
            out.push(
                Diagnostic::new(&m.name, loc, format!("{desc} `{name}` has the same name as a {d0}"))
                    .note(*l0, format!("the {d0} is declared here")),
            );
        } else {
            space.insert(name, (loc, desc));
        }
    };

    // Clock and reset ports: each name has one role.
    let mut roles: HashMap<&str, &'static str> = HashMap::new();
    for d in &m.domains {
        for (name, role) in [(d.clock.as_str(), "clock port"), (d.reset_n.as_str(), "reset port")] {
            match roles.get(name) {
                Some(r) if *r == role => continue,
                Some(r) => {
                    out.push(Diagnostic::new(&m.name, mloc, format!("`{name}` is used both as a {r} and as a {role}")));
                    continue;
                }
                None => {}
            }
            roles.insert(name, role);
            push(out, mloc, role, name, true);
            unique(out, name, mloc, role);
        }
    }
    for (i, s) in m.signals.iter().enumerate() {
        let desc = if is_port[i] { "port" } else { "signal" };
        push(out, s.loc, desc, &s.name, is_port[i]);
        unique(out, &s.name, s.loc, desc);
    }
    for p in &m.params {
        push(out, p.loc, "named constant", &p.name, false);
        unique(out, &p.name, p.loc, "named constant");
    }
    for mem in &m.mems {
        push(out, mem.loc, "memory", &mem.name, false);
        unique(out, &mem.name, mem.loc, "memory");
    }
    for inst in &m.instances {
        push(out, inst.loc, "instance", &inst.name, false);
        unique(out, &inst.name, inst.loc, "instance");
    }

    // Ports, clocks and resets: unique ignoring case (exact duplicates are
    // reported above).
    let mut lower: HashMap<String, (&str, SrcLoc)> = HashMap::new();
    let mut all: Vec<(&str, SrcLoc)> =
        m.domains.iter().flat_map(|d| [(d.clock.as_str(), mloc), (d.reset_n.as_str(), mloc)]).collect();
    all.extend(m.signals.iter().enumerate().filter(|(i, _)| is_port[*i]).map(|(_, s)| (s.name.as_str(), s.loc)));
    for (name, loc) in all {
        match lower.get(&name.to_ascii_lowercase()) {
            Some((other, l0)) if *other != name => out.push(
                Diagnostic::new(
                    &m.name,
                    loc,
                    format!("port `{name}` differs from port `{other}` only in case (VHDL names are case-insensitive)"),
                )
                .note(*l0, format!("`{other}` is declared here")),
            ),
            Some(_) => {}
            None => {
                lower.insert(name.to_ascii_lowercase(), (name, loc));
            }
        }
    }
}

/// Checks that module names are unique in the design, ignoring case.
pub fn check_design(d: &Design, out: &mut Vec<Diagnostic>) {
    let mut seen: HashMap<String, &str> = HashMap::new();
    for m in &d.modules {
        let key = m.name.to_ascii_lowercase();
        match seen.get(&key) {
            Some(other) if *other == m.name => {
                out.push(Diagnostic::new(&m.name, module_loc(m), format!("two modules are named `{}`", m.name)));
            }
            Some(other) => out.push(Diagnostic::new(
                &m.name,
                module_loc(m),
                format!("module `{}` differs from module `{other}` only in case", m.name),
            )),
            None => {
                seen.insert(key, &m.name);
            }
        }
    }
}
