//! Intrinsics, the radial-tangential distortion model, and the
//! rectification lookup table.

use nalgebra::Matrix3;

/// Pinhole intrinsics with radial-tangential distortion, as `calib.txt`
/// gives them: `fx fy cx cy k1 k2 p1 p2 k3`, and the sensor size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calib {
    /// Focal length in x, pixels.
    pub fx: f64,
    /// Focal length in y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
    /// Distortion `k1 k2 p1 p2 k3` (OpenCV's radial-tangential model).
    pub dist: [f64; 5],
    /// Sensor width in pixels.
    pub width: u32,
    /// Sensor height in pixels.
    pub height: u32,
}

/// The undistorted pixel coordinates (same K) of every sensor pixel,
/// row-major: `xy[y * width + x]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RectLut {
    /// Sensor width.
    pub width: u32,
    /// Sensor height.
    pub height: u32,
    /// Undistorted `[x, y]` pixel coordinates, row-major.
    pub xy: Vec<[f64; 2]>,
}

impl RectLut {
    /// The undistorted coordinates of sensor pixel (x, y); `None` outside the sensor.
    pub fn get(&self, x: u32, y: u32) -> Option<[f64; 2]> {
        if x < self.width && y < self.height {
            self.xy.get(y as usize * self.width as usize + x as usize).copied()
        } else {
            None
        }
    }
}

impl Calib {
    /// A distortion-free camera.
    pub fn pinhole(fx: f64, fy: f64, cx: f64, cy: f64, width: u32, height: u32) -> Calib {
        Calib { fx, fy, cx, cy, dist: [0.0; 5], width, height }
    }

    /// The camera matrix K.
    pub fn k(&self) -> Matrix3<f64> {
        Matrix3::new(self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0)
    }

    /// Whether all distortion coefficients are zero.
    pub fn is_distortion_free(&self) -> bool {
        self.dist.iter().all(|&d| d == 0.0)
    }

    /// Applies the distortion to normalised (undistorted) image coordinates,
    /// giving normalised distorted coordinates:
    /// r2 = x^2 + y^2, radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3,
    /// xd = x radial + 2 p1 x y + p2 (r2 + 2 x^2), yd = y radial + p1 (r2 + 2 y^2) + 2 p2 x y.
    pub fn distort(&self, xn: f64, yn: f64) -> (f64, f64) {
        let [k1, k2, p1, p2, k3] = self.dist;
        let r2 = xn * xn + yn * yn;
        let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        let xd = xn * radial + 2.0 * p1 * xn * yn + p2 * (r2 + 2.0 * xn * xn);
        let yd = yn * radial + p1 * (r2 + 2.0 * yn * yn) + 2.0 * p2 * xn * yn;
        (xd, yd)
    }

    /// The Jacobian of [`Calib::distort`] at (x, y): [[dxd/dx, dxd/dy], [dyd/dx, dyd/dy]].
    fn distort_jacobian(&self, x: f64, y: f64) -> [[f64; 2]; 2] {
        let [k1, k2, p1, p2, k3] = self.dist;
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        let dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2); // d radial / d r2
        let dxx = radial + x * dradial * 2.0 * x + 2.0 * p1 * y + p2 * 6.0 * x;
        let dxy = x * dradial * 2.0 * y + 2.0 * p1 * x + p2 * 2.0 * y;
        let dyx = y * dradial * 2.0 * x + p1 * 2.0 * x + 2.0 * p2 * y;
        let dyy = radial + y * dradial * 2.0 * y + p1 * 6.0 * y + 2.0 * p2 * x;
        [[dxx, dxy], [dyx, dyy]]
    }

    /// Inverts [`Calib::distort`]: the normalised undistorted coordinates
    /// whose distortion is (xd, yd), by Newton's method from (xd, yd)
    /// (at most 50 steps, to 1e-12). Where the model cannot be inverted the
    /// best iterate is returned (always finite for finite input).
    pub fn undistort_normalized(&self, xd: f64, yd: f64) -> (f64, f64) {
        if self.is_distortion_free() {
            return (xd, yd);
        }
        let (mut x, mut y) = (xd, yd);
        let mut best = (x, y, f64::INFINITY);
        for _ in 0..50 {
            let (dx, dy) = self.distort(x, y);
            let (ex, ey) = (dx - xd, dy - yd);
            let err = ex.abs().max(ey.abs());
            if !err.is_finite() {
                break;
            }
            if err < best.2 {
                best = (x, y, err);
            }
            if err < 1e-12 {
                break;
            }
            let [[a, b], [c, d]] = self.distort_jacobian(x, y);
            let det = a * d - b * c;
            if det.abs() < 1e-12 || !det.is_finite() {
                // Fall back to a fixed-point step.
                x -= ex;
                y -= ey;
            } else {
                x -= (d * ex - b * ey) / det;
                y -= (-c * ex + a * ey) / det;
            }
        }
        (best.0, best.1)
    }

    /// The undistorted pixel coordinates (same K) of the distorted pixel (u, v).
    pub fn undistort_pixel(&self, u: f64, v: f64) -> (f64, f64) {
        if self.is_distortion_free() {
            return (u, v);
        }
        let (x, y) = self.undistort_normalized((u - self.cx) / self.fx, (v - self.cy) / self.fy);
        (self.fx * x + self.cx, self.fy * y + self.cy)
    }

    /// The distorted pixel coordinates of the undistorted pixel (u, v).
    pub fn distort_pixel(&self, u: f64, v: f64) -> (f64, f64) {
        if self.is_distortion_free() {
            return (u, v);
        }
        let (x, y) = self.distort((u - self.cx) / self.fx, (v - self.cy) / self.fy);
        (self.fx * x + self.cx, self.fy * y + self.cy)
    }

    /// The rectification table: for each sensor pixel, its undistorted
    /// pixel coordinates with the same K. Exactly (x, y) without distortion.
    pub fn rectification_lut(&self) -> RectLut {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut xy = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                let (u, v) = self.undistort_pixel(x as f64, y as f64);
                xy.push([u, v]);
            }
        }
        RectLut { width: self.width, height: self.height, xy }
    }
}
