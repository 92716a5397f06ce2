//! Registers, resets, memories, hierarchy, loops and the simulator API.

#[path = "sim_helpers.rs"]
mod helpers;

use helpers::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_hdl::ir::*;
use slamhdl_hdl::sim::{Sim, SimError};

/// `counter`: `q` counts up while `en` is 1; reset to `init`; plus `free`, a
/// register without reset that counts every cycle.
fn counter(width: u32, init: u128) -> Module {
    let t = BitTy::u(width);
    let mut mb = MB::new("counter");
    let en = mb.input("en", BitTy::u(1));
    let cnt = mb.reg_signal("cnt", t);
    let free = mb.reg_signal("free", t);
    let (ecnt, een, efree) = (mb.sig(cnt), mb.sig(en), mb.sig(free));
    let one = mb.k(1, t);
    let inc = mb.bin(Op::Add, ecnt, one);
    let finc = mb.bin(Op::Add, efree, one);
    mb.register(cnt, inc, Some(een), Some(init));
    mb.register(free, finc, None, None);
    mb.out("q", ecnt);
    mb.out("f", efree);
    mb.finish()
}

#[test]
fn counter_with_enable_and_reset() {
    let d = design(vec![counter(4, 3)]);
    let mut sim = Sim::new(&d).unwrap();
    let (en, rst, q, f) =
        (sim.port("en").unwrap(), sim.port("aresetn").unwrap(), sim.port("q").unwrap(), sim.port("f").unwrap());
    assert!(rst.is_input() && rst.width() == 1);
    // Two-state zero start: even a register with a reset value starts at 0.
    assert_eq!(sim.get(q), 0);
    assert_eq!(sim.cycle(), 0);
    // Resets start asserted (0): the first edge resets.
    sim.step();
    assert_eq!(sim.get(q), 3);
    assert_eq!(sim.get(f), 1, "a register without reset ignores the reset");

    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (mut model_q, mut model_f) = (3u128, 1u128);
    for _ in 0..2000 {
        let (e, r) = (rng.gen_range(0..2u128), (rng.gen_range(0..8u128) != 0) as u128);
        sim.set(en, e);
        sim.set(rst, r);
        sim.step();
        // Reset has priority over enable.
        model_q = if r == 0 {
            3
        } else if e == 1 {
            (model_q + 1) % 16
        } else {
            model_q
        };
        model_f = (model_f + 1) % 16;
        assert_eq!(sim.get(q), model_q);
        assert_eq!(sim.get(f), model_f);
        assert_eq!(sim.peek("cnt").unwrap(), model_q);
    }
    assert_eq!(sim.cycle(), 2001);
}

#[test]
fn register_transfers_are_race_free() {
    // a <= b, b <= a: a swap each cycle, whatever the order of the registers.
    let t = BitTy::u(8);
    let mut mb = MB::new("swap");
    let a = mb.reg_signal("a", t);
    let b = mb.reg_signal("b", t);
    let (ea, eb) = (mb.sig(a), mb.sig(b));
    mb.register(a, eb, None, Some(1));
    mb.register(b, ea, None, Some(2));
    mb.out("oa", ea);
    mb.out("ob", eb);
    let d = design(vec![mb.finish()]);
    let mut sim = Sim::new(&d).unwrap();
    sim.step(); // reset
    sim.set_by_name("aresetn", 1).unwrap();
    for i in 0..10 {
        let (x, y) = (sim.get_by_name("oa").unwrap(), sim.get_by_name("ob").unwrap());
        assert_eq!((x, y), if i % 2 == 0 { (1, 2) } else { (2, 1) });
        sim.step();
    }
}

/// `ram`: one write port and one read port, `depth` words of 8 bits.
fn ram(depth: u32, init: Option<Vec<u128>>) -> Module {
    let aw = addr_width(depth);
    let mut mb = MB::new("ram");
    let we = mb.input("we", BitTy::u(1));
    let wa = mb.input("waddr", BitTy::u(aw));
    let wd = mb.input("wdata", BitTy::u(8));
    let re = mb.input("re", BitTy::u(1));
    let ra = mb.input("raddr", BitTy::u(aw));
    let rd = mb.memread_signal("rdata", BitTy::u(8));
    let (e_we, e_wa, e_wd, e_re, e_ra, e_rd) = (mb.sig(we), mb.sig(wa), mb.sig(wd), mb.sig(re), mb.sig(ra), mb.sig(rd));
    mb.m.mems.push(Memory {
        name: "mem".into(),
        width: 8,
        depth,
        addr_width: aw,
        ports: sdp_ports(),
        init,
        writes: vec![WritePort { port: 0, enable: e_we, addr: e_wa, data: e_wd, strobe: None, loc: loc() }],
        reads: vec![ReadPort { port: 1, data: rd, enable: e_re, addr: e_ra, loc: loc() }],
        style: Default::default(),
        loc: loc(),
    });
    mb.out("q", e_rd);
    mb.finish()
}

#[test]
fn memory_is_read_first() {
    let d = design(vec![ram(16, None)]);
    let mut sim = Sim::new(&d).unwrap();
    let p = |s: &Sim, n: &str| s.port(n).unwrap();
    let (we, wa, wd, re, ra, q) =
        (p(&sim, "we"), p(&sim, "waddr"), p(&sim, "wdata"), p(&sim, "re"), p(&sim, "raddr"), p(&sim, "q"));
    // Write 0x11 at 3.
    sim.set(we, 1);
    sim.set(wa, 3);
    sim.set(wd, 0x11);
    sim.step();
    assert_eq!(sim.mem_read("mem", 3).unwrap(), 0x11);
    // Write 0x22 at 3 while reading 3: the read returns the old word.
    sim.set(wd, 0x22);
    sim.set(re, 1);
    sim.set(ra, 3);
    sim.step();
    assert_eq!(sim.get(q), 0x11);
    assert_eq!(sim.mem_read("mem", 3).unwrap(), 0x22);
    // The next read sees the new word.
    sim.set(we, 0);
    sim.step();
    assert_eq!(sim.get(q), 0x22);
    // Read enable 0 holds the read data.
    sim.set(re, 0);
    sim.set(ra, 4);
    sim.step();
    assert_eq!(sim.get(q), 0x22);
    // Memory and read data ignore the reset (aresetn is still 0 here).
    assert_eq!(sim.peek("aresetn").unwrap(), 0);
    assert!(matches!(sim.mem_read("mem", 16), Err(SimError::AddressOutOfRange { .. })));
    assert!(matches!(sim.mem_read("nope", 0), Err(SimError::UnknownMemory(_))));
}

#[test]
fn memory_against_a_model_with_addresses_beyond_the_depth() {
    // Depth 10: the 4-bit address reaches words 10..15, which exist (the
    // array has 2^addr_width words) and start at 0.
    let mut init: Vec<u128> = (0..10).map(|i| 0xa0 + i).collect();
    let d = design(vec![ram(10, Some(init.clone()))]);
    let mut sim = Sim::new(&d).unwrap();
    init.resize(16, 0);
    let mut model = init;
    let mut model_q = 0u128;
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    assert_eq!(sim.mem_read("mem", 9).unwrap(), 0xa9);
    for _ in 0..5000 {
        let (we, wa, wd) = (rng.gen_range(0..2u128), rng.gen_range(0..16u128), rng.gen_range(0..256u128));
        let (re, ra) = (rng.gen_range(0..2u128), rng.gen_range(0..16u128));
        for (n, v) in [("we", we), ("waddr", wa), ("wdata", wd), ("re", re), ("raddr", ra)] {
            sim.set_by_name(n, v).unwrap();
        }
        sim.step();
        if re == 1 {
            model_q = model[ra as usize];
        }
        if we == 1 {
            model[wa as usize] = wd;
        }
        assert_eq!(sim.get_by_name("q").unwrap(), model_q);
    }
    for (a, w) in model.iter().enumerate() {
        assert_eq!(sim.mem_read("mem", a as u64).unwrap(), *w);
    }
    sim.mem_write("mem", 0, 0x1ff).unwrap();
    assert_eq!(sim.mem_read("mem", 0).unwrap(), 0xff, "backdoor writes are masked");
}

/// `acc`: `sum <= sum + x` (reset 0) and a combinational `nx = x + 1`.
fn acc() -> Module {
    let t = BitTy::u(8);
    let mut mb = MB::new("acc");
    let x = mb.input("x", t);
    let sum = mb.reg_signal("sum", t);
    let (ex, es) = (mb.sig(x), mb.sig(sum));
    let nsum = mb.bin(Op::Add, es, ex);
    mb.register(sum, nsum, None, Some(0));
    let one = mb.k(1, t);
    let nx = mb.bin(Op::Add, ex, one);
    mb.out("s", es);
    mb.out("nx", nx);
    mb.finish()
}

/// `pair`: two `acc`s, the second fed by the first's `nx`.
fn pair(acc_index: usize) -> Module {
    let t = BitTy::u(8);
    let mut mb = MB::new("pair");
    let x = mb.input("x", t);
    let ex = mb.sig(x);
    let s0 = mb.inst_out_signal("s0", t);
    let n0 = mb.inst_out_signal("n0", t);
    let s1 = mb.inst_out_signal("s1", t);
    let en0 = mb.sig(n0);
    mb.m.instances.push(Instance {
        name: "u0".into(),
        module: acc_index,
        module_name: "acc".into(),
        inputs: vec![("x".into(), ex)],
        outputs: vec![("s".into(), s0), ("nx".into(), n0)],
        domains: vec![DomainId(0)],
        loc: loc(),
    });
    mb.m.instances.push(Instance {
        name: "u1".into(),
        module: acc_index,
        module_name: "acc".into(),
        inputs: vec![("x".into(), en0)],
        outputs: vec![("s".into(), s1)], // `nx` left unconnected
        domains: vec![DomainId(0)],
        loc: loc(),
    });
    let (es0, es1) = (mb.sig(s0), mb.sig(s1));
    mb.out("a", es0);
    mb.out("b", es1);
    mb.finish()
}

#[test]
fn two_level_hierarchy() {
    // top: domains 0 (aclk/aresetn) and 1 (bclk/bresetn); instance `p` of
    // `pair` in domain 1.
    let t = BitTy::u(8);
    let mut mb = MB::new("top");
    mb.m.domains.push(Domain { clock: "bclk".into(), reset_n: "bresetn".into() });
    mb.m.used_domains.push(true);
    let x = mb.input("x", t);
    let ex = mb.sig(x);
    let a = mb.inst_out_signal("pa", t);
    let b = mb.inst_out_signal("pb", t);
    mb.m.instances.push(Instance {
        name: "p".into(),
        module: 1,
        module_name: "pair".into(),
        inputs: vec![("x".into(), ex)],
        outputs: vec![("a".into(), a), ("b".into(), b)],
        domains: vec![DomainId(1)],
        loc: loc(),
    });
    let (ea, eb) = (mb.sig(a), mb.sig(b));
    let sum = mb.bin(Op::Add, ea, eb);
    mb.out("y", sum);
    let d = design(vec![acc(), pair(0), mb.finish()]);
    assert!(slamhdl_hdl::checks::check_design(&d).is_empty(), "{:?}", slamhdl_hdl::checks::check_design(&d));

    let mut sim = Sim::new(&d).unwrap();
    assert!(sim.port("aresetn").is_ok() && sim.port("bresetn").is_ok());
    assert!(sim.port("aclk").is_err(), "clocks are not ports");
    sim.set_by_name("aresetn", 1).unwrap(); // the wrong reset: nothing happens
    sim.set_by_name("x", 5).unwrap();
    sim.step();
    assert_eq!(sim.peek("p.u0.sum").unwrap(), 0, "bresetn is still 0: held in reset");
    sim.set_by_name("bresetn", 1).unwrap();
    let (mut s0, mut s1) = (0u128, 0u128);
    for c in 0..50u128 {
        let x = (c * 37) % 256;
        sim.set_by_name("x", x).unwrap();
        assert_eq!(sim.peek("p.u0.x").unwrap(), x);
        assert_eq!(sim.peek("p.u1.x").unwrap(), (x + 1) % 256, "u1 is fed combinationally by u0.nx");
        assert_eq!(sim.peek("p.n0").unwrap(), (x + 1) % 256);
        assert_eq!(sim.get_by_name("y").unwrap(), (s0 + s1) % 256);
        sim.step();
        s0 = (s0 + x) % 256;
        s1 = (s1 + x + 1) % 256;
        assert_eq!(sim.peek("p.u0.sum").unwrap(), s0);
        assert_eq!(sim.peek("p.u1.s").unwrap(), s1);
        assert_eq!(sim.peek("pa").unwrap(), s0);
    }
    let names: Vec<&str> = sim.signal_names().collect();
    assert!(names.contains(&"p.u1.nx") && names.contains(&"p.u0.sum") && names.contains(&"y"));
    assert!(matches!(sim.peek("p.u2.sum"), Err(SimError::UnknownSignal(_))));
}

#[test]
fn memory_inside_an_instance() {
    let t = BitTy::u(8);
    let mut mb = MB::new("top");
    let mut ins = vec![];
    for (n, ty) in
        [("we", BitTy::u(1)), ("waddr", BitTy::u(3)), ("wdata", t), ("re", BitTy::u(1)), ("raddr", BitTy::u(3))]
    {
        let s = mb.input(n, ty);
        let e = mb.sig(s);
        ins.push((n.to_string(), e));
    }
    let q = mb.inst_out_signal("rq", t);
    mb.m.instances.push(Instance {
        name: "r".into(),
        module: 0,
        module_name: "ram".into(),
        inputs: ins,
        outputs: vec![("q".into(), q)],
        domains: vec![DomainId(0)],
        loc: loc(),
    });
    let eq = mb.sig(q);
    mb.out("q", eq);
    let d = design(vec![ram(5, None), mb.finish()]);
    let mut sim = Sim::new(&d).unwrap();
    sim.set_by_name("we", 1).unwrap();
    sim.set_by_name("waddr", 4).unwrap();
    sim.set_by_name("wdata", 0x5a).unwrap();
    sim.step();
    assert_eq!(sim.mem_read("r.mem", 4).unwrap(), 0x5a);
    sim.set_by_name("waddr", 6).unwrap(); // beyond the depth of 5: word 6 of 8 exists
    sim.set_by_name("wdata", 0x77).unwrap();
    sim.set_by_name("re", 1).unwrap();
    sim.set_by_name("raddr", 4).unwrap();
    sim.step();
    assert_eq!(sim.get_by_name("q").unwrap(), 0x5a);
    sim.set_by_name("raddr", 6).unwrap();
    sim.step();
    assert_eq!(sim.get_by_name("q").unwrap(), 0x77, "words beyond the depth hold what was written");
    assert_eq!(sim.mem_names().collect::<Vec<_>>(), vec!["r.mem"]);
}

#[test]
fn comb_loop_in_a_module_is_detected() {
    let t = BitTy::u(4);
    let mut mb = MB::comb("looped");
    let i = mb.input("i", t);
    let a = mb.wire("a", t);
    let b = mb.wire("b", t);
    let (ei, eb) = (mb.sig(i), mb.sig(b));
    let s = mb.bin(Op::Add, eb, ei);
    mb.assign(a, s);
    let ea = mb.sig(a);
    let n = mb.e(Op::Not(ea), t);
    mb.assign(b, n);
    mb.out("o", ea);
    match Sim::new(&design(vec![mb.finish()])) {
        Err(SimError::CombLoop(names)) => {
            assert!(names.contains(&"a".to_string()) && names.contains(&"b".to_string()), "{names:?}");
            assert!(!names.contains(&"i".to_string()));
            let msg = SimError::CombLoop(names).to_string();
            assert!(msg.starts_with("combinational loop: "), "{msg}");
        }
        other => panic!("expected a loop, got {other:?}"),
    }
}

/// `thru`: `o = i` combinationally and `r = reg(i)`.
fn thru() -> Module {
    let t = BitTy::u(4);
    let mut mb = MB::new("thru");
    let i = mb.input("i", t);
    let ei = mb.sig(i);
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
    let one = mb.k(1, t);
    let inc = mb.bin(Op::Add, eo, one);
    mb.assign(w, inc);
    let ew = mb.sig(w);
    mb.m.instances.push(Instance {
        name: "u".into(),
        module: 0,
        module_name: "thru".into(),
        inputs: vec![("i".into(), ew)],
        outputs: vec![(port.into(), o)],
        domains: vec![DomainId(0)],
        loc: loc(),
    });
    mb.out("y", ew);
    design(vec![thru(), mb.finish()])
}

#[test]
fn comb_loop_through_an_instance_is_detected_exactly() {
    // Through the combinational output: a loop, named across the boundary.
    match Sim::new(&feedback("o")) {
        Err(SimError::CombLoop(names)) => {
            for n in ["w", "u.i", "u.o", "fb"] {
                assert!(names.contains(&n.to_string()), "{n} missing in {names:?}");
            }
        }
        other => panic!("expected a loop, got {other:?}"),
    }
    // Through the registered output: no loop; it counts.
    let mut sim = Sim::new(&feedback("r")).unwrap();
    for c in 1..20u128 {
        sim.step();
        assert_eq!(sim.get_by_name("y").unwrap(), (c + 1) % 16);
    }
}

#[test]
fn api_errors() {
    let d = design(vec![counter(8, 0)]);
    let mut sim = Sim::new(&d).unwrap();
    assert!(matches!(sim.port("nope"), Err(SimError::UnknownPort(_))));
    assert!(matches!(sim.set_by_name("q", 1), Err(SimError::NotAnInput(_))));
    assert!(!sim.port("q").unwrap().is_input());
    assert_eq!(sim.ports().len(), 4, "aresetn, en, q, f");
    assert_eq!(sim.signal_ty("cnt").unwrap(), BitTy::u(8));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let q = sim.port("q").unwrap();
        sim.set(q, 1)
    }));
    assert!(r.is_err(), "set on an output panics");

    // An undriven wire makes the design invalid.
    let mut mb = MB::comb("bad");
    let w = mb.wire("w", BitTy::u(1));
    let ew = mb.sig(w);
    mb.out("o", ew);
    match Sim::new(&design(vec![mb.finish()])) {
        Err(SimError::Invalid(e)) => assert!(e.to_string().contains("`w` is undriven"), "{e}"),
        other => panic!("{other:?}"),
    }
    assert!(matches!(Sim::new(&Design::default()), Err(SimError::Structure(_))));
}

#[test]
fn settling_is_lazy_and_consistent() {
    // A long chain: changing the input is seen by get without a step.
    let t = BitTy::u(16);
    let mut mb = MB::comb("chain");
    let i = mb.input("i", t);
    let mut e = mb.sig(i);
    let k = mb.k(3, t);
    for _ in 0..100 {
        e = mb.bin(Op::Add, e, k);
    }
    mb.out("o", e);
    let mut sim = Sim::new(&design(vec![mb.finish()])).unwrap();
    let (pi, po) = (sim.port("i").unwrap(), sim.port("o").unwrap());
    for v in [0u128, 7, 65535, 1000] {
        sim.set(pi, v);
        assert_eq!(sim.get(po), (v + 300) % 65536);
        assert_eq!(sim.get(po), (v + 300) % 65536);
    }
    let (instrs, _slots) = sim.program_size();
    assert_eq!(instrs, 100, "one instruction per adder; Sig/wires/ports are free");
}
