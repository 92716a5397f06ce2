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
