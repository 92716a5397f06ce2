//! `slamhdl emvs --engine sim|verilator` through the binary: a replay of a
//! few packets of a shipped scene (written by `--engine quantized
//! --dump-packets`) on Verilator, with random idle and stall, writes the
//! quantized engine's files byte for byte and a `stats.json` with the
//! `"hardware"` object; a tiny replay on the DSL simulator with the DRAM
//! bench options writes the quantized engine's files and the DRAM model's
//! parameters in `stats.json`; the options that do not fit an engine are
//! refused.

use slamhdl_emvs::packets_file::{read_packets, write_packets, PacketsFile};
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{bin, tmp};

fn run(c: &mut Command) -> String {
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{c:?}\n{err}");
    err
}

fn refused(c: &mut Command, must: &str) {
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{c:?}: {err}");
    assert!(err.contains(must), "expected `{must}` in: {err}");
}

const FILES: [&str; 5] = ["depth.png", "depth_colored.png", "confidence.png", "mask.png", "points.ply"];

#[test]
fn a_replay_on_verilator_writes_the_quantized_engines_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cache = slamhdl_cosim::test_cache_root();
    let cache = cache.parent().map_or_else(|| cache.join("scenes"), |p| p.join("scene-datasets"));
    let data = slamhdl_engines::scenes::dataset(&root.join("configs/scenes/three_planes.toml"), &cache).unwrap();
    let d = tmp("emvs_eventor_replay");
    // the middle view's packets, then the first 6 of them as a small file
    let full = d.join("full.txt");
    run(bin()
        .args(["emvs", "--engine", "quantized", "--threads", "1"])
        .arg("--events")
        .arg(data.join("events.txt"))
        .arg("--poses")
        .arg(data.join("groundtruth.txt"))
        .arg("--calib")
        .arg(data.join("calib.txt"))
        .arg("--dump-packets")
        .arg(&full)
        .arg("--out")
        .arg(d.join("full")));
    let mut f = read_packets(&full, None).unwrap();
    f.packets.truncate(6);
    let small = d.join("small.txt");
    std::fs::write(&small, write_packets(&f)).unwrap();
    let replay = |engine: &str, extra: &[&str]| {
        let out = d.join(engine);
        run(bin()
            .args(["emvs", "--engine", engine])
            .args(extra)
            .arg("--load-packets")
            .arg(&small)
            .arg("--dump-dsi")
            .arg(d.join(format!("{engine}.npy")))
            .arg("--dump-packets")
            .arg(d.join(format!("{engine}_packets.txt")))
            .arg("--out")
            .arg(&out));
        out
    };
    let q = replay("quantized", &[]);
    let v = replay("verilator", &["--bench-seed", "5", "--idle", "0.2", "--stall", "0.3"]);
    let read = |p: PathBuf| std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    for f in FILES {
        assert!(read(q.join(f)) == read(v.join(f)), "{f} differs");
    }
    assert!(read(d.join("quantized.npy")) == read(d.join("verilator.npy")), "the DSI dumps differ");
    assert!(read(d.join("quantized_packets.txt")) == read(d.join("verilator_packets.txt")), "the packet dumps differ");
    let json = |p: PathBuf| -> serde_json::Value { serde_json::from_slice(&read(p)).unwrap() };
    let (sq, sv) = (json(q.join("stats.json")), json(v.join("stats.json")));
    assert_eq!(sv["engine"], "verilator");
    assert_eq!(sq["quantized"], sv["quantized"], "the counters differ");
    assert!(sq.get("hardware").is_none());
    let hw = &sv["hardware"];
    for k in ["cycles_total", "votes_per_cycle", "clock_mhz", "events_per_second"] {
        assert!(hw[k].is_number(), "hardware.{k}: {hw}");
    }
    for k in ["cycles_per_packet", "cp_cycles_per_packet", "pp_cycles_per_packet"] {
        assert!(hw[k]["mean"].is_number() && hw[k]["max"].is_u64(), "hardware.{k}: {hw}");
    }
    assert_eq!(hw["clock_mhz"], 130.0);
    assert!(hw["cycles_total"].as_u64().unwrap() > 0);
    eprintln!("hardware: {hw}");
}

#[test]
fn the_hardware_engines_options_are_checked() {
    let d = tmp("emvs_eventor_options");
    let p = d.join("none.txt");
    std::fs::write(&p, "").unwrap();
    let base = |engine: &str| {
        let mut c = bin();
        c.args(["emvs", "--engine", engine]).arg("--load-packets").arg(&p).arg("--out").arg(d.join("out"));
        c
    };
    refused(base("sim").args(["--voting", "bilinear"]), "--engine sim votes nearest only");
    refused(base("verilator").args(["--voting", "bilinear"]), "--engine verilator votes nearest only");
    refused(base("quantized").args(["--idle", "0.1"]), "--idle is an option of --engine sim and --engine verilator");
    refused(base("sim").args(["--stall", "1.0"]), "--stall 1: a probability must be in [0, 1)");
    refused(base("sim").args(["--pe-count", "33"]), "eventor.pe_count");
    for flag in ["--dram-seed", "--dram-extra-latency"] {
        refused(base("quantized").args([flag, "3"]), &format!("{flag} is an option of --engine sim and --engine verilator"));
    }
    refused(base("quantized").args(["--dram-stall", "0.1"]), "--dram-stall is an option of --engine sim and --engine verilator");
    refused(base("sim").args(["--dram-stall", "1"]), "--dram-stall 1: a probability must be in [0, 1)");
    refused(base("verilator").args(["--dram-stall=-0.5"]), "--dram-stall -0.5: a probability must be in [0, 1)");
    refused(base("sim").args(["--dram-extra-latency", "1000001"]), "--dram-extra-latency 1000001: the extra latency must be 0 to 1000000 cycles");
    // not a number: clap's usage error (exit code 2), naming the flag
    for (flag, v) in [("--dram-extra-latency", "-1"), ("--dram-seed", "x"), ("--dram-stall", "often")] {
        let o = base("sim").arg(format!("{flag}={v}")).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {v}: {err}");
        assert!(err.contains(flag) && !err.contains("panicked"), "{flag} {v}: {err}");
    }
    assert!(!d.join("out").exists());
}

#[test]
fn a_tiny_replay_on_sim_writes_the_dram_model_beside_the_figures() {
    use slamhdl_emvs::quantized::QuantizedPacket;
    let d = tmp("emvs_eventor_dram_model");
    let cfg = d.join("cfg.toml");
    std::fs::write(&cfg, "[emvs]\ndim_x = 16\ndim_y = 12\ndim_z = 8\npacket_size = 16\npose_index = 8\n").unwrap();
    // H = identity, phi_z = (1, z / 32, 0) in sQ11.21, events at integer pixels in sQ9.7
    let one = 1 << 21;
    let packet = QuantizedPacket {
        h: [one, 0, 0, 0, one, 0, 0, 0, one],
        h_scale_exp: 0,
        phi: (0..8).map(|z| Some([one, z << 16, 0])).collect(),
        events: [(3, 4), (5, 6), (3, 4), (7, 2), (10, 10), (1, 1)].iter().map(|&(x, y)| (x * 128, y * 128)).collect(),
    };
    let f = PacketsFile {
        shape: slamhdl_emvs::DsiShape { dim_x: 16, dim_y: 12, dim_z: 8 },
        kv_f: 10.0,
        spacing: slamhdl_emvs::Spacing::Inverse,
        min_depth: 0.5,
        max_depth: 5.0,
        reference_time: 0.0,
        packets: vec![packet.clone(), packet],
    };
    let packets = d.join("p.txt");
    std::fs::write(&packets, write_packets(&f)).unwrap();
    let emvs = |engine: &str, out: &str, extra: &[&str]| {
        let mut c = bin();
        c.args(["emvs", "--engine", engine, "--config"]).arg(&cfg).arg("--load-packets").arg(&packets);
        run(c.args(extra).arg("--out").arg(d.join(out)));
    };
    emvs("quantized", "q", &[]);
    emvs("sim", "s", &["--dram-seed", "3", "--dram-extra-latency", "5", "--dram-stall", "0.1"]);
    for f in FILES {
        assert_eq!(std::fs::read(d.join("q").join(f)).unwrap(), std::fs::read(d.join("s").join(f)).unwrap(), "{f}");
    }
    let stats: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("s/stats.json")).unwrap()).unwrap();
    let hw = &stats["hardware"];
    for k in ["votes_per_slot", "slots_used", "dram_bytes_read", "dram_bytes_written", "keyframe_cycles", "initial_clear_cycles", "flush_cycles"] {
        assert!(hw[k].is_number(), "hardware.{k}: {hw}");
    }
    let m = &hw["dram_model"];
    let u = |k: &str| m[k].as_u64();
    assert_eq!((u("ports"), u("read_latency"), u("block_bytes"), u("slots_per_cycle")), (Some(4), Some(40), Some(32), Some(1)), "{m}");
    assert_eq!((u("max_outstanding_reads"), u("max_outstanding_writes")), (Some(8), Some(8)), "{m}");
    assert_eq!((u("seed"), u("extra_latency"), m["stall"].as_f64()), (Some(3), Some(5), Some(0.1)), "{m}");
    // the quantized engine has no hardware object
    let q: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("q/stats.json")).unwrap()).unwrap();
    assert!(q.get("hardware").is_none(), "{q}");
}
