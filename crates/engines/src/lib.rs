//! # slamhdl-engines: running blocks on real inputs
//!
//! A block can run on three engines, which must give identical results:
//!
//! - `golden`: the independent golden model (`slamhdl-golden`);
//! - `sim`: the generated design on the DSL's cycle-accurate simulator;
//! - `verilator`: the emitted Verilog, compiled by Verilator.
//!
//! The hardware engines stream the input through the generated top with the
//! same bench as the co-simulation tests, in capture mode, and decode the
//! output streams with the layout of the generated report.

pub mod eventor;
pub mod fast;
pub mod frontend;
pub mod kzkt;
pub mod overlay;
pub mod scenes;

/// Which engine runs a block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    /// The golden model.
    Golden,
    /// The DSL simulator.
    Sim,
    /// Verilator.
    Verilator,
}

impl Engine {
    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Golden => "golden",
            Engine::Sim => "sim",
            Engine::Verilator => "verilator",
        }
    }
}

/// The Verilator harness of a generated configuration: its RTL files
/// written into `work_dir/rtl`, then built (or found) in `cache_root`.
pub fn verilator_exe(
    g: &slamhdl_gen::Generated,
    work_dir: &std::path::Path,
    cache_root: &std::path::Path,
) -> Result<std::path::PathBuf, String> {
    let rtl = work_dir.join("rtl");
    std::fs::create_dir_all(&rtl).map_err(|e| format!("{}: {e}", rtl.display()))?;
    let mut files = vec![];
    for f in &g.rtl_set.files {
        let (_, bytes) = g.rtl.iter().find(|(p, _)| p == f).ok_or("internal: a listed file was not generated")?;
        let p = rtl.join(f);
        std::fs::write(&p, bytes).map_err(|e| format!("{}: {e}", p.display()))?;
        files.push(p);
    }
    slamhdl_cosim::build(&slamhdl_cosim::Harness::Stream(g.tb.clone()), &files, cache_root).map_err(|e| e.to_string())
}

/// Runs the capture bench `v` of a generated configuration on the DSL
/// simulator or Verilator (its harness built in `cache_root`, its files in
/// `work_dir`): the outcome and what the output streams and the control
/// script captured.
pub fn capture(
    engine: Engine,
    g: &slamhdl_gen::Generated,
    v: &slamhdl_cosim::vectors::CaptureVectors,
    bench: slamhdl_cosim::bench::BenchOptions,
    work_dir: &std::path::Path,
    cache_root: &std::path::Path,
) -> Result<(slamhdl_cosim::StreamOutcome, slamhdl_cosim::verilator::Captured), String> {
    match engine {
        Engine::Sim => slamhdl_cosim::dslsim::run_capture_vectors(&g.elaborated.design, &g.tb, v, &bench).map_err(|e| e.to_string()),
        Engine::Verilator => {
            let exe = verilator_exe(g, work_dir, cache_root)?;
            let vdir = work_dir.join("vectors");
            v.write_dir(&g.tb, &vdir).map_err(|e| e.to_string())?;
            slamhdl_cosim::verilator::StreamRun { vectors: vdir, bench }.run_capture(&exe, &g.tb).map_err(|e| e.to_string())
        }
        Engine::Golden => Err("internal: the golden model has no capture bench".into()),
    }
}
