//! The FAST detector and tessellation on one image.

use crate::Engine;
use slamhdl_config::{FastCore, HardwareConfig};
use slamhdl_cores::tessellation::{TileGeometry, TileParams};
use slamhdl_cosim::dslsim::{self, RunOptions};
use slamhdl_cosim::vectors::CaptureVectors;
use slamhdl_cosim::{Beat, StreamOutcome};
use slamhdl_golden::fast::{Corner, FastParams};
use slamhdl_cosim::{StreamVectors, TbSpec};
use slamhdl_golden::fast_stream::{self, frame_beats, InBeat};
use slamhdl_golden::tessellation::{tile_stream, Grid, TileLayout};
use slamhdl_golden::pgm::GrayImage;
use slamhdl_golden::tessellation::{self as gtess, TileResult};
use std::path::{Path, PathBuf};

/// What a run asks for.
#[derive(Clone, Debug)]
pub struct FastRequest {
    /// The configuration (its image size is replaced by the image's).
    pub config: HardwareConfig,
    /// Whether to produce the tile results.
    pub tiles: bool,
    /// The engine.
    pub engine: Engine,
    /// Where Verilator builds are cached.
    pub cache_root: PathBuf,
    /// A scratch directory for the Verilator engine's files.
    pub work_dir: PathBuf,
}

/// Cycle figures of a hardware run (stall-free).
#[derive(Clone, Debug, PartialEq)]
pub struct RunStats {
    /// Cycles from the first input handshake to the last output handshake.
    pub cycles: u64,
    /// Pixels per cycle over that span.
    pub pixels_per_cycle: f64,
    /// The reported latency `L` of the per-pixel stream.
    pub latency: u32,
    /// The reported latency of the tile stream.
    pub tile_latency: Option<u32>,
}

/// The results of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct FastResult {
    /// Every pixel that passes the segment test, sorted by y then x.
    pub corners: Vec<Corner>,
    /// The best corner of each tile, row-major (when asked for).
    pub tiles: Option<Vec<TileResult>>,
    /// Cycle figures (hardware engines).
    pub stats: Option<RunStats>,
}

fn not_fast(path: &str) -> String {
    format!("{path}: `design.core` must be \"fast\" for this command")
}

/// The FAST part of `cfg`, or an error naming the file when its core is another.
pub fn fast_core(cfg: &HardwareConfig) -> Result<&FastCore, String> {
    cfg.core.as_fast().ok_or_else(|| not_fast(&cfg.path.display().to_string()))
}

/// Checks that `img`, read from `path`, can run on the hardware generated
/// from `cfg` for its size: width and height within the schema's
/// `image.width` / `image.height` range, and (when `tiles`) the tile grid of
/// that size within the limits. Messages name the image and its size.
pub fn check_image(cfg: &HardwareConfig, img: &GrayImage, path: &Path, tiles: bool) -> Result<(), String> {
    use slamhdl_config::schema::{IMAGE_HEIGHT, IMAGE_WIDTH, MAX_TILES, MAX_TILE_COLUMNS};
    let (w, h) = (img.width as i64, img.height as i64);
    let (wr, hr) = (&IMAGE_WIDTH.range, &IMAGE_HEIGHT.range);
    if !wr.contains(&w) || !hr.contains(&h) {
        let what = if w < *wr.start() || h < *hr.start() { "too small" } else { "too large" };
        return Err(format!(
            "{}: the image is {w}x{h}, {what} for the FAST hardware: width must be {}..={} and height {}..={} pixels",
            path.display(),
            wr.start(),
            wr.end(),
            hr.start(),
            hr.end()
        ));
    }
    if tiles {
        let t = fast_core(cfg)?.tessellation;
        let (tw, th) = (u64::from(t.tile_width), u64::from(t.tile_height));
        let cols = (w as u64).div_ceil(tw);
        let rows = (h as u64).div_ceil(th);
        let from = format!("{}x{} tiles of {}", tw, th, cfg.path.display());
        if cols > MAX_TILE_COLUMNS {
            return Err(format!(
                "{}: the image is {w}x{h}: with the {from} that is {cols} tile columns, more than the {MAX_TILE_COLUMNS} allowed",
                path.display()
            ));
        }
        if cols * rows > MAX_TILES {
            return Err(format!(
                "{}: the image is {w}x{h}: with the {from} that is {cols} x {rows} = {} tiles, more than the {MAX_TILES} allowed",
                path.display(),
                cols * rows
            ));
        }
    }
    Ok(())
}

/// The hardware configuration for an image: its size, both output streams as
/// the request needs them, the rest from the config.
pub fn config_for(req: &FastRequest, img: &GrayImage) -> Result<HardwareConfig, String> {
    let mut c = req.config.with_image_size(img.width as u32, img.height as u32).map_err(|e| e.to_string())?;
    let path = c.path.display().to_string();
    let f = c.core.as_fast_mut().ok_or_else(|| not_fast(&path))?;
    f.fast.pixel_output = true;
    f.tessellation.enabled = req.tiles;
    let (tw, th) = (f.tessellation.tile_width, f.tessellation.tile_height);
    if req.tiles {
        c = c.with_tiles(tw as i64, th as i64).map_err(|e| e.to_string())?;
    }
    Ok(c)
}

/// Run the detector (and tessellation) on `img`.
pub fn run(req: &FastRequest, img: &GrayImage) -> Result<FastResult, String> {
    let cfg = config_for(req, img)?;
    let f = fast_core(&cfg)?;
    let fp = FastParams { arc_length: f.fast.arc_length, threshold: f.fast.threshold };
    let tp = TileParams { tile_width: f.tessellation.tile_width, tile_height: f.tessellation.tile_height };
    match req.engine {
        Engine::Golden => {
            let corners = slamhdl_golden::fast::corners(img, &fp);
            let tiles = req.tiles.then(|| {
                gtess::tiles(img, &fp, &gtess::TileParams { tile_width: tp.tile_width, tile_height: tp.tile_height })
            });
            Ok(FastResult { corners, tiles, stats: None })
        }
        Engine::Sim | Engine::Verilator => run_hardware(req, &cfg, img, &tp),
    }
}

fn run_hardware(req: &FastRequest, cfg: &HardwareConfig, img: &GrayImage, tp: &TileParams) -> Result<FastResult, String> {
    let g = slamhdl_gen::generate(cfg).map_err(|e| e.to_string())?;
    let (w, h) = (img.width as u64, img.height as u64);
    let geo = TileGeometry::new(img.width as u32, img.height as u32, tp);
    let inputs: Vec<Beat> = frame_beats(img, 0)
        .iter()
        .map(|b| Beat::new(b.pixel as u128).with_tuser(b.tuser).with_tlast(b.tlast).with_sideband(vec![0]))
        .collect();
    // Each output stream's role, as the core stated it.
    let top = g.elaborated.design.top();
    let is_tiles: Vec<bool> = g
        .tb
        .out_streams
        .iter()
        .map(|p| top.streams.iter().any(|s| s.prefix == p.prefix && s.role.kind == slamhdl_cores::fast::TILE_STREAM))
        .collect();
    let counts: Vec<u64> = is_tiles.iter().map(|&t| if t { (geo.cols * geo.rows) as u64 } else { w * h }).collect();
    let (outcome, captured) = match req.engine {
        Engine::Sim => {
            let o = RunOptions { max_cycles: 4 * w * h + 1_000_000, ..Default::default() };
            dslsim::run_stream_capture(&g.elaborated.design, &g.tb, &[inputs], &counts, &o).map_err(|e| e.to_string())?
        }
        _ => {
            let exe = crate::verilator_exe(&g, &req.work_dir, &req.cache_root)?;
            let vdir = req.work_dir.join("vectors");
            CaptureVectors { inputs: vec![inputs], counts: counts.clone(), ..Default::default() }
                .write_dir(&g.tb, &vdir)
                .map_err(|e| e.to_string())?;
            slamhdl_cosim::verilator::run_stream_capture(&exe, &g.tb, &vdir, 1, 0.0, 0.0, 4 * w * h + 1_000_000)
                .map_err(|e| e.to_string())?
        }
    };
    let (first_in, last_out) = match outcome {
        StreamOutcome::Pass { first_in: Some(a), last_out: Some(b), .. } => (a, b),
        other => return Err(format!("the {} engine did not complete the frame: {other}", req.engine.name())),
    };
    let mut corners = vec![];
    let mut tiles = None;
    for ((&tile_stream, port), beats) in is_tiles.iter().zip(&g.tb.out_streams).zip(&captured.beats) {
        if tile_stream {
            tiles = Some(decode_tiles(&geo, beats));
        } else {
            // the corner stream's fields, from the layout the core declared
            let info = top.streams.iter().find(|s| s.prefix == port.prefix).ok_or("internal: an output stream without a description")?;
            let field = |name: &str| {
                info.fields.iter().find(|f| f.name == name).map(|f| move |d: u128| (d >> f.lsb) & ((1u128 << f.width) - 1))
            };
            let (Some(score), Some(corner)) = (field("score"), field("corner")) else {
                return Err(format!("internal: {} has no `score` and `corner` fields", port.prefix));
            };
            for (k, b) in beats.iter().enumerate() {
                if corner(b.tdata.low_u128()) == 1 {
                    corners.push(Corner { x: (k as u64 % w) as u32, y: (k as u64 / w) as u32, score: score(b.tdata.low_u128()) as u16 });
                }
            }
        }
    }
    let info = match &g.elaborated.core {
        slamhdl_gen::CoreInfo::Fast(_, i) => i.clone(),
        _ => return Err(not_fast(&req.config.path.display().to_string())),
    };
    let cycles = last_out - first_in + 1;
    Ok(FastResult {
        corners,
        tiles,
        stats: Some(RunStats {
            cycles,
            pixels_per_cycle: (w * h) as f64 / cycles as f64,
            latency: info.latency,
            tile_latency: info.tile_latency,
        }),
    })
}

/// Decode tile beats with the layout of the generated tile stream.
fn decode_tiles(g: &TileGeometry, beats: &[Beat]) -> Vec<TileResult> {
    let (xw, yw, cw, rw) = g.widths();
    let field = |v: u128, lo: u32, w: u32| ((v >> lo) & ((1u128 << w) - 1)) as u32;
    beats
        .iter()
        .map(|b| {
            let mut lo = 0;
            let mut take = |w: u32| {
                let f = field(b.tdata.low_u128(), lo, w);
                lo += w;
                f
            };
            let score = take(slamhdl_cores::fast::SCORE_BITS) as u16;
            let x = take(xw);
            let y = take(yw);
            let found = take(1) == 1;
            let col = take(cw);
            let row = take(rw);
            TileResult { row, col, found, x, y, score }
        })
        .collect()
}

/// `x,y,score`, sorted by y then x.
pub fn corners_csv(corners: &[Corner]) -> String {
    let mut v = corners.to_vec();
    v.sort_by_key(|c| (c.y, c.x));
    let mut s = String::from("x,y,score\n");
    for c in v {
        s.push_str(&format!("{},{},{}\n", c.x, c.y, c.score));
    }
    s
}

/// `row,col,found,x,y,score`, sorted by row then col (x, y, score 0 when not found).
pub fn tiles_csv(tiles: &[TileResult]) -> String {
    let mut v = tiles.to_vec();
    v.sort_by_key(|t| (t.row, t.col));
    let mut s = String::from("row,col,found,x,y,score\n");
    for t in v {
        let (x, y, sc) = if t.found { (t.x, t.y, t.score) } else { (0, 0, 0) };
        s.push_str(&format!("{},{},{},{},{},{}\n", t.row, t.col, t.found as u8, x, y, sc));
    }
    s
}

/// A scratch directory for the Verilator engine.
pub fn default_work_dir(root: &Path) -> PathBuf {
    root.join(format!("slamhdl-fast-{}", std::process::id()))
}

/// Bench vectors (inputs and golden expectations) of the FAST top for a beat sequence: expected outputs of
/// every output stream the config has (in the order of `spec.out_streams`)
/// from the golden stream models.
///
/// # Panics
/// If `cfg` is not of core `fast`, or `spec` has an output stream that the
/// FAST top does not have (callers check the core first).
pub fn vectors(cfg: &HardwareConfig, spec: &TbSpec, beats: &[InBeat]) -> StreamVectors {
    let f = fast_core(cfg).unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = (f.image.width as usize, f.image.height as usize);
    let r = fast_stream::run(w, h, f.fast.arc_length, f.fast.threshold, beats);
    let inputs = beats
        .iter()
        .map(|b| {
            Beat::new(b.pixel as u128)
                .with_tuser(b.tuser)
                .with_tlast(b.tlast)
                .with_sideband(vec![b.threshold_port as u128])
        })
        .collect();
    let mut expected = vec![];
    for s in &spec.out_streams {
        if s.prefix == "m_axis_corners" {
            expected.push(r.out.iter().map(|o| Beat::new(o.tdata() as u128).with_tuser(o.tuser).with_tlast(o.tlast)).collect());
        } else if s.prefix == "m_axis_tiles" {
            let tp = gtess::TileParams { tile_width: f.tessellation.tile_width, tile_height: f.tessellation.tile_height };
            let grid = Grid::new(w as u32, h as u32, &tp);
            let layout = TileLayout::new(&grid);
            let tiles = tile_stream(&r.out, &grid);
            expected.push(
                tiles.iter().map(|t| Beat::new(t.result.tdata(&layout)).with_tuser(t.tuser).with_tlast(t.tlast)).collect(),
            );
        } else {
            panic!("no golden model for stream {}", s.prefix);
        }
    }
    StreamVectors { inputs: vec![inputs], expected, status: vec![(r.framing_errors as u128).into()], ..Default::default() }
}

