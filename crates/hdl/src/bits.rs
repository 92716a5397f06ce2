//! [`Bits`]: a bit vector of any width (raw bits, little-endian `u64`
//! limbs), the value type of the simulator's wide API ([`crate::sim::Sim::set_bits`],
//! [`crate::sim::Sim::get_bits`], ...) and of the co-simulation vectors.
//!
//! Bits at and above the width are always zero. Hexadecimal text is the
//! format of the vector files: most significant digit first, any number of
//! digits (`0x` prefix and `_` separators accepted on input).

use std::fmt;

/// A bit vector of `width` bits (`width >= 1`), stored as raw bits.
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct Bits {
    width: u32,
    limbs: Vec<u64>,
}

/// Number of 64-bit limbs of a `width`-bit value.
pub(crate) fn limbs_of(width: u32) -> usize {
    (width as usize).div_ceil(64).max(1)
}

impl Bits {
    /// Zero of `width` bits.
    pub fn zero(width: u32) -> Bits {
        Bits { width, limbs: vec![0; limbs_of(width)] }
    }

    /// `value` masked to `width` bits.
    pub fn from_u128(width: u32, value: u128) -> Bits {
        let mut b = Bits::zero(width);
        b.limbs[0] = value as u64;
        if b.limbs.len() > 1 {
            b.limbs[1] = (value >> 64) as u64;
        }
        b.mask();
        b
    }

    /// `value` sign-extended (two's complement) to `width` bits and masked.
    pub fn from_i128(width: u32, value: i128) -> Bits {
        let fill = if value < 0 { u64::MAX } else { 0 };
        let mut b = Bits { width, limbs: vec![fill; limbs_of(width)] };
        b.limbs[0] = value as u64;
        if b.limbs.len() > 1 {
            b.limbs[1] = (value >> 64) as u64;
        }
        b.mask();
        b
    }

    /// From little-endian limbs (missing limbs are zero, extra bits dropped).
    pub fn from_limbs(width: u32, limbs: &[u64]) -> Bits {
        let mut b = Bits::zero(width);
        for (d, s) in b.limbs.iter_mut().zip(limbs) {
            *d = *s;
        }
        b.mask();
        b
    }

    /// Parses hexadecimal digits (most significant first; an optional `0x`,
    /// `_` separators ignored) into a `width`-bit value. `None` if a
    /// character is not a hex digit, there is no digit, or the value does
    /// not fit the width.
    pub fn from_hex(width: u32, text: &str) -> Option<Bits> {
        let t = text.strip_prefix("0x").or_else(|| text.strip_prefix("0X")).unwrap_or(text);
        let mut b = Bits::zero(width);
        let mut any = false;
        let mut pos = 0u32; // bit position of the next digit, from the right
        for c in t.chars().rev() {
            if c == '_' {
                continue;
            }
            let d = c.to_digit(16)? as u64;
            any = true;
            if d != 0 {
                if pos >= width.div_ceil(4) * 4 {
                    return None;
                }
                b.limbs[(pos / 64) as usize] |= d << (pos % 64);
            }
            pos += 4;
        }
        if !any {
            return None;
        }
        let before = b.clone();
        b.mask();
        (b == before).then_some(b)
    }

    /// Lower-case hexadecimal, `ceil(width / 4)` digits (leading zeros kept).
    pub fn to_hex(&self) -> String {
        let digits = self.width.div_ceil(4);
        let mut s = String::with_capacity(digits as usize);
        for k in (0..digits).rev() {
            let d = (self.limbs[(k * 4 / 64) as usize] >> ((k * 4) % 64)) & 0xf;
            s.push(char::from_digit(d as u32, 16).unwrap_or('0'));
        }
        s
    }

    /// Binary digits without leading zeros (at least one digit), as in VCD.
    pub fn to_bin(&self) -> String {
        let top = (0..self.width).rev().find(|&i| self.bit(i)).unwrap_or(0);
        (0..=top).rev().map(|i| if self.bit(i) { '1' } else { '0' }).collect()
    }

    /// The width.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// The little-endian limbs (`ceil(width / 64)` of them).
    pub fn limbs(&self) -> &[u64] {
        &self.limbs
    }

    /// Bit `i` (false at and above the width).
    pub fn bit(&self, i: u32) -> bool {
        i < self.width && (self.limbs[(i / 64) as usize] >> (i % 64)) & 1 == 1
    }

    /// Sets bit `i` (ignored at and above the width).
    pub fn set_bit(&mut self, i: u32, v: bool) {
        if i < self.width {
            let l = &mut self.limbs[(i / 64) as usize];
            if v {
                *l |= 1 << (i % 64);
            } else {
                *l &= !(1 << (i % 64));
            }
        }
    }

    /// The low 128 bits.
    pub fn low_u128(&self) -> u128 {
        self.limbs[0] as u128 | (self.limbs.get(1).copied().unwrap_or(0) as u128) << 64
    }

    /// The value if it fits 128 bits.
    pub fn to_u128(&self) -> Option<u128> {
        self.limbs.iter().skip(2).all(|&l| l == 0).then(|| self.low_u128())
    }

    /// Bits `lo .. lo + width` as a new value.
    pub fn slice(&self, lo: u32, width: u32) -> Bits {
        let mut b = Bits::zero(width);
        for i in 0..width {
            if self.bit(lo + i) {
                b.set_bit(i, true);
            }
        }
        b
    }

    /// Writes `v` (its width) at bit `lo` (bits beyond this width dropped).
    pub fn insert(&mut self, lo: u32, v: &Bits) {
        for i in 0..v.width {
            self.set_bit(lo + i, v.bit(i));
        }
    }

    /// The same bits zero-extended or truncated to `width`.
    pub fn resized(&self, width: u32) -> Bits {
        Bits::from_limbs(width, &self.limbs)
    }

    fn mask(&mut self) {
        let n = limbs_of(self.width);
        self.limbs.resize(n, 0);
        let r = self.width % 64;
        if r != 0 {
            self.limbs[n - 1] &= (1u64 << r) - 1;
        }
    }
}

impl fmt::Debug for Bits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}'h{}", self.width, self.to_hex())
    }
}

impl fmt::Display for Bits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_hex())
    }
}

/// A 128-bit value (the width of a `u128`).
impl From<u128> for Bits {
    fn from(v: u128) -> Bits {
        Bits::from_u128(128, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_round_trip_and_limits() {
        let b = Bits::from_hex(200, "8_0000000000000000_0000000000000000_000000000000abcd").unwrap();
        assert!(b.bit(195) && b.bit(0));
        assert_eq!(Bits::from_hex(200, &b.to_hex()), Some(b.clone()));
        assert_eq!(b.to_hex().len(), 50);
        assert_eq!(Bits::from_hex(5, "3f"), None);
        assert_eq!(Bits::from_hex(6, "3f").map(|b| b.low_u128()), Some(0x3f));
        assert_eq!(Bits::from_hex(8, "zz"), None);
        assert_eq!(Bits::from_i128(130, -1).to_hex(), "3".to_string() + &"f".repeat(32));
        assert_eq!(Bits::from_u128(70, 5).to_bin(), "101");
        assert_eq!(b.slice(192, 8).low_u128(), 0x08);
    }
}
