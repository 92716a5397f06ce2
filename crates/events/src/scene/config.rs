//! The scene description: TOML schema, parsing and validation.
//!
//! The schema is documented in `crates/events/SCENE.md`. Errors read like
//! the hardware configs' ones: `PATH:LINE:COL: message`, every problem of a
//! file at once, in file order.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3};
use slamhdl_golden::pgm::GrayImage;
use slamhdl_config::reader::{quote, read_text, FloatRange, NumberStyle, Tab, TableLike, TomlReader};
use slamhdl_config::{ConfigError, Diagnostic, DiagnosticKind};

use super::math::{look_at, splitmix};
use crate::calib::Calib;
use crate::text::MAX_SENSOR_DIM;

/// A scene for the event simulator.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The file it was read from (paths inside are relative to its directory).
    pub source: PathBuf,
    /// `scene.name`.
    pub name: String,
    /// `scene.seed`: every random choice (noise textures, threshold
    /// mismatch, noise events) derives from it.
    pub seed: u64,
    /// `[camera]`.
    pub camera: CameraSpec,
    /// `[trajectory]`.
    pub trajectory: TrajectorySpec,
    /// `[events]`.
    pub events: EventSpec,
    /// `[render]`.
    pub render: RenderSpec,
    /// `[dsi]`.
    pub dsi: DsiSpec,
    /// `[[plane]]`, at least one.
    pub planes: Vec<PlaneSpec>,
}

/// `[camera]`: the event camera's intrinsics and sensor size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraSpec {
    /// Sensor width (default 240).
    pub width: u32,
    /// Sensor height (default 180).
    pub height: u32,
    /// Focal length x (pixels).
    pub fx: f64,
    /// Focal length y (pixels).
    pub fy: f64,
    /// Principal point x (default width / 2).
    pub cx: f64,
    /// Principal point y (default height / 2).
    pub cy: f64,
    /// Distortion `k1 k2 p1 p2 k3` applied to the written events (default 0).
    pub dist: [f64; 5],
}

impl CameraSpec {
    /// The calibration written to `calib.txt`.
    pub fn calib(&self) -> Calib {
        Calib { fx: self.fx, fy: self.fy, cx: self.cx, cy: self.cy, dist: self.dist, width: self.width, height: self.height }
    }
}

/// How a camera orientation is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OrientationSpec {
    /// `orientation = [qx, qy, qz, qw]`, camera to world (T_w_c's rotation).
    Quaternion(UnitQuaternion<f64>),
    /// `look_at = [x, y, z]` (and `up`, default `[0, -1, 0]`): the optical
    /// axis (camera z) points at the target, camera y points away from `up`.
    LookAt {
        /// The point looked at.
        target: Vector3<f64>,
        /// The world's up direction.
        up: Vector3<f64>,
    },
}

/// The camera's motion, `trajectory.kind`.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// `kind = "linear"`: from `start` to `end` at constant velocity with a
    /// fixed orientation (a `look_at` is evaluated from the middle of the segment).
    Linear {
        /// Position at t = 0.
        start: Vector3<f64>,
        /// Position at t = duration.
        end: Vector3<f64>,
        /// The fixed orientation.
        orientation: OrientationSpec,
    },
    /// `kind = "arc"`: on the horizontal circle (world x-z plane, y down)
    /// `center + radius (sin a, 0, -cos a)`, a going linearly from
    /// `start_deg` to `end_deg`, always looking at `look_at` (default the
    /// centre, which makes the motion a rotation about the vertical axis).
    Arc {
        /// Circle centre.
        center: Vector3<f64>,
        /// Radius (m).
        radius: f64,
        /// Start angle (degrees).
        start_deg: f64,
        /// End angle (degrees).
        end_deg: f64,
        /// The point looked at.
        look_at: Vector3<f64>,
        /// The world's up direction.
        up: Vector3<f64>,
    },
    /// `kind = "keyframes"`: `[[trajectory.keyframe]]` poses, interpolated on
    /// SE(3). Times start at 0 and increase; the last one is the duration.
    Keyframes(Vec<Keyframe>),
}

/// One keyframe of [`Motion::Keyframes`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Keyframe {
    /// Time (s).
    pub t: f64,
    /// Camera position.
    pub position: Vector3<f64>,
    /// Camera orientation.
    pub orientation: OrientationSpec,
}

/// `[trajectory]`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectorySpec {
    /// The motion.
    pub motion: Motion,
    /// Length in seconds (events and poses span [0, duration]).
    pub duration: f64,
    /// Rendered frames per second (ESIM interpolates between them).
    pub rate_hz: f64,
    /// Rate of the written `groundtruth.txt` samples (default 200; keyframe
    /// times are always included).
    pub groundtruth_rate_hz: f64,
}

/// `[events]`: the event generation model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventSpec {
    /// Positive (ON) contrast threshold in log intensity.
    pub threshold_pos: f64,
    /// Negative (OFF) contrast threshold in log intensity.
    pub threshold_neg: f64,
    /// Standard deviation of the per-pixel threshold mismatch (default 0).
    pub threshold_sigma: f64,
    /// Refractory period (s): a crossing this soon after the pixel's last
    /// event is not emitted (its level is still taken as the new reference).
    pub refractory_s: f64,
    /// Background-activity noise events per pixel and second (default 0).
    pub noise_rate_hz: f64,
    /// `L = ln(I + log_eps)` (default 0.001).
    pub log_eps: f64,
}

/// `[render]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSpec {
    /// Intensity where no plane is hit (default 0.5).
    pub background: f64,
    /// Rays per pixel side (1: one ray at the pixel's centre; n: n x n
    /// rays averaged). Default 1.
    pub supersample: u32,
}

/// `[dsi]`: the virtual camera of the DSI, on whose pixel grid the
/// ground-truth depth is written. Kv: fx_v = fy_v = camera.fx,
/// cx_v = width / 2, cy_v = height / 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DsiSpec {
    /// Grid width (default camera.width).
    pub width: u32,
    /// Grid height (default camera.height).
    pub height: u32,
    /// Time of the reference view (default the middle of the trajectory).
    pub reference_time: Option<f64>,
}

impl DsiSpec {
    /// The virtual camera Kv for a real camera of focal length `fx`.
    pub fn kv(&self, fx: f64) -> nalgebra::Matrix3<f64> {
        nalgebra::Matrix3::new(fx, 0.0, self.width as f64 / 2.0, 0.0, fx, self.height as f64 / 2.0, 0.0, 0.0, 1.0)
    }
}

/// The texture of a plane.
#[derive(Debug, Clone)]
pub enum TextureSpec {
    /// `texture = "noise"`: seeded multi-octave value noise.
    Noise {
        /// Size (m) of the cells of the coarsest octave (default 0.2).
        feature_size: f64,
        /// Octaves, each twice as fine, amplitude times `persistence` (default 4).
        octaves: u32,
        /// Amplitude ratio of successive octaves (default 0.5).
        persistence: f64,
        /// Contrast stretch about 0.5 (default 2.0), then clamped to [0, 1].
        contrast: f64,
        /// The seed (from scene.seed and the plane's index).
        seed: u64,
    },
    /// `image = "path.pgm"`: an 8-bit PGM image, repeated (mirrored) in tiles.
    Image {
        /// The resolved path.
        path: PathBuf,
        /// The image.
        image: Arc<GrayImage>,
        /// Size (m) of one tile along the plane's u and v axes (default: the extent).
        tile_size: [f64; 2],
    },
}

/// One `[[plane]]`: a textured rectangle.
#[derive(Debug, Clone)]
pub struct PlaneSpec {
    /// `name` (default `plane{index}`).
    pub name: String,
    /// The rectangle's centre (world).
    pub point: Vector3<f64>,
    /// Unit normal (world).
    pub normal: Vector3<f64>,
    /// Unit texture u axis, in the plane (from `u_axis`, default world x, or
    /// world z when x is along the normal, projected onto the plane).
    pub u_axis: Vector3<f64>,
    /// Width along u and height along v = normal x u (m).
    pub extent: [f64; 2],
    /// The texture.
    pub texture: TextureSpec,
    /// Texture values 0..1 map to intensities `intensity[0]..intensity[1]` (default [0.05, 1.0]).
    pub intensity: [f64; 2],
}

impl PlaneSpec {
    /// The texture v axis, `normal x u_axis`.
    pub fn v_axis(&self) -> Vector3<f64> {
        self.normal.cross(&self.u_axis)
    }
}

/// All problems of a scene file (never empty), one per line in file order:
/// the diagnostics of the workspace's shared TOML reader
/// ([`slamhdl_config::reader`]).
pub type SceneError = ConfigError;

/// One problem in a scene file (`PATH:LINE:COL: message`).
pub type SceneDiagnostic = Diagnostic;

impl Scene {
    /// Reads and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        Scene::from_str(path, &read_text(path, "scene file")?)
    }

    /// Validates scene text. `path` names the file in messages, and relative
    /// paths inside (images) are resolved against its directory.
    pub fn from_str(path: &Path, text: &str) -> Result<Scene, SceneError> {
        parse(path, text)
    }

    /// The calibration of the simulated camera.
    pub fn calib(&self) -> Calib {
        self.camera.calib()
    }

    /// The reference time of the depth map: `dsi.reference_time`, or the
    /// middle of the trajectory.
    pub fn reference_time(&self) -> f64 {
        self.dsi.reference_time.unwrap_or(self.trajectory.duration / 2.0)
    }
}

// ---------------------------------------------------------------------------
// The reader.

/// Coordinates (m).
const COORD: FloatRange = FloatRange::closed(-1.0e4, 1.0e4);

/// What the scene reads beyond the shared reader's typed fields.
trait SceneRead {
    /// Records a value that is not allowed (a zero vector, a degenerate look-at, ...).
    fn bad(&mut self, span: Option<Range<usize>>, field: &str, message: String);
    /// A required array of `N` numbers, each in `range`.
    fn req_array<const N: usize>(&mut self, t: &Tab<'_>, key: &str, range: FloatRange) -> Option<([f64; N], Option<Range<usize>>)>;
    /// An orientation from `orientation` or `look_at` (+ `up`) of `t`;
    /// `default` when both are absent (`None`: required).
    fn orientation(&mut self, t: &Tab<'_>, default: Option<OrientationSpec>) -> Option<OrientationSpec>;
}

impl SceneRead for TomlReader<'_> {
    fn bad(&mut self, span: Option<Range<usize>>, field: &str, message: String) {
        self.error(span, DiagnosticKind::InvalidValue, field, message);
    }

    fn req_array<const N: usize>(&mut self, t: &Tab<'_>, key: &str, range: FloatRange) -> Option<([f64; N], Option<Range<usize>>)> {
        match self.float_array::<N>(t, key, range) {
            Ok(Some(v)) => Some(v),
            Ok(None) => {
                self.missing(t, key, &format!("an array of {N} numbers"));
                None
            }
            Err(_) => None,
        }
    }

    fn orientation(&mut self, t: &Tab<'_>, default: Option<OrientationSpec>) -> Option<OrientationSpec> {
        let q = self.float_array::<4>(t, "orientation", FloatRange::closed(-2.0, 2.0));
        let la = self.float_array::<3>(t, "look_at", COORD);
        let up = self.float_array::<3>(t, "up", COORD);
        let (Ok(q), Ok(la), Ok(up)) = (q, la, up) else {
            return None;
        };
        match (q, la) {
            (Some((_, span)), Some(_)) => {
                self.bad(
                    span,
                    &format!("{}.orientation", t.name()),
                    format!("give either `{0}.orientation` or `{0}.look_at`, not both", t.name()),
                );
                None
            }
            (Some((q, span)), None) => {
                if let Some((_, uspan)) = up {
                    self.bad(uspan, &format!("{}.up", t.name()), format!("`{0}.up` applies only with `{0}.look_at`", t.name()));
                    return None;
                }
                match crate::pose::check_quaternion(q[0], q[1], q[2], q[3]) {
                    Ok(u) => Some(OrientationSpec::Quaternion(u)),
                    Err((_, m)) => {
                        self.bad(span, &format!("{}.orientation", t.name()), format!("field `{}.orientation`: {m}", t.name()));
                        None
                    }
                }
            }
            (None, Some((target, _))) => {
                let up = up.map(|u| u.0).unwrap_or([0.0, -1.0, 0.0]);
                let up = Vector3::from(up);
                if up.norm() < 1e-9 {
                    self.bad(t.span(), &format!("{}.up", t.name()), format!("`{}.up` must not be zero", t.name()));
                    return None;
                }
                Some(OrientationSpec::LookAt { target: Vector3::from(target), up: up.normalize() })
            }
            (None, None) => {
                if let Some((_, uspan)) = up {
                    self.bad(uspan, &format!("{}.up", t.name()), format!("`{0}.up` applies only with `{0}.look_at`", t.name()));
                    return None;
                }
                if default.is_none() {
                    self.missing(t, "orientation", "`orientation = [qx, qy, qz, qw]` or `look_at = [x, y, z]`");
                }
                default
            }
        }
    }
}

/// Checks that an orientation can be evaluated at `position` (a look-at
/// target must differ from the position and not lie along `up`).
pub(crate) fn orientation_at(o: &OrientationSpec, position: &Vector3<f64>) -> Option<UnitQuaternion<f64>> {
    match o {
        OrientationSpec::Quaternion(q) => Some(*q),
        OrientationSpec::LookAt { target, up } => look_at(position, target, up),
    }
}

const TOP_TABLES: [&str; 7] = ["scene", "camera", "trajectory", "events", "render", "dsi", "plane"];

fn parse(path: &Path, text: &str) -> Result<Scene, SceneError> {
    let mut r = TomlReader::new(path, text).with_numbers(NumberStyle::Plain);
    let Some(doc) = r.parse() else {
        return Err(r.into_error());
    };
    let root: &dyn TableLike = doc.as_table();
    r.reject_unknown_tables(root, &TOP_TABLES, &[], &|k| {
        (k == "design").then(|| "a scene description must not have a `[design]` table: that marks a hardware config".to_string())
    });

    // [scene]
    let scene_t = r.table(root, "scene", Some(""));
    let mut name = None;
    let mut seed = Some(0u64);
    if let Some(t) = scene_t.as_ref() {
        r.reject_unknown_fields(t, &["name", "seed"]);
        match r.string(t, "name", "a string") {
            Ok(Some((s, span))) => {
                if s.is_empty() || !s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
                    r.bad(span, "scene.name", format!("field `scene.name` = {} must be non-empty and contain only a-z A-Z 0-9 _ -", quote(s)));
                } else {
                    name = Some(s.to_string());
                }
            }
            Ok(None) => r.missing(t, "name", "a string"),
            Err(_) => {}
        }
        seed = r.int(t, "seed", 0..=i64::MAX, Some(0)).map(|s| s as u64);
    }

    // [camera]
    let camera = r.table(root, "camera", Some("")).and_then(|t| {
        let t = &t;
        r.reject_unknown_fields(t, &["width", "height", "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"]);
        let width = r.int(t, "width", 1..=4096, Some(240));
        let height = r.int(t, "height", 1..=4096, Some(180));
        let fx = r.float(t, "fx", FloatRange::above(0.0, 1e5), None);
        let fy = r.float(t, "fy", FloatRange::above(0.0, 1e5), None);
        let cx = r.opt_float(t, "cx", FloatRange::closed(-1e5, 1e5));
        let cy = r.opt_float(t, "cy", FloatRange::closed(-1e5, 1e5));
        let mut dist = [0.0; 5];
        let mut ok = true;
        for (i, k) in ["k1", "k2", "p1", "p2", "k3"].iter().enumerate() {
            match r.float(t, k, FloatRange::closed(-10.0, 10.0), Some(0.0)) {
                Some(v) => dist[i] = v,
                None => ok = false,
            }
        }
        let (width, height, fx, fy, Ok(cx), Ok(cy)) = (width?, height?, fx?, fy?, cx, cy) else {
            return None;
        };
        if !ok {
            return None;
        }
        Some(CameraSpec {
            width: width as u32,
            height: height as u32,
            fx,
            fy,
            cx: cx.unwrap_or(width as f64 / 2.0),
            cy: cy.unwrap_or(height as f64 / 2.0),
            dist,
        })
    });
    const _: () = assert!(4096 <= MAX_SENSOR_DIM);

    // [trajectory]
    let trajectory = r.table(root, "trajectory", Some("")).and_then(|t| parse_trajectory(&mut r, &t));

    // [events]
    let events = match r.table(root, "events", None) {
        None => Some(EventSpec {
            threshold_pos: 0.2,
            threshold_neg: 0.2,
            threshold_sigma: 0.0,
            refractory_s: 0.0,
            noise_rate_hz: 0.0,
            log_eps: 0.001,
        }),
        Some(t) => {
            let t = &t;
            r.reject_unknown_fields(
                t,
                &[
                    "contrast_threshold",
                    "contrast_threshold_pos",
                    "contrast_threshold_neg",
                    "threshold_sigma",
                    "refractory_s",
                    "noise_rate_hz",
                    "log_eps",
                ],
            );
            let th = FloatRange::closed(0.01, 2.0);
            let c = r.float(t, "contrast_threshold", th, Some(0.2));
            let cp = r.opt_float(t, "contrast_threshold_pos", th);
            let cn = r.opt_float(t, "contrast_threshold_neg", th);
            let sigma = r.float(t, "threshold_sigma", FloatRange::closed(0.0, 0.5), Some(0.0));
            let refr = r.float(t, "refractory_s", FloatRange::closed(0.0, 1.0), Some(0.0));
            let noise = r.float(t, "noise_rate_hz", FloatRange::closed(0.0, 1000.0), Some(0.0));
            let eps = r.float(t, "log_eps", FloatRange::above(0.0, 1.0), Some(0.001));
            match (c, cp, cn, sigma, refr, noise, eps) {
                (Some(c), Ok(cp), Ok(cn), Some(s), Some(rf), Some(n), Some(e)) => Some(EventSpec {
                    threshold_pos: cp.unwrap_or(c),
                    threshold_neg: cn.unwrap_or(c),
                    threshold_sigma: s,
                    refractory_s: rf,
                    noise_rate_hz: n,
                    log_eps: e,
                }),
                _ => None,
            }
        }
    };

    // [render]
    let render = match r.table(root, "render", None) {
        None => Some(RenderSpec { background: 0.5, supersample: 1 }),
        Some(t) => {
            let t = &t;
            r.reject_unknown_fields(t, &["background", "supersample"]);
            let b = r.float(t, "background", FloatRange::closed(0.0, 1.0), Some(0.5));
            let s = r.int(t, "supersample", 1..=4, Some(1));
            match (b, s) {
                (Some(b), Some(s)) => Some(RenderSpec { background: b, supersample: s as u32 }),
                _ => None,
            }
        }
    };

    // [dsi]
    let (dw, dh) = camera.map(|c| (c.width as i64, c.height as i64)).unwrap_or((240, 180));
    let dsi = match r.table(root, "dsi", None) {
        None => Some(DsiSpec { width: dw as u32, height: dh as u32, reference_time: None }),
        Some(t) => {
            let t = &t;
            r.reject_unknown_fields(t, &["width", "height", "reference_time"]);
            let w = r.int(t, "width", 1..=4096, Some(dw));
            let h = r.int(t, "height", 1..=4096, Some(dh));
            let max_t = trajectory.as_ref().map(|tr: &TrajectorySpec| tr.duration).unwrap_or(1e6);
            let rt = r.opt_float(t, "reference_time", FloatRange::closed(0.0, max_t));
            match (w, h, rt) {
                (Some(w), Some(h), Ok(rt)) => Some(DsiSpec { width: w as u32, height: h as u32, reference_time: rt }),
                _ => None,
            }
        }
    };

    // [[plane]]
    let planes = parse_planes(&mut r, root, path, seed.unwrap_or(0));

    if let (Some(camera), Some(trajectory)) = (camera, trajectory.as_ref()) {
        let frames = trajectory.duration * trajectory.rate_hz;
        let work = frames * camera.width as f64 * camera.height as f64;
        if work > 5.0e9 {
            r.bad(
                None,
                "trajectory.rate_hz",
                format!(
                    "the scene would render {frames:.0} frames of {}x{} pixels; at most 5e9 pixel-frames are allowed \
                     (lower trajectory.duration or trajectory.rate_hz)",
                    camera.width, camera.height
                ),
            );
        }
    }

    let scene = match (name, seed, camera, trajectory, events, render, dsi, planes) {
        (Some(name), Some(seed), Some(camera), Some(trajectory), Some(events), Some(render), Some(dsi), Some(planes)) => {
            Some(Scene { source: path.to_path_buf(), name, seed, camera, trajectory, events, render, dsi, planes })
        }
        _ => None,
    };
    r.finish(scene)
}

fn parse_trajectory(r: &mut TomlReader<'_>, t: &Tab<'_>) -> Option<TrajectorySpec> {
    let kind = r.choice(t, "kind", &["linear", "arc", "keyframes"], None)?;
    let common = ["kind", "rate_hz", "groundtruth_rate_hz"];
    let specific: &[&str] = match kind {
        "linear" => &["duration", "start", "end", "orientation", "look_at", "up"],
        "arc" => &["duration", "center", "radius", "start_deg", "end_deg", "look_at", "up"],
        _ => &["keyframe"],
    };
    let allowed: Vec<&str> = common.iter().chain(specific.iter()).copied().collect();
    r.reject_unknown_fields(t, &allowed);
    let rate = r.float(t, "rate_hz", FloatRange::closed(10.0, 100_000.0), Some(1000.0));
    let gt_rate = r.float(t, "groundtruth_rate_hz", FloatRange::closed(1.0, 100_000.0), Some(200.0));
    let (motion, duration) = match kind {
        "linear" => {
            let d = r.float(t, "duration", FloatRange::above(0.0, 1000.0), None);
            let s = r.req_array::<3>(t, "start", COORD);
            let e = r.req_array::<3>(t, "end", COORD);
            let o = r.orientation(t, Some(OrientationSpec::Quaternion(UnitQuaternion::identity())));
            let (d, (s, _), (e, _), o) = (d?, s?, e?, o?);
            let (s, e) = (Vector3::from(s), Vector3::from(e));
            if orientation_at(&o, &((s + e) / 2.0)).is_none() {
                r.bad(t.span(), "trajectory.look_at", "`trajectory.look_at` must differ from the middle of the segment and not lie straight along `up` from it".into());
                return None;
            }
            (Motion::Linear { start: s, end: e, orientation: o }, d)
        }
        "arc" => {
            let d = r.float(t, "duration", FloatRange::above(0.0, 1000.0), None);
            let c = r.req_array::<3>(t, "center", COORD);
            let rad = r.float(t, "radius", FloatRange::above(0.0, 1e4), None);
            let a0 = r.float(t, "start_deg", FloatRange::closed(-3600.0, 3600.0), None);
            let a1 = r.float(t, "end_deg", FloatRange::closed(-3600.0, 3600.0), None);
            let la = r.float_array::<3>(t, "look_at", COORD);
            let up = r.float_array::<3>(t, "up", COORD);
            let (d, (c, _), rad, a0, a1, Ok(la), Ok(up)) = (d?, c?, rad?, a0?, a1?, la, up) else {
                return None;
            };
            let c = Vector3::from(c);
            let up = Vector3::from(up.map(|u| u.0).unwrap_or([0.0, -1.0, 0.0]));
            if up.norm() < 1e-9 {
                r.bad(t.span(), "trajectory.up", "`trajectory.up` must not be zero".into());
                return None;
            }
            let la = la.map(|l| Vector3::from(l.0)).unwrap_or(c);
            let m = Motion::Arc { center: c, radius: rad, start_deg: a0, end_deg: a1, look_at: la, up: up.normalize() };
            // Every pose must be defined: check a dense sampling.
            let n = 64;
            for k in 0..=n {
                if m.pose(d * k as f64 / n as f64, d).is_none() {
                    r.bad(t.span(), "trajectory.look_at", "the camera's look-at target coincides with (or lies straight along `up` from) its position on the arc".into());
                    return None;
                }
            }
            (m, d)
        }
        _ => {
            let Some((item, span)) = t.get("keyframe") else {
                r.missing(t, "keyframe", "`[[trajectory.keyframe]]` entries with t, position and orientation or look_at");
                return None;
            };
            let Some(arr) = item.as_array_of_tables() else {
                r.wrong_type(span, "trajectory.keyframe", "an array of tables `[[trajectory.keyframe]]`", &r.describe(item));
                return None;
            };
            let mut kfs = Vec::new();
            let mut ok = true;
            let names: Vec<String> = (0..arr.len()).map(|i| format!("trajectory.keyframe[{i}]")).collect();
            for (i, kt) in arr.iter().enumerate() {
                let tab = &Tab::new(names[i].clone(), kt, kt.span());
                r.reject_unknown_fields(tab, &["t", "position", "orientation", "look_at", "up"]);
                let tt = r.float(tab, "t", FloatRange::closed(0.0, 1000.0), None);
                let p = r.req_array::<3>(tab, "position", COORD);
                let o = r.orientation(tab, Some(OrientationSpec::Quaternion(UnitQuaternion::identity())));
                let (Some(tt), Some((p, _)), Some(o)) = (tt, p, o) else {
                    ok = false;
                    continue;
                };
                let p = Vector3::from(p);
                if orientation_at(&o, &p).is_none() {
                    r.bad(tab.span(), &format!("{}.look_at", names[i]), format!("`{}.look_at` must differ from its position and not lie straight along `up` from it", names[i]));
                    ok = false;
                    continue;
                }
                if i == 0 && tt != 0.0 {
                    r.bad(tab.span(), &format!("{}.t", names[i]), format!("the first keyframe's `t` must be 0, found {}", r.num(tt)));
                    ok = false;
                }
                if let Some(prev) = kfs.last().map(|k: &Keyframe| k.t) {
                    if tt <= prev {
                        r.bad(tab.span(), &format!("{}.t", names[i]), format!("keyframe times must increase: `{}.t` = {} is not after {}", names[i], r.num(tt), r.num(prev)));
                        ok = false;
                    }
                }
                kfs.push(Keyframe { t: tt, position: p, orientation: o });
            }
            if !ok {
                return None;
            }
            if kfs.len() < 2 {
                r.bad(span, "trajectory.keyframe", format!("`kind = \"keyframes\"` needs at least 2 keyframes, found {}", kfs.len()));
                return None;
            }
            let d = kfs.last().map(|k| k.t).unwrap_or(0.0);
            (Motion::Keyframes(kfs), d)
        }
    };
    Some(TrajectorySpec { motion, duration, rate_hz: rate?, groundtruth_rate_hz: gt_rate? })
}

fn parse_planes(r: &mut TomlReader<'_>, root: &dyn TableLike, path: &Path, seed: u64) -> Option<Vec<PlaneSpec>> {
    let Some((item, span)) = root.get_key_value("plane").filter(|(_, i)| !i.is_none()).map(|(k, i)| (i, i.span().or_else(|| k.span()))) else {
        r.bad(None, "plane", "missing `[[plane]]`: a scene needs at least one plane".to_string());
        return None;
    };
    let Some(arr) = item.as_array_of_tables() else {
        r.wrong_type(span, "plane", "an array of tables `[[plane]]`", &r.describe(item));
        return None;
    };
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let names: Vec<String> = (0..arr.len()).map(|i| format!("plane[{i}]")).collect();
    let mut planes = Vec::new();
    let mut ok = true;
    for (i, pt) in arr.iter().enumerate() {
        let t = &Tab::new(names[i].clone(), pt, pt.span());
        r.reject_unknown_fields(
            t,
            &[
                "name", "point", "normal", "u_axis", "extent", "texture", "image", "tile_size", "feature_size", "octaves",
                "persistence", "contrast", "intensity",
            ],
        );
        let pname = match r.string(t, "name", "a string") {
            Ok(Some((s, _))) => Some(s.to_string()),
            Ok(None) => Some(format!("plane{i}")),
            Err(_) => None,
        };
        let point = r.req_array::<3>(t, "point", COORD);
        let normal = r.req_array::<3>(t, "normal", FloatRange::closed(-1e3, 1e3));
        let u_axis = r.float_array::<3>(t, "u_axis", FloatRange::closed(-1e3, 1e3));
        let extent = r.req_array::<2>(t, "extent", FloatRange::above(0.0, 1e4));
        let intensity = r.float_array::<2>(t, "intensity", FloatRange::closed(0.0, 1.0));
        let image = r.string(t, "image", "a string (a PGM path relative to the scene file)");
        let texture = r.string(t, "texture", "a string, one of: noise, image");
        let tile = r.float_array::<2>(t, "tile_size", FloatRange::above(0.0, 1e4));
        let fs = r.opt_float(t, "feature_size", FloatRange::above(0.0, 1e3));
        let oct = t.get("octaves").map(|_| r.int(t, "octaves", 1..=8, None));
        let pers = r.opt_float(t, "persistence", FloatRange::closed(0.0, 1.0));
        let con = r.opt_float(t, "contrast", FloatRange::closed(0.0, 10.0));
        let (Some(pname), Some((point, _)), Some((normal, nspan)), Ok(u_axis), Some((extent, _)), Ok(intensity), Ok(image), Ok(texture), Ok(tile), Ok(fs), Ok(pers), Ok(con)) =
            (pname, point, normal, u_axis, extent, intensity, image, texture, tile, fs, pers, con)
        else {
            ok = false;
            continue;
        };
        let octaves = match oct {
            None => 4,
            Some(Some(o)) => o as u32,
            Some(None) => {
                ok = false;
                continue;
            }
        };
        let n = Vector3::from(normal);
        if n.norm() < 1e-9 {
            r.bad(nspan, &format!("{}.normal", names[i]), format!("field `{}.normal` must not be the zero vector", names[i]));
            ok = false;
            continue;
        }
        let n = n.normalize();
        let u_given = u_axis.map(|u| (Vector3::from(u.0), u.1));
        let u = match u_given {
            Some((u, uspan)) => {
                let p = u - n * n.dot(&u);
                if p.norm() < 1e-6 * u.norm().max(1e-300) || u.norm() < 1e-9 {
                    r.bad(uspan, &format!("{}.u_axis", names[i]), format!("field `{}.u_axis` must not be zero or along the normal", names[i]));
                    ok = false;
                    continue;
                }
                p.normalize()
            }
            None => {
                let x = Vector3::x();
                let p = x - n * n.dot(&x);
                if p.norm() > 0.1 {
                    p.normalize()
                } else {
                    let z = Vector3::z();
                    (z - n * n.dot(&z)).normalize()
                }
            }
        };
        let intensity = intensity.map(|v| v.0).unwrap_or([0.05, 1.0]);
        let kind = match (texture, image.clone()) {
            (Some(("noise", _)), None) | (None, None) => "noise",
            (Some(("image", _)), Some(_)) | (None, Some(_)) => "image",
            (Some(("image", tspan)), None) => {
                r.bad(tspan, &format!("{}.image", names[i]), format!("`{}.texture = \"image\"` needs `image = \"path.pgm\"`", names[i]));
                ok = false;
                continue;
            }
            (Some(("noise", _)), Some((_, ispan))) => {
                r.bad(ispan, &format!("{}.image", names[i]), format!("`{}.image` cannot be used with `texture = \"noise\"`", names[i]));
                ok = false;
                continue;
            }
            (Some((other, tspan)), _) => {
                r.bad(tspan, &format!("{}.texture", names[i]), format!("field `{}.texture` = {} is not one of: noise, image", names[i], quote(other)));
                ok = false;
                continue;
            }
        };
        let texture = if kind == "noise" {
            for (key, present) in [("tile_size", tile.is_some())] {
                if present {
                    r.bad(t.span(), &format!("{}.{key}", names[i]), format!("`{}.{key}` applies only to image textures", names[i]));
                    ok = false;
                }
            }
            TextureSpec::Noise {
                feature_size: fs.unwrap_or(0.2),
                octaves,
                persistence: pers.unwrap_or(0.5),
                contrast: con.unwrap_or(2.0),
                seed: splitmix(seed ^ splitmix(i as u64 + 1)),
            }
        } else {
            let mut bad = false;
            for (key, present) in [("feature_size", fs.is_some()), ("octaves", oct.is_some()), ("persistence", pers.is_some()), ("contrast", con.is_some())] {
                if present {
                    r.bad(t.span(), &format!("{}.{key}", names[i]), format!("`{}.{key}` applies only to noise textures", names[i]));
                    bad = true;
                }
            }
            let (rel, ispan) = image.expect("image kind has an image");
            let full = base.join(rel);
            match slamhdl_golden::pgm::read_pgm(&full) {
                Ok(img) if img.width >= 2 && img.height >= 2 && !bad => TextureSpec::Image {
                    path: full,
                    image: Arc::new(img),
                    tile_size: tile.map(|v| v.0).unwrap_or(extent),
                },
                Ok(_) if bad => {
                    ok = false;
                    continue;
                }
                Ok(img) => {
                    r.bad(ispan, &format!("{}.image", names[i]), format!("image `{}` is {}x{}; at least 2x2 is needed", full.display(), img.width, img.height));
                    ok = false;
                    continue;
                }
                Err(e) => {
                    r.bad(ispan, &format!("{}.image", names[i]), format!("cannot read image `{}`: {e}", full.display()));
                    ok = false;
                    continue;
                }
            }
        };
        planes.push(PlaneSpec { name: pname, point: Vector3::from(point), normal: n, u_axis: u, extent, texture, intensity });
    }
    if arr.is_empty() {
        r.bad(span, "plane", "a scene needs at least one `[[plane]]`".to_string());
        return None;
    }
    if ok {
        Some(planes)
    } else {
        None
    }
}

impl Motion {
    /// The true pose T_w_c at time `t` in [0, duration]; `None` if a look-at
    /// is degenerate there.
    pub fn pose(&self, t: f64, duration: f64) -> Option<nalgebra::Isometry3<f64>> {
        use nalgebra::{Isometry3, Translation3};
        let a = if duration > 0.0 { (t / duration).clamp(0.0, 1.0) } else { 0.0 };
        match self {
            Motion::Linear { start, end, orientation } => {
                let p = start + (end - start) * a;
                let q = orientation_at(orientation, &((start + end) / 2.0))?;
                Some(Isometry3::from_parts(Translation3::from(p), q))
            }
            Motion::Arc { center, radius, start_deg, end_deg, look_at, up } => {
                let ang = (start_deg + (end_deg - start_deg) * a).to_radians();
                let p = center + Vector3::new(ang.sin(), 0.0, -ang.cos()) * *radius;
                let q = super::math::look_at(&p, look_at, up)?;
                Some(Isometry3::from_parts(Translation3::from(p), q))
            }
            Motion::Keyframes(kfs) => {
                let i = kfs.partition_point(|k| k.t <= t).clamp(1, kfs.len() - 1);
                let (k0, k1) = (&kfs[i - 1], &kfs[i]);
                let iso = |k: &Keyframe| -> Option<Isometry3<f64>> {
                    Some(Isometry3::from_parts(Translation3::from(k.position), orientation_at(&k.orientation, &k.position)?))
                };
                let (p0, p1) = (iso(k0)?, iso(k1)?);
                if t <= k0.t {
                    return Some(p0);
                }
                if t >= k1.t {
                    return Some(p1);
                }
                Some(crate::pose::interpolate_se3(&p0, &p1, (t - k0.t) / (k1.t - k0.t)))
            }
        }
    }

    /// Times at which the motion changes its twist (keyframe times), to be
    /// included in the written trajectory.
    pub fn knot_times(&self) -> Vec<f64> {
        match self {
            Motion::Keyframes(k) => k.iter().map(|k| k.t).collect(),
            _ => Vec::new(),
        }
    }
}
