//! Speed smoke test: a ~2,000-node image-stream module (line buffers, a tap
//! window, arithmetic and pipeline registers) stepped for one 640x480 frame.
//! Prints the time; asserts only on the result being deterministic. Run with
//! `cargo test -p slamhdl-hdl --release --test sim_speed -- --nocapture`.

#[path = "sim_helpers.rs"]
mod helpers;

use helpers::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_hdl::ir::*;
use slamhdl_hdl::sim::Sim;
use std::time::Instant;

const W: u32 = 640;
const H: u32 = 480;

#[allow(unknown_lints, clippy::manual_is_multiple_of)] // MSRV 1.80
fn build(target_nodes: usize) -> Module {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let u8t = BitTy::u(8);
    let u16t = BitTy::u(16);
    let mut mb = MB::new("stream");
    let pix = mb.input("pix", u8t);
    let valid = mb.input("valid", BitTy::u(1));
    let (epix, evalid) = (mb.sig(pix), mb.sig(valid));

    // Column counter 0..W-1.
    let aw = addr_width(W);
    let col = mb.reg_signal("col", BitTy::u(aw));
    let ecol = mb.sig(col);
    let last = mb.k((W - 1) as u128, BitTy::u(aw));
    let is_last = mb.cmp(CmpOp::Eq, ecol, last);
    let one = mb.k(1, BitTy::u(aw));
    let inc = mb.bin(Op::Add, ecol, one);
    let zero = mb.k(0, BitTy::u(aw));
    let ncol = mb.mux(is_last, zero, inc);
    mb.register(col, ncol, Some(evalid), Some(0));

    // Two line buffers: row above and two rows above.
    let mut rows = vec![epix];
    for l in 0..2 {
        let rd = mb.memread_signal(&format!("line{l}_q"), u8t);
        let erd = mb.sig(rd);
        let wdata = *rows.last().unwrap();
        mb.m.mems.push(Memory {
            name: format!("line{l}"),
            width: 8,
            depth: W,
            addr_width: aw,
            ports: sdp_ports(),
            init: None,
            writes: vec![WritePort { port: 0, enable: evalid, addr: ecol, data: wdata, strobe: None, loc: loc() }],
            reads: vec![ReadPort { port: 1, data: rd, enable: evalid, addr: ecol, loc: loc() }],
            style: Default::default(),
            loc: loc(),
        });
        rows.push(erd);
    }

    // A 3x3 window of registers per row.
    let mut taps: Vec<ExprId> = Vec::new();
    for (r, &row) in rows.iter().enumerate() {
        let mut prev = row;
        for c in 0..3 {
            let q = mb.reg_signal(&format!("w{r}{c}"), u8t);
            mb.register(q, prev, Some(evalid), None);
            prev = mb.sig(q);
            taps.push(prev);
        }
    }

    // Random arithmetic over u16 values, with a pipeline register every 60
    // nodes.
    let mut pool: Vec<ExprId> = taps.iter().map(|&t| mb.e(Op::Ext(t), u16t)).collect();
    let mut stage = 0;
    while mb.m.exprs.len() < target_nodes {
        let a = pool[rng.gen_range(0..pool.len())];
        let b = pool[rng.gen_range(pool.len().saturating_sub(24)..pool.len())];
        let e = match rng.gen_range(0..8) {
            0 | 1 => mb.bin(Op::Add, a, b),
            2 => mb.bin(Op::Sub, a, b),
            3 => mb.bin(Op::Xor, a, b),
            4 => {
                let lo = mb.e(Op::Slice(a, 0), u8t);
                let k = mb.k(rng.gen_range(1..255), u8t);
                mb.e(Op::Mul(lo, k), u16t)
            }
            5 => {
                let c = mb.cmp(CmpOp::Gt, a, b);
                mb.mux(c, a, b)
            }
            6 => {
                let hi = mb.e(Op::Slice(a, 4), BitTy::u(12));
                let z = mb.k(0, BitTy::u(4));
                mb.e(Op::Concat(vec![z, hi]), u16t)
            }
            _ => {
                let s = mb.e(Op::Cast(a), BitTy::s(16));
                let n = mb.e(Op::Neg(s), BitTy::s(16));
                mb.e(Op::Cast(n), u16t)
            }
        };
        pool.push(e);
        if pool.len() % 60 == 0 {
            let q = mb.reg_signal(&format!("p{stage}"), u16t);
            stage += 1;
            mb.register(q, e, Some(evalid), Some(0));
            let eq = mb.sig(q);
            pool.push(eq);
        }
    }
    let mut acc = *pool.last().unwrap();
    for &p in pool.iter().rev().skip(1).step_by(97).take(8) {
        acc = mb.bin(Op::Xor, acc, p);
    }
    mb.out("out", acc);
    mb.finish()
}

#[test]
fn one_vga_frame() {
    let m = build(2000);
    let nodes = m.exprs.len();
    let regs = m.regs.len();
    let d = design(vec![m]);
    let t0 = Instant::now();
    let mut sim = Sim::new(&d).unwrap();
    let build_time = t0.elapsed();
    let (instrs, slots) = sim.program_size();
    let (pix, valid, out, rst) =
        (sim.port("pix").unwrap(), sim.port("valid").unwrap(), sim.port("out").unwrap(), sim.port("aresetn").unwrap());
    sim.step();
    sim.set(rst, 1);
    let cycles = (W * H) as u64;
    let mut checksum = 0u128;
    let t1 = Instant::now();
    for i in 0..cycles {
        sim.set(pix, (i * 7 + (i >> 9)) as u128 & 0xff);
        sim.set(valid, (i % 17 != 0) as u128);
        checksum = checksum.wrapping_mul(31).wrapping_add(sim.get(out));
        sim.step();
    }
    let run = t1.elapsed();
    println!(
        "sim speed: {nodes} IR nodes, {regs} registers, 2 line buffers -> {instrs} instructions over {slots} slots; \
         build {build_time:?}; {cycles} cycles in {run:?} = {:.1} ns/cycle, {:.2} ns/instruction, {:.1} Mcycles/s; checksum {checksum:#x}",
        run.as_nanos() as f64 / cycles as f64,
        run.as_nanos() as f64 / (cycles as f64 * instrs as f64),
        cycles as f64 / run.as_secs_f64() / 1e6,
    );
    // Deterministic: a second simulator gives the same checksum for a prefix.
    let mut a = Sim::new(&d).unwrap();
    let mut b = Sim::new(&d).unwrap();
    for i in 0..1000u128 {
        for s in [&mut a, &mut b] {
            s.set(pix, i & 0xff);
            s.set(valid, 1);
            s.set(rst, (i > 0) as u128);
            s.step();
        }
        assert_eq!(a.get(out), b.get(out));
    }
}
