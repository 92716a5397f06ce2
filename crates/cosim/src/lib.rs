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
//! StreamVectors { inputs: vec![beats.clone()], expected: vec![beats], status: vec![], ..Default::default() }
//!     .write_dir(&tb, Path::new("/tmp/vec"))?;
//! let exe = build(&Harness::Stream(tb), &[PathBuf::from("axis_pass.v")], &default_cache_root())?;
//! let outcome = run_stream(&exe, Path::new("/tmp/vec"), 1, 0.3, 0.3, Some(Path::new("/tmp/f.fst")), 100_000)?;
//! assert!(outcome.is_pass(), "{outcome}");
//! # Ok::<(), slamhdl_cosim::CosimError>(())
//! ```
//!
//! ## Build flags
//!
//! `verilator --cc --exe +1364-2005ext+v --top-module TOP`
//! ([`harness::VERILATOR_FLAGS`]; with `--trace-fst` only for a traced
//! build, [`verilator::build_with`]: trace code nearly triples the compile
//! time of a large design, 80 s against 29 s for Eventor's top), then the model and the harness are
//! compiled with `make -j 2 OPT_FAST=-O1 OPT_SLOW=-O1 OPT_GLOBAL=-O1`
//! ([`harness::MODEL_MAKE_FLAGS`]; Verilator's default is `-Os`).  No
//! warning is waived: a lint warning in the RTL fails the build.  The
//! design-independent Verilator runtime (`verilated*.o`, about 70 % of the
//! compile time of a small bench) is compiled once per cache root and
//! copied into later builds.  Measured on the 2-core machine for the
//! `axis_pass` fixture (CPU seconds; wall time is about the same or less
//! with `-j 2`):
//!
//! | C++ level | first build (with runtime) | later builds | run, 509k cycles |
//! |-----------|----------------------------|--------------|------------------|
//! | `-O0`     | 5.7 s                      | 1.8 s        | 2.04 s           |
//! | `-O1`     | 7.3 s                      | 2.2 s        | 0.74 s           |
//! | `-Os`     | 8.3 s                      | 2.3 s        | 0.82 s           |
//! | `-O2`     | 9.9 s                      | 2.6 s        | 0.71 s           |
//!
//! `-O1` builds almost as fast as `-O0` once the runtime is cached and
//! simulates as fast as `-O2`.
//!
//! Every port of a bench (tdata, sideband, status, control, cycle-bench
//! ports) may have any width up to [`spec::MAX_WIDTH`] (4096 bits); values
//! are [`Word`]s (`From<u128>` for the narrow ones), the Verilator
//! harness's `Val` has as many 32-bit words as the widest port needs, and
//! the Icarus testbench reads words of any width.
//!
//! [`bench`] describes the stream bench once for every engine: its options
//! ([`BenchOptions`]), its random schedule (one splitmix64 lane per stream,
//! the same draws on every engine), its results and the one parser of the
//! result lines.  Modules `spec`, `vectors`, `harness` and `verilator` are
//! the Verilator side; [`dslsim`] runs the same stream bench on the DSL's
//! own simulator;
//! [`icarus`] runs it as a four-state Verilog testbench on Icarus Verilog,
//! where uninitialised (X) state reaching a compared bit is a mismatch.
//!
//! ## Capture mode
//!
//! All three engines can also run a design just to get its outputs: an
//! output stream given a number of beats instead of expected beats is
//! captured, not compared ([`vectors::CaptureVectors`] writes
//! `count_<prefix>.txt` files; [`verilator::run_stream_capture`],
//! [`dslsim::run_stream_capture`] and [`icarus::run_stream_capture`] return
//! the outcome with a [`Captured`]).  The count [`vectors::UNTIL_SCRIPT`]
//! (a count file holding `script`) captures every beat until the control
//! script has finished, for a design whose number of beats the bench cannot
//! know in advance (the end-of-run rule in [`dslsim`]'s module doc).
//!
//! ```no_run
//! # use std::path::Path;
//! # use slamhdl_cosim::{spec::*, vectors::*, verilator::*};
//! # let tb = TbSpec::new("axis_pass");
//! # let exe = Path::new("Vaxis_pass");
//! # let beats: Vec<Beat> = vec![];
//! CaptureVectors { inputs: vec![beats], counts: vec![8], ..Default::default() }.write_dir(&tb, Path::new("/tmp/cap"))?;
//! let (outcome, got) = run_stream_capture(exe, &tb, Path::new("/tmp/cap"), 1, 0.3, 0.3, 100_000)?;
//! assert!(outcome.is_pass(), "{outcome}");
//! println!("{:?} {:?}", got.beats[0], got.status);
//! # Ok::<(), slamhdl_cosim::CosimError>(())
//! ```

pub mod bench;
pub mod control;
pub mod dslsim;
mod error;
pub mod harness;
mod hex;
pub mod memory;
pub mod icarus;
pub mod spec;
pub mod vectors;
pub mod verilator;
mod word;

pub use bench::{BenchOptions, CycleOutcome, StreamField, StreamOutcome};
pub use error::CosimError;
pub use spec::{CycleSpec, Harness, ScalarPort, StreamPort, TbSpec};
pub use vectors::{Beat, CaptureVectors, CycleVectors, StreamVectors};
pub use word::Word;
pub use verilator::{
    build, build_with, default_cache_root, test_cache_root, run_cycle, run_stream, run_stream_capture, Captured, CycleRun,
    StreamRun,
};
