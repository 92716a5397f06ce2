//! FAST-N/16 corner detection, exactly as specified in `docs/fast.md`
//! (Piat et al. 2018, section 6.1.1).
//!
//! # Rules
//!
//! * The circle is the radius-3 Bresenham circle of 16 pixels, in Rosten's
//!   order, given by [`CIRCLE`] as `(dx, dy)` offsets with y pointing down.
//! * For a centre intensity `I_p` and a circle pixel intensity `I_x` (8-bit
//!   unsigned), with threshold `t`, computed exactly in integers (never
//!   saturated to 8 bits):
//!   * `x` is **brighter** when `I_x >= I_p + t` (so never when `I_p + t > 255`),
//!   * `x` is **darker** when `I_x <= I_p - t` (so never when `I_p - t < 0`).
//! * `p` is a **corner** when at least `N` circularly contiguous circle pixels
//!   are all brighter, or at least `N` are all darker (arcs may wrap from
//!   position 15 to position 0).
//! * The **score** (equation 5) is
//!   `V = max(sum over brighter x of (I_x - I_p - t), sum over darker x of (I_p - I_x - t))`,
//!   in `0 ..= 4064`; it is reported when `p` is a corner, and 0 otherwise.
//! * Only pixels whose whole circle lies inside the image are **candidates**:
//!   `3 <= x <= W - 4` and `3 <= y <= H - 4`. Every other pixel is not a corner.
//! * No non-maximum suppression.

use crate::pgm::GrayImage;
use std::ops::RangeInclusive;

/// The 16 pixels of the radius-3 Bresenham circle, `(dx, dy)` with y pointing
/// down, in Rosten's order. Bit `i` of a mask refers to `CIRCLE[i]`.
pub const CIRCLE: [(i32, i32); 16] = [
    (0, 3),
    (1, 3),
    (2, 2),
    (3, 1),
    (3, 0),
    (3, -1),
    (2, -2),
    (1, -3),
    (0, -3),
    (-1, -3),
    (-2, -2),
    (-3, -1),
    (-3, 0),
    (-3, 1),
    (-2, 2),
    (-1, 3),
];

/// Legal values of [`FastParams::arc_length`].
pub const ARC_LENGTH_RANGE: RangeInclusive<u32> = 9..=12;
/// Legal values of [`FastParams::threshold`].
pub const THRESHOLD_RANGE: RangeInclusive<u8> = 1..=255;
/// Largest possible score: 16 terms of at most 254 each.
pub const MAX_SCORE: u16 = 16 * 254;

/// Detector parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FastParams {
    /// `N`, the number of contiguous circle pixels needed for a corner: 9 ..= 12.
    pub arc_length: u32,
    /// `t`, the intensity threshold: 1 ..= 255 (0 is not a legal threshold).
    pub threshold: u8,
}

impl Default for FastParams {
    /// FAST-9 with `t = 20`, the defaults of `docs/fast.md`.
    fn default() -> Self {
        FastParams {
            arc_length: 9,
            threshold: 20,
        }
    }
}

impl FastParams {
    /// Checks that `arc_length` is in 9 ..= 12 and `threshold` in 1 ..= 255.
    pub fn validate(&self) -> Result<(), String> {
        if !ARC_LENGTH_RANGE.contains(&self.arc_length) {
            return Err(format!(
                "arc_length {} is out of range: must be in {}..={}",
                self.arc_length,
                ARC_LENGTH_RANGE.start(),
                ARC_LENGTH_RANGE.end()
            ));
        }
        if !THRESHOLD_RANGE.contains(&self.threshold) {
            return Err(format!(
                "threshold {} is out of range: must be in {}..={}",
                self.threshold,
                THRESHOLD_RANGE.start(),
                THRESHOLD_RANGE.end()
            ));
        }
        Ok(())
    }
}

/// The detector's output for one pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct PixelResult {
    /// Whether the pixel is a corner.
    pub corner: bool,
    /// `V` (equation 5) when `corner`, otherwise 0. At most [`MAX_SCORE`].
    pub score: u16,
}

/// A detected corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Corner {
    pub x: u32,
    pub y: u32,
    pub score: u16,
}

/// Classifies the 16 circle pixels against the centre with threshold `t`.
///
/// Returns `(brighter, darker)` masks: bit `i` of `brighter` is set when
/// `ring[i] >= center + t`, bit `i` of `darker` when `ring[i] <= center - t`,
/// both computed exactly in `i32`. (With `t >= 1` no bit is set in both.)
pub fn classify(center: u8, ring: &[u8; 16], t: u8) -> (u16, u16) {
    let p = i32::from(center);
    let t = i32::from(t);
    let mut brighter = 0u16;
    let mut darker = 0u16;
    for (i, &x) in ring.iter().enumerate() {
        let x = i32::from(x);
        if x >= p + t {
            brighter |= 1 << i;
        }
        if x <= p - t {
            darker |= 1 << i;
        }
    }
    (brighter, darker)
}

/// Whether `mask` has at least `n` circularly contiguous set bits, i.e. whether
/// for some start `s` in 0..16 the bits `s, s+1, ..., s+n-1` (mod 16) are all
/// set. `n = 0` is trivially true; `n > 16` is false (there are only 16 pixels).
pub fn has_arc(mask: u16, n: u32) -> bool {
    if n > 16 {
        return false;
    }
    (0..16u32).any(|start| (0..n).all(|k| mask & (1 << ((start + k) % 16)) != 0))
}

/// The score `V` of equation 5 (computed whether or not the pixel is a corner):
/// the larger of the sum of `ring[i] - center - t` over brighter pixels and the
/// sum of `center - ring[i] - t` over darker pixels. In `0 ..= 4064` for `t >= 1`.
pub fn score(center: u8, ring: &[u8; 16], t: u8) -> u16 {
    let (brighter, darker) = classify(center, ring, t);
    let p = i32::from(center);
    let t = i32::from(t);
    let mut sum_bright = 0i32;
    let mut sum_dark = 0i32;
    for (i, &x) in ring.iter().enumerate() {
        let x = i32::from(x);
        if brighter & (1 << i) != 0 {
            sum_bright += x - p - t;
        }
        if darker & (1 << i) != 0 {
            sum_dark += p - x - t;
        }
    }
    // Each term is in 0 ..= 255 by the classification (0 ..= 254 for t >= 1), so
    // each sum is in 0 ..= 16 * 255 and the conversion is exact.
    sum_bright.max(sum_dark) as u16
}

/// Whether `(x, y)` is a candidate of a `w x h` image: its whole circle lies
/// inside the image, i.e. `3 <= x <= w - 4` and `3 <= y <= h - 4`.
pub fn is_candidate(x: usize, y: usize, w: usize, h: usize) -> bool {
    x >= 3 && y >= 3 && x + 4 <= w && y + 4 <= h
}

/// The 16 circle pixels around `(x, y)`, in [`CIRCLE`] order.
///
/// # Panics
/// If `(x, y)` is not a candidate (part of the circle is outside the image).
pub fn ring_at(img: &GrayImage, x: usize, y: usize) -> [u8; 16] {
    assert!(
        is_candidate(x, y, img.width, img.height),
        "ring_at: ({x}, {y}) is not a candidate of a {}x{} image",
        img.width,
        img.height
    );
    let mut ring = [0u8; 16];
    for (i, &(dx, dy)) in CIRCLE.iter().enumerate() {
        let cx = (x as i64 + i64::from(dx)) as usize;
        let cy = (y as i64 + i64::from(dy)) as usize;
        ring[i] = img.get(cx, cy);
    }
    ring
}

/// The result of pixel `(x, y)`: not a corner unless it is a candidate; for a
/// candidate, a corner when either mask has an arc of `arc_length`, with score
/// `V` then.
///
/// `p` must be valid ([`FastParams::validate`]); this is not checked here.
pub fn pixel_result(img: &GrayImage, x: usize, y: usize, p: &FastParams) -> PixelResult {
    if !is_candidate(x, y, img.width, img.height) {
        return PixelResult::default();
    }
    let center = img.get(x, y);
    let ring = ring_at(img, x, y);
    let (brighter, darker) = classify(center, &ring, p.threshold);
    let corner = has_arc(brighter, p.arc_length) || has_arc(darker, p.arc_length);
    PixelResult {
        corner,
        score: if corner {
            score(center, &ring, p.threshold)
        } else {
            0
        },
    }
}

/// Runs the detector on every pixel: `width * height` results in raster order
/// (index `y * width + x`). Images of any size are accepted; one narrower or
/// lower than 7 pixels simply has no candidates.
///
/// # Panics
/// If `p` is invalid (see [`FastParams::validate`]).
pub fn detect(img: &GrayImage, p: &FastParams) -> Vec<PixelResult> {
    if let Err(e) = p.validate() {
        panic!("fast::detect: {e}");
    }
    let mut out = Vec::with_capacity(img.width * img.height);
    for y in 0..img.height {
        for x in 0..img.width {
            out.push(pixel_result(img, x, y, p));
        }
    }
    out
}

/// The corners found by [`detect`], sorted by `y` then `x` (raster order).
///
/// # Panics
/// If `p` is invalid (see [`FastParams::validate`]).
pub fn corners(img: &GrayImage, p: &FastParams) -> Vec<Corner> {
    detect(img, p)
        .iter()
        .enumerate()
        .filter(|(_, r)| r.corner)
        .map(|(i, r)| Corner {
            x: (i % img.width) as u32,
            y: (i / img.width) as u32,
            score: r.score,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pgm::read_pgm;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::path::Path;

    /// A 7x7 image of `background` with centre (3, 3) = `center` and its
    /// circle pixels set from `ring`.
    fn image_with_ring(center: u8, background: u8, ring: &[u8; 16]) -> GrayImage {
        let mut img = GrayImage::from_fn(7, 7, |_, _| background);
        img.set(3, 3, center);
        for (i, &(dx, dy)) in CIRCLE.iter().enumerate() {
            img.set((3 + dx) as usize, (3 + dy) as usize, ring[i]);
        }
        img
    }

    /// A ring of `base` with positions `start, start+1, ... start+len-1` (mod 16) set to `value`.
    fn arc(base: u8, start: usize, len: usize, value: u8) -> [u8; 16] {
        let mut ring = [base; 16];
        for k in 0..len {
            ring[(start + k) % 16] = value;
        }
        ring
    }

    fn params(n: u32, t: u8) -> FastParams {
        FastParams {
            arc_length: n,
            threshold: t,
        }
    }

    /// The result at the centre of the 7x7 image, after checking every other
    /// pixel is reported as not a corner.
    fn centre_result(img: &GrayImage, p: &FastParams) -> PixelResult {
        let all = detect(img, p);
        assert_eq!(all.len(), 49);
        for (i, r) in all.iter().enumerate() {
            if i != 3 * 7 + 3 {
                assert_eq!(*r, PixelResult::default(), "pixel {i} is not a candidate");
            }
        }
        all[3 * 7 + 3]
    }

    #[test]
    fn circle_matches_the_specification_text() {
        let spec = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/fast.md"),
        )
        .expect("docs/fast.md");
        // The table is "i:(dx,dy)" items inside the first code block.
        let block = spec.split("```").nth(1).expect("circle code block");
        let mut parsed = Vec::new();
        for item in block.split_whitespace() {
            let (i, rest) = item.split_once(':').unwrap();
            let rest = rest.trim_start_matches('(').trim_end_matches(')');
            let (dx, dy) = rest.split_once(',').unwrap();
            parsed.push((
                i.parse::<usize>().unwrap(),
                (dx.parse::<i32>().unwrap(), dy.parse::<i32>().unwrap()),
            ));
        }
        assert_eq!(parsed.len(), 16);
        for (k, (i, d)) in parsed.into_iter().enumerate() {
            assert_eq!(i, k);
            assert_eq!(d, CIRCLE[k], "CIRCLE[{k}]");
        }
    }

    #[test]
    fn circle_is_a_closed_radius_3_ring() {
        for i in 0..16 {
            let (x0, y0) = CIRCLE[i];
            let (x1, y1) = CIRCLE[(i + 1) % 16];
            assert!(
                (x0 - x1).abs() <= 1 && (y0 - y1).abs() <= 1,
                "{i} and next are neighbours"
            );
            assert!(x0.abs().max(y0.abs()) == 3 || (x0.abs() == 2 && y0.abs() == 2));
            assert!(!CIRCLE[..i].contains(&CIRCLE[i]), "{i} is distinct");
        }
    }

    #[test]
    fn params_validate() {
        assert!(FastParams::default().validate().is_ok());
        assert_eq!(FastParams::default(), params(9, 20));
        for n in 9..=12 {
            assert!(params(n, 1).validate().is_ok());
            assert!(params(n, 255).validate().is_ok());
        }
        let e = params(8, 20).validate().unwrap_err();
        assert!(e.contains("arc_length 8") && e.contains("9..=12"), "{e}");
        assert!(params(13, 20)
            .validate()
            .unwrap_err()
            .contains("arc_length 13"));
        let e = params(9, 0).validate().unwrap_err();
        assert!(e.contains("threshold 0") && e.contains("1..=255"), "{e}");
    }

    #[test]
    #[should_panic(expected = "threshold 0")]
    fn detect_rejects_invalid_params() {
        detect(&GrayImage::from_fn(7, 7, |_, _| 0), &params(9, 0));
    }

    #[test]
    fn arc_of_9_exactly_at_threshold_is_a_corner_with_score_0() {
        // Centre 100, t = 20: 120 >= 100 + 20, each term 120 - 100 - 20 = 0.
        let ring = arc(100, 0, 9, 120);
        assert_eq!(classify(100, &ring, 20), (0x01FF, 0));
        assert_eq!(score(100, &ring, 20), 0);
        let img = image_with_ring(100, 100, &ring);
        assert_eq!(
            centre_result(&img, &params(9, 20)),
            PixelResult {
                corner: true,
                score: 0
            }
        );
        assert_eq!(
            corners(&img, &params(9, 20)),
            vec![Corner {
                x: 3,
                y: 3,
                score: 0
            }]
        );
    }

    #[test]
    fn one_below_threshold_is_not_brighter() {
        // 119 < 100 + 20.
        let ring = arc(100, 0, 16, 119);
        assert_eq!(classify(100, &ring, 20), (0, 0));
        let img = image_with_ring(100, 100, &ring);
        assert_eq!(centre_result(&img, &params(9, 20)), PixelResult::default());
    }

    #[test]
    fn arc_of_8_is_not_a_corner_and_reports_score_0() {
        // 8 brighter at 130: terms 10 each, V = 80, but no arc of 9.
        let ring = arc(100, 4, 8, 130);
        assert_eq!(classify(100, &ring, 20), (0x0FF0, 0));
        assert_eq!(score(100, &ring, 20), 80);
        let img = image_with_ring(100, 100, &ring);
        assert_eq!(
            centre_result(&img, &params(9, 20)),
            PixelResult {
                corner: false,
                score: 0
            }
        );
        assert!(corners(&img, &params(9, 20)).is_empty());
    }

    #[test]
    fn two_arcs_of_7_are_not_an_arc_of_9() {
        // Brighter everywhere except positions 0 and 8: two arcs of 7 (1..=7 and
        // 9..=15), 14 brighter pixels in all, but no 9 contiguous.
        let mut ring = [130u8; 16];
        ring[0] = 100;
        ring[8] = 100;
        assert_eq!(classify(100, &ring, 20).0, 0xFEFE);
        let img = image_with_ring(100, 100, &ring);
        assert_eq!(centre_result(&img, &params(9, 20)), PixelResult::default());
        // Only position 8 not brighter: 9..=15 and 0..=7 wrap into one arc of 15
        // (terms 10 each: V = 150).
        ring[0] = 130;
        let img = image_with_ring(100, 100, &ring);
        assert_eq!(
            centre_result(&img, &params(12, 20)),
            PixelResult {
                corner: true,
                score: 150
            }
        );
    }

    #[test]
    fn arc_wrapping_from_15_to_0() {
        // Positions 12, 13, 14, 15, 0, 1, 2, 3, 4 at 125: terms 5 each, V = 45.
        let ring = arc(100, 12, 9, 125);
        assert_eq!(classify(100, &ring, 20), (0xF01F, 0));
        assert_eq!(score(100, &ring, 20), 45);
        let img = image_with_ring(100, 100, &ring);
        assert_eq!(
            centre_result(&img, &params(9, 20)),
            PixelResult {
                corner: true,
                score: 45
            }
        );
        // 8 wrapping pixels (13..=15, 0..=4) is not enough.
        let img = image_with_ring(100, 100, &arc(100, 13, 8, 125));
        assert!(!centre_result(&img, &params(9, 20)).corner);
    }

    #[test]
    fn darker_polarity() {
        // Positions 3..=11 at 50: 50 <= 100 - 20, terms 100 - 50 - 20 = 30, V = 270.
        let ring = arc(100, 3, 9, 50);
        assert_eq!(classify(100, &ring, 20), (0, 0x0FF8));
        assert_eq!(score(100, &ring, 20), 270);
        let img = image_with_ring(100, 100, &ring);
        assert_eq!(
            centre_result(&img, &params(9, 20)),
            PixelResult {
                corner: true,
                score: 270
            }
        );
        // 81 > 100 - 20 is not darker.
        let img = image_with_ring(100, 100, &arc(100, 3, 9, 81));
        assert!(!centre_result(&img, &params(9, 20)).corner);
        // 80 is, with term 0.
        let img = image_with_ring(100, 100, &arc(100, 3, 9, 80));
        assert_eq!(
            centre_result(&img, &params(9, 20)),
            PixelResult {
                corner: true,
                score: 0
            }
        );
    }

    #[test]
    fn score_is_the_max_of_both_sums_including_pixels_off_the_arc() {
        // 9 darker at 70 (term 10 each: 90), the other 7 brighter at 200
        // (term 80 each: 560). Corner by its darker arc, V = 560.
        let mut ring = arc(200, 0, 9, 70);
        assert_eq!(classify(100, &ring, 20), (0xFE00, 0x01FF));
        let img = image_with_ring(100, 100, &ring);
        assert_eq!(
            centre_result(&img, &params(9, 20)),
            PixelResult {
                corner: true,
                score: 560
            }
        );
        // Brighter pixels off the arc count too: 0..=8 at 121 (term 1 each: 9)
        // and position 12 at 200 (term 80): V = 89.
        ring = arc(100, 0, 9, 121);
        ring[12] = 200;
        assert_eq!(score(100, &ring, 20), 89);
        let img = image_with_ring(100, 100, &ring);
        assert_eq!(
            centre_result(&img, &params(9, 20)),
            PixelResult {
                corner: true,
                score: 89
            }
        );
    }

    #[test]
    fn arc_length_12() {
        let twelve = image_with_ring(100, 100, &arc(100, 10, 12, 140)); // terms 20: V = 240
        let eleven = image_with_ring(100, 100, &arc(100, 10, 11, 140)); // V = 220
        assert_eq!(
            centre_result(&twelve, &params(12, 20)),
            PixelResult {
                corner: true,
                score: 240
            }
        );
        assert_eq!(
            centre_result(&eleven, &params(12, 20)),
            PixelResult::default()
        );
        for n in 9..=11 {
            assert_eq!(
                centre_result(&eleven, &params(n, 20)),
                PixelResult {
                    corner: true,
                    score: 220
                }
            );
        }
    }

    #[test]
    fn brighter_needs_exact_sum_above_255() {
        // I_p + t > 255: never brighter, even with every circle pixel at 255.
        for (center, t) in [(250u8, 20u8), (236, 20), (255, 1), (1, 255)] {
            let ring = [255u8; 16];
            assert_eq!(
                classify(center, &ring, t).0,
                0,
                "I_p {center} + t {t} > 255"
            );
            let img = image_with_ring(center, center, &ring);
            assert_eq!(centre_result(&img, &params(9, t)), PixelResult::default());
        }
        // I_p + t = 255 exactly: brighter, term 0.
        let ring = [255u8; 16];
        assert_eq!(classify(235, &ring, 20), (0xFFFF, 0));
        let img = image_with_ring(235, 235, &ring);
        assert_eq!(
            centre_result(&img, &params(12, 20)),
            PixelResult {
                corner: true,
                score: 0
            }
        );
    }

    #[test]
    fn darker_needs_exact_difference_below_0() {
        // I_p - t < 0: never darker, even with every circle pixel at 0.
        for (center, t) in [(10u8, 20u8), (19, 20), (0, 1), (254, 255)] {
            let ring = [0u8; 16];
            assert_eq!(classify(center, &ring, t).1, 0, "I_p {center} - t {t} < 0");
            let img = image_with_ring(center, center, &ring);
            assert_eq!(centre_result(&img, &params(9, t)), PixelResult::default());
        }
        // I_p - t = 0: darker, term 0.
        assert_eq!(classify(20, &[0u8; 16], 20), (0, 0xFFFF));
        let img = image_with_ring(20, 20, &[0u8; 16]);
        assert_eq!(
            centre_result(&img, &params(9, 20)),
            PixelResult {
                corner: true,
                score: 0
            }
        );
    }

    #[test]
    fn extreme_scores_fit_12_bits() {
        // 16 terms of 255 - 0 - 1 = 254.
        assert_eq!(score(0, &[255; 16], 1), 4064);
        assert_eq!(score(255, &[0; 16], 1), 4064);
        assert_eq!(MAX_SCORE, 4064);
        const { assert!(MAX_SCORE < 1 << 12) };
        let img = image_with_ring(0, 0, &[255; 16]);
        assert_eq!(
            centre_result(&img, &params(9, 1)),
            PixelResult {
                corner: true,
                score: 4064
            }
        );
    }

    #[test]
    fn never_both_polarities_with_positive_threshold() {
        for center in [0u8, 1, 100, 254, 255] {
            for t in [1u8, 2, 128, 255] {
                let ring: [u8; 16] = std::array::from_fn(|i| (i * 17) as u8);
                let (b, d) = classify(center, &ring, t);
                assert_eq!(b & d, 0);
            }
        }
    }

    #[test]
    fn candidates() {
        // 7x7: only the centre.
        let c: Vec<_> = (0..7)
            .flat_map(|y| (0..7).map(move |x| (x, y)))
            .filter(|&(x, y)| is_candidate(x, y, 7, 7))
            .collect();
        assert_eq!(c, vec![(3, 3)]);
        // 10x8: x in 3..=6, y in 3..=4.
        assert!(is_candidate(3, 3, 10, 8));
        assert!(is_candidate(6, 4, 10, 8));
        assert!(!is_candidate(7, 4, 10, 8));
        assert!(!is_candidate(6, 5, 10, 8));
        assert!(!is_candidate(2, 3, 10, 8));
        assert!(!is_candidate(3, 2, 10, 8));
        // Too small images have none.
        for (w, h) in [(6, 100), (100, 6), (0, 0)] {
            for y in 0..h.min(10) {
                for x in 0..w.min(10) {
                    assert!(!is_candidate(x, y, w, h));
                }
            }
        }
        // A 6x6 image: detect still returns 36 non-corners.
        let r = detect(
            &GrayImage::from_fn(6, 6, |x, _| if x > 2 { 255 } else { 0 }),
            &params(9, 1),
        );
        assert_eq!(r, vec![PixelResult::default(); 36]);
    }

    #[test]
    fn border_pixels_are_never_corners() {
        // A single dark pixel in a bright image has all 16 circle pixels
        // brighter: it is a corner exactly where it is a candidate.
        for y in 0..9 {
            for x in 0..9 {
                let mut img = GrayImage::from_fn(9, 9, |_, _| 200);
                img.set(x, y, 10);
                let r = detect(&img, &params(12, 20));
                let expected_corner = is_candidate(x, y, 9, 9);
                assert_eq!(r[y * 9 + x].corner, expected_corner, "({x}, {y})");
                if expected_corner {
                    assert_eq!(r[y * 9 + x].score, 16 * (200 - 10 - 20));
                }
                assert_eq!(
                    r.iter().filter(|r| r.corner).count(),
                    usize::from(expected_corner)
                );
            }
        }
    }

    /// Naive arc test on the 16-character string of the mask, doubled so that
    /// wrapping arcs appear as substrings.
    fn has_arc_naive(mask: u16, n: u32) -> bool {
        let s: String = (0..16)
            .map(|i| if mask >> i & 1 == 1 { '1' } else { '0' })
            .collect();
        let doubled = format!("{s}{s}");
        doubled.contains(&"1".repeat(n as usize))
    }

    #[test]
    fn has_arc_matches_naive_on_all_masks() {
        for n in 9..=12u32 {
            for mask in 0..=u16::MAX {
                assert_eq!(
                    has_arc(mask, n),
                    has_arc_naive(mask, n),
                    "mask {mask:#06x}, n {n}"
                );
            }
        }
    }

    #[test]
    fn has_arc_edge_lengths() {
        assert!(has_arc(0, 0));
        assert!(!has_arc(0, 1));
        assert!(has_arc(0x8000, 1));
        assert!(has_arc(0xFFFF, 16));
        assert!(!has_arc(0xFFFE, 16));
        assert!(has_arc(0xFFFE, 15));
        assert!(!has_arc(0xFFFF, 17));
        // Rotations of a 9-arc all pass; of an 8-arc none does for n = 9.
        for r in 0..16 {
            assert!(has_arc(0x01FFu16.rotate_left(r), 9));
            assert!(!has_arc(0x00FFu16.rotate_left(r), 9));
        }
    }

    // ---------------------------------------------------------------------
    // An independent second formulation, OpenCV style (`FAST`, TYPE_9_16
    // generalised to N, threshold t' = t - 1, no non-maximum suppression):
    // strict comparisons against t', pixel offsets into the flat buffer, and
    // arcs found by counting runs along the circle walked 16 + N - 1 times.
    // docs/fast.md states both are the same detector; these tests check it.
    // ---------------------------------------------------------------------

    fn opencv_style(img: &GrayImage, n: u32, t: u8) -> Vec<PixelResult> {
        let w = img.width as isize;
        let h = img.height as isize;
        let tp = i32::from(t) - 1; // OpenCV's threshold
        let offsets: Vec<isize> = CIRCLE
            .iter()
            .map(|&(dx, dy)| dy as isize * w + dx as isize)
            .collect();
        let mut out = vec![PixelResult::default(); img.pixels.len()];
        for y in 3..h - 3 {
            for x in 3..w - 3 {
                let k = y * w + x;
                let v = i32::from(img.pixels[k as usize]);
                // 1 = darker, 2 = brighter, 0 = similar.
                let state: Vec<u8> = offsets
                    .iter()
                    .map(|&o| {
                        let d = i32::from(img.pixels[(k + o) as usize]) - v;
                        if d > tp {
                            2
                        } else if d < -tp {
                            1
                        } else {
                            0
                        }
                    })
                    .collect();
                let mut is_corner = false;
                for polarity in [1u8, 2u8] {
                    let mut count = 0;
                    for i in 0..(16 + n as usize - 1) {
                        if state[i % 16] == polarity {
                            count += 1;
                            if count >= n {
                                is_corner = true;
                            }
                        } else {
                            count = 0;
                        }
                    }
                }
                if is_corner {
                    let mut bright = 0i32;
                    let mut dark = 0i32;
                    for &o in &offsets {
                        let d = i32::from(img.pixels[(k + o) as usize]) - v;
                        if d > tp {
                            bright += d - tp - 1;
                        } else if d < -tp {
                            dark += -d - tp - 1;
                        }
                    }
                    out[k as usize] = PixelResult {
                        corner: true,
                        score: bright.max(dark) as u16,
                    };
                }
            }
        }
        out
    }

    /// Images with flat regions, edges and single dots, so that many pixels
    /// are corners and many are near the threshold.
    fn structured_image(rng: &mut ChaCha8Rng, w: usize, h: usize) -> GrayImage {
        let palette: Vec<u8> = (0..4).map(|_| rng.gen()).collect();
        let noise: u8 = rng.gen_range(0..4);
        let mut img = GrayImage::from_fn(w, h, |_, _| palette[0]);
        for _ in 0..rng.gen_range(0..6) {
            let (x0, y0) = (rng.gen_range(0..w), rng.gen_range(0..h));
            let (x1, y1) = (rng.gen_range(x0..w), rng.gen_range(y0..h));
            let v = palette[rng.gen_range(0..4)];
            for y in y0..=y1 {
                for x in x0..=x1 {
                    img.set(x, y, v);
                }
            }
        }
        for _ in 0..rng.gen_range(0..8) {
            let v = palette[rng.gen_range(0..4)];
            img.set(rng.gen_range(0..w), rng.gen_range(0..h), v);
        }
        for p in img.pixels.iter_mut() {
            *p = p.saturating_add(rng.gen_range(0..=noise));
        }
        img
    }

    #[test]
    fn opencv_formulation_agrees_on_seeded_structured_images() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_fa57);
        let mut total_corners = 0;
        for _ in 0..400 {
            let w = rng.gen_range(7..24);
            let h = rng.gen_range(7..24);
            let img = structured_image(&mut rng, w, h);
            let n = rng.gen_range(9..=12);
            let t = if rng.gen_bool(0.2) {
                rng.gen_range(1..=255)
            } else {
                rng.gen_range(1..60)
            };
            let ours = detect(&img, &params(n, t));
            assert_eq!(
                ours,
                opencv_style(&img, n, t),
                "{w}x{h} N={n} t={t} {:?}",
                img.pixels
            );
            total_corners += ours.iter().filter(|r| r.corner).count();
        }
        assert!(
            total_corners > 500,
            "the comparison is not vacuous: {total_corners} corners"
        );
    }

    proptest! {
        #[test]
        fn opencv_formulation_agrees_on_random_images(
            w in 7usize..14, h in 7usize..14, n in 9u32..=12, t in 1u8..=255,
            pixels in proptest::collection::vec(
                prop_oneof![Just(0u8), Just(255u8), 90u8..110, any::<u8>()], 14 * 14),
        ) {
            let img = GrayImage::new(w, h, pixels[..w * h].to_vec());
            prop_assert_eq!(detect(&img, &params(n, t)), opencv_style(&img, n, t));
        }
    }

    /// Corner counts of OpenCV 5.1.0 `FastFeatureDetector` (TYPE_9_16,
    /// threshold `t - 1`, `nonmaxSuppression = false`) on the real images,
    /// recorded once with the Python bindings; the corner sets themselves were
    /// compared and are identical to [`corners`] for all these cases.
    const OPENCV_COUNTS: [(&str, [(u8, usize); 5]); 5] = [
        (
            "astronaut_512.pgm",
            [(1, 106186), (5, 34549), (20, 7818), (60, 1007), (200, 2)],
        ),
        (
            "brick_512.pgm",
            [(1, 80328), (5, 14775), (20, 2080), (60, 4), (200, 0)],
        ),
        (
            "camera_512.pgm",
            [(1, 91294), (5, 33744), (20, 7055), (60, 581), (200, 0)],
        ),
        (
            "coffee_davis.pgm",
            [(1, 17152), (5, 6343), (20, 1084), (60, 191), (200, 0)],
        ),
        (
            "coffee_vga.pgm",
            [(1, 130026), (5, 37649), (20, 4526), (60, 422), (200, 1)],
        ),
    ];

    #[test]
    fn real_images_match_recorded_opencv_counts() {
        for (name, cases) in OPENCV_COUNTS {
            let img = read_pgm(&images_dir().join(name)).unwrap_or_else(|e| panic!("{e}"));
            for (t, expected) in cases {
                assert_eq!(corners(&img, &params(9, t)).len(), expected, "{name} t={t}");
            }
        }
    }

    fn images_dir() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/images")
    }

    #[test]
    fn real_images_plausible_deterministic_and_opencv_equivalent() {
        for name in [
            "astronaut_512.pgm",
            "brick_512.pgm",
            "camera_512.pgm",
            "coffee_davis.pgm",
            "coffee_vga.pgm",
        ] {
            let img = read_pgm(&images_dir().join(name)).unwrap_or_else(|e| panic!("{e}"));
            let candidates = (img.width - 6) * (img.height - 6);
            let p = FastParams::default();
            let first = detect(&img, &p);
            assert_eq!(first.len(), img.width * img.height);
            let found = corners(&img, &p);
            assert!(found.len() >= 50, "{name}: only {} corners", found.len());
            assert!(
                found.len() * 10 < candidates,
                "{name}: {} corners of {candidates} candidates",
                found.len()
            );
            for c in &found {
                assert!(is_candidate(
                    c.x as usize,
                    c.y as usize,
                    img.width,
                    img.height
                ));
                assert!(c.score <= MAX_SCORE);
            }
            assert!(
                found
                    .windows(2)
                    .all(|w| (w[0].y, w[0].x) < (w[1].y, w[1].x)),
                "sorted by y then x"
            );
            assert_eq!(detect(&img, &p), first, "{name}: deterministic");
            assert_eq!(
                opencv_style(&img, 9, 20),
                first,
                "{name}: OpenCV formulation"
            );
            // A larger N or t finds no more corners.
            assert!(corners(&img, &params(12, 20)).len() <= found.len());
            assert!(corners(&img, &params(9, 40)).len() <= found.len());
            eprintln!(
                "{name}: {} corners (N=9, t=20) of {candidates} candidates",
                found.len()
            );
        }
    }
}
