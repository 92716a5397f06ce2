//! One PE_Zi of Eventor (DAC 2022, `000_634bd837200f18e6.txt`, "Proportional
//! Projection Module": the proportional back-projection, the nearest-voxel
//! finder and the vote address generator) as `docs/eventor-quantization.md`
//! defines it to the bit (its sections in brackets, e.g. `[PE_Zi 3]`; the
//! golden model is `slamhdl_emvs::quantized::voxel`). Fully pipelined: one
//! canonical point `(X0, Y0)` and one plane per clock, [`LATENCY`] cycles
//! from inputs to outputs, advancing when `ce` is 1.
//!
//! Inputs (all sampled together, per clock):
//!
//! | port | type | meaning |
//! | --- | --- | --- |
//! | `ce` | bit | the pipeline advances (stall with 0: nothing is lost or repeated) |
//! | `in_valid` | bit | `(x0, y0)` is a canonical point |
//! | `x0`, `y0` | `sQ9.7` (16 bits) | the canonical coordinates, PE_Z0's outputs |
//! | `phi_a`, `phi_bx`, `phi_by` | `sQ11.21` (32 bits) | the plane's `phi` [Quantizing 3] |
//! | `skip` | bit | the plane is skipped for this packet (`plane_overflow`): no vote |
//! | `z` | `u(bits(dim_z - 1))` | the plane index `i`; `z >= dim_z` gives no vote |
//!
//! Outputs (registered): `vote_valid` (bit), `vote_x`, `vote_y` (`u8`), and
//! `vote_addr` (`u(addr_bits)`); `vote_x`, `vote_y` and `vote_addr` are 0
//! when `vote_valid` is 0. While `ce` is 0 every register holds, outputs
//! included: with `ce` as the consumer's ready, a vote is taken in a cycle
//! with `vote_valid` and `ce` both 1 (each vote is presented once per
//! enabled clock edge, never lost or repeated).
//!
//! The arithmetic, every step exact (no rounding but the one floor, no
//! overflow possible):
//!
//! 1. [PE_Zi 1] `phi_a * X0`: `32 x 16` bits signed, 48 bits, `sQ20.28`,
//!    exact. One product per coordinate (the same `phi_a`), two per PE,
//!    each a plain registered `*` of the registered inputs that Yosys
//!    `synth_xilinx` maps to DSP48E1s (a 32 x 16 product takes two 25 x 18
//!    slices: four per PE; see [`dsp_count`]).
//! 2. [PE_Zi 2, 3] `X_i + 1/2 = phi_a X0 + (phi_bx + 1/2)`: the half of the
//!    rounding is added to `phi_bx` first (`sQ12.21`, 33 bits, exact), then
//!    aligned to 28 fraction bits (exact) and added to the product: 49 bits,
//!    `sQ21.28` (`|.| < 2^46 + 2^39 + 2^27 < 2^48`), exact. This is the same
//!    integer as the spec's `X_i_raw + 2^27`.
//! 3. [PE_Zi 3] `x_i = floor(X_i + 1/2)`: bits 28 to 48 of that sum, read
//!    as a signed 21-bit integer (`(X_i_raw + 2^27) >> 28`, an arithmetic
//!    shift; round half up: `-1/2` goes to 0, `-1/2 - 2^-28` to `-1`).
//!    `y_i` likewise from `Y0` and `phi_by`.
//! 4. [PE_Zi 4] A vote only if `0 <= x_i < dim_x` and `0 <= y_i < dim_y`
//!    (21-bit signed compares with the constants; never clamped), the input
//!    is valid, the plane not skipped and `z < dim_z`. Inside, `x_i` and
//!    `y_i` are their low 8 bits.
//! 5. [PE_Zi 5] The vote address `x_i + dim_x (y_i + dim_y z)`, the DSI's
//!    C-order index (`.npy` shape `(dim_z, dim_y, dim_x)`), computed as
//!    `x_i + dim_x y_i + (dim_x dim_y) z` with both constant products as
//!    shift-and-add trees in the canonical signed-digit form (fabric, no DSP).
//!    Its width is `addr_bits = max(1, ceil(log2(dim_x dim_y dim_z)))`, at
//!    most 24; the value is below `dim_x dim_y dim_z`, so the width is exact.
//!
//! Stages: 1 the input registers (DSP A/B), 2 the products (DSP M) and the
//! plane base `(dim_x dim_y) z`, 3 the sums (DSP P), 4 the voxel
//! coordinates, the bounds test and `dim_x y_i`, 5 the address and the
//! masked outputs.
//!
//! Resources (Yosys 0.23 `synth_xilinx -flatten`, 240 x 180 x 100, checked by
//! `crates/verify/tests/eventor_pe_zi.rs`): 4 DSP48E1, 218 LUTs, 273 FFs
//! (Yosys packs part of the pipeline registers into the DSPs); the array of
//! 8: 32 DSP48E1, 1744 LUTs, 2180 FFs. The Zynq-7020 has 220 DSP48E1, so
//! `pe_count` = 32 (128 DSPs) fits with room for PE_Z0.

use slamhdl_hdl::blocks::pipe::{Pipe, Staged};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Ty, Val};

/// Register stages from the inputs to the outputs.
pub const LATENCY: u32 = 5;

/// The largest DSI width, height and depth (voxel coordinates and plane
/// indices are 8-bit; `slamhdl_emvs::quantized::MAX_DIM_XY`).
pub const MAX_DIM: u32 = 256;

/// Voxel coordinate width.
pub const VOXEL_BITS: u32 = 8;

/// DSP48E1 slices one PE_Zi takes under Yosys `synth_xilinx`: two signed
/// `32 x 16` products, each split into two `25 x 18` slices.
pub const fn dsp_count() -> u32 {
    4
}

/// The elaboration parameters: the DSI's dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PeZiParams {
    /// `dim_x`, 1 to 256.
    pub dim_x: u32,
    /// `dim_y`, 1 to 256.
    pub dim_y: u32,
    /// `dim_z`, the number of planes, 1 to 256.
    pub dim_z: u32,
}

/// Bits of an unsigned value up to `max` (at least one).
pub fn bits_for(max: u64) -> u32 {
    (64 - max.leading_zeros()).max(1)
}

impl PeZiParams {
    /// Width of the plane index `z`.
    pub fn z_bits(&self) -> u32 {
        bits_for(u64::from(self.dim_z.max(1)) - 1)
    }
    /// Width of the vote address: holds `dim_x dim_y dim_z - 1`.
    pub fn addr_bits(&self) -> u32 {
        bits_for(u64::from(self.dim_x) * u64::from(self.dim_y) * u64::from(self.dim_z.max(1)) - 1)
    }
    /// The vote address of voxel `(x, y)` of plane `z` [PE_Zi 5].
    pub fn address(&self, x: u32, y: u32, z: u32) -> u64 {
        u64::from(x) + u64::from(self.dim_x) * (u64::from(y) + u64::from(self.dim_y) * u64::from(z))
    }
    /// An error message if a dimension is outside 1..=256.
    pub fn check(&self) -> Option<String> {
        for (n, v) in [("dim_x", self.dim_x), ("dim_y", self.dim_y), ("dim_z", self.dim_z)] {
            if !(1..=MAX_DIM).contains(&v) {
                return Some(format!("PE_Zi: {n} = {v} is outside 1..=256"));
            }
        }
        None
    }
}

/// The canonical signed digits of `c` (non-adjacent form): `(shift, +1 or -1)`.
fn csd(mut c: u64) -> Vec<(u32, i8)> {
    let mut out = vec![];
    let mut k = 0;
    while c != 0 {
        if c & 1 == 1 {
            let d: i8 = if c & 3 == 1 { 1 } else { -1 };
            out.push((k, d));
            c = if d == 1 { c - 1 } else { c + 1 };
        }
        c >>= 1;
        k += 1;
    }
    out
}

/// Balanced sum of `terms` (at least one).
fn sum(terms: &[Val]) -> Val {
    match terms.len() {
        1 => terms[0].clone(),
        n => &sum(&terms[..n / 2]) + &sum(&terms[n / 2..]),
    }
}

/// `v * c` for an unsigned `v` and a constant `c >= 1`, as shift-and-add in
/// the canonical signed-digit form, exact, returned as its low `width` bits
/// (`width` must hold the product's largest value).
#[track_caller]
pub fn times_const(v: &Val, c: u64, width: u32) -> Val {
    let digits = csd(c);
    let pos: Vec<Val> = digits.iter().filter(|d| d.1 > 0).map(|&(k, _)| v.shl(k)).collect();
    let neg: Vec<Val> = digits.iter().filter(|d| d.1 < 0).map(|&(k, _)| v.shl(k)).collect();
    let p = sum(&pos);
    let r = if neg.is_empty() { p } else { &p - &sum(&neg) };
    if r.width() >= width {
        r.bits(0, width)
    } else {
        r.extend(Ty::u(width))
    }
}

/// The PE_Zi module `<prefix>_eventor_pe_zi`; `LATENCY` declared.
pub fn build(prefix: &str, p: &PeZiParams) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&format!("{prefix}_eventor_pe_zi"));
    m.set_doc("Eventor PE_Zi: proportional back-projection, nearest voxel, bounds test and vote address (docs/eventor-quantization.md, PE_Zi).");
    m.set_latency(LATENCY);
    if let Some(e) = p.check() {
        m.error(e);
        return m.finish();
    }
    let (zb, ab) = (p.z_bits(), p.addr_bits());
    let ce = m.input("ce", Ty::bit());
    let in_valid = m.input("in_valid", Ty::bit());
    let x0 = m.input("x0", Ty::sq(9, 7));
    let y0 = m.input("y0", Ty::sq(9, 7));
    let phi_a = m.input("phi_a", Ty::sq(11, 21));
    let phi_bx = m.input("phi_bx", Ty::sq(11, 21));
    let phi_by = m.input("phi_by", Ty::sq(11, 21));
    let skip = m.input("skip", Ty::bit());
    let z = m.input("z", Ty::u(zb));
    let mut pp = Pipe::new("pe", &ce);
    let half = Val::constant(Ty::sq(1, 21), 1 << 20);
    // stage 1: input registers; the half added to the offsets [PE_Zi 3]
    let z_ok = if u64::from(p.dim_z) >= 1 << zb { Val::bool(true) } else { z.lt(&Val::uint(zb, p.dim_z.into())) };
    let live = &(&in_valid & &!&skip) & &z_ok;
    let live1 = pp.reg_reset(&mut m, "live1", &pp.at(&live, 0), 0);
    let x0r = pp.reg(&mut m, "x0", &pp.at(&x0, 0));
    let y0r = pp.reg(&mut m, "y0", &pp.at(&y0, 0));
    let ar = pp.reg(&mut m, "phi_a", &pp.at(&phi_a, 0));
    let offx = pp.reg(&mut m, "offx", &pp.at(&(&phi_bx + &half), 0));
    let offy = pp.reg(&mut m, "offy", &pp.at(&(&phi_by + &half), 0));
    let zr = pp.reg(&mut m, "z", &pp.at(&z, 0));
    // stage 2: the products [PE_Zi 1] and the plane base dim_x dim_y z [PE_Zi 5]
    let live2 = pp.reg_reset(&mut m, "live2", &live1, 0);
    let px = pp.reg(&mut m, "prod_x", &pp.at(&(&x0r.v * &ar.v), 1));
    let py = pp.reg(&mut m, "prod_y", &pp.at(&(&y0r.v * &ar.v), 1));
    debug_assert_eq!(px.v.ty(), Ty::sq(20, 28));
    let plane = u64::from(p.dim_x) * u64::from(p.dim_y);
    let base = pp.reg(&mut m, "base", &pp.at(&times_const(&zr.v, plane, ab), 1));
    let offx2 = pp.delay_to(&mut m, "offx", &offx, 2);
    let offy2 = pp.delay_to(&mut m, "offy", &offy, 2);
    // stage 3: X_i + 1/2 [PE_Zi 2]
    let live3 = pp.reg_reset(&mut m, "live3", &live2, 0);
    let sx = pp.reg(&mut m, "sum_x", &pp.at(&(&px.v + &offx2.v), 2));
    let sy = pp.reg(&mut m, "sum_y", &pp.at(&(&py.v + &offy2.v), 2));
    debug_assert_eq!(sx.v.ty(), Ty::sq(21, 28));
    // stage 4: the nearest voxel [PE_Zi 3], the bounds test [PE_Zi 4], dim_x y_i
    let floor = |s: &Staged| s.v.bits(28, 21).as_signed();
    let (xi, yi) = (floor(&sx), floor(&sy));
    let zero = Val::sint(2, 0);
    let inside = |v: &Val, dim: u32| &v.ge(&zero) & &v.lt(&Val::uint(9, dim.into()));
    let vote = &(&live3.v & &inside(&xi, p.dim_x)) & &inside(&yi, p.dim_y);
    let vote4 = pp.reg_reset(&mut m, "vote4", &pp.at(&vote, 3), 0);
    let x4 = pp.reg(&mut m, "x", &pp.at(&xi.bits(0, VOXEL_BITS), 3));
    let y8 = yi.bits(0, VOXEL_BITS);
    let y4 = pp.reg(&mut m, "y", &pp.at(&y8, 3));
    let row_bits = bits_for(u64::from(p.dim_x) * 255);
    let row4 = pp.reg(&mut m, "row", &pp.at(&times_const(&y8, p.dim_x.into(), row_bits), 3));
    let base4 = pp.delay_to(&mut m, "base", &base, 4);
    // stage 5: the address [PE_Zi 5] and the outputs, 0 without a vote
    let addr = (&(&x4.v + &row4.v) + &base4.v).bits(0, ab);
    let v = &vote4.v;
    let out = |m: &mut ModuleBuilder, name: &str, x: &Val| {
        let w = x.width();
        m.register(name, &mux(v, x, &Val::uint(w, 0)).bits(0, w), Some(&ce), Some(0))
    };
    let vv = m.register("vote_valid_q", v, Some(&ce), Some(0));
    let ox = out(&mut m, "vote_x_q", &x4.v);
    let oy = out(&mut m, "vote_y_q", &y4.v);
    let oa = out(&mut m, "vote_addr_q", &addr);
    m.output_val("vote_valid", &vv);
    m.output_val("vote_x", &ox);
    m.output_val("vote_y", &oy);
    m.output_val("vote_addr", &oa);
    m.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csd_digits_sum_to_the_constant_and_are_non_adjacent() {
        for c in 1..=70_000u64 {
            let d = csd(c);
            let v: i64 = d.iter().map(|&(k, s)| i64::from(s) << k).sum();
            assert_eq!(v, c as i64, "{c}");
            assert!(d.windows(2).all(|w| w[1].0 > w[0].0 + 1), "{c}: {d:?}");
        }
        assert_eq!(csd(240), vec![(4, -1), (8, 1)]);
    }

    #[test]
    fn widths_follow_the_dimensions() {
        let p = PeZiParams { dim_x: 240, dim_y: 180, dim_z: 100 };
        assert_eq!((p.z_bits(), p.addr_bits()), (7, 23));
        assert_eq!(p.address(57, 63, 37), 1_613_577); // the spec's worked example
        let p = PeZiParams { dim_x: 256, dim_y: 256, dim_z: 256 };
        assert_eq!((p.z_bits(), p.addr_bits()), (8, 24));
        let p = PeZiParams { dim_x: 1, dim_y: 1, dim_z: 1 };
        assert_eq!((p.z_bits(), p.addr_bits()), (1, 1));
        for (x, y, z) in [(1, 1, 1), (240, 180, 100), (256, 256, 256), (3, 256, 7)] {
            let d = build("t", &PeZiParams { dim_x: x, dim_y: y, dim_z: z }).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(d.top().latency, Some(LATENCY));
            assert!(d.warnings.is_empty());
        }
    }
}
