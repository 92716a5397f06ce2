//! The interface of the `P - K Z K^T` array's top (`docs/kzkt.md`): its
//! parameters, the layouts of its two streams, its control ports, where
//! `P` sits in the block RAM banks and the cycle counts of the array. The
//! top implements these rules, the engines build the load stream with
//! [`load_words`], and the generator writes all of it into `report.json`.
//!
//! # The load stream `s_axis_load` (32-bit `tdata`, `tlast`)
//!
//! One binary32 bit pattern per beat. A frame is, in this order:
//!
//! | beats | contents |
//! | --- | --- |
//! | `n^2` | `P` row-major (`P_00, P_01, .., P_0,n-1, P_10, ..`); only when `load_p` is 1 at the frame's first beat |
//! | `2 n` | `K` row-major (`K_00, K_01, K_10, ..`) |
//! | 4 | `Z` row-major (`Z_00, Z_01, Z_10, Z_11`) |
//!
//! `tlast` is 1 on the frame's last beat (`Z_11`). A frame whose `tlast`
//! comes early keeps what it delivered (the rest of `P`, `K`, `Z` keep
//! their values); beats after `Z_11` up to `tlast` are dropped; both count
//! in `framing_errors`. With `load_p` = 0 a frame replaces `K` and `Z`
//! only, and the next update runs on the `P` the array holds (the paper's
//! `P` stays on chip between corrections). `s_axis_load_tready` is 1 while
//! `busy` is 0 or a frame is open (not in a clock that takes `start` or
//! `unload`): frames and commands take effect in the order the host gives
//! them.
//!
//! # The output stream `m_axis_p` (32-bit `tdata`, `tlast`)
//!
//! After an `unload` pulse: `P` row-major, `n^2` beats, `tlast` on
//! `P_n-1,n-1`. In symmetric mode the array keeps only `j >= i`, and entry
//! `(i, j)` with `j < i` is read from `(j, i)`: the stream is exactly
//! symmetric.
//!
//! # Where `P` is kept
//!
//! `pe_count` banks of block RAM (one per PE), bank `k` holding the
//! columns `j = k (mod pe_count)`: `P_ij` is word `i C + floor(j /
//! pe_count)` of bank `j mod pe_count`, `C = ceil(n / pe_count)`
//! ([`KzktParams::p_location`]). Each PE reads its entries from its bank
//! and writes the results back to the same words, [`WRITE_BACK`] clocks
//! later.

use slamhdl_hdl::blocks::fp32_mul::FpMode;

use super::pe;
pub use crate::control::ControlPort;

/// Clocks from an entry's read address to its write-back: the block RAM's
/// read latency (1) and the PE's [`pe::LATENCY`].
pub const WRITE_BACK: u32 = 1 + pe::LATENCY;

/// The Zynq-7020's block RAM: 140 RAMB36 (each two RAMB18).
pub const DEVICE_RAMB36: u32 = 140;

/// Depth of the unload stream's output FIFO.
pub const OUT_FIFO_DEPTH: u32 = 4;

/// The array's elaboration parameters.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KzktParams {
    /// Prefix of the module names (the config's name).
    pub prefix: String,
    /// The state size `n` (`7 N + 19` for `N` landmarks).
    pub n: u32,
    /// PEs (1 to 16).
    pub pe_count: u32,
    /// The binary32 units' mode.
    pub mode: FpMode,
    /// Only `i <= j` computed, `out_ji = out_ij`.
    pub symmetric: bool,
}

/// The largest PE count.
pub const MAX_PE_COUNT: u32 = 16;

impl KzktParams {
    /// The top's name.
    pub fn top_name(&self) -> String {
        format!("{}_kzkt", self.prefix)
    }

    /// What the RTL cannot build, if anything (the config's ranges keep it
    /// from happening; a message for a caller that skips them).
    pub fn check(&self) -> Option<String> {
        if self.n == 0 {
            return Some("n must be at least 1".into());
        }
        if !(1..=MAX_PE_COUNT).contains(&self.pe_count) {
            return Some(format!("pe_count = {} is outside 1..={MAX_PE_COUNT}", self.pe_count));
        }
        None
    }

    /// `C = ceil(n / pe_count)`: the columns of a row each PE holds.
    pub fn slots(&self) -> u32 {
        self.n.div_ceil(self.pe_count)
    }

    /// Words of one `P` bank: `n C`.
    pub fn bank_depth(&self) -> u32 {
        self.n * self.slots()
    }

    /// `(bank, word)` of `P_ij`.
    pub fn p_location(&self, i: u32, j: u32) -> (u32, u32) {
        (j % self.pe_count, i * self.slots() + j / self.pe_count)
    }

    /// Beats of a load frame, with or without `P`.
    pub fn load_beats(&self, with_p: bool) -> u64 {
        let n = u64::from(self.n);
        if with_p { n * n + 2 * n + 4 } else { 2 * n + 4 }
    }

    /// Issue clocks of Phase I: `2 C` (component `c` of rows `r pe_count +
    /// k` in clock `2 r + c`).
    pub fn phase1_issue(&self) -> u64 {
        2 * u64::from(self.slots())
    }

    /// Issue clocks of Phase II: `n C`, or in symmetric mode `sum_i (C -
    /// floor(i / pe_count))` (row `i` starts at the slot of its diagonal).
    pub fn phase2_issue(&self) -> u64 {
        let c = u64::from(self.slots());
        if self.symmetric {
            (0..u64::from(self.n)).map(|i| c - i / u64::from(self.pe_count)).sum()
        } else {
            u64::from(self.n) * c
        }
    }

    /// Clocks from `start` to `done` (`compute_cycles`): each phase's
    /// issue clocks and its drain of [`WRITE_BACK`] clocks, plus the
    /// clock that takes `start`.
    pub fn compute_cycles(&self) -> u64 {
        self.phase1_issue() + self.phase2_issue() + 2 * u64::from(WRITE_BACK) + 1
    }

    /// Clocks of an unload with the output always ready, from the clock
    /// that takes `unload` to the last beat's (`last_unload_cycles`): one
    /// word per clock after the read and the FIFO's latency.
    pub fn unload_cycles(&self) -> u64 {
        u64::from(self.n) * u64::from(self.n) + 4
    }

    /// RAMB36 equivalents of the `P` banks (32-bit words: 512 per RAMB18),
    /// as the synthesiser maps them.
    pub fn p_ramb36(&self) -> f64 {
        f64::from(self.pe_count * self.bank_depth().div_ceil(512)) / 2.0
    }

    /// Whether the `K` and `KZ` banks (`C` words of 64 bits per PE each)
    /// are block RAM (`C > 64`) rather than distributed RAM.
    pub fn k_in_block_ram(&self) -> bool {
        self.slots() > 64
    }

    /// RAMB36 equivalents of the `K` and `KZ` banks (0 in distributed RAM;
    /// 512 words of 72 bits per RAMB36).
    pub fn k_ramb36(&self) -> f64 {
        if self.k_in_block_ram() { f64::from(2 * self.pe_count * self.slots().div_ceil(512)) } else { 0.0 }
    }

    /// Whether the memories fit the Zynq-7020's block RAM.
    pub fn fits_device(&self) -> bool {
        self.p_ramb36() + self.k_ramb36() <= f64::from(DEVICE_RAMB36)
    }

    /// The largest `n` whose memories fit the device with this PE count.
    pub fn max_n(pe_count: u32) -> u32 {
        let mut n = 1;
        while (KzktParams { n: n + 1, pe_count, ..Self::example() }).fits_device() {
            n += 1;
        }
        n
    }

    fn example() -> KzktParams {
        KzktParams { prefix: String::new(), n: 1, pe_count: 1, mode: FpMode::Ieee, symmetric: false }
    }
}

/// The load frame's words (see the [module doc](self)): `P` (when given),
/// `K`, `Z`, row-major bit patterns.
pub fn load_words(p: Option<&[u32]>, k: &[u32], z: &[u32; 4]) -> Vec<u32> {
    let mut w: Vec<u32> = p.map(|p| p.to_vec()).unwrap_or_default();
    w.extend_from_slice(k);
    w.extend_from_slice(z);
    w
}

/// The control inputs.
pub const CONTROL_INPUTS: [ControlPort; 3] = [
    ("start", 1, "pulse: run the update on the P, K and Z held (taken while busy is 0, ignored otherwise)"),
    ("unload", 1, "pulse: send P on m_axis_p (taken while busy is 0 and start is 0, ignored otherwise)"),
    ("load_p", 1, "sampled at a load frame's first beat: 1, the frame carries P, K and Z; 0, K and Z only"),
];

/// The control outputs. Counters wrap modulo `2^32`; they are registers,
/// updated at the clock edge that ends the event they count.
pub const CONTROL_OUTPUTS: [ControlPort; 8] = [
    ("busy", 1, "a load frame is open, an update or an unload runs, or unloaded words wait in the output FIFO"),
    ("done", 1, "pulse, the clock after an update's last write-back (compute_cycles is final in it)"),
    ("compute_cycles", 32, "clocks of the last update: from the clock that took start to the last write-back"),
    ("updates_done", 32, "updates completed since reset"),
    ("loads_done", 32, "load frames completed since reset (framing errors included)"),
    ("framing_errors", 32, "load frames whose tlast did not come on their last word (Z_11)"),
    ("last_load_cycles", 32, "clocks of the last load frame, from its first beat's to its tlast beat's"),
    ("last_unload_cycles", 32, "clocks of the last unload, from the clock that took unload to its tlast beat's"),
];

#[cfg(test)]
mod tests {
    use super::*;

    fn params(n: u32, pe_count: u32, symmetric: bool) -> KzktParams {
        KzktParams { prefix: "t".into(), n, pe_count, mode: FpMode::Ieee, symmetric }
    }

    #[test]
    fn every_entry_has_its_own_word() {
        for (n, pes) in [(1, 1), (5, 4), (7, 3), (159, 4), (16, 16), (3, 16)] {
            let p = params(n, pes, false);
            let mut seen = std::collections::HashSet::new();
            for i in 0..n {
                for j in 0..n {
                    let (b, a) = p.p_location(i, j);
                    assert!(b < pes && a < p.bank_depth());
                    assert!(seen.insert((b, a)));
                }
            }
        }
    }

    #[test]
    fn the_shipped_configs_cycles() {
        // n = 159, 4 PEs: 80 + 6360 + 25 = 6465 (the paper's budget is
        // 24,000); symmetric: the rows from their diagonal's slot
        let p = params(159, 4, false);
        assert_eq!((p.slots(), p.phase1_issue(), p.phase2_issue()), (40, 80, 6360));
        assert_eq!(p.compute_cycles(), 6465);
        let s = params(159, 4, true);
        let by_hand: u64 = (0..159u64).map(|i| (i / 4 * 4..159).step_by(4).count() as u64).sum();
        assert_eq!(s.phase2_issue(), by_hand);
        assert_eq!(s.phase2_issue(), 3279);
    }

    #[test]
    fn block_ram_of_the_shipped_config_and_the_limit() {
        let p = params(159, 4, false);
        assert_eq!(p.p_ramb36(), 26.0);
        assert!(p.fits_device());
        let m = KzktParams::max_n(4);
        assert!(params(m, 4, false).fits_device() && !params(m + 1, 4, false).fits_device());
        assert!(m > 159);
    }
}
