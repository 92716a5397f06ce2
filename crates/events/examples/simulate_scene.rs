//! `cargo run -p slamhdl-events --release --example simulate_scene -- SCENE.toml OUT_DIR`
//! simulates a scene and writes the dataset (the same as `slamhdl simulate-events`).

use std::path::PathBuf;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() != 2 {
        eprintln!("usage: simulate_scene SCENE.toml OUT_DIR");
        std::process::exit(2);
    }
    let scene = match slamhdl_events::scene::Scene::from_file(&PathBuf::from(&args[0])) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let out = slamhdl_events::scene::simulate(&scene);
    let valid = out.depth_gt.iter().filter(|&&d| d > 0).count();
    println!(
        "{}: {} events ({} on, {} off) in {:.2} s of motion, {} frames, simulated in {:.2} s; depth_gt {} of {} pixels valid",
        out.name,
        out.events.len(),
        out.stats.events_on,
        out.stats.events_off,
        out.duration,
        out.stats.frames,
        out.stats.elapsed_s,
        valid,
        out.depth_gt.len()
    );
    if let Err(e) = slamhdl_events::scene::write_dataset(&out, &PathBuf::from(&args[1])) {
        eprintln!("{}: {e}", args[1]);
        std::process::exit(1);
    }
}
