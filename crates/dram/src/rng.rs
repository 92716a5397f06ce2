//! The model's random draws: one splitmix64 lane per port and purpose, so a
//! draw on one never shifts another. Lane `k` of port `p` starts from
//! `seed ^ (0x9e37_79b9_7f4a_7c15 * (1 + 8 p + k))` mixed once.

/// The purposes, one lane each.
#[derive(Clone, Copy)]
pub(crate) enum Lane {
    ArStall = 0,
    AwStall = 1,
    WStall = 2,
    ReadExtra = 3,
    WriteExtra = 4,
}

#[derive(Clone, Debug)]
pub(crate) struct SplitMix(u64);

impl SplitMix {
    pub fn new(seed: u64, port: usize, lane: Lane) -> Self {
        let k = 1 + 8 * port as u64 + lane as u64;
        let mut s = SplitMix(seed ^ 0x9e37_79b9_7f4a_7c15u64.wrapping_mul(k));
        s.next_u64();
        s
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// True with probability `p` (one draw, whatever `p`).
    pub fn chance(&mut self, p: f64) -> bool {
        self.next_f64() < p
    }

    /// 0 with probability `1 - p`, else uniform in 1..=max (two draws,
    /// whatever `p`).
    pub fn extra(&mut self, p: f64, max: u64) -> u64 {
        let hit = self.chance(p);
        let v = self.next_u64();
        if hit && max > 0 {
            1 + v % max
        } else {
            0
        }
    }
}
