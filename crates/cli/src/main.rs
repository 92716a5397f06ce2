//! `slamhdl`: the command-line interface. It only parses arguments, calls the
//! library crates and writes their files atomically; see ARCHITECTURE.md.

use clap::{Parser, Subcommand};
use slamhdl_config::atomic::AtomicDir;
use slamhdl_config::{find_configs, parse_file, ConfigFile, HardwareConfig};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "slamhdl", version, about = "Generate verified RTL for embedded SLAM accelerators (Zynq-7020)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate the RTL, report, Vivado scripts and testbench of a config.
    Generate {
        /// A hardware config (TOML). Omit with --all.
        config: Option<PathBuf>,
        /// Every hardware config under --configs (scene configs are skipped).
        #[arg(long)]
        all: bool,
        /// Where --all looks for configs.
        #[arg(long, default_value = "configs")]
        configs: PathBuf,
        /// Output root: files go to OUT/<config name>/.
        #[arg(long, default_value = "rtl-out")]
        out: PathBuf,
        /// Testbench root: the Verilator harness goes to TB_OUT/<config name>/.
        #[arg(long, default_value = "testbenches")]
        tb_out: PathBuf,
    },
    /// Detect FAST corners (and each tile's best corner) in a binary PGM image
    /// on one of three engines, which write identical files.
    Fast {
        /// A binary PGM (P5, maxval 255).
        image: PathBuf,
        /// A hardware config of core `fast` (default: the built-in copy of
        /// configs/fast_vga.toml). Hardware is generated for the image's size.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Threshold t, 1..=255 (default: the config's).
        #[arg(long)]
        threshold: Option<i64>,
        /// Which engine runs the detector.
        #[arg(long, value_enum, default_value = "golden")]
        engine: EngineArg,
        /// Every pixel that passes the segment test: `x,y,score`.
        #[arg(long)]
        corners: PathBuf,
        /// The best corner of each tile: `row,col,found,x,y,score`.
        #[arg(long)]
        tiles: Option<PathBuf>,
        /// A PNG of the image with the tile grid and the corners drawn.
        #[arg(long)]
        overlay: Option<PathBuf>,
    },
    /// Write bench vectors for a config's Verilator harness
    /// (testbenches/<name>/): the image as the input stream and the golden
    /// model's expected outputs, so that `make` there runs without Rust.
    Vectors {
        /// A hardware config of core `fast`.
        config: PathBuf,
        /// A binary PGM of the config's image size.
        #[arg(long)]
        image: PathBuf,
        /// Value of the threshold port on the frame (0: the config's threshold).
        #[arg(long, default_value_t = 0)]
        threshold_port: u8,
        /// Output directory (replaced atomically).
        #[arg(long)]
        out: PathBuf,
    },
    /// Simulate an event camera moving through a textured scene (ESIM-style):
    /// writes events.txt, groundtruth.txt, calib.txt and depth_gt.png.
    SimulateEvents {
        /// A scene config (a `[scene]` TOML file, see crates/events/SCENE.md).
        #[arg(long)]
        scene: PathBuf,
        /// The output directory (replaced atomically).
        #[arg(long)]
        out: PathBuf,
    },
    /// Reconstruct depth from events with EMVS (the event-based space sweep of
    /// Eventor's host side): depth maps, confidence, mask, point cloud, stats.
    Emvs(slamhdl_emvs::cli::EmvsArgs),
    /// Synthesize the generated RTL with Yosys (synth_xilinx -family xc7) and
    /// write resources.json beside it.
    Report {
        /// A hardware config (TOML).
        config: PathBuf,
        /// Output root used by `generate`.
        #[arg(long, default_value = "rtl-out")]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum EngineArg {
    Golden,
    Sim,
    Verilator,
}

/// The built-in default FAST config.
const DEFAULT_FAST_CONFIG: &str = include_str!("../../../configs/fast_vga.toml");

fn fail(msg: impl std::fmt::Display) -> ExitCode {
    for line in msg.to_string().lines() {
        eprintln!("error: {line}");
    }
    ExitCode::FAILURE
}

/// A hardware config, or `None` with the kind of a config that describes no
/// hardware.
fn load(path: &Path) -> Result<Result<HardwareConfig, &'static str>, String> {
    match parse_file(path).map_err(|e| e.to_string())? {
        ConfigFile::Hardware(c) => Ok(Ok(c)),
        ConfigFile::NonHardware { kind, .. } => Ok(Err(kind)),
    }
}

/// Write a directory's files atomically, keeping `keep` files of an older run.
fn write_dir(dir: &Path, files: &[(String, Vec<u8>)], keep: &[&str]) -> Result<(), String> {
    if let Some(parent) = dir.parent() {
        if !parent.as_os_str().is_empty() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
    }
    let mut d = AtomicDir::begin(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for (rel, bytes) in files {
        d.write(Path::new(rel), bytes).map_err(|e| format!("{}/{rel}: {e}", dir.display()))?;
    }
    d.commit_preserving(keep).map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(())
}

fn generate_one(cfg: &HardwareConfig, out: &Path, tb_out: &Path) -> Result<(), String> {
    let g = slamhdl_gen::generate(cfg).map_err(|e| e.to_string())?;
    for w in &g.elaborated.design.warnings {
        eprintln!("{}: {w}", cfg.path.display());
    }
    write_dir(&out.join(&g.name), &g.rtl, &["resources.json"])?;
    write_dir(&tb_out.join(&g.name), &g.testbench, &[])?;
    println!("{}: wrote {}/ and {}/", cfg.path.display(), out.join(&g.name).display(), tb_out.join(&g.name).display());
    Ok(())
}

/// A fresh scratch directory for one run.
fn tempdir() -> Result<PathBuf, String> {
    let d = std::env::temp_dir().join(format!("slamhdl-{}-{}", std::process::id(), std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0)));
    std::fs::create_dir_all(&d).map_err(|e| format!("{}: {e}", d.display()))?;
    Ok(d)
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Generate { config, all, configs, out, tb_out } => {
            let paths = match (config, all) {
                (Some(_), true) => return Err("give a config or --all, not both".into()),
                (None, false) => return Err("give a config file, or --all for every config under --configs".into()),
                (Some(p), false) => vec![p],
                (None, true) => find_configs(&configs).map_err(|e| e.to_string())?,
            };
            // Validate and elaborate everything first: nothing is written if any fails.
            let mut cfgs = vec![];
            let mut errors = vec![];
            for p in &paths {
                match load(p) {
                    Ok(Ok(c)) => cfgs.push(c),
                    Ok(Err(kind)) if all => println!("{}: skipped, a `[{kind}]` config describes no hardware", p.display()),
                    Ok(Err(kind)) => errors.push(format!("{}: a `[{kind}]` config describes no hardware", p.display())),
                    Err(e) => errors.push(e),
                }
            }
            for c in &cfgs {
                if let Err(e) = slamhdl_gen::elaborate(c) {
                    errors.push(e.to_string());
                }
            }
            if !errors.is_empty() {
                return Err(errors.join("\n"));
            }
            let mut names = std::collections::BTreeMap::new();
            for c in &cfgs {
                if let Some(prev) = names.insert(c.name.clone(), c.path.clone()) {
                    return Err(format!(
                        "{}: design.name `{}` is also used by {}; names must be unique",
                        c.path.display(),
                        c.name,
                        prev.display()
                    ));
                }
            }
            for c in &cfgs {
                generate_one(c, &out, &tb_out)?;
            }
            Ok(())
        }
        Command::Fast { image, config, threshold, engine, corners, tiles, overlay } => {
            let mut cfg = match &config {
                Some(p) => load(p)?.map_err(|kind| format!("{}: a `[{kind}]` config describes no hardware", p.display()))?,
                None => match slamhdl_config::parse_str(Path::new("configs/fast_vga.toml (built in)"), DEFAULT_FAST_CONFIG)
                    .map_err(|e| e.to_string())?
                {
                    ConfigFile::Hardware(c) => c,
                    ConfigFile::NonHardware { .. } => return Err("internal: the built-in config is not hardware".into()),
                },
            };
            if cfg.core != slamhdl_config::CoreKind::Fast {
                return Err(format!("{}: `design.core` must be \"fast\" for this command", cfg.path.display()));
            }
            if let Some(t) = threshold {
                cfg = cfg.with_threshold(t).map_err(|e| e.to_string())?;
            }
            let img = slamhdl_golden::pgm::read_pgm(&image).map_err(|e| e.to_string())?;
            let engine = match engine {
                EngineArg::Golden => slamhdl_engines::Engine::Golden,
                EngineArg::Sim => slamhdl_engines::Engine::Sim,
                EngineArg::Verilator => slamhdl_engines::Engine::Verilator,
            };
            let work = tempdir()?;
            let req = slamhdl_engines::fast::FastRequest {
                config: cfg.clone(),
                tiles: tiles.is_some() || overlay.is_some(),
                engine,
                cache_root: std::env::var_os("SLAMHDL_VERILATOR_CACHE")
                    .map(PathBuf::from)
                    .unwrap_or_else(slamhdl_cosim::default_cache_root),
                work_dir: work.clone(),
            };
            let result = slamhdl_engines::fast::run(&req, &img);
            let _ = std::fs::remove_dir_all(&work);
            let result = result?;
            // everything is computed: now write, each file atomically
            let mut files: Vec<(PathBuf, Vec<u8>)> = vec![(corners, slamhdl_engines::fast::corners_csv(&result.corners).into_bytes())];
            if let (Some(p), Some(t)) = (&tiles, &result.tiles) {
                files.push((p.clone(), slamhdl_engines::fast::tiles_csv(t).into_bytes()));
            }
            if let Some(p) = &overlay {
                let pic = slamhdl_engines::overlay::draw(
                    &img,
                    &result.corners,
                    result.tiles.as_deref(),
                    cfg.tessellation.tile_width,
                    cfg.tessellation.tile_height,
                );
                files.push((p.clone(), pic.to_png()?));
            }
            for (p, _) in &files {
                if let Some(parent) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
                    if !parent.is_dir() {
                        return Err(format!("{}: the directory {} does not exist", p.display(), parent.display()));
                    }
                }
            }
            for (p, bytes) in &files {
                slamhdl_config::atomic::write_file_atomic(p, bytes).map_err(|e| format!("{}: {e}", p.display()))?;
            }
            println!("{}: {} corners{}", image.display(), result.corners.len(), match &result.tiles {
                Some(t) => format!(", {} of {} tiles with a corner", t.iter().filter(|x| x.found).count(), t.len()),
                None => String::new(),
            });
            if let Some(st) = &result.stats {
                if engine == slamhdl_engines::Engine::Verilator {
                    println!(
                        "verilator: {} cycles from the first pixel to the last output beat, {:.4} pixels per cycle, latency L = {} cycles (per-pixel stream){}",
                        st.cycles,
                        st.pixels_per_cycle,
                        st.latency,
                        st.tile_latency.map(|l| format!(", {l} cycles (tile stream)")).unwrap_or_default()
                    );
                }
            }
            Ok(())
        }
        Command::Vectors { config, image, threshold_port, out } => {
            let cfg = load(&config)?
                .map_err(|kind| format!("{}: a `[{kind}]` config describes no hardware", config.display()))?;
            let img = slamhdl_golden::pgm::read_pgm(&image).map_err(|e| e.to_string())?;
            if (img.width as u32, img.height as u32) != (cfg.image.width, cfg.image.height) {
                return Err(format!(
                    "{}: the image is {}x{} but {} is generated for {}x{} (`image.width`, `image.height`)",
                    image.display(),
                    img.width,
                    img.height,
                    config.display(),
                    cfg.image.width,
                    cfg.image.height
                ));
            }
            let g = slamhdl_gen::generate(&cfg).map_err(|e| e.to_string())?;
            let beats = slamhdl_golden::fast_stream::frame_beats(&img, threshold_port);
            let v = slamhdl_engines::fast::vectors(&cfg, &g.tb, &beats);
            let tmp = tempdir()?;
            v.write_dir(&g.tb, &tmp).map_err(|e| e.to_string())?;
            let mut files = vec![];
            for e in std::fs::read_dir(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))? {
                let p = e.map_err(|e| e.to_string())?.path();
                let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
                files.push((p.file_name().unwrap_or_default().to_string_lossy().to_string(), bytes));
            }
            let _ = std::fs::remove_dir_all(&tmp);
            files.sort();
            write_dir(&out, &files, &[])?;
            let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
            println!(
                "{}: wrote {}/ ({} input beats); run: make -C testbenches/{} RTL_DIR={} VECTORS={}",
                config.display(),
                out.display(),
                beats.len(),
                cfg.name,
                abs(&Path::new("rtl-out").join(&cfg.name)).display(),
                abs(&out).display()
            );
            Ok(())
        }
        Command::Emvs(args) => slamhdl_emvs::cli::run(&args),
        Command::SimulateEvents { scene, out } => {
            let sc = slamhdl_events::scene::Scene::from_file(&scene).map_err(|e| e.to_string())?;
            let o = slamhdl_events::scene::simulate(&sc);
            slamhdl_events::scene::write_dataset(&o, &out).map_err(|e| format!("{}: {e}", out.display()))?;
            println!(
                "{}: {} events ({} on, {} off) over {:.3} s, {} frames rendered in {:.2} s; wrote {}/",
                scene.display(),
                o.events.len(),
                o.stats.events_on,
                o.stats.events_off,
                o.duration,
                o.stats.frames,
                o.stats.elapsed_s,
                out.display()
            );
            Ok(())
        }
        Command::Report { config, out } => {
            let cfg = load(&config)?
                .map_err(|kind| format!("{}: a `[{kind}]` config describes no hardware", config.display()))?;
            let g = slamhdl_gen::generate(&cfg).map_err(|e| e.to_string())?;
            let dir = out.join(&g.name);
            // Synthesize exactly what generate writes: regenerate when stale.
            let stale = g.rtl.iter().any(|(rel, bytes)| std::fs::read(dir.join(rel)).ok().as_deref() != Some(bytes.as_slice()));
            if stale {
                write_dir(&dir, &g.rtl, &["resources.json"])?;
                println!("{}: regenerated {}/", config.display(), dir.display());
            }
            let res = slamhdl_flow::run_yosys(&dir, &g.rtl_set).map_err(|e| e.to_string())?;
            let json = res.to_json();
            slamhdl_config::atomic::write_file_atomic(&dir.join("resources.json"), json.as_bytes())
                .map_err(|e| format!("{}/resources.json: {e}", dir.display()))?;
            print!("{json}");
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(e),
    }
}
