//! Running Yosys and turning its output into [`Resources`].

use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::Path;
use std::process::Command;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::cells::{is_latch_type, COMB_TYPES, FF_TYPES, LUTRAM_TYPES, SRL_TYPES};
use crate::depth::{self, Netlist};
use crate::{FlowError, RtlSet};

/// The synthesis command; `{top}` is replaced by the top module.
///
/// * `-family xc7`: 7-series primitives (LUT1..6, MUXF7/8, CARRY4, FD*E,
///   SRL16E/SRLC32E, RAM32M/RAM64M/..., RAMB18E1/RAMB36E1, DSP48E1).
/// * `-flatten`: one module, so cell counts and the depth analysis see the
///   whole design.
/// * `-noiopad -noclkbuf`: no IBUF/OBUF/BUFG, matching Vivado's
///   out-of-context mode where the ports are not pins.
pub const SYNTH_FLAGS_TEMPLATE: &str =
    "synth_xilinx -family xc7 -top {top} -flatten -noiopad -noclkbuf";

/// Run after `synth_xilinx`, before the counts: `opt_merge -share_all`
/// merges identical cells on the same inputs. `synth_xilinx` legalises each
/// flip-flop with an active-low synchronous reset (the DSL's `aresetn`) into
/// an FDRE (active-high R) with an INV of its own, hundreds of INVs of the
/// one net `aresetn` that Vivado's `opt_design` shares; merged, they count
/// once (measured on a correlator core: 351 INV before, 3 after; nothing
/// else changes).
pub const MERGE_PASS: &str = "opt_merge -share_all; opt_clean";

/// Resource estimate and logic depth of one design, from Yosys.
///
/// All counts are **Yosys 0.23 `synth_xilinx` cell counts** of the flattened
/// design, *not* Vivado's post-implementation utilisation: Vivado
/// synthesises the RTL itself (and usually packs somewhat better, e.g. two
/// small functions into one LUT6_2 site, INVs into neighbouring LUTs).
/// Use them to compare designs and to catch gross problems (a RAM that did
/// not become a block RAM, a multiplier that did not become a DSP, a
/// latch); use `vivado/build.tcl` for the numbers that go into a paper.
///
/// Serialises (see [`Resources::to_json`]) with the keys in declaration
/// order; maps are sorted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Resources {
    /// Top module.
    pub top: String,
    /// SHA-256 of the synthesized files, concatenated in `filelist.f` order
    /// ([`rtl_sha256`]): which RTL these figures are of.
    pub rtl_sha256: String,
    /// LUT1..LUT6 cells.
    pub lut1: u32,
    pub lut2: u32,
    pub lut3: u32,
    pub lut4: u32,
    pub lut5: u32,
    pub lut6: u32,
    /// `INV` cells (Yosys maps lone inverters to INV; in Vivado each is a
    /// LUT1 or is absorbed into a neighbouring LUT).
    pub inv: u32,
    /// LUT sites used: `lut1 + ... + lut6 + inv + srl + lutram_luts`.
    /// This is counted from Yosys's cells, not Vivado's "Slice LUTs"; INVs
    /// are counted as LUT1s, so it tends to be an upper bound.
    pub lut_total: u32,
    /// Shift-register LUT cells (SRL16E, SRLC32E, ...); one LUT site each.
    pub srl: u32,
    /// Distributed-RAM cells (RAM32M, RAM64M, RAM32X1D, RAM64X1D,
    /// RAM128X1D, RAM256X1S, ...), counted as cells.
    pub lutram: u32,
    /// LUT sites occupied by those cells (RAM32M/RAM64M/RAM128X1D/RAM256X1S:
    /// 4, RAM16X1D/RAM32X1D/RAM64X1D/RAM128X1S: 2, single-port <= 64 deep: 1).
    pub lutram_luts: u32,
    /// Flip-flops: FDRE + FDSE + FDCE + FDPE (and their `_1` variants).
    pub ff: u32,
    /// CARRY4 cells.
    pub carry4: u32,
    /// DSP48E1 cells.
    pub dsp48e1: u32,
    /// RAMB18E1 cells.
    pub ramb18e1: u32,
    /// RAMB36E1 cells.
    pub ramb36e1: u32,
    /// MUXF7 cells.
    pub muxf7: u32,
    /// MUXF8 cells.
    pub muxf8: u32,
    /// Latch cells.  Always 0 in a returned report: [`run_yosys`] fails
    /// with [`FlowError::Latches`] otherwise.
    pub latches: u32,
    /// Logic depth: the largest number of combinational cells on any path
    /// between timing start and end points of the synthesised netlist --
    /// the same notion as Vivado's "Logic Levels" of a timing path.
    ///
    /// Computed by this crate on the netlist Yosys writes with
    /// `write_json` (see `run_yosys`), as a longest path over a bit-level
    /// graph with per-cell-type timing arcs:
    ///
    /// * start points: top-level inputs, outputs of sequential cells,
    ///   constants and undriven nets; end points: top-level outputs and
    ///   inputs of sequential cells.  Sequential (cut) cells: FD* flip-flops,
    ///   RAMB18E1/RAMB36E1, DSP48E1 unless it has a combinational path (see
    ///   below), and the registered side of SRLs and LUTRAMs.
    /// * each of these cells on the path counts **1**: LUT1..LUT6, INV,
    ///   MUXF7, MUXF8, CARRY4 (every input to every output, so a carry
    ///   chain of n CARRY4 cells counts n), the asynchronous read of a
    ///   LUTRAM (address -> data out; write data/enable are synchronous and
    ///   start no path), the address -> Q read of an SRL (D -> Q is a
    ///   register), and a DSP48E1 only for inputs whose path to P has no
    ///   register enabled (AREG/BREG/CREG/DREG/ADREG/MREG/PREG and the
    ///   control-input registers).  Cell types this crate does not know
    ///   (listed in `other_cells`) count 1 with every input to every output
    ///   (conservative).
    ///
    /// So "3 LUTs between two flip-flops" gives 3, and a LUT7 built as
    /// LUT6 -> MUXF7 counts 2 -- Vivado counts both cells as logic levels,
    /// too.  Net delay and the very different delays of the cells (a CARRY4
    /// hop is much faster than a LUT, a DSP48E1 much slower) are not
    /// modelled.
    pub logic_depth: u32,
    /// The largest number of LUT cells (LUT1..6, INV, LUTRAM read, SRL
    /// read) on any path, i.e. `logic_depth` without MUXF7/MUXF8/CARRY4/DSP
    /// hops.  May come from a different path than `logic_depth`.
    pub lut_levels: u32,
    /// Cross-check from Yosys itself: `ltp` ("longest topological path",
    /// which counts every cell on the path) run on a copy of the netlist
    /// from which every cell except LUT1..6/INV/MUXF7/MUXF8/CARRY4 has been
    /// deleted.  Equal to `logic_depth` unless the deepest path goes
    /// through a LUTRAM/SRL read, a combinational DSP48E1 or an unknown
    /// cell (which `ltp` here cuts); `run_yosys` fails if `ltp_depth >
    /// logic_depth`, which would mean the arc model is wrong.
    pub ltp_depth: u32,
    /// One path achieving `logic_depth`: start net, the cell types on it
    /// (a run of equal types as `TYPE xN`), end point; e.g.
    /// `"r1[0] -> LUT6 x3 -> FDRE(dout).D"` (the D pin of the flip-flop
    /// driving `dout`) or `"count[0] -> INV -> CARRY4 x2 -> FDRE(count[4]).D"`.
    pub critical_path: String,
    /// `ramb36e1 + ramb18e1 / 2` (the Zynq-7020 has 140 RAMB36 sites).
    pub bram36_equiv: f64,
    /// Every other cell type with its count (GND/VCC, unmapped cells, ...).
    pub other_cells: BTreeMap<String, u32>,
    /// Warnings printed by Yosys, in order, without duplicates.
    pub warnings: Vec<String>,
    /// Yosys version string (from `stat -json`), e.g.
    /// `"Yosys 0.23 (git sha1 7ce5011c24b)"`.
    pub yosys_version: String,
    /// The synthesis command that was used (see [`SYNTH_FLAGS_TEMPLATE`]).
    pub tool_flags: String,
}

impl Resources {
    /// Pretty JSON with keys in declaration order, ending in a newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("Resources serialises");
        s.push('\n');
        s
    }
}

/// The Yosys binary used: `$SLAMHDL_YOSYS` if set, otherwise `yosys` from
/// `PATH`.
pub fn yosys_program() -> OsString {
    std::env::var_os("SLAMHDL_YOSYS")
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| OsString::from("yosys"))
}

/// Whether [`yosys_program`] can be started (`yosys -V` succeeds).
pub fn yosys_available() -> bool {
    Command::new(yosys_program())
        .arg("-V")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// A path as a Yosys script argument.  Yosys passes arguments through
/// verbatim (quotes would become part of the file name), so paths must not
/// contain whitespace; [`run_yosys`] checks that for its scratch directory
/// and [`RtlSet::validate`] for the RTL file names.
fn ys_path(p: &Path) -> String {
    p.display().to_string()
}

/// The Yosys script [`run_yosys`] runs, with output files in `work_dir`.
/// RTL file names are relative: Yosys runs with the RTL directory as its
/// current directory.
///
/// ```text
/// read_verilog <file>                # per file, in order (-sv for .sv)
/// synth_xilinx -family xc7 -top <top> -flatten -noiopad -noclkbuf
/// opt_merge -share_all; opt_clean   # one INV per net, not per flip-flop
/// tee -q -o <work>/stat.json stat -json
/// hierarchy -purge_lib               # drop unused library blackboxes
/// write_json <work>/netlist.json     # -> logic depth, latch names
/// select -set comb t:LUT1 ... t:LUT6 t:INV t:MUXF7 t:MUXF8 t:CARRY4
/// delete t:* @comb %d                # cut at every other cell
/// tee -q -o <work>/ltp.txt ltp       # cross-check of the depth
/// ```
pub fn yosys_script(set: &RtlSet, work_dir: &Path) -> String {
    let mut s = String::new();
    for f in &set.files {
        let flag = if f.ends_with(".sv") { " -sv" } else { "" };
        s.push_str(&format!("read_verilog{flag} {f}\n"));
    }
    s.push_str(&SYNTH_FLAGS_TEMPLATE.replace("{top}", &set.top));
    s.push('\n');
    s.push_str(MERGE_PASS);
    s.push('\n');
    s.push_str(&format!(
        "tee -q -o {} stat -json\n",
        ys_path(&work_dir.join("stat.json"))
    ));
    s.push_str("hierarchy -purge_lib\n");
    s.push_str(&format!(
        "write_json {}\n",
        ys_path(&work_dir.join("netlist.json"))
    ));
    let comb: Vec<String> = COMB_TYPES.iter().map(|t| format!("t:{t}")).collect();
    s.push_str(&format!("select -set comb {}\n", comb.join(" ")));
    s.push_str("delete t:* @comb %d\n");
    s.push_str(&format!(
        "tee -q -o {} ltp\n",
        ys_path(&work_dir.join("ltp.txt"))
    ));
    s
}

/// The scratch directory of a run: `slamhdl_io::Scratch`, removed on drop,
/// on error and on SIGINT/SIGTERM.
struct WorkDir(slamhdl_io::Scratch);

impl WorkDir {
    fn new() -> Result<Self, FlowError> {
        let s = slamhdl_io::Scratch::new().map_err(|e| FlowError::io("creating a scratch directory".to_string(), e))?;
        Ok(WorkDir(s))
    }

    fn path(&self) -> &Path {
        self.0.path()
    }
}

/// SHA-256 (64 hex digits) of the files of `set` read from `rtl_dir`,
/// concatenated in `filelist.f` order: the `rtl_sha256` of
/// `resources.json`, which says exactly which RTL was synthesized.
pub fn rtl_sha256(rtl_dir: &Path, set: &RtlSet) -> Result<String, FlowError> {
    let mut all = Vec::new();
    for f in &set.files {
        let p = rtl_dir.join(f);
        all.extend(std::fs::read(&p).map_err(|e| FlowError::io(format!("reading {}", p.display()), e))?);
    }
    Ok(slamhdl_io::manifest::sha256_hex(&all))
}

/// Synthesises `set` (files relative to `rtl_dir`) with Yosys and reports
/// resources and logic depth.  Uses [`yosys_program`].
///
/// Runs `yosys -q -l <tmp>/yosys.log -s <tmp>/synth.ys` in `rtl_dir`, where
/// `synth.ys` is [`yosys_script`]; the scratch directory is removed
/// afterwards.  Then it parses `stat -json` for the cell counts, analyses
/// the `write_json` netlist for latches and logic depth (see
/// [`Resources::logic_depth`]) and parses the `ltp` cross-check.
///
/// Errors: [`FlowError::YosysNotFound`], [`FlowError::YosysFailed`] (with
/// the last 30 lines of the log), [`FlowError::Latches`] if the design
/// infers any latch, [`FlowError::CombinationalLoop`],
/// [`FlowError::Parse`], [`FlowError::InvalidRtlSet`].
pub fn run_yosys(rtl_dir: &Path, set: &RtlSet) -> Result<Resources, FlowError> {
    run_yosys_with(Path::new(&yosys_program()), rtl_dir, set)
}

/// [`run_yosys`] with an explicit Yosys binary.
pub fn run_yosys_with(yosys: &Path, rtl_dir: &Path, set: &RtlSet) -> Result<Resources, FlowError> {
    set.validate()?;
    for f in &set.files {
        let p = rtl_dir.join(f);
        if !p.is_file() {
            return Err(FlowError::io(
                format!("RTL file {}", p.display()),
                std::io::Error::new(std::io::ErrorKind::NotFound, "not found"),
            ));
        }
    }
    let rtl_hash = rtl_sha256(rtl_dir, set)?;
    let work = WorkDir::new()?;
    if work
        .path()
        .display()
        .to_string()
        .chars()
        .any(char::is_whitespace)
    {
        return Err(FlowError::io(
            format!("scratch directory {}", work.path().display()),
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "path contains whitespace, which Yosys scripts cannot quote; set TMPDIR",
            ),
        ));
    }
    let script_path = work.path().join("synth.ys");
    let log_path = work.path().join("yosys.log");
    std::fs::write(&script_path, yosys_script(set, work.path()))
        .map_err(|e| FlowError::io(format!("writing {}", script_path.display()), e))?;

    let spin = slamhdl_io::msg::spinner(format!("yosys: synth_xilinx -family xc7 of {}", rtl_dir.display()));
    let output = slamhdl_io::scratch::output(
        Command::new(yosys).arg("-q").arg("-l").arg(&log_path).arg("-s").arg(&script_path).current_dir(rtl_dir),
    );
    spin.finish_and_clear();
    let output = match output {
        Ok(o) => o,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(FlowError::YosysNotFound {
                program: yosys.display().to_string(),
            })
        }
        Err(e) => return Err(FlowError::io(format!("starting {}", yosys.display()), e)),
    };
    let log = std::fs::read_to_string(&log_path).unwrap_or_default();
    if !output.status.success() {
        // With -q the ERROR line goes to stderr; it is usually also the
        // last line of the log, but not always on a line of its own.
        let stderr = String::from_utf8_lossy(&output.stderr);
        let stdout = String::from_utf8_lossy(&output.stdout);
        let mut extra = String::new();
        for line in stdout.lines().chain(stderr.lines()) {
            let line = line.trim();
            if !line.is_empty() && !log.lines().any(|l| l.trim() == line) {
                extra.push_str(line);
                extra.push('\n');
            }
        }
        let text = format!("{log}\n{extra}");
        return Err(FlowError::YosysFailed {
            status: output.status.to_string(),
            log_tail: tail(text.trim_end(), 30),
        });
    }

    let read = |name: &str| {
        let p = work.path().join(name);
        std::fs::read_to_string(&p)
            .map_err(|e| FlowError::io(format!("reading {}", p.display()), e))
    };
    let stat = parse_stat(&read("stat.json")?)?;
    let netlist_text = read("netlist.json")?;
    let netlist_json: Value = serde_json::from_str(&netlist_text)
        .map_err(|e| parse_err("netlist.json", e.to_string()))?;
    let netlist = Netlist::from_json(&netlist_json, &set.top)?;
    let ltp_depth = parse_ltp(&read("ltp.txt")?)?;

    let mut r = build_resources(set, stat, &netlist, ltp_depth, warnings(&log))?;
    r.rtl_sha256 = rtl_hash;
    Ok(r)
}

/// Counts from `stat -json`.
struct Stat {
    version: String,
    cells: BTreeMap<String, u32>,
}

fn parse_err(what: &str, detail: impl Into<String>) -> FlowError {
    FlowError::Parse {
        what: what.to_string(),
        detail: detail.into(),
    }
}

fn parse_stat(text: &str) -> Result<Stat, FlowError> {
    let v: Value =
        serde_json::from_str(text).map_err(|e| parse_err("stat -json", e.to_string()))?;
    let version = v
        .get("creator")
        .and_then(Value::as_str)
        .ok_or_else(|| parse_err("stat -json", "no \"creator\""))?
        .to_string();
    // With -flatten there is one non-blackbox module; "design" holds the
    // totals when present.
    let scope = match v.get("design") {
        Some(d) => d,
        None => {
            let mods = v
                .get("modules")
                .and_then(Value::as_object)
                .ok_or_else(|| parse_err("stat -json", "no \"design\" or \"modules\""))?;
            if mods.len() != 1 {
                return Err(parse_err(
                    "stat -json",
                    format!("expected 1 module, found {}", mods.len()),
                ));
            }
            mods.values().next().expect("one module")
        }
    };
    let mut cells = BTreeMap::new();
    if let Some(by_type) = scope.get("num_cells_by_type") {
        let by_type = by_type
            .as_object()
            .ok_or_else(|| parse_err("stat -json", "num_cells_by_type is not an object"))?;
        for (t, n) in by_type {
            let n = n
                .as_u64()
                .and_then(|n| u32::try_from(n).ok())
                .ok_or_else(|| parse_err("stat -json", format!("bad count for {t}")))?;
            cells.insert(t.trim_start_matches('\\').to_string(), n);
        }
    }
    Ok(Stat { version, cells })
}

/// Parses `Longest topological path in TOP (length=N):`.
fn parse_ltp(text: &str) -> Result<u32, FlowError> {
    let key = "Longest topological path in ";
    let line = text
        .lines()
        .find(|l| l.contains(key))
        .ok_or_else(|| parse_err("ltp", format!("no line containing `{key}`")))?;
    let start = line
        .find("(length=")
        .ok_or_else(|| parse_err("ltp", format!("no length in `{line}`")))?
        + "(length=".len();
    let rest = &line[start..];
    let end = rest
        .find(')')
        .ok_or_else(|| parse_err("ltp", format!("bad line `{line}`")))?;
    let n: i64 = rest[..end]
        .trim()
        .parse()
        .map_err(|_| parse_err("ltp", format!("bad length in `{line}`")))?;
    // length=-1 for a module without wires.
    Ok(n.max(0) as u32)
}

fn warnings(log: &str) -> Vec<String> {
    let mut seen = std::collections::BTreeSet::new();
    let mut out = Vec::new();
    for line in log.lines() {
        if let Some(w) = line.strip_prefix("Warning: ") {
            let w = w.trim().to_string();
            if seen.insert(w.clone()) {
                out.push(w);
            }
        }
    }
    out
}

fn tail(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

fn build_resources(
    set: &RtlSet,
    stat: Stat,
    netlist: &Netlist,
    ltp_depth: u32,
    warnings: Vec<String>,
) -> Result<Resources, FlowError> {
    // The two views of the same netlist must agree.
    let from_netlist = netlist.cell_type_counts();
    if from_netlist != stat.cells {
        return Err(parse_err(
            "stat -json vs write_json",
            format!(
                "cell counts differ: stat {:?}, netlist {:?}",
                stat.cells, from_netlist
            ),
        ));
    }

    let latch_count: u32 = stat
        .cells
        .iter()
        .filter(|(t, _)| is_latch_type(t))
        .map(|(_, n)| n)
        .sum();
    if latch_count > 0 {
        return Err(FlowError::Latches {
            top: set.top.clone(),
            count: latch_count,
            signals: netlist.latch_signals(),
        });
    }

    let mut r = Resources {
        top: set.top.clone(),
        rtl_sha256: String::new(),
        lut1: 0,
        lut2: 0,
        lut3: 0,
        lut4: 0,
        lut5: 0,
        lut6: 0,
        inv: 0,
        lut_total: 0,
        srl: 0,
        lutram: 0,
        lutram_luts: 0,
        ff: 0,
        carry4: 0,
        dsp48e1: 0,
        ramb18e1: 0,
        ramb36e1: 0,
        muxf7: 0,
        muxf8: 0,
        latches: 0,
        logic_depth: 0,
        lut_levels: 0,
        ltp_depth,
        critical_path: String::new(),
        bram36_equiv: 0.0,
        other_cells: BTreeMap::new(),
        warnings,
        yosys_version: stat.version.clone(),
        tool_flags: format!("{}; {MERGE_PASS}", SYNTH_FLAGS_TEMPLATE.replace("{top}", &set.top)),
    };
    for (t, &n) in &stat.cells {
        match t.as_str() {
            "LUT1" => r.lut1 += n,
            "LUT2" => r.lut2 += n,
            "LUT3" => r.lut3 += n,
            "LUT4" => r.lut4 += n,
            "LUT5" => r.lut5 += n,
            "LUT6" => r.lut6 += n,
            "INV" => r.inv += n,
            "CARRY4" => r.carry4 += n,
            "DSP48E1" => r.dsp48e1 += n,
            "RAMB18E1" => r.ramb18e1 += n,
            "RAMB36E1" => r.ramb36e1 += n,
            "MUXF7" => r.muxf7 += n,
            "MUXF8" => r.muxf8 += n,
            _ if FF_TYPES.contains(&t.as_str()) => r.ff += n,
            _ if SRL_TYPES.contains(&t.as_str()) => r.srl += n,
            _ => {
                if let Some((_, luts)) = LUTRAM_TYPES.iter().find(|(name, _)| *name == t) {
                    r.lutram += n;
                    r.lutram_luts += n * luts;
                } else {
                    r.other_cells.insert(t.clone(), n);
                }
            }
        }
    }
    r.lut_total =
        r.lut1 + r.lut2 + r.lut3 + r.lut4 + r.lut5 + r.lut6 + r.inv + r.srl + r.lutram_luts;
    r.bram36_equiv = f64::from(r.ramb36e1) + f64::from(r.ramb18e1) / 2.0;

    let d = depth::analyse(netlist, &set.top)?;
    r.logic_depth = d.logic_depth;
    r.lut_levels = d.lut_levels;
    r.critical_path = d.critical_path;
    if ltp_depth > r.logic_depth {
        return Err(parse_err(
            "logic depth",
            format!(
                "yosys ltp reports {} combinational cells but the arc analysis found {}; \
                 the timing-arc model is missing a cell type",
                ltp_depth, r.logic_depth
            ),
        ));
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ltp_line() {
        let t = "\n4. Executing LTP pass (find longest path).\n\nLongest topological path in depth3 (length=3):\n    0: \\r1 [35]\n";
        assert_eq!(parse_ltp(t).unwrap(), 3);
        assert_eq!(
            parse_ltp("Longest topological path in x (length=-1):").unwrap(),
            0
        );
        assert!(parse_ltp("nothing").is_err());
    }

    #[test]
    fn tail_lines() {
        assert_eq!(tail("a\nb\nc", 2), "b\nc");
        assert_eq!(tail("a", 5), "a");
    }
}
