//! The scene parser and the event simulator.

use std::path::{Path, PathBuf};

use slamhdl_events::scene::{simulate, write_dataset, Scene};
use slamhdl_events::*;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A scene file path inside configs/scenes (it need not exist; images are
/// resolved against its directory).
fn scene_path() -> PathBuf {
    repo().join("configs/scenes/test_scene.toml")
}

fn small_scene(motion: &str, planes: &str, extra: &str) -> Scene {
    let text = format!(
        r#"
[scene]
name = "test"
seed = 7

[camera]
width = 64
height = 48
fx = 60.0
fy = 60.0
{extra}

[trajectory]
rate_hz = 500
{motion}

[events]
contrast_threshold = 0.2

[dsi]
width = 60
height = 40

{planes}
"#
    );
    Scene::from_str(&scene_path(), &text).unwrap_or_else(|e| panic!("{e}"))
}

const SLIDE: &str = "kind = \"linear\"\nduration = 0.3\nstart = [-0.05, 0.0, 0.0]\nend = [0.05, 0.0, 0.0]";

const TWO_PLANES: &str = r#"
[[plane]]
point = [0.0, 0.0, 1.7]
normal = [0.0, 0.0, -1.0]
extent = [1.2, 0.8]
image = "../../data/images/brick_512.pgm"

[[plane]]
point = [0.0, 0.0, 3.0]
normal = [0.1, 0.0, -1.0]
extent = [3.0, 2.0]
texture = "noise"
feature_size = 0.2
"#;

#[test]
fn same_seed_same_events() {
    let s = small_scene(SLIDE, TWO_PLANES, "");
    let a = simulate(&s);
    let b = simulate(&s);
    assert!(a.events.len() > 1000, "{}", a.events.len());
    assert_eq!(a.events, b.events);
    assert_eq!(a.depth_gt, b.depth_gt);
    assert_eq!(a.trajectory, b.trajectory);
    // Another seed changes the noise texture, hence the events.
    let s2 = Scene::from_str(&scene_path(), &SceneText::with_seed(SLIDE, TWO_PLANES, 8)).unwrap();
    assert_ne!(simulate(&s2).events, a.events);
}

struct SceneText;
impl SceneText {
    fn with_seed(motion: &str, planes: &str, seed: u64) -> String {
        format!(
            "[scene]\nname = \"test\"\nseed = {seed}\n[camera]\nwidth = 64\nheight = 48\nfx = 60.0\nfy = 60.0\n\
             [trajectory]\nrate_hz = 500\n{motion}\n[events]\ncontrast_threshold = 0.2\n[dsi]\nwidth = 60\nheight = 40\n{planes}\n"
        )
    }
}

#[test]
fn events_are_sorted_and_inside_the_sensor() {
    let s = small_scene(SLIDE, TWO_PLANES, "");
    let out = simulate(&s);
    assert!(out.events.windows(2).all(|w| (w[0].t, w[0].y, w[0].x) <= (w[1].t, w[1].y, w[1].x)));
    assert!(out.events.iter().all(|e| e.x < 64 && e.y < 48 && e.t > 0.0 && e.t <= 0.3));
    let on = out.events.iter().filter(|e| e.polarity).count();
    assert!(on > out.events.len() / 4 && on < out.events.len() * 3 / 4, "{on} of {}", out.events.len());
    assert_eq!(out.stats.events_on as usize, on);
    let tr = Trajectory::new(out.trajectory.clone()).unwrap();
    assert_eq!(tr.time_span(), (0.0, 0.3));
    // Every event has a pose.
    let (_, skipped) = make_packets(&out.events, &tr, &PacketOptions::default());
    assert_eq!(skipped.outside_trajectory, 0);
}

#[test]
fn fronto_parallel_plane_depth_is_exact() {
    let planes = r#"
[[plane]]
point = [0.1, 0.0, 1.7]
normal = [0.0, 0.0, -1.0]
extent = [0.8, 0.6]
texture = "noise"
"#;
    let out = simulate(&small_scene(SLIDE, planes, ""));
    assert_eq!(out.depth_gt.len(), 60 * 40);
    let valid: Vec<u16> = out.depth_gt.iter().copied().filter(|&d| d != 0).collect();
    assert!(valid.len() > 500 && valid.len() < 60 * 40, "{}", valid.len());
    assert!(valid.iter().all(|&d| d == 1700));
    // The plane's edges, seen from the reference pose (x = 0 at t = 0.15):
    // x in [-0.3, 0.5] at z = 1.7 -> columns 30 + 60 x / 1.7.
    let kv = out.kv;
    assert_eq!((kv[(0, 0)], kv[(1, 1)], kv[(0, 2)], kv[(1, 2)]), (60.0, 60.0, 30.0, 20.0));
    let row = 20 * 60;
    for x in 0..60 {
        let xw = (x as f64 - 30.0) / 60.0 * 1.7 + out.t_w_rv.translation.vector.x;
        let inside = (-0.3..=0.5).contains(&(xw - 0.0));
        if (xw + 0.3).abs() > 0.01 && (xw - 0.5).abs() > 0.01 {
            assert_eq!(out.depth_gt[row + x] != 0, inside, "column {x}");
        }
    }
}

#[test]
fn static_camera_produces_no_events() {
    let still = "kind = \"linear\"\nduration = 0.2\nstart = [0.0, 0.0, 0.0]\nend = [0.0, 0.0, 0.0]";
    let out = simulate(&small_scene(still, TWO_PLANES, ""));
    assert!(out.events.is_empty(), "{} events", out.events.len());
    assert!(out.depth_gt.contains(&1700));
}

#[test]
fn noise_and_refractory_options() {
    let s = Scene::from_str(
        &scene_path(),
        &SceneText::with_seed(SLIDE, TWO_PLANES, 7).replace("contrast_threshold = 0.2", "contrast_threshold = 0.2\nnoise_rate_hz = 2.0\nrefractory_s = 0.002\nthreshold_sigma = 0.03"),
    )
    .unwrap();
    let out = simulate(&s);
    assert!(out.stats.noise_events > 0 && out.stats.refractory_suppressed > 0, "{:?}", out.stats);
    assert!(out.events.windows(2).all(|w| w[0].t <= w[1].t));
    assert_eq!(simulate(&s).events, out.events);
}

#[test]
fn distortion_is_applied_to_written_events() {
    let dist = "k1 = -0.3\nk2 = 0.1";
    let s = small_scene(SLIDE, TWO_PLANES, dist);
    let out = simulate(&s);
    assert_eq!(out.calib.dist, [-0.3, 0.1, 0.0, 0.0, 0.0]);
    assert!(!out.events.is_empty());
    assert!(out.events.iter().all(|e| e.x < 64 && e.y < 48));
    // Without distortion the events differ.
    assert_ne!(simulate(&small_scene(SLIDE, TWO_PLANES, "")).events, out.events);
}

#[test]
fn dataset_round_trips_through_the_readers() {
    let arc = "kind = \"arc\"\nduration = 0.2\ncenter = [0.0, 0.0, 2.0]\nradius = 2.0\nstart_deg = -2.0\nend_deg = 2.0";
    let out = simulate(&small_scene(arc, TWO_PLANES, "k1 = -0.1"));
    let dir = std::env::temp_dir().join(format!("slamhdl-events-ds-{}", std::process::id()));
    write_dataset(&out, &dir).unwrap();
    let calib = read_calib(&dir.join("calib.txt"), (1, 1)).unwrap();
    assert_eq!(calib, out.calib);
    let events = read_events(&dir.join("events.txt"), calib.width, calib.height).unwrap();
    assert_eq!(events, out.events);
    let tr = read_trajectory(&dir.join("groundtruth.txt")).unwrap();
    assert_eq!(tr.samples(), &out.trajectory[..]);
    // The arc looks at its centre: SE(3) interpolation of the samples is the motion.
    let mid = tr.pose_at(0.1).unwrap();
    assert!((mid.translation.vector - nalgebra::Vector3::new(0.0, 0.0, 0.0)).norm() < 1e-12, "{}", mid.translation.vector);
    let dec = png::Decoder::new(std::fs::File::open(dir.join("depth_gt.png")).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height, info.bit_depth), (60, 40, png::BitDepth::Sixteen));
    let depth: Vec<u16> = buf[..info.buffer_size()].chunks(2).map(|c| u16::from_be_bytes([c[0], c[1]])).collect();
    assert_eq!(depth, out.depth_gt);
    let info: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("scene_info.json")).unwrap()).unwrap();
    assert_eq!(info["events"], out.events.len());
    assert_eq!(info["seed"], 7);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn keyframe_motion() {
    let kf = r#"kind = "keyframes"
[[trajectory.keyframe]]
t = 0.0
position = [0.0, 0.0, 0.0]
[[trajectory.keyframe]]
t = 0.1
position = [0.03, 0.0, 0.0]
look_at = [0.0, 0.0, 3.0]
[[trajectory.keyframe]]
t = 0.25
position = [0.05, 0.01, 0.02]
orientation = [0.0, 0.0, 0.0, 1.0]
"#;
    let out = simulate(&small_scene(kf, TWO_PLANES, ""));
    assert!(!out.events.is_empty());
    let tr = Trajectory::new(out.trajectory.clone()).unwrap();
    assert!(tr.samples().iter().any(|s| s.t == 0.1));
    assert_eq!(tr.time_span(), (0.0, 0.25));
}

fn scene_err(text: &str) -> String {
    Scene::from_str(&scene_path(), text).unwrap_err().to_string()
}

#[test]
fn scene_errors_point_at_the_field() {
    let base = SceneText::with_seed(SLIDE, TWO_PLANES, 1);
    let bad = base.replace("fx = 60.0", "fx = -3");
    let e = scene_err(&bad);
    assert!(e.contains("test_scene.toml:7:6: field `camera.fx` = -3 is out of range (allowed > 0 and <= 100000)"), "{e}");

    let e = scene_err(&base.replace("contrast_threshold = 0.2", "contrast_threshold = \"high\""));
    assert!(e.contains("field `events.contrast_threshold` must be a number in 0.01..=2, found string \"high\""), "{e}");

    let e = scene_err(&base.replace("[events]", "[events]\nthreshold = 0.3"));
    assert!(e.contains("unknown field `events.threshold`; expected one of: contrast_threshold"), "{e}");

    let e = scene_err(&format!("{base}\n[design]\nname = \"x\"\n"));
    assert!(e.contains("must not have a `[design]` table"), "{e}");

    let e = scene_err(&base.replace("normal = [0.0, 0.0, -1.0]", "normal = [0.0, 0.0, 0.0]"));
    assert!(e.contains("field `plane[0].normal` must not be the zero vector"), "{e}");

    let e = scene_err(&base.replace("brick_512.pgm", "missing.pgm"));
    assert!(e.contains("plane[0].image") || e.contains("cannot read image"), "{e}");

    let e = scene_err(&base.replace("kind = \"linear\"", "kind = \"spiral\""));
    assert!(e.contains("field `trajectory.kind` = \"spiral\" is not allowed (allowed one of: \"linear\", \"arc\", \"keyframes\")"), "{e}");

    let e = scene_err("[scene]\nname = \"x\"\n");
    assert!(e.contains("test_scene.toml: missing required table `[camera]`"), "{e}");
    assert!(e.contains("a scene needs at least one plane"), "{e}");

    let e = scene_err("[scene\n");
    assert!(e.contains("test_scene.toml:1:"), "{e}");
    assert!(e.contains("TOML syntax error"), "{e}");

    // Several problems at once, in file order.
    let e = scene_err(&base.replace("fx = 60.0", "fx = 0").replace("rate_hz = 500", "rate_hz = 1"));
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 2, "{e}");
    assert!(lines[0].contains("camera.fx") && lines[1].contains("trajectory.rate_hz"), "{e}");
}

#[test]
fn scene_errors_come_from_the_shared_reader() {
    // The scene is read with slamhdl-config's reader: the same wording and
    // diagnostics (kind, field, position) as the hardware configs.
    let base = SceneText::with_seed(SLIDE, TWO_PLANES, 1);
    let e = Scene::from_str(&scene_path(), &format!("{base}
[extra]
")).unwrap_err();
    let d = e.diagnostics().last().unwrap();
    assert_eq!(d.kind, slamhdl_config::DiagnosticKind::UnknownTable);
    assert_eq!(d.field.as_deref(), Some("extra"));
    assert!(d.message.starts_with("unknown table `[extra]`; expected one of the tables: scene, camera, trajectory"), "{e}");
    let e = Scene::from_str(&scene_path(), &base.replace("fx = 60.0", "fx = -3")).unwrap_err();
    let d = &e.diagnostics()[0];
    assert_eq!((d.kind, d.field.as_deref()), (slamhdl_config::DiagnosticKind::OutOfRange, Some("camera.fx")));
    assert_eq!(d.location.map(|l| (l.line, l.column)), Some((7, 6)));
    let dir = tempfile_dir("scene_utf8");
    let p = dir.join("bad.toml");
    std::fs::write(&p, b"[scene]\nname = \"\xff\"\n").unwrap();
    let e = Scene::from_file(&p).unwrap_err().to_string();
    assert!(e.ends_with("bad.toml: the file is not valid UTF-8 text (first invalid byte at offset 16, line 2)"), "{e}");
}

fn tempfile_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn shipped_scenes_parse() {
    let dir = repo().join("configs/scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let first = text.lines().map(str::trim).find(|l| !l.is_empty() && !l.starts_with('#')).unwrap();
        assert_eq!(first, "[scene]", "{}", p.display());
        assert!(!text.lines().any(|l| l.trim() == "[design]"), "{}", p.display());
        let s = Scene::from_file(&p).unwrap_or_else(|e| panic!("{e}"));
        assert!(!s.planes.is_empty());
        assert_eq!((s.camera.width, s.camera.height), (240, 180));
        n += 1;
    }
    for name in ["three_planes", "three_walls", "slider"] {
        assert!(dir.join(format!("{name}.toml")).is_file(), "{name}");
    }
    assert!(n >= 3);
    // The slider is a pure translation.
    let s = Scene::from_file(&dir.join("slider.toml")).unwrap();
    let a = s.trajectory.motion.pose(0.0, s.trajectory.duration).unwrap();
    let b = s.trajectory.motion.pose(s.trajectory.duration, s.trajectory.duration).unwrap();
    assert_eq!(a.rotation, b.rotation);
    let d = b.translation.vector - a.translation.vector;
    assert!(d.y == 0.0 && d.z == 0.0 && d.x > 0.0);
}

#[test]
fn events_integrate_to_the_log_intensity_change() {
    // ESIM's invariant: per pixel, the sum of signed thresholds of its events
    // is the change of log intensity between the first and last frame, to
    // within one threshold.
    let s = small_scene(SLIDE, TWO_PLANES, "");
    let out = simulate(&s);
    let r = slamhdl_events::scene::Renderer::new(&s);
    let d = s.trajectory.duration;
    let v0 = r.view(&s.trajectory.motion.pose(0.0, d).unwrap());
    let v1 = r.view(&s.trajectory.motion.pose(d, d).unwrap());
    let c = s.events.threshold_pos;
    let mut sum = vec![0.0f64; 64 * 48];
    for e in &out.events {
        sum[e.y as usize * 64 + e.x as usize] += if e.polarity { c } else { -c };
    }
    let mut moved = 0;
    for y in 0..48 {
        for x in 0..64 {
            let ray = nalgebra::Vector3::new((x as f64 - 32.0) / 60.0, (y as f64 - 24.0) / 60.0, 1.0);
            let l = |v| (r.intensity(v, &ray, 60.0) + 0.001).ln() as f64;
            let dl = l(&v1) - l(&v0);
            let got = sum[y * 64 + x];
            assert!((dl - got).abs() < c + 1e-9, "pixel ({x}, {y}): dL {dl}, events sum {got}");
            if got.abs() > 0.0 {
                moved += 1;
            }
        }
    }
    assert!(moved > 500, "{moved}");
}
