//! The `P - K Z K^T` array's top (`slamhdl_cores::kzkt::top`,
//! `docs/kzkt.md`) on the stream bench against the golden model
//! (`slamhdl_golden::kzkt` through `slamhdl_verify::kzkt::ArrayModel`):
//! every word of every unload, `compute_cycles` against the formula after
//! each update and every counter at the end, with random idle cycles on the
//! load stream and back-pressure on `m_axis_p`. Small arrays on the DSL
//! simulator, Verilator and Icarus; n = 61, 110 and 159 (N = 6, 13, 20
//! landmarks) on the DSL simulator and Verilator, several seeds, both
//! modes, the symmetric option; EKF corrections and raw bit patterns (NaN,
//! infinities, subnormals); framing errors; a wrong expectation fails.

use slamhdl_cores::kzkt::interface::{load_words, KzktParams};
use slamhdl_cosim::bench::BenchOptions;
use slamhdl_golden::kzkt::Problem;
use slamhdl_hdl::blocks::fp32_mul::FpMode;
use slamhdl_verify::control_bench::{bench_three_engines, bench_two_engines};
use slamhdl_verify::kzkt::{design, params, tb, two_updates, vectors, Op};

fn options(p: &KzktParams, seed: u64, idle: f64, stall: f64) -> BenchOptions {
    let n2 = u64::from(p.n * p.n);
    BenchOptions { max_cycles: 40 * (3 * n2 + 2 * p.compute_cycles()) + 100_000, ..BenchOptions::schedule(seed, idle, stall) }
}

/// Both problem kinds, then the sequence of two updates, on `engines`
/// (2: the DSL simulator and Verilator; 3: and Icarus).
fn check(p: &KzktParams, engines: usize, schedules: &[(u64, f64, f64)]) {
    let td = design(p);
    let spec = tb(&td);
    let n = p.n as usize;
    for (k, &(seed, idle, stall)) in schedules.iter().enumerate() {
        let (a, b) = if k % 2 == 0 {
            (Problem::ekf(n, seed), Problem::ekf(n, seed + 100))
        } else {
            (Problem::bits(n, seed), Problem::bits(n, seed + 100))
        };
        let exact = idle == 0.0 && stall == 0.0;
        let v = vectors(p, &two_updates(&a, &b), exact);
        let o = options(p, seed, idle, stall);
        let what = format!("{} seed {seed} idle {idle} stall {stall}", td.top());
        if engines == 3 {
            let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &o);
            assert!(sim.0.is_pass(), "{what}: sim: {}", sim.0);
            assert!(ver.0.is_pass(), "{what}: verilator: {}", ver.0);
            assert!(ica.0.is_pass(), "{what}: icarus: {}", ica.0);
        } else {
            let [sim, ver] = bench_two_engines(&td, &spec, &v, &o);
            assert!(sim.0.is_pass(), "{what}: sim: {}", sim.0);
            assert!(ver.0.is_pass(), "{what}: verilator: {}", ver.0);
        }
    }
}

const SMALL: [(u64, f64, f64); 3] = [(1, 0.0, 0.0), (2, 0.3, 0.3), (3, 0.1, 0.6)];

#[test]
fn one_entry_one_pe() {
    check(&params(1, 1, FpMode::Ieee, false), 3, &SMALL);
}

#[test]
fn more_pes_than_columns() {
    check(&params(7, 16, FpMode::FlushToZero, false), 3, &SMALL);
}

#[test]
fn symmetric_with_a_partial_last_slot() {
    check(&params(13, 5, FpMode::Ieee, true), 3, &SMALL);
    check(&params(10, 3, FpMode::FlushToZero, true), 3, &SMALL[..2]);
}

#[test]
fn n61_four_pes_ieee() {
    check(&params(61, 4, FpMode::Ieee, false), 2, &[(11, 0.0, 0.0), (12, 0.2, 0.2), (13, 0.05, 0.5), (14, 0.3, 0.0)]);
}

#[test]
fn n110_three_pes_flush_to_zero_symmetric() {
    check(&params(110, 3, FpMode::FlushToZero, true), 2, &[(21, 0.0, 0.0), (22, 0.2, 0.3), (23, 0.4, 0.1)]);
}

#[test]
fn n159_the_shipped_configs() {
    // configs/ekf_n20.toml and configs/ekf_n20_sym8.toml
    check(&params(159, 4, FpMode::Ieee, false), 2, &[(31, 0.0, 0.0), (32, 0.2, 0.2), (33, 0.1, 0.4)]);
    check(&params(159, 8, FpMode::FlushToZero, true), 2, &[(41, 0.0, 0.0), (42, 0.3, 0.3)]);
}

#[test]
fn n159_the_other_combinations() {
    check(&params(159, 4, FpMode::Ieee, true), 2, &[(51, 0.0, 0.0), (52, 0.2, 0.2)]);
    check(&params(159, 4, FpMode::FlushToZero, false), 2, &[(61, 0.1, 0.1), (62, 0.0, 0.3)]);
}

#[test]
fn framing_errors_and_updates_on_the_held_p() {
    // an overlong frame (words after Z_11 dropped), a short one (K's
    // incomplete row and Z kept), a one-word frame with P, updates and
    // unloads of each state
    let p = params(9, 2, FpMode::Ieee, false);
    let (a, b) = (Problem::ekf(9, 5), Problem::ekf(9, 6));
    let mut long = load_words(Some(&a.p), &a.k, &a.z);
    long.extend([1, 2, 3]);
    let short: Vec<u32> = b.k[..7].to_vec();
    let ops = vec![
        Op::Load { words: long, with_p: true },
        Op::Unload,
        Op::Load { words: short, with_p: false },
        Op::Start { again: false },
        Op::Load { words: vec![0x3f80_0000], with_p: true },
        Op::Unload,
        Op::Load { words: load_words(None, &b.k, &b.z), with_p: false },
        Op::Start { again: true },
        Op::Unload,
    ];
    let td = design(&p);
    let spec = tb(&td);
    for (seed, idle, stall) in SMALL {
        let v = vectors(&p, &ops, idle == 0.0 && stall == 0.0);
        let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &options(&p, seed, idle, stall));
        assert!(sim.0.is_pass(), "sim: {}", sim.0);
        assert!(ver.0.is_pass(), "verilator: {}", ver.0);
        assert!(ica.0.is_pass(), "icarus: {}", ica.0);
    }
}

#[test]
fn a_wrong_expectation_fails() {
    let p = params(6, 4, FpMode::Ieee, false);
    let td = design(&p);
    let spec = tb(&td);
    let (a, b) = (Problem::ekf(6, 1), Problem::ekf(6, 2));
    let v = vectors(&p, &two_updates(&a, &b), true);
    let mut o = options(&p, 1, 0.0, 0.0);
    o.trace = std::env::var_os("KZKT_TRACE").map(std::path::PathBuf::from);
    let run = |v: &slamhdl_cosim::StreamVectors| {
        let modes: Vec<_> = v.expected.iter().map(|e| slamhdl_cosim::dslsim::OutMode::Compare(e)).collect();
        slamhdl_cosim::dslsim::run_stream_with(&td.design, &spec, &v.inputs, &modes, Some(&v.status), slamhdl_cosim::dslsim::Extras::of(v), &o)
            .unwrap()
            .0
    };
    assert!(run(&v).is_pass(), "{}", run(&v));
    for beat in [0usize, 7, 35] {
        let mut bad = v.clone();
        let w = bad.expected[0][beat].tdata.low_u128();
        bad.expected[0][beat].tdata = (w ^ 1).into();
        assert!(!run(&bad).is_pass(), "beat {beat}: a wrong word passed");
    }
    let mut bad = v.clone();
    let step = bad
        .control
        .steps
        .iter_mut()
        .find_map(|s| match s {
            slamhdl_cosim::control::Step::Expect { port, value } if port == "compute_cycles" => Some(value),
            _ => None,
        })
        .expect("a compute_cycles check");
    *step = (step.low_u128() + 1).into();
    assert!(!run(&bad).is_pass(), "a wrong cycle count passed");
}

#[test]
fn through_the_axi4_lite_registers() {
    use slamhdl_verify::kzkt::{axi_design, axi_tb, axi_vectors};
    for p in [params(9, 2, FpMode::Ieee, false), params(10, 4, FpMode::FlushToZero, true)] {
        let td = axi_design(&p);
        let spec = axi_tb(&td);
        for (seed, idle, stall) in SMALL {
            let v = axi_vectors(&p, &Problem::ekf(p.n as usize, seed), idle == 0.0 && stall == 0.0);
            let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &options(&p, seed, idle, stall));
            assert!(sim.0.is_pass(), "sim: {}", sim.0);
            assert!(ver.0.is_pass(), "verilator: {}", ver.0);
            assert!(ica.0.is_pass(), "icarus: {}", ica.0);
        }
    }
}
