//! The float engine end to end: block voting equals the per-event rules,
//! thread-count determinism, a simulated single-plane scene reconstructed to
//! AbsRel < 5%, poses exact at their samples, and the CLI on good and bad
//! inputs (clear errors or counted skips, never a panic).

use std::path::Path;

mod common;
use common::{dataset, plane_sim, small_cfg, small_config_file, Rng};

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use slamhdl_emvs::cli::{run, EmvsArgs, Engine, VotingArg};
use slamhdl_emvs::config::{EmvsConfig, Voting};
use slamhdl_emvs::dsi::{vote_bilinear, vote_nearest};
use slamhdl_emvs::output::{abs_rel, read_png_gray16};
use slamhdl_emvs::reconstruct::{
    float_dsi, floor_small, prepare_packets, reconstruct_float, Progress, vote_plane_bilinear, vote_plane_nearest, Camera,
    DsiSetup,
};
use slamhdl_events::{make_packets, Calib, Event, PacketOptions, PoseSample, Trajectory};

#[test]
fn floor_small_is_floor() {
    let mut r = Rng(7);
    let mut vals = vec![0.0f32, 0.5, 1.0, 1.5, 2.5, 239.5, 239.99998, 8_388_607.0, 8_388_606.5, 1e-30, 0.49999997];
    for _ in 0..100_000 {
        vals.push((r.unit() * 5000.0) as f32);
        vals.push((r.next() % 4000) as f32 * 0.5);
    }
    for v in vals {
        assert_eq!(floor_small(v), v.floor(), "{v}");
    }
}

#[test]
fn block_voting_equals_per_event_voting() {
    let (w, h) = (37usize, 23usize);
    let mut r = Rng(99);
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for i in 0..3000 {
        let (x, y) = match i % 10 {
            0 => (f32::NAN, 3.0),
            1 => ((r.next() % 80) as f32 * 0.5 - 2.0, (r.next() % 50) as f32 * 0.5 - 2.0), // exact halves
            2 => (f32::INFINITY, f32::NEG_INFINITY),
            _ => ((r.unit() * 45.0 - 4.0) as f32, (r.unit() * 30.0 - 4.0) as f32),
        };
        xs.push(x);
        ys.push(y);
    }
    for &(a, bx, by) in &[(1.0f32, 0.0f32, 0.0f32), (0.93, 1.7, -0.6), (1.21, -3.3, 2.25)] {
        let mut p1 = vec![0f32; w * h];
        let mut p2 = vec![0f32; w * h];
        vote_plane_nearest(&mut p1, w, h, &xs, &ys, a, bx, by);
        for (&x0, &y0) in xs.iter().zip(&ys) {
            vote_nearest(&mut p2, w, h, a * x0 + bx, a * y0 + by);
        }
        assert_eq!(p1, p2, "nearest");
        assert!(p1.iter().sum::<f32>() > 1000.0);
        let mut q1 = vec![0f32; w * h];
        let mut q2 = vec![0f32; w * h];
        vote_plane_bilinear(&mut q1, w, h, &xs, &ys, a, bx, by);
        for (&x0, &y0) in xs.iter().zip(&ys) {
            vote_bilinear(&mut q2, w, h, a * x0 + bx, a * y0 + by);
        }
        assert_eq!(q1.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), q2.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), "bilinear");
    }
}

#[test]
fn simulated_plane_is_reconstructed_within_5_percent() {
    let sim = plane_sim();
    assert!(sim.events.len() > 20_000, "{} events", sim.events.len());
    let traj = Trajectory::new(sim.trajectory.clone()).unwrap();
    let cam = Camera::from_calib(&sim.calib);
    for voting in [Voting::Bilinear, Voting::Nearest] {
        let cfg = small_cfg();
        let rec = reconstruct_float(&cfg, voting, 1, &cam, &traj, &sim.events, Progress::none()).unwrap();
        let view = &rec.views[0];
        assert_eq!(rec.skipped.outside_trajectory, 0);
        assert!(rec.skipped.partial_packet < 1024);
        let (a, n) = abs_rel(&view.detection.depth, &sim.depth_gt);
        let a = a.unwrap();
        eprintln!("{voting}: AbsRel {:.3}% over {n} pixels, {} points", a * 100.0, view.points.len());
        assert!(n > 300, "{voting}: only {n} pixels");
        // Nearest voting is noisier (Eventor: "slightly higher reconstruction error").
        let bound = if voting == Voting::Bilinear { 0.05 } else { 0.10 };
        assert!(a < bound, "{voting}: AbsRel {a}");
        // the point cloud is in the reference frame: z near 1.5 m
        let mz = view.points.iter().map(|p| p[2]).sum::<f64>() / view.points.len() as f64;
        assert!((mz - 1.5).abs() < 0.05, "mean z {mz}");
    }
}

#[test]
fn dsi_is_identical_for_any_thread_count() {
    let sim = plane_sim();
    let traj = Trajectory::new(sim.trajectory.clone()).unwrap();
    let cam = Camera::from_calib(&sim.calib);
    let cfg = EmvsConfig { dim_z: 40, ..small_cfg() };
    let setup = DsiSetup::new(&cfg, cam.fx());
    let (packets, _) = make_packets(&sim.events, &traj, &PacketOptions { size: 1024, pose_index: 512, window: None });
    let t_w_rv = traj.pose_at(traj.mid_time()).unwrap();
    let (prepared, stats) = prepare_packets(&setup, &cam, &t_w_rv, &packets);
    assert_eq!(stats.packets as usize, packets.len());
    for voting in [Voting::Nearest, Voting::Bilinear] {
        let bits = |t: usize| {
            let (d, _) = float_dsi(&setup, &cam, &prepared, voting, t, &|_| {});
            d.data().iter().map(|v| v.to_bits()).collect::<Vec<u32>>()
        };
        let one = bits(1);
        assert!(one.iter().any(|&b| b != 0));
        assert_eq!(bits(2), one, "{voting} 2 threads");
        assert_eq!(bits(3), one, "{voting} 3 threads");
        assert_eq!(bits(7), one, "{voting} 7 threads");
    }
}

#[test]
fn packet_poses_are_exact_at_trajectory_samples() {
    // Samples every 0.1 s; events whose packet pose time falls on a sample
    // get exactly that sample's pose.
    let samples: Vec<PoseSample> = (0..6)
        .map(|i| {
            let t = i as f64 * 0.1;
            let iso = Isometry3::from_parts(
                Translation3::new(0.1 * i as f64, -0.02 * i as f64, 0.01 * (i * i) as f64),
                UnitQuaternion::from_euler_angles(0.01 * i as f64, 0.03 * i as f64, -0.02 * i as f64),
            );
            PoseSample::from_isometry(t, &iso)
        })
        .collect();
    let traj = Trajectory::new(samples.clone()).unwrap();
    for s in &samples {
        let p = traj.pose_at(s.t).unwrap();
        assert_eq!(p, s.isometry(), "t = {}", s.t);
    }
    // packets of 4 events whose event 2 is at t = 0.2 exactly
    let events: Vec<Event> = [0.18, 0.19, 0.2, 0.21].iter().map(|&t| Event { t, x: 1, y: 1, polarity: true }).collect();
    let (packets, skipped) = make_packets(&events, &traj, &PacketOptions { size: 4, pose_index: 2, window: None });
    assert_eq!(skipped.total(), 0);
    assert_eq!(packets[0].pose_time, 0.2);
    assert_eq!(packets[0].t_w_c, samples[2].isometry());
    // the reference view at the middle of the span (0.25) is interpolated on SE(3)
    let mid = traj.pose_at(traj.mid_time()).unwrap();
    let want = slamhdl_events::interpolate_se3(&samples[2].isometry(), &samples[3].isometry(), 0.5);
    assert!((mid.translation.vector - want.translation.vector).norm() < 1e-12);
    assert!(mid.rotation.angle_to(&want.rotation) < 1e-12);
}

#[test]
fn degenerate_packets_are_counted_not_fatal() {
    // The event camera's centre on the plane Z = z0 of the reference view.
    let cfg = EmvsConfig { dim_x: 20, dim_y: 20, dim_z: 4, ..EmvsConfig::default() };
    let cam = Camera::from_calib(&Calib::pinhole(20.0, 20.0, 10.0, 10.0, 20, 20));
    let setup = DsiSetup::new(&cfg, cam.fx());
    let z0 = setup.depths[0];
    let ev = vec![Event { t: 0.0, x: 3, y: 4, polarity: true }; 8];
    let p_bad = slamhdl_events::Packet { events: ev.clone(), pose_time: 0.0, t_w_c: Isometry3::translation(0.0, 0.0, z0) };
    let p_ok = slamhdl_events::Packet { events: ev, pose_time: 0.0, t_w_c: Isometry3::translation(0.1, 0.0, 0.0) };
    let packets = vec![p_bad, p_ok];
    let (prep, stats) = prepare_packets(&setup, &cam, &Isometry3::identity(), &packets);
    assert_eq!((prep.len(), stats.degenerate_packets, stats.degenerate_events), (1, 1, 8));
    let (dsi, outside) = float_dsi(&setup, &cam, &prep, Voting::Nearest, 2, &|_| {});
    assert_eq!(outside, 0);
    assert_eq!(dsi.data().iter().sum::<f32>(), 8.0 * 4.0);
}

// ---------------------------------------------------------------------------
// The CLI.

fn args(dir: &Path, out: &Path) -> EmvsArgs {
    EmvsArgs {
        events: Some(dir.join("events.txt")),
        poses: Some(dir.join("groundtruth.txt")),
        calib: Some(dir.join("calib.txt")),
        config: Some(small_config_file(out.parent().unwrap())),
        engine: Engine::Float,
        voting: Some(VotingArg::Nearest),
        depth_gt: Some(dir.join("depth_gt.png")),
        dump_dsi: None,
        dump_packets: None,
        load_packets: None,
        threads: 2,
        pe_count: None,
        bench_seed: None,
        idle: None,
        stall: None,
        dram_seed: None,
        dram_extra_latency: None,
        dram_stall: None,
        out: out.to_path_buf(),
    }
}

#[test]
fn cli_writes_every_output() {
    let data = dataset();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut a = args(data, &out);
    a.dump_dsi = Some(tmp.path().join("dsi.npy"));
    run(&a, false).unwrap();
    for f in ["depth.png", "depth_colored.png", "confidence.png", "mask.png", "points.ply", "stats.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("stats.json")).unwrap()).unwrap();
    let n_events = plane_sim().events.len() as u64;
    let used = stats["events_used"].as_u64().unwrap();
    let sk = &stats["skipped"];
    let skipped: u64 = ["outside_trajectory", "outside_window", "partial_packet", "degenerate_packet", "outside_sensor"]
        .iter()
        .map(|k| sk[k].as_u64().unwrap())
        .sum();
    assert_eq!(used + skipped, n_events);
    assert_eq!(stats["packets"].as_u64().unwrap() * 1024, used);
    assert!(stats["events_per_second"].as_f64().unwrap() > 0.0);
    assert!(stats["abs_rel"].as_f64().unwrap() < 0.10); // nearest
    assert!(stats["abs_rel_pixels"].as_u64().unwrap() > 300);
    let (w, h, d) = read_png_gray16(&out.join("depth.png")).unwrap();
    assert_eq!((w, h), (120, 90));
    assert_eq!(d.iter().filter(|&&v| v > 0).count() as u64, stats["masked_pixels"].as_u64().unwrap());
    let npy = std::fs::read(tmp.path().join("dsi.npy")).unwrap();
    assert_eq!(npy.len(), 128 + 120 * 90 * 100 * 4);
    let ply = std::fs::read_to_string(out.join("points.ply")).unwrap();
    assert!(ply.contains(&format!("element vertex {}\n", stats["points"].as_u64().unwrap())));

    // Same inputs, other thread count: identical files except timings.
    let out1 = tmp.path().join("out1");
    let mut a1 = args(data, &out1);
    a1.threads = 1;
    run(&a1, false).unwrap();
    for f in ["depth.png", "depth_colored.png", "confidence.png", "mask.png", "points.ply"] {
        assert_eq!(std::fs::read(out.join(f)).unwrap(), std::fs::read(out1.join(f)).unwrap(), "{f}");
    }
}

#[test]
fn cli_bad_inputs_are_clear_errors() {
    let data = dataset();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let write = |name: &str, text: &str| {
        let p = tmp.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let check = |a: EmvsArgs, want: &[&str]| {
        let e = run(&a, false).unwrap_err();
        for w in want {
            assert!(e.contains(w), "{e:?} does not contain {w:?}");
        }
        assert!(!out.exists(), "no output on error");
    };

    let mut a = args(data, &out);
    a.events = Some(tmp.path().join("missing.txt"));
    check(a, &["missing.txt"]);

    let mut a = args(data, &out);
    a.events = Some(write("bad_events.txt", "0.1 3 4 1\n0.2 x 4 1\n"));
    check(a, &["bad_events.txt:2"]);

    let mut a = args(data, &out);
    a.events = Some(write("outside.txt", "0.1 3 4 1\n0.2 500 4 1\n"));
    check(a, &["outside.txt:2"]);

    let mut a = args(data, &out);
    a.poses = Some(write("bad_poses.txt", "0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 0\n"));
    check(a, &["bad_poses.txt:2"]);

    let mut a = args(data, &out);
    a.calib = Some(write("bad_calib.txt", "100 100 60\n"));
    check(a, &["bad_calib.txt"]);

    let mut a = args(data, &out);
    a.config = Some(write("bad.toml", "[emvs]\ndim_z = 300\nvotng = 1\n"));
    check(a, &["bad.toml:2:9: field `emvs.dim_z` = 300 is out of range (allowed 1..=256)", "bad.toml:3:1: unknown field `emvs.votng`"]);

    let mut a = args(data, &out);
    a.depth_gt = Some(write("gt.png", "not a png"));
    check(a, &["gt.png: not a PNG"]);

    let mut a = args(data, &out);
    a.config = None; // 240 x 180 DSI, but the ground truth is 120 x 90
    check(a, &["is 120 x 90, but the DSI is 240 x 180"]);

    // all events before the trajectory: counted, then a clear error
    let mut a = args(data, &out);
    a.events = Some(write("early.txt", &(0..3000).map(|i| format!("{} 3 4 1\n", -1.0 + i as f64 * 1e-4)).collect::<String>()));
    check(a, &["no complete packet of 1024 events with a pose", "3000 outside the trajectory"]);

    // the output path is a file
    let file_out = write("a_file", "x");
    let a = args(data, &file_out);
    let e = run(&a, false).unwrap_err();
    assert!(e.contains("a_file"), "{e}");
}

#[test]
fn cli_counts_skips_of_a_time_window() {
    let data = dataset();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let cfg = tmp.path().join("win.toml");
    std::fs::write(&cfg, "[emvs]\ndim_x = 120\ndim_y = 90\ndim_z = 20\ntime_start = 0.1\ntime_end = 0.4\n").unwrap();
    let mut a = args(data, &out);
    a.config = Some(cfg);
    a.depth_gt = None;
    run(&a, false).unwrap();
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("stats.json")).unwrap()).unwrap();
    assert!(stats["skipped"]["outside_window"].as_u64().unwrap() > 1000);
    assert!(stats.get("abs_rel").is_none());
}

#[test]
fn shipped_config_is_the_default() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/eventor_davis.toml");
    assert_eq!(EmvsConfig::from_file(&p).unwrap(), EmvsConfig::default());
}

#[test]
fn keyviews_by_distance() {
    let ev = vec![Event { t: 0.0, x: 0, y: 0, polarity: true }];
    let packets: Vec<slamhdl_events::Packet> = [0.0, 0.1, 0.25, 0.31, 0.5, 0.62, 0.9]
        .iter()
        .map(|&x| slamhdl_events::Packet { events: ev.clone(), pose_time: x, t_w_c: Isometry3::translation(x, 0.0, 0.0) })
        .collect();
    // a new key view when more than 0.3 m from the current one
    assert_eq!(slamhdl_emvs::reconstruct::keyview_segments(&packets, 0.3), vec![0..3, 3..5, 5..7]);
    assert_eq!(slamhdl_emvs::reconstruct::keyview_segments(&packets, 0.2), vec![0..2, 2..4, 4..6, 6..7]);
    assert_eq!(slamhdl_emvs::reconstruct::keyview_segments(&packets[..0], 0.2), vec![]);

    let data = dataset();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let cfg = tmp.path().join("kv.toml");
    std::fs::write(&cfg, "[emvs]\ndim_x = 120\ndim_y = 90\ndim_z = 50\nreference = \"keyviews\"\nkeyview_distance = 0.25\n").unwrap();
    let mut a = args(data, &out);
    a.config = Some(cfg);
    let e = run(&a, false).unwrap_err();
    assert!(e.contains("--depth-gt is the depth of the middle reference view"), "{e}");
    a.depth_gt = None;
    run(&a, false).unwrap();
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("stats.json")).unwrap()).unwrap();
    let n = stats["reference_times"].as_array().unwrap().len();
    assert!(n >= 2, "{n} key views");
    for i in 0..n {
        assert!(out.join(format!("keyviews/{i:03}/depth.png")).is_file());
    }
    assert!(out.join("depth.png").is_file() && out.join("points_world.ply").is_file());
    assert_eq!(stats["events_used"].as_u64().unwrap(), stats["packets"].as_u64().unwrap() * 1024);
}
