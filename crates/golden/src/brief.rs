//! BRIEF descriptors and their Hamming distance (Piat et al. 2018, section
//! 6.3, equations 9 and 10; Calonder et al. 2010), as specified in
//! `docs/brief.md`.
//!
//! # Rules
//!
//! 1. **Patch**: the 9 x 9 pixels centred on `p = (x, y)`, offsets
//!    `dx, dy` in `-4 ..= 4`, `y` downwards.
//! 2. **Tests**: 128 pairs `(dx1, dy1, dx2, dy2)`. Bit `m` of the descriptor
//!    is 1 when `I(p + d1) < I(p + d2)` (strict), else 0.
//! 3. **Bit order**: bit `m` of the descriptor is test `m`; as a 128-bit
//!    number bit 0 is the least significant. Written as 32 lowercase hex
//!    digits, most significant first ([`hex`]).
//! 4. **Border**: a pixel closer than 4 to a border (`x < 4`, `y < 4`,
//!    `x > W - 5`, `y > H - 5`) has no descriptor ([`is_described`]);
//!    an image narrower or lower than 9 pixels has none at all.
//! 5. **Pairs** ([`pairs`]): drawn from a seeded generator, depending only on
//!    the seed: a splitmix64 sequence started at the seed; each coordinate
//!    takes the top 32 bits of the next output `u` and is the first `k` in
//!    `-4 ..= 4` with `u < GAUSS_CDF[k + 4]`: the Gaussian of sigma 1.8 around
//!    the centre, rounded to the nearest integer, its tails clipped to ±4
//!    (the table's derivation is in `docs/brief.md`). Coordinates are drawn
//!    in the order `dx1, dy1, dx2, dy2`. A candidate is rejected when its two
//!    points are equal, or when it or its swap `(dx2, dy2, dx1, dy1)` is
//!    already in the list (a swapped pair is the same comparison reversed);
//!    the next candidate is drawn until there are 128.
//! 6. **Hamming distance** ([`hamming`]): the number of ones of the XOR,
//!    0 ..= 128.

use crate::pgm::GrayImage;

/// Number of tests (bits of a descriptor).
pub const BITS: usize = 128;
/// Patch radius: offsets lie in `-RADIUS ..= RADIUS`.
pub const RADIUS: i32 = 4;

/// One test: `[dx1, dy1, dx2, dy2]`.
pub type Pair = [i8; 4];

/// The cumulative distribution of the rounded, clipped Gaussian (sigma 1.8)
/// over `-4 ..= 4`, scaled to `2^32` (rule 5): `GAUSS_CDF[i]` is
/// `round(2^32 P(k <= i - 4))`, the last entry `2^32`.
pub const GAUSS_CDF: [u64; 9] = [
    111_329_587,
    354_048_198,
    868_993_779,
    1_677_577_613,
    2_617_389_683,
    3_425_973_517,
    3_940_919_098,
    4_183_637_709,
    4_294_967_296,
];

use crate::splitmix::SplitMix64;

/// One coordinate in `-4 ..= 4` (rule 5).
fn coordinate(rng: &mut SplitMix64) -> i8 {
    let u = rng.next() >> 32;
    let i = GAUSS_CDF.iter().position(|&c| u < c).expect("the last entry is 2^32");
    i as i8 - RADIUS as i8
}

/// The 128 test pairs of `seed` (rule 5), test 0 first.
pub fn pairs(seed: u64) -> Vec<Pair> {
    let mut rng = SplitMix64(seed);
    let mut out: Vec<Pair> = Vec::with_capacity(BITS);
    while out.len() < BITS {
        let p = [coordinate(&mut rng), coordinate(&mut rng), coordinate(&mut rng), coordinate(&mut rng)];
        let swapped = [p[2], p[3], p[0], p[1]];
        if (p[0], p[1]) == (p[2], p[3]) || out.contains(&p) || out.contains(&swapped) {
            continue;
        }
        out.push(p);
    }
    out
}

/// Whether pixel `(x, y)` of a `w x h` image has a descriptor (rule 4).
pub fn is_described(x: usize, y: usize, w: usize, h: usize) -> bool {
    let r = RADIUS as usize;
    x >= r && y >= r && x + r < w && y + r < h
}

/// The descriptor of pixel `(x, y)` (rules 1 to 3), `None` at the border
/// (rule 4).
pub fn descriptor(img: &GrayImage, x: usize, y: usize, pairs: &[Pair]) -> Option<u128> {
    if !is_described(x, y, img.width, img.height) {
        return None;
    }
    let at = |dx: i8, dy: i8| img.get((x as i64 + dx as i64) as usize, (y as i64 + dy as i64) as usize);
    let mut d = 0u128;
    for (m, p) in pairs.iter().enumerate() {
        if at(p[0], p[1]) < at(p[2], p[3]) {
            d |= 1u128 << m;
        }
    }
    Some(d)
}

/// Every pixel's descriptor in raster order (`None` at the border).
pub fn descriptors(img: &GrayImage, pairs: &[Pair]) -> Vec<Option<u128>> {
    let mut out = Vec::with_capacity(img.width * img.height);
    for y in 0..img.height {
        for x in 0..img.width {
            out.push(descriptor(img, x, y, pairs));
        }
    }
    out
}

/// The Hamming distance of two descriptors (rule 6).
pub fn hamming(a: u128, b: u128) -> u32 {
    (a ^ b).count_ones()
}

/// A descriptor as 32 lowercase hex digits, most significant first (rule 3).
pub fn hex(d: u128) -> String {
    format!("{d:032x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_swap(a: &Pair, b: &Pair) -> bool {
        [a[2], a[3], a[0], a[1]] == *b
    }

    #[test]
    fn rule_5_pairs_are_legal_and_depend_only_on_the_seed() {
        for seed in [0u64, 1, 7, 0xdead_beef, u64::MAX] {
            let p = pairs(seed);
            assert_eq!(p.len(), BITS);
            assert_eq!(p, pairs(seed), "deterministic");
            for (i, a) in p.iter().enumerate() {
                assert!(a.iter().all(|&c| (-4..=4).contains(&c)), "{a:?} within the patch");
                assert!((a[0], a[1]) != (a[2], a[3]), "{a:?} compares a point with itself");
                for b in &p[..i] {
                    assert!(a != b && !is_swap(a, b), "{a:?} repeats {b:?}");
                }
            }
        }
        assert_ne!(pairs(1), pairs(2));
    }

    #[test]
    fn rule_5_coordinates_follow_the_clipped_gaussian() {
        // 128 000 coordinates: the histogram against the table's masses
        let mut rng = SplitMix64(42);
        let mut hist = [0u32; 9];
        let n = 128_000;
        for _ in 0..n {
            hist[(coordinate(&mut rng) + 4) as usize] += 1;
        }
        let mut prev = 0u64;
        for (i, &c) in GAUSS_CDF.iter().enumerate() {
            let p = (c - prev) as f64 / 4_294_967_296.0;
            prev = c;
            let got = hist[i] as f64 / n as f64;
            assert!((got - p).abs() < 0.006, "k = {}: {got} against {p}", i as i32 - 4);
        }
        // and the table is the rounded, clipped N(0, 1.8^2): spot values
        assert_eq!(GAUSS_CDF[4] - GAUSS_CDF[3], 939_812_070); // P(0) = 0.218817
    }

    #[test]
    fn rules_1_to_3_each_bit_is_its_test() {
        // a ramp in x: I(p + d1) < I(p + d2) exactly when dx1 < dx2
        let img = GrayImage::from_fn(11, 11, |x, _| (x * 20) as u8);
        let p = pairs(3);
        let d = descriptor(&img, 5, 5, &p).unwrap();
        for (m, t) in p.iter().enumerate() {
            assert_eq!(d >> m & 1 == 1, t[0] < t[2], "test {m} {t:?}");
        }
        // equal pixels give 0 (strict)
        let flat = GrayImage::from_fn(9, 9, |_, _| 77);
        assert_eq!(descriptor(&flat, 4, 4, &p), Some(0));
    }

    #[test]
    fn rule_4_border() {
        let img = GrayImage::from_fn(10, 9, |x, y| (x * 7 + y * 13) as u8);
        let p = pairs(0);
        let described: Vec<(usize, usize)> =
            (0..9).flat_map(|y| (0..10).map(move |x| (x, y))).filter(|&(x, y)| descriptor(&img, x, y, &p).is_some()).collect();
        assert_eq!(described, vec![(4, 4), (5, 4)]);
        let small = GrayImage::from_fn(8, 20, |_, _| 0);
        assert!(descriptors(&small, &p).iter().all(Option::is_none));
    }

    #[test]
    fn rule_6_hamming_and_rule_3_hex() {
        assert_eq!(hamming(0, u128::MAX), 128);
        assert_eq!(hamming(0b1011, 0b0110), 3);
        assert_eq!(hex(1), "00000000000000000000000000000001");
        assert_eq!(hex(1u128 << 127), "80000000000000000000000000000000");
    }
}
