//! Test designs of the DSL's control, shift and count operations, and what
//! runs them: the DSL simulator against a plain-Rust reference written in the
//! test, then the same vectors on Verilator and on Icarus; and the RTL checks
//! of `tests/rtl_lint.rs` (Verilator `-Wall`, `iverilog -Wall`, no latch
//! after Yosys `proc`) for any emitted design.
//!
//! The designs live here (not in the tests) so that `rtl_lint` checks the
//! same modules that `dsl_control` and `dsl_shift_lzc` simulate (with
//! [`crate::lint_rtl`]).

use crate::scratch;
use slamhdl_cosim::icarus::cycle as icarus_cycle;
use slamhdl_cosim::{build, test_cache_root, run_cycle, CycleOutcome, CycleSpec, CycleVectors, Harness, ScalarPort, Word};
use slamhdl_hdl::blocks::counter::counter;
use slamhdl_hdl::blocks::fsm::Fsm;
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::sim::Sim;
use slamhdl_hdl::verilog::{emit_design, EmitOptions};
use slamhdl_hdl::ir::{DomainId, PortKind, ReadMode};
use slamhdl_hdl::{mux, Bits, ModuleBuilder, Priority, Ty, Val, WriteAccess};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A test design with its ports (name, width), in port order.
pub struct TestDesign {
    /// The elaborated design.
    pub design: Design,
    /// Input ports.
    pub inputs: Vec<(String, u32)>,
    /// Output ports.
    pub outputs: Vec<(String, u32)>,
}

impl TestDesign {
    /// Finish `m` (no error, no warning) and list its ports.
    pub fn new(m: ModuleBuilder) -> TestDesign {
        let design = m.finish().unwrap_or_else(|e| panic!("{e}"));
        assert!(design.warnings.is_empty(), "warnings: {:?}", design.warnings);
        let top = design.top().clone();
        let port = |p| (top.signal(p).name.clone(), top.signal(p).ty.width);
        TestDesign { inputs: top.inputs().map(port).collect(), outputs: top.outputs().map(port).collect(), design }
    }
    /// The same for a design already finished (no warning allowed).
    pub fn from_design(design: Design) -> TestDesign {
        assert!(design.warnings.is_empty(), "warnings: {:?}", design.warnings);
        let top = design.top().clone();
        let port = |p| (top.signal(p).name.clone(), top.signal(p).ty.width);
        TestDesign { inputs: top.inputs().map(port).collect(), outputs: top.outputs().map(port).collect(), design }
    }
    /// The top module's name.
    pub fn top(&self) -> String {
        self.design.top().name.clone()
    }
}

/// Variable shifts of unsigned, signed and fixed-point values, of 1 to 128
/// bits, by amounts narrower and wider than needed.
pub fn shift_design() -> TestDesign {
    let mut m = ModuleBuilder::new("dsl_shift");
    let a = m.input("a", Ty::u(13));
    let sa = m.input("sa", Ty::s(13));
    let fq = m.input("fq", Ty::sq(6, 2));
    let b = m.input("b", Ty::u(64));
    let w = m.input("w", Ty::u(128));
    let x1 = m.input("x1", Ty::bit());
    let n1 = m.input("n1", Ty::bit());
    let n3 = m.input("n3", Ty::u(3));
    let n5 = m.input("n5", Ty::u(5));
    let n7 = m.input("n7", Ty::u(7));
    m.output_val("shl_u", &a.shl_var(&n3));
    m.output_val("shl_s", &sa.shl_var(&n3));
    m.output_val("shl_q", &fq.shl_var(&n1));
    m.output_val("shl_1", &x1.shl_var(&n3));
    m.output_val("shlb_u", &a.shl_var_bits(&n5, 13));
    m.output_val("shlb_narrow", &a.shl_var_bits(&n3, 5));
    m.output_val("shlb_s", &sa.shl_var_bits(&n5, 20));
    m.output_val("shlb_b", &b.shl_var_bits(&n7, 64));
    m.output_val("shlb_w", &w.shl_var_bits(&n7, 128));
    m.output_val("shr_u", &a.shr_var(&n5));
    m.output_val("shr_s", &sa.shr_var(&n5));
    m.output_val("shr_q", &fq.shr_var(&n3));
    m.output_val("shr_b", &b.shr_var(&n7));
    m.output_val("shr_bs", &b.as_signed().shr_var(&n7));
    m.output_val("shr_w", &w.shr_var(&n7));
    m.output_val("shr_ws", &w.as_signed().shr_var(&n7));
    m.output_val("shr_1", &x1.shr_var(&n3));
    TestDesign::new(m)
}

/// Widths of the operands of [`count_design`].
pub const COUNT_WIDTHS: [u32; 7] = [1, 2, 5, 8, 13, 64, 128];

/// Leading and trailing zeros and both priority encoders of operands of
/// every width in [`COUNT_WIDTHS`] (inputs `v<w>`, outputs `lz<w>`, `tz<w>`,
/// `lo<w>`, `lo<w>_valid`, `hi<w>`, `hi<w>_valid`).
pub fn count_design() -> TestDesign {
    let mut m = ModuleBuilder::new("dsl_count");
    for w in COUNT_WIDTHS {
        let v = m.input(&format!("v{w}"), Ty::u(w));
        m.output_val(&format!("lz{w}"), &v.leading_zeros());
        m.output_val(&format!("tz{w}"), &v.trailing_zeros());
        let lo = v.priority_encode(Priority::Lowest);
        m.output_val(&format!("lo{w}"), &lo.index);
        m.output_val(&format!("lo{w}_valid"), &lo.valid);
        let hi = v.priority_encode(Priority::Highest);
        m.output_val(&format!("hi{w}"), &hi.index);
        m.output_val(&format!("hi{w}_valid"), &hi.valid);
    }
    TestDesign::new(m)
}

/// `when` / `elsewhen` / `otherwise`, nested, and `switch` with and without
/// default, on wires (with and without a default) and registers (with and
/// without an enable).
pub fn when_design() -> TestDesign {
    let mut m = ModuleBuilder::new("dsl_when");
    let c1 = m.input("c1", Ty::bit());
    let c2 = m.input("c2", Ty::bit());
    let en = m.input("en", Ty::bit());
    let sel = m.input("sel", Ty::u(2));
    let sel3 = m.input("sel3", Ty::u(3));
    let d = m.input("d", Ty::u(8));
    let e = m.input("e", Ty::u(8));
    // y: a default, a nested when, and a later set that wins
    let y = m.wire_default("y", Ty::u(8), &Val::uint(8, 0x5a));
    m.when(&c1, |m| {
        m.set(&y, &d);
        m.when(&c2, |m| m.set(&y, &e));
    })
    .elsewhen(&c2, |m| m.set(&y, &(&d ^ &e)));
    m.when(&sel.equals(&Val::uint(2, 3)), |m| m.set(&y, &Val::uint(8, 0xff)));
    m.output_val("y_o", &y.v());
    // z: a switch with a default (no wire default needed)
    let z = m.wire("z", Ty::u(8));
    m.switch(&sel3)
        .case(0, |m| m.set(&z, &d))
        .case(1, |m| m.set(&z, &e))
        .case(5, |m| m.set(&z, &(&d & &e)))
        .default(|m| m.set(&z, &Val::uint(5, 0x11)));
    m.output_val("z_o", &z.v());
    // z2: a switch naming every value
    let z2 = m.output("z2", Ty::u(8));
    m.switch(&sel)
        .case(0, |m| m.set(&z2, &e))
        .case(1, |m| m.set(&z2, &d.bits(0, 4)))
        .case(2, |m| m.set(&z2, &Val::uint(8, 7)))
        .case(3, |m| m.set(&z2, &(&d | &e)));
    // acc: kept unless set
    let acc = m.reg("acc", Ty::u(8), Some(0));
    m.when(&c1, |m| m.set(&acc, &d)).elsewhen(&c2, |m| m.set(&acc, &(&acc.q() + &e).bits(0, 8)));
    m.output_val("acc_q", &acc.q());
    // r2: an unconditional set, overridden under a condition
    let r2 = m.reg("r2", Ty::u(8), Some(3));
    m.set(&r2, &d);
    m.when(&c2, |m| m.set(&r2, &e));
    m.output_val("r2_q", &r2.q());
    // r3: an enable on top of a when (with a reset: Icarus would see X until
    // the first enabled edge otherwise)
    let r3 = m.reg("r3", Ty::u(8), Some(1));
    m.set_enable(&r3, &en);
    m.set(&r3, &e);
    m.when(&c1, |m| m.set(&r3, &d));
    m.output_val("r3_q", &r3.q());
    TestDesign::new(m)
}

/// The states of the first machine of [`fsm_design`] (five: not a power of
/// two), in encoding order.
pub const CTL_STATES: [&str; 5] = ["IDLE", "LOAD", "RUN", "WAIT", "DONE"];
/// The states of the second machine (four).
pub const TOG_STATES: [&str; 4] = ["A", "B", "C", "D"];

/// Two state machines on inputs `go`, `stop`, `c1`, `c2`:
///
/// * `ctl` ([`CTL_STATES`], reset `IDLE`): IDLE -go-> LOAD; LOAD -> RUN;
///   RUN -stop-> DONE, RUN -c1-> WAIT; WAIT -c2-> RUN, WAIT -stop-> DONE;
///   DONE -!go-> IDLE. Outputs `ctl` (the state) and `busy` (RUN or WAIT).
/// * `tog` ([`TOG_STATES`], reset `C`): A -c1-> B; B -c2-> C, B -c1-> A;
///   C -> D; D -go-> A. Output `tog` and `in_b`.
pub fn fsm_design() -> TestDesign {
    let mut m = ModuleBuilder::new("dsl_fsm");
    let go = m.input("go", Ty::bit());
    let stop = m.input("stop", Ty::bit());
    let c1 = m.input("c1", Ty::bit());
    let c2 = m.input("c2", Ty::bit());
    let mut f = Fsm::new(&mut m, "ctl", &CTL_STATES, "IDLE");
    f.transition(&mut m, "IDLE", &go, "LOAD");
    f.goto(&mut m, "LOAD", "RUN");
    f.transition(&mut m, "RUN", &stop, "DONE");
    f.transition(&mut m, "RUN", &c1, "WAIT");
    f.transition(&mut m, "WAIT", &c2, "RUN");
    f.transition(&mut m, "WAIT", &stop, "DONE");
    f.transition(&mut m, "DONE", &!&go, "IDLE");
    m.output_val("ctl", &f.state());
    m.output_val("busy", &(&f.is("RUN") | &f.is("WAIT")));
    f.finish(&mut m);
    let mut t = Fsm::new(&mut m, "tog", &TOG_STATES, "C");
    t.transition(&mut m, "A", &c1, "B");
    t.transition(&mut m, "B", &c2, "C");
    t.transition(&mut m, "B", &c1, "A");
    t.goto(&mut m, "C", "D");
    t.transition(&mut m, "D", &go, "A");
    m.output_val("tog", &t.state());
    m.output_val("in_b", &t.is("B"));
    t.finish(&mut m);
    TestDesign::new(m)
}

/// Three counters: `cnt_a` (0..=9, enable `en`, clear `clr`, load `ld` of
/// `lv`: u4, so values above 9 can be loaded), `cnt_b` (0..=15, free
/// running) and `cnt_c` (0..=5 in 6 bits, clear `clr`, no enable). Outputs
/// `<name>`, `<name>_max` and `<name>_wrap_o`.
pub fn counter_design() -> TestDesign {
    let mut m = ModuleBuilder::new("dsl_counter");
    let en = m.input("en", Ty::bit());
    let clr = m.input("clr", Ty::bit());
    let ld = m.input("ld", Ty::bit());
    let lv = m.input("lv", Ty::u(4));
    let a = counter("cnt_a", 9).enable(&en).clear(&clr).load(&ld, &lv).build(&mut m);
    let b = counter("cnt_b", 15).build(&mut m);
    let c = counter("cnt_c", 5).width(6).clear(&clr).build(&mut m);
    for (n, k) in [("cnt_a", &a), ("cnt_b", &b), ("cnt_c", &c)] {
        m.output_val(&format!("{n}_q"), &k.count);
        m.output_val(&format!("{n}_max"), &k.at_max);
        m.output_val(&format!("{n}_wrap_o"), &k.wrap);
    }
    TestDesign::new(m)
}

/// A flag that becomes 1 `latency` cycles after the first cycle with
/// `enable` 1 and stays 1: when a read port's data is defined (the memory
/// tests first write every word), so that outputs never carry Icarus's X of
/// a read register that has not read yet.
fn read_seen(m: &mut ModuleBuilder, name: &str, enable: &Val, latency: u32) -> Val {
    let seen = m.reg(name, Ty::bit(), Some(0));
    let next = &seen.q() | enable;
    m.set_next(&seen, &next);
    let mut v = seen.q();
    for k in 1..latency {
        v = m.register(&format!("{name}_d{k}"), &v, None, Some(0));
    }
    v
}

/// `data` where `ok` is 1, else 0.
fn masked(ok: &Val, data: &Val) -> Val {
    mux(ok, data, &Val::uint(data.width(), 0))
}

/// 1K x 32, a write port and a latency-2 read port (UG901's simple dual port
/// with the output register). Inputs `we`, `waddr`, `wdata`, `re`, `raddr`;
/// output `rdata_o` (0 until two cycles after the first read).
pub fn mem_latency2_design() -> TestDesign {
    let mut m = ModuleBuilder::new("dsl_mem_l2");
    let we = m.input("we", Ty::bit());
    let wa = m.input("waddr", Ty::u(10));
    let wd = m.input("wdata", Ty::u(32));
    let re = m.input("re", Ty::bit());
    let ra = m.input("raddr", Ty::u(10));
    let mem = m.memory("ram", Ty::u(32), 1024);
    let w = m.mem_port(&mem, "w", PortKind::Write, DomainId(0), 1, ReadMode::ReadFirst);
    let r = m.mem_port(&mem, "r", PortKind::Read, DomainId(0), 2, ReadMode::ReadFirst);
    m.port_write(&w, &wa, WriteAccess { enable: &we, data: &wd, strobe: None });
    let q = m.port_read(&r, "rdata", &re, &ra);
    let ok = read_seen(&mut m, "rseen", &re, 2);
    m.output_val("rdata_o", &masked(&ok, &q));
    TestDesign::new(m)
}

/// 512 x 64 with byte-write enables (UG901's byte-write template): inputs
/// `we`, `wstrb` (8 bits), `waddr`, `wdata`, `re`, `raddr`; output
/// `rdata_o` (latency 1, 0 until the first read).
pub fn mem_bytes_design() -> TestDesign {
    let mut m = ModuleBuilder::new("dsl_mem_bytes");
    let we = m.input("we", Ty::bit());
    let st = m.input("wstrb", Ty::u(8));
    let wa = m.input("waddr", Ty::u(9));
    let wd = m.input("wdata", Ty::u(64));
    let re = m.input("re", Ty::bit());
    let ra = m.input("raddr", Ty::u(9));
    let mem = m.memory("ram", Ty::u(64), 512);
    let w = m.mem_port(&mem, "w", PortKind::Write, DomainId(0), 1, ReadMode::ReadFirst);
    let r = m.mem_port(&mem, "r", PortKind::Read, DomainId(0), 1, ReadMode::ReadFirst);
    m.port_write(&w, &wa, WriteAccess { enable: &we, data: &wd, strobe: Some(&st) });
    let q = m.port_read(&r, "rdata", &re, &ra);
    let ok = read_seen(&mut m, "rseen", &re, 1);
    m.output_val("rdata_o", &masked(&ok, &q));
    TestDesign::new(m)
}

/// 1K x 32 true dual port on one clock: port `a` read-first with byte-write
/// enables, latency 1; port `b` write-first, whole words, latency 2. Inputs
/// `<p>_en`, `<p>_we`, `<p>_addr`, `<p>_wdata` and `a_wstrb`; outputs
/// `a_rdata_o`, `b_rdata_o` (0 until the port's first read).
pub fn mem_tdp_design() -> TestDesign {
    let mut m = ModuleBuilder::new("dsl_mem_tdp");
    let mut ins = vec![];
    for p in ["a", "b"] {
        let en = m.input(&format!("{p}_en"), Ty::bit());
        let we = m.input(&format!("{p}_we"), Ty::bit());
        let addr = m.input(&format!("{p}_addr"), Ty::u(10));
        let wd = m.input(&format!("{p}_wdata"), Ty::u(32));
        ins.push((en, we, addr, wd));
    }
    let st = m.input("a_wstrb", Ty::u(4));
    let mem = m.memory("ram", Ty::u(32), 1024);
    let pa = m.mem_port(&mem, "a", PortKind::ReadWrite, DomainId(0), 1, ReadMode::ReadFirst);
    let pb = m.mem_port(&mem, "b", PortKind::ReadWrite, DomainId(0), 2, ReadMode::WriteFirst);
    let (en, we, addr, wd) = &ins[0];
    let qa = m.port_read_write(&pa, "a_rdata", en, addr, WriteAccess { enable: we, data: wd, strobe: Some(&st) });
    let oka = read_seen(&mut m, "a_seen", en, 1);
    m.output_val("a_rdata_o", &masked(&oka, &qa));
    let (en, we, addr, wd) = &ins[1];
    let qb = m.port_read_write(&pb, "b_rdata", en, addr, WriteAccess { enable: we, data: wd, strobe: None });
    let okb = read_seen(&mut m, "b_seen", en, 2);
    m.output_val("b_rdata_o", &masked(&okb, &qb));
    TestDesign::new(m)
}

/// The memory test designs.
pub fn mem_designs() -> Vec<TestDesign> {
    vec![mem_latency2_design(), mem_bytes_design(), mem_tdp_design()]
}

/// Every test design of this module.
pub fn all_designs() -> Vec<TestDesign> {
    let mut v = vec![shift_design(), count_design(), when_design(), fsm_design(), counter_design()];
    v.extend(mem_designs());
    v
}

/// Writes the design's Verilog into `dir`; returns the file names, in
/// design order (submodules first).
pub fn write_rtl(design: &Design, dir: &Path) -> Vec<String> {
    let opts = EmitOptions { generator: "slamhdl test".into(), config_name: "dsl".into(), config_hash: "0".into() };
    emit_design(design, &opts)
        .into_iter()
        .map(|f| {
            std::fs::write(dir.join(&f.name), &f.text).unwrap();
            f.name
        })
        .collect()
}

/// Runs `rows` (input values by port name, one map per cycle after reset)
/// through the DSL simulator, comparing every output in every cycle with
/// `reference` (called once per cycle, in order, before the clock edge: it
/// returns every output by name, and keeps its own state), then runs the
/// simulator's outputs as expected vectors on Verilator and on Icarus. Reset
/// is two cycles with every input 0, as both benches do. Returns the number
/// of output values compared with the reference.
pub fn three_engines(
    td: &TestDesign,
    rows: &[BTreeMap<String, u128>],
    mut reference: impl FnMut(&BTreeMap<String, u128>) -> BTreeMap<String, u128>,
) -> u64 {
    let wide_rows: Vec<BTreeMap<String, Bits>> = rows
        .iter()
        .map(|r| r.iter().map(|(n, v)| (n.clone(), Bits::from_u128(128, *v))).collect())
        .collect();
    let mut k = 0usize;
    three_engines_bits(td, &wide_rows, |_| {
        let want = reference(&rows[k]);
        k += 1;
        want.into_iter().map(|(n, v)| (n, Bits::from_u128(128, v))).collect()
    })
}

/// [`three_engines`] with values of any width: rows and the reference's
/// outputs as [`Bits`] (compared by value: the width of a `Bits` given here
/// need not be the port's, its bits above the port's width must be zero).
pub fn three_engines_bits(
    td: &TestDesign,
    rows: &[BTreeMap<String, Bits>],
    mut reference: impl FnMut(&BTreeMap<String, Bits>) -> BTreeMap<String, Bits>,
) -> u64 {
    let top = td.top();
    let mut sim = Sim::new(&td.design).unwrap_or_else(|e| panic!("{e}"));
    let ins: Vec<_> = td.inputs.iter().map(|(n, _)| sim.port(n).unwrap()).collect();
    let outs: Vec<_> = td.outputs.iter().map(|(n, _)| sim.port(n).unwrap()).collect();
    let reset = sim.port("aresetn").unwrap();
    for p in &ins {
        sim.set_bits(*p, &Bits::zero(1));
    }
    sim.set(reset, 0);
    sim.step();
    sim.step();
    sim.set(reset, 1);
    let (mut vin, mut vexp) = (vec![], vec![]);
    let mut compared = 0u64;
    for (c, row) in rows.iter().enumerate() {
        let vals: Vec<Word> = td.inputs.iter().map(|(n, _)| Word::from_bits(&row[n])).collect();
        for ((p, v), (n, w)) in ins.iter().zip(&vals).zip(&td.inputs) {
            assert!(v.fits(*w), "{top}: cycle {c}: input `{n}` = {v} does not fit {w} bits");
            sim.set_bits(*p, &v.to_bits(*w));
        }
        let got: Vec<Word> = outs.iter().map(|p| Word::from_bits(&sim.get_bits(*p))).collect();
        let want = reference(row);
        assert_eq!(want.len(), td.outputs.len(), "{top}: the reference gives {:?}", want.keys());
        for ((n, _), g) in td.outputs.iter().zip(&got) {
            let w = Word::from_bits(want.get(n).unwrap_or_else(|| panic!("{top}: the reference has no `{n}`")));
            assert_eq!(*g, w, "{top}: cycle {c}, output `{n}` (DSL simulator {g:#x}, reference {w:#x}), inputs {row:?}");
            compared += 1;
        }
        vin.push(vals);
        vexp.push(got);
        sim.step();
    }
    let dir = scratch(&format!("dsl_{top}"));
    let files = write_rtl(&td.design, &dir);
    let paths: Vec<PathBuf> = files.iter().map(|f| dir.join(f)).collect();
    let mut spec = CycleSpec::new(top.clone());
    spec.inputs = td.inputs.iter().map(|(n, w)| ScalarPort::new(n, *w)).collect();
    spec.outputs = td.outputs.iter().map(|(n, w)| ScalarPort::new(n, *w)).collect();
    let vectors = CycleVectors { inputs: vin, expected: vexp };
    // Verilator
    let exe = build(&Harness::Cycle(spec.clone()), &paths, &test_cache_root()).unwrap_or_else(|e| panic!("{e}"));
    let vdir = dir.join("vectors");
    vectors.write_dir(&spec, &vdir).unwrap();
    let out = run_cycle(&exe, &vdir, Some(&dir.join("fail.fst"))).unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(out, CycleOutcome::Pass { cycles } if cycles == rows.len() as u64), "{top}: Verilator: {out}");
    // Icarus
    let r = icarus_cycle::run_cycle(&paths, &spec, &vectors, &dir.join("icarus")).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        matches!(r.outcome, CycleOutcome::Pass { cycles } if cycles == rows.len() as u64) && !r.unknown,
        "{top}: Icarus: {}",
        r.line
    );
    compared
}

/// Which engine runs a per-cycle bench ([`run_cycles`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    /// The DSL's cycle simulator, compared in the loop.
    Dsl,
    /// Verilator (the cycle harness, built under `test_cache_root()`).
    Verilator,
    /// Icarus (the four-state per-cycle testbench: an X is a mismatch).
    Icarus,
}

/// Runs `inputs` on `engine` and checks every output of every cycle against
/// `expected` (rows in port order, computed by the caller from a golden
/// model). Reset is two cycles with every input 0. `tag` names the scratch
/// directory of the Verilator and Icarus runs (one per caller, so that tests
/// running at once do not share one). Returns the number of output values
/// compared.
pub fn run_cycles(td: &TestDesign, engine: Engine, tag: &str, inputs: &[Vec<u128>], expected: &[Vec<u128>]) -> u64 {
    assert_eq!(inputs.len(), expected.len());
    let top = td.top();
    let compared = (inputs.len() * td.outputs.len()) as u64;
    let n = inputs.len() as u64;
    if engine == Engine::Dsl {
        let mut sim = Sim::new(&td.design).unwrap_or_else(|e| panic!("{e}"));
        let ins: Vec<_> = td.inputs.iter().map(|(n, _)| sim.port(n).unwrap()).collect();
        let outs: Vec<_> = td.outputs.iter().map(|(n, _)| sim.port(n).unwrap()).collect();
        let reset = sim.port("aresetn").unwrap();
        for p in &ins {
            sim.set(*p, 0);
        }
        sim.set(reset, 0);
        sim.step();
        sim.step();
        sim.set(reset, 1);
        for (c, (row, want)) in inputs.iter().zip(expected).enumerate() {
            for (p, v) in ins.iter().zip(row) {
                sim.set(*p, *v);
            }
            for ((p, (name, _)), w) in outs.iter().zip(&td.outputs).zip(want) {
                let g = sim.get(*p);
                assert_eq!(g, *w, "{top}: cycle {c}, output `{name}` (DSL simulator {g:#x}, golden {w:#x}), inputs {row:?}");
            }
            sim.step();
        }
        return compared;
    }
    let dir = scratch(&format!("cycles_{tag}_{engine:?}"));
    let files = write_rtl(&td.design, &dir);
    let paths: Vec<PathBuf> = files.iter().map(|f| dir.join(f)).collect();
    let mut spec = CycleSpec::new(top.clone());
    spec.inputs = td.inputs.iter().map(|(n, w)| ScalarPort::new(n, *w)).collect();
    spec.outputs = td.outputs.iter().map(|(n, w)| ScalarPort::new(n, *w)).collect();
    let vectors = CycleVectors::from_u128(inputs.to_vec(), expected.to_vec());
    if engine == Engine::Verilator {
        let exe = build(&Harness::Cycle(spec.clone()), &paths, &test_cache_root()).unwrap_or_else(|e| panic!("{e}"));
        let vdir = dir.join("vectors");
        vectors.write_dir(&spec, &vdir).unwrap();
        let out = run_cycle(&exe, &vdir, Some(&dir.join("fail.fst"))).unwrap_or_else(|e| panic!("{e}"));
        assert!(matches!(out, CycleOutcome::Pass { cycles } if cycles == n), "{top}: Verilator: {out}");
    } else {
        let r = icarus_cycle::run_cycle(&paths, &spec, &vectors, &dir.join("icarus")).unwrap_or_else(|e| panic!("{e}"));
        assert!(matches!(r.outcome, CycleOutcome::Pass { cycles } if cycles == n) && !r.unknown, "{top}: Icarus: {}", r.line);
    }
    compared
}

/// Yosys `synth_xilinx` cell counts of a test design (flattened; the clock
/// only matters to the Vivado scripts, not to Yosys).
pub fn yosys(td: &TestDesign) -> slamhdl_flow::Resources {
    let top = td.top();
    let dir = scratch(&format!("yosys_{top}"));
    let files = write_rtl(&td.design, &dir);
    let set = slamhdl_flow::RtlSet {
        top: top.clone(),
        files,
        clock_port: "aclk".into(),
        clock_mhz: 100.0,
        part: "xc7z020clg484-1".into(),
        generator: "slamhdl test".into(),
        config_name: top.clone(),
        config_hash: "0".into(),
    };
    slamhdl_flow::run_yosys(&dir, &set).unwrap_or_else(|e| panic!("{top}: {e}"))
}

/// A random `w`-bit value, often an edge case (0, all ones, one bit set,
/// the sign bit, small, nearly all ones).
pub fn random_value(rng: &mut impl rand::Rng, w: u32) -> u128 {
    let mask = if w == 128 { u128::MAX } else { (1u128 << w) - 1 };
    mask & match rng.gen_range(0..10) {
        0 => 0,
        1 => mask,
        2 => 1u128 << (w - 1),
        3 => 1u128 << rng.gen_range(0..w),
        4 => rng.gen_range(0..4),
        5 => mask.wrapping_sub(rng.gen_range(0..4)),
        6 => rng.gen::<u128>() >> rng.gen_range(0..128),
        _ => rng.gen::<u128>(),
    }
}
