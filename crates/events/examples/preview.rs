//! `cargo run -p slamhdl-events --release --example preview -- SCENE.toml OUT_PREFIX`
//! writes 8-bit PNG previews: the rendered first frame, events of the first
//! 50 ms (ON white, OFF black on gray) and the ground-truth depth.

use std::path::PathBuf;

use slamhdl_events::scene::{simulate, Renderer, Scene};

fn png8(path: &str, w: u32, h: u32, px: &[u8]) {
    let f = std::fs::File::create(path).expect("create");
    let mut e = png::Encoder::new(std::io::BufWriter::new(f), w, h);
    e.set_color(png::ColorType::Grayscale);
    e.set_depth(png::BitDepth::Eight);
    e.write_header().expect("header").write_image_data(px).expect("data");
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = Scene::from_file(&PathBuf::from(&args[0])).unwrap_or_else(|e| panic!("{e}"));
    let prefix = &args[1];
    let out = simulate(&scene);
    let (w, h) = (out.calib.width, out.calib.height);
    let r = Renderer::new(&scene);
    let view = r.view(&out.t_w_rv);
    let mut img = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let d = nalgebra::Vector3::new((x as f64 - out.calib.cx) / out.calib.fx, (y as f64 - out.calib.cy) / out.calib.fy, 1.0);
            img.push((r.intensity(&view, &d, out.calib.fx) * 255.0).round().clamp(0.0, 255.0) as u8);
        }
    }
    png8(&format!("{prefix}_frame.png"), w, h, &img);
    let mut acc = vec![0i32; (w * h) as usize];
    let t0 = out.reference_time;
    for e in out.events.iter().filter(|e| e.t >= t0 && e.t < t0 + 0.05) {
        acc[e.y as usize * w as usize + e.x as usize] += if e.polarity { 1 } else { -1 };
    }
    let ev: Vec<u8> = acc.iter().map(|&a| (128 + a * 40).clamp(0, 255) as u8).collect();
    png8(&format!("{prefix}_events.png"), w, h, &ev);
    let max = *out.depth_gt.iter().max().unwrap_or(&1) as f64;
    let dp: Vec<u8> = out.depth_gt.iter().map(|&d| if d == 0 { 0 } else { (255.0 - 200.0 * d as f64 / max) as u8 }).collect();
    png8(&format!("{prefix}_depth.png"), out.dsi_width, out.dsi_height, &dp);
}
