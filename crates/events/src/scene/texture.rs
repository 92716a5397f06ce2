//! Plane textures: rasters with a mip pyramid, sampled trilinearly.

use super::config::{PlaneSpec, TextureSpec};
use super::math::splitmix;

/// How texel indices outside the raster are mapped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Wrap {
    /// Clamp to the edge (noise rasters cover the plane exactly).
    Clamp,
    /// Mirrored repeat (image tiles, seamless).
    Mirror,
}

#[derive(Debug, Clone)]
struct Level {
    w: usize,
    h: usize,
    data: Vec<f32>,
}

/// A plane's texture: intensities in [0, 1] on a raster over the plane's
/// local coordinates, with a mip pyramid against aliasing.
#[derive(Debug, Clone)]
pub struct Texture {
    levels: Vec<Level>,
    wrap: Wrap,
    /// Metres per texel of level 0 along u and v.
    texel: [f64; 2],
    /// Local coordinates (m) of texel (0, 0)'s corner: u = origin[0] + col * texel[0],
    /// and along v going down the rows: v = origin[1] - row * texel[1].
    origin: [f64; 2],
}

/// Hash of a lattice point to [0, 1).
fn lattice(seed: u64, ix: i64, iy: i64) -> f64 {
    let h = splitmix(seed ^ (ix as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (iy as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F));
    (h >> 11) as f64 / (1u64 << 53) as f64
}

fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Value noise at (x, y) in lattice units, in [0, 1).
fn value_noise(seed: u64, x: f64, y: f64) -> f64 {
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (fade(x - x0), fade(y - y0));
    let (ix, iy) = (x0 as i64, y0 as i64);
    let a = lattice(seed, ix, iy);
    let b = lattice(seed, ix + 1, iy);
    let c = lattice(seed, ix, iy + 1);
    let d = lattice(seed, ix + 1, iy + 1);
    let top = a + (b - a) * fx;
    let bot = c + (d - c) * fx;
    top + (bot - top) * fy
}

/// `floor(x)` as an integer (saturating), without a libm call.
#[inline]
fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    if (i as f64) > x {
        i - 1
    } else {
        i
    }
}

/// A continuous, monotonic approximation of log2 for x >= 1 (exponent plus
/// the mantissa's linear part; error below 0.09), for mip-level selection.
#[inline]
fn fast_log2(x: f64) -> f64 {
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    e as f64 + (m - 1.0)
}

/// The largest raster side.
const MAX_SIDE: usize = 4096;

impl Texture {
    /// Builds the texture of `plane`.
    pub fn new(plane: &PlaneSpec) -> Texture {
        let [lo, hi] = plane.intensity;
        let map = |v: f64| (lo + (hi - lo) * v.clamp(0.0, 1.0)) as f32;
        let [ew, eh] = plane.extent;
        match &plane.texture {
            TextureSpec::Noise { feature_size, octaves, persistence, contrast, seed } => {
                let finest = feature_size / (1u64 << (octaves - 1)) as f64;
                let mut texel = finest / 4.0;
                let side = |e: f64, t: f64| (e / t).ceil() as usize + 1;
                if side(ew, texel) > MAX_SIDE || side(eh, texel) > MAX_SIDE {
                    texel = (ew.max(eh) / (MAX_SIDE - 1) as f64).max(texel);
                }
                let (w, h) = (side(ew, texel).min(MAX_SIDE), side(eh, texel).min(MAX_SIDE));
                let mut data = Vec::with_capacity(w * h);
                let amp_sum: f64 = (0..*octaves).map(|o| persistence.powi(o as i32)).sum::<f64>().max(1e-12);
                for row in 0..h {
                    for col in 0..w {
                        // Texel centres, in metres from the plane's corner.
                        let x = (col as f64 + 0.5) * texel;
                        let y = (row as f64 + 0.5) * texel;
                        let mut v = 0.0;
                        let mut amp = 1.0;
                        let mut cell = *feature_size;
                        for o in 0..*octaves {
                            v += amp * value_noise(seed.wrapping_add((o as u64).wrapping_mul(0x5851_F42D_4C95_7F2D)), x / cell, y / cell);
                            amp *= persistence;
                            cell /= 2.0;
                        }
                        let v = 0.5 + (v / amp_sum - 0.5) * contrast;
                        data.push(map(v));
                    }
                }
                Texture::with_pyramid(Level { w, h, data }, Wrap::Clamp, [texel, texel], [-ew / 2.0, eh / 2.0])
            }
            TextureSpec::Image { image, tile_size, .. } => {
                let (w, h) = (image.width, image.height);
                let data = image.pixels.iter().map(|&p| map(p as f64 / 255.0)).collect();
                let texel = [tile_size[0] / w as f64, tile_size[1] / h as f64];
                Texture::with_pyramid(Level { w, h, data }, Wrap::Mirror, texel, [-ew / 2.0, eh / 2.0])
            }
        }
    }

    fn with_pyramid(base: Level, wrap: Wrap, texel: [f64; 2], origin: [f64; 2]) -> Texture {
        let mut levels = vec![base];
        loop {
            let l = levels.last().expect("non-empty");
            if l.w == 1 && l.h == 1 {
                break;
            }
            let (w, h) = (l.w.div_ceil(2), l.h.div_ceil(2));
            let mut data = Vec::with_capacity(w * h);
            for r in 0..h {
                for c in 0..w {
                    let (c0, c1) = (2 * c, (2 * c + 1).min(l.w - 1));
                    let (r0, r1) = (2 * r, (2 * r + 1).min(l.h - 1));
                    let s = l.data[r0 * l.w + c0] + l.data[r0 * l.w + c1] + l.data[r1 * l.w + c0] + l.data[r1 * l.w + c1];
                    data.push(s * 0.25);
                }
            }
            levels.push(Level { w, h, data });
        }
        Texture { levels, wrap, texel, origin }
    }

    #[inline]
    fn wrap_index(&self, i: i64, n: usize) -> usize {
        let n = n as i64;
        match self.wrap {
            Wrap::Clamp => i.clamp(0, n - 1) as usize,
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * n);
                (if m >= n { 2 * n - 1 - m } else { m }) as usize
            }
        }
    }

    #[inline]
    fn bilinear(&self, level: usize, cx: f64, cy: f64) -> f32 {
        let l = &self.levels[level];
        let (ix, iy) = (floor_i64(cx), floor_i64(cy));
        let (fx, fy) = ((cx - ix as f64) as f32, (cy - iy as f64) as f32);
        let (w, h) = (l.w as i64, l.h as i64);
        let (xa, xb, ya, yb) = if ix >= 0 && iy >= 0 && ix + 1 < w && iy + 1 < h {
            (ix as usize, ix as usize + 1, iy as usize, iy as usize + 1)
        } else {
            (
                self.wrap_index(ix, l.w),
                self.wrap_index(ix + 1, l.w),
                self.wrap_index(iy, l.h),
                self.wrap_index(iy + 1, l.h),
            )
        };
        let a = l.data[ya * l.w + xa];
        let b = l.data[ya * l.w + xb];
        let c = l.data[yb * l.w + xa];
        let d = l.data[yb * l.w + xb];
        let top = a + (b - a) * fx;
        let bot = c + (d - c) * fx;
        top + (bot - top) * fy
    }

    /// The intensity at local plane coordinates (s along u, t along v, in
    /// metres from the plane's centre), for a pixel footprint of
    /// `footprint` metres (selects the mip level).
    #[inline]
    pub fn sample(&self, s: f64, t: f64, footprint: f64) -> f32 {
        // Texel coordinates at level 0 (texel centres at integers).
        let cx0 = (s - self.origin[0]) / self.texel[0] - 0.5;
        let cy0 = (self.origin[1] - t) / self.texel[1] - 0.5;
        let ratio = footprint / self.texel[0].min(self.texel[1]);
        let lod = if ratio > 1.0 { fast_log2(ratio) } else { 0.0 };
        let max = (self.levels.len() - 1) as f64;
        let lod = lod.min(max);
        let l0 = lod.floor() as usize;
        let frac = (lod - l0 as f64) as f32;
        let at = |l: usize| {
            let scale = (1u64 << l) as f64;
            // Texel centres of level l sit at the centres of 2^l x 2^l blocks.
            self.bilinear(l, (cx0 + 0.5) / scale - 0.5, (cy0 + 0.5) / scale - 0.5)
        };
        let a = at(l0);
        if frac > 0.0 && l0 + 1 < self.levels.len() {
            a + (at(l0 + 1) - a) * frac
        } else {
            a
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn noise_of_many_octaves_builds_with_overflow_checks() {
        // the octave seeds `o * 0x5851_f42d_4c95_7f2d` wrap from octave 3 on
        for octaves in [1, 4, 8] {
            let plane = PlaneSpec {
                name: "p".into(),
                point: Vector3::zeros(),
                normal: Vector3::z(),
                u_axis: Vector3::x(),
                extent: [0.1, 0.1],
                texture: TextureSpec::Noise { feature_size: 0.2, octaves, persistence: 0.5, contrast: 2.0, seed: 7 },
                intensity: [0.05, 1.0],
            };
            let t = Texture::new(&plane);
            let v = t.sample(0.05, 0.05, 0.001);
            assert!((0.05..=1.0).contains(&v), "{octaves} octaves: {v}");
        }
    }
}
