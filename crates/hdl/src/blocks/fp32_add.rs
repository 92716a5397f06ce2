//! A pipelined IEEE 754 binary32 adder or subtractor (chosen at
//! elaboration): one result per enabled clock, [`ADD_LATENCY`] enabled
//! clocks from operands to result.
//!
//! Guarantee: the result's bits are `slamhdl_golden::float32::add` (or
//! `sub`) of the operands' bits (`docs/kzkt.md`, rules 1 to 4), in the mode
//! of [`FpMode`]: round to nearest even; IEEE mode with subnormal inputs and
//! results, flush-to-zero mode with subnormal inputs read as zeros and
//! results below `2^-126` flushed; `x - x` is `+0`; every NaN result
//! `0x7fc00000`.
//!
//! Datapath: stage 0 unpacks both operands (the subtrahend's sign flipped)
//! and orders them by magnitude (the raw 31 bits), so the larger `L` sets
//! the exponent and the sign; stage 1 aligns the smaller significand, with
//! three extra bits (guard, round, sticky: the bits shifted out are ORed
//! into the last), and adds or subtracts (`L - S >= 0`); stage 2
//! normalises by `s = min(lz, E_L)` in IEEE mode (so a result below the
//! normal range keeps the exponent of `2^-126`) or `lz` in flush-to-zero
//! mode; stage 3 rounds and packs as the multiplier does
//! ([`super::fp32_mul`]); an exact zero takes the sign of IEEE's rule.

use crate::blocks::fp32_mul::{binary_unit, round_pack, select, unpack, FpMode};
use crate::blocks::pipe::{Pipe, Staged};
use crate::module::ModuleBuilder;
use crate::value::{concat, mux, Val};
use crate::Ty;

/// Register stages from the operands to the sum.
pub const ADD_LATENCY: u32 = 4;

/// `a + b`, or `a - b` when `subtract` (32-bit raw binary32 values at any
/// stages), through `p`, into `m`; the result is at `max(stages) +
/// ADD_LATENCY`. Registers are named `<pipe>_<name>_...`.
#[track_caller]
pub fn add(m: &mut ModuleBuilder, p: &mut Pipe, name: &str, a: &Staged, b: &Staged, subtract: bool, mode: FpMode) -> Staged {
    let (na, nb) = (format!("{name}_a"), format!("{name}_b"));
    let ab = p.align(m, &[(na.as_str(), a), (nb.as_str(), b)]);
    let s0 = ab[0].stage;
    let x = ab[0].v.clone();
    let y = if subtract { &ab[1].v ^ &Val::uint(32, 0x8000_0000) } else { ab[1].v.clone() };
    // stage 0: order by magnitude, classes
    let swap = y.bits(0, 31).gt(&x.bits(0, 31));
    // both operands unpacked before the swap, and the exponent difference
    // from both orders: no value after the swap feeds back into the
    // comparison, so no synthesiser can fold the comparator's operands
    // into a loop through the swapped ones (Yosys 0.23 does, otherwise)
    let (ux, uy) = (unpack(&x, mode), unpack(&y, mode));
    let pick = |a: &Val, b: &Val| mux(&swap, a, b);
    let (l_sign, l_sig, l_exp, s_sig) = (pick(&uy.sign, &ux.sign), pick(&uy.sig, &ux.sig), pick(&uy.exp, &ux.exp), pick(&ux.sig, &uy.sig));
    let eff_sub = &ux.sign ^ &uy.sign;
    let nan = &(&ux.nan | &uy.nan) | &(&(&ux.inf & &uy.inf) & &eff_sub);
    let inf = &(&ux.inf | &uy.inf) & &!&nan;
    let diff = |a: &Val, b: &Val| (a - b).min(&Val::uint(5, 31)).bits(0, 5);
    let d = pick(&diff(&uy.exp, &ux.exp), &diff(&ux.exp, &uy.exp)); // E_L - E_S >= 0
    let cls = concat(&[nan, inf, eff_sub, l_sign]);
    let cls1 = p.reg(m, &format!("{name}_cls1"), &p.at(&cls, s0));
    let sl1 = p.reg(m, &format!("{name}_sig_l"), &p.at(&l_sig, s0));
    let ss1 = p.reg(m, &format!("{name}_sig_s"), &p.at(&s_sig, s0));
    let d1 = p.reg(m, &format!("{name}_shift"), &p.at(&d, s0));
    let el1 = p.reg(m, &format!("{name}_exp_l"), &p.at(&l_exp, s0));
    // stage 1: align (guard, round, sticky) and add or subtract
    let ext = concat(&[ss1.v.clone(), Val::uint(3, 0)]); // u27
    let shifted = ext.shr_var(&d1.v);
    let lost = shifted.shl_var_bits(&d1.v, 27).not_equals(&ext);
    let bs = &shifted | &lost.extend(Ty::u(27));
    let al = concat(&[sl1.v.clone(), Val::uint(3, 0)]);
    let sub1 = cls1.v.bit(1);
    let r = mux(&sub1, &(&al - &bs).bits(0, 28), &(&al + &bs)); // u28, L - S >= 0
    let r2 = p.reg(m, &format!("{name}_sum"), &p.at(&r, s0 + 1));
    let el2 = p.reg(m, &format!("{name}_exp_l2"), &el1);
    let cls2 = p.reg(m, &format!("{name}_cls2"), &cls1);
    // stage 2: normalise
    let rv = &r2.v;
    let lz = rv.leading_zeros(); // u5: 0..=28
    let (rn, e_base) = match mode {
        FpMode::Ieee => {
            let sh = lz.min(&el2.v); // E_L >= 1
            (rv.shl_var_bits(&sh, 28), (&el2.v - &sh).bits(0, 8))
        }
        FpMode::FlushToZero => (rv.shl_var_bits(&lz, 28), &el2.v - &lz),
    };
    let rzero = rv.is_zero();
    let rn3 = p.reg(m, &format!("{name}_norm"), &p.at(&rn, s0 + 2));
    let eb3 = p.reg(m, &format!("{name}_ebase"), &p.at(&e_base, s0 + 2));
    let z3 = p.reg(m, &format!("{name}_zero"), &p.at(&rzero, s0 + 2));
    let cls3 = p.reg(m, &format!("{name}_cls3"), &cls2);
    // stage 3: round, pack, select; an exact zero: +0 for an effective
    // subtraction, else the operands' common sign
    let mag = round_pack(&rn3.v, &Val::uint(1, 0), &eb3.v, mode);
    let c = &cls3.v;
    let sign = mux(&z3.v, &(&c.bit(0) & &!&c.bit(1)), &c.bit(0));
    let out = select(&c.bit(3), &c.bit(2), &z3.v, &sign, &mag);
    let res = p.reg(m, &format!("{name}_result"), &p.at(&out, s0 + 3));
    debug_assert_eq!(res.stage, s0 + ADD_LATENCY);
    res
}

/// A module `<name>` around [`add`] for co-simulation (the ports of
/// [`super::fp32_mul::binary_unit`]), [`ADD_LATENCY`] enabled clocks from
/// operands to result.
pub fn add_unit(name: &str, subtract: bool, mode: FpMode) -> Result<crate::ir::Design, crate::ElabError> {
    let what = if subtract { "subtractor" } else { "adder" };
    let doc = format!("IEEE 754 binary32 {what} ({mode:?}), latency {ADD_LATENCY} (slamhdl blocks::fp32_add).");
    binary_unit(name, &doc, ADD_LATENCY, "fadd", |m, p, a, b| add(m, p, "add", a, b, subtract, mode))
}
