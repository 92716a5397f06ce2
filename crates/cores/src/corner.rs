//! What the FAST detector and the tessellation both know of a corner: the
//! width of its score. A leaf module, so that `fast` and `tessellation`
//! import it rather than each other.

/// Score width: 16 terms of at most 254 sum to at most 4064.
pub const SCORE_BITS: u32 = 12;
