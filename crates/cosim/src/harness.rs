//! Generation of the Verilator C++ harnesses and of the Makefile that
//! builds and runs them without Rust.
//!
//! Everything here is a pure function of the spec: the same spec gives the
//! same bytes (the build cache relies on it).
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
//! [`crate::vectors::format_got_stream`]).  A stream with neither file is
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

use crate::spec::{verilator_type, CycleSpec, ScalarPort, StreamPort, TbSpec};

/// Name of the generated C++ file in a build directory.
pub const HARNESS_CPP: &str = "harness.cpp";
/// Name of the generated Makefile in a build directory.
pub const MAKEFILE: &str = "Makefile";

/// Verilator flags of every build, besides `--top-module TOP`, `--Mdir`,
/// `-o` and the file names.  No warning is waived.
pub const VERILATOR_FLAGS: &[&str] = &["--cc", "--exe", "--trace-fst", "+1364-2005ext+v", "--x-assign", "0", "--x-initial", "0"];

/// Arguments of the `make` that compiles the Verilated model and the
/// harness (`make -C obj_dir -f V<top>.mk ...`): two jobs, and `-O1` instead
/// of Verilator's default `-Os` (see the crate documentation for the
/// measurements).
pub const MODEL_MAKE_FLAGS: &[&str] =
    &["-j", "2", "OPT_FAST=-O1", "OPT_SLOW=-O1", "OPT_GLOBAL=-O1"];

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
    out.push('\n');
    preamble(&mut out, &spec.top);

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

    out.push_str("}  // namespace\n\n");
    out.push_str(STREAM_CPP);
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
    preamble(&mut out, &spec.top);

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
    out.push_str(CYCLE_CPP);
    out
}

/// A Makefile that builds `cpp_name` against the RTL in `rtl_dir_rel`
/// (relative to the Makefile's directory, overridable with `RTL_DIR=` or
/// `RTL_FILES=`) and runs it:
///
/// ```text
/// make RTL_DIR=rtl VECTORS=vectors SEED=7 IDLE=0.3 STALL=0.3 [FST=wave.fst]
/// ```
///
/// `make build` only builds (`obj_dir/V<top>`), `make clean` removes
/// `obj_dir`.  The build is `verilator` (C++ generation) followed by the
/// compile of the model and the harness with `make -C obj_dir -f V<top>.mk`;
/// with `RUNTIME_DIR=<dir>` precompiled Verilator runtime objects
/// (`verilated*.o`) are copied into `obj_dir` in between, so only the
/// design-specific code is compiled.  [`crate::verilator::build`] runs
/// exactly this Makefile.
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
    m.push_str("#   make RTL_DIR=<dir with *.v> VECTORS=<vector dir> SEED=1 [IDLE=0.3] [STALL=0.3] [FST=wave.fst] [CAPTURE=1]\n");
    m.push_str(
        "# (the stream harness uses SEED/IDLE/STALL/MAX_CYCLES/CAPTURE, the cycle harness ignores them).\n",
    );
    m.push_str("# `make build` only builds $(OBJ_DIR)/V$(TOP); `make clean` removes $(OBJ_DIR).\n");
    m.push_str("# RUNTIME_DIR=<dir> reuses precompiled Verilator runtime objects (verilated*.o) from <dir>.\n\n");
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
    let _ = writeln!(
        m,
        "VERILATOR_FLAGS  := {} --top-module $(TOP)",
        VERILATOR_FLAGS.join(" ")
    );
    let _ = writeln!(m, "MODEL_MAKE_FLAGS := {}", MODEL_MAKE_FLAGS.join(" "));
    m.push_str("EXE          := $(OBJ_DIR)/V$(TOP)\n");
    m.push_str("RUNTIME_OBJS  = $(wildcard $(RUNTIME_DIR)/verilated*.o)\n\n");
    m.push_str(".PHONY: all build run clean\n\n");
    m.push_str("all: run\n\n");
    m.push_str("build: $(EXE)\n\n");
    m.push_str("$(EXE): $(HARNESS) $(RTL_FILES)\n");
    m.push_str(
        "\t$(VERILATOR) $(VERILATOR_FLAGS) --Mdir $(OBJ_DIR) -o V$(TOP) $(HARNESS) $(RTL_FILES)\n",
    );
    m.push_str("\t$(if $(RUNTIME_DIR),$(if $(RUNTIME_OBJS),cp -f $(RUNTIME_OBJS) $(OBJ_DIR)/))\n");
    m.push_str("\t$(MAKE) -C $(OBJ_DIR) -f V$(TOP).mk $(MODEL_MAKE_FLAGS) V$(TOP)\n\n");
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

fn preamble(out: &mut String, top: &str) {
    out.push_str(CPP_INCLUDES);
    let _ = writeln!(out, "#include \"V{top}.h\"\n");
    out.push_str("namespace {\n\n");
    let _ = writeln!(out, "typedef V{top} Top;\n");
    out.push_str(COMMON_CPP);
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

const CPP_INCLUDES: &str = r#"#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "verilated.h"
#include "verilated_fst_c.h"
"#;

/// Runtime shared by both harnesses (inside the anonymous namespace, after
/// `typedef V<top> Top;`).
const COMMON_CPP: &str = r#"// ---- Values up to 128 bits: four little-endian 32-bit words ----

struct Val {
    uint32_t w[4];
};

inline Val val_zero() {
    Val v;
    v.w[0] = v.w[1] = v.w[2] = v.w[3] = 0;
    return v;
}

inline bool val_eq(const Val& a, const Val& b) {
    return a.w[0] == b.w[0] && a.w[1] == b.w[1] && a.w[2] == b.w[2] && a.w[3] == b.w[3];
}

inline void val_mask(Val& v, unsigned width) {
    for (unsigned i = 0; i < 4; ++i) {
        unsigned lo = 32 * i;
        if (width <= lo) {
            v.w[i] = 0;
        } else if (width < lo + 32) {
            v.w[i] &= (1u << (width - lo)) - 1u;
        }
    }
}

inline Val val_bit(bool b) {
    Val v = val_zero();
    v.w[0] = b ? 1u : 0u;
    return v;
}

// Lowercase hex without leading zeros ("0" for zero), like Rust's {:x}.
inline std::string val_hex(const Val& v) {
    static const char digits[] = "0123456789abcdef";
    std::string s;
    for (int nib = 31; nib >= 0; --nib) {
        unsigned d = (v.w[nib / 8] >> (4 * (nib % 8))) & 0xfu;
        if (d != 0 || !s.empty() || nib == 0) {
            s.push_back(digits[d]);
        }
    }
    return s;
}

inline bool parse_hex(const std::string& s, unsigned width, Val& out) {
    if (s.empty()) {
        return false;
    }
    size_t start = 0;
    while (start + 1 < s.size() && s[start] == '0') {
        ++start;
    }
    size_t n = s.size() - start;
    if (n > 32) {
        return false;
    }
    Val v = val_zero();
    for (size_t k = 0; k < n; ++k) {
        char c = s[s.size() - 1 - k];
        unsigned d;
        if (c >= '0' && c <= '9') {
            d = static_cast<unsigned>(c - '0');
        } else if (c >= 'a' && c <= 'f') {
            d = static_cast<unsigned>(c - 'a' + 10);
        } else if (c >= 'A' && c <= 'F') {
            d = static_cast<unsigned>(c - 'A' + 10);
        } else {
            return false;
        }
        v.w[k / 8] |= d << (4 * (k % 8));
    }
    Val m = v;
    val_mask(m, width);
    if (!val_eq(m, v)) {
        return false;  // wider than the port
    }
    out = v;
    return true;
}

// ---- Errors, vector files ----

[[noreturn]] void die(const std::string& msg) {
    std::fflush(stdout);
    std::fprintf(stderr, "ERROR %s\n", msg.c_str());
    std::exit(2);
}

struct Line {
    size_t number;
    std::vector<std::string> fields;
};

// Non-empty, non-comment lines of a vector file, split at whitespace.
// A line "-" stands for a row with no fields.
std::vector<Line> read_lines(const std::string& path) {
    std::ifstream in(path.c_str());
    if (!in) {
        die("cannot open vector file " + path);
    }
    std::vector<Line> lines;
    std::string text;
    size_t number = 0;
    while (std::getline(in, text)) {
        ++number;
        size_t p = text.find_first_not_of(" \t\r");
        if (p == std::string::npos || text[p] == '#') {
            continue;
        }
        Line l;
        l.number = number;
        std::istringstream fs(text);
        std::string f;
        while (fs >> f) {
            l.fields.push_back(f);
        }
        if (l.fields.size() == 1 && l.fields[0] == "-") {
            l.fields.clear();
        }
        lines.push_back(l);
    }
    return lines;
}

std::string where(const std::string& path, const Line& l) {
    return path + ":" + std::to_string(l.number) + ": ";
}

void expect_fields(const std::string& path, const Line& l, size_t n) {
    if (l.fields.size() != n) {
        die(where(path, l) + std::to_string(l.fields.size()) + " fields, expected " + std::to_string(n));
    }
}

Val field_value(const std::string& path, const Line& l, size_t i, unsigned width, const std::string& what) {
    Val v;
    if (!parse_hex(l.fields[i], width, v)) {
        die(where(path, l) + "field " + what + ": '" + l.fields[i] + "' is not a hex value of " +
            std::to_string(width) + " bit(s)");
    }
    return v;
}

bool field_bit(const std::string& path, const Line& l, size_t i, const std::string& what) {
    return field_value(path, l, i, 1, what).w[0] != 0;
}

// ---- Deterministic PRNG: splitmix64 ----

class Rng {
  public:
    explicit Rng(uint64_t seed) : s_(seed) {}
    // An independent generator per (seed, lane).
    static Rng lane(uint64_t seed, uint64_t lane) {
        Rng r(seed ^ (0xd1b54a32d192ed03ULL * (lane + 1)));
        r.next();
        return r;
    }
    uint64_t next() {
        uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }
    // Uniform in [0, 1) with 53 bits.
    double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
    // True with probability p; p == 0 is never true.
    bool chance(double p) { return uniform() < p; }

  private:
    uint64_t s_;
};

// ---- Command line ----

struct Options {
    std::string vectors;
    uint64_t seed = 1;
    double idle = 0.0;
    double stall = 0.0;
    std::string fst;
    uint64_t max_cycles = 1000000;
    uint64_t reset_cycles = 2;
    bool capture = false;
};

bool parse_u64(const char* s, uint64_t& out) {
    if (s[0] < '0' || s[0] > '9') {
        return false;
    }
    char* end = nullptr;
    errno = 0;
    unsigned long long v = std::strtoull(s, &end, 10);
    if (errno != 0 || *end != '\0') {
        return false;
    }
    out = static_cast<uint64_t>(v);
    return true;
}

bool parse_prob(const char* s, double& out) {
    char* end = nullptr;
    errno = 0;
    double v = std::strtod(s, &end);
    if (errno != 0 || end == s || *end != '\0' || !(v >= 0.0 && v < 1.0)) {
        return false;
    }
    out = v;
    return true;
}

const char* USAGE =
    "usage: harness --vectors DIR [--seed N] [--idle P] [--stall Q] [--fst FILE]\n"
    "               [--max-cycles N] [--reset-cycles K] [--capture]\n"
    "  P, Q: probabilities in [0, 1) of an idle input cycle / a low tready cycle\n"
    "  --capture: (stream bench) also write got_<prefix>.txt for compared output\n"
    "             streams and got_status.txt into DIR\n";

Options parse_options(int argc, char** argv) {
    Options o;
    bool have_vectors = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::printf("%s", USAGE);
            std::exit(0);
        }
        if (a == "--capture") {
            o.capture = true;
            continue;
        }
        if (i + 1 >= argc) {
            die("option " + a + " needs a value\n" + USAGE);
        }
        const char* v = argv[++i];
        bool ok = true;
        if (a == "--vectors") {
            o.vectors = v;
            have_vectors = true;
        } else if (a == "--seed") {
            ok = parse_u64(v, o.seed);
        } else if (a == "--idle") {
            ok = parse_prob(v, o.idle);
        } else if (a == "--stall") {
            ok = parse_prob(v, o.stall);
        } else if (a == "--fst") {
            o.fst = v;
        } else if (a == "--max-cycles") {
            ok = parse_u64(v, o.max_cycles);
        } else if (a == "--reset-cycles") {
            ok = parse_u64(v, o.reset_cycles);
        } else {
            die("unknown option " + a + "\n" + USAGE);
        }
        if (!ok) {
            die("bad value '" + std::string(v) + "' for " + a);
        }
    }
    if (!have_vectors) {
        die(std::string("--vectors DIR is required\n") + USAGE);
    }
    return o;
}

// ---- Port tables (filled in per spec below) ----

struct ScalarIn {
    const char* name;
    unsigned width;
    void (*set)(Top*, const Val&);
};

struct ScalarOut {
    const char* name;
    unsigned width;
    Val (*get)(Top*);
};

struct InStreamDesc {
    const char* prefix;
    unsigned width;
    bool has_user;
    bool has_last;
    void (*set_data)(Top*, const Val&);
    void (*set_valid)(Top*, bool);
    void (*set_user)(Top*, bool);
    void (*set_last)(Top*, bool);
    bool (*get_ready)(Top*);
};

struct OutStreamDesc {
    const char* prefix;
    unsigned width;
    bool has_user;
    bool has_last;
    Val (*get_data)(Top*);
    bool (*get_valid)(Top*);
    bool (*get_user)(Top*);
    bool (*get_last)(Top*);
    void (*set_ready)(Top*, bool);
};

// ---- Simulation plumbing ----

// Defined per spec below.
void set_clock(Top* t, bool b);
void set_reset_n(Top* t, bool b);

// One model instance, optionally traced.  Time advances 5 units per half
// cycle; the clock is low at 10*k and high at 10*k + 5.
class Sim {
  public:
    explicit Sim(const char* fst) : ctx_(new VerilatedContext) {
        ctx_->traceEverOn(fst != nullptr);
        top_.reset(new Top(ctx_.get(), "TOP"));
        if (fst != nullptr) {
            tfp_.reset(new VerilatedFstC);
            top_->trace(tfp_.get(), 99);
            tfp_->open(fst);
        }
    }
    ~Sim() {
        if (tfp_) {
            tfp_->close();
        }
        top_->final();
    }
    Top* top() { return top_.get(); }
    bool tracing() const { return tfp_ != nullptr; }
    void half(bool clk) {
        set_clock(top_.get(), clk);
        ctx_->time(now_);
        top_->eval();
        if (tfp_) {
            tfp_->dump(now_);
        }
        now_ += 5;
        if (ctx_->gotFinish()) {
            die("the DUT called $finish");
        }
    }

  private:
    std::unique_ptr<VerilatedContext> ctx_;
    std::unique_ptr<Top> top_;
    std::unique_ptr<VerilatedFstC> tfp_;
    uint64_t now_ = 0;
};

struct Failure {
    bool failed = false;
    uint64_t cycle = 0;
    std::string line;
};

void fail_at(Failure& f, uint64_t cycle, const std::string& line) {
    if (!f.failed) {
        f.failed = true;
        f.cycle = cycle;
        f.line = line;
    }
}

"#;

const STREAM_CPP: &str = r#"// ---- Stream bench ----

namespace {

struct InBeat {
    Val data;
    bool user;
    bool last;
    std::vector<Val> side;
};

struct OutBeat {
    Val data;
    bool user;
    bool last;
};

struct Vectors {
    std::vector<std::vector<InBeat>> in;
    // Output stream j is compared with out[j] (from out_<prefix>.txt) when
    // compare[j], else its first target[j] beats (count_<prefix>.txt) are
    // captured; either way the run waits for target[j] beats.
    std::vector<std::vector<OutBeat>> out;
    std::vector<bool> compare;
    std::vector<uint64_t> target;
    // status.txt exists: the status ports' final values are compared.
    bool check_status = false;
    std::vector<Val> status;
};

bool file_exists(const std::string& path) {
    std::ifstream f(path.c_str());
    return f.good();
}

uint64_t read_count(const std::string& path) {
    const std::vector<Line> lines = read_lines(path);
    if (lines.size() != 1 || lines[0].fields.size() != 1) {
        die(path + ": expected one decimal number (how many beats to capture)");
    }
    uint64_t n = 0;
    if (!parse_u64(lines[0].fields[0].c_str(), n)) {
        die(where(path, lines[0]) + "'" + lines[0].fields[0] + "' is not a decimal number of beats");
    }
    return n;
}

Vectors load_vectors(const std::string& dir) {
    Vectors v;
    const std::vector<InStreamDesc>& ins = in_streams();
    const std::vector<OutStreamDesc>& outs = out_streams();
    const std::vector<ScalarIn>& side = sideband_ports();
    const std::vector<ScalarOut>& stat = status_ports();
    for (size_t i = 0; i < ins.size(); ++i) {
        const InStreamDesc& d = ins[i];
        const std::string path = dir + "/in_" + d.prefix + ".txt";
        const size_t nside = i == 0 ? side.size() : 0;
        std::vector<InBeat> beats;
        for (const Line& l : read_lines(path)) {
            expect_fields(path, l, 1 + (d.has_user ? 1 : 0) + (d.has_last ? 1 : 0) + nside);
            InBeat b;
            size_t k = 0;
            b.data = field_value(path, l, k++, d.width, "tdata");
            b.user = d.has_user ? field_bit(path, l, k++, "tuser") : false;
            b.last = d.has_last ? field_bit(path, l, k++, "tlast") : false;
            for (size_t s = 0; s < nside; ++s) {
                b.side.push_back(field_value(path, l, k++, side[s].width, side[s].name));
            }
            beats.push_back(b);
        }
        v.in.push_back(beats);
    }
    for (size_t i = 0; i < outs.size(); ++i) {
        const OutStreamDesc& d = outs[i];
        const std::string path = dir + "/out_" + d.prefix + ".txt";
        std::vector<OutBeat> beats;
        if (!file_exists(path)) {
            const std::string count_path = dir + "/count_" + d.prefix + ".txt";
            if (!file_exists(count_path)) {
                die("output stream " + std::string(d.prefix) + ": neither " + path + " (expected beats) nor " +
                    count_path + " (number of beats to capture) exists");
            }
            v.out.push_back(beats);
            v.compare.push_back(false);
            v.target.push_back(read_count(count_path));
            continue;
        }
        for (const Line& l : read_lines(path)) {
            expect_fields(path, l, 1 + (d.has_user ? 1 : 0) + (d.has_last ? 1 : 0));
            OutBeat b;
            size_t k = 0;
            b.data = field_value(path, l, k++, d.width, "tdata");
            b.user = d.has_user ? field_bit(path, l, k++, "tuser") : false;
            b.last = d.has_last ? field_bit(path, l, k++, "tlast") : false;
            beats.push_back(b);
        }
        v.target.push_back(beats.size());
        v.compare.push_back(true);
        v.out.push_back(beats);
    }
    if (!stat.empty() && file_exists(dir + "/status.txt")) {
        const std::string path = dir + "/status.txt";
        v.check_status = true;
        std::vector<bool> seen(stat.size(), false);
        v.status.assign(stat.size(), val_zero());
        for (const Line& l : read_lines(path)) {
            expect_fields(path, l, 2);
            size_t k = 0;
            while (k < stat.size() && l.fields[0] != stat[k].name) {
                ++k;
            }
            if (k == stat.size()) {
                die(where(path, l) + "unknown status port " + l.fields[0]);
            }
            if (seen[k]) {
                die(where(path, l) + "status port " + l.fields[0] + " given twice");
            }
            seen[k] = true;
            v.status[k] = field_value(path, l, 1, stat[k].width, l.fields[0]);
        }
        for (size_t k = 0; k < stat.size(); ++k) {
            if (!seen[k]) {
                die(path + ": no expected value for status port " + stat[k].name);
            }
        }
    }
    return v;
}

struct Summary {
    uint64_t cycles = 0;
    bool have_first_in = false;
    uint64_t first_in = 0;
    bool have_last_out = false;
    uint64_t last_out = 0;
    uint64_t in_beats = 0;
    uint64_t out_beats = 0;
    // Captured beats per output stream (counted streams, and with --capture
    // compared ones up to and including the first mismatching beat), and the
    // status ports' values when the run stopped.
    std::vector<std::vector<OutBeat>> got;
    std::vector<Val> status;
};

std::string stream_fail(const char* kind, const char* prefix, uint64_t beat, uint64_t cycle, const char* field,
                        const std::string& expected, const std::string& got, uint64_t seed) {
    std::ostringstream s;
    s << kind << " stream=" << prefix << " beat=" << beat << " cycle=" << cycle << " field=" << field
      << " expected=" << expected << " got=" << got << " seed=" << seed;
    return s.str();
}

// Runs the bench once.  Untraced (fst == nullptr) it stops at the first
// failure; traced it goes on until 16 cycles past it.
void simulate(const Options& o, const Vectors& vec, const char* fst, Failure& fail, Summary& sum) {
    const std::vector<InStreamDesc>& ins = in_streams();
    const std::vector<OutStreamDesc>& outs = out_streams();
    const std::vector<ScalarIn>& side = sideband_ports();
    const std::vector<ScalarOut>& stat = status_ports();
    fail = Failure();
    sum = Summary();
    sum.got.assign(outs.size(), std::vector<OutBeat>());

    Sim sim(fst);
    Top* t = sim.top();

    // Reset: everything the bench drives is 0.
    for (const InStreamDesc& d : ins) {
        d.set_data(t, val_zero());
        d.set_valid(t, false);
        if (d.set_user) d.set_user(t, false);
        if (d.set_last) d.set_last(t, false);
    }
    for (const ScalarIn& s : side) {
        s.set(t, val_zero());
    }
    for (const OutStreamDesc& d : outs) {
        d.set_ready(t, false);
    }
    set_reset_n(t, false);
    for (uint64_t k = 0; k < o.reset_cycles; ++k) {
        sim.half(false);
        sim.half(true);
    }
    set_reset_n(t, true);

    struct InState {
        size_t next;
        bool valid;
        bool fire;
    };
    struct OutState {
        size_t got;
        bool ready;
        bool fire;
        bool pending;  // tvalid was high without a handshake in the previous cycle
        OutBeat beat;  // what the DUT presented in this (or the previous) cycle
    };
    std::vector<InState> ist(ins.size(), InState{0, false, false});
    std::vector<OutState> ost(outs.size(), OutState{0, true, false, false, OutBeat{val_zero(), false, false}});
    std::vector<Rng> irng;
    std::vector<Rng> orng;
    for (size_t i = 0; i < ins.size(); ++i) {
        irng.push_back(Rng::lane(o.seed, i));
    }
    for (size_t j = 0; j < outs.size(); ++j) {
        orng.push_back(Rng::lane(o.seed, 0x10000 + j));
    }

    bool done = false;
    uint64_t done_at = 0;
    for (uint64_t c = 0;; ++c) {
        if (fail.failed && (!sim.tracing() || c > fail.cycle + 16)) {
            break;
        }
        // 1. What the bench drives in this cycle.
        for (size_t i = 0; i < ins.size(); ++i) {
            InState& s = ist[i];
            const InStreamDesc& d = ins[i];
            if (!s.valid && s.next < vec.in[i].size() && !irng[i].chance(o.idle)) {
                const InBeat& b = vec.in[i][s.next];
                s.valid = true;
                d.set_data(t, b.data);
                if (d.set_user) d.set_user(t, b.user);
                if (d.set_last) d.set_last(t, b.last);
                if (i == 0) {
                    for (size_t k = 0; k < side.size(); ++k) {
                        side[k].set(t, b.side[k]);
                    }
                }
            }
            d.set_valid(t, s.valid);
        }
        for (size_t j = 0; j < outs.size(); ++j) {
            ost[j].ready = !orng[j].chance(o.stall);
            outs[j].set_ready(t, ost[j].ready);
        }
        sim.half(false);

        // 2. Sample the handshakes and the DUT's masters before the edge.
        for (size_t i = 0; i < ins.size(); ++i) {
            ist[i].fire = ist[i].valid && ins[i].get_ready(t);
        }
        for (size_t j = 0; j < outs.size(); ++j) {
            const OutStreamDesc& d = outs[j];
            OutState& s = ost[j];
            const bool valid = d.get_valid(t);
            OutBeat b;
            b.data = d.get_data(t);
            b.user = d.has_user ? d.get_user(t) : false;
            b.last = d.has_last ? d.get_last(t) : false;
            if (s.pending) {
                // AXI4-Stream: a presented beat must not change or vanish
                // before its handshake.
                if (!valid) {
                    fail_at(fail, c, stream_fail("PROTOCOL", d.prefix, s.got, c, "tvalid", "1", "0", o.seed));
                } else if (!val_eq(b.data, s.beat.data)) {
                    fail_at(fail, c, stream_fail("PROTOCOL", d.prefix, s.got, c, "tdata", val_hex(s.beat.data),
                                                 val_hex(b.data), o.seed));
                } else if (b.user != s.beat.user) {
                    fail_at(fail, c, stream_fail("PROTOCOL", d.prefix, s.got, c, "tuser", val_hex(val_bit(s.beat.user)),
                                                 val_hex(val_bit(b.user)), o.seed));
                } else if (b.last != s.beat.last) {
                    fail_at(fail, c, stream_fail("PROTOCOL", d.prefix, s.got, c, "tlast", val_hex(val_bit(s.beat.last)),
                                                 val_hex(val_bit(b.last)), o.seed));
                }
            }
            s.fire = valid && s.ready;
            s.pending = valid && !s.ready;
            s.beat = b;
        }
        sim.half(true);

        // 3. Account for the handshakes of this edge.
        for (size_t i = 0; i < ins.size(); ++i) {
            if (ist[i].fire) {
                ist[i].valid = false;
                ist[i].next += 1;
                sum.in_beats += 1;
                if (!sum.have_first_in) {
                    sum.have_first_in = true;
                    sum.first_in = c;
                }
            }
        }
        for (size_t j = 0; j < outs.size(); ++j) {
            OutState& s = ost[j];
            if (!s.fire) {
                continue;
            }
            const OutStreamDesc& d = outs[j];
            const std::vector<OutBeat>& exp = vec.out[j];
            const OutBeat& b = s.beat;
            if (s.got >= vec.target[j]) {
                fail_at(fail, c, stream_fail("MISMATCH", d.prefix, s.got, c, "extra", "none", val_hex(b.data), o.seed));
            } else if (!vec.compare[j]) {
                sum.got[j].push_back(b);
            } else {
                if (o.capture) {
                    sum.got[j].push_back(b);
                }
                const OutBeat& e = exp[s.got];
                if (!val_eq(e.data, b.data)) {
                    fail_at(fail, c, stream_fail("MISMATCH", d.prefix, s.got, c, "tdata", val_hex(e.data),
                                                 val_hex(b.data), o.seed));
                } else if (d.has_user && e.user != b.user) {
                    fail_at(fail, c, stream_fail("MISMATCH", d.prefix, s.got, c, "tuser", val_hex(val_bit(e.user)),
                                                 val_hex(val_bit(b.user)), o.seed));
                } else if (d.has_last && e.last != b.last) {
                    fail_at(fail, c, stream_fail("MISMATCH", d.prefix, s.got, c, "tlast", val_hex(val_bit(e.last)),
                                                 val_hex(val_bit(b.last)), o.seed));
                }
            }
            s.got += 1;
            sum.out_beats += 1;
            sum.have_last_out = true;
            sum.last_out = c;
        }
        if (fail.failed) {
            continue;
        }

        // 4. End of the run.
        if (!done) {
            bool all = true;
            for (size_t i = 0; i < ins.size(); ++i) {
                all = all && ist[i].next == vec.in[i].size();
            }
            for (size_t j = 0; j < outs.size(); ++j) {
                all = all && ost[j].got == vec.target[j];
            }
            if (all) {
                done = true;
                done_at = c;
            }
        }
        if (done && c == done_at + 64) {
            sum.cycles = c + 1;
            for (size_t k = 0; k < stat.size() && vec.check_status && !fail.failed; ++k) {
                const Val got = stat[k].get(t);
                if (!val_eq(got, vec.status[k])) {
                    std::ostringstream s;
                    s << "MISMATCH status=" << stat[k].name << " cycle=" << c << " expected=" << val_hex(vec.status[k])
                      << " got=" << val_hex(got) << " seed=" << o.seed;
                    fail_at(fail, c, s.str());
                }
            }
            if (!fail.failed) {
                break;
            }
            continue;
        }
        if (!done && c + 1 >= o.max_cycles) {
            std::ostringstream s;
            bool found = false;
            for (size_t j = 0; j < outs.size() && !found; ++j) {
                if (ost[j].got < vec.target[j]) {
                    s << "TIMEOUT stream=" << outs[j].prefix << " got=" << ost[j].got << " expected=" << vec.target[j];
                    found = true;
                }
            }
            for (size_t i = 0; i < ins.size() && !found; ++i) {
                if (ist[i].next < vec.in[i].size()) {
                    s << "TIMEOUT stream=" << ins[i].prefix << " got=" << ist[i].next << " expected=" << vec.in[i].size();
                    found = true;
                }
            }
            s << " cycle=" << c << " seed=" << o.seed;
            fail_at(fail, c, s.str());
        }
    }
    // The status ports as the run left them (after the last rising edge).
    for (size_t k = 0; k < stat.size(); ++k) {
        sum.status.push_back(stat[k].get(t));
    }
}

std::string opt_cycle(bool have, uint64_t c) {
    return have ? std::to_string(c) : std::string("none");
}

void write_file(const std::string& path, const std::string& text) {
    std::ofstream f(path.c_str(), std::ios::out | std::ios::binary | std::ios::trunc);
    if (!f) {
        die("cannot write " + path);
    }
    f << text;
    f.close();
    if (!f) {
        die("cannot write " + path);
    }
}

// The got_ files of a run: counted streams always, compared streams and the
// status only with --capture.  Same text as the Rust writers
// (vectors::format_got_stream / format_got_status).
void write_captures(const Options& o, const Vectors& vec, const Summary& sum) {
    const std::vector<OutStreamDesc>& outs = out_streams();
    const std::vector<ScalarOut>& stat = status_ports();
    for (size_t j = 0; j < outs.size(); ++j) {
        if (vec.compare[j] && !o.capture) {
            continue;
        }
        const OutStreamDesc& d = outs[j];
        std::ostringstream s;
        s << '#' << " slamhdl-cosim captured stream " << d.prefix << ": " << sum.got[j].size() << " lines of: tdata["
          << d.width << "]" << (d.has_user ? " tuser" : "") << (d.has_last ? " tlast" : "") << "\n";
        for (const OutBeat& b : sum.got[j]) {
            s << val_hex(b.data);
            if (d.has_user) s << (b.user ? " 1" : " 0");
            if (d.has_last) s << (b.last ? " 1" : " 0");
            s << "\n";
        }
        write_file(o.vectors + "/got_" + d.prefix + ".txt", s.str());
    }
    if (o.capture) {
        std::ostringstream s;
        s << '#' << " slamhdl-cosim captured status: " << stat.size() << " lines of: name value\n";
        for (size_t k = 0; k < stat.size(); ++k) {
            s << stat[k].name << " " << val_hex(sum.status[k]) << "\n";
        }
        write_file(o.vectors + "/got_status.txt", s.str());
    }
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse_options(argc, argv);
    const Vectors vec = load_vectors(o.vectors);
    Failure fail;
    Summary sum;
    simulate(o, vec, nullptr, fail, sum);
    write_captures(o, vec, sum);
    if (!fail.failed) {
        std::printf("PASS cycles=%llu first_in=%s last_out=%s in_beats=%llu out_beats=%llu seed=%llu\n",
                    static_cast<unsigned long long>(sum.cycles), opt_cycle(sum.have_first_in, sum.first_in).c_str(),
                    opt_cycle(sum.have_last_out, sum.last_out).c_str(), static_cast<unsigned long long>(sum.in_beats),
                    static_cast<unsigned long long>(sum.out_beats), static_cast<unsigned long long>(o.seed));
        return 0;
    }
    std::printf("%s\n", fail.line.c_str());
    std::fflush(stdout);
    if (!o.fst.empty()) {
        Failure again;
        Summary sum2;
        simulate(o, vec, o.fst.c_str(), again, sum2);
        if (!again.failed || again.line != fail.line) {
            std::fprintf(stderr, "WARNING the traced re-run diverged: %s\n", again.line.c_str());
        }
        std::printf("FST %s\n", o.fst.c_str());
    }
    return 1;
}
"#;

const CYCLE_CPP: &str = r#"// ---- Cycle bench ----

namespace {

struct Vectors {
    std::vector<std::vector<Val>> in;
    std::vector<std::vector<Val>> exp;
};

std::vector<std::vector<Val>> load_rows(const std::string& path, const std::vector<std::pair<const char*, unsigned>>& ports) {
    std::vector<std::vector<Val>> rows;
    for (const Line& l : read_lines(path)) {
        expect_fields(path, l, ports.size());
        std::vector<Val> row;
        for (size_t k = 0; k < ports.size(); ++k) {
            row.push_back(field_value(path, l, k, ports[k].second, ports[k].first));
        }
        rows.push_back(row);
    }
    return rows;
}

Vectors load_vectors(const std::string& dir) {
    std::vector<std::pair<const char*, unsigned>> in_ports;
    std::vector<std::pair<const char*, unsigned>> out_ports;
    for (const ScalarIn& p : input_ports()) {
        in_ports.push_back(std::make_pair(p.name, p.width));
    }
    for (const ScalarOut& p : output_ports()) {
        out_ports.push_back(std::make_pair(p.name, p.width));
    }
    Vectors v;
    v.in = load_rows(dir + "/inputs.txt", in_ports);
    v.exp = load_rows(dir + "/expected.txt", out_ports);
    if (v.in.size() != v.exp.size()) {
        die(dir + ": inputs.txt has " + std::to_string(v.in.size()) + " rows but expected.txt has " +
            std::to_string(v.exp.size()));
    }
    return v;
}

// Runs the bench once.  Untraced (fst == nullptr) it stops at the first
// mismatch; traced it goes on until 16 cycles past it.
uint64_t simulate(const Options& o, const Vectors& vec, const char* fst, Failure& fail) {
    const std::vector<ScalarIn>& ins = input_ports();
    const std::vector<ScalarOut>& outs = output_ports();
    fail = Failure();
    Sim sim(fst);
    Top* t = sim.top();
    for (const ScalarIn& p : ins) {
        p.set(t, val_zero());
    }
    set_reset_n(t, false);
    for (uint64_t k = 0; k < o.reset_cycles; ++k) {
        sim.half(false);
        sim.half(true);
    }
    set_reset_n(t, true);
    uint64_t c = 0;
    for (; c < vec.in.size(); ++c) {
        if (fail.failed && (!sim.tracing() || c > fail.cycle + 16)) {
            break;
        }
        for (size_t k = 0; k < ins.size(); ++k) {
            ins[k].set(t, vec.in[c][k]);
        }
        sim.half(false);
        for (size_t k = 0; k < outs.size(); ++k) {
            const Val got = outs[k].get(t);
            if (!val_eq(got, vec.exp[c][k])) {
                std::ostringstream s;
                s << "MISMATCH cycle=" << c << " port=" << outs[k].name << " expected=" << val_hex(vec.exp[c][k])
                  << " got=" << val_hex(got);
                fail_at(fail, c, s.str());
                break;
            }
        }
        sim.half(true);
    }
    return c;
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse_options(argc, argv);
    const Vectors vec = load_vectors(o.vectors);
    Failure fail;
    const uint64_t cycles = simulate(o, vec, nullptr, fail);
    if (!fail.failed) {
        std::printf("PASS cycles=%llu\n", static_cast<unsigned long long>(cycles));
        return 0;
    }
    std::printf("%s\n", fail.line.c_str());
    std::fflush(stdout);
    if (!o.fst.empty()) {
        Failure again;
        simulate(o, vec, o.fst.c_str(), again);
        if (!again.failed || again.line != fail.line) {
            std::fprintf(stderr, "WARNING the traced re-run diverged: %s\n", again.line.c_str());
        }
        std::printf("FST %s\n", o.fst.c_str());
    }
    return 1;
}
"#;

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> TbSpec {
        let mut s = TbSpec::new("dut");
        s.in_streams
            .push(StreamPort::new("s_axis_a", 8).with_tuser());
        s.in_streams
            .push(StreamPort::new("s_axis_b", 33).with_tlast());
        s.out_streams
            .push(StreamPort::new("m_axis", 100).with_tuser().with_tlast());
        s.sideband.push(ScalarPort::new("mode", 17));
        s.status.push(ScalarPort::new("count", 64));
        s
    }

    #[test]
    fn stream_harness_is_deterministic_and_typed() {
        let s = spec();
        s.validate().unwrap();
        let a = stream_harness_cpp(&s);
        assert_eq!(a, stream_harness_cpp(&s.clone()));
        assert!(a.starts_with("// Generated by slamhdl-cosim "));
        assert!(a.contains("#include \"Vdut.h\""));
        assert!(a.contains("typedef Vdut Top;"));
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
            "VERILATOR_FLAGS  := --cc --exe --trace-fst +1364-2005ext+v --x-assign 0 --x-initial 0 --top-module $(TOP)\n"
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
