//! The ESIM-like event simulator and the dataset writer.

use std::io;
use std::path::Path;
use std::time::Instant;

use nalgebra::{Isometry3, Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::config::Scene;
use super::math::splitmix;
use super::render::Renderer;
use crate::calib::Calib;
use crate::pose::{PoseSample, Trajectory};
use crate::Event;

/// Counts of a simulation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SimStats {
    /// Rendered frames (intervals + 1).
    pub frames: u64,
    /// ON events (including noise).
    pub events_on: u64,
    /// OFF events (including noise).
    pub events_off: u64,
    /// Background-activity noise events.
    pub noise_events: u64,
    /// Threshold crossings not emitted because of the refractory period.
    pub refractory_suppressed: u64,
    /// Wall-clock time of the simulation (not deterministic; not written).
    pub elapsed_s: f64,
}

/// What [`simulate`] produces.
#[derive(Debug, Clone)]
pub struct SimOutput {
    /// `scene.name`.
    pub name: String,
    /// `scene.seed`.
    pub seed: u64,
    /// Length of the motion (s).
    pub duration: f64,
    /// Rendering rate (Hz).
    pub rate_hz: f64,
    /// The events, sorted by time (ties by (y, x)), in sensor coordinates
    /// (distorted, if the camera has distortion).
    pub events: Vec<Event>,
    /// The ground-truth trajectory samples T_w_c, written to `groundtruth.txt`.
    pub trajectory: Vec<PoseSample>,
    /// The camera calibration.
    pub calib: Calib,
    /// Ground-truth z-depth in millimetres of the reference view on the DSI
    /// grid (row-major, `dsi_width * dsi_height`), 0 where no plane is hit
    /// (or deeper than 65.535 m).
    pub depth_gt: Vec<u16>,
    /// DSI grid width.
    pub dsi_width: u32,
    /// DSI grid height.
    pub dsi_height: u32,
    /// The virtual camera Kv of the depth map.
    pub kv: Matrix3<f64>,
    /// The reference time.
    pub reference_time: f64,
    /// T_w_rv, the reference pose (interpolated from `trajectory`, as a reader would).
    pub t_w_rv: Isometry3<f64>,
    /// Counts.
    pub stats: SimStats,
}

/// Per-pixel event-generation state.
#[derive(Clone, Copy)]
struct PixelState {
    l_prev: f64,
    l_ref: f64,
    t_last: f64,
    cp: f64,
    cn: f64,
}

/// Renders the scene and generates events (see the module documentation).
/// Deterministic: the same scene (and seed) gives the same output, whatever
/// the number of threads.
pub fn simulate(scene: &Scene) -> SimOutput {
    simulate_with_progress(scene, &|_, _| {})
}

/// [`simulate`], calling `progress(done, total)` as the bands of rows finish
/// frames (from the worker threads; `total` is frames times bands).
pub fn simulate_with_progress(scene: &Scene, progress: &(dyn Fn(u64, u64) + Sync)) -> SimOutput {
    let start = Instant::now();
    let calib = scene.calib();
    let (w, h) = (calib.width as usize, calib.height as usize);
    let renderer = Renderer::new(scene);
    let tr = &scene.trajectory;
    let duration = tr.duration;

    // Frame times and views.
    let n_int = ((duration * tr.rate_hz) - 1e-9).ceil().max(1.0) as usize;
    let times: Vec<f64> = (0..=n_int).map(|k| if k == n_int { duration } else { duration * k as f64 / n_int as f64 }).collect();
    let identity = Isometry3::identity();
    let views: Vec<_> = times
        .iter()
        .map(|&t| renderer.view(&tr.motion.pose(t, duration).unwrap_or(identity)))
        .collect();

    // Camera-frame rays of every sensor pixel (and sub-pixel).
    let ss = scene.render.supersample.max(1) as usize;
    let mut rays: Vec<Vector3<f64>> = Vec::with_capacity(w * h * ss * ss);
    for y in 0..h {
        for x in 0..w {
            for sy in 0..ss {
                for sx in 0..ss {
                    let u = x as f64 + (sx as f64 + 0.5) / ss as f64 - 0.5;
                    let v = y as f64 + (sy as f64 + 0.5) / ss as f64 - 0.5;
                    let (uu, vu) = calib.undistort_pixel(u, v);
                    rays.push(Vector3::new((uu - calib.cx) / calib.fx, (vu - calib.cy) / calib.fy, 1.0));
                }
            }
        }
    }
    let f_eff = calib.fx.min(calib.fy) * ss as f64;

    // Per-pixel thresholds.
    let ev = scene.events;
    let mut rng = ChaCha8Rng::seed_from_u64(splitmix(scene.seed ^ 0x7468_7265_7368_6f6c));
    let mut states: Vec<PixelState> = (0..w * h)
        .map(|_| {
            let (mut cp, mut cn) = (ev.threshold_pos, ev.threshold_neg);
            if ev.threshold_sigma > 0.0 {
                cp += ev.threshold_sigma * std_normal(&mut rng);
                cn += ev.threshold_sigma * std_normal(&mut rng);
            }
            PixelState { l_prev: 0.0, l_ref: 0.0, t_last: f64::NEG_INFINITY, cp: cp.max(0.01), cn: cn.max(0.01) }
        })
        .collect();

    // Bands of rows, one per thread.
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).clamp(1, 16).min(h);
    let rows_per = h.div_ceil(threads);
    let eps = ev.log_eps as f32;
    let refractory = ev.refractory_s;
    let inv_ss2 = 1.0 / (ss * ss) as f32;
    let mut results: Vec<(Vec<Event>, u64)> = Vec::new();
    let bands = h.div_ceil(rows_per.max(1)) as u64;
    let total = views.len() as u64 * bands;
    let done = std::sync::atomic::AtomicU64::new(0);
    std::thread::scope(|s| {
        let mut handles = Vec::new();
        for (band, st) in states.chunks_mut(rows_per * w).enumerate() {
            let y0 = band * rows_per;
            let rays = &rays;
            let views = &views;
            let times = &times;
            let renderer = &renderer;
            let done = &done;
            handles.push(s.spawn(move || {
                let mut events = Vec::new();
                let mut suppressed = 0u64;
                for (k, view) in views.iter().enumerate() {
                    progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, total);
                    let (t0, t1) = if k == 0 { (0.0, 0.0) } else { (times[k - 1], times[k]) };
                    for (j, px) in st.iter_mut().enumerate() {
                        let i = y0 * w + j;
                        let mut acc = 0.0f32;
                        for r in &rays[i * ss * ss..(i + 1) * ss * ss] {
                            acc += renderer.intensity(view, r, f_eff);
                        }
                        let l = (acc * inv_ss2 + eps).ln() as f64;
                        if k == 0 {
                            px.l_prev = l;
                            px.l_ref = l;
                            continue;
                        }
                        let l0 = px.l_prev;
                        px.l_prev = l;
                        let dl = l - l0;
                        if dl == 0.0 {
                            continue;
                        }
                        let (x, y) = ((i % w) as u16, (i / w) as u16);
                        if dl > 0.0 {
                            while px.l_ref + px.cp <= l {
                                let level = px.l_ref + px.cp;
                                px.l_ref = level;
                                let te = t0 + (level - l0) / dl * (t1 - t0);
                                let te = te.clamp(t0, t1);
                                if te - px.t_last < refractory {
                                    suppressed += 1;
                                    continue;
                                }
                                px.t_last = te;
                                events.push(Event { t: te, x, y, polarity: true });
                            }
                        } else {
                            while px.l_ref - px.cn >= l {
                                let level = px.l_ref - px.cn;
                                px.l_ref = level;
                                let te = t0 + (level - l0) / dl * (t1 - t0);
                                let te = te.clamp(t0, t1);
                                if te - px.t_last < refractory {
                                    suppressed += 1;
                                    continue;
                                }
                                px.t_last = te;
                                events.push(Event { t: te, x, y, polarity: false });
                            }
                        }
                    }
                }
                (events, suppressed)
            }));
        }
        for hd in handles {
            results.push(hd.join().expect("simulation thread panicked"));
        }
    });
    let mut events: Vec<Event> = Vec::with_capacity(results.iter().map(|r| r.0.len()).sum());
    let mut stats = SimStats { frames: times.len() as u64, ..SimStats::default() };
    for (e, sup) in results {
        events.extend(e);
        stats.refractory_suppressed += sup;
    }

    // Background-activity noise: a Poisson process per pixel.
    if ev.noise_rate_hz > 0.0 {
        for i in 0..w * h {
            let mut r = ChaCha8Rng::seed_from_u64(splitmix(scene.seed ^ 0x6e6f_6973_6500_0000 ^ splitmix(i as u64)));
            let mut t = 0.0;
            loop {
                let u: f64 = r.gen::<f64>();
                t += -(1.0 - u).ln() / ev.noise_rate_hz;
                if t > duration {
                    break;
                }
                let pol = r.gen::<bool>();
                events.push(Event { t, x: (i % w) as u16, y: (i / w) as u16, polarity: pol });
                stats.noise_events += 1;
            }
        }
    }
    events.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.y.cmp(&b.y)).then(a.x.cmp(&b.x)));
    stats.events_on = events.iter().filter(|e| e.polarity).count() as u64;
    stats.events_off = events.len() as u64 - stats.events_on;

    // Ground-truth trajectory samples.
    let mut ts: Vec<f64> = Vec::new();
    let n_gt = ((duration * tr.groundtruth_rate_hz) - 1e-9).ceil().max(1.0) as usize;
    for k in 0..=n_gt {
        ts.push(if k == n_gt { duration } else { duration * k as f64 / n_gt as f64 });
    }
    ts.extend(tr.motion.knot_times());
    ts.sort_by(f64::total_cmp);
    ts.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    let samples: Vec<PoseSample> = ts
        .iter()
        .map(|&t| PoseSample::from_isometry(t, &tr.motion.pose(t, duration).unwrap_or(identity)))
        .collect();
    let traj = Trajectory::new(samples.clone()).expect("simulated trajectory is valid");

    // Ground-truth depth of the reference view on the DSI grid.
    let reference_time = scene.reference_time().clamp(0.0, duration);
    let t_w_rv = traj.pose_at(reference_time).unwrap_or(identity);
    let kv = scene.dsi.kv(calib.fx);
    let (dw, dh) = (scene.dsi.width as usize, scene.dsi.height as usize);
    let view = renderer.view(&t_w_rv);
    let mut depth_gt = Vec::with_capacity(dw * dh);
    for y in 0..dh {
        for x in 0..dw {
            let d = Vector3::new((x as f64 - kv[(0, 2)]) / kv[(0, 0)], (y as f64 - kv[(1, 2)]) / kv[(1, 1)], 1.0);
            let mm = match renderer.depth(&view, &d) {
                Some(z) => {
                    let mm = (z * 1000.0).round();
                    if mm > 65535.0 {
                        0
                    } else {
                        mm.max(1.0) as u16
                    }
                }
                None => 0,
            };
            depth_gt.push(mm);
        }
    }
    stats.elapsed_s = start.elapsed().as_secs_f64();
    SimOutput {
        name: scene.name.clone(),
        seed: scene.seed,
        duration,
        rate_hz: tr.rate_hz,
        events,
        trajectory: samples,
        calib,
        depth_gt,
        dsi_width: scene.dsi.width,
        dsi_height: scene.dsi.height,
        kv,
        reference_time,
        t_w_rv,
        stats,
    }
}

/// A standard normal sample (Box-Muller).
fn std_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A 16-bit grayscale PNG of `depth` (`width * height` values, row-major).
pub fn depth_png(depth: &[u16], width: u32, height: u32) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Sixteen);
        let mut wr = enc.write_header().map_err(io::Error::other)?;
        let bytes: Vec<u8> = depth.iter().flat_map(|v| v.to_be_bytes()).collect();
        wr.write_image_data(&bytes).map_err(io::Error::other)?;
        wr.finish().map_err(io::Error::other)?;
    }
    Ok(out)
}

/// The `scene_info.json` of an output (deterministic: no wall-clock time).
pub fn scene_info_json(out: &SimOutput) -> String {
    let valid: Vec<u16> = out.depth_gt.iter().copied().filter(|&d| d > 0).collect();
    let v = serde_json::json!({
        "scene": out.name,
        "seed": out.seed,
        "duration_s": out.duration,
        "rate_hz": out.rate_hz,
        "frames": out.stats.frames,
        "sensor": { "width": out.calib.width, "height": out.calib.height },
        "events": out.events.len(),
        "events_on": out.stats.events_on,
        "events_off": out.stats.events_off,
        "noise_events": out.stats.noise_events,
        "refractory_suppressed": out.stats.refractory_suppressed,
        "first_event_t": out.events.first().map(|e| e.t),
        "last_event_t": out.events.last().map(|e| e.t),
        "groundtruth_samples": out.trajectory.len(),
        "reference_time": out.reference_time,
        "dsi": {
            "width": out.dsi_width,
            "height": out.dsi_height,
            "fx": out.kv[(0, 0)],
            "fy": out.kv[(1, 1)],
            "cx": out.kv[(0, 2)],
            "cy": out.kv[(1, 2)],
        },
        "depth_gt": {
            "unit": "mm",
            "valid_pixels": valid.len(),
            "min_mm": valid.iter().min(),
            "max_mm": valid.iter().max(),
        },
    });
    let mut s = serde_json::to_string_pretty(&v).unwrap_or_default();
    s.push('\n');
    s
}

/// The names [`dataset_files`] writes.
pub const DATASET_FILES: [&str; 5] = ["events.txt", "groundtruth.txt", "calib.txt", "depth_gt.png", "scene_info.json"];

/// The files of a simulated dataset, as `(name, bytes)`: `events.txt`,
/// `groundtruth.txt`, `calib.txt` (with its `width height` line),
/// `depth_gt.png` (16-bit, mm) and `scene_info.json` ([`DATASET_FILES`]).
pub fn dataset_files(out: &SimOutput) -> io::Result<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    let mut buf = Vec::with_capacity(out.events.len() * 24);
    crate::text::write_events(&mut buf, &out.events)?;
    files.push(("events.txt".to_string(), buf));
    let mut buf = Vec::new();
    crate::text::write_trajectory(&mut buf, &out.trajectory)?;
    files.push(("groundtruth.txt".to_string(), buf));
    let mut buf = Vec::new();
    crate::text::write_calib(&mut buf, &out.calib)?;
    files.push(("calib.txt".to_string(), buf));
    files.push(("depth_gt.png".to_string(), depth_png(&out.depth_gt, out.dsi_width, out.dsi_height)?));
    files.push(("scene_info.json".to_string(), scene_info_json(out).into_bytes()));
    Ok(files)
}

/// Writes [`dataset_files`] to `dir` with slamhdl's output rules
/// (`slamhdl_io`: all or nothing, a directory slamhdl does not own is
/// refused, no other file is touched).
pub fn write_dataset(out: &SimOutput, dir: &Path) -> Result<(), String> {
    let mut plan = slamhdl_io::Outputs::new("simulate-events", false);
    let d = plan.dir("the output directory", dir, |rel: &str| DATASET_FILES.contains(&rel))?;
    let files = dataset_files(out).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut staged = plan.stage();
    staged.dir(d, files);
    staged.commit()
}
