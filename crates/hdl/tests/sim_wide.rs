//! The simulator on values wider than 128 bits: every operator at widths
//! from 129 to 1024, signed and unsigned, against a `num-bigint` reference;
//! wide registers (reset, enable), wide memories (read-first, byte-write
//! enables across the 128-bit limbs), wide constants and the `Bits` API.

use num_bigint::{BigInt, Sign};
use proptest::prelude::*;
use slamhdl_hdl::sim::{Sim, SimError};
use slamhdl_hdl::{mux, Bits, ModuleBuilder, Ty, Val, WriteAccess};

/// The raw bits of `v` as a `width`-bit two's complement value.
fn to_bits(v: &BigInt, width: u32) -> Bits {
    let m = BigInt::from(1) << width;
    let r = ((v % &m) + &m) % &m;
    let (_, limbs) = r.to_u64_digits();
    Bits::from_limbs(width, &limbs)
}

/// The number that `b`'s raw bits encode.
fn to_int(b: &Bits, signed: bool) -> BigInt {
    let u = BigInt::from_slice(
        Sign::Plus,
        &b.limbs().iter().flat_map(|&l| [l as u32, (l >> 32) as u32]).collect::<Vec<_>>(),
    );
    if signed && b.bit(b.width() - 1) {
        u - (BigInt::from(1) << b.width())
    } else {
        u
    }
}

fn random_bits(width: u32, seed: &[u64]) -> Bits {
    Bits::from_limbs(width, seed)
}

/// Builds the operator module for inputs of type `ty` and checks every output
/// against the reference for the given raw inputs.
fn check_ops(ty: Ty, a_raw: &Bits, b_raw: &Bits, amount: u32, sel: bool) {
    let w = ty.width;
    let mut m = ModuleBuilder::new("wide_ops");
    let a = m.input("a", ty);
    let b = m.input("b", ty);
    let n = m.input("n", Ty::u(4));
    let s = m.input("s", Ty::bit());
    let outs: Vec<(&str, Val)> = vec![
        ("add", &a + &b),
        ("sub", &a - &b),
        ("mul", &a * &b),
        ("neg", -&a),
        ("not", !&a),
        ("and", &a & &b),
        ("or", &a | &b),
        ("xor", &a ^ &b),
        ("eq", a.equals(&b)),
        ("ne", a.not_equals(&b)),
        ("lt", a.lt(&b)),
        ("le", a.le(&b)),
        ("gt", a.gt(&b)),
        ("ge", a.ge(&b)),
        ("cat", slamhdl_hdl::value::concat(&[a.clone(), b.clone()])),
        ("lo", a.bits(3, 70)),
        ("mid", a.bits(w / 2, w - w / 2)),
        ("ext", a.extend(Ty::new(ty.signed, w + 200, 0))),
        ("mux", mux(&s, &a, &b)),
        ("all", a.all_ones()),
        ("any", a.any()),
        ("par", a.parity()),
        ("shl", a.shl_var(&n.bits(0, 3))),
        ("shr", a.shr_var(&n)),
        ("max", a.max(&b)),
    ];
    for (name, v) in &outs {
        m.output_val(&format!("y_{name}"), v);
    }
    let design = m.finish().unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Sim::new(&design).unwrap();
    sim.set_bits_by_name("a", a_raw).unwrap();
    sim.set_bits_by_name("b", b_raw).unwrap();
    sim.set_by_name("n", amount as u128).unwrap();
    sim.set_by_name("s", sel as u128).unwrap();
    let (x, y) = (to_int(a_raw, ty.signed), to_int(b_raw, ty.signed));
    let (ua, ub) = (to_int(a_raw, false), to_int(b_raw, false));
    let t = |c: bool| BigInt::from(c as u8);
    let expect: Vec<(&str, BigInt)> = vec![
        ("add", &x + &y),
        ("sub", &x - &y),
        ("mul", &x * &y),
        ("neg", -&x),
        ("not", !&ua),
        ("and", &ua & &ub),
        ("or", &ua | &ub),
        ("xor", &ua ^ &ub),
        ("eq", t(x == y)),
        ("ne", t(x != y)),
        ("lt", t(x < y)),
        ("le", t(x <= y)),
        ("gt", t(x > y)),
        ("ge", t(x >= y)),
        ("cat", (&ua << w) | &ub),
        ("lo", &ua >> 3u32),
        ("mid", &ua >> (w / 2)),
        ("ext", x.clone()),
        ("mux", if sel { x.clone() } else { y.clone() }),
        ("all", t(a_raw.limbs().iter().map(|l| l.count_ones()).sum::<u32>() == w)),
        ("any", t(ua != BigInt::from(0))),
        ("par", t(a_raw.limbs().iter().map(|l| l.count_ones()).sum::<u32>() % 2 == 1)),
        ("shl", &x << (amount & 7)),
        ("shr", num_integer_floor(&x, amount)),
        ("max", if x >= y { x.clone() } else { y.clone() }),
    ];
    for ((name, want), (_, v)) in expect.iter().zip(&outs) {
        let got = sim.get_bits_by_name(&format!("y_{name}")).unwrap();
        assert_eq!(got.width(), v.width(), "{name}");
        assert_eq!(got, to_bits(want, v.width()), "{name} of {ty}: a = {a_raw:?}, b = {b_raw:?}, n = {amount}");
    }
}

/// `floor(x / 2^k)`.
fn num_integer_floor(x: &BigInt, k: u32) -> BigInt {
    let d = BigInt::from(1) << k;
    let q = x / &d;
    if x.sign() == Sign::Minus && &q * &d != *x {
        q - 1
    } else {
        q
    }
}

#[test]
fn edge_values_at_many_widths() {
    for w in [129u32, 200, 256, 600, 1024] {
        for signed in [false, true] {
            let ty = Ty::new(signed, w, 0);
            let all = Bits::from_i128(w, -1);
            let top = {
                let mut b = Bits::zero(w);
                b.set_bit(w - 1, true);
                b
            };
            let one = Bits::from_u128(w, 1);
            let zero = Bits::zero(w);
            for (a, b) in [(&all, &one), (&top, &all), (&zero, &top), (&one, &zero), (&top, &top)] {
                check_ops(ty, a, b, 5, true);
                check_ops(ty, b, a, 15, false);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn random_values(w in prop::sample::select(vec![129u32, 130, 191, 200, 255, 256, 257, 384, 600, 1000]),
                     signed in any::<bool>(),
                     la in prop::collection::vec(any::<u64>(), 16),
                     lb in prop::collection::vec(any::<u64>(), 16),
                     amount in 0u32..16, sel in any::<bool>()) {
        check_ops(Ty::new(signed, w, 0), &random_bits(w, &la), &random_bits(w, &lb), amount, sel);
    }
}

#[test]
fn narrow_and_wide_mix() {
    // 100 x 100 bits: a wide product of narrow operands; a wide value cut
    // back to narrow parts; a comparison of wide values feeding narrow logic.
    let mut m = ModuleBuilder::new("mix");
    let a = m.input("a", Ty::s(100));
    let b = m.input("b", Ty::u(100));
    let p = &a * &b; // s201
    m.output_val("p", &p);
    m.output_val("p_lo", &p.bits(0, 64));
    m.output_val("p_hi", &p.bits(137, 64));
    m.output_val("neg", &p.lt(&Val::sint(8, 0)));
    let design = m.finish().unwrap();
    let mut sim = Sim::new(&design).unwrap();
    let x = BigInt::from(-12345678901234567890123456789i128);
    let y = BigInt::from(987654321098765432109876543u128);
    sim.set_bits_by_name("a", &to_bits(&x, 100)).unwrap();
    sim.set_bits_by_name("b", &to_bits(&y, 100)).unwrap();
    let pw = to_bits(&(&x * &y), 201);
    assert_eq!(sim.get_bits_by_name("p").unwrap(), pw);
    assert_eq!(sim.get_by_name("p_lo").unwrap(), pw.slice(0, 64).low_u128());
    assert_eq!(sim.get_by_name("p_hi").unwrap(), pw.slice(137, 64).low_u128());
    assert_eq!(sim.get_by_name("neg").unwrap(), 1);
    // the u128 accessors refuse a wide port, clearly
    assert!(matches!(sim.get_by_name("p"), Err(SimError::TooWide { width: 201, .. })));
    assert!(matches!(sim.peek("p"), Err(SimError::TooWide { .. })));
}

#[test]
fn wide_constants_registers_and_memories() {
    let mut m = ModuleBuilder::new("seq");
    let d = m.input("d", Ty::u(600));
    let en = m.input("en", Ty::bit());
    let k = Bits::from_hex(600, &format!("a5{}", "0123456789abcdef".repeat(10))[..150]).unwrap();
    let kv = Val::from_bits(&k);
    assert_eq!(kv.width(), 600);
    let r = m.reg("r", Ty::u(600), Some(7));
    m.set_next(&r, &(&d ^ &kv));
    m.set_enable(&r, &en);
    m.output_val("q", &r.q());
    m.output_val("k", &kv);
    m.output_val("m1", &Val::sint(300, -1));
    m.output_val("m5", &Val::constant(Ty::s(200), -5));
    // a memory of 600-bit words with 75 byte lanes
    let mem = m.memory("ram", Ty::u(600), 4);
    let we = m.input("we", Ty::bit());
    let st = m.input("st", Ty::u(75));
    let wa = m.input("wa", Ty::u(2));
    let ra = m.input("ra", Ty::u(2));
    let p =
        m.mem_port(&mem, "w", slamhdl_hdl::ir::PortKind::Write, slamhdl_hdl::ir::DomainId(0), 1, Default::default());
    m.port_write(&p, &wa, WriteAccess { enable: &we, data: &d, strobe: Some(&st) });
    let one = Val::bool(true);
    let q = m.mem_read(&mem, "rd", &one, &ra);
    m.output_val("rq", &q);
    let design = m.finish().unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Sim::new(&design).unwrap();
    assert_eq!(sim.get_bits_by_name("k").unwrap(), k);
    assert_eq!(sim.get_bits_by_name("m1").unwrap(), Bits::from_i128(300, -1));
    assert_eq!(sim.get_bits_by_name("m5").unwrap(), Bits::from_i128(200, -5));
    sim.step(); // reset
    assert_eq!(sim.get_bits_by_name("q").unwrap(), Bits::from_u128(600, 7));
    sim.set_by_name("aresetn", 1).unwrap();
    let dv = Bits::from_i128(600, -3);
    sim.set_bits_by_name("d", &dv).unwrap();
    sim.step(); // no enable
    assert_eq!(sim.get_bits_by_name("q").unwrap(), Bits::from_u128(600, 7));
    sim.set_by_name("en", 1).unwrap();
    sim.step();
    let x = Bits::from_limbs(600, &dv.limbs().iter().zip(k.limbs()).map(|(a, b)| a ^ b).collect::<Vec<_>>());
    assert_eq!(sim.get_bits_by_name("q").unwrap(), x);
    // byte lanes 0, 16 (the second limb) and 74 (the last, partial byte)
    sim.mem_write_bits("ram", 2, &k).unwrap();
    assert_eq!(sim.mem_read_bits("ram", 2).unwrap(), k);
    assert!(matches!(sim.mem_read("ram", 2), Err(SimError::TooWide { .. })));
    sim.set_by_name("we", 1).unwrap();
    sim.set_by_name("wa", 2).unwrap();
    sim.set_by_name("ra", 2).unwrap();
    sim.set_bits_by_name("st", &Bits::from_limbs(75, &[1 | 1 << 16, 1 << 10])).unwrap();
    sim.step();
    // read-first: the old word
    assert_eq!(sim.get_bits_by_name("rq").unwrap(), k);
    sim.set_by_name("we", 0).unwrap();
    sim.step();
    let mut want = k.clone();
    for lane in [0u32, 16, 74] {
        want.insert(8 * lane, &dv.slice(8 * lane, 8));
    }
    assert_eq!(sim.get_bits_by_name("rq").unwrap(), want);
    assert_eq!(sim.mem_read_bits("ram", 2).unwrap(), want);
    // the VCD writes wide values in binary
    let mut vcd = slamhdl_hdl::sim::vcd::Vcd::new(&sim, "seq");
    vcd.sample(&mut sim, 0);
    assert!(vcd.text().contains(&format!("b{} ", want.to_bin())));
}

#[test]
fn widths_are_checked_at_the_source_line() {
    let mut m = ModuleBuilder::new("too_wide");
    let a = m.input("a", Ty::u(4000));
    let line = line!() + 1;
    let p = &a * &a;
    m.output_val("p", &p);
    let e = m.finish().unwrap_err().to_string();
    assert!(e.contains("8000 bits") && e.contains(&format!("sim_wide.rs:{line}")), "{e}");
    // 4096 bits is allowed
    let mut m = ModuleBuilder::new("max_wide");
    let a = m.input("a", Ty::u(4096));
    m.output_val("y", &!&a);
    assert!(m.finish().is_ok());
}
