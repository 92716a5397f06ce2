//! The correlator cores of Piat et al. 2018, section 6.3 (Figs. 19 and 21):
//! each core holds a reference descriptor and a search window (ROI) and
//! finds, over one frame, the pixel of its ROI whose BRIEF descriptor is
//! nearest to the reference. Specified in `docs/brief.md`.
//!
//! # Rules
//!
//! 1. **ROI** ([`Roi`]): `x0, y0` (signed), `width, height`; clipped to the
//!    image ([`Roi::clip`]) to the inclusive ranges
//!    `max(x0, 0) ..= min(x0 + width, W) - 1` and likewise in y. A ROI that
//!    is empty after clipping (or of width or height 0) holds no pixel.
//! 2. **Candidates**: the pixels of the clipped ROI that have a descriptor
//!    (`brief` rule 4); with `corners_only`, only those that are also FAST
//!    corners.
//! 3. **Best**: candidates are visited in raster order; a candidate is
//!    taken when none is held yet or when its Hamming distance to the
//!    reference is **strictly less** than the held one's. Ties therefore go
//!    to the first candidate in raster order.
//! 4. **Result** ([`Match`]): `x, y`, that pixel's descriptor and the
//!    distance; `None` ("not found") when the ROI holds no candidate.
//! 5. **References of `slamhdl match`** ([`select_references`]): the tile
//!    corners of frame 1 that are found and have a descriptor, ordered by
//!    score, highest first, ties by raster order (`y * W + x`, lowest
//!    first); the first `M` of them (fewer when there are fewer), each with
//!    the `w x w` ROI at `x0 = x - floor(w / 2)`, `y0 = y - floor(w / 2)`.

use crate::brief::{self, Pair};
use crate::pgm::GrayImage;

/// A search window (rule 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Roi {
    /// Left column, may lie left of the image.
    pub x0: i64,
    /// Top row, may lie above the image.
    pub y0: i64,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// A ROI clipped to an image: inclusive bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClippedRoi {
    /// First column.
    pub x0: u32,
    /// Last column.
    pub x1: u32,
    /// First row.
    pub y0: u32,
    /// Last row.
    pub y1: u32,
}

impl ClippedRoi {
    /// Whether `(x, y)` lies inside.
    pub fn contains(&self, x: u32, y: u32) -> bool {
        (self.x0..=self.x1).contains(&x) && (self.y0..=self.y1).contains(&y)
    }
}

impl Roi {
    /// The `w x w` window centred on `(x, y)` as `slamhdl match` places it
    /// (rule 5).
    pub fn centred(x: u32, y: u32, w: u32) -> Roi {
        let h = (w / 2) as i64;
        Roi { x0: x as i64 - h, y0: y as i64 - h, width: w, height: w }
    }

    /// Rule 1: the inclusive bounds inside a `w x h` image, `None` when empty.
    pub fn clip(&self, w: u32, h: u32) -> Option<ClippedRoi> {
        let x0 = self.x0.max(0);
        let y0 = self.y0.max(0);
        let x1 = (self.x0 + self.width as i64).min(w as i64) - 1;
        let y1 = (self.y0 + self.height as i64).min(h as i64) - 1;
        (x0 <= x1 && y0 <= y1).then_some(ClippedRoi { x0: x0 as u32, x1: x1 as u32, y0: y0 as u32, y1: y1 as u32 })
    }
}

/// One core's task: the reference and its ROI.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reference {
    /// The reference descriptor.
    pub descriptor: u128,
    /// The search window.
    pub roi: Roi,
}

/// A core's result (rule 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Match {
    /// Column of the best candidate.
    pub x: u32,
    /// Row of the best candidate.
    pub y: u32,
    /// Its descriptor.
    pub descriptor: u128,
    /// Its Hamming distance to the reference, 0 ..= 128.
    pub distance: u32,
}

/// Rules 1 to 4 for every reference over one frame. `descriptors` are the
/// frame's, in raster order ([`brief::descriptors`]); `corners`, when given
/// (`corners_only`), marks the pixels that are FAST corners, in raster
/// order.
pub fn correlate(
    width: u32,
    height: u32,
    descriptors: &[Option<u128>],
    corners: Option<&[bool]>,
    refs: &[Reference],
) -> Vec<Option<Match>> {
    assert_eq!(descriptors.len(), width as usize * height as usize, "one descriptor slot per pixel");
    refs.iter()
        .map(|r| {
            let c = r.roi.clip(width, height)?;
            let mut best: Option<Match> = None;
            for y in c.y0..=c.y1 {
                for x in c.x0..=c.x1 {
                    let i = (y * width + x) as usize;
                    let Some(d) = descriptors[i] else { continue };
                    if corners.is_some_and(|k| !k[i]) {
                        continue;
                    }
                    let dist = brief::hamming(d, r.descriptor);
                    if best.is_none_or(|b| dist < b.distance) {
                        best = Some(Match { x, y, descriptor: d, distance: dist });
                    }
                }
            }
            best
        })
        .collect()
}

/// [`correlate`] on an image with the given test pairs.
pub fn correlate_image(img: &GrayImage, pairs: &[Pair], corners: Option<&[bool]>, refs: &[Reference]) -> Vec<Option<Match>> {
    let d = brief::descriptors(img, pairs);
    correlate(img.width as u32, img.height as u32, &d, corners, refs)
}

/// A tile corner that may become a reference: position, score, descriptor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Candidate {
    /// Column.
    pub x: u32,
    /// Row.
    pub y: u32,
    /// FAST score.
    pub score: u32,
    /// Its descriptor, `None` when too close to the border.
    pub descriptor: Option<u128>,
}

/// Rule 5: the references of `slamhdl match` from frame 1's tile corners
/// (those not found are left out by the caller or here when they have no
/// descriptor), for a frame `width` wide, `m` cores and `w x w` windows.
pub fn select_references(candidates: &[Candidate], width: u32, m: usize, w: u32) -> Vec<(Candidate, Reference)> {
    let mut c: Vec<Candidate> = candidates.iter().copied().filter(|c| c.descriptor.is_some()).collect();
    c.sort_by_key(|c| (std::cmp::Reverse(c.score), c.y as u64 * width as u64 + c.x as u64));
    c.truncate(m);
    c.into_iter()
        .map(|c| (c, Reference { descriptor: c.descriptor.expect("filtered"), roi: Roi::centred(c.x, c.y, w) }))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn rule_1_clipping() {
        let r = Roi::centred(2, 3, 31);
        assert_eq!(r.x0, -13);
        assert_eq!(r.clip(640, 480), Some(ClippedRoi { x0: 0, x1: 17, y0: 0, y1: 18 }));
        assert_eq!(Roi { x0: 630, y0: 470, width: 31, height: 31 }.clip(640, 480), Some(ClippedRoi { x0: 630, x1: 639, y0: 470, y1: 479 }));
        assert_eq!(Roi { x0: 640, y0: 0, width: 5, height: 5 }.clip(640, 480), None);
        assert_eq!(Roi { x0: -5, y0: 0, width: 5, height: 5 }.clip(640, 480), None);
        assert_eq!(Roi { x0: 3, y0: 3, width: 0, height: 5 }.clip(640, 480), None);
    }

    #[test]
    fn rule_3_ties_go_to_the_first_in_raster_order() {
        // every descriptor equal: the first described pixel of the ROI wins
        let (w, h) = (20u32, 20u32);
        let d: Vec<Option<u128>> =
            (0..w * h).map(|i| brief::is_described((i % w) as usize, (i / w) as usize, 20, 20).then_some(5)).collect();
        let r = Reference { descriptor: 4, roi: Roi { x0: 2, y0: 6, width: 10, height: 3 } };
        let m = correlate(w, h, &d, None, &[r])[0].unwrap();
        assert_eq!((m.x, m.y, m.distance, m.descriptor), (4, 6, 1, 5));
        // a strictly better one later is taken
        let mut d2 = d.clone();
        d2[(8 * w + 11) as usize] = Some(4);
        let m = correlate(w, h, &d2, None, &[r])[0].unwrap();
        assert_eq!((m.x, m.y, m.distance), (11, 8, 0));
        // corners only: only marked pixels
        let mut k = vec![false; (w * h) as usize];
        k[(7 * w + 9) as usize] = true;
        let m = correlate(w, h, &d2, Some(&k), &[r])[0].unwrap();
        assert_eq!((m.x, m.y), (9, 7));
        // a ROI of border pixels only: not found
        let r = Reference { descriptor: 0, roi: Roi { x0: 0, y0: 0, width: 4, height: 20 } };
        assert_eq!(correlate(w, h, &d, None, &[r])[0], None);
    }

    #[test]
    fn rule_5_selection() {
        let c = |x, y, score, d: Option<u128>| Candidate { x, y, score, descriptor: d };
        let cands = [c(10, 10, 50, Some(1)), c(30, 5, 80, Some(2)), c(5, 20, 80, Some(3)), c(3, 3, 99, None), c(40, 40, 10, Some(4))];
        let s = select_references(&cands, 64, 3, 31);
        let got: Vec<(u32, u32)> = s.iter().map(|(c, _)| (c.x, c.y)).collect();
        assert_eq!(got, vec![(30, 5), (5, 20), (10, 10)]);
        assert_eq!(s[0].1.roi, Roi { x0: 15, y0: -10, width: 31, height: 31 });
        assert_eq!(select_references(&cands, 64, 10, 31).len(), 4);
    }

    proptest! {
        #[test]
        fn prop_the_result_is_a_minimum_of_the_roi(seed in 0u64..1000, x0 in -5i64..25, y0 in -5i64..25, rw in 0u32..20, rh in 0u32..20) {
            let (w, h) = (23u32, 17u32);
            let img = GrayImage::from_fn(w as usize, h as usize, |x, y| (((x as u64).wrapping_mul(2654435761).wrapping_add((y as u64).wrapping_mul(40503)).wrapping_add(seed.wrapping_mul(97))) >> 5) as u8);
            let pairs = brief::pairs(seed);
            let d = brief::descriptors(&img, &pairs);
            let r = Reference { descriptor: (seed as u128).wrapping_mul(0x9E37_79B9_7F4A_7C15_F39C_C060_5CED_C835), roi: Roi { x0, y0, width: rw, height: rh } };
            let got = correlate(w, h, &d, None, &[r])[0];
            let inside: Vec<(u32, u32, u128)> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y)))
                .filter(|&(x, y)| (x as i64) >= x0 && (x as i64) < x0 + rw as i64 && (y as i64) >= y0 && (y as i64) < y0 + rh as i64)
                .filter_map(|(x, y)| d[(y * w + x) as usize].map(|v| (x, y, v))).collect();
            match got {
                None => prop_assert!(inside.is_empty()),
                Some(m) => {
                    let min = inside.iter().map(|c| brief::hamming(c.2, r.descriptor)).min().unwrap();
                    prop_assert_eq!(m.distance, min);
                    let first = inside.iter().find(|c| brief::hamming(c.2, r.descriptor) == min).unwrap();
                    prop_assert_eq!((m.x, m.y, m.descriptor), (first.0, first.1, first.2));
                }
            }
        }
    }
}
