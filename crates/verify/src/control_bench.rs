//! A test design with both streams and a control interface, and what runs
//! its control script ([`slamhdl_cosim::control`]) on the stream bench of
//! the three engines.
//!
//! `ctl_scale` multiplies the beats of `s_axis_x` (`x`: u8, `tlast` ends a
//! packet) by a factor written through the control interface, one packet
//! per `start`:
//! * while idle it takes no beat (`tready` 0); a cycle with `start` = 1
//!   latches `scale` (u8), clears `count` and `done` and makes it active;
//! * while active it passes each beat out of `m_axis_y` as `y = x * scale`
//!   (u16, exact) through a valid/ready stage, and counts the beats it took
//!   in `count` (u16);
//! * the beat with `tlast` ends the packet: `done` = 1 (held until the next
//!   `start`) and it is idle again; `busy` is 1 while active.

use crate::dsl::{write_rtl, TestDesign};
use crate::scratch;
use slamhdl_cosim::control::ControlScript;
use slamhdl_cosim::dslsim::{self, RunOptions};
use slamhdl_cosim::{
    build, icarus, test_cache_root, BenchOptions, CaptureVectors, Captured, CosimError, Harness, StreamOutcome, StreamRun,
    StreamVectors, TbSpec,
};
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field, Stream};
use slamhdl_hdl::{ModuleBuilder, Ty, Val};
use std::path::PathBuf;

/// The control inputs and outputs of `ctl_scale`.
pub const CONTROL_PORTS: [&str; 5] = ["start", "scale", "busy", "done", "count"];

/// The design (module doc).
pub fn scale_design() -> TestDesign {
    let mut m = ModuleBuilder::new("ctl_scale");
    let start = m.input("start", Ty::bit());
    let scale = m.input("scale", Ty::u(8));
    let s = stream_in(&mut m, "x", &[Field::new("x", Ty::u(8))], false, true).into_stream();
    let active = m.reg("active", Ty::bit(), Some(0));
    let k = m.reg("k", Ty::u(8), Some(0));
    let count = m.reg("count_q", Ty::u(16), Some(0));
    let done = m.reg("done_q", Ty::bit(), Some(0));
    let a = active.q();
    let valid = &s.valid & &a;
    let x = s.field("x").expect("x").clone();
    let last = s.last.clone().expect("tlast");
    let y = &x * &k.q();
    let (gated, ready) = Stream::new(&mut m, "gated", &valid, &[("y", y)], None, Some(&last));
    let fire = &valid & &ready;
    s.set_ready(&mut m, &(&ready & &a));
    let one = Val::constant(Ty::u(16), 1);
    let next_count = (&count.q() + &one).bits(0, 16);
    let idle = !&a;
    m.when(&(&start & &idle), |m| {
        m.set(&active, &Val::constant(Ty::bit(), 1));
        m.set(&k, &scale);
        m.set(&count, &Val::constant(Ty::u(16), 0));
        m.set(&done, &Val::constant(Ty::bit(), 0));
    })
    .elsewhen(&fire, |m| {
        m.set(&count, &next_count);
        m.when(&last, |m| {
            m.set(&active, &Val::constant(Ty::bit(), 0));
            m.set(&done, &Val::constant(Ty::bit(), 1));
        });
    });
    let staged = gated.stage(&mut m, "st");
    stream_out(&mut m, "y", &[Field::new("y", Ty::u(16))], false, true).connect(&mut m, staged);
    m.output_val("busy", &a);
    m.output_val("done", &done.q());
    m.output_val("count", &count.q());
    TestDesign::new(m)
}

/// The stream bench of `ctl_scale`, its control ports moved from the
/// sideband/status lists to the control lists.
pub fn scale_tb(td: &TestDesign) -> TbSpec {
    slamhdl_gen::tb_spec(td.design.top()).with_control(&CONTROL_PORTS).expect("the control ports exist")
}

/// Runs the bench of `td` with `v` (its control script and memory
/// included) on the DSL simulator, Verilator and Icarus with the options
/// `o`, and returns the three outcomes and what each captured (the
/// caller compares them).
pub fn bench_three_engines(td: &TestDesign, spec: &TbSpec, v: &StreamVectors, o: &BenchOptions) -> [(StreamOutcome, Captured); 3] {
    let top = td.top();
    let dir = scratch(&format!("bench3_{top}_{}", o.seed));
    let files = write_rtl(&td.design, &dir);
    let paths: Vec<PathBuf> = files.iter().map(|f| dir.join(f)).collect();
    let exe = build(&Harness::Stream(spec.clone()), &paths, &test_cache_root()).unwrap_or_else(|e| panic!("{top}: {e}"));
    let vdir = dir.join("vectors");
    v.write_dir(spec, &vdir).unwrap();
    let modes: Vec<dslsim::OutMode> = v.expected.iter().map(|e| dslsim::OutMode::Compare(e)).collect();
    let sim = dslsim::run_stream_with(&td.design, spec, &v.inputs, &modes, Some(&v.status), dslsim::Extras::of(v), o)
        .unwrap_or_else(|e| panic!("{top}: {e}"));
    let ver = StreamRun { vectors: vdir.clone(), bench: o.clone() }
        .run_capture(&exe, spec)
        .unwrap_or_else(|e| panic!("{top}: {e}"));
    let ica = icarus::run_stream_with(&paths, spec, v, &dir.join("icarus"), o).unwrap_or_else(|e| panic!("{top}: {e}"));
    [sim, ver, (ica.outcome, ica.captured)]
}

/// [`bench_three_engines`] without Icarus: the DSL simulator and Verilator
/// only (for full-size designs, on which Icarus takes minutes).
pub fn bench_two_engines(td: &TestDesign, spec: &TbSpec, v: &StreamVectors, o: &BenchOptions) -> [(StreamOutcome, Captured); 2] {
    let top = td.top();
    let dir = scratch(&format!("bench2_{top}_{}", o.seed));
    let files = write_rtl(&td.design, &dir);
    let paths: Vec<PathBuf> = files.iter().map(|f| dir.join(f)).collect();
    let exe = build(&Harness::Stream(spec.clone()), &paths, &test_cache_root()).unwrap_or_else(|e| panic!("{top}: {e}"));
    let vdir = dir.join("vectors");
    v.write_dir(spec, &vdir).unwrap();
    let modes: Vec<dslsim::OutMode> = v.expected.iter().map(|e| dslsim::OutMode::Compare(e)).collect();
    let sim = dslsim::run_stream_with(&td.design, spec, &v.inputs, &modes, Some(&v.status), dslsim::Extras::of(v), o)
        .unwrap_or_else(|e| panic!("{top}: {e}"));
    let ver = StreamRun { vectors: vdir.clone(), bench: o.clone() }
        .run_capture(&exe, spec)
        .unwrap_or_else(|e| panic!("{top}: {e}"));
    [sim, ver]
}

/// The capture run `v` (its counts and control script) of `td` on the DSL
/// simulator, Verilator and Icarus with the options `o`: each engine's
/// outcome and captures, or its error (a refused set of vectors).
pub fn capture_three_engines(
    td: &TestDesign,
    spec: &TbSpec,
    v: &CaptureVectors,
    o: &BenchOptions,
) -> [Result<(StreamOutcome, Captured), String>; 3] {
    let top = td.top();
    let dir = scratch(&format!("capture3_{top}_{}", o.seed));
    let files = write_rtl(&td.design, &dir);
    let paths: Vec<PathBuf> = files.iter().map(|f| dir.join(f)).collect();
    let exe = build(&Harness::Stream(spec.clone()), &paths, &test_cache_root()).unwrap_or_else(|e| panic!("{top}: {e}"));
    let sim = dslsim::run_capture_vectors(&td.design, spec, v, o).map_err(|e| e.to_string());
    let vdir = dir.join("vectors");
    let ver = v
        .write_dir(spec, &vdir)
        .and_then(|()| StreamRun { vectors: vdir.clone(), bench: o.clone() }.run_capture(&exe, spec))
        .map_err(|e: CosimError| e.to_string());
    let ica = icarus::run_stream_capture(&paths, spec, v, &dir.join("icarus"), o)
        .map(|r| (r.outcome, r.captured))
        .map_err(|e| e.to_string());
    [sim, ver, ica]
}

/// [`bench_three_engines`] with the schedule `(seed, idle, stall)`,
/// returning the outcomes and the control samples.
pub fn control_three_engines(
    td: &TestDesign,
    spec: &TbSpec,
    v: &StreamVectors,
    run: (u64, f64, f64),
) -> [(StreamOutcome, Vec<(usize, slamhdl_cosim::Word)>); 3] {
    let (seed, idle, stall) = run;
    let o = RunOptions { seed, idle, stall, max_cycles: 100_000, ..RunOptions::default() };
    bench_three_engines(td, spec, v, &o).map(|(outcome, c)| (outcome, c.control))
}

/// The control script of one packet: write `scale`, pulse `start`, wait
/// for `done`, check `count`, sample it.
pub fn packet_script(scale: u128, beats: u128) -> Vec<slamhdl_cosim::control::Step> {
    use slamhdl_cosim::control::Step;
    vec![
        Step::set("scale", scale),
        Step::set("start", 1),
        Step::wait(1),
        Step::set("start", 0),
        Step::expect("busy", 1),
        Step::until("done", 1, 10_000),
        Step::expect("count", beats),
        Step::expect("busy", 0),
        Step::sample("count"),
    ]
}

/// A script of several packets.
pub fn script(packets: &[(u128, u128)]) -> ControlScript {
    ControlScript::new(packets.iter().flat_map(|&(s, n)| packet_script(s, n)).collect())
}
