//! `slamhdl emvs`: the command-line front end of the reconstruction.
//!
//! ```text
//! slamhdl emvs --events F --poses F --calib F [--config configs/eventor_davis.toml]
//!              [--engine float|quantized|sim|verilator] [--voting nearest|bilinear] [--depth-gt F]
//!              [--dump-dsi F] [--dump-packets F] [--threads N]
//!              [--pe-count K] [--bench-seed N] [--idle P] [--stall P]
//!              [--dram-seed N] [--dram-extra-latency N] [--dram-stall P] --out DIR
//! slamhdl emvs --load-packets F --engine quantized|sim|verilator [--config F] [--depth-gt F]
//!              [--dump-dsi F] [--dump-packets F] [--threads N] [bench options] --out DIR
//! ```
//!
//! Writes `DIR` with slamhdl's output rules (`slamhdl_io`: every output
//! path checked before the work, all outputs of the run committed together,
//! no file slamhdl did not write is touched):
//! `depth.png`, `depth_colored.png`, `confidence.png`, `mask.png`,
//! `points.ply`, `stats.json`. With `reference = "keyviews"` these are the
//! key view nearest the trajectory's middle, and every key view also gets
//! `keyviews/NNN/` with the same files, plus `points_world.ply` (all key
//! views' points in the world frame). `--dump-dsi F` writes the DSI of the
//! (middle) reference view to `F` as `.npy`: shape `(dim_z, dim_y, dim_x)`,
//! C order, dtype `<f4` for the float engine and `<u2` (little-endian
//! `u16`) for the quantized, sim and verilator engines. A progress bar is drawn on stderr when
//! it is a terminal (not with `--quiet`). Warnings (legal but suspicious
//! input) go to stderr and into `stats.json`'s `warnings`.
//!
//! `--engine quantized` is Eventor's fixed-point engine
//! ([`crate::quantized`], `docs/eventor-quantization.md`); it votes nearest
//! only (the config's `voting` is the float engine's; `--voting bilinear`
//! with it is an error). `--dump-packets F` writes its quantized per-packet
//! inputs (the view of `--dump-dsi`); `--load-packets F` replays such a
//! file instead of events, poses and calibration, and gives the same DSI.
//!
//! `--engine sim` and `--engine verilator` run Eventor's generated RTL (the
//! top of `slamhdl_cores::eventor`, elaborated from the config's `[emvs]`
//! DSI and `packet_size` and `--pe-count K`, default 8) on every packet of
//! every reference view, on the DSL simulator or Verilator (the engine is
//! `slamhdl_engines::eventor`, given by the binary through [`run_with`]:
//! this crate knows no hardware). They are the quantized engine on the
//! accelerator: nearest voting only, `--dump-packets` / `--load-packets` as
//! for it, and every output (the PNGs, PLYs, `keyviews/`, `--dump-dsi` as
//! `<u2`) byte-identical to `--engine quantized`'s. `--bench-seed N`,
//! `--idle P` and `--stall P` (probabilities in [0, 1), default 0) set the
//! bench's random idle cycles before each packet-stream beat and its
//! back-pressure on the vote stream. `--dram-seed N` (default 1),
//! `--dram-extra-latency N` (each burst's extra latency uniform over 0 to N
//! cycles, default 0) and `--dram-stall P` (back-pressure on AR, AW and W
//! per port and cycle, default 0) set the DRAM model's random timing; the
//! results do not change with them, only the cycles. These options are
//! refused with the other engines. `stats.json` gains `"hardware"`
//! ([`HardwareStats`]): `cycles_total`, `cycles_per_packet`,
//! `cp_cycles_per_packet` and `pp_cycles_per_packet` (`{"mean", "max"}`,
//! from the top's `last_packet_cycles`, `last_cp_cycles`, `last_pp_cycles`
//! after each packet's `done`; `cycles_total` and the mean of
//! `cycles_per_packet` also count every view's final flush and the clearing
//! of every reference view after the first, `keyframe_cycles`; the first
//! view's clearing is `initial_clear_cycles`, reported, not counted),
//! `votes_per_cycle`, `clock_mhz` (130), `events_per_second` (events into
//! PE_Z0 per second at that clock), `votes_per_slot`, `slots_used`,
//! `clear_slots`, `dram_bytes_read`, `dram_bytes_written`, `flush_cycles`
//! and `dram_model` (the DRAM model's parameters, [`DramModel`], from the
//! binary); the two engines give equal objects for the same options.

use std::path::PathBuf;

use slamhdl_events::{read_calib, read_events, read_trajectory};
use slamhdl_io::msg;

use crate::config::{EmvsConfig, Reference, Voting};
use crate::dsi::Score;
use crate::output::{
    abs_rel, colorize, depth_to_mm, ply, png_gray16, png_gray8, png_rgb8, read_png_gray, Skipped, Stats,
};
use crate::packets_file::{read_packets, replay_packets_with, write_packets, PacketsFile};
use crate::quantized::{check_shape, QuantCounts};
use crate::quantized_views::{reconstruct_quantized_with, QuantizedReconstruction};
use crate::vote_engine::{DramModel, HardwareRun, HardwareStats, Quantized, VoteEngine};
use crate::reconstruct::{reconstruct_float, thread_count, Camera, Progress, Reconstruction, ViewReconstruction};

/// The reconstruction engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Engine {
    /// `f32` scores, `f64` geometry.
    Float,
    /// Eventor's fixed point: sQ9.7 events, sQ11.21 H and phi, nearest
    /// voting, u16 saturating scores (docs/eventor-quantization.md).
    Quantized,
    /// Eventor's generated RTL on the DSL simulator (the quantized engine's
    /// results, and cycle counts).
    Sim,
    /// Eventor's generated RTL compiled by Verilator.
    Verilator,
}

impl Engine {
    /// Its name on the command line and in `stats.json`.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Float => "float",
            Engine::Quantized => "quantized",
            Engine::Sim => "sim",
            Engine::Verilator => "verilator",
        }
    }
    /// Whether it runs the RTL.
    pub fn is_hardware(self) -> bool {
        matches!(self, Engine::Sim | Engine::Verilator)
    }
    /// Whether it votes with Eventor's fixed point (quantized or RTL).
    pub fn is_fixed_point(self) -> bool {
        self != Engine::Float
    }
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
    #[arg(long, value_name = "F", required_unless_present = "load_packets", conflicts_with = "load_packets")]
    pub events: Option<PathBuf>,
    /// Ground-truth poses (`t px py pz qx qy qz qw`, T_w_c).
    #[arg(long, value_name = "F", required_unless_present = "load_packets", conflicts_with = "load_packets")]
    pub poses: Option<PathBuf>,
    /// Calibration (`fx fy cx cy k1 k2 p1 p2 k3`, optionally the sensor size).
    #[arg(long, value_name = "F", required_unless_present = "load_packets", conflicts_with = "load_packets")]
    pub calib: Option<PathBuf>,
    /// EMVS config with an `[emvs]` table, or a hardware config of core
    /// `eventor` (its `[emvs]` table is read, its hardware tables ignored)
    /// (default: the built-in copy of configs/eventor_davis.toml).
    #[arg(long, value_name = "F")]
    pub config: Option<PathBuf>,
    /// Reconstruction engine.
    #[arg(long, value_enum, default_value_t = Engine::Float)]
    pub engine: Engine,
    /// Voting (default: the config's `emvs.voting`; the quantized, sim and
    /// verilator engines vote nearest only).
    #[arg(long, value_enum)]
    pub voting: Option<VotingArg>,
    /// Ground-truth depth (16-bit millimetres on the DSI grid) for AbsRel.
    #[arg(long, value_name = "F")]
    pub depth_gt: Option<PathBuf>,
    /// Also write the DSI to this `.npy` file (`<f4`, or `<u2` for the
    /// quantized, sim and verilator engines; shape (dim_z, dim_y, dim_x), C order).
    #[arg(long, value_name = "F")]
    pub dump_dsi: Option<PathBuf>,
    /// Quantized, sim and verilator engines: also write the quantized
    /// per-packet inputs (H, phi, sQ9.7 events) to this text file, for
    /// replay by --load-packets or an RTL testbench.
    #[arg(long, value_name = "F")]
    pub dump_packets: Option<PathBuf>,
    /// Quantized, sim and verilator engines: replay a --dump-packets file
    /// instead of --events, --poses and --calib (the config's DSI must
    /// match it).
    #[arg(long, value_name = "F")]
    pub load_packets: Option<PathBuf>,
    /// Threads for voting (0 = all available).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// sim / verilator: K, the number of PE_Zi (1 to 32; default 8).
    #[arg(long, value_name = "K")]
    pub pe_count: Option<u32>,
    /// sim / verilator: the seed of the bench's random idle and stall cycles (default 1).
    #[arg(long, value_name = "N")]
    pub bench_seed: Option<u64>,
    /// sim / verilator: probability of an idle cycle before each beat of the
    /// packet stream, in [0, 1) (default 0).
    #[arg(long, value_name = "P")]
    pub idle: Option<f64>,
    /// sim / verilator: probability per cycle that the vote stream is not
    /// ready, in [0, 1) (default 0).
    #[arg(long, value_name = "P")]
    pub stall: Option<f64>,
    /// sim / verilator: the seed of the DRAM model's random extra latency
    /// and back-pressure (default 1).
    #[arg(long, value_name = "N")]
    pub dram_seed: Option<u64>,
    /// sim / verilator: random extra DRAM latency per burst, uniform over 0
    /// to N cycles (0 to 1000000; default 0: none). The model adds 1..=N
    /// cycles, uniformly, with probability N/(N+1), else none.
    #[arg(long, value_name = "N")]
    pub dram_extra_latency: Option<u64>,
    /// sim / verilator: probability per port and cycle that the DRAM holds
    /// arready, awready and wready low (each drawn on its own), in [0, 1)
    /// (default 0: none).
    #[arg(long, value_name = "P")]
    pub dram_stall: Option<f64>,
    /// Output directory: created, or updated in place when slamhdl owns it
    /// (see README, "Outputs").
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// The names of view files, as [`view_files`] writes them.
const VIEW_FILES: [&str; 5] = ["depth.png", "depth_colored.png", "confidence.png", "mask.png", "points.ply"];

/// Whether `emvs` may write `rel` into its output directory: the view
/// files, `stats.json`, `points_world.ply` and `keyviews/NNN/<view file>`.
pub fn writes_output(rel: &str) -> bool {
    if VIEW_FILES.contains(&rel) || rel == "stats.json" || rel == "points_world.ply" {
        return true;
    }
    let parts: Vec<&str> = rel.split('/').collect();
    matches!(parts.as_slice(), ["keyviews", n, f] if n.len() == 3 && n.bytes().all(|b| b.is_ascii_digit()) && VIEW_FILES.contains(f))
}

/// The files of one view.
fn view_files<S: Score>(
    cfg: &EmvsConfig,
    view: &ViewReconstruction<S>,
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

/// The inputs of a run: a dataset, or a packets file.
enum Source {
    Data { calib: slamhdl_events::Calib, traj: slamhdl_events::Trajectory },
    Packets(PacketsFile),
}

fn required<'a>(p: &'a Option<PathBuf>, flag: &str) -> Result<&'a PathBuf, String> {
    p.as_ref().ok_or_else(|| format!("{flag} F is required (or --load-packets F with --engine quantized, sim or verilator)"))
}

/// The config of a run: `--config`'s `[emvs]` table, or the built-in
/// copy of `configs/eventor_davis.toml` (what [`run`] reads; the binary reads it too to elaborate the
/// hardware engines).
pub fn load_config(args: &EmvsArgs) -> Result<EmvsConfig, String> {
    match &args.config {
        Some(p) => EmvsConfig::from_file(p).map_err(|e| e.to_string()),
        None => EmvsConfig::builtin().map_err(|e| e.to_string()),
    }
}

/// The largest `--dram-extra-latency` (the DRAM model's limit).
pub const MAX_DRAM_EXTRA_LATENCY: u64 = 1_000_000;

/// The DRAM model's bench options of a run (`--dram-seed`,
/// `--dram-extra-latency`, `--dram-stall`), defaults applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DramBench {
    /// The seed of the model's random draws (default 1).
    pub seed: u64,
    /// Extra latency per burst, uniform over `0..=extra_latency` cycles
    /// (default 0).
    pub extra_latency: u64,
    /// Probability per port and cycle of back-pressure on AR, AW and W
    /// (default 0).
    pub stall: f64,
}

impl DramBench {
    /// The probability of a burst's extra latency that makes it uniform
    /// over `0..=N` when the model draws `1..=N` uniformly when it adds one:
    /// `N / (N + 1)` (0 for `N = 0`).
    pub fn extra_prob(&self) -> f64 {
        self.extra_latency as f64 / (self.extra_latency as f64 + 1.0)
    }
}

impl EmvsArgs {
    /// The DRAM model's bench options, defaults applied (check them with
    /// [`check_bench_options`]).
    pub fn dram_bench(&self) -> DramBench {
        DramBench {
            seed: self.dram_seed.unwrap_or(1),
            extra_latency: self.dram_extra_latency.unwrap_or(0),
            stall: self.dram_stall.unwrap_or(0.0),
        }
    }
}

/// Checks the hardware engines' options: given only with `sim` or
/// `verilator`, probabilities in [0, 1), `--dram-extra-latency` at most
/// [`MAX_DRAM_EXTRA_LATENCY`].
pub fn check_bench_options(args: &EmvsArgs) -> Result<(), String> {
    let given = [
        ("--pe-count", args.pe_count.is_some()),
        ("--bench-seed", args.bench_seed.is_some()),
        ("--idle", args.idle.is_some()),
        ("--stall", args.stall.is_some()),
        ("--dram-seed", args.dram_seed.is_some()),
        ("--dram-extra-latency", args.dram_extra_latency.is_some()),
        ("--dram-stall", args.dram_stall.is_some()),
    ];
    if !args.engine.is_hardware() {
        if let Some((flag, _)) = given.iter().find(|g| g.1) {
            return Err(format!("{flag} is an option of --engine sim and --engine verilator (the RTL's bench), not of --engine {}", args.engine.name()));
        }
    }
    for (flag, p) in [("--idle", args.idle), ("--stall", args.stall), ("--dram-stall", args.dram_stall)] {
        if let Some(p) = p {
            if !(0.0..1.0).contains(&p) {
                return Err(format!("{flag} {p}: a probability must be in [0, 1)"));
            }
        }
    }
    if let Some(n) = args.dram_extra_latency {
        if n > MAX_DRAM_EXTRA_LATENCY {
            return Err(format!("--dram-extra-latency {n}: the extra latency must be 0 to {MAX_DRAM_EXTRA_LATENCY} cycles"));
        }
    }
    Ok(())
}

/// Runs `slamhdl emvs` without a hardware engine (`--engine sim` and
/// `verilator` are errors; see [`run_with`]).
pub fn run(args: &EmvsArgs, force: bool) -> Result<(), String> {
    run_with(args, force, None, None)
}

/// Runs `slamhdl emvs`, with `hw` voting for `--engine sim` / `verilator`
/// (the caller builds it for that engine; it is not used otherwise), and
/// `dram_model` the DRAM model the caller gave it, written beside the
/// figures as `stats.json`'s `hardware.dram_model`.
/// Errors are complete messages (with file and line where there is one);
/// nothing here panics on bad input.
pub fn run_with(
    args: &EmvsArgs,
    force: bool,
    hw: Option<&dyn VoteEngine>,
    dram_model: Option<DramModel>,
) -> Result<(), String> {
    // Every output path is checked before any work.
    let mut plan = slamhdl_io::Outputs::new("emvs", force);
    for (label, p) in [
        ("--events", &args.events),
        ("--poses", &args.poses),
        ("--calib", &args.calib),
        ("--config", &args.config),
        ("--depth-gt", &args.depth_gt),
        ("--load-packets", &args.load_packets),
    ] {
        if let Some(p) = p {
            plan.input(label, p)?;
        }
    }
    let out_dir = plan.dir("--out", &args.out, writes_output)?;
    let dsi_out = args.dump_dsi.as_ref().map(|p| plan.file("--dump-dsi", p)).transpose()?;
    let packets_out = args.dump_packets.as_ref().map(|p| plan.file("--dump-packets", p)).transpose()?;
    let mut warnings: Vec<String> = Vec::new();
    let mut warn = |w: String| {
        msg::warn(&w);
        warnings.push(w);
    };

    let mut cfg = load_config(args)?;
    check_bench_options(args)?;
    let quantized = args.engine.is_fixed_point();
    let engine_name = args.engine.name();
    let engine: &dyn VoteEngine = match (args.engine.is_hardware(), hw) {
        (false, _) => &Quantized,
        (true, Some(e)) => e,
        (true, None) => return Err(format!("--engine {engine_name} needs the hardware engines, which this build of `emvs` does not have")),
    };
    if quantized {
        if args.voting == Some(VotingArg::Bilinear) {
            return Err(format!(
                "--engine {engine_name} votes nearest only (Eventor's nearest voting); --voting bilinear is for --engine float"
            ));
        }
        cfg.voting = Voting::Nearest;
    } else if let Some(v) = args.voting {
        cfg.voting = match v {
            VotingArg::Nearest => Voting::Nearest,
            VotingArg::Bilinear => Voting::Bilinear,
        };
    }
    cfg.check()?;
    if !quantized && (args.dump_packets.is_some() || args.load_packets.is_some()) {
        return Err("--dump-packets and --load-packets are for --engine quantized, sim and verilator".into());
    }
    if quantized {
        let shape = crate::dsi::DsiShape { dim_x: cfg.dim_x as usize, dim_y: cfg.dim_y as usize, dim_z: cfg.dim_z as usize };
        check_shape(&shape).map_err(|e| match &args.config {
            Some(p) => format!("{}: {e}", p.display()),
            None => e,
        })?;
    }

    let source = match &args.load_packets {
        Some(p) => {
            if args.events.is_some() || args.poses.is_some() || args.calib.is_some() {
                return Err("--load-packets replaces --events, --poses and --calib; give either".into());
            }
            Source::Packets(read_packets(p, Some(&cfg))?)
        }
        None => {
            let calib = read_calib(required(&args.calib, "--calib")?, (cfg.sensor_width, cfg.sensor_height)).map_err(|e| e.to_string())?;
            let traj = read_trajectory(required(&args.poses, "--poses")?).map_err(|e| e.to_string())?;
            Source::Data { calib, traj }
        }
    };
    let gt = match &args.depth_gt {
        None => None,
        Some(p) => {
            if cfg.reference != Reference::Middle {
                return Err(format!(
                    "{}: --depth-gt is the depth of the middle reference view; it needs `emvs.reference = \"middle\"`",
                    p.display()
                ));
            }
            let (w, h, px, bits) = read_png_gray(p)?;
            if bits != 16 {
                warn(format!(
                    "{}: the ground-truth depth is a {bits}-bit image; it should be 16-bit millimetres (AbsRel is computed with its values as millimetres)",
                    p.display()
                ));
            }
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
    let threads = thread_count(args.threads);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if args.threads > cores {
        warn(format!(
            "--threads {} is more than this machine's {cores} core(s); using {threads} threads, which only adds overhead",
            args.threads
        ));
    }

    let pb = msg::progress(0, "planes", "voting");
    let on_view = |i: usize, planes: u64| {
        pb.set_length(planes);
        pb.set_position(0);
        pb.set_message(format!("voting ({engine_name}, {}) view {}", cfg.voting, i + 1));
    };
    let tick = |n: u64| pb.inc(n);
    let progress = Progress { on_view: &on_view, tick: &tick };

    let result = match source {
        Source::Packets(f) => {
            let events_read = f.packets.iter().map(|p| p.events.len() as u64).sum();
            let q = replay_packets_with(&cfg, &f, threads, progress, engine)?;
            finish_quantized(args, &cfg, q, f.reference_time, events_read, threads, gt.as_deref(), warnings, dram_model)
        }
        Source::Data { calib, traj } => {
            let events_path = required(&args.events, "--events")?;
            let events = read_events(events_path, calib.width, calib.height).map_err(|e| e.to_string())?;
            if events.is_empty() {
                return Err(format!("{}: no events", events_path.display()));
            }
            if let (Some(first), Some(last)) = (events.first(), events.last()) {
                let (p0, p1) = traj.time_span();
                let span = last.t - first.t;
                let covered = (last.t.min(p1) - first.t.max(p0)).max(0.0);
                if span > 0.0 && covered < 0.5 * span {
                    warn(format!(
                        "{}: the poses cover {covered:.3} s of the events' {span:.3} s ({:.0}%, poses {p0:.3}..{p1:.3} s, events {:.3}..{:.3} s); events outside the trajectory are skipped",
                        required(&args.poses, "--poses")?.display(),
                        100.0 * covered / span,
                        first.t,
                        last.t
                    ));
                }
            }
            let cam = Camera::from_calib(&calib);
            let fail = |e: crate::reconstruct::ReconstructError| format!("{}: {e}", events_path.display());
            if quantized {
                let q = reconstruct_quantized_with(&cfg, threads, &cam, &traj, &events, progress, engine).map_err(fail)?;
                let mid = traj.mid_time();
                finish_quantized(args, &cfg, q, mid, events.len() as u64, threads, gt.as_deref(), warnings, dram_model)
            } else {
                let rec = reconstruct_float(&cfg, cfg.voting, threads, &cam, &traj, &events, progress).map_err(fail)?;
                let main = main_view(&rec, traj.mid_time());
                finish(args, &cfg, "float", &rec, main, events.len() as u64, threads, gt.as_deref(), None, None, warnings)
            }
        }
    };
    pb.finish_and_clear();
    let done = result?;
    let mut staged = plan.stage();
    staged.dir(out_dir, done.files);
    if let Some(id) = dsi_out {
        staged.file(id, done.dsi);
    }
    if let (Some(id), Some(bytes)) = (packets_out, done.packets) {
        staged.file(id, bytes);
    }
    staged.commit()?;
    msg::say(done.summary);
    Ok(())
}

/// What a finished reconstruction writes, and its summary line.
struct Done {
    files: Vec<(String, Vec<u8>)>,
    dsi: Vec<u8>,
    packets: Option<Vec<u8>>,
    summary: String,
}

/// The main view: the only one, or the key view nearest the middle time.
fn main_view<S>(rec: &Reconstruction<S>, mid: f64) -> usize {
    rec.views
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1.reference_time - mid).abs().total_cmp(&(b.1.reference_time - mid).abs()))
        .map_or(0, |(i, _)| i)
}

#[allow(clippy::too_many_arguments)]
fn finish_quantized(
    args: &EmvsArgs,
    cfg: &EmvsConfig,
    q: QuantizedReconstruction,
    mid: f64,
    events_read: u64,
    threads: usize,
    gt: Option<&[u16]>,
    warnings: Vec<String>,
    dram_model: Option<DramModel>,
) -> Result<Done, String> {
    let main = main_view(&q.rec, mid);
    let mut counts = QuantCounts::default();
    for c in &q.counts {
        counts.add(c);
    }
    let runs: Vec<&HardwareRun> = q.hardware.iter().flatten().collect();
    let hardware = HardwareStats::of(&runs).map(|h| h.with_dram_model(dram_model));
    let engine = args.engine.name();
    let mut done = finish(args, cfg, engine, &q.rec, main, events_read, threads, gt, Some(counts), hardware, warnings)?;
    if args.dump_packets.is_some() {
        let view = &q.rec.views[main];
        let f = PacketsFile {
            shape: q.rec.setup.shape,
            kv_f: q.rec.setup.kv.f,
            spacing: cfg.spacing,
            min_depth: cfg.min_depth,
            max_depth: cfg.max_depth,
            reference_time: view.reference_time,
            packets: q.packets.get(main).cloned().unwrap_or_default(),
        };
        done.packets = Some(write_packets(&f).into_bytes());
    }
    Ok(done)
}

/// Statistics, files, the DSI dump and the summary line of a reconstruction.
#[allow(clippy::too_many_arguments)]
fn finish<S: Score>(
    args: &EmvsArgs,
    cfg: &EmvsConfig,
    engine: &str,
    rec: &Reconstruction<S>,
    main: usize,
    events_read: u64,
    threads: usize,
    gt: Option<&[u16]>,
    quantized: Option<QuantCounts>,
    hardware: Option<HardwareStats>,
    warnings: Vec<String>,
) -> Result<Done, String> {
    let Some(view) = rec.views.get(main) else {
        return Err(format!("{}: no reference view", args.out.display()));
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
    let q_dropped = quantized.map_or(0, |c| c.rectified_out_of_range + c.nonpositive_w + c.canonical_out_of_range);
    let events_used = votes_total.events - votes_total.outside_sensor - q_dropped;
    let (abs, abs_n) = match gt {
        Some(g) => {
            let (a, n) = abs_rel(&view.detection.depth, g);
            (a, Some(n))
        }
        None => (None, None),
    };
    let stats = Stats {
        engine: engine.into(),
        voting: cfg.voting.as_str().into(),
        threads,
        events_read,
        events_used,
        skipped: Skipped {
            outside_trajectory: rec.skipped.outside_trajectory,
            outside_window: rec.skipped.outside_window,
            partial_packet: rec.skipped.partial_packet,
            degenerate_packet: votes_total.degenerate_events,
            outside_sensor: votes_total.outside_sensor,
            rectified_out_of_range: quantized.map(|c| c.rectified_out_of_range),
            nonpositive_w: quantized.map(|c| c.nonpositive_w),
            canonical_out_of_range: quantized.map(|c| c.canonical_out_of_range),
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
        quantized,
        hardware,
        warnings,
    };

    let mut files = view_files(cfg, view, "");
    // a packets file holds one view: no keyviews/ for a replay
    if args.load_packets.is_none() && (rec.views.len() > 1 || cfg.reference == Reference::Keyviews) {
        let mut world = Vec::new();
        for (i, v) in rec.views.iter().enumerate() {
            files.extend(view_files(cfg, v, &format!("keyviews/{i:03}/")));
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

    let abs_s = match (stats.abs_rel, stats.abs_rel_pixels) {
        (Some(a), Some(n)) => format!(", AbsRel {:.2}% over {n} pixels", a * 100.0),
        (None, Some(_)) => ", AbsRel: no pixel has both a depth and a ground-truth depth".into(),
        _ => String::new(),
    };
    let summary = format!(
        "{}: {} events in {} packets ({} skipped), {:.3} s, {:.2} M events/s ({engine} engine, {} voting, {} thread{}), {} depth pixels, {} points{abs_s}",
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
    let dsi = if args.dump_dsi.is_some() { view.dsi.to_npy() } else { Vec::new() };
    Ok(Done { files, dsi, packets: None, summary })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: EmvsArgs,
    }

    fn args(extra: &[&str]) -> EmvsArgs {
        let base = ["emvs", "--load-packets", "p.txt", "--out", "o"];
        Cli::try_parse_from(base.iter().chain(extra)).unwrap().args
    }

    #[test]
    fn the_dram_bench_options_and_their_defaults() {
        let a = args(&["--engine", "sim"]);
        assert_eq!(a.dram_bench(), DramBench { seed: 1, extra_latency: 0, stall: 0.0 });
        assert_eq!(a.dram_bench().extra_prob(), 0.0);
        check_bench_options(&a).unwrap();
        let a = args(&["--engine", "verilator", "--dram-seed", "7", "--dram-extra-latency", "3", "--dram-stall", "0.25"]);
        assert_eq!(a.dram_bench(), DramBench { seed: 7, extra_latency: 3, stall: 0.25 });
        // 0 with probability 1/4, else uniform in 1..=3: uniform over 0..=3
        assert_eq!(a.dram_bench().extra_prob(), 0.75);
        check_bench_options(&a).unwrap();
        check_bench_options(&args(&["--engine", "sim", "--dram-extra-latency", "1000000"])).unwrap();
    }

    #[test]
    fn bad_dram_bench_options_name_the_flag_and_the_range() {
        let err = |extra: &[&str]| check_bench_options(&args(extra)).unwrap_err();
        assert_eq!(err(&["--engine", "sim", "--dram-stall", "1"]), "--dram-stall 1: a probability must be in [0, 1)");
        assert_eq!(err(&["--engine", "sim", "--dram-stall=-0.1"]), "--dram-stall -0.1: a probability must be in [0, 1)");
        assert_eq!(err(&["--engine", "sim", "--dram-stall", "NaN"]), "--dram-stall NaN: a probability must be in [0, 1)");
        assert_eq!(
            err(&["--engine", "sim", "--dram-extra-latency", "1000001"]),
            "--dram-extra-latency 1000001: the extra latency must be 0 to 1000000 cycles"
        );
        for (flag, v) in [("--dram-seed", "2"), ("--dram-extra-latency", "2"), ("--dram-stall", "0.5")] {
            for engine in ["quantized", "float"] {
                assert_eq!(
                    err(&["--engine", engine, flag, v]),
                    format!("{flag} is an option of --engine sim and --engine verilator (the RTL's bench), not of --engine {engine}")
                );
            }
        }
    }
}
