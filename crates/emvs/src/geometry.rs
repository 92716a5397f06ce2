//! Geometry of the DSI: the virtual camera `Kv`, the depth planes, and the
//! per-packet back-projection (`H_z0` and `phi`), as in the EMVS reference
//! implementation and Eventor's two-step back-projection.
//!
//! # Frames
//!
//! - `w`: the world. Poses are `T_w_c` (camera to world).
//! - `rv`: the reference view, the camera frame whose image plane is the DSI.
//!   Camera frames are x right, y down, z forward (optical axis).
//! - `ev`: the event camera at the time of a packet.
//!
//! For a packet, `T_rv_ev = T_rv_w * T_w_ev` and `T_ev_rv = T_rv_ev^-1 = (R, t)`,
//! so a point maps as `X_ev = R X_rv + t`. The event camera's optical centre
//! in the reference frame is `C = -R^T t`.
//!
//! # Virtual camera
//!
//! `Kv = [[f, 0, cx_v], [0, f, cy_v], [0, 0, 1]]` with `f = fx` of the real
//! camera, `cx_v = dim_x / 2`, `cy_v = dim_y / 2` ([`VirtualCamera`]).
//!
//! # Depth planes ([`depth_planes`])
//!
//! `N = dim_z` planes `z_0 .. z_{N-1}`:
//! - inverse spacing: `inv_i = 1/max + i/m`, `m = N / (1/min - 1/max)`,
//!   `z_i = 1/inv_i`; so `z_0 = max` and `min` itself is never reached;
//! - linear spacing: `z_i = min + i (max - min) / N`; so `z_0 = min`.
//!
//! # Canonical back-projection (CP, Eventor's `PE_Z0`)
//!
//! A point on the plane `Z = z0` of the reference view with virtual pixel
//! `(X0, Y0)` is `X_rv = z0 Kv^-1 [X0, Y0, 1]^T`, and
//! `X_ev = R X_rv + t = (z0 R + t e3^T) Kv^-1 [X0, Y0, 1]^T`.
//! So `H_z0^-1 = z0 R + t e3^T` (R scaled by z0 with t added to its third
//! column) maps the plane to the event camera, in pixels
//! `H_px^-1 = K H_z0^-1 Kv^-1`, and `H = H_px = (H_px^-1)^-1` maps a
//! rectified event pixel `(x, y)` to the plane:
//! `p = H [x, y, 1]^T`, `(X0, Y0) = (p0 / p2, p1 / p2)`. Since
//! `H_px^-1 [X0, Y0, 1]^T = Z_ev [x, y, 1]^T` (`Z_ev` the depth of the plane
//! point in the event camera), `p2 = 1 / Z_ev` for the exact inverse; `H`
//! is only divided by the positive `|p2(0, 0)|`, so `p2 > 0` exactly where
//! the event's ray meets the plane in front of the camera.
//! `det(H_z0^-1) = z0^2 (z0 - C_z)`: `H` exists unless the event camera's
//! centre lies on the plane `Z = z0`.
//!
//! # Proportional back-projection (PP, Eventor's `PE_Zi`)
//!
//! The viewing ray of the event through `C` meets plane `Z = z_i` at
//! `P_i = C + s (P_0 - C)`, `s = (z_i - C_z) / (z0 - C_z)`. Projecting with
//! `Kv` gives, per plane,
//! `a = z0 (z_i - C_z)`, `bx = (z0 - z_i)(C_x f + C_z cx_v)`,
//! `by = (z0 - z_i)(C_y f + C_z cy_v)`, `d = z_i (z0 - C_z)`, and
//! `X_i = phi_a X0 + phi_bx`, `Y_i = phi_a Y0 + phi_by` with
//! `phi = (a/d, bx/d, by/d)`. `phi` is the same for both coordinates'
//! scale; one triple per packet and plane.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};
use serde::Serialize;

use crate::config::Spacing;

/// The pinhole camera of the DSI (no distortion).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct VirtualCamera {
    /// Focal length in pixels (both axes): `fx` of the real camera.
    pub f: f64,
    /// Principal point x: `dim_x / 2`.
    pub cx: f64,
    /// Principal point y: `dim_y / 2`.
    pub cy: f64,
    /// DSI width (pixels).
    pub width: u32,
    /// DSI height (pixels).
    pub height: u32,
}

impl VirtualCamera {
    /// `Kv` for a DSI of `dim_x x dim_y` and a real camera of focal length `fx`.
    pub fn new(fx: f64, dim_x: u32, dim_y: u32) -> Self {
        VirtualCamera { f: fx, cx: f64::from(dim_x) / 2.0, cy: f64::from(dim_y) / 2.0, width: dim_x, height: dim_y }
    }

    /// The matrix `Kv`.
    pub fn k(&self) -> Matrix3<f64> {
        Matrix3::new(self.f, 0.0, self.cx, 0.0, self.f, self.cy, 0.0, 0.0, 1.0)
    }

    /// `Kv^-1` (closed form).
    pub fn k_inv(&self) -> Matrix3<f64> {
        let fi = 1.0 / self.f;
        Matrix3::new(fi, 0.0, -self.cx * fi, 0.0, fi, -self.cy * fi, 0.0, 0.0, 1.0)
    }

    /// The virtual pixel of a point in the reference frame (`None` if `z <= 0`).
    pub fn project(&self, p: &Point3<f64>) -> Option<(f64, f64)> {
        (p.z > 0.0).then(|| (self.f * p.x / p.z + self.cx, self.f * p.y / p.z + self.cy))
    }

    /// The point at depth `z` (along the optical axis) seen at virtual pixel `(x, y)`:
    /// `z Kv^-1 [x, y, 1]^T`.
    pub fn back_project(&self, x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new((x - self.cx) / self.f * z, (y - self.cy) / self.f * z, z)
    }
}

/// The depths of the `n` planes between `min` and `max` (see the module doc).
/// Plane 0 is `z0` of the canonical back-projection.
pub fn depth_planes(min: f64, max: f64, n: usize, spacing: Spacing) -> Vec<f64> {
    match spacing {
        Spacing::Inverse => {
            let m = n as f64 / (1.0 / min - 1.0 / max);
            (0..n).map(|i| 1.0 / (1.0 / max + i as f64 / m)).collect()
        }
        Spacing::Linear => {
            let step = (max - min) / n as f64;
            (0..n).map(|i| min + i as f64 * step).collect()
        }
    }
}

/// Why a packet's geometry cannot be computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum GeometryError {
    /// The event camera's optical centre lies (numerically) on the plane
    /// `Z = z0`, so `H_z0` is singular and `d = 0`.
    #[error("the event camera's centre lies on the plane Z = z0 (H_z0 is singular)")]
    CentreOnCanonicalPlane,
    /// The pose or intrinsics gave a non-finite `H` or `phi`.
    #[error("the packet geometry is not finite")]
    NotFinite,
}

/// The per-packet constants of the two-step back-projection.
#[derive(Debug, Clone, PartialEq)]
pub struct PacketGeometry {
    /// `H = H_px`: rectified event pixel to virtual pixel on plane `Z = z0`
    /// (homogeneous), scaled by a **positive** factor so that `|h[(2, 2)]| = 1`
    /// when it is non-zero. Positive: `H [x, y, 1]^T = [X0, Y0, 1]^T / Z_ev`
    /// times that factor, so `w' = p2 > 0` exactly when the plane point of
    /// the event's ray lies in front of the event camera (the quantized
    /// engine's `w' <= 0` rule relies on it).
    pub h: Matrix3<f64>,
    /// Per plane `i`: `[phi_a, phi_bx, phi_by] = [a/d, bx/d, by/d]`.
    pub phi: Vec<[f64; 3]>,
    /// `C`: the event camera's optical centre in the reference frame (metres).
    pub centre: Vector3<f64>,
    /// `z0 = depths[0]`.
    pub z0: f64,
}

/// `H_z0` and `phi` of one packet: a pure function of the real camera's `K`,
/// the virtual camera, the packet's pose relative to the reference view
/// (`T_rv_ev`) and the plane depths (plane 0 is `z0`). See the module doc
/// for the formulas.
///
/// This is the only per-packet computation of every engine: a quantized
/// engine quantizes its `h` and `phi`.
pub fn packet_geometry(
    k: &Matrix3<f64>,
    kv: &VirtualCamera,
    t_rv_ev: &Isometry3<f64>,
    depths: &[f64],
) -> Result<PacketGeometry, GeometryError> {
    let z0 = depths.first().copied().unwrap_or(1.0);
    let t_ev_rv = t_rv_ev.inverse();
    let r = t_ev_rv.rotation.to_rotation_matrix().into_inner();
    let t = t_ev_rv.translation.vector;
    // C = -R^T t (equivalently the translation of T_rv_ev).
    let c = -(r.transpose() * t);
    let dz = z0 - c.z;
    if dz.is_nan() || dz.abs() <= 1e-9 * z0.abs().max(1e-9) {
        return Err(if dz.is_finite() { GeometryError::CentreOnCanonicalPlane } else { GeometryError::NotFinite });
    }
    let mut h_inv = r * z0;
    h_inv.set_column(2, &(h_inv.column(2) + t));
    let h_inv_px = k * h_inv * kv.k_inv();
    let mut h = h_inv_px.try_inverse().ok_or(GeometryError::CentreOnCanonicalPlane)?;
    // |h22| = 1 by a positive factor, so that w' = c / Z_ev keeps its sign
    // (the float engine's p0 / w' never sees the sign: negating every entry
    // negates p0 and w' exactly)
    if h[(2, 2)] != 0.0 {
        h /= h[(2, 2)].abs();
    }
    let phi: Vec<[f64; 3]> = depths
        .iter()
        .map(|&zi| {
            let a = z0 * (zi - c.z);
            let bx = (z0 - zi) * (c.x * kv.f + c.z * kv.cx);
            let by = (z0 - zi) * (c.y * kv.f + c.z * kv.cy);
            let d = zi * dz;
            [a / d, bx / d, by / d]
        })
        .collect();
    if !h.iter().all(|v| v.is_finite()) || !phi.iter().flatten().all(|v| v.is_finite()) {
        return Err(GeometryError::NotFinite);
    }
    Ok(PacketGeometry { h, phi, centre: c, z0 })
}

/// CP: `(X0, Y0)` of a rectified event pixel through `H` (`None` when
/// `p2 = 0` or the result is not finite).
pub fn canonical_point(h: &Matrix3<f64>, x: f64, y: f64) -> Option<(f64, f64)> {
    let p = h * Vector3::new(x, y, 1.0);
    let (u, v) = (p.x / p.z, p.y / p.z);
    (u.is_finite() && v.is_finite()).then_some((u, v))
}

/// PP: `(X_i, Y_i) = (phi_a X0 + phi_bx, phi_a Y0 + phi_by)`.
pub fn plane_point(phi: &[f64; 3], x0: f64, y0: f64) -> (f64, f64) {
    (phi[0] * x0 + phi[1], phi[0] * y0 + phi[2])
}

/// The pinhole projection `K X / Z` of a point in a camera frame.
pub fn project_k(k: &Matrix3<f64>, p: &Point3<f64>) -> Option<(f64, f64)> {
    let q = k * p.coords;
    (p.z > 0.0).then(|| (q.x / q.z, q.y / q.z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    /// K = Kv: fx = fy = 200, cx = 120, cy = 90 (a 240 x 180 DSI).
    fn k200() -> (Matrix3<f64>, VirtualCamera) {
        let kv = VirtualCamera::new(200.0, 240, 180);
        (kv.k(), kv)
    }

    fn assert_mat(a: &Matrix3<f64>, b: &Matrix3<f64>, tol: f64) {
        assert!((a - b).abs().max() < tol, "\n{a}\n!=\n{b}");
    }

    fn pose(c: [f64; 3], rot: UnitQuaternion<f64>) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::new(c[0], c[1], c[2]), rot)
    }

    #[test]
    fn hand_computed_lateral_translation() {
        // Event camera at C = (0.1, 0, 0) in the reference frame, same
        // orientation: R = I, t = -C = (-0.1, 0, 0). z0 = 5.
        // H_z0^-1 = 5 I + t e3^T = [[5,0,-0.1],[0,5,0],[0,0,5]].
        // K H_z0^-1 Kv^-1 = [[5,0,-20],[0,5,0],[0,0,5]] (row 0: 200*(-3.1) + 120*5 = -20),
        // so H = [[0.2,0,0.8],[0,0.2,0],[0,0,0.2]] ~ [[1,0,4],[0,1,0],[0,0,1]]:
        // a pixel moves 4 px = f * 0.1 / 5 to the right.
        // Plane z = 2.5: a = 5 * 2.5 = 12.5, bx = (5 - 2.5)(0.1 * 200) = 50,
        // by = 0, d = 2.5 * 5 = 12.5, so phi = (1, 4, 0): X_i = X0 + 4 = x + 8 = x + f * 0.1 / 2.5.
        let (k, kv) = k200();
        let g = packet_geometry(&k, &kv, &pose([0.1, 0.0, 0.0], UnitQuaternion::identity()), &[5.0, 2.5]).unwrap();
        assert_mat(&g.h, &Matrix3::new(1.0, 0.0, 4.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), 1e-12);
        assert!((g.centre - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-15);
        let want = [[1.0, 0.0, 0.0], [1.0, 4.0, 0.0]];
        for (p, w) in g.phi.iter().zip(want) {
            for j in 0..3 {
                assert!((p[j] - w[j]).abs() < 1e-12, "{p:?} vs {w:?}");
            }
        }
    }

    #[test]
    fn hand_computed_forward_translation() {
        // C = (0, 0.2, 1), R = I, t = (0, -0.2, -1), z0 = 5, z1 = 2.
        // H_z0^-1 = [[5,0,0],[0,5,-0.2],[0,0,4]];
        // H_z0^-1 Kv^-1 = [[0.025,0,-3],[0,0.025,-2.45],[0,0,4]];
        // K (...) = [[5,0,-120],[0,5,-130],[0,0,4]]; its inverse is
        // [[0.2,0,6],[0,0.2,6.5],[0,0,0.25]] ~ [[0.8,0,24],[0,0.8,26],[0,0,1]].
        // Check: the principal ray (120, 90) from C hits Z = 5 at (0, 0.2, 5),
        // virtual pixel (120, 90 + 200 * 0.2 / 5) = (120, 98) = (0.8*120+24, 0.8*90+26).
        // Plane 2: a = 5 (2 - 1) = 5, bx = (5-2)(0 + 1*120) = 360,
        // by = (5-2)(0.2*200 + 1*90) = 390, d = 2 (5 - 1) = 8:
        // phi = (0.625, 45, 48.75); (120, 98) -> (120, 110) = (120, 90 + 200*0.2/2).
        let (k, kv) = k200();
        let g = packet_geometry(&k, &kv, &pose([0.0, 0.2, 1.0], UnitQuaternion::identity()), &[5.0, 2.0]).unwrap();
        assert_mat(&g.h, &Matrix3::new(0.8, 0.0, 24.0, 0.0, 0.8, 26.0, 0.0, 0.0, 1.0), 1e-12);
        let p = g.phi[1];
        assert!((p[0] - 0.625).abs() < 1e-12 && (p[1] - 45.0).abs() < 1e-12 && (p[2] - 48.75).abs() < 1e-12, "{p:?}");
        let (x0, y0) = canonical_point(&g.h, 120.0, 90.0).unwrap();
        assert!((x0 - 120.0).abs() < 1e-12 && (y0 - 98.0).abs() < 1e-12);
        let (xi, yi) = plane_point(&p, x0, y0);
        assert!((xi - 120.0).abs() < 1e-12 && (yi - 110.0).abs() < 1e-12);
        // plane 0 is the canonical plane itself: phi = (1, 0, 0)
        assert_eq!(g.phi[0], [1.0, 0.0, 0.0]);
    }

    #[test]
    fn identity_pose_with_kv_equal_k_gives_identity_h() {
        let (k, kv) = k200();
        let g = packet_geometry(&k, &kv, &Isometry3::identity(), &depth_planes(0.5, 5.0, 100, Spacing::Inverse)).unwrap();
        assert_mat(&g.h, &Matrix3::identity(), 1e-12);
        // C = 0: a = z0 zi, b = 0, d = zi z0, so phi = (1, 0, 0) on every plane.
        for p in &g.phi {
            assert!((p[0] - 1.0).abs() < 1e-12 && p[1].abs() < 1e-12 && p[2].abs() < 1e-12);
        }
    }

    #[test]
    fn points_on_planes_project_back_onto_themselves() {
        // A real camera different from Kv, a general pose: a 3-D point on
        // plane z_i seen by the event camera at pixel (x, y) goes through H
        // and phi_i to its own virtual pixel.
        let k = Matrix3::new(198.0, 0.0, 118.5, 0.0, 197.0, 92.25, 0.0, 0.0, 1.0);
        let kv = VirtualCamera::new(198.0, 240, 180);
        let depths = depth_planes(0.4, 6.0, 64, Spacing::Inverse);
        let rot = UnitQuaternion::from_euler_angles(0.05, -0.08, 0.3);
        let t_rv_ev = pose([0.12, -0.07, 0.25], rot);
        let g = packet_geometry(&k, &kv, &t_rv_ev, &depths).unwrap();
        assert!((g.centre - Vector3::new(0.12, -0.07, 0.25)).norm() < 1e-12);
        let t_ev_rv = t_rv_ev.inverse();
        for (i, &zi) in depths.iter().enumerate() {
            for &(u, v) in &[(10.0, 20.0), (120.0, 90.0), (230.5, 170.25), (60.0, 150.0)] {
                let p_rv = kv.back_project(u, v, zi);
                let p_ev = t_ev_rv * p_rv;
                let (x, y) = project_k(&k, &p_ev).unwrap();
                let (x0, y0) = canonical_point(&g.h, x, y).unwrap();
                let (xi, yi) = plane_point(&g.phi[i], x0, y0);
                assert!((xi - u).abs() < 1e-8 && (yi - v).abs() < 1e-8, "plane {i}: ({xi}, {yi}) vs ({u}, {v})");
            }
        }
    }

    #[test]
    fn w_is_positive_exactly_in_front_of_the_event_camera() {
        // Strongly rotated event cameras: for some, the ray of pixel (0, 0)
        // meets the plane Z = z0 behind the camera (h22 < 0 before the
        // normalisation), and the sign of p2 must still be that of Z_ev.
        let (k, kv) = k200();
        let depths = [2.0, 1.0];
        let mut negative_h22 = 0;
        for i in 0..60 {
            let a = i as f64 * 0.05;
            let rot = UnitQuaternion::from_euler_angles(0.7 * a.sin(), -1.2 + a, 0.4 * a.cos());
            let t_rv_ev = pose([0.3 * a.cos(), -0.2, 0.5 * a.sin()], rot);
            let Ok(g) = packet_geometry(&k, &kv, &t_rv_ev, &depths) else { continue };
            let (mut pos, mut neg) = (0, 0);
            for y in (0..180).step_by(15) {
                for x in (0..240).step_by(15) {
                    let (x, y) = (x as f64, y as f64);
                    let w = g.h[(2, 0)] * x + g.h[(2, 1)] * y + g.h[(2, 2)];
                    // the ray in the reference frame and its depth s on Z = z0
                    let dir_ev = k.try_inverse().unwrap() * Vector3::new(x, y, 1.0);
                    let dir = t_rv_ev.rotation * dir_ev;
                    let s = (depths[0] - g.centre.z) / dir.z;
                    if s.abs() > 1e-6 && w.abs() > 1e-12 {
                        assert_eq!(w > 0.0, s > 0.0, "pose {i}, pixel ({x}, {y}): w' = {w}, Z_ev = {s}");
                        if s > 0.0 { pos += 1 } else { neg += 1 }
                    }
                }
            }
            if pos > 0 && neg > 0 && g.h[(2, 2)] < 0.0 {
                negative_h22 += 1;
            }
        }
        assert!(negative_h22 > 0, "no pose with h22 < 0 and the horizon in the image");
    }

    #[test]
    fn centre_on_the_canonical_plane_is_an_error() {
        let (k, kv) = k200();
        let r = packet_geometry(&k, &kv, &pose([0.0, 0.0, 5.0], UnitQuaternion::identity()), &[5.0, 2.0]);
        assert_eq!(r.unwrap_err(), GeometryError::CentreOnCanonicalPlane);
        let nan = pose([f64::NAN, 0.0, 0.0], UnitQuaternion::identity());
        assert!(packet_geometry(&k, &kv, &nan, &[5.0, 2.0]).is_err());
    }

    #[test]
    fn plane_spacing() {
        // inverse: 1/z_i = 1/max + i (1/min - 1/max) / N
        let d = depth_planes(0.5, 5.0, 100, Spacing::Inverse);
        assert_eq!(d.len(), 100);
        assert!((d[0] - 5.0).abs() < 1e-12);
        let step = (1.0 / 0.5 - 1.0 / 5.0) / 100.0;
        for (i, z) in d.iter().enumerate() {
            assert!((1.0 / z - (0.2 + i as f64 * step)).abs() < 1e-12);
        }
        assert!(d[99] > 0.5 && (1.0 / d[99] - (2.0 - step)).abs() < 1e-12);
        assert!(d.windows(2).all(|w| w[1] < w[0]));
        // 4 planes between 1 and 2 m: inv = 0.5, 0.625, 0.75, 0.875
        let d4 = depth_planes(1.0, 2.0, 4, Spacing::Inverse);
        for (z, inv) in d4.iter().zip([0.5, 0.625, 0.75, 0.875]) {
            assert!((z - 1.0 / inv).abs() < 1e-12);
        }
        // linear: z_i = min + i (max - min) / N
        assert_eq!(depth_planes(1.0, 2.0, 4, Spacing::Linear), vec![1.0, 1.25, 1.5, 1.75]);
    }
}
