//! The Icarus Verilog side of co-simulation: the stream bench of the
//! Verilator harness as a four-state Verilog-2005 testbench, compiled with
//! `iverilog` and run with `vvp`, returning the same [`StreamOutcome`].
//!
//! Icarus starts every register and memory word as X and propagates X and
//! Z through the logic, where Verilator (two-state, `--x-initial 0`) reads
//! them as 0.  Every output beat and status value is compared with `!==`,
//! so an X or Z in any compared bit is a mismatch, and an X or Z on a
//! handshake signal fails the run: a design that passes here does not
//! depend on uninitialised state or on Verilator-specific semantics.
//!
//! ```no_run
//! use std::path::{Path, PathBuf};
//! use slamhdl_cosim::{icarus, spec::*, vectors::*};
//!
//! let mut tb = TbSpec::new("axis_pass");
//! tb.in_streams.push(StreamPort::new("s_axis", 16).with_tuser().with_tlast());
//! tb.out_streams.push(StreamPort::new("m_axis", 16).with_tuser().with_tlast());
//! let beats: Vec<Beat> = (0..8).map(|i| Beat::new(i).with_tlast(i == 7)).collect();
//! let v = StreamVectors { inputs: vec![beats.clone()], expected: vec![beats], status: vec![], ..Default::default() };
//! let rtl = [PathBuf::from("axis_pass.v")];
//! let o = icarus::run_stream(&rtl, &tb, &v, Path::new("/tmp/iv"), 1, 0.3, 0.3, 100_000)?;
//! assert!(o.is_pass(), "{o}");
//! # Ok::<(), slamhdl_cosim::CosimError>(())
//! ```
//!
//! # Files in the bench directory
//!
//! | file                      | written by          | contents                                    |
//! |---------------------------|---------------------|---------------------------------------------|
//! | `icarus_in_<prefix>.hex`  | [`write_hex_files`] | one packed word per input beat              |
//! | `icarus_out_<prefix>.hex` | [`write_hex_files`] | one packed word per expected output beat    |
//! | `icarus_status.hex`       | [`write_hex_files`] | one word per status port, in spec order     |
//! | `in_/out_*.txt, status.txt` | [`write_hex_files`] | the ordinary vector files ([`crate::vectors`]), so the Verilator harness runs on the same directory |
//! | `tb.v`                    | [`compile`]         | [`testbench_v`]                             |
//! | `sim`, `sim.key`          | [`compile`]         | the compiled `vvp` image and its key        |
//! | `iverilog.log`            | [`compile`]         | the compiler's messages                     |
//!
//! The hex files are read with `$readmemh`: `//` comment lines name the
//! fields, then one word per line, `ceil(width / 4)` lowercase hex digits
//! with leading zeros.  A word packs the fields of a beat from bit 0 up,
//! each at the position given by [`in_word_layout`] / [`out_word_layout`]:
//! `tdata` at `[W-1:0]`, then `tuser` (if the stream has it) at bit `W`,
//! then `tlast` (if it has it), then (input stream 0 only) the sideband
//! ports in spec order.  A status word holds the port's value in its low
//! bits (the memory is as wide as the widest status port).  The numbers of
//! beats ([`Counts`]) are constants of the generated testbench, so a new
//! vector length means a new `tb.v` (which `iverilog` compiles in well under
//! a second); [`compile`] reuses `sim` when `tb.v`, the RTL and the compiler
//! are unchanged (key in `sim.key`).
//!
//! # The bench
//!
//! It mirrors the Verilator stream harness ([`crate::harness`]) rule for
//! rule: reset low for 2 cycles with every bench-driven input 0, then per
//! cycle each input stream without a presented beat draws "idle" with
//! probability `idle` and otherwise presents its next beat (tvalid held
//! until the handshake, tdata/tuser/tlast/sideband stable, and left at the
//! last beat's values afterwards), each output stream drives tready low
//! with probability `stall`; output masters are checked for AXI4-Stream
//! stability (`PROTOCOL ...`), every output beat is compared in order
//! (`MISMATCH stream=...`, a beat beyond the expected ones is
//! `field=extra`), the run ends 64 cycles after the last expected beat and
//! the last input handshake (an extra beat in those cycles is a mismatch),
//! then the status outputs are compared (`MISMATCH status=...`);
//! `TIMEOUT ...` after `max_cycles` cycles.  The random draws are the
//! harness's own splitmix64 lanes ([`crate::harness::HarnessRng`]),
//! implemented in Verilog, and a probability `p` becomes the integer
//! threshold `ceil(p * 2^53)` compared with the draw's top 53 bits, which
//! is exactly the harness's `uniform() < p`: for the same vectors, seed,
//! `idle` and `stall` both engines run the same schedule, and a design free
//! of X dependence gives the *same* result line on both.
//!
//! ## Race-free timing
//!
//! One `initial` process makes the clock and does everything the bench
//! does, with blocking assignments; cycle `c` (0 = first cycle with reset
//! released) spans times `10c + 20 .. 10c + 30`:
//!
//! | time      | the bench                                                               |
//! |-----------|-------------------------------------------------------------------------|
//! | `10c+20`  | clock low; drives the inputs of this cycle (new beats, tvalid, tready)  |
//! | `10c+24`  | samples handshakes and the DUT's masters (everything has settled)       |
//! | `10c+25`  | clock high: the DUT's registers take the cycle's inputs                 |
//! | `10c+26`  | counts the handshakes of that edge, compares beats, ends the run        |
//!
//! Inputs never change within 5 time units of a rising edge and outputs are
//! read 1 unit before it (after all combinational and nonblocking updates of
//! the previous edge, which happen at `10c+15`), so no event of the bench
//! races with the DUT's `always @(posedge ...)` blocks.  This is the
//! harness's "set, eval with clock low, sample, rise" order.
//!
//! ## Plusargs (for `vvp sim ...` by hand)
//!
//! `+vectors=DIR` (default `.`), `+seed=N` (1), `+idle_threshold=T` or
//! `+idle_permille=P` (0), `+stall_threshold=T` or `+stall_permille=P` (0),
//! `+max_cycles=N` (1000000), `+reset_cycles=K` (2), `+capture`, `+vcd=FILE` (the DUT's hierarchy and the
//! bench's `tb__cycle` and `tb__failed`).  [`run`] passes the exact
//! thresholds; a permille `P` becomes `ceil(P * 2^53 / 1000)`.  With
//! `+vcd=FILE` the whole run is dumped and, after a failure, goes on for 16
//! more cycles (nothing more is reported), then `VCD FILE` is printed.
//! ([`run`] runs without a VCD and repeats only a failed run with one.)
//!
//! ## Result lines
//!
//! Exactly the harness's: `PASS cycles=.. first_in=.. last_out=..
//! in_beats=.. out_beats=.. seed=..`, `MISMATCH stream=.. beat=.. cycle=..
//! field=.. expected=.. got=.. seed=..`, `MISMATCH status=.. cycle=..
//! expected=.. got=.. seed=..`, `PROTOCOL ...`, `TIMEOUT stream=.. got=..
//! expected=.. cycle=.. seed=..`, hex without leading zeros.  Four-state
//! additions:
//! * a hex value may contain `x`/`z` (all four bits of the digit unknown /
//!   high-impedance) or `X`/`Z` (some of them), as Icarus's `%h` prints them;
//!   in the parsed [`StreamOutcome`] such digits read as 0 and
//!   [`IcarusResult::unknown`] is set;
//! * an output's `tvalid` that is X or Z in any cycle after reset is
//!   `PROTOCOL stream=<output> beat=<n> cycle=<c> field=tvalid
//!   expected=<its value in the previous cycle> got=x ...`;
//! * an input's `tready` that is X or Z while the bench presents a beat (the
//!   handshake is undefined) is `PROTOCOL stream=<input> beat=<n> cycle=<c>
//!   field=tready expected=<its value in the previous cycle> got=x ...`,
//!   parsed as [`StreamOutcome::Protocol`] with field [`StreamField::Tvalid`]
//!   (there is no `Tready`; the raw line is in [`IcarusResult::line`]).
//!
//! A vector-file problem found by the testbench prints `ERROR ...` and no
//! result line ([`CosimError::Run`]).
//!
//! ## Capture mode
//!
//! As on the other engines, an output stream is either compared or counted
//! ([`Counts::counted`], from a [`CaptureVectors`] through
//! [`run_stream_capture`]): a counted stream must deliver N beats, which are
//! not compared but printed, each as `GOT stream=<prefix> tdata=<hex>
//! [tuser=<hex>] [tlast=<hex>]` when it arrives; a count of
//! [`crate::vectors::UNTIL_SCRIPT`] prints every beat until the control
//! script has finished, by the end-of-run rule of [`crate::dslsim`].  With `+capture`
//! ([`BenchOptions::capture`]) the beats of compared streams are printed
//! too (up to and including the first mismatching one) and, when the run
//! stops, `GOT status=<name> value=<hex>` for every status output.  The
//! runner reads these lines into [`IcarusResult::captured`], the same
//! [`Captured`] as the Verilator harness's `got_` files give.
//!
//! ## Compiler
//!
//! `iverilog -g2005 -Wall -o sim -s tb tb.v <rtl files>` ([`IVERILOG_FLAGS`];
//! `$IVERILOG` / `$VVP` override the commands).  As with Verilator no
//! warning is waived: any message of the compiler (e.g. a port width that
//! differs from the spec, a dangling DUT input, an implicit net) fails the
//! compile with [`CosimError::Build`], whose `log` is `iverilog.log`.  The
//! testbench itself compiles without any message and has no `timescale`
//! (RTL with a `timescale` directive would make `-Wall` warn).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;
use std::time::Instant;

use sha2::{Digest, Sha256};

use crate::control::{self, ControlScript};
use crate::spec::{ScalarPort, StreamPort, TbSpec};
use crate::vectors::{Beat, CaptureVectors, StreamVectors, Word, UNTIL_SCRIPT};
use crate::verilator::Captured;
use crate::bench::{hex4, parse_stream_result, threshold, BenchOptions, ResultLine, StreamOutcome};
use crate::CosimError;

/// The per-cycle bench ([`crate::CycleSpec`] / [`crate::CycleVectors`]) on
/// Icarus, with the Verilator cycle harness's rules and result lines.
pub mod cycle;

/// Name of the generated testbench in the bench directory.
pub const TB_FILE: &str = "tb.v";
/// Name of the compiled `vvp` image in the bench directory.
pub const SIM_FILE: &str = "sim";
/// Key of the compiled image (see [`compile`]).
pub const SIM_KEY_FILE: &str = "sim.key";
/// The compiler's messages of the last compile.
pub const LOG_FILE: &str = "iverilog.log";
/// Status expectations (one word per status port).
pub const STATUS_HEX: &str = "icarus_status.hex";
/// The control script, one word per step.
pub const CONTROL_HEX: &str = "icarus_control.hex";
/// Flags of every compile, besides `-o`, `-s tb` and the file names.
pub const IVERILOG_FLAGS: &[&str] = &["-g2005", "-Wall"];
pub use crate::bench::{DRAIN_CYCLES, RESET_CYCLES};

/// File of the packed beats of input stream `prefix`.
pub fn in_hex_file(prefix: &str) -> String {
    format!("icarus_in_{prefix}.hex")
}

/// File of the packed expected beats of output stream `prefix`.
pub fn out_hex_file(prefix: &str) -> String {
    format!("icarus_out_{prefix}.hex")
}

/// Numbers of beats, which are constants of the generated testbench.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
pub struct Counts {
    /// `inputs[i]`: beats of `spec.in_streams[i]`.
    pub inputs: Vec<u64>,
    /// `expected[j]`: beats expected (or, when counted, captured) on
    /// `spec.out_streams[j]`.
    pub expected: Vec<u64>,
    /// `counted[j]`: the beats of `spec.out_streams[j]` are captured, not
    /// compared (missing: compared).
    pub counted: Vec<bool>,
    /// The status outputs are not compared (a capture run).
    pub skip_status: bool,
    /// Steps of the control script (`icarus_control.hex`).
    pub control: u64,
}

impl Counts {
    /// The counts of a set of vectors.
    pub fn of(v: &StreamVectors) -> Counts {
        Counts {
            inputs: v.inputs.iter().map(|b| b.len() as u64).collect(),
            expected: v.expected.iter().map(|b| b.len() as u64).collect(),
            control: v.control.steps.len() as u64,
            ..Default::default()
        }
    }

    /// The counts of a capture run: every output stream counted.
    pub fn capture(v: &CaptureVectors) -> Counts {
        Counts {
            inputs: v.inputs.iter().map(|b| b.len() as u64).collect(),
            expected: v.counts.clone(),
            counted: vec![true; v.counts.len()],
            skip_status: true,
            control: v.control.steps.len() as u64,
        }
    }

    fn is_counted(&self, j: usize) -> bool {
        self.counted.get(j).copied().unwrap_or(false)
    }

    /// Stream `j` is captured until the control script ends
    /// ([`UNTIL_SCRIPT`]).
    fn until_script(&self, j: usize) -> bool {
        self.is_counted(j) && self.expect(j) == UNTIL_SCRIPT
    }

    fn input(&self, i: usize) -> u64 {
        self.inputs.get(i).copied().unwrap_or(0)
    }

    fn expect(&self, j: usize) -> u64 {
        self.expected.get(j).copied().unwrap_or(0)
    }
}

/// One field of a packed hex word.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WordField {
    /// `tdata`, `tuser`, `tlast` or a sideband port's name.
    pub name: String,
    /// Position of the field's bit 0 in the word.
    pub lsb: u32,
    pub width: u32,
}

/// The bit layout of the words of one hex file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WordLayout {
    pub fields: Vec<WordField>,
    /// Total width of a word (at least 1).
    pub width: u32,
}

impl WordLayout {
    fn push(&mut self, name: &str, width: u32) {
        self.fields.push(WordField {
            name: name.to_string(),
            lsb: self.width,
            width,
        });
        self.width += width;
    }

    fn field(&self, name: &str) -> Option<&WordField> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// A comment naming the fields, e.g. `[15:0] tdata, [16] tuser`.
    pub fn describe(&self) -> String {
        self.fields
            .iter()
            .map(|f| format!("{} {}", bit_range(f.lsb, f.width), f.name))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

fn bit_range(lsb: u32, width: u32) -> String {
    if width == 1 {
        format!("[{lsb}]")
    } else {
        format!("[{}:{lsb}]", lsb + width - 1)
    }
}

/// Layout of an input-stream word: tdata, tuser (if any), tlast (if any), then the
/// `sideband` ports (non-empty only for `in_streams[0]`).
pub fn in_word_layout(port: &StreamPort, sideband: &[ScalarPort]) -> WordLayout {
    let mut l = out_word_layout(port);
    for s in sideband {
        l.push(&s.name, s.width);
    }
    l
}

/// Layout of an expected-output word: tdata, tuser (if any), tlast (if any).
pub fn out_word_layout(port: &StreamPort) -> WordLayout {
    let mut l = WordLayout {
        fields: Vec::new(),
        width: 0,
    };
    l.push("tdata", port.tdata_width);
    if port.tuser {
        l.push("tuser", 1);
    }
    if port.tlast {
        l.push("tlast", 1);
    }
    l
}

/// `ceil(width / 4)` hex digits (with leading zeros) of the word holding
/// `values[k]` in `layout.fields[k]`.  Values must fit their fields.
pub fn pack_hex(layout: &WordLayout, values: &[Word]) -> String {
    let digits = layout.width.max(1).div_ceil(4) as usize;
    let mut nibbles = vec![0u8; digits];
    for (f, v) in layout.fields.iter().zip(values) {
        for b in 0..f.width.min(v.bit_len()) {
            if v.bit(b) {
                let pos = (f.lsb + b) as usize;
                nibbles[pos / 4] |= 1 << (pos % 4);
            }
        }
    }
    nibbles
        .iter()
        .rev()
        .map(|&n| char::from_digit(n as u32, 16).unwrap_or('0'))
        .collect()
}

fn beat_values(port: &StreamPort, b: &Beat, with_side: bool) -> Vec<Word> {
    let mut v = vec![b.tdata.clone()];
    if port.tuser {
        v.push(b.tuser.into());
    }
    if port.tlast {
        v.push(b.tlast.into());
    }
    if with_side {
        v.extend_from_slice(&b.sideband);
    }
    v
}

fn hex_text(what: &str, layout: &WordLayout, words: impl Iterator<Item = Vec<Word>>) -> String {
    let words: Vec<String> = words.map(|v| pack_hex(layout, &v)).collect();
    let mut out = format!(
        "// slamhdl-cosim icarus {what}: {} words of {} bits: {}\n",
        words.len(),
        layout.width,
        layout.describe()
    );
    for w in words {
        out.push_str(&w);
        out.push('\n');
    }
    out
}

fn write_file(path: &Path, text: &str) -> Result<(), CosimError> {
    fs::write(path, text).map_err(|e| CosimError::io(path, e))
}

/// The packed input beats, one hex file per input stream.
fn write_input_hex(spec: &TbSpec, inputs: &[Vec<Beat>], dir: &Path) -> Result<(), CosimError> {
    for (i, (port, beats)) in spec.in_streams.iter().zip(inputs).enumerate() {
        let side: &[ScalarPort] = if i == 0 { &spec.sideband } else { &[] };
        let layout = in_word_layout(port, side);
        let text = hex_text(
            &format!("input stream {}", port.prefix),
            &layout,
            beats.iter().map(|b| beat_values(port, b, i == 0)),
        );
        write_file(&dir.join(in_hex_file(&port.prefix)), &text)?;
    }
    Ok(())
}

/// The files of a capture run in `dir`: the Verilator harness's
/// ([`CaptureVectors::write_dir`], `count_` files) and the packed input
/// beats; every output stream is counted, the status is not compared.
pub fn write_capture_hex_files(spec: &TbSpec, vectors: &CaptureVectors, dir: &Path) -> Result<Counts, CosimError> {
    vectors.write_dir(spec, dir)?;
    write_input_hex(spec, &vectors.inputs, dir)?;
    write_control_hex(spec, &vectors.control, dir)?;
    Ok(Counts::capture(vectors))
}

/// Writes the hex files of the bench into `dir` (created if missing), after
/// the ordinary vector files ([`StreamVectors::write_dir`], which also
/// checks the vectors against the spec), and returns the counts.
pub fn write_hex_files(
    spec: &TbSpec,
    vectors: &StreamVectors,
    dir: &Path,
) -> Result<Counts, CosimError> {
    if vectors.status.len() != spec.status.len() {
        return Err(CosimError::Vector {
            path: dir.join(STATUS_HEX),
            line: 0,
            msg: format!(
                "{} status values for {} status ports",
                vectors.status.len(),
                spec.status.len()
            ),
        });
    }
    vectors.write_dir(spec, dir)?;
    write_input_hex(spec, &vectors.inputs, dir)?;
    write_control_hex(spec, &vectors.control, dir)?;
    for (port, beats) in spec.out_streams.iter().zip(&vectors.expected) {
        let layout = out_word_layout(port);
        let text = hex_text(
            &format!("expected stream {}", port.prefix),
            &layout,
            beats.iter().map(|b| beat_values(port, b, false)),
        );
        write_file(&dir.join(out_hex_file(&port.prefix)), &text)?;
    }
    let sw = status_width(spec);
    let mut text = format!(
        "// slamhdl-cosim icarus status: {} words of {sw} bits, one per status port:",
        spec.status.len()
    );
    for p in &spec.status {
        let _ = write!(text, " {}[{}]", p.name, p.width);
    }
    text.push('\n');
    let layout = WordLayout {
        fields: vec![WordField {
            name: "value".into(),
            lsb: 0,
            width: sw,
        }],
        width: sw,
    };
    for v in &vectors.status {
        text.push_str(&pack_hex(&layout, std::slice::from_ref(v)));
        text.push('\n');
    }
    write_file(&dir.join(STATUS_HEX), &text)?;
    Ok(Counts::of(vectors))
}

/// Writes `icarus_control.hex`: one word per step
/// ([`ControlScript::hex_words`]); nothing for an empty script.
fn write_control_hex(spec: &TbSpec, script: &ControlScript, dir: &Path) -> Result<(), CosimError> {
    if script.is_empty() {
        return Ok(());
    }
    let mut text = format!(
        "// slamhdl-cosim icarus control: {} words of {} bits: count[63:0] value[{}:0] index[31:0] op[7:0]\n",
        script.steps.len(),
        control::word_bits(spec),
        control::value_bits(spec) - 1
    );
    for w in script.hex_words(spec)? {
        text.push_str(&w);
        text.push('\n');
    }
    write_file(&dir.join(CONTROL_HEX), &text)
}

fn status_width(spec: &TbSpec) -> u32 {
    spec.status.iter().map(|p| p.width).max().unwrap_or(1)
}

// ---------------------------------------------------------------------------
// The testbench

fn range(width: u32) -> String {
    if width == 1 {
        String::new()
    } else {
        format!("[{}:0] ", width - 1)
    }
}

fn slice(word: &str, f: &WordField) -> String {
    format!("{word}{}", bit_range(f.lsb, f.width))
}

/// Verilog statements that report a failure (only the first one of a run
/// is printed).  `parts` are printed in order: `Text` literally (no `"` or
/// `\` inside), `Dec(expr)` in decimal, `Hex(expr, width)` with `tb__hex`.
enum Part<'a> {
    Text(&'a str),
    Dec(&'a str),
    Hex(&'a str, u32),
    /// A string held in a reg (`%0s`).
    Str(&'a str),
}

fn emit_fail(out: &mut String, indent: &str, parts: &[Part]) {
    let _ = writeln!(out, "{indent}if (!tb__failed) begin");
    let _ = writeln!(out, "{indent}    tb__failed = 1'b1;");
    let _ = writeln!(out, "{indent}    tb__fail_cycle = tb__cycle;");
    // Adjacent text and decimal parts go into one $write.
    let mut fmt = String::new();
    let mut args: Vec<&str> = Vec::new();
    let flush = |out: &mut String, fmt: &mut String, args: &mut Vec<&str>| {
        if !fmt.is_empty() {
            let a: String = args.iter().map(|a| format!(", {a}")).collect();
            let _ = writeln!(out, "{indent}    $write(\"{fmt}\"{a});");
            fmt.clear();
            args.clear();
        }
    };
    for p in parts {
        match p {
            Part::Text(t) => fmt.push_str(t),
            Part::Dec(e) => {
                fmt.push_str("%0d");
                args.push(e);
            }
            Part::Str(e) => {
                fmt.push_str("%0s");
                args.push(e);
            }
            Part::Hex(e, w) => {
                flush(out, &mut fmt, &mut args);
                let _ = writeln!(out, "{indent}    tb__hex({e}, {w});");
            }
        }
    }
    fmt.push_str(" seed=%0d\\n");
    args.push("tb__seed");
    flush(out, &mut fmt, &mut args);
    let _ = writeln!(out, "{indent}end");
}

/// The Verilog-2005 testbench module `tb` for `spec` with `counts` beats
/// (see the module documentation).  Deterministic: the same arguments give
/// the same bytes.  Counts missing for a stream are taken as 0 ([`compile`]
/// checks them against the spec).
pub fn testbench_v(spec: &TbSpec, counts: &Counts) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "// Generated by slamhdl-cosim {} (icarus::testbench_v). Do not edit.",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        o,
        "// Four-state AXI4-Stream bench of module {} for Icarus Verilog: iverilog -g2005 -Wall -s tb",
        spec.top
    );
    let _ = writeln!(
        o,
        "// Clock {} (posedge), reset {} (synchronous, active low, +reset_cycles=K cycles, default 2).",
        spec.clock, spec.reset_n
    );
    for (i, s) in spec.in_streams.iter().enumerate() {
        let side: &[ScalarPort] = if i == 0 { &spec.sideband } else { &[] };
        let _ = writeln!(
            o,
            "//   in_stream  {}: {} beats from {}, words {}",
            s.prefix,
            counts.input(i),
            in_hex_file(&s.prefix),
            in_word_layout(s, side).describe()
        );
    }
    for (j, s) in spec.out_streams.iter().enumerate() {
        let _ = writeln!(
            o,
            "//   out_stream {}: {} beats from {}, words {}",
            s.prefix,
            counts.expect(j),
            out_hex_file(&s.prefix),
            out_word_layout(s).describe()
        );
    }
    for p in &spec.status {
        let _ = writeln!(
            o,
            "//   status     {}: {} bits, from {} (checked after the run)",
            p.name, p.width, STATUS_HEX
        );
    }
    o.push_str(
        "// Plusargs: +vectors=DIR (.) +seed=N (1) +idle_threshold=T | +idle_permille=P (0)\n\
         //           +stall_threshold=T | +stall_permille=P (0) +max_cycles=N (1000000) +vcd=FILE\n\
         // Cycle c: inputs driven at 10c+20 (clock low), sampled at 10c+24, rising edge at\n\
         // 10c+25, handshakes counted at 10c+26.  Result line as the Verilator stream harness.\n\n",
    );
    o.push_str("`default_nettype none\n\nmodule tb;\n\n");

    // ---- DUT signals ----
    o.push_str("    // ---- DUT ports ----\n");
    let _ = writeln!(o, "    reg  {};", spec.clock);
    let _ = writeln!(o, "    reg  {};", spec.reset_n);
    for s in &spec.in_streams {
        let _ = writeln!(o, "    reg  {}{};", range(s.tdata_width), s.port("tdata"));
        let _ = writeln!(o, "    reg  {};", s.port("tvalid"));
        let _ = writeln!(o, "    wire {};", s.port("tready"));
        if s.tuser {
            let _ = writeln!(o, "    reg  {};", s.port("tuser"));
        }
        if s.tlast {
            let _ = writeln!(o, "    reg  {};", s.port("tlast"));
        }
    }
    for s in &spec.out_streams {
        let _ = writeln!(o, "    wire {}{};", range(s.tdata_width), s.port("tdata"));
        let _ = writeln!(o, "    wire {};", s.port("tvalid"));
        let _ = writeln!(o, "    reg  {};", s.port("tready"));
        if s.tuser {
            let _ = writeln!(o, "    wire {};", s.port("tuser"));
        }
        if s.tlast {
            let _ = writeln!(o, "    wire {};", s.port("tlast"));
        }
    }
    for p in &spec.sideband {
        let _ = writeln!(o, "    reg  {}{};", range(p.width), p.name);
    }
    for p in &spec.status {
        let _ = writeln!(o, "    wire {}{};", range(p.width), p.name);
    }
    for p in &spec.control_in {
        let _ = writeln!(o, "    reg  {}{};", range(p.width), p.name);
    }
    for p in &spec.control_out {
        let _ = writeln!(o, "    wire {}{};", range(p.width), p.name);
    }
    for a in &spec.axi {
        for sig in a.signals() {
            let kind = if sig.dir == slamhdl_dram::Dir::MasterIn { "reg " } else { "wire" };
            let _ = writeln!(o, "    {kind} {}{};", range(sig.width), sig.name);
        }
    }
    let mut conns: Vec<String> = vec![spec.clock.clone(), spec.reset_n.clone()];
    for s in spec.in_streams.iter().chain(&spec.out_streams) {
        conns.extend(s.port_names());
    }
    conns.extend(spec.sideband.iter().map(|p| p.name.clone()));
    conns.extend(spec.status.iter().map(|p| p.name.clone()));
    conns.extend(spec.control_in.iter().chain(&spec.control_out).map(|p| p.name.clone()));
    conns.extend(spec.axi.iter().flat_map(|a| a.signals()).map(|s| s.name));
    let _ = writeln!(o, "\n    {} tb__dut (", spec.top);
    let n = conns.len();
    for (k, c) in conns.iter().enumerate() {
        let _ = writeln!(o, "        .{c}({c}){}", if k + 1 < n { "," } else { "" });
    }
    o.push_str("    );\n\n");

    // ---- Bench state ----
    o.push_str(
        "    // ---- Bench state (every name contains `__`, which no spec port may) ----\n\
         \x20   localparam [63:0] tb__GOLDEN = 64'h9e3779b97f4a7c15;\n\
         \x20   reg [63:0] tb__seed, tb__idle_thr, tb__stall_thr, tb__max_cycles, tb__permille, tb__reset_cycles;\n\
         \x20   reg [63:0] tb__cycle, tb__done_at, tb__fail_cycle, tb__total_cycles;\n\
         \x20   reg [63:0] tb__first_in, tb__last_out, tb__in_beats, tb__out_beats;\n\
         \x20   reg tb__done, tb__failed, tb__tracing, tb__have_first_in, tb__have_last_out, tb__stop, tb__bad, tb__capture;\n\
         \x20   reg [8*4096-1:0] tb__dir, tb__path, tb__vcd;\n\
         \x20   integer tb__k;\n",
    );
    for (i, s) in spec.in_streams.iter().enumerate() {
        let side: &[ScalarPort] = if i == 0 { &spec.sideband } else { &[] };
        let l = in_word_layout(s, side);
        let n = counts.input(i);
        let _ = writeln!(
            o,
            "    // input stream {} ({n} beats): {}",
            s.prefix,
            l.describe()
        );
        let _ = writeln!(
            o,
            "    reg [{}:0] tb__i{i}_mem [0:{}];",
            l.width - 1,
            n.max(1) - 1
        );
        let _ = writeln!(o, "    reg [{}:0] tb__i{i}_word;", l.width - 1);
        let _ = writeln!(o, "    reg [63:0] tb__i{i}_next, tb__i{i}_rng;");
        let _ = writeln!(
            o,
            "    reg tb__i{i}_valid, tb__i{i}_fire, tb__i{i}_ready, tb__i{i}_pready;"
        );
    }
    for (j, s) in spec.out_streams.iter().enumerate() {
        let l = out_word_layout(s);
        // a stream captured until the script ends has no beat count (and
        // its memory, unused as every counted stream's, one word)
        let n = if counts.until_script(j) { 0 } else { counts.expect(j) };
        let w = s.tdata_width;
        let beats = if counts.until_script(j) { "until the script ends".to_string() } else { format!("{n} beats") };
        let _ = writeln!(
            o,
            "    // output stream {} ({beats}): {}",
            s.prefix,
            l.describe()
        );
        let _ = writeln!(
            o,
            "    reg [{}:0] tb__o{j}_mem [0:{}];",
            l.width - 1,
            n.max(1) - 1
        );
        let _ = writeln!(o, "    reg [{}:0] tb__o{j}_exp;", l.width - 1);
        let _ = writeln!(o, "    reg [63:0] tb__o{j}_got, tb__o{j}_rng;");
        let _ = writeln!(o, "    reg tb__o{j}_ready, tb__o{j}_fire, tb__o{j}_pend;");
        let _ = writeln!(
            o,
            "    reg tb__o{j}_v, tb__o{j}_pv, tb__o{j}_u, tb__o{j}_pu, tb__o{j}_l, tb__o{j}_pl;"
        );
        let _ = writeln!(o, "    reg [{}:0] tb__o{j}_d, tb__o{j}_pd;", w - 1);
    }
    if !spec.status.is_empty() {
        let _ = writeln!(
            o,
            "    reg [{}:0] tb__st_mem [0:{}];",
            status_width(spec) - 1,
            spec.status.len() - 1
        );
    }

    let nctl = counts.control;
    if nctl > 0 {
        let vb = control::value_bits(spec);
        let _ = writeln!(
            o,
            "    // control script ({nctl} steps, crate::control): count[{}:{}] value[{}:40] index[39:8] op[7:0]\n\
             \x20   reg [{}:0] tb__ctl_mem [0:{}];\n\
             \x20   reg [{}:0] tb__ctl_word;\n\
             \x20   reg [63:0] tb__ctl_pc, tb__ctl_timer, tb__ctl_n, tb__ctl_step;\n\
             \x20   reg [{}:0] tb__ctl_val, tb__ctl_exp, tb__ctl_got;\n\
             \x20   reg [8*256-1:0] tb__ctl_pname, tb__ctl_fname;\n\
             \x20   reg [1:0] tb__ctl_kind;\n\
             \x20   reg tb__ctl_go;",
            vb + 103,
            vb + 40,
            vb + 39,
            control::word_bits(spec) - 1,
            nctl - 1,
            control::word_bits(spec) - 1,
            vb - 1
        );
    }

    let dram = !spec.axi.is_empty();
    if dram {
        o.push_str(
            "    // the DRAM model (slamhdl-dram's VPI tasks, crate::memory)\n\
             \x20   reg tb__dram_failed, tb__dram_quiet;\n\
             \x20   reg [8*4096-1:0] tb__path2, tb__path3;\n\
             \x20   integer tb__fd;\n",
        );
    }

    // tb__hex takes the widest reported value (128 bits unless a port is
    // wider, so a narrow testbench is unchanged).
    let widest = spec.widest_port();
    // (whole hex digits: the control script's values are reported in
    // control::value_bits, the widest port rounded up to a digit)
    let widest = widest.div_ceil(4) * 4;
    if widest > 128 {
        o.push_str(&TB_FUNCTIONS.replace("        input [127:0] v;", &format!("        input [{}:0] v;", widest - 1)));
    } else {
        o.push_str(TB_FUNCTIONS);
    }

    // ---- The run ----
    o.push_str("    initial begin : tb__main\n");
    o.push_str(
        "        if (!$value$plusargs(\"vectors=%s\", tb__dir)) tb__dir = \".\";\n\
         \x20       if (!$value$plusargs(\"seed=%d\", tb__seed)) tb__seed = 64'd1;\n\
         \x20       if (!$value$plusargs(\"idle_threshold=%d\", tb__idle_thr)) begin\n\
         \x20           if ($value$plusargs(\"idle_permille=%d\", tb__permille)) tb__idle_thr = tb__thr(tb__permille);\n\
         \x20           else tb__idle_thr = 64'd0;\n\
         \x20       end\n\
         \x20       if (!$value$plusargs(\"stall_threshold=%d\", tb__stall_thr)) begin\n\
         \x20           if ($value$plusargs(\"stall_permille=%d\", tb__permille)) tb__stall_thr = tb__thr(tb__permille);\n\
         \x20           else tb__stall_thr = 64'd0;\n\
         \x20       end\n\
         \x20       if (!$value$plusargs(\"max_cycles=%d\", tb__max_cycles)) tb__max_cycles = 64'd1000000;\n\
         \x20       if (!$value$plusargs(\"reset_cycles=%d\", tb__reset_cycles)) tb__reset_cycles = 64'd2;\n\
         \x20       tb__capture = $test$plusargs(\"capture\");\n\
         \x20       tb__tracing = 1'b0;\n\
         \x20       if ($value$plusargs(\"vcd=%s\", tb__vcd)) begin\n\
         \x20           tb__tracing = 1'b1;\n\
         \x20           $dumpfile(tb__vcd);\n\
         \x20           $dumpvars(0, tb__dut, tb__cycle, tb__failed);\n\
         \x20       end\n\
         \x20       // Vectors.\n\
         \x20       tb__bad = 1'b0;\n",
    );
    let load = |o: &mut String, mem: &str, file: &str, n: u64| {
        if n == 0 {
            return;
        }
        let _ = writeln!(o, "        $sformat(tb__path, \"%0s/{file}\", tb__dir);");
        let _ = writeln!(o, "        $readmemh(tb__path, {mem});");
        // A missing file or one with fewer words leaves words X.
        let cond = if n == 1 {
            format!("(^{mem}[0]) === 1'bx")
        } else {
            format!("(^{mem}[0]) === 1'bx || (^{mem}[{}]) === 1'bx", n - 1)
        };
        let _ = writeln!(o, "        if ({cond}) begin");
        let _ = writeln!(
            o,
            "            $display(\"ERROR %0s: expected {n} words of 0/1 bits\", tb__path);"
        );
        o.push_str("            tb__bad = 1'b1;\n        end\n");
    };
    for (i, s) in spec.in_streams.iter().enumerate() {
        load(
            &mut o,
            &format!("tb__i{i}_mem"),
            &in_hex_file(&s.prefix),
            counts.input(i),
        );
    }
    for (j, s) in spec.out_streams.iter().enumerate() {
        if !counts.is_counted(j) {
            load(&mut o, &format!("tb__o{j}_mem"), &out_hex_file(&s.prefix), counts.expect(j));
        }
    }
    if !spec.status.is_empty() && !counts.skip_status {
        load(&mut o, "tb__st_mem", STATUS_HEX, spec.status.len() as u64);
    }
    load(&mut o, "tb__ctl_mem", CONTROL_HEX, nctl);
    o.push_str(
        "        if (tb__bad) begin\n\
         \x20           $finish;\n\
         \x20           disable tb__main;\n\
         \x20       end\n",
    );

    if dram {
        o.push_str(
            "        $sformat(tb__path, \"%0s/dram_options.json\", tb__dir);\n\
             \x20       $sformat(tb__path2, \"%0s/dram_init.hex\", tb__dir);\n\
             \x20       $slamhdl_dram_open(tb__path, tb__path2);\n\
             \x20       tb__dram_failed = 1'b0;\n\
             \x20       tb__dram_quiet = 1'b1;\n",
        );
        dram_outputs(&mut o, spec, "        ");
    }
    // Reset.
    o.push_str("        // Reset: everything the bench drives is 0 (the DRAM's outputs its initial ones).\n");
    let _ = writeln!(o, "        {} = 1'b0;", spec.clock);
    let _ = writeln!(o, "        {} = 1'b0;", spec.reset_n);
    for s in &spec.in_streams {
        let _ = writeln!(o, "        {} = {}'d0;", s.port("tdata"), s.tdata_width);
        let _ = writeln!(o, "        {} = 1'b0;", s.port("tvalid"));
        if s.tuser {
            let _ = writeln!(o, "        {} = 1'b0;", s.port("tuser"));
        }
        if s.tlast {
            let _ = writeln!(o, "        {} = 1'b0;", s.port("tlast"));
        }
    }
    for p in &spec.sideband {
        let _ = writeln!(o, "        {} = {}'d0;", p.name, p.width);
    }
    for s in &spec.out_streams {
        let _ = writeln!(o, "        {} = 1'b0;", s.port("tready"));
    }
    for p in &spec.control_in {
        let _ = writeln!(o, "        {} = {}'d0;", p.name, p.width);
    }
    if nctl > 0 {
        o.push_str("        tb__ctl_pc = 64'd0;\n        tb__ctl_timer = 64'd0;\n        tb__ctl_kind = 2'd0;\n");
    }
    let _ = writeln!(
        o,
        "        for (tb__k = 0; tb__k < tb__reset_cycles; tb__k = tb__k + 1) begin\n\
         \x20           {c} = 1'b0;\n\
         \x20           #5 {c} = 1'b1;\n\
         \x20           #5;\n\
         \x20       end\n\
         \x20       {r} = 1'b1;",
        c = spec.clock,
        r = spec.reset_n
    );
    // State.
    o.push_str(
        "        tb__cycle = 64'd0;\n\
         \x20       tb__done = 1'b0;\n\
         \x20       tb__done_at = 64'd0;\n\
         \x20       tb__failed = 1'b0;\n\
         \x20       tb__fail_cycle = 64'd0;\n\
         \x20       tb__total_cycles = 64'd0;\n\
         \x20       tb__have_first_in = 1'b0;\n\
         \x20       tb__have_last_out = 1'b0;\n\
         \x20       tb__first_in = 64'd0;\n\
         \x20       tb__last_out = 64'd0;\n\
         \x20       tb__in_beats = 64'd0;\n\
         \x20       tb__out_beats = 64'd0;\n\
         \x20       tb__stop = 1'b0;\n",
    );
    for i in 0..spec.in_streams.len() {
        let _ = writeln!(
            o,
            "        tb__i{i}_next = 64'd0;\n\
             \x20       tb__i{i}_valid = 1'b0;\n\
             \x20       tb__i{i}_fire = 1'b0;\n\
             \x20       tb__i{i}_pready = 1'b0;\n\
             \x20       tb__i{i}_rng = tb__lane(tb__seed, 64'd{});",
            crate::bench::IN_LANE_BASE + i as u64
        );
    }
    for j in 0..spec.out_streams.len() {
        let _ = writeln!(
            o,
            "        tb__o{j}_got = 64'd0;\n\
             \x20       tb__o{j}_ready = 1'b1;\n\
             \x20       tb__o{j}_fire = 1'b0;\n\
             \x20       tb__o{j}_pend = 1'b0;\n\
             \x20       tb__o{j}_pv = 1'b0;\n\
             \x20       tb__o{j}_pu = 1'b0;\n\
             \x20       tb__o{j}_pl = 1'b0;\n\
             \x20       tb__o{j}_pd = 0;\n\
             \x20       tb__o{j}_rng = tb__lane(tb__seed, 64'd{});",
            crate::bench::OUT_LANE_BASE + j as u64
        );
    }

    o.push_str("        while (!tb__stop) begin\n");
    o.push_str("            if (tb__failed && (!tb__tracing || tb__cycle > tb__fail_cycle + 64'd16)) begin\n                tb__stop = 1'b1;\n            end else begin\n");
    let ind = "                ";
    // 1. Drive.
    let _ = writeln!(
        o,
        "{ind}// 1. What the bench drives in this cycle (clock low)."
    );
    let _ = writeln!(o, "{ind}{} = 1'b0;", spec.clock);
    for (i, s) in spec.in_streams.iter().enumerate() {
        let side: &[ScalarPort] = if i == 0 { &spec.sideband } else { &[] };
        let l = in_word_layout(s, side);
        let n = counts.input(i);
        let _ = writeln!(
            o,
            "{ind}if (!tb__i{i}_valid && tb__i{i}_next < 64'd{n}) begin"
        );
        let _ = writeln!(o, "{ind}    tb__i{i}_rng = tb__i{i}_rng + tb__GOLDEN;");
        let _ = writeln!(
            o,
            "{ind}    if (!((tb__mix(tb__i{i}_rng) >> 11) < tb__idle_thr)) begin"
        );
        let _ = writeln!(o, "{ind}        tb__i{i}_valid = 1'b1;");
        let _ = writeln!(
            o,
            "{ind}        tb__i{i}_word = tb__i{i}_mem[tb__i{i}_next];"
        );
        // The stream's own fields come first, then the sideband ports.
        let own = out_word_layout(s).fields.len();
        for (k, f) in l.fields.iter().enumerate() {
            let port = if k < own {
                s.port(&f.name)
            } else {
                f.name.clone()
            };
            let _ = writeln!(
                o,
                "{ind}        {port} = {};",
                slice(&format!("tb__i{i}_word"), f)
            );
        }
        let _ = writeln!(o, "{ind}    end");
        let _ = writeln!(o, "{ind}end");
        let _ = writeln!(o, "{ind}{} = tb__i{i}_valid;", s.port("tvalid"));
    }
    for (j, s) in spec.out_streams.iter().enumerate() {
        let _ = writeln!(o, "{ind}tb__o{j}_rng = tb__o{j}_rng + tb__GOLDEN;");
        let _ = writeln!(
            o,
            "{ind}tb__o{j}_ready = !((tb__mix(tb__o{j}_rng) >> 11) < tb__stall_thr);"
        );
        let _ = writeln!(o, "{ind}{} = tb__o{j}_ready;", s.port("tready"));
    }
    if nctl > 0 {
        control_drive(&mut o, spec, nctl, ind);
    }
    if dram {
        dram_outputs(&mut o, spec, ind);
    }
    // 2. Sample.
    let _ = writeln!(o, "{ind}#4;");
    let _ = writeln!(
        o,
        "{ind}// 2. Handshakes and the DUT's masters, before the edge."
    );
    for (i, s) in spec.in_streams.iter().enumerate() {
        let _ = writeln!(o, "{ind}tb__i{i}_ready = {};", s.port("tready"));
        let _ = writeln!(
            o,
            "{ind}tb__i{i}_fire = tb__i{i}_valid && (tb__i{i}_ready === 1'b1);"
        );
        let _ = writeln!(
            o,
            "{ind}if (tb__i{i}_valid && tb__i{i}_ready !== 1'b0 && tb__i{i}_ready !== 1'b1) begin"
        );
        emit_fail(
            &mut o,
            &format!("{ind}    "),
            &[
                Part::Text(&format!("PROTOCOL stream={} beat=", s.prefix)),
                Part::Dec(&format!("tb__i{i}_next")),
                Part::Text(" cycle="),
                Part::Dec("tb__cycle"),
                Part::Text(" field=tready expected="),
                Part::Hex(&format!("tb__i{i}_pready"), 1),
                Part::Text(" got="),
                Part::Hex(&format!("tb__i{i}_ready"), 1),
            ],
        );
        let _ = writeln!(o, "{ind}end");
        let _ = writeln!(o, "{ind}tb__i{i}_pready = tb__i{i}_ready;");
    }
    for (j, s) in spec.out_streams.iter().enumerate() {
        let w = s.tdata_width;
        let p = &s.prefix;
        let _ = writeln!(o, "{ind}tb__o{j}_v = {};", s.port("tvalid"));
        let _ = writeln!(o, "{ind}tb__o{j}_d = {};", s.port("tdata"));
        let _ = writeln!(
            o,
            "{ind}tb__o{j}_u = {};",
            if s.tuser {
                s.port("tuser")
            } else {
                "1'b0".into()
            }
        );
        let _ = writeln!(
            o,
            "{ind}tb__o{j}_l = {};",
            if s.tlast {
                s.port("tlast")
            } else {
                "1'b0".into()
            }
        );
        let head = format!("PROTOCOL stream={p} beat=");
        let beat = format!("tb__o{j}_got");
        let proto = |o: &mut String, field: &str, exp: Part, got: Part| {
            let f = format!(" field={field} expected=");
            emit_fail(
                o,
                &format!("{ind}    "),
                &[
                    Part::Text(&head),
                    Part::Dec(&beat),
                    Part::Text(" cycle="),
                    Part::Dec("tb__cycle"),
                    Part::Text(&f),
                    exp,
                    Part::Text(" got="),
                    got,
                ],
            );
        };
        let (v, pv) = (format!("tb__o{j}_v"), format!("tb__o{j}_pv"));
        let _ = writeln!(o, "{ind}if ({v} !== 1'b0 && {v} !== 1'b1) begin");
        proto(&mut o, "tvalid", Part::Hex(&pv, 1), Part::Hex(&v, 1));
        let _ = writeln!(o, "{ind}end else if (tb__o{j}_pend) begin");
        let _ = writeln!(o, "{ind}    if ({v} !== 1'b1) begin");
        let sub = format!("{ind}    ");
        {
            // the same as `proto`, one level deeper
            let deeper = |o: &mut String, field: &str, exp: Part, got: Part| {
                let f = format!(" field={field} expected=");
                emit_fail(
                    o,
                    &format!("{sub}    "),
                    &[
                        Part::Text(&head),
                        Part::Dec(&beat),
                        Part::Text(" cycle="),
                        Part::Dec("tb__cycle"),
                        Part::Text(&f),
                        exp,
                        Part::Text(" got="),
                        got,
                    ],
                );
            };
            deeper(&mut o, "tvalid", Part::Text("1"), Part::Text("0"));
            let (d, pd) = (format!("tb__o{j}_d"), format!("tb__o{j}_pd"));
            let _ = writeln!(o, "{sub}end else if ({d} !== {pd}) begin");
            deeper(&mut o, "tdata", Part::Hex(&pd, w), Part::Hex(&d, w));
            if s.tuser {
                let (u, pu) = (format!("tb__o{j}_u"), format!("tb__o{j}_pu"));
                let _ = writeln!(o, "{sub}end else if ({u} !== {pu}) begin");
                deeper(&mut o, "tuser", Part::Hex(&pu, 1), Part::Hex(&u, 1));
            }
            if s.tlast {
                let (l, pl) = (format!("tb__o{j}_l"), format!("tb__o{j}_pl"));
                let _ = writeln!(o, "{sub}end else if ({l} !== {pl}) begin");
                deeper(&mut o, "tlast", Part::Hex(&pl, 1), Part::Hex(&l, 1));
            }
            let _ = writeln!(o, "{sub}end");
        }
        let _ = writeln!(o, "{ind}end");
        let _ = writeln!(o, "{ind}tb__o{j}_fire = ({v} === 1'b1) && tb__o{j}_ready;");
        let _ = writeln!(o, "{ind}tb__o{j}_pend = ({v} === 1'b1) && !tb__o{j}_ready;");
        let _ = writeln!(o, "{ind}tb__o{j}_pv = {v};");
        let _ = writeln!(o, "{ind}tb__o{j}_pd = tb__o{j}_d;");
        let _ = writeln!(o, "{ind}tb__o{j}_pu = tb__o{j}_u;");
        let _ = writeln!(o, "{ind}tb__o{j}_pl = tb__o{j}_l;");
    }
    if nctl > 0 {
        control_look(&mut o, spec, nctl, ind);
    }
    if dram {
        let _ = writeln!(o, "{ind}// The DRAM's look point: the design's AXI outputs of this cycle.");
        for (p, a) in spec.axi.iter().enumerate() {
            let args: Vec<String> = a.signals().into_iter().filter(|s| s.dir == slamhdl_dram::Dir::MasterOut).map(|s| s.name).collect();
            let _ = writeln!(o, "{ind}$slamhdl_dram_clock({p}, {});", args.join(", "));
        }
        let _ = writeln!(o, "{ind}$slamhdl_dram_edge(tb__dram_failed, tb__dram_quiet);");
    }
    // 3. Edge and accounting.
    let _ = writeln!(o, "{ind}#1 {} = 1'b1;", spec.clock);
    let _ = writeln!(o, "{ind}#1;");
    let _ = writeln!(o, "{ind}// 3. The handshakes of this edge.");
    for i in 0..spec.in_streams.len() {
        let _ = writeln!(
            o,
            "{ind}if (tb__i{i}_fire) begin\n\
             {ind}    tb__i{i}_valid = 1'b0;\n\
             {ind}    tb__i{i}_next = tb__i{i}_next + 64'd1;\n\
             {ind}    tb__in_beats = tb__in_beats + 64'd1;\n\
             {ind}    if (!tb__have_first_in) begin\n\
             {ind}        tb__have_first_in = 1'b1;\n\
             {ind}        tb__first_in = tb__cycle;\n\
             {ind}    end\n\
             {ind}end"
        );
    }
    for (j, s) in spec.out_streams.iter().enumerate() {
        let w = s.tdata_width;
        let p = &s.prefix;
        let l = out_word_layout(s);
        let n = counts.expect(j);
        let sub = format!("{ind}        ");
        let _ = writeln!(o, "{ind}if (tb__o{j}_fire) begin");
        let head = format!("MISMATCH stream={p} beat=");
        let beat = format!("tb__o{j}_got");
        let d = format!("tb__o{j}_d");
        if counts.until_script(j) {
            // never extra; a beat in the drain starts it again; one at
            // max_cycles or later is a timeout
            let _ = writeln!(o, "{ind}    if (tb__cycle >= tb__max_cycles) begin");
            let th = format!("TIMEOUT stream={p} got=");
            emit_fail(
                &mut o,
                &format!("{ind}        "),
                &[
                    Part::Text(&th),
                    Part::Dec(&beat),
                    Part::Text(" expected="),
                    Part::Dec(&beat),
                    Part::Text(" cycle="),
                    Part::Dec("tb__cycle"),
                ],
            );
            let _ = writeln!(o, "{ind}    end else begin");
            let _ = writeln!(o, "{ind}        if (tb__done) tb__done_at = tb__cycle;");
        } else {
        let _ = writeln!(o, "{ind}    if (tb__o{j}_got >= 64'd{n}) begin");
        emit_fail(
            &mut o,
            &sub,
            &[
                Part::Text(&head),
                Part::Dec(&beat),
                Part::Text(" cycle="),
                Part::Dec("tb__cycle"),
                Part::Text(" field=extra expected=none got="),
                Part::Hex(&d, w),
            ],
        );
        let _ = writeln!(o, "{ind}    end else begin");
        }
        // Capture: a counted stream's beats always, a compared stream's with
        // +capture (up to and including the first mismatching one).
        let mut got_fmt = format!("GOT stream={p} tdata=%0h");
        let mut got_args = vec![d.clone()];
        if l.field("tuser").is_some() {
            got_fmt.push_str(" tuser=%0h");
            got_args.push(format!("tb__o{j}_u"));
        }
        if l.field("tlast").is_some() {
            got_fmt.push_str(" tlast=%0h");
            got_args.push(format!("tb__o{j}_l"));
        }
        let display = format!("$display(\"{got_fmt}\", {});", got_args.join(", "));
        let count_beat = format!(
            "{ind}    tb__o{j}_got = tb__o{j}_got + 64'd1;\n\
             {ind}    tb__out_beats = tb__out_beats + 64'd1;\n\
             {ind}    tb__have_last_out = 1'b1;\n\
             {ind}    tb__last_out = tb__cycle;\n\
             {ind}end\n"
        );
        if counts.is_counted(j) {
            let _ = writeln!(o, "{sub}{display}");
            let _ = writeln!(o, "{ind}    end");
            o.push_str(&count_beat);
            continue;
        }
        let _ = writeln!(o, "{sub}if (tb__capture) {display}");
        let _ = writeln!(o, "{sub}tb__o{j}_exp = tb__o{j}_mem[tb__o{j}_got];");
        let mismatch = |o: &mut String, field: &str, exp: &str, got: &str, width: u32| {
            let f = format!(" field={field} expected=");
            emit_fail(
                o,
                &format!("{sub}    "),
                &[
                    Part::Text(&head),
                    Part::Dec(&beat),
                    Part::Text(" cycle="),
                    Part::Dec("tb__cycle"),
                    Part::Text(&f),
                    Part::Hex(exp, width),
                    Part::Text(" got="),
                    Part::Hex(got, width),
                ],
            );
        };
        let exp = format!("tb__o{j}_exp");
        let ed = slice(&exp, l.field("tdata").expect("tdata"));
        let _ = writeln!(o, "{sub}if ({d} !== {ed}) begin");
        mismatch(&mut o, "tdata", &ed, &d, w);
        if let Some(f) = l.field("tuser") {
            let eu = slice(&exp, f);
            let u = format!("tb__o{j}_u");
            let _ = writeln!(o, "{sub}end else if ({u} !== {eu}) begin");
            mismatch(&mut o, "tuser", &eu, &u, 1);
        }
        if let Some(f) = l.field("tlast") {
            let el = slice(&exp, f);
            let lv = format!("tb__o{j}_l");
            let _ = writeln!(o, "{sub}end else if ({lv} !== {el}) begin");
            mismatch(&mut o, "tlast", &el, &lv, 1);
        }
        let _ = writeln!(o, "{sub}end");
        let _ = writeln!(o, "{ind}    end");
        o.push_str(&count_beat);
    }
    if nctl > 0 {
        control_report(&mut o, spec, ind);
    }
    if dram {
        let _ = writeln!(o, "{ind}if (tb__dram_failed) begin");
        emit_fail(&mut o, &format!("{ind}    "), &[Part::Text("PROTOCOL axi=- cycle="), Part::Dec("tb__cycle")]);
        let _ = writeln!(o, "{ind}end");
    }
    // 4. End of the run.
    let _ = writeln!(o, "{ind}// 4. End of the run.");
    let _ = writeln!(o, "{ind}if (!tb__failed) begin");
    let mut all: Vec<String> = Vec::new();
    for i in 0..spec.in_streams.len() {
        all.push(format!("tb__i{i}_next == 64'd{}", counts.input(i)));
    }
    for j in (0..spec.out_streams.len()).filter(|&j| !counts.until_script(j)) {
        all.push(format!("tb__o{j}_got == 64'd{}", counts.expect(j)));
    }
    if nctl > 0 {
        all.push(format!("tb__ctl_pc == 64'd{nctl}"));
    }
    if dram {
        all.push("tb__dram_quiet".into());
    }
    let all = if all.is_empty() {
        "1'b1".to_string()
    } else {
        all.join(" && ")
    };
    let _ = writeln!(
        o,
        "{ind}    if (!tb__done && {all}) begin\n\
         {ind}        tb__done = 1'b1;\n\
         {ind}        tb__done_at = tb__cycle;\n\
         {ind}    end"
    );
    let _ = writeln!(
        o,
        "{ind}    if (tb__done && tb__cycle == tb__done_at + 64'd{DRAIN_CYCLES}) begin"
    );
    let _ = writeln!(o, "{ind}        tb__total_cycles = tb__cycle + 64'd1;");
    for (k, p) in spec.status.iter().enumerate().filter(|_| !counts.skip_status) {
        let e = format!("tb__st_mem[{k}][{}:0]", p.width - 1);
        let _ = writeln!(o, "{ind}        if ({} !== {e}) begin", p.name);
        let head = format!("MISMATCH status={} cycle=", p.name);
        emit_fail(
            &mut o,
            &format!("{ind}            "),
            &[
                Part::Text(&head),
                Part::Dec("tb__cycle"),
                Part::Text(" expected="),
                Part::Hex(&e, p.width),
                Part::Text(" got="),
                Part::Hex(&p.name, p.width),
            ],
        );
        let _ = writeln!(o, "{ind}        end");
    }
    let _ = writeln!(o, "{ind}        if (!tb__failed) tb__stop = 1'b1;");
    let _ = writeln!(
        o,
        "{ind}    end else if (!tb__done && tb__cycle + 64'd1 >= tb__max_cycles) begin"
    );
    // TIMEOUT: the first output stream short of beats, else the first input.
    let mut first = true;
    let timeout =
        |o: &mut String, first: &mut bool, cond: String, prefix: &str, got: String, n: u64| {
            let kw = if *first { "if" } else { "end else if" };
            *first = false;
            let _ = writeln!(o, "{ind}        {kw} ({cond}) begin");
            let head = format!("TIMEOUT stream={prefix} got=");
            let tail = format!(" expected={n} cycle=");
            emit_fail(
                o,
                &format!("{ind}            "),
                &[
                    Part::Text(&head),
                    Part::Dec(&got),
                    Part::Text(&tail),
                    Part::Dec("tb__cycle"),
                ],
            );
        };
    for (j, s) in spec.out_streams.iter().enumerate().filter(|&(j, _)| !counts.until_script(j)) {
        let n = counts.expect(j);
        timeout(
            &mut o,
            &mut first,
            format!("tb__o{j}_got < 64'd{n}"),
            &s.prefix,
            format!("tb__o{j}_got"),
            n,
        );
    }
    for (i, s) in spec.in_streams.iter().enumerate() {
        let n = counts.input(i);
        timeout(
            &mut o,
            &mut first,
            format!("tb__i{i}_next < 64'd{n}"),
            &s.prefix,
            format!("tb__i{i}_next"),
            n,
        );
    }
    if nctl > 0 {
        // every stream is done: the control script is not
        let kw = if first { "if" } else { "end else if" };
        first = false;
        let _ = writeln!(o, "{ind}        {kw} (tb__ctl_pc < 64'd{nctl}) begin");
        let _ = writeln!(o, "{ind}            tb__ctl_fname = tb__ctl_opname(tb__ctl_mem[tb__ctl_pc][7:0]);");
        emit_fail(
            &mut o,
            &format!("{ind}            "),
            &[
                Part::Text("TIMEOUT control="),
                Part::Dec("tb__ctl_pc"),
                Part::Text(" op="),
                Part::Str("tb__ctl_fname"),
                Part::Text(" cycle="),
                Part::Dec("tb__cycle"),
            ],
        );
    }
    if !first {
        let _ = writeln!(o, "{ind}        end");
    }
    let _ = writeln!(o, "{ind}    end");
    let _ = writeln!(o, "{ind}end");
    let _ = writeln!(o, "{ind}if (!tb__stop) begin");
    let _ = writeln!(o, "{ind}    #4;");
    let _ = writeln!(o, "{ind}    tb__cycle = tb__cycle + 64'd1;");
    let _ = writeln!(o, "{ind}end");
    o.push_str("            end\n        end\n");
    if dram {
        o.push_str(
            "        $sformat(tb__path, \"%0s/dram_result.json\", tb__dir);\n\
             \x20       $sformat(tb__path2, \"%0s/dram_final.hex\", tb__dir);\n\
             \x20       $sformat(tb__path3, \"%0s/dram_expected.hex\", tb__dir);\n\
             \x20       tb__fd = $fopen(tb__path3, \"r\");\n\
             \x20       if (tb__fd != 0) begin\n\
             \x20           $fclose(tb__fd);\n\
             \x20           $slamhdl_dram_close(tb__path, tb__path2, tb__path3);\n\
             \x20       end else begin\n\
             \x20           $slamhdl_dram_close(tb__path, tb__path2, \"\");\n\
             \x20       end\n",
        );
    }
    // Capture: the status outputs when the run stopped.
    for p in &spec.status {
        let _ = writeln!(o, "        if (tb__capture) $display(\"GOT status={n} value=%0h\", {n});", n = p.name);
    }
    o.push_str(
        "        if (!tb__failed) begin\n\
         \x20           $write(\"PASS cycles=%0d first_in=\", tb__total_cycles);\n\
         \x20           if (tb__have_first_in) $write(\"%0d\", tb__first_in); else $write(\"none\");\n\
         \x20           $write(\" last_out=\");\n\
         \x20           if (tb__have_last_out) $write(\"%0d\", tb__last_out); else $write(\"none\");\n\
         \x20           $write(\" in_beats=%0d out_beats=%0d seed=%0d\\n\", tb__in_beats, tb__out_beats, tb__seed);\n\
         \x20       end\n\
         \x20       if (tb__tracing) begin\n\
         \x20           $dumpflush;\n\
         \x20           if (tb__failed) $display(\"VCD %0s\", tb__vcd);\n\
         \x20       end\n\
         \x20       $finish;\n\
         \x20   end\n\n\
         endmodule\n\n\
         `default_nettype wire\n",
    );
    o
}

/// The drive point of the control script: the `set` steps at the current
/// step, applied in this cycle (rule 1 of [`crate::control`]).
fn control_drive(o: &mut String, spec: &TbSpec, nctl: u64, ind: &str) {
    let _ = writeln!(o, "{ind}// The control script's drive point: its `set` steps.");
    let _ = writeln!(o, "{ind}tb__ctl_go = 1'b1;");
    let _ = writeln!(o, "{ind}while (tb__ctl_go && tb__ctl_pc < 64'd{nctl}) begin");
    let _ = writeln!(o, "{ind}    tb__ctl_word = tb__ctl_mem[tb__ctl_pc];");
    let _ = writeln!(o, "{ind}    if (tb__ctl_word[7:0] == 8'd{}) begin", control::op::SET);
    let _ = writeln!(o, "{ind}        case (tb__ctl_word[39:8])");
    for (k, p) in spec.control_in.iter().enumerate() {
        let _ = writeln!(o, "{ind}            32'd{k}: {} = tb__ctl_word[40 +: {}];", p.name, p.width);
    }
    let _ = writeln!(o, "{ind}            default: ;");
    let _ = writeln!(o, "{ind}        endcase");
    let _ = writeln!(o, "{ind}        tb__ctl_pc = tb__ctl_pc + 64'd1;");
    let _ = writeln!(o, "{ind}    end else begin");
    let _ = writeln!(o, "{ind}        tb__ctl_go = 1'b0;");
    let _ = writeln!(o, "{ind}    end");
    let _ = writeln!(o, "{ind}end");
}

/// The look point of the control script (rules 2–6 of [`crate::control`]),
/// before the rising edge; what it finds is reported by [`control_report`]
/// after the edge's beats were counted, as on the other engines.
fn control_look(o: &mut String, spec: &TbSpec, nctl: u64, ind: &str) {
    use control::op;
    let _ = writeln!(o, "{ind}// The control script's look point.");
    let _ = writeln!(o, "{ind}tb__ctl_go = 1'b1;");
    let _ = writeln!(o, "{ind}while (tb__ctl_go && tb__ctl_pc < 64'd{nctl}) begin");
    let _ = writeln!(o, "{ind}    tb__ctl_word = tb__ctl_mem[tb__ctl_pc];");
    let vb = control::value_bits(spec);
    let _ = writeln!(o, "{ind}    tb__ctl_exp = tb__ctl_word[{}:40];", vb + 39);
    let _ = writeln!(o, "{ind}    tb__ctl_val = {vb}'d0;");
    // the count field, above the value
    let cnt = format!("{}:{}", vb + 103, vb + 40);
    let _ = writeln!(o, "{ind}    tb__ctl_pname = \"\";");
    let _ = writeln!(o, "{ind}    case (tb__ctl_word[39:8])");
    for (k, p) in spec.control_out.iter().chain(&spec.status).enumerate() {
        let _ = writeln!(
            o,
            "{ind}        32'd{k}: begin tb__ctl_val[{}:0] = {n}; tb__ctl_pname = \"{n}\"; end",
            p.width - 1,
            n = p.name
        );
    }
    let _ = writeln!(o, "{ind}        default: ;");
    let _ = writeln!(o, "{ind}    endcase");
    let _ = writeln!(o, "{ind}    tb__ctl_n = 64'd0;");
    let _ = writeln!(o, "{ind}    if (tb__ctl_word[7:0] == 8'd{}) begin", op::IN_BEATS);
    let _ = writeln!(o, "{ind}        case (tb__ctl_word[39:8])");
    for i in 0..spec.in_streams.len() {
        let _ = writeln!(o, "{ind}            32'd{i}: tb__ctl_n = tb__i{i}_next + {{63'd0, tb__i{i}_fire}};");
    }
    let _ = writeln!(o, "{ind}            default: ;");
    let _ = writeln!(o, "{ind}        endcase");
    let _ = writeln!(o, "{ind}    end else if (tb__ctl_word[7:0] == 8'd{}) begin", op::OUT_BEATS);
    let _ = writeln!(o, "{ind}        case (tb__ctl_word[39:8])");
    for j in 0..spec.out_streams.len() {
        let _ = writeln!(o, "{ind}            32'd{j}: tb__ctl_n = tb__o{j}_got + {{63'd0, tb__o{j}_fire}};");
    }
    let _ = writeln!(o, "{ind}            default: ;");
    let _ = writeln!(o, "{ind}        endcase");
    let _ = writeln!(o, "{ind}    end");
    let i2 = format!("{ind}        ");
    let _ = writeln!(o, "{ind}    case (tb__ctl_word[7:0])");
    let _ = writeln!(o, "{ind}        8'd{}: begin", op::WAIT);
    let _ = writeln!(o, "{i2}    tb__ctl_timer = tb__ctl_timer + 64'd1;");
    let _ = writeln!(o, "{i2}    if (tb__ctl_timer >= tb__ctl_word[{cnt}]) begin");
    let _ = writeln!(o, "{i2}        tb__ctl_timer = 64'd0;");
    let _ = writeln!(o, "{i2}        tb__ctl_pc = tb__ctl_pc + 64'd1;");
    let _ = writeln!(o, "{i2}    end");
    let _ = writeln!(o, "{i2}    tb__ctl_go = 1'b0;");
    let _ = writeln!(o, "{i2}end");
    let _ = writeln!(o, "{ind}        8'd{}: begin", op::UNTIL);
    let _ = writeln!(o, "{i2}    if (tb__ctl_val === tb__ctl_exp) begin");
    let _ = writeln!(o, "{i2}        tb__ctl_timer = 64'd0;");
    let _ = writeln!(o, "{i2}        tb__ctl_pc = tb__ctl_pc + 64'd1;");
    let _ = writeln!(o, "{i2}    end else begin");
    let _ = writeln!(o, "{i2}        tb__ctl_timer = tb__ctl_timer + 64'd1;");
    let _ = writeln!(o, "{i2}        if (tb__ctl_word[{cnt}] != 64'd0 && tb__ctl_timer >= tb__ctl_word[{cnt}]) begin");
    let _ = writeln!(o, "{i2}            if (tb__ctl_kind == 2'd0) tb__ctl_step = tb__ctl_pc;");
    let _ = writeln!(o, "{i2}            if (tb__ctl_kind == 2'd0) tb__ctl_kind = 2'd2;");
    let _ = writeln!(o, "{i2}        end");
    let _ = writeln!(o, "{i2}        tb__ctl_go = 1'b0;");
    let _ = writeln!(o, "{i2}    end");
    let _ = writeln!(o, "{i2}end");
    let _ = writeln!(o, "{ind}        8'd{}: begin", op::EXPECT);
    let _ = writeln!(o, "{i2}    if (tb__ctl_val !== tb__ctl_exp) begin");
    let _ = writeln!(o, "{i2}        if (tb__ctl_kind == 2'd0) begin");
    let _ = writeln!(o, "{i2}            tb__ctl_kind = 2'd1;");
    let _ = writeln!(o, "{i2}            tb__ctl_step = tb__ctl_pc;");
    let _ = writeln!(o, "{i2}            tb__ctl_got = tb__ctl_val;");
    let _ = writeln!(o, "{i2}            tb__ctl_fname = tb__ctl_pname;");
    let _ = writeln!(o, "{i2}        end");
    let _ = writeln!(o, "{i2}        tb__ctl_go = 1'b0;");
    let _ = writeln!(o, "{i2}    end else begin");
    let _ = writeln!(o, "{i2}        tb__ctl_pc = tb__ctl_pc + 64'd1;");
    let _ = writeln!(o, "{i2}    end");
    let _ = writeln!(o, "{i2}end");
    let _ = writeln!(o, "{ind}        8'd{}: begin", op::SAMPLE);
    let _ = writeln!(o, "{i2}    $display(\"GOT control=%0d value=%0h\", tb__ctl_pc, tb__ctl_val);");
    let _ = writeln!(o, "{i2}    tb__ctl_pc = tb__ctl_pc + 64'd1;");
    let _ = writeln!(o, "{i2}end");
    let _ = writeln!(o, "{ind}        8'd{}, 8'd{}: begin", op::IN_BEATS, op::OUT_BEATS);
    let _ = writeln!(o, "{i2}    if (tb__ctl_n < tb__ctl_word[{cnt}]) tb__ctl_go = 1'b0;");
    let _ = writeln!(o, "{i2}    else tb__ctl_pc = tb__ctl_pc + 64'd1;");
    let _ = writeln!(o, "{i2}end");
    let _ = writeln!(o, "{ind}        default: tb__ctl_go = 1'b0;");
    let _ = writeln!(o, "{ind}    endcase");
    let _ = writeln!(o, "{ind}end");
}

/// The DRAM's outputs of this cycle onto the design's inputs, port by port.
fn dram_outputs(o: &mut String, spec: &TbSpec, ind: &str) {
    for (p, a) in spec.axi.iter().enumerate() {
        let sig = |n: &str| format!("m_axi_{}_{n}", a.name);
        let args: Vec<String> =
            ["arready", "rvalid", "rdata", "rresp", "rlast", "awready", "wready", "bvalid", "bresp"].iter().map(|n| sig(n)).collect();
        let _ = writeln!(o, "{ind}$slamhdl_dram_outputs({p}, {});", args.join(", "));
    }
}

/// Reports what the look point found (after this edge's stream beats).
fn control_report(o: &mut String, spec: &TbSpec, ind: &str) {
    let vb = control::value_bits(spec);
    let _ = writeln!(o, "{ind}if (tb__ctl_kind == 2'd1) begin");
    emit_fail(
        o,
        &format!("{ind}    "),
        &[
            Part::Text("MISMATCH control="),
            Part::Dec("tb__ctl_step"),
            Part::Text(" port="),
            Part::Str("tb__ctl_fname"),
            Part::Text(" cycle="),
            Part::Dec("tb__cycle"),
            Part::Text(" expected="),
            Part::Hex("tb__ctl_exp", vb),
            Part::Text(" got="),
            Part::Hex("tb__ctl_got", vb),
        ],
    );
    let _ = writeln!(o, "{ind}end else if (tb__ctl_kind == 2'd2) begin");
    emit_fail(
        o,
        &format!("{ind}    "),
        &[
            Part::Text("TIMEOUT control="),
            Part::Dec("tb__ctl_step"),
            Part::Text(" op=until cycle="),
            Part::Dec("tb__cycle"),
        ],
    );
    let _ = writeln!(o, "{ind}end");
}

const TB_FUNCTIONS: &str = r#"
    // The keyword of a control-script opcode (crate::control::op).
    function [8*16-1:0] tb__ctl_opname;
        input [7:0] op;
        begin
            case (op)
                8'd1: tb__ctl_opname = "set";
                8'd2: tb__ctl_opname = "wait";
                8'd3: tb__ctl_opname = "until";
                8'd4: tb__ctl_opname = "expect";
                8'd5: tb__ctl_opname = "sample";
                8'd6: tb__ctl_opname = "in_beats";
                8'd7: tb__ctl_opname = "out_beats";
                default: tb__ctl_opname = "end";
            endcase
        end
    endfunction

    // splitmix64 output function (the state advances by tb__GOLDEN per draw).
    function [63:0] tb__mix;
        input [63:0] s;
        reg [63:0] z;
        begin
            z = (s ^ (s >> 30)) * 64'hbf58476d1ce4e5b9;
            z = (z ^ (z >> 27)) * 64'h94d049bb133111eb;
            tb__mix = z ^ (z >> 31);
        end
    endfunction

    // State of the generator of `lane` for `seed`, after its first draw
    // (the harness's Rng::lane).
    function [63:0] tb__lane;
        input [63:0] seed;
        input [63:0] lane;
        begin
            tb__lane = (seed ^ (64'hd1b54a32d192ed03 * (lane + 64'd1))) + tb__GOLDEN;
        end
    endfunction

    // ceil(permille * 2^53 / 1000): a draw (top 53 bits) below it is "true".
    function [63:0] tb__thr;
        input [63:0] permille;
        begin
            tb__thr = ((permille << 53) + 64'd999) / 64'd1000;
        end
    endfunction

    // The low `w` bits of `v` in hex without leading zeros ("0" for 0); a
    // digit with unknown bits prints as x/X (all/some of its bits below `w`)
    // or z/Z.
    task tb__hex;
        input [127:0] v;
        input integer w;
        integer n, b;
        reg lead, allx, allz;
        reg [3:0] d;
        begin
            lead = 1'b1;
            for (n = (w + 3) / 4 - 1; n >= 0; n = n - 1) begin
                d = v[4*n +: 4];
                if (!(lead && n > 0 && d === 4'h0)) begin
                    allx = 1'b1;
                    allz = 1'b1;
                    for (b = 0; b < 4; b = b + 1) begin
                        if (4 * n + b < w) begin
                            if (d[b] !== 1'bx) allx = 1'b0;
                            if (d[b] !== 1'bz) allz = 1'b0;
                        end
                    end
                    if (allx) $write("x");
                    else if (allz) $write("z");
                    else $write("%h", d);
                    lead = 1'b0;
                end
            end
        end
    endtask

"#;

// ---------------------------------------------------------------------------
// Compiling

fn iverilog_cmd() -> String {
    std::env::var("IVERILOG").unwrap_or_else(|_| "iverilog".to_string())
}

fn vvp_cmd() -> String {
    std::env::var("VVP").unwrap_or_else(|_| "vvp".to_string())
}

/// The first line of `iverilog -V` (queried once per process).
pub fn iverilog_version() -> Result<String, CosimError> {
    static VERSION: OnceLock<Result<String, String>> = OnceLock::new();
    VERSION
        .get_or_init(|| {
            let cmd = iverilog_cmd();
            match Command::new(&cmd).arg("-V").stdin(Stdio::null()).output() {
                Ok(o) => {
                    let s = String::from_utf8_lossy(&o.stdout);
                    let line = s.lines().next().unwrap_or("").trim().to_string();
                    if line.contains("Icarus Verilog") {
                        Ok(line)
                    } else {
                        Err(format!("`{cmd} -V` printed no version ({})", o.status))
                    }
                }
                Err(e) => Err(format!("cannot run `{cmd}`: {e}")),
            }
        })
        .clone()
        .map_err(|detail| CosimError::ToolMissing {
            tool: "iverilog".into(),
            detail,
        })
}

/// A compiled bench.
#[derive(Debug, Clone, PartialEq)]
pub struct Compiled {
    /// The `vvp` image (`<dir>/sim`).
    pub sim: PathBuf,
    /// The testbench (`<dir>/tb.v`).
    pub tb: PathBuf,
    /// The image of an earlier compile was reused.
    pub reused: bool,
    /// Wall time of the compile (0 when reused).
    pub seconds: f64,
}

fn absolute(p: &Path) -> Result<PathBuf, CosimError> {
    std::path::absolute(p).map_err(|e| CosimError::io(p, e))
}

/// Writes `<dir>/tb.v` for `spec` and `counts` and compiles it with the
/// RTL into `<dir>/sim`, unless `<dir>/sim.key` shows that the same
/// testbench, RTL (paths and bytes, in order), compiler and flags were
/// compiled already.  Any message of the compiler fails the compile.
pub fn compile(
    rtl_files: &[PathBuf],
    spec: &TbSpec,
    counts: &Counts,
    dir: &Path,
) -> Result<Compiled, CosimError> {
    spec.validate()?;
    if spec.top == "tb" {
        return Err(CosimError::Spec(
            "the Icarus testbench module is `tb`; the DUT must have another name".into(),
        ));
    }
    if counts.inputs.len() != spec.in_streams.len()
        || counts.expected.len() != spec.out_streams.len()
    {
        return Err(CosimError::Spec(format!(
            "counts for {} input / {} output streams, the spec has {} / {}",
            counts.inputs.len(),
            counts.expected.len(),
            spec.in_streams.len(),
            spec.out_streams.len()
        )));
    }
    if rtl_files.is_empty() {
        return Err(CosimError::Spec("no RTL files given".into()));
    }
    let version = iverilog_version()?;
    fs::create_dir_all(dir).map_err(|e| CosimError::io(dir, e))?;
    let dir = absolute(dir)?;
    let tb_text = testbench_v(spec, counts);
    let tb = dir.join(TB_FILE);
    let sim = dir.join(SIM_FILE);
    let key_path = dir.join(SIM_KEY_FILE);

    let mut h = Sha256::new();
    let mut field = |tag: &str, bytes: &[u8]| {
        h.update(tag.as_bytes());
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(bytes);
    };
    field("slamhdl-cosim icarus v1", b"");
    field("tb", tb_text.as_bytes());
    let mut rtl_abs = Vec::new();
    for p in rtl_files {
        let bytes = fs::read(p).map_err(|e| CosimError::io(p, e))?;
        let a = absolute(p)?;
        field("rtl-path", a.to_string_lossy().as_bytes());
        field("rtl-bytes", &bytes);
        rtl_abs.push(a);
    }
    field("iverilog", version.as_bytes());
    field("flags", IVERILOG_FLAGS.join("\u{1f}").as_bytes());
    let key: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();

    let tb_same = fs::read_to_string(&tb).is_ok_and(|t| t == tb_text);
    if tb_same && sim.is_file() && fs::read_to_string(&key_path).is_ok_and(|k| k.trim() == key) {
        return Ok(Compiled {
            sim,
            tb,
            reused: true,
            seconds: 0.0,
        });
    }
    let _ = fs::remove_file(&key_path);
    if !tb_same {
        write_file(&tb, &tb_text)?;
    }
    static TMP: AtomicU64 = AtomicU64::new(0);
    let n = TMP.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!("{SIM_FILE}.tmp-{}-{n}", std::process::id()));
    let started = Instant::now();
    let out = Command::new(iverilog_cmd())
        .args(IVERILOG_FLAGS)
        .arg("-o")
        .arg(&tmp)
        .arg("-s")
        .arg("tb")
        .arg(&tb)
        .args(&rtl_abs)
        .current_dir(&dir)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| CosimError::ToolMissing {
            tool: "iverilog".into(),
            detail: e.to_string(),
        })?;
    let seconds = started.elapsed().as_secs_f64();
    let messages = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    let log = dir.join(LOG_FILE);
    let cmdline = format!(
        "{} {} -o {} -s tb {} {}",
        iverilog_cmd(),
        IVERILOG_FLAGS.join(" "),
        sim.display(),
        tb.display(),
        rtl_abs
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" ")
    );
    write_file(&log, &format!("$ {cmdline}\n{messages}"))?;
    if !out.status.success() || !messages.trim().is_empty() || !tmp.is_file() {
        let _ = fs::remove_file(&tmp);
        let what = if out.status.success() {
            "reported warnings (no warning is waived)"
        } else {
            "failed"
        };
        let lines: Vec<&str> = messages.lines().collect();
        let tail = lines[lines.len().saturating_sub(40)..].join("\n");
        return Err(CosimError::Build {
            top: spec.top.clone(),
            log,
            tail: format!(
                "icarus: `iverilog {}` {what} ({}):\n{tail}",
                IVERILOG_FLAGS.join(" "),
                out.status
            ),
        });
    }
    fs::rename(&tmp, &sim).map_err(|e| CosimError::io(&sim, e))?;
    write_file(&key_path, &format!("{key}\n"))?;
    Ok(Compiled {
        sim,
        tb,
        reused: false,
        seconds,
    })
}

// ---------------------------------------------------------------------------
// Running

/// Options of an Icarus stream run: the one bench's options.  `trace`:
/// as the Verilator harness does with its FST, a failed run is repeated
/// with `+vcd=FILE` (the bench is deterministic), which dumps the DUT until
/// 16 cycles past the failure; the outcome's `fst` field then names this
/// VCD file.  A passing run writes nothing.
pub type IcarusRun = BenchOptions;

/// Everything a run reports.
#[derive(Debug, Clone, PartialEq)]
pub struct IcarusResult {
    /// The outcome (X/Z digits of reported values read as 0).
    pub outcome: StreamOutcome,
    /// The result line as the testbench printed it.
    pub line: String,
    /// The result line contains X or Z digits.
    pub unknown: bool,
    /// Everything `vvp` printed (stdout, then stderr).
    pub output: String,
    /// Wall time of the `vvp` run.
    pub seconds: f64,
    /// The `GOT` lines of the run: a counted stream's beats always, a
    /// compared stream's and the status outputs' with `capture` (X/Z bits
    /// read as 0), as [`crate::verilator::StreamRun::run_capture`] returns
    /// them.
    pub captured: Captured,
}

/// Runs a bench compiled by [`compile`] on the hex files in `dir` (and
/// once more with a VCD if it fails and `o.trace` is set).
pub fn run(o: &BenchOptions, spec: &TbSpec, sim: &Path, dir: &Path) -> Result<IcarusResult, CosimError> {
    o.validate()?;
    let first = run_once(o, spec, sim, dir, None)?;
    let Some(vcd) = o.trace.as_deref().filter(|_| !first.outcome.is_pass()) else {
        return Ok(first);
    };
    let traced = run_once(o, spec, sim, dir, Some(vcd))?;
    let mut output = first.output;
    if traced.line != first.line {
        let _ = writeln!(output, "WARNING the traced re-run diverged: {}", traced.line);
    }
    Ok(IcarusResult { outcome: traced.outcome, output, ..first })
}

fn run_once(o: &BenchOptions, spec: &TbSpec, sim: &Path, dir: &Path, vcd: Option<&Path>) -> Result<IcarusResult, CosimError> {
    let dir = absolute(dir)?;
    let has_dram = crate::memory::prepare_run(&dir, o)?;
    let mut cmd = Command::new(vvp_cmd());
    cmd.arg("-n");
    if has_dram {
        // the DRAM model's VPI tasks (crate::memory)
        let vpi = slamhdl_dram::vpi_module_dir()
            .map_err(|e| CosimError::ToolMissing { tool: "the slamhdl-dram VPI module".into(), detail: e.to_string() })?;
        cmd.arg(format!("-M{}", vpi.display())).arg(format!("-m{}", slamhdl_dram::VPI_MODULE));
    }
    cmd.arg(sim)
        .arg(format!("+vectors={}", dir.display()))
        .arg(format!("+seed={}", o.seed))
        .arg(format!("+idle_threshold={}", threshold(o.idle)))
        .arg(format!("+stall_threshold={}", threshold(o.stall)))
        .arg(format!("+max_cycles={}", o.max_cycles))
        .arg(format!("+reset_cycles={}", o.reset_cycles));
    if o.capture {
        cmd.arg("+capture");
    }
    if let Some(v) = vcd {
        cmd.arg(format!("+vcd={}", absolute(v)?.display()));
    }
    let started = Instant::now();
    let out = cmd
        .current_dir(&dir)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| CosimError::ToolMissing { tool: "vvp".into(), detail: e.to_string() })?;
    let seconds = started.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let output = format!("{stdout}{stderr}");
    let abnormal = || CosimError::Run {
        exe: sim.to_path_buf(),
        status: out.status.code().map_or("killed by a signal".into(), |c| format!("exit code {c}")),
        output: format!("--- stderr ---\n{}\n--- stdout ---\n{}", tail(&stderr, 20), tail(&stdout, 20)),
    };
    if !out.status.success() {
        return Err(abnormal());
    }
    let Some(ResultLine { outcome, line, unknown }) = parse_stream_result(&stdout) else {
        return Err(abnormal());
    };
    let Some(mut captured) = got_lines(spec, &stdout) else {
        return Err(abnormal());
    };
    let outcome = if has_dram {
        let (outcome, report) = crate::memory::finish_run(&dir, outcome, o.seed)?;
        captured.dram = Some(report);
        outcome
    } else {
        outcome
    };
    Ok(IcarusResult { outcome, line, unknown, output, seconds, captured })
}

/// The testbench's `GOT stream=<prefix> tdata=.. [tuser=..] [tlast=..]` and
/// `GOT status=<name> value=..` lines (`None`: a malformed one).
fn got_lines(spec: &TbSpec, stdout: &str) -> Option<Captured> {
    let mut c = Captured { beats: vec![Vec::new(); spec.out_streams.len()], status: Vec::new(), control: Vec::new(), dram: None };
    let mut status = BTreeMap::new();
    for line in stdout.lines() {
        let Some(rest) = line.trim_end().strip_prefix("GOT ") else {
            continue;
        };
        let kv: BTreeMap<&str, &str> = rest.split(' ').filter_map(|w| w.split_once('=')).collect();
        let hex = |k: &str| kv.get(k).map(|v| hex4(v).map(|(v, _)| v));
        if let Some(name) = kv.get("status") {
            status.insert(name.to_string(), hex("value")??);
            continue;
        }
        if let Some(step) = kv.get("control") {
            c.control.push((step.parse().ok()?, hex("value")??));
            continue;
        }
        let j = spec.out_streams.iter().position(|s| Some(&s.prefix.as_str()) == kv.get("stream"))?;
        let mut b = Beat::from_word(hex("tdata")??);
        b.tuser = match hex("tuser") {
            Some(v) => v? == 1,
            None => false,
        };
        b.tlast = match hex("tlast") {
            Some(v) => v? == 1,
            None => false,
        };
        c.beats[j].push(b);
    }
    if !status.is_empty() {
        c.status = spec.status.iter().map(|p| status.get(&p.name).cloned().unwrap_or_default()).collect();
    }
    Some(c)
}

fn tail(text: &str, lines: usize) -> String {
    let v: Vec<&str> = text.lines().collect();
    v[v.len().saturating_sub(lines)..].join("\n")
}

/// Writes the hex files, compiles (or reuses) the bench in `dir` and runs
/// it: the Icarus counterpart of [`crate::verilator::run_stream`].
#[allow(clippy::too_many_arguments)]
pub fn run_stream(
    rtl_files: &[PathBuf],
    spec: &TbSpec,
    vectors: &StreamVectors,
    dir: &Path,
    seed: u64,
    idle: f64,
    stall: f64,
    max_cycles: u64,
) -> Result<StreamOutcome, CosimError> {
    let run = BenchOptions { max_cycles, ..BenchOptions::schedule(seed, idle, stall) };
    Ok(run_stream_with(rtl_files, spec, vectors, dir, &run)?.outcome)
}

/// [`run_stream`] with all options and the full result.
pub fn run_stream_with(
    rtl_files: &[PathBuf],
    spec: &TbSpec,
    vectors: &StreamVectors,
    dir: &Path,
    run: &IcarusRun,
) -> Result<IcarusResult, CosimError> {
    spec.validate()?;
    let counts = write_hex_files(spec, vectors, dir)?;
    let c = compile(rtl_files, spec, &counts, dir)?;
    self::run(run, spec, &c.sim, dir)
}

/// The Icarus counterpart of [`crate::verilator::run_stream_capture`]:
/// feeds the inputs and captures the first `counts[j]` beats of every
/// output stream and the status outputs (`capture` is forced on); the
/// result's [`IcarusResult::captured`] holds them.
pub fn run_stream_capture(
    rtl_files: &[PathBuf],
    spec: &TbSpec,
    vectors: &CaptureVectors,
    dir: &Path,
    run: &IcarusRun,
) -> Result<IcarusResult, CosimError> {
    spec.validate()?;
    let counts = write_capture_hex_files(spec, vectors, dir)?;
    let c = compile(rtl_files, spec, &counts, dir)?;
    self::run(&BenchOptions { capture: true, ..run.clone() }, spec, &c.sim, dir)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::mixed_spec as spec;

    #[test]
    fn layouts_and_packing() {
        let s = spec();
        let l = in_word_layout(&s.in_streams[0], &s.sideband);
        assert_eq!(l.width, 8 + 1 + 17);
        assert_eq!(l.describe(), "[7:0] tdata, [8] tuser, [25:9] mode");
        assert_eq!(pack_hex(&l, &[0xabu32.into(), 1u32.into(), 0x1ffffu32.into()]), "3ffffab");
        assert_eq!(pack_hex(&l, &[Word::ZERO, Word::ZERO, Word::ZERO]), "0000000");
        let l = out_word_layout(&s.out_streams[0]);
        assert_eq!(l.width, 102);
        assert_eq!(pack_hex(&l, &[(1u128 << 99).into(), Word::ZERO, 1u8.into()]).len(), 26);
        assert_eq!(pack_hex(&l, &[(1u128 << 99).into(), Word::ZERO, 1u8.into()]), "28000000000000000000000000");
        let one = WordLayout {
            fields: vec![WordField {
                name: "b".into(),
                lsb: 0,
                width: 1,
            }],
            width: 1,
        };
        assert_eq!(pack_hex(&one, &[1u8.into()]), "1");
    }

    #[test]
    fn testbench_is_deterministic_and_names_every_port() {
        let s = spec();
        let c = Counts {
            inputs: vec![3, 0],
            expected: vec![5],
            ..Default::default()
        };
        let t = testbench_v(&s, &c);
        assert_eq!(t, testbench_v(&s.clone(), &c.clone()));
        assert!(t.contains("module tb;"));
        assert!(t.contains("    dut tb__dut (\n"));
        for p in [
            "s_axis_a_tdata",
            "s_axis_b_tlast",
            "m_axis_tuser",
            "mode",
            "count",
        ] {
            assert!(t.contains(&format!(".{p}({p})")), "{p}");
        }
        assert!(t.contains("reg [25:0] tb__i0_mem [0:2];"));
        assert!(t.contains("reg [33:0] tb__i1_mem [0:0];"));
        assert!(!t.contains("icarus_in_s_axis_b.hex\", tb__dir);"));
        assert!(t.contains("mode = tb__i0_word[25:9];"));
        assert!(!t.contains('\t'));
    }
}
