//! PE_Z0, Eventor's canonical back-projection (Li et al., "Canonical
//! Projection Module": "PE_Z0: executes CP, fully pipelined", with its "MV
//! MAC Units" and "Normalization Function Unit"), exactly as
//! `docs/eventor-quantization.md` [PE_Z0] defines it; the golden model is
//! `slamhdl_emvs::quantized::canonical`. One event per clock.
//!
//! # Operands and arithmetic (all exact until the division)
//!
//! * Inputs: the event `x`, `y` (`sQ9.7`, 16 bits) and `H'` as nine ports
//!   `h00` .. `h22` (`sQ11.21`, 32 bits, row-major `h_rc`). `H'` travels with
//!   the event, so consecutive events may use different homographies.
//! * [PE_Z0 1] products `h_ij * e_j`, `e = (x, y, 1)`: six `32 x 16`-bit
//!   signed products (48 bits, `sQ20.28`), written as plain `*` between the
//!   registered inputs and a product register, so that Yosys's
//!   `synth_xilinx` maps each to two DSP48E1 (its A and B registers, its M
//!   register); `h_i2 * 1` is `h_i2` aligned to 28 fraction bits (`<< 7`).
//! * [PE_Z0 2] sums `p_i = sum_j h_ij e_j`: 50 bits, `sQ22.28`.
//! * [PE_Z0 3] `w' = p_2 <= 0`: dropped, `nonpositive_w`; the test comes
//!   first (a `w' <= 0` event is never `out_of_range`).
//! * [PE_Z0 5] with `n = |p_0| * 2^7` (u56: `|p_0| <= 3 * 2^46`) and `d =
//!   w'` (u49): out of range iff `2n >= 65535 d` (`p_0 >= 0`) or `2n >=
//!   65537 d` (`p_0 < 0`), likewise for `p_1`; either: dropped,
//!   `out_of_range` (`canonical_out_of_range`). `65535 d` and `65537 d` are
//!   `(d << 16) -+ d`, adders, not multipliers.
//! * [PE_Z0 4] the kept events go through two [`divider`]s (`X0` from
//!   `p_0`, `Y0` from `p_1`): `round_half_away_from_zero(p * 2^7 / w')`, `sQ9.7`.
//!
//! # Ports and timing
//!
//! Inputs `ce`, `valid`, `x`, `y`, `h00` .. `h22`; outputs `valid_out`,
//! `keep`, `nonpositive_w`, `out_of_range` (1 bit each), `x0`, `y0`
//! (`sQ9.7`). With `valid_out` 1 exactly one of `keep`, `nonpositive_w`,
//! `out_of_range` is 1; `x0`, `y0` are the canonical coordinates when
//! `keep` is 1 and 0 otherwise; with `valid_out` 0 every output is 0.
//!
//! Stages (a register after each): 1 the inputs, 2 the products, 3 the
//! sums, 4 `|p_i|`, the signs, `w' > 0`, `65535 d` and `65537 d`, 5 the
//! range comparisons and the drop flags, then the dividers
//! ([`divider::LATENCY`] = 18). [`LATENCY`] = 23. The whole pipeline
//! advances when `ce` is 1: an event is accepted in a cycle with `ce` and
//! `valid` 1, and its result leaves in the cycle with `ce` and `valid_out`
//! 1, 23 enabled clocks later.
//!
//! # Resources
//!
//! Yosys 0.23 `synth_xilinx -family xc7 -flatten` (the figures of
//! `verify/tests/eventor_pe_z0.rs`, a sanity bound for Vivado's): 12
//! DSP48E1 (the six products, two each, their operand and product
//! registers inside), about 4,350 LUTs and 3,320 flip-flops, of which the
//! two dividers take about 1,750 LUTs and 1,610 flip-flops each (their
//! divisor pipelines merge).

use slamhdl_hdl::blocks::pipe::{Pipe, Staged};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Ty, Val};

use super::divider;

/// `sQ9.7`: the event coordinates and the canonical ones.
pub const EVENT_TY: Ty = Ty::sq(9, 7);
/// `sQ11.21`: the entries of `H'`.
pub const COEF_TY: Ty = Ty::sq(11, 21);
/// Stages before the dividers.
pub const FRONT_STAGES: u32 = 5;
/// Cycles from an event's acceptance to its result.
pub const LATENCY: u32 = FRONT_STAGES + divider::LATENCY;
/// The names of the `H'` ports, row-major.
pub const H_PORTS: [&str; 9] = ["h00", "h01", "h02", "h10", "h11", "h12", "h20", "h21", "h22"];

/// `x` delayed to `stage` through registers with reset 0 (the flags, so
/// that every output is defined from reset on).
fn flag_to(m: &mut ModuleBuilder, p: &mut Pipe, name: &str, x: &Staged, stage: u32) -> Staged {
    let mut cur = x.clone();
    while cur.stage < stage {
        let k = cur.stage;
        cur = p.reg_reset(m, &format!("{name}_s{}", k + 1), &cur, 0);
    }
    cur
}

/// The module `<prefix>_eventor_pe_z0` with its two dividers (see the
/// [module doc](self)).
pub fn build(prefix: &str) -> Result<Design, ElabError> {
    let div = divider::build(prefix)?;
    let mut m = ModuleBuilder::new(&format!("{prefix}_eventor_pe_z0"));
    m.set_doc("Eventor PE_Z0 (docs/eventor-quantization.md, PE_Z0): canonical back-projection (X0, Y0) = H' (x, y, 1), normalised, one event per clock.");
    m.set_latency(LATENCY);
    let ce = m.input("ce", Ty::bit());
    let valid = m.input("valid", Ty::bit());
    let x = m.input("x", EVENT_TY);
    let y = m.input("y", EVENT_TY);
    let h: Vec<Val> = H_PORTS.iter().map(|n| m.input(n, COEF_TY)).collect();
    let mut p = Pipe::new("pez0", &ce);
    // stage 1: the operands (the DSPs' A and B registers)
    let v1 = p.reg_reset(&mut m, "valid_s1", &p.at(&valid, 0), 0);
    let x1 = p.reg(&mut m, "x_s1", &p.at(&x, 0));
    let y1 = p.reg(&mut m, "y_s1", &p.at(&y, 0));
    let h1: Vec<Staged> = h.iter().zip(H_PORTS).map(|(v, n)| p.reg(&mut m, &format!("{n}_s1"), &p.at(v, 0))).collect();
    // stage 2: the products [PE_Z0 1] (the M registers)
    let mut sums = vec![];
    for r in 0..3 {
        let px = p.reg(&mut m, &format!("prod{r}0"), &p.at(&(&h1[3 * r].v * &x1.v), 1));
        let py = p.reg(&mut m, &format!("prod{r}1"), &p.at(&(&h1[3 * r + 1].v * &y1.v), 1));
        let c = p.delay_to(&mut m, &format!("h{r}2"), &h1[3 * r + 2], 2);
        // stage 3: p_r = h_r0 x + h_r1 y + h_r2 * 1 [PE_Z0 2], sQ22.28
        let s = &(&px.v + &py.v) + &c.v;
        debug_assert_eq!(s.ty(), Ty::sq(22, 28));
        sums.push(p.reg(&mut m, &format!("p{r}"), &p.at(&s.with_frac(0), 2)));
    }
    let v3 = flag_to(&mut m, &mut p, "valid", &v1, 3);
    // stage 4: signs, magnitudes, w' > 0, 65535 d and 65537 d
    let w = &sums[2].v;
    let wpos = &!&w.bit(49) & &w.any();
    let d = w.bits(0, divider::DEN_BITS);
    let d16 = d.shl(16);
    let d65535 = (&d16 - &d).bits(0, 65);
    let d65537 = &d16 + &d;
    let mut coords = vec![];
    for (r, s) in sums.iter().take(2).enumerate() {
        let neg = s.v.bit(49);
        // |p_r| <= 3 * 2^46: 49 bits
        let mag = mux(&neg, &-&s.v, &s.v).bits(0, 49);
        let negs = p.reg(&mut m, &format!("neg{r}"), &p.at(&neg, 3));
        let mags = p.reg(&mut m, &format!("abs{r}"), &p.at(&mag, 3));
        coords.push((negs, mags));
    }
    let wpos4 = p.reg(&mut m, "wpos", &p.at(&wpos, 3));
    let d4 = p.reg(&mut m, "den", &p.at(&d, 3));
    let k5 = p.reg(&mut m, "d65535", &p.at(&d65535, 3));
    let k7 = p.reg(&mut m, "d65537", &p.at(&d65537, 3));
    let v4 = flag_to(&mut m, &mut p, "valid", &v3, 4);
    // stage 5: the range test [PE_Z0 5] and the drop flags [PE_Z0 3]
    let mut oor = Val::bool(false);
    for (neg, mag) in &coords {
        let two_n = mag.v.shl(8); // 2n = |p| * 2^8: u57
        oor = &oor | &two_n.ge(&mux(&neg.v, &k7.v, &k5.v));
    }
    let npw = &v4.v & &!&wpos4.v;
    let out = &(&v4.v & &wpos4.v) & &oor;
    let keep = &(&v4.v & &wpos4.v) & &!&oor;
    let v5 = flag_to(&mut m, &mut p, "valid", &v4, FRONT_STAGES);
    let npw5 = p.reg_reset(&mut m, "npw_s5", &p.at(&npw, 4), 0);
    let oor5 = p.reg_reset(&mut m, "oor_s5", &p.at(&out, 4), 0);
    let keep5 = p.reg_reset(&mut m, "keep_s5", &p.at(&keep, 4), 0);
    let d5 = p.reg(&mut m, "den_s5", &d4);
    // the dividers [PE_Z0 4]
    let mut q = vec![];
    for (r, (neg, mag)) in coords.iter().enumerate() {
        let n5 = p.reg(&mut m, &format!("num{r}_s5"), &p.at(&mag.v.shl(7), 4));
        let neg5 = p.reg(&mut m, &format!("neg{r}_s5"), neg);
        let inst = m.instance(
            &format!("u_div_{}", ["x0", "y0"][r]),
            &div,
            &[("ce", ce.clone()), ("valid", keep5.v.clone()), ("num", n5.v), ("den", d5.v.clone()), ("neg", neg5.v)],
        );
        q.push(inst);
    }
    let vo = flag_to(&mut m, &mut p, "valid", &v5, LATENCY);
    let npwo = flag_to(&mut m, &mut p, "npw", &npw5, LATENCY);
    let oovo = flag_to(&mut m, &mut p, "oor", &oor5, LATENCY);
    // both dividers carry the same keep flag
    let keep_o = &q[0].out("valid_out") & &q[1].out("valid_out");
    m.output_val("valid_out", &vo.v);
    m.output_val("keep", &keep_o);
    m.output_val("nonpositive_w", &npwo.v);
    m.output_val("out_of_range", &oovo.v);
    m.output_val("x0", &q[0].out("q"));
    m.output_val("y0", &q[1].out("q"));
    m.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blocks_elaborate_with_their_latency_and_no_warning() {
        let d = divider::build("t").unwrap_or_else(|e| panic!("{e}"));
        assert!(d.warnings.is_empty(), "{:?}", d.warnings);
        assert_eq!(d.top().latency, Some(divider::LATENCY));
        let p = build("t").unwrap_or_else(|e| panic!("{e}"));
        assert!(p.warnings.is_empty(), "{:?}", p.warnings);
        assert_eq!(p.top().latency, Some(LATENCY));
        assert_eq!(LATENCY, 23);
        let s = super::super::pe_z0_stream::build("t").unwrap_or_else(|e| panic!("{e}"));
        assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    }
}
