//! The disparity space image (DSI) and the per-event voting rules.
//!
//! The DSI is a `dim_x x dim_y x dim_z` grid of scores over the reference
//! view: voxel `(x, y, z)` is virtual pixel `(x, y)` on depth plane `z`, stored
//! at index `x + dim_x (y + dim_y z)` (so each plane is one contiguous
//! slice of `dim_x * dim_y` scores). The grid is generic over its score type:
//! float engines use `f32`, a quantized engine may use `u16`; the detection
//! stage ([`crate::detect`]) works on any of them.
//!
//! # Voting (one back-projected event at `(x, y)` on a plane)
//!
//! - **Nearest** ([`vote_nearest`], Eventor): the voxel
//!   `(floor(x + 0.5), floor(y + 0.5))` gets +1 when it lies inside the
//!   plane (`0 <= . < dim`); otherwise the vote is dropped, never clamped.
//!   Rounding is *half up* (towards +infinity), which is what adding 0.5 and
//!   truncating a fixed-point value does in hardware; it differs from
//!   rounding half away from zero only at `-0.5`, which here is inside
//!   (voxel 0). The sum `x + 0.5` is evaluated in `f32`.
//! - **Bilinear** ([`vote_bilinear`], the EMVS reference): with
//!   `x >= 0`, `y >= 0`, `x0 = floor(x)`, `y0 = floor(y)`, `x0 + 1 < dim_x`,
//!   `y0 + 1 < dim_y` (equivalently `0 <= x < dim_x - 1`,
//!   `0 <= y < dim_y - 1`), `fx = x - x0`, `fy = y - y0`, the four voxels
//!   `(x0, y0)`, `(x0+1, y0)`, `(x0, y0+1)`, `(x0+1, y0+1)` get
//!   `(1-fx)(1-fy)`, `fx(1-fy)`, `(1-fx)fy`, `fx fy`; otherwise nothing.
//!
//! Non-finite coordinates (NaN, infinities) never vote.

use serde::Serialize;

/// A DSI score type.
pub trait Score: Copy + Default + PartialOrd + Into<f64> + Send + Sync + 'static {
    /// The numpy `descr` of the type, little-endian (`"<f4"`, `"<u2"`).
    const NPY_DESCR: &'static str;
    /// Appends the little-endian bytes of `self`.
    fn write_le(self, out: &mut Vec<u8>);
}

impl Score for f32 {
    const NPY_DESCR: &'static str = "<f4";
    fn write_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl Score for u16 {
    const NPY_DESCR: &'static str = "<u2";
    fn write_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl Score for u32 {
    const NPY_DESCR: &'static str = "<u4";
    fn write_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

/// DSI dimensions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct DsiShape {
    /// Width (virtual pixels).
    pub dim_x: usize,
    /// Height (virtual pixels).
    pub dim_y: usize,
    /// Number of depth planes.
    pub dim_z: usize,
}

impl DsiShape {
    /// Scores per plane.
    pub fn plane_len(&self) -> usize {
        self.dim_x * self.dim_y
    }
    /// Scores in the grid.
    pub fn len(&self) -> usize {
        self.plane_len() * self.dim_z
    }
    /// True for an empty grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// `x + dim_x (y + dim_y z)`.
    pub fn index(&self, x: usize, y: usize, z: usize) -> usize {
        x + self.dim_x * (y + self.dim_y * z)
    }
}

/// The DSI: scores at `x + dim_x (y + dim_y z)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Dsi<T> {
    shape: DsiShape,
    data: Vec<T>,
}

impl<T: Score> Dsi<T> {
    /// A grid of zeros.
    pub fn new(shape: DsiShape) -> Self {
        Dsi { shape, data: vec![T::default(); shape.len()] }
    }

    /// A grid from its scores (`None` when the length does not match).
    pub fn from_vec(shape: DsiShape, data: Vec<T>) -> Option<Self> {
        (data.len() == shape.len()).then_some(Dsi { shape, data })
    }

    /// The dimensions.
    pub fn shape(&self) -> DsiShape {
        self.shape
    }

    /// All scores.
    pub fn data(&self) -> &[T] {
        &self.data
    }

    /// All scores, mutable.
    pub fn data_mut(&mut self) -> &mut [T] {
        &mut self.data
    }

    /// The score of voxel `(x, y, z)`.
    pub fn get(&self, x: usize, y: usize, z: usize) -> T {
        self.data[self.shape.index(x, y, z)]
    }

    /// Plane `z` (`dim_x * dim_y` scores, row-major).
    pub fn plane(&self, z: usize) -> &[T] {
        let n = self.shape.plane_len();
        &self.data[z * n..(z + 1) * n]
    }

    /// Plane `z`, mutable.
    pub fn plane_mut(&mut self, z: usize) -> &mut [T] {
        let n = self.shape.plane_len();
        &mut self.data[z * n..(z + 1) * n]
    }

    /// The grid as a `.npy` file (format 1.0): little-endian scores of
    /// shape `(dim_z, dim_y, dim_x)` in C order, which is the storage order.
    /// The header is fixed for a given type and shape (no time or engine
    /// name), padded with spaces to a 64-byte boundary and ended by `\n`.
    pub fn to_npy(&self) -> Vec<u8> {
        let mut out = npy_header(T::NPY_DESCR, &[self.shape.dim_z, self.shape.dim_y, self.shape.dim_x]);
        out.reserve(self.data.len() * std::mem::size_of::<T>());
        for &v in &self.data {
            v.write_le(&mut out);
        }
        out
    }
}

/// A `.npy` 1.0 header for a C-order array: magic, version, header length
/// (u16 little-endian), the dict, padding to a multiple of 64 bytes.
pub fn npy_header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_s = if dims.len() == 1 { format!("({},)", dims[0]) } else { format!("({})", dims.join(", ")) };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_s}, }}");
    let unpadded = 10 + dict.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    dict.push_str(&" ".repeat(pad));
    dict.push('\n');
    let mut out = Vec::with_capacity(10 + dict.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Nearest voting into one plane (`dim_x * dim_y` scores, row-major): +1 at
/// `(floor(x + 0.5), floor(y + 0.5))` if inside, else nothing. Returns
/// whether it voted.
#[inline(always)]
pub fn vote_nearest(plane: &mut [f32], dim_x: usize, dim_y: usize, x: f32, y: f32) -> bool {
    let (u, v) = (x + 0.5, y + 0.5);
    // NaN fails both comparisons; u, v >= 0 so `as usize` is floor.
    if u >= 0.0 && v >= 0.0 && u < dim_x as f32 && v < dim_y as f32 {
        let (xi, yi) = (u as usize, v as usize);
        if xi < dim_x && yi < dim_y {
            if let Some(s) = plane.get_mut(xi + dim_x * yi) {
                *s += 1.0;
                return true;
            }
        }
    }
    false
}

/// The nearest voxel `(x, y)` of a plane point, if inside (the rule of
/// [`vote_nearest`], for any score type).
#[inline(always)]
pub fn nearest_voxel(dim_x: usize, dim_y: usize, x: f32, y: f32) -> Option<(usize, usize)> {
    let (u, v) = (x + 0.5, y + 0.5);
    if u >= 0.0 && v >= 0.0 && u < dim_x as f32 && v < dim_y as f32 {
        let (xi, yi) = (u as usize, v as usize);
        if xi < dim_x && yi < dim_y {
            return Some((xi, yi));
        }
    }
    None
}

/// The bilinear footprint of a plane point: the top-left voxel and the
/// weights of `(x0, y0)`, `(x0+1, y0)`, `(x0, y0+1)`, `(x0+1, y0+1)`;
/// `None` when outside (see the module doc).
#[inline(always)]
pub fn bilinear_weights(dim_x: usize, dim_y: usize, x: f32, y: f32) -> Option<(usize, usize, [f32; 4])> {
    if x >= 0.0 && y >= 0.0 && x < (dim_x - 1) as f32 && y < (dim_y - 1) as f32 {
        let (xi, yi) = (x as usize, y as usize);
        if xi + 1 < dim_x && yi + 1 < dim_y {
            let (fx, fy) = (x - xi as f32, y - yi as f32);
            let (gx, gy) = (1.0 - fx, 1.0 - fy);
            return Some((xi, yi, [gx * gy, fx * gy, gx * fy, fx * fy]));
        }
    }
    None
}

/// Bilinear voting into one plane; returns whether it voted.
#[inline(always)]
pub fn vote_bilinear(plane: &mut [f32], dim_x: usize, dim_y: usize, x: f32, y: f32) -> bool {
    if let Some((xi, yi, w)) = bilinear_weights(dim_x, dim_y, x, y) {
        let i = xi + dim_x * yi;
        if let Some(s) = plane.get_mut(i..i + dim_x + 2) {
            s[0] += w[0];
            s[1] += w[1];
            s[dim_x] += w[2];
            s[dim_x + 1] += w[3];
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_order() {
        let s = DsiShape { dim_x: 4, dim_y: 3, dim_z: 2 };
        assert_eq!(s.index(1, 2, 1), 1 + 4 * (2 + 3));
        let mut d: Dsi<f32> = Dsi::new(s);
        d.plane_mut(1)[1 + 4 * 2] = 7.0;
        assert_eq!(d.get(1, 2, 1), 7.0);
        assert_eq!(d.data()[s.index(1, 2, 1)], 7.0);
    }

    #[test]
    fn nearest_rounds_half_up_and_drops_outside() {
        let (w, h) = (4, 3);
        let mut p = vec![0f32; w * h];
        assert!(vote_nearest(&mut p, w, h, 1.49, 0.5)); // (1, 1)
        assert!(vote_nearest(&mut p, w, h, -0.5, -0.5)); // (0, 0): half up
        assert!(vote_nearest(&mut p, w, h, 3.49, 2.49)); // (3, 2)
        assert_eq!(p[1 + w], 1.0);
        assert_eq!(p[0], 1.0);
        assert_eq!(p[3 + 2 * w], 1.0);
        // outside: dropped, never clamped
        for &(x, y) in &[(-0.51, 1.0), (3.5, 1.0), (1.0, 2.5), (1.0, -0.6), (f32::NAN, 1.0), (f32::INFINITY, 1.0), (1.0, f32::NEG_INFINITY), (1e30, 1e30)] {
            assert!(!vote_nearest(&mut p, w, h, x, y), "({x}, {y})");
        }
        assert_eq!(p.iter().sum::<f32>(), 3.0);
        assert_eq!(nearest_voxel(w, h, 2.5, 1.4), Some((3, 1)));
        assert_eq!(nearest_voxel(w, h, 3.5, 1.4), None);
    }

    #[test]
    fn bilinear_weights_sum_to_one_inside() {
        let (w, h) = (5, 4);
        let mut p = vec![0f32; w * h];
        let mut n = 0;
        let mut s = 0.0f64;
        for i in 0..100 {
            for j in 0..80 {
                let (x, y) = (i as f32 * 0.05 - 0.3, j as f32 * 0.05 - 0.4);
                if let Some((_, _, wts)) = bilinear_weights(w, h, x, y) {
                    assert!((wts.iter().sum::<f32>() - 1.0).abs() < 1e-6);
                    assert!(wts.iter().all(|&v| v >= 0.0));
                }
                if vote_bilinear(&mut p, w, h, x, y) {
                    n += 1;
                    s += 1.0;
                }
            }
        }
        assert!(n > 0);
        assert!((p.iter().map(|&v| v as f64).sum::<f64>() - s).abs() < 1e-5 * s, "{s}");
        // exact weights
        let mut q = vec![0f32; w * h];
        assert!(vote_bilinear(&mut q, w, h, 1.25, 2.5));
        assert_eq!(q[1 + 2 * w], 0.375);
        assert_eq!(q[2 + 2 * w], 0.125);
        assert_eq!(q[1 + 3 * w], 0.375);
        assert_eq!(q[2 + 3 * w], 0.125);
        // the last row / column cannot be a top-left corner
        for &(x, y) in &[(4.0, 1.0), (3.999, 3.0), (-0.001, 1.0), (1.0, -1e-7), (f32::NAN, 0.0), (f32::INFINITY, 0.0)] {
            assert!(!vote_bilinear(&mut q, w, h, x, y), "({x}, {y})");
        }
        assert!(vote_bilinear(&mut q, w, h, 3.999, 2.999));
    }

    #[test]
    fn npy_header_format() {
        let d: Dsi<f32> = Dsi::new(DsiShape { dim_x: 3, dim_y: 2, dim_z: 1 });
        let mut d = d;
        d.data_mut()[1] = 1.5;
        let npy = d.to_npy();
        assert_eq!(&npy[..8], b"\x93NUMPY\x01\x00");
        let hl = u16::from_le_bytes([npy[8], npy[9]]) as usize;
        assert_eq!((10 + hl) % 64, 0);
        let header = std::str::from_utf8(&npy[10..10 + hl]).unwrap();
        assert!(header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (1, 2, 3), }"), "{header}");
        assert!(header.ends_with(" \n"));
        assert_eq!(npy.len(), 10 + hl + 6 * 4);
        assert_eq!(&npy[10 + hl + 4..10 + hl + 8], &1.5f32.to_le_bytes());
        assert_eq!(d.to_npy(), npy);
        let u: Dsi<u16> = Dsi::new(DsiShape { dim_x: 240, dim_y: 180, dim_z: 100 });
        let h = u.to_npy();
        let hl = u16::from_le_bytes([h[8], h[9]]) as usize;
        assert_eq!(10 + hl, 128);
        assert!(std::str::from_utf8(&h[10..10 + hl]).unwrap().starts_with("{'descr': '<u2', 'fortran_order': False, 'shape': (100, 180, 240), }"));
        assert_eq!(npy_header("<f4", &[5]).len() % 64, 0);
        assert!(String::from_utf8_lossy(&npy_header("<f4", &[5])).contains("'shape': (5,)"));
    }
}
