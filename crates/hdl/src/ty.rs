//! Types of DSL values: unsigned and signed integers and fixed-point numbers.
//!
//! A [`Ty`] is a two's-complement (signed) or plain binary (unsigned) bit vector
//! of `width` bits whose value is the integer it encodes divided by `2^frac`.
//! Integers are the case `frac = 0`.
//!
//! Fixed-point types are written `Qm.n` as in the papers: `n = frac` fraction
//! bits and `m = width - frac` integer bits, where `m` **counts the sign bit**
//! of a signed type. So Eventor's events, `sQ9.7`, are 16 bits wide and range
//! over `[-256, 256 - 2^-7]`, and its `sQ11.21` homography entries are 32 bits.
//!
//! The integer part may be empty or "negative" (`frac > width`) only through
//! [`Ty::new`] with explicit arguments; the constructors below keep `m >= 0`.

use std::fmt;

/// Largest width, in bits, of any DSL value: [`crate::ir::BitTy::MAX_WIDTH`]
/// (4096). Every operator works at any width up to it.
pub const MAX_WIDTH: u32 = crate::ir::BitTy::MAX_WIDTH;

/// The type of a DSL value: signedness, total width and binary point.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Ty {
    /// Two's complement when true.
    pub signed: bool,
    /// Total number of bits, 1 ..= [`MAX_WIDTH`].
    pub width: u32,
    /// Number of fraction bits (position of the binary point).
    pub frac: u32,
}

impl Ty {
    /// A general type.
    pub const fn new(signed: bool, width: u32, frac: u32) -> Ty {
        Ty { signed, width, frac }
    }
    /// Unsigned integer of `width` bits.
    pub const fn u(width: u32) -> Ty {
        Ty::new(false, width, 0)
    }
    /// Signed (two's complement) integer of `width` bits.
    pub const fn s(width: u32) -> Ty {
        Ty::new(true, width, 0)
    }
    /// A single bit (unsigned).
    pub const fn bit() -> Ty {
        Ty::u(1)
    }
    /// Unsigned fixed point `uQm.n`: `m` integer and `n` fraction bits.
    pub const fn uq(m: u32, n: u32) -> Ty {
        Ty::new(false, m + n, n)
    }
    /// Signed fixed point `sQm.n`: `m` integer bits *including the sign bit*
    /// and `n` fraction bits, `m + n` bits in all.
    pub const fn sq(m: u32, n: u32) -> Ty {
        Ty::new(true, m + n, n)
    }

    /// Integer bits (`m` of `Qm.n`), counting the sign bit of a signed type.
    /// Negative when the binary point lies left of the most significant bit.
    pub fn int_bits(&self) -> i64 {
        self.width as i64 - self.frac as i64
    }

    /// Whether the value has no fraction bits.
    pub fn is_int(&self) -> bool {
        self.frac == 0
    }

    /// Smallest raw (integer-encoded) value, clamped to `i128` for types
    /// wider than 128 bits.
    pub fn min_raw(&self) -> i128 {
        if self.signed && self.width > 128 {
            i128::MIN
        } else if self.signed {
            -(1i128 << (self.width - 1))
        } else {
            0
        }
    }

    /// Largest raw (integer-encoded) value, clamped to `i128` for types
    /// wider than 127 bits.
    pub fn max_raw(&self) -> i128 {
        if self.width > 128 {
            i128::MAX
        } else if self.signed {
            (1i128 << (self.width - 1)) - 1
        } else if self.width >= 127 {
            i128::MAX
        } else {
            (1i128 << self.width) - 1
        }
    }

    /// Whether every value of `other` is exactly representable in `self`,
    /// so that an assignment `self <- other` loses neither range nor precision.
    pub fn contains(&self, other: &Ty) -> bool {
        if self.frac < other.frac {
            return false;
        }
        let (si, oi) = (self.int_bits(), other.int_bits());
        match (self.signed, other.signed) {
            (false, false) | (true, true) => si >= oi,
            (true, false) => si > oi,
            (false, true) => false,
        }
    }

    /// The smallest type that contains both `a` and `b`.
    pub fn union(a: &Ty, b: &Ty) -> Ty {
        let frac = a.frac.max(b.frac);
        let signed = a.signed || b.signed;
        let int_of = |t: &Ty| t.int_bits() + i64::from(signed && !t.signed);
        let int = int_of(a).max(int_of(b)).max(if signed { 1 } else { 0 });
        Ty::new(signed, (int + frac as i64).max(1) as u32, frac)
    }

    /// The type written as in the papers, e.g. `u8`, `s10`, `sQ11.21`.
    pub fn describe(&self) -> String {
        let s = if self.signed { 's' } else { 'u' };
        if self.frac == 0 {
            format!("{s}{}", self.width)
        } else {
            format!("{s}Q{}.{}", self.int_bits(), self.frac)
        }
    }
}

impl fmt::Display for Ty {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.describe())
    }
}

/// Rounding applied when fraction bits are dropped. Every mode is defined on
/// negative values too; `x` is the exact value and the result an integer
/// multiple of the target's resolution.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Round {
    /// Toward minus infinity (drop the bits of a two's-complement value).
    Floor,
    /// Toward zero (truncation of the magnitude), as C's integer division.
    TowardZero,
    /// To nearest, ties toward plus infinity: `floor(x + 1/2)`.
    HalfUp,
    /// To nearest, ties away from zero (C's `round`).
    HalfAwayFromZero,
    /// To nearest, ties to the even neighbour (IEEE 754's default).
    HalfEven,
}

impl Round {
    /// Every mode, for exhaustive tests.
    pub const ALL: [Round; 5] = [
        Round::Floor,
        Round::TowardZero,
        Round::HalfUp,
        Round::HalfAwayFromZero,
        Round::HalfEven,
    ];
}

/// What happens when a value does not fit the target's integer range.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Overflow {
    /// Keep the low bits (two's-complement wrap-around, modulo `2^width`).
    Wrap,
    /// Clamp to the target's smallest or largest value.
    Saturate,
}

impl Overflow {
    /// Both modes, for exhaustive tests.
    pub const ALL: [Overflow; 2] = [Overflow::Wrap, Overflow::Saturate];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qmn_widths_follow_the_papers() {
        assert_eq!(Ty::sq(9, 7).width, 16);
        assert_eq!(Ty::sq(11, 21).width, 32);
        assert_eq!(Ty::sq(9, 7).describe(), "sQ9.7");
        assert_eq!(Ty::u(8).describe(), "u8");
    }

    #[test]
    fn containment() {
        assert!(Ty::s(9).contains(&Ty::u(8)));
        assert!(!Ty::s(8).contains(&Ty::u(8)));
        assert!(!Ty::u(16).contains(&Ty::s(2)));
        assert!(Ty::sq(10, 8).contains(&Ty::sq(9, 7)));
        assert!(!Ty::sq(10, 6).contains(&Ty::sq(9, 7)));
        assert!(Ty::u(9).contains(&Ty::u(8)));
    }

    #[test]
    fn union_is_smallest_common_type() {
        assert_eq!(Ty::union(&Ty::u(8), &Ty::s(8)), Ty::s(9));
        assert_eq!(Ty::union(&Ty::uq(4, 4), &Ty::u(6)), Ty::uq(6, 4));
        assert_eq!(Ty::union(&Ty::sq(9, 7), &Ty::sq(11, 21)), Ty::sq(11, 21));
    }

    #[test]
    fn raw_ranges() {
        assert_eq!(Ty::s(4).min_raw(), -8);
        assert_eq!(Ty::s(4).max_raw(), 7);
        assert_eq!(Ty::u(4).max_raw(), 15);
    }
}
