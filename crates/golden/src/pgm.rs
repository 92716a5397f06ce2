//! Binary PGM (`P5`) reading and writing.
//!
//! # Accepted format
//!
//! Only the binary greyscale Netpbm format with 8-bit pixels is accepted:
//!
//! 1. the magic number `P5`, followed by whitespace or a comment;
//! 2. three header tokens, `width`, `height` and `maxval`, each a run of ASCII
//!    decimal digits (no sign), separated by any amount of whitespace (space,
//!    TAB, LF, CR, VT, FF) and comments;
//! 3. a comment starts with `#` anywhere in the header and runs up to and
//!    including the next LF or CR;
//! 4. `maxval` must be exactly `255`;
//! 5. after `maxval`, exactly one whitespace byte (if a comment directly follows
//!    `maxval`, the LF or CR that ends it is that byte, as in libnetpbm);
//! 6. then exactly `width * height` pixel bytes, row-major, top row first.
//!    Missing bytes are an error ([`PgmError::Truncated`]) and so are extra bytes
//!    after the image ([`PgmError::TrailingData`]): this reader never accepts a
//!    file it does not consume completely.
//!
//! `width` and `height` must be at least 1 and at most [`MAX_DIMENSION`], and
//! `width * height` at most [`MAX_PIXELS`].
//!
//! [`parse_pgm`] never panics, whatever the input bytes.

use std::fmt;
use std::path::{Path, PathBuf};

/// Largest accepted `width` and largest accepted `height`.
pub const MAX_DIMENSION: u64 = 65_535;
/// Largest accepted `width * height` (2^28).
pub const MAX_PIXELS: u64 = 1 << 28;

/// An 8-bit greyscale image, row-major: pixel `(x, y)` is `pixels[y * width + x]`.
#[derive(Clone, PartialEq, Eq)]
pub struct GrayImage {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<u8>,
}

impl GrayImage {
    /// Builds an image from row-major pixels.
    ///
    /// # Panics
    /// If `pixels.len() != width * height`.
    pub fn new(width: usize, height: usize, pixels: Vec<u8>) -> Self {
        assert_eq!(
            pixels.len(),
            width * height,
            "GrayImage::new: {width}x{height} image needs {} pixels, got {}",
            width * height,
            pixels.len()
        );
        GrayImage {
            width,
            height,
            pixels,
        }
    }

    /// Builds an image whose pixel `(x, y)` is `f(x, y)`.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> u8) -> Self {
        let mut pixels = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                pixels.push(f(x, y));
            }
        }
        GrayImage {
            width,
            height,
            pixels,
        }
    }

    /// The intensity of pixel `(x, y)` (`x` is the column, `y` the row).
    ///
    /// # Panics
    /// If `x >= width` or `y >= height`.
    pub fn get(&self, x: usize, y: usize) -> u8 {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside {}x{} image",
            self.width,
            self.height
        );
        self.pixels[y * self.width + x]
    }

    /// Sets pixel `(x, y)` to `value`.
    ///
    /// # Panics
    /// If `x >= width` or `y >= height`.
    pub fn set(&mut self, x: usize, y: usize, value: u8) {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside {}x{} image",
            self.width,
            self.height
        );
        self.pixels[y * self.width + x] = value;
    }
}

impl fmt::Debug for GrayImage {
    // Do not dump up to 2^28 pixels into test failure messages.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "GrayImage {{ width: {}, height: {}, pixels: [{} bytes] }}",
            self.width,
            self.height,
            self.pixels.len()
        )
    }
}

/// Why a PGM file was rejected.
#[derive(Debug, thiserror::Error)]
pub enum PgmError {
    /// The input has no bytes at all.
    #[error("empty file: expected a binary PGM image starting with the magic number \"P5\"")]
    Empty,

    /// The magic number is not `P5`: another Netpbm format or not Netpbm at all.
    #[error("unsupported format {found} ({kind}): only binary greyscale PGM (magic number \"P5\") with maxval 255 is accepted")]
    NotP5 {
        /// The first bytes of the file, escaped for printing.
        found: String,
        /// What those bytes are, e.g. "ASCII greyscale PGM".
        kind: &'static str,
    },

    /// A header token is missing, is not a decimal number, or is followed by
    /// something other than whitespace or a comment.
    #[error("malformed PGM header at byte {offset}: expected {expected}, found {found}")]
    MalformedHeader {
        /// Byte offset in the file where the problem is.
        offset: usize,
        /// What the header should contain there.
        expected: &'static str,
        /// What it contains instead, escaped for printing.
        found: String,
    },

    /// `maxval` is not 255.
    #[error("maxval {found} is not supported: only maxval 255 (8-bit pixels) is accepted")]
    MaxVal { found: u64 },

    /// `width` or `height` is 0.
    #[error("zero image dimension (width {width}, height {height}): width and height must both be at least 1")]
    ZeroDimension { width: u64, height: u64 },

    /// `width`, `height` or `width * height` exceeds the limits.
    #[error("image dimensions {width}x{height} too large: width and height must be at most 65535 and width*height at most 268435456 (2^28)")]
    TooLarge { width: u64, height: u64 },

    /// Fewer pixel bytes than `width * height` follow the header.
    #[error("truncated pixel data: expected {expected} pixel bytes, found {found}")]
    Truncated { expected: usize, found: usize },

    /// More bytes than `width * height` follow the header.
    #[error("trailing data after the image: expected exactly {expected} pixel bytes, found {found} ({} extra bytes; a file must hold exactly one image)", found - expected)]
    TrailingData { expected: usize, found: usize },

    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// The file was read but its contents were rejected.
    #[error("{}: {source}", path.display())]
    InFile {
        path: PathBuf,
        #[source]
        source: Box<PgmError>,
    },
}

/// Netpbm whitespace: space, TAB, LF, VT, FF, CR.
fn is_whitespace(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | 0x0b | 0x0c | b'\r')
}

/// Escapes up to `max` bytes starting at `bytes` for an error message.
fn describe(bytes: &[u8], max: usize) -> String {
    if bytes.is_empty() {
        return "end of file".to_string();
    }
    let shown: String = bytes
        .iter()
        .take(max)
        .flat_map(|&b| std::ascii::escape_default(b))
        .map(char::from)
        .collect();
    let more = if bytes.len() > max { "..." } else { "" };
    format!("\"{shown}{more}\"")
}

/// A cursor over the header bytes.
struct Header<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Header<'_> {
    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    /// Skips a comment starting at `pos` (which holds `#`) up to and including
    /// the LF or CR that ends it (or to end of file).
    fn skip_comment(&mut self) {
        while let Some(b) = self.peek() {
            self.pos += 1;
            if b == b'\n' || b == b'\r' {
                return;
            }
        }
    }

    /// Skips any whitespace and comments.
    fn skip_separators(&mut self) {
        while let Some(b) = self.peek() {
            if b == b'#' {
                self.skip_comment();
            } else if is_whitespace(b) {
                self.pos += 1;
            } else {
                return;
            }
        }
    }

    fn error(&self, expected: &'static str) -> PgmError {
        PgmError::MalformedHeader {
            offset: self.pos,
            expected,
            found: describe(&self.bytes[self.pos.min(self.bytes.len())..], 16),
        }
    }

    /// Skips separators, then reads one decimal token. `what` names it in errors.
    /// The token must be followed by whitespace or `#` (not consumed).
    fn number(&mut self, what: &'static str, after: &'static str) -> Result<u64, PgmError> {
        self.skip_separators();
        let start = self.pos;
        let mut value: Option<u64> = Some(0);
        while let Some(b) = self.peek() {
            if !b.is_ascii_digit() {
                break;
            }
            value = value
                .and_then(|v| v.checked_mul(10))
                .and_then(|v| v.checked_add(u64::from(b - b'0')));
            self.pos += 1;
        }
        if self.pos == start {
            return Err(self.error(what));
        }
        let Some(value) = value else {
            return Err(PgmError::MalformedHeader {
                offset: start,
                expected: "a header number that fits in 64 bits",
                found: describe(&self.bytes[start..self.pos], 32),
            });
        };
        match self.peek() {
            Some(b) if is_whitespace(b) || b == b'#' => Ok(value),
            _ => Err(self.error(after)),
        }
    }
}

/// What a magic number that is not `P5` is.
fn magic_kind(magic: &[u8]) -> &'static str {
    match magic {
        b"P1" => "ASCII bitmap PBM",
        b"P2" => "ASCII greyscale PGM",
        b"P3" => "ASCII colour PPM",
        b"P4" => "binary bitmap PBM",
        b"P6" => "binary colour PPM",
        b"P7" => "PAM",
        _ => "not a Netpbm file",
    }
}

/// Parses a binary PGM image (see the [module documentation](self) for the
/// exact rules). Never panics.
pub fn parse_pgm(bytes: &[u8]) -> Result<GrayImage, PgmError> {
    if bytes.is_empty() {
        return Err(PgmError::Empty);
    }
    let magic = &bytes[..bytes.len().min(2)];
    if magic != b"P5" {
        return Err(PgmError::NotP5 {
            found: describe(magic, 2),
            kind: magic_kind(magic),
        });
    }
    let mut h = Header { bytes, pos: 2 };
    match h.peek() {
        Some(b) if is_whitespace(b) || b == b'#' => {}
        _ => return Err(h.error("whitespace after the magic number \"P5\"")),
    }
    let width = h.number("the width (a decimal number)", "whitespace after the width")?;
    let height = h.number(
        "the height (a decimal number)",
        "whitespace after the height",
    )?;
    let maxval = h.number(
        "the maxval (a decimal number)",
        "whitespace after the maxval",
    )?;

    if width == 0 || height == 0 {
        return Err(PgmError::ZeroDimension { width, height });
    }
    // Both are at most 65535 when the product is computed, so it cannot overflow.
    if width > MAX_DIMENSION || height > MAX_DIMENSION || width * height > MAX_PIXELS {
        return Err(PgmError::TooLarge { width, height });
    }
    if maxval != 255 {
        return Err(PgmError::MaxVal { found: maxval });
    }

    // Exactly one whitespace byte ends the header. `number` guaranteed that the
    // next byte is whitespace or `#`.
    if h.peek() == Some(b'#') {
        // The LF or CR that ends the comment is the single whitespace byte.
        h.skip_comment();
        if !matches!(bytes[h.pos - 1], b'\n' | b'\r') {
            return Err(PgmError::MalformedHeader {
                offset: h.pos,
                expected: "a single whitespace byte after the maxval",
                found: "end of file".to_string(),
            });
        }
    } else {
        h.pos += 1;
    }

    let expected = (width * height) as usize;
    let data = &bytes[h.pos..];
    if data.len() < expected {
        return Err(PgmError::Truncated {
            expected,
            found: data.len(),
        });
    }
    if data.len() > expected {
        return Err(PgmError::TrailingData {
            expected,
            found: data.len(),
        });
    }
    Ok(GrayImage {
        width: width as usize,
        height: height as usize,
        pixels: data.to_vec(),
    })
}

/// Reads and parses a binary PGM file. Errors are wrapped with the path
/// ([`PgmError::Io`], [`PgmError::InFile`]) and print as `path: message`.
pub fn read_pgm(path: &Path) -> Result<GrayImage, PgmError> {
    let bytes = std::fs::read(path).map_err(|source| PgmError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_pgm(&bytes).map_err(|e| PgmError::InFile {
        path: path.to_path_buf(),
        source: Box::new(e),
    })
}

/// Encodes an image as binary PGM: `P5\n<width> <height>\n255\n` then the pixels.
///
/// # Panics
/// If `img.pixels.len() != img.width * img.height`.
pub fn write_pgm(img: &GrayImage) -> Vec<u8> {
    assert_eq!(
        img.pixels.len(),
        img.width * img.height,
        "write_pgm: {}x{} image has {} pixels",
        img.width,
        img.height,
        img.pixels.len()
    );
    let mut out = format!("P5\n{} {}\n255\n", img.width, img.height).into_bytes();
    out.extend_from_slice(&img.pixels);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn images_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/images")
    }

    fn small() -> GrayImage {
        GrayImage::from_fn(3, 2, |x, y| (10 * y + x) as u8)
    }

    #[test]
    fn get_and_set_are_row_major() {
        let mut img = small();
        assert_eq!(img.pixels, vec![0, 1, 2, 10, 11, 12]);
        assert_eq!(img.get(2, 0), 2);
        assert_eq!(img.get(0, 1), 10);
        img.set(1, 1, 99);
        assert_eq!(img.pixels[4], 99);
    }

    #[test]
    #[should_panic(expected = "outside")]
    fn get_out_of_range_panics() {
        small().get(3, 0);
    }

    #[test]
    fn write_then_parse_roundtrips() {
        let img = small();
        let bytes = write_pgm(&img);
        assert_eq!(&bytes[..11], b"P5\n3 2\n255\n");
        assert_eq!(parse_pgm(&bytes).unwrap(), img);
    }

    #[test]
    fn whitespace_and_comments_anywhere_in_header() {
        let mut bytes = b"P5#c1\n \t3#c2\r\x0b\x0c2 # c3 \n\n255\n".to_vec();
        bytes.extend_from_slice(&[1, 2, 3, 4, 5, 6]);
        let img = parse_pgm(&bytes).unwrap();
        assert_eq!((img.width, img.height), (3, 2));
        assert_eq!(img.pixels, vec![1, 2, 3, 4, 5, 6]);
    }

    #[test]
    fn comment_right_after_maxval_its_newline_is_the_single_whitespace() {
        let mut bytes = b"P5 1 2 255#comment\n".to_vec();
        bytes.extend_from_slice(&[b'\n', 7]);
        let img = parse_pgm(&bytes).unwrap();
        assert_eq!(img.pixels, vec![b'\n', 7]);
    }

    #[test]
    fn only_one_whitespace_byte_after_maxval() {
        // The second newline is pixel data: 2 pixels, first is '\n'.
        let img = parse_pgm(b"P5 2 1 255\n\n\x05").unwrap();
        assert_eq!(img.pixels, vec![b'\n', 5]);
        // CR LF: the LF is the first pixel, so 1x1 with CRLF ends up trailing data.
        let err = parse_pgm(b"P5 1 1 255\r\n\x05").unwrap_err();
        assert!(
            matches!(
                err,
                PgmError::TrailingData {
                    expected: 1,
                    found: 2
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_other_formats_naming_them() {
        let e = parse_pgm(b"P2\n1 1\n255\n0\n").unwrap_err();
        assert!(matches!(e, PgmError::NotP5 { .. }));
        let msg = e.to_string();
        assert!(
            msg.contains("\"P2\"") && msg.contains("ASCII greyscale PGM") && msg.contains("P5"),
            "{msg}"
        );
        let msg = parse_pgm(b"P6\n1 1\n255\n\0\0\0").unwrap_err().to_string();
        assert!(msg.contains("\"P6\"") && msg.contains("colour"), "{msg}");
        let msg = parse_pgm(b"\x89PNG\r\n").unwrap_err().to_string();
        assert!(
            msg.contains("not a Netpbm file") && msg.contains("\\x89P"),
            "{msg}"
        );
        let msg = parse_pgm(b"P").unwrap_err().to_string();
        assert!(msg.contains("not a Netpbm file"), "{msg}");
    }

    #[test]
    fn rejects_empty() {
        let e = parse_pgm(b"").unwrap_err();
        assert!(matches!(e, PgmError::Empty));
        assert!(e.to_string().contains("empty file"));
    }

    #[test]
    fn rejects_maxval_not_255_stating_it() {
        for (text, v) in [
            ("65535", 65535),
            ("254", 254),
            ("1", 1),
            ("0", 0),
            ("0255", 255),
        ] {
            let bytes = format!("P5 1 1 {text}\n\x01").into_bytes();
            let r = parse_pgm(&bytes);
            if v == 255 {
                assert!(r.is_ok(), "leading zeros are still 255");
                continue;
            }
            let e = r.unwrap_err();
            assert!(matches!(e, PgmError::MaxVal { found } if found == v), "{e}");
            let msg = e.to_string();
            assert!(msg.contains(&v.to_string()) && msg.contains("255"), "{msg}");
        }
    }

    #[test]
    fn rejects_zero_dimensions() {
        for (w, h) in [(0, 5), (5, 0), (0, 0)] {
            let e = parse_pgm(format!("P5 {w} {h} 255\n").as_bytes()).unwrap_err();
            assert!(
                matches!(e, PgmError::ZeroDimension { width, height } if width == w && height == h),
                "{e}"
            );
            assert!(e.to_string().contains("at least 1"));
        }
    }

    #[test]
    fn rejects_too_large_dimensions() {
        for (w, h) in [
            (65536u64, 1u64),
            (1, 65536),
            (16385, 16384),
            (99999999999, 1),
        ] {
            let e = parse_pgm(format!("P5 {w} {h} 255\n").as_bytes()).unwrap_err();
            assert!(
                matches!(e, PgmError::TooLarge { width, height } if width == w && height == h),
                "{e}"
            );
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("{w}x{h}")) && msg.contains("65535"),
                "{msg}"
            );
        }
        // 16384 x 16384 = 2^28 exactly is allowed (it then fails as truncated).
        let e = parse_pgm(b"P5 16384 16384 255\n").unwrap_err();
        assert!(
            matches!(
                e,
                PgmError::Truncated {
                    expected: 268_435_456,
                    found: 0
                }
            ),
            "{e}"
        );
        // 65535 x 1 is allowed.
        let e = parse_pgm(b"P5 65535 1 255\n").unwrap_err();
        assert!(matches!(e, PgmError::Truncated { .. }), "{e}");
    }

    #[test]
    fn rejects_truncated_and_trailing_data() {
        let e = parse_pgm(b"P5 2 2 255\n\x01\x02\x03").unwrap_err();
        assert!(matches!(
            e,
            PgmError::Truncated {
                expected: 4,
                found: 3
            }
        ));
        assert_eq!(
            e.to_string(),
            "truncated pixel data: expected 4 pixel bytes, found 3"
        );
        let e = parse_pgm(b"P5 2 2 255\n\x01\x02\x03\x04\x05\x06").unwrap_err();
        assert!(matches!(
            e,
            PgmError::TrailingData {
                expected: 4,
                found: 6
            }
        ));
        let msg = e.to_string();
        assert!(
            msg.contains("expected exactly 4")
                && msg.contains("found 6")
                && msg.contains("2 extra"),
            "{msg}"
        );
    }

    #[test]
    fn rejects_malformed_tokens() {
        let cases: [(&[u8], &str); 9] = [
            (b"P5", "whitespace after the magic"),
            (b"P5x 1 1 255\n", "whitespace after the magic"),
            (b"P5 ", "the width"),
            (b"P5 -1 1 255\n", "the width"),
            (b"P5 +1 1 255\n", "the width"),
            (b"P5 1x1 255\n", "whitespace after the width"),
            (b"P5 1 1 255", "whitespace after the maxval"),
            (
                b"P5 1 1 255#comment to end of file",
                "single whitespace byte after the maxval",
            ),
            (b"P5 1 1 2.5\n", "whitespace after the maxval"),
        ];
        for (bytes, expected_text) in cases {
            let e = parse_pgm(bytes).unwrap_err();
            assert!(
                matches!(e, PgmError::MalformedHeader { .. }),
                "{bytes:?}: {e}"
            );
            let msg = e.to_string();
            assert!(msg.contains(expected_text), "{bytes:?}: {msg}");
        }
        let msg = parse_pgm(b"P5 1 1 99999999999999999999999\n")
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("64 bits") && msg.contains("99999999999999999999999"),
            "{msg}"
        );
        let msg = parse_pgm(b"P5 1 1 255x").unwrap_err().to_string();
        assert!(msg.contains("found \"x\""), "{msg}");
    }

    #[test]
    fn read_pgm_wraps_errors_with_path() {
        let missing = images_dir().join("does_not_exist.pgm");
        let e = read_pgm(&missing).unwrap_err();
        assert!(matches!(e, PgmError::Io { .. }));
        assert!(
            e.to_string()
                .starts_with(&format!("{}: ", missing.display())),
            "{e}"
        );

        let dir = std::env::temp_dir().join(format!("slamhdl_golden_pgm_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("bad.pgm");
        std::fs::write(&bad, b"P5 2 2 255\n\x01").unwrap();
        let e = read_pgm(&bad).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "{}: truncated pixel data: expected 4 pixel bytes, found 1",
                bad.display()
            )
        );
        assert!(
            matches!(&e, PgmError::InFile { source, .. } if matches!(**source, PgmError::Truncated { .. }))
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn reads_the_real_images() {
        let expected = [
            ("astronaut_512.pgm", 512, 512),
            ("brick_512.pgm", 512, 512),
            ("camera_512.pgm", 512, 512),
            ("coffee_davis.pgm", 240, 180),
            ("coffee_vga.pgm", 640, 480),
        ];
        for (name, w, h) in expected {
            let path = images_dir().join(name);
            let img = read_pgm(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!((img.width, img.height), (w, h), "{name}");
            assert_eq!(img.pixels.len(), w * h);
            // Not a constant image.
            let min = *img.pixels.iter().min().unwrap();
            let max = *img.pixels.iter().max().unwrap();
            assert!(max - min > 100, "{name}: range {min}..{max}");
            // Writing it back and reparsing yields the same image (the comment is dropped).
            assert_eq!(parse_pgm(&write_pgm(&img)).unwrap(), img);
        }
    }

    proptest! {
        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..64)) {
            let _ = parse_pgm(&bytes);
        }

        #[test]
        fn random_bytes_after_p5_never_panic(bytes in proptest::collection::vec(
            prop_oneof![Just(b' '), Just(b'\n'), Just(b'#'), Just(b'\r'), b'0'..=b'9', any::<u8>()], 0..48)) {
            let mut input = b"P5".to_vec();
            input.extend_from_slice(&bytes);
            let _ = parse_pgm(&input);
        }

        #[test]
        fn truncations_of_a_valid_file_never_panic_and_fail(
            w in 1usize..9, h in 1usize..9, seed in any::<u8>(), cut in 0usize..1000,
        ) {
            let img = GrayImage::from_fn(w, h, |x, y| (x * 31 + y * 17) as u8 ^ seed);
            let bytes = write_pgm(&img);
            let cut = cut % bytes.len();
            prop_assert!(parse_pgm(&bytes[..cut]).is_err());
            prop_assert_eq!(parse_pgm(&bytes).unwrap(), img);
        }

        #[test]
        fn mutations_of_a_valid_file_never_panic(
            pos in 0usize..40, value in any::<u8>(), extra in proptest::collection::vec(any::<u8>(), 0..4),
        ) {
            let img = GrayImage::from_fn(4, 3, |x, y| (x + 4 * y) as u8);
            let mut bytes = write_pgm(&img);
            let pos = pos % bytes.len();
            bytes[pos] = value;
            bytes.extend_from_slice(&extra);
            let _ = parse_pgm(&bytes);
        }
    }
}
