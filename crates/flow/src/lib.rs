//! Vendor-tool scripts and the Yosys resource report for slamhdl RTL.
//!
//! Everything here starts from an [`RtlSet`]: the top module, the generated
//! Verilog files (relative names, in read order), the clock port and
//! frequency, the target part and provenance (generator, config name and
//! hash).
//!
//! * [`filelist`] -- `filelist.f`, one relative path per line (usable with
//!   `verilator -f`, `iverilog -c`, ...).
//! * [`vivado_tcl`] -- `vivado/build.tcl`, a non-project-mode Vivado script.
//! * [`xdc`] -- `vivado/<top>.xdc`, the clock constraint (and a commented
//!   ZedBoard pin example).
//! * [`output_files`] / [`write_outputs`] -- all three with their relative
//!   paths, so a generator can put them next to the RTL.
//! * [`run_yosys`] -- synthesises the RTL with Yosys (`synth_xilinx`) and
//!   returns [`Resources`]: cell counts, latch check and logic depth.
//!
//! # Output directory layout
//!
//! The scripts assume this layout below an output directory `<out>`; the
//! RTL file names of the [`RtlSet`] are relative to `<out>`:
//!
//! ```text
//! <out>/fast_vga_top.v          RTL (RtlSet::files, relative to <out>)
//! <out>/...
//! <out>/filelist.f              filelist()
//! <out>/vivado/build.tcl        vivado_tcl()
//! <out>/vivado/<top>.xdc        xdc()
//! <out>/vivado/build_ooc/       created by Vivado: reports + checkpoints
//! <out>/vivado/build_full/
//! ```
//!
//! # Running the Vivado script
//!
//! ```text
//! cd <out>
//! vivado -mode batch -source vivado/build.tcl                  # = ooc
//! vivado -mode batch -source vivado/build.tcl -tclargs ooc
//! vivado -mode batch -source vivado/build.tcl -tclargs full
//! ```
//!
//! It may also be run from any other directory
//! (`vivado -mode batch -source /path/to/<out>/vivado/build.tcl`): the
//! script finds the RTL and the XDC relative to its own location
//! (`[file dirname [file normalize [info script]]]`), and never contains an
//! absolute path, so `<out>` can be moved or copied to another machine.
//! (Vivado writes its own `vivado.log`/`vivado.jou` into the current
//! directory.)
//!
//! * `ooc` (default): `synth_design -mode out_of_context`.  The block's
//!   ports are not package pins: no I/O buffers are inserted and no pin
//!   constraints are needed.  This is the mode for an accelerator core that
//!   will be instantiated inside a larger design (e.g. behind the Zynq PS);
//!   it reports the block's own resources and internal register-to-register
//!   timing.
//! * `full`: normal top-level synthesis, I/O buffers are inserted.  Every
//!   top-level port must then be given a `PACKAGE_PIN` and `IOSTANDARD` in
//!   the XDC (see the commented ZedBoard example there), and the Zynq-7020
//!   has far fewer user I/O than a typical accelerator block has ports, so
//!   this mode is only for designs whose top really is the chip top.
//!
//! Both modes run `opt_design`, `place_design`, `route_design` and write
//! into `<out>/vivado/build_<mode>/`: `post_synth_utilization.rpt`,
//! `utilization.rpt`, `utilization_hier.rpt`, `timing_summary.rpt`,
//! `timing_paths.rpt` (`report_timing -max_paths 10`), `post_synth.dcp` and
//! `post_route.dcp`.  The script prints the worst setup slack at the end.
//!
//! # Yosys report
//!
//! See [`run_yosys`] for the exact command sequence, [`Resources`] for what
//! each number means, and [`Resources::logic_depth`] for how the depth is
//! computed.  The Yosys numbers are an *estimate* made from Yosys's own
//! mapping; they are not Vivado's post-implementation utilisation.

use std::fmt;

use serde::{Deserialize, Serialize};

mod cells;
mod depth;
pub mod package;
mod scripts;
mod yosys;

pub use scripts::{filelist, output_files, vivado_tcl, write_outputs, xdc, xdc_path};
pub use yosys::{
    rtl_sha256, run_yosys, run_yosys_with, yosys_available, yosys_program, yosys_script, Resources,
    SYNTH_FLAGS_TEMPLATE,
};

/// The RTL of one generated design plus what the tool flows need to know
/// about it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RtlSet {
    /// Top module name.
    pub top: String,
    /// Relative file names (e.g. `"fast_vga_top.v"`), in the order they must
    /// be read.  `.sv` files are read as SystemVerilog, all others as
    /// Verilog-2005.
    pub files: Vec<String>,
    /// Clock input port of the top module (e.g. `"aclk"`).
    pub clock_port: String,
    /// Target clock frequency in MHz.
    pub clock_mhz: f64,
    /// Xilinx part, e.g. `"xc7z020clg484-1"`.
    pub part: String,
    /// Generator name and version, e.g. `"slamhdl 0.1.0"`.
    pub generator: String,
    /// Name of the hardware config the RTL was generated from.
    pub config_name: String,
    /// Hash of that config.
    pub config_hash: String,
}

impl RtlSet {
    /// Checks that the set can be turned into scripts safely: non-empty
    /// identifiers, a positive finite clock, and file names that are
    /// relative, free of `..`, whitespace, quotes and TCL/Yosys special
    /// characters.  [`run_yosys`] calls this; the script generators do not
    /// (they are infallible), so call it before writing scripts from
    /// untrusted input.
    pub fn validate(&self) -> Result<(), FlowError> {
        let bad = |msg: String| Err(FlowError::InvalidRtlSet(msg));
        for (what, v) in [
            ("top", &self.top),
            ("clock_port", &self.clock_port),
            ("part", &self.part),
        ] {
            if !is_identifier(v) {
                return bad(format!("{what} `{v}` is not a plain identifier"));
            }
        }
        if !(self.clock_mhz.is_finite() && self.clock_mhz > 0.0) {
            return bad(format!(
                "clock_mhz {} is not a positive number",
                self.clock_mhz
            ));
        }
        if self.files.is_empty() {
            return bad("no RTL files".to_string());
        }
        for f in &self.files {
            if f.is_empty()
                || f.starts_with('/')
                || f.starts_with('\\')
                || f.contains(':')
                || f.split(['/', '\\']).any(|c| c == ".." || c.is_empty())
            {
                return bad(format!(
                    "RTL file `{f}` must be a relative path below the output directory"
                ));
            }
            if let Some(c) = f
                .chars()
                .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/' | '+')))
            {
                return bad(format!(
                    "RTL file `{f}` contains unsupported character {c:?}"
                ));
            }
        }
        for (what, v) in [
            ("generator", &self.generator),
            ("config_name", &self.config_name),
            ("config_hash", &self.config_hash),
        ] {
            if v.contains(['\n', '\r']) {
                return bad(format!("{what} must be a single line"));
            }
        }
        Ok(())
    }
}

/// `[A-Za-z_][A-Za-z0-9_-]*` (the `-` is for part names).
fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// Errors from the Yosys flow.
#[derive(Debug, thiserror::Error)]
pub enum FlowError {
    /// The Yosys executable could not be started.
    #[error("yosys not found (tried `{program}`): install it with scripts/setup, or point SLAMHDL_YOSYS at the binary")]
    YosysNotFound { program: String },
    /// Yosys ran but exited unsuccessfully.
    #[error("yosys failed ({status}); last lines of its log:\n{log_tail}")]
    YosysFailed { status: String, log_tail: String },
    /// A Yosys output file could not be understood.
    #[error("could not parse yosys output ({what}): {detail}")]
    Parse { what: String, detail: String },
    /// The design contains latches (after synthesis: LDCE/LDPE cells).
    #[error("design `{top}` contains {count} latch cell(s), which slamhdl RTL must never infer; latched signals: {}", signals.join(", "))]
    Latches {
        top: String,
        count: u32,
        signals: Vec<String>,
    },
    /// A combinational loop was found while computing the logic depth.
    #[error("combinational loop in `{top}` through: {}", nets.join(", "))]
    CombinationalLoop { top: String, nets: Vec<String> },
    /// The [`RtlSet`] is not usable (see [`RtlSet::validate`]).
    #[error("invalid RtlSet: {0}")]
    InvalidRtlSet(String),
    /// File-system error around the Yosys run.
    #[error("{context}: {source}")]
    Io {
        context: String,
        #[source]
        source: std::io::Error,
    },
}

impl FlowError {
    pub(crate) fn io(context: impl fmt::Display, source: std::io::Error) -> Self {
        FlowError::Io {
            context: context.to_string(),
            source,
        }
    }
}
