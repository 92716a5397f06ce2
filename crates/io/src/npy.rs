//! NumPy `.npy` files of little-endian binary32 (`<f4`), C order: the
//! matrices `slamhdl kzkt` reads and writes, kept as their bit patterns so
//! that nothing is rounded or canonicalised on the way (NaN payloads
//! included).
//!
//! The reader takes format versions 1.0, 2.0 and 3.0 and checks, naming
//! the file: the magic string, the header (a Python dict literal with
//! `descr`, `fortran_order` and `shape`), the dtype (only `<f4`; `>f4`,
//! `<f8` and the rest are refused with what they are), `fortran_order`
//! (only `False`), and that the data holds exactly the shape's words. The
//! writer writes version 1.0 with the header padded to a multiple of 64
//! bytes, as NumPy does.

use std::fmt;

/// A binary32 array read from or written to a `.npy` file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct F32Array {
    /// The shape (C order: the last index varies fastest).
    pub shape: Vec<usize>,
    /// The words' bit patterns, in C order.
    pub data: Vec<u32>,
}

/// What is wrong with a `.npy` file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NpyError(pub String);

impl fmt::Display for NpyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NpyError {}

const MAGIC: &[u8] = b"\x93NUMPY";

/// The `.npy` bytes of `a` (version 1.0, `<f4`, C order).
pub fn write_f32(a: &F32Array) -> Vec<u8> {
    let shape = match a.shape.len() {
        1 => format!("({},)", a.shape[0]),
        _ => format!("({})", a.shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    };
    let mut header = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': {shape}, }}");
    // magic (6) + version (2) + length (2) + header + '\n', a multiple of 64
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 4 * a.data.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for w in &a.data {
        out.extend_from_slice(&w.to_le_bytes());
    }
    out
}

/// The value of `key` in the header dict `h` (the text after `'key':` up
/// to the next top-level comma or the closing brace).
fn dict_value<'a>(h: &'a str, key: &str) -> Option<&'a str> {
    let at = h.find(&format!("'{key}'")).or_else(|| h.find(&format!("\"{key}\"")))?;
    let rest = &h[at + key.len() + 2..];
    let rest = rest.trim_start().strip_prefix(':')?.trim_start();
    let mut depth = 0i32;
    for (i, c) in rest.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' | '}' if depth == 0 => return Some(rest[..i].trim()),
            _ => {}
        }
    }
    None
}

/// Reads a `.npy` file's bytes (`name` names it in errors).
pub fn read_f32(name: &str, bytes: &[u8]) -> Result<F32Array, NpyError> {
    let err = |m: String| NpyError(format!("{name}: {m}"));
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err(err("not a NumPy .npy file (no \\x93NUMPY magic string)".into()));
    }
    let (major, minor) = (bytes[6], bytes[7]);
    let (len, start) = match major {
        1 => (usize::from(u16::from_le_bytes([bytes[8], bytes[9]])), 10),
        2 | 3 if bytes.len() >= 12 => (u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize, 12),
        _ => return Err(err(format!("unsupported .npy format version {major}.{minor} (allowed 1.0, 2.0, 3.0)"))),
    };
    let header = bytes.get(start..start + len).ok_or_else(|| err("the header is cut short".into()))?;
    let h = std::str::from_utf8(header).map_err(|_| err("the header is not text".into()))?;
    let descr = dict_value(h, "descr").ok_or_else(|| err("the header has no 'descr'".into()))?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    if descr != "<f4" {
        return Err(err(format!("dtype '{descr}' is not allowed: expected '<f4' (little-endian binary32, numpy.float32)")));
    }
    match dict_value(h, "fortran_order") {
        Some("False") => {}
        Some("True") => {
            return Err(err("fortran_order is True: only C order is read (write it with numpy.ascontiguousarray)".into()))
        }
        _ => return Err(err("the header has no valid 'fortran_order'".into())),
    }
    let shape = dict_value(h, "shape").ok_or_else(|| err("the header has no 'shape'".into()))?;
    let inner = shape.strip_prefix('(').and_then(|s| s.strip_suffix(')')).ok_or_else(|| err(format!("shape {shape} is not a tuple")))?;
    let shape: Vec<usize> = inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|_| err(format!("shape ({inner}) is not a tuple of sizes"))))
        .collect::<Result<_, _>>()?;
    let words = shape.iter().try_fold(1usize, |a, &d| a.checked_mul(d)).ok_or_else(|| err("the shape is too large".into()))?;
    let data = &bytes[start + len..];
    if data.len() != 4 * words {
        return Err(err(format!(
            "the data is {} bytes but the shape {shape:?} needs {} (4 bytes per word)",
            data.len(),
            4 * words
        )));
    }
    let data = data.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    Ok(F32Array { shape, data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_file_reads_back_bit_for_bit() {
        let a = F32Array { shape: vec![2, 3], data: vec![0, 0x8000_0000, 0x7fc0_1234, 0xff80_0000, 1, 0x3f80_0000] };
        let b = write_f32(&a);
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hl) % 64, 0);
        assert_eq!(b[10 + hl - 1], b'\n');
        assert!(std::str::from_utf8(&b[10..10 + hl]).unwrap().starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"));
        assert_eq!(read_f32("a.npy", &b).unwrap(), a);
        let one = F32Array { shape: vec![4], data: vec![1, 2, 3, 4] };
        assert!(String::from_utf8_lossy(&write_f32(&one)).contains("'shape': (4,)"));
        assert_eq!(read_f32("o.npy", &write_f32(&one)).unwrap(), one);
    }

    fn with_header(h: &str, data: usize) -> Vec<u8> {
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend_from_slice(&(h.len() as u16).to_le_bytes());
        b.extend_from_slice(h.as_bytes());
        b.extend(std::iter::repeat_n(0, data));
        b
    }

    #[test]
    fn wrong_files_are_refused_by_name() {
        let e = |b: &[u8]| read_f32("x/P.npy", b).unwrap_err().0;
        assert!(e(b"P5\n2 2\n255\n").contains("x/P.npy: not a NumPy"));
        let f8 = with_header("{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }\n", 16);
        assert!(e(&f8).contains("dtype '<f8' is not allowed: expected '<f4'"), "{}", e(&f8));
        let be = with_header("{'descr': '>f4', 'fortran_order': False, 'shape': (2,), }\n", 8);
        assert!(e(&be).contains("dtype '>f4'"));
        let fo = with_header("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }\n", 16);
        assert!(e(&fo).contains("fortran_order is True"));
        let short = with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }\n", 12);
        assert!(e(&short).contains("the data is 12 bytes but the shape [2, 2] needs 16"));
        let v2 = {
            let h = "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 1), }\n";
            let mut b = b"\x93NUMPY\x02\x00".to_vec();
            b.extend_from_slice(&(h.len() as u32).to_le_bytes());
            b.extend_from_slice(h.as_bytes());
            b.extend_from_slice(&7u32.to_le_bytes());
            b
        };
        assert_eq!(read_f32("v2.npy", &v2).unwrap(), F32Array { shape: vec![1, 1], data: vec![7] });
        assert!(e(b"\x93NUMPY\x09\x00\x00\x00").contains("version 9.0"));
    }

    #[test]
    fn arbitrary_bytes_never_panic() {
        let mut s = 1u64;
        for len in 0..300 {
            let mut b: Vec<u8> = (0..len)
                .map(|_| {
                    s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    (s >> 56) as u8
                })
                .collect();
            if len > 10 {
                b[..6].copy_from_slice(MAGIC);
                b[6] = 1;
            }
            let _ = read_f32("r.npy", &b);
        }
    }
}
