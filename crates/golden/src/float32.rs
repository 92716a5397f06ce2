//! IEEE 754 binary32 multiply, add and subtract as the EKF update's
//! floating-point PEs compute them (issue 13, `docs/kzkt.md`), in two modes.
//!
//! Rules (numbered as in the tests):
//!
//! 1. **IEEE mode** is IEEE 754-2019 binary32 with round to nearest, ties
//!    to even: subnormal inputs and results, signed zeros, infinities, and
//!    the invalid operations (`inf - inf`, `0 * inf`) give NaN. Rust's `f32`
//!    arithmetic is exactly that, so it is the model.
//! 2. **Every NaN result is the quiet NaN `0x7fc00000`** ([`QNAN`]), whatever
//!    the NaN inputs' signs and payloads, in both modes: outputs are then
//!    byte-identical across engines.
//! 3. **Flush-to-zero mode** (Xilinx's Floating-Point Operator without
//!    denormal support): a subnormal input reads as a zero of its sign; the
//!    exact result is rounded to nearest even to a 24-bit significand with
//!    an unbounded exponent; a finite nonzero result whose rounded magnitude
//!    is below `2^-126` (the smallest normal) becomes a zero of the exact
//!    result's sign; overflow gives infinity as in IEEE mode. (Rounding with
//!    an unbounded exponent, then flushing, is what a datapath without a
//!    denormalizing shifter does; it differs from "round as IEEE, then
//!    flush" only for exact magnitudes in `[2^-126 - 2^-150, 2^-126 -
//!    2^-151]`, which IEEE rounds up to `2^-126` and this mode flushes.)
//! 4. The sign of an exact zero result is IEEE's in both modes: `x + (-x)`
//!    and `x - x` are `+0`, `(-0) + (-0)` is `-0`, a product's zero has the
//!    exclusive or of the signs.
//!
//! The flush-to-zero model is exact: a product of two 24-bit significands is
//! exact in `f64` (48 bits), so its rounding to 24 bits can be done by `f64
//! -> f32` after scaling by a power of two into the normal range; a sum or
//! difference of two normal binary32 values whose magnitude is below
//! `2^-126` is a multiple of `2^-149` below `2^-126`, so it is exact and
//! IEEE's result is already the exact one.

/// The one NaN every operation returns (rule 2).
pub const QNAN: u32 = 0x7fc0_0000;

/// The arithmetic mode of the floating-point units.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FloatMode {
    /// IEEE 754 binary32 with subnormals (rule 1).
    Ieee,
    /// Subnormal inputs and results flushed to zero (rule 3).
    FlushToZero,
}

/// The smallest positive normal, `2^-126`.
const MIN_NORMAL: f64 = 1.175_494_350_822_287_5e-38;

/// Rule 2: any NaN becomes [`QNAN`].
fn canon(x: f32) -> u32 {
    if x.is_nan() {
        QNAN
    } else {
        x.to_bits()
    }
}

/// Rule 3's input rule: a subnormal reads as a zero of its sign.
pub fn daz(bits: u32) -> f32 {
    let x = f32::from_bits(bits);
    if x.is_subnormal() {
        f32::from_bits(bits & 0x8000_0000)
    } else {
        x
    }
}

/// A zero with the sign of `x`.
fn signed_zero(x: f64) -> f32 {
    if x.is_sign_negative() {
        -0.0
    } else {
        0.0
    }
}

/// Rule 3's output rule for an exact nonzero finite value `exact` (held
/// exactly in an `f64`): round to 24 bits with an unbounded exponent; below
/// `2^-126` a signed zero.
fn ftz_round(exact: f64) -> f32 {
    if exact.abs() >= MIN_NORMAL {
        // in f32's normal range (or above: `as` rounds to nearest even and
        // overflows to infinity)
        return exact as f32;
    }
    // scale into the normal range (exact: a power of two), round there
    let scale = 2f64.powi(100);
    let r = ((exact * scale) as f32) as f64 / scale;
    if r.abs() >= MIN_NORMAL {
        r as f32
    } else {
        signed_zero(exact)
    }
}

/// `a * b` in `mode`, as bits.
pub fn mul(mode: FloatMode, a: u32, b: u32) -> u32 {
    match mode {
        FloatMode::Ieee => canon(f32::from_bits(a) * f32::from_bits(b)),
        FloatMode::FlushToZero => {
            let (x, y) = (daz(a), daz(b));
            let p = x * y;
            if !p.is_finite() || x == 0.0 || y == 0.0 {
                // NaN, infinity, overflow, or an exact zero: IEEE's
                return canon(p);
            }
            canon(ftz_round(x as f64 * y as f64))
        }
    }
}

/// `a + b` in `mode`, as bits.
pub fn add(mode: FloatMode, a: u32, b: u32) -> u32 {
    match mode {
        FloatMode::Ieee => canon(f32::from_bits(a) + f32::from_bits(b)),
        FloatMode::FlushToZero => {
            let s = daz(a) + daz(b);
            if s.is_subnormal() {
                // exact (see the module documentation): its sign is the result's
                canon(signed_zero(s as f64))
            } else {
                canon(s)
            }
        }
    }
}

/// `a - b` in `mode`, as bits (`a + (-b)`: the sign of `b` flipped, also
/// for a NaN, which gives [`QNAN`] anyway).
pub fn sub(mode: FloatMode, a: u32, b: u32) -> u32 {
    add(mode, a, b ^ 0x8000_0000)
}

#[cfg(test)]
mod tests {
    use super::*;

    const M: FloatMode = FloatMode::FlushToZero;
    const I: FloatMode = FloatMode::Ieee;

    fn f(x: f32) -> u32 {
        x.to_bits()
    }

    #[test]
    fn rule_1_ieee_mode_is_f32() {
        assert_eq!(mul(I, f(1.5), f(-2.0)), f(-3.0));
        assert_eq!(add(I, f(1.0), f(f32::EPSILON / 2.0)), f(1.0)); // tie to even
        assert_eq!(add(I, f(1.0 + f32::EPSILON), f(f32::EPSILON / 2.0)), f(1.0 + 2.0 * f32::EPSILON));
        // a subnormal result
        assert_eq!(mul(I, f(f32::MIN_POSITIVE), f(0.5)), 0x0040_0000);
        assert_eq!(add(I, f(f32::MAX), f(f32::MAX)), f(f32::INFINITY));
    }

    #[test]
    fn rule_2_every_nan_is_the_quiet_nan() {
        for m in [I, M] {
            assert_eq!(add(m, f(f32::INFINITY), f(f32::NEG_INFINITY)), QNAN);
            assert_eq!(mul(m, f(0.0), f(f32::INFINITY)), QNAN);
            assert_eq!(mul(m, 0xffc0_1234, f(1.0)), QNAN);
            assert_eq!(sub(m, f(1.0), 0x7f80_0001), QNAN);
            assert_eq!(sub(m, f(f32::INFINITY), f(f32::INFINITY)), QNAN);
        }
    }

    #[test]
    fn rule_3_flush_to_zero() {
        // subnormal inputs are zeros of their sign
        assert_eq!(mul(M, 0x0000_0001, f(1.0)), f(0.0));
        assert_eq!(mul(M, 0x8000_0001, f(1.0)), f(-0.0));
        assert_eq!(add(M, 0x0040_0000, 0x0040_0000), f(0.0));
        assert_eq!(add(M, 0x8040_0000, f(-0.0)), f(-0.0));
        // a subnormal result is a zero of its sign
        assert_eq!(mul(M, f(f32::MIN_POSITIVE), f(-0.5)), f(-0.0));
        assert_eq!(sub(M, f(f32::MIN_POSITIVE * 1.5), f(f32::MIN_POSITIVE)), f(0.0));
        assert_eq!(sub(M, f(f32::MIN_POSITIVE), f(f32::MIN_POSITIVE * 1.5)), f(-0.0));
        // the smallest normal stays
        assert_eq!(mul(M, f(f32::MIN_POSITIVE * 2.0), f(0.5)), f(f32::MIN_POSITIVE));
        assert_eq!(mul(M, f(1.0e30), f(1.0e30)), f(f32::INFINITY));
    }

    #[test]
    fn rule_3_rounds_with_an_unbounded_exponent() {
        let below_one = f32::from_bits(0x3f7f_ffff); // 1 - 2^-24
        let y = f32::from_bits(0x0080_0001); // 2^-126 (1 + 2^-23)
        // 2^-126 (1 + 2^-24 - 2^-47): normal, rounds down to 2^-126
        assert_eq!(mul(M, f(below_one), f(y)), f(f32::MIN_POSITIVE));
        // 2^-126 - 2^-150: IEEE rounds it up to 2^-126 (a tie on the 2^-149
        // grid, to even); with an unbounded exponent it is representable
        // and below 2^-126: flushed
        assert_eq!(mul(I, f(below_one), f(f32::MIN_POSITIVE)), f(f32::MIN_POSITIVE));
        assert_eq!(mul(M, f(below_one), f(f32::MIN_POSITIVE)), f(0.0));
        assert_eq!(mul(M, f(-below_one), f(f32::MIN_POSITIVE)), f(-0.0));
        // 2^-126 (1 - 2^-46): below 2^-126, but 24 bits round it up to 2^-126: kept
        let x = f32::from_bits(0x3f7f_fffe); // 1 - 2^-23
        assert!((x as f64) * (y as f64) < MIN_NORMAL);
        assert_eq!(mul(M, f(x), f(y)), f(f32::MIN_POSITIVE));
        assert_eq!(mul(M, f(-x), f(y)), f(-f32::MIN_POSITIVE));
    }

    #[test]
    fn rule_4_signed_zeros() {
        for m in [I, M] {
            assert_eq!(add(m, f(1.5), f(-1.5)), f(0.0));
            assert_eq!(sub(m, f(-2.0), f(-2.0)), f(0.0));
            assert_eq!(add(m, f(-0.0), f(-0.0)), f(-0.0));
            assert_eq!(sub(m, f(-0.0), f(0.0)), f(-0.0));
            assert_eq!(mul(m, f(-0.0), f(3.0)), f(-0.0));
            assert_eq!(mul(m, f(-0.0), f(-3.0)), f(0.0));
        }
    }

    #[test]
    fn flush_to_zero_equals_ieee_away_from_the_subnormals() {
        let mut s = 0x1234_5678_9abc_def0u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        for _ in 0..200_000 {
            let r = next();
            let (a, b) = (r as u32, (r >> 32) as u32);
            for (op, g) in [(mul as fn(FloatMode, u32, u32) -> u32, 0), (add, 1), (sub, 2)] {
                let (ri, rm) = (op(I, a, b), op(M, a, b));
                let (fa, fb, fi) = (f32::from_bits(a), f32::from_bits(b), f32::from_bits(ri));
                let tiny = |x: f32| x != 0.0 && x.abs() < f32::MIN_POSITIVE * 2.0;
                if !tiny(fa) && !tiny(fb) && !tiny(fi) {
                    assert_eq!(ri, rm, "op {g}: {a:08x} {b:08x}");
                }
                let fm = f32::from_bits(rm);
                assert!(!fm.is_subnormal(), "op {g}: {a:08x} {b:08x}: {rm:08x}");
            }
        }
    }
}
