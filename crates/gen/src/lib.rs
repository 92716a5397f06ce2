//! # slamhdl-gen: from a configuration to the generated files
//!
//! [`elaborate`] turns a validated [`HardwareConfig`] into a checked design;
//! [`generate`] turns that into the files of `rtl-out/<name>/` (Verilog, one
//! module per file, `filelist.f`, `report.json`, `vivado/`) and of
//! `testbenches/<name>/` (the Verilator harness and its Makefile). Everything
//! is a pure function of the configuration: the same config gives the same
//! bytes, and nothing here touches the file system.

use serde_json::{json, Value};
use slamhdl_config::{CoreKind, HardwareConfig};
use slamhdl_cores::fast::{FastInfo, FastParams};
use slamhdl_cores::tessellation::{TileGeometry, TileParams};
use slamhdl_cosim::spec::{ScalarPort, StreamPort, TbSpec};
use slamhdl_flow::RtlSet;
use slamhdl_hdl::ir::{Design, Module, SignalKind};
use slamhdl_hdl::verilog::{emit_design, EmitOptions};
use slamhdl_hdl::ElabError;

/// Generator name and version written into every file.
pub const GENERATOR: &str = concat!("slamhdl ", env!("CARGO_PKG_VERSION"));

/// The target part (ZedBoard).
pub const PART: &str = "xc7z020clg484-1";

/// Errors of generation (an elaboration error is a bug of a core, reported
/// with the Rust source location).
#[derive(Debug, thiserror::Error)]
pub enum GenError {
    /// The core could not be elaborated.
    #[error("{path}: elaboration of `{name}` failed:\n{source}")]
    Elab {
        /// Config file.
        path: String,
        /// Config name.
        name: String,
        /// The diagnostics.
        source: ElabError,
    },
}

/// An elaborated configuration.
pub struct Elaborated {
    /// The design (submodules first, top last).
    pub design: Design,
    /// Core-specific figures.
    pub core: CoreInfo,
}

/// What each core reports beyond the IR.
#[derive(Clone, Debug)]
pub enum CoreInfo {
    /// The FAST detector.
    Fast(FastParams, FastInfo),
}

/// Parameters of the FAST core from a config.
pub fn fast_params(cfg: &HardwareConfig) -> FastParams {
    FastParams {
        prefix: cfg.name.clone(),
        width: cfg.image.width,
        height: cfg.image.height,
        arc_length: cfg.fast.arc_length,
        threshold: cfg.fast.threshold,
        pixel_output: cfg.fast.pixel_output,
        tiles: cfg.tessellation.enabled.then(|| TileParams {
            tile_width: cfg.tessellation.tile_width,
            tile_height: cfg.tessellation.tile_height,
        }),
    }
}

/// Build the configured core.
pub fn elaborate(cfg: &HardwareConfig) -> Result<Elaborated, GenError> {
    let err = |source| GenError::Elab { path: cfg.path.display().to_string(), name: cfg.name.clone(), source };
    match cfg.core {
        CoreKind::Fast => {
            let p = fast_params(cfg);
            let design = slamhdl_cores::fast::build(&p).map_err(err)?;
            let info = p.info();
            Ok(Elaborated { design, core: CoreInfo::Fast(p, info) })
        }
    }
}

/// One generated file: a path relative to its output directory, and bytes.
pub type File = (String, Vec<u8>);

/// Every generated file of one configuration.
pub struct Generated {
    /// The configuration's name (the directory name under both roots).
    pub name: String,
    /// Files of `rtl-out/<name>/`.
    pub rtl: Vec<File>,
    /// Files of `testbenches/<name>/`.
    pub testbench: Vec<File>,
    /// The elaborated design.
    pub elaborated: Elaborated,
    /// The set of RTL files, for the vendor-tool flows.
    pub rtl_set: RtlSet,
    /// The testbench description.
    pub tb: TbSpec,
}

/// The AXI4-Stream testbench description of a top module: every stream, the
/// plain inputs as sideband of the first input stream, the plain outputs as
/// status checked at the end.
pub fn tb_spec(top: &Module) -> TbSpec {
    let mut tb = TbSpec::new(&top.name);
    let mut stream_ports = vec![];
    for s in &top.streams {
        let mut p = StreamPort::new(&s.prefix, s.tdata_width);
        p.tuser = s.tuser.is_some();
        p.tlast = s.tlast.is_some();
        stream_ports.extend(p.port_names());
        if s.input {
            tb.in_streams.push(p);
        } else {
            tb.out_streams.push(p);
        }
    }
    for &pid in &top.ports {
        let sig = top.signal(pid);
        if stream_ports.contains(&sig.name) {
            continue;
        }
        let sp = ScalarPort::new(&sig.name, sig.ty.width);
        if sig.kind == SignalKind::Input {
            tb.sideband.push(sp);
        } else {
            tb.status.push(sp);
        }
    }
    tb
}

fn report(cfg: &HardwareConfig, e: &Elaborated, files: &[String]) -> Value {
    let top = e.design.top();
    let ports: Vec<Value> = top
        .domains
        .iter()
        .flat_map(|d| {
            [
                json!({"name": d.clock, "direction": "in", "width": 1, "role": "clock (rising edge)"}),
                json!({"name": d.reset_n, "direction": "in", "width": 1, "role": "synchronous reset, active low"}),
            ]
        })
        .chain(top.ports.iter().map(|&p| {
            let s = top.signal(p);
            json!({
                "name": s.name,
                "direction": if s.kind == SignalKind::Input { "in" } else { "out" },
                "width": s.ty.width,
                "signed": s.ty.signed,
            })
        }))
        .collect();
    let streams: Vec<Value> = top
        .streams
        .iter()
        .map(|s| {
            json!({
                "prefix": s.prefix,
                "direction": if s.input { "slave (in)" } else { "master (out)" },
                "tdata_width": s.tdata_width,
                "fields": s.fields.iter().map(|f| json!({
                    "name": f.name, "lsb": f.lsb, "width": f.width, "signed": f.signed, "frac": f.frac,
                })).collect::<Vec<_>>(),
                "tuser": s.tuser.as_ref().map(|_| if s.prefix.ends_with("tiles") { "tile (0, 0)" } else { "start of frame" }),
                "tlast": s.tlast.as_ref().map(|_| if s.prefix.ends_with("tiles") { "last tile of a tile row" } else { "end of line" }),
            })
        })
        .collect();
    let modules: Vec<Value> = e
        .design
        .modules
        .iter()
        .map(|m| {
            json!({
                "name": m.name,
                "file": format!("{}.v", m.name),
                "latency_cycles": m.latency,
                "registers": m.regs.len(),
                "memories": m.mems.iter().map(|x| json!({
                    "name": x.name, "words": x.depth, "width": x.width, "bits": x.depth as u64 * x.width as u64,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let mut r = json!({
        "generator": GENERATOR,
        "config": { "name": cfg.name, "file": cfg.path.file_name().map(|f| f.to_string_lossy().to_string()), "sha256": cfg.source_hash },
        "part": PART,
        "clock": { "port": "aclk", "reset": "aresetn", "target_mhz": cfg.clock_mhz },
        "top": top.name,
        "files": files,
        "ports": ports,
        "streams": streams,
        "modules": modules,
        "resources": "run `slamhdl report CONFIG` for resources.json (Yosys synth_xilinx -family xc7)",
    });
    match &e.core {
        CoreInfo::Fast(p, info) => {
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
    }
    r
}

/// Generate every file of a configuration.
pub fn generate(cfg: &HardwareConfig) -> Result<Generated, GenError> {
    let e = elaborate(cfg)?;
    let opts = EmitOptions { generator: GENERATOR.into(), config_name: cfg.name.clone(), config_hash: cfg.source_hash.clone() };
    let verilog = emit_design(&e.design, &opts);
    let top = e.design.top();
    let set = RtlSet {
        top: top.name.clone(),
        files: verilog.iter().map(|f| f.name.clone()).collect(),
        clock_port: "aclk".into(),
        clock_mhz: cfg.clock_mhz,
        part: PART.into(),
        generator: GENERATOR.into(),
        config_name: cfg.name.clone(),
        config_hash: cfg.source_hash.clone(),
    };
    let mut rtl: Vec<File> = verilog.iter().map(|f| (f.name.clone(), f.text.clone().into_bytes())).collect();
    for (path, text) in slamhdl_flow::output_files(&set) {
        rtl.push((path, text.into_bytes()));
    }
    let mut rep = serde_json::to_string_pretty(&report(cfg, &e, &set.files)).expect("JSON of plain values");
    rep.push('\n');
    rtl.push(("report.json".into(), rep.into_bytes()));
    rtl.sort_by(|a, b| a.0.cmp(&b.0));

    let tb = tb_spec(top);
    let cpp = format!("tb_{}.cpp", top.name);
    let testbench = vec![
        (cpp.clone(), slamhdl_cosim::harness::stream_harness_cpp(&tb).into_bytes()),
        ("Makefile".to_string(), slamhdl_cosim::harness::makefile(&top.name, &format!("../../rtl-out/{}", cfg.name), &cpp).into_bytes()),
    ];
    Ok(Generated { name: cfg.name.clone(), rtl, testbench, elaborated: e, rtl_set: set, tb })
}
