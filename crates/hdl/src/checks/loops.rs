//! Combinational loops: a value that depends on itself without a register or
//! memory read port in between.
//!
//! The graph has one node per signal and per expression; an expression
//! depends on its operands (and `Sig(s)` on `s`), a wire on the value of its
//! assignment, and an instance output on the instance inputs that the
//! instantiated module's output depends on combinationally ([`CombDeps`],
//! computed module by module in design order). Inputs, registers and memory
//! read data depend on nothing. So a path through an instance is reported
//! only if it really is combinational inside the instance (no false loops from
//! treating an instance as a black box).
//!
//! [`check`] without the children's dependencies (as [`super::check_module`]
//! calls it) treats every instance output as a source and so cannot see loops
//! that pass through an instance; [`super::check_design`] can.

use super::expr_name;
use super::graph::{cycle_in, is_loop, sccs};
use crate::error::Diagnostic;
use crate::ir::{Module, Op, SignalKind};
use std::collections::HashMap;

/// Combinational dependencies of a module's outputs on its inputs.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CombDeps {
    /// Output port name → names of the input ports it depends on
    /// combinationally, in signal order. Outputs with no such dependency map
    /// to an empty list.
    pub outputs: HashMap<String, Vec<String>>,
}

/// The dependency graph of a module: nodes `0..signals` are signals, then one
/// node per expression.
pub(crate) fn graph(m: &Module, children: Option<&[CombDeps]>) -> Vec<Vec<u32>> {
    let ns = m.signals.len();
    let ne = m.exprs.len();
    let mut succ: Vec<Vec<u32>> = vec![Vec::new(); ns + ne];
    for (i, e) in m.exprs.iter().enumerate() {
        let v = &mut succ[ns + i];
        match &e.op {
            Op::Sig(s) => {
                if (s.0 as usize) < ns {
                    v.push(s.0);
                }
            }
            op => {
                for o in Module::operands(op) {
                    if (o.0 as usize) < ne {
                        v.push((ns + o.0 as usize) as u32);
                    }
                }
            }
        }
    }
    for a in &m.assigns {
        let t = a.target.0 as usize;
        if t < ns && m.signals[t].kind == SignalKind::Wire && (a.value.0 as usize) < ne {
            succ[t].push((ns + a.value.0 as usize) as u32);
        }
    }
    if let Some(children) = children {
        for inst in &m.instances {
            let Some(deps) = children.get(inst.module) else { continue };
            for (port, sig) in &inst.outputs {
                let s = sig.0 as usize;
                if s >= ns || m.signals[s].kind != SignalKind::InstanceOutput {
                    continue;
                }
                let Some(ins) = deps.outputs.get(port) else { continue };
                for input in ins {
                    for (name, e) in &inst.inputs {
                        if name == input && (e.0 as usize) < ne {
                            succ[s].push((ns + e.0 as usize) as u32);
                        }
                    }
                }
            }
        }
    }
    succ
}

/// Reports the loops of `m` into `out` and returns its output → input
/// combinational dependencies. `children[k]` are the dependencies of
/// `design.modules[k]` (needed for every module `m` instantiates), or `None`
/// to treat instance outputs as sources.
pub fn check(m: &Module, children: Option<&[CombDeps]>, out: &mut Vec<Diagnostic>) -> CombDeps {
    let ns = m.signals.len();
    let succ = graph(m, children);
    let comps = sccs(&succ);

    // Instance that drives an instance-output signal, for notes.
    let mut driven_by: HashMap<u32, &str> = HashMap::new();
    for inst in &m.instances {
        for (_, s) in &inst.outputs {
            driven_by.insert(s.0, &inst.name);
        }
    }

    // Loops.
    for comp in &comps {
        if !is_loop(comp, &succ) {
            continue;
        }
        let cycle = cycle_in(comp, &succ);
        let sigs: Vec<u32> = cycle.iter().copied().filter(|&v| (v as usize) < ns).collect();
        let (names, loc): (Vec<String>, _) = if sigs.is_empty() {
            let names = cycle.iter().map(|&v| expr_name(m, v as usize - ns)).collect();
            (names, m.exprs[cycle[0] as usize - ns].loc)
        } else {
            let names = sigs.iter().map(|&v| format!("`{}`", m.signals[v as usize].name)).collect();
            (names, m.signals[sigs[0] as usize].loc)
        };
        let mut chain = names.join(" -> ");
        chain.push_str(" -> ");
        chain.push_str(&names[0]);
        let mut d = Diagnostic::new(
            &m.name,
            loc,
            format!("combinational loop: {chain} (each depends combinationally on the next)"),
        );
        for &v in &sigs {
            let s = &m.signals[v as usize];
            let text = match driven_by.get(&v) {
                Some(inst) => format!("`{}` declared here (output of instance `{inst}`)", s.name),
                None => format!("`{}` declared here", s.name),
            };
            d = d.note(s.loc, text);
        }
        out.push(d);
    }

    // Output -> input dependencies (bit sets over the module's inputs).
    let inputs: Vec<usize> = (0..ns).filter(|&i| m.signals[i].kind == SignalKind::Input).collect();
    let words = inputs.len().div_ceil(64).max(1);
    let mut bit_of = vec![usize::MAX; ns];
    for (b, &i) in inputs.iter().enumerate() {
        bit_of[i] = b;
    }
    let mut comp_of = vec![0usize; succ.len()];
    for (c, comp) in comps.iter().enumerate() {
        for &v in comp {
            comp_of[v as usize] = c;
        }
    }
    let mut sets: Vec<Vec<u64>> = Vec::with_capacity(comps.len());
    for (c, comp) in comps.iter().enumerate() {
        let mut set = vec![0u64; words];
        for &v in comp {
            let v = v as usize;
            if v < ns && bit_of[v] != usize::MAX {
                set[bit_of[v] / 64] |= 1 << (bit_of[v] % 64);
            }
            for &w in &succ[v] {
                let cw = comp_of[w as usize];
                if cw != c {
                    for (x, y) in set.iter_mut().zip(&sets[cw]) {
                        *x |= *y;
                    }
                }
            }
        }
        sets.push(set);
    }
    let mut deps = CombDeps::default();
    for (i, s) in m.signals.iter().enumerate() {
        if !s.output {
            continue;
        }
        let set = &sets[comp_of[i]];
        let names = inputs
            .iter()
            .enumerate()
            .filter(|(b, _)| set[b / 64] >> (b % 64) & 1 == 1)
            .map(|(_, &j)| m.signals[j].name.clone())
            .collect();
        deps.outputs.insert(s.name.clone(), names);
    }
    deps
}
