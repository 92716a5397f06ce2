//! A top around a core's top: the core instantiated with every port that
//! the wrapper does not drive or use itself passed through to a port of the
//! same name and type, its AXI4-Stream and AXI4 master descriptions
//! declared again, so that the report, the testbench and Vivado see the
//! wrapper's streams exactly as the core's. The AXI4-Lite wrappers of the
//! cores (`<core>::axi`) are built on it.

use slamhdl_hdl::ir::{Design, SignalKind};
use slamhdl_hdl::{Inst, ModuleBuilder, Ty, Val};

/// Instantiates `child`'s top as `inst` in `m`: the inputs named in `own`
/// get their values, every other input becomes an input of `m`; the
/// outputs named in `used` are left to the caller (through the returned
/// instance), every other output becomes an output of `m`.
pub fn wrap(m: &mut ModuleBuilder, inst: &str, child: &Design, own: &[(&str, Val)], used: &[&str]) -> Inst {
    let top = child.top();
    let mut inputs: Vec<(String, Val)> = vec![];
    let mut outputs: Vec<String> = vec![];
    for &pid in &top.ports {
        let s = top.signal(pid);
        let ty = if s.ty.signed { Ty::s(s.ty.width) } else { Ty::u(s.ty.width) };
        match s.kind {
            SignalKind::Input => match own.iter().find(|(n, _)| *n == s.name) {
                Some((_, v)) => inputs.push((s.name.clone(), v.clone())),
                None => inputs.push((s.name.clone(), m.input(&s.name, ty))),
            },
            _ if !used.contains(&s.name.as_str()) => outputs.push(s.name.clone()),
            _ => {}
        }
    }
    let named: Vec<(&str, Val)> = inputs.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let i = m.instance(inst, child, &named);
    for o in outputs {
        m.output_val(&o, &i.out(&o));
    }
    for s in &top.streams {
        m.add_stream(s.clone());
    }
    for a in &top.axi_masters {
        m.add_axi_master(a.clone());
    }
    i
}
