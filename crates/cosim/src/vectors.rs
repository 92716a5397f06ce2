//! Vector files exchanged between the Rust golden models and the harness.
//!
//! Plain text, one beat (stream benches) or one cycle (cycle benches) per
//! line, fields separated by one space, values in lowercase hexadecimal
//! without `0x` and without leading zeros (`0` is `0`), of any width (a
//! [`Word`]; the field's width is the spec's).  Lines starting
//! with `#` are comments and blank lines are ignored (the writers emit one
//! comment line naming the fields).  Writing is deterministic: the same
//! data gives the same bytes.
//!
//! | file (in the vectors directory) | one line                                  |
//! |---------------------------------|-------------------------------------------|
//! | `in_<prefix>.txt`               | `tdata [tuser] [tlast] [sideband...]`     |
//! | `out_<prefix>.txt` (expected)   | `tdata [tuser] [tlast]`                   |
//! | `status.txt` (expected)         | `name value`                              |
//! | `count_<prefix>.txt` (capture)  | one decimal number: beats to capture      |
//! | `got_<prefix>.txt` (captured)   | `tdata [tuser] [tlast]`                   |
//! | `got_status.txt` (captured)     | `name value`                              |
//! | `control.txt` (control script)  | one step ([`crate::control`])             |
//! | `got_control.txt` (captured)    | `step port value` per `sample` step       |
//! | `inputs.txt` (cycle bench)      | one value per input, in spec order        |
//! | `expected.txt` (cycle bench)    | one value per output, in spec order       |
//!
//! `tuser`/`tlast` are `0`/`1` and present only when the stream has them;
//! sideband values appear only in `in_streams[0]`'s file.
//!
//! An output stream with an `out_` file is compared; one without it needs
//! a `count_` file and is captured: the harness writes the first N beats it
//! delivers into `got_<prefix>.txt` ([`CaptureVectors`],
//! [`crate::verilator::run_stream_capture`]).  The `got_` files are written
//! by the harness; [`format_got_stream`] / [`format_got_status`] give the
//! same bytes.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::control::{ControlScript, CONTROL_FILE};
use crate::memory::MemoryVectors;
use crate::spec::{CycleSpec, ScalarPort, StreamPort, TbSpec};
pub use crate::word::Word;
use crate::CosimError;

/// Status expectations of a stream bench.
pub const STATUS_FILE: &str = "status.txt";
/// Inputs of a cycle bench.
pub const CYCLE_INPUTS_FILE: &str = "inputs.txt";
/// Expected outputs of a cycle bench.
pub const CYCLE_EXPECTED_FILE: &str = "expected.txt";

/// File name of the beats the bench feeds into input stream `prefix`.
pub fn in_stream_file(prefix: &str) -> String {
    format!("in_{prefix}.txt")
}

/// File name of the beats expected on output stream `prefix`.
pub fn out_stream_file(prefix: &str) -> String {
    format!("out_{prefix}.txt")
}

/// File name of the number of beats to capture on output stream `prefix`
/// (read by the harness when [`out_stream_file`] is absent).
pub fn count_file(prefix: &str) -> String {
    format!("count_{prefix}.txt")
}

/// File name of the beats the harness captured on output stream `prefix`.
pub fn got_stream_file(prefix: &str) -> String {
    format!("got_{prefix}.txt")
}

/// Status values captured by the harness (with `--capture`).
pub const GOT_STATUS_FILE: &str = "got_status.txt";

/// One AXI4-Stream beat.  `tuser`/`tlast` are ignored (and must be false)
/// for streams without them; `sideband` is only used for `in_streams[0]`
/// and must then hold one value per sideband port.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct Beat {
    pub tdata: Word,
    pub tuser: bool,
    pub tlast: bool,
    pub sideband: Vec<Word>,
}

impl Beat {
    /// A beat of data `tdata` (at most 128 bits; [`Beat::from_word`] for
    /// any width).
    pub fn new(tdata: u128) -> Self {
        Beat::from_word(tdata.into())
    }

    /// A beat of data `tdata`, of any width.
    pub fn from_word(tdata: Word) -> Self {
        Beat {
            tdata,
            ..Beat::default()
        }
    }

    pub fn with_tuser(mut self, tuser: bool) -> Self {
        self.tuser = tuser;
        self
    }

    pub fn with_tlast(mut self, tlast: bool) -> Self {
        self.tlast = tlast;
        self
    }

    pub fn with_sideband(mut self, sideband: Vec<u128>) -> Self {
        self.sideband = sideband.into_iter().map(Word::from).collect();
        self
    }

    /// [`with_sideband`](Beat::with_sideband) with values of any width.
    pub fn with_sideband_words(mut self, sideband: Vec<Word>) -> Self {
        self.sideband = sideband;
        self
    }
}

pub use crate::hex::{hex, parse_hex};
use crate::hex::fits;

// ---------------------------------------------------------------------------
// Generic line layout

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Value(u32),
    Bit,
}

struct Layout {
    names: Vec<String>,
    kinds: Vec<Kind>,
}

impl Layout {
    fn new() -> Self {
        Layout {
            names: Vec::new(),
            kinds: Vec::new(),
        }
    }

    fn value(&mut self, name: &str, width: u32) {
        self.names.push(name.to_string());
        self.kinds.push(Kind::Value(width));
    }

    fn bit(&mut self, name: &str) {
        self.names.push(name.to_string());
        self.kinds.push(Kind::Bit);
    }

    fn stream(port: &StreamPort, sideband: &[ScalarPort]) -> Self {
        let mut l = Layout::new();
        l.value("tdata", port.tdata_width);
        if port.tuser {
            l.bit("tuser");
        }
        if port.tlast {
            l.bit("tlast");
        }
        for s in sideband {
            l.value(&s.name, s.width);
        }
        l
    }

    fn scalars(ports: &[ScalarPort]) -> Self {
        let mut l = Layout::new();
        for p in ports {
            l.value(&p.name, p.width);
        }
        l
    }

    fn header(&self, what: &str, count: usize) -> String {
        let fields: Vec<String> = self
            .names
            .iter()
            .zip(&self.kinds)
            .map(|(n, k)| match k {
                Kind::Value(w) => format!("{n}[{w}]"),
                Kind::Bit => n.clone(),
            })
            .collect();
        format!(
            "# slamhdl-cosim {what}: {count} lines of: {}\n",
            fields.join(" ")
        )
    }

    fn format_rows(
        &self,
        path: &Path,
        what: &str,
        rows: &[Vec<Word>],
    ) -> Result<String, CosimError> {
        let mut out = self.header(what, rows.len());
        for (i, row) in rows.iter().enumerate() {
            if row.len() != self.kinds.len() {
                return Err(vec_err(
                    path,
                    0,
                    format!(
                        "row {i} has {} fields, expected {}",
                        row.len(),
                        self.kinds.len()
                    ),
                ));
            }
            for (j, (v, k)) in row.iter().zip(&self.kinds).enumerate() {
                let ok = match *k {
                    Kind::Value(w) => fits(v, w),
                    Kind::Bit => v.fits(1),
                };
                if !ok {
                    return Err(vec_err(
                        path,
                        0,
                        format!(
                            "row {i}: value {v:#x} does not fit field `{}`",
                            self.names[j]
                        ),
                    ));
                }
                if j > 0 {
                    out.push(' ');
                }
                let _ = write!(out, "{v:x}");
            }
            out.push('\n');
        }
        Ok(out)
    }

    fn parse_rows(&self, path: &Path, text: &str) -> Result<Vec<Vec<Word>>, CosimError> {
        let mut rows = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split_ascii_whitespace().collect();
            if fields.len() != self.kinds.len() {
                return Err(vec_err(
                    path,
                    n + 1,
                    format!(
                        "{} fields, expected {} ({})",
                        fields.len(),
                        self.kinds.len(),
                        self.names.join(" ")
                    ),
                ));
            }
            let mut row = Vec::with_capacity(fields.len());
            for (j, (f, k)) in fields.iter().zip(&self.kinds).enumerate() {
                let v = parse_hex(f).ok_or_else(|| {
                    vec_err(
                        path,
                        n + 1,
                        format!("field `{}`: `{f}` is not hex", self.names[j]),
                    )
                })?;
                let ok = match *k {
                    Kind::Value(w) => fits(&v, w),
                    Kind::Bit => v.fits(1),
                };
                if !ok {
                    return Err(vec_err(
                        path,
                        n + 1,
                        format!("field `{}`: `{f}` is too wide", self.names[j]),
                    ));
                }
                row.push(v);
            }
            rows.push(row);
        }
        Ok(rows)
    }
}

fn vec_err(path: &Path, line: usize, msg: String) -> CosimError {
    CosimError::Vector {
        path: path.to_path_buf(),
        line,
        msg,
    }
}

fn read_text(path: &Path) -> Result<String, CosimError> {
    fs::read_to_string(path).map_err(|e| CosimError::io(path, e))
}

fn write_text(path: &Path, text: &str) -> Result<(), CosimError> {
    fs::write(path, text).map_err(|e| CosimError::io(path, e))
}

// ---------------------------------------------------------------------------
// Streams

fn beats_to_rows(
    path: &Path,
    port: &StreamPort,
    sideband: &[ScalarPort],
    beats: &[Beat],
) -> Result<Vec<Vec<Word>>, CosimError> {
    beats
        .iter()
        .enumerate()
        .map(|(i, b)| {
            if (b.tuser && !port.tuser) || (b.tlast && !port.tlast) {
                return Err(vec_err(
                    path,
                    0,
                    format!(
                        "beat {i} sets tuser/tlast, which stream `{}` lacks",
                        port.prefix
                    ),
                ));
            }
            if b.sideband.len() != sideband.len() {
                return Err(vec_err(
                    path,
                    0,
                    format!(
                        "beat {i} has {} sideband values, expected {}",
                        b.sideband.len(),
                        sideband.len()
                    ),
                ));
            }
            let mut row = vec![b.tdata.clone()];
            if port.tuser {
                row.push(b.tuser.into());
            }
            if port.tlast {
                row.push(b.tlast.into());
            }
            row.extend_from_slice(&b.sideband);
            Ok(row)
        })
        .collect()
}

fn rows_to_beats(port: &StreamPort, rows: Vec<Vec<Word>>) -> Vec<Beat> {
    rows.into_iter()
        .map(|row| {
            let mut it = row.into_iter();
            let tdata = it.next().unwrap_or_default();
            let tuser = port.tuser && it.next().is_some_and(|v| v == 1);
            let tlast = port.tlast && it.next().is_some_and(|v| v == 1);
            Beat {
                tdata,
                tuser,
                tlast,
                sideband: it.collect(),
            }
        })
        .collect()
}

/// Text of an input-stream file (`sideband` empty except for
/// `in_streams[0]`).
pub fn format_in_stream(
    port: &StreamPort,
    sideband: &[ScalarPort],
    beats: &[Beat],
) -> Result<String, CosimError> {
    let path = PathBuf::from(in_stream_file(&port.prefix));
    let rows = beats_to_rows(&path, port, sideband, beats)?;
    Layout::stream(port, sideband).format_rows(
        &path,
        &format!("input stream {}", port.prefix),
        &rows,
    )
}

/// Text of an expected-output-stream file.
pub fn format_out_stream(port: &StreamPort, beats: &[Beat]) -> Result<String, CosimError> {
    let path = PathBuf::from(out_stream_file(&port.prefix));
    let rows = beats_to_rows(&path, port, &[], beats)?;
    Layout::stream(port, &[]).format_rows(&path, &format!("expected stream {}", port.prefix), &rows)
}

pub fn write_in_stream(
    path: &Path,
    port: &StreamPort,
    sideband: &[ScalarPort],
    beats: &[Beat],
) -> Result<(), CosimError> {
    let rows = beats_to_rows(path, port, sideband, beats)?;
    let text = Layout::stream(port, sideband).format_rows(
        path,
        &format!("input stream {}", port.prefix),
        &rows,
    )?;
    write_text(path, &text)
}

pub fn read_in_stream(
    path: &Path,
    port: &StreamPort,
    sideband: &[ScalarPort],
) -> Result<Vec<Beat>, CosimError> {
    let rows = Layout::stream(port, sideband).parse_rows(path, &read_text(path)?)?;
    Ok(rows_to_beats(port, rows))
}

pub fn write_out_stream(path: &Path, port: &StreamPort, beats: &[Beat]) -> Result<(), CosimError> {
    let rows = beats_to_rows(path, port, &[], beats)?;
    let text = Layout::stream(port, &[]).format_rows(
        path,
        &format!("expected stream {}", port.prefix),
        &rows,
    )?;
    write_text(path, &text)
}

pub fn read_out_stream(path: &Path, port: &StreamPort) -> Result<Vec<Beat>, CosimError> {
    let rows = Layout::stream(port, &[]).parse_rows(path, &read_text(path)?)?;
    Ok(rows_to_beats(port, rows))
}

/// Text of a captured-stream file, byte for byte what the harness writes
/// into `got_<prefix>.txt` (read it back with [`read_out_stream`]).
pub fn format_got_stream(port: &StreamPort, beats: &[Beat]) -> Result<String, CosimError> {
    let path = PathBuf::from(got_stream_file(&port.prefix));
    let rows = beats_to_rows(&path, port, &[], beats)?;
    Layout::stream(port, &[]).format_rows(&path, &format!("captured stream {}", port.prefix), &rows)
}

pub fn write_got_stream(path: &Path, port: &StreamPort, beats: &[Beat]) -> Result<(), CosimError> {
    write_text(path, &format_got_stream(port, beats)?)
}

// ---------------------------------------------------------------------------
// Capture counts

/// The capture count that means "every beat until the control script has
/// finished" (a count file holding `script`): the stream need deliver no
/// given number of beats, none is extra, and each one is captured; a drain
/// cycle bringing one of its beats starts the drain again (the end-of-run
/// rule in [`crate::dslsim`]'s module doc). It needs a control script: the
/// vectors are refused without one. No number of beats can equal it.
pub const UNTIL_SCRIPT: u64 = u64::MAX;

/// The error of capture counts in the [`UNTIL_SCRIPT`] mode without a
/// control script (`None`: the counts are fine), the same on every engine.
pub fn until_script_error(prefixes: &[&str], counts: &[u64], script_steps: usize) -> Option<String> {
    let j = counts.iter().position(|&n| n == UNTIL_SCRIPT)?;
    (script_steps == 0).then(|| {
        format!(
            "output stream {}: capture until the control script ends (count `script`) needs a control script, \
             and there is none",
            prefixes.get(j).copied().unwrap_or("?")
        )
    })
}

/// Writes a count file: the number `n` of beats to capture, or `script`
/// for [`UNTIL_SCRIPT`].
pub fn write_count(path: &Path, n: u64) -> Result<(), CosimError> {
    if n == UNTIL_SCRIPT {
        return write_text(path, "script\n");
    }
    write_text(path, &format!("{n}\n"))
}

/// Reads a count file (one decimal number below [`UNTIL_SCRIPT`], or
/// `script` for it; `#` comments and blank lines are ignored, as in every
/// vector file).
pub fn read_count(path: &Path) -> Result<u64, CosimError> {
    let text = read_text(path)?;
    let mut found: Option<(usize, u64)> = None;
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if let Some((first, _)) = found {
            return Err(vec_err(
                path,
                n + 1,
                format!("a second number (the first is on line {first})"),
            ));
        }
        let v = if line == "script" {
            UNTIL_SCRIPT
        } else {
            line.parse::<u64>()
                .ok()
                .filter(|&v| v != UNTIL_SCRIPT && line.bytes().all(|b| b.is_ascii_digit()))
                .ok_or_else(|| vec_err(path, n + 1, format!("`{line}` is not a decimal number of beats or `script`")))?
        };
        found = Some((n + 1, v));
    }
    found
        .map(|(_, v)| v)
        .ok_or_else(|| vec_err(path, 0, "no number of beats".into()))
}

// ---------------------------------------------------------------------------
// Status

/// Writes `name value` lines, `values[i]` belonging to `ports[i]`.
pub fn write_status(path: &Path, ports: &[ScalarPort], values: &[Word]) -> Result<(), CosimError> {
    write_text(path, &format_status(path, "expected", ports, values)?)
}

/// Text of a captured-status file, byte for byte what the harness writes
/// into `got_status.txt` (read it back with [`read_status`]).
pub fn format_got_status(ports: &[ScalarPort], values: &[Word]) -> Result<String, CosimError> {
    format_status(Path::new(GOT_STATUS_FILE), "captured", ports, values)
}

pub fn write_got_status(path: &Path, ports: &[ScalarPort], values: &[Word]) -> Result<(), CosimError> {
    write_text(path, &format_status(path, "captured", ports, values)?)
}

fn format_status(
    path: &Path,
    what: &str,
    ports: &[ScalarPort],
    values: &[Word],
) -> Result<String, CosimError> {
    if ports.len() != values.len() {
        return Err(vec_err(
            path,
            0,
            format!(
                "{} status values for {} status ports",
                values.len(),
                ports.len()
            ),
        ));
    }
    let mut out = format!(
        "# slamhdl-cosim {what} status: {} lines of: name value\n",
        ports.len()
    );
    for (p, v) in ports.iter().zip(values) {
        if !fits(v, p.width) {
            return Err(vec_err(
                path,
                0,
                format!(
                    "status `{}`: value {v:#x} does not fit {} bits",
                    p.name, p.width
                ),
            ));
        }
        let _ = writeln!(out, "{} {v:x}", p.name);
    }
    Ok(out)
}

/// Reads a status file; every port of `ports` must appear exactly once and
/// no other name may appear.  The result is in `ports` order.
///
/// With no status ports a missing file is fine.
pub fn read_status(path: &Path, ports: &[ScalarPort]) -> Result<Vec<Word>, CosimError> {
    if ports.is_empty() && !path.exists() {
        return Ok(Vec::new());
    }
    let text = read_text(path)?;
    let mut values: Vec<Option<Word>> = vec![None; ports.len()];
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split_ascii_whitespace().collect();
        if fields.len() != 2 {
            return Err(vec_err(path, n + 1, "expected `name value`".into()));
        }
        let idx = ports
            .iter()
            .position(|p| p.name == fields[0])
            .ok_or_else(|| vec_err(path, n + 1, format!("unknown status port `{}`", fields[0])))?;
        let v = parse_hex(fields[1])
            .filter(|v| fits(v, ports[idx].width))
            .ok_or_else(|| vec_err(path, n + 1, format!("bad value `{}`", fields[1])))?;
        if values[idx].replace(v).is_some() {
            return Err(vec_err(
                path,
                n + 1,
                format!("status `{}` given twice", fields[0]),
            ));
        }
    }
    values
        .into_iter()
        .zip(ports)
        .map(|(v, p)| v.ok_or_else(|| vec_err(path, 0, format!("status `{}` missing", p.name))))
        .collect()
}

// ---------------------------------------------------------------------------
// Cycle benches

/// Writes one line per row; `rows[c][i]` is the value of `ports[i]`.
pub fn write_cycle_rows(
    path: &Path,
    ports: &[ScalarPort],
    rows: &[Vec<Word>],
) -> Result<(), CosimError> {
    let text = Layout::scalars(ports).format_rows(path, "cycle vectors", rows)?;
    write_text(path, &text)
}

pub fn read_cycle_rows(path: &Path, ports: &[ScalarPort]) -> Result<Vec<Vec<Word>>, CosimError> {
    Layout::scalars(ports).parse_rows(path, &read_text(path)?)
}

// ---------------------------------------------------------------------------
// Whole directories

/// All vectors of one stream-bench run.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct StreamVectors {
    /// `inputs[i]`: beats fed into `spec.in_streams[i]` (sideband values
    /// only in `inputs[0]`).
    pub inputs: Vec<Vec<Beat>>,
    /// `expected[i]`: beats expected on `spec.out_streams[i]`.
    pub expected: Vec<Vec<Beat>>,
    /// Expected final value of `spec.status[i]`.
    pub status: Vec<Word>,
    /// The control script run alongside the streams (`control.txt`).
    #[serde(default)]
    pub control: ControlScript,
    /// The DRAM's initial and expected images, for a spec with AXI master
    /// ports (`dram_init.hex`, `dram_expected.hex`, [`crate::memory`]).
    #[serde(skip)]
    pub memory: Option<MemoryVectors>,
}

impl StreamVectors {
    /// Writes every file of the bench into `dir` (created if missing).
    pub fn write_dir(&self, spec: &TbSpec, dir: &Path) -> Result<(), CosimError> {
        if self.inputs.len() != spec.in_streams.len()
            || self.expected.len() != spec.out_streams.len()
        {
            return Err(vec_err(
                dir,
                0,
                format!(
                    "{} input / {} expected beat lists for {} input / {} output streams",
                    self.inputs.len(),
                    self.expected.len(),
                    spec.in_streams.len(),
                    spec.out_streams.len()
                ),
            ));
        }
        fs::create_dir_all(dir).map_err(|e| CosimError::io(dir, e))?;
        for (i, (port, beats)) in spec.in_streams.iter().zip(&self.inputs).enumerate() {
            let side: &[ScalarPort] = if i == 0 { &spec.sideband } else { &[] };
            write_in_stream(&dir.join(in_stream_file(&port.prefix)), port, side, beats)?;
        }
        for (port, beats) in spec.out_streams.iter().zip(&self.expected) {
            write_out_stream(&dir.join(out_stream_file(&port.prefix)), port, beats)?;
        }
        write_status(&dir.join(STATUS_FILE), &spec.status, &self.status)?;
        write_control(spec, dir, &self.control)?;
        write_memory(spec, dir, &self.memory)
    }

    /// Reads every file of the bench from `dir`.
    pub fn read_dir(spec: &TbSpec, dir: &Path) -> Result<Self, CosimError> {
        let mut v = StreamVectors::default();
        for (i, port) in spec.in_streams.iter().enumerate() {
            let side: &[ScalarPort] = if i == 0 { &spec.sideband } else { &[] };
            v.inputs.push(read_in_stream(
                &dir.join(in_stream_file(&port.prefix)),
                port,
                side,
            )?);
        }
        for port in &spec.out_streams {
            v.expected.push(read_out_stream(
                &dir.join(out_stream_file(&port.prefix)),
                port,
            )?);
        }
        v.status = read_status(&dir.join(STATUS_FILE), &spec.status)?;
        v.control = read_control(dir)?;
        v.memory = MemoryVectors::read_dir(dir)?;
        Ok(v)
    }
}

/// The vectors of one capture run of a stream bench: input beats, and per
/// output stream how many beats to capture instead of expected beats.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct CaptureVectors {
    /// `inputs[i]`: beats fed into `spec.in_streams[i]` (sideband values
    /// only in `inputs[0]`).
    pub inputs: Vec<Vec<Beat>>,
    /// `counts[j]`: beats to capture on `spec.out_streams[j]` (the run
    /// waits for exactly that many; one more is an extra beat), or
    /// [`UNTIL_SCRIPT`]: every beat until the control script has finished
    /// (which `control` must then hold).
    pub counts: Vec<u64>,
    /// The control script run alongside the streams (`control.txt`).
    #[serde(default)]
    pub control: ControlScript,
    /// The DRAM's initial and expected images, for a spec with AXI master
    /// ports (`dram_init.hex`, `dram_expected.hex`, [`crate::memory`]).
    #[serde(skip)]
    pub memory: Option<MemoryVectors>,
}

impl CaptureVectors {
    /// Writes the `in_` and `count_` files into `dir` (created if missing).
    /// No `out_` or status files are written; ones this spec would read
    /// (`out_<prefix>.txt` of its output streams, `status.txt`) are removed
    /// if present, since the harness would compare them.
    pub fn write_dir(&self, spec: &TbSpec, dir: &Path) -> Result<(), CosimError> {
        if self.inputs.len() != spec.in_streams.len() || self.counts.len() != spec.out_streams.len() {
            return Err(vec_err(
                dir,
                0,
                format!(
                    "{} input beat lists / {} counts for {} input / {} output streams",
                    self.inputs.len(),
                    self.counts.len(),
                    spec.in_streams.len(),
                    spec.out_streams.len()
                ),
            ));
        }
        self.check_until_script(spec).map_err(|msg| vec_err(dir, 0, msg))?;
        fs::create_dir_all(dir).map_err(|e| CosimError::io(dir, e))?;
        for (i, (port, beats)) in spec.in_streams.iter().zip(&self.inputs).enumerate() {
            let side: &[ScalarPort] = if i == 0 { &spec.sideband } else { &[] };
            write_in_stream(&dir.join(in_stream_file(&port.prefix)), port, side, beats)?;
        }
        for (port, &n) in spec.out_streams.iter().zip(&self.counts) {
            remove_if_present(&dir.join(out_stream_file(&port.prefix)))?;
            write_count(&dir.join(count_file(&port.prefix)), n)?;
        }
        remove_if_present(&dir.join(STATUS_FILE))?;
        write_control(spec, dir, &self.control)?;
        write_memory(spec, dir, &self.memory)
    }

    /// Reads the `in_` and `count_` files of the bench from `dir`.
    pub fn read_dir(spec: &TbSpec, dir: &Path) -> Result<Self, CosimError> {
        let mut v = CaptureVectors::default();
        for (i, port) in spec.in_streams.iter().enumerate() {
            let side: &[ScalarPort] = if i == 0 { &spec.sideband } else { &[] };
            v.inputs
                .push(read_in_stream(&dir.join(in_stream_file(&port.prefix)), port, side)?);
        }
        for port in &spec.out_streams {
            v.counts.push(read_count(&dir.join(count_file(&port.prefix)))?);
        }
        v.control = read_control(dir)?;
        v.check_until_script(spec).map_err(|msg| vec_err(dir, 0, msg))?;
        v.memory = MemoryVectors::read_dir(dir)?;
        Ok(v)
    }

    /// A stream captured [`UNTIL_SCRIPT`] without a control script is
    /// refused (the error names the stream).
    pub fn check_until_script(&self, spec: &TbSpec) -> Result<(), String> {
        let prefixes: Vec<&str> = spec.out_streams.iter().map(|p| p.prefix.as_str()).collect();
        match until_script_error(&prefixes, &self.counts, self.control.steps.len()) {
            Some(msg) => Err(msg),
            None => Ok(()),
        }
    }
}

impl StreamVectors {
    /// The capture run with the same inputs that counts as many beats per
    /// output stream as `self` expects.
    pub fn to_capture(&self) -> CaptureVectors {
        CaptureVectors {
            inputs: self.inputs.clone(),
            counts: self.expected.iter().map(|e| e.len() as u64).collect(),
            control: self.control.clone(),
            memory: self.memory.clone(),
        }
    }
}

/// Writes `control.txt` (validated against `spec`), or removes a stale
/// one when the script is empty.
fn write_control(spec: &TbSpec, dir: &Path, script: &ControlScript) -> Result<(), CosimError> {
    let path = dir.join(CONTROL_FILE);
    if script.is_empty() {
        return remove_if_present(&path);
    }
    script.validate(spec)?;
    write_text(&path, &script.format())
}

/// Writes the DRAM's images; a spec with AXI ports needs them, one
/// without must not have them.
fn write_memory(spec: &TbSpec, dir: &Path, memory: &Option<MemoryVectors>) -> Result<(), CosimError> {
    match crate::memory::memory_for(spec, memory.as_ref()) {
        Ok(Some(m)) => m.write_dir(spec, dir),
        Ok(None) => Ok(()),
        Err(msg) => Err(vec_err(dir, 0, msg)),
    }
}

/// Reads `control.txt` if it exists (an empty script otherwise).
fn read_control(dir: &Path) -> Result<ControlScript, CosimError> {
    let path = dir.join(CONTROL_FILE);
    if !path.exists() {
        return Ok(ControlScript::default());
    }
    ControlScript::parse(&path, &read_text(&path)?)
}

fn remove_if_present(path: &Path) -> Result<(), CosimError> {
    match fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(CosimError::io(path, e)),
    }
}

/// All vectors of one cycle-bench run.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct CycleVectors {
    /// `inputs[c][i]`: value of `spec.inputs[i]` in cycle `c`.
    pub inputs: Vec<Vec<Word>>,
    /// `expected[c][i]`: value of `spec.outputs[i]` in cycle `c`, before
    /// the rising edge that ends the cycle.
    pub expected: Vec<Vec<Word>>,
}

impl CycleVectors {
    /// Vectors of values of at most 128 bits.
    pub fn from_u128(inputs: Vec<Vec<u128>>, expected: Vec<Vec<u128>>) -> Self {
        let words = |rows: Vec<Vec<u128>>| rows.into_iter().map(|r| r.into_iter().map(Word::from).collect()).collect();
        CycleVectors { inputs: words(inputs), expected: words(expected) }
    }

    pub fn write_dir(&self, spec: &CycleSpec, dir: &Path) -> Result<(), CosimError> {
        if self.inputs.len() != self.expected.len() {
            return Err(vec_err(
                dir,
                0,
                format!(
                    "{} input rows but {} expected rows",
                    self.inputs.len(),
                    self.expected.len()
                ),
            ));
        }
        fs::create_dir_all(dir).map_err(|e| CosimError::io(dir, e))?;
        write_cycle_rows(&dir.join(CYCLE_INPUTS_FILE), &spec.inputs, &self.inputs)?;
        write_cycle_rows(
            &dir.join(CYCLE_EXPECTED_FILE),
            &spec.outputs,
            &self.expected,
        )
    }

    pub fn read_dir(spec: &CycleSpec, dir: &Path) -> Result<Self, CosimError> {
        Ok(CycleVectors {
            inputs: read_cycle_rows(&dir.join(CYCLE_INPUTS_FILE), &spec.inputs)?,
            expected: read_cycle_rows(&dir.join(CYCLE_EXPECTED_FILE), &spec.outputs)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_round_trip() {
        for v in [0u128, 1, 0xf, 0x10, u64::MAX as u128, u128::MAX, 1 << 100] {
            assert_eq!(parse_hex(&hex(&v.into())), Some(v.into()));
        }
        assert_eq!(hex(&Word::ZERO), "0");
        assert_eq!(hex(&0xABCu32.into()), "abc");
        assert_eq!(parse_hex("00000000000000000000000000000000001"), Some(1u8.into()));
        // any width
        let wide = parse_hex("1ffffffffffffffffffffffffffffffff").unwrap();
        assert_eq!(wide.bit_len(), 129);
        assert_eq!(hex(&wide), "1ffffffffffffffffffffffffffffffff");
        assert_eq!(parse_hex("0x1"), None);
        assert_eq!(parse_hex(""), None);
        assert_eq!(parse_hex("-1"), None);
    }

    #[test]
    fn stream_text_is_exact() {
        let port = StreamPort::new("s", 16).with_tuser().with_tlast();
        let side = [ScalarPort::new("k", 8)];
        let beats = vec![
            Beat::new(0xbeef).with_tuser(true).with_sideband(vec![3]),
            Beat::new(0).with_tlast(true).with_sideband(vec![0xff]),
        ];
        let text = format_in_stream(&port, &side, &beats).unwrap();
        assert_eq!(
            text,
            "# slamhdl-cosim input stream s: 2 lines of: tdata[16] tuser tlast k[8]\nbeef 1 0 3\n0 0 1 ff\n"
        );
        // too wide
        assert!(
            format_in_stream(&port, &side, &[Beat::new(0x10000).with_sideband(vec![0])]).is_err()
        );
        // tlast on a stream without tlast
        let bare = StreamPort::new("s", 8);
        assert!(format_out_stream(&bare, &[Beat::new(1).with_tlast(true)]).is_err());
    }

    #[test]
    fn got_text_is_exact() {
        let port = StreamPort::new("m", 72).with_tlast();
        let beats = vec![Beat::new(1 << 71), Beat::new(0).with_tlast(true)];
        assert_eq!(
            format_got_stream(&port, &beats).unwrap(),
            "# slamhdl-cosim captured stream m: 2 lines of: tdata[72] tlast\n800000000000000000 0\n0 1\n"
        );
        let ports = [ScalarPort::new("a", 8), ScalarPort::new("b", 128)];
        assert_eq!(
            format_got_status(&ports, &[0xffu8.into(), u128::MAX.into()]).unwrap(),
            "# slamhdl-cosim captured status: 2 lines of: name value\na ff\nb ffffffffffffffffffffffffffffffff\n"
        );
        assert_eq!(
            format_got_status(&[], &[]).unwrap(),
            "# slamhdl-cosim captured status: 0 lines of: name value\n"
        );
        assert!(format_got_status(&ports, &[0x100u32.into(), Word::ZERO]).is_err());
        assert_eq!(count_file("m"), "count_m.txt");
        assert_eq!(got_stream_file("m"), "got_m.txt");
    }
}
