//! Where a view's DSI is computed from its quantized packets: the
//! [`VoteEngine`] trait. The quantized engine ([`Quantized`], the default)
//! runs [`quantized_dsi`] on the host; the hardware engines (`sim`,
//! `verilator`, in `slamhdl-engines`, which this crate does not know) run
//! Eventor's generated RTL on the same packets and give the same DSI and
//! counters, plus the cycle counts of the run ([`HardwareRun`]), which
//! `stats.json` summarises as its `"hardware"` object ([`HardwareStats`]).
//!
//! `reconstruct_quantized` and `replay_packets` use the default engine;
//! [`crate::quantized_views::reconstruct_quantized_with`] and
//! [`crate::packets_file::replay_packets_with`] take any engine, and
//! [`crate::cli::run_with`] takes the hardware engine from its caller.

use serde::Serialize;

use crate::dsi::{Dsi, DsiShape};
use crate::quantized::{quantized_dsi, QuantCounts, QuantizedPacket};

/// What an engine gives for one view.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewVotes {
    /// The DSI, each voxel `min(votes, 65535)`.
    pub dsi: Dsi<u16>,
    /// The counters `plane_overflow`, `nonpositive_w`,
    /// `canonical_out_of_range`, `votes` and `saturated_voxels` (the others
    /// are the host's, counted before the engine).
    pub counts: QuantCounts,
    /// Events that reached PE_Zi (kept by PE_Z0).
    pub events_used: u64,
    /// The cycle counts of a hardware engine's run.
    pub hardware: Option<HardwareRun>,
}

/// The cycle counts of one view's run on the hardware.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HardwareRun {
    /// Per packet, in order: cycles from the previous packet's `done` (the
    /// first: from `start`) to its own (`last_packet_cycles`).
    pub packet_cycles: Vec<u64>,
    /// Per packet: its canonical projection's cycles (`last_cp_cycles`).
    pub cp_cycles: Vec<u64>,
    /// Per packet: its proportional projection's cycles (`last_pp_cycles`).
    pub pp_cycles: Vec<u64>,
    /// Votes that left the accelerator.
    pub votes: u64,
    /// Events streamed into PE_Z0.
    pub events_in: u64,
    /// The design's clock, MHz.
    pub clock_mhz: f64,
    /// Cycles this view's run spent clearing the DSI before its first
    /// packet (`last_clear_cycles`; 0 without a DRAM).
    pub clear_cycles: u64,
    /// Cycles from the last packet's `done` to the DSI complete in memory
    /// (the final flush of the vote unit's cache and its write responses).
    pub flush_cycles: u64,
    /// DDR block slots the DRAM model served (reads and writes, clearing
    /// included).
    pub slots_used: u64,
    /// Bytes read from the DRAM.
    pub dram_bytes_read: u64,
    /// Bytes written to the DRAM (clearing included).
    pub dram_bytes_written: u64,
    /// Slots of the clearing alone (one per block written).
    pub clear_slots: u64,
    /// Block updates the vote unit's cache took (`block_updates`).
    pub block_updates: u64,
    /// Read-modify-writes of a block issued to memory (`block_rmws`).
    pub block_rmws: u64,
}

/// Computes a view's DSI from its quantized packets (all of the view's
/// packets, in order).
pub trait VoteEngine: Sync {
    /// The engine's name on the command line and in `stats.json`.
    fn name(&self) -> &'static str;
    /// The DSI and counters of `packets` on a DSI of `shape`; `progress`
    /// receives `shape.dim_z` units over the call. `threads` is the host's
    /// thread count (0 = all).
    fn vote(&self, shape: DsiShape, packets: &[QuantizedPacket], threads: usize, progress: &(dyn Fn(u64) + Sync)) -> Result<ViewVotes, String>;
}

/// The quantized engine on the host ([`quantized_dsi`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct Quantized;

impl VoteEngine for Quantized {
    fn name(&self) -> &'static str {
        "quantized"
    }
    fn vote(&self, shape: DsiShape, packets: &[QuantizedPacket], threads: usize, progress: &(dyn Fn(u64) + Sync)) -> Result<ViewVotes, String> {
        let (dsi, counts, events_used) = quantized_dsi(shape, packets, threads, progress)?;
        Ok(ViewVotes { dsi, counts, events_used, hardware: None })
    }
}

/// The plane-packets a view's packets skip (`phi` does not fit, `None`;
/// entries past `phi`'s end are not counted): the quantized engine's
/// `plane_overflow`, for engines that count it on the host.
pub fn plane_overflow(shape: DsiShape, packets: &[QuantizedPacket]) -> u64 {
    packets.iter().map(|p| p.phi.iter().take(shape.dim_z).filter(|f| f.is_none()).count() as u64).sum()
}

/// The mean and the largest of a per-packet count.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct MeanMax {
    /// The mean over every packet (0 without packets).
    pub mean: f64,
    /// The largest.
    pub max: u64,
}

impl MeanMax {
    fn of<'a>(v: impl Iterator<Item = &'a u64>) -> MeanMax {
        let (mut n, mut sum, mut max) = (0u64, 0u64, 0u64);
        for &x in v {
            n += 1;
            sum += x;
            max = max.max(x);
        }
        MeanMax { mean: if n == 0 { 0.0 } else { sum as f64 / n as f64 }, max }
    }
}

/// `stats.json`'s `"hardware"` object: every view's run together.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct HardwareStats {
    /// The packets' cycles, summed ([`HardwareRun::packet_cycles`]): from
    /// each view's `start` to its last `done`.
    pub cycles_total: u64,
    /// Cycles per packet.
    pub cycles_per_packet: MeanMax,
    /// Canonical projection cycles per packet.
    pub cp_cycles_per_packet: MeanMax,
    /// Proportional projection cycles per packet.
    pub pp_cycles_per_packet: MeanMax,
    /// Votes per cycle over `cycles_total`.
    pub votes_per_cycle: f64,
    /// The clock, MHz.
    pub clock_mhz: f64,
    /// Events into PE_Z0 per second at that clock: `events / (cycles_total / clock)`.
    pub events_per_second: f64,
}

impl HardwareStats {
    /// The summary of the runs of a reconstruction's views (`None` without any).
    pub fn of(runs: &[&HardwareRun]) -> Option<HardwareStats> {
        let first = runs.first()?;
        let all = |f: fn(&HardwareRun) -> &Vec<u64>| MeanMax::of(runs.iter().flat_map(move |r| f(r).iter()));
        let cycles_total: u64 = runs.iter().flat_map(|r| &r.packet_cycles).sum();
        let votes: u64 = runs.iter().map(|r| r.votes).sum();
        let events: u64 = runs.iter().map(|r| r.events_in).sum();
        let per = |x: u64| if cycles_total == 0 { 0.0 } else { x as f64 / cycles_total as f64 };
        Some(HardwareStats {
            cycles_total,
            cycles_per_packet: all(|r| &r.packet_cycles),
            cp_cycles_per_packet: all(|r| &r.cp_cycles),
            pp_cycles_per_packet: all(|r| &r.pp_cycles),
            votes_per_cycle: per(votes),
            clock_mhz: first.clock_mhz,
            events_per_second: per(events) * first.clock_mhz * 1e6,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_spans_every_view() {
        let a = HardwareRun { packet_cycles: vec![10, 30], cp_cycles: vec![4, 6], pp_cycles: vec![8, 9], votes: 40, events_in: 20, clock_mhz: 100.0, ..Default::default() };
        let b = HardwareRun { packet_cycles: vec![20], cp_cycles: vec![5], pp_cycles: vec![10], votes: 20, events_in: 10, clock_mhz: 100.0, ..Default::default() };
        let s = HardwareStats::of(&[&a, &b]).unwrap();
        assert_eq!(s.cycles_total, 60);
        assert_eq!(s.cycles_per_packet, MeanMax { mean: 20.0, max: 30 });
        assert_eq!(s.cp_cycles_per_packet, MeanMax { mean: 5.0, max: 6 });
        assert_eq!(s.pp_cycles_per_packet.max, 10);
        assert_eq!(s.votes_per_cycle, 1.0);
        // 30 events in 60 cycles of 10 ns
        assert!((s.events_per_second - 50e6).abs() < 1e-6, "{}", s.events_per_second);
        assert_eq!(HardwareStats::of(&[]), None);
    }

    #[test]
    fn plane_overflow_is_the_quantized_engines() {
        let p = QuantizedPacket { h: [0; 9], h_scale_exp: 0, phi: vec![Some([0; 3]), None, None], events: vec![] };
        let shape = DsiShape { dim_x: 1, dim_y: 1, dim_z: 2 };
        assert_eq!(plane_overflow(shape, std::slice::from_ref(&p)), 1);
        assert_eq!(quantized_dsi(shape, &[p], 1, &|_| {}).unwrap().1.plane_overflow, 1);
    }
}
