//! The binary32 units of `slamhdl_hdl::blocks` against
//! `slamhdl_golden::float32` (`docs/kzkt.md`), every output every cycle on
//! the DSL simulator, Verilator and Icarus, in both modes:
//!
//! * every pair of the special classes (signed zeros, the smallest, a middle
//!   and the largest subnormal of both signs, the smallest and largest
//!   normals, one, infinities, NaNs with several payloads and signs);
//! * results that round across a binade, overflow to infinity and underflow
//!   to a subnormal or to zero (operands drawn with the product's exponent
//!   at the edges of the range, random significands);
//! * random operand pairs over all exponents (uniform raw bits: every
//!   exponent equally likely): 10^6 on the DSL simulator and Verilator, 10^5
//!   on Icarus;
//! * `ce` stalls and bubbles at random.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_golden::float32::{self, FloatMode};
use slamhdl_hdl::blocks::fp32_add::{add_unit, ADD_LATENCY};
use slamhdl_hdl::blocks::fp32_mul::{mul_unit, FpMode, MUL_LATENCY};
use slamhdl_verify::dsl::{run_cycles, Engine, TestDesign};
use slamhdl_verify::eventor::{expected_rows, Cycle};

/// The special operands: every class, both signs.
fn specials() -> Vec<u32> {
    let pos = [
        0x0000_0000, // zero
        0x0000_0001, // smallest subnormal
        0x0040_0000, // a middle subnormal
        0x0001_2345,
        0x007f_ffff, // largest subnormal
        0x0080_0000, // smallest normal
        0x0080_0001,
        0x3f80_0000, // one
        0x3fff_ffff,
        0x7f7f_ffff, // largest normal
        0x7f80_0000, // infinity
        0x7fc0_0000, // the quiet NaN
        0x7f80_0001, // a signalling NaN
        0x7fff_ffff,
    ];
    pos.iter().flat_map(|&x| [x, x | 0x8000_0000]).collect()
}

/// A random binary32 with a biased exponent in `e` and a random significand
/// and sign.
fn with_exp(rng: &mut ChaCha8Rng, e: i32) -> u32 {
    let e = e.clamp(0, 255) as u32;
    (rng.gen::<u32>() & 0x807f_ffff) | (e << 23)
}

/// Operand pairs whose exact product is near the edges: the exponent sum
/// near the underflow (biased sum about 127 - 24 .. 127 + 2, where results
/// are subnormal, round to zero or round up into the normal range) and the
/// overflow (about 254 + 127 - 2 ..), and significands that round across a
/// binade (products of values just below 2).
fn edge_pairs(rng: &mut ChaCha8Rng, n: usize) -> Vec<(u32, u32)> {
    let mut v = Vec::with_capacity(n);
    while v.len() < n {
        let ea = rng.gen_range(1..=254);
        let pair = match rng.gen_range(0..4) {
            0 => {
                let eb = 127 - ea + rng.gen_range(-26..=3);
                (with_exp(rng, ea), with_exp(rng, eb))
            }
            1 => {
                let eb = 254 - ea + rng.gen_range(-2..=2);
                (with_exp(rng, ea), with_exp(rng, eb))
            }
            2 => {
                // significands near all ones: the rounding carries into the next binade
                let a = (rng.gen::<u32>() & 0x8000_0000) | ((ea as u32) << 23) | (0x7f_ffff - rng.gen_range(0..64));
                let b = (rng.gen::<u32>() & 0x8000_0000) | (127 << 23) | rng.gen_range(0..64);
                (a, b)
            }
            _ => {
                // a subnormal operand times a large one
                let s = rng.gen::<u32>() & 0x807f_ffff;
                let e = rng.gen_range(127..=254);
                (s, with_exp(rng, e))
            }
        };
        v.push(if rng.gen_bool(0.5) { pair } else { (pair.1, pair.0) });
    }
    v
}

fn golden_mode(m: FpMode) -> FloatMode {
    match m {
        FpMode::Ieee => FloatMode::Ieee,
        FpMode::FlushToZero => FloatMode::FlushToZero,
    }
}

/// The operand pairs of one run: every special pair, the edge pairs, then
/// `random` uniform pairs.
fn pairs(random: usize, seed: u64) -> Vec<(u32, u32)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let sp = specials();
    let mut v: Vec<(u32, u32)> = sp.iter().flat_map(|&a| sp.iter().map(move |&b| (a, b))).collect();
    v.extend(edge_pairs(&mut rng, 20_000));
    v.extend((0..random).map(|_| (rng.gen::<u32>(), rng.gen::<u32>())));
    v
}

/// The cycles of `pairs` with random stalls and bubbles, `op` the golden
/// operation.
fn cycles(pairs: &[(u32, u32)], seed: u64, op: &dyn Fn(u32, u32) -> u32, latency: u32) -> Vec<Cycle> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xf1);
    let mut v = Vec::with_capacity(pairs.len() * 6 / 5);
    let mut it = pairs.iter();
    let mut pending = it.next();
    while let Some(&(a, b)) = pending {
        let ce = rng.gen_bool(0.9);
        if rng.gen_bool(0.92) {
            v.push(Cycle { ce, valid: true, data: vec![a.into(), b.into()], result: vec![op(a, b).into()] });
            if ce {
                pending = it.next();
            }
        } else {
            let data = vec![rng.gen::<u32>().into(), rng.gen::<u32>().into()];
            v.push(Cycle { ce, valid: false, data, result: vec![0] });
        }
    }
    v.extend((0..latency + 2).map(|_| Cycle { ce: true, valid: false, data: vec![0, 0], result: vec![0] }));
    v
}

/// Runs `ps` (with random stalls and bubbles from `seed`) through the unit
/// `td` of `latency` on `engine`, every output every cycle against `op`.
fn run_unit(engine: Engine, td: &TestDesign, ps: &[(u32, u32)], seed: u64, op: &dyn Fn(u32, u32) -> u32, latency: u32) {
    let t = std::time::Instant::now();
    let cs = cycles(ps, seed, op, latency);
    let (ins, exp) = expected_rows(&cs, latency, td.outputs.len());
    let name = td.top();
    let n = run_cycles(td, engine, &format!("{name}_{}", ins.len()), &ins, &exp);
    assert_eq!(n, ins.len() as u64 * 2);
    eprintln!("{name} on {engine:?}: {} pairs, {} cycles in {:.1?}", ps.len(), ins.len(), t.elapsed());
}

fn mode_name(mode: FpMode) -> &'static str {
    if mode == FpMode::Ieee {
        "ieee"
    } else {
        "ftz"
    }
}

fn mul_on(engine: Engine, mode: FpMode, random: usize) {
    let name = format!("t_fp32_mul_{}", mode_name(mode));
    let td = TestDesign::from_design(mul_unit(&name, mode).unwrap_or_else(|e| panic!("{e}")));
    let g = golden_mode(mode);
    let ps = pairs(random, 0x3a + random as u64);
    run_unit(engine, &td, &ps, random as u64, &|a, b| float32::mul(g, a, b), MUL_LATENCY);
}

/// Operand pairs for the adder: the exponents close (cancellation, down to
/// subnormal and zero results; the carry into the next binade), far apart
/// (sticky bits, ties), and subnormals with subnormals.
fn add_edge_pairs(rng: &mut ChaCha8Rng, n: usize) -> Vec<(u32, u32)> {
    let mut v = Vec::with_capacity(n);
    while v.len() < n {
        let ea = rng.gen_range(0..=254);
        let pair = match rng.gen_range(0..4) {
            0 => {
                let eb = ea + rng.gen_range(-2..=2);
                (with_exp(rng, ea), with_exp(rng, eb))
            }
            1 => {
                let eb = ea - rng.gen_range(20..=30);
                (with_exp(rng, ea), with_exp(rng, eb))
            }
            2 => {
                // a and (nearly) -a
                let a = with_exp(rng, ea);
                (a, (a ^ 0x8000_0000).wrapping_add(rng.gen_range(0..4)))
            }
            _ => (rng.gen::<u32>() & 0x80ff_ffff, rng.gen::<u32>() & 0x80ff_ffff),
        };
        v.push(if rng.gen_bool(0.5) { pair } else { (pair.1, pair.0) });
    }
    v
}

fn add_on(engine: Engine, subtract: bool, mode: FpMode, random: usize) {
    let op = if subtract { "sub" } else { "add" };
    let name = format!("t_fp32_{op}_{}", mode_name(mode));
    let td = TestDesign::from_design(add_unit(&name, subtract, mode).unwrap_or_else(|e| panic!("{e}")));
    let g = golden_mode(mode);
    let mut ps = pairs(random, 0x5b + random as u64 + u64::from(subtract));
    let mut rng = ChaCha8Rng::seed_from_u64(0xadd + random as u64);
    ps.extend(add_edge_pairs(&mut rng, 50_000));
    let f = move |a, b| if subtract { float32::sub(g, a, b) } else { float32::add(g, a, b) };
    run_unit(engine, &td, &ps, random as u64 + 7, &f, ADD_LATENCY);
}

#[test]
fn add_and_sub_ieee_on_the_dsl_simulator() {
    add_on(Engine::Dsl, false, FpMode::Ieee, 1_000_000);
    add_on(Engine::Dsl, true, FpMode::Ieee, 1_000_000);
}

#[test]
fn add_and_sub_ieee_on_verilator() {
    add_on(Engine::Verilator, false, FpMode::Ieee, 1_000_000);
    add_on(Engine::Verilator, true, FpMode::Ieee, 1_000_000);
}

#[test]
fn add_and_sub_ieee_on_icarus() {
    add_on(Engine::Icarus, false, FpMode::Ieee, 100_000);
    add_on(Engine::Icarus, true, FpMode::Ieee, 100_000);
}

#[test]
fn add_and_sub_flush_to_zero_on_the_dsl_simulator() {
    add_on(Engine::Dsl, false, FpMode::FlushToZero, 1_000_000);
    add_on(Engine::Dsl, true, FpMode::FlushToZero, 1_000_000);
}

#[test]
fn add_and_sub_flush_to_zero_on_verilator() {
    add_on(Engine::Verilator, false, FpMode::FlushToZero, 1_000_000);
    add_on(Engine::Verilator, true, FpMode::FlushToZero, 1_000_000);
}

#[test]
fn add_and_sub_flush_to_zero_on_icarus() {
    add_on(Engine::Icarus, false, FpMode::FlushToZero, 100_000);
    add_on(Engine::Icarus, true, FpMode::FlushToZero, 100_000);
}

#[test]
fn mul_ieee_on_the_dsl_simulator() {
    mul_on(Engine::Dsl, FpMode::Ieee, 1_000_000);
}

#[test]
fn mul_ieee_on_verilator() {
    mul_on(Engine::Verilator, FpMode::Ieee, 1_000_000);
}

#[test]
fn mul_ieee_on_icarus() {
    mul_on(Engine::Icarus, FpMode::Ieee, 100_000);
}

#[test]
fn mul_flush_to_zero_on_the_dsl_simulator() {
    mul_on(Engine::Dsl, FpMode::FlushToZero, 1_000_000);
}

#[test]
fn mul_flush_to_zero_on_verilator() {
    mul_on(Engine::Verilator, FpMode::FlushToZero, 1_000_000);
}

#[test]
fn mul_flush_to_zero_on_icarus() {
    mul_on(Engine::Icarus, FpMode::FlushToZero, 100_000);
}

#[test]
fn a_wrong_golden_fails() {
    // the check can fail: one result off by one ulp is a mismatch
    let td = TestDesign::from_design(mul_unit("t_fp32_mul_wrong", FpMode::Ieee).unwrap());
    let ps = vec![(0x3fc0_0000, 0x4000_0000), (0x4040_0000, 0x4040_0000)];
    let cs = cycles(&ps, 1, &|a, b| float32::mul(FloatMode::Ieee, a, b) + u32::from(a == 0x4040_0000), MUL_LATENCY);
    let (ins, exp) = expected_rows(&cs, MUL_LATENCY, td.outputs.len());
    let r = std::panic::catch_unwind(|| run_cycles(&td, Engine::Dsl, "t_fp32_mul_wrong", &ins, &exp));
    assert!(r.is_err(), "a wrong expectation must fail");
}

#[test]
fn mul_resources_in_yosys() {
    // the 24 x 24 significand product on DSP48E1s, no latch; flush-to-zero
    // drops the leading-zero count and the denormalising shifter
    let mut luts = vec![];
    for (name, mode) in [("t_fp32_mul_ieee", FpMode::Ieee), ("t_fp32_mul_ftz", FpMode::FlushToZero)] {
        let td = TestDesign::from_design(mul_unit(name, mode).unwrap());
        let r = slamhdl_verify::dsl::yosys(&td);
        eprintln!("{name}: {} LUT, {} FF, {} DSP48E1", r.lut_total, r.ff, r.dsp48e1);
        assert!(r.dsp48e1 >= 1 && r.dsp48e1 <= 4, "{name}: {} DSP48E1", r.dsp48e1);
        assert_eq!(r.latches, 0, "{name}");
        luts.push(r.lut_total);
    }
    assert!(luts[1] < luts[0], "flush-to-zero should be smaller: {luts:?}");
}

#[test]
fn add_resources_in_yosys() {
    let mut luts = vec![];
    for (name, mode) in [("t_fp32_add_ieee", FpMode::Ieee), ("t_fp32_add_ftz", FpMode::FlushToZero)] {
        let td = TestDesign::from_design(add_unit(name, false, mode).unwrap());
        let r = slamhdl_verify::dsl::yosys(&td);
        eprintln!("{name}: {} LUT, {} FF, {} DSP48E1", r.lut_total, r.ff, r.dsp48e1);
        assert_eq!(r.dsp48e1, 0, "{name}");
        assert_eq!(r.latches, 0, "{name}");
        luts.push(r.lut_total);
    }
    assert!(luts[1] <= luts[0], "flush-to-zero should not be larger: {luts:?}");
}
