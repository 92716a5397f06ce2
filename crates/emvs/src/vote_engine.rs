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

/// The DRAM model a hardware run was measured under (`stats.json`'s
/// `hardware.dram_model`): the figures of `slamhdl_dram::DramOptions` that
/// set the rate, and the bench's random options. The caller that builds the
/// engine fills it from the options it gave the engine (this crate knows no
/// DRAM).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct DramModel {
    /// AXI4 ports into the DRAM (the vote unit's `mem_ports`).
    pub ports: u64,
    /// Data width of a port, bits.
    pub data_width: u64,
    /// Longest burst, beats.
    pub max_burst: u64,
    /// Cycles from an AR handshake to the earliest first R beat.
    pub read_latency: u64,
    /// Cycles from the last W beat to the earliest B.
    pub write_latency: u64,
    /// Bytes of one DDR block (one slot).
    pub block_bytes: u64,
    /// Blocks the DDR serves per cycle over all ports, reads and writes together.
    pub slots_per_cycle: u64,
    /// Outstanding reads per port.
    pub max_outstanding_reads: u64,
    /// Outstanding writes per port.
    pub max_outstanding_writes: u64,
    /// Seed of the model's random draws (`--dram-seed`).
    pub seed: u64,
    /// Random extra latency per burst, uniform in `0..=extra_latency` cycles
    /// (`--dram-extra-latency`; 0: none).
    pub extra_latency: u64,
    /// Probability per port and cycle of back-pressure on AR, AW and W
    /// (`--dram-stall`; 0: none).
    pub stall: f64,
}

/// `stats.json`'s `"hardware"` object: every view's run together.
///
/// Cycles: a view's run is its clearing of the DSI (`clear_cycles`), its
/// packets (`packet_cycles`), then its final flush (`flush_cycles`). The
/// clearing of the first view (`initial_clear_cycles`) is reported but not
/// counted: the DSI is cleared once before the accelerator starts. The
/// clearing of every later reference view (`keyframe_cycles`) and every
/// flush are counted, spread over the packets: `cycles_total` is the sum of
/// every packet's cycles, every flush and `keyframe_cycles`, and the rates
/// are over it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct HardwareStats {
    /// Every packet's cycles ([`HardwareRun::packet_cycles`]: from each
    /// view's `start` to its last `done`), plus every view's
    /// `flush_cycles`, plus `keyframe_cycles`.
    pub cycles_total: u64,
    /// Cycles per packet: `mean` is `cycles_total / packets` (the flushes
    /// and later clearings spread over the packets), `max` the largest
    /// packet's own cycles.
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
    /// Votes per DDR block slot: every view's votes over `slots_used` less
    /// the first view's initial clearing (`clear_slots` of the first run,
    /// not counted, as its cycles are not; 0 without a DRAM).
    pub votes_per_slot: f64,
    /// DDR block slots the DRAM model served over every view (reads and
    /// writes, clearing included).
    pub slots_used: u64,
    /// The slots of the clearing alone, every view's (the first included).
    pub clear_slots: u64,
    /// Bytes read from the DRAM over every view.
    pub dram_bytes_read: u64,
    /// Bytes written to the DRAM over every view (clearing included).
    pub dram_bytes_written: u64,
    /// Cycles spent clearing the DSI for every reference view after the
    /// first (counted in `cycles_total`).
    pub keyframe_cycles: u64,
    /// Cycles the first view spent clearing the DSI (reported, not counted
    /// in `cycles_total`).
    pub initial_clear_cycles: u64,
    /// Every view's final flush (counted in `cycles_total`).
    pub flush_cycles: u64,
    /// The DRAM model the figures were measured under (`None`, absent from
    /// `stats.json`, when the caller did not give one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dram_model: Option<DramModel>,
}

impl HardwareStats {
    /// The summary of the runs of a reconstruction's views, in view order
    /// (`None` without any); `dram_model` is `None` (see [`Self::with_dram_model`]).
    pub fn of(runs: &[&HardwareRun]) -> Option<HardwareStats> {
        let first = runs.first()?;
        let all = |f: fn(&HardwareRun) -> &Vec<u64>| MeanMax::of(runs.iter().flat_map(move |r| f(r).iter()));
        let sum = |f: fn(&HardwareRun) -> u64| runs.iter().map(|r| f(r)).sum::<u64>();
        let packets: u64 = runs.iter().map(|r| r.packet_cycles.len() as u64).sum();
        let keyframe_cycles: u64 = runs[1..].iter().map(|r| r.clear_cycles).sum();
        let flush_cycles = sum(|r| r.flush_cycles);
        let cycles_total = runs.iter().flat_map(|r| &r.packet_cycles).sum::<u64>() + flush_cycles + keyframe_cycles;
        let (votes, events, slots_used) = (sum(|r| r.votes), sum(|r| r.events_in), sum(|r| r.slots_used));
        let ratio = |x: u64, y: u64| if y == 0 { 0.0 } else { x as f64 / y as f64 };
        let packet_cycles = all(|r| &r.packet_cycles);
        Some(HardwareStats {
            cycles_total,
            cycles_per_packet: MeanMax { mean: ratio(cycles_total, packets), max: packet_cycles.max },
            cp_cycles_per_packet: all(|r| &r.cp_cycles),
            pp_cycles_per_packet: all(|r| &r.pp_cycles),
            votes_per_cycle: ratio(votes, cycles_total),
            clock_mhz: first.clock_mhz,
            events_per_second: ratio(events, cycles_total) * first.clock_mhz * 1e6,
            votes_per_slot: ratio(votes, slots_used.saturating_sub(first.clear_slots)),
            slots_used,
            clear_slots: sum(|r| r.clear_slots),
            dram_bytes_read: sum(|r| r.dram_bytes_read),
            dram_bytes_written: sum(|r| r.dram_bytes_written),
            keyframe_cycles,
            initial_clear_cycles: first.clear_cycles,
            flush_cycles,
            dram_model: None,
        })
    }

    /// The same with `dram_model` set.
    pub fn with_dram_model(self, dram_model: Option<DramModel>) -> HardwareStats {
        HardwareStats { dram_model, ..self }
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
        // without a DRAM: no slots, no clearing, no flush
        assert_eq!((s.votes_per_slot, s.slots_used, s.dram_bytes_read, s.dram_bytes_written), (0.0, 0, 0, 0));
        assert_eq!((s.keyframe_cycles, s.initial_clear_cycles, s.flush_cycles, s.dram_model), (0, 0, 0, None));
        assert_eq!(HardwareStats::of(&[]), None);
    }

    #[test]
    fn later_clearings_and_the_flushes_are_spread_over_the_packets() {
        let run = |packet_cycles: Vec<u64>, clear_cycles, flush_cycles, votes, slots_used| HardwareRun {
            cp_cycles: vec![1; packet_cycles.len()],
            pp_cycles: vec![2; packet_cycles.len()],
            packet_cycles,
            votes,
            events_in: 100,
            clock_mhz: 130.0,
            clear_cycles,
            flush_cycles,
            slots_used: slots_used + clear_cycles,
            dram_bytes_read: 32 * slots_used / 2,
            dram_bytes_written: 32 * slots_used / 2 + 32 * clear_cycles,
            clear_slots: clear_cycles,
            ..Default::default()
        };
        let a = run(vec![100, 300], 1000, 7, 400, 100);
        let b = run(vec![200], 500, 3, 200, 50);
        let c = run(vec![150, 250], 400, 0, 600, 150);
        let s = HardwareStats::of(&[&a, &b, &c]).unwrap();
        // the first view's clearing (1000) is reported, not counted; the later ones are
        assert_eq!((s.initial_clear_cycles, s.keyframe_cycles, s.flush_cycles), (1000, 900, 10));
        assert_eq!(s.cycles_total, 1000 + 10 + 900);
        assert_eq!(s.cycles_per_packet, MeanMax { mean: 1910.0 / 5.0, max: 300 });
        assert_eq!(s.cp_cycles_per_packet, MeanMax { mean: 1.0, max: 1 });
        assert_eq!(s.votes_per_cycle, 1200.0 / 1910.0);
        assert!((s.events_per_second - 300.0 / 1910.0 * 130e6).abs() < 1e-6, "{}", s.events_per_second);
        // the slots of the first view's clearing (1000) are not counted either
        assert_eq!((s.slots_used, s.clear_slots, s.votes_per_slot), (300 + 1900, 1900, 1200.0 / 1200.0));
        assert_eq!((s.dram_bytes_read, s.dram_bytes_written), (32 * 150, 32 * 150 + 32 * 1900));
        // one view: its clearing is the initial one, nothing is spread but its flush
        let s = HardwareStats::of(&[&b]).unwrap();
        assert_eq!((s.initial_clear_cycles, s.keyframe_cycles, s.cycles_total), (500, 0, 203));
        assert_eq!(s.cycles_per_packet, MeanMax { mean: 203.0, max: 200 });
        // the DRAM model is serialized when given, absent otherwise
        let j = serde_json::to_value(s).unwrap();
        assert!(j.get("dram_model").is_none());
        for key in ["votes_per_slot", "slots_used", "dram_bytes_read", "dram_bytes_written", "keyframe_cycles", "initial_clear_cycles", "flush_cycles"] {
            assert!(j.get(key).is_some(), "{key}");
        }
        let m = DramModel { read_latency: 40, block_bytes: 32, stall: 0.25, ..Default::default() };
        let j = serde_json::to_value(s.with_dram_model(Some(m))).unwrap();
        assert_eq!((j["dram_model"]["read_latency"].as_u64(), j["dram_model"]["stall"].as_f64()), (Some(40), Some(0.25)));
    }

    #[test]
    fn plane_overflow_is_the_quantized_engines() {
        let p = QuantizedPacket { h: [0; 9], h_scale_exp: 0, phi: vec![Some([0; 3]), None, None], events: vec![] };
        let shape = DsiShape { dim_x: 1, dim_y: 1, dim_z: 2 };
        assert_eq!(plane_overflow(shape, std::slice::from_ref(&p)), 1);
        assert_eq!(quantized_dsi(shape, &[p], 1, &|_| {}).unwrap().1.plane_overflow, 1);
    }
}
