//! The AXI4-Lite wrappers of Eventor and the SLAM front end
//! (`slamhdl_cores::control_axi`, issue 14) on the DSL simulator,
//! Verilator and Icarus, through a control script acting as the host: the
//! identifier, read-write registers written and read back, counters and
//! status after reset, an unmapped address answered `SLVERR`; for the front
//! end, its host map through the window (its own identifier and core
//! count, a core's word written and read back, a partial-strobe write
//! refused). The wrappers of the shipped configs are linted in `rtl_lint`.

use slamhdl_cosim::bench::BenchOptions;
use slamhdl_cosim::control::lite::{read, write, write_strobed};
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::{StreamVectors, TbSpec};
use slamhdl_cores::control_axi::regmap;
use slamhdl_cores::frontend::regmap as rm;
use slamhdl_hdl::blocks::axi_lite::{OKAY, SLVERR};
use slamhdl_verify::control_bench::bench_three_engines;
use slamhdl_verify::dsl::TestDesign;

fn tb(td: &TestDesign) -> TbSpec {
    slamhdl_gen::axi_tb_spec(td.design.top()).expect("control ports")
}

fn run(td: &TestDesign, steps: Vec<Step>) {
    let spec = tb(td);
    let outs = spec.out_streams.len();
    // a memory behind AXI4 masters that the script never makes them use
    let memory = (!spec.axi.is_empty()).then(|| slamhdl_cosim::memory::MemoryVectors { initial: slamhdl_dram::MemImage::zeroed(0, 4096), expected: None });
    let status = vec![0u128.into(); spec.status.len()];
    let v = StreamVectors { inputs: vec![vec![]; spec.in_streams.len()], expected: vec![vec![]; outs], status, control: ControlScript { steps }, memory };
    let o = BenchOptions { max_cycles: 100_000, ..BenchOptions::schedule(1, 0.0, 0.0) };
    let [sim, ver, ica] = bench_three_engines(td, &spec, &v, &o);
    assert!(sim.0.is_pass(), "sim: {}", sim.0);
    assert!(ver.0.is_pass(), "verilator: {}", ver.0);
    assert!(ica.0.is_pass(), "icarus: {}", ica.0);
}

#[test]
fn eventor_registers() {
    use slamhdl_cores::eventor::axi::{build, spec, ID_VALUE};
    let p = slamhdl_verify::eventor_top::params(37, 5, 7, 16, 3);
    let td = TestDesign::from_design(build(&p).unwrap_or_else(|e| panic!("{e}")));
    let map = regmap(&spec(&p));
    let off = |n: &str| map.register(n).unwrap_or_else(|| panic!("{n}")).offset;
    let c = "s_axi_control";
    let mut s = vec![];
    s.extend(read(c, off("id"), Some(ID_VALUE), OKAY));
    for (r, v) in [("dsi_base", 0x1000_0020u32), ("map_base", 0x2000_0040)] {
        s.extend(read(c, off(r), Some(0), OKAY));
        s.extend(write(c, off(r), v, OKAY));
        s.extend(read(c, off(r), Some(v), OKAY));
    }
    for r in ["packets_done", "votes_lo", "votes_hi", "block_rmws_hi", "axi_errors", "irq_status", "command"] {
        s.extend(read(c, off(r), Some(0), OKAY));
    }
    // busy while the vote unit's cache clears itself after reset
    s.extend(read(c, off("status"), None, OKAY));
    let past = map.registers.iter().map(|r| r.offset).max().unwrap() + 4;
    assert!(past < 1 << map.addr_bits);
    s.extend(read(c, past, Some(0), SLVERR));
    s.push(Step::expect("irq", 0));
    run(&td, s);
}

#[test]
fn frontend_registers_and_the_host_window() {
    use slamhdl_cores::frontend::axi::{build, spec, ID_VALUE};
    let p = slamhdl_verify::frontend::params(19, 15, (6, 6), 3, false, 1, false);
    let td = TestDesign::from_design(build(&p).unwrap_or_else(|e| panic!("{e}")));
    let map = regmap(&spec(&p));
    let win = map.windows[0].offset;
    let host = |word: u32| win + 4 * word;
    let c = "s_axi_control";
    let mut s = vec![];
    s.extend(read(c, 0, Some(ID_VALUE), OKAY));
    s.extend(read(c, host(rm::ID), Some(rm::ID_VALUE), OKAY));
    s.extend(read(c, host(rm::CORES), Some(p.cores), OKAY));
    s.extend(write(c, host(rm::core_word(1, rm::ROI_X)), 0x0012_0003, OKAY));
    s.extend(read(c, host(rm::core_word(1, rm::ROI_X)), Some(0x0012_0003), OKAY));
    s.extend(read(c, map.register("status").unwrap().offset, Some(0), OKAY));
    s.extend(read(c, 0x20, Some(0), SLVERR));
    // a partial strobe on the window is refused and writes nothing
    s.extend(write_strobed(c, host(rm::core_word(1, rm::ROI_X)), 0xffff_ffff, 0x3, SLVERR));
    s.extend(read(c, host(rm::core_word(1, rm::ROI_X)), Some(0x0012_0003), OKAY));
    run(&td, s);
}
