//! Ray casting of textured planes.

use nalgebra::{Isometry3, Vector3};

use super::config::Scene;
use super::texture::Texture;

/// One plane, ready for ray casting.
#[derive(Debug, Clone)]
pub(crate) struct PlaneGeom {
    pub p0: Vector3<f64>,
    pub n: Vector3<f64>,
    pub u: Vector3<f64>,
    pub v: Vector3<f64>,
    pub half: [f64; 2],
    pub tex: Texture,
}

/// A plane seen from one camera pose: everything per frame, in the camera frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlaneView {
    /// Normal, u and v axes in the camera frame.
    n: Vector3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
    /// n . (p0 - o): the ray parameter is c / (n . d).
    c: f64,
    /// u . (o - p0), v . (o - p0): local coordinates of the camera centre.
    au: f64,
    av: f64,
}

/// The scene's planes and background, ray-cast from camera poses.
#[derive(Debug, Clone)]
pub struct Renderer {
    pub(crate) planes: Vec<PlaneGeom>,
    background: f32,
}

/// The planes seen from one pose.
#[derive(Debug, Clone)]
pub struct View {
    planes: Vec<PlaneView>,
}

impl Renderer {
    /// Builds textures and geometry for `scene`.
    pub fn new(scene: &Scene) -> Renderer {
        let planes = scene
            .planes
            .iter()
            .map(|p| PlaneGeom {
                p0: p.point,
                n: p.normal,
                u: p.u_axis,
                v: p.v_axis(),
                half: [p.extent[0] / 2.0, p.extent[1] / 2.0],
                tex: Texture::new(p),
            })
            .collect();
        Renderer { planes, background: scene.render.background as f32 }
    }

    /// Prepares the planes for a camera at pose T_w_c.
    pub fn view(&self, t_w_c: &Isometry3<f64>) -> View {
        let rt = t_w_c.rotation.inverse();
        let o = t_w_c.translation.vector;
        View {
            planes: self
                .planes
                .iter()
                .map(|g| PlaneView {
                    n: rt * g.n,
                    u: rt * g.u,
                    v: rt * g.v,
                    c: g.n.dot(&(g.p0 - o)),
                    au: g.u.dot(&(o - g.p0)),
                    av: g.v.dot(&(o - g.p0)),
                })
                .collect(),
        }
    }

    /// The nearest hit of the camera-frame ray `d` (any length; with
    /// d.z = 1 the ray parameter is the z-depth): (ray parameter, plane
    /// index, local s, local t, |n . d|).
    #[inline]
    pub(crate) fn trace(&self, view: &View, d: &Vector3<f64>) -> Option<(f64, usize, f64, f64, f64)> {
        let mut best: Option<(f64, usize, f64, f64, f64)> = None;
        for (i, (pv, g)) in view.planes.iter().zip(&self.planes).enumerate() {
            let den = pv.n.dot(d);
            if den.abs() < 1e-12 {
                continue;
            }
            let lam = pv.c / den;
            // NaN-safe: a NaN parameter is no hit.
            if lam.is_nan() || lam <= 1e-9 || best.is_some_and(|b| lam >= b.0) {
                continue;
            }
            let s = pv.au + lam * pv.u.dot(d);
            let t = pv.av + lam * pv.v.dot(d);
            if s.abs() <= g.half[0] && t.abs() <= g.half[1] {
                best = Some((lam, i, s, t, den.abs()));
            }
        }
        best
    }

    /// The intensity seen along camera-frame ray `d` (with d.z = 1) by a
    /// camera of focal length `f` pixels (`f` times the supersampling factor).
    #[inline]
    pub fn intensity(&self, view: &View, d: &Vector3<f64>, f: f64) -> f32 {
        match self.trace(view, d) {
            None => self.background,
            Some((lam, i, s, t, nd)) => {
                // The pixel's footprint on the plane: z-depth / (f |n . d|) for d.z = 1.
                let footprint = lam / (f * nd.max(1e-6));
                self.planes[i].tex.sample(s, t, footprint)
            }
        }
    }

    /// The z-depth along camera-frame ray `d` with d.z = 1, if a plane is hit.
    pub fn depth(&self, view: &View, d: &Vector3<f64>) -> Option<f64> {
        self.trace(view, d).map(|h| h.0 * d.z)
    }
}
