//! The SLAM front end (`docs/brief.md`) on one frame: BRIEF descriptors,
//! the tile corners with theirs, and the correlator cores' results, on the
//! golden models or on the generated RTL (the DSL simulator or Verilator),
//! which give identical results. The hardware run loads the references and
//! ROIs through the host port (a control script), arms the front end, and
//! captures `m_axis_tiles`, `m_axis_matches` and (for descriptors)
//! `m_axis_descriptors`.

use crate::Engine;
use slamhdl_config::HardwareConfig;
use slamhdl_cores::frontend::regmap as rm;
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::vectors::CaptureVectors;
use slamhdl_cosim::{Beat, StreamOutcome};
use slamhdl_golden::brief::{self, Pair};
use slamhdl_golden::correlator::{self, Match, Reference};
use slamhdl_golden::fast_stream::{self, frame_beats};
use slamhdl_golden::pgm::GrayImage;
use slamhdl_golden::tessellation::{self as gtess, Grid};
use std::path::PathBuf;

/// A tile's best corner with its descriptor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TileCorner {
    /// Tile row.
    pub row: u32,
    /// Tile column.
    pub col: u32,
    /// Whether the tile has a corner.
    pub found: bool,
    /// Its position and score (0 when not found).
    pub x: u32,
    /// Row of the corner.
    pub y: u32,
    /// FAST score.
    pub score: u32,
    /// Its descriptor, `None` when not found or too close to the border.
    pub descriptor: Option<u128>,
}

/// What a run asks for.
#[derive(Clone, Debug)]
pub struct FrontendRequest {
    /// A config of core `slam_frontend` (its image size is replaced by the
    /// frame's).
    pub config: HardwareConfig,
    /// The engine.
    pub engine: Engine,
    /// Whether every pixel's descriptor is wanted.
    pub descriptors: bool,
    /// Where Verilator builds are cached.
    pub cache_root: PathBuf,
    /// A scratch directory for the Verilator engine's files.
    pub work_dir: PathBuf,
    /// The bench's schedule on the hardware engines: seed, the probability
    /// of an idle cycle on the pixel stream and of back-pressure on every
    /// output stream (0 and 0 for the rate).
    pub schedule: (u64, f64, f64),
}

impl FrontendRequest {
    /// A stall-free request.
    pub fn new(config: HardwareConfig, engine: Engine, descriptors: bool, cache_root: PathBuf, work_dir: PathBuf) -> Self {
        FrontendRequest { config, engine, descriptors, cache_root, work_dir, schedule: (1, 0.0, 0.0) }
    }
}

/// Cycle figures of a hardware run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameStats {
    /// Cycles from the first pixel handshake to the last output handshake.
    pub cycles: u64,
    /// The reported latency: a stall-free frame takes `W*H + latency`
    /// cycles from its first pixel (`FrontendInfo::frame_latency`).
    pub latency: u32,
}

/// The results of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontendResult {
    /// Every tile, row-major.
    pub tiles: Vec<TileCorner>,
    /// One result per reference, in order.
    pub matches: Vec<Option<Match>>,
    /// Every pixel's descriptor in raster order (when asked for).
    pub descriptors: Option<Vec<Option<u128>>>,
    /// Cycle figures (hardware engines).
    pub stats: Option<FrameStats>,
}

fn not_frontend(path: &str) -> String {
    format!("{path}: `design.core` must be \"slam_frontend\" for this command")
}

/// The front end's config for a `w x h` frame, with the descriptor stream
/// when asked; errors name the config.
pub fn config_for(cfg: &HardwareConfig, w: u32, h: u32, descriptors: bool) -> Result<HardwareConfig, String> {
    let mut c = cfg.with_image_size(w, h).map_err(|e| e.to_string())?;
    let path = c.path.display().to_string();
    let f = c.core.as_slam_frontend_mut().ok_or_else(|| not_frontend(&path))?;
    f.brief.pixel_output = descriptors;
    Ok(c)
}

/// The test pairs of `cfg` (`[brief] seed`).
pub fn pairs(cfg: &HardwareConfig) -> Result<Vec<Pair>, String> {
    let f = cfg.core.as_slam_frontend().ok_or_else(|| not_frontend(&cfg.path.display().to_string()))?;
    Ok(brief::pairs(u64::from(f.brief.seed)))
}

/// The configuration words of one core for `r` (an empty ROI, `x0 > x1`,
/// for `None` or a ROI outside the image).
pub fn config_words(r: Option<&Reference>, w: u32, h: u32) -> [u32; rm::CONFIG_WORDS as usize] {
    match r.and_then(|r| r.roi.clip(w, h).map(|c| (r, c))) {
        Some((r, c)) => rm::config_words(r.descriptor, c.x0 as u16, c.x1 as u16, c.y0 as u16, c.y1 as u16),
        None => rm::config_words(r.map_or(0, |r| r.descriptor), 1, 0, 1, 0),
    }
}

/// A host write in a control script.
pub fn write(s: &mut Vec<Step>, addr: u32, data: u32) {
    s.push(Step::set("host_addr", addr as u128));
    s.push(Step::set("host_wdata", data as u128));
    s.push(Step::set("host_we", 1));
    s.push(Step::set("host_en", 1));
    s.push(Step::wait(1));
    s.push(Step::set("host_en", 0));
    s.push(Step::set("host_we", 0));
}

/// The script of one frame: every core's configuration, `arm`, then the
/// wait for `result_available` (at most `timeout` cycles).
pub fn load_script(cores: u32, refs: &[Reference], w: u32, h: u32, timeout: u64) -> Vec<Step> {
    let mut s = vec![];
    for c in 0..cores {
        for (k, word) in config_words(refs.get(c as usize), w, h).iter().enumerate() {
            write(&mut s, rm::core_word(c, k as u32), *word);
        }
    }
    write(&mut s, rm::CONTROL, 1);
    s.push(Step::until("result_available", 1, timeout));
    s
}

/// The golden frame (docs/brief.md): FAST and the tessellation, the tile
/// corners' descriptors, the correlator cores.
pub fn golden(cfg: &HardwareConfig, img: &GrayImage, refs: &[Reference], descriptors: bool) -> Result<FrontendResult, String> {
    let f = cfg.core.as_slam_frontend().ok_or_else(|| not_frontend(&cfg.path.display().to_string()))?;
    let pairs = brief::pairs(u64::from(f.brief.seed));
    let (w, h) = (img.width, img.height);
    let r = fast_stream::run(w, h, f.fast.fast.arc_length, f.fast.fast.threshold, &frame_beats(img, 0));
    let t = f.fast.tessellation;
    let grid = Grid::new(w as u32, h as u32, &gtess::TileParams { tile_width: t.tile_width, tile_height: t.tile_height });
    let tiles = gtess::tile_stream(&r.out, &grid)
        .iter()
        .map(|b| {
            let t = b.result;
            let d = if t.found { brief::descriptor(img, t.x as usize, t.y as usize, &pairs) } else { None };
            let (x, y, score) = if t.found { (t.x, t.y, t.score as u32) } else { (0, 0, 0) };
            TileCorner { row: t.row, col: t.col, found: t.found, x, y, score, descriptor: d }
        })
        .collect();
    let descs = brief::descriptors(img, &pairs);
    let corners: Vec<bool> = r.out.iter().map(|o| o.corner).collect();
    let only = f.correlator.corners_only.then_some(corners.as_slice());
    let matches = correlator::correlate(w as u32, h as u32, &descs, only, refs);
    Ok(FrontendResult { tiles, matches, descriptors: descriptors.then_some(descs), stats: None })
}

/// Runs one frame on `req.engine`. At most `[correlator] cores`
/// references.
pub fn run(req: &FrontendRequest, img: &GrayImage, refs: &[Reference]) -> Result<FrontendResult, String> {
    let cfg = config_for(&req.config, img.width as u32, img.height as u32, req.descriptors)?;
    let f = cfg.core.as_slam_frontend().ok_or_else(|| not_frontend(&cfg.path.display().to_string()))?;
    if refs.len() > f.correlator.cores as usize {
        return Err(format!(
            "{} references, more than the {} correlator cores of {}",
            refs.len(),
            f.correlator.cores,
            cfg.path.display()
        ));
    }
    match req.engine {
        Engine::Golden => golden(&cfg, img, refs, req.descriptors),
        Engine::Sim | Engine::Verilator => run_hardware(req, &cfg, img, refs),
    }
}

/// A field of a beat: `(lsb, width)` of `name` in the stream `prefix`.
fn field(top: &slamhdl_hdl::ir::Module, prefix: &str, name: &str) -> Result<(u32, u32), String> {
    let s = top.streams.iter().find(|s| s.prefix == prefix).ok_or_else(|| format!("internal: no stream {prefix}"))?;
    s.fields.iter().find(|f| f.name == name).map(|f| (f.lsb, f.width)).ok_or_else(|| format!("internal: {prefix} has no field {name}"))
}

fn get(b: &Beat, (lsb, width): (u32, u32)) -> u128 {
    let mut v = 0u128;
    for i in 0..width.min(128) {
        if b.tdata.bit(lsb + i) {
            v |= 1 << i;
        }
    }
    v
}

fn run_hardware(req: &FrontendRequest, cfg: &HardwareConfig, img: &GrayImage, refs: &[Reference]) -> Result<FrontendResult, String> {
    let g = slamhdl_gen::generate(cfg).map_err(|e| e.to_string())?;
    let (p, info) = match &g.elaborated.core {
        slamhdl_gen::CoreInfo::Frontend(p, i) => (p.clone(), i.clone()),
        _ => return Err(not_frontend(&cfg.path.display().to_string())),
    };
    let (w, h) = (img.width as u64, img.height as u64);
    let inputs: Vec<Beat> = frame_beats(img, 0)
        .iter()
        .map(|b| Beat::new(b.pixel as u128).with_tuser(b.tuser).with_tlast(b.tlast).with_sideband(vec![0]))
        .collect();
    let geo = p.geometry();
    let top = g.elaborated.design.top().clone();
    let counts: Vec<u64> = g
        .tb
        .out_streams
        .iter()
        .map(|s| match s.prefix.as_str() {
            "m_axis_tiles" => (geo.cols * geo.rows) as u64,
            "m_axis_matches" => p.cores as u64,
            _ => w * h,
        })
        .collect();
    let frame = w * h + u64::from(info.frame_latency) + u64::from(info.load_cycles) + 1000;
    let (_, idle, stall) = req.schedule;
    let slow = 1.0 / ((1.0 - idle) * (1.0 - stall)).max(0.01);
    let script = load_script(p.cores, refs, w as u32, h as u32, (slow * 4.0 * frame as f64) as u64);
    let v = CaptureVectors { inputs: vec![inputs], counts, control: ControlScript { steps: script }, memory: None };
    let (seed, idle, stall) = req.schedule;
    let slow = 1.0 / ((1.0 - idle) * (1.0 - stall)).max(0.01);
    let max_cycles = (slow * 8.0 * frame as f64) as u64 + 100_000;
    let bench = slamhdl_cosim::bench::BenchOptions { max_cycles, ..slamhdl_cosim::bench::BenchOptions::schedule(seed, idle, stall) };
    let (outcome, captured) = crate::capture(req.engine, &g, &v, bench, &req.work_dir, &req.cache_root)?;
    let (first_in, last_out) = match outcome {
        StreamOutcome::Pass { first_in: Some(a), last_out: Some(b), .. } => (a, b),
        other => return Err(format!("the {} engine did not complete the frame: {other}", req.engine.name())),
    };
    let mut tiles = vec![];
    let mut matches = vec![];
    let mut descriptors = None;
    for (port, beats) in g.tb.out_streams.iter().zip(&captured.beats) {
        let pre = port.prefix.as_str();
        let fl = |n: &str| field(&top, pre, n);
        match pre {
            "m_axis_tiles" => {
                let fs: Vec<(u32, u32)> =
                    ["row", "col", "found", "x", "y", "score", "described", "descriptor"].iter().map(|n| fl(n)).collect::<Result<_, _>>()?;
                for b in beats {
                    let v: Vec<u128> = fs.iter().map(|&f| get(b, f)).collect();
                    tiles.push(TileCorner {
                        row: v[0] as u32,
                        col: v[1] as u32,
                        found: v[2] == 1,
                        x: v[3] as u32,
                        y: v[4] as u32,
                        score: v[5] as u32,
                        descriptor: (v[6] == 1).then_some(v[7]),
                    });
                }
            }
            "m_axis_matches" => {
                let fs: Vec<(u32, u32)> =
                    ["found", "x", "y", "distance", "descriptor"].iter().map(|n| fl(n)).collect::<Result<_, _>>()?;
                for b in beats.iter().take(refs.len()) {
                    let v: Vec<u128> = fs.iter().map(|&f| get(b, f)).collect();
                    matches.push((v[0] == 1).then_some(Match {
                        x: v[1] as u32,
                        y: v[2] as u32,
                        distance: v[3] as u32,
                        descriptor: v[4],
                    }));
                }
            }
            _ => {
                let (fd, fv) = (fl("described")?, fl("descriptor")?);
                descriptors = Some(beats.iter().map(|b| (get(b, fd) == 1).then_some(get(b, fv))).collect());
            }
        }
    }
    Ok(FrontendResult { tiles, matches, descriptors, stats: Some(FrameStats { cycles: last_out - first_in + 1, latency: info.frame_latency }) })
}

/// Reads `POINTS.csv` (`text` of the file `path`): the header `x,y`, then
/// one `x,y` per line, each inside the `w x h` image and described (BRIEF
/// rule 4: `4 <= x <= w - 5`, `4 <= y <= h - 5`). Errors name the file, the
/// line and the allowed range. Blank lines and a final line end are allowed.
pub fn parse_points(path: &std::path::Path, text: &str, w: u32, h: u32) -> Result<Vec<(u32, u32)>, String> {
    let p = path.display();
    let mut lines = text.split('\n').enumerate();
    match lines.next() {
        Some((_, l)) if l.trim_end_matches('\r').trim() == "x,y" => {}
        Some((_, l)) => return Err(format!("{p}:1: the header must be `x,y`, found `{}`", l.trim_end_matches('\r'))),
        None => return Err(format!("{p}: empty file; the header must be `x,y`")),
    }
    let mut out = vec![];
    for (i, l) in lines {
        let l = l.trim_end_matches('\r').trim();
        if l.is_empty() {
            continue;
        }
        let n = i + 1;
        let mut f = l.split(',');
        let (Some(xs), Some(ys), None) = (f.next(), f.next(), f.next()) else {
            return Err(format!("{p}:{n}: expected two fields `x,y`, found `{l}`"));
        };
        let parse = |s: &str, what: &str, max: u32| -> Result<u32, String> {
            let v: i64 = s.trim().parse().map_err(|_| format!("{p}:{n}: `{what}` = `{}` is not an integer", s.trim()))?;
            if !(0..=max as i64).contains(&v) {
                return Err(format!("{p}:{n}: `{what}` = {v} is outside the {w}x{h} image (allowed 0..={max})"));
            }
            Ok(v as u32)
        };
        let (x, y) = (parse(xs, "x", w - 1)?, parse(ys, "y", h - 1)?);
        if !brief::is_described(x as usize, y as usize, w as usize, h as usize) {
            return Err(format!(
                "{p}:{n}: point ({x}, {y}) has no descriptor: it is closer than 4 to the border (allowed x in 4..={}, y in 4..={})",
                w as i64 - 5,
                h as i64 - 5
            ));
        }
        out.push((x, y));
    }
    Ok(out)
}

/// `x,y,descriptor` (32 lowercase hex digits) per point, in order.
pub fn descriptors_csv(points: &[(u32, u32)], descriptors: &[Option<u128>], w: u32) -> Result<String, String> {
    let mut s = String::from("x,y,descriptor\n");
    for &(x, y) in points {
        let d = descriptors[(y * w + x) as usize].ok_or_else(|| format!("internal: ({x}, {y}) has no descriptor"))?;
        s.push_str(&format!("{x},{y},{}\n", brief::hex(d)));
    }
    Ok(s)
}

/// `ref_x,ref_y,x,y,distance` per reference in rank order, the last three
/// empty when not found.
pub fn matches_csv(refs: &[(u32, u32)], matches: &[Option<Match>]) -> String {
    let mut s = String::from("ref_x,ref_y,x,y,distance\n");
    for (&(rx, ry), m) in refs.iter().zip(matches) {
        match m {
            Some(m) => s.push_str(&format!("{rx},{ry},{},{},{}\n", m.x, m.y, m.distance)),
            None => s.push_str(&format!("{rx},{ry},,,\n")),
        }
    }
    s
}

/// The references' positions and their results in frame 2.
pub type Tracked = (Vec<(u32, u32)>, Vec<Option<Match>>);

/// `slamhdl match`: frame 1's tile corners with a descriptor, the
/// strongest M as references (correlator rule 5) with `window x window`
/// ROIs in frame 2, which runs through the front end. Returns the
/// references' positions and their results.
pub fn track(req: &FrontendRequest, frame1: &GrayImage, frame2: &GrayImage, window: u32) -> Result<Tracked, String> {
    let one = FrontendRequest { descriptors: false, ..req.clone() };
    let first = run(&one, frame1, &[])?;
    let cores = req.config.core.as_slam_frontend().ok_or_else(|| not_frontend(&req.config.path.display().to_string()))?.correlator.cores;
    let cands: Vec<correlator::Candidate> = first
        .tiles
        .iter()
        .filter(|t| t.found)
        .map(|t| correlator::Candidate { x: t.x, y: t.y, score: t.score, descriptor: t.descriptor })
        .collect();
    let sel = correlator::select_references(&cands, frame1.width as u32, cores as usize, window);
    let refs: Vec<Reference> = sel.iter().map(|(_, r)| *r).collect();
    let second = run(&one, frame2, &refs)?;
    Ok((sel.iter().map(|(c, _)| (c.x, c.y)).collect(), second.matches))
}
