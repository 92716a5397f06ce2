//! Generation of the Verilator C++ harnesses and of the Makefile that
//! builds and runs them without Rust.
//!
//! Everything here is a pure function of the spec: the same spec gives the
//! same bytes (the build cache relies on it).  The C++ itself is real C++ in
//! `crates/cosim/cpp/` (`bench_common.hpp`, which compiles on its own,
//! `verilator_sim.hpp`, `stream_bench.cpp`, `cycle_bench.cpp`), pasted in
//! with `include_str!` around the generated port accessors and tables, so
//! a generated harness is still one self-contained file.
//!
//! # Stream harness (`stream_harness_cpp`)
//!
//! Command line: `--vectors DIR --seed N --idle P --stall Q [--fst FILE]
//! [--max-cycles N] [--reset-cycles K] [--capture]` (defaults: seed 1,
//! P = Q = 0, max-cycles 1000000, reset-cycles 2).
//!
//! One clock cycle of the bench is:
//! 1. the bench sets what it drives (new input beats or idle, tready of
//!    the output streams), the clock goes low and the model is evaluated;
//! 2. handshakes are sampled (`tvalid && tready`) and the DUT outputs are
//!    read;
//! 3. the clock rises (the handshakes happen at this edge).
//!
//! Cycle 0 is the first cycle with reset released; reset is held low for
//! `--reset-cycles` cycles before it.  Each input stream, when it has no
//! beat presented and beats remain, stays idle with probability P per
//! cycle (so the gap before every beat is geometric), else presents the
//! next beat and holds it until the handshake.  Each output stream drives
//! tready low with probability Q per cycle.  Every input and output stream
//! has its own splitmix64 generator derived from the seed ([`HarnessRng`]
//! reproduces it in Rust), so a run is a pure function of (vectors, seed,
//! P, Q).  With P = Q = 0 no random
//! choice ever delays anything.
//!
//! Checks, in order of detection: AXI4-Stream stability of the DUT's
//! masters (once tvalid is high, tvalid/tdata/tuser/tlast must stay until
//! the handshake: `PROTOCOL ...`), every output beat against the expected
//! file (`MISMATCH stream=...`, an unexpected beat is `field=extra`), the
//! end of the run (`TIMEOUT ...` when by `--max-cycles` some output stream
//! has not delivered all its expected beats, or some input stream has not
//! accepted all its beats), 64 more cycles without any extra beat, and
//! finally the status outputs (`MISMATCH status=...`).
//!
//! ## Compared and counted (captured) output streams
//!
//! Each output stream is either *compared* or *counted*.  It is compared
//! when `DIR/out_<prefix>.txt` exists (the beats it must deliver).  Else
//! `DIR/count_<prefix>.txt` must exist, holding one decimal number N: the
//! stream must deliver N beats, which are not compared but *captured* into
//! `DIR/got_<prefix>.txt` (same line format as an `out_` file, with a
//! `# slamhdl-cosim captured stream ...` header; see
//! [`crate::vectors::format_got_stream`]).  A count file holding `script`
//! ([`crate::vectors::UNTIL_SCRIPT`]) captures every beat until the control
//! script has finished, by the end-of-run rule of [`crate::dslsim`]; without
//! a `control.txt` it is a vector error.  A stream with neither file is
//! a vector error (`ERROR output stream <prefix>: neither ... nor ...
//! exists`, exit 2).  `DIR/status.txt` is optional: without it the status
//! outputs are not compared.  With `--capture`, compared streams are
//! captured too (every received beat up to and including the first
//! mismatching one) and `DIR/got_status.txt` gets the status outputs'
//! values when the run stopped (status-file format, `# slamhdl-cosim
//! captured status ...` header).  Captured files hold at most the expected
//! or counted number of beats: a beat beyond it is still `field=extra`.
//! They are written after the (untraced) run, also when it failed, before
//! the result line is printed.  Counting changes neither the end condition
//! nor the result lines.
//!
//! On success it prints `PASS cycles=.. first_in=.. last_out=.. in_beats=..
//! out_beats=.. seed=..` (`first_in`/`last_out` are `none` when there was
//! no such handshake) and exits 0; a failed check prints its line and
//! exits 1; a usage or vector-file error prints `ERROR ...` on stderr and
//! exits 2.  When a check failed and `--fst FILE` was given, the run is
//! repeated from reset with FST tracing on until 16 cycles past the failing
//! cycle, then `FST FILE` is printed.
//!
//! # Cycle harness (`cycle_harness_cpp`)
//!
//! Command line: `--vectors DIR [--fst FILE] [--reset-cycles K]`
//! (`--seed`, `--idle`, `--stall`, `--max-cycles` and `--capture` are accepted and
//! ignored, so that one Makefile fits both harnesses).  Reset is held low
//! for K cycles with all inputs 0, then released; line `c` of `inputs.txt`
//! and `expected.txt` belongs to cycle `c` after the release.  In each
//! cycle the inputs are set, the model evaluated with the clock low, every
//! output compared, and then the clock rises.  Output: `PASS cycles=N` or
//! `MISMATCH cycle=<c> port=<name> expected=<hex> got=<hex>` (+ `FST ...`).

use std::fmt::Write as _;

use crate::spec::{verilator_type, CycleSpec, Harness, ScalarPort, StreamPort, TbSpec};

/// Name of the generated C++ file in a build directory.
pub const HARNESS_CPP: &str = "harness.cpp";
/// Name of the generated Makefile in a build directory.
pub const MAKEFILE: &str = "Makefile";

/// Verilator flags of every build, besides `--top-module TOP`, `--Mdir`,
/// `-o` and the file names.  No warning is waived.  Without trace support:
/// a traced build (`TRACE=1`, [`TRACE_FLAG`] added) takes about twice as long
/// to compile and is made only when a run asks for a waveform.
pub const VERILATOR_FLAGS: &[&str] = &["--cc", "--exe", "+1364-2005ext+v", "--x-assign", "0", "--x-initial", "0"];

/// The Verilator flag of a traced build (the harness's `--fst FILE`).
pub const TRACE_FLAG: &str = "--trace-fst";

/// Arguments of the `make` that compiles the Verilated model and the
/// harness (`make -C obj_dir -f V<top>.mk ...`): two jobs, and `-O1` instead
/// of Verilator's default `-Os` (see the crate documentation for the
/// measurements).
pub const MODEL_MAKE_FLAGS: &[&str] =
    &["-j", "2", "OPT_FAST=-O1", "OPT_SLOW=-O1", "OPT_GLOBAL=-O1"];

/// The optimisation of [`MODEL_MAKE_FLAGS`]' `OPT_FAST` (the Makefile adds
/// the precompiled header to it).
pub const MODEL_OPT: &str = "-O1";

/// The precompiled header (`slamhdl_pch.h`, in `crates/cosim/cpp/`): the
/// headers every harness and every Verilated model includes before its own
/// code.
pub const PCH_HPP: &str = include_str!("../cpp/slamhdl_pch.h");

/// The makefile of the precompiled header `pch` (an absolute path ending in
/// `slamhdl_pch.h`): its target `pch` compiles it to `pch.gch` with the
/// model's compile flags (it is read after `V<top>.mk`, whose variables it
/// uses), through a temporary name, so a reader never sees half a file.
pub fn pch_makefile(pch: &str) -> String {
    format!(
        "# Generated by {}. Do not edit.\n\
.PHONY: pch\n\
pch: {pch}.gch\n\
{pch}.gch: {pch}\n\
\t$(CXX) $(CXXFLAGS) $(CPPFLAGS) $(OPT_FAST) -x c++-header -MF $@.$$$$.d -o $@.$$$$ $< && rm -f $@.$$$$.d && mv -f $@.$$$$ $@\n",
        generator_banner("harness::pch_makefile")
    )
}

pub use crate::bench::{BenchRng as HarnessRng, IN_LANE_BASE, OUT_LANE_BASE};

fn generator_banner(what: &str) -> String {
    format!("slamhdl-cosim {} ({what})", env!("CARGO_PKG_VERSION"))
}

/// The port-table header and the clock and reset setters shared by both
/// harnesses.
fn clock_reset_table(out: &mut String, clock: &str, reset_n: &str) {
    out.push_str("// ---- Port tables ----\n\n");
    let _ = writeln!(out, "void set_clock(Top* t, bool b) {{ set_{clock}(t, b); }}");
    let _ = writeln!(out, "void set_reset_n(Top* t, bool b) {{ set_{reset_n}(t, b); }}\n");
}

/// The generated C++ harness text of either kind of bench.
pub fn harness_cpp(harness: &Harness) -> String {
    match harness {
        Harness::Stream(s) => stream_harness_cpp(s),
        Harness::Cycle(s) => cycle_harness_cpp(s),
    }
}

/// The C++ text of a stream harness for `spec` (which should have been
/// validated with [`TbSpec::validate`]).
pub fn stream_harness_cpp(spec: &TbSpec) -> String {
    let mut out = String::new();
    header(
        &mut out,
        "harness::stream_harness_cpp",
        &spec.top,
        &spec_json(spec),
    );
    let _ = writeln!(
        out,
        "// Spec summary: clock {} (posedge), reset {} (sync, active low)",
        spec.clock, spec.reset_n
    );
    for s in &spec.in_streams {
        let _ = writeln!(out, "//   in_stream  {}: {}", s.prefix, stream_summary(s));
    }
    for s in &spec.out_streams {
        let _ = writeln!(out, "//   out_stream {}: {}", s.prefix, stream_summary(s));
    }
    for p in &spec.sideband {
        let _ = writeln!(
            out,
            "//   sideband   {}: {} bits (with each beat of in_streams[0])",
            p.name, p.width
        );
    }
    for p in &spec.status {
        let _ = writeln!(
            out,
            "//   status     {}: {} bits (checked after the run)",
            p.name, p.width
        );
    }
    for p in &spec.control_in {
        let _ = writeln!(out, "//   control in  {}: {} bits (driven by control.txt)", p.name, p.width);
    }
    for p in &spec.control_out {
        let _ = writeln!(out, "//   control out {}: {} bits (looked at by control.txt)", p.name, p.width);
    }
    for a in &spec.axi {
        let _ = writeln!(out, "//   AXI4 master m_axi_{}_*: {}-bit addresses, {}-bit data (served by the DRAM model)", a.name, a.addr_width, a.data_width);
    }
    out.push('\n');
    if !spec.axi.is_empty() {
        // The DRAM model's C ABI (crates/dram/include/slamhdl_dram.h), linked
        // from the slamhdl-dram library (the Makefile's DRAM_LIB).
        out.push_str("#define SLAMHDL_DRAM 1\n");
        out.push_str(DRAM_H);
        out.push('\n');
    }
    let widest = spec.widest_port();
    preamble(&mut out, &spec.top, widest);

    out.push_str("// ---- Port accessors (Verilator port type by width) ----\n\n");
    let mut acc = Accessors;
    acc.bit_in(&mut out, &spec.clock);
    acc.bit_in(&mut out, &spec.reset_n);
    for s in &spec.in_streams {
        acc.value_in(&mut out, &s.port("tdata"), s.tdata_width);
        acc.bit_in(&mut out, &s.port("tvalid"));
        acc.bit_out(&mut out, &s.port("tready"));
        if s.tuser {
            acc.bit_in(&mut out, &s.port("tuser"));
        }
        if s.tlast {
            acc.bit_in(&mut out, &s.port("tlast"));
        }
    }
    for s in &spec.out_streams {
        acc.value_out(&mut out, &s.port("tdata"), s.tdata_width);
        acc.bit_out(&mut out, &s.port("tvalid"));
        acc.bit_in(&mut out, &s.port("tready"));
        if s.tuser {
            acc.bit_out(&mut out, &s.port("tuser"));
        }
        if s.tlast {
            acc.bit_out(&mut out, &s.port("tlast"));
        }
    }
    for p in &spec.sideband {
        acc.value_in(&mut out, &p.name, p.width);
    }
    for p in &spec.status {
        acc.value_out(&mut out, &p.name, p.width);
    }
    for p in &spec.control_in {
        acc.value_in(&mut out, &p.name, p.width);
    }
    for p in &spec.control_out {
        acc.value_out(&mut out, &p.name, p.width);
    }
    for a in &spec.axi {
        for sig in a.signals() {
            match sig.dir {
                slamhdl_dram::Dir::MasterIn => acc.value_in(&mut out, &sig.name, sig.width),
                slamhdl_dram::Dir::MasterOut => acc.value_out(&mut out, &sig.name, sig.width),
            }
        }
    }

    clock_reset_table(&mut out, &spec.clock, &spec.reset_n);

    out.push_str("const std::vector<InStreamDesc>& in_streams() {\n    static const std::vector<InStreamDesc> v = {\n");
    for s in &spec.in_streams {
        let _ = writeln!(
            out,
            "        {{\"{p}\", {w}u, {u}, {l}, set_{p}_tdata, set_{p}_tvalid, {su}, {sl}, get_{p}_tready}},",
            p = s.prefix,
            w = s.tdata_width,
            u = s.tuser,
            l = s.tlast,
            su = if s.tuser { format!("set_{}_tuser", s.prefix) } else { "nullptr".into() },
            sl = if s.tlast { format!("set_{}_tlast", s.prefix) } else { "nullptr".into() },
        );
    }
    out.push_str("    };\n    return v;\n}\n\n");

    out.push_str("const std::vector<OutStreamDesc>& out_streams() {\n    static const std::vector<OutStreamDesc> v = {\n");
    for s in &spec.out_streams {
        let _ = writeln!(
            out,
            "        {{\"{p}\", {w}u, {u}, {l}, get_{p}_tdata, get_{p}_tvalid, {gu}, {gl}, set_{p}_tready}},",
            p = s.prefix,
            w = s.tdata_width,
            u = s.tuser,
            l = s.tlast,
            gu = if s.tuser { format!("get_{}_tuser", s.prefix) } else { "nullptr".into() },
            gl = if s.tlast { format!("get_{}_tlast", s.prefix) } else { "nullptr".into() },
        );
    }
    out.push_str("    };\n    return v;\n}\n\n");

    scalar_table(
        &mut out,
        "sideband_ports",
        "ScalarIn",
        "set",
        &spec.sideband,
    );
    scalar_table(&mut out, "status_ports", "ScalarOut", "get", &spec.status);
    scalar_table(&mut out, "control_in_ports", "ScalarIn", "set", &spec.control_in);
    scalar_table(&mut out, "control_out_ports", "ScalarOut", "get", &spec.control_out);
    if !spec.axi.is_empty() {
        dram_glue(&mut out, spec);
    }

    out.push_str("}  // namespace\n\n");
    out.push_str(STREAM_BENCH_CPP);
    out
}

/// The C++ text of a per-cycle harness for `spec` (which should have been
/// validated with [`CycleSpec::validate`]).
pub fn cycle_harness_cpp(spec: &CycleSpec) -> String {
    let mut out = String::new();
    header(
        &mut out,
        "harness::cycle_harness_cpp",
        &spec.top,
        &spec_json(spec),
    );
    let _ = writeln!(
        out,
        "// Spec summary: clock {} (posedge), reset {} (sync, active low)",
        spec.clock, spec.reset_n
    );
    for p in &spec.inputs {
        let _ = writeln!(out, "//   input  {}: {} bits", p.name, p.width);
    }
    for p in &spec.outputs {
        let _ = writeln!(out, "//   output {}: {} bits", p.name, p.width);
    }
    out.push('\n');
    let widest = spec.inputs.iter().chain(&spec.outputs).map(|p| p.width).max().unwrap_or(1);
    preamble(&mut out, &spec.top, widest);

    out.push_str("// ---- Port accessors (Verilator port type by width) ----\n\n");
    let mut acc = Accessors;
    acc.bit_in(&mut out, &spec.clock);
    acc.bit_in(&mut out, &spec.reset_n);
    for p in &spec.inputs {
        acc.value_in(&mut out, &p.name, p.width);
    }
    for p in &spec.outputs {
        acc.value_out(&mut out, &p.name, p.width);
    }

    clock_reset_table(&mut out, &spec.clock, &spec.reset_n);
    scalar_table(&mut out, "input_ports", "ScalarIn", "set", &spec.inputs);
    scalar_table(&mut out, "output_ports", "ScalarOut", "get", &spec.outputs);

    out.push_str("}  // namespace\n\n");
    out.push_str(CYCLE_BENCH_CPP);
    out
}

/// `dram_ports()`, `dram_drive()` and `dram_sample()`: the design's AXI4
/// master ports to and from the DRAM model's structs, port by port.
fn dram_glue(out: &mut String, spec: &TbSpec) {
    let n = spec.axi.len();
    let _ = writeln!(out, "// ---- AXI4 master ports <-> the DRAM model ----\n");
    let _ = writeln!(out, "unsigned dram_ports() {{ return {n}u; }}\n");
    out.push_str("// What the model drives (s[p] for port p) onto the design's inputs.\n");
    out.push_str("void dram_drive(Top* t, const slamhdl_dram_slave_out* s) {\n");
    for (p, a) in spec.axi.iter().enumerate() {
        for sig in a.signals().iter().filter(|s| s.dir == slamhdl_dram::Dir::MasterIn) {
            let v = if sig.signal == "rdata" {
                format!("val_from_words(s[{p}].rdata[0], s[{p}].rdata[1])")
            } else {
                format!("val_from_words(s[{p}].{}, 0)", sig.signal)
            };
            let _ = writeln!(out, "    set_{}(t, {v});", sig.name);
        }
    }
    out.push_str("}\n\n");
    out.push_str("// The design's AXI outputs of this cycle (m[p] for port p).\n");
    out.push_str("void dram_sample(Top* t, slamhdl_dram_master_out* m) {\n");
    for (p, a) in spec.axi.iter().enumerate() {
        for sig in a.signals().iter().filter(|s| s.dir == slamhdl_dram::Dir::MasterOut) {
            if sig.signal == "wdata" {
                let _ = writeln!(
                    out,
                    "    {{\n        const Val v = get_{}(t);\n        m[{p}].wdata[0] = val_word64(v, 0);\n        m[{p}].wdata[1] = val_word64(v, 1);\n    }}",
                    sig.name
                );
            } else {
                let _ = writeln!(
                    out,
                    "    m[{p}].{f} = static_cast<decltype(m[{p}].{f})>(val_word64(get_{n}(t), 0));",
                    f = sig.signal,
                    n = sig.name
                );
            }
        }
    }
    out.push_str("}\n\n");
}

/// A Makefile that builds `cpp_name` against the RTL in `rtl_dir_rel`
/// (relative to the Makefile's directory, overridable with `RTL_DIR=` or
/// `RTL_FILES=`) and runs it:
///
/// ```text
/// make RTL_DIR=rtl VECTORS=vectors SEED=7 IDLE=0.3 STALL=0.3 [TRACE=1 FST=wave.fst]
/// ```
///
/// `make build` only builds (`obj_dir/V<top>`), `make clean` removes
/// `obj_dir`.  The build is `verilator` (C++ generation) followed by the
/// compile of the model and the harness with `make -C obj_dir -f V<top>.mk`;
/// with `RUNTIME_DIR=<dir>` precompiled Verilator runtime objects
/// (`verilated*.o`) are copied into `obj_dir` in between, so only the
/// design-specific code is compiled; with `PCH=<dir>/slamhdl_pch.h` the
/// harness and model compiles include that header first, so that the
/// compiler loads its precompiled form (`slamhdl_pch.h.gch`, when it was
/// made with the same flags; else it reads the header) instead of parsing
/// the standard and Verilator headers again; `PCH_MK=<makefile>` first makes
/// that `.gch` with the model's own flags (its target `pch`, see
/// [`pch_makefile`]).  [`crate::verilator::build`] runs exactly this
/// Makefile.
pub fn makefile(top: &str, rtl_dir_rel: &str, cpp_name: &str) -> String {
    let mut m = String::new();
    let _ = writeln!(
        m,
        "# Generated by {}. Do not edit.",
        generator_banner("harness::makefile")
    );
    let _ = writeln!(
        m,
        "# Builds the Verilator co-simulation harness {cpp_name} for Verilog top module {top}"
    );
    m.push_str("# and runs it:\n");
    m.push_str("#   make RTL_DIR=<dir with *.v> VECTORS=<vector dir> SEED=1 [IDLE=0.3] [STALL=0.3] [TRACE=1 FST=wave.fst] [CAPTURE=1]\n");
    m.push_str("# (FST needs a traced build: TRACE=1 builds one, in OBJ_DIR; make clean first when switching.)\n");
    m.push_str(
        "# (the stream harness uses SEED/IDLE/STALL/MAX_CYCLES/CAPTURE, the cycle harness ignores them).\n",
    );
    m.push_str("# `make build` only builds $(OBJ_DIR)/V$(TOP); `make clean` removes $(OBJ_DIR).\n");
    m.push_str("# RUNTIME_DIR=<dir> reuses precompiled Verilator runtime objects (verilated*.o) from <dir>.\n");
    m.push_str("# PCH=<dir>/slamhdl_pch.h includes that header first in every compile (its .gch, when valid, saves\n");
    m.push_str("# parsing the standard and Verilator headers); PCH_MK=<makefile> makes the .gch first (target pch).\n\n");
    let _ = writeln!(m, "TOP          := {top}");
    let _ = writeln!(m, "HARNESS      := {cpp_name}");
    let _ = writeln!(m, "RTL_DIR      ?= {rtl_dir_rel}");
    m.push_str("RTL_FILES    ?= $(sort $(wildcard $(RTL_DIR)/*.v))\n");
    m.push_str("VECTORS      ?= vectors\n");
    m.push_str("SEED         ?= 1\n");
    m.push_str("IDLE         ?= 0\n");
    m.push_str("STALL        ?= 0\n");
    m.push_str("MAX_CYCLES   ?= 1000000\n");
    m.push_str("RESET_CYCLES ?= 2\n");
    m.push_str("FST          ?=\n");
    m.push_str("CAPTURE      ?=\n");
    m.push_str("VERILATOR    ?= verilator\n");
    m.push_str("OBJ_DIR      ?= obj_dir\n");
    m.push_str("RUNTIME_DIR  ?=\n");
    m.push_str("PCH          ?=\n");
    m.push_str("PCH_MK       ?=\n");
    m.push_str("# A design with AXI4 master ports links the DRAM model: DRAM_LIB=<path of libslamhdl_dram.so>\n");
    m.push_str("# (cargo build --release -p slamhdl-dram builds it into target/release/).\n");
    m.push_str("DRAM_LIB     ?=\n");
    m.push_str("TRACE        ?=\n");
    let _ = writeln!(
        m,
        "VERILATOR_FLAGS  := {} $(if $(TRACE),{TRACE_FLAG}) --top-module $(TOP)",
        VERILATOR_FLAGS.join(" ")
    );
    let _ = writeln!(m, "MODEL_MAKE_FLAGS := {}", MODEL_MAKE_FLAGS.join(" "));
    m.push_str("EXE          := $(OBJ_DIR)/V$(TOP)\n");
    m.push_str("RUNTIME_OBJS  = $(wildcard $(RUNTIME_DIR)/verilated*.o)\n\n");
    m.push_str("comma        := ,\n\n");
    m.push_str(".PHONY: all build run clean\n\n");
    m.push_str("all: run\n\n");
    m.push_str("build: $(EXE)\n\n");
    m.push_str("$(EXE): $(HARNESS) $(RTL_FILES)\n");
    m.push_str(
        "\t$(VERILATOR) $(VERILATOR_FLAGS) --Mdir $(OBJ_DIR) -o V$(TOP) $(if $(DRAM_LIB),-LDFLAGS \"$(abspath $(DRAM_LIB)) -Wl$(comma)-rpath$(comma)$(abspath $(dir $(DRAM_LIB)))\") $(HARNESS) $(RTL_FILES)\n",
    );
    m.push_str("\t$(if $(RUNTIME_DIR),$(if $(RUNTIME_OBJS),cp -f $(RUNTIME_OBJS) $(OBJ_DIR)/))\n");
    m.push_str("\t$(if $(PCH_MK),$(MAKE) -C $(OBJ_DIR) -f V$(TOP).mk -f $(abspath $(PCH_MK)) $(MODEL_MAKE_FLAGS) pch)\n");
    let _ = writeln!(
        m,
        "\t$(MAKE) -C $(OBJ_DIR) -f V$(TOP).mk $(MODEL_MAKE_FLAGS) $(if $(PCH),OPT_FAST=\"{MODEL_OPT} -include $(abspath $(PCH))\") V$(TOP)\n"
    );
    m.push_str("run: $(EXE)\n");
    m.push_str("\t$(EXE) --vectors $(VECTORS) --seed $(SEED) --idle $(IDLE) --stall $(STALL) --max-cycles $(MAX_CYCLES) --reset-cycles $(RESET_CYCLES) $(if $(FST),--fst $(FST)) $(if $(CAPTURE),--capture)\n\n");
    m.push_str("clean:\n");
    m.push_str("\trm -rf $(OBJ_DIR)\n");
    m
}

fn spec_json<T: serde::Serialize>(spec: &T) -> String {
    serde_json::to_string(spec).unwrap_or_else(|e| format!("<unserializable: {e}>"))
}

fn stream_summary(s: &StreamPort) -> String {
    let mut v = format!("tdata {} bits", s.tdata_width);
    if s.tuser {
        v.push_str(", tuser");
    }
    if s.tlast {
        v.push_str(", tlast");
    }
    v
}

fn header(out: &mut String, what: &str, top: &str, json: &str) {
    let _ = writeln!(
        out,
        "// Generated by {}. Do not edit.",
        generator_banner(what)
    );
    let _ = writeln!(
        out,
        "// Verilator 5 co-simulation harness for Verilog top module `{top}`."
    );
    out.push_str("// Spec (JSON):\n");
    for l in json.lines() {
        let _ = writeln!(out, "//   {l}");
    }
}

/// `widest`: the widest port of the spec; above 128 bits the harness's
/// `Val` gets `ceil(widest / 32)` words (`SLAMHDL_VAL_WORDS`), else the
/// default four, so a narrow harness is unchanged.
fn preamble(out: &mut String, top: &str, widest: u32) {
    if widest > 128 {
        let _ = writeln!(out, "#define SLAMHDL_VAL_WORDS {}\n", widest.div_ceil(32));
    }
    out.push_str(BENCH_COMMON_HPP);
    let _ = writeln!(out, "\n#define SLAMHDL_TOP V{top}\n#define SLAMHDL_TOP_HEADER \"V{top}.h\"\n");
    out.push_str(VERILATOR_SIM_HPP);
    out.push_str("\nnamespace {\n\n");
}

fn scalar_table(out: &mut String, fname: &str, ty: &str, dir: &str, ports: &[ScalarPort]) {
    let _ = writeln!(
        out,
        "const std::vector<{ty}>& {fname}() {{\n    static const std::vector<{ty}> v = {{"
    );
    for p in ports {
        let _ = writeln!(
            out,
            "        {{\"{n}\", {w}u, {dir}_{n}}},",
            n = p.name,
            w = p.width
        );
    }
    out.push_str("    };\n    return v;\n}\n\n");
}

/// Emits one accessor per port, with a compile-time check that the
/// Verilated model declares the port with the C++ type the spec's width
/// implies.
struct Accessors;

impl Accessors {
    fn type_check(out: &mut String, name: &str, width: u32, dir: &str) {
        let ty = verilator_type(width);
        let _ = writeln!(out, "// {name}: {dir}, {width} bit(s) -> {ty}");
        let _ = writeln!(
            out,
            "static_assert(std::is_same<std::decay<decltype(std::declval<Top&>().{name})>::type, {ty}>::value,\n              \"port {name}: the spec says {width} bit(s), i.e. {ty}; the Verilog port has another width\");"
        );
    }

    fn bit_in(&mut self, out: &mut String, name: &str) {
        Self::type_check(out, name, 1, "input");
        let _ = writeln!(
            out,
            "void set_{name}(Top* t, bool b) {{ t->{name} = b ? 1 : 0; }}\n"
        );
    }

    fn bit_out(&mut self, out: &mut String, name: &str) {
        Self::type_check(out, name, 1, "output");
        let _ = writeln!(
            out,
            "bool get_{name}(Top* t) {{ return (t->{name} & 1) != 0; }}\n"
        );
    }

    fn value_in(&mut self, out: &mut String, name: &str, width: u32) {
        Self::type_check(out, name, width, "input");
        let _ = writeln!(out, "void set_{name}(Top* t, const Val& v) {{");
        match width {
            0..=8 => {
                let _ = writeln!(out, "    t->{name} = static_cast<CData>(v.w[0]);");
            }
            9..=16 => {
                let _ = writeln!(out, "    t->{name} = static_cast<SData>(v.w[0]);");
            }
            17..=32 => {
                let _ = writeln!(out, "    t->{name} = static_cast<IData>(v.w[0]);");
            }
            33..=64 => {
                let _ = writeln!(out, "    t->{name} = static_cast<QData>(v.w[0]) | (static_cast<QData>(v.w[1]) << 32);");
            }
            w => {
                for i in 0..w.div_ceil(32) {
                    let _ = writeln!(out, "    t->{name}[{i}] = v.w[{i}];");
                }
            }
        }
        out.push_str("}\n\n");
    }

    fn value_out(&mut self, out: &mut String, name: &str, width: u32) {
        Self::type_check(out, name, width, "output");
        let _ = writeln!(out, "Val get_{name}(Top* t) {{\n    Val v = val_zero();");
        match width {
            0..=32 => {
                let _ = writeln!(out, "    v.w[0] = static_cast<uint32_t>(t->{name});");
            }
            33..=64 => {
                let _ = writeln!(out, "    v.w[0] = static_cast<uint32_t>(t->{name});");
                let _ = writeln!(out, "    v.w[1] = static_cast<uint32_t>(t->{name} >> 32);");
            }
            w => {
                for i in 0..w.div_ceil(32) {
                    let _ = writeln!(out, "    v.w[{i}] = t->{name}[{i}];");
                }
            }
        }
        // Verilator keeps unused upper bits clean, but mask anyway so a
        // comparison can never see stray bits.
        let _ = writeln!(out, "    val_mask(v, {width}u);\n    return v;\n}}\n");
    }
}

/// The design-independent runtime of both harnesses: values, vector files,
/// the bench's generator, the command line (compiles on its own).
pub const BENCH_COMMON_HPP: &str = include_str!("../cpp/bench_common.hpp");
/// The Verilator model wrapper and the port table types (after
/// `SLAMHDL_TOP` / `SLAMHDL_TOP_HEADER` are defined).
pub const VERILATOR_SIM_HPP: &str = include_str!("../cpp/verilator_sim.hpp");
/// The stream bench (after the port tables).
pub const STREAM_BENCH_CPP: &str = include_str!("../cpp/stream_bench.cpp");
/// The per-cycle bench (after the port tables).
pub const CYCLE_BENCH_CPP: &str = include_str!("../cpp/cycle_bench.cpp");
/// The DRAM model's C header, pasted into harnesses of designs with AXI4
/// master ports.
pub const DRAM_H: &str = include_str!("../../dram/include/slamhdl_dram.h");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_precompiled_header_keeps_the_models_optimisation() {
        // the Makefile replaces OPT_FAST by MODEL_OPT plus the header: the
        // same optimisation, or the .gch would not be used
        assert!(MODEL_MAKE_FLAGS.contains(&format!("OPT_FAST={MODEL_OPT}").as_str()));
        let mk = pch_makefile("/c/slamhdl_pch.h");
        assert!(mk.contains("pch: /c/slamhdl_pch.h.gch\n"), "{mk}");
        assert!(mk.contains("$(OPT_FAST) -x c++-header"), "{mk}");
        let m = makefile("t", "rtl", "h.cpp");
        assert!(m.contains(&format!("OPT_FAST=\"{MODEL_OPT} -include $(abspath $(PCH))\"")), "{m}");
    }

    fn spec() -> TbSpec {
        crate::spec::mixed_spec()
    }

    #[test]
    fn stream_harness_is_deterministic_and_typed() {
        let s = spec();
        s.validate().unwrap();
        let a = stream_harness_cpp(&s);
        assert_eq!(a, stream_harness_cpp(&s.clone()));
        assert!(a.starts_with("// Generated by slamhdl-cosim "));
        assert!(a.contains("#define SLAMHDL_TOP Vdut\n"));
        assert!(a.contains("#define SLAMHDL_TOP_HEADER \"Vdut.h\"\n"));
        assert!(a.contains("typedef SLAMHDL_TOP Top;"));
        for (port, ty) in [
            ("s_axis_a_tdata", "CData"),
            ("s_axis_b_tdata", "QData"),
            ("m_axis_tdata", "VlWide<4>"),
            ("mode", "IData"),
            ("count", "QData"),
            ("m_axis_tready", "CData"),
        ] {
            assert!(
                a.contains(&format!(
                    "std::declval<Top&>().{port})>::type, {ty}>::value"
                )),
                "{port} should be {ty}"
            );
        }
        assert!(a.contains("t->m_axis_tdata[3]"));
        assert!(!a.contains("t->m_axis_tdata[4]"));
        assert!(a.contains("{\"s_axis_a\", 8u, true, false, set_s_axis_a_tdata, set_s_axis_a_tvalid, set_s_axis_a_tuser, nullptr, get_s_axis_a_tready},"));
        assert!(!a.contains('\t'));
    }

    #[test]
    fn cycle_harness_and_makefile() {
        let mut c = CycleSpec::new("alu");
        c.inputs.push(ScalarPort::new("x", 128));
        c.outputs.push(ScalarPort::new("y", 1));
        let t = cycle_harness_cpp(&c);
        assert!(t.contains("std::declval<Top&>().x)>::type, VlWide<4>>::value"));
        assert!(t.contains("int main("));
        let m = makefile("alu", "../rtl", "harness.cpp");
        assert!(m.contains("RTL_DIR      ?= ../rtl\n"));
        assert!(m.contains("TOP          := alu\n"));
        assert!(m.contains(
            "VERILATOR_FLAGS  := --cc --exe +1364-2005ext+v --x-assign 0 --x-initial 0 $(if $(TRACE),--trace-fst) --top-module $(TOP)\n"
        ));
        assert!(!m.contains("Wno"));
        // Recipes are tab-indented.
        assert!(m.contains("\n\t$(VERILATOR) "));
    }

    #[test]
    fn capture_mode_in_harness_and_makefile() {
        let a = stream_harness_cpp(&spec());
        assert!(a.contains("if (a == \"--capture\")"));
        assert!(a.contains("/count_\" + d.prefix + \".txt\""));
        assert!(a.contains("/got_\" + d.prefix + \".txt\""));
        assert!(a.contains("/got_status.txt\""));
        let m = makefile("dut", "rtl", HARNESS_CPP);
        assert!(m.contains("CAPTURE      ?=\n"));
        assert!(m.contains(" $(if $(CAPTURE),--capture)\n"));
    }
}
