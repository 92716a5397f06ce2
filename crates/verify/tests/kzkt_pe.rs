//! One PE of the `P - K Z K^T` array (`slamhdl_cores::kzkt::pe`) against
//! `slamhdl_golden::kzkt` (Phase I: `Kzkt::kz`, Phase II: `Kzkt::entry`),
//! every output every cycle on the DSL simulator, Verilator and Icarus, in
//! both modes: random raw bit patterns (every class) and random values of a
//! covariance update's magnitudes, both phases interleaved, with random
//! stalls and bubbles.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_cores::kzkt::pe::{build, LATENCY};
use slamhdl_golden::float32::FloatMode;
use slamhdl_golden::kzkt::Kzkt;
use slamhdl_hdl::blocks::fp32_mul::FpMode;
use slamhdl_verify::dsl::{run_cycles, Engine, TestDesign};
use slamhdl_verify::eventor::{expected_rows, Cycle};

fn golden(mode: FpMode, phase: bool, x: [u32; 2], y: [u32; 2], p: u32) -> u32 {
    let mode = if mode == FpMode::Ieee { FloatMode::Ieee } else { FloatMode::FlushToZero };
    let g = Kzkt { n: 1, mode, symmetric: false };
    if phase {
        g.entry(p, x, y)
    } else {
        g.kz(&x, &[y[0], 0, y[1], 0])[0]
    }
}

/// A value: raw bits (any class) or a float of magnitude `2^[-30, 10]`.
fn operand(rng: &mut ChaCha8Rng) -> u32 {
    if rng.gen_bool(0.3) {
        rng.gen()
    } else {
        let e = rng.gen_range(-30..=10);
        let v = rng.gen_range(0.5f32..1.0) * 2f32.powi(e);
        (if rng.gen_bool(0.5) { -v } else { v }).to_bits()
    }
}

fn pe_on(engine: Engine, mode: FpMode, n: usize) {
    let name = format!("t_{}", if mode == FpMode::Ieee { "ieee" } else { "ftz" });
    let td = TestDesign::from_design(build(&name, mode).unwrap_or_else(|e| panic!("{e}")));
    let mut rng = ChaCha8Rng::seed_from_u64(n as u64 + u64::from(mode == FpMode::Ieee));
    let mut cs = Vec::with_capacity(n * 6 / 5);
    let mut offered = 0;
    while offered < n {
        let ce = rng.gen_bool(0.9);
        let phase = rng.gen_bool(0.5);
        let (x, y, p) = ([operand(&mut rng), operand(&mut rng)], [operand(&mut rng), operand(&mut rng)], operand(&mut rng));
        let valid = rng.gen_bool(0.93);
        let data = vec![u128::from(phase), x[0].into(), x[1].into(), y[0].into(), y[1].into(), p.into()];
        let result = vec![if valid { golden(mode, phase, x, y, p).into() } else { 0 }];
        cs.push(Cycle { ce, valid, data, result });
        offered += usize::from(ce && valid);
    }
    cs.extend((0..LATENCY + 2).map(|_| Cycle { ce: true, valid: false, data: vec![0; 6], result: vec![0] }));
    let (ins, exp) = expected_rows(&cs, LATENCY, td.outputs.len());
    let got = run_cycles(&td, engine, &format!("{}_{}", td.top(), ins.len()), &ins, &exp);
    assert_eq!(got, ins.len() as u64 * 2);
}

#[test]
fn pe_on_the_dsl_simulator() {
    pe_on(Engine::Dsl, FpMode::Ieee, 100_000);
    pe_on(Engine::Dsl, FpMode::FlushToZero, 100_000);
}

#[test]
fn pe_on_verilator() {
    pe_on(Engine::Verilator, FpMode::Ieee, 100_000);
    pe_on(Engine::Verilator, FpMode::FlushToZero, 100_000);
}

#[test]
fn pe_on_icarus() {
    pe_on(Engine::Icarus, FpMode::Ieee, 20_000);
    pe_on(Engine::Icarus, FpMode::FlushToZero, 20_000);
}
