//! The simulator against Verilator on random IR: every operator at widths up
//! to 128 bits, registers with enables and resets fed back into the logic, a
//! memory with random (colliding) read and write addresses, and an instance
//! with a combinational and a registered path. The IR is built by hand,
//! emitted by `slamhdl_hdl::verilog`, compiled with Verilator (zero
//! initialisation) and driven with the same random stimulus as the simulator;
//! every output must agree on every cycle.
//!
//! Skipped (with a message) when `verilator` is not on the `PATH`.

#[path = "sim_helpers.rs"]
mod helpers;

use helpers::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_hdl::ir::*;
use slamhdl_hdl::sim::Sim;
use slamhdl_hdl::verilog::{emit_design, EmitOptions};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

fn mask(w: u32) -> u128 {
    if w == 128 {
        u128::MAX
    } else {
        (1u128 << w) - 1
    }
}

/// Random IR over a pool of nodes.
struct Gen<'a> {
    mb: &'a mut MB,
    rng: ChaCha8Rng,
    pool: Vec<ExprId>,
}

impl Gen<'_> {
    fn pick(&mut self) -> ExprId {
        // Favour recent nodes for depth.
        let n = self.pool.len();
        if self.rng.gen_bool(0.6) {
            self.pool[self.rng.gen_range(n.saturating_sub(12)..n)]
        } else {
            self.pool[self.rng.gen_range(0..n)]
        }
    }

    /// `e` converted to `ty` with slices, extensions and casts.
    fn adapt(&mut self, e: ExprId, ty: BitTy) -> ExprId {
        let mut cur = e;
        let mut t = self.mb.ty(e);
        if t.width > ty.width {
            let lo = self.rng.gen_range(0..=t.width - ty.width);
            t = BitTy { width: ty.width, signed: t.signed };
            cur = self.mb.e(Op::Slice(cur, lo), t);
        } else if t.width < ty.width {
            t = BitTy { width: ty.width, signed: t.signed };
            cur = self.mb.e(Op::Ext(cur), t);
        }
        if t.signed != ty.signed {
            cur = self.mb.e(Op::Cast(cur), ty);
        }
        cur
    }

    fn grow(&mut self) -> ExprId {
        let a = self.pick();
        let ta = self.mb.ty(a);
        let e = match self.rng.gen_range(0..16) {
            0 => self.mb.e(Op::Not(a), ta),
            1 => self.mb.e(Op::Neg(a), ta),
            2..=6 => {
                let b = self.pick();
                let b = self.adapt(b, ta);
                let f = [Op::Add, Op::Sub, Op::And, Op::Or, Op::Xor][self.rng.gen_range(0..5)];
                self.mb.e(f(a, b), ta)
            }
            7 => {
                let a = if ta.width > 100 { self.adapt(a, BitTy { width: 64, signed: ta.signed }) } else { a };
                let ta = self.mb.ty(a);
                let wb = self.rng.gen_range(1..=(128 - ta.width).min(64));
                let b = self.pick();
                let b = self.adapt(b, BitTy { width: wb, signed: ta.signed });
                self.mb.e(Op::Mul(a, b), BitTy { width: ta.width + wb, signed: ta.signed })
            }
            8 | 9 => {
                let b = self.pick();
                let b = self.adapt(b, ta);
                let op = [CmpOp::Eq, CmpOp::Ne, CmpOp::Lt, CmpOp::Le, CmpOp::Gt, CmpOp::Ge][self.rng.gen_range(0..6)];
                self.mb.e(Op::Cmp(op, a, b), BitTy::u(1))
            }
            10 => {
                let op = [ReduceOp::And, ReduceOp::Or, ReduceOp::Xor][self.rng.gen_range(0..3)];
                self.mb.e(Op::Reduce(op, a), BitTy::u(1))
            }
            11 => {
                let w = self.rng.gen_range(1..=ta.width);
                let lo = self.rng.gen_range(0..=ta.width - w);
                self.mb.e(Op::Slice(a, lo), BitTy { width: w, signed: self.rng.gen_bool(0.5) })
            }
            12 => {
                let mut parts = vec![];
                let mut total = 0;
                for _ in 0..self.rng.gen_range(2..=3) {
                    let p = self.pick();
                    let tp = self.mb.ty(p);
                    let room = 128 - total;
                    if room == 0 {
                        break;
                    }
                    let p = if tp.width > room { self.adapt(p, BitTy { width: room, signed: tp.signed }) } else { p };
                    total += self.mb.ty(p).width;
                    parts.push(p);
                }
                self.mb.e(Op::Concat(parts), BitTy::u(total))
            }
            13 => {
                let w = self.rng.gen_range(ta.width..=128);
                self.mb.e(Op::Ext(a), BitTy { width: w, signed: ta.signed })
            }
            14 => self.mb.e(Op::Cast(a), BitTy { width: ta.width, signed: !ta.signed }),
            _ => {
                let s = self.pick();
                let s = self.adapt(s, BitTy::u(1));
                let b = self.pick();
                let b = self.adapt(b, ta);
                self.mb.e(Op::Mux(s, a, b), ta)
            }
        };
        self.pool.push(e);
        e
    }
}

/// `sub`: `y = x * 3 + 1` combinationally (wrapping), `q = st = reg(x ^ y)`.
fn sub_module() -> Module {
    let t = BitTy::s(12);
    let mut mb = MB::new("sub");
    let x = mb.input("x", t);
    let ex = mb.sig(x);
    let k3 = mb.k(3, BitTy::s(4));
    let p = mb.e(Op::Mul(ex, k3), BitTy::s(16));
    let p12 = mb.e(Op::Slice(p, 0), t);
    let one = mb.k(1, t);
    let y = mb.bin(Op::Add, p12, one);
    mb.out("y", y);
    let q = mb.reg_signal("st", t);
    let n = mb.bin(Op::Xor, ex, y);
    mb.register(q, n, None, Some(0x7ff));
    let eq = mb.sig(q);
    mb.out("q", eq);
    mb.finish()
}

/// The top: random logic over random inputs, registers, a memory of `depth`
/// words and an instance of `sub`.
fn top_module(seed: u64, depth: u32, nodes: usize) -> Module {
    let mut mb = MB::new("xtop");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pool = vec![];
    for i in 0..6 {
        let w = [1, 5, 8, 16, 33, 64, 65, 100, 128][rng.gen_range(0..9)];
        let s = mb.input(&format!("i{i}"), BitTy { width: w, signed: rng.gen_bool(0.5) });
        pool.push(mb.sig(s));
    }
    let en = mb.input("en", BitTy::u(1));
    let een = mb.sig(en);
    // Memory controls straight from inputs, so that collisions and (for a
    // depth that is not a power of two) out-of-range addresses surely occur.
    let aw = addr_width(depth);
    let mut mem_in = vec![];
    let mw = 1 + rng.gen_range(0..100);
    for (n, w) in [("mwe", 1), ("mwa", aw), ("mre", 1), ("mra", aw), ("mwd", mw)] {
        let s = mb.input(n, BitTy::u(w));
        mem_in.push(mb.sig(s));
    }
    // Registers, read back into the pool before their next values exist.
    let mut regs = vec![];
    for k in 0..8 {
        let ty = BitTy { width: [3, 17, 64, 90, 128][k % 5], signed: k % 2 == 0 };
        let q = mb.reg_signal(&format!("r{k}"), ty);
        pool.push(mb.sig(q));
        regs.push((q, ty));
    }
    // Memory read data, also in the pool.
    let rd = mb.memread_signal("ram_q", BitTy::u(mw));
    pool.push(mb.sig(rd));
    // Instance outputs.
    let sy = mb.inst_out_signal("sub_y", BitTy::s(12));
    let sq = mb.inst_out_signal("sub_q", BitTy::s(12));
    pool.push(mb.sig(sy));
    pool.push(mb.sig(sq));

    let mut g = Gen { mb: &mut mb, rng, pool };
    for _ in 0..nodes {
        g.grow();
    }
    // Register next values, enables, resets.
    for (k, &(q, ty)) in regs.iter().enumerate() {
        let n = g.pick();
        let n = g.adapt(n, ty);
        let enable = if k % 3 == 0 { None } else { Some(een) };
        let reset = if k % 4 == 1 { None } else { Some(g.rng.gen::<u128>() & mask(ty.width)) };
        g.mb.register(q, n, enable, reset);
    }
    // Memory ports.
    let wd = g.pick();
    let wd = g.adapt(wd, BitTy::u(mw));
    let wd = g.mb.e(Op::Xor(wd, mem_in[4]), BitTy::u(mw));
    let (we, wa, re, ra) = (mem_in[0], mem_in[1], mem_in[2], mem_in[3]);
    // Instance input: from a register (anything combinational might depend
    // on the instance's own combinational output `y`).
    let r = g.pool[7];
    let x = g.adapt(r, BitTy::s(12));
    // Outputs: a sample of the pool, plus the state.
    let n = g.pool.len();
    let mut outs = vec![];
    for (j, i) in (0..n).rev().step_by(5).enumerate() {
        outs.push((format!("o{j}"), g.pool[i]));
    }
    // The state: registers, memory read data, instance outputs (pool[6..19]).
    for i in 6..19 {
        outs.push((format!("st{i}"), g.pool[i]));
    }
    drop(g);
    mb.m.mems.push(Memory {
        name: "ram".into(),
        width: mw,
        depth,
        addr_width: aw,
        ports: sdp_ports(),
        init: None,
        writes: vec![WritePort { port: 0, enable: we, addr: wa, data: wd, strobe: None, loc: loc() }],
        reads: vec![ReadPort { port: 1, data: rd, enable: re, addr: ra, loc: loc() }],
        style: Default::default(),
        loc: loc(),
    });
    mb.m.instances.push(Instance {
        name: "u_sub".into(),
        module: 0,
        module_name: "sub".into(),
        inputs: vec![("x".into(), x)],
        outputs: vec![("y".into(), sy), ("q".into(), sq)],
        domains: vec![DomainId(0)],
        loc: loc(),
    });
    for (name, e) in outs {
        mb.out(&name, e);
    }
    mb.finish()
}

fn words(w: u32) -> usize {
    w.div_ceil(32) as usize
}

/// A C++ harness: reads one line of hex inputs per cycle, prints the outputs
/// (settled, before the edge), then applies a rising edge.
fn harness(top: &Module) -> String {
    let mut c = String::new();
    let _ = writeln!(c, "#include \"Vxtop.h\"\n#include \"verilated.h\"\n#include <cstdio>\n#include <cstdint>\n#include <cstdlib>\n#include <string>\n#include <iostream>");
    let _ = writeln!(c, "static unsigned __int128 hex(const std::string& s) {{ unsigned __int128 v = 0; for (char ch : s) {{ v = v * 16 + (ch <= '9' ? ch - '0' : ch - 'a' + 10); }} return v; }}");
    let _ = writeln!(c, "static void out(unsigned __int128 v) {{ std::printf(\"%016llx%016llx \", (unsigned long long)(v >> 64), (unsigned long long)v); }}");
    let _ = writeln!(c, "int main(int argc, char** argv) {{\n  VerilatedContext* ctx = new VerilatedContext; ctx->commandArgs(argc, argv);\n  Vxtop* top = new Vxtop{{ctx}};");
    let _ = writeln!(c, "  top->aclk = 0; top->eval();\n  std::string tok;\n  while (std::cin >> tok) {{");
    let _ = writeln!(c, "    top->aresetn = (unsigned)hex(tok);");
    for p in top.inputs() {
        let s = top.signal(p);
        let _ = writeln!(c, "    std::cin >> tok; {{ unsigned __int128 v = hex(tok);");
        if s.ty.width <= 64 {
            let _ = writeln!(c, "      top->{} = (uint64_t)v;", s.name);
        } else {
            for i in 0..words(s.ty.width) {
                let _ = writeln!(c, "      top->{}[{i}] = (uint32_t)(v >> {});", s.name, 32 * i);
            }
        }
        let _ = writeln!(c, "    }}");
    }
    let _ = writeln!(c, "    top->eval();");
    for p in top.outputs() {
        let s = top.signal(p);
        if s.ty.width <= 64 {
            let _ = writeln!(c, "    out((uint64_t)top->{});", s.name);
        } else {
            let _ = write!(c, "    out(");
            for i in 0..words(s.ty.width) {
                let _ = write!(
                    c,
                    "{}((unsigned __int128)top->{}[{i}] << {})",
                    if i > 0 { " | " } else { "" },
                    s.name,
                    32 * i
                );
            }
            let _ = writeln!(c, ");");
        }
    }
    let _ = writeln!(c, "    std::printf(\"\\n\");\n    top->aclk = 1; top->eval(); top->aclk = 0; top->eval();\n  }}");
    let _ = writeln!(c, "  top->final(); delete top; delete ctx; return 0;\n}}");
    c
}

fn have_verilator() -> bool {
    Command::new("verilator").arg("--version").output().map(|o| o.status.success()).unwrap_or(false)
}

fn build(dir: &Path, d: &Design) -> PathBuf {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).unwrap();
    let mut files = vec![];
    for f in emit_design(d, &EmitOptions { generator: "sim_verilator test".into(), ..EmitOptions::default() }) {
        std::fs::write(dir.join(&f.name), &f.text).unwrap();
        files.push(f.name);
    }
    std::fs::write(dir.join("tb.cpp"), harness(d.top())).unwrap();
    let out = Command::new("verilator")
        .current_dir(dir)
        .args(["--cc", "--exe", "--build", "-j", "4", "-Wno-fatal", "--x-assign", "0", "--x-initial", "0"])
        .args(["--top-module", "xtop", "-o", "sim_tb", "tb.cpp"])
        .args(&files)
        .output()
        .expect("run verilator");
    assert!(
        out.status.success(),
        "verilator failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    dir.join("obj_dir").join("sim_tb")
}

/// Runs both for `cycles` cycles; returns the first mismatch, if any.
fn cross_check(seed: u64, depth: u32, cycles: usize) -> Option<String> {
    let d = design(vec![sub_module(), top_module(seed, depth, 250)]);
    let diags = slamhdl_hdl::checks::check_design(&d);
    assert!(diags.is_empty(), "{}", diags.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("\n"));
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("sim_verilator_{seed}_{depth}"));
    let exe = build(&dir, &d);

    // Stimulus.
    let top = d.top();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xabcdef);
    let inputs: Vec<(String, BitTy)> = top.inputs().map(|p| (top.signal(p).name.clone(), top.signal(p).ty)).collect();
    let mut stim: Vec<Vec<u128>> = vec![];
    for c in 0..cycles {
        let mut line = vec![(c >= 2 && rng.gen_range(0..20) != 0) as u128];
        for (_, ty) in &inputs {
            let v = match rng.gen_range(0..6) {
                0 => 0,
                1 => mask(ty.width),
                2 => 1u128 << (ty.width - 1),
                _ => rng.gen::<u128>(),
            };
            line.push(v & mask(ty.width));
        }
        stim.push(line);
    }
    let text: String =
        stim.iter().map(|l| l.iter().map(|v| format!("{v:x}")).collect::<Vec<_>>().join(" ") + "\n").collect();
    let stim_path = dir.join("stim.txt");
    std::fs::write(&stim_path, text).unwrap();
    let run =
        Command::new("sh").arg("-c").arg(format!("{} < {}", exe.display(), stim_path.display())).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let verilator: Vec<Vec<u128>> = String::from_utf8(run.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|t| u128::from_str_radix(t, 16).unwrap()).collect())
        .collect();
    assert_eq!(verilator.len(), cycles);

    // The comparison is not trivial: outputs take many values.
    let distinct: std::collections::HashSet<u128> = verilator.iter().flatten().copied().collect();
    assert!(distinct.len() > cycles, "only {} distinct output values", distinct.len());

    let mut sim = Sim::new(&d).unwrap();
    let rst = sim.port("aresetn").unwrap();
    let ins: Vec<_> = inputs.iter().map(|(n, _)| sim.port(n).unwrap()).collect();
    let outs: Vec<(String, _)> =
        top.outputs().map(|p| (top.signal(p).name.clone(), sim.port(&top.signal(p).name).unwrap())).collect();
    for c in 0..cycles {
        sim.set(rst, stim[c][0]);
        for (k, p) in ins.iter().enumerate() {
            sim.set(*p, stim[c][k + 1]);
        }
        for (k, (name, p)) in outs.iter().enumerate() {
            let got = sim.get(*p);
            if got != verilator[c][k] {
                return Some(format!(
                    "cycle {c}, output `{name}`: simulator {got:#x}, Verilator {:#x}",
                    verilator[c][k]
                ));
            }
        }
        sim.step();
    }
    None
}

#[test]
fn simulator_agrees_with_verilator() {
    if !have_verilator() {
        panic!("verilator not found: run scripts/setup");
    }
    for seed in [1, 2, 3] {
        if let Some(m) = cross_check(seed, 16, 1000) {
            panic!("seed {seed}: {m}");
        }
    }
}

/// A memory whose depth is not a power of two, with addresses beyond the
/// depth: both have `2^addr_width` words.
#[test]

fn out_of_range_memory_addresses_agree_with_verilator() {
    if !have_verilator() {
        panic!("verilator not found: run scripts/setup");
    }
    for seed in [4, 5] {
        if let Some(m) = cross_check(seed, 11, 400) {
            panic!("seed {seed}: {m}");
        }
    }
}
