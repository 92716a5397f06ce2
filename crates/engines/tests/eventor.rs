//! Eventor's RTL as the vote engine (`slamhdl_engines::eventor`) against the
//! quantized engine (`slamhdl_emvs::quantized::quantized_dsi`): on every
//! shipped scene (`configs/scenes/`, simulated once and cached beside the
//! tests' Verilator cache), the middle reference view's first 20 packets on
//! the DSL simulator and on Verilator, with random idle cycles on the packet
//! stream and random DRAM latency and back-pressure, and on Verilator with
//! the DRAM's defaults, give the quantized engine's DSI (read back from the
//! DRAM model's memory) byte for byte and its counters; the two engines'
//! cycle counts agree.
//! The full scenes run in `scripts/eventor-check`.

use slamhdl_emvs::config::{EmvsConfig, Voting};
use slamhdl_emvs::dsi::DsiShape;
use slamhdl_emvs::quantized::{quantized_dsi, QuantizedPacket};
use slamhdl_emvs::quantized_views::reconstruct_quantized;
use slamhdl_emvs::reconstruct::{Camera, Progress};
use slamhdl_emvs::vote_engine::ViewVotes;
use slamhdl_engines::eventor::{EventorEngine, EventorOptions};
use slamhdl_engines::{scenes, Engine};
use slamhdl_cores::eventor::interface::{ClearMode, VoteParams};
use slamhdl_dram::DramOptions;
use std::path::{Path, PathBuf};
use std::time::Instant;

const PACKETS: usize = 20;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Where the simulated scenes are kept: beside the tests' Verilator cache.
fn scene_cache() -> PathBuf {
    let v = slamhdl_cosim::test_cache_root();
    v.parent().map_or_else(|| v.join("scenes"), |p| p.join("scene-datasets"))
}

/// The middle reference view's quantized packets of a scene (the default
/// `[emvs]` config, as `scripts/emvs-scenes` runs it).
fn middle_packets(scene: &Path) -> (EmvsConfig, DsiShape, Vec<QuantizedPacket>) {
    let dir = scenes::dataset(scene, &scene_cache()).unwrap();
    let cfg = EmvsConfig { voting: Voting::Nearest, ..EmvsConfig::default() };
    let calib = slamhdl_events::read_calib(&dir.join("calib.txt"), (cfg.sensor_width, cfg.sensor_height)).unwrap();
    let traj = slamhdl_events::read_trajectory(&dir.join("groundtruth.txt")).unwrap();
    let events = slamhdl_events::read_events(&dir.join("events.txt"), calib.width, calib.height).unwrap();
    let cam = Camera::from_calib(&calib);
    let q = reconstruct_quantized(&cfg, 0, &cam, &traj, &events, Progress::none()).unwrap();
    assert_eq!(q.packets.len(), 1, "{}: one reference view", scene.display());
    (cfg, q.rec.setup.shape, q.packets[0].clone())
}

fn engine(engine: Engine, cfg: &EmvsConfig, work: &Path, run: (u64, f64, f64)) -> EventorEngine {
    let mut o = EventorOptions::new(engine, cfg.packet_size as u32, slamhdl_cosim::test_cache_root(), work.to_path_buf());
    (o.seed, o.idle, o.stall) = run;
    EventorEngine::new(o).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn check_view(what: &str, shape: DsiShape, packets: &[QuantizedPacket], got: &ViewVotes) {
    let (dsi, counts, used) = quantized_dsi(shape, packets, 1, &|_| {}).unwrap();
    assert!(got.dsi.data() == dsi.data(), "{what}: the DSI differs from the quantized engine's");
    assert_eq!(got.dsi.to_npy(), dsi.to_npy(), "{what}: the .npy dump differs");
    assert_eq!(got.counts, counts, "{what}: the counters differ");
    assert_eq!(got.events_used, used, "{what}: events used");
    let hw = got.hardware.as_ref().expect("hardware statistics");
    assert_eq!(hw.packet_cycles.len(), packets.len(), "{what}");
    assert_eq!(hw.votes, counts.votes, "{what}");
}

/// The DRAM model with random extra latency (0 to 30 cycles per burst) and
/// back-pressure on AR, AW and W (probability 0.2), from `seed`.
fn random_dram(seed: u64) -> DramOptions {
    DramOptions {
        seed,
        read_extra_prob: 30.0 / 31.0,
        read_extra_max: 30,
        write_extra_prob: 30.0 / 31.0,
        write_extra_max: 30,
        ar_stall_prob: 0.2,
        aw_stall_prob: 0.2,
        w_stall_prob: 0.2,
        ..DramOptions::default()
    }
}

/// The first 20 packets of the middle reference view of the `n`-th shipped
/// scene: on the DSL simulator and Verilator with random idle cycles on the
/// packet stream and random DRAM latency and back-pressure (the two must
/// agree on every cycle count), and on Verilator with the DRAM's defaults:
/// each gives the quantized engine's DSI byte for byte and its counters.
/// (Every scene runs the default config's vote unit, one Verilator build;
/// the small test below clears by validity maps, and the fast config's whole
/// accelerator runs in `scripts/eventor-rate` and `scripts/eventor-check`.)
fn scene_first_packets(n: usize) {
    let scenes = scenes::shipped(&root()).unwrap();
    assert!(scenes.len() >= 4, "{scenes:?}");
    let scene = &scenes[n];
    let name = scene.file_stem().unwrap().to_string_lossy().into_owned();
    let work = scratch(&format!("eventor_scene_{name}"));
    let (cfg, shape, packets) = middle_packets(scene);
    let first = &packets[..PACKETS.min(packets.len())];
    assert!(first.len() == PACKETS, "{name}: only {} packets", packets.len());
    let seed = 10 + n as u64;
    let mut hw = vec![];
    for (e, random) in [(Engine::Sim, true), (Engine::Verilator, true), (Engine::Verilator, false)] {
        let t = Instant::now();
        let run = if random { (seed, 0.25, 0.0) } else { (seed, 0.0, 0.0) };
        let eng = engine(e, &cfg, &work.join(format!("{}_{random}", e.name())), run);
        let dram = if random { random_dram(seed) } else { DramOptions::default() };
        let eng = EventorEngine::new(EventorOptions { dram, ..eng.options().clone() }).unwrap();
        let got = eng.run_view(shape, first).unwrap_or_else(|m| panic!("{name}: {m}"));
        let what = format!("{name} on {}{}", e.name(), if random { " (random latency and back-pressure)" } else { "" });
        check_view(&what, shape, first, &got);
        let h = got.hardware.clone().expect("hardware statistics");
        eprintln!(
            "{what}: {:.1} s, {} votes, {} slots, clear {} cycles, cycles per packet {:?}",
            t.elapsed().as_secs_f64(),
            got.counts.votes,
            h.slots_used,
            h.clear_cycles,
            h.packet_cycles
        );
        hw.push(h);
    }
    assert_eq!(hw[0], hw[1], "{name}: the sim and verilator engines' cycle counts differ");
    assert!(hw[2].clear_cycles >= hw[2].clear_slots, "{name}: a clear cannot beat one block per cycle");
}

#[test]
fn scene_0_first_packets_equal_the_quantized_engine() {
    scene_first_packets(0);
}

#[test]
fn scene_1_first_packets_equal_the_quantized_engine() {
    scene_first_packets(1);
}

#[test]
fn scene_2_first_packets_equal_the_quantized_engine() {
    scene_first_packets(2);
}

#[test]
fn scene_3_first_packets_equal_the_quantized_engine() {
    scene_first_packets(3);
}

#[test]
fn every_shipped_scene_is_covered() {
    assert_eq!(scenes::shipped(&root()).unwrap().len(), 4, "one test per shipped scene above");
}

#[test]
fn packets_without_votes_and_without_events_still_end() {
    // H' = 0: every event has w' = 0 (nonpositive_w); a packet without
    // events; a packet with every plane skipped. Each ends with its end
    // token. With the fast config's vote unit (planes innermost, validity-map
    // clears) and random DRAM latency and back-pressure.
    let cfg = EmvsConfig { dim_x: 20, dim_y: 10, dim_z: 9, packet_size: 16, pose_index: 8, ..EmvsConfig::default() };
    let shape = DsiShape { dim_x: 20, dim_y: 10, dim_z: 9 };
    let one = 1 << 21;
    let ident = [one, 0, 0, 0, one, 0, 0, 0, one];
    let phi = |s: Option<[i32; 3]>| vec![s; 9];
    let packets = vec![
        QuantizedPacket { h: [0; 9], h_scale_exp: 0, phi: phi(Some([one, 0, 0])), events: vec![(5, 5); 16] },
        QuantizedPacket { h: ident, h_scale_exp: 0, phi: phi(Some([one, 0, 0])), events: vec![] },
        QuantizedPacket { h: ident, h_scale_exp: 0, phi: phi(None), events: vec![(128, 128); 3] },
        // votes on every plane, one voxel over and over
        QuantizedPacket { h: ident, h_scale_exp: 0, phi: phi(Some([one, 0, 0])), events: vec![(3 * 128, 2 * 128); 16] },
    ];
    let work = scratch("eventor_small");
    let mut hw = vec![];
    for e in [Engine::Sim, Engine::Verilator] {
        // the fast config's vote unit: planes innermost, map clears
        let eng = engine(e, &cfg, &work.join(e.name()), (3, 0.4, 0.4));
        let vote = VoteParams { brick: [1, 1, 16], clear: ClearMode::Map, cache_lines: 64, ..VoteParams::default() };
        let eng = EventorEngine::new(EventorOptions { vote, dram: random_dram(3), ..eng.options().clone() }).unwrap();
        let got = eng.run_view(shape, &packets).unwrap();
        check_view(e.name(), shape, &packets, &got);
        assert_eq!(got.hardware.as_ref().map(|h| h.clear_slots), Some(0), "a map clear writes no DSI block");
        assert_eq!(got.counts.nonpositive_w, 16);
        assert_eq!(got.counts.votes, 16 * 9);
        hw.push(got.hardware);
    }
    assert_eq!(hw[0], hw[1]);
}
