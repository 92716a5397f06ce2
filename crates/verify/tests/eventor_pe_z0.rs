//! Eventor's PE_Z0 and its divider (`slamhdl_cores::eventor`) on the DSL
//! simulator, Verilator and Icarus, every output in every cycle against the
//! golden model of `docs/eventor-quantization.md` [PE_Z0]:
//! `slamhdl_emvs::quantized::canonical` for PE_Z0 and, for the divider,
//! `round_div_half_away` (the spec's `round_half_away_from_zero(±n / d)`).
//!
//! * the divider: its edge cases (zero, the largest operands, the smallest
//!   divisor, ties of the rounding at both ends of the range, the largest
//!   numerator the range rule admits) and random operand pairs within the
//!   range rule (the divider's precondition, [PE_Z0 5]): 10^6 on
//!   Verilator, 10^5 on Icarus and on the DSL simulator;
//! * PE_Z0: the spec's boundaries (`w'` zero, negative, one step above
//!   zero; `X0`, `Y0` at `256 - 2^-8` dropped, `256 - 3 * 2^-8` kept,
//!   `-256` kept, `-256 - 2^-8` dropped; the ties `±100.00390625`; the
//!   extreme operands) and 10^5 random events with random homographies
//!   (perspective maps scaled by the golden's `quantize_h`, and raw random
//!   entries) on the three engines;
//! * `ce` stalls and bubbles at random throughout;
//! * PE_Z0 on streams (the skid-buffered wrapper, `H'` as side inputs) on
//!   the stream bench of the three engines, with idle inputs and
//!   back-pressure: every result once, in order, and the latency;
//! * the Yosys cell counts of PE_Z0 (12 DSP48E1: six `32 x 16` products,
//!   two each) and of the divider (no DSP).

use nalgebra::Matrix3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_cores::eventor::{divider, pe_z0};
use slamhdl_emvs::quantized::{canonical, quantize_coord, quantize_h, round_div_half_away, Drop};
use slamhdl_verify::dsl::{run_cycles, yosys, Engine};
use slamhdl_verify::eventor::{divider_design, expected_rows, pe_z0_design, Cycle};
use std::time::Instant;

// ---------------------------------------------------------------------------
// The divider

/// The spec's arithmetic [PE_Z0 4]: `q = round_half_away_from_zero(±n / d)`
/// as a raw `sQ9.7`, asserting the range rule [PE_Z0 5] (the divider's
/// precondition).
fn div_reference(n: u128, d: u128, neg: bool) -> u128 {
    assert!(d >= 1 && n < 1 << divider::NUM_BITS && d < 1 << divider::DEN_BITS);
    let q = round_div_half_away(if neg { -(n as i128) } else { n as i128 }, d as i128);
    let q = i16::try_from(q).unwrap_or_else(|_| panic!("{n} / {d} (neg {neg}) is outside sQ9.7: not an operand of the divider"));
    u128::from(q as u16)
}

/// The largest `n` the range rule admits for `d` and the sign: `2n < 65535 d`
/// (`neg` 0) or `2n < 65537 d` (`neg` 1), and `n < 2^56`.
fn n_max(d: u128, neg: bool) -> u128 {
    let k = if neg { 65537 } else { 65535 };
    ((k * d - 1) / 2).min((1 << divider::NUM_BITS) - 1)
}

fn div_cycle(n: u128, d: u128, neg: bool, ce: bool) -> Cycle {
    Cycle { ce, valid: true, data: vec![n, d, u128::from(neg)], result: vec![div_reference(n, d, neg)] }
}

/// The edge cases, each once with `ce` 1.
fn div_edges() -> Vec<Cycle> {
    let dmax = (1u128 << divider::DEN_BITS) - 1;
    let nmax = (1u128 << divider::NUM_BITS) - 1;
    let mut v = vec![];
    let mut add = |n: u128, d: u128, neg: bool, want: i16| {
        assert_eq!(div_reference(n, d, neg), u128::from(want as u16), "edge case {n} / {d} (neg {neg})");
        v.push(div_cycle(n, d, neg, true));
    };
    // zero
    add(0, 1, false, 0);
    add(0, 1, true, 0);
    add(0, dmax, false, 0);
    add(0, dmax, true, 0);
    // the largest operands: (2^56 - 1) / (2^49 - 1) = 128.0000000000002...
    add(nmax, dmax, false, 128);
    add(nmax, dmax, true, -128);
    add(dmax, dmax, false, 1);
    add(dmax - 1, dmax, true, -1);
    // the smallest divisor: the ends of the range
    add(32767, 1, false, 32767);
    add(32768, 1, true, -32768);
    add(1, 1, false, 1);
    // ties (away from zero) and their neighbours
    add(1, 2, false, 1); // 0.5
    add(1, 2, true, -1);
    add(3, 2, false, 2); // 1.5
    add(3, 2, true, -2);
    add(5, 4, false, 1); // 1.25
    add(7, 4, true, -2); // -1.75
    add(65533, 2, false, 32767); // 32766.5, the largest positive tie
    add(65535, 2, true, -32768); // -32767.5, the largest negative tie
    // even divisors: exact ties t + 1/2 (n < 2^56 bounds t by 127 for the largest)
    for (de, ts) in [(dmax - 1, [0u128, 1, 100, 127]), ((1 << 40) + 2, [0, 1, 12800, 32766])] {
        for t in ts {
            add(t * de + de / 2, de, false, (t + 1) as i16);
            add(t * de + de / 2 - 1, de, false, t as i16);
            add(t * de + de / 2, de, true, -((t + 1) as i16));
            add(t * de + de / 2 - 1, de, true, -(t as i16));
        }
    }
    // the largest numerator the range rule admits, for several divisors
    for d in [1u128, 2, 3, 127, 128, 129, 1 << 30, (1 << 30) + 1, dmax / 3, dmax] {
        for neg in [false, true] {
            let n = n_max(d, neg);
            let q = div_reference(n, d, neg);
            v.push(Cycle { ce: true, valid: true, data: vec![n, d, u128::from(neg)], result: vec![q] });
        }
    }
    v
}

/// A random `d` (log-uniform bit length) and a random `n` the range rule
/// admits: uniform, log-uniform, near ties, near multiples, near the limit.
fn random_div(rng: &mut ChaCha8Rng) -> (u128, u128, bool) {
    let bits = rng.gen_range(1..=divider::DEN_BITS);
    let d = (rng.gen::<u128>() & ((1u128 << bits) - 1)) | (1 << (bits - 1));
    let neg = rng.gen::<bool>();
    let top = n_max(d, neg);
    let n = match rng.gen_range(0..10) {
        0..=3 => rng.gen_range(0..=top),
        4 | 5 => rng.gen_range(0..=top) >> rng.gen_range(0..57),
        6 | 7 => {
            // t + 1/2 and its neighbours
            let t = rng.gen_range(0..=top / d);
            let n = (t * d + d / 2).saturating_add_signed(rng.gen_range(-1..=1));
            n.min(top)
        }
        8 => (rng.gen_range(0..=top / d) * d).saturating_add_signed(rng.gen_range(-1..=1)).min(top),
        _ => top - rng.gen_range(0..=top.min(3)),
    };
    (n, d, neg)
}

/// The edge cases, then `random` cycles: bubbles (valid 0, random operands
/// outside the precondition too) and stalls (`ce` 0) at random.
fn div_cycles(random: usize, seed: u64) -> Vec<Cycle> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut v = div_edges();
    let mut offered = 0;
    while offered < random {
        let ce = rng.gen_bool(0.9);
        if rng.gen_bool(0.9) {
            let (n, d, neg) = random_div(&mut rng);
            v.push(div_cycle(n, d, neg, ce));
            offered += usize::from(ce);
        } else {
            let data = vec![rng.gen::<u128>() >> 72, rng.gen::<u128>() >> 79, rng.gen_range(0..2)];
            v.push(Cycle { ce, valid: false, data, result: vec![0] });
        }
    }
    v.extend((0..divider::LATENCY + 2).map(|_| Cycle { ce: true, valid: false, data: vec![0, 0, 0], result: vec![0] }));
    v
}

fn div_on(engine: Engine, random: usize) {
    let t = Instant::now();
    let td = divider_design();
    let (ins, exp) = expected_rows(&div_cycles(random, 0xd1_u64 + random as u64), divider::LATENCY, td.outputs.len());
    let n = run_cycles(&td, engine, &format!("{}_{}", td.top(), ins.len()), &ins, &exp);
    assert_eq!(n, ins.len() as u64 * 2);
    eprintln!("divider on {engine:?}: {random} random divisions, {} cycles, {n} values compared in {:.1?}", ins.len(), t.elapsed());
}

#[test]
fn divider_agrees_with_the_spec_on_the_dsl_simulator() {
    div_on(Engine::Dsl, 100_000);
}

#[test]
fn divider_agrees_with_the_spec_on_verilator() {
    div_on(Engine::Verilator, 1_000_000);
}

#[test]
fn divider_agrees_with_the_spec_on_icarus() {
    div_on(Engine::Icarus, 100_000);
}

// ---------------------------------------------------------------------------
// PE_Z0

const ONE: i32 = 1 << 21;

/// The golden outputs of one event: `keep`, `nonpositive_w`,
/// `out_of_range`, `x0`, `y0` (raw).
fn golden(h: &[i32; 9], x: i16, y: i16) -> Vec<u128> {
    match canonical(h, x, y) {
        Ok((a, b)) => vec![1, 0, 0, u128::from(a as u16), u128::from(b as u16)],
        Err(Drop::NonPositiveW) => vec![0, 1, 0, 0, 0],
        Err(Drop::CanonicalOutOfRange) => vec![0, 0, 1, 0, 0],
    }
}

fn event(h: &[i32; 9], x: i16, y: i16, ce: bool) -> Cycle {
    let mut data = vec![u128::from(x as u16), u128::from(y as u16)];
    data.extend(h.iter().map(|&v| u128::from(v as u32)));
    Cycle { ce, valid: true, data, result: golden(h, x, y) }
}

/// `H'` with `h00`, `h02`, `h12`, `h22`, `h11 = 1` and zeros elsewhere:
/// `X0 = (h00 x + h02) / h22`, `Y0 = (y + h12) / h22`.
fn hx(h00: i32, h02: i32, h12: i32, h22: i32) -> [i32; 9] {
    [h00, 0, h02, 0, ONE, h12, 0, 0, h22]
}

/// The same map on `Y0`: rows 0 and 1 exchanged (and `x`, `y` with them).
fn swap_rows(h: [i32; 9]) -> [i32; 9] {
    [h[4], h[3], h[5], h[1], h[0], h[2], h[7], h[6], h[8]]
}

/// The spec's boundaries, each asserting the golden's answer (so that the
/// construction hits what it names), on `X0` and, mirrored, on `Y0`.
fn pe_z0_edges() -> Vec<Cycle> {
    let mut v = vec![];
    let mut add = |h: [i32; 9], x: i16, y: i16, want: Result<(i16, i16), Drop>| {
        assert_eq!(canonical(&h, x, y), want, "{h:?} ({x}, {y})");
        v.push(event(&h, x, y, true));
        // the mirror on Y0
        let hm = swap_rows(h);
        let wm = want.map(|(a, b)| (b, a));
        assert_eq!(canonical(&hm, y, x), wm, "{hm:?} ({y}, {x})");
        v.push(event(&hm, y, x, true));
    };
    use Drop::{CanonicalOutOfRange as Oor, NonPositiveW as Npw};
    // w' = 0: h22 = 0, and by a cancellation h20 x + h22 * 128 = 0
    add(hx(ONE, 0, 0, 0), 100, 100, Err(Npw));
    let hc = [ONE, 0, 0, 0, ONE, 0, 1 << 14, 0, -(1 << 14)];
    add(hc, 128, 5, Err(Npw));
    // w' < 0: h22 = -2^-21 (w' = -128 raw), the cancellation one step short, the most negative
    add(hx(ONE, 0, 0, -1), 100, 100, Err(Npw));
    add(hc, 127, 5, Err(Npw));
    add([0, 0, 0, 0, 0, 0, i32::MAX, i32::MAX, i32::MIN], i16::MIN, i16::MIN, Err(Npw));
    // w' = 1 raw (2^-28), one step above zero: p0 = p1 = 1 raw gives X0 = Y0 = 1.0
    let h1 = [1, 0, 0, 0, 1, 0, 1, 0, 0];
    add(h1, 1, 1, Ok((128, 128)));
    add(h1, 1, 0, Ok((128, 0)));
    add([0, 0, 0, 0, 0, 0, 1, 0, 0], 1, 7, Ok((0, 0)));
    add([ONE, 0, 0, 0, 0, 0, 1, 0, 0], 1, 0, Err(Oor)); // 2^21 * 128 steps
    add(hc, 129, 0, Err(Oor)); // w' = 2^14 raw
    // X0 = 256 - 2^-8 = 32767.5 steps: dropped; one raw unit of h02 less: 32767, kept
    add(hx(ONE / 2, 128 << 21, 0, ONE), i16::MAX, 0, Err(Oor));
    add(hx(ONE / 2, (128 << 21) - 1, 0, ONE), i16::MAX, 0, Ok((32767, 0)));
    // X0 = 256 - 3 * 2^-8 = 32766.5 steps: rounds away to 32767, kept
    add(hx(ONE / 2, 128 << 21, 0, ONE), 32765, 0, Ok((32767, 0)));
    add(hx(ONE / 2, 128 << 21, 0, ONE), 32766, 0, Ok((32767, 0))); // 32767.0 exactly
    // X0 = -256: kept; -256 - 2^-8 = -32768.5 steps: dropped; one raw unit of h02 more: kept
    add(hx(ONE, -(128 << 21), 0, ONE), -16384, 0, Ok((-32768, 0)));
    add(hx(ONE / 2, -(128 << 21), 0, ONE), i16::MIN, 0, Ok((-32768, 0)));
    add(hx(ONE / 2, -(128 << 21) - ONE / 256, 0, ONE), i16::MIN, 0, Err(Oor));
    add(hx(ONE / 2, -(128 << 21) - ONE / 256 + 1, 0, ONE), i16::MIN, 0, Ok((-32768, 0)));
    // the same boundaries with w' = 3 (the divider really divides)
    add(hx(3 * ONE / 2, 3 * (128 << 21), 0, 3 * ONE), 32765, 0, Ok((32767, 0)));
    add(hx(3 * ONE / 2, 3 * (128 << 21), 0, 3 * ONE), i16::MAX, 0, Err(Oor));
    add(hx(3 * ONE / 2, 3 * (-(128 << 21) - ONE / 256), 0, 3 * ONE), i16::MIN, 0, Err(Oor));
    add(hx(3 * ONE, 3 * -(128 << 21), 0, 3 * ONE), -16384, 0, Ok((-32768, 0)));
    // the ties +-100.00390625 = +-12800.5 steps -> +-12801, with w' = 1.0, 3.0 and 5.0
    for s in [1, 3, 5] {
        add(hx(s * ONE, s * ONE / 256, 0, s * ONE), 12800, 0, Ok((12801, 0)));
        add(hx(s * ONE, -s * ONE / 256, 0, s * ONE), -12800, 0, Ok((-12801, 0)));
        // one raw unit of h02 towards zero: below the tie
        add(hx(s * ONE, s * ONE / 256 - 1, 0, s * ONE), 12800, 0, Ok((12800, 0)));
        add(hx(s * ONE, -s * ONE / 256 + 1, 0, s * ONE), -12800, 0, Ok((-12800, 0)));
    }
    // the ties with both coordinates at once: (100.00390625, -100.00390625)
    add([ONE, 0, ONE / 256, 0, ONE, -ONE / 256, 0, 0, ONE], 12800, -12800, Ok((12801, -12801)));
    // the extreme operands (the golden's own cases)
    let m = i32::MIN;
    add([m; 9], i16::MIN, i16::MIN, Ok((128, 128)));
    add([m, m, m, m, m, m, i32::MAX, i32::MAX, i32::MAX], i16::MAX, i16::MAX, Ok((-128, -128)));
    add([0, 0, 1, 0, 0, -1, 0, 0, i32::MAX], i16::MIN, i16::MAX, Ok((0, 0)));
    add([i32::MAX, i32::MAX, i32::MAX, m, m, m, 0, 0, 1], i16::MAX, i16::MAX, Err(Oor));
    add([i32::MAX, i32::MAX, i32::MAX, m, m, m, 0, 0, 1], i16::MIN, i16::MIN, Err(Oor));
    v
}

/// A random homography: a perspective map near the identity (scale,
/// shear, translation up to 150 pixels, perspective terms up to 0.004,
/// sometimes enough for `w' <= 0` in a corner), scaled and rounded by the
/// golden's `quantize_h` [Quantizing 2]; or, one time in five, raw random
/// entries (mostly dropped events).
fn random_h(rng: &mut ChaCha8Rng) -> [i32; 9] {
    if rng.gen_bool(0.2) {
        let mut h = [0i32; 9];
        for v in &mut h {
            *v = match rng.gen_range(0..6) {
                0 => 0,
                1 => rng.gen::<i32>() >> rng.gen_range(0..31),
                _ => rng.gen(),
            };
        }
        return h;
    }
    let mut u = |a: f64, b: f64| rng.gen_range(a..b);
    let h = Matrix3::new(
        u(0.5, 2.0),
        u(-0.3, 0.3),
        u(-150.0, 150.0),
        u(-0.3, 0.3),
        u(0.5, 2.0),
        u(-150.0, 150.0),
        u(-0.004, 0.004),
        u(-0.004, 0.004),
        u(0.5, 2.0),
    );
    quantize_h(&h).expect("a finite, nonzero H").0
}

/// A random event: a random sQ9.7 raw pair, or a pixel-like coordinate
/// rounded by the golden's `quantize_coord` [Quantizing 1].
fn random_xy(rng: &mut ChaCha8Rng) -> (i16, i16) {
    if rng.gen_bool(0.5) {
        (rng.gen(), rng.gen())
    } else {
        let mut c = || quantize_coord(rng.gen_range(-40.0..280.0)).unwrap_or(0);
        (c(), c())
    }
}

/// The boundaries, then `random` events in packets of 1 to 8 sharing an
/// `H'`, with bubbles and stalls at random, then a drain.
fn pe_z0_cycles(random: usize, seed: u64) -> (Vec<Cycle>, [u64; 3]) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut v = pe_z0_edges();
    let mut kinds = [0u64; 3];
    let mut offered = 0;
    let mut h = random_h(&mut rng);
    let mut left = 0;
    while offered < random {
        if left == 0 {
            h = random_h(&mut rng);
            left = rng.gen_range(1..=8);
        }
        let ce = rng.gen_bool(0.9);
        if rng.gen_bool(0.9) {
            let (x, y) = random_xy(&mut rng);
            let c = event(&h, x, y, ce);
            if ce {
                kinds[(0..3).find(|&k| c.result[k] == 1).unwrap()] += 1;
                offered += 1;
                left -= 1;
            }
            v.push(c);
        } else {
            let data = (0..11).map(|k| rng.gen::<u128>() >> if k < 2 { 112 } else { 96 }).collect();
            v.push(Cycle { ce, valid: false, data, result: vec![0; 5] });
        }
    }
    v.extend((0..pe_z0::LATENCY + 2).map(|_| Cycle { ce: true, valid: false, data: vec![0; 11], result: vec![0; 5] }));
    (v, kinds)
}

fn pe_z0_on(engine: Engine, random: usize) {
    let t = Instant::now();
    let td = pe_z0_design();
    let (cycles, kinds) = pe_z0_cycles(random, 0x5e_u64 + random as u64);
    // every outcome well represented: kept, nonpositive_w, canonical_out_of_range
    assert!(kinds.iter().all(|&k| k as usize > random / 50), "outcomes (keep, nonpositive_w, out_of_range): {kinds:?}");
    let (ins, exp) = expected_rows(&cycles, pe_z0::LATENCY, td.outputs.len());
    let n = run_cycles(&td, engine, &format!("{}_{}", td.top(), ins.len()), &ins, &exp);
    assert_eq!(n, ins.len() as u64 * 6);
    eprintln!(
        "PE_Z0 on {engine:?}: {random} random events (keep, nonpositive_w, out_of_range: {kinds:?}), {} cycles, {n} values compared in {:.1?}",
        ins.len(),
        t.elapsed()
    );
}

#[test]
fn pe_z0_agrees_with_the_golden_on_the_dsl_simulator() {
    pe_z0_on(Engine::Dsl, 100_000);
}

#[test]
fn pe_z0_agrees_with_the_golden_on_verilator() {
    pe_z0_on(Engine::Verilator, 100_000);
}

#[test]
fn pe_z0_agrees_with_the_golden_on_icarus() {
    pe_z0_on(Engine::Icarus, 100_000);
}

#[test]
fn pe_z0_maps_its_products_to_dsp48e1() {
    let r = yosys(&pe_z0_design());
    eprintln!(
        "PE_Z0 in Yosys synth_xilinx: {} LUTs, {} FFs, {} DSP48E1, {} CARRY4, logic depth {} ({} LUT levels)",
        r.lut_total, r.ff, r.dsp48e1, r.carry4, r.logic_depth, r.lut_levels
    );
    // six 32 x 16 signed products, two DSP48E1 each; nothing else multiplies
    assert_eq!(r.dsp48e1, 12);
    assert_eq!(r.latches, 0);
    assert_eq!(r.ramb18e1 + r.ramb36e1, 0);
    // the divider: subtractors and multiplexers only
    let d = yosys(&divider_design());
    eprintln!("the divider in Yosys synth_xilinx: {} LUTs, {} FFs, {} DSP48E1, {} CARRY4", d.lut_total, d.ff, d.dsp48e1, d.carry4);
    assert_eq!((d.dsp48e1, d.latches), (0, 0));
}

#[test]
fn pe_z0_on_streams_gives_every_result_once_in_order_on_three_engines() {
    use slamhdl_cosim::{Beat, StreamVectors};
    let td = slamhdl_verify::eventor::pe_z0_stream_design();
    let (cycles, _) = pe_z0_cycles(3000, 77);
    let (mut ins, mut exp) = (vec![], vec![]);
    for c in cycles.iter().filter(|c| c.valid) {
        ins.push(Beat::new(c.data[0] | c.data[1] << 16).with_sideband(c.data[2..].to_vec()));
        let r = &c.result;
        exp.push(Beat::new(r[3] | r[4] << 16 | r[0] << 32 | r[1] << 33 | r[2] << 34));
    }
    let n = ins.len() as u64;
    let v = StreamVectors { inputs: vec![ins], expected: vec![exp], status: vec![], ..Default::default() };
    let o = slamhdl_verify::streams::stream_three_engines(&td, &v, &[(1, 0.0, 0.0), (2, 0.2, 0.3), (3, 0.5, 0.6)]);
    // one event per clock when nothing stalls: the last result LATENCY cycles after the last event
    match &o[0] {
        slamhdl_cosim::StreamOutcome::Pass { first_in: Some(f), last_out: Some(l), .. } => {
            assert_eq!(l - f + 1, n + u64::from(slamhdl_cores::eventor::pe_z0_stream::LATENCY), "{}", o[0]);
        }
        other => panic!("{other}"),
    }
}
