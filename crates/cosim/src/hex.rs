//! Hex values as every vector file, result line and control script writes
//! them: lowercase, no `0x`, no leading zeros. A leaf module, so that the
//! files that read and write values do not import each other.

/// A value of `width` bits as written in vector files.
pub fn hex(value: u128) -> String {
    format!("{value:x}")
}

/// Parses a hex field (either case, no `0x`).
pub fn parse_hex(field: &str) -> Option<u128> {
    if field.is_empty() || field.len() > 128 || !field.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let digits = field.trim_start_matches('0');
    if digits.len() > 32 {
        return None;
    }
    if digits.is_empty() {
        return Some(0);
    }
    u128::from_str_radix(digits, 16).ok()
}

pub(crate) fn fits(value: u128, width: u32) -> bool {
    width >= 128 || value >> width == 0
}
