//! Every operator of the IR against an independent reference computed with
//! i128 arithmetic on the *values* the bits represent (not on the simulator's
//! raw-bit tricks), over random and edge-case widths and values.

#[path = "sim_helpers.rs"]
mod helpers;

use helpers::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_hdl::ir::*;
use slamhdl_hdl::sim::Sim;

// ---------------------------------------------------------------- reference

fn mask(w: u32) -> u128 {
    if w == 128 {
        u128::MAX
    } else {
        (1u128 << w) - 1
    }
}

/// The integer `bits` represents in `ty`, as i128. Exact except for unsigned
/// 128-bit values above `i128::MAX`, which come out congruent modulo 2^128
/// (enough for the modular operations; comparisons treat that case apart).
fn val(bits: u128, ty: BitTy) -> i128 {
    if ty.signed && ty.width < 128 && (bits >> (ty.width - 1)) & 1 == 1 {
        // Negative: value = bits - 2^w (2^127 is i128::MIN: wrapping, exact).
        (bits as i128).wrapping_sub(1i128 << ty.width)
    } else {
        bits as i128
    }
}

/// The `w`-bit pattern of the integer `x` (x modulo 2^w).
fn bits(x: i128, w: u32) -> u128 {
    if w >= 127 {
        (x as u128) & mask(w)
    } else {
        x.rem_euclid(1i128 << w) as u128
    }
}

/// `x op y` exactly when it fits in i128, else modulo 2^128 (which is still
/// exact modulo 2^w for w <= 128).
fn arith(x: i128, y: i128, w: u32, exact: fn(i128, i128) -> Option<i128>, wrap: fn(i128, i128) -> i128) -> u128 {
    match exact(x, y) {
        Some(r) => bits(r, w),
        None => bits(wrap(x, y), w),
    }
}

fn bit(x: u128, i: u32) -> u128 {
    (x >> i) & 1
}

#[allow(clippy::too_many_arguments)]
/// Reference result of `op` on inputs `a`, `b`, `s` of types `ta`, `tb`
/// (and a one-bit `s`) for a node of type `t`.
fn reference(op: &str, extra: u32, t: BitTy, ta: BitTy, tb: BitTy, a: u128, b: u128, s: u128) -> u128 {
    let (x, y) = (val(a, ta), val(b, tb));
    let w = t.width;
    let ord = || -> std::cmp::Ordering {
        if ta.signed {
            x.cmp(&y)
        } else {
            a.cmp(&b)
        }
    };
    match op {
        "not" => (0..w).map(|i| (1 - bit(a, i)) << i).sum(),
        "neg" => arith(0, x, w, i128::checked_sub, i128::wrapping_sub),
        "add" => arith(x, y, w, i128::checked_add, i128::wrapping_add),
        "sub" => arith(x, y, w, i128::checked_sub, i128::wrapping_sub),
        "mul" => arith(x, y, w, i128::checked_mul, i128::wrapping_mul),
        "and" => (0..w).map(|i| (bit(a, i) & bit(b, i)) << i).sum(),
        "or" => (0..w).map(|i| (bit(a, i) | bit(b, i)) << i).sum(),
        "xor" => (0..w).map(|i| (bit(a, i) ^ bit(b, i)) << i).sum(),
        "eq" => (a == b) as u128,
        "ne" => (a != b) as u128,
        "lt" => ord().is_lt() as u128,
        "le" => ord().is_le() as u128,
        "gt" => ord().is_gt() as u128,
        "ge" => ord().is_ge() as u128,
        "rand" => (0..ta.width).all(|i| bit(a, i) == 1) as u128,
        "ror" => (0..ta.width).any(|i| bit(a, i) == 1) as u128,
        "rxor" => (0..ta.width).map(|i| bit(a, i)).sum::<u128>() % 2,
        "slice" => (0..w).map(|i| bit(a, extra + i) << i).sum(),
        // {a, b}: b in the low bits.
        "concat" => {
            (0..tb.width).map(|i| bit(b, i) << i).sum::<u128>()
                + (0..ta.width).map(|i| bit(a, i) << (i + tb.width)).sum::<u128>()
        }
        "ext" => bits(x, w),
        "cast" => a,
        "mux" => {
            if s == 1 {
                a
            } else {
                b
            }
        }
        _ => unreachable!(),
    }
}

// ---------------------------------------------------------------- harness

const OPS: &[&str] = &[
    "not", "neg", "add", "sub", "mul", "and", "or", "xor", "eq", "ne", "lt", "le", "gt", "ge", "rand", "ror", "rxor",
    "slice", "concat", "ext", "cast", "mux",
];

const EDGE_WIDTHS: &[u32] = &[1, 2, 3, 7, 8, 15, 16, 31, 32, 33, 63, 64, 65, 100, 126, 127, 128];

fn width(rng: &mut ChaCha8Rng, max: u32) -> u32 {
    if rng.gen_bool(0.5) {
        let ws: Vec<u32> = EDGE_WIDTHS.iter().copied().filter(|&w| w <= max).collect();
        ws[rng.gen_range(0..ws.len())]
    } else {
        rng.gen_range(1..=max)
    }
}

fn value(rng: &mut ChaCha8Rng, ty: BitTy) -> u128 {
    let m = mask(ty.width);
    let v = match rng.gen_range(0..8) {
        0 => 0,
        1 => 1,
        2 => m,
        3 => 1u128 << (ty.width - 1),       // most negative when signed
        4 => m >> 1,                        // most positive when signed
        5 => (1u128 << (ty.width - 1)) | 1, // most negative + 1
        _ => rng.gen::<u128>(),
    };
    v & m
}

/// One module computing `op`: inputs `a`, `b`, `s`, output `o`.
/// Returns the module, the node types and the slice offset.
fn build(op: &str, rng: &mut ChaCha8Rng) -> (Module, BitTy, BitTy, BitTy, u32) {
    let signed = rng.gen_bool(0.5);
    let mut ta = BitTy { width: width(rng, 128), signed };
    let mut tb = ta;
    let mut t = ta;
    let mut extra = 0;
    match op {
        "mul" => {
            ta.width = width(rng, 127);
            tb.width = width(rng, 128 - ta.width);
            t = BitTy { width: ta.width + tb.width, signed };
        }
        "eq" | "ne" | "lt" | "le" | "gt" | "ge" | "rand" | "ror" | "rxor" => t = BitTy::u(1),
        "slice" => {
            t = BitTy { width: rng.gen_range(1..=ta.width), signed: rng.gen_bool(0.5) };
            extra = rng.gen_range(0..=ta.width - t.width);
        }
        "concat" => {
            ta.width = width(rng, 127);
            tb = BitTy { width: width(rng, 128 - ta.width), signed: rng.gen_bool(0.5) };
            t = BitTy::u(ta.width + tb.width);
        }
        "ext" => {
            t.width = rng.gen_range(ta.width..=128);
        }
        "cast" => t.signed = !signed,
        _ => {}
    }
    let mut mb = MB::comb("op");
    let sa = mb.input("a", ta);
    let sb = mb.input("b", tb);
    let ss = mb.input("s", BitTy::u(1));
    let (a, b, s) = (mb.sig(sa), mb.sig(sb), mb.sig(ss));
    let node = match op {
        "not" => Op::Not(a),
        "neg" => Op::Neg(a),
        "add" => Op::Add(a, b),
        "sub" => Op::Sub(a, b),
        "mul" => Op::Mul(a, b),
        "and" => Op::And(a, b),
        "or" => Op::Or(a, b),
        "xor" => Op::Xor(a, b),
        "eq" => Op::Cmp(CmpOp::Eq, a, b),
        "ne" => Op::Cmp(CmpOp::Ne, a, b),
        "lt" => Op::Cmp(CmpOp::Lt, a, b),
        "le" => Op::Cmp(CmpOp::Le, a, b),
        "gt" => Op::Cmp(CmpOp::Gt, a, b),
        "ge" => Op::Cmp(CmpOp::Ge, a, b),
        "rand" => Op::Reduce(ReduceOp::And, a),
        "ror" => Op::Reduce(ReduceOp::Or, a),
        "rxor" => Op::Reduce(ReduceOp::Xor, a),
        "slice" => Op::Slice(a, extra),
        "concat" => Op::Concat(vec![a, b]),
        "ext" => Op::Ext(a),
        "cast" => Op::Cast(a),
        "mux" => Op::Mux(s, a, b),
        _ => unreachable!(),
    };
    let e = mb.e(node, t);
    mb.out("o", e);
    (mb.finish(), t, ta, tb, extra)
}

#[test]
fn every_op_matches_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed);
    for op in OPS {
        for _trial in 0..150 {
            let (m, t, ta, tb, extra) = build(op, &mut rng);
            let d = design(vec![m]);
            let mut sim = Sim::new(&d).unwrap_or_else(|e| panic!("{op}: {e}"));
            let (pa, pb, ps, po) =
                (sim.port("a").unwrap(), sim.port("b").unwrap(), sim.port("s").unwrap(), sim.port("o").unwrap());
            for _ in 0..40 {
                let (a, b, s) = (value(&mut rng, ta), value(&mut rng, tb), rng.gen_range(0..2u128));
                sim.set(pa, a);
                sim.set(pb, b);
                sim.set(ps, s);
                let got = sim.get(po);
                let want = reference(op, extra, t, ta, tb, a, b, s);
                assert_eq!(
                    got, want,
                    "{op}: node {t:?}, a = {a:#x} ({ta:?}), b = {b:#x} ({tb:?}), s = {s}, lo = {extra}"
                );
                assert_eq!(got & !mask(t.width), 0, "{op}: result not masked");
                // get_signed agrees with the reference reading of the bits.
                assert_eq!(sim.get_signed(po), if t.signed { val(got, t) } else { got as i128 });
            }
        }
    }
}

#[test]
fn hand_picked_cases() {
    // s8 -128 * s8 -128 = 16384 in s16.
    let mut mb = MB::comb("m");
    let a = mb.input("a", BitTy::s(8));
    let b = mb.input("b", BitTy::s(8));
    let (ea, eb) = (mb.sig(a), mb.sig(b));
    let p = mb.e(Op::Mul(ea, eb), BitTy::s(16));
    mb.out("p", p);
    // u128 max + 1 wraps to 0.
    let c = mb.input("c", BitTy::u(128));
    let ec = mb.sig(c);
    let one = mb.k(1, BitTy::u(128));
    let sum = mb.bin(Op::Add, ec, one);
    mb.out("sum", sum);
    // s4 -1 sign-extends to s12 0xfff; u4 0xf zero-extends to 0x00f.
    let n = mb.input("n", BitTy::s(4));
    let en = mb.sig(n);
    let x = mb.e(Op::Ext(en), BitTy::s(12));
    mb.out("sx", x);
    let un = mb.e(Op::Cast(en), BitTy::u(4));
    let zx = mb.e(Op::Ext(un), BitTy::u(12));
    mb.out("zx", zx);
    // Signed compare: -1 < 1 but 0xff > 0x01 unsigned.
    let lt_s = mb.cmp(CmpOp::Lt, ea, eb);
    mb.out("lt_s", lt_s);
    let ua = mb.e(Op::Cast(ea), BitTy::u(8));
    let ub = mb.e(Op::Cast(eb), BitTy::u(8));
    let lt_u = mb.cmp(CmpOp::Lt, ua, ub);
    mb.out("lt_u", lt_u);
    // Concat of three parts, msb first.
    let k1 = mb.k(0b1, BitTy::u(1));
    let k2 = mb.k(0b10, BitTy::u(2));
    let cat = mb.e(Op::Concat(vec![k1, un, k2]), BitTy::u(7));
    mb.out("cat", cat);
    let d = design(vec![mb.finish()]);
    let mut sim = Sim::new(&d).unwrap();
    sim.set_by_name("a", (-128i128) as u128).unwrap();
    sim.set_by_name("b", (-128i128) as u128).unwrap();
    assert_eq!(sim.get_by_name("p").unwrap(), 16384);
    sim.set_by_name("c", u128::MAX).unwrap();
    assert_eq!(sim.get_by_name("sum").unwrap(), 0);
    sim.set_by_name("n", 0xf).unwrap();
    assert_eq!(sim.get_by_name("sx").unwrap(), 0xfff);
    assert_eq!(sim.peek_signed("sx").unwrap(), -1);
    assert_eq!(sim.get_by_name("zx").unwrap(), 0x00f);
    sim.set_by_name("a", (-1i128) as u128).unwrap();
    sim.set_by_name("b", 1).unwrap();
    assert_eq!(sim.get_by_name("lt_s").unwrap(), 1);
    assert_eq!(sim.get_by_name("lt_u").unwrap(), 0);
    assert_eq!(sim.get_by_name("cat").unwrap(), 0b111_1110, "{{1, 1111, 10}}");
    // set masks to the port width.
    sim.set_by_name("n", 0x1234).unwrap();
    assert_eq!(sim.peek("n").unwrap(), 0x4);
}

/// Many random operators sharing inputs in one module: exercises scheduling
/// of a deeper graph, against the same reference evaluated node by node.
#[test]
fn random_expression_graphs() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..30 {
        let mut mb = MB::comb("g");
        let mut nodes: Vec<ExprId> = Vec::new();
        let mut inputs = Vec::new();
        for i in 0..4 {
            let ty = BitTy { width: width(&mut rng, 40), signed: rng.gen_bool(0.5) };
            let s = mb.input(&format!("i{i}"), ty);
            inputs.push((s, ty));
            nodes.push(mb.sig(s));
        }
        // Reference values per node, filled as the graph grows.
        let vals: Vec<u128> = inputs.iter().map(|&(_, ty)| value(&mut rng, ty)).collect();
        let mut ref_vals = vals.clone();
        for _ in 0..120 {
            let a = nodes[rng.gen_range(0..nodes.len())];
            let b = nodes[rng.gen_range(0..nodes.len())];
            let (ta, tb) = (mb.ty(a), mb.ty(b));
            let (va, vb) = (
                ref_vals[nodes.iter().position(|&n| n == a).unwrap()],
                ref_vals[nodes.iter().position(|&n| n == b).unwrap()],
            );
            // Adapt b to a's type with slice/ext/cast so that binary ops are legal.
            let (b2, vb2) = if tb == ta {
                (b, vb)
            } else {
                let mut cur = b;
                let mut v = vb;
                let mut t = tb;
                if t.width > ta.width {
                    cur = mb.e(Op::Slice(cur, 0), BitTy { width: ta.width, signed: t.signed });
                    v &= mask(ta.width);
                    t.width = ta.width;
                } else if t.width < ta.width {
                    let nt = BitTy { width: ta.width, signed: t.signed };
                    cur = mb.e(Op::Ext(cur), nt);
                    v = bits(val(v, t), ta.width);
                    t = nt;
                }
                if t.signed != ta.signed {
                    cur = mb.e(Op::Cast(cur), ta);
                }
                (cur, v)
            };
            let op = ["add", "sub", "and", "or", "xor", "mul", "lt", "ge", "mux", "not", "neg"][rng.gen_range(0..11)];
            let (node, t) = match op {
                "add" => (Op::Add(a, b2), ta),
                "sub" => (Op::Sub(a, b2), ta),
                "and" => (Op::And(a, b2), ta),
                "or" => (Op::Or(a, b2), ta),
                "xor" => (Op::Xor(a, b2), ta),
                "not" => (Op::Not(a), ta),
                "neg" => (Op::Neg(a), ta),
                "lt" => (Op::Cmp(CmpOp::Lt, a, b2), BitTy::u(1)),
                "ge" => (Op::Cmp(CmpOp::Ge, a, b2), BitTy::u(1)),
                "mul" => {
                    if ta.width * 2 > 128 {
                        (Op::Add(a, b2), ta)
                    } else {
                        (Op::Mul(a, b2), BitTy { width: ta.width * 2, signed: ta.signed })
                    }
                }
                "mux" => {
                    let sel = mb.e(Op::Slice(b, 0), BitTy::u(1));
                    let e = mb.mux(sel, a, b2);
                    nodes.push(e);
                    ref_vals.push(if vb & 1 == 1 { va } else { vb2 });
                    continue;
                }
                _ => unreachable!(),
            };
            let opname = match &node {
                Op::Add(..) => "add",
                Op::Mul(..) => "mul",
                _ => op,
            };
            let e = mb.e(node, t);
            nodes.push(e);
            ref_vals.push(reference(opname, 0, t, ta, ta, va, vb2, 0));
        }
        let outs: Vec<(String, usize)> = (4..nodes.len()).step_by(7).map(|i| (format!("o{i}"), i)).collect();
        for (name, i) in &outs {
            mb.out(name, nodes[*i]);
        }
        let d = design(vec![mb.finish()]);
        let mut sim = Sim::new(&d).unwrap();
        for (i, &(s, _)) in inputs.iter().enumerate() {
            let name = d.top().signal(s).name.clone();
            sim.set_by_name(&name, vals[i]).unwrap();
        }
        for (name, i) in &outs {
            assert_eq!(sim.get_by_name(name).unwrap(), ref_vals[*i], "{name}");
        }
    }
}
