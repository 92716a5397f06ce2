//! The DRAM behind a design's AXI4 master ports, on every engine: the one
//! model of `slamhdl-dram` (closed loop: its responses depend on the
//! requests the design makes), its files in the vectors directory, and how
//! its result becomes part of the bench's [`StreamOutcome`].
//!
//! A [`TbSpec`] lists the design's master ports in [`TbSpec::axi`]; port
//! `i` of the list is port `i` of the model. Every engine runs the model
//! with the same calling order (`slamhdl_dram::model`): at the drive point
//! of each cycle the model's outputs go to the design's inputs, at the look
//! point (after the control script's) the design's AXI outputs are handed
//! to `Dram::clock`, from cycle 0 (the first cycle with reset released) on;
//! during reset the design sees the model's initial outputs. The DSL
//! simulator calls the Rust model, the Verilator harness the same code
//! through its C ABI, the Icarus testbench through its VPI tasks.
//!
//! A run with a DRAM ends only once, besides the streams and the control
//! script, the model is quiescent (nothing in flight), so that every
//! write has reached the memory.
//!
//! # Options
//!
//! [`BenchOptions::dram`] holds every number of the model; its `ports`,
//! `addr_width` and `data_width` come from the spec and its `seed` from
//! [`BenchOptions::seed`] ([`dram_options`]), so one seed fixes the whole
//! schedule.
//!
//! # Files in the vectors directory
//!
//! | file | written by | contents |
//! | --- | --- | --- |
//! | `dram_init.hex` | [`MemoryVectors::write_dir`] | the initial image (`slamhdl_dram::image`'s text format) |
//! | `dram_expected.hex` | [`MemoryVectors::write_dir`] | the expected final image, if any |
//! | `dram_options.json` | [`MemoryVectors::write_dir`] (ports, widths), the runners before each run ([`prepare_run`]: timing, seed) | [`dram_options`] |
//! | `dram_result.json` | the harness and the testbench, at the end | the model's `RunResult`: counters, violation, image check |
//! | `dram_final.hex` | the harness and the testbench, at the end | the final image |
//!
//! # Outcomes
//!
//! A protocol violation stops the run like any other failure: the harness
//! and the testbench print `PROTOCOL axi cycle=C seed=S`, and the runner
//! fills in port, channel and rule from the result ([`complete`]), giving
//! [`StreamOutcome::AxiProtocol`] on every engine. A run that passes but
//! leaves a final image other than the expected one is
//! [`StreamOutcome::MemoryMismatch`] (the first differing address, both
//! bytes).

use std::fs;
use std::path::Path;

use serde::{Deserialize, Serialize};
use slamhdl_dram::{Counters, DramOptions, MemImage, RunResult};

use crate::bench::{BenchOptions, StreamOutcome};
pub use crate::spec::AxiPort;
use crate::spec::TbSpec;
use crate::CosimError;

/// The initial image of the model's memory.
pub const INIT_FILE: &str = "dram_init.hex";
/// The expected final image.
pub const EXPECTED_FILE: &str = "dram_expected.hex";
/// The model's options of a run.
pub const OPTIONS_FILE: &str = "dram_options.json";
/// The model's result.
pub const RESULT_FILE: &str = "dram_result.json";
/// The final image.
pub const FINAL_FILE: &str = "dram_final.hex";

/// The memory of a bench with a DRAM: its initial image and, to compare the
/// final image with, the expected one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemoryVectors {
    pub initial: MemImage,
    pub expected: Option<MemImage>,
}

impl MemoryVectors {
    /// Writes `dram_init.hex`, `dram_expected.hex` (removing a stale one
    /// when there is no expected image) and `dram_options.json` with the
    /// spec's ports and widths and default timing (each run sets its own,
    /// [`prepare_run`]).
    pub fn write_dir(&self, spec: &TbSpec, dir: &Path) -> Result<(), CosimError> {
        write_options_file(dir, &dram_options(spec, &BenchOptions::default())?)?;
        save(&self.initial, &dir.join(INIT_FILE))?;
        let exp = dir.join(EXPECTED_FILE);
        match &self.expected {
            Some(e) => save(e, &exp),
            None => match fs::remove_file(&exp) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(CosimError::io(&exp, e)),
                _ => Ok(()),
            },
        }
    }

    /// Reads them back (`None` without `dram_init.hex`).
    pub fn read_dir(dir: &Path) -> Result<Option<Self>, CosimError> {
        let init = dir.join(INIT_FILE);
        if !init.exists() {
            return Ok(None);
        }
        let exp = dir.join(EXPECTED_FILE);
        Ok(Some(MemoryVectors {
            initial: load(&init)?,
            expected: if exp.exists() { Some(load(&exp)?) } else { None },
        }))
    }
}

/// The memory a bench of `spec` needs: `Ok(Some)` for a spec with AXI
/// master ports and images, `Ok(None)` for one with neither; images
/// without ports, or ports without images, are an error (the message says
/// which).
pub fn memory_for<'a>(spec: &TbSpec, memory: Option<&'a MemoryVectors>) -> Result<Option<&'a MemoryVectors>, String> {
    match (spec.axi.is_empty(), memory) {
        (true, None) => Ok(None),
        (false, Some(m)) => Ok(Some(m)),
        (true, Some(_)) => Err("memory images for a spec without AXI master ports".into()),
        (false, None) => Err("the spec has AXI master ports: the bench needs a memory image".into()),
    }
}

fn save(img: &MemImage, path: &Path) -> Result<(), CosimError> {
    img.save(path).map_err(|e| CosimError::Vector { path: path.to_path_buf(), line: 0, msg: e.to_string() })
}

fn load(path: &Path) -> Result<MemImage, CosimError> {
    MemImage::load(path).map_err(|e| CosimError::Vector { path: path.to_path_buf(), line: 0, msg: e.to_string() })
}

/// The model's options for a run of `spec` with `o`: `o.dram` with the
/// spec's ports and widths and the bench's seed.
pub fn dram_options(spec: &TbSpec, o: &BenchOptions) -> Result<DramOptions, CosimError> {
    let first = spec.axi.first().ok_or_else(|| CosimError::Spec("the spec has no AXI master port".into()))?;
    if spec.axi.iter().any(|p| p.addr_width != first.addr_width || p.data_width != first.data_width) {
        return Err(CosimError::Spec("every AXI master port of one bench needs the same address and data widths".into()));
    }
    let d = DramOptions {
        ports: spec.axi.len(),
        addr_width: first.addr_width,
        data_width: first.data_width,
        seed: o.seed,
        ..o.dram.clone()
    };
    d.validate().map_err(|e| CosimError::Spec(format!("DRAM options: {e}")))?;
    Ok(d)
}

fn write_options_file(dir: &Path, d: &DramOptions) -> Result<(), CosimError> {
    let path = dir.join(OPTIONS_FILE);
    let text = serde_json::to_string_pretty(d).expect("options serialize");
    fs::write(&path, text).map_err(|e| CosimError::io(&path, e))
}

/// Before a run of the harness or the testbench on the vectors in `dir`:
/// if they hold a memory image, rewrites `dram_options.json` with the
/// run's timing (`o.dram`) and seed, keeping the ports and widths
/// [`MemoryVectors::write_dir`] wrote, and removes the result files of an
/// earlier run. Returns whether the bench has a DRAM.
pub fn prepare_run(dir: &Path, o: &BenchOptions) -> Result<bool, CosimError> {
    if !dir.join(INIT_FILE).exists() {
        return Ok(false);
    }
    let path = dir.join(OPTIONS_FILE);
    let old = DramOptions::from_json_file(&path).map_err(|e| CosimError::Vector { path: path.clone(), line: 0, msg: e.to_string() })?;
    let d = DramOptions { ports: old.ports, addr_width: old.addr_width, data_width: old.data_width, seed: o.seed, ..o.dram.clone() };
    d.validate().map_err(|e| CosimError::Spec(format!("DRAM options: {e}")))?;
    write_options_file(dir, &d)?;
    for f in [RESULT_FILE, FINAL_FILE] {
        let p = dir.join(f);
        if let Err(e) = fs::remove_file(&p) {
            if e.kind() != std::io::ErrorKind::NotFound {
                return Err(CosimError::io(&p, e));
            }
        }
    }
    Ok(true)
}

/// After such a run: the outcome completed with `dram_result.json`
/// ([`complete`]) and the model's report.
pub fn finish_run(dir: &Path, outcome: StreamOutcome, seed: u64) -> Result<(StreamOutcome, DramReport), CosimError> {
    let r = read_result(dir)?;
    let path = dir.join(FINAL_FILE);
    let image = if path.exists() { Some(load(&path)?) } else { None };
    Ok((complete(outcome, &r, seed), DramReport { final_image: image, ..report(r) }))
}

/// What the model reported about a run: its counters and the image check.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct DramReport {
    pub cycles: u64,
    pub counters: Counters,
    pub result: RunResult,
    /// The memory when the run ended (every engine gives it: the DSL
    /// simulator from its model, the harness and the testbench from
    /// `dram_final.hex`), so engines are compared on it too.
    #[serde(skip)]
    pub final_image: Option<MemImage>,
}

/// Reads `dram_result.json` (written by the harness or the testbench).
pub fn read_result(dir: &Path) -> Result<RunResult, CosimError> {
    let path = dir.join(RESULT_FILE);
    let text = fs::read_to_string(&path).map_err(|e| CosimError::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| CosimError::Parse(format!("{}: {e}", path.display())))
}

/// The bench's outcome with the model's result folded in: a violation the
/// harness reported as `PROTOCOL axi` gets its port, channel and rule; a
/// pass whose final image differs from the expected one becomes a
/// [`StreamOutcome::MemoryMismatch`].
pub fn complete(outcome: StreamOutcome, r: &RunResult, seed: u64) -> StreamOutcome {
    if let (StreamOutcome::AxiProtocol { fst, .. }, Some(v)) = (&outcome, &r.violation) {
        return StreamOutcome::AxiProtocol {
            port: v.port,
            channel: v.channel.clone(),
            rule: v.rule.clone(),
            cycle: v.cycle,
            seed,
            fst: fst.clone(),
        };
    }
    if !outcome.is_pass() {
        return outcome;
    }
    match r.image.as_ref().and_then(|i| i.first_difference.as_ref()) {
        Some(d) => StreamOutcome::MemoryMismatch {
            address: d.address,
            expected: d.expected,
            got: d.got,
            seed,
        },
        None => outcome,
    }
}

/// The report of a run.
pub fn report(r: RunResult) -> DramReport {
    DramReport { cycles: r.cycles, counters: r.counters.clone(), result: r, final_image: None }
}
