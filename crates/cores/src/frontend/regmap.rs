//! The front end's register map (`docs/brief.md`, "The register map"): the
//! word addresses the host uses, shared by the RTL, the report, the C
//! header and the benches. A leaf module: it imports nothing of the cores.

/// Words per core region.
pub const CORE_WORDS: u32 = 16;
/// Offset of the reference descriptor (4 words, bits `32i..32i+31` in word `i`).
pub const REF: u32 = 0;
/// Offset of `ROI_X`: `x0` in bits 15:0, `x1` in bits 31:16 (inclusive).
pub const ROI_X: u32 = 4;
/// Offset of `ROI_Y`: `y0` in bits 15:0, `y1` in bits 31:16 (inclusive).
pub const ROI_Y: u32 = 5;
/// Configuration words per core (loaded at each frame's start).
pub const CONFIG_WORDS: u32 = 6;
/// Offset of the result descriptor (4 words).
pub const RES_DESC: u32 = 8;
/// Offset of `RES_XY`: `x` in bits 15:0, `y` in bits 31:16.
pub const RES_XY: u32 = 12;
/// Offset of `RES_STATUS`: bit 31 found, bits 7:0 the distance.
pub const RES_STATUS: u32 = 13;
/// Result words per core (stored after each frame).
pub const RESULT_WORDS: u32 = 6;
/// Cores the map has room for.
pub const MAX_CORES: u32 = 64;
/// Words of the shared block RAM: `MAX_CORES * CORE_WORDS`.
pub const RAM_WORDS: u32 = MAX_CORES * CORE_WORDS;
/// Bits of a word address: the RAM and the global registers above it.
pub const ADDR_BITS: u32 = 11;
/// `ID`: reads [`ID_VALUE`].
pub const ID: u32 = 0x400;
/// `STATUS`: bit 0 `result_available` (write 1 to clear), bit 1 `busy`.
pub const STATUS: u32 = 0x401;
/// `CONTROL`: bit 0 `arm` (reset 0).
pub const CONTROL: u32 = 0x402;
/// `CORES`: M.
pub const CORES: u32 = 0x403;
/// `FRAMES`: frames whose results were stored.
pub const FRAMES: u32 = 0x404;
/// `SIZE`: `W` in bits 15:0, `H` in bits 31:16.
pub const SIZE: u32 = 0x405;
/// The value of `ID`.
pub const ID_VALUE: u32 = 0x51a3_b21e;
/// Global registers, from [`ID`].
pub const GLOBALS: u32 = 6;

/// Word address of core `c`'s word `offset`.
pub fn core_word(c: u32, offset: u32) -> u32 {
    c * CORE_WORDS + offset
}

/// The configuration words of one core: the reference, then the clipped
/// inclusive ROI bounds.
pub fn config_words(reference: u128, x0: u16, x1: u16, y0: u16, y1: u16) -> [u32; CONFIG_WORDS as usize] {
    let r = |i: u32| (reference >> (32 * i)) as u32;
    [r(0), r(1), r(2), r(3), x0 as u32 | (x1 as u32) << 16, y0 as u32 | (y1 as u32) << 16]
}

/// Every register of the map as `(name, word address or offset, access,
/// meaning)`, per-core entries as offsets: the report's and the C header's
/// table.
pub const REGISTERS: &[(&str, u32, &str, &str)] = &[
    ("REF", REF, "rw, 4 words, per core", "reference descriptor, bits 32i..32i+31 in word i"),
    ("ROI_X", ROI_X, "rw, per core", "x0 in bits 15:0, x1 in bits 31:16, inclusive; x0 > x1 is an empty ROI"),
    ("ROI_Y", ROI_Y, "rw, per core", "y0 in bits 15:0, y1 in bits 31:16, inclusive"),
    ("RES_DESC", RES_DESC, "r, 4 words, per core", "the best pixel's descriptor (0 when not found)"),
    ("RES_XY", RES_XY, "r, per core", "x in bits 15:0, y in bits 31:16 (0 when not found)"),
    ("RES_STATUS", RES_STATUS, "r, per core", "bit 31 found, bits 7:0 the Hamming distance"),
    ("ID", ID, "r", "0x51a3b21e"),
    ("STATUS", STATUS, "r, w1c bit 0", "bit 0 result_available, bit 1 busy (a frame in progress)"),
    ("CONTROL", CONTROL, "rw", "bit 0 arm (reset 0): frames are accepted only while it is 1"),
    ("CORES", CORES, "r", "M, the correlator cores"),
    ("FRAMES", FRAMES, "r", "frames whose results were stored, wrapping at 2^32"),
    ("SIZE", SIZE, "r", "W in bits 15:0, H in bits 31:16"),
];
