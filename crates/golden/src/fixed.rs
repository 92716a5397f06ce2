//! Reference fixed-point narrowing: rounding, overflow handling and format
//! conversion, used to test the hardware DSL's fixed-point types.
//!
//! # Representation
//!
//! A fixed-point value is an integer `v` (held in `i128`) standing for the
//! real number `v / 2^frac`. A format is `(signed, width, frac)`: `width` bits
//! in total, `frac` of them after the binary point. Its integer range is
//! `-2^(width-1) ..= 2^(width-1) - 1` when signed and `0 ..= 2^width - 1` when
//! unsigned.
//!
//! # Rules
//!
//! * [`round_shift`] divides by `2^shift` and rounds the exact quotient to an
//!   integer with the chosen [`Round`] mode.
//! * [`fit`] brings an integer into a format's range with the chosen
//!   [`Overflow`] mode: `Wrap` keeps the low `width` bits (the value modulo
//!   `2^width`, read as two's complement when signed), `Saturate` clamps to the
//!   nearest end of the range.
//! * [`quantize`] converts between formats: when `to_frac >= from_frac` the
//!   value is multiplied by `2^(to_frac - from_frac)` exactly (no rounding
//!   happens); otherwise it is [`round_shift`]ed by `from_frac - to_frac`. Then
//!   the result is [`fit`] into the target format.
//!
//! All arithmetic is exact integer arithmetic; no floating point is used.
//! Supported widths: 1 ..= 128 signed, 1 ..= 127 unsigned (so that every range
//! is representable in `i128`); shifts of [`round_shift`]: 0 ..= 126.

/// How to round a quotient that is not an integer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Round {
    /// Toward minus infinity (what an arithmetic right shift does).
    Floor,
    /// Toward zero (truncation of the magnitude).
    TowardZero,
    /// To the nearest integer; halves toward plus infinity (`+0.5` → 1,
    /// `-0.5` → 0).
    HalfUp,
    /// To the nearest integer; halves away from zero (`+0.5` → 1, `-0.5` → -1).
    HalfAwayFromZero,
    /// To the nearest integer; halves to the even neighbour (`0.5` → 0,
    /// `1.5` → 2, `-2.5` → -2).
    HalfEven,
}

impl Round {
    /// Every mode, for table-driven tests.
    pub const ALL: [Round; 5] = [
        Round::Floor,
        Round::TowardZero,
        Round::HalfUp,
        Round::HalfAwayFromZero,
        Round::HalfEven,
    ];
}

/// What to do with a value outside the target range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Overflow {
    /// Keep the low `width` bits: two's complement modulo `2^width`.
    Wrap,
    /// Clamp to the nearest end of the range.
    Saturate,
}

/// The integer range `(min, max)` of a `width`-bit format.
///
/// # Panics
/// If `width` is 0, above 128 (signed) or above 127 (unsigned).
pub fn range(signed: bool, width: u32) -> (i128, i128) {
    check_width(signed, width);
    if signed {
        if width == 128 {
            (i128::MIN, i128::MAX)
        } else {
            let half = 1i128 << (width - 1); // 2^(width-1), at most 2^126
            (-half, half - 1)
        }
    } else if width == 127 {
        (0, i128::MAX)
    } else {
        (0, (1i128 << width) - 1)
    }
}

fn check_width(signed: bool, width: u32) {
    let max = if signed { 128 } else { 127 };
    assert!(
        (1..=max).contains(&width),
        "fixed: {} width {width} is out of range 1..={max}",
        if signed { "signed" } else { "unsigned" }
    );
}

/// `v / 2^shift` rounded to an integer with `mode`. Exact for every `v`,
/// negative values included.
///
/// Written as `v = q * 2^shift + r` with `q = floor(v / 2^shift)` and
/// `0 <= r < 2^shift`, so the exact quotient is `q + r / 2^shift` with a
/// fractional part `r / 2^shift` in `[0, 1)`; the modes then choose between
/// `q` and `q + 1`.
///
/// # Panics
/// If `shift > 126`.
pub fn round_shift(v: i128, shift: u32, mode: Round) -> i128 {
    assert!(
        shift <= 126,
        "fixed::round_shift: shift {shift} is above 126"
    );
    let d = 1i128 << shift; // 2^shift > 0
    let q = v.div_euclid(d); // floor, since d > 0
    let r = v.rem_euclid(d); // 0 <= r < d
    if r == 0 {
        return q; // exact: every mode agrees
    }
    // Now q < v / 2^shift < q + 1. Compare the fraction r/d with 1/2 via 2r
    // against d (2r < 2^127, no overflow).
    let twice_r = 2 * r;
    let up = match mode {
        Round::Floor => false,
        // v > 0 means q >= 0 and truncation is floor; v < 0 truncation is q + 1.
        Round::TowardZero => v < 0,
        Round::HalfUp => twice_r >= d,
        Round::HalfAwayFromZero => twice_r > d || (twice_r == d && v > 0),
        Round::HalfEven => twice_r > d || (twice_r == d && q % 2 != 0),
    };
    if up {
        q + 1 // q <= i128::MAX / 2 here since shift >= 1
    } else {
        q
    }
}

/// Brings `v` into the range of a `width`-bit format (signed or unsigned).
///
/// `Wrap`: the unique value of the range congruent to `v` modulo `2^width`.
/// `Saturate`: `v` clamped to the range.
///
/// # Panics
/// If `width` is 0, above 128 (signed) or above 127 (unsigned).
pub fn fit(v: i128, signed: bool, width: u32, mode: Overflow) -> i128 {
    let (min, max) = range(signed, width);
    match mode {
        Overflow::Saturate => v.clamp(min, max),
        Overflow::Wrap => {
            // The two's complement bits of v, modulo 2^128, then modulo 2^width
            // (2^width divides 2^128, so this is v modulo 2^width).
            let bits = v as u128;
            let low = if width == 128 {
                bits
            } else {
                bits & ((1u128 << width) - 1)
            };
            // low is the representative in 0 .. 2^width.
            if signed && width < 128 && low >> (width - 1) & 1 == 1 {
                // Upper half of 0 .. 2^width: subtract 2^width, i.e. low - 2^width.
                // Computed as -(2^width - low), where 0 < 2^width - low <= 2^(width-1).
                let complement = (1u128 << width) - low;
                -(complement as i128)
            } else {
                // Unsigned (low < 2^127 as width <= 127), or signed and in the
                // lower half, or width 128 signed where `as` reinterprets the bits.
                low as i128
            }
        }
    }
}

/// Converts `v` (meaning `v / 2^from_frac`) to the format
/// `(to_signed, to_width, to_frac)`: an exact left shift when
/// `to_frac >= from_frac`, else [`round_shift`] by `from_frac - to_frac` with
/// `round`; then [`fit`] with `ovf`.
///
/// An exact left shift whose result does not fit in `i128` is still handled
/// exactly: under `Saturate` the (huge) result clamps to the end of the range
/// given by the sign of `v`; under `Wrap` only the result modulo `2^to_width`
/// matters, and it equals the product computed modulo `2^128`.
///
/// # Panics
/// On an unsupported width (see [`fit`]) or a right shift above 126.
pub fn quantize(
    v: i128,
    from_frac: u32,
    to_signed: bool,
    to_width: u32,
    to_frac: u32,
    round: Round,
    ovf: Overflow,
) -> i128 {
    if to_frac >= from_frac {
        let k = to_frac - from_frac;
        let exact = if k < 127 {
            v.checked_mul(1i128 << k)
        } else {
            None
        };
        match exact {
            Some(x) => fit(x, to_signed, to_width, ovf),
            None if v == 0 => fit(0, to_signed, to_width, ovf),
            None => match ovf {
                Overflow::Saturate => {
                    let (min, max) = range(to_signed, to_width);
                    if v > 0 {
                        max
                    } else {
                        min
                    }
                }
                Overflow::Wrap => {
                    let modulo_2_128 = if k < 128 { v.wrapping_shl(k) } else { 0 };
                    fit(modulo_2_128, to_signed, to_width, ovf)
                }
            },
        }
    } else {
        let shifted = round_shift(v, from_frac - to_frac, round);
        fit(shifted, to_signed, to_width, ovf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use Overflow::*;
    use Round::*;

    /// Hand-worked table: value in quarters (frac = 2), then the expected
    /// integer for Floor, TowardZero, HalfUp, HalfAwayFromZero, HalfEven.
    const ROUNDING_TABLE: [(f64, i128, [i128; 5]); 22] = [
        (0.0, 0, [0, 0, 0, 0, 0]),
        (1.0, 4, [1, 1, 1, 1, 1]),
        (-1.0, -4, [-1, -1, -1, -1, -1]),
        (0.25, 1, [0, 0, 0, 0, 0]),
        (-0.25, -1, [-1, 0, 0, 0, 0]),
        (0.5, 2, [0, 0, 1, 1, 0]),
        (-0.5, -2, [-1, 0, 0, -1, 0]),
        (0.75, 3, [0, 0, 1, 1, 1]),
        (-0.75, -3, [-1, 0, -1, -1, -1]),
        (1.25, 5, [1, 1, 1, 1, 1]),
        (-1.25, -5, [-2, -1, -1, -1, -1]),
        (1.5, 6, [1, 1, 2, 2, 2]),
        (-1.5, -6, [-2, -1, -1, -2, -2]),
        (1.75, 7, [1, 1, 2, 2, 2]),
        (-1.75, -7, [-2, -1, -2, -2, -2]),
        (2.5, 10, [2, 2, 3, 3, 2]),
        (-2.5, -10, [-3, -2, -2, -3, -2]),
        (3.5, 14, [3, 3, 4, 4, 4]),
        (-3.5, -14, [-4, -3, -3, -4, -4]),
        (7.75, 31, [7, 7, 8, 8, 8]),
        (-7.75, -31, [-8, -7, -8, -8, -8]),
        (-8.0, -32, [-8, -8, -8, -8, -8]),
    ];

    #[test]
    fn rounding_table() {
        for (real, quarters, expected) in ROUNDING_TABLE {
            assert_eq!(quarters as f64 / 4.0, real, "table entry is consistent");
            for (mode, want) in Round::ALL.into_iter().zip(expected) {
                assert_eq!(round_shift(quarters, 2, mode), want, "{real} {mode:?}");
            }
        }
    }

    #[test]
    fn rounding_with_other_shifts() {
        // shift 0 is the identity.
        for mode in Round::ALL {
            for v in [-5, -1, 0, 1, 7, i128::MIN, i128::MAX] {
                assert_eq!(round_shift(v, 0, mode), v);
            }
        }
        // shift 1: halves. -1/2, 1/2, 3/2, -3/2.
        assert_eq!(Round::ALL.map(|m| round_shift(-1, 1, m)), [-1, 0, 0, -1, 0]);
        assert_eq!(Round::ALL.map(|m| round_shift(1, 1, m)), [0, 0, 1, 1, 0]);
        assert_eq!(Round::ALL.map(|m| round_shift(3, 1, m)), [1, 1, 2, 2, 2]);
        assert_eq!(
            Round::ALL.map(|m| round_shift(-3, 1, m)),
            [-2, -1, -1, -2, -2]
        );
        // shift 3: 5/8 = 0.625, -5/8, 4/8 = 0.5, 12/8 = 1.5, 3/8 = 0.375.
        assert_eq!(Round::ALL.map(|m| round_shift(5, 3, m)), [0, 0, 1, 1, 1]);
        assert_eq!(
            Round::ALL.map(|m| round_shift(-5, 3, m)),
            [-1, 0, -1, -1, -1]
        );
        assert_eq!(Round::ALL.map(|m| round_shift(4, 3, m)), [0, 0, 1, 1, 0]);
        assert_eq!(Round::ALL.map(|m| round_shift(12, 3, m)), [1, 1, 2, 2, 2]);
        assert_eq!(Round::ALL.map(|m| round_shift(3, 3, m)), [0, 0, 0, 0, 0]);
        assert_eq!(Round::ALL.map(|m| round_shift(-3, 3, m)), [-1, 0, 0, 0, 0]);
        // Extremes.
        assert_eq!(round_shift(i128::MIN, 126, Floor), -2);
        assert_eq!(round_shift(i128::MAX, 126, Floor), 1);
        assert_eq!(round_shift(i128::MAX, 126, HalfUp), 2);
        assert_eq!(round_shift(i128::MIN, 126, HalfEven), -2);
        assert_eq!(round_shift(-1, 126, TowardZero), 0);
        assert_eq!(round_shift(-1, 126, Floor), -1);
        assert_eq!(round_shift(i64::MIN as i128, 63, Floor), -1);
        assert_eq!(round_shift(u64::MAX as i128, 64, HalfUp), 1);
        assert_eq!(round_shift(u64::MAX as i128, 64, Floor), 0);
    }

    #[test]
    #[should_panic(expected = "shift 127")]
    fn round_shift_rejects_shift_127() {
        round_shift(1, 127, Floor);
    }

    #[test]
    fn ranges() {
        assert_eq!(range(true, 4), (-8, 7));
        assert_eq!(range(false, 4), (0, 15));
        assert_eq!(range(true, 1), (-1, 0));
        assert_eq!(range(false, 1), (0, 1));
        assert_eq!(range(true, 64), (i64::MIN as i128, i64::MAX as i128));
        assert_eq!(range(false, 64), (0, u64::MAX as i128));
        assert_eq!(range(true, 128), (i128::MIN, i128::MAX));
        assert_eq!(range(false, 127), (0, i128::MAX));
    }

    #[test]
    #[should_panic(expected = "unsigned width 128")]
    fn unsigned_128_is_unsupported() {
        range(false, 128);
    }

    #[test]
    #[should_panic(expected = "signed width 0")]
    fn width_0_is_unsupported() {
        fit(0, true, 0, Wrap);
    }

    #[test]
    fn q4_signed_wrap_and_saturate() {
        // Q4.0 signed: -8 ..= 7.
        let cases: [(i128, i128, i128); 12] = [
            // v, wrap, saturate
            (0, 0, 0),
            (7, 7, 7),
            (-8, -8, -8),
            (8, -8, 7),
            (9, -7, 7),
            (15, -1, 7),
            (16, 0, 7),
            (17, 1, 7),
            (-9, 7, -8),
            (-16, 0, -8),
            (-17, -1, -8),
            (100, 4, 7), // 100 = 6 * 16 + 4
        ];
        for (v, wrap, sat) in cases {
            assert_eq!(fit(v, true, 4, Wrap), wrap, "wrap {v}");
            assert_eq!(fit(v, true, 4, Saturate), sat, "saturate {v}");
        }
    }

    #[test]
    fn q4_unsigned_wrap_and_saturate() {
        let cases: [(i128, i128, i128); 8] = [
            (0, 0, 0),
            (15, 15, 15),
            (16, 0, 15),
            (17, 1, 15),
            (-1, 15, 0),
            (-16, 0, 0),
            (-17, 15, 0),
            (100, 4, 15),
        ];
        for (v, wrap, sat) in cases {
            assert_eq!(fit(v, false, 4, Wrap), wrap, "wrap {v}");
            assert_eq!(fit(v, false, 4, Saturate), sat, "saturate {v}");
        }
    }

    #[test]
    fn wide_wrap_and_saturate() {
        let i64min = i64::MIN as i128;
        let i64max = i64::MAX as i128;
        let u64max = u64::MAX as i128;
        assert_eq!(fit(i64max + 1, true, 64, Wrap), i64min);
        assert_eq!(fit(i64min - 1, true, 64, Wrap), i64max);
        assert_eq!(fit(i64max + 1, true, 64, Saturate), i64max);
        assert_eq!(fit(i64min - 1, true, 64, Saturate), i64min);
        assert_eq!(fit(-1, false, 64, Wrap), u64max);
        assert_eq!(fit(u64max + 1, false, 64, Wrap), 0);
        assert_eq!(fit(-1, false, 64, Saturate), 0);
        assert_eq!(fit(u64max + 5, false, 64, Saturate), u64max);
        assert_eq!(fit(u64max, true, 64, Wrap), -1);
        assert_eq!(fit(i128::MIN, true, 64, Wrap), 0);
        assert_eq!(fit(i128::MAX, true, 64, Wrap), -1);
        assert_eq!(fit(i128::MAX, false, 64, Wrap), u64max);
        assert_eq!(fit(i128::MIN, true, 128, Wrap), i128::MIN);
        assert_eq!(fit(-1, false, 127, Wrap), i128::MAX);
        assert_eq!(fit(i128::MIN, false, 127, Wrap), 0);
        assert_eq!(fit(i128::MIN, true, 127, Wrap), 0);
        assert_eq!(fit(i128::MAX, true, 127, Wrap), -1);
        assert_eq!(fit(1i128 << 126, true, 127, Wrap), -(1i128 << 126));
        // Width 1 signed holds -1 and 0.
        assert_eq!(fit(1, true, 1, Wrap), -1);
        assert_eq!(fit(2, true, 1, Wrap), 0);
        assert_eq!(fit(1, true, 1, Saturate), 0);
        assert_eq!(fit(-5, true, 1, Saturate), -1);
        for width in [8u32, 16, 32, 64] {
            for v in [-300i128, -129, -128, -1, 0, 127, 128, 255, 256, 70000] {
                assert_eq!(
                    fit(v, true, width, Wrap),
                    wrap_native(v, true, width),
                    "{v} s{width}"
                );
                assert_eq!(
                    fit(v, false, width, Wrap),
                    wrap_native(v, false, width),
                    "{v} u{width}"
                );
            }
        }
    }

    /// Wrapping by Rust's own casts for the native widths.
    fn wrap_native(v: i128, signed: bool, width: u32) -> i128 {
        match (signed, width) {
            (true, 8) => v as i8 as i128,
            (true, 16) => v as i16 as i128,
            (true, 32) => v as i32 as i128,
            (true, 64) => v as i64 as i128,
            (false, 8) => v as u8 as i128,
            (false, 16) => v as u16 as i128,
            (false, 32) => v as u32 as i128,
            (false, 64) => v as u64 as i128,
            _ => unreachable!(),
        }
    }

    #[test]
    fn quantize_examples() {
        // 1.5 in Q.8 (384) to Q.1: exactly 3.
        assert_eq!(quantize(384, 8, true, 8, 1, Floor, Wrap), 3);
        // 7.75 (Q4.2 signed, v = 31) to Q4.0 signed.
        assert_eq!(quantize(31, 2, true, 4, 0, Floor, Saturate), 7);
        assert_eq!(quantize(31, 2, true, 4, 0, HalfUp, Saturate), 7); // 8 saturates
        assert_eq!(quantize(31, 2, true, 4, 0, HalfUp, Wrap), -8); // 8 wraps
        assert_eq!(quantize(-31, 2, true, 4, 0, HalfUp, Wrap), -8);
        assert_eq!(quantize(-33, 2, true, 4, 0, Floor, Saturate), -8); // -9 clamps
        assert_eq!(quantize(-33, 2, true, 4, 0, Floor, Wrap), 7); // -9 wraps
                                                                  // -0.5 (Q.1, v = -1) to unsigned Q4.0.
        assert_eq!(quantize(-1, 1, false, 4, 0, HalfUp, Saturate), 0);
        assert_eq!(quantize(-1, 1, false, 4, 0, Floor, Saturate), 0);
        assert_eq!(quantize(-1, 1, false, 4, 0, Floor, Wrap), 15);
        assert_eq!(quantize(-1, 1, false, 4, 0, HalfAwayFromZero, Wrap), 15);
        assert_eq!(quantize(-1, 1, false, 4, 0, HalfEven, Wrap), 0);
        // Exact left shifts: 3 (Q.0) to Q8.4: 48; 8 to signed 8-bit Q.4: 128.
        assert_eq!(quantize(3, 0, true, 8, 4, Floor, Wrap), 48);
        assert_eq!(quantize(8, 0, true, 8, 4, Floor, Wrap), -128);
        assert_eq!(quantize(8, 0, true, 8, 4, Floor, Saturate), 127);
        assert_eq!(quantize(-8, 0, true, 8, 4, HalfEven, Saturate), -128);
        assert_eq!(quantize(-9, 0, true, 8, 4, HalfEven, Saturate), -128);
        // Same frac: only the fit.
        assert_eq!(quantize(300, 5, false, 8, 5, HalfEven, Wrap), 44);
        assert_eq!(quantize(300, 5, false, 8, 5, HalfEven, Saturate), 255);
        // 64-bit formats.
        let i64min = i64::MIN as i128;
        assert_eq!(quantize(i64min, 0, true, 64, 0, Floor, Wrap), i64min);
        assert_eq!(quantize(i64min, 0, true, 64, 1, Floor, Wrap), 0); // -2^64 mod 2^64
        assert_eq!(quantize(i64min, 0, true, 64, 1, Floor, Saturate), i64min);
        assert_eq!(quantize(i64min, 1, true, 64, 0, Floor, Wrap), i64min / 2);
        assert_eq!(
            quantize(u64::MAX as i128, 32, false, 64, 0, HalfUp, Wrap),
            1 << 32
        );
    }

    #[test]
    fn quantize_left_shift_beyond_i128() {
        // v * 2^k does not fit in i128: wrap keeps the product modulo 2^width.
        assert_eq!(quantize(1, 0, true, 64, 127, Floor, Wrap), 0);
        assert_eq!(quantize(1, 0, true, 128, 127, Floor, Wrap), i128::MIN);
        assert_eq!(quantize(3, 0, true, 128, 126, Floor, Wrap), -(1i128 << 126));
        assert_eq!(quantize(i128::MAX, 0, true, 64, 100, Floor, Wrap), 0);
        assert_eq!(quantize(i128::MAX, 0, true, 64, 200, Floor, Wrap), 0);
        assert_eq!(quantize(-1, 10, false, 8, 140, Floor, Wrap), 0);
        // (2^60 + 1) * 2^70 = 2^130 + 2^70: modulo 2^127 that is 2^70.
        assert_eq!(
            quantize((1i128 << 60) + 1, 0, false, 127, 70, Floor, Wrap),
            1i128 << 70
        );
        // Saturate: the sign of v picks the end.
        assert_eq!(
            quantize(1, 0, true, 64, 127, Floor, Saturate),
            i64::MAX as i128
        );
        assert_eq!(
            quantize(-1, 0, true, 64, 127, Floor, Saturate),
            i64::MIN as i128
        );
        assert_eq!(quantize(-1, 0, false, 64, 200, Floor, Saturate), 0);
        assert_eq!(quantize(0, 0, true, 64, 200, Floor, Saturate), 0);
        assert_eq!(quantize(0, 0, true, 64, 200, Floor, Wrap), 0);
    }

    // Independent cross-checks by floating point (exact for these magnitudes:
    // |v| < 2^40 and shifts < 12 keep every value and half exactly
    // representable in f64), by repeated addition of 2^width, and by Euclidean
    // remainder.

    fn float_round(v: i128, shift: u32, mode: Round) -> i128 {
        let x = v as f64 / (1u64 << shift) as f64;
        let r = match mode {
            Floor => x.floor(),
            TowardZero => x.trunc(),
            HalfUp => (x + 0.5).floor(),
            HalfAwayFromZero => x.round(),
            HalfEven => x.round_ties_even(),
        };
        r as i128
    }

    fn naive_wrap(mut v: i128, signed: bool, width: u32) -> i128 {
        let (min, max) = range(signed, width);
        let m = 1i128 << width;
        while v > max {
            v -= m;
        }
        while v < min {
            v += m;
        }
        v
    }

    proptest! {
        #[test]
        fn round_shift_matches_float(v in -(1i128 << 40)..(1i128 << 40), shift in 0u32..12, mode in 0usize..5) {
            let mode = Round::ALL[mode];
            prop_assert_eq!(round_shift(v, shift, mode), float_round(v, shift, mode));
        }

        #[test]
        fn round_shift_is_within_one_of_floor(v in any::<i128>(), shift in 1u32..=126, mode in 0usize..5) {
            let mode = Round::ALL[mode];
            let r = round_shift(v, shift, mode);
            let f = v >> shift; // arithmetic shift is floor
            prop_assert!(r == f || r == f + 1);
            prop_assert_eq!(round_shift(v, shift, Floor), f);
        }

        #[test]
        fn fit_matches_naive(v in -5000i128..5000, signed in any::<bool>(), width in 1u32..12) {
            prop_assert_eq!(fit(v, signed, width, Wrap), naive_wrap(v, signed, width));
            let (min, max) = range(signed, width);
            prop_assert_eq!(fit(v, signed, width, Saturate), v.max(min).min(max));
        }

        #[test]
        fn wrap_is_congruent_and_in_range(v in any::<i128>(), signed in any::<bool>(), width in 1u32..=127) {
            let w = fit(v, signed, width, Wrap);
            let (min, max) = range(signed, width);
            prop_assert!(min <= w && w <= max);
            // v - w is a multiple of 2^width: its low `width` bits are zero.
            let diff = v.wrapping_sub(w) as u128;
            prop_assert_eq!(diff & ((1u128 << width) - 1), 0);
        }

        #[test]
        fn quantize_matches_float_reference(
            v in -(1i128 << 30)..(1i128 << 30), from_frac in 0u32..10, to_frac in 0u32..10,
            signed in any::<bool>(), width in 1u32..=64, mode in 0usize..5, sat in any::<bool>(),
        ) {
            let mode = Round::ALL[mode];
            let ovf = if sat { Saturate } else { Wrap };
            let scaled = if to_frac >= from_frac {
                v * (1i128 << (to_frac - from_frac))
            } else {
                float_round(v, from_frac - to_frac, mode)
            };
            let expected = if sat {
                let (min, max) = range(signed, width);
                scaled.clamp(min, max)
            } else {
                // The range member congruent to `scaled` modulo 2^width.
                let (min, _) = range(signed, width);
                min + (scaled - min).rem_euclid(1i128 << width)
            };
            prop_assert_eq!(quantize(v, from_frac, signed, width, to_frac, mode, ovf), expected);
        }
    }
}
