//! Variable shifts, leading/trailing-zero counts and priority encoders: the
//! DSL simulator agrees with a plain-Rust reference (`checked_shl`,
//! `checked_shr`, `i128 >>`, `u128::leading_zeros`, `trailing_zeros`) on
//! thousands of random cycles, and Verilator and Icarus agree with the
//! simulator on the same vectors. Under Yosys `synth_xilinx` the barrel
//! shifters cost what Verilog's own shift operators cost (LUTs within 10 %,
//! at most one more level of logic).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_verify::dsl::{count_design, random_value, shift_design, three_engines, COUNT_WIDTHS};
use std::collections::BTreeMap;

fn mask(w: u32) -> u128 {
    if w == 128 {
        u128::MAX
    } else {
        (1u128 << w) - 1
    }
}

/// Two's-complement value of the low `w` bits.
fn sext(v: u128, w: u32) -> i128 {
    if w < 128 && (v >> (w - 1)) & 1 == 1 {
        (v | !mask(w)) as i128
    } else {
        v as i128
    }
}

fn rows(widths: &[(String, u32)], n: usize, seed: u64) -> Vec<BTreeMap<String, u128>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            widths
                .iter()
                .map(|(name, w)| {
                    // amounts: uniformly over their range, so every stage is exercised
                    let v = if name.starts_with('n') { rng.gen::<u128>() & mask(*w) } else { random_value(&mut rng, *w) };
                    (name.clone(), v)
                })
                .collect()
        })
        .collect()
}

#[test]
fn variable_shifts_agree_with_the_reference_on_three_engines() {
    let td = shift_design();
    let stimulus = rows(&td.inputs, 4000, 7);
    let compared = three_engines(&td, &stimulus, |r| {
        let (a, sa, fq, b, w, x1) = (r["a"], r["sa"], r["fq"], r["b"], r["w"], r["x1"]);
        let (n1, n3, n5, n7) = (r["n1"] as u32, r["n3"] as u32, r["n5"] as u32, r["n7"] as u32);
        let shl = |v: u128, n: u32, width: u32| v.checked_shl(n).unwrap_or(0) & mask(width);
        let ashr = |v: u128, w_in: u32, n: u32| (sext(v, w_in) >> n.min(127)) as u128 & mask(w_in);
        let mut o = BTreeMap::new();
        let mut put = |k: &str, v: u128| {
            o.insert(k.to_string(), v);
        };
        // exact left shifts: 2^k - 1 more bits
        put("shl_u", shl(a, n3, 13 + 7));
        put("shl_s", shl(sext(sa, 13) as u128, n3, 13 + 7));
        put("shl_q", shl(sext(fq, 8) as u128, n1, 8 + 1));
        put("shl_1", shl(x1, n3, 1 + 7));
        // the low bits of a left shift
        put("shlb_u", shl(a, n5, 13));
        put("shlb_narrow", shl(a, n3, 5));
        put("shlb_s", shl(sext(sa, 13) as u128, n5, 20));
        put("shlb_b", shl(b, n7, 64));
        put("shlb_w", shl(w, n7, 128));
        // right shifts: logical for unsigned, arithmetic for signed
        put("shr_u", a.checked_shr(n5).unwrap_or(0));
        put("shr_s", ashr(sa, 13, n5));
        put("shr_q", ashr(fq, 8, n3));
        put("shr_b", b.checked_shr(n7).unwrap_or(0));
        put("shr_bs", ashr(b, 64, n7));
        put("shr_w", w.checked_shr(n7).unwrap_or(0));
        put("shr_ws", ashr(w, 128, n7));
        put("shr_1", x1.checked_shr(n3).unwrap_or(0));
        o
    });
    assert_eq!(compared, 4000 * 17);
}

#[test]
fn zero_counts_and_priority_encoders_agree_with_the_reference_on_three_engines() {
    let td = count_design();
    let stimulus = rows(&td.inputs, 4000, 11);
    let compared = three_engines(&td, &stimulus, |r| {
        let mut o = BTreeMap::new();
        for w in COUNT_WIDTHS {
            let v = r[&format!("v{w}")];
            let lz = v.leading_zeros() - (128 - w);
            let tz = if v == 0 { w } else { v.trailing_zeros() };
            let any = (v != 0) as u128;
            o.insert(format!("lz{w}"), lz as u128);
            o.insert(format!("tz{w}"), tz as u128);
            o.insert(format!("lo{w}"), if v == 0 { 0 } else { v.trailing_zeros() as u128 });
            o.insert(format!("lo{w}_valid"), any);
            o.insert(format!("hi{w}"), if v == 0 { 0 } else { 127 - v.leading_zeros() as u128 });
            o.insert(format!("hi{w}_valid"), any);
        }
        o
    });
    assert_eq!(compared, 4000 * 6 * COUNT_WIDTHS.len() as u64);
}

/// LUTs and logic depth (LUT levels) of `top` in `dir` under Yosys
/// `synth_xilinx -flatten`.
fn luts_and_depth(dir: &std::path::Path, file: &str, top: &str) -> (u32, u32) {
    let script = format!("read_verilog {file}; synth_xilinx -top {top} -flatten; tee -o {top}.stat stat; tee -o {top}.ltp ltp -noff");
    let out = std::process::Command::new("yosys").current_dir(dir).args(["-q", "-p", &script]).output().expect("yosys is installed");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stat = std::fs::read_to_string(dir.join(format!("{top}.stat"))).unwrap();
    let luts = stat
        .lines()
        .filter(|l| l.trim_start().starts_with("LUT"))
        .map(|l| l.split_whitespace().last().unwrap().parse::<u32>().unwrap())
        .sum();
    let ltp = std::fs::read_to_string(dir.join(format!("{top}.ltp"))).unwrap();
    let depth = ltp
        .lines()
        .find_map(|l| l.split("(length=").nth(1))
        .map(|r| r.trim_end_matches(|c: char| !c.is_ascii_digit()).parse::<u32>().unwrap())
        .expect("ltp reports a length");
    (luts, depth)
}

#[test]
fn barrel_shifters_cost_what_yosys_native_shifts_cost() {
    use slamhdl_hdl::{ModuleBuilder, Ty};
    let dir = slamhdl_verify::scratch("dsl_shift_cost");
    // (name, DSL description, the same shift written with Verilog's operator)
    type Build = fn(&mut ModuleBuilder);
    let cases: [(&str, Build, &str); 3] = [
        (
            "shr_u32",
            |m| {
                let x = m.input("x", Ty::u(32));
                let n = m.input("n", Ty::u(5));
                m.output_val("y", &x.shr_var(&n));
            },
            "input wire [31:0] x, input wire [4:0] n, output wire [31:0] y); assign y = x >> n;",
        ),
        (
            "ashr_s32",
            |m| {
                let x = m.input("x", Ty::s(32));
                let n = m.input("n", Ty::u(5));
                m.output_val("y", &x.shr_var(&n));
            },
            "input wire signed [31:0] x, input wire [4:0] n, output wire signed [31:0] y); assign y = x >>> n;",
        ),
        (
            "shl_u24",
            |m| {
                let x = m.input("x", Ty::u(24));
                let n = m.input("n", Ty::u(6));
                m.output_val("y", &x.shl_var_bits(&n, 24));
            },
            "input wire [23:0] x, input wire [5:0] n, output wire [23:0] y); assign y = x << n;",
        ),
    ];
    for (name, build, native) in cases {
        let mut m = ModuleBuilder::new(&format!("dsl_{name}"));
        build(&mut m);
        let files = slamhdl_verify::dsl::write_rtl(&m.finish().unwrap_or_else(|e| panic!("{e}")), &dir);
        std::fs::write(dir.join(format!("native_{name}.v")), format!("module native_{name} ({native}\nendmodule\n")).unwrap();
        let (dl, dd) = luts_and_depth(&dir, &files[0], &format!("dsl_{name}"));
        let (nl, nd) = luts_and_depth(&dir, &format!("native_{name}.v"), &format!("native_{name}"));
        assert!(dl * 10 <= nl * 11 + 20 && dd <= nd + 1, "{name}: the DSL barrel shifter takes {dl} LUTs in {dd} levels, Verilog's operator {nl} in {nd}");
        assert!(dl > 0 && nl > 0);
    }
}
