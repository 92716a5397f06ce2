//! # slamhdl-gen: from a configuration to the generated files
//!
//! [`elaborate`] turns a validated [`HardwareConfig`] into a checked design;
//! [`generate`] turns that into the files of `rtl-out/<name>/` (Verilog, one
//! module per file, `filelist.f`, `report.json`, `vivado/`) and of
//! `testbenches/<name>/` (the Verilator harness and its Makefile). Everything
//! is a pure function of the configuration: the same config gives the same
//! bytes, and nothing here touches the file system.
//!
//! The generator dispatches on the config's core ([`CoreConfig`]): each
//! core has a module (`fast`, `eventor`, `frontend`, `kzkt`) with its elaboration and its part
//! of `report.json`; the rest (Verilog, `filelist.f`, the Vivado scripts, the
//! ports, streams and modules of the report, the testbench) is the same
//! for every core. The Eventor core's DSI and packet size are its config's
//! `[emvs]` table, read with `slamhdl_emvs::EmvsConfig` from the config's
//! text ([`HardwareConfig::text`]), and checked against the RTL's limits
//! here; a violation is a [`GenError::Config`] naming the file, the field
//! and the allowed range.

pub mod eventor;
mod fast;
pub mod frontend;
pub mod kzkt;
pub mod package;
pub mod regmap;

use serde_json::{json, Value};
use slamhdl_config::{ConfigError, CoreConfig, HardwareConfig};
use slamhdl_cores::eventor::interface::{EventorParams, CONTROL_INPUTS, CONTROL_OUTPUTS};
use slamhdl_cores::eventor::top::EventorInfo;
use slamhdl_cores::fast::{FastInfo, FastParams};
use slamhdl_cores::frontend::{FrontendInfo, FrontendParams};
use slamhdl_cores::kzkt::interface::{
    KzktParams, CONTROL_INPUTS as KZKT_CONTROL_INPUTS, CONTROL_OUTPUTS as KZKT_CONTROL_OUTPUTS,
};
use slamhdl_cosim::spec::{ScalarPort, StreamPort, TbSpec};
use slamhdl_flow::{Resources, RtlSet};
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
    /// The config is valid for its schema but not for the core's RTL (an
    /// Eventor DSI dimension over 256), or its `[emvs]` table is invalid:
    /// the file, the field and the allowed range.
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// The generated testbench description does not fit the top (a bug of
    /// a core: a control port it lists is not a port).
    #[error("{path}: the testbench of `{name}`: {message}")]
    Testbench {
        /// Config file.
        path: String,
        /// Config name.
        name: String,
        /// What is wrong.
        message: String,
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
    /// Eventor's accelerator, with its target clock in MHz.
    Eventor(EventorParams, EventorInfo, f64),
    /// The SLAM front end (FAST, tessellation, BRIEF, correlator array).
    Frontend(FrontendParams, FrontendInfo),
    /// The `P - K Z K^T` array, with its target clock in MHz.
    Kzkt(KzktParams, f64),
}

impl CoreInfo {
    /// Adds the core's own sections to the report `r`.
    fn report(&self, r: &mut Value) {
        match self {
            CoreInfo::Fast(p, info) => fast::report(p, info, r),
            CoreInfo::Eventor(p, info, clock_mhz) => eventor::report(p, info, *clock_mhz, r),
            CoreInfo::Frontend(p, info) => frontend::report(p, info, r),
            CoreInfo::Kzkt(p, clock_mhz) => kzkt::report(p, *clock_mhz, r),
        }
    }

    /// The top's scalar ports that a control script drives and watches
    /// (the testbench's `control_in` / `control_out`); none for FAST.
    pub fn control_ports(&self) -> Vec<&'static str> {
        match self {
            CoreInfo::Fast(..) => vec![],
            CoreInfo::Eventor(..) => CONTROL_INPUTS.iter().chain(&CONTROL_OUTPUTS).map(|c| c.0).collect(),
            CoreInfo::Frontend(..) => FRONTEND_CONTROL.to_vec(),
            CoreInfo::Kzkt(..) => KZKT_CONTROL_INPUTS.iter().chain(&KZKT_CONTROL_OUTPUTS).map(|c| c.0).collect(),
        }
    }

    /// The resource budget the design is compared with in `resources.json`
    /// (`paper_budget`); FAST's is a test (`verify/tests/resources.rs`).
    pub fn paper_budget(&self) -> Option<eventor::PaperBudget> {
        match self {
            CoreInfo::Fast(..) => None,
            CoreInfo::Eventor(..) => Some(eventor::PAPER_BUDGET),
            CoreInfo::Frontend(..) => Some(frontend::PAPER_BUDGET),
            CoreInfo::Kzkt(..) => Some(kzkt::PAPER_BUDGET),
        }
    }

    /// Files of `rtl-out/<name>/` that only this core has: the front end's
    /// C header of its register map.
    fn extra_files(&self) -> Vec<File> {
        match self {
            CoreInfo::Frontend(p, _) => {
                vec![(format!("{}_regs.h", p.fast.prefix), frontend::c_header(p, GENERATOR).into_bytes())]
            }
            _ => vec![],
        }
    }
}

/// The front end's control ports: its host port and status flags.
pub const FRONTEND_CONTROL: [&str; 7] =
    ["host_en", "host_we", "host_addr", "host_wdata", "host_rdata", "result_available", "busy"];

/// Parameters of the FAST core from a config of core `fast`; `None` for
/// another core.
pub fn fast_params(cfg: &HardwareConfig) -> Option<FastParams> {
    cfg.core.as_fast().map(|c| fast::params(&cfg.name, c))
}

/// Parameters of the Eventor core from a config of core `eventor` (its
/// `[eventor]` and `[emvs]` tables, checked against the RTL's limits);
/// `Ok(None)` for another core.
pub fn eventor_params(cfg: &HardwareConfig) -> Result<Option<EventorParams>, GenError> {
    match cfg.core.as_eventor() {
        Some(c) => Ok(Some(eventor::params(cfg, c)?)),
        None => Ok(None),
    }
}

/// Build the configured core.
pub fn elaborate(cfg: &HardwareConfig) -> Result<Elaborated, GenError> {
    let err = |source| GenError::Elab { path: cfg.path.display().to_string(), name: cfg.name.clone(), source };
    match &cfg.core {
        CoreConfig::Fast(c) => {
            let (design, p, info) = fast::elaborate(&cfg.name, c).map_err(err)?;
            Ok(Elaborated { design, core: CoreInfo::Fast(p, info) })
        }
        CoreConfig::Eventor(c) => {
            let p = eventor::params(cfg, c)?;
            let (design, info) = eventor::elaborate(&p).map_err(err)?;
            Ok(Elaborated { design, core: CoreInfo::Eventor(p, info, cfg.clock_mhz) })
        }
        CoreConfig::SlamFrontend(c) => {
            let (design, p, info) = frontend::elaborate(&cfg.name, c).map_err(err)?;
            Ok(Elaborated { design, core: CoreInfo::Frontend(p, info) })
        }
        CoreConfig::Kzkt(c) => {
            let p = kzkt::params(cfg, c)?;
            let design = kzkt::elaborate(&p).map_err(err)?;
            Ok(Elaborated { design, core: CoreInfo::Kzkt(p, cfg.clock_mhz) })
        }
    }
}

/// The core's top behind its AXI4-Lite slave (`s_axi_control_*`, `irq`),
/// the top that `slamhdl package` hands to Vivado (issue 14).
pub fn axi_top(e: &Elaborated) -> Result<Design, ElabError> {
    match &e.core {
        CoreInfo::Fast(p, _) => slamhdl_cores::fast::axi::build(p),
        CoreInfo::Eventor(p, ..) => slamhdl_cores::eventor::axi::build(p),
        CoreInfo::Frontend(p, _) => slamhdl_cores::frontend::axi::build(p),
        CoreInfo::Kzkt(p, _) => slamhdl_cores::kzkt::axi::build(p),
    }
}

/// The testbench description of a core behind its AXI4-Lite slave
/// ([`axi_top`]): [`tb_spec`] with the slave's `s_axi_control_*` ports and
/// `irq` on the control script (a host in the script drives the slave with
/// `slamhdl_cosim::control::lite`).
pub fn axi_tb_spec(top: &Module) -> Result<TbSpec, slamhdl_cosim::CosimError> {
    let mut ports = slamhdl_cosim::control::lite::ports("s_axi_control");
    ports.push("irq".into());
    let names: Vec<&str> = ports.iter().map(String::as_str).collect();
    tb_spec(top).with_control(&names)
}

/// The register map that [`axi_top`]'s slave serves.
pub fn axi_regmap(e: &Elaborated) -> slamhdl_hdl::blocks::regmap::RegMap {
    match &e.core {
        CoreInfo::Fast(p, _) => slamhdl_cores::fast::axi::regmap(p),
        CoreInfo::Eventor(p, ..) => slamhdl_cores::control_axi::regmap(&slamhdl_cores::eventor::axi::spec(p)),
        CoreInfo::Frontend(p, _) => slamhdl_cores::control_axi::regmap(&slamhdl_cores::frontend::axi::spec(p)),
        CoreInfo::Kzkt(p, _) => slamhdl_cores::kzkt::axi::regmap(p),
    }
}

/// `resources.json`: the Yosys counts `res` and, for a core with one, the
/// `paper_budget` beside them with `within_paper_budget` (each count
/// against its bound: LUT sites, FF, RAMB36 equivalents, DSP48E1).
pub fn resources_json(e: &Elaborated, res: &Resources) -> String {
    let Some(b) = e.core.paper_budget() else {
        return res.to_json();
    };
    #[derive(serde::Serialize)]
    struct WithBudget<'a> {
        #[serde(flatten)]
        resources: &'a Resources,
        paper_budget: Value,
        within_paper_budget: Value,
    }
    let within = json!({
        "lut": res.lut_total <= b.lut,
        "ff": res.ff <= b.ff,
        "ramb36_equiv": res.bram36_equiv <= b.ramb36_equiv,
        "dsp48e1": res.dsp48e1 <= b.dsp48e1,
    });
    let w = WithBudget { resources: res, paper_budget: b.to_json(), within_paper_budget: within };
    let mut s = serde_json::to_string_pretty(&w).expect("JSON of plain values");
    s.push('\n');
    s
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

/// The AXI4-Stream testbench description of a top module: every stream, its
/// AXI4 master bundles (`Module::axi_masters`) for the bench's DRAM model,
/// the plain inputs as sideband of the first input stream, the plain outputs
/// as status checked at the end.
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
    // AXI4 master bundles: served by the bench's DRAM model
    for a in &top.axi_masters {
        let port = slamhdl_cosim::memory::AxiPort { name: a.name.clone(), addr_width: a.addr_width, data_width: a.data_width };
        stream_ports.extend(port.signals().into_iter().map(|s| s.name));
        tb.axi.push(port);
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
                "tuser": s.tuser.as_ref().map(|_| s.role.tuser.as_deref().unwrap_or("not stated")),
                "tlast": s.tlast.as_ref().map(|_| s.role.tlast.as_deref().unwrap_or("not stated")),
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
    e.core.report(&mut r);
    // the core behind its AXI4-Lite slave (`slamhdl package`'s top)
    if let Ok(axi) = axi_top(e) {
        r["axi_lite_registers"] = regmap::json(&axi_regmap(e));
        r["axi_lite_registers"]["top"] = json!(axi.top().name);
        r["axi_lite_registers"]["irq"] = json!("level high while any bit of irq_status is set");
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
    rtl.extend(e.core.extra_files());
    rtl.sort_by(|a, b| a.0.cmp(&b.0));

    let tb = tb_spec(top).with_control(&e.core.control_ports()).map_err(|err| GenError::Testbench {
        path: cfg.path.display().to_string(),
        name: cfg.name.clone(),
        message: err.to_string(),
    })?;
    let cpp = format!("tb_{}.cpp", top.name);
    let testbench = vec![
        (cpp.clone(), slamhdl_cosim::harness::stream_harness_cpp(&tb).into_bytes()),
        ("Makefile".to_string(), slamhdl_cosim::harness::makefile(&top.name, &format!("../../rtl-out/{}", cfg.name), &cpp).into_bytes()),
    ];
    Ok(Generated { name: cfg.name.clone(), rtl, testbench, elaborated: e, rtl_set: set, tb })
}
