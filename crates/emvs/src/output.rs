//! Output files of a reconstruction, all deterministic (no time stamps in
//! them except the measured `seconds` of `stats.json`):
//!
//! - `depth.png`: 16-bit grayscale, depth in millimetres
//!   `round(1000 d)` clamped to `1..=65535`, 0 where there is no depth;
//! - `depth_colored.png`: 8-bit RGB, the jet colormap of
//!   `(d - min_depth) / (max_depth - min_depth)` (blue near, red far), black
//!   where there is no depth;
//! - `confidence.png`: 8-bit grayscale, the min-max normalised confidence `c8`;
//! - `mask.png`: 8-bit grayscale, 255 where masked, 0 elsewhere;
//! - `points.ply`: ASCII PLY, `x y z` in metres (`{:.6}`) in the reference
//!   camera's frame;
//! - `stats.json`: see [`Stats`].
//!
//! AbsRel against a ground-truth depth image (16-bit millimetres on the DSI
//! grid, 0 = unknown): `mean |d - d_gt| / d_gt` over the pixels that have
//! both a depth and a ground-truth depth ([`abs_rel`]).

use std::io::Read;
use std::path::Path;

use serde::Serialize;

/// Encodes an 8-bit grayscale PNG.
pub fn png_gray8(w: usize, h: usize, px: &[u8]) -> Vec<u8> {
    encode(w, h, png::ColorType::Grayscale, png::BitDepth::Eight, px)
}

/// Encodes a 16-bit grayscale PNG (samples big-endian, as PNG stores them).
pub fn png_gray16(w: usize, h: usize, px: &[u16]) -> Vec<u8> {
    let bytes: Vec<u8> = px.iter().flat_map(|v| v.to_be_bytes()).collect();
    encode(w, h, png::ColorType::Grayscale, png::BitDepth::Sixteen, &bytes)
}

/// Encodes an 8-bit RGB PNG.
pub fn png_rgb8(w: usize, h: usize, px: &[[u8; 3]]) -> Vec<u8> {
    let bytes: Vec<u8> = px.iter().flatten().copied().collect();
    encode(w, h, png::ColorType::Rgb, png::BitDepth::Eight, &bytes)
}

fn encode(w: usize, h: usize, color: png::ColorType, depth: png::BitDepth, data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(color);
        enc.set_depth(depth);
        // Writing into a Vec with a matching buffer cannot fail.
        if let Ok(mut wr) = enc.write_header() {
            let _ = wr.write_image_data(data);
        }
    }
    out
}

/// Depth in metres to millimetres for `depth.png` (0 stays 0).
pub fn depth_to_mm(d: &[f64]) -> Vec<u16> {
    d.iter()
        .map(|&v| if v > 0.0 && v.is_finite() { (v * 1000.0).round().clamp(1.0, 65535.0) as u16 } else { 0 })
        .collect()
}

/// The jet colormap at `t` in `[0, 1]` (clamped).
pub fn jet(t: f64) -> [u8; 3] {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let ch = |x: f64| ((1.5 - (4.0 * t - x).abs()).clamp(0.0, 1.0) * 255.0).round() as u8;
    [ch(3.0), ch(2.0), ch(1.0)]
}

/// `depth_colored.png` pixels: jet of the normalised depth, black without depth.
pub fn colorize(d: &[f64], min_depth: f64, max_depth: f64) -> Vec<[u8; 3]> {
    d.iter()
        .map(|&v| if v > 0.0 { jet((v - min_depth) / (max_depth - min_depth)) } else { [0, 0, 0] })
        .collect()
}

/// `points.ply`, ASCII, deterministic.
pub fn ply(points: &[[f64; 3]], comment: &str) -> Vec<u8> {
    let mut s = String::new();
    s.push_str("ply\nformat ascii 1.0\n");
    for line in comment.lines() {
        s.push_str("comment ");
        s.push_str(line);
        s.push('\n');
    }
    s.push_str(&format!("element vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n", points.len()));
    for p in points {
        s.push_str(&format!("{:.6} {:.6} {:.6}\n", p[0], p[1], p[2]));
    }
    s.into_bytes()
}

/// Reads a 16-bit (or 8-bit) grayscale PNG: `(width, height, samples)`.
pub fn read_png_gray16(path: &Path) -> Result<(usize, usize, Vec<u16>), String> {
    read_png_gray(path).map(|(w, h, px, _)| (w, h, px))
}

/// [`read_png_gray16`], also returning the image's bit depth (8 or 16).
pub fn read_png_gray(path: &Path) -> Result<(usize, usize, Vec<u16>, u8), String> {
    let fail = |m: String| format!("{}: {m}", path.display());
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(|e| fail(format!("cannot read: {e}")))?;
    let dec = png::Decoder::new(std::io::Cursor::new(&bytes));
    let mut reader = dec.read_info().map_err(|e| fail(format!("not a PNG image: {e}")))?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(|e| fail(format!("cannot decode the PNG image: {e}")))?;
    if info.color_type != png::ColorType::Grayscale {
        return Err(fail(format!("expected a grayscale depth image (16-bit millimetres), found color type {:?}", info.color_type)));
    }
    let (w, h) = (info.width as usize, info.height as usize);
    let data = &buf[..info.buffer_size()];
    let (px, bits): (Vec<u16>, u8) = match info.bit_depth {
        png::BitDepth::Sixteen => (data.chunks_exact(2).map(|c| u16::from_be_bytes([c[0], c[1]])).collect(), 16),
        png::BitDepth::Eight => (data.iter().map(|&v| u16::from(v)).collect(), 8),
        other => return Err(fail(format!("unsupported bit depth {other:?} (expected 16-bit millimetres)"))),
    };
    if px.len() != w * h {
        return Err(fail("the image has an unexpected row layout".into()));
    }
    Ok((w, h, px, bits))
}

/// AbsRel: `mean |d - d_gt| / d_gt` over pixels with `d > 0` and `gt > 0`
/// (`gt` in millimetres); `None` without such pixels. Returns `(abs_rel, pixels)`.
pub fn abs_rel(depth: &[f64], gt_mm: &[u16]) -> (Option<f64>, u64) {
    let mut sum = 0.0;
    let mut n = 0u64;
    for (&d, &g) in depth.iter().zip(gt_mm) {
        if d > 0.0 && g > 0 {
            let g = f64::from(g) / 1000.0;
            sum += (d - g).abs() / g;
            n += 1;
        }
    }
    ((n > 0).then(|| sum / n as f64), n)
}

/// Skipped events, by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Skipped {
    /// Outside the trajectory's time span.
    pub outside_trajectory: u64,
    /// Outside the configured time window.
    pub outside_window: u64,
    /// In the last, incomplete packet.
    pub partial_packet: u64,
    /// In packets whose geometry is degenerate (camera centre on the plane `Z = z0`).
    pub degenerate_packet: u64,
    /// Pixel coordinates outside the calibration's sensor.
    pub outside_sensor: u64,
    /// Quantized engine: the pixel's rectification entry does not fit `sQ9.7`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rectified_out_of_range: Option<u64>,
    /// Quantized engine: `w' <= 0` (on or behind the plane at infinity).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nonpositive_w: Option<u64>,
    /// Quantized engine: the canonical coordinates do not fit `sQ9.7`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub canonical_out_of_range: Option<u64>,
}

/// `stats.json`. `events_used` plus every `skipped` count is `events_read`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stats {
    /// `"float"`, `"quantized"`, `"sim"` or `"verilator"`.
    pub engine: String,
    /// `"bilinear"` or `"nearest"`.
    pub voting: String,
    /// Threads used for voting.
    pub threads: usize,
    /// Events read.
    pub events_read: u64,
    /// Events back-projected and voted.
    pub events_used: u64,
    /// Skipped events by reason.
    pub skipped: Skipped,
    /// Packets voted.
    pub packets: u64,
    /// Seconds of geometry and voting (the DSI), the basis of `events_per_second`.
    pub seconds: f64,
    /// `events_used / seconds`.
    pub events_per_second: f64,
    /// Seconds of detection and point cloud.
    pub detect_seconds: f64,
    /// `[dim_x, dim_y, dim_z]`.
    pub dsi: [usize; 3],
    /// Plane depths, metres: first (`z0`) and last.
    pub depth_range: [f64; 2],
    /// Reference time(s) in seconds.
    pub reference_times: Vec<f64>,
    /// Masked pixels (with depth).
    pub masked_pixels: u64,
    /// Points in `points.ply`.
    pub points: u64,
    /// Points removed by the radius outlier filter.
    pub points_removed: u64,
    /// AbsRel against `--depth-gt`, when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub abs_rel: Option<f64>,
    /// Pixels that have both a depth and a ground-truth depth.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub abs_rel_pixels: Option<u64>,
    /// The quantized engine's counters (all views), one per drop/skip rule
    /// of `docs/eventor-quantization.md`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantized: Option<crate::quantized::QuantCounts>,
    /// The hardware engines (`sim`, `verilator`): the cycle counts of the
    /// run ([`crate::vote_engine::HardwareStats`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hardware: Option<crate::vote_engine::HardwareStats>,
    /// The warnings of the run (input that is legal but almost surely
    /// wrong), as printed on standard error.
    pub warnings: Vec<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_and_depth_mm() {
        let mm = depth_to_mm(&[0.0, 1.2344, 70.0, 0.0001, f64::NAN]);
        assert_eq!(mm, vec![0, 1234, 65535, 1, 0]);
        let png = png_gray16(5, 1, &mm);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.png");
        std::fs::write(&p, &png).unwrap();
        assert_eq!(read_png_gray16(&p).unwrap(), (5, 1, mm));
        std::fs::write(&p, png_rgb8(1, 1, &[[1, 2, 3]])).unwrap();
        assert!(read_png_gray16(&p).unwrap_err().contains("grayscale"));
        std::fs::write(&p, b"nope").unwrap();
        assert!(read_png_gray16(&p).unwrap_err().contains("not a PNG"));
    }

    #[test]
    fn abs_rel_over_common_pixels() {
        let (a, n) = abs_rel(&[1.1, 0.0, 2.0, 3.0], &[1000, 500, 0, 2000]);
        assert_eq!(n, 2);
        assert!((a.unwrap() - (0.1 + 0.5) / 2.0).abs() < 1e-12);
        assert_eq!(abs_rel(&[0.0], &[10]), (None, 0));
    }

    #[test]
    fn jet_ends_and_ply() {
        assert_eq!(jet(0.0), [0, 0, 128]);
        assert_eq!(jet(1.0), [128, 0, 0]);
        assert_eq!(jet(0.5), [128, 255, 128]);
        let s = String::from_utf8(ply(&[[1.0, -2.0, 3.5]], "frame: reference camera")).unwrap();
        assert_eq!(s, "ply\nformat ascii 1.0\ncomment frame: reference camera\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1.000000 -2.000000 3.500000\n");
    }
}
