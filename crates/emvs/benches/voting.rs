//! Voting throughput of the `float` engine (nearest and bilinear voting)
//! and of the `quantized` engine (nearest, integers): events per second of
//! geometry plus back-projection and voting (the `seconds` of `stats.json`;
//! for the quantized engine that includes quantizing each packet's `H`,
//! `phi` and events), on one thread and on all threads.
//!
//! `cargo bench -p slamhdl-emvs --bench voting [-- SCENE.toml] [--runs N]`
//!
//! The dataset is the shipped scene `configs/scenes/three_planes.toml`
//! (simulated once, ~330 k events), or the scene given. Each configuration
//! runs `N` times (default 7) after one warm-up run; the best and the
//! median are printed, with the EMVS paper's single-core figure
//! (1.2 M events/s) and the Eventor slides' i5-7300HQ figure (1.76 M events/s)
//! for comparison. The best run is the least disturbed by other load.

use std::path::PathBuf;
use std::time::Instant;

use slamhdl_emvs::config::{EmvsConfig, Voting};
use slamhdl_emvs::quantized::{quantize_packets, quantize_rect, quantized_dsi};
use slamhdl_emvs::reconstruct::{float_dsi, prepare_packets, thread_count, Camera, DsiSetup};
use slamhdl_events::{make_packets, PacketOptions, Trajectory};

/// CPU seconds of the calling thread (user + system) from
/// `/proc/thread-self/stat` (Linux, 100 ticks per second), if available.
fn thread_cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    // fields after the parenthesised command name: state is field 3, utime 14, stime 15
    let rest = &s[s.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ut: f64 = f.get(11)?.parse().ok()?;
    let st: f64 = f.get(12)?.parse().ok()?;
    Some((ut + st) / 100.0)
}

fn main() {
    let mut scene_path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/scenes/three_planes.toml"));
    let mut runs = 7usize;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--bench" => {}
            "--runs" => runs = args.next().and_then(|v| v.parse().ok()).unwrap_or(runs).max(1),
            s if s.ends_with(".toml") => scene_path = PathBuf::from(s),
            _ => {}
        }
    }
    let scene = match slamhdl_events::scene::Scene::from_file(&scene_path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let sim = slamhdl_events::scene::simulate(&scene);
    let traj = match Trajectory::new(sim.trajectory.clone()) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let cfg = EmvsConfig::default();
    let cam = Camera::from_calib(&sim.calib);
    let (packets, _) = make_packets(
        &sim.events,
        &traj,
        &PacketOptions { size: cfg.packet_size, pose_index: cfg.pose_index, window: None },
    );
    let setup = DsiSetup::new(&cfg, cam.fx());
    let t_w_rv = traj.pose_at(traj.mid_time()).unwrap_or_else(nalgebra::Isometry3::identity);
    let events: usize = packets.iter().map(|p| p.events.len()).sum();
    let all = thread_count(0);
    println!(
        "scene {}: {events} events in {} packets, DSI {}x{}x{}; {} hardware threads",
        sim.name,
        packets.len(),
        setup.shape.dim_x,
        setup.shape.dim_y,
        setup.shape.dim_z,
        all
    );
    println!(
        "{:<18} {:>7} {:>11} {:>11} {:>11} {:>8} {:>8}",
        "engine", "threads", "best Mev/s", "median", "cpu Mev/s", "x 1.2M", "x 1.76M"
    );
    let mut thread_list = vec![1];
    if all > 1 {
        thread_list.push(all);
    }
    let lut_q = quantize_rect(&cam.rect);
    // None = the quantized engine
    for engine in [Some(Voting::Nearest), Some(Voting::Bilinear), None] {
        for &threads in &thread_list {
            let mut rates = Vec::new();
            let mut cpu_total = 0.0;
            for run in 0..=runs {
                let c0 = thread_cpu_seconds();
                let t0 = Instant::now();
                let (prepared, _) = prepare_packets(&setup, &cam, &t_w_rv, &packets);
                match engine {
                    Some(voting) => {
                        let (dsi, _) = float_dsi(&setup, &cam, &prepared, voting, threads, &|_| {});
                        std::hint::black_box(dsi.data()[0]);
                    }
                    None => {
                        let (qp, _, _, _) = quantize_packets(&lut_q, cam.width, cam.height, &prepared);
                        let dsi = quantized_dsi(setup.shape, &qp, threads, &|_| {}).map(|r| r.0);
                        std::hint::black_box(dsi.map(|d| d.data()[0]).unwrap_or(0));
                    }
                }
                let s = t0.elapsed().as_secs_f64();
                let c1 = thread_cpu_seconds();
                if run > 0 {
                    rates.push(events as f64 / s / 1e6);
                    if let (Some(a), Some(b)) = (c0, c1) {
                        cpu_total += b - a;
                    }
                }
            }
            rates.sort_by(f64::total_cmp);
            let best = rates[rates.len() - 1];
            let median = rates[rates.len() / 2];
            // CPU time of this thread: meaningful for one thread only (the
            // work runs on the calling thread), and immune to other load.
            let cpu = if threads == 1 && cpu_total > 0.0 {
                format!("{:.2}", (events * runs) as f64 / cpu_total / 1e6)
            } else {
                "-".to_string()
            };
            let name = match engine {
                Some(v) => format!("float {}", v.as_str()),
                None => "quantized nearest".to_string(),
            };
            println!(
                "{:<18} {:>7} {:>11.2} {:>11.2} {:>11} {:>8.2} {:>8.2}",
                name,
                threads,
                best,
                median,
                cpu,
                best / 1.2,
                best / 1.76
            );
        }
    }
}
