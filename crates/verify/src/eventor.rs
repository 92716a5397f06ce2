//! Eventor's PE_Z0 and its divider (`slamhdl_cores::eventor`) as test
//! designs, and what runs them: the per-cycle bench on the DSL simulator,
//! Verilator and Icarus, every output in every cycle against expected
//! values computed by the test from the golden model
//! (`slamhdl_emvs::quantized`), never from one engine's outputs.
//!
//! The blocks advance on `ce` and carry a valid bit; [`expected_rows`] turns
//! the golden's result per accepted input into the outputs of every cycle:
//! the result of the input accepted `latency` enabled clocks earlier, or
//! all zeros for a bubble (the blocks' outputs are 0 while `valid_out` is 0).

use crate::dsl::{write_rtl, TestDesign};
use crate::scratch;
use slamhdl_cosim::icarus::cycle as icarus_cycle;
use slamhdl_cosim::{build, run_cycle, test_cache_root, CycleOutcome, CycleSpec, CycleVectors, Harness, ScalarPort};
use slamhdl_hdl::sim::Sim;
use std::collections::VecDeque;
use std::path::PathBuf;

/// The prefix of the test designs' module names.
pub const PREFIX: &str = "t";

/// The divider (`t_eventor_divider`): inputs `ce`, `valid`, `num`, `den`,
/// `neg`; outputs `valid_out`, `q`.
pub fn divider_design() -> TestDesign {
    TestDesign::from_design(slamhdl_cores::eventor::divider::build(PREFIX).unwrap_or_else(|e| panic!("{e}")))
}

/// PE_Z0 (`t_eventor_pe_z0`, with its divider): inputs `ce`, `valid`, `x`,
/// `y`, `h00` .. `h22`; outputs `valid_out`, `keep`, `nonpositive_w`,
/// `out_of_range`, `x0`, `y0`.
pub fn pe_z0_design() -> TestDesign {
    TestDesign::from_design(slamhdl_cores::eventor::pe_z0::build(PREFIX).unwrap_or_else(|e| panic!("{e}")))
}

/// PE_Z0 on streams (`t_eventor_pe_z0_stream`): `s_axis_events`, side
/// inputs `h00` .. `h22`, `m_axis_canonical`.
pub fn pe_z0_stream_design() -> TestDesign {
    TestDesign::from_design(slamhdl_cores::eventor::pe_z0_stream::build(PREFIX).unwrap_or_else(|e| panic!("{e}")))
}

/// Every test design of this module.
pub fn all_designs() -> Vec<TestDesign> {
    vec![divider_design(), pe_z0_design(), pe_z0_stream_design()]
}

/// One cycle of stimulus: `ce`, whether an input is offered (`valid`), the
/// other inputs in port order after `ce` and `valid`, and the outputs that
/// the golden model gives for them (in port order after `valid_out`;
/// used only when `valid` is 1).
pub struct Cycle {
    /// The pipeline enable.
    pub ce: bool,
    /// Whether the input is valid.
    pub valid: bool,
    /// The data inputs (port order, after `ce` and `valid`).
    pub data: Vec<u128>,
    /// The golden outputs (port order, after `valid_out`).
    pub result: Vec<u128>,
}

/// Input rows and expected output rows of `cycles` through a pipeline of
/// `latency` enabled clocks whose first output is `valid_out` and whose
/// outputs are 0 when it is 0 (see the [module doc](self)).
pub fn expected_rows(cycles: &[Cycle], latency: u32, n_outputs: usize) -> (Vec<Vec<u128>>, Vec<Vec<u128>>) {
    let mut slots: VecDeque<Option<&Vec<u128>>> = (0..latency).map(|_| None).collect();
    let (mut ins, mut exp) = (Vec::with_capacity(cycles.len()), Vec::with_capacity(cycles.len()));
    for c in cycles {
        let mut row = vec![u128::from(c.ce), u128::from(c.valid)];
        row.extend(&c.data);
        ins.push(row);
        let out = match slots.front().copied().flatten() {
            Some(r) => {
                assert_eq!(r.len() + 1, n_outputs, "a result has {} outputs", r.len());
                let mut o = vec![1];
                o.extend(r);
                o
            }
            None => vec![0; n_outputs],
        };
        exp.push(out);
        if c.ce {
            slots.pop_front();
            slots.push_back(c.valid.then_some(&c.result));
        }
    }
    (ins, exp)
}

/// Which engine runs the bench.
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
/// `expected` (rows in port order). Reset is two cycles with every input 0.
/// Returns the number of output values compared.
pub fn run(td: &TestDesign, engine: Engine, inputs: &[Vec<u128>], expected: &[Vec<u128>]) -> u64 {
    assert_eq!(inputs.len(), expected.len());
    let top = td.top();
    let compared = (inputs.len() * td.outputs.len()) as u64;
    match engine {
        Engine::Dsl => {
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
                for ((p, (n, _)), w) in outs.iter().zip(&td.outputs).zip(want) {
                    let g = sim.get(*p);
                    assert_eq!(g, *w, "{top}: cycle {c}, output `{n}`: DSL simulator {g:#x}, golden {w:#x}");
                }
                sim.step();
            }
        }
        Engine::Verilator | Engine::Icarus => {
            let dir = scratch(&format!("eventor_{top}_{engine:?}_{}", inputs.len()));
            let files = write_rtl(&td.design, &dir);
            let paths: Vec<PathBuf> = files.iter().map(|f| dir.join(f)).collect();
            let mut spec = CycleSpec::new(top.clone());
            spec.inputs = td.inputs.iter().map(|(n, w)| ScalarPort::new(n, *w)).collect();
            spec.outputs = td.outputs.iter().map(|(n, w)| ScalarPort::new(n, *w)).collect();
            let vectors = CycleVectors::from_u128(inputs.to_vec(), expected.to_vec());
            let n = inputs.len() as u64;
            if engine == Engine::Verilator {
                let exe = build(&Harness::Cycle(spec.clone()), &paths, &test_cache_root()).unwrap_or_else(|e| panic!("{e}"));
                let vdir = dir.join("vectors");
                vectors.write_dir(&spec, &vdir).unwrap();
                let out = run_cycle(&exe, &vdir, None).unwrap_or_else(|e| panic!("{e}"));
                assert!(matches!(out, CycleOutcome::Pass { cycles } if cycles == n), "{top}: Verilator: {out}");
            } else {
                let r = icarus_cycle::run_cycle(&paths, &spec, &vectors, &dir.join("icarus")).unwrap_or_else(|e| panic!("{e}"));
                assert!(matches!(r.outcome, CycleOutcome::Pass { cycles } if cycles == n) && !r.unknown, "{top}: Icarus: {}", r.line);
            }
        }
    }
    compared
}

/// Yosys `synth_xilinx` cell counts of a test design (flattened).
pub fn yosys(td: &TestDesign) -> slamhdl_flow::Resources {
    let top = td.top();
    let dir = scratch(&format!("yosys_{top}"));
    let files = write_rtl(&td.design, &dir);
    let set = slamhdl_flow::RtlSet {
        top: top.clone(),
        files,
        clock_port: "aclk".into(),
        clock_mhz: 130.0,
        part: "xc7z020clg484-1".into(),
        generator: "slamhdl test".into(),
        config_name: top.clone(),
        config_hash: "0".into(),
    };
    slamhdl_flow::run_yosys(&dir, &set).unwrap_or_else(|e| panic!("{top}: {e}"))
}
