//! The one stream bench, described once for every engine (the Verilator
//! C++ harness, the DSL simulator and the Icarus Verilog testbench): its
//! options ([`BenchOptions`]), its random schedule ([`BenchRng`],
//! [`Schedule`]), its results ([`StreamOutcome`], [`CycleOutcome`]) and the
//! one parser of the result lines the harness and the testbench print
//! ([`parse_stream_result`], [`parse_cycle_result`]).
//!
//! # The schedule
//!
//! Cycle 0 is the first cycle with reset released.  Per cycle, input
//! stream `i` draws from its own generator (lane `IN_LANE_BASE + i`) only
//! while it has no beat presented and beats remain: the draw `d` (the top
//! 53 bits of the next splitmix64 output) means "idle" when
//! `d < threshold(idle)`, else the next beat is presented and held until
//! its handshake.  Every output stream `j` (lane `OUT_LANE_BASE + j`)
//! draws once per cycle and drives `tready` low when `d < threshold(stall)`.
//! The generator of a lane is splitmix64 started at
//! `seed ^ (0xd1b54a32d192ed03 * (lane + 1))` (wrapping) with its first
//! output thrown away.  The C++ harness (`cpp/bench_common.hpp`, class
//! `Rng`), the Verilog testbench (`tb__lane` / `tb__mix` in
//! [`crate::icarus`]) and the DSL bench ([`Schedule`]) implement exactly
//! this, so for the same vectors and options the three engines run the
//! same schedule and print the same result line.
//!
//! # The end of a run
//!
//! Once every input beat was accepted and every output stream delivered its
//! expected (or counted) beats, [`DRAIN_CYCLES`] more cycles run, in which
//! an extra beat is a mismatch; `PASS cycles=` counts every cycle after
//! reset up to and including the last one.  A run that is not done by
//! cycle `max_cycles - 1` is a `TIMEOUT` at that cycle.  The whole rule,
//! with the control script and the capture "until the script ends"
//! ([`crate::vectors::UNTIL_SCRIPT`]), is stated in [`crate::dslsim`]'s
//! module doc.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use crate::word::Word;
use crate::CosimError;

/// Cycles after the end of the traffic during which no extra beat may come.
pub const DRAIN_CYCLES: u64 = 64;
/// Default cycles with reset asserted before cycle 0.
pub const RESET_CYCLES: u64 = 2;
/// Default limit of a run.
pub const MAX_CYCLES: u64 = 1_000_000;
/// Lane of the generator of input stream `i`: `IN_LANE_BASE + i`.
pub const IN_LANE_BASE: u64 = 0;
/// Lane of the generator of output stream `j`: `OUT_LANE_BASE + j`.
pub const OUT_LANE_BASE: u64 = 0x10000;

/// The options of a stream bench, the same on every engine.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    /// Seed of the schedule.
    pub seed: u64,
    /// Probability of an idle cycle before each input beat, in [0, 1).
    pub idle: f64,
    /// Probability of tready low per cycle and output stream, in [0, 1).
    pub stall: f64,
    /// The run is a `TIMEOUT` when it is not done by cycle `max_cycles - 1`.
    pub max_cycles: u64,
    /// Cycles with reset asserted before cycle 0.
    pub reset_cycles: u64,
    /// Capture the compared output streams (and the status outputs) too,
    /// not only the counted ones.
    pub capture: bool,
    /// Where to write a waveform when the run fails (an FST on Verilator,
    /// a VCD on Icarus and on the DSL simulator): the failed run is
    /// repeated with tracing until 16 cycles past the failure.
    pub trace: Option<PathBuf>,
    /// The DRAM model behind the design's AXI4 master ports, if it has any
    /// ([`crate::memory`]: its ports, widths and seed come from the spec
    /// and [`BenchOptions::seed`]).
    pub dram: slamhdl_dram::DramOptions,
}

impl Default for BenchOptions {
    /// Seed 1, no idle cycles, no stalls, [`MAX_CYCLES`], [`RESET_CYCLES`],
    /// no capture, no trace.
    fn default() -> Self {
        BenchOptions {
            seed: 1,
            idle: 0.0,
            stall: 0.0,
            max_cycles: MAX_CYCLES,
            reset_cycles: RESET_CYCLES,
            capture: false,
            trace: None,
            dram: slamhdl_dram::DramOptions::default(),
        }
    }
}

impl BenchOptions {
    /// Options with this schedule and the other defaults.
    pub fn schedule(seed: u64, idle: f64, stall: f64) -> Self {
        BenchOptions { seed, idle, stall, ..Default::default() }
    }

    /// Checks that both probabilities are in [0, 1).
    pub fn validate(&self) -> Result<(), CosimError> {
        for (what, p) in [("idle", self.idle), ("stall", self.stall)] {
            if !(0.0..1.0).contains(&p) {
                return Err(CosimError::Spec(format!("{what} probability {p} is not in [0, 1)")));
            }
        }
        Ok(())
    }
}

/// The bench's random generator, bit for bit: splitmix64 with one
/// independent lane per stream (see the module documentation).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BenchRng(u64);

impl BenchRng {
    pub fn new(seed: u64) -> Self {
        BenchRng(seed)
    }

    /// The generator of `lane` for `seed`.
    pub fn lane(seed: u64, lane: u64) -> Self {
        let mut r = BenchRng(seed ^ 0xd1b5_4a32_d192_ed03u64.wrapping_mul(lane.wrapping_add(1)));
        r.next_u64();
        r
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    /// True with probability `p` (never for `p == 0`).
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }
}

/// The integer form of a probability: a draw `d` (the top 53 bits of a
/// splitmix64 output) is "true" when `d < threshold(p)`, which is exactly
/// `d * 2^-53 < p` ([`BenchRng::chance`]).
pub fn threshold(p: f64) -> u64 {
    (p * 9_007_199_254_740_992.0).ceil() as u64
}

/// The schedule of one run: a generator per input and per output stream.
#[derive(Debug, Clone)]
pub struct Schedule {
    idle: f64,
    stall: f64,
    ins: Vec<BenchRng>,
    outs: Vec<BenchRng>,
}

impl Schedule {
    pub fn new(o: &BenchOptions, in_streams: usize, out_streams: usize) -> Self {
        Schedule {
            idle: o.idle,
            stall: o.stall,
            ins: (0..in_streams).map(|i| BenchRng::lane(o.seed, IN_LANE_BASE + i as u64)).collect(),
            outs: (0..out_streams).map(|j| BenchRng::lane(o.seed, OUT_LANE_BASE + j as u64)).collect(),
        }
    }

    /// Input stream `i` without a presented beat stays idle in this cycle
    /// (call only while beats remain).
    pub fn input_idle(&mut self, i: usize) -> bool {
        self.ins[i].chance(self.idle)
    }

    /// Output stream `j` drives tready low in this cycle (call once per
    /// cycle).
    pub fn output_stall(&mut self, j: usize) -> bool {
        self.outs[j].chance(self.stall)
    }
}

/// A field of a stream beat named in a failure report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StreamField {
    Tdata,
    Tuser,
    Tlast,
    /// (protocol failures only) tvalid dropped before the handshake
    Tvalid,
    /// a beat beyond the expected ones
    Extra,
}

impl StreamField {
    pub fn as_str(self) -> &'static str {
        match self {
            StreamField::Tdata => "tdata",
            StreamField::Tuser => "tuser",
            StreamField::Tlast => "tlast",
            StreamField::Tvalid => "tvalid",
            StreamField::Extra => "extra",
        }
    }

    /// The field named in a result line; an input's `tready` (Icarus only:
    /// X while a beat is presented) reads as `Tvalid`.
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "tdata" => StreamField::Tdata,
            "tuser" => StreamField::Tuser,
            "tlast" => StreamField::Tlast,
            "tvalid" | "tready" => StreamField::Tvalid,
            "extra" => StreamField::Extra,
            _ => return None,
        })
    }
}

impl fmt::Display for StreamField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Result of one stream-bench run.  Cycle numbers count from the first
/// cycle with reset released (cycle 0).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StreamOutcome {
    Pass {
        /// Cycles run after reset (including the 64-cycle drain check).
        cycles: u64,
        /// Cycle of the first input handshake (`None`: there was none).
        first_in: Option<u64>,
        /// Cycle of the last output handshake (`None`: there was none).
        last_out: Option<u64>,
        in_beats: u64,
        out_beats: u64,
    },
    /// An output beat differs from the expected one (`field` is the first
    /// differing field in the order tdata, tuser, tlast), or is extra
    /// (`field == Extra`, `expected == None`, `got` = its tdata).
    Mismatch {
        stream: String,
        beat: u64,
        cycle: u64,
        field: StreamField,
        expected: Option<Word>,
        got: Word,
        seed: u64,
        fst: Option<PathBuf>,
    },
    /// A status output has the wrong final value.
    StatusMismatch {
        name: String,
        cycle: u64,
        expected: Word,
        got: Word,
        seed: u64,
        fst: Option<PathBuf>,
    },
    /// The DUT broke the AXI4-Stream rule that a presented beat stays
    /// unchanged until its handshake: `expected` is what it presented in the
    /// previous cycle, `got` what it presents now.
    Protocol {
        stream: String,
        beat: u64,
        cycle: u64,
        field: StreamField,
        expected: Word,
        got: Word,
        seed: u64,
        fst: Option<PathBuf>,
    },
    /// A control script's `expect` step ([`crate::control`]) found another
    /// value on `port`.
    ControlMismatch {
        step: u64,
        port: String,
        cycle: u64,
        expected: Word,
        got: Word,
        seed: u64,
        fst: Option<PathBuf>,
    },
    /// A control script's step did not end: an `until` past its own
    /// timeout, or any step still running at `max_cycles` (`op` is its
    /// keyword).
    ControlTimeout {
        step: u64,
        op: String,
        cycle: u64,
        seed: u64,
        fst: Option<PathBuf>,
    },
    /// The DRAM model found a violation of the AXI4 protocol on the
    /// design's master port `port` ([`crate::memory`]).
    AxiProtocol {
        /// The port's index in `TbSpec::axi`.
        port: usize,
        channel: String,
        rule: String,
        cycle: u64,
        seed: u64,
        fst: Option<PathBuf>,
    },
    /// The run passed, but the DRAM's final image differs from the expected
    /// one at `address` (a value is `None` outside that image).
    MemoryMismatch {
        address: u64,
        expected: Option<u8>,
        got: Option<u8>,
        seed: u64,
    },
    /// By `--max-cycles`, `stream` had delivered (output stream) or
    /// accepted (input stream) only `got` of `expected` beats.
    Timeout {
        stream: String,
        got: u64,
        expected: u64,
        cycle: u64,
        seed: u64,
        fst: Option<PathBuf>,
    },
}

impl StreamOutcome {
    pub fn is_pass(&self) -> bool {
        matches!(self, StreamOutcome::Pass { .. })
    }

    /// The waveform written for a failure, if any.
    pub fn fst(&self) -> Option<&Path> {
        match self {
            StreamOutcome::Pass { .. } => None,
            StreamOutcome::Mismatch { fst, .. }
            | StreamOutcome::StatusMismatch { fst, .. }
            | StreamOutcome::Protocol { fst, .. }
            | StreamOutcome::ControlMismatch { fst, .. }
            | StreamOutcome::ControlTimeout { fst, .. }
            | StreamOutcome::AxiProtocol { fst, .. }
            | StreamOutcome::Timeout { fst, .. } => fst.as_deref(),
            StreamOutcome::MemoryMismatch { .. } => None,
        }
    }
}

fn opt_u(v: Option<u64>) -> String {
    v.map_or("none".into(), |v| v.to_string())
}

/// Formats the outcome like the harness line that produced it.
impl fmt::Display for StreamOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StreamOutcome::Pass { cycles, first_in, last_out, in_beats, out_beats } => write!(
                f,
                "PASS cycles={cycles} first_in={} last_out={} in_beats={in_beats} out_beats={out_beats}",
                opt_u(*first_in),
                opt_u(*last_out)
            ),
            StreamOutcome::Mismatch { stream, beat, cycle, field, expected, got, seed, fst } => {
                let e = expected.as_ref().map_or("none".into(), |e| format!("{e:x}"));
                write!(
                    f,
                    "MISMATCH stream={stream} beat={beat} cycle={cycle} field={field} expected={e} got={got:x} seed={seed}"
                )?;
                fst_suffix(f, fst)
            }
            StreamOutcome::StatusMismatch { name, cycle, expected, got, seed, fst } => {
                write!(f, "MISMATCH status={name} cycle={cycle} expected={expected:x} got={got:x} seed={seed}")?;
                fst_suffix(f, fst)
            }
            StreamOutcome::Protocol { stream, beat, cycle, field, expected, got, seed, fst } => {
                write!(
                    f,
                    "PROTOCOL stream={stream} beat={beat} cycle={cycle} field={field} expected={expected:x} got={got:x} seed={seed}"
                )?;
                fst_suffix(f, fst)
            }
            StreamOutcome::ControlMismatch { step, port, cycle, expected, got, seed, fst } => {
                write!(
                    f,
                    "MISMATCH control={step} port={port} cycle={cycle} expected={expected:x} got={got:x} seed={seed}"
                )?;
                fst_suffix(f, fst)
            }
            StreamOutcome::ControlTimeout { step, op, cycle, seed, fst } => {
                write!(f, "TIMEOUT control={step} op={op} cycle={cycle} seed={seed}")?;
                fst_suffix(f, fst)
            }
            StreamOutcome::AxiProtocol { port, channel, rule, cycle, seed, fst } => {
                write!(f, "PROTOCOL axi={port} channel={channel} rule={rule} cycle={cycle} seed={seed}")?;
                fst_suffix(f, fst)
            }
            StreamOutcome::MemoryMismatch { address, expected, got, seed } => {
                let b = |v: &Option<u8>| v.map_or("none".to_string(), |v| format!("{v:x}"));
                write!(f, "MISMATCH memory={address:x} expected={} got={} seed={seed}", b(expected), b(got))
            }
            StreamOutcome::Timeout { stream, got, expected, cycle, seed, fst } => {
                write!(f, "TIMEOUT stream={stream} got={got} expected={expected} cycle={cycle} seed={seed}")?;
                fst_suffix(f, fst)
            }
        }
    }
}

fn fst_suffix(f: &mut fmt::Formatter<'_>, fst: &Option<PathBuf>) -> fmt::Result {
    match fst {
        Some(p) => write!(f, " (FST {})", p.display()),
        None => Ok(()),
    }
}

/// Result of one cycle-bench run.  Cycle numbers count from the first
/// cycle with reset released (line 0 of the vector files).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CycleOutcome {
    Pass {
        cycles: u64,
    },
    Mismatch {
        cycle: u64,
        port: String,
        expected: Word,
        got: Word,
        fst: Option<PathBuf>,
    },
}

impl CycleOutcome {
    pub fn is_pass(&self) -> bool {
        matches!(self, CycleOutcome::Pass { .. })
    }
}

impl fmt::Display for CycleOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CycleOutcome::Pass { cycles } => write!(f, "PASS cycles={cycles}"),
            CycleOutcome::Mismatch {
                cycle,
                port,
                expected,
                got,
                fst,
            } => {
                write!(
                    f,
                    "MISMATCH cycle={cycle} port={port} expected={expected:x} got={got:x}"
                )?;
                fst_suffix(f, fst)
            }
        }
    }
}

impl StreamOutcome {
    /// The outcome with its waveform file set (a pass has none).
    pub fn with_waveform(mut self, path: Option<PathBuf>) -> Self {
        match &mut self {
            StreamOutcome::Pass { .. } => {}
            StreamOutcome::Mismatch { fst, .. }
            | StreamOutcome::StatusMismatch { fst, .. }
            | StreamOutcome::Protocol { fst, .. }
            | StreamOutcome::ControlMismatch { fst, .. }
            | StreamOutcome::ControlTimeout { fst, .. }
            | StreamOutcome::AxiProtocol { fst, .. }
            | StreamOutcome::Timeout { fst, .. } => *fst = path,
            StreamOutcome::MemoryMismatch { .. } => {}
        }
        self
    }
}

/// A parsed result line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResultLine<T> {
    /// The outcome (X/Z digits of reported values read as 0), with the
    /// waveform file of a following `FST`/`VCD` line.
    pub outcome: T,
    /// The result line as printed.
    pub line: String,
    /// The line has X or Z digits (four-state engines only).
    pub unknown: bool,
}

/// Hex with four-state digits: x/X/z/Z read as 0; the flag says whether
/// there was one.
pub(crate) fn hex4(s: &str) -> Option<(Word, bool)> {
    if s.is_empty() || !s.bytes().all(|b| b.is_ascii_hexdigit() || b"xXzZ".contains(&b)) {
        return None;
    }
    let unknown = s.bytes().any(|b| b"xXzZ".contains(&b));
    let clean: String = s.chars().map(|c| if "xXzZ".contains(c) { '0' } else { c }).collect();
    crate::hex::parse_hex(&clean).map(|v| (v, unknown))
}

/// The fields of one result line.
struct Fields<'a> {
    kv: BTreeMap<&'a str, &'a str>,
    unknown: bool,
}

impl Fields<'_> {
    fn num(&self, k: &str) -> Option<u64> {
        self.kv.get(k)?.parse().ok()
    }
    fn opt_num(&self, k: &str) -> Option<Option<u64>> {
        match *self.kv.get(k)? {
            "none" => Some(None),
            v => v.parse().ok().map(Some),
        }
    }
    fn hex(&mut self, k: &str) -> Option<Word> {
        let (v, u) = hex4(self.kv.get(k)?)?;
        self.unknown |= u;
        Some(v)
    }
    fn text(&self, k: &str) -> Option<String> {
        self.kv.get(k).map(|v| v.to_string())
    }
}

/// The last line of `stdout` that parses as a result (DUT `$display`
/// output may be interleaved), with the file of a following `FST` or `VCD`
/// line.
fn find_result<T>(
    stdout: &str,
    parse: fn(&str, &mut Fields) -> Option<T>,
) -> Option<(ResultLine<T>, Option<PathBuf>)> {
    let mut result = None;
    let mut waveform = None;
    for line in stdout.lines() {
        let line = line.trim_end();
        if let Some(p) = line.strip_prefix("FST ").or_else(|| line.strip_prefix("VCD ")) {
            waveform = Some(PathBuf::from(p));
            continue;
        }
        let mut words = line.split(' ');
        let tag = words.next().unwrap_or("");
        if !matches!(tag, "PASS" | "MISMATCH" | "PROTOCOL" | "TIMEOUT") {
            continue;
        }
        let mut kv = BTreeMap::new();
        let mut ok = true;
        for w in words {
            match w.split_once('=') {
                Some((k, v)) => {
                    kv.insert(k, v);
                }
                None => ok = false,
            }
        }
        if !ok {
            continue;
        }
        let mut f = Fields { kv, unknown: false };
        if let Some(outcome) = parse(tag, &mut f) {
            result = Some(ResultLine { outcome, line: line.to_string(), unknown: f.unknown });
        }
    }
    result.map(|r| (r, waveform))
}

fn stream_line(tag: &str, f: &mut Fields) -> Option<StreamOutcome> {
    Some(match tag {
        "PASS" => StreamOutcome::Pass {
            cycles: f.num("cycles")?,
            first_in: f.opt_num("first_in")?,
            last_out: f.opt_num("last_out")?,
            in_beats: f.num("in_beats")?,
            out_beats: f.num("out_beats")?,
        },
        "MISMATCH" if f.kv.contains_key("control") => StreamOutcome::ControlMismatch {
            step: f.num("control")?,
            port: f.text("port")?,
            cycle: f.num("cycle")?,
            expected: f.hex("expected")?,
            got: f.hex("got")?,
            seed: f.num("seed")?,
            fst: None,
        },
        "TIMEOUT" if f.kv.contains_key("control") => StreamOutcome::ControlTimeout {
            step: f.num("control")?,
            op: f.text("op")?,
            cycle: f.num("cycle")?,
            seed: f.num("seed")?,
            fst: None,
        },
        "MISMATCH" if f.kv.contains_key("status") => StreamOutcome::StatusMismatch {
            name: f.text("status")?,
            cycle: f.num("cycle")?,
            expected: f.hex("expected")?,
            got: f.hex("got")?,
            seed: f.num("seed")?,
            fst: None,
        },
        "MISMATCH" => {
            let field = StreamField::parse(f.kv.get("field")?)?;
            StreamOutcome::Mismatch {
                stream: f.text("stream")?,
                beat: f.num("beat")?,
                cycle: f.num("cycle")?,
                field,
                expected: if field == StreamField::Extra { None } else { Some(f.hex("expected")?) },
                got: f.hex("got")?,
                seed: f.num("seed")?,
                fst: None,
            }
        }
        // the harness's short form (`PROTOCOL axi cycle=..`) or the full one;
        // crate::memory::complete fills in the short one
        "PROTOCOL" if f.kv.contains_key("axi") || f.kv.contains_key("channel") => StreamOutcome::AxiProtocol {
            // `axi=-`: the harness does not know the port
            port: f.num("axi").unwrap_or(0) as usize,
            channel: f.text("channel").unwrap_or_default(),
            rule: f.text("rule").unwrap_or_default(),
            cycle: f.num("cycle")?,
            seed: f.num("seed")?,
            fst: None,
        },
        "PROTOCOL" => StreamOutcome::Protocol {
            stream: f.text("stream")?,
            beat: f.num("beat")?,
            cycle: f.num("cycle")?,
            field: StreamField::parse(f.kv.get("field")?)?,
            expected: f.hex("expected")?,
            got: f.hex("got")?,
            seed: f.num("seed")?,
            fst: None,
        },
        "TIMEOUT" => StreamOutcome::Timeout {
            stream: f.text("stream")?,
            got: f.num("got")?,
            expected: f.num("expected")?,
            cycle: f.num("cycle")?,
            seed: f.num("seed")?,
            fst: None,
        },
        _ => return None,
    })
}

fn cycle_line(tag: &str, f: &mut Fields) -> Option<CycleOutcome> {
    Some(match tag {
        "PASS" => CycleOutcome::Pass { cycles: f.num("cycles")? },
        "MISMATCH" => CycleOutcome::Mismatch {
            cycle: f.num("cycle")?,
            port: f.text("port")?,
            expected: f.hex("expected")?,
            got: f.hex("got")?,
            fst: None,
        },
        _ => return None,
    })
}

/// The result of a stream bench's output, on any engine: `PASS`,
/// `MISMATCH`, `PROTOCOL` or `TIMEOUT` (the last such line), and the
/// waveform of a following `FST FILE` / `VCD FILE` line.
pub fn parse_stream_result(stdout: &str) -> Option<ResultLine<StreamOutcome>> {
    let (mut r, waveform) = find_result(stdout, stream_line)?;
    r.outcome = r.outcome.with_waveform(waveform);
    Some(r)
}

/// The result of a cycle bench's output, on any engine: `PASS cycles=N`
/// or `MISMATCH cycle=.. port=.. expected=.. got=..`.
pub fn parse_cycle_result(stdout: &str) -> Option<ResultLine<CycleOutcome>> {
    let (mut r, waveform) = find_result(stdout, cycle_line)?;
    if let CycleOutcome::Mismatch { fst, .. } = &mut r.outcome {
        *fst = waveform;
    }
    Some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_result_lines_of_every_engine() {
        let out = "hello from $display\nMISMATCH stream=m_axis beat=3 cycle=9 field=tuser expected=1 got=0 seed=5\nFST /tmp/x.fst\n";
        let r = parse_stream_result(out).unwrap();
        assert_eq!(
            r.outcome,
            StreamOutcome::Mismatch {
                stream: "m_axis".into(),
                beat: 3,
                cycle: 9,
                field: StreamField::Tuser,
                expected: Some(1u8.into()),
                got: Word::ZERO,
                seed: 5,
                fst: Some(PathBuf::from("/tmp/x.fst")),
            }
        );
        assert!(!r.unknown);
        let r = parse_stream_result("PASS cycles=10 first_in=none last_out=4 in_beats=0 out_beats=1 seed=2\n").unwrap();
        assert_eq!(r.outcome.to_string(), "PASS cycles=10 first_in=none last_out=4 in_beats=0 out_beats=1");
        let r = parse_stream_result("MISMATCH stream=m beat=8 cycle=20 field=extra expected=none got=ff seed=1\n").unwrap();
        assert!(matches!(r.outcome, StreamOutcome::Mismatch { field: StreamField::Extra, expected: None, ref got, .. } if *got == 0xff));
        let r = parse_stream_result("MISMATCH status=cnt cycle=70 expected=a got=b seed=1\n").unwrap();
                assert!(matches!(r.outcome, StreamOutcome::StatusMismatch { ref expected, ref got, .. } if *expected == 10 && *got == 11));
        for line in [
            "MISMATCH control=4 port=done cycle=12 expected=1 got=0 seed=3",
            "TIMEOUT control=2 op=until cycle=40 seed=3",
        ] {
            let r = parse_stream_result(&format!("{line}\n")).unwrap();
            assert_eq!(r.outcome.to_string(), line);
        }
        let r = parse_stream_result("TIMEOUT stream=m got=3 expected=4 cycle=99 seed=1\n").unwrap();
        assert!(matches!(r.outcome, StreamOutcome::Timeout { got: 3, expected: 4, cycle: 99, .. }));
        assert!(parse_stream_result("PASS cycles=x\n").is_none());
        // Four-state digits (Icarus) read as 0 and set `unknown`; a VCD line
        // names the waveform.
        let r = parse_stream_result("x\nMISMATCH stream=m beat=3 cycle=9 field=tdata expected=1f got=1X seed=5\nVCD /tmp/a.vcd\n")
            .unwrap();
        assert!(r.unknown);
        assert!(r.line.ends_with("got=1X seed=5"));
        assert!(matches!(r.outcome, StreamOutcome::Mismatch { ref got, .. } if *got == 0x10));
        assert_eq!(r.outcome.fst(), Some(Path::new("/tmp/a.vcd")));
        let r = parse_stream_result("PROTOCOL stream=s beat=0 cycle=1 field=tready expected=0 got=x seed=1\n").unwrap();
        assert!(matches!(r.outcome, StreamOutcome::Protocol { field: StreamField::Tvalid, ref got, .. } if got.is_zero()));
        assert!(r.unknown);
        let r = parse_cycle_result("MISMATCH cycle=3 port=acc expected=10 got=f\n").unwrap();
        assert_eq!(r.outcome.to_string(), "MISMATCH cycle=3 port=acc expected=10 got=f");
        let r = parse_cycle_result("noise\nMISMATCH cycle=3 port=y expected=0a got=x1\n").unwrap();
        assert!(r.unknown);
        assert_eq!(parse_cycle_result("PASS cycles=7\n").unwrap().outcome, CycleOutcome::Pass { cycles: 7 });
    }

    #[test]
    fn thresholds_match_chance_and_lanes_are_independent() {
        for p in [0.0, 1e-9, 0.2, 0.3, 0.5, 0.999] {
            let t = threshold(p);
            let mut a = BenchRng::lane(9, 3);
            let mut b = BenchRng::lane(9, 3);
            for _ in 0..1000 {
                assert_eq!(a.chance(p), (b.next_u64() >> 11) < t);
            }
        }
        assert_eq!(threshold(0.0), 0);
        assert_eq!(threshold(0.5), 1 << 52);
        // splitmix64 of state 0 + golden gamma: the published first output.
        assert_eq!(BenchRng::new(0).next_u64(), 0xe220_a839_7b1d_cdaf);
        let o = BenchOptions::schedule(7, 0.2, 0.3);
        let mut s = Schedule::new(&o, 2, 1);
        let mut i0 = BenchRng::lane(7, IN_LANE_BASE);
        let mut i1 = BenchRng::lane(7, IN_LANE_BASE + 1);
        let mut o0 = BenchRng::lane(7, OUT_LANE_BASE);
        for _ in 0..100 {
            assert_eq!(s.input_idle(1), i1.chance(0.2));
            assert_eq!(s.output_stall(0), o0.chance(0.3));
            assert_eq!(s.input_idle(0), i0.chance(0.2));
        }
        assert!(BenchOptions { idle: 1.0, ..Default::default() }.validate().is_err());
        BenchOptions::schedule(1, 0.99, 0.0).validate().unwrap();
    }
}
