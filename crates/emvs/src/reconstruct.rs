//! The reconstruction pipeline and the `float` engine.
//!
//! 1. **Packets** ([`slamhdl_events::make_packets`]): runs of `packet_size`
//!    events, each with the pose `T_w_ev` at the timestamp of its event
//!    `pose_index`; events outside the trajectory or the time window and a
//!    last partial packet are skipped and counted.
//! 2. **Reference view** `T_w_rv`: the pose at the middle of the
//!    trajectory's time span, or one per key view ([`keyview_segments`]).
//! 3. **Geometry** ([`prepare_packets`]): per packet `T_rv_ev = T_rv_w T_w_ev`
//!    and [`packet_geometry`] (`H_z0`, `phi`). A packet whose geometry is
//!    degenerate (the event camera's centre on the plane `Z = z0`) is
//!    skipped and counted. This stage is shared by every engine.
//! 4. **Voting** ([`float_dsi`], engine `float`): for every event, its
//!    rectified pixel (the calibration's lookup table) goes through `H`
//!    (CP, in `f64`, stored as `f32`), then for every plane `z` through
//!    `phi_z` (PP, in `f32`) and votes ([`crate::dsi`]) into an `f32` DSI.
//! 5. **Detection** ([`crate::detect`]), engine-independent.
//!
//! # Threads and determinism
//!
//! CP is split over threads by packets; PP and voting are split by **depth
//! planes**: each plane is filled by one thread, with the events in input
//! order, so every voxel receives exactly the same `f32` additions in the
//! same order whatever the thread count. The DSI, and so everything after
//! it, is bit-identical for 1 or N threads, for bilinear as for nearest
//! voting, and no per-thread DSIs are needed. (This is also the
//! reference's OpenMP split, and it keeps one 172 KB plane hot in cache.)

use std::sync::Mutex;
use std::time::Instant;

use nalgebra::{Isometry3, Matrix3};
use serde::Serialize;
use slamhdl_events::{make_packets, Calib, Event, Packet, PacketOptions, SkipStats, Trajectory};

use crate::config::{EmvsConfig, Reference, Voting};
use crate::detect::{detect, point_cloud, radius_outlier_removal, DetectParams, Detection};
use crate::dsi::{Dsi, DsiShape, Score};
use crate::geometry::{depth_planes, packet_geometry, PacketGeometry, VirtualCamera};

/// The real (event) camera: `K` and the rectification table.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    /// The camera matrix.
    pub k: Matrix3<f64>,
    /// Sensor width.
    pub width: u32,
    /// Sensor height.
    pub height: u32,
    /// Undistorted pixel of each sensor pixel, `rect[y * width + x]`.
    pub rect: Vec<[f64; 2]>,
}

impl Camera {
    /// From a calibration (computes its rectification table once).
    pub fn from_calib(c: &Calib) -> Camera {
        let lut = c.rectification_lut();
        Camera { k: c.k(), width: lut.width, height: lut.height, rect: lut.xy }
    }

    /// The rectified pixel of an event (`None` outside the sensor).
    #[inline]
    pub fn rectify(&self, x: u16, y: u16) -> Option<[f64; 2]> {
        let (x, y) = (u32::from(x), u32::from(y));
        if x < self.width && y < self.height {
            self.rect.get((y * self.width + x) as usize).copied()
        } else {
            None
        }
    }

    /// `fx` of `K`.
    pub fn fx(&self) -> f64 {
        self.k[(0, 0)]
    }
}

/// The DSI geometry fixed by the config and the camera.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DsiSetup {
    /// DSI dimensions.
    pub shape: DsiShape,
    /// `Kv`.
    pub kv: VirtualCamera,
    /// Plane depths in metres (plane 0 = `z0`).
    pub depths: Vec<f64>,
}

impl DsiSetup {
    /// From the `[emvs]` config and the real camera's `fx`.
    pub fn new(cfg: &EmvsConfig, fx: f64) -> DsiSetup {
        let shape = DsiShape { dim_x: cfg.dim_x as usize, dim_y: cfg.dim_y as usize, dim_z: cfg.dim_z as usize };
        DsiSetup {
            shape,
            kv: VirtualCamera::new(fx, cfg.dim_x, cfg.dim_y),
            depths: depth_planes(cfg.min_depth, cfg.max_depth, shape.dim_z, cfg.spacing),
        }
    }
}

/// A packet ready for voting: its events and its geometry.
#[derive(Debug, Clone)]
pub struct PreparedPacket<'a> {
    /// The packet's events.
    pub events: &'a [Event],
    /// `H_z0` and `phi` for this packet.
    pub geometry: PacketGeometry,
}

/// Counts of the voting stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct VoteStats {
    /// Packets voted.
    pub packets: u64,
    /// Events of those packets (including those outside the sensor).
    pub events: u64,
    /// Packets skipped because their geometry is degenerate.
    pub degenerate_packets: u64,
    /// Events of the degenerate packets.
    pub degenerate_events: u64,
    /// Events with pixel coordinates outside the calibration's sensor (not voted).
    pub outside_sensor: u64,
}

/// Step 3: the geometry of each packet relative to `T_w_rv`.
pub fn prepare_packets<'a>(
    setup: &DsiSetup,
    cam: &Camera,
    t_w_rv: &Isometry3<f64>,
    packets: &'a [Packet],
) -> (Vec<PreparedPacket<'a>>, VoteStats) {
    let t_rv_w = t_w_rv.inverse();
    let mut stats = VoteStats::default();
    let mut out = Vec::with_capacity(packets.len());
    for p in packets {
        let t_rv_ev = t_rv_w * p.t_w_c;
        match packet_geometry(&cam.k, &setup.kv, &t_rv_ev, &setup.depths) {
            Ok(g) => {
                stats.packets += 1;
                stats.events += p.events.len() as u64;
                out.push(PreparedPacket { events: &p.events, geometry: g });
            }
            Err(_) => {
                stats.degenerate_packets += 1;
                stats.degenerate_events += p.events.len() as u64;
            }
        }
    }
    (out, stats)
}

/// The number of threads to use for `requested` (0 = all available; at
/// most [`MAX_THREADS`]).
pub fn thread_count(requested: usize) -> usize {
    if requested > 0 {
        requested.min(MAX_THREADS)
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    }
}

/// The most threads [`thread_count`] gives.
pub const MAX_THREADS: usize = 256;

/// CP of a run of packets: `(X0, Y0)` per event as `f32`, appended to `xs`
/// and `ys` (NaN for events outside the sensor, which never vote).
fn canonical_points(cam: &Camera, packets: &[PreparedPacket<'_>], xs: &mut Vec<f32>, ys: &mut Vec<f32>) -> u64 {
    let mut outside = 0;
    for p in packets {
        let h = &p.geometry.h;
        let (h00, h01, h02) = (h[(0, 0)], h[(0, 1)], h[(0, 2)]);
        let (h10, h11, h12) = (h[(1, 0)], h[(1, 1)], h[(1, 2)]);
        let (h20, h21, h22) = (h[(2, 0)], h[(2, 1)], h[(2, 2)]);
        for e in p.events {
            match cam.rectify(e.x, e.y) {
                Some([x, y]) => {
                    let w = h20 * x + h21 * y + h22;
                    let u = (h00 * x + h01 * y + h02) / w;
                    let v = (h10 * x + h11 * y + h12) / w;
                    xs.push(u as f32);
                    ys.push(v as f32);
                }
                None => {
                    outside += 1;
                    xs.push(f32::NAN);
                    ys.push(f32::NAN);
                }
            }
        }
    }
    outside
}

/// Step 4, engine `float`: the DSI of the prepared packets with `f32`
/// scores. `threads` as in [`thread_count`]; `progress` is called with the
/// number of planes finished since its last call. Returns the DSI and the
/// number of events outside the sensor.
pub fn float_dsi(
    setup: &DsiSetup,
    cam: &Camera,
    packets: &[PreparedPacket<'_>],
    voting: Voting,
    threads: usize,
    progress: &(dyn Fn(u64) + Sync),
) -> (Dsi<f32>, u64) {
    let threads = thread_count(threads).max(1);
    let shape = setup.shape;
    let nz = shape.dim_z;

    // CP, split by packets into contiguous chunks (order preserved).
    let chunk = packets.len().div_ceil(threads).max(1);
    let cp = |c: &[PreparedPacket<'_>]| {
        let n = c.iter().map(|p| p.events.len()).sum();
        let (mut xs, mut ys) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let o = canonical_points(cam, c, &mut xs, &mut ys);
        (xs, ys, o)
    };
    let mut parts: Vec<(Vec<f32>, Vec<f32>, u64)> = Vec::new();
    if threads == 1 || packets.len() < 2 {
        parts.push(cp(packets));
    } else {
        std::thread::scope(|s| {
            let handles: Vec<_> = packets.chunks(chunk).map(|c| s.spawn(move || cp(c))).collect();
            for h in handles {
                // A panic in a worker is a bug; propagate it as one.
                parts.push(h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)));
            }
        });
    }
    let outside: u64 = parts.iter().map(|p| p.2).sum();
    let (xs, ys): (Vec<f32>, Vec<f32>) = if parts.len() == 1 {
        parts.pop().map(|p| (p.0, p.1)).unwrap_or_default()
    } else {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for p in parts {
            xs.extend_from_slice(&p.0);
            ys.extend_from_slice(&p.1);
        }
        (xs, ys)
    };
    // Packet boundaries in `xs`/`ys`, and phi as f32, plane-major per packet.
    let mut bounds = Vec::with_capacity(packets.len() + 1);
    bounds.push(0usize);
    for p in packets {
        bounds.push(bounds[bounds.len() - 1] + p.events.len());
    }
    let phi: Vec<[f32; 3]> = packets
        .iter()
        .flat_map(|p| p.geometry.phi.iter().map(|f| [f[0] as f32, f[1] as f32, f[2] as f32]))
        .collect();

    // PP + voting, split by planes.
    let mut dsi: Dsi<f32> = Dsi::new(shape);
    let plane_len = shape.plane_len();
    if plane_len == 0 || nz == 0 {
        return (dsi, outside);
    }
    let work = |z: usize, plane: &mut [f32]| {
        for (pi, w) in bounds.windows(2).enumerate() {
            let [a, bx, by] = phi[pi * nz + z];
            let (px, py) = (&xs[w[0]..w[1]], &ys[w[0]..w[1]]);
            match voting {
                Voting::Nearest => vote_plane_nearest(plane, shape.dim_x, shape.dim_y, px, py, a, bx, by),
                Voting::Bilinear => vote_plane_bilinear(plane, shape.dim_x, shape.dim_y, px, py, a, bx, by),
            }
        }
        progress(1);
    };
    let threads = threads.min(nz);
    if threads == 1 {
        for (z, plane) in dsi.data_mut().chunks_mut(plane_len).enumerate() {
            work(z, plane);
        }
    } else {
        let queue = Mutex::new(dsi.data_mut().chunks_mut(plane_len).enumerate());
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| loop {
                    let next = match queue.lock() {
                        Ok(mut q) => q.next(),
                        Err(_) => None,
                    };
                    match next {
                        Some((z, plane)) => work(z, plane),
                        None => break,
                    }
                });
            }
        });
    }
    (dsi, outside)
}

/// Events per block of the voting loops: PP for a block is computed first
/// (vectorisable), then its votes are scattered.
const BLOCK: usize = 256;

/// `2^23`: adding it to an `f32` in `[0, 2^23)` rounds to an integer.
const MAGIC: f32 = 8_388_608.0;

/// `floor(u)` for `0 <= u < 2^23`, exactly, without a float-to-int
/// conversion (so that the block loops vectorise): `r = (u + 2^23) - 2^23`
/// is `u` rounded to the nearest integer, minus one if that went up.
/// Any value for other `u` (such lanes are masked out by the caller).
#[inline(always)]
pub fn floor_small(u: f32) -> f32 {
    let r = (u + MAGIC) - MAGIC;
    if r > u {
        r - 1.0
    } else {
        r
    }
}

/// The integer value of an integer-valued `f32` in `[0, 2^23)`.
#[inline(always)]
fn small_to_u32(v: f32) -> u32 {
    (v + MAGIC).to_bits().wrapping_sub(MAGIC.to_bits())
}

/// PP and nearest voting of one packet's canonical points into one plane:
/// exactly [`crate::dsi::vote_nearest`] at `(a X0 + bx, a Y0 + by)` for each
/// event, in order.
#[allow(clippy::too_many_arguments)]
pub fn vote_plane_nearest(plane: &mut [f32], dim_x: usize, dim_y: usize, xs: &[f32], ys: &[f32], a: f32, bx: f32, by: f32) {
    let (wf, hf) = (dim_x as f32, dim_y as f32);
    let mut idx = [0u32; BLOCK];
    for (cx, cy) in xs.chunks(BLOCK).zip(ys.chunks(BLOCK)) {
        let n = cx.len().min(cy.len());
        for ((k, &x0), &y0) in idx.iter_mut().zip(cx).zip(cy) {
            let u = (a * x0 + bx) + 0.5;
            let v = (a * y0 + by) + 0.5;
            let inside = u >= 0.0 && v >= 0.0 && u < wf && v < hf;
            // inside: floor(u) + dim_x floor(v) < dim_x dim_y <= 2^22, exact in f32
            let i = small_to_u32(floor_small(u) + wf * floor_small(v));
            *k = if inside { i } else { u32::MAX };
        }
        for &k in &idx[..n] {
            if let Some(s) = plane.get_mut(k as usize) {
                *s += 1.0;
            }
        }
    }
}

/// PP and bilinear voting of one packet's canonical points into one plane:
/// exactly [`crate::dsi::vote_bilinear`] at `(a X0 + bx, a Y0 + by)` for
/// each event, in order.
#[allow(clippy::too_many_arguments)]
pub fn vote_plane_bilinear(plane: &mut [f32], dim_x: usize, dim_y: usize, xs: &[f32], ys: &[f32], a: f32, bx: f32, by: f32) {
    let (wf, hf) = ((dim_x - 1) as f32, (dim_y - 1) as f32);
    let stride = dim_x as f32;
    let mut idx = [0u32; BLOCK];
    let mut fxs = [0f32; BLOCK];
    let mut fys = [0f32; BLOCK];
    for (cx, cy) in xs.chunks(BLOCK).zip(ys.chunks(BLOCK)) {
        let n = cx.len().min(cy.len());
        for ((((k, fx), fy), &x0), &y0) in idx.iter_mut().zip(fxs.iter_mut()).zip(fys.iter_mut()).zip(cx).zip(cy) {
            let x = a * x0 + bx;
            let y = a * y0 + by;
            let inside = x >= 0.0 && y >= 0.0 && x < wf && y < hf;
            let (xi, yi) = (floor_small(x), floor_small(y));
            *fx = x - xi;
            *fy = y - yi;
            let i = small_to_u32(xi + stride * yi);
            *k = if inside { i } else { u32::MAX };
        }
        for ((&k, &fx), &fy) in idx[..n].iter().zip(&fxs[..n]).zip(&fys[..n]) {
            let k = k as usize;
            if let Some(s) = plane.get_mut(k..k.wrapping_add(dim_x + 2)) {
                let (gx, gy) = (1.0 - fx, 1.0 - fy);
                s[0] += gx * gy;
                s[1] += fx * gy;
                s[dim_x] += gx * fy;
                s[dim_x + 1] += fx * fy;
            }
        }
    }
}

/// Key views by distance (EMVS paper, Sec. 5.1): the first packet is the
/// first key view; a packet whose camera position is more than `distance`
/// metres from the current key view's starts a new one. Returns the
/// packet index ranges; each range's first packet is its key view.
pub fn keyview_segments(packets: &[Packet], distance: f64) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, p) in packets.iter().enumerate() {
        let d = (p.t_w_c.translation.vector - packets[start].t_w_c.translation.vector).norm();
        if d > distance {
            out.push(start..i);
            start = i;
        }
    }
    if start < packets.len() {
        out.push(start..packets.len());
    }
    out
}

/// The output of one reference view.
#[derive(Debug, Clone)]
pub struct ViewReconstruction<S> {
    /// The reference view's time (seconds).
    pub reference_time: f64,
    /// `T_w_rv`.
    pub t_w_rv: Isometry3<f64>,
    /// The DSI.
    pub dsi: Dsi<S>,
    /// The detection stage's output.
    pub detection: Detection,
    /// The point cloud in the reference camera's frame, after outlier removal.
    pub points: Vec<[f64; 3]>,
    /// Points before outlier removal.
    pub points_before_filter: usize,
    /// Voting counts.
    pub votes: VoteStats,
    /// Seconds spent in geometry and voting (the events-per-second figure).
    pub vote_seconds: f64,
    /// Seconds spent in detection and the point cloud.
    pub detect_seconds: f64,
}

/// The whole reconstruction.
#[derive(Debug, Clone)]
pub struct Reconstruction<S> {
    /// One per reference view (one for `reference = "middle"`).
    pub views: Vec<ViewReconstruction<S>>,
    /// Events skipped while making packets.
    pub skipped: SkipStats,
    /// Packets made.
    pub packets: u64,
    /// The DSI geometry.
    pub setup: DsiSetup,
}

/// Errors of the reconstruction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReconstructError {
    /// No complete packet with a pose.
    #[error("no complete packet of {size} events with a pose: {events} events read, {outside_trajectory} outside the trajectory's time span, {outside_window} outside the time window, {partial} in a last partial packet")]
    NoPackets {
        /// Packet size.
        size: usize,
        /// Events given.
        events: usize,
        /// Skipped: outside the trajectory.
        outside_trajectory: u64,
        /// Skipped: outside the window.
        outside_window: u64,
        /// Skipped: partial packet.
        partial: u64,
    },
    /// The trajectory has no pose at the reference time.
    #[error("the trajectory has no pose at the reference time {0} s")]
    NoReferencePose(f64),
    /// The quantized engine cannot run this config.
    #[error("{0}")]
    Quantized(String),
}

/// Detection, point cloud and outlier removal for a DSI (any engine).
pub fn detect_view<S: Score>(
    cfg: &EmvsConfig,
    setup: &DsiSetup,
    dsi: &Dsi<S>,
) -> (Detection, Vec<[f64; 3]>, usize) {
    let params = DetectParams {
        kernel: cfg.adaptive_threshold_kernel,
        c: cfg.adaptive_threshold_c,
        median: cfg.median,
        border: cfg.border,
    };
    let det = detect(dsi, &setup.depths, &params);
    let raw = point_cloud(&det, &setup.kv);
    let n = raw.len();
    let pts = radius_outlier_removal(&raw, cfg.outlier_radius, cfg.outlier_neighbours as usize);
    (det, pts, n)
}

/// Progress callbacks of [`reconstruct_float`].
#[derive(Clone, Copy)]
pub struct Progress<'a> {
    /// Called when view `i` starts, with the number of planes to vote.
    pub on_view: &'a dyn Fn(usize, u64),
    /// Called with the number of planes finished since the last call.
    pub tick: &'a (dyn Fn(u64) + Sync),
}

impl Progress<'static> {
    /// No progress reporting.
    pub fn none() -> Progress<'static> {
        Progress { on_view: &|_, _| {}, tick: &|_| {} }
    }
}

/// The reference views of a reconstruction: `(time, T_w_rv, packet range)`.
pub type Segments = Vec<(f64, Isometry3<f64>, std::ops::Range<usize>)>;

/// Steps 1 and 2, shared by every engine: the packets of `events`, the
/// events skipped while making them, and the reference view(s) with their
/// packet ranges.
pub fn packets_and_views(
    cfg: &EmvsConfig,
    traj: &Trajectory,
    events: &[Event],
) -> Result<(Vec<Packet>, SkipStats, Segments), ReconstructError> {
    let opts = PacketOptions {
        size: cfg.packet_size,
        pose_index: cfg.pose_index,
        window: match (cfg.time_start, cfg.time_end) {
            (None, None) => None,
            (a, b) => Some((a.unwrap_or(f64::NEG_INFINITY), b.unwrap_or(f64::INFINITY))),
        },
    };
    let (packets, skipped) = make_packets(events, traj, &opts);
    if packets.is_empty() {
        return Err(ReconstructError::NoPackets {
            size: cfg.packet_size,
            events: events.len(),
            outside_trajectory: skipped.outside_trajectory,
            outside_window: skipped.outside_window,
            partial: skipped.partial_packet,
        });
    }
    let segments: Segments = match cfg.reference {
        Reference::Middle => {
            let t = traj.mid_time();
            let pose = traj.pose_at(t).ok_or(ReconstructError::NoReferencePose(t))?;
            vec![(t, pose, 0..packets.len())]
        }
        Reference::Keyviews => keyview_segments(&packets, cfg.keyview_distance)
            .into_iter()
            .map(|r| (packets[r.start].pose_time, packets[r.start].t_w_c, r))
            .collect(),
    };
    Ok((packets, skipped, segments))
}

/// The full float-engine reconstruction: packets, reference view(s),
/// geometry, voting, detection.
pub fn reconstruct_float(
    cfg: &EmvsConfig,
    voting: Voting,
    threads: usize,
    cam: &Camera,
    traj: &Trajectory,
    events: &[Event],
    progress: Progress<'_>,
) -> Result<Reconstruction<f32>, ReconstructError> {
    let Progress { on_view, tick } = progress;
    let (packets, skipped, segments) = packets_and_views(cfg, traj, events)?;
    let setup = DsiSetup::new(cfg, cam.fx());
    let mut views = Vec::with_capacity(segments.len());
    for (i, (t, t_w_rv, range)) in segments.into_iter().enumerate() {
        on_view(i, setup.shape.dim_z as u64);
        let t0 = Instant::now();
        let (prepared, mut votes) = prepare_packets(&setup, cam, &t_w_rv, &packets[range]);
        let (dsi, outside) = float_dsi(&setup, cam, &prepared, voting, threads, tick);
        votes.outside_sensor = outside;
        let vote_seconds = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let (detection, points, n) = detect_view(cfg, &setup, &dsi);
        let detect_seconds = t1.elapsed().as_secs_f64();
        views.push(ViewReconstruction {
            reference_time: t,
            t_w_rv,
            dsi,
            detection,
            points,
            points_before_filter: n,
            votes,
            vote_seconds,
            detect_seconds,
        });
    }
    Ok(Reconstruction { views, skipped, packets: packets.len() as u64, setup })
}
