//! One PE of the `P - K Z K^T` array (Piat et al. 2018, section 6.2: "4 PEs
//! of two multipliers, an adder and a subtractor each"), in binary32
//! (`docs/kzkt.md`), fully pipelined: one operation per enabled clock,
//! [`LATENCY`] enabled clocks from operands to result.
//!
//! `s = x0 y0 + x1 y1` (two products, then one rounded sum: no fused
//! multiply-add), then by `phase`: Phase I gives `s` (`x = (K_i0, K_i1)`,
//! `y = (Z_0c, Z_1c)`: `KZ_ic`); Phase II gives `p - s` (`x = KZ_i`, `y =
//! K_j`, `p = P_ij`: the updated entry). The order of operations is the
//! golden model's (`slamhdl_golden::kzkt`), every operation rounded to
//! nearest even in the elaboration's mode.

use slamhdl_hdl::blocks::fp32_add::{add, ADD_LATENCY};
use slamhdl_hdl::blocks::fp32_mul::{mul, FpMode, MUL_LATENCY};
use slamhdl_hdl::blocks::pipe::Pipe;
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Ty, Val};

/// Register stages: a multiplier, the adder, the subtractor.
pub const LATENCY: u32 = MUL_LATENCY + 2 * ADD_LATENCY;

/// The PE module `<prefix>_kzkt_pe`: inputs `ce`, `valid`, `phase` (0:
/// Phase I, 1: Phase II), `x0`, `x1`, `y0`, `y1`, `p` (32-bit binary32);
/// outputs `valid_out` and `result` (0 when `valid_out` is 0).
pub fn build(prefix: &str, mode: FpMode) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&format!("{prefix}_kzkt_pe"));
    m.set_doc(&format!(
        "P - K Z K^T processing element (Piat et al. 2018, 6.2): s = x0 y0 + x1 y1, then s (phase 0) or p - s (phase 1), binary32 ({mode:?}), latency {LATENCY}."
    ));
    m.set_latency(LATENCY);
    let ce = m.input("ce", Ty::bit());
    let valid = m.input("valid", Ty::bit());
    let phase = m.input("phase", Ty::bit());
    let f = |m: &mut ModuleBuilder, n: &str| m.input(n, Ty::u(32));
    let (x0, x1, y0, y1, pv) = (f(&mut m, "x0"), f(&mut m, "x1"), f(&mut m, "y0"), f(&mut m, "y1"), f(&mut m, "p"));
    let mut p = Pipe::new("pe", &ce);
    let at = |v: &Val| p.at(v, 0);
    let (sx0, sx1, sy0, sy1, sp, sph) = (at(&x0), at(&x1), at(&y0), at(&y1), at(&pv), at(&phase));
    let m0 = mul(&mut m, &mut p, "m0", &sx0, &sy0, mode);
    let m1 = mul(&mut m, &mut p, "m1", &sx1, &sy1, mode);
    let s = add(&mut m, &mut p, "s", &m0, &m1, false, mode);
    let d = add(&mut m, &mut p, "d", &sp, &s, true, mode);
    let s_late = p.delay_to(&mut m, "s", &s, d.stage);
    let ph = p.delay_to(&mut m, "phase", &sph, d.stage);
    let out = mux(&ph.v, &d.v, &s_late.v);
    let mut v = p.at(&valid, 0);
    for k in 0..LATENCY {
        v = p.reg_reset(&mut m, &format!("valid{k}"), &v, 0);
    }
    debug_assert_eq!(d.stage, LATENCY);
    m.output_val("valid_out", &v.v);
    m.output_val("result", &mux(&v.v, &out, &Val::uint(32, 0)));
    m.finish()
}
