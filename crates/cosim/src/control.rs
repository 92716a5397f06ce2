//! Control ports and the control script: the scalar ports of a top that
//! has both streams and a control interface (start, done, a register
//! write, a counter read at the end of a packet), driven and checked in the
//! same run as its streams, the same way on every engine.
//!
//! A [`TbSpec`] lists the DUT inputs the bench drives
//! ([`TbSpec::control_in`], 0 during reset and until a step sets them) and
//! the DUT outputs it may look at ([`TbSpec::control_out`]). A
//! [`ControlScript`] is a list of [`Step`]s run in order, alongside the
//! streams, from cycle 0 (the first cycle with reset released).
//!
//! # The steps and their timing
//!
//! Each cycle has two points where the script acts: **drive** (with the
//! clock low, when the streams present their beats) and **look** (after
//! the inputs settled, before the rising edge, where handshakes are
//! sampled).
//!
//! 1. `set PORT VALUE` drives a control input from this cycle on. Set steps
//!    only run at the drive point: consecutive sets act in the same cycle;
//!    a set that follows a look step acts in the next cycle.
//! 2. `wait N` (N >= 1) lets N rising edges pass: the step ends at the look
//!    point of its N-th cycle, and the next step starts in the next cycle.
//! 3. `until PORT VALUE TIMEOUT` ends at the look point of the first cycle
//!    in which the control output equals VALUE (it may be the step's first
//!    cycle); a following look step looks in the same cycle. With a TIMEOUT
//!    of 1 or more, a condition still false after TIMEOUT cycles fails
//!    (`TIMEOUT control=..`); 0 means no limit but the run's `max_cycles`.
//! 4. `expect PORT VALUE` compares a control output at the look point of
//!    the cycle it is reached in: a difference is a failure
//!    (`MISMATCH control=K port=.. expected=.. got=..`).
//! 5. `sample PORT` records the value of a control output (or of a status
//!    port) at that look point ([`Captured::control`]: step index and value).
//! 6. `in_beats STREAM N` / `out_beats STREAM N` end at the look point of
//!    the first cycle by whose rising edge input (output) stream STREAM has
//!    transferred at least N beats (events: "after the 100th pixel").
//!
//! Look steps (2–6) run one after the other at the same look point until
//! one has to wait or the next step is a `set`. The run ends as before
//! (every stream done, then the drain cycles, then the status check), and
//! in addition only once the script has finished; a script not finished
//! by `max_cycles` is a `TIMEOUT control=K` naming its current step.
//!
//! # Files
//!
//! `control.txt` in the vectors directory, one step per line in the form
//! above, values in lowercase hex (like every vector file; a
//! [`crate::Word`] of any width: control ports may be as wide as any
//! other port), counts and timeouts in decimal, `#` comments. The
//! Verilator harness reads it; the
//! Icarus testbench gets it encoded as words ([`ControlScript::encode`]);
//! the DSL simulator runs the [`ControlScript`] itself ([`Runner`]).
//!
//! [`Captured::control`]: crate::verilator::Captured::control

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::spec::TbSpec;
use crate::hex::{hex, parse_hex};
use crate::word::Word;
use crate::CosimError;

/// File of the control script in the vectors directory.
pub const CONTROL_FILE: &str = "control.txt";
/// File of the sampled control values the Verilator harness writes.
pub const GOT_CONTROL_FILE: &str = "got_control.txt";

/// One step of a control script (module doc, rules 1–6).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Step {
    /// Drive control input `port` with `value` from this cycle on.
    Set { port: String, value: Word },
    /// Let `cycles` (>= 1) rising edges pass.
    Wait { cycles: u64 },
    /// Wait until control output `port` equals `value`; a failure after
    /// `timeout` cycles (0: no limit of its own).
    Until { port: String, value: Word, timeout: u64 },
    /// Compare control output `port` with `value`.
    Expect { port: String, value: Word },
    /// Record the value of a control output or status port.
    Sample { port: String },
    /// Wait until input stream `stream` (its prefix) has accepted `beats`.
    InBeats { stream: String, beats: u64 },
    /// Wait until output stream `stream` has delivered `beats`.
    OutBeats { stream: String, beats: u64 },
}

impl Step {
    /// `set` (a value of at most 128 bits; the variant takes any [`Word`]).
    pub fn set(port: &str, value: u128) -> Step {
        Step::Set { port: port.into(), value: value.into() }
    }
    /// `wait`.
    pub fn wait(cycles: u64) -> Step {
        Step::Wait { cycles }
    }
    /// `until`.
    pub fn until(port: &str, value: u128, timeout: u64) -> Step {
        Step::Until { port: port.into(), value: value.into(), timeout }
    }
    /// `expect`.
    pub fn expect(port: &str, value: u128) -> Step {
        Step::Expect { port: port.into(), value: value.into() }
    }
    /// `sample`.
    pub fn sample(port: &str) -> Step {
        Step::Sample { port: port.into() }
    }
    /// `in_beats`.
    pub fn in_beats(stream: &str, beats: u64) -> Step {
        Step::InBeats { stream: stream.into(), beats }
    }
    /// `out_beats`.
    pub fn out_beats(stream: &str, beats: u64) -> Step {
        Step::OutBeats { stream: stream.into(), beats }
    }

    /// The step's keyword in `control.txt` and in result lines.
    pub fn keyword(&self) -> &'static str {
        match self {
            Step::Set { .. } => "set",
            Step::Wait { .. } => "wait",
            Step::Until { .. } => "until",
            Step::Expect { .. } => "expect",
            Step::Sample { .. } => "sample",
            Step::InBeats { .. } => "in_beats",
            Step::OutBeats { .. } => "out_beats",
        }
    }
}

/// The steps of AXI4-Lite transactions on the ports `<prefix>_*` of a
/// slave (`s_axi_control`): a host in the control script, one transaction
/// at a time, each channel's VALID held until its READY (legal for any
/// slave: the address, then the data, then the response).
pub mod lite {
    use super::Step;

    /// Cycles a handshake may take before the script fails.
    pub const TIMEOUT: u64 = 1000;

    fn p(prefix: &str, s: &str) -> String {
        format!("{prefix}_{s}")
    }

    /// The ports a script drives (`control_in`) and watches
    /// (`control_out`) for `prefix`.
    pub fn ports(prefix: &str) -> Vec<String> {
        ["awaddr", "awprot", "awvalid", "wdata", "wstrb", "wvalid", "bready", "araddr", "arprot", "arvalid", "rready", "awready", "wready", "bresp", "bvalid", "arready", "rdata", "rresp", "rvalid"]
            .iter()
            .map(|s| p(prefix, s))
            .collect()
    }

    /// A write of `data` to byte address `addr` with all four strobes,
    /// expecting `BRESP` `resp`.
    pub fn write(prefix: &str, addr: u32, data: u32, resp: u128) -> Vec<Step> {
        write_strobed(prefix, addr, data, 0xf, resp)
    }

    /// [`write`] with the byte strobes `strb` (`WSTRB`, 4 bits).
    pub fn write_strobed(prefix: &str, addr: u32, data: u32, strb: u8, resp: u128) -> Vec<Step> {
        vec![
            Step::set(&p(prefix, "awaddr"), u128::from(addr)),
            Step::set(&p(prefix, "awvalid"), 1),
            Step::until(&p(prefix, "awready"), 1, TIMEOUT),
            Step::set(&p(prefix, "awvalid"), 0),
            Step::set(&p(prefix, "wdata"), u128::from(data)),
            Step::set(&p(prefix, "wstrb"), u128::from(strb & 0xf)),
            Step::set(&p(prefix, "wvalid"), 1),
            Step::until(&p(prefix, "wready"), 1, TIMEOUT),
            Step::set(&p(prefix, "wvalid"), 0),
            Step::set(&p(prefix, "bready"), 1),
            Step::until(&p(prefix, "bvalid"), 1, TIMEOUT),
            Step::expect(&p(prefix, "bresp"), resp),
            Step::set(&p(prefix, "bready"), 0),
        ]
    }

    /// A read of byte address `addr`: `RDATA` expected to be `data`, or
    /// sampled when `None`; `RRESP` expected `resp`.
    pub fn read(prefix: &str, addr: u32, data: Option<u32>, resp: u128) -> Vec<Step> {
        vec![
            Step::set(&p(prefix, "araddr"), u128::from(addr)),
            Step::set(&p(prefix, "arvalid"), 1),
            Step::until(&p(prefix, "arready"), 1, TIMEOUT),
            Step::set(&p(prefix, "arvalid"), 0),
            Step::set(&p(prefix, "rready"), 1),
            Step::until(&p(prefix, "rvalid"), 1, TIMEOUT),
            match data {
                Some(d) => Step::expect(&p(prefix, "rdata"), u128::from(d)),
                None => Step::sample(&p(prefix, "rdata")),
            },
            Step::expect(&p(prefix, "rresp"), resp),
            Step::set(&p(prefix, "rready"), 0),
        ]
    }
}

/// A control script: steps run in order (module doc).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct ControlScript {
    pub steps: Vec<Step>,
}

/// Opcodes of an encoded step ([`ControlScript::encode`]).
pub mod op {
    pub const SET: u8 = 1;
    pub const WAIT: u8 = 2;
    pub const UNTIL: u8 = 3;
    pub const EXPECT: u8 = 4;
    pub const SAMPLE: u8 = 5;
    pub const IN_BEATS: u8 = 6;
    pub const OUT_BEATS: u8 = 7;
}

/// A step with its port or stream resolved to an index: `port` indexes
/// `spec.control_in` (set), `spec.control_out` followed by `spec.status`
/// (until, expect, sample), or the streams (in_beats, out_beats).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Encoded {
    pub op: u8,
    pub index: u32,
    pub value: Word,
    /// Cycles (wait), timeout (until) or beats (in_beats, out_beats).
    pub count: u64,
}

impl ControlScript {
    /// A script of these steps.
    pub fn new(steps: Vec<Step>) -> Self {
        ControlScript { steps }
    }

    /// Whether there is no step.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// Checks every step against the spec: ports and streams exist with the
    /// right direction, values fit their ports, waits are at least 1.
    pub fn validate(&self, spec: &TbSpec) -> Result<(), CosimError> {
        self.encode(spec).map(|_| ())
    }

    /// The steps with indices instead of names (checked as in
    /// [`ControlScript::validate`]).
    pub fn encode(&self, spec: &TbSpec) -> Result<Vec<Encoded>, CosimError> {
        let bad = |k: usize, msg: String| CosimError::Spec(format!("control step {k}: {msg}"));
        let looked: Vec<_> = spec.control_out.iter().chain(&spec.status).collect();
        let fits = |w: u32, v: &Word| v.fits(w);
        let mut out = Vec::with_capacity(self.steps.len());
        for (k, s) in self.steps.iter().enumerate() {
            let check_fits = |k: usize, i: usize, value: &Word| {
                if fits(looked[i].width, value) {
                    Ok(())
                } else {
                    Err(bad(k, format!("value {value:#x} does not fit `{}`'s {} bits", looked[i].name, looked[i].width)))
                }
            };
            let find_out = |port: &str| {
                looked.iter().position(|p| p.name == port).ok_or_else(|| {
                    bad(k, format!("`{port}` is not a control output or status port of the spec"))
                })
            };
            let e = match s {
                Step::Set { port, value } => {
                    let i = spec.control_in.iter().position(|p| &p.name == port).ok_or_else(|| {
                        bad(k, format!("`{port}` is not a control input of the spec"))
                    })?;
                    if !fits(spec.control_in[i].width, value) {
                        return Err(bad(k, format!("value {value:#x} does not fit `{port}`'s {} bits", spec.control_in[i].width)));
                    }
                    Encoded { op: op::SET, index: i as u32, value: value.clone(), count: 0 }
                }
                Step::Wait { cycles } => {
                    if *cycles == 0 {
                        return Err(bad(k, "wait needs at least 1 cycle".into()));
                    }
                    Encoded { op: op::WAIT, index: 0, value: Word::ZERO, count: *cycles }
                }
                Step::Until { port, value, timeout } => {
                    let i = find_out(port)?;
                    check_fits(k, i, value)?;
                    Encoded { op: op::UNTIL, index: i as u32, value: value.clone(), count: *timeout }
                }
                Step::Expect { port, value } => {
                    let i = find_out(port)?;
                    check_fits(k, i, value)?;
                    Encoded { op: op::EXPECT, index: i as u32, value: value.clone(), count: 0 }
                }
                Step::Sample { port } => Encoded { op: op::SAMPLE, index: find_out(port)? as u32, value: Word::ZERO, count: 0 },
                Step::InBeats { stream, beats } => {
                    let i = spec.in_streams.iter().position(|p| &p.prefix == stream).ok_or_else(|| {
                        bad(k, format!("`{stream}` is not an input stream of the spec"))
                    })?;
                    Encoded { op: op::IN_BEATS, index: i as u32, value: Word::ZERO, count: *beats }
                }
                Step::OutBeats { stream, beats } => {
                    let i = spec.out_streams.iter().position(|p| &p.prefix == stream).ok_or_else(|| {
                        bad(k, format!("`{stream}` is not an output stream of the spec"))
                    })?;
                    Encoded { op: op::OUT_BEATS, index: i as u32, value: Word::ZERO, count: *beats }
                }
            };
            out.push(e);
        }
        Ok(out)
    }

    /// The text of `control.txt`.
    pub fn format(&self) -> String {
        let mut s = format!("# slamhdl-cosim control script: {} steps\n", self.steps.len());
        for step in &self.steps {
            let _ = match step {
                Step::Set { port, value } => writeln!(s, "set {port} {}", hex(value)),
                Step::Wait { cycles } => writeln!(s, "wait {cycles}"),
                Step::Until { port, value, timeout } => writeln!(s, "until {port} {} {timeout}", hex(value)),
                Step::Expect { port, value } => writeln!(s, "expect {port} {}", hex(value)),
                Step::Sample { port } => writeln!(s, "sample {port}"),
                Step::InBeats { stream, beats } => writeln!(s, "in_beats {stream} {beats}"),
                Step::OutBeats { stream, beats } => writeln!(s, "out_beats {stream} {beats}"),
            };
        }
        s
    }

    /// Parses the text of `control.txt` (`path` names it in errors).
    pub fn parse(path: &Path, text: &str) -> Result<Self, CosimError> {
        let mut steps = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let err = |msg: &str| CosimError::Vector {
                path: path.to_path_buf(),
                line: n + 1,
                msg: format!("{msg}: `{line}`"),
            };
            let w: Vec<&str> = line.split_whitespace().collect();
            let h = |s: &str| parse_hex(s).ok_or_else(|| err("not a hex value"));
            let d = |s: &str| s.parse::<u64>().map_err(|_| err("not a decimal number"));
            let step = match (w[0], w.len()) {
                ("set", 3) => Step::Set { port: w[1].into(), value: h(w[2])? },
                ("wait", 2) => Step::Wait { cycles: d(w[1])? },
                ("until", 4) => Step::Until { port: w[1].into(), value: h(w[2])?, timeout: d(w[3])? },
                ("expect", 3) => Step::Expect { port: w[1].into(), value: h(w[2])? },
                ("sample", 2) => Step::Sample { port: w[1].into() },
                ("in_beats", 3) => Step::InBeats { stream: w[1].into(), beats: d(w[2])? },
                ("out_beats", 3) => Step::OutBeats { stream: w[1].into(), beats: d(w[2])? },
                _ => {
                    return Err(err(
                        "expected `set PORT HEX`, `wait N`, `until PORT HEX TIMEOUT`, `expect PORT HEX`, \
                         `sample PORT`, `in_beats STREAM N` or `out_beats STREAM N`",
                    ))
                }
            };
            steps.push(step);
        }
        Ok(ControlScript { steps })
    }

    /// The script as the words of `icarus_control.hex`: per step
    /// `{count[63:0], value[V-1:0], index[31:0], op[7:0]}` with `V =`
    /// [`value_bits`]`(spec)` (232 bits for ports of at most 128 bits).
    pub fn hex_words(&self, spec: &TbSpec) -> Result<Vec<String>, CosimError> {
        let digits = (value_bits(spec) / 4) as usize;
        Ok(self
            .encode(spec)?
            .iter()
            .map(|e| format!("{:016x}{:0digits$x}{:08x}{:02x}", e.count, e.value, e.index, e.op))
            .collect())
    }
}

/// Width of the value field of an encoded step: 128 bits, or the widest
/// control or status port rounded up to a hex digit when that is wider.
pub fn value_bits(spec: &TbSpec) -> u32 {
    let widest = spec.control_in.iter().chain(&spec.control_out).chain(&spec.status).map(|p| p.width).max().unwrap_or(1);
    widest.div_ceil(4).max(32) * 4
}

/// Width of an encoded step word (see [`ControlScript::hex_words`]).
pub fn word_bits(spec: &TbSpec) -> u32 {
    64 + value_bits(spec) + 32 + 8
}

/// The captured values of `sample` steps as `got_control.txt` holds them:
/// `STEP PORT VALUE` per line.
pub fn format_got_control(spec: &TbSpec, script: &[Encoded], samples: &[(usize, Word)]) -> String {
    let looked: Vec<_> = spec.control_out.iter().chain(&spec.status).collect();
    let mut s = format!("# slamhdl-cosim captured control samples: {} lines of: step port value\n", samples.len());
    for (k, v) in samples {
        let _ = writeln!(s, "{k} {} {}", looked[script[*k].index as usize].name, hex(v));
    }
    s
}

/// Reads `got_control.txt` back (step index and value per line).
pub fn parse_got_control(path: &Path, text: &str) -> Result<Vec<(usize, Word)>, CosimError> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let w: Vec<&str> = line.split_whitespace().collect();
        let parsed = (w.len() == 3).then(|| Some((w[0].parse().ok()?, parse_hex(w[2])?))).flatten();
        out.push(parsed.ok_or_else(|| CosimError::Vector {
            path: path.to_path_buf(),
            line: n + 1,
            msg: format!("expected `STEP PORT HEX`: `{line}`"),
        })?);
    }
    Ok(out)
}

/// What a script step reports to the bench at a look point.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Look {
    /// Nothing to report.
    Ok,
    /// `expect` found `got` instead of its value.
    Mismatch { step: usize, port: usize, expected: Word, got: Word },
    /// `until` ran out of its own timeout.
    Timeout { step: usize },
}

/// The script interpreter of the DSL-simulator bench (the C++ harness and
/// the Icarus testbench implement the same rules, module doc).
#[derive(Debug, Clone)]
pub struct Runner {
    steps: Vec<Encoded>,
    pc: usize,
    timer: u64,
    /// `(step, value)` of every `sample` so far.
    pub samples: Vec<(usize, Word)>,
}

impl Runner {
    /// A runner at the first step.
    pub fn new(steps: Vec<Encoded>) -> Self {
        Runner { steps, pc: 0, timer: 0, samples: Vec::new() }
    }

    /// The current step (== the number of steps once finished).
    pub fn pc(&self) -> usize {
        self.pc
    }

    /// Whether every step has run.
    pub fn finished(&self) -> bool {
        self.pc >= self.steps.len()
    }

    /// The keyword of step `k`.
    pub fn keyword(&self, k: usize) -> &'static str {
        op_keyword(self.steps.get(k).map_or(0, |e| e.op))
    }

    /// The drive point: the consecutive `set` steps, as `(input, value)`.
    pub fn drive(&mut self, mut set: impl FnMut(usize, &Word)) {
        while let Some(e) = self.steps.get(self.pc).filter(|e| e.op == op::SET) {
            set(e.index as usize, &e.value);
            self.pc += 1;
        }
    }

    /// The look point: `get(i)` reads control output (or status) `i`;
    /// `in_done(i)` / `out_done(j)` are the beats each stream transferred
    /// by this cycle's edge.
    pub fn look(
        &mut self,
        mut get: impl FnMut(usize) -> Word,
        in_done: impl Fn(usize) -> u64,
        out_done: impl Fn(usize) -> u64,
    ) -> Look {
        while let Some(e) = self.steps.get(self.pc) {
            let k = self.pc;
            match e.op {
                op::SET => return Look::Ok,
                op::WAIT => {
                    self.timer += 1;
                    if self.timer >= e.count {
                        self.timer = 0;
                        self.pc += 1;
                    }
                    return Look::Ok;
                }
                op::UNTIL => {
                    if get(e.index as usize) == e.value {
                        self.timer = 0;
                        self.pc += 1;
                    } else {
                        self.timer += 1;
                        if e.count != 0 && self.timer >= e.count {
                            return Look::Timeout { step: k };
                        }
                        return Look::Ok;
                    }
                }
                op::EXPECT => {
                    let got = get(e.index as usize);
                    if got != e.value {
                        return Look::Mismatch { step: k, port: e.index as usize, expected: e.value.clone(), got };
                    }
                    self.pc += 1;
                }
                op::SAMPLE => {
                    let v = get(e.index as usize);
                    self.samples.push((k, v));
                    self.pc += 1;
                }
                op::IN_BEATS | op::OUT_BEATS => {
                    let n = if e.op == op::IN_BEATS { in_done(e.index as usize) } else { out_done(e.index as usize) };
                    if n < e.count {
                        return Look::Ok;
                    }
                    self.pc += 1;
                }
                other => unreachable!("control opcode {other} is not produced by encode()"),
            }
        }
        Look::Ok
    }
}

/// The keyword of an opcode (`?` for none).
pub fn op_keyword(op: u8) -> &'static str {
    match op {
        op::SET => "set",
        op::WAIT => "wait",
        op::UNTIL => "until",
        op::EXPECT => "expect",
        op::SAMPLE => "sample",
        op::IN_BEATS => "in_beats",
        op::OUT_BEATS => "out_beats",
        _ => "end",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::{ScalarPort, StreamPort};

    fn spec() -> TbSpec {
        let mut s = TbSpec::new("dut");
        s.in_streams.push(StreamPort::new("s_axis_a", 8));
        s.out_streams.push(StreamPort::new("m_axis_b", 8));
        s.control_in.push(ScalarPort::new("start", 1));
        s.control_out.push(ScalarPort::new("done", 1));
        s.status.push(ScalarPort::new("count", 16));
        s
    }

    #[test]
    fn text_round_trips_and_names_are_checked() {
        let script = ControlScript::new(vec![
            Step::set("start", 1),
            Step::wait(1),
            Step::set("start", 0),
            Step::in_beats("s_axis_a", 3),
            Step::until("done", 1, 100),
            Step::expect("count", 0x2a),
            Step::sample("count"),
            Step::out_beats("m_axis_b", 2),
        ]);
        let text = script.format();
        assert_eq!(ControlScript::parse(Path::new("c"), &text).unwrap(), script);
        let e = script.encode(&spec()).unwrap();
        assert_eq!(e[5], Encoded { op: op::EXPECT, index: 1, value: 0x2au8.into(), count: 0 });
        assert_eq!(script.hex_words(&spec()).unwrap()[0].len() as u32 * 4, word_bits(&spec()));
        assert_eq!(word_bits(&spec()), 232);
        // a wide control port widens the value field
        let mut wide = spec();
        wide.control_in.push(ScalarPort::new("key", 300));
        let k = Word::from_hex(&format!("9{}", "0".repeat(74))).unwrap();
        let ws = ControlScript::new(vec![Step::Set { port: "key".into(), value: k.clone() }]);
        assert_eq!(value_bits(&wide), 300);
        assert_eq!(ws.hex_words(&wide).unwrap()[0].len() as u32 * 4, word_bits(&wide));
        assert_eq!(ControlScript::parse(Path::new("c"), &ws.format()).unwrap(), ws);
        assert!(ControlScript::new(vec![Step::Set { port: "start".into(), value: k }]).validate(&wide).is_err());
        for bad in [
            Step::set("done", 1),
            Step::set("start", 2),
            Step::expect("start", 0),
            Step::wait(0),
            Step::in_beats("m_axis_b", 1),
            Step::out_beats("s_axis_a", 1),
        ] {
            let err = ControlScript::new(vec![bad.clone()]).validate(&spec()).unwrap_err();
            assert!(err.to_string().contains("control step 0"), "{bad:?}: {err}");
        }
        let err = ControlScript::parse(Path::new("c.txt"), "wait\n").unwrap_err();
        assert!(err.to_string().contains("c.txt"), "{err}");
    }

    #[test]
    fn runner_follows_the_timing_rules() {
        let spec = spec();
        let script = ControlScript::new(vec![
            Step::set("start", 1),
            Step::wait(2),
            Step::set("start", 0),
            Step::until("done", 1, 0),
            Step::expect("count", 7),
            Step::sample("count"),
        ]);
        let mut r = Runner::new(script.encode(&spec).unwrap());
        let mut start_log = vec![];
        let mut start = 0;
        // done rises in cycle 5, count is 7 from then on
        for c in 0..10u64 {
            r.drive(|_, v| start = v.low_u128());
            start_log.push(start);
            let look = r.look(|i| Word::from(if c >= 5 { [1u8, 7][i] } else { 0 }), |_| 0, |_| 0);
            assert_eq!(look, Look::Ok);
            if r.finished() {
                assert_eq!(c, 5, "until and the look steps after it end in the cycle done rises");
                break;
            }
        }
        assert_eq!(start_log[..3], [1, 1, 0], "start is high for exactly the 2 cycles of `wait 2`");
        assert_eq!(r.samples, vec![(5, 7u8.into())]);
        // a failing expect and an until's own timeout
        let mut r = Runner::new(ControlScript::new(vec![Step::expect("done", 1)]).encode(&spec).unwrap());
        assert_eq!(r.look(|_| Word::ZERO, |_| 0, |_| 0), Look::Mismatch { step: 0, port: 0, expected: 1u8.into(), got: Word::ZERO });
        let mut r = Runner::new(ControlScript::new(vec![Step::until("done", 1, 3)]).encode(&spec).unwrap());
        let looks: Vec<Look> = (0..3).map(|_| r.look(|_| Word::ZERO, |_| 0, |_| 0)).collect();
        assert_eq!(looks, vec![Look::Ok, Look::Ok, Look::Timeout { step: 0 }]);
    }
}
