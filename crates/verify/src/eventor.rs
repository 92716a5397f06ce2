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

use crate::dsl::TestDesign;
use std::collections::VecDeque;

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


