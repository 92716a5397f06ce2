//! Scene-structure detection: from a DSI (of any score type) to a
//! semi-dense depth map and a point cloud. Engine-independent: every step
//! below depends only on the DSI scores, the plane depths and `Kv`.
//!
//! For each virtual pixel `(x, y)` of a `W x H` DSI with `N` planes:
//!
//! 1. **Confidence** `c(x, y) = max_z DSI(x, y, z)`; the **depth index** is
//!    the first plane reaching it (the smallest `z` with `DSI(x, y, z) = c`).
//! 2. **8-bit confidence** (min-max normalisation over the image, rounding
//!    half up): `c8 = floor((510 (c - cmin) + r) / (2 r))`, `r = cmax - cmin`;
//!    all zeros when `r = 0`. (Evaluated in `f64`; exact for integer scores.)
//! 3. **Adaptive Gaussian threshold**: `G = g * c8` with the separable kernel
//!    `g` = `[1 2 1]/4` (size 3), `[1 4 6 4 1]/16` (size 5) or
//!    `[2 7 14 18 14 7 2]/64` (size 7, OpenCV's fixed table), borders
//!    replicated, computed exactly in integers and rounded half up:
//!    `G = floor((S + W^2/2) / W^2)` with `S` the integer weighted sum and `W`
//!    the kernel's weight sum. `mask = c8 - G > C`.
//! 4. **Median** of the depth indices over the masked pixels of the
//!    `m x m` window around each masked pixel (pixels outside the image are
//!    not counted), the lower median for an even count: the value at
//!    0-based position `(n + 1)/2 - 1` of the sorted values. Unmasked pixels
//!    keep their index (they have no depth).
//! 5. **Border**: the mask is cleared where `x <= b`, `x >= W - b`,
//!    `y <= b` or `y >= H - b` (as the reference does, after the median);
//!    `b = 0` clears nothing.
//! 6. **Depth** `d(x, y) = z_{index}` in metres where masked, 0 elsewhere.
//! 7. **Point cloud** in the reference camera's frame: each masked pixel
//!    gives `d Kv^-1 [x, y, 1]^T`; then **radius outlier removal** keeps the
//!    points with at least `k` other points within distance `radius`
//!    (`|p - q| <= radius`), in pixel order.

use std::collections::HashMap;

use serde::Serialize;

use crate::dsi::{Dsi, Score};
use crate::geometry::VirtualCamera;

/// Parameters of the detection stage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DetectParams {
    /// Gaussian kernel size: 3, 5 or 7.
    pub kernel: u32,
    /// The threshold offset `C`.
    pub c: i32,
    /// Median window size (odd, 1 = none).
    pub median: u32,
    /// Border `b`.
    pub border: u32,
}

/// Result of [`detect`]; all images are row-major `width x height`.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// Image width (`dim_x`).
    pub width: usize,
    /// Image height (`dim_y`).
    pub height: usize,
    /// `c(x, y)`.
    pub confidence: Vec<f64>,
    /// The min-max normalised 8-bit confidence `c8`.
    pub confidence_u8: Vec<u8>,
    /// The depth index before the median (first maximum).
    pub depth_index: Vec<u8>,
    /// The depth index after the masked median.
    pub depth_index_filtered: Vec<u8>,
    /// The semi-dense mask (after the border is cleared).
    pub mask: Vec<bool>,
    /// Depth in metres where masked, 0 elsewhere.
    pub depth: Vec<f64>,
}

impl Detection {
    /// Number of masked pixels.
    pub fn masked_pixels(&self) -> usize {
        self.mask.iter().filter(|&&m| m).count()
    }
}

/// Step 1: confidence and first-maximum depth index (index saturates at 255;
/// DSIs have at most 256 planes).
pub fn confidence_and_index<T: Score>(dsi: &Dsi<T>) -> (Vec<f64>, Vec<u8>) {
    let s = dsi.shape();
    let n = s.plane_len();
    let mut conf: Vec<f64> = vec![f64::NEG_INFINITY; n];
    let mut idx = vec![0u8; n];
    if s.dim_z == 0 {
        return (vec![0.0; n], idx);
    }
    for z in 0..s.dim_z {
        let plane = dsi.plane(z);
        let zi = z.min(255) as u8;
        for ((c, i), &v) in conf.iter_mut().zip(idx.iter_mut()).zip(plane) {
            let v: f64 = v.into();
            // strictly greater: the first maximum wins; NaN never wins
            if v > *c {
                *c = v;
                *i = zi;
            }
        }
    }
    for c in &mut conf {
        if *c == f64::NEG_INFINITY {
            *c = 0.0;
        }
    }
    (conf, idx)
}

/// Step 2: min-max normalisation to 8 bits, rounding half up.
pub fn normalize_u8(c: &[f64]) -> Vec<u8> {
    let finite = c.iter().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let r = hi - lo;
    if r.is_nan() || r <= 0.0 || r.is_infinite() {
        return vec![0; c.len()];
    }
    c.iter()
        .map(|&v| {
            if !v.is_finite() {
                return 0;
            }
            let q = ((510.0 * (v - lo) + r) / (2.0 * r)).floor();
            q.clamp(0.0, 255.0) as u8
        })
        .collect()
}

/// The integer kernel of size 3, 5 or 7 (see the module doc); other sizes
/// fall back to 5.
pub fn gaussian_kernel(size: u32) -> &'static [u32] {
    match size {
        3 => &[1, 2, 1],
        7 => &[2, 7, 14, 18, 14, 7, 2],
        _ => &[1, 4, 6, 4, 1],
    }
}

/// `G = g * img` (separable, replicated borders, exact integer sum, rounded
/// half up).
pub fn gaussian_blur_u8(img: &[u8], w: usize, h: usize, size: u32) -> Vec<u8> {
    let k = gaussian_kernel(size);
    let r = (k.len() / 2) as isize;
    let wsum: u32 = k.iter().sum();
    let clampi = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
    // horizontal pass: integer sums (no rounding)
    let mut tmp = vec![0u32; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut s = 0u32;
            for (j, &kj) in k.iter().enumerate() {
                let xx = clampi(x as isize + j as isize - r, w);
                s += kj * u32::from(img[y * w + xx]);
            }
            tmp[y * w + x] = s;
        }
    }
    let total = wsum * wsum;
    let mut out = vec![0u8; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut s = 0u32;
            for (j, &kj) in k.iter().enumerate() {
                let yy = clampi(y as isize + j as isize - r, h);
                s += kj * tmp[yy * w + x];
            }
            out[y * w + x] = ((s + total / 2) / total) as u8;
        }
    }
    out
}

/// Step 3: `mask = c8 - G(c8) > C`.
pub fn adaptive_threshold(c8: &[u8], w: usize, h: usize, size: u32, c: i32) -> Vec<bool> {
    let g = gaussian_blur_u8(c8, w, h, size);
    c8.iter().zip(&g).map(|(&v, &gv)| i32::from(v) - i32::from(gv) > c).collect()
}

/// Step 4: the masked lower median (see the module doc).
pub fn masked_median(idx: &[u8], mask: &[bool], w: usize, h: usize, size: u32) -> Vec<u8> {
    let r = (size / 2) as isize;
    let mut out = idx.to_vec();
    if r == 0 {
        return out;
    }
    let mut vals: Vec<u8> = Vec::with_capacity((size * size) as usize);
    for y in 0..h as isize {
        for x in 0..w as isize {
            if !mask[y as usize * w + x as usize] {
                continue;
            }
            vals.clear();
            for yy in (y - r).max(0)..=(y + r).min(h as isize - 1) {
                for xx in (x - r).max(0)..=(x + r).min(w as isize - 1) {
                    let i = yy as usize * w + xx as usize;
                    if mask[i] {
                        vals.push(idx[i]);
                    }
                }
            }
            vals.sort_unstable();
            // n >= 1: the pixel itself is masked
            out[y as usize * w + x as usize] = vals[vals.len().div_ceil(2) - 1];
        }
    }
    out
}

/// Step 5: clears `x <= b`, `x >= w - b`, `y <= b`, `y >= h - b` (nothing for `b = 0`).
pub fn clear_border(mask: &mut [bool], w: usize, h: usize, b: usize) {
    if b == 0 {
        return;
    }
    for y in 0..h {
        for x in 0..w {
            if x <= b || x + b >= w || y <= b || y + b >= h {
                mask[y * w + x] = false;
            }
        }
    }
}

/// Steps 1-6.
pub fn detect<T: Score>(dsi: &Dsi<T>, depths: &[f64], p: &DetectParams) -> Detection {
    let s = dsi.shape();
    let (w, h) = (s.dim_x, s.dim_y);
    let (confidence, depth_index) = confidence_and_index(dsi);
    let confidence_u8 = normalize_u8(&confidence);
    let mut mask = adaptive_threshold(&confidence_u8, w, h, p.kernel, p.c);
    let depth_index_filtered = masked_median(&depth_index, &mask, w, h, p.median);
    clear_border(&mut mask, w, h, p.border as usize);
    let depth = mask
        .iter()
        .zip(&depth_index_filtered)
        .map(|(&m, &i)| if m { depths.get(usize::from(i)).copied().unwrap_or(0.0) } else { 0.0 })
        .collect();
    Detection { width: w, height: h, confidence, confidence_u8, depth_index, depth_index_filtered, mask, depth }
}

/// Step 7a: the masked pixels back-projected with `Kv`, in pixel order.
pub fn point_cloud(det: &Detection, kv: &VirtualCamera) -> Vec<[f64; 3]> {
    let mut pts = Vec::new();
    for y in 0..det.height {
        for x in 0..det.width {
            let i = y * det.width + x;
            if det.mask[i] && det.depth[i] > 0.0 {
                let p = kv.back_project(x as f64, y as f64, det.depth[i]);
                pts.push([p.x, p.y, p.z]);
            }
        }
    }
    pts
}

/// Step 7b: keeps the points with at least `min_neighbours` other points
/// within `radius` (inclusive), in their input order. Uses a uniform grid of
/// cell size `radius`, so only the 27 surrounding cells are searched.
pub fn radius_outlier_removal(points: &[[f64; 3]], radius: f64, min_neighbours: usize) -> Vec<[f64; 3]> {
    if min_neighbours == 0 {
        return points.to_vec();
    }
    if !(radius > 0.0 && radius.is_finite()) {
        return Vec::new();
    }
    let cell = |p: &[f64; 3]| -> [i64; 3] { [0, 1, 2].map(|j| (p[j] / radius).floor() as i64) };
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        if p.iter().all(|v| v.is_finite()) {
            grid.entry(cell(p)).or_default().push(i);
        }
    }
    let r2 = radius * radius;
    let mut out = Vec::new();
    for (i, p) in points.iter().enumerate() {
        if !p.iter().all(|v| v.is_finite()) {
            continue;
        }
        let c = cell(p);
        let mut n = 0usize;
        'search: for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        for &j in list {
                            if j == i {
                                continue;
                            }
                            let q = &points[j];
                            let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                            if d2 <= r2 {
                                n += 1;
                                if n >= min_neighbours {
                                    break 'search;
                                }
                            }
                        }
                    }
                }
            }
        }
        if n >= min_neighbours {
            out.push(*p);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsi::DsiShape;

    #[test]
    fn first_maximum_is_the_depth_index() {
        let s = DsiShape { dim_x: 2, dim_y: 1, dim_z: 4 };
        // pixel 0: scores 1 3 3 2 -> max 3 at plane 1; pixel 1: all 0 -> plane 0
        let data = vec![1.0f32, 0.0, 3.0, 0.0, 3.0, 0.0, 2.0, 0.0];
        let d = Dsi::from_vec(s, data).unwrap();
        let (c, i) = confidence_and_index(&d);
        assert_eq!(c, vec![3.0, 0.0]);
        assert_eq!(i, vec![1, 0]);
        let u = Dsi::from_vec(s, vec![0u16, 5, 0, 9, 0, 9, 0, 1]).unwrap();
        assert_eq!(confidence_and_index(&u), (vec![0.0, 9.0], vec![0, 1]));
    }

    #[test]
    fn normalisation_rounds_half_up() {
        // range 510: (v - 0) * 255 / 510 = v / 2 -> 1 -> 0.5 -> 1 (half up), 3 -> 1.5 -> 2
        assert_eq!(normalize_u8(&[0.0, 1.0, 3.0, 510.0]), vec![0, 1, 2, 255]);
        assert_eq!(normalize_u8(&[4.0, 4.0]), vec![0, 0]);
        assert_eq!(normalize_u8(&[2.0, 4.0, 3.0]), vec![0, 255, 128]); // 127.5 -> 128
    }

    #[test]
    fn gaussian_and_threshold_by_hand() {
        // 5x5 image, a single 255 in the centre (replicated borders are zeros).
        let (w, h) = (5, 5);
        let mut img = vec![0u8; 25];
        img[12] = 255;
        let g = gaussian_blur_u8(&img, w, h, 5);
        // centre weight 6*6/256 = 36/256: 255*36/256 = 35.86 -> 36
        assert_eq!(g[12], 36);
        // (1,2): 4*6/256 * 255 = 23.9 -> 24; corner (0,0): 1/256*255 = 0.996 -> 1
        assert_eq!(g[2 * 5 + 1], 24);
        assert_eq!(g[0], 1);
        // (0,1): 1*4 /256 * 255 = 3.98 -> 4
        assert_eq!(g[5], 4);
        let m = adaptive_threshold(&img, w, h, 5, 5);
        assert_eq!(m.iter().filter(|&&b| b).count(), 1);
        assert!(m[12]); // 255 - 36 > 5
        assert!(!adaptive_threshold(&img, w, h, 5, 219)[12]); // 219 is not > 219
        assert!(adaptive_threshold(&img, w, h, 5, 218)[12]);
        // a constant image: G = c8 exactly, never above C >= 0
        let flat = vec![77u8; 35];
        assert_eq!(gaussian_blur_u8(&flat, 7, 5, 5), flat);
        assert!(adaptive_threshold(&flat, 7, 5, 5, 0).iter().all(|&b| !b));
        assert!(adaptive_threshold(&flat, 7, 5, 5, -1).iter().all(|&b| b));
        // replicated border: a 255 column at x = 0 of a 5-wide image
        let mut col = vec![0u8; 25];
        for y in 0..5 {
            col[y * 5] = 255;
        }
        let gc = gaussian_blur_u8(&col, 5, 5, 5);
        // x = 0: weights of xx = -2, -1, 0 (all x = 0) = (1 + 4 + 6)/16 -> 255 * 11/16 = 175.3 -> 175
        assert_eq!(gc[0], 175);
        assert_eq!(gaussian_blur_u8(&col, 5, 5, 3)[0], 191); // (1+2)/4 * 255 = 191.25
    }

    #[test]
    fn masked_median_uses_only_masked_pixels() {
        let (w, h) = (3, 3);
        let idx = vec![9, 1, 2, 3, 4, 5, 6, 7, 200];
        let mut mask = vec![true; 9];
        mask[8] = false; // 200 is not counted
        let out = masked_median(&idx, &mask, w, h, 3);
        // centre: values 9 1 2 3 4 5 6 7 (n = 8) sorted 1..7,9 -> lower median = 4
        assert_eq!(out[4], 4);
        // corner (0,0): 9 1 3 4 -> sorted 1 3 4 9 -> lower median 3
        assert_eq!(out[0], 3);
        // unmasked pixel keeps its index
        assert_eq!(out[8], 200);
        // (2,2) unmasked; (1,2): 3 4 5 6 7 -> 5 (n odd), 200 excluded
        assert_eq!(out[7], 5);
        assert_eq!(masked_median(&idx, &mask, w, h, 1), idx);
    }

    #[test]
    fn border_clearing() {
        let (w, h) = (8, 7);
        let mut m = vec![true; w * h];
        clear_border(&mut m, w, h, 2);
        let kept: Vec<(usize, usize)> = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).filter(|&(x, y)| m[y * w + x]).collect();
        // x in 3..=5 (x <= 2 and x >= 6 cleared), y in 3..=4 (y >= 5 cleared)
        assert_eq!(kept, vec![(3, 3), (4, 3), (5, 3), (3, 4), (4, 4), (5, 4)]);
        let mut all = vec![true; 4];
        clear_border(&mut all, 2, 2, 0);
        assert!(all.iter().all(|&b| b));
    }

    #[test]
    fn radius_outlier_removal_counts_other_points() {
        let pts = vec![[0.0, 0.0, 1.0], [0.03, 0.0, 1.0], [0.0, 0.035, 1.0], [0.0, 0.0, 1.045], [1.0, 1.0, 1.0], [0.0, 0.0, -0.05]];
        // neighbours within 0.05: p0: p1 p2 p3; p1: p0 p2 (p3 at 0.054); p2: p0 p1; p3: p0
        assert_eq!(radius_outlier_removal(&pts, 0.05, 1), pts[..4].to_vec());
        assert_eq!(radius_outlier_removal(&pts, 0.05, 2), pts[..3].to_vec());
        assert_eq!(radius_outlier_removal(&pts, 0.05, 3), vec![pts[0]]);
        assert_eq!(radius_outlier_removal(&pts, 0.05, 0), pts);
        // brute force agrees on a cloud
        let cloud: Vec<[f64; 3]> = (0..400).map(|i| {
            let f = i as f64;
            [(f * 0.731).sin() * 0.3, (f * 1.37).cos() * 0.3, 1.0 + (f * 0.11).sin() * 0.2]
        }).collect();
        for &(r, k) in &[(0.05, 3), (0.1, 5), (0.02, 1)] {
            let brute: Vec<[f64; 3]> = cloud.iter().enumerate().filter(|(i, p)| {
                cloud.iter().enumerate().filter(|(j, q)| j != i && (0..3).map(|a| (p[a] - q[a]).powi(2)).sum::<f64>() <= r * r).count() >= k
            }).map(|(_, p)| *p).collect();
            assert_eq!(radius_outlier_removal(&cloud, r, k), brute);
        }
    }

    #[test]
    fn detect_end_to_end_on_a_hand_made_dsi() {
        // 12 x 10 x 3 DSI: a bright 2x2 blob at (5..7, 4..6) voting plane 2.
        let s = DsiShape { dim_x: 12, dim_y: 10, dim_z: 3 };
        let mut d: Dsi<f32> = Dsi::new(s);
        for y in 4..6 {
            for x in 5..7 {
                d.plane_mut(2)[y * 12 + x] = 10.0;
                d.plane_mut(1)[y * 12 + x] = 4.0;
            }
        }
        let p = DetectParams { kernel: 5, c: 5, median: 5, border: 2 };
        let det = detect(&d, &[3.0, 2.0, 1.0], &p);
        assert_eq!(det.masked_pixels(), 4);
        for y in 4..6 {
            for x in 5..7 {
                assert!(det.mask[y * 12 + x]);
                assert_eq!(det.depth[y * 12 + x], 1.0);
            }
        }
        assert_eq!(det.depth.iter().filter(|&&z| z > 0.0).count(), 4);
        let kv = VirtualCamera::new(10.0, 12, 10);
        let pc = point_cloud(&det, &kv);
        assert_eq!(pc.len(), 4);
        assert_eq!(pc[0], [(5.0 - 6.0) / 10.0, (4.0 - 5.0) / 10.0, 1.0]);
    }
}
