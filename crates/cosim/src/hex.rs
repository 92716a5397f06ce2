//! Hex values as every vector file, result line and control script writes
//! them: lowercase, no `0x`, no leading zeros, of any width (a [`Word`]).
//! A leaf module, so that the files that read and write values do not
//! import each other.

use crate::word::Word;

/// A value as written in vector files.
pub fn hex(value: &Word) -> String {
    value.to_hex()
}

/// Parses a hex field (either case, no `0x`) of any length.
pub fn parse_hex(field: &str) -> Option<Word> {
    Word::from_hex(field)
}

/// Whether `value` fits `width` bits.
pub(crate) fn fits(value: &Word, width: u32) -> bool {
    value.fits(width)
}
