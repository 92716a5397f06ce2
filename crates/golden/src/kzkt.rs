//! The EKF covariance update `P - K Z K^T` (Piat et al. 2018, section 6.2)
//! in binary32, in the order of operations the PE array computes it.
//!
//! Rules (numbered as in the tests):
//!
//! 1. `P` is `n x n`, `K` is `n x 2`, `Z` is `2 x 2`, all row-major (C
//!    order) binary32 bit patterns.
//! 2. Phase I, per row `i`: `KZ_i0 = K_i0 Z_00 + K_i1 Z_10` and `KZ_i1 =
//!    K_i0 Z_01 + K_i1 Z_11`: two products then one sum each, every
//!    operation rounded ([`crate::float32`], in the config's mode); no fused
//!    multiply-add.
//! 3. Phase II, per entry: `m0 = KZ_i0 K_j0`, `m1 = KZ_i1 K_j1`, `s = m0 +
//!    m1`, `out_ij = P_ij - s`, each rounded.
//! 4. Symmetric mode: only `out_ij` with `i <= j` is computed (rule 3) and
//!    `out_ji` is set to `out_ij`: the result is exactly symmetric whatever
//!    `P`'s lower triangle holds.

use crate::float32::{add, mul, sub, FloatMode};
use crate::splitmix::SplitMix64;

/// The dimensions of the update: `n` (the state size, `7N + 19` for `N`
/// landmarks in the paper's filter).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Kzkt {
    /// The state size.
    pub n: usize,
    /// The arithmetic mode.
    pub mode: FloatMode,
    /// Rule 4.
    pub symmetric: bool,
}

impl Kzkt {
    /// Phase I (rule 2): `KZ` as `n x 2` row-major bits.
    pub fn kz(&self, k: &[u32], z: &[u32; 4]) -> Vec<u32> {
        assert_eq!(k.len(), 2 * self.n, "K is n x 2");
        let m = self.mode;
        let mut kz = Vec::with_capacity(2 * self.n);
        for i in 0..self.n {
            let (k0, k1) = (k[2 * i], k[2 * i + 1]);
            kz.push(add(m, mul(m, k0, z[0]), mul(m, k1, z[2])));
            kz.push(add(m, mul(m, k0, z[1]), mul(m, k1, z[3])));
        }
        kz
    }

    /// One entry of phase II (rule 3): `P_ij - (KZ_i0 K_j0 + KZ_i1 K_j1)`.
    pub fn entry(&self, p_ij: u32, kz_i: [u32; 2], k_j: [u32; 2]) -> u32 {
        let m = self.mode;
        let s = add(m, mul(m, kz_i[0], k_j[0]), mul(m, kz_i[1], k_j[1]));
        sub(m, p_ij, s)
    }

    /// The updated `P` (rules 1 to 4), `n x n` row-major bits.
    pub fn update(&self, p: &[u32], k: &[u32], z: &[u32; 4]) -> Vec<u32> {
        let n = self.n;
        assert_eq!(p.len(), n * n, "P is n x n");
        let kz = self.kz(k, z);
        let mut out = vec![0u32; n * n];
        for i in 0..n {
            for j in 0..n {
                if self.symmetric && j < i {
                    out[i * n + j] = out[j * n + i];
                    continue;
                }
                let kz_i = [kz[2 * i], kz[2 * i + 1]];
                let k_j = [k[2 * j], k[2 * j + 1]];
                out[i * n + j] = self.entry(p[i * n + j], kz_i, k_j);
            }
        }
        out
    }
}

/// The update in `f64` (`P - K (Z K^T)` with every product and sum in
/// double precision, no ordering constraint): the accuracy reference.
pub fn update_f64(n: usize, p: &[u32], k: &[u32], z: &[u32; 4]) -> Vec<f64> {
    let f = |b: u32| f32::from_bits(b) as f64;
    let z = [f(z[0]), f(z[1]), f(z[2]), f(z[3])];
    let mut out = vec![0.0; n * n];
    for i in 0..n {
        let (ki0, ki1) = (f(k[2 * i]), f(k[2 * i + 1]));
        let kz0 = ki0 * z[0] + ki1 * z[2];
        let kz1 = ki0 * z[1] + ki1 * z[3];
        for j in 0..n {
            out[i * n + j] = f(p[i * n + j]) - (kz0 * f(k[2 * j]) + kz1 * f(k[2 * j + 1]));
        }
    }
    out
}

/// The accuracy of a binary32 update against [`update_f64`]'s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accuracy {
    /// `max |e| / |ref|` over the entries with `|ref| >= 2^-126` (0 when
    /// there are none).
    pub max_rel: f64,
    /// `max |e| / max |ref|` (0 when every reference entry is 0).
    pub max_abs_over_max_ref: f64,
    /// Entries that are not finite in the binary32 result.
    pub non_finite: usize,
}

/// The errors of `got` (binary32 bits) against `reference`.
pub fn accuracy(got: &[u32], reference: &[f64]) -> Accuracy {
    let min_normal = f64::from(f32::MIN_POSITIVE);
    let max_ref = reference.iter().fold(0.0f64, |a, r| a.max(r.abs()));
    let (mut rel, mut abs, mut bad) = (0.0f64, 0.0f64, 0);
    for (g, r) in got.iter().zip(reference) {
        let g = f64::from(f32::from_bits(*g));
        if !g.is_finite() {
            bad += 1;
            continue;
        }
        let e = (g - r).abs();
        abs = abs.max(e);
        if r.abs() >= min_normal {
            rel = rel.max(e / r.abs());
        }
    }
    Accuracy { max_rel: rel, max_abs_over_max_ref: if max_ref > 0.0 { abs / max_ref } else { 0.0 }, non_finite: bad }
}

/// Inputs of one update: `P` (`n x n`), `K` (`n x 2`), `Z` (`2 x 2`),
/// row-major binary32 bits.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// The state size.
    pub n: usize,
    /// `P`, `n^2` words.
    pub p: Vec<u32>,
    /// `K`, `2 n` words.
    pub k: Vec<u32>,
    /// `Z`.
    pub z: [u32; 4],
}

impl Problem {
    /// An EKF correction as the filter makes it, from `seed`: a symmetric
    /// positive definite `P = A A^T / n + 10^-2 I` (`A` uniform in `[-1,
    /// 1)`, variances spread over four decades by a diagonal scaling), a
    /// measurement Jacobian `H` (2 x n: the camera's 13 states and one
    /// landmark's 6, as in the paper's filter, other columns 0), `Z = S = H P
    /// H^T + 10^-2 I` (the innovation covariance) and the gain `K = P H^T
    /// S^-1`; computed in `f64`, rounded to binary32. `P - K Z K^T` is then
    /// the covariance after the correction: positive semi-definite, with the
    /// cancellation of a real update.
    pub fn ekf(n: usize, seed: u64) -> Problem {
        assert!(n >= 1, "n >= 1");
        let mut r = SplitMix64(seed ^ 0x6b7a_6b74);
        let a: Vec<f64> = (0..n * n).map(|_| r.signed()).collect();
        let scale: Vec<f64> = (0..n).map(|_| 10f64.powf(2.0 * r.signed())).collect();
        let mut p = vec![0.0f64; n * n];
        for i in 0..n {
            for j in 0..=i {
                let d: f64 = (0..n).map(|t| a[i * n + t] * a[j * n + t]).sum::<f64>() / n as f64;
                let v = (d + if i == j { 1e-2 } else { 0.0 }) * scale[i] * scale[j];
                p[i * n + j] = v;
                p[j * n + i] = v;
            }
        }
        let mut h = vec![0.0f64; 2 * n];
        let lm = if n > 19 { 13 + (r.next() as usize % (n - 19)) } else { 0 };
        for row in 0..2 {
            for j in 0..n {
                if j < 13.min(n) || (n > 19 && (lm..lm + 6).contains(&j)) {
                    h[row * n + j] = r.signed();
                }
            }
        }
        let ph = |row: usize, i: usize| (0..n).map(|t| p[i * n + t] * h[row * n + t]).sum::<f64>();
        let pht: Vec<[f64; 2]> = (0..n).map(|i| [ph(0, i), ph(1, i)]).collect();
        let mut s = [[0.0f64; 2]; 2];
        for (a_, row) in s.iter_mut().enumerate() {
            for (b, v) in row.iter_mut().enumerate() {
                *v = (0..n).map(|i| h[a_ * n + i] * pht[i][b]).sum::<f64>() + if a_ == b { 1e-2 } else { 0.0 };
            }
        }
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        let inv = [[s[1][1] / det, -s[0][1] / det], [-s[1][0] / det, s[0][0] / det]];
        let f = |v: f64| (v as f32).to_bits();
        let mut k = Vec::with_capacity(2 * n);
        for row in &pht {
            k.push(f(row[0] * inv[0][0] + row[1] * inv[1][0]));
            k.push(f(row[0] * inv[0][1] + row[1] * inv[1][1]));
        }
        Problem { n, p: p.iter().map(|&v| f(v)).collect(), k, z: [f(s[0][0]), f(s[0][1]), f(s[1][0]), f(s[1][1])] }
    }

    /// Any bit patterns (NaNs, infinities, subnormals and zeros among them,
    /// one word in eight drawn from those classes), from `seed`: the
    /// array's data paths with every special case.
    pub fn bits(n: usize, seed: u64) -> Problem {
        let mut r = SplitMix64(seed ^ 0x6269_7473);
        let mut word = move || {
            let x = r.next();
            let w = (x >> 32) as u32;
            match x & 7 {
                0 => [0, 0x8000_0000, 0x7f80_0000, 0xff80_0000, 0x7fc0_0001, 0x0000_0001, 0x807f_ffff, 0x0080_0000][(x >> 3 & 7) as usize],
                1 => w & 0x807f_ffff, // a subnormal or zero
                _ => w,
            }
        };
        let p = (0..n * n).map(|_| word()).collect();
        let k = (0..2 * n).map(|_| word()).collect();
        Problem { n, p, k, z: [word(), word(), word(), word()] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform values in [-0.5, 0.5) from a linear congruential generator.
    fn uniform(seed: u32) -> impl FnMut() -> f32 {
        let mut s = seed;
        move || {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (s >> 8) as f32 / (1 << 24) as f32 - 0.5
        }
    }

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn rules_2_and_3_a_two_by_two_update_by_hand() {
        // K = [[1, 2], [3, 4]], Z = [[1, 0.5], [0.5, 2]]:
        // KZ = [[2, 4.5], [5, 9.5]]; K Z K^T = [[11, 24], [24, 53]]
        let u = Kzkt { n: 2, mode: FloatMode::Ieee, symmetric: false };
        let k = bits(&[1.0, 2.0, 3.0, 4.0]);
        let z = [1.0f32, 0.5, 0.5, 2.0].map(f32::to_bits);
        assert_eq!(u.kz(&k, &z), bits(&[2.0, 4.5, 5.0, 9.5]));
        let p = bits(&[100.0, 30.0, 31.0, 60.0]);
        assert_eq!(u.update(&p, &k, &z), bits(&[89.0, 6.0, 7.0, 7.0]));
    }

    #[test]
    fn rule_3_the_order_of_operations_is_fixed() {
        // s = m0 + m1 rounded before the subtraction: with m0 = 1, m1 =
        // 2^-24 (a tie, rounded to even: s = 1), P = 1 gives exactly 0,
        // where a fused or reordered P - m0 - m1 would give -2^-24
        let u = Kzkt { n: 1, mode: FloatMode::Ieee, symmetric: false };
        let one = 1.0f32.to_bits();
        let tiny = 2f32.powi(-24).to_bits();
        assert_eq!(u.entry(one, [one, tiny], [one, one]), 0.0f32.to_bits());
    }

    #[test]
    fn rule_4_symmetric_mode_mirrors_the_upper_triangle() {
        let n = 5;
        let mut u = uniform(7);
        let mut next = || u().to_bits();
        let p: Vec<u32> = (0..n * n).map(|_| next()).collect();
        let k: Vec<u32> = (0..2 * n).map(|_| next()).collect();
        let z = [next(), next(), next(), next()];
        for mode in [FloatMode::Ieee, FloatMode::FlushToZero] {
            let full = Kzkt { n, mode, symmetric: false }.update(&p, &k, &z);
            let sym = Kzkt { n, mode, symmetric: true }.update(&p, &k, &z);
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(sym[i * n + j], sym[j * n + i]);
                    if i <= j {
                        assert_eq!(sym[i * n + j], full[i * n + j]);
                    }
                }
            }
        }
    }

    #[test]
    fn binary32_is_close_to_the_f64_update() {
        let n = 13;
        let mut next = uniform(99);
        let p: Vec<u32> = (0..n * n).map(|_| (next() + 2.0).to_bits()).collect();
        let k: Vec<u32> = (0..2 * n).map(|_| next().to_bits()).collect();
        let z = [next(), next(), next(), next()].map(f32::to_bits);
        let got = Kzkt { n, mode: FloatMode::Ieee, symmetric: false }.update(&p, &k, &z);
        let r = update_f64(n, &p, &k, &z);
        for (g, r) in got.iter().zip(&r) {
            let e = (f32::from_bits(*g) as f64 - r).abs() / r.abs();
            assert!(e < 4.0 * f32::EPSILON as f64, "{e:e}");
        }
    }

    #[test]
    fn an_ekf_problem_is_a_real_correction() {
        // P symmetric, the update's f64 result symmetric up to rounding and
        // with a diagonal below P's (a correction removes variance)
        let n = 40;
        let pr = Problem::ekf(n, 3);
        let f = |b: u32| f64::from(f32::from_bits(b));
        for i in 0..n {
            for j in 0..n {
                assert_eq!(pr.p[i * n + j], pr.p[j * n + i]);
            }
        }
        let r = update_f64(n, &pr.p, &pr.k, &pr.z);
        for i in 0..n {
            assert!(r[i * n + i] <= f(pr.p[i * n + i]) * (1.0 + 1e-6), "{i}");
            assert!(r[i * n + i] > -1e-3 * f(pr.p[i * n + i]), "{i}: {}", r[i * n + i]);
        }
        assert!((0..n).any(|i| r[i * n + i] < 0.9 * f(pr.p[i * n + i])), "the correction reduces some variance");
        assert_ne!(Problem::ekf(n, 4), pr);
        assert_eq!(Problem::ekf(n, 3), pr);
    }

    #[test]
    fn accuracy_measures_what_it_says() {
        let got = [1.0f32, 2.0, f32::NAN, 0.0].map(f32::to_bits);
        let r = [1.0 + 1e-3, 2.0, 5.0, 1e-40];
        let a = accuracy(&got, &r);
        assert!((a.max_rel - 1e-3 / (1.0 + 1e-3)).abs() < 1e-12);
        assert!((a.max_abs_over_max_ref - 1e-3 / 5.0).abs() < 1e-12);
        assert_eq!(a.non_finite, 1);
    }
}
