//! The FAST core: its block parameters from the config, its elaboration,
//! and its part of `report.json` (`core`, `parameters`, `tessellation`,
//! `performance`, `output_layout`, and what `tuser`/`tlast` mean on its
//! streams).

use serde_json::{json, Value};
use slamhdl_config::FastCore;
use slamhdl_cores::fast::{FastInfo, FastParams};
use slamhdl_cores::tessellation::{TileGeometry, TileParams};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::ElabError;

/// The detector's parameters for a design named `name`.
pub fn params(name: &str, c: &FastCore) -> FastParams {
    FastParams {
        prefix: name.to_string(),
        width: c.image.width,
        height: c.image.height,
        arc_length: c.fast.arc_length,
        threshold: c.fast.threshold,
        pixel_output: c.fast.pixel_output,
        tiles: c.tessellation.enabled.then_some(TileParams {
            tile_width: c.tessellation.tile_width,
            tile_height: c.tessellation.tile_height,
        }),
        brief: None,
    }
}

/// Builds the detector: its design, parameters and figures.
pub fn elaborate(name: &str, c: &FastCore) -> Result<(Design, FastParams, FastInfo), ElabError> {
    let p = params(name, c);
    let design = slamhdl_cores::fast::build(&p)?;
    let info = p.info();
    Ok((design, p, info))
}

/// Adds the core's sections to the report `r`.
pub fn report(p: &FastParams, info: &FastInfo, r: &mut Value) {
    let (w, h) = (p.width as u64, p.height as u64);
    r["core"] = json!("fast");
    r["parameters"] = json!({
        "width": p.width, "height": p.height, "arc_length": p.arc_length, "threshold_default": p.threshold,
        "threshold_port": "threshold[7:0], sampled on each frame's first beat; 0 selects threshold_default",
    });
    let mut perf = json!({
        "items": "pixels",
        "items_per_cycle": 1.0,
        "window_delay_beats": info.window_delay,
        "flush_cycles": info.window_delay,
        "flush_definition": "after the last pixel of a frame the input is not ready for 3W + 3 cycles while the detector decides the last pixels",
    });
    let mut layout = json!({});
    if p.pixel_output {
        perf["corners"] = json!({
            "latency_cycles": info.latency,
            "latency_definition": "cycles from the first input handshake to the first m_axis_corners handshake of a stall-free frame (3W + 3 + pipeline_depth_cycles)",
            "pipeline_depth_cycles": info.pipeline_depth,
            "frame_cycles_stall_free": w * h - 1 + info.latency as u64,
            "frame_cycles_definition": "cycles from the first input handshake to the last m_axis_corners handshake, W*H - 1 + latency_cycles",
        });
        layout["m_axis_corners"] = json!({
            "one_beat_per": "input pixel, raster order",
            "score": "tdata[11:0], unsigned, 0 when corner is 0",
            "corner": "tdata[12]",
            "zero": "tdata[15:13]",
        });
    }
    if let (Some(t), Some(lat)) = (&p.tiles, info.tile_latency) {
        let g = TileGeometry::new(p.width, p.height, t);
        perf["tiles"] = json!({
            "latency_cycles": lat,
            "latency_definition": "cycles from the first input handshake to the last m_axis_tiles handshake of a stall-free frame, minus W*H - 1",
            "frame_cycles_stall_free": w * h - 1 + lat as u64,
            "tiles_per_frame": g.cols * g.rows,
        });
        r["tessellation"] = json!({
            "tile_width": t.tile_width, "tile_height": t.tile_height, "cols": g.cols, "rows": g.rows,
            "memory_bits_equation_6": g.memory_bits(),
            "bytes_per_frame_equation_8": (g.cols * g.rows * (g.widths().0 + g.widths().1 + 12)).div_ceil(8),
        });
        layout["m_axis_tiles"] = json!({
            "one_beat_per": "tile, row-major order, each as soon as its last candidate pixel is decided",
            "fields": "see streams[] (score, x, y, found, col, row from bit 0); x, y, score are 0 when found is 0",
            "tuser": "tile (0, 0)",
            "tlast": "last tile of a tile row",
        });
    }
    r["performance"] = perf;
    r["output_layout"] = layout;
}
