//! Values wider than 128 bits on the three engines (the DSL simulator,
//! Verilator and Icarus), against `num-bigint` references written here:
//! every operator at 129, 200, 600 and 1024 bits, signed and unsigned, on
//! the per-cycle bench; a 600-bit field through a skid buffer on the stream
//! bench (random idle cycles and back-pressure, several seeds, bit-exact);
//! a 128-bit descriptor with its x/y coordinates in one 147-bit beat
//! through a skid buffer; and a control script setting, checking and
//! sampling a 300-bit control register (and a 301-bit status) beside a
//! stream.

use num_bigint::{BigInt, Sign};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::StreamOutcome;
use slamhdl_cosim::{Beat, StreamVectors, Word};
use slamhdl_hdl::Bits;
use slamhdl_verify::control_bench::control_three_engines;
use slamhdl_verify::dsl::three_engines_bits;
use slamhdl_verify::streams::stream_three_engines;
use slamhdl_verify::wide::{
    descriptor_skid_design, wide_constant, wide_control_design, wide_ops_design, wide_skid_design, DESCRIPTOR_FIELDS,
    NAMED_VALUE, WIDE_CONTROL_PORTS, WIDE_FIELD, WIDE_OPS, WIDE_OP_WIDTHS,
};
use std::collections::BTreeMap;

/// Idle and back-pressure settings of the stream-bench runs: none, light,
/// heavy, and a nearly stuck output.
const RUNS: [(u64, f64, f64); 4] = [(1, 0.0, 0.0), (2, 0.3, 0.3), (3, 0.6, 0.7), (4, 0.05, 0.95)];

/// The raw bits of `v` as a `width`-bit two's complement value.
fn to_bits(v: &BigInt, width: u32) -> Bits {
    let m = BigInt::from(1) << width;
    let r = ((v % &m) + &m) % &m;
    Bits::from_limbs(width, &r.to_u64_digits().1)
}

/// The number that `b`'s raw bits encode.
fn to_int(b: &Bits, signed: bool) -> BigInt {
    let digits: Vec<u32> = b.limbs().iter().flat_map(|&l| [l as u32, (l >> 32) as u32]).collect();
    let u = BigInt::from_slice(Sign::Plus, &digits);
    if signed && b.bit(b.width() - 1) {
        u - (BigInt::from(1) << b.width())
    } else {
        u
    }
}

/// A random `w`-bit value, often an edge case (0, all ones, the sign bit
/// alone, one bit, small, the top half only).
fn random_bits(rng: &mut ChaCha8Rng, w: u32) -> Bits {
    let limbs: Vec<u64> = (0..w.div_ceil(64)).map(|_| rng.gen()).collect();
    let mut b = Bits::from_limbs(w, &limbs);
    match rng.gen_range(0..8) {
        0 => Bits::zero(w),
        1 => Bits::from_i128(w, -1),
        2 | 3 => {
            let mut z = Bits::zero(w);
            z.set_bit(if rng.gen_bool(0.5) { w - 1 } else { rng.gen_range(0..w) }, true);
            z
        }
        4 => Bits::from_u128(w, rng.gen_range(0..4)),
        5 => {
            for i in 0..w / 2 {
                b.set_bit(i, false);
            }
            b
        }
        _ => b,
    }
}

/// `floor(x / 2^k)`.
fn floor_shr(x: &BigInt, k: u32) -> BigInt {
    let d = BigInt::from(1) << k;
    let q = x / &d;
    if x.sign() == Sign::Minus && &q * &d != *x {
        q - 1
    } else {
        q
    }
}

#[test]
fn wide_operators_match_the_reference_on_three_engines() {
    for signed in [false, true] {
        let td = wide_ops_design(signed);
        let t = if signed { "s" } else { "u" };
        let widths: BTreeMap<String, u32> = td.outputs.iter().cloned().collect();
        let mut rng = ChaCha8Rng::seed_from_u64(0x3de + signed as u64);
        let rows: Vec<BTreeMap<String, Bits>> = (0..40)
            .map(|_| {
                let mut r = BTreeMap::new();
                r.insert("s".to_string(), Bits::from_u128(1, rng.gen_range(0..2)));
                r.insert("n".to_string(), Bits::from_u128(4, rng.gen_range(0..16)));
                for w in WIDE_OP_WIDTHS {
                    let a = random_bits(&mut rng, w);
                    // b is sometimes a itself (equal operands)
                    let b = if rng.gen_bool(0.15) { a.clone() } else { random_bits(&mut rng, w) };
                    r.insert(format!("a_{t}{w}"), a);
                    r.insert(format!("b_{t}{w}"), b);
                }
                r
            })
            .collect();
        let compared = three_engines_bits(&td, &rows, |row| {
            let mut out = BTreeMap::new();
            let sel = row["s"].bit(0);
            let n = row["n"].low_u128() as u32;
            for w in WIDE_OP_WIDTHS {
                let (ra, rb) = (&row[&format!("a_{t}{w}")], &row[&format!("b_{t}{w}")]);
                let (a, b) = (to_int(ra, signed), to_int(rb, signed));
                let (ua, ub) = (to_int(ra, false), to_int(rb, false));
                let bit = |c: bool| BigInt::from(c as u8);
                let values = [
                    &a + &b,
                    &a - &b,
                    &a * &b,
                    -&a,
                    &ua ^ &ub,
                    bit(a < b),
                    bit(a >= b),
                    bit(a == b),
                    (&ua << w) | &ub,
                    &ua >> (w / 2),
                    a.clone(),
                    if sel { a.clone() } else { b.clone() },
                    &a << (n & 7),
                    floor_shr(&a, n),
                    &ua ^ to_int(&wide_constant(w), false),
                    &ua ^ BigInt::from(NAMED_VALUE),
                    &a - 5,
                ];
                for (op, v) in WIDE_OPS.iter().zip(values) {
                    let name = format!("{op}_{t}{w}");
                    out.insert(name.clone(), to_bits(&v, widths[&name]));
                }
            }
            out
        });
        assert_eq!(compared, 40 * (WIDE_OP_WIDTHS.len() * WIDE_OPS.len()) as u64);
    }
}

/// A beat's `tdata` of raw field values, the first at bit 0.
fn pack(fields: &[(&Bits, u32)]) -> Word {
    let total = fields.iter().map(|f| f.1).sum();
    let mut t = Bits::zero(total);
    let mut lsb = 0;
    for &(v, w) in fields {
        t.insert(lsb, &v.resized(w));
        lsb += w;
    }
    Word::from_bits(&t)
}

#[test]
fn a_600_bit_field_passes_through_a_skid_buffer_bit_exactly_on_three_engines() {
    let td = wide_skid_design();
    assert_eq!(td.inputs.iter().find(|(n, _)| n == "s_axis_in_tdata").map(|p| p.1), Some(WIDE_FIELD.1));
    let mut rng = ChaCha8Rng::seed_from_u64(600);
    let n = 300;
    let beats: Vec<Beat> = (0..n)
        .map(|_| {
            let v = random_bits(&mut rng, WIDE_FIELD.1);
            Beat::from_word(Word::from_bits(&v)).with_tuser(rng.gen_bool(0.3)).with_tlast(rng.gen_bool(0.2))
        })
        .collect();
    assert!(beats.iter().any(|b| b.tdata.bit(599)) && beats.iter().any(|b| b.tdata.bit_len() > 512));
    let v = StreamVectors { inputs: vec![beats.clone()], expected: vec![beats], ..Default::default() };
    let o = stream_three_engines(&td, &v, &RUNS);
    assert_eq!(o.len(), RUNS.len());
}

#[test]
fn a_128_bit_descriptor_with_its_coordinates_passes_through_a_skid_buffer_on_three_engines() {
    let td = descriptor_skid_design();
    // 147 bits of fields in a tdata of whole bytes
    let total: u32 = DESCRIPTOR_FIELDS.iter().map(|f| f.1).sum();
    assert_eq!(total, 147);
    assert_eq!(td.inputs.iter().find(|(n, _)| n == "s_axis_in_tdata").map(|p| p.1), Some(152));
    let mut rng = ChaCha8Rng::seed_from_u64(147);
    let n = 300;
    let beats: Vec<Beat> = (0..n)
        .map(|i| {
            let desc = random_bits(&mut rng, 128);
            let (x, y) = (Bits::from_u128(10, rng.gen_range(0..640)), Bits::from_u128(9, rng.gen_range(0..480)));
            Beat::from_word(pack(&[(&desc, 128), (&x, 10), (&y, 9)])).with_tlast(i % 16 == 15)
        })
        .collect();
    let v = StreamVectors { inputs: vec![beats.clone()], expected: vec![beats], ..Default::default() };
    stream_three_engines(&td, &v, &RUNS);
}

#[test]
fn a_300_bit_control_register_is_set_checked_and_sampled_on_three_engines() {
    let td = wide_control_design();
    let spec =
        slamhdl_gen::tb_spec(td.design.top()).with_control(&WIDE_CONTROL_PORTS).expect("the control ports exist");
    let mut rng = ChaCha8Rng::seed_from_u64(300);
    let key = random_bits(&mut rng, 300);
    let key = if key.to_u128().is_some() { Bits::from_i128(300, -5) } else { key };
    let k = Word::from_bits(&key);
    let next = Word::from_bits(&to_bits(&(to_int(&key, false) + 1), 301));
    let beats: Vec<Beat> = (0..40u128).map(|i| Beat::new(i * 5 % 256).with_tlast(i % 8 == 7)).collect();
    let script = |expect: Word| {
        ControlScript::new(vec![
            Step::Set { port: "key".into(), value: k.clone() },
            Step::set("load", 1),
            Step::wait(1),
            Step::set("load", 0),
            Step::Expect { port: "key_q".into(), value: expect },
            Step::sample("key_q"),
            Step::out_beats("m_axis_y", 20),
            Step::sample("key_next"),
        ])
    };
    let v = StreamVectors {
        inputs: vec![beats.clone()],
        expected: vec![beats.clone()],
        status: vec![next.clone()],
        control: script(k.clone()),
        ..Default::default()
    };
    for run in [(1, 0.0, 0.0), (2, 0.3, 0.4)] {
        let [sim, ver, ica] = control_three_engines(&td, &spec, &v, run);
        assert!(ver.0.is_pass(), "{run:?}: Verilator: {}", ver.0);
        assert_eq!(sim, ver, "{run:?}: the DSL simulator and Verilator disagree");
        assert_eq!(ica, ver, "{run:?}: Icarus and Verilator disagree");
        assert_eq!(ver.1, vec![(5, k.clone()), (7, next.clone())], "{run:?}");
    }
    // a wrong wide expectation fails alike on the three engines, the values in full
    let mut wrong_key = k.clone();
    wrong_key ^= 1;
    let bad = StreamVectors { control: script(wrong_key.clone()), ..v };
    let [sim, ver, ica] = control_three_engines(&td, &spec, &bad, (3, 0.0, 0.0));
    match &ver.0 {
        StreamOutcome::ControlMismatch { step: 4, expected, got, .. } => {
            assert_eq!((expected, got), (&wrong_key, &k));
        }
        other => panic!("expected a control mismatch, got {other}"),
    }
    assert_eq!(sim.0, ver.0);
    assert_eq!(ica.0, ver.0);
    // every digit of Icarus's line is known (no X from a value wider than
    // its report)
    let dir = slamhdl_verify::scratch("wide_ctl_icarus_line");
    let files = slamhdl_verify::dsl::write_rtl(&td.design, &dir);
    let paths: Vec<std::path::PathBuf> = files.iter().map(|f| dir.join(f)).collect();
    let o = slamhdl_cosim::dslsim::RunOptions { seed: 3, max_cycles: 100_000, ..Default::default() };
    let r = slamhdl_cosim::icarus::run_stream_with(&paths, &spec, &bad, &dir.join("icarus"), &o).unwrap();
    assert!(!r.unknown, "{}", r.line);
}
