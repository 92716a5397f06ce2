//! `slamhdl`: the command-line interface. It only parses arguments, calls the
//! library crates and hands their outputs to `slamhdl_io` (checked before
//! the work, committed together after it); see ARCHITECTURE.md.

use clap::{Args, Parser, Subcommand};
use slamhdl_config::{find_configs, parse_file, ConfigFile, HardwareConfig};
use slamhdl_io::manifest::{Manifest, MANIFEST};
use slamhdl_io::{msg, Outputs, Scratch};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Every environment variable slamhdl reads (also in the README).
const ENV_HELP: &str = "\
Environment variables:
  SLAMHDL_VERILATOR_CACHE  where Verilator builds are cached
                           (default: $XDG_CACHE_HOME/slamhdl/verilator, else ~/.cache/slamhdl/verilator)
  XDG_CACHE_HOME, HOME     locate that default cache directory
  VERILATOR                the Verilator binary (default: verilator)
  CXX                      the C++ compiler Verilator builds with (default: g++)
  SLAMHDL_YOSYS            the Yosys binary of `report` (default: yosys)
  IVERILOG, VVP            the Icarus Verilog binaries (default: iverilog, vvp; tests only)
  TMPDIR                   where scratch directories go (removed on exit, error, SIGINT and SIGTERM)
  SLAMHDL_TEST_IMAGES      extra image directories for the test suite (`:`-separated; tests only)

Outputs: a command writes only the outputs it is asked for. An output directory gets a
.slamhdl-manifest; one that slamhdl does not own is refused unless --force is given.
Every output path is checked before the work, and all outputs are written together at the end.";

#[derive(Parser)]
#[command(name = "slamhdl", version, about = "Generate verified RTL for embedded SLAM accelerators (Zynq-7020)", after_help = ENV_HELP)]
struct Cli {
    /// Print nothing but errors (no messages, warnings or progress).
    #[arg(long, short, global = true)]
    quiet: bool,
    /// Write into an output directory that slamhdl does not own (only
    /// slamhdl's own files are written; nothing else is touched), and
    /// overwrite files slamhdl wrote that were changed since.
    #[arg(long, global = true)]
    force: bool,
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
    /// BRIEF descriptors (docs/brief.md) of the points of a binary PGM image,
    /// on one of three engines, which write identical files.
    Brief {
        /// A binary PGM (P5, maxval 255).
        image: PathBuf,
        /// The points: a CSV with the header `x,y`.
        #[arg(long)]
        points: PathBuf,
        /// The output: `x,y,descriptor` per point, in the input's order.
        #[arg(long)]
        out: PathBuf,
        /// A hardware config of core `slam_frontend` (default: the built-in
        /// copy of configs/slam_frontend_vga.toml). Hardware is generated for
        /// the image's size.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Which engine computes the descriptors.
        #[arg(long, value_enum, default_value = "golden")]
        engine: EngineArg,
        #[command(flatten)]
        schedule: Schedule,
    },
    /// The EKF covariance update P - K Z K^T (docs/kzkt.md) on one of three
    /// engines, which write identical P_out.npy: `--seed S` draws an EKF
    /// correction (written to --out as P.npy, K.npy, Z.npy), `--input DIR`
    /// reads one (`<f4`, C order). Writes P_out.npy and stats.json.
    Kzkt {
        /// A hardware config of core `kzkt` (default: the built-in copy of
        /// configs/ekf_n20.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Which engine runs the update.
        #[arg(long, value_enum, default_value = "golden")]
        engine: EngineArg,
        /// Draw a random EKF correction of the config's n from this seed:
        /// a symmetric positive definite P, the gain K and the innovation
        /// covariance Z.
        #[arg(long, value_name = "S", conflicts_with = "input")]
        seed: Option<u64>,
        /// Read DIR/P.npy (n x n), DIR/K.npy (n x 2) and DIR/Z.npy (2 x 2).
        #[arg(long, value_name = "DIR")]
        input: Option<PathBuf>,
        /// The output directory: P_out.npy, stats.json (and the inputs,
        /// with --seed).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        #[command(flatten)]
        schedule: Schedule,
    },
    /// Everything for a ZedBoard Vivado project from a config (issue 14):
    /// OUT/<name>/ with the RTL behind an AXI4-Lite slave, the register
    /// map's C header, a driver example, the IP packaging, block design and
    /// build scripts, and a FuseSoC core.
    Package {
        /// A hardware config (TOML).
        config: PathBuf,
        /// Output root: files go to OUT/<config name>/.
        #[arg(long, default_value = "package")]
        out: PathBuf,
    },
    /// Track frame 1's strongest tile corners into frame 2 with the
    /// correlator cores (docs/brief.md): `ref_x,ref_y,x,y,distance`.
    Match {
        /// Frame 1, a binary PGM: its tile corners become the references.
        frame1: PathBuf,
        /// Frame 2, of the same size: searched in a window around each.
        frame2: PathBuf,
        /// A hardware config of core `slam_frontend` (default: the built-in
        /// copy of configs/slam_frontend_vga.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// The search window's side W: a W x W ROI centred on each reference
        /// (`x0 = ref_x - floor(W / 2)`), clipped to the image.
        #[arg(long, default_value_t = 31)]
        window: i64,
        /// Which engine runs the front end.
        #[arg(long, value_enum, default_value = "golden")]
        engine: EngineArg,
        #[command(flatten)]
        schedule: Schedule,
        /// The output CSV.
        #[arg(long)]
        out: PathBuf,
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
        /// Output directory (created, or updated in place when slamhdl owns it).
        #[arg(long)]
        out: PathBuf,
    },
    /// Simulate an event camera moving through a textured scene (ESIM-style):
    /// writes events.txt, groundtruth.txt, calib.txt and depth_gt.png.
    SimulateEvents {
        /// A scene config (a `[scene]` TOML file, see crates/events/SCENE.md).
        #[arg(long)]
        scene: PathBuf,
        /// The output directory (created, or updated in place when slamhdl owns it).
        #[arg(long)]
        out: PathBuf,
    },
    /// Reconstruct depth from events with EMVS (the event-based space sweep of
    /// Eventor's host side): depth maps, confidence, mask, point cloud, stats.
    Emvs(slamhdl_emvs::cli::EmvsArgs),
    /// Synthesize the generated RTL with Yosys (synth_xilinx -family xc7) and
    /// write OUT/<name>/resources.json beside it (regenerating stale RTL
    /// first; RTL edited by hand is not overwritten without --force).
    Report {
        /// A hardware config (TOML).
        config: PathBuf,
        /// Output root used by `generate`.
        #[arg(long, default_value = "rtl-out")]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
enum EngineArg {
    Golden,
    Sim,
    Verilator,
}

/// The built-in default FAST config.
const DEFAULT_FAST_CONFIG: &str = include_str!("../../../configs/fast_vga.toml");
const DEFAULT_FRONTEND_CONFIG: &str = include_str!("../../../configs/slam_frontend_vga.toml");

/// `kzkt`'s config without `--config`.
const DEFAULT_KZKT_CONFIG: &str = include_str!("../../../configs/ekf_n20.toml");

/// Names other commands write into a generated RTL directory (`report`'s
/// resources.json, `scripts/eventor-rate`'s rate.json).
const RTL_COMPANIONS: [&str; 2] = ["resources.json", "rate.json"];

fn fail(msg: impl std::fmt::Display) -> ExitCode {
    for line in msg.to_string().lines() {
        eprintln!("error: {line}");
    }
    ExitCode::FAILURE
}

/// A hardware config, or `None` with the kind of a config that describes no
/// hardware. An `[emvs]` table in a hardware config (slamhdl-config leaves
/// it to slamhdl-emvs) is validated too.
fn load(path: &Path) -> Result<Result<HardwareConfig, &'static str>, String> {
    match parse_file(path).map_err(|e| e.to_string())? {
        ConfigFile::Hardware(c) => {
            if c.delegated.contains(&"emvs") {
                slamhdl_emvs::EmvsConfig::from_hardware_file(path).map_err(|e| e.to_string())?;
            }
            Ok(Ok(c))
        }
        ConfigFile::NonHardware { kind, .. } => Ok(Err(kind)),
    }
}

fn load_hardware(path: &Path) -> Result<HardwareConfig, String> {
    load(path)?.map_err(|kind| format!("{}: a `[{kind}]` config describes no hardware", path.display()))
}

/// The set of relative paths of a generated file list, as a predicate.
fn names_of(files: &[(String, Vec<u8>)]) -> impl Fn(&str) -> bool + 'static {
    let set: BTreeSet<String> = files.iter().map(|(p, _)| p.clone()).collect();
    move |rel: &str| set.contains(rel)
}

fn generate(config: Option<PathBuf>, all: bool, configs: &Path, out: &Path, tb_out: &Path, force: bool) -> Result<(), String> {
    let paths = match (config, all) {
        (Some(_), true) => return Err("give a config or --all, not both".into()),
        (None, false) => return Err("give a config file, or --all for every config under --configs".into()),
        (Some(p), false) => vec![p],
        (None, true) => find_configs(configs).map_err(|e| e.to_string())?,
    };
    if all && paths.is_empty() {
        msg::warn(format!("generate --all: no config (*.toml) found under {}; nothing generated", configs.display()));
        return Ok(());
    }
    // Validate and generate everything in memory first: nothing is written if any fails.
    let mut cfgs = vec![];
    let mut errors = vec![];
    for p in &paths {
        match load(p) {
            Ok(Ok(c)) => cfgs.push(c),
            Ok(Err(kind)) if all => msg::say(format!("{}: skipped, a `[{kind}]` config describes no hardware", p.display())),
            Ok(Err(kind)) => errors.push(format!("{}: a `[{kind}]` config describes no hardware", p.display())),
            Err(e) => errors.push(e),
        }
    }
    if all && cfgs.is_empty() && errors.is_empty() {
        msg::warn(format!("generate --all: no hardware config found under {}; nothing generated", configs.display()));
        return Ok(());
    }
    let mut names = BTreeMap::new();
    for c in &cfgs {
        if let Some(prev) = names.insert(c.name.clone(), c.path.clone()) {
            errors.push(format!("{}: design.name `{}` is also used by {}; names must be unique", c.path.display(), c.name, prev.display()));
        }
    }
    let mut generated = vec![];
    for c in &cfgs {
        match slamhdl_gen::generate(c) {
            Ok(g) => generated.push((c, g)),
            Err(e) => errors.push(e.to_string()),
        }
    }
    if !errors.is_empty() {
        return Err(errors.join("\n"));
    }
    let mut plan = Outputs::new("generate", force);
    for c in &cfgs {
        plan.input("CONFIG", &c.path)?;
    }
    let mut dirs = vec![];
    for (c, g) in &generated {
        let rtl = plan.dir_with("--out", &out.join(&g.name), names_of(&g.rtl), &RTL_COMPANIONS)?;
        let tb = plan.dir("--tb-out", &tb_out.join(&g.name), names_of(&g.testbench))?;
        dirs.push((rtl, tb));
        for w in &g.elaborated.design.warnings {
            msg::warn(format!("{}: {w}", c.path.display()));
        }
    }
    let mut staged = plan.stage();
    for ((_, g), (rtl, tb)) in generated.iter().zip(&dirs) {
        staged.dir(*rtl, g.rtl.clone());
        staged.dir(*tb, g.testbench.clone());
    }
    staged.commit()?;
    for (c, g) in &generated {
        msg::say(format!("{}: wrote {}/ and {}/", c.path.display(), out.join(&g.name).display(), tb_out.join(&g.name).display()));
    }
    Ok(())
}

/// The hardware config of a parsed file, or an error for a file that
/// describes none (a scene).
fn hardware(parsed: Result<ConfigFile, slamhdl_config::ConfigError>) -> Result<HardwareConfig, String> {
    match parsed.map_err(|e| e.to_string())? {
        ConfigFile::Hardware(c) => Ok(c),
        ConfigFile::NonHardware { path, kind } => Err(format!("{}: a `[{kind}]` config describes no hardware", path.display())),
    }
}

/// The front end's config (`--config`, or the built-in VGA one), its
/// image rules left to the image's size.
fn frontend_config(config: Option<&Path>) -> Result<slamhdl_config::HardwareConfig, String> {
    let parsed = match config {
        Some(p) => slamhdl_config::parse_file_for_run(p),
        None => slamhdl_config::parse_str_for_run(Path::new("configs/slam_frontend_vga.toml (built in)"), DEFAULT_FRONTEND_CONFIG),
    };
    let cfg = hardware(parsed)?;
    if cfg.core.as_slam_frontend().is_none() {
        return Err(format!("{}: `design.core` must be \"slam_frontend\" for this command", cfg.path.display()));
    }
    Ok(cfg)
}

/// A frame of the front end: its size within the hardware's limits, the
/// config's tile grid checked against it.
fn frontend_image(cfg: &slamhdl_config::HardwareConfig, path: &Path) -> Result<slamhdl_golden::GrayImage, String> {
    let img = slamhdl_golden::pgm::read_pgm(path).map_err(|e| e.to_string())?;
    let (w, h) = (img.width, img.height);
    let min = slamhdl_config::cores::slam_frontend::MIN_IMAGE_SIZE as usize;
    if w < min || h < min || w > 4096 || h > 4096 {
        return Err(format!(
            "{}: the image is {w}x{h}: the SLAM front end needs {min}..=4096 pixels in each direction (the 9 x 9 BRIEF patch)",
            path.display()
        ));
    }
    cfg.with_image_size(w as u32, h as u32).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(img)
}

/// `package`: the config's package (`slamhdl_gen::package`) into
/// `OUT/<name>/`.
fn package(config: &Path, out: &Path, force: bool) -> Result<(), String> {
    let cfg = match load(config)? {
        Ok(c) => c,
        Err(kind) => return Err(format!("{}: a `[{kind}]` config describes no hardware", config.display())),
    };
    let pk = slamhdl_gen::package::package(&cfg).map_err(|e| e.to_string())?;
    let mut plan = Outputs::new("package", force);
    plan.input("CONFIG", config)?;
    let dir = plan.dir("--out", &out.join(&pk.name), names_of(&pk.files))?;
    let mut staged = plan.stage();
    staged.dir(dir, pk.files);
    staged.commit()?;
    msg::say(format!("{}: wrote {}/", config.display(), out.join(&pk.name).display()));
    Ok(())
}

/// `kzkt`: the config (`--config`, or the built-in `configs/ekf_n20.toml`),
/// the problem (`--seed` or `--input`), the update on the engine, the
/// outputs in `--out` written together.
fn kzkt(
    config: Option<&Path>,
    engine: EngineArg,
    seed: Option<u64>,
    input: Option<&Path>,
    out: &Path,
    schedule: Schedule,
    force: bool,
) -> Result<(), String> {
    let schedule = schedule.check(engine)?;
    if seed.is_none() == input.is_none() {
        return Err("give exactly one of --seed S (a random EKF correction) and --input DIR (P.npy, K.npy, Z.npy)".into());
    }
    let mut plan = Outputs::new("kzkt", force);
    if let Some(p) = config {
        plan.input("--config", p)?;
    }
    let names = ["P.npy", "K.npy", "Z.npy"];
    if let Some(dir) = input {
        let same = match (dir.canonicalize(), out.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => dir == out,
        };
        if same {
            return Err(format!(
                "--out {} is the --input directory: P_out.npy and stats.json would go beside {}; give --out another directory",
                out.display(),
                dir.join("P.npy").display()
            ));
        }
        for n in names {
            plan.input("--input", &dir.join(n))?;
        }
    }
    let mut ids = vec![];
    if seed.is_some() {
        for n in names {
            ids.push(plan.file("--out", &out.join(n))?);
        }
    }
    let p_out = plan.file("--out", &out.join("P_out.npy"))?;
    let stats = plan.file("--out", &out.join("stats.json"))?;
    let parsed = match config {
        Some(p) => slamhdl_config::parse_file(p),
        None => slamhdl_config::parse_str(Path::new("configs/ekf_n20.toml (built in)"), DEFAULT_KZKT_CONFIG),
    };
    let cfg = hardware(parsed)?;
    let n = slamhdl_engines::kzkt::params(&cfg)?.n as usize;
    let (problem, input_json) = match (seed, input) {
        (Some(s), _) => (slamhdl_golden::kzkt::Problem::ekf(n, s), slamhdl_engines::kzkt::Source::Seed(s)),
        (None, Some(dir)) => {
            let mut bytes = vec![];
            for name in names {
                let f = dir.join(name);
                bytes.push((f.display().to_string(), std::fs::read(&f).map_err(|e| format!("{}: {e}", f.display()))?));
            }
            let files = [0, 1, 2].map(|k| (bytes[k].0.as_str(), bytes[k].1.as_slice()));
            let pr = slamhdl_engines::kzkt::problem_from_npy(n, files)?;
            (pr, slamhdl_engines::kzkt::Source::Dir(dir.display().to_string()))
        }
        (None, None) => unreachable!("checked above"),
    };
    let work = Scratch::new().map_err(|e| e.to_string())?;
    let req = slamhdl_engines::kzkt::KzktRequest {
        config: cfg,
        engine: engine_of(engine),
        cache_root: slamhdl_cosim::default_cache_root(),
        work_dir: work.path().to_path_buf(),
        schedule,
    };
    let r = slamhdl_engines::kzkt::run(&req, &problem);
    drop(work);
    let r = r?;
    let stats_text = slamhdl_engines::kzkt::stats_json(&req, &problem, &r, &input_json)?;
    let mut staged = plan.stage();
    if seed.is_some() {
        for (id, (_, bytes)) in ids.into_iter().zip(slamhdl_engines::kzkt::problem_npy(&problem)) {
            staged.file(id, bytes);
        }
    }
    staged.file(p_out, slamhdl_engines::kzkt::p_out_npy(n, &r.p));
    staged.file(stats, stats_text.into_bytes());
    staged.commit()?;
    msg::say(format!("{}: n = {n}, {} cycles ({})", out.display(), r.cycles.compute, req.engine.name()));
    Ok(())
}

/// The co-simulation bench's schedule of `brief` and `match` on the
/// hardware engines: random idle cycles on the pixel stream and random
/// back-pressure on every output stream. The results do not depend on it,
/// only the cycles do.
#[derive(Args, Clone, Copy, Debug)]
struct Schedule {
    /// sim / verilator: the seed of the bench's random idle and stall cycles (default 1).
    #[arg(long, value_name = "N")]
    bench_seed: Option<u64>,
    /// sim / verilator: probability of an idle cycle before each pixel of
    /// the stream, in [0, 1) (default 0).
    #[arg(long, value_name = "P")]
    idle: Option<f64>,
    /// sim / verilator: probability per cycle that an output stream is not
    /// ready, in [0, 1) (default 0).
    #[arg(long, value_name = "P")]
    stall: Option<f64>,
}

impl Schedule {
    /// `(seed, idle, stall)` for the engine, or an error naming the option
    /// that is out of range or given to the golden model.
    fn check(self, engine: EngineArg) -> Result<(u64, f64, f64), String> {
        let given = [("--bench-seed", self.bench_seed.is_some()), ("--idle", self.idle.is_some()), ("--stall", self.stall.is_some())];
        if engine == EngineArg::Golden {
            if let Some((flag, _)) = given.iter().find(|g| g.1) {
                return Err(format!("{flag} is an option of --engine sim and --engine verilator (the RTL's bench), not of --engine golden"));
            }
        }
        for (flag, p) in [("--idle", self.idle), ("--stall", self.stall)] {
            if let Some(p) = p {
                if !(0.0..1.0).contains(&p) {
                    return Err(format!("{flag} {p}: a probability must be in [0, 1)"));
                }
            }
        }
        Ok((self.bench_seed.unwrap_or(1), self.idle.unwrap_or(0.0), self.stall.unwrap_or(0.0)))
    }
}

fn engine_of(e: EngineArg) -> slamhdl_engines::Engine {
    match e {
        EngineArg::Golden => slamhdl_engines::Engine::Golden,
        EngineArg::Sim => slamhdl_engines::Engine::Sim,
        EngineArg::Verilator => slamhdl_engines::Engine::Verilator,
    }
}

fn brief(
    image: &Path,
    points: &Path,
    out: &Path,
    config: Option<&Path>,
    engine: EngineArg,
    schedule: Schedule,
    force: bool,
) -> Result<(), String> {
    let schedule = schedule.check(engine)?;
    let mut plan = Outputs::new("brief", force);
    plan.input("IMAGE", image)?;
    plan.input("--points", points)?;
    if let Some(p) = config {
        plan.input("--config", p)?;
    }
    let out_id = plan.file("--out", out)?;
    let cfg = frontend_config(config)?;
    let img = frontend_image(&cfg, image)?;
    let text = std::fs::read_to_string(points).map_err(|e| format!("{}: {e}", points.display()))?;
    let pts = slamhdl_engines::frontend::parse_points(points, &text, img.width as u32, img.height as u32)?;
    let work = Scratch::new().map_err(|e| e.to_string())?;
    let mut req = slamhdl_engines::frontend::FrontendRequest::new(
        cfg,
        engine_of(engine),
        true,
        slamhdl_cosim::default_cache_root(),
        work.path().to_path_buf(),
    );
    req.schedule = schedule;
    let r = slamhdl_engines::frontend::run(&req, &img, &[]);
    drop(work);
    let r = r?;
    let d = r.descriptors.ok_or("internal: no descriptors")?;
    let csv = slamhdl_engines::frontend::descriptors_csv(&pts, &d, img.width as u32)?;
    let mut staged = plan.stage();
    staged.file(out_id, csv.into_bytes());
    staged.commit()?;
    msg::say(format!("{}: {} descriptors", image.display(), pts.len()));
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn track(
    frame1: &Path,
    frame2: &Path,
    config: Option<&Path>,
    window: i64,
    engine: EngineArg,
    schedule: Schedule,
    out: &Path,
    force: bool,
) -> Result<(), String> {
    let schedule = schedule.check(engine)?;
    let mut plan = Outputs::new("match", force);
    plan.input("FRAME1", frame1)?;
    plan.input("FRAME2", frame2)?;
    if let Some(p) = config {
        plan.input("--config", p)?;
    }
    let out_id = plan.file("--out", out)?;
    let cfg = frontend_config(config)?;
    let a = frontend_image(&cfg, frame1)?;
    let b = frontend_image(&cfg, frame2)?;
    if (a.width, a.height) != (b.width, b.height) {
        return Err(format!(
            "{} is {}x{} but {} is {}x{}: the frames must have one size",
            frame1.display(),
            a.width,
            a.height,
            frame2.display(),
            b.width,
            b.height
        ));
    }
    let max = a.width.min(a.height) as i64;
    if !(1..=max).contains(&window) {
        return Err(format!("--window: {window} is out of range (allowed 1..={max}, the image's smaller side)"));
    }
    let work = Scratch::new().map_err(|e| e.to_string())?;
    let mut req = slamhdl_engines::frontend::FrontendRequest::new(
        cfg,
        engine_of(engine),
        false,
        slamhdl_cosim::default_cache_root(),
        work.path().to_path_buf(),
    );
    req.schedule = schedule;
    let r = slamhdl_engines::frontend::track(&req, &a, &b, window as u32);
    drop(work);
    let (refs, matches) = r?;
    let mut staged = plan.stage();
    staged.file(out_id, slamhdl_engines::frontend::matches_csv(&refs, &matches).into_bytes());
    staged.commit()?;
    msg::say(format!(
        "{}: {} references, {} found in {}",
        frame1.display(),
        refs.len(),
        matches.iter().filter(|m| m.is_some()).count(),
        frame2.display()
    ));
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn fast(
    image: &Path,
    config: Option<&Path>,
    threshold: Option<i64>,
    engine: EngineArg,
    corners: &Path,
    tiles: Option<&Path>,
    overlay: Option<&Path>,
    force: bool,
) -> Result<(), String> {
    let mut plan = Outputs::new("fast", force);
    plan.input("IMAGE", image)?;
    if let Some(p) = config {
        plan.input("--config", p)?;
    }
    let corners_out = plan.file("--corners", corners)?;
    let tiles_out = tiles.map(|p| plan.file("--tiles", p)).transpose()?;
    let overlay_out = overlay.map(|p| plan.file("--overlay", p)).transpose()?;

    // The tile limits are checked against the image's size, below.
    let parsed = match config {
        Some(p) => slamhdl_config::parse_file_for_run(p),
        None => slamhdl_config::parse_str_for_run(Path::new("configs/fast_vga.toml (built in)"), DEFAULT_FAST_CONFIG),
    };
    let mut cfg = match parsed.map_err(|e| e.to_string())? {
        ConfigFile::Hardware(c) => c,
        ConfigFile::NonHardware { path, kind } => return Err(format!("{}: a `[{kind}]` config describes no hardware", path.display())),
    };
    let (tile_width, tile_height) = {
        let t = slamhdl_engines::fast::fast_core(&cfg)?.tessellation;
        (t.tile_width, t.tile_height)
    };
    if let Some(t) = threshold {
        cfg = cfg.with_threshold(t).map_err(|e| e.to_string())?;
    }
    let img = slamhdl_golden::pgm::read_pgm(image).map_err(|e| e.to_string())?;
    let want_tiles = tiles.is_some() || overlay.is_some();
    slamhdl_engines::fast::check_image(&cfg, &img, image, want_tiles)?;
    let engine = match engine {
        EngineArg::Golden => slamhdl_engines::Engine::Golden,
        EngineArg::Sim => slamhdl_engines::Engine::Sim,
        EngineArg::Verilator => slamhdl_engines::Engine::Verilator,
    };
    let work = Scratch::new().map_err(|e| e.to_string())?;
    let req = slamhdl_engines::fast::FastRequest {
        config: cfg.clone(),
        tiles: want_tiles,
        engine,
        cache_root: slamhdl_cosim::default_cache_root(),
        work_dir: work.path().to_path_buf(),
    };
    let result = slamhdl_engines::fast::run(&req, &img);
    drop(work);
    let result = result?;
    let mut staged = plan.stage();
    staged.file(corners_out, slamhdl_engines::fast::corners_csv(&result.corners).into_bytes());
    if let (Some(id), Some(t)) = (tiles_out, &result.tiles) {
        staged.file(id, slamhdl_engines::fast::tiles_csv(t).into_bytes());
    }
    if let Some(id) = overlay_out {
        let pic = slamhdl_engines::overlay::draw(
            &img,
            &result.corners,
            result.tiles.as_deref(),
            tile_width,
            tile_height,
        );
        staged.file(id, pic.to_png()?);
    }
    staged.commit()?;
    msg::say(format!("{}: {} corners{}", image.display(), result.corners.len(), match &result.tiles {
        Some(t) => format!(", {} of {} tiles with a corner", t.iter().filter(|x| x.found).count(), t.len()),
        None => String::new(),
    }));
    if let Some(st) = &result.stats {
        if engine == slamhdl_engines::Engine::Verilator {
            msg::say(format!(
                "verilator: {} cycles from the first pixel to the last output beat, {:.4} pixels per cycle, latency L = {} cycles (per-pixel stream){}",
                st.cycles,
                st.pixels_per_cycle,
                st.latency,
                st.tile_latency.map(|l| format!(", {l} cycles (tile stream)")).unwrap_or_default()
            ));
        }
    }
    Ok(())
}

fn vectors(config: &Path, image: &Path, threshold_port: u8, out: &Path, force: bool) -> Result<(), String> {
    let mut plan = Outputs::new("vectors", force);
    plan.input("CONFIG", config)?;
    plan.input("--image", image)?;
    let cfg = load_hardware(config)?;
    let g = slamhdl_gen::generate(&cfg).map_err(|e| e.to_string())?;
    let mut names = BTreeSet::new();
    for p in g.tb.in_streams.iter().chain(&g.tb.out_streams) {
        names.insert(slamhdl_cosim::vectors::in_stream_file(&p.prefix));
        names.insert(slamhdl_cosim::vectors::out_stream_file(&p.prefix));
        names.insert(slamhdl_cosim::vectors::count_file(&p.prefix));
    }
    names.insert(slamhdl_cosim::vectors::STATUS_FILE.to_string());
    let known = names.clone();
    let dir = plan.dir("--out", out, move |rel: &str| known.contains(rel))?;
    let size = slamhdl_engines::fast::fast_core(&cfg)?.image;
    let img = slamhdl_golden::pgm::read_pgm(image).map_err(|e| e.to_string())?;
    if (img.width as u32, img.height as u32) != (size.width, size.height) {
        return Err(format!(
            "{}: the image is {}x{} but {} is generated for {}x{} (`image.width`, `image.height`)",
            image.display(),
            img.width,
            img.height,
            config.display(),
            size.width,
            size.height
        ));
    }
    let beats = slamhdl_golden::fast_stream::frame_beats(&img, threshold_port);
    let v = slamhdl_engines::fast::vectors(&cfg, &g.tb, &beats);
    let tmp = Scratch::new().map_err(|e| e.to_string())?;
    v.write_dir(&g.tb, tmp.path()).map_err(|e| e.to_string())?;
    let mut files = vec![];
    for e in std::fs::read_dir(tmp.path()).map_err(|e| format!("{}: {e}", tmp.path().display()))? {
        let p = e.map_err(|e| e.to_string())?.path();
        let name = p.file_name().unwrap_or_default().to_string_lossy().to_string();
        if !names.contains(&name) {
            return Err(format!("internal: the vector writer wrote {name}, which is not among the bench's files"));
        }
        let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        files.push((name, bytes));
    }
    drop(tmp);
    files.sort();
    let mut staged = plan.stage();
    staged.dir(dir, files);
    staged.commit()?;
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    msg::say(format!(
        "{}: wrote {}/ ({} input beats); run: make -C testbenches/{} RTL_DIR={} VECTORS={}",
        config.display(),
        out.display(),
        beats.len(),
        cfg.name,
        abs(&Path::new("rtl-out").join(&cfg.name)).display(),
        abs(out).display()
    ));
    Ok(())
}

fn simulate_events(scene: &Path, out: &Path, force: bool) -> Result<(), String> {
    let mut plan = Outputs::new("simulate-events", force);
    plan.input("--scene", scene)?;
    let dir = plan.dir("--out", out, |rel: &str| slamhdl_events::scene::DATASET_FILES.contains(&rel))?;
    let sc = slamhdl_events::scene::Scene::from_file(scene).map_err(|e| e.to_string())?;
    let pb = msg::progress(0, "frames x bands", "simulating events");
    let o = slamhdl_events::scene::simulate_with_progress(&sc, &|done, total| {
        pb.set_length(total);
        pb.set_position(done);
    });
    pb.finish_and_clear();
    if o.events.is_empty() {
        msg::warn(format!(
            "{}: the scene yields no events (nothing moves against a textured surface, or the contrast thresholds are too high); the dataset has an empty events.txt",
            scene.display()
        ));
    }
    let files = slamhdl_events::scene::dataset_files(&o).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut staged = plan.stage();
    staged.dir(dir, files);
    staged.commit()?;
    msg::say(format!(
        "{}: {} events ({} on, {} off) over {:.3} s, {} frames rendered in {:.2} s; wrote {}/",
        scene.display(),
        o.events.len(),
        o.stats.events_on,
        o.stats.events_off,
        o.duration,
        o.stats.frames,
        o.stats.elapsed_s,
        out.display()
    ));
    Ok(())
}

fn report(config: &Path, out: &Path, force: bool) -> Result<(), String> {
    // `report` regenerates generate's files: it writes them as `generate`.
    let mut plan = Outputs::new("generate", force);
    plan.input("CONFIG", config)?;
    let cfg = load_hardware(config)?;
    let g = slamhdl_gen::generate(&cfg).map_err(|e| e.to_string())?;
    let dir = out.join(&g.name);
    // Synthesize exactly what generate writes: regenerate when stale, but
    // never over RTL edited by hand (without --force).
    let stale = g.rtl.iter().any(|(rel, bytes)| std::fs::read(dir.join(rel)).ok().as_deref() != Some(bytes.as_slice()));
    let rtl_out = if stale {
        if dir.is_dir() && !force {
            match Manifest::read(&dir)? {
                None if std::fs::read_dir(&dir).map(|mut d| d.next().is_some()).unwrap_or(false) => {
                    return Err(format!(
                        "{}: its RTL differs from what slamhdl generate writes for {} and it has no {MANIFEST}, so slamhdl cannot tell \
                         whether it was edited by hand; report synthesizes the generated RTL and would overwrite it: run \
                         `slamhdl generate {}` first, or give --force",
                        dir.display(),
                        config.display(),
                        config.display()
                    ))
                }
                _ => {}
            }
        }
        // An edited file that the manifest lists is refused here.
        Some(plan.dir_with("--out", &dir, names_of(&g.rtl), &RTL_COMPANIONS)?)
    } else {
        None
    };
    let res_path = dir.join("resources.json");
    let res_out = plan.file("resources.json", &res_path)?;
    // Yosys runs on a scratch copy of the generated RTL, so nothing is
    // written before it succeeds.
    let work = Scratch::new().map_err(|e| e.to_string())?;
    for (rel, bytes) in &g.rtl {
        let p = work.path().join(rel);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        std::fs::write(&p, bytes).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    let res = slamhdl_flow::run_yosys(work.path(), &g.rtl_set).map_err(|e| e.to_string())?;
    drop(work);
    // the Yosys counts, and the paper's budget beside them for a core that has one
    let json = slamhdl_gen::resources_json(&g.elaborated, &res);
    let mut staged = plan.stage();
    if let Some(id) = rtl_out {
        staged.dir(id, g.rtl.clone());
    }
    staged.file(res_out, json.clone().into_bytes());
    staged.commit()?;
    if stale {
        msg::say(format!("{}: regenerated {}/", config.display(), dir.display()));
    }
    msg::say_raw(&json);
    msg::say(format!("{}: wrote {}", config.display(), res_path.display()));
    Ok(())
}

/// What `slamhdl emvs --engine sim|verilator` takes from a config's
/// hardware tables (its `[emvs]` table is `slamhdl-emvs`'s).
#[derive(Debug, Clone, Copy, PartialEq)]
struct EventorSettings {
    /// `[eventor] pe_count`, when the file writes it.
    pe_count: Option<u32>,
    /// `[design] clock_mhz`, when the file writes it.
    clock_mhz: Option<f64>,
    /// `[eventor] mem_ports` (its default, 4, when not written).
    mem_ports: u32,
    /// `[eventor] cache_lines` (its default, 4096, when not written).
    cache_lines: u32,
    /// `[eventor] brick` (its default, `[2, 2, 4]`, when not written).
    brick: [u32; 3],
    /// `[eventor] clear` (its default, `"full"`, when not written).
    clear: slamhdl_cores::eventor::interface::ClearMode,
}

/// The [`EventorSettings`] of a config's text, each field read through its
/// schema constant (a bad value: `PATH:LINE:COL: field ... (allowed ...)`).
fn eventor_settings(path: &Path, text: &str) -> Result<EventorSettings, String> {
    use slamhdl_config::reader::{FloatRange, TomlReader};
    use slamhdl_config::schema::{EVENTOR_BRICK, EVENTOR_CACHE_LINES, EVENTOR_CLEAR, EVENTOR_MEM_PORTS, EVENTOR_PE_COUNT};
    use slamhdl_cores::eventor::interface::ClearMode;
    let mut r = TomlReader::new(path, text);
    let Some(doc) = r.parse() else {
        return Err(r.into_error().to_string());
    };
    let root = doc.as_table();
    let ev = r.table(root, "eventor", None);
    // pe_count only when written: --pe-count, else the engine's default
    let pe = ev.as_ref().filter(|t| t.get("pe_count").is_some());
    let pe = pe.and_then(|t| r.int(t, "pe_count", EVENTOR_PE_COUNT.range.clone(), None)).map(|v| v as u32);
    let mem_ports = EVENTOR_MEM_PORTS.read(&mut r, ev.as_ref());
    let cache_lines = EVENTOR_CACHE_LINES.read(&mut r, ev.as_ref());
    let brick = EVENTOR_BRICK.read(&mut r, ev.as_ref());
    let clear = EVENTOR_CLEAR.read(&mut r, ev.as_ref());
    let clock = r.table(root, "design", None).and_then(|t| r.float(&t, "clock_mhz", FloatRange::closed(1.0, 500.0), None));
    let settings = (|| {
        let brick = brick?;
        Some(EventorSettings {
            pe_count: pe,
            clock_mhz: clock,
            mem_ports: mem_ports? as u32,
            cache_lines: cache_lines? as u32,
            brick: [brick[0] as u32, brick[1] as u32, brick[2] as u32],
            clear: if clear? == "map" { ClearMode::Map } else { ClearMode::Full },
        })
    })();
    r.finish(settings).map_err(|e| e.to_string())
}

/// `slamhdl emvs`: the hardware engines (`--engine sim|verilator`, Eventor's
/// RTL, `slamhdl_engines::eventor`) built here and handed to
/// `slamhdl_emvs::cli::run_with`. K is `--pe-count`, else the config's
/// `[eventor] pe_count` (without `--config`, the built-in copy of
/// `configs/eventor_davis.toml`'s), else 8; the clock the config's
/// `[design] clock_mhz`, else 130 MHz; the vote execute unit's
/// `mem_ports`, `cache_lines`, `brick` and `clear` the config's `[eventor]` ones,
/// else their defaults. The DRAM model (`EventorOptions::dram`) has its
/// defaults but for `mem_ports` ports and the bench options:
/// `--dram-seed N` its seed, `--dram-extra-latency N` an extra latency per
/// burst uniform over `0..=N` (probability `N / (N + 1)` of one drawn
/// uniformly in `1..=N`, reads and writes), `--dram-stall P` the stall
/// probability of AR, AW and W; its parameters go into `stats.json`
/// beside the figures (`hardware.dram_model`).
fn emvs(args: &slamhdl_emvs::cli::EmvsArgs, force: bool) -> Result<(), String> {
    use slamhdl_emvs::cli::Engine as E;
    let engine = match args.engine {
        E::Sim => slamhdl_engines::Engine::Sim,
        E::Verilator => slamhdl_engines::Engine::Verilator,
        E::Float | E::Quantized => return slamhdl_emvs::cli::run(args, force),
    };
    slamhdl_emvs::cli::check_bench_options(args)?;
    let cfg = slamhdl_emvs::cli::load_config(args)?;
    let settings = match &args.config {
        Some(p) => eventor_settings(p, &slamhdl_config::reader::read_text(p, "config file").map_err(|e| e.to_string())?)?,
        None => eventor_settings(Path::new("configs/eventor_davis.toml (built in)"), slamhdl_emvs::config::BUILTIN_CONFIG)?,
    };
    let work = Scratch::new().map_err(|e| e.to_string())?;
    let mut o = slamhdl_engines::eventor::EventorOptions::new(
        engine,
        u32::try_from(cfg.packet_size).unwrap_or(u32::MAX),
        slamhdl_cosim::default_cache_root(),
        work.path().to_path_buf(),
    );
    o.pe_count = args.pe_count.or(settings.pe_count).unwrap_or(slamhdl_engines::eventor::DEFAULT_PE_COUNT);
    o.clock_mhz = settings.clock_mhz.unwrap_or(slamhdl_engines::eventor::DEFAULT_CLOCK_MHZ);
    o.vote.mem_ports = settings.mem_ports;
    o.vote.cache_lines = settings.cache_lines;
    o.vote.brick = settings.brick;
    o.vote.clear = settings.clear;
    o.seed = args.bench_seed.unwrap_or(1);
    o.idle = args.idle.unwrap_or(0.0);
    o.stall = args.stall.unwrap_or(0.0);
    let dram = args.dram_bench();
    o.dram.ports = settings.mem_ports as usize;
    o.dram.seed = dram.seed;
    (o.dram.read_extra_prob, o.dram.read_extra_max) = (dram.extra_prob(), dram.extra_latency);
    (o.dram.write_extra_prob, o.dram.write_extra_max) = (dram.extra_prob(), dram.extra_latency);
    (o.dram.ar_stall_prob, o.dram.aw_stall_prob, o.dram.w_stall_prob) = (dram.stall, dram.stall, dram.stall);
    let d = &o.dram;
    let dram_model = slamhdl_emvs::vote_engine::DramModel {
        ports: d.ports as u64,
        data_width: u64::from(d.data_width),
        max_burst: u64::from(d.max_burst),
        read_latency: d.read_latency,
        write_latency: d.write_latency,
        block_bytes: d.block_bytes,
        slots_per_cycle: u64::from(d.slots_per_cycle),
        max_outstanding_reads: u64::from(d.max_outstanding_reads),
        max_outstanding_writes: u64::from(d.max_outstanding_writes),
        seed: d.seed,
        extra_latency: dram.extra_latency,
        stall: dram.stall,
    };
    let hw = slamhdl_engines::eventor::EventorEngine::new(o)?;
    let r = slamhdl_emvs::cli::run_with(args, force, Some(&hw), Some(dram_model));
    drop(work);
    r
}

fn run(cli: Cli) -> Result<(), String> {
    let force = cli.force;
    match cli.command {
        Command::Generate { config, all, configs, out, tb_out } => generate(config, all, &configs, &out, &tb_out, force),
        Command::Fast { image, config, threshold, engine, corners, tiles, overlay } => {
            fast(&image, config.as_deref(), threshold, engine, &corners, tiles.as_deref(), overlay.as_deref(), force)
        }
        Command::Brief { image, points, out, config, engine, schedule } => {
            brief(&image, &points, &out, config.as_deref(), engine, schedule, force)
        }
        Command::Match { frame1, frame2, config, window, engine, schedule, out } => {
            track(&frame1, &frame2, config.as_deref(), window, engine, schedule, &out, force)
        }
        Command::Package { config, out } => package(&config, &out, force),
        Command::Kzkt { config, engine, seed, input, out, schedule } => {
            kzkt(config.as_deref(), engine, seed, input.as_deref(), &out, schedule, force)
        }
        Command::Vectors { config, image, threshold_port, out } => vectors(&config, &image, threshold_port, &out, force),
        Command::Emvs(args) => emvs(&args, force),
        Command::SimulateEvents { scene, out } => simulate_events(&scene, &out, force),
        Command::Report { config, out } => report(&config, &out, force),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    msg::set_quiet(cli.quiet);
    if let Err(e) = slamhdl_io::scratch::install_signal_cleanup() {
        return fail(format!("cannot install the SIGINT/SIGTERM handler: {e}"));
    }
    let result = run(cli);
    slamhdl_io::scratch::wait_if_interrupted();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eventor_settings_come_from_the_config() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let read = |f: &str| {
            let p = root.join(f);
            eventor_settings(&p, &std::fs::read_to_string(&p).unwrap()).unwrap()
        };
        let pe_clock = |s: EventorSettings| (s.pe_count, s.clock_mhz);
        let vote = |s: EventorSettings| (s.mem_ports, s.cache_lines, s.brick);
        use slamhdl_cores::eventor::interface::ClearMode;
        assert_eq!(read("eventor_davis.toml").clear, ClearMode::Full);
        assert_eq!(read("eventor_davis_fast.toml").clear, ClearMode::Map);
        assert_eq!(pe_clock(read("eventor_davis.toml")), (Some(8), Some(130.0)));
        assert_eq!(vote(read("eventor_davis.toml")), (4, 4096, [2, 2, 4]));
        assert_eq!(pe_clock(read("eventor_davis_fast.toml")), (Some(20), Some(130.0)));
        assert_eq!(vote(read("eventor_davis_fast.toml")), (4, 8192, [1, 1, 16]));
        let builtin = eventor_settings(Path::new("builtin"), slamhdl_emvs::config::BUILTIN_CONFIG).unwrap();
        assert_eq!(builtin, read("eventor_davis.toml"));
        let none = eventor_settings(Path::new("e.toml"), "[emvs]\ndim_z = 9\n").unwrap();
        assert_eq!((pe_clock(none), vote(none)), ((None, None), (4, 4096, [2, 2, 4])));
        let e = eventor_settings(Path::new("e.toml"), "[eventor]\npe_count = 40\n").unwrap_err();
        assert!(e.contains("e.toml:2:") && e.contains("eventor.pe_count"), "{e}");
        let s = eventor_settings(Path::new("e.toml"), "[eventor]\nmem_ports = 2\ncache_lines = 128\nbrick = [1, 4, 4]\n").unwrap();
        assert_eq!((pe_clock(s), vote(s)), ((None, None), (2, 128, [1, 4, 4])));
        for (text, field) in [
            ("[eventor]\nmem_ports = 0\n", "e.toml:2:13: field `eventor.mem_ports` = 0 is out of range (allowed 1..=4)"),
            ("[eventor]\ncache_lines = 100\n", "e.toml:2:15: field `eventor.cache_lines` = 100 is not allowed (a power of two"),
            ("[eventor]\nbrick = [2, 2, 2]\n", "e.toml:2:9: field `eventor.brick` = [2, 2, 2] is not allowed (3 powers of two"),
        ] {
            let e = eventor_settings(Path::new("e.toml"), text).unwrap_err();
            assert!(e.contains(field), "{e}");
        }
    }
}
