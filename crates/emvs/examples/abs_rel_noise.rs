//! How much AbsRel moves under perturbations far smaller than the quantized
//! engine's: the float-nearest engine with its rectification table shifted
//! by a fraction of an `sQ9.7` step, beside float-nearest and
//! quantized-nearest (docs/emvs-accuracy.md, "noise floor").
//!
//! `cargo run -p slamhdl-emvs --release --example abs_rel_noise -- SCENE.toml`
//!
//! Simulates the scene, reconstructs with the default config on the scene's
//! DSI grid and prints one markdown row: AbsRel (%) of float-nearest,
//! quantized-nearest, then float-nearest with every table entry moved by
//! `(s, -0.7 s)` pixels for `s` = -0.003, -0.001, 0.001, 0.003 (a `sQ9.7`
//! step is 0.0078125 px).

use slamhdl_emvs::config::{EmvsConfig, Voting};
use slamhdl_emvs::output::abs_rel;
use slamhdl_emvs::quantized_views::reconstruct_quantized;
use slamhdl_emvs::reconstruct::{reconstruct_float, Camera, Progress};
use slamhdl_events::Trajectory;

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: abs_rel_noise SCENE.toml");
        std::process::exit(2);
    };
    let scene = match slamhdl_events::scene::Scene::from_file(std::path::Path::new(&path)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let sim = slamhdl_events::scene::simulate(&scene);
    let traj = match Trajectory::new(sim.trajectory.clone()) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let cfg = EmvsConfig {
        dim_x: sim.dsi_width,
        dim_y: sim.dsi_height,
        sensor_width: sim.calib.width,
        sensor_height: sim.calib.height,
        ..EmvsConfig::default()
    };
    let cam = Camera::from_calib(&sim.calib);
    let pct = |d: &[f64]| abs_rel(d, &sim.depth_gt).0.map_or("-".to_string(), |a| format!("{:.2}", 100.0 * a));
    let float = |cam: &Camera| match reconstruct_float(&cfg, Voting::Nearest, 0, cam, &traj, &sim.events, Progress::none()) {
        Ok(r) => pct(&r.views[0].detection.depth),
        Err(e) => format!("({e})"),
    };
    let mut row = vec![sim.name.clone(), float(&cam)];
    row.push(match reconstruct_quantized(&cfg, 0, &cam, &traj, &sim.events, Progress::none()) {
        Ok(q) => pct(&q.rec.views[0].detection.depth),
        Err(e) => format!("({e})"),
    });
    for s in [-0.003, -0.001, 0.001, 0.003] {
        let mut c = cam.clone();
        for v in c.rect.iter_mut() {
            v[0] += s;
            v[1] -= 0.7 * s;
        }
        row.push(float(&c));
    }
    println!("| {} |", row.join(" | "));
}
