//! Test designs of the stream blocks (`slamhdl_hdl::blocks::{skid, fifo,
//! arbiter, fork, join, stage}`), each a top with AXI4-Stream ports around
//! one block, and what runs them on the stream bench of all three engines
//! (the DSL simulator, Verilator, Icarus) with random idle cycles on the
//! inputs and random back-pressure on the outputs.
//!
//! The output ports show a beat's fields and flags only while `tvalid` is 1
//! (0 otherwise), so that the per-cycle bench can compare them in every
//! cycle on Icarus too, where a buffer's datapath registers start as X.

use crate::dsl::{write_rtl, TestDesign};
use crate::scratch;
use slamhdl_cosim::dslsim::{self, RunOptions};
use slamhdl_cosim::{build, icarus, test_cache_root, run_stream, Harness, StreamOutcome, StreamVectors, TbSpec};
use slamhdl_hdl::blocks::arbiter::arbiter;
use slamhdl_hdl::blocks::fifo::fifo;
use slamhdl_hdl::blocks::fork::fork;
use slamhdl_hdl::blocks::join::join;
use slamhdl_hdl::blocks::skid::skid;
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field, Stream};
use slamhdl_hdl::ir::MemStyle;
use slamhdl_hdl::{mux, ModuleBuilder, Ty, Val};
use std::path::PathBuf;

/// Send `s` out of the master port `m_axis_<name>`, its fields and flags
/// forced to 0 while it is not valid.
pub fn out_port(m: &mut ModuleBuilder, name: &str, s: Stream) {
    let valid = s.valid.clone();
    let zero = |v: &Val| mux(&valid, v, &Val::constant(v.ty(), 0));
    let fields: Vec<Field> = s.fields.iter().map(|(n, v)| Field::new(n, v.ty())).collect();
    let (user, last) = (s.user.as_ref().map(zero), s.last.as_ref().map(zero));
    let port = stream_out(m, name, &fields, user.is_some(), last.is_some());
    let values: Vec<Val> = s.fields.iter().map(|(_, v)| zero(v)).collect();
    port.drive(m, &valid, &values, user.as_ref(), last.as_ref());
    let ready = port.ready.clone();
    s.set_ready(m, &ready);
}

/// Fields of the skid buffer's test: 128 bits of `tdata`, plus both flags.
pub const SKID_FIELDS: [(&str, u32); 2] = [("a", 64), ("b", 64)];

/// A skid buffer between `s_axis_in` and `m_axis_out`: two 64-bit fields
/// (the whole 128-bit `tdata`), `tuser` and `tlast`.
pub fn skid_design() -> TestDesign {
    let mut m = ModuleBuilder::new("stream_skid");
    let fields: Vec<Field> = SKID_FIELDS.iter().map(|(n, w)| Field::new(n, Ty::u(*w))).collect();
    let s = stream_in(&mut m, "in", &fields, true, true).into_stream();
    let out = skid(&mut m, "buf", s);
    out_port(&mut m, "out", out);
    TestDesign::new(m)
}

/// A FIFO of `depth` beats between `s_axis_in` and `m_axis_out` (fields
/// `x`: u12 and `q`: sQ3.5, `tuser`, `tlast`), its occupancy on the output
/// `occupancy`.
pub fn fifo_design(depth: u32, style: MemStyle) -> TestDesign {
    let tag = match style {
        MemStyle::Block => "bram",
        MemStyle::Distributed => "lutram",
        MemStyle::Auto => "auto",
    };
    let mut m = ModuleBuilder::new(&format!("stream_fifo{depth}_{tag}"));
    let fields = [Field::new("x", Ty::u(12)), Field::new("q", Ty::sq(3, 5))];
    let s = stream_in(&mut m, "in", &fields, true, true).into_stream();
    let f = fifo(&mut m, "q", depth, style, s);
    m.output_val("occupancy", &f.occupancy);
    out_port(&mut m, "out", f.out);
    TestDesign::new(m)
}

/// Inputs of the arbiter's test.
pub const ARB_INPUTS: [&str; 3] = ["a", "b", "c"];

/// A round-robin arbiter of `s_axis_a`, `_b`, `_c` (field `x`: u8, `tlast`)
/// into `m_axis_out` (fields `x` and `source`: u2).
pub fn arbiter_design() -> TestDesign {
    let mut m = ModuleBuilder::new("stream_arbiter");
    let ins: Vec<Stream> =
        ARB_INPUTS.iter().map(|n| stream_in(&mut m, n, &[Field::new("x", Ty::u(8))], false, true).into_stream()).collect();
    let out = arbiter(&mut m, "arb", ins);
    out_port(&mut m, "out", out);
    TestDesign::new(m)
}

/// Outputs of the fork's test.
pub const FORK_OUTPUTS: [&str; 3] = ["a", "b", "c"];

/// A fork of `s_axis_in` (fields `x`: u10 and `f`: sQ2.3, `tuser`) to
/// `m_axis_a`, `_b`, `_c`.
pub fn fork_design() -> TestDesign {
    let mut m = ModuleBuilder::new("stream_fork");
    let s = stream_in(&mut m, "in", &[Field::new("x", Ty::u(10)), Field::new("f", Ty::sq(2, 3))], true, false).into_stream();
    let outs = fork(&mut m, "fk", s, FORK_OUTPUTS.len());
    for (n, o) in FORK_OUTPUTS.iter().zip(outs) {
        out_port(&mut m, n, o);
    }
    TestDesign::new(m)
}

/// A join of `s_axis_a` (field `x`: u8, `tuser`, `tlast`), `s_axis_b` (`y`:
/// sQ2.6) and `s_axis_c` (`z`: u5) into `m_axis_out` (`x`, `y`, `z`, the
/// flags of `a`).
pub fn join_design() -> TestDesign {
    let mut m = ModuleBuilder::new("stream_join");
    let a = stream_in(&mut m, "a", &[Field::new("x", Ty::u(8))], true, true).into_stream();
    let b = stream_in(&mut m, "b", &[Field::new("y", Ty::sq(2, 6))], false, false).into_stream();
    let c = stream_in(&mut m, "c", &[Field::new("z", Ty::u(5))], false, false).into_stream();
    let out = join(&mut m, "jn", vec![a, b, c]);
    out_port(&mut m, "out", out);
    TestDesign::new(m)
}

/// The example of a pipeline that stalls stage by stage: `y = a * b + c`
/// with `a`: sQ4.4, `b`: u8, `c`: s8 (8 bits each in `tdata`), the product
/// in the first valid/ready stage and the sum in the second; `y` is sQ14.4
/// (18 bits) and `tlast` travels with the beat.
pub fn mac_design() -> TestDesign {
    let mut m = ModuleBuilder::new("stream_mac");
    let fields = [Field::new("a", Ty::sq(4, 4)), Field::new("b", Ty::u(8)), Field::new("c", Ty::s(8))];
    let s = stream_in(&mut m, "in", &fields, false, true).into_stream();
    let y = s
        .map(&mut m, "mul", |f| vec![("p".into(), &f[0].1 * &f[1].1), ("c".into(), f[2].1.clone())])
        .stage(&mut m, "s1")
        .map(&mut m, "add", |f| vec![("y".into(), &f[0].1 + &f[1].1)])
        .stage(&mut m, "s2");
    assert_eq!(y.fields[0].1.ty(), Ty::sq(14, 4));
    out_port(&mut m, "out", y);
    TestDesign::new(m)
}

/// Every stream test design.
pub fn all_designs() -> Vec<TestDesign> {
    vec![
        skid_design(),
        fifo_design(5, MemStyle::Distributed),
        fifo_design(16, MemStyle::Block),
        arbiter_design(),
        fork_design(),
        join_design(),
        mac_design(),
    ]
}

/// The stream bench description of a test design.
pub fn tb(td: &TestDesign) -> TbSpec {
    slamhdl_gen::tb_spec(td.design.top())
}

/// Runs the stream bench of `td` with the vectors `v` (expected beats and
/// final status) on the DSL simulator, Verilator and Icarus, for every
/// `(seed, idle, stall)` of `runs`; each must pass. The three engines run
/// the one schedule of `slamhdl_cosim::bench` for the same seed, so their
/// outcomes (cycle counts and handshake cycles included) must be equal.
/// Returns the Verilator outcomes.
pub fn stream_three_engines(td: &TestDesign, v: &StreamVectors, runs: &[(u64, f64, f64)]) -> Vec<StreamOutcome> {
    let top = td.top();
    let spec = tb(td);
    let dir = scratch(&format!("streams_{top}"));
    let files = write_rtl(&td.design, &dir);
    let paths: Vec<PathBuf> = files.iter().map(|f| dir.join(f)).collect();
    let exe = build(&Harness::Stream(spec.clone()), &paths, &test_cache_root()).unwrap_or_else(|e| panic!("{top}: {e}"));
    let vdir = dir.join("vectors");
    v.write_dir(&spec, &vdir).unwrap();
    let max_cycles = 1_000_000;
    let mut outcomes = vec![];
    for &(seed, idle, stall) in runs {
        let what = format!("{top} seed {seed} idle {idle} stall {stall}");
        let o = RunOptions { seed, idle, stall, max_cycles, ..RunOptions::default() };
        let sim = dslsim::run_stream(&td.design, &spec, v, &o).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(sim.is_pass(), "{what}: DSL simulator: {sim}");
        let fst = dir.join(format!("fail_{seed}.fst"));
        let ver = run_stream(&exe, &vdir, seed, idle, stall, Some(&fst), max_cycles).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(ver.is_pass(), "{what}: Verilator: {ver}");
        let ica = icarus::run_stream(&paths, &spec, v, &dir.join("icarus"), seed, idle, stall, max_cycles)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(ica.is_pass(), "{what}: Icarus: {ica}");
        assert_eq!(sim, ver, "{what}: the DSL simulator and Verilator disagree on the cycle figures");
        assert_eq!(ica, ver, "{what}: Icarus and Verilator disagree on the cycle figures");
        outcomes.push(ver);
    }
    outcomes
}
