//! The DSL simulator and Verilator agree on a randomized test covering every
//! operator and every rounding and overflow mode, negative values included;
//! and every `quantize` result equals the independent reference of
//! `slamhdl_golden::fixed`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_cosim::{build, test_cache_root, run_cycle, CycleOutcome, CycleSpec, CycleVectors, Harness, ScalarPort, Word};
use slamhdl_golden::fixed;
use slamhdl_hdl::sim::Sim;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::verilog::{emit_design, EmitOptions};
use slamhdl_hdl::{mux, ModuleBuilder, Overflow, Round, Ty, Val};
use slamhdl_verify::scratch;

struct Q {
    port: String,
    src: String,
    from: Ty,
    to: Ty,
    round: Round,
    ovf: Overflow,
}

fn golden_round(r: Round) -> fixed::Round {
    match r {
        Round::Floor => fixed::Round::Floor,
        Round::TowardZero => fixed::Round::TowardZero,
        Round::HalfUp => fixed::Round::HalfUp,
        Round::HalfAwayFromZero => fixed::Round::HalfAwayFromZero,
        Round::HalfEven => fixed::Round::HalfEven,
    }
}

fn golden_ovf(o: Overflow) -> fixed::Overflow {
    match o {
        Overflow::Wrap => fixed::Overflow::Wrap,
        Overflow::Saturate => fixed::Overflow::Saturate,
    }
}

fn to_signed(raw: u128, ty: Ty) -> i128 {
    if ty.signed && ty.width < 128 && (raw >> (ty.width - 1)) & 1 == 1 {
        (raw | !((1u128 << ty.width) - 1)) as i128
    } else {
        raw as i128
    }
}

fn design() -> (slamhdl_hdl::ir::Design, Vec<(String, Ty)>, Vec<Q>) {
    let mut m = ModuleBuilder::new("ops_top");
    let inputs: Vec<(String, Ty)> = vec![
        ("a".into(), Ty::u(8)),
        ("b".into(), Ty::s(8)),
        ("c".into(), Ty::sq(4, 4)),
        ("d".into(), Ty::uq(3, 5)),
        ("e".into(), Ty::s(16)),
        ("f".into(), Ty::bit()),
        ("g".into(), Ty::sq(11, 21)),
        ("h".into(), Ty::sq(9, 7)),
        ("k".into(), Ty::u(70)),
        ("l".into(), Ty::s(67)),
    ];
    let v: Vec<Val> = inputs.iter().map(|(n, t)| m.input(n, *t)).collect();
    let (a, b, c, d, e, f, g, h, k, l) = (&v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9]);
    // arithmetic, widening
    m.output_val("add_us", &(a + b));
    m.output_val("sub_uu", &(a - a.bits(1, 7)));
    m.output_val("sub_ss", &(b - &e.bits(0, 8).as_signed()));
    m.output_val("add_fix", &(c + d));
    m.output_val("sub_fix", &(d - c));
    m.output_val("mul_uu", &(a * a.bits(0, 5)));
    m.output_val("mul_ss", &(b * e));
    m.output_val("mul_us", &(a * b));
    m.output_val("mul_q", &(g * h));
    m.output_val("mul_wide", &(k.bits(0, 64) * a));
    m.output_val("neg_u", &(-a));
    m.output_val("neg_s", &(-b));
    m.output_val("add_wide", &(k + l));
    m.output_val("sub_wide", &(l - k));
    // bitwise and reductions
    m.output_val("bit_and", &(a & &b.as_unsigned()));
    m.output_val("bit_or", &(a | &b.as_unsigned()));
    m.output_val("bit_xor", &(k ^ &l.bits(0, 67).extend(Ty::u(70))));
    m.output_val("bit_not", &!e);
    m.output_val("red_and", &a.all_ones());
    m.output_val("red_or", &b.any());
    m.output_val("red_xor", &k.parity());
    m.output_val("is_zero", &e.is_zero());
    // comparisons, signed and unsigned and fixed-point
    for (n, x) in [
        ("lt", a.lt(b)),
        ("le", b.le(e)),
        ("gt", c.gt(d)),
        ("ge", g.ge(h)),
        ("eq", a.equals(&b.as_unsigned())),
        ("ne", c.not_equals(d)),
        ("lt_wide", l.lt(k)),
    ] {
        m.output_val(n, &x);
    }
    // bits, concatenation, shifts, mux, max/min
    m.output_val("slice", &e.bits(3, 9));
    m.output_val("bit_66", &l.bit(66));
    m.output_val("cat", &concat(&[f.clone(), a.clone(), b.as_unsigned(), k.bits(60, 10)]));
    m.output_val("shl", &b.shl(5));
    m.output_val("div", &b.div_pow2(11));
    m.output_val("mux", &mux(f, a, b));
    m.output_val("mux_fix", &mux(&a.bit(0), c, d));
    m.output_val("max", &b.max(e));
    m.output_val("min", &c.min(d));
    m.output_val("ext", &b.extend(Ty::s(20)));
    m.output_val("ext_fix", &c.extend(Ty::sq(9, 9)));
    // registers: enable, reset, feedback
    let acc = m.reg("acc", Ty::s(20), Some(-3));
    m.set_next(&acc, &(&acc.q() + b).quantize(Ty::s(20), Round::Floor, Overflow::Wrap));
    m.set_enable(&acc, f);
    m.output_val("acc_q", &acc.q());
    let r2 = m.register("delayed", &(c * d), None, None);
    m.output_val("delayed_q", &r2);
    // memory: read-first when reading the address being written
    let mem = m.memory("ram", Ty::u(12), 6);
    m.mem_write(&mem, &a.bit(7), &a.bits(0, 3), &e.bits(0, 12));
    let rd = m.mem_read(&mem, "ram_q", &b.bit(7), &b.bits(0, 3));
    m.output_val("ram_out", &rd);
    let rom = m.rom("coeffs", Ty::s(9), &[-256, 255, 0, 17, -1]);
    let rq = m.mem_read(&rom, "table_q", &Val::bool(true), &a.bits(0, 3));
    m.output_val("rom_out", &rq);

    // every rounding and overflow mode on several conversions
    let gh = g * h; // sQ20.28, 48 bits
    let sources: Vec<(&str, Val)> = vec![
        ("c", c.clone()),
        ("d", d.clone()),
        ("b", b.clone()),
        ("e_q", e.div_pow2(5)),
        ("gh", gh.clone()),
        ("h", h.clone()),
    ];
    let targets = [
        Ty::s(4),
        Ty::u(3),
        Ty::sq(3, 2),
        Ty::uq(2, 1),
        Ty::sq(2, 0),
        Ty::sq(9, 7),
        Ty::sq(11, 21),
        Ty::s(1),
        Ty::u(1),
        Ty::sq(40, 9),
    ];
    let mut qs = vec![];
    for (sn, s) in &sources {
        for (ti, t) in targets.iter().enumerate() {
            for r in Round::ALL {
                for o in Overflow::ALL {
                    let port = format!("q_{sn}_{ti}_{r:?}_{o:?}").to_lowercase();
                    m.output_val(&port, &s.quantize(*t, r, o));
                    qs.push(Q { port, src: sn.to_string(), from: s.ty(), to: *t, round: r, ovf: o });
                }
            }
        }
    }
    (m.finish().unwrap_or_else(|e| panic!("{e}")), inputs, qs)
}

fn random_value(rng: &mut ChaCha8Rng, w: u32) -> u128 {
    let mask = if w == 128 { u128::MAX } else { (1u128 << w) - 1 };
    mask & match rng.gen_range(0..8) {
        0 => 0,
        1 => mask,
        2 => 1u128 << (w - 1),       // most negative
        3 => mask >> 1,              // most positive
        4 => rng.gen_range(0..4),    // small
        5 => mask.wrapping_sub(rng.gen_range(0..4)) & mask, // small negative
        _ => rng.gen::<u128>(),
    }
}

#[test]
fn dsl_simulator_and_verilator_agree_on_every_operator_and_mode() {
    let (design, inputs, qs) = design();
    let top = design.top().clone();
    let mut sim = Sim::new(&design).unwrap();
    let in_ports: Vec<_> = inputs.iter().map(|(n, _)| sim.port(n).unwrap()).collect();
    let out_names: Vec<(String, u32)> = top
        .outputs()
        .map(|p| (top.signal(p).name.clone(), top.signal(p).ty.width))
        .collect();
    let out_ports: Vec<_> = out_names.iter().map(|(n, _)| sim.port(n).unwrap()).collect();
    let reset = sim.port("aresetn").unwrap();

    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let cycles = 3000;
    let mut vin = vec![];
    let mut vexp = vec![];
    // reset as the harness does: inputs 0, two cycles
    for p in &in_ports {
        sim.set(*p, 0);
    }
    sim.set(reset, 0);
    sim.step();
    sim.step();
    sim.set(reset, 1);
    let mut checked = 0u64;
    for _ in 0..cycles {
        let row: Vec<u128> = inputs.iter().map(|(_, t)| random_value(&mut rng, t.width)).collect();
        for (p, v) in in_ports.iter().zip(&row) {
            sim.set(*p, *v);
        }
        let outs: Vec<u128> = out_ports.iter().map(|p| sim.get(*p)).collect();
        // quantize against the independent reference
        for q in &qs {
            let src_raw = match q.src.as_str() {
                "c" => to_signed(row[2], q.from),
                "d" => row[3] as i128,
                "b" => to_signed(row[1], q.from),
                "e_q" => to_signed(row[4], Ty::s(16)),
                "gh" => to_signed(row[6], Ty::s(32)) * to_signed(row[7], Ty::s(16)),
                "h" => to_signed(row[7], q.from),
                other => unreachable!("{other}"),
            };
            let want = fixed::quantize(
                src_raw,
                q.from.frac,
                q.to.signed,
                q.to.width,
                q.to.frac,
                golden_round(q.round),
                golden_ovf(q.ovf),
            );
            let i = out_names.iter().position(|(n, _)| *n == q.port).unwrap();
            let got = to_signed(outs[i], q.to);
            assert_eq!(got, want, "{}: source raw {src_raw} ({}) to {}", q.port, q.from, q.to);
            checked += 1;
        }
        vin.push(row);
        vexp.push(outs);
        sim.step();
    }
    assert!(checked > 100_000);

    // the same vectors through Verilator
    let dir = scratch("dsl_ops");
    let files = emit_design(&design, &EmitOptions { generator: "test".into(), config_name: "ops".into(), config_hash: "0".into() });
    let mut paths = vec![];
    for f in &files {
        let p = dir.join(&f.name);
        std::fs::write(&p, &f.text).unwrap();
        paths.push(p);
    }
    let mut spec = CycleSpec::new("ops_top");
    spec.inputs = inputs.iter().map(|(n, t)| ScalarPort::new(n, t.width)).collect();
    spec.outputs = out_names.iter().map(|(n, w)| ScalarPort::new(n, *w)).collect();
    let exe = build(&Harness::Cycle(spec.clone()), &paths, &test_cache_root()).unwrap_or_else(|e| panic!("{e}"));
    let vdir = dir.join("vectors");
    let words = |rows: Vec<Vec<u128>>| rows.into_iter().map(|r| r.into_iter().map(Word::from).collect()).collect();
    CycleVectors { inputs: words(vin), expected: words(vexp) }.write_dir(&spec, &vdir).unwrap();
    let out = run_cycle(&exe, &vdir, Some(&dir.join("fail.fst"))).unwrap();
    assert!(matches!(out, CycleOutcome::Pass { .. }), "{out:?}");
}
