//! Each check fires on a bad module and stays quiet on a good one.

#[path = "sim_helpers.rs"]
mod helpers;

use helpers::*;
use slamhdl_hdl::checks::{check_design, check_module, loops, unused_signals};
use slamhdl_hdl::ir::*;
use slamhdl_hdl::Diagnostic;

fn show(d: &[Diagnostic]) -> String {
    d.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("\n")
}

/// Exactly one diagnostic, containing every fragment.
#[track_caller]
fn one(d: &[Diagnostic], fragments: &[&str]) -> Diagnostic {
    assert_eq!(d.len(), 1, "expected one diagnostic, got:\n{}", show(d));
    for f in fragments {
        assert!(d[0].message.contains(f), "`{f}` not in `{}`", d[0].message);
    }
    d[0].clone()
}

/// A clean module: a registered adder with enable and a memory.
fn good() -> MB {
    let t = BitTy::u(8);
    let mut mb = MB::new("good");
    let a = mb.input("a", t);
    let b = mb.input("b", t);
    let en = mb.input("en", BitTy::u(1));
    let (ea, eb, een) = (mb.sig(a), mb.sig(b), mb.sig(en));
    let s = mb.bin(Op::Add, ea, eb);
    let sum = mb.wire("sum", t);
    mb.assign(sum, s);
    let q = mb.reg_signal("q", t);
    let esum = mb.sig(sum);
    mb.register(q, esum, Some(een), Some(0));
    let eq = mb.sig(q);
    mb.out("y", eq);
    let rd = mb.memread_signal("rd", t);
    let addr = mb.e(Op::Slice(ea, 0), BitTy::u(4));
    mb.m.mems.push(Memory {
        name: "mem".into(),
        width: 8,
        depth: 16,
        addr_width: 4,
        ports: sdp_ports(),
        init: None,
        writes: vec![WritePort { port: 0, enable: een, addr, data: eb, strobe: None, loc: loc() }],
        reads: vec![ReadPort { port: 1, data: rd, enable: een, addr, loc: loc() }],
        style: Default::default(),
        loc: loc(),
    });
    let erd = mb.sig(rd);
    mb.out("z", erd);
    mb
}

#[test]
fn good_module_is_clean() {
    let m = good().finish();
    assert!(check_module(&m).is_empty(), "{}", show(&check_module(&m)));
    assert!(check_design(&design(vec![m.clone()])).is_empty());
    assert!(unused_signals(&m).is_empty(), "{}", show(&unused_signals(&m)));
}

// ------------------------------------------------------------------ widths

#[test]
fn width_rules() {
    type Case = (&'static str, fn(&mut MB, ExprId, ExprId) -> ExprId);
    let cases: &[Case] = &[
        ("is u8 but must be u9", |mb, a, _| {
            let b9 = mb.e(Op::Ext(a), BitTy::u(9));
            mb.e(Op::Add(a, b9), BitTy::u(9))
        }),
        ("16 bits wide, not 15", |mb, a, b| mb.e(Op::Mul(a, b), BitTy::u(15))),
        ("same signedness", |mb, a, _| {
            let s = mb.e(Op::Cast(a), BitTy::s(8));
            mb.e(Op::Mul(a, s), BitTy::u(16))
        }),
        ("the result is u2 but must be u1", |mb, a, b| mb.e(Op::Cmp(CmpOp::Lt, a, b), BitTy::u(2))),
        ("compares u8 with s8", |mb, a, _| {
            let s = mb.e(Op::Cast(a), BitTy::s(8));
            mb.e(Op::Cmp(CmpOp::Eq, a, s), BitTy::u(1))
        }),
        ("out of range of a 8-bit operand", |mb, a, _| mb.e(Op::Slice(a, 5), BitTy::u(4))),
        ("10 bits wide in all, not 16", |mb, a, _| {
            let k = mb.k(0, BitTy::u(2));
            mb.e(Op::Concat(vec![k, a]), BitTy::u(16))
        }),
        ("extension narrows", |mb, a, _| mb.e(Op::Ext(a), BitTy::u(4))),
        ("extension changes signedness", |mb, a, _| mb.e(Op::Ext(a), BitTy::s(9))),
        ("cast changes the width", |mb, a, _| mb.e(Op::Cast(a), BitTy::s(9))),
        ("the select is u8, not one bit", |mb, a, b| mb.e(Op::Mux(a, a, b), BitTy::u(8))),
        ("does not fit in 8 bits", |mb, _, _| mb.k(0x100, BitTy::u(8))),
        ("(Ext) has width 4097, outside 1..=4096", |mb, a, _| mb.e(Op::Ext(a), BitTy::u(4097))),
        ("named constant #5 does not exist", |mb, _, _| mb.e(Op::Param(ParamId(5)), BitTy::u(2))),
        ("reads `K` (u2) into a node of type u3", |mb, _, _| {
            mb.m.params.push(Param { name: "K".into(), width: 2, value: 1, loc: loc() });
            mb.e(Op::Param(ParamId(0)), BitTy::u(3))
        }),
        ("named constant `K` = 0x4 does not fit in 2 bits", |mb, _, _| {
            mb.m.params.push(Param { name: "K".into(), width: 2, value: 4, loc: loc() });
            mb.e(Op::Param(ParamId(0)), BitTy::u(2))
        }),
        ("not an earlier node", |mb, a, _| {
            let next = ExprId(mb.m.exprs.len() as u32);
            mb.e(Op::Add(a, next), BitTy::u(8))
        }),
    ];
    for (msg, f) in cases {
        let mut mb = MB::comb("w");
        let a = mb.input("a", BitTy::u(8));
        let b = mb.input("b", BitTy::u(8));
        let (ea, eb) = (mb.sig(a), mb.sig(b));
        let e = f(&mut mb, ea, eb);
        // Read the bad node through a wire of its own type (not an error).
        let ty = mb.ty(e);
        let w = mb.output("o", ty);
        mb.assign(w, e);
        let m = mb.finish();
        let d = check_module(&m);
        let found: Vec<_> = d.iter().filter(|x| x.message.contains(msg)).collect();
        assert_eq!(found.len(), 1, "`{msg}`:\n{}", show(&d));
        assert_eq!(found[0].module, "w");
        assert!(found[0].loc.file.ends_with("checks_basic.rs"), "points at the test source: {}", found[0].loc);
    }
}

#[test]
fn assign_register_and_memory_widths() {
    let mut mb = good();
    let y = mb.m.find("y").unwrap();
    let e = mb.k(0, BitTy::u(7));
    let w = mb.wire("w7", BitTy::u(8));
    mb.assign(w, e);
    mb.m.regs[0].enable = Some(ExprId(0)); // `Sig(a)`: 8 bits
    mb.m.regs[0].reset = Some(256);
    mb.m.mems[0].addr_width = 5;
    mb.m.mems[0].init = Some(vec![0; 17]);
    let _ = y;
    let m = mb.finish();
    let d = check_module(&m);
    for f in [
        "assigns a u7 value to `w7` of type u8",
        "register `q` has a u8 enable",
        "reset value 0x100 does not fit",
        "must have a 4-bit address, not 5",
        "17 initial words for a depth of 16",
        "write port 0: the address is u4, not u5",
    ] {
        assert!(d.iter().any(|x| x.message.contains(f)), "`{f}` missing:\n{}", show(&d));
    }
}

// ----------------------------------------------------------------- drivers

#[test]
fn reset_names_must_name_the_reset_value() {
    for (value, width, reset, msg) in [
        (2u128, 3u32, Some(2u128), None),
        (1, 3, Some(2), Some("the reset name `S_B` is 3'd1, not its reset value")),
        (2, 2, Some(2), Some("the reset name `S_B` is 2'd2, not its reset value")),
        (2, 3, None, Some("the reset name `S_B` is 3'd2, not its reset value")),
    ] {
        let mut mb = MB::new("rn");
        let q = mb.reg_signal("q", BitTy::u(3));
        let eq = mb.sig(q);
        mb.register(q, eq, None, reset);
        mb.out("y", eq);
        mb.m.params.push(Param { name: "S_B".into(), width, value, loc: loc() });
        mb.m.regs[0].reset_name = Some(ParamId(0));
        let d = check_module(&mb.finish());
        match msg {
            None => assert!(d.is_empty(), "{}", show(&d)),
            Some(f) => {
                one(&d, &[f, "register `q`"]);
            }
        }
    }
}

#[test]
fn undriven_and_multiply_driven() {
    let mut mb = good();
    let w = mb.wire("dangling", BitTy::u(8));
    let ew = mb.sig(w);
    mb.out("o2", ew);
    let d = one(&check_module(&mb.m.clone()), &["wire `dangling` is undriven"]);
    assert!(d.loc.file.ends_with("checks_basic.rs"));

    let mut mb = good();
    let sum = mb.m.find("sum").unwrap();
    let k = mb.k(1, BitTy::u(8));
    mb.assign(sum, k);
    let d = one(&check_module(&mb.m), &["wire `sum` is driven 2 times"]);
    assert_eq!(d.notes.len(), 2, "both assignments are noted");
}

#[test]
fn driver_kinds() {
    let mut mb = good();
    let a = mb.m.find("a").unwrap();
    let q = mb.m.find("q").unwrap();
    let k = mb.k(1, BitTy::u(8));
    mb.assign(a, k);
    mb.assign(q, k);
    let d = check_module(&mb.m);
    assert!(d.iter().any(|x| x.message.contains("assignment to `a`, which is an input")), "{}", show(&d));
    assert!(d.iter().any(|x| x.message.contains("assignment to `q`, which is a register")), "{}", show(&d));
    assert_eq!(d.len(), 2, "{}", show(&d));

    let mut mb = good();
    mb.reg_signal("orphan", BitTy::u(3));
    mb.memread_signal("nodata", BitTy::u(8));
    mb.inst_out_signal("nowhere", BitTy::u(8));
    let d = check_module(&mb.m);
    for f in
        ["register `orphan` is undriven", "read data `nodata` is undriven", "instance output `nowhere` is undriven"]
    {
        assert!(d.iter().any(|x| x.message.contains(f)), "`{f}`:\n{}", show(&d));
    }

    let mut mb = good();
    mb.m.used_domains = vec![false];
    let d = check_module(&mb.m);
    assert!(
        d.iter().any(|x| x
            .message
            .contains("register `q` uses clock domain #0 (`aclk`), which `used_domains` does not mark")),
        "{}",
        show(&d)
    );
    assert!(d.iter().any(|x| x.message.contains("port `r` of memory `mem` uses clock domain #0")), "{}", show(&d));

    let mut mb = good();
    mb.m.ports.pop();
    mb.m.regs[0].domain = DomainId(3);
    let d = check_module(&mb.m);
    assert!(d.iter().any(|x| x.message.contains("output `z` is missing from the port list")), "{}", show(&d));
    assert!(d.iter().any(|x| x.message.contains("clock domain #3, which does not exist")), "{}", show(&d));
}

fn child() -> Module {
    let mut mb = MB::new("child");
    let i = mb.input("i", BitTy::s(6));
    let j = mb.input("j", BitTy::u(1));
    let (ei, ej) = (mb.sig(i), mb.sig(j));
    mb.out("o", ei);
    mb.out("p", ej);
    mb.finish()
}

fn parent(inputs: Vec<(&str, BitTy)>, outputs: Vec<(&str, BitTy)>, module: usize) -> Design {
    let mut mb = MB::new("parent");
    let x = mb.input("x", BitTy::s(6));
    let ex = mb.sig(x);
    let mut ins = vec![];
    for (n, ty) in inputs {
        let e = if ty == BitTy::s(6) { ex } else { mb.k(0, ty) };
        ins.push((n.to_string(), e));
    }
    let mut outs = vec![];
    for (n, ty) in outputs {
        let s = mb.inst_out_signal(&format!("c_{n}"), ty);
        outs.push((n.to_string(), s));
        let e = mb.sig(s);
        mb.out(&format!("y_{n}"), e);
    }
    mb.m.instances.push(Instance {
        name: "c".into(),
        module,
        module_name: "child".into(),
        inputs: ins,
        outputs: outs,
        domains: vec![DomainId(0)],
        loc: loc(),
    });
    design(vec![child(), mb.finish()])
}

#[test]
fn instance_connections() {
    let ok = parent(vec![("i", BitTy::s(6)), ("j", BitTy::u(1))], vec![("o", BitTy::s(6))], 0);
    assert!(check_design(&ok).is_empty(), "{}", show(&check_design(&ok)));

    one(&check_design(&parent(vec![("i", BitTy::s(6))], vec![], 0)), &["input `j` of `child` is not connected"]);
    one(
        &check_design(&parent(vec![("i", BitTy::u(6)), ("j", BitTy::u(1))], vec![], 0)),
        &["input `i` of `child` is s6 but is connected to a u6 value"],
    );
    one(
        &check_design(&parent(vec![("i", BitTy::s(6)), ("j", BitTy::u(1)), ("k", BitTy::u(1))], vec![], 0)),
        &["module `child` has no port `k`"],
    );
    one(
        &check_design(&parent(vec![("i", BitTy::s(6)), ("j", BitTy::u(1)), ("j", BitTy::u(1))], vec![], 0)),
        &["connects input `j` more than once"],
    );
    one(
        &check_design(&parent(vec![("i", BitTy::s(6)), ("j", BitTy::u(1))], vec![("o", BitTy::u(6))], 0)),
        &["output `o` of `child` is s6 but `c_o` is u6"],
    );
    one(
        &check_design(&parent(vec![("i", BitTy::s(6)), ("j", BitTy::u(1))], vec![("i", BitTy::s(6))], 0)),
        &["`i` of module `child` is an input, not an output"],
    );
    one(
        &check_design(&parent(vec![("i", BitTy::s(6)), ("j", BitTy::u(1))], vec![], 1)),
        &["does not come before this module"],
    );
}

// ------------------------------------------------------------------- loops

/// `thru`: `o = i` (combinational) and `r = reg(i)`.
fn thru() -> Module {
    let t = BitTy::u(4);
    let mut mb = MB::new("thru");
    let i = mb.input("i", t);
    let k = mb.input("k", t);
    let ei = mb.sig(i);
    let _ = mb.sig(k);
    mb.out("o", ei);
    let q = mb.reg_signal("q", t);
    mb.register(q, ei, None, None);
    let eq = mb.sig(q);
    mb.out("r", eq);
    mb.finish()
}

fn feedback(port: &str) -> Design {
    let t = BitTy::u(4);
    let mut mb = MB::new("top");
    let o = mb.inst_out_signal("fb", t);
    let w = mb.wire("w", t);
    let eo = mb.sig(o);
    mb.assign(w, eo);
    let ew = mb.sig(w);
    mb.m.instances.push(Instance {
        name: "u".into(),
        module: 0,
        module_name: "thru".into(),
        inputs: vec![("i".into(), ew), ("k".into(), ew)],
        outputs: vec![(port.into(), o)],
        domains: vec![DomainId(0)],
        loc: loc(),
    });
    mb.out("y", ew);
    design(vec![thru(), mb.finish()])
}

#[test]
fn loops_in_a_module_and_through_instances() {
    let t = BitTy::u(4);
    let mut mb = MB::comb("looped");
    let a = mb.wire("a", t);
    let b = mb.wire("b", t);
    let eb = mb.sig(b);
    let n = mb.e(Op::Not(eb), t);
    mb.assign(a, n);
    let ea = mb.sig(a);
    mb.assign(b, ea);
    mb.out("o", ea);
    let d = one(&check_module(&mb.m), &["combinational loop: `a` -> `b` -> `a`"]);
    assert_eq!(d.notes.len(), 2);

    // Through the combinational output of an instance: only the design check
    // sees it.
    let fb = feedback("o");
    assert!(check_module(fb.top()).is_empty());
    let d = one(&check_design(&fb), &["combinational loop", "`fb`", "`w`"]);
    assert!(d.notes.iter().any(|(_, n)| n.contains("output of instance `u`")), "{:?}", d.notes);
    // Through the registered output: no (false) loop.
    assert!(check_design(&feedback("r")).is_empty(), "{}", show(&check_design(&feedback("r"))));

    // The per-module summary: `o` depends on `i` only, `r` on nothing.
    let deps = loops::check(&thru(), None, &mut vec![]);
    assert_eq!(deps.outputs["o"], vec!["i".to_string()]);
    assert!(deps.outputs["r"].is_empty());
}

// ------------------------------------------------------------------- names

#[test]
fn bad_names() {
    let cases: &[(&str, bool, &str)] = &[
        ("logic", false, "SystemVerilog-2017 keyword"),
        ("wire", false, "Verilog-2005 keyword"),
        ("shortint", false, "SystemVerilog"),
        ("interface", false, "SystemVerilog"),
        ("tmp_x", false, "prefix reserved for generated names"),
        ("unused_y", false, "prefix reserved for generated names"),
        ("a__b", false, "contains `__`"),
        ("_a", false, "must start with a letter"),
        ("9lives", false, "must start with a letter"),
        ("a-b", false, "only letters, digits"),
        ("stack", false, "Verilator rejects"),
        ("Signal", true, "VHDL reserved word"),
        ("data_", true, "ends with `_`"),
    ];
    for &(name, as_port, msg) in cases {
        let mut mb = good();
        if as_port {
            let s = mb.input(name, BitTy::u(1));
            let _ = mb.sig(s);
        } else {
            let k = mb.k(0, BitTy::u(1));
            let w = mb.wire(name, BitTy::u(1));
            mb.assign(w, k);
        }
        let d = check_module(&mb.m);
        one(&d, &[&format!("`{name}`"), msg]);
    }
    // Not a problem as an internal signal: VHDL only sees ports.
    let mut mb = good();
    let k = mb.k(0, BitTy::u(1));
    let w = mb.wire("Signal", BitTy::u(1));
    mb.assign(w, k);
    assert!(check_module(&mb.m).is_empty());

    let long = "a".repeat(97);
    let mut mb = good();
    let k = mb.k(0, BitTy::u(1));
    let w = mb.wire(&long, BitTy::u(1));
    mb.assign(w, k);
    one(&check_module(&mb.m), &["97 characters long"]);
}

#[test]
fn name_uniqueness() {
    // A signal with the name of the memory.
    let mut mb = good();
    let k = mb.k(0, BitTy::u(1));
    let w = mb.wire("mem", BitTy::u(1));
    mb.assign(w, k);
    let d = one(&check_module(&mb.m), &["memory `mem` has the same name as a signal"]);
    assert_eq!(d.notes.len(), 1);
    // A signal named like the reset.
    let mut mb = good();
    let k = mb.k(0, BitTy::u(1));
    let w = mb.wire("aresetn", BitTy::u(1));
    mb.assign(w, k);
    one(&check_module(&mb.m), &["signal `aresetn` has the same name as a reset port"]);
    // Ports differing only in case.
    let mut mb = good();
    let s = mb.input("A", BitTy::u(1));
    let _ = mb.sig(s);
    one(&check_module(&mb.m), &["port `A` differs from port `a` only in case"]);
    // Modules differing only in case.
    let mut m2 = good().finish();
    m2.name = "Good".into();
    let d = check_design(&design(vec![good().finish(), m2]));
    one(&d, &["module `Good` differs from module `good` only in case"]);
    // A module named with a keyword.
    let mut m = good().finish();
    m.name = "module".into();
    one(&check_module(&m), &["module name `module`"]);
}

// ------------------------------------------------------------------ unused

#[test]
fn unused_warnings() {
    let mut mb = good();
    let i = mb.input("spare", BitTy::u(3));
    let _ = i;
    let w1 = mb.wire("w1", BitTy::u(8));
    let w2 = mb.wire("w2", BitTy::u(8));
    let ea = mb.sig(mb.m.find("a").unwrap());
    mb.assign(w1, ea);
    let e1 = mb.sig(w1);
    mb.assign(w2, e1);
    let r = mb.reg_signal("r", BitTy::u(8));
    mb.register(r, ea, None, None);
    // A Sig node that nothing uses does not count as a read.
    let y = mb.m.find("y").unwrap();
    let _ = y;
    let dead = mb.reg_signal("dead", BitTy::u(8));
    let k = mb.k(0, BitTy::u(8));
    mb.register(dead, k, None, None);
    let _unused_read = mb.sig(dead);
    let m = mb.finish();
    assert!(check_module(&m).is_empty(), "{}", show(&check_module(&m)));
    let u = unused_signals(&m);
    let msgs: Vec<&str> = u.iter().map(|d| d.message.as_str()).collect();
    assert_eq!(
        msgs,
        vec![
            "input `spare` is never read",
            "wire `w2` is never read",
            "register `r` is never read",
            "register `dead` is never read"
        ],
        "w1 is read by w2, outputs are never reported"
    );
}
