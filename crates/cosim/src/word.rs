//! [`Word`]: the value of a bench field of any width (tdata, sideband,
//! status, cycle-bench ports): an unsigned integer, compared by value.
//!
//! The low 128 bits are a `u128` and the bits above it a vector of `u64`
//! limbs without trailing zero limbs, so a value of at most 128 bits does not
//! allocate. Written in the vector files as lowercase hex without leading
//! zeros (`{:x}` formats a `Word` that way); the width of a field is the
//! spec's, never the value's.

use std::fmt;

use serde::{Deserialize, Serialize};
use slamhdl_hdl::Bits;

/// An unsigned value of any width. `From<u128>` (and the narrower integer
/// types and `bool`) keep the call sites of narrow benches as they were.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct Word {
    lo: u128,
    /// Limbs of bits `128 + 64 k ..`, no trailing zero limb.
    hi: Vec<u64>,
}

impl Word {
    /// Zero.
    pub const ZERO: Word = Word { lo: 0, hi: Vec::new() };

    /// From little-endian `u64` limbs.
    pub fn from_limbs(limbs: &[u64]) -> Word {
        let l = |k: usize| limbs.get(k).copied().unwrap_or(0) as u128;
        let mut w = Word { lo: l(0) | l(1) << 64, hi: limbs.iter().skip(2).copied().collect() };
        w.trim();
        w
    }

    /// The value of `b`'s raw bits.
    pub fn from_bits(b: &Bits) -> Word {
        Word::from_limbs(b.limbs())
    }

    /// The value as a `width`-bit [`Bits`] (higher bits dropped).
    pub fn to_bits(&self, width: u32) -> Bits {
        Bits::from_limbs(width, &self.limbs())
    }

    /// Little-endian `u64` limbs (at least two).
    pub fn limbs(&self) -> Vec<u64> {
        let mut v = vec![self.lo as u64, (self.lo >> 64) as u64];
        v.extend_from_slice(&self.hi);
        v
    }

    /// The low 128 bits.
    pub fn low_u128(&self) -> u128 {
        self.lo
    }

    /// The value if it fits 128 bits.
    pub fn to_u128(&self) -> Option<u128> {
        self.hi.is_empty().then_some(self.lo)
    }

    /// Number of significant bits (0 for zero).
    pub fn bit_len(&self) -> u32 {
        match self.hi.last() {
            Some(&top) => 128 + 64 * (self.hi.len() as u32 - 1) + (64 - top.leading_zeros()),
            None => 128 - self.lo.leading_zeros(),
        }
    }

    /// Whether the value fits `width` bits.
    pub fn fits(&self, width: u32) -> bool {
        self.bit_len() <= width
    }

    /// Bit `i`.
    pub fn bit(&self, i: u32) -> bool {
        if i < 128 {
            (self.lo >> i) & 1 == 1
        } else {
            let k = ((i - 128) / 64) as usize;
            self.hi.get(k).is_some_and(|l| (l >> ((i - 128) % 64)) & 1 == 1)
        }
    }

    /// Whether the value is zero.
    pub fn is_zero(&self) -> bool {
        self.lo == 0 && self.hi.is_empty()
    }

    /// Lowercase hex without leading zeros (`0` for zero).
    pub fn to_hex(&self) -> String {
        format!("{self:x}")
    }

    /// Parses hex digits (either case, no `0x`, leading zeros allowed), of
    /// any length.
    pub fn from_hex(field: &str) -> Option<Word> {
        if field.is_empty() || !field.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        let digits = field.trim_start_matches('0');
        let mut limbs = vec![0u64; digits.len().div_ceil(16).max(2)];
        for (k, c) in digits.bytes().rev().enumerate() {
            let d = (c as char).to_digit(16)? as u64;
            limbs[k / 16] |= d << (4 * (k % 16));
        }
        Some(Word::from_limbs(&limbs))
    }

    fn trim(&mut self) {
        while self.hi.last() == Some(&0) {
            self.hi.pop();
        }
    }
}

impl fmt::LowerHex for Word {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = String::new();
        match self.hi.split_last() {
            None => s = format!("{:x}", self.lo),
            Some((top, rest)) => {
                s.push_str(&format!("{top:x}"));
                for l in rest.iter().rev() {
                    s.push_str(&format!("{l:016x}"));
                }
                s.push_str(&format!("{:032x}", self.lo));
            }
        }
        f.pad_integral(true, "0x", &s)
    }
}

impl fmt::Display for Word {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self:#x}")
    }
}

impl From<u128> for Word {
    fn from(v: u128) -> Word {
        Word { lo: v, hi: Vec::new() }
    }
}

macro_rules! from_narrow {
    ($($t:ty),*) => {$(
        impl From<$t> for Word {
            fn from(v: $t) -> Word {
                Word::from(v as u128)
            }
        }
    )*};
}
from_narrow!(u8, u16, u32, u64, usize);

impl From<bool> for Word {
    fn from(v: bool) -> Word {
        Word::from(v as u128)
    }
}

impl From<&Bits> for Word {
    fn from(b: &Bits) -> Word {
        Word::from_bits(b)
    }
}

/// Flips low bits (e.g. to corrupt an expected beat in a test).
impl std::ops::BitXorAssign<u128> for Word {
    fn bitxor_assign(&mut self, rhs: u128) {
        self.lo ^= rhs;
    }
}

impl PartialEq<u128> for Word {
    fn eq(&self, other: &u128) -> bool {
        self.hi.is_empty() && self.lo == *other
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_and_widths() {
        let w = Word::from_hex("1000000000000000000000000000000000000000000000000000abc").unwrap();
        assert_eq!(w.bit_len(), 217);
        assert!(w.fits(217) && !w.fits(216));
        assert_eq!(w.to_hex(), "1000000000000000000000000000000000000000000000000000abc");
        assert_eq!(Word::from_hex(&w.to_hex()), Some(w.clone()));
        assert_eq!(Word::from_hex("000ff"), Some(Word::from(0xffu128)));
        assert_eq!(Word::from(0u8).to_hex(), "0");
        assert_eq!(Word::from_hex("0").unwrap(), 0u128);
        assert_eq!(Word::from_bits(&w.to_bits(300)), w);
        assert_eq!(Word::from_hex("g"), None);
        assert_eq!(format!("{:x}", Word::from(255u32)), "ff");
        assert!(w.bit(216) && !w.bit(215) && w.bit(2));
    }
}
