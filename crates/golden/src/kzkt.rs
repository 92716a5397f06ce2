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
}
