//! # slamhdl-cosim: the Verilator side of co-simulation
//!
//! Generated Verilog-2005 is checked bit-exactly against Rust golden
//! models: the golden model writes vector files ([`vectors`]), a generated
//! C++ harness ([`harness`]) drives the Verilated DUT with them and
//! compares every output, and [`verilator`] builds harnesses (cached by
//! content) and runs them, returning typed outcomes.
//!
//! ```no_run
//! use std::path::{Path, PathBuf};
//! use slamhdl_cosim::{spec::*, vectors::*, verilator::*};
//!
//! let mut tb = TbSpec::new("axis_pass");
//! tb.in_streams.push(StreamPort::new("s_axis", 16).with_tuser().with_tlast());
//! tb.out_streams.push(StreamPort::new("m_axis", 16).with_tuser().with_tlast());
//! let beats: Vec<Beat> = (0..8).map(|i| Beat::new(i).with_tlast(i == 7)).collect();
//! StreamVectors { inputs: vec![beats.clone()], expected: vec![beats], status: vec![] }
//!     .write_dir(&tb, Path::new("/tmp/vec"))?;
//! let exe = build(&Harness::Stream(tb), &[PathBuf::from("axis_pass.v")], &default_cache_root())?;
//! let outcome = run_stream(&exe, Path::new("/tmp/vec"), 1, 0.3, 0.3, Some(Path::new("/tmp/f.fst")), 100_000)?;
//! assert!(outcome.is_pass(), "{outcome}");
//! # Ok::<(), slamhdl_cosim::CosimError>(())
//! ```
//!
//! ## Build flags
//!
//! Every build uses [`harness::VERILATOR_FLAGS`]: `--cc --exe --build -j 2
//! --trace-fst +1364-2005ext+v --top-module TOP` and the C++ optimisation
//! level `-O1` (Verilator's `OPT_FAST`, `OPT_SLOW` and `OPT_GLOBAL` make
//! variables, which otherwise default to `-Os`).  No warning is waived: a
//! lint warning in the RTL fails the build.  See the crate README for the
//! measurements behind `-O1`.
//!
//! Modules `spec`, `vectors`, `harness` and `verilator` are the Verilator
//! side; the DSL-simulator side will live beside them.

mod error;
pub mod harness;
pub mod spec;
pub mod vectors;
pub mod verilator;

pub use error::CosimError;
pub use spec::{CycleSpec, Harness, ScalarPort, StreamPort, TbSpec};
pub use vectors::{Beat, CycleVectors, StreamVectors};
pub use verilator::{
    build, default_cache_root, run_cycle, run_stream, CycleOutcome, CycleRun, StreamField, StreamOutcome,
    StreamRun,
};
