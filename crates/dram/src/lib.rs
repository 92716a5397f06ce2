//! slamhdl-dram: one closed-loop AXI4 DRAM model, written once in Rust and
//! called from the three co-simulation engines: the DSL simulator (this Rust
//! API), Verilator (the C ABI of `ffi.rs`, header `include/slamhdl_dram.h`)
//! and Icarus (the VPI tasks of `vpi.rs`). All three run the same `Dram`, so
//! the same seed and the same design give the same cycles, counters and
//! memory on every engine.
//!
//! The defaults (`DramOptions`) model a Zynq-7020 HP port into DDR3-1066
//! x32 at a 130 MHz fabric clock: 64-bit data, INCR bursts of 1 to 16 beats,
//! 8 outstanding reads and 8 outstanding writes per port, up to 4 ports, one
//! 32-byte block served per cycle over all ports, 40 cycles from AR to the
//! first R beat, 20 from the last W beat to B. The design is the AXI master;
//! the model serves ports named `m_axi_<name>_` + the AXI4 signal names (no
//! IDs): AR `araddr arlen arsize arburst arcache arprot arvalid` / `arready`,
//! R `rdata rresp rlast rvalid` / `rready`, AW `awaddr awlen awsize awburst
//! awcache awprot awvalid` / `awready`, W `wdata wstrb wlast wvalid` /
//! `wready`, B `bresp bvalid` / `bready`.
//!
//! # The rules
//!
//! * Timing, T1 to T8 (`model.rs`): `arready`/`awready`/`wready` (the
//!   outstanding limits and the seeded random stalls), one queue over all
//!   ports ordered by handshake cycle, then port, then reads before writes
//!   (a write joins when it has its AW and its last W beat), one block slot
//!   per cycle from the queue's head, a burst taking one slot per distinct
//!   32-byte block, memory sampled and updated when a block is served, first
//!   R beat at `max(AR + 40 + extra, served + 1)`, B at
//!   `max(last W + 20 + extra, served + 1)`.
//! * Protocol, R1 to R10 (`check.rs`): `valid-held`, `payload-stable`,
//!   `size` (full-width beats only), `burst-type` (INCR only),
//!   `burst-length`, `aligned`, `4k-boundary`, `in-memory`, `wlast`,
//!   `unknown-value` (VPI only). W beats may come before their AW. A broken
//!   rule fails the run with a `Violation` naming the cycle, port, channel and
//!   rule.
//!
//! # Calling order, every engine, every cycle (`model.rs`)
//!
//! 1. drive the design's inputs of each port from `Dram::outputs(port)`;
//! 2. evaluate the design;
//! 3. read its AXI outputs of each port into a `MasterOut`;
//! 4. `Dram::clock(&masters)` (C: `slamhdl_dram_clock`; VPI:
//!    `$slamhdl_dram_clock` per port, then `$slamhdl_dram_edge`);
//! 5. clock the design.
//!
//! Cycle numbers count `clock` calls from 0.
//!
//! ```
//! use slamhdl_dram::{Dram, DramOptions, MasterOut, MemImage};
//! let mut dram = Dram::new(DramOptions::default(), MemImage::zeroed(0, 4096))?;
//! let mut read = MasterOut { araddr: 0x40, arsize: 3, arburst: 1, arvalid: 1, rready: 1, ..Default::default() };
//! let mut beats = 0;
//! for _ in 0..60 {
//!     let s = dram.outputs(0); // 1. the design's inputs
//!     let m = read; //            2., 3. the design settles; its outputs
//!     dram.clock(&[m])?; //       4.
//!     if m.arvalid == 1 && s.arready == 1 { read.arvalid = 0 } // 5. the design's edge
//!     beats += u32::from(s.rvalid & m.rready);
//! }
//! assert_eq!((beats, dram.counters().slots_used), (1, 1));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Files
//!
//! * Options: JSON, the fields of `DramOptions` (missing ones take their
//!   default, unknown ones are errors).
//! * Memory image: the text format of `image.rs` (`base`, `size`, `@addr`
//!   lines of hex bytes; unlisted bytes are 0). The image is the memory: its
//!   base and size bound every access (R8). The final image is written in
//!   the same format.
//! * Result JSON (`close_files`, `slamhdl_dram_close`, `$slamhdl_dram_close`):
//!
//! ```text
//! { "ok": bool,                 // no violation, and the image equal if an expected one was given
//!   "cycles": u64,
//!   "violation": null | { "cycle", "port", "channel": "AR"|"R"|"AW"|"W"|"B",
//!                         "rule": "valid-held"|..., "rule_number": 1..10, "detail", "message" },
//!   "image": null | { "equal": bool,
//!                     "first_difference": null | { "address", "got", "expected" },  // null value: outside that image
//!                     "message" },
//!   "counters": { "cycles", "slots_used", "slots_idle", "max_queue",
//!                 "ports": [ { "read_bursts", "read_beats", "read_bytes",
//!                              "write_bursts", "write_beats", "write_bytes",
//!                              "read_slots", "write_slots", "idle_cycles",
//!                              "read_latency_sum", "read_latency_max" } ] } }
//! ```
//!
//! # The shared library
//!
//! The crate is also a cdylib (`libslamhdl_dram.so`): linked into the
//! Verilator harness, and loaded by vvp as `slamhdl_dram.vpi`. It does not
//! link against libvpi; the VPI functions are looked up at run time.
//! `library()` builds it and returns its path, `vpi_module_dir()` the
//! directory holding the `.vpi` copy, `include_dir()` the header's.

pub mod check;
pub mod counters;
mod error;
pub mod ffi;
mod files;
pub mod image;
pub mod library;
pub mod model;
pub mod options;
mod rng;
pub mod signals;
pub mod vpi;

pub use check::{Rule, Violation};
pub use counters::{Counters, PortCounters};
pub use error::DramError;
pub use files::{close_files, open_files, report};
pub use image::{Difference, MemImage};
pub use library::{include_dir, library, vpi_module_dir, VPI_MODULE};
pub use model::{Dram, RunResult};
pub use options::DramOptions;
pub use signals::{port_signals, Channel, Dir, MasterOut, PortSignal, SlaveOut};
