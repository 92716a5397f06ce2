//! The quantized engine end to end: its canonical coordinates against the
//! float ones (the bound of docs/eventor-quantization.md), the plane scene
//! against float-nearest, the DSI identical across runs, thread counts and
//! between a debug build of `slamhdl` and this (release) test, the packets
//! file round trip, counters and CLI errors.

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion};
use slamhdl_emvs::cli::{run, EmvsArgs, Engine, VotingArg};
use slamhdl_emvs::config::{EmvsConfig, Voting};
use slamhdl_emvs::dsi::DsiShape;
use slamhdl_emvs::geometry::{depth_planes, packet_geometry, VirtualCamera};
use slamhdl_emvs::output::abs_rel;
use slamhdl_emvs::quantized_views::reconstruct_quantized;
use slamhdl_emvs::quantized::{
    canonical, ldexp, quantize_coord, quantize_h, quantize_packets, quantize_rect, quantized_dsi,
    Drop,
};
use slamhdl_emvs::reconstruct::{prepare_packets, reconstruct_float, Camera, DsiSetup, Progress};
use slamhdl_emvs::Spacing;
use slamhdl_events::{make_packets, Calib, Event, PacketOptions, Trajectory};

mod common;
use common::{dataset, distorted_dataset, distorted_plane_sim, plane_sim, small_cfg, small_config_file, Rng};

/// The documented bound on `|X0_q - X0|` (pixels) for one coordinate:
/// `2^-8` (the division's rounding) + the event rounding propagated through
/// `H` + the `H` rounding. `hs` is the scaled float `H' = 2^k H`, `(u, v)`
/// the float rectified event, `(xq, yq)` its `sQ9.7` values, `row` 0 for
/// `X0`, 1 for `Y0`. Returns `(X0 float, bound)`.
fn bound(hs: &Matrix3<f64>, u: f64, v: f64, xq: f64, yq: f64, row: usize) -> (f64, f64) {
    let p = |r: usize, x: f64, y: f64| hs[(r, 0)] * x + hs[(r, 1)] * y + hs[(r, 2)];
    let x0 = p(row, u, v) / p(2, u, v);
    let p2q = p(2, xq, yq);
    // event rounding: |xq - u|, |yq - v| <= 2^-8, exactly through the projective map
    let e_ev = ((hs[(row, 0)] - x0 * hs[(2, 0)]).abs() + (hs[(row, 1)] - x0 * hs[(2, 1)]).abs()) * ldexp(1.0, -8) / p2q;
    // H rounding: each entry within 2^-22
    let s = ldexp(1.0, -22) * (xq.abs() + yq.abs() + 1.0);
    let x0q = p(row, xq, yq) / p2q;
    let e_h = s * (1.0 + x0q.abs()) / (p2q - s);
    (x0, ldexp(1.0, -8) + e_ev + e_h)
}

#[test]
fn quantized_canonical_is_within_the_documented_bound_of_the_float() {
    // Property test over random packet geometries (random K != Kv, random
    // poses around the reference view, random planes) and random rectified
    // events, with exact ties of the event rounding mixed in.
    let mut r = Rng(2024);
    let (mut inside, mut out_of_range, mut max_steps) = (0u64, 0u64, 0.0f64);
    for case in 0..3000 {
        let fx = 150.0 + 150.0 * r.unit();
        let k = Matrix3::new(fx, 0.0, 100.0 + 40.0 * r.unit(), 0.0, fx * (0.98 + 0.04 * r.unit()), 70.0 + 40.0 * r.unit(), 0.0, 0.0, 1.0);
        let kv = VirtualCamera::new(fx * (0.9 + 0.2 * r.unit()), 240, 180);
        let s = if case % 10 == 0 { 1.5 } else { 0.4 };
        let c = [s * (r.unit() - 0.5), s * (r.unit() - 0.5), s * (r.unit() - 0.5)];
        let rot = UnitQuaternion::from_euler_angles(0.2 * (r.unit() - 0.5), 0.2 * (r.unit() - 0.5), 0.3 * (r.unit() - 0.5));
        let pose = Isometry3::from_parts(Translation3::new(c[0], c[1], c[2]), rot);
        let depths = depth_planes(0.5, 5.0, 4, Spacing::Inverse);
        let Ok(g) = packet_geometry(&k, &kv, &pose, &depths) else { continue };
        let (hq, kexp) = quantize_h(&g.h).unwrap();
        let hs = g.h.map(|v| ldexp(v, kexp));
        for j in 0..200 {
            let (u, v) = if j % 7 == 0 {
                // exact ties of the sQ9.7 rounding
                ((r.next() % 60000) as f64 / 256.0 - 10.0 + 1.0 / 256.0, (r.next() % 45000) as f64 / 256.0 - 5.0 + 1.0 / 256.0)
            } else {
                (260.0 * r.unit() - 10.0, 190.0 * r.unit() - 5.0)
            };
            let (xq, yq) = (quantize_coord(u).unwrap(), quantize_coord(v).unwrap());
            let (xf, yf) = (f64::from(xq) / 128.0, f64::from(yq) / 128.0);
            let w = hs[(2, 0)] * u + hs[(2, 1)] * v + hs[(2, 2)];
            let (x0, bx) = bound(&hs, u, v, xf, yf, 0);
            let (y0, by) = bound(&hs, u, v, xf, yf, 1);
            match canonical(&hq, xq, yq) {
                Ok((a, b)) => {
                    let (dx, dy) = ((f64::from(a) / 128.0 - x0).abs(), (f64::from(b) / 128.0 - y0).abs());
                    // 1e-9: the f64 evaluation of the float reference itself
                    assert!(dx <= bx + 1e-9 && dy <= by + 1e-9, "case {case}: ({u}, {v}) -> ({a}, {b}) vs ({x0}, {y0}), bounds {bx} {by}");
                    max_steps = max_steps.max(dx.max(dy) * 128.0);
                    inside += 1;
                }
                Err(Drop::CanonicalOutOfRange) => {
                    // the exact rational is outside (-256.0039, 255.9961), so the float is near or beyond
                    let lim = |v: f64, b: f64| v >= 255.99609375 - b - 1e-9 || v <= -256.00390625 + b + 1e-9;
                    assert!(lim(x0, bx) || lim(y0, by), "case {case}: ({x0}, {y0}) dropped");
                    out_of_range += 1;
                }
                Err(Drop::NonPositiveW) => assert!(w <= 1e-9 * hs[(2, 2)].abs().max(1.0), "case {case}: w = {w}"),
            }
        }
    }
    eprintln!("{inside} in range, {out_of_range} out of range, largest error {max_steps:.3} sQ9.7 steps");
    assert!(inside > 300_000 && out_of_range > 1000, "{inside} {out_of_range}");
}

fn setup_plane(cfg: &EmvsConfig) -> (Camera, Trajectory, DsiSetup, Vec<slamhdl_events::Packet>, Isometry3<f64>) {
    let sim = plane_sim();
    let traj = Trajectory::new(sim.trajectory.clone()).unwrap();
    let cam = Camera::from_calib(&sim.calib);
    let setup = DsiSetup::new(cfg, cam.fx());
    let (packets, _) = make_packets(&sim.events, &traj, &PacketOptions { size: 1024, pose_index: 512, window: None });
    let t_w_rv = traj.pose_at(traj.mid_time()).unwrap();
    (cam, traj, setup, packets, t_w_rv)
}

#[test]
fn quantized_engine_matches_float_nearest_on_the_plane_scene() {
    for (name, sim) in [("plane", plane_sim()), ("distorted plane", distorted_plane_sim())] {
        let cfg = small_cfg();
        let traj = Trajectory::new(sim.trajectory.clone()).unwrap();
        let cam = Camera::from_calib(&sim.calib);
        let f = reconstruct_float(&cfg, Voting::Nearest, 2, &cam, &traj, &sim.events, Progress::none()).unwrap();
        let q = reconstruct_quantized(&cfg, 2, &cam, &traj, &sim.events, Progress::none()).unwrap();
        let (fv, qv) = (&f.views[0], &q.rec.views[0]);
        let (af, nf) = abs_rel(&fv.detection.depth, &sim.depth_gt);
        let (aq, nq) = abs_rel(&qv.detection.depth, &sim.depth_gt);
        let (af, aq) = (af.unwrap(), aq.unwrap());
        let c = q.counts[0];
        eprintln!("{name}: float-nearest {:.3}% ({nf} px), quantized {:.3}% ({nq} px), {c:?}", af * 100.0, aq * 100.0);
        assert!(aq < 0.10 && nq > 300, "{name}: {aq} {nq}");
        // Eventor's criterion. Only on the undistorted plane: on ~500 pixels
        // AbsRel is noisy (with distortion, float-nearest itself moves by
        // 0.5 pp when its table is shifted by 0.001 px; the distorted plane
        // is checked on the DSI below, the shipped scenes in emvs-accuracy.md).
        if name == "plane" {
            assert!((aq - af).abs() < 0.0101, "{name}: quantized {aq} vs float-nearest {af}");
        }
        assert_eq!((c.degenerate_packet, c.plane_overflow, c.nonpositive_w), (0, 0, 0), "{name}");
        let total: u64 = qv.dsi.data().iter().map(|&v| u64::from(v)).sum();
        assert_eq!(total, c.votes);
        // the two DSIs differ only by votes moved across a rounding boundary
        // (and, with distortion, by the few events the quantized engine drops)
        let ftotal: f64 = fv.dsi.data().iter().map(|&v| f64::from(v)).sum();
        let l1: f64 = fv.dsi.data().iter().zip(qv.dsi.data()).map(|(&a, &b)| (f64::from(a) - f64::from(b)).abs()).sum();
        eprintln!("{name}: votes float {ftotal}, quantized {total}; L1 difference {:.3}% of the votes", 100.0 * l1 / ftotal);
        assert!((ftotal - total as f64).abs() < 0.01 * ftotal, "{name}");
        assert!(l1 < 0.05 * ftotal, "{name}: L1 {l1} of {ftotal}");
    }
}

#[test]
fn quantized_dsi_is_identical_across_runs_and_thread_counts() {
    let cfg = EmvsConfig { dim_z: 40, ..small_cfg() };
    let (cam, _, setup, packets, t_w_rv) = setup_plane(&cfg);
    let lut = quantize_rect(&cam.rect);
    let dsi = |threads: usize| {
        let (prepared, _) = prepare_packets(&setup, &cam, &t_w_rv, &packets);
        let (qp, _, _, _) = quantize_packets(&lut, cam.width, cam.height, &prepared);
        quantized_dsi(setup.shape, &qp, threads, &|_| {}).unwrap()
    };
    let (one, c1, u1) = dsi(1);
    assert!(one.data().iter().any(|&v| v > 0));
    for t in [1, 2, 3, 7] {
        let (d, c, u) = dsi(t);
        assert_eq!(d, one, "{t} threads");
        assert_eq!((c, u), (c1, u1), "{t} threads");
    }
}

#[test]
fn rectified_out_of_range_and_degenerate_packets_are_counted() {
    let cfg = EmvsConfig { dim_x: 20, dim_y: 20, dim_z: 4, ..EmvsConfig::default() };
    let mut cam = Camera::from_calib(&Calib::pinhole(20.0, 20.0, 10.0, 10.0, 20, 20));
    // pixel (3, 4) rectifies outside sQ9.7, pixel (5, 4) only in y
    cam.rect[4 * 20 + 3] = [300.0, 4.0];
    cam.rect[4 * 20 + 5] = [5.0, -256.00390625];
    let setup = DsiSetup::new(&cfg, cam.fx());
    let z0 = setup.depths[0];
    let ev = |x: u16| Event { t: 0.0, x, y: 4, polarity: true };
    let events = vec![ev(3), ev(4), ev(5), ev(6)];
    let p_bad = slamhdl_events::Packet { events: events.clone(), pose_time: 0.0, t_w_c: Isometry3::translation(0.0, 0.0, z0) };
    let p_ok = slamhdl_events::Packet { events, pose_time: 0.0, t_w_c: Isometry3::translation(0.1, 0.0, 0.0) };
    let packets = [p_bad, p_ok];
    let (prep, stats) = prepare_packets(&setup, &cam, &Isometry3::identity(), &packets);
    assert_eq!((prep.len(), stats.degenerate_packets), (1, 1));
    let (qp, c, deg_events, outside) = quantize_packets(&quantize_rect(&cam.rect), cam.width, cam.height, &prep);
    assert_eq!((qp.len(), c.rectified_out_of_range, deg_events, outside), (1, 2, 0, 0));
    assert_eq!(qp[0].events, vec![(4 * 128, 4 * 128), (6 * 128, 4 * 128)]);
    // a packet whose H is zero: degenerate at quantization
    let mut zero = prep[0].clone();
    zero.geometry.h = Matrix3::zeros();
    let (qp, c, deg_events, _) = quantize_packets(&quantize_rect(&cam.rect), cam.width, cam.height, &[zero]);
    assert_eq!((qp.len(), c.degenerate_packet, deg_events), (0, 1, 4));
    let (dsi, c, used) = quantized_dsi(setup.shape, &[], 1, &|_| {}).unwrap();
    assert_eq!((dsi.data().iter().filter(|&&v| v > 0).count(), c.votes, used), (0, 0, 0));
    // the engine refuses voxel coordinates beyond 8 bits
    let big = DsiShape { dim_x: 257, dim_y: 20, dim_z: 1 };
    assert!(quantized_dsi(big, &[], 1, &|_| {}).unwrap_err().contains("8-bit"));
}

fn args(dir: &Path, out: &Path) -> EmvsArgs {
    EmvsArgs {
        events: Some(dir.join("events.txt")),
        poses: Some(dir.join("groundtruth.txt")),
        calib: Some(dir.join("calib.txt")),
        config: Some(small_config_file(out.parent().unwrap())),
        engine: Engine::Quantized,
        voting: None,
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

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn cli_quantized_dump_and_load_round_trip() {
    let data = distorted_dataset();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut a = args(data, &out);
    a.dump_dsi = Some(tmp.path().join("dsi.npy"));
    a.dump_packets = Some(tmp.path().join("packets.txt"));
    run(&a, false).unwrap();
    let stats = json(&out.join("stats.json"));
    assert_eq!(stats["engine"], "quantized");
    assert_eq!(stats["voting"], "nearest");
    let sk = &stats["skipped"];
    let keys = ["outside_trajectory", "outside_window", "partial_packet", "degenerate_packet", "outside_sensor", "rectified_out_of_range", "nonpositive_w", "canonical_out_of_range"];
    let skipped: u64 = keys.iter().map(|k| sk[k].as_u64().unwrap()).sum();
    assert_eq!(stats["events_used"].as_u64().unwrap() + skipped, stats["events_read"].as_u64().unwrap());
    let q = &stats["quantized"];
    for k in ["degenerate_packet", "rectified_out_of_range", "plane_overflow", "nonpositive_w", "canonical_out_of_range", "votes", "saturated_voxels"] {
        assert!(q[k].is_u64(), "{k}");
    }
    assert!(stats["abs_rel"].as_f64().unwrap() < 0.10);
    let npy = std::fs::read(tmp.path().join("dsi.npy")).unwrap();
    let header = String::from_utf8_lossy(&npy[10..128]).to_string();
    assert!(header.starts_with("{'descr': '<u2', 'fortran_order': False, 'shape': (100, 90, 120), }"), "{header}");
    assert_eq!(npy.len(), 128 + 120 * 90 * 100 * 2);
    let votes: u64 = npy[128..].chunks(2).map(|c| u64::from(u16::from_le_bytes([c[0], c[1]]))).sum();
    assert_eq!(votes, q["votes"].as_u64().unwrap());
    let text = std::fs::read_to_string(tmp.path().join("packets.txt")).unwrap();
    assert!(text.starts_with("slamhdl-emvs-quantized-packets 1\n"));
    assert_eq!(text.matches("\npacket ").count() as u64, stats["packets"].as_u64().unwrap());

    // replay: no events, poses or calibration; the same DSI and outputs
    let out2 = tmp.path().join("out2");
    let mut b = args(data, &out2);
    (b.events, b.poses, b.calib) = (None, None, None);
    b.load_packets = Some(tmp.path().join("packets.txt"));
    b.dump_dsi = Some(tmp.path().join("dsi2.npy"));
    b.dump_packets = Some(tmp.path().join("packets2.txt"));
    b.threads = 1;
    run(&b, false).unwrap();
    assert!(std::fs::read(tmp.path().join("dsi2.npy")).unwrap() == npy, "replayed DSI differs");
    assert_eq!(std::fs::read_to_string(tmp.path().join("packets2.txt")).unwrap(), text);
    for f in ["depth.png", "depth_colored.png", "confidence.png", "mask.png", "points.ply"] {
        assert!(std::fs::read(out.join(f)).unwrap() == std::fs::read(out2.join(f)).unwrap(), "{f}");
    }
    let s2 = json(&out2.join("stats.json"));
    assert_eq!(s2["abs_rel"], stats["abs_rel"]);
    assert_eq!(s2["quantized"]["votes"], q["votes"]);

    // a second run, other thread count: identical DSI
    let mut c = args(data, &tmp.path().join("out3"));
    c.threads = 1;
    c.dump_dsi = Some(tmp.path().join("dsi3.npy"));
    run(&c, false).unwrap();
    assert!(std::fs::read(tmp.path().join("dsi3.npy")).unwrap() == npy);

    // the undistorted dataset: its rectified coordinates are integers
    let mut d = args(dataset(), &tmp.path().join("out4"));
    d.dump_packets = Some(tmp.path().join("packets4.txt"));
    run(&d, false).unwrap();
    // event lines are `XXXX YYYY`: here every raw value is a multiple of 128,
    // with distortion most are not
    let fractions = |t: &str| {
        let ev: Vec<i16> = t
            .lines()
            .filter(|l| l.len() == 9 && l.as_bytes()[4] == b' ')
            .flat_map(|l| l.split(' ').map(|h| u16::from_str_radix(h, 16).unwrap() as i16).collect::<Vec<_>>())
            .collect();
        assert!(ev.len() > 100_000);
        ev.iter().filter(|&&v| v % 128 != 0).count() as f64 / ev.len() as f64
    };
    assert_eq!(fractions(&std::fs::read_to_string(tmp.path().join("packets4.txt")).unwrap()), 0.0);
    assert!(fractions(&text) > 0.9);
}

#[test]
fn cli_quantized_errors_are_clear() {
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
    a.voting = Some(VotingArg::Bilinear);
    check(a, &["--engine quantized votes nearest only"]);

    let mut a = args(data, &out);
    a.config = Some(write("wide.toml", "[emvs]\ndim_x = 300\n"));
    a.depth_gt = None;
    check(a, &["wide.toml", "8-bit", "at most 256"]);

    let mut a = args(data, &out);
    a.engine = Engine::Float;
    a.dump_packets = Some(tmp.path().join("p.txt"));
    check(a, &["--dump-packets and --load-packets are for --engine quantized"]);

    let mut a = args(data, &out);
    a.load_packets = Some(tmp.path().join("p.txt"));
    check(a, &["--load-packets replaces --events, --poses and --calib"]);

    let mut a = args(data, &out);
    a.events = None;
    check(a, &["--events F is required"]);

    let mut a = args(data, &out);
    (a.events, a.poses, a.calib) = (None, None, None);
    a.load_packets = Some(tmp.path().join("missing.txt"));
    check(a, &["missing.txt: cannot read"]);

    let mut a = args(data, &out);
    (a.events, a.poses, a.calib) = (None, None, None);
    a.load_packets = Some(write("bad.txt", "slamhdl-emvs-quantized-packets 1\ndsi 120 90 100\nkv_f 100\ndepths inverse 0.5 5\nreference_time 0.25\npackets 1\npacket 0 h_scale_exp 9\nh 1 2 3\n"));
    check(a, &["bad.txt:8: expected `h` and 9 fields"]);

    // the config's DSI must match the file's
    let mut a = args(data, &out);
    (a.events, a.poses, a.calib) = (None, None, None);
    a.load_packets = Some(write("dims.txt", "slamhdl-emvs-quantized-packets 1\ndsi 120 90 50\nkv_f 100\ndepths inverse 0.5 5\nreference_time 0.25\npackets 0\nend\n"));
    check(a, &["dims.txt:2: the packets are for a 120 x 90 x 50 DSI, but the config's is 120 x 90 x 100"]);
}

/// The workspace's target directory (this test's `CARGO_TARGET_TMPDIR` is `<target>/tmp`).
fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("target"))
}

#[test]
#[ignore = "builds the whole workspace in the dev profile (minutes); the release profile checks overflows in slamhdl-emvs (Cargo.toml)"]
fn debug_build_gives_the_same_dsi() {
    // Build `slamhdl` in the dev profile (overflow checks on: any overflow
    // panics) in the same target directory, run the quantized engine on the
    // plane dataset, and compare its DSI and packets with this process's
    // (a release build under `cargo test --release`). Then replay this
    // process's packets with the debug binary: the bit-exact part alone.
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| env!("CARGO").to_string());
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let target = target_dir();
    let status = Command::new(&cargo)
        .args(["build", "--quiet", "-p", "slamhdl", "--target-dir"])
        .arg(&target)
        .current_dir(&root)
        .status()
        .expect("cannot run cargo");
    assert!(status.success(), "cargo build -p slamhdl (dev profile) failed");
    let bin = target.join("debug").join(format!("slamhdl{}", std::env::consts::EXE_SUFFIX));
    assert!(bin.is_file(), "{}", bin.display());

    let data = distorted_dataset();
    let tmp = tempfile::tempdir().unwrap();
    let mut a = args(data, &tmp.path().join("here"));
    a.dump_dsi = Some(tmp.path().join("here.npy"));
    a.dump_packets = Some(tmp.path().join("here.txt"));
    run(&a, false).unwrap();

    let cfg = small_config_file(tmp.path());
    let debug = |extra: &[&str], name: &str| {
        let out = Command::new(&bin)
            .arg("emvs")
            .args(extra)
            .args(["--engine", "quantized", "--threads", "2", "--config"])
            .arg(&cfg)
            .arg("--dump-dsi")
            .arg(tmp.path().join(format!("{name}.npy")))
            .arg("--out")
            .arg(tmp.path().join(name))
            .output()
            .expect("cannot run the debug slamhdl");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        std::fs::read(tmp.path().join(format!("{name}.npy"))).unwrap()
    };
    let here = std::fs::read(tmp.path().join("here.npy")).unwrap();
    let ev = data.join("events.txt");
    let po = data.join("groundtruth.txt");
    let ca = data.join("calib.txt");
    let dbg_packets = tmp.path().join("debug.txt");
    let from_data = debug(
        &["--events", ev.to_str().unwrap(), "--poses", po.to_str().unwrap(), "--calib", ca.to_str().unwrap(), "--dump-packets", dbg_packets.to_str().unwrap()],
        "debug",
    );
    assert!(from_data == here, "the debug build's DSI differs from the release build's");
    // the float quantization (same machine) gives the same packets too
    assert!(std::fs::read(&dbg_packets).unwrap() == std::fs::read(tmp.path().join("here.txt")).unwrap(), "packets differ");
    let replayed = debug(&["--load-packets", tmp.path().join("here.txt").to_str().unwrap()], "replay");
    assert!(replayed == here, "the debug replay's DSI differs");
}
