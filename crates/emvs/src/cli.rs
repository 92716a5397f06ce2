//! `slamhdl emvs`: the command-line front end of the reconstruction.
//!
//! ```text
//! slamhdl emvs --events F --poses F --calib F [--config configs/eventor_davis.toml]
//!              [--engine float] [--voting nearest|bilinear] [--depth-gt F]
//!              [--dump-dsi F] [--threads N] --out DIR
//! ```
//!
//! Writes `DIR` atomically (all files or none, see [`crate::output`]):
//! `depth.png`, `depth_colored.png`, `confidence.png`, `mask.png`,
//! `points.ply`, `stats.json`. With `reference = "keyviews"` these are the
//! key view nearest the trajectory's middle, and every key view also gets
//! `keyviews/NNN/` with the same files, plus `points_world.ply` (all key
//! views' points in the world frame). `--dump-dsi F` writes the DSI of the
//! (middle) reference view to `F` as `.npy`. A progress bar is drawn on
//! stderr when it is a terminal.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use slamhdl_config::atomic::{write_file_atomic, AtomicDir};
use slamhdl_events::{read_calib, read_events, read_trajectory};

use crate::config::{EmvsConfig, Reference, Voting};
use crate::output::{
    abs_rel, colorize, depth_to_mm, ply, png_gray16, png_gray8, png_rgb8, read_png_gray16, Skipped, Stats,
};
use crate::reconstruct::{reconstruct_float, thread_count, Camera, Progress, Reconstruction, ViewReconstruction};

/// The reconstruction engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Engine {
    /// `f32` scores, `f64` geometry.
    Float,
}

/// Voting, as a command-line value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum VotingArg {
    /// One voxel per plane, +1.
    Nearest,
    /// Four voxels per plane, bilinear weights.
    Bilinear,
}

/// Arguments of `slamhdl emvs`.
#[derive(Debug, Clone, clap::Args)]
pub struct EmvsArgs {
    /// Events file (`t x y polarity` per line, Event Camera Dataset format).
    #[arg(long, value_name = "F")]
    pub events: PathBuf,
    /// Ground-truth poses (`t px py pz qx qy qz qw`, T_w_c).
    #[arg(long, value_name = "F")]
    pub poses: PathBuf,
    /// Calibration (`fx fy cx cy k1 k2 p1 p2 k3`, optionally the sensor size).
    #[arg(long, value_name = "F")]
    pub calib: PathBuf,
    /// EMVS config with an `[emvs]` table (default: the built-in defaults,
    /// identical to configs/eventor_davis.toml).
    #[arg(long, value_name = "F")]
    pub config: Option<PathBuf>,
    /// Reconstruction engine.
    #[arg(long, value_enum, default_value_t = Engine::Float)]
    pub engine: Engine,
    /// Voting (default: the config's `emvs.voting`).
    #[arg(long, value_enum)]
    pub voting: Option<VotingArg>,
    /// Ground-truth depth (16-bit millimetres on the DSI grid) for AbsRel.
    #[arg(long, value_name = "F")]
    pub depth_gt: Option<PathBuf>,
    /// Also write the DSI to this `.npy` file.
    #[arg(long, value_name = "F")]
    pub dump_dsi: Option<PathBuf>,
    /// Threads for voting (0 = all available).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// Output directory (replaced atomically).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

fn progress_bar() -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = indicatif::ProgressBar::new(0);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} planes ({elapsed})") {
        pb.set_style(style.progress_chars("=> "));
    }
    Some(pb)
}

/// The files of one view.
fn view_files(
    cfg: &EmvsConfig,
    view: &ViewReconstruction<f32>,
    prefix: &str,
) -> Vec<(String, Vec<u8>)> {
    let d = &view.detection;
    let (w, h) = (d.width, d.height);
    let mask: Vec<u8> = d.mask.iter().map(|&m| if m { 255 } else { 0 }).collect();
    vec![
        (format!("{prefix}depth.png"), png_gray16(w, h, &depth_to_mm(&d.depth))),
        (format!("{prefix}depth_colored.png"), png_rgb8(w, h, &colorize(&d.depth, cfg.min_depth, cfg.max_depth))),
        (format!("{prefix}confidence.png"), png_gray8(w, h, &d.confidence_u8)),
        (format!("{prefix}mask.png"), png_gray8(w, h, &mask)),
        (
            format!("{prefix}points.ply"),
            ply(&view.points, &format!("slamhdl emvs: frame = reference camera at t = {:.6} s, metres", view.reference_time)),
        ),
    ]
}

/// Runs `slamhdl emvs`. Errors are complete messages (with file and line
/// where there is one); nothing here panics on bad input.
pub fn run(args: &EmvsArgs) -> Result<(), String> {
    let mut cfg = match &args.config {
        Some(p) => EmvsConfig::from_file(p).map_err(|e| e.to_string())?,
        None => EmvsConfig::default(),
    };
    if let Some(v) = args.voting {
        cfg.voting = match v {
            VotingArg::Nearest => Voting::Nearest,
            VotingArg::Bilinear => Voting::Bilinear,
        };
    }
    cfg.check()?;
    let Engine::Float = args.engine;

    let calib = read_calib(&args.calib, (cfg.sensor_width, cfg.sensor_height)).map_err(|e| e.to_string())?;
    let traj = read_trajectory(&args.poses).map_err(|e| e.to_string())?;
    let gt = match &args.depth_gt {
        None => None,
        Some(p) => {
            if cfg.reference != Reference::Middle {
                return Err(format!(
                    "{}: --depth-gt is the depth of the middle reference view; it needs `emvs.reference = \"middle\"`",
                    p.display()
                ));
            }
            let (w, h, px) = read_png_gray16(p)?;
            if (w, h) != (cfg.dim_x as usize, cfg.dim_y as usize) {
                return Err(format!(
                    "{}: the ground-truth depth is {w} x {h}, but the DSI is {} x {} (emvs.dim_x x emvs.dim_y)",
                    p.display(),
                    cfg.dim_x,
                    cfg.dim_y
                ));
            }
            Some(px)
        }
    };
    let events = read_events(&args.events, calib.width, calib.height).map_err(|e| e.to_string())?;
    if events.is_empty() {
        return Err(format!("{}: no events", args.events.display()));
    }
    let cam = Camera::from_calib(&calib);
    let threads = thread_count(args.threads);

    let pb = progress_bar();
    let on_view = |i: usize, planes: u64| {
        if let Some(pb) = &pb {
            pb.set_length(planes);
            pb.set_position(0);
            pb.set_message(format!("voting ({}) view {}", cfg.voting, i + 1));
        }
    };
    let tick = |n: u64| {
        if let Some(pb) = &pb {
            pb.inc(n);
        }
    };
    let rec: Reconstruction<f32> = reconstruct_float(&cfg, cfg.voting, threads, &cam, &traj, &events, Progress { on_view: &on_view, tick: &tick })
        .map_err(|e| format!("{}: {e}", args.events.display()))?;
    if let Some(pb) = &pb {
        pb.finish_and_clear();
    }

    // The main view: the only one, or the key view nearest the middle.
    let mid = traj.mid_time();
    let main = rec
        .views
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1.reference_time - mid).abs().total_cmp(&(b.1.reference_time - mid).abs()))
        .map_or(0, |(i, _)| i);
    let Some(view) = rec.views.get(main) else {
        return Err(format!("{}: no reference view", args.events.display()));
    };

    let votes_total = rec.views.iter().fold(crate::reconstruct::VoteStats::default(), |mut a, v| {
        a.packets += v.votes.packets;
        a.events += v.votes.events;
        a.degenerate_packets += v.votes.degenerate_packets;
        a.degenerate_events += v.votes.degenerate_events;
        a.outside_sensor += v.votes.outside_sensor;
        a
    });
    let seconds: f64 = rec.views.iter().map(|v| v.vote_seconds).sum();
    let events_used = votes_total.events - votes_total.outside_sensor;
    let (abs, abs_n) = match &gt {
        Some(g) => {
            let (a, n) = abs_rel(&view.detection.depth, g);
            (a, Some(n))
        }
        None => (None, None),
    };
    let stats = Stats {
        engine: "float".into(),
        voting: cfg.voting.as_str().into(),
        threads,
        events_read: events.len() as u64,
        events_used,
        skipped: Skipped {
            outside_trajectory: rec.skipped.outside_trajectory,
            outside_window: rec.skipped.outside_window,
            partial_packet: rec.skipped.partial_packet,
            degenerate_packet: votes_total.degenerate_events,
            outside_sensor: votes_total.outside_sensor,
        },
        packets: votes_total.packets,
        seconds,
        events_per_second: if seconds > 0.0 { events_used as f64 / seconds } else { 0.0 },
        detect_seconds: rec.views.iter().map(|v| v.detect_seconds).sum(),
        dsi: [rec.setup.shape.dim_x, rec.setup.shape.dim_y, rec.setup.shape.dim_z],
        depth_range: [rec.setup.depths[0], rec.setup.depths[rec.setup.depths.len() - 1]],
        reference_times: rec.views.iter().map(|v| v.reference_time).collect(),
        masked_pixels: view.detection.masked_pixels() as u64,
        points: view.points.len() as u64,
        points_removed: (view.points_before_filter - view.points.len()) as u64,
        abs_rel: abs,
        abs_rel_pixels: abs_n,
    };

    let mut files = view_files(&cfg, view, "");
    if rec.views.len() > 1 || cfg.reference == Reference::Keyviews {
        let mut world = Vec::new();
        for (i, v) in rec.views.iter().enumerate() {
            files.extend(view_files(&cfg, v, &format!("keyviews/{i:03}/")));
            world.extend(v.points.iter().map(|p| {
                let q = v.t_w_rv * nalgebra::Point3::new(p[0], p[1], p[2]);
                [q.x, q.y, q.z]
            }));
        }
        files.push(("points_world.ply".into(), ply(&world, "slamhdl emvs: frame = world, metres, all key views")));
    }
    let mut json = serde_json::to_string_pretty(&stats).map_err(|e| format!("stats.json: {e}"))?;
    json.push('\n');
    files.push(("stats.json".into(), json.into_bytes()));

    write_dir(&args.out, &files)?;
    if let Some(p) = &args.dump_dsi {
        write_file_atomic(p, &view.dsi.to_npy()).map_err(|e| format!("{}: cannot write the DSI: {e}", p.display()))?;
    }
    let abs_s = match (stats.abs_rel, stats.abs_rel_pixels) {
        (Some(a), Some(n)) => format!(", AbsRel {:.2}% over {n} pixels", a * 100.0),
        (None, Some(_)) => ", AbsRel: no pixel has both a depth and a ground-truth depth".into(),
        _ => String::new(),
    };
    println!(
        "{}: {} events in {} packets ({} skipped), {:.3} s, {:.2} M events/s ({} voting, {} thread{}), {} depth pixels, {} points{abs_s}",
        args.out.display(),
        stats.events_used,
        stats.packets,
        stats.events_read - stats.events_used,
        stats.seconds,
        stats.events_per_second / 1e6,
        stats.voting,
        threads,
        if threads == 1 { "" } else { "s" },
        stats.masked_pixels,
        stats.points,
    );
    Ok(())
}

fn write_dir(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<(), String> {
    let mut d = AtomicDir::begin(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for (rel, bytes) in files {
        d.write(rel, bytes).map_err(|e| format!("{}/{rel}: {e}", dir.display()))?;
    }
    d.commit().map_err(|e| format!("{}: {e}", dir.display()))
}
