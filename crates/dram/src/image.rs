//! `MemImage`: the memory the model serves (a base address and its bytes),
//! its file format, and the byte-for-byte comparison with an expected image.
//!
//! # File format (`.hex`, text)
//!
//! ```text
//! # slamhdl-dram image          <- '#' starts a comment; blank lines are ignored
//! base 0x00000000               <- the first address of the memory (hex, "0x" optional)
//! size 0x00010000               <- its length in bytes (hex), at least 1
//! @00000040 de ad be ef         <- '@' + absolute hex address, then bytes
//! 01 02 03                      <- more bytes, continuing at the next address
//! ```
//!
//! * `base` and `size` come first, once each, before any data line.
//! * `@addr` sets the address of the next byte (absolute, inside
//!   `base .. base + size`); bytes on the same line follow it.
//! * A data line is two-digit hex bytes separated by blanks; each byte goes
//!   to the current address, which then advances by one.
//! * Bytes not listed are 0. A byte listed twice takes its last value.
//!
//! `save` writes the header, then one line per 16-byte row (rows at
//! `base + 16 k`) that holds a non-zero byte: `@<addr, 8+ hex digits>` and the
//! row's bytes. So a header alone is an all-zero memory.

use std::fmt;
use std::path::Path;

use crate::DramError;

/// A memory: `bytes[i]` is the byte at address `base + i`.
#[derive(Clone, PartialEq, Eq)]
pub struct MemImage {
    pub base: u64,
    pub bytes: Vec<u8>,
}

impl fmt::Debug for MemImage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "MemImage {{ base: {:#x}, size: {:#x} }}",
            self.base,
            self.bytes.len()
        )
    }
}

/// Where two images first differ. A value is `None` where the address lies
/// outside that image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Difference {
    pub address: u64,
    /// The value in `self` (the image `first_difference` was called on).
    pub got: Option<u8>,
    /// The value in `other` (the expected image).
    pub expected: Option<u8>,
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = |x: Option<u8>| match x {
            Some(b) => format!("{b:#04x}"),
            None => "outside the image".to_string(),
        };
        write!(
            f,
            "first difference at address {:#x}: got {}, expected {}",
            self.address,
            v(self.got),
            v(self.expected)
        )
    }
}

impl MemImage {
    /// An all-zero memory of `size` bytes at `base`.
    pub fn zeroed(base: u64, size: usize) -> Self {
        MemImage {
            base,
            bytes: vec![0; size],
        }
    }

    /// One past the last address.
    pub fn end(&self) -> u64 {
        self.base + self.bytes.len() as u64
    }

    /// Whether `addr .. addr + len` lies inside the memory.
    pub fn contains(&self, addr: u64, len: u64) -> bool {
        addr >= self.base && addr.checked_add(len).is_some_and(|e| e <= self.end())
    }

    /// The bytes of an address range, if inside.
    pub fn get(&self, range: std::ops::Range<u64>) -> Option<Vec<u8>> {
        if range.start > range.end || !self.contains(range.start, range.end - range.start) {
            return None;
        }
        let o = (range.start - self.base) as usize;
        Some(self.bytes[o..o + (range.end - range.start) as usize].to_vec())
    }

    /// The byte at `addr`, if inside.
    pub fn get_byte(&self, addr: u64) -> Option<u8> {
        if addr >= self.base && addr < self.end() {
            Some(self.bytes[(addr - self.base) as usize])
        } else {
            None
        }
    }

    /// The bytes `addr .. addr + out.len()` (must be inside).
    pub fn read(&self, addr: u64, out: &mut [u8]) {
        let o = (addr - self.base) as usize;
        out.copy_from_slice(&self.bytes[o..o + out.len()]);
    }

    /// Writes `data[i]` at `addr + i` where bit `i` of `strobe` is set (must
    /// be inside).
    pub fn write_strobed(&mut self, addr: u64, data: &[u8], strobe: u64) {
        let o = (addr - self.base) as usize;
        for (i, &b) in data.iter().enumerate() {
            if strobe >> i & 1 == 1 {
                self.bytes[o + i] = b;
            }
        }
    }

    /// The first address (lowest) where the two images differ, over both
    /// address ranges; `None` when they are equal byte for byte.
    pub fn first_difference(&self, other: &MemImage) -> Option<Difference> {
        if self.base == other.base && self.bytes.len() == other.bytes.len() {
            let i = self
                .bytes
                .iter()
                .zip(&other.bytes)
                .position(|(a, b)| a != b)?;
            return Some(Difference {
                address: self.base + i as u64,
                got: Some(self.bytes[i]),
                expected: Some(other.bytes[i]),
            });
        }
        let lo = self.base.min(other.base);
        let hi = self.end().max(other.end());
        (lo..hi).find_map(|a| {
            let (g, e) = (self.get_byte(a), other.get_byte(a));
            (g != e).then_some(Difference {
                address: a,
                got: g,
                expected: e,
            })
        })
    }

    /// Parses the text format (module doc). `name` prefixes errors
    /// (`name:line: message`).
    pub fn parse(text: &str, name: &str) -> Result<Self, DramError> {
        let err = |line: usize, m: String| DramError::Image(format!("{name}:{line}: {m}"));
        let hex = |s: &str, line: usize| {
            let t = s
                .strip_prefix("0x")
                .or_else(|| s.strip_prefix("0X"))
                .unwrap_or(s);
            u64::from_str_radix(t, 16).map_err(|_| err(line, format!("`{s}` is not a hex number")))
        };
        let mut base: Option<u64> = None;
        let mut img: Option<MemImage> = None;
        let mut addr = 0u64;
        for (i, raw) in text.lines().enumerate() {
            let n = i + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let mut words = line.split_whitespace();
            let first = words.next().unwrap_or("");
            if first == "base" || first == "size" {
                let v = words
                    .next()
                    .ok_or_else(|| err(n, format!("`{first}` needs a hex value")))?;
                let v = hex(v, n)?;
                if words.next().is_some() {
                    return Err(err(n, format!("`{first}` takes one value")));
                }
                match (first, base, &img) {
                    ("base", None, None) => base = Some(v),
                    ("size", Some(b), None) => {
                        if v == 0 || v > (1 << 32) {
                            return Err(err(n, format!("size {v:#x} must be 1 to 0x100000000")));
                        }
                        if b.checked_add(v).is_none() {
                            return Err(err(n, "base + size overflows 64 bits".into()));
                        }
                        img = Some(MemImage::zeroed(b, v as usize));
                        addr = b;
                    }
                    ("base", _, _) => return Err(err(n, "`base` must come first, once".into())),
                    _ => return Err(err(n, "`size` must follow `base`, once".into())),
                }
                continue;
            }
            let Some(im) = img.as_mut() else {
                return Err(err(n, "data before the `base` and `size` lines".into()));
            };
            let mut bytes: Vec<&str> = Vec::new();
            if let Some(a) = first.strip_prefix('@') {
                addr = hex(a, n)?;
                if addr < im.base || addr >= im.end() {
                    return Err(err(
                        n,
                        format!(
                            "address {addr:#x} outside the image {:#x}..{:#x}",
                            im.base,
                            im.end()
                        ),
                    ));
                }
            } else {
                bytes.push(first);
            }
            bytes.extend(words);
            for b in bytes {
                if b.len() != 2 {
                    return Err(err(n, format!("`{b}` is not a two-digit hex byte")));
                }
                let v = u8::from_str_radix(b, 16)
                    .map_err(|_| err(n, format!("`{b}` is not a two-digit hex byte")))?;
                if addr >= im.end() {
                    return Err(err(
                        n,
                        format!("byte at {addr:#x} beyond the image end {:#x}", im.end()),
                    ));
                }
                im.bytes[(addr - im.base) as usize] = v;
                addr += 1;
            }
        }
        img.ok_or_else(|| err(0, "no `base` and `size` lines".into()))
    }

    /// Loads an image file (module doc).
    pub fn load(path: &Path) -> Result<Self, DramError> {
        let text = std::fs::read_to_string(path).map_err(|e| DramError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// The text format (module doc): header, then the non-zero 16-byte rows.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(s, "# slamhdl-dram image");
        let _ = writeln!(s, "base {:#010x}", self.base);
        let _ = writeln!(s, "size {:#010x}", self.bytes.len());
        for (k, row) in self.bytes.chunks(16).enumerate() {
            if row.iter().all(|&b| b == 0) {
                continue;
            }
            let _ = write!(s, "@{:08x}", self.base + 16 * k as u64);
            for b in row {
                let _ = write!(s, " {b:02x}");
            }
            s.push('\n');
        }
        s
    }

    /// Writes the text format to `path`.
    pub fn save(&self, path: &Path) -> Result<(), DramError> {
        std::fs::write(path, self.to_text()).map_err(|e| DramError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }
}
