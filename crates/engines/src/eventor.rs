//! Eventor's generated RTL as the vote engine of `slamhdl emvs --engine
//! sim|verilator`: a view's quantized packets streamed through the top of
//! `slamhdl_cores::eventor::top` on the DSL simulator or Verilator, the
//! vote stream decoded into the `u16` DSI the host detection runs on.
//!
//! One bench run per view, in capture mode (as [`crate::fast`]):
//!
//! * the packet stream `s_axis_packets` carries every packet of the view
//!   back to back, each encoded by [`interface::packet_beats`];
//! * the control script pulses `start`, then per packet waits for `done`
//!   and, one cycle later (the counters are updated at the edge that ends a
//!   `done` cycle), samples the counters and the cycle registers; the
//!   cycle after a `done` must not be another `done` (`expect done 0`:
//!   the script could not tell the two packets apart);
//! * every vote beat is decoded by [`interface::decode_vote_beat`] into
//!   `+1` at its addresses, saturating at 65,535.
//!
//! The vote stream is captured until the control script ends
//! ([`slamhdl_cosim::vectors::UNTIL_SCRIPT`]): the script waits for every
//! packet's `done`, which rises with the packet's end beat, so the bench
//! needs no beat count and the engine no model: the DSI, the counters and
//! the number of vote beats come from the hardware alone. Every beat the
//! hardware sends until the script ended and the drain was quiet is
//! captured and checked below, so a hardware sending too many or too few
//! fails the run.
//!
//! Checked on every run, each an error: the run passes; every packet ends
//! with exactly one end beat (no valid lane, `tlast`), no other beat is
//! empty or has `tlast`, and no beat follows the last packet's end beat;
//! every address is inside the DSI; per packet,
//! `packets_done` counts it; at the end `votes` equals the valid lanes the
//! bench took, `framing_errors` and `overflow` are 0.
//!
//! The view's counters: `nonpositive_w` and `canonical_out_of_range` from
//! the hardware's, `votes` from the vote stream, `plane_overflow` from the
//! packets' skip flags on the host (as the quantized engine counts it),
//! `saturated_voxels` from the DSI.

use crate::Engine;
use slamhdl_cores::eventor::interface::{self, BlockLayout, ClearMode, EventorParams, VoteParams, CONTROL_INPUTS, CONTROL_OUTPUTS};
use slamhdl_cores::eventor::pe_zi::PeZiParams;
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::dslsim;
use slamhdl_cosim::memory::MemoryVectors;
use slamhdl_cosim::vectors::CaptureVectors;
use slamhdl_cosim::{Beat, BenchOptions, Captured, StreamOutcome, StreamRun, TbSpec};
use slamhdl_dram::MemImage;
use slamhdl_emvs::dsi::{Dsi, DsiShape};
use slamhdl_emvs::dsi_memory::DsiLayout;
use slamhdl_emvs::quantized::{QuantCounts, QuantizedPacket};
use slamhdl_emvs::vote_engine::{plane_overflow, HardwareRun, ViewVotes, VoteEngine};
use slamhdl_hdl::ir::Design;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The packet stream's prefix.
pub const PACKET_STREAM: &str = "s_axis_packets";
/// The vote stream's prefix.
pub const VOTE_STREAM: &str = "m_axis_votes";
/// The design name the engine elaborates (`<prefix>_eventor`).
pub const PREFIX: &str = "emvs";
/// The default clock (the paper's).
pub const DEFAULT_CLOCK_MHZ: f64 = 130.0;
/// The default K.
pub const DEFAULT_PE_COUNT: u32 = 8;

/// The counters and cycle registers sampled after each packet, in this
/// order.
const SAMPLED: [&str; 6] =
    ["packets_done", "nonpositive_w", "canonical_out_of_range", "last_packet_cycles", "last_cp_cycles", "last_pp_cycles"];
/// Sampled once more at the end of a run.
const FINAL: [&str; 10] = [
    "packets_done",
    "votes",
    "framing_errors",
    "overflow",
    "busy",
    "last_clear_cycles",
    "flush_cycles",
    "block_updates",
    "block_rmws",
    "axi_errors",
];

/// How the engine runs.
#[derive(Clone, Debug, PartialEq)]
pub struct EventorOptions {
    /// [`Engine::Sim`] or [`Engine::Verilator`].
    pub engine: Engine,
    /// K.
    pub pe_count: u32,
    /// The config's `emvs.packet_size` (the buffers' depth).
    pub packet_size: u32,
    /// The clock `stats.json` reports the rates at.
    pub clock_mhz: f64,
    /// Seed of the bench's schedule.
    pub seed: u64,
    /// Probability of an idle cycle before each packet-stream beat.
    pub idle: f64,
    /// Probability per cycle of the vote stream not being ready.
    pub stall: f64,
    /// The vote execute unit and the DSI layout (`[eventor]` `mem_ports`,
    /// `cache_lines`, `brick`).
    pub vote: VoteParams,
    /// The DRAM model's options (timing, random latency and back-pressure;
    /// its ports and widths are set from the design).
    pub dram: slamhdl_dram::DramOptions,
    /// Where Verilator builds are cached.
    pub cache_root: PathBuf,
    /// A scratch directory for the Verilator engine's files.
    pub work_dir: PathBuf,
}

impl EventorOptions {
    /// The options for `engine` with K = 8, 130 MHz, seed 1, no idle or stall.
    pub fn new(engine: Engine, packet_size: u32, cache_root: PathBuf, work_dir: PathBuf) -> Self {
        EventorOptions {
            engine,
            pe_count: DEFAULT_PE_COUNT,
            packet_size,
            clock_mhz: DEFAULT_CLOCK_MHZ,
            seed: 1,
            idle: 0.0,
            stall: 0.0,
            vote: VoteParams::default(),
            dram: slamhdl_dram::DramOptions::default(),
            cache_root,
            work_dir,
        }
    }
}

/// An elaborated top and its bench description.
struct Built {
    params: EventorParams,
    design: Design,
    spec: TbSpec,
    /// The Verilator harness, once built.
    exe: Option<PathBuf>,
}

/// The engine: [`VoteEngine`] for `slamhdl_emvs`.
pub struct EventorEngine {
    opts: EventorOptions,
    built: Mutex<Option<Built>>,
    runs: Mutex<u64>,
}

/// The parameters of the top for a DSI of `shape`.
pub fn params(shape: DsiShape, packet_size: u32, pe_count: u32, vote: VoteParams) -> Result<EventorParams, String> {
    let dim = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
    let p = EventorParams {
        prefix: PREFIX.into(),
        dsi: PeZiParams { dim_x: dim(shape.dim_x), dim_y: dim(shape.dim_y), dim_z: dim(shape.dim_z) },
        packet_size,
        pe_count,
        vote,
    };
    match p.check() {
        Some(e) => Err(e),
        None => Ok(p),
    }
}

/// The top's bench: its streams, `start` driven and every control output
/// looked at by the control script.
pub fn tb_spec(design: &Design) -> Result<TbSpec, String> {
    let names: Vec<&str> = CONTROL_INPUTS.iter().chain(&CONTROL_OUTPUTS).map(|c| c.0).collect();
    slamhdl_gen::tb_spec(design.top()).with_control(&names).map_err(|e| e.to_string())
}

/// The packet stream of a view: every packet's beats, back to back.
pub fn packet_stream(p: &EventorParams, packets: &[QuantizedPacket]) -> Vec<Beat> {
    packets
        .iter()
        .flat_map(|q| interface::packet_beats(&q.h, &q.phi, p.dsi.dim_z, &q.events))
        .map(|(w, last)| Beat::new(u128::from(w)).with_tlast(last))
        .collect()
}

/// The cycles one packet may take, stalls included (the `until done`
/// timeout): every vote its own read-modify-write (two slots) plus the
/// front end's cycles, and, for the first, the clearing at one block per
/// port every four cycles; scaled by the idle, stall and DRAM stall rates,
/// times 4.
pub fn packet_timeout(p: &EventorParams, idle: f64, stall: f64, dram_stall: f64) -> u64 {
    let e = u64::from(p.packet_size);
    let front = u64::from(p.groups()) * (e + u64::from(p.pe_count) + 40) + e + u64::from(interface::header_beats(p.dsi.dim_z)) + 100;
    let votes = 2 * e * u64::from(p.dsi.dim_z) + 200;
    let clear = BlockLayout::of(p).blocks() * 4 / u64::from(p.vote.mem_ports.max(1)) + 1000;
    let slow = 1.0 / ((1.0 - idle.clamp(0.0, 0.99)) * (1.0 - stall.clamp(0.0, 0.99)) * (1.0 - dram_stall.clamp(0.0, 0.99)));
    (4.0 * (front + votes + clear) as f64 * slow) as u64 + 1000
}

/// Where the engine's bench puts the DSI (a 4 KB-aligned address).
pub const DSI_BASE: u64 = 0x1000_0000;

/// Where the engine's bench puts the validity maps (`clear = "map"`): the
/// first 4 KB page after the DSI.
pub fn map_base(p: &EventorParams) -> u64 {
    DSI_BASE + BlockLayout::of(p).bytes().div_ceil(4096) * 4096
}

/// The control script of a run of `packets` packets (module doc), the maps
/// at `map_base` (unused with `clear = "full"`).
pub fn control_script(packets: usize, timeout: u64, map_base: u64) -> ControlScript {
    let mut steps = vec![
        Step::set("dsi_base", u128::from(DSI_BASE)),
        Step::set("map_base", u128::from(map_base)),
        Step::set("start", 1),
        Step::set("clear", 1),
        Step::wait(1),
        Step::set("start", 0),
        Step::set("clear", 0),
    ];
    for _ in 0..packets {
        steps.push(Step::until("done", 1, timeout));
        steps.push(Step::wait(1));
        steps.push(Step::expect("done", 0));
        steps.extend(SAMPLED.iter().map(|n| Step::sample(n)));
    }
    steps.push(Step::until("busy", 0, timeout));
    steps.extend(FINAL.iter().map(|n| Step::sample(n)));
    ControlScript::new(steps)
}

/// The memory the bench starts from: the DSI region (with `clear = "map"`:
/// up to the end of the validity maps at [`map_base`]), every byte non-zero
/// (so a score the clearing missed, or a map bit never written, shows).
pub fn initial_image(p: &EventorParams) -> MemImage {
    let lay = BlockLayout::of(p);
    let n = match p.vote.clear {
        ClearMode::Full => lay.bytes(),
        ClearMode::Map => map_base(p) - DSI_BASE + interface::map_bytes_per_port(&lay, p.vote.mem_ports) * u64::from(p.vote.mem_ports),
    } as usize;
    MemImage { base: DSI_BASE, bytes: (0..n).map(|i| 0x80 | (i * 37 % 127) as u8).collect() }
}

/// The golden layout of `p`'s DSI (`slamhdl_emvs::dsi_memory`).
pub fn layout(p: &EventorParams) -> Result<DsiLayout, String> {
    let d = p.dsi;
    let shape = DsiShape { dim_x: d.dim_x as usize, dim_y: d.dim_y as usize, dim_z: d.dim_z as usize };
    DsiLayout::new(shape, p.vote.brick.map(|b| b as usize))
}

impl EventorEngine {
    /// An engine with these options.
    pub fn new(opts: EventorOptions) -> Result<Self, String> {
        if !matches!(opts.engine, Engine::Sim | Engine::Verilator) {
            return Err(format!("the Eventor RTL runs on the sim or verilator engine, not {}", opts.engine.name()));
        }
        let max_k = slamhdl_cores::eventor::pe_array::MAX_PE_COUNT;
        if !(1..=max_k).contains(&opts.pe_count) {
            return Err(format!("K = {}: `eventor.pe_count` is out of range (allowed 1..={max_k})", opts.pe_count));
        }
        for (flag, v) in [("idle", opts.idle), ("stall", opts.stall)] {
            if !(0.0..1.0).contains(&v) {
                return Err(format!("the {flag} probability {v} is not in [0, 1)"));
            }
        }
        Ok(EventorEngine { opts, built: Mutex::new(None), runs: Mutex::new(0) })
    }

    /// The options.
    pub fn options(&self) -> &EventorOptions {
        &self.opts
    }

    /// Elaborates the top for `p` (once; again for other parameters).
    fn build<'a>(&self, slot: &'a mut Option<Built>, p: &EventorParams) -> Result<&'a mut Built, String> {
        if slot.as_ref().is_none_or(|b| &b.params != p) {
            let design = slamhdl_cores::eventor::top::build(p).map_err(|e| format!("elaborating {}: {e}", p.top_name()))?;
            let spec = tb_spec(&design)?;
            *slot = Some(Built { params: p.clone(), design, spec, exe: None });
        }
        slot.as_mut().ok_or_else(|| "internal: no design".to_string())
    }

    /// The Verilator harness of `b` (built once; the build cache keeps it).
    fn verilator_exe(&self, b: &mut Built) -> Result<PathBuf, String> {
        if let Some(e) = &b.exe {
            return Ok(e.clone());
        }
        let rtl = self.opts.work_dir.join("rtl");
        std::fs::create_dir_all(&rtl).map_err(|e| format!("{}: {e}", rtl.display()))?;
        let opts = slamhdl_hdl::verilog::EmitOptions { generator: "slamhdl emvs".into(), config_name: PREFIX.into(), config_hash: "0".into() };
        let mut files = vec![];
        for f in slamhdl_hdl::verilog::emit_design(&b.design, &opts) {
            let path = rtl.join(&f.name);
            std::fs::write(&path, &f.text).map_err(|e| format!("{}: {e}", path.display()))?;
            files.push(path);
        }
        let exe = slamhdl_cosim::build(&slamhdl_cosim::Harness::Stream(b.spec.clone()), &files, &self.opts.cache_root)
            .map_err(|e| e.to_string())?;
        b.exe = Some(exe.clone());
        Ok(exe)
    }

    /// Runs the bench on one view's packets.
    fn run_bench(&self, b: &mut Built, v: &CaptureVectors, max_cycles: u64) -> Result<(StreamOutcome, Captured), String> {
        let o = &self.opts;
        let bench = BenchOptions { max_cycles, dram: o.dram.clone(), ..BenchOptions::schedule(o.seed, o.idle, o.stall) };
        match o.engine {
            Engine::Sim => dslsim::run_capture_vectors(&b.design, &b.spec, v, &bench).map_err(|e| e.to_string()),
            _ => {
                let exe = self.verilator_exe(b)?;
                let run = {
                    let mut n = self.runs.lock().map_err(|_| "internal: a poisoned lock")?;
                    *n += 1;
                    *n
                };
                let vdir = o.work_dir.join(format!("vectors_{run}"));
                v.write_dir(&b.spec, &vdir).map_err(|e| e.to_string())?;
                let r = StreamRun { vectors: vdir.clone(), bench }.run_capture(&exe, &b.spec).map_err(|e| e.to_string());
                let _ = std::fs::remove_dir_all(&vdir);
                r
            }
        }
    }

    /// One view on the hardware (the [`VoteEngine`] call).
    pub fn run_view(&self, shape: DsiShape, packets: &[QuantizedPacket]) -> Result<ViewVotes, String> {
        let o = &self.opts;
        let p = params(shape, o.packet_size, o.pe_count, o.vote)?;
        let lay = layout(&p)?;
        if let Some((i, q)) = packets.iter().enumerate().find(|(_, q)| q.events.len() > o.packet_size as usize) {
            return Err(format!("packet {i} has {} events, more than `emvs.packet_size` = {}", q.events.len(), o.packet_size));
        }
        let events_in: u64 = packets.iter().map(|q| q.events.len() as u64).sum();
        let mut counts = QuantCounts { plane_overflow: plane_overflow(shape, packets), ..Default::default() };
        if packets.is_empty() {
            let hardware = HardwareRun { clock_mhz: o.clock_mhz, ..Default::default() };
            return Ok(ViewVotes { dsi: Dsi::new(shape), counts, events_used: 0, hardware: Some(hardware) });
        }
        let dram_stall = o.dram.ar_stall_prob.max(o.dram.aw_stall_prob).max(o.dram.w_stall_prob);
        let timeout = packet_timeout(&p, o.idle, o.stall, dram_stall)
            + o.dram.read_extra_max.max(o.dram.write_extra_max) * 4 * u64::from(p.packet_size) * u64::from(p.dsi.dim_z) / 16;
        // the DSI in the model's memory, cleared by the accelerator first
        let script = control_script(packets.len(), timeout, map_base(&p));
        let memory = MemoryVectors { initial: initial_image(&p), expected: None };
        let v = CaptureVectors { inputs: vec![packet_stream(&p, packets)], counts: vec![], control: script, memory: Some(memory) };
        let max_cycles = timeout.saturating_mul(packets.len() as u64 + 2);
        let mut slot = self.built.lock().map_err(|_| "internal: a poisoned lock")?;
        let b = self.build(&mut slot, &p)?;
        let (outcome, captured) = self.run_bench(b, &v, max_cycles)?;
        let name = o.engine.name();
        if !outcome.is_pass() {
            return Err(format!("the {name} engine's run of {} packets failed: {outcome}", packets.len()));
        }
        let report = captured.dram.as_ref().ok_or("internal: no DRAM report")?;
        let image = report.final_image.as_ref().ok_or("internal: the DRAM model gave no final image")?;
        let dsi = match p.vote.clear {
            ClearMode::Full => lay.read_back(&image.bytes, image.base, DSI_BASE)?,
            ClearMode::Map => lay.read_back_with_map(&image.bytes, image.base, DSI_BASE, map_base(&p), p.vote.mem_ports as usize)?,
        };
        // the samples, in script order
        let want = packets.len() * SAMPLED.len() + FINAL.len();
        if captured.control.len() != want {
            return Err(format!("internal: {} control samples, expected {want}", captured.control.len()));
        }
        let value = |k: usize| captured.control[k].1.to_u128().and_then(|v| u64::try_from(v).ok()).unwrap_or(u64::MAX);
        let c = &report.counters;
        let mut run = HardwareRun {
            events_in,
            clock_mhz: o.clock_mhz,
            slots_used: c.slots_used,
            dram_bytes_read: c.ports.iter().map(|p| p.read_bytes).sum(),
            dram_bytes_written: c.ports.iter().map(|p| p.write_bytes).sum(),
            // a map clear writes no DSI block (the maps' write-back is part of the final flush)
            clear_slots: if p.vote.clear == ClearMode::Map { 0 } else { lay.blocks() as u64 },
            ..Default::default()
        };
        let (mut nonpos, mut oor) = (0, 0);
        for i in 0..packets.len() {
            let s = |j: usize| value(i * SAMPLED.len() + j);
            if s(0) != i as u64 + 1 {
                return Err(format!("after packet {i}'s done, packets_done is {} (expected {})", s(0), i + 1));
            }
            (nonpos, oor) = (s(1), s(2));
            run.packet_cycles.push(s(3));
            run.cp_cycles.push(s(4));
            run.pp_cycles.push(s(5));
        }
        let f = |j: usize| value(packets.len() * SAMPLED.len() + j);
        let (done, votes, framing, overflow, busy) = (f(0), f(1), f(2), f(3), f(4));
        let (clear, flush, updates, rmws, errors) = (f(5), f(6), f(7), f(8), f(9));
        if done != packets.len() as u64 || framing != 0 || overflow != 0 || busy != 0 || errors != 0 {
            return Err(format!(
                "the {name} engine's final counters: packets_done {done} (sent {}), framing_errors {framing}, overflow {overflow}, \
                 busy {busy}, axi_errors {errors} (expected 0 each but the first)",
                packets.len()
            ));
        }
        if updates > votes || rmws > updates {
            return Err(format!("the {name} engine's vote unit counted {votes} votes, {updates} block updates and {rmws} read-modify-writes"));
        }
        if nonpos + oor > events_in {
            return Err(format!("the hardware dropped {} events of {events_in}", nonpos + oor));
        }
        run.votes = votes;
        run.clear_cycles = clear;
        run.flush_cycles = flush;
        run.block_updates = updates;
        run.block_rmws = rmws;
        counts.nonpositive_w = nonpos;
        counts.canonical_out_of_range = oor;
        counts.votes = votes;
        counts.saturated_voxels = dsi.data().iter().filter(|&&s| s == u16::MAX).count() as u64;
        Ok(ViewVotes { dsi, counts, events_used: events_in - nonpos - oor, hardware: Some(run) })
    }
}

impl VoteEngine for EventorEngine {
    fn name(&self) -> &'static str {
        self.opts.engine.name()
    }
    fn vote(&self, shape: DsiShape, packets: &[QuantizedPacket], _threads: usize, progress: &(dyn Fn(u64) + Sync)) -> Result<ViewVotes, String> {
        let r = self.run_view(shape, packets);
        progress(shape.dim_z as u64);
        r
    }
}

/// A scratch directory for the Verilator engine under `root`.
pub fn default_work_dir(root: &Path) -> PathBuf {
    root.join(format!("slamhdl-eventor-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(k: u32) -> EventorParams {
        params(DsiShape { dim_x: 5, dim_y: 4, dim_z: 3 }, 16, k, VoteParams::default()).unwrap()
    }

    #[test]
    fn the_initial_image_covers_the_dsi_with_no_zero_byte() {
        let p = p(3);
        let img = initial_image(&p);
        let lay = layout(&p).unwrap();
        assert_eq!((img.base, img.bytes.len()), (DSI_BASE, lay.bytes()));
        assert!(img.bytes.iter().all(|&b| b != 0), "a score the clearing misses must show");
        // what the host reads back is the image through the layout
        let d = lay.read_back(&img.bytes, img.base, DSI_BASE).unwrap();
        let a = lay.byte_offset(4, 3, 2);
        assert_eq!(d.get(4, 3, 2), u16::from_le_bytes([img.bytes[a], img.bytes[a + 1]]));
        // clear = "map": the image runs on to the end of the maps, one page after the DSI
        let mut pm = p.clone();
        pm.vote.clear = ClearMode::Map;
        let img = initial_image(&pm);
        assert_eq!(map_base(&pm), DSI_BASE + 4096);
        assert_eq!(img.bytes.len() as u64, 4096 + 4 * 128);
        assert!(img.bytes.iter().all(|&b| b != 0));
        assert!(lay.read_back_with_map(&img.bytes, img.base, DSI_BASE, map_base(&pm), 4).is_ok());
    }

    #[test]
    fn the_packet_stream_and_the_script_follow_the_interface() {
        let p = p(2);
        // H' = identity in sQ11.21: the canonical point is the event
        let one = 1 << 21;
        let h = [one, 0, 0, 0, one, 0, 0, 0, one];
        // phi = (1, 0, 0); plane 1 skipped
        let phi = vec![Some([one, 0, 0]), None, Some([one, 0, 0])];
        let q = QuantizedPacket { h, h_scale_exp: 0, phi, events: vec![(128, 128), (100 * 128, 0), (-1, 0)] };
        let s = packet_stream(&p, &[q.clone(), q.clone()]);
        let one_packet = interface::header_beats(3) as usize + 3;
        assert_eq!(s.len(), 2 * one_packet);
        assert!(s[one_packet - 1].tlast && s[2 * one_packet - 1].tlast);
        assert_eq!(s.iter().filter(|b| b.tlast).count(), 2);
        assert_eq!(s[9].tdata, slamhdl_cosim::Word::from(0b010u32), "the skip mask");
        // the script: base, start and clear, then 9 steps per packet, then busy 0 and the final samples
        let c = control_script(2, 99, 0x2000_0000);
        assert_eq!(c.steps[1], Step::set("map_base", 0x2000_0000));
        assert_eq!(c.steps.len(), 7 + 2 * (3 + SAMPLED.len()) + 1 + FINAL.len());
        assert_eq!(c.steps[7], Step::until("done", 1, 99));
        assert_eq!(c.steps[7 + 2 * (3 + SAMPLED.len())], Step::until("busy", 0, 99));
        assert!(packet_timeout(&p, 0.5, 0.5, 0.0) > 4 * packet_timeout(&p, 0.0, 0.0, 0.0) - 4000);
    }
}
