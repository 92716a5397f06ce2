//! Camera poses and their interpolation on SE(3).

use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::error::{InputError, InputErrorKind};

/// One sample of a trajectory: the pose T_w_c of the camera in the world at
/// time `t` (seconds), as a row of `groundtruth.txt` gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSample {
    /// Time in seconds.
    pub t: f64,
    /// The camera's optical centre in the world frame.
    pub position: Vector3<f64>,
    /// The rotation from camera to world coordinates.
    pub orientation: UnitQuaternion<f64>,
}

impl PoseSample {
    /// The pose as an isometry T_w_c.
    pub fn isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.position), self.orientation)
    }

    /// A sample from an isometry T_w_c.
    pub fn from_isometry(t: f64, iso: &Isometry3<f64>) -> Self {
        PoseSample {
            t,
            position: iso.translation.vector,
            orientation: iso.rotation,
        }
    }
}

/// A camera trajectory: at least two samples with strictly increasing,
/// finite times.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    samples: Vec<PoseSample>,
}

/// The largest deviation of a quaternion's norm from 1 that is accepted (and
/// normalised away); beyond it a row is more likely in the wrong column order.
pub const QUATERNION_NORM_TOLERANCE: f64 = 0.1;

/// Checks one sample; `Err` is the message.
pub(crate) fn check_sample(s: &PoseSample, prev_t: Option<f64>) -> Result<PoseSample, (InputErrorKind, String)> {
    if !s.t.is_finite() {
        return Err((InputErrorKind::NonFinite, format!("timestamp {} is not finite", s.t)));
    }
    if !(s.position.iter().all(|v| v.is_finite())) {
        return Err((
            InputErrorKind::NonFinite,
            format!(
                "position ({}, {}, {}) is not finite",
                s.position.x, s.position.y, s.position.z
            ),
        ));
    }
    let q = s.orientation.quaternion();
    check_quaternion(q.i, q.j, q.k, q.w)?;
    if let Some(p) = prev_t {
        if s.t <= p {
            return Err((
                InputErrorKind::Unsorted,
                format!(
                    "timestamp {} is not after the previous sample's {} (trajectory timestamps must be strictly increasing)",
                    s.t, p
                ),
            ));
        }
    }
    // Normalise only when needed, so that unit quaternions pass unchanged.
    let orientation = if is_unit(q) { s.orientation } else { UnitQuaternion::new_normalize(*q) };
    Ok(PoseSample { t: s.t, position: s.position, orientation })
}

/// Whether `q` is of unit norm to rounding (then it is kept bit for bit, so
/// that written unit quaternions read back unchanged).
fn is_unit(q: &Quaternion<f64>) -> bool {
    (q.norm_squared() - 1.0).abs() <= 8.0 * f64::EPSILON
}

/// Checks a quaternion given as `qx qy qz qw`.
pub(crate) fn check_quaternion(qx: f64, qy: f64, qz: f64, qw: f64) -> Result<UnitQuaternion<f64>, (InputErrorKind, String)> {
    let q = Quaternion::new(qw, qx, qy, qz);
    if !(qx.is_finite() && qy.is_finite() && qz.is_finite() && qw.is_finite()) {
        return Err((
            InputErrorKind::NonFinite,
            format!("quaternion (qx qy qz qw) = ({qx} {qy} {qz} {qw}) is not finite"),
        ));
    }
    let n = q.norm();
    if (n - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err((
            InputErrorKind::InvalidValue,
            format!(
                "quaternion (qx qy qz qw) = ({qx} {qy} {qz} {qw}) has norm {n}, expected a unit quaternion \
                 (within {QUATERNION_NORM_TOLERANCE}; the columns are `t px py pz qx qy qz qw`)"
            ),
        ));
    }
    if is_unit(&q) {
        return Ok(UnitQuaternion::new_unchecked(q));
    }
    Ok(UnitQuaternion::new_normalize(q))
}

impl Trajectory {
    /// A trajectory of `samples`: at least two, finite, with strictly
    /// increasing times; quaternions within [`QUATERNION_NORM_TOLERANCE`] of
    /// unit norm are normalised. Errors name the sample's index (as line
    /// `index + 1` of a pseudo-file `<trajectory>`).
    pub fn new(samples: Vec<PoseSample>) -> Result<Trajectory, InputError> {
        Self::from_lines(Path::new("<trajectory>"), samples, None)
    }

    /// Like [`Trajectory::new`], with errors naming `path` and, for sample
    /// `i`, the line `lines[i]` (or `i + 1`).
    pub(crate) fn from_lines(path: &Path, samples: Vec<PoseSample>, lines: Option<&[usize]>) -> Result<Trajectory, InputError> {
        if samples.len() < 2 {
            return Err(InputError::file(
                path,
                InputErrorKind::Empty,
                format!(
                    "a trajectory needs at least 2 pose samples (`t px py pz qx qy qz qw`), found {}",
                    samples.len()
                ),
            ));
        }
        let mut out = Vec::with_capacity(samples.len());
        let mut prev = None;
        for (i, s) in samples.iter().enumerate() {
            let line = lines.and_then(|l| l.get(i).copied()).unwrap_or(i + 1);
            let s = check_sample(s, prev).map_err(|(k, m)| InputError::line(path, line, k, m))?;
            prev = Some(s.t);
            out.push(s);
        }
        Ok(Trajectory { samples: out })
    }

    /// The samples, sorted by time.
    pub fn samples(&self) -> &[PoseSample] {
        &self.samples
    }

    /// The times of the first and the last sample.
    pub fn time_span(&self) -> (f64, f64) {
        (self.samples[0].t, self.samples[self.samples.len() - 1].t)
    }

    /// The middle of the time span (the default reference time of EMVS).
    pub fn mid_time(&self) -> f64 {
        let (a, b) = self.time_span();
        a + 0.5 * (b - a)
    }

    /// Whether `t` lies in the closed time span.
    pub fn contains(&self, t: f64) -> bool {
        let (a, b) = self.time_span();
        t >= a && t <= b
    }

    /// The pose T_w_c at time `t`, interpolated on SE(3) between the two
    /// neighbouring samples: T0 * exp(a * log(T0^-1 T1)), a = (t - t0) / (t1 - t0).
    /// Exactly the sample's pose at a sample's time; `None` outside the
    /// span (or for a NaN `t`).
    pub fn pose_at(&self, t: f64) -> Option<Isometry3<f64>> {
        let (a, b) = self.time_span();
        if !(t >= a && t <= b) {
            return None;
        }
        // First sample with time > t.
        let i = self.samples.partition_point(|s| s.t <= t);
        let s0 = &self.samples[i - 1];
        if s0.t == t || i == self.samples.len() {
            return Some(s0.isometry());
        }
        let s1 = &self.samples[i];
        let alpha = (t - s0.t) / (s1.t - s0.t);
        Some(interpolate_se3(&s0.isometry(), &s1.isometry(), alpha))
    }
}

/// The skew-symmetric matrix of `w`: `hat(w) * v = w x v`.
fn hat(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

/// The left Jacobian V(w) of SO(3): exp of the twist (w, u) has translation V(w) u.
fn so3_left_jacobian(w: &Vector3<f64>) -> Matrix3<f64> {
    let th2 = w.norm_squared();
    let wx = hat(w);
    let (b, c) = if th2 < 1e-10 {
        // Taylor series: (1 - cos)/th^2 and (th - sin)/th^3.
        (0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0)
    } else {
        let th = th2.sqrt();
        ((1.0 - th.cos()) / th2, (th - th.sin()) / (th2 * th))
    };
    Matrix3::identity() + wx * b + wx * wx * c
}

/// The rotation vector (axis times angle, angle in [0, pi]) of `q`.
fn so3_log(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let mut qq = *q.quaternion();
    if qq.w < 0.0 {
        qq = -qq;
    }
    let v = qq.imag();
    let s = v.norm();
    if s < 1e-12 {
        // angle ~ 2 s / w; the vector is ~ 2 v.
        return v * (2.0 / qq.w.max(1e-300));
    }
    let angle = 2.0 * s.atan2(qq.w);
    v * (angle / s)
}

/// T0 * exp(alpha * log(T0^-1 T1)) on SE(3).
pub fn interpolate_se3(t0: &Isometry3<f64>, t1: &Isometry3<f64>, alpha: f64) -> Isometry3<f64> {
    if alpha == 0.0 {
        return *t0;
    }
    let rel = t0.inverse() * t1;
    let w = so3_log(&rel.rotation);
    let v = so3_left_jacobian(&w);
    // u = V^-1 t; V is invertible for angles below 2 pi (always here).
    let u = v
        .try_inverse()
        .map(|vi| vi * rel.translation.vector)
        .unwrap_or(rel.translation.vector);
    let wa = w * alpha;
    let ra = UnitQuaternion::from_scaled_axis(wa);
    let ta = so3_left_jacobian(&wa) * (u * alpha);
    t0 * Isometry3::from_parts(Translation3::from(ta), ra)
}
