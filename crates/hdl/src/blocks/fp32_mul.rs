//! A pipelined IEEE 754 binary32 multiplier: one product per enabled clock,
//! [`MUL_LATENCY`] enabled clocks from operands to result.
//!
//! Guarantee: the result's bits are `slamhdl_golden::float32::mul` of the
//! operands' bits (`docs/kzkt.md`, rules 1 to 4), in the mode chosen at
//! elaboration: round to nearest even; in [`FpMode::Ieee`] subnormal inputs
//! and results, in [`FpMode::FlushToZero`] subnormal inputs read as zeros
//! and results rounded below `2^-126` flushed to signed zeros; every NaN
//! result `0x7fc00000`.
//!
//! Datapath: stage 0 unpacks (a subnormal has the exponent of `2^-126` and
//! no implicit bit), classifies, and forms the exact 48-bit product of the
//! 24-bit significands (one `24 x 24` product: DSP48E1s in synthesis) and
//! `T = E_a + E_b - 126`, the biased exponent of the product's bit 47.
//! Stage 1 normalises: with `lz` the product's leading zeros, the shift is
//! `s = min(lz, T - 1)` (IEEE mode: a result below the normal range keeps
//! the exponent of `2^-126` and is shifted right by `1 - T`, the bits shifted
//! out kept as a sticky bit); flush-to-zero mode shifts by `lz` (0 or 1:
//! its operands are normal) with no limit. Stage 2 rounds: the significand
//! is bits 47..24, the round bit 23, the sticky bits below; the increment
//! is added to the packed word `E_base * 2^23 + significand`, so that a carry
//! moves a subnormal to the smallest normal and the largest finite to
//! infinity; a word at or above `0x7f800000` is infinity, and in
//! flush-to-zero mode a word below `0x00800000` (its exponent below 1) is a
//! zero. The special classes (NaN, infinity, zero) bypass the datapath.

use crate::blocks::pipe::{Pipe, Staged};
use crate::module::ModuleBuilder;
use crate::value::{concat, mux, Val};
use crate::Ty;

/// The arithmetic mode of the binary32 units (`docs/kzkt.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FpMode {
    /// IEEE 754 binary32 with subnormals.
    Ieee,
    /// Subnormal inputs read as zeros, subnormal results flushed to zeros.
    FlushToZero,
}

/// Register stages from the operands to the product.
pub const MUL_LATENCY: u32 = 3;

/// The quiet NaN every operation returns.
pub const QNAN: u128 = 0x7fc0_0000;

/// The fields and classes of one binary32 operand.
pub(crate) struct Unpacked {
    pub sign: Val,
    /// The significand with its implicit bit (0 for zeros and subnormals;
    /// 0 for a subnormal in flush-to-zero mode too), 24 bits.
    pub sig: Val,
    /// The exponent field, 1 for zeros and subnormals (`2^-126`), 8 bits.
    pub exp: Val,
    pub nan: Val,
    pub inf: Val,
    /// Zero, or in flush-to-zero mode zero or subnormal.
    pub zero: Val,
}

/// Splits `x` (32 raw bits) into its fields and classes.
pub(crate) fn unpack(x: &Val, mode: FpMode) -> Unpacked {
    let sign = x.bit(31);
    let e = x.bits(23, 8);
    let f = x.bits(0, 23);
    let e_zero = e.is_zero();
    let e_ones = e.all_ones();
    let f_zero = f.is_zero();
    let nan = &e_ones & &!&f_zero;
    let inf = &e_ones & &f_zero;
    let (zero, frac) = match mode {
        FpMode::Ieee => (&e_zero & &f_zero, f),
        FpMode::FlushToZero => (e_zero.clone(), mux(&e_zero, &Val::uint(23, 0), &f)),
    };
    let sig = concat(&[!&e_zero, frac]);
    let exp = mux(&e_zero, &Val::uint(8, 1), &e);
    Unpacked { sign, sig, exp, nan, inf, zero }
}

/// Rounds and packs: `pn` is the normalised 48-bit significand field (the
/// result's 24 bits at 47..24), `sticky_in` the bits already shifted out,
/// `e_base` the exponent field the significand's bit 23 adds to (signed in
/// flush-to-zero mode). Returns the 31-bit magnitude (infinity on overflow,
/// zero below the normal range in flush-to-zero mode).
pub(crate) fn round_pack(pn: &Val, sticky_in: &Val, e_base: &Val, mode: FpMode) -> Val {
    let w = pn.width();
    let sig = pn.bits(w - 24, 24);
    let rnd = pn.bit(w - 25);
    let sticky = &pn.bits(0, w - 25).any() | sticky_in;
    let inc = &rnd & &(&sticky | &sig.bit(0));
    let word = &(&e_base.shl(23) + &sig) + &inc;
    let inf = Val::uint(31, 0x7f80_0000);
    let over = word.ge(&Val::uint(31, 0x7f80_0000));
    let finite = match mode {
        FpMode::Ieee => word.bits(0, 31),
        FpMode::FlushToZero => {
            let under = word.lt(&Val::uint(24, 0x80_0000));
            mux(&under, &Val::uint(31, 0), &word.bits(0, 31))
        }
    };
    mux(&over, &inf, &finite)
}

/// The result for the special classes, or the datapath's: NaN, else
/// infinity, else zero (each with `sign`), else `sign` and `mag`.
pub(crate) fn select(nan: &Val, inf: &Val, zero: &Val, sign: &Val, mag: &Val) -> Val {
    let z31 = Val::uint(31, 0);
    let body = mux(inf, &Val::uint(31, 0x7f80_0000), &mux(zero, &z31, mag));
    mux(nan, &Val::uint(32, QNAN), &concat(&[sign.clone(), body]))
}

/// `a * b` (32-bit raw binary32 values at any stages), through `p`, into
/// `m`; the result is at `max(stages) + MUL_LATENCY`. Registers are named
/// `<pipe>_<name>_...`.
#[track_caller]
pub fn mul(m: &mut ModuleBuilder, p: &mut Pipe, name: &str, a: &Staged, b: &Staged, mode: FpMode) -> Staged {
    let (na, nb) = (format!("{name}_a"), format!("{name}_b"));
    let ab = p.align(m, &[(na.as_str(), a), (nb.as_str(), b)]);
    let s0 = ab[0].stage;
    let (ua, ub) = (unpack(&ab[0].v, mode), unpack(&ab[1].v, mode));
    // stage 0: classes, the exact product, T
    let sign = &ua.sign ^ &ub.sign;
    let nan = &(&ua.nan | &ub.nan) | &(&(&ua.inf & &ub.zero) | &(&ua.zero & &ub.inf));
    let inf = &(&ua.inf | &ub.inf) & &!&nan;
    let zero = &(&ua.zero | &ub.zero) & &!&(&nan | &inf);
    let prod = &ua.sig * &ub.sig; // u48, exact
    let t = &(&ua.exp + &ub.exp) - &Val::uint(7, 126); // s10: [-124, 382]
    let cls = concat(&[nan, inf, zero, sign]);
    let cls1 = p.reg(m, &format!("{name}_cls1"), &p.at(&cls, s0));
    let prod1 = p.reg(m, &format!("{name}_prod"), &p.at(&prod, s0));
    let t1 = p.reg(m, &format!("{name}_t"), &p.at(&t, s0));
    // stage 1: normalise
    let pr = &prod1.v;
    let tm1 = &t1.v - &Val::uint(1, 1); // s11
    let (pn, sticky, e_base) = match mode {
        FpMode::Ieee => {
            let lz = pr.leading_zeros(); // u6: 0..=48
            let s = lz.min(&tm1); // signed
            let right = s.lt(&Val::sint(2, 0));
            let ls = s.max(&Val::sint(2, 0)).bits(0, 6); // 0..=48 when not `right`
            let left = pr.shl_var_bits(&ls, 48);
            let rs = (&Val::uint(1, 1) - &t1.v).min(&Val::uint(6, 63)).max(&Val::uint(1, 0)).bits(0, 6);
            let shr = pr.shr_var(&rs);
            let lost = shr.shl_var_bits(&rs, 48).not_equals(pr);
            let pn = mux(&right, &shr, &left);
            let sticky = &right & &lost;
            let eb = mux(&right, &Val::sint(2, 0), &(&tm1 - &s)).max(&Val::sint(2, 0)).bits(0, 9);
            (pn, sticky, eb)
        }
        FpMode::FlushToZero => {
            // normal operands: the product's leading one is at bit 47 or 46
            let lz = !&pr.bit(47);
            let pn = mux(&lz, &pr.shl_var_bits(&Val::uint(1, 1), 48), pr);
            let eb = &tm1 - &lz; // signed, may be below zero
            (pn, Val::uint(1, 0), eb)
        }
    };
    let pn2 = p.reg(m, &format!("{name}_norm"), &p.at(&pn, s0 + 1));
    let st2 = p.reg(m, &format!("{name}_sticky"), &p.at(&sticky, s0 + 1));
    let eb2 = p.reg(m, &format!("{name}_ebase"), &p.at(&e_base, s0 + 1));
    let cls2 = p.reg(m, &format!("{name}_cls2"), &cls1);
    // stage 2: round, pack, select
    let mag = round_pack(&pn2.v, &st2.v, &eb2.v, mode);
    let c = &cls2.v;
    let out = select(&c.bit(3), &c.bit(2), &c.bit(1), &c.bit(0), &mag);
    let r = p.reg(m, &format!("{name}_result"), &p.at(&out, s0 + 2));
    debug_assert_eq!(r.stage, s0 + MUL_LATENCY);
    r
}

/// A module `<name>` around one binary32 operation for co-simulation:
/// inputs `ce`, `valid`, `a`, `b` (32 bits); outputs `valid_out` and
/// `result` (0 when `valid_out` is 0), `latency` enabled clocks after the
/// operands. `op` builds the operation on the pipeline `<pipe>` (the
/// [`mul`] or [`super::fp32_add::add`] of the operands at stage 0).
pub(crate) fn binary_unit(
    name: &str,
    doc: &str,
    latency: u32,
    pipe: &str,
    op: impl FnOnce(&mut ModuleBuilder, &mut Pipe, &Staged, &Staged) -> Staged,
) -> Result<crate::ir::Design, crate::ElabError> {
    let mut m = ModuleBuilder::new(name);
    m.set_doc(doc);
    m.set_latency(latency);
    let ce = m.input("ce", Ty::bit());
    let valid = m.input("valid", Ty::bit());
    let a = m.input("a", Ty::u(32));
    let b = m.input("b", Ty::u(32));
    let mut p = Pipe::new(pipe, &ce);
    let (sa, sb) = (p.at(&a, 0), p.at(&b, 0));
    let r = op(&mut m, &mut p, &sa, &sb);
    let mut v = p.at(&valid, 0);
    for k in 0..latency {
        v = p.reg_reset(&mut m, &format!("valid{k}"), &v, 0);
    }
    m.output_val("valid_out", &v.v);
    m.output_val("result", &mux(&v.v, &r.v, &Val::uint(32, 0)));
    m.finish()
}

/// A module `<name>` around [`mul`] for co-simulation ([`binary_unit`]'s
/// ports), [`MUL_LATENCY`] enabled clocks from operands to result.
pub fn mul_unit(name: &str, mode: FpMode) -> Result<crate::ir::Design, crate::ElabError> {
    let doc = format!("IEEE 754 binary32 multiplier ({mode:?}), latency {MUL_LATENCY} (slamhdl blocks::fp32_mul).");
    binary_unit(name, &doc, MUL_LATENCY, "fmul", |m, p, a, b| mul(m, p, "mul", a, b, mode))
}
