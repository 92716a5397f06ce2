//! The per-cycle bench of the Verilator cycle harness ([`crate::harness`],
//! "Cycle harness") as a four-state Verilog-2005 testbench for Icarus.
//!
//! Rule for rule as the harness: reset low for `reset_cycles` cycles with
//! every input 0, then released; in cycle `c` the inputs of row `c` are
//! applied, the outputs are compared (with `!==`, so an X or Z in any bit is
//! a mismatch) before the rising edge, then the clock rises. The result
//! line is the harness's: `PASS cycles=N` or `MISMATCH cycle=<c> port=<name>
//! expected=<hex> got=<hex>`, parsed into the same [`CycleOutcome`].
//!
//! Files in the bench directory: `cycle_in.hex` and `cycle_exp.hex` (one
//! packed word per cycle, read with `$readmemh`: the inputs, respectively
//! the expected outputs, in spec order from bit 0 up), `cycle_tb.v`,
//! `cycle_sim` and `iverilog.log`. The compiler runs with
//! [`super::IVERILOG_FLAGS`] and any message of it fails the run.

use super::{iverilog_cmd, iverilog_version, vvp_cmd, write_file, IVERILOG_FLAGS, LOG_FILE};
use crate::spec::{CycleSpec, ScalarPort};
use crate::vectors::{CycleVectors, Word};
use crate::bench::CycleOutcome;
use crate::CosimError;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The testbench file.
pub const CYCLE_TB_FILE: &str = "cycle_tb.v";
/// The compiled image.
pub const CYCLE_SIM_FILE: &str = "cycle_sim";
/// Packed input rows.
pub const CYCLE_IN_HEX: &str = "cycle_in.hex";
/// Packed expected rows.
pub const CYCLE_EXP_HEX: &str = "cycle_exp.hex";

/// What a cycle run reports: the outcome, the line, and whether it has X/Z digits.
pub type CycleResult = crate::bench::ResultLine<CycleOutcome>;

fn total(ports: &[ScalarPort]) -> u32 {
    ports.iter().map(|p| p.width).sum::<u32>().max(1)
}

/// One packed word: `values[i]` at the offset of port `i`, ports from bit 0
/// up, as `ceil(width / 4)` hex digits.
fn pack(ports: &[ScalarPort], values: &[Word]) -> String {
    let w = total(ports) as usize;
    let mut bits = vec![false; w];
    let mut at = 0usize;
    for (p, v) in ports.iter().zip(values) {
        for b in 0..p.width as usize {
            bits[at + b] = v.bit(b as u32);
        }
        at += p.width as usize;
    }
    let digits = w.div_ceil(4);
    (0..digits)
        .rev()
        .map(|d| {
            let n = (0..4).filter(|k| bits.get(d * 4 + k).copied().unwrap_or(false)).fold(0u32, |acc, k| acc | 1 << k);
            char::from_digit(n, 16).expect("a nibble")
        })
        .collect()
}

/// The testbench for `spec` over `cycles` rows with `reset_cycles` of reset.
pub fn cycle_testbench_v(spec: &CycleSpec, cycles: usize, reset_cycles: u32) -> String {
    let iw = total(&spec.inputs);
    let ow = total(&spec.outputs);
    let n = cycles.max(1);
    let mut t = String::new();
    let _ = writeln!(t, "// Per-cycle bench of `{}` (slamhdl-cosim icarus::cycle).", spec.top);
    let _ = writeln!(t, "`default_nettype none");
    let _ = writeln!(t, "module tb;");
    let _ = writeln!(t, "    reg {} = 1'b0;", spec.clock);
    let _ = writeln!(t, "    reg {} = 1'b0;", spec.reset_n);
    let range = |w: u32| if w == 1 { String::new() } else { format!("[{}:0] ", w - 1) };
    for p in &spec.inputs {
        let _ = writeln!(t, "    reg {}in_{};", range(p.width), p.name);
    }
    for p in &spec.outputs {
        let _ = writeln!(t, "    wire {}out_{};", range(p.width), p.name);
    }
    let _ = writeln!(t, "    reg [{}:0] vin [0:{}];", iw - 1, n - 1);
    let _ = writeln!(t, "    reg [{}:0] vexp [0:{}];", ow - 1, n - 1);
    let _ = writeln!(t, "    integer c;");
    let mut conns = vec![format!("        .{0}({0})", spec.clock), format!("        .{0}({0})", spec.reset_n)];
    conns.extend(spec.inputs.iter().map(|p| format!("        .{0}(in_{0})", p.name)));
    conns.extend(spec.outputs.iter().map(|p| format!("        .{0}(out_{0})", p.name)));
    let _ = writeln!(t, "    {} dut (\n{}\n    );", spec.top, conns.join(",\n"));
    let _ = writeln!(t, "    initial begin");
    let _ = writeln!(t, "        $readmemh(\"{CYCLE_IN_HEX}\", vin);");
    let _ = writeln!(t, "        $readmemh(\"{CYCLE_EXP_HEX}\", vexp);");
    for p in &spec.inputs {
        let _ = writeln!(t, "        in_{} = {}'h0;", p.name, p.width);
    }
    let _ = writeln!(t, "        for (c = 0; c < {reset_cycles}; c = c + 1) begin");
    let _ = writeln!(t, "            #5 {0} = 1'b1; #5 {0} = 1'b0;", spec.clock);
    let _ = writeln!(t, "        end");
    let _ = writeln!(t, "        {} = 1'b1;", spec.reset_n);
    let _ = writeln!(t, "        for (c = 0; c < {cycles}; c = c + 1) begin");
    let mut at = 0;
    for p in &spec.inputs {
        let _ = writeln!(t, "            in_{} = vin[c][{}:{}];", p.name, at + p.width - 1, at);
        at += p.width;
    }
    let _ = writeln!(t, "            #1;");
    let mut at = 0;
    for p in &spec.outputs {
        let sl = format!("vexp[c][{}:{}]", at + p.width - 1, at);
        let _ = writeln!(t, "            if (out_{} !== {sl}) begin", p.name);
        let _ = writeln!(
            t,
            "                $display(\"MISMATCH cycle=%0d port={} expected=%h got=%h\", c, {sl}, out_{});",
            p.name, p.name
        );
        let _ = writeln!(t, "                $finish;");
        let _ = writeln!(t, "            end");
        at += p.width;
    }
    let _ = writeln!(t, "            #4 {0} = 1'b1; #5 {0} = 1'b0;", spec.clock);
    let _ = writeln!(t, "        end");
    let _ = writeln!(t, "        $display(\"PASS cycles=%0d\", c);");
    let _ = writeln!(t, "        $finish;");
    let _ = writeln!(t, "    end");
    let _ = writeln!(t, "endmodule");
    let _ = writeln!(t, "`default_nettype wire");
    t
}

/// Parses the testbench's result line (the one parser of every engine,
/// [`crate::bench::parse_cycle_result`]).
pub fn parse_cycle_result(stdout: &str) -> Option<CycleResult> {
    crate::bench::parse_cycle_result(stdout)
}

/// Writes the bench for `spec` and `vectors` into `dir`, compiles it with
/// `rtl_files` and runs it on Icarus (reset held for 2 cycles, as the
/// Verilator harness's default).
pub fn run_cycle(rtl_files: &[PathBuf], spec: &CycleSpec, vectors: &CycleVectors, dir: &Path) -> Result<CycleResult, CosimError> {
    spec.validate()?;
    if spec.top == "tb" {
        return Err(CosimError::Spec("the Icarus testbench module is `tb`; the DUT must have another name".into()));
    }
    if vectors.inputs.len() != vectors.expected.len() {
        return Err(CosimError::Spec(format!(
            "{} input rows but {} expected rows",
            vectors.inputs.len(),
            vectors.expected.len()
        )));
    }
    iverilog_version()?;
    fs::create_dir_all(dir).map_err(|e| CosimError::io(dir, e))?;
    let dir = std::path::absolute(dir).map_err(|e| CosimError::io(dir, e))?;
    let mut hin = String::new();
    let mut hexp = String::new();
    for (i, e) in vectors.inputs.iter().zip(&vectors.expected) {
        hin.push_str(&pack(&spec.inputs, i));
        hin.push('\n');
        hexp.push_str(&pack(&spec.outputs, e));
        hexp.push('\n');
    }
    write_file(&dir.join(CYCLE_IN_HEX), &hin)?;
    write_file(&dir.join(CYCLE_EXP_HEX), &hexp)?;
    let tb = dir.join(CYCLE_TB_FILE);
    write_file(&tb, &cycle_testbench_v(spec, vectors.inputs.len(), 2))?;
    let sim = dir.join(CYCLE_SIM_FILE);
    let mut rtl_abs = vec![];
    for p in rtl_files {
        rtl_abs.push(std::path::absolute(p).map_err(|e| CosimError::io(p, e))?);
    }
    let out = Command::new(iverilog_cmd())
        .args(IVERILOG_FLAGS)
        .arg("-o")
        .arg(&sim)
        .args(["-s", "tb"])
        .arg(&tb)
        .args(&rtl_abs)
        .current_dir(&dir)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| CosimError::ToolMissing { tool: "iverilog".into(), detail: e.to_string() })?;
    let messages = format!("{}{}", String::from_utf8_lossy(&out.stderr), String::from_utf8_lossy(&out.stdout));
    let log = dir.join(LOG_FILE);
    write_file(&log, &messages)?;
    if !out.status.success() || !messages.trim().is_empty() {
        return Err(CosimError::Build {
            top: spec.top.clone(),
            log,
            tail: format!("icarus: `iverilog {}` reported ({}):\n{messages}", IVERILOG_FLAGS.join(" "), out.status),
        });
    }
    let run = Command::new(vvp_cmd())
        .arg("-n")
        .arg(&sim)
        .current_dir(&dir)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| CosimError::ToolMissing { tool: "vvp".into(), detail: e.to_string() })?;
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    match parse_cycle_result(&stdout) {
        Some(r) if run.status.success() => Ok(r),
        _ => Err(CosimError::Run {
            exe: sim,
            status: run.status.code().map_or("killed by a signal".into(), |c| format!("exit code {c}")),
            output: format!("{stdout}{}", String::from_utf8_lossy(&run.stderr)),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_pack_ports_from_bit_zero() {
        let ports = [ScalarPort::new("a", 3), ScalarPort::new("b", 6)];
        // a = 5 at [2:0], b = 0x21 at [8:3]: 0x21 << 3 | 5 = 0x10d
        assert_eq!(pack(&ports, &[5u8.into(), 0x21u8.into()]), "10d");
        let wide = Word::from_hex(&format!("3{}", "0".repeat(49))).unwrap();
        assert_eq!(pack(&[ScalarPort::new("a", 2), ScalarPort::new("w", 200)], &[1u8.into(), wide]), format!("0c{}1", "0".repeat(48)));
        assert_eq!(pack(&[ScalarPort::new("w", 128)], &[u128::MAX.into()]), "f".repeat(32));
    }

    #[test]
    fn result_lines_parse_with_unknown_digits() {
        let r = parse_cycle_result("noise\nMISMATCH cycle=3 port=y expected=0a got=x1\n").unwrap();
        assert!(r.unknown);
        assert_eq!(
            r.outcome,
            CycleOutcome::Mismatch { cycle: 3, port: "y".into(), expected: 10u8.into(), got: 1u8.into(), fst: None }
        );
        assert_eq!(parse_cycle_result("PASS cycles=7\n").unwrap().outcome, CycleOutcome::Pass { cycles: 7 });
    }
}
