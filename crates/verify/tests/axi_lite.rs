//! The AXI4-Lite slave (`slamhdl_hdl::blocks::axi_lite`) on the stream
//! bench of the DSL simulator, Verilator and Icarus
//! (`slamhdl_verify::axi_lite`): random writes and reads of every register
//! kind, the window, unmapped and unaligned addresses and partial strobes,
//! with random VALID/READY timing on all five channels, every response
//! against `LiteModel`, the interrupt after each phase, and the protocol
//! monitor's rules never broken; then each broken slave caught by the rule
//! it breaks, on each engine.

use slamhdl_cosim::bench::BenchOptions;
use slamhdl_cosim::vectors::{CaptureVectors, UNTIL_SCRIPT};
use slamhdl_verify::axi_lite::{bench_design, bench_tb, random_phases, vectors, Fault};
use slamhdl_verify::control_bench::{bench_three_engines, capture_three_engines};

fn options(seed: u64, idle: f64, stall: f64) -> BenchOptions {
    BenchOptions { max_cycles: 400_000, ..BenchOptions::schedule(seed, idle, stall) }
}

#[test]
fn random_traffic_on_three_engines() {
    let td = bench_design(Fault::None);
    let spec = bench_tb(&td);
    for (seed, idle, stall) in [(1, 0.0, 0.0), (2, 0.5, 0.5), (3, 0.2, 0.7), (4, 0.7, 0.1)] {
        let v = vectors(&random_phases(seed, 6, 40), true);
        let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &options(seed, idle, stall));
        assert!(sim.0.is_pass(), "seed {seed}: sim: {}", sim.0);
        assert!(ver.0.is_pass(), "seed {seed}: verilator: {}", ver.0);
        assert!(ica.0.is_pass(), "seed {seed}: icarus: {}", ica.0);
    }
}

#[test]
fn a_wrong_response_fails() {
    let td = bench_design(Fault::None);
    let spec = bench_tb(&td);
    let mut v = vectors(&random_phases(5, 2, 20), true);
    let w = v.expected[1][3].tdata.low_u128();
    v.expected[1][3].tdata = (w ^ 4).into();
    let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &options(5, 0.2, 0.2));
    for (e, o) in [("sim", sim), ("verilator", ver), ("icarus", ica)] {
        assert!(!o.0.is_pass(), "{e}: a wrong read passed");
    }
}

#[test]
fn every_broken_slave_is_caught_by_its_rule() {
    for (fault, rule) in Fault::ALL {
        let td = bench_design(fault);
        let spec = bench_tb(&td);
        let sv = vectors(&random_phases(7, 4, 30), false);
        let v = CaptureVectors { inputs: sv.inputs, counts: vec![UNTIL_SCRIPT; 2], control: sv.control, memory: None };
        for (e, r) in ["sim", "verilator", "icarus"].iter().zip(capture_three_engines(&td, &spec, &v, &options(7, 0.3, 0.5))) {
            let (outcome, c) = r.unwrap_or_else(|err| panic!("{fault:?} on {e}: {err}"));
            let violation = c.control.last().unwrap_or_else(|| panic!("{fault:?} on {e}: {outcome}: no sample")).1.low_u128();
            assert!(violation >> rule & 1 == 1, "{fault:?} on {e}: rule {rule} not caught (violation = {violation:#b}; {outcome})");
        }
    }
}
