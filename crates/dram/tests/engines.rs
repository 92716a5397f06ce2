//! One scenario on the three ways in: the Rust API (the DSL simulator's),
//! the C ABI from a C++ program compiled with `c++` against
//! `include/slamhdl_dram.h` (the Verilator harness's), and the VPI tasks from
//! a Verilog testbench run by Icarus (`vvp -M<dir> -mslamhdl_dram`). The
//! same script master (`common::ScriptMaster`, copied line by line into C++
//! and Verilog) runs on two ports under random stalls and extra latency; the
//! three must give the same cycles, counters, read data and final image.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{run_script, Op, ScriptMaster};
use serde_json::Value;
use slamhdl_dram::{Dram, DramOptions, MemImage};

fn ops() -> Vec<Vec<Op>> {
    let op = |write, addr, len, aw_delay| Op {
        write,
        addr,
        len,
        aw_delay,
    };
    vec![
        vec![
            op(true, 0x100, 3, 0),
            op(true, 0x200, 0, 3), // W ahead of AW
            op(false, 0x100, 3, 0),
            op(false, 0x1f8, 1, 0), // two blocks
            op(true, 0x100, 1, 1),
            op(false, 0x100, 0, 0),
            op(true, 0x7f0, 5, 2),
        ],
        vec![
            op(false, 0x100, 3, 0), // races port 0's first write
            op(true, 0x300, 15, 0),
            op(false, 0x300, 15, 0),
            op(true, 0x108, 0, 2),
            op(false, 0x100, 3, 0),
            op(false, 0x7f0, 5, 0),
        ],
    ]
}

fn options() -> DramOptions {
    DramOptions {
        ports: 2,
        seed: 11,
        ar_stall_prob: 0.25,
        aw_stall_prob: 0.25,
        w_stall_prob: 0.25,
        read_extra_prob: 0.5,
        read_extra_max: 6,
        write_extra_prob: 0.5,
        write_extra_max: 6,
        ..Default::default()
    }
}

fn image() -> MemImage {
    let mut img = MemImage::zeroed(0, 0x1000);
    for (i, b) in img.bytes[0x100..0x140].iter_mut().enumerate() {
        *b = i as u8 + 1;
    }
    img
}

fn work_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("dram-engines")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes opts.json, image.hex and (from the Rust run) expected.hex; returns
/// the Rust run's (cycles, sums, counters JSON).
fn setup(dir: &Path) -> (u64, Vec<u64>, Value) {
    let opts = options();
    std::fs::write(
        dir.join("opts.json"),
        serde_json::to_string_pretty(&opts).unwrap(),
    )
    .unwrap();
    image().save(&dir.join("image.hex")).unwrap();
    let mut d = Dram::new(opts, image()).unwrap();
    let mut ms: Vec<ScriptMaster> = ops()
        .into_iter()
        .enumerate()
        .map(|(p, o)| ScriptMaster::new(p, o))
        .collect();
    let cycles = run_script(&mut d, &mut ms, 100_000).unwrap_or_else(|v| panic!("{v}"));
    d.image().save(&dir.join("expected.hex")).unwrap();
    let r = d.result(None);
    let counters = serde_json::to_value(&r.counters).unwrap();
    (cycles, ms.iter().map(|m| m.sum).collect(), counters)
}

fn check_result(dir: &Path, cycles: u64, counters: &Value) {
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("result.json")).unwrap()).unwrap();
    assert_eq!(r["ok"], true, "{r}");
    assert_eq!(r["violation"], Value::Null);
    assert_eq!(r["image"]["equal"], true);
    assert_eq!(r["cycles"], cycles);
    assert_eq!(&r["counters"], counters);
    let fin = MemImage::load(&dir.join("final.hex")).unwrap();
    let exp = MemImage::load(&dir.join("expected.hex")).unwrap();
    assert_eq!(fin.first_difference(&exp), None);
}

/// The Rust run is itself sane: the reads saw data, the writes landed, and
/// the scenario exercised stalls (so the agreement means something).
#[test]
fn rust_scenario() {
    let dir = work_dir("rust");
    let (cycles, sums, counters) = setup(&dir);
    assert!(cycles > 100, "{cycles}");
    assert!(sums.iter().all(|&s| s != 0));
    let exp = MemImage::load(&dir.join("expected.hex")).unwrap();
    // Port 1's single-beat write at 0x108 (op 3: strobe 0xff), the last
    // write to those bytes.
    assert_eq!(
        exp.bytes[0x108..0x110],
        common::wdata(1, 3, 0x108, 0).to_le_bytes()
    );
    // Port 0's second write at 0x100 (op 4: strobe 0x3c, bytes 2..=5).
    let w4 = common::wdata(0, 4, 0x100, 0).to_le_bytes();
    assert_eq!(exp.bytes[0x102..0x106], w4[2..6]);
    // Slots, one per touched 32-byte block: port 0: 1 (0x100, 32 bytes) +
    // 1 + 1 + 2 (0x1f8..0x208) + 1 + 1 + 2 (0x7f0..0x820) = 9; port 1: 1 +
    // 4 (0x300, 128 bytes) + 4 + 1 + 1 + 2 = 13.
    assert_eq!(counters["slots_used"], 9 + 13);
    assert_eq!(counters["ports"][0]["read_slots"], 1 + 2 + 1);
    assert_eq!(counters["ports"][1]["write_slots"], 4 + 1);
}

const CPP: &str = r#"
#include "slamhdl_dram.h"
#include <cstdio>
#include <cstring>
#include <vector>

struct Op { int write; uint64_t addr; unsigned len; unsigned aw_delay; };
@OPS@
static uint64_t wdata(unsigned p, unsigned k, uint64_t addr, unsigned i) {
    return ((uint64_t)p << 60) | ((uint64_t)k << 52) | (addr + 8 * (uint64_t)i);
}
static uint16_t wstrb(unsigned k) { return k % 3 == 1 ? 0x3c : 0xff; }

struct Master {
    unsigned port; const Op *ops; unsigned n; unsigned k = 0;
    slamhdl_dram_master_out out{}; unsigned cnt = 0; bool aw_done = false; unsigned beat = 0;
    uint64_t sum = 0;
    Master(unsigned p, const Op *o, unsigned nn) : port(p), ops(o), n(nn) {
        out.rready = 1; out.bready = 1; start();
    }
    bool done() const { return k >= n; }
    void start() {
        if (k >= n) return;
        const Op &op = ops[k];
        if (op.write) {
            out.awaddr = op.addr; out.awlen = op.len; out.awsize = 3; out.awburst = 1;
            out.wdata[0] = wdata(port, k, op.addr, 0); out.wdata[1] = 0;
            out.wstrb = wstrb(k); out.wlast = op.len == 0; out.wvalid = 1;
            cnt = op.aw_delay; out.awvalid = cnt == 0; aw_done = false; beat = 0;
        } else {
            out.araddr = op.addr; out.arlen = op.len; out.arsize = 3; out.arburst = 1;
            out.arvalid = 1;
        }
    }
    void tick(const slamhdl_dram_slave_out &s) {
        if (k >= n) return;
        const Op &op = ops[k];
        slamhdl_dram_master_out cur = out;
        bool fin = false;
        if (op.write) {
            if (cur.awvalid && s.awready) { out.awvalid = 0; aw_done = true; }
            else if (!cur.awvalid && !aw_done) { cnt--; if (cnt == 0) out.awvalid = 1; }
            if (cur.wvalid && s.wready) {
                if (beat == op.len) out.wvalid = 0;
                else { beat++; out.wdata[0] = wdata(port, k, op.addr, beat); out.wlast = beat == op.len; }
            }
            if (s.bvalid) fin = true;
        } else {
            if (cur.arvalid && s.arready) out.arvalid = 0;
            if (s.rvalid) { sum = ((sum << 1) | (sum >> 63)) ^ s.rdata[0]; if (s.rlast) fin = true; }
        }
        if (fin) { k++; start(); }
    }
};

static int errors(const char *opts, const char *image, const char *result) {
    if (slamhdl_dram_open(opts, "no-such-image.hex") != nullptr) return 10;
    if (std::strstr(slamhdl_dram_last_error(), "no-such-image.hex") == nullptr) return 11;
    slamhdl_dram *h = slamhdl_dram_open(opts, image);
    if (!h) { std::fprintf(stderr, "%s\n", slamhdl_dram_last_error()); return 12; }
    slamhdl_dram_master_out m[2] = {};
    if (slamhdl_dram_clock(h, m, 1) != -1) return 13;
    slamhdl_dram_slave_out s;
    if (slamhdl_dram_outputs(h, 2, &s) != -1) return 14;
    if (slamhdl_dram_clock(h, m, 2) != 0) return 15;
    m[1].araddr = 0x40; m[1].arlen = 0; m[1].arsize = 2; m[1].arburst = 1; m[1].arvalid = 1;
    if (slamhdl_dram_clock(h, m, 2) != 1) return 16;
    const char *v = slamhdl_dram_violation(h);
    if (!v || !std::strstr(v, "cycle 1, port 1, channel AR: rule R3 size")) return 17;
    if (slamhdl_dram_clock(h, m, 2) != 1) return 18;
    if (slamhdl_dram_close(h, result, nullptr, nullptr) != 1) return 19;
    return 0;
}

int main(int argc, char **argv) {
    if (argc == 5 && std::strcmp(argv[1], "errors") == 0) return errors(argv[2], argv[3], argv[4]);
    if (argc != 6) return 2;
    slamhdl_dram *h = slamhdl_dram_open(argv[1], argv[2]);
    if (!h) { std::fprintf(stderr, "open: %s\n", slamhdl_dram_last_error()); return 3; }
    unsigned n = slamhdl_dram_ports(h);
    std::vector<Master> ms;
    ms.emplace_back(0, OPS0, sizeof(OPS0) / sizeof(Op));
    ms.emplace_back(1, OPS1, sizeof(OPS1) / sizeof(Op));
    std::vector<slamhdl_dram_slave_out> s(n);
    std::vector<slamhdl_dram_master_out> m(n);
    for (;;) {
        bool all = true;
        for (auto &x : ms) all = all && x.done();
        if (all) break;
        if (slamhdl_dram_cycle(h) >= 100000) return 4;
        for (unsigned p = 0; p < n; p++) slamhdl_dram_outputs(h, p, &s[p]);
        for (unsigned p = 0; p < n; p++) m[p] = ms[p].out;
        int r = slamhdl_dram_clock(h, m.data(), n);
        if (r != 0) { std::fprintf(stderr, "clock: %s\n", slamhdl_dram_violation(h)); break; }
        for (unsigned p = 0; p < n; p++) ms[p].tick(s[p]);
    }
    if (!slamhdl_dram_quiescent(h)) return 5;
    std::printf("SUMS %016llx %016llx\n", (unsigned long long)ms[0].sum, (unsigned long long)ms[1].sum);
    return slamhdl_dram_close(h, argv[3], argv[4], argv[5]) == 0 ? 0 : 6;
}
"#;

fn cpp_ops() -> String {
    let mut s = String::new();
    for (p, ops) in ops().iter().enumerate() {
        s += &format!("static const Op OPS{p}[] = {{\n");
        for o in ops {
            s += &format!(
                "    {{{}, 0x{:x}, {}, {}}},\n",
                u8::from(o.write),
                o.addr,
                o.len,
                o.aw_delay
            );
        }
        s += "};\n";
    }
    s
}

fn sums_line(stdout: &str) -> Vec<u64> {
    let line = stdout
        .lines()
        .find(|l| l.starts_with("SUMS "))
        .expect("a SUMS line");
    line[5..]
        .split_whitespace()
        .map(|h| u64::from_str_radix(h, 16).unwrap())
        .collect()
}

fn cxx() -> String {
    std::env::var("CXX").unwrap_or_else(|_| "c++".into())
}

#[test]
fn cpp_harness_agrees_with_rust() {
    let dir = work_dir("cpp");
    let (cycles, sums, counters) = setup(&dir);
    let lib = slamhdl_dram::library().unwrap_or_else(|e| panic!("{e}"));
    let libdir = lib.parent().unwrap();
    std::fs::write(dir.join("prog.cpp"), CPP.replace("@OPS@", &cpp_ops())).unwrap();
    let out = Command::new(cxx())
        .current_dir(&dir)
        .args(["-std=c++17", "-O1", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(slamhdl_dram::include_dir())
        .args(["prog.cpp", "-o", "prog", "-L"])
        .arg(libdir)
        .arg("-lslamhdl_dram")
        .arg(format!("-Wl,-rpath,{}", libdir.display()))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "c++: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The header is C11 too.
    std::fs::write(
        dir.join("c11.c"),
        "#include \"slamhdl_dram.h\"\nint main(void) { return 0; }\n",
    )
    .unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(cc)
        .current_dir(&dir)
        .args([
            "-std=c11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-fsyntax-only",
            "-I",
        ])
        .arg(slamhdl_dram::include_dir())
        .arg("c11.c")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cc: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::new(dir.join("prog"))
        .current_dir(&dir)
        .args([
            "opts.json",
            "image.hex",
            "result.json",
            "final.hex",
            "expected.hex",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "prog: {:?}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(sums_line(&stdout), sums);
    check_result(&dir, cycles, &counters);

    // The error paths: bad image, bad arguments, a violation (R3 at cycle 1
    // on port 1) and its result JSON.
    let out = Command::new(dir.join("prog"))
        .current_dir(&dir)
        .args(["errors", "opts.json", "image.hex", "bad.json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "errors: {:?} {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("bad.json")).unwrap()).unwrap();
    assert_eq!(r["ok"], false);
    assert_eq!(r["violation"]["rule"], "size");
    assert_eq!(r["violation"]["rule_number"], 3);
    assert_eq!(r["violation"]["channel"], "AR");
    assert_eq!(r["violation"]["port"], 1);
    assert_eq!(r["violation"]["cycle"], 1);
}

const MASTER_V: &str = r#"
module master_@P@(
    input clk,
    input arready, input rvalid, input [63:0] rdata, input rlast,
    input awready, input wready, input bvalid,
    output reg [31:0] araddr, output reg [7:0] arlen, output reg arvalid,
    output reg [31:0] awaddr, output reg [7:0] awlen, output reg awvalid,
    output reg [63:0] wdata, output reg [7:0] wstrb, output reg wlast, output reg wvalid,
    output reg done, output reg [63:0] sum);
    localparam N = @N@;
    reg [63:0] op_addr; reg [7:0] op_len; reg op_wr; reg [31:0] op_delay;
    integer k, beat, cnt;
    reg aw_done, fin;
    task load_op; begin
        case (k)
@CASES@
            default: begin op_wr = 0; op_addr = 0; op_len = 0; op_delay = 0; end
        endcase
    end endtask
    function [63:0] wd(input [63:0] kk, input [63:0] a, input [63:0] i);
        wd = (64'd@P@ << 60) | (kk << 52) | (a + 8 * i);
    endfunction
    task start; begin
        load_op;
        if (k >= N) done <= 1;
        else if (op_wr) begin
            awaddr <= op_addr; awlen <= op_len; wdata <= wd(k, op_addr, 0);
            wstrb <= (k % 3 == 1) ? 8'h3c : 8'hff;
            wlast <= (op_len == 0); wvalid <= 1;
            cnt = op_delay; awvalid <= (op_delay == 0); aw_done = 0; beat = 0;
        end else begin
            araddr <= op_addr; arlen <= op_len; arvalid <= 1;
        end
    end endtask
    initial begin
        k = 0; done = 0; sum = 0; arvalid = 0; awvalid = 0; wvalid = 0;
        araddr = 0; arlen = 0; awaddr = 0; awlen = 0; wdata = 0; wstrb = 0; wlast = 0;
        start;
    end
    always @(posedge clk) if (k < N) begin
        fin = 0;
        if (op_wr) begin
            if (awvalid && awready) begin awvalid <= 0; aw_done = 1; end
            else if (!awvalid && !aw_done) begin cnt = cnt - 1; if (cnt == 0) awvalid <= 1; end
            if (wvalid && wready) begin
                if (beat == op_len) wvalid <= 0;
                else begin beat = beat + 1; wdata <= wd(k, op_addr, beat); wlast <= (beat == op_len); end
            end
            if (bvalid) fin = 1;
        end else begin
            if (arvalid && arready) arvalid <= 0;
            if (rvalid) begin sum <= {sum[62:0], sum[63]} ^ rdata; if (rlast) fin = 1; end
        end
        if (fin) begin k = k + 1; start; end
    end
endmodule
"#;

const PORT_V: &str = r#"
    reg arready_@P@, rvalid_@P@, rlast_@P@, awready_@P@, wready_@P@, bvalid_@P@;
    reg [63:0] rdata_@P@; reg [1:0] rresp_@P@, bresp_@P@;
    wire [31:0] araddr_@P@, awaddr_@P@; wire [7:0] arlen_@P@, awlen_@P@, wstrb_@P@;
    wire arvalid_@P@, awvalid_@P@, wlast_@P@, wvalid_@P@, done_@P@; wire [63:0] wdata_@P@, sum_@P@;
    master_@P@ m@P@(.clk(clk), .arready(arready_@P@), .rvalid(rvalid_@P@), .rdata(rdata_@P@),
        .rlast(rlast_@P@), .awready(awready_@P@), .wready(wready_@P@), .bvalid(bvalid_@P@),
        .araddr(araddr_@P@), .arlen(arlen_@P@), .arvalid(arvalid_@P@), .awaddr(awaddr_@P@),
        .awlen(awlen_@P@), .awvalid(awvalid_@P@), .wdata(wdata_@P@), .wstrb(wstrb_@P@),
        .wlast(wlast_@P@), .wvalid(wvalid_@P@), .done(done_@P@), .sum(sum_@P@));
"#;

const TB_V: &str = r#"
`timescale 1ns/1ns
module tb;
    reg clk = 0;
    reg failed = 0;
    reg [31:0] status = 32'hffffffff;
@PORTS@
    initial begin
        $slamhdl_dram_open("opts.json", "image.hex");
        while (!(done_0 && done_1) && !failed) begin
            $slamhdl_dram_outputs(0, arready_0, rvalid_0, rdata_0, rresp_0, rlast_0, awready_0, wready_0, bvalid_0, bresp_0);
            $slamhdl_dram_outputs(1, arready_1, rvalid_1, rdata_1, rresp_1, rlast_1, awready_1, wready_1, bvalid_1, bresp_1);
            #4;
            $slamhdl_dram_clock(0, araddr_0, arlen_0, 3'd3, 2'd1, 4'd0, 3'd0, arvalid_0, 1'b1,
                awaddr_0, awlen_0, 3'd3, 2'd1, 4'd0, 3'd0, awvalid_0, wdata_0, wstrb_0, wlast_0, wvalid_0, 1'b1);
            $slamhdl_dram_clock(1, araddr_1, arlen_1, 3'd3, 2'd1, 4'd0, 3'd0, arvalid_1, 1'b1,
                awaddr_1, awlen_1, 3'd3, 2'd1, 4'd0, 3'd0, awvalid_1, wdata_1, wstrb_1, wlast_1, wvalid_1, 1'b1);
            $slamhdl_dram_edge(failed);
            #1 clk = 1;
            #5 clk = 0;
        end
        $slamhdl_dram_close("result.json", "final.hex", "expected.hex", status);
        $display("SUMS %h %h", sum_0, sum_1);
        $display("STATUS %0d", status);
        $finish;
    end
endmodule
"#;

fn verilog() -> String {
    let mut s = String::new();
    let mut ports = String::new();
    for (p, ops) in ops().iter().enumerate() {
        let cases: String = ops
            .iter()
            .enumerate()
            .map(|(k, o)| {
                format!(
                    "            {k}: begin op_wr = {}; op_addr = 64'h{:x}; op_len = {}; op_delay = {}; end\n",
                    u8::from(o.write),
                    o.addr,
                    o.len,
                    o.aw_delay
                )
            })
            .collect();
        s += &MASTER_V
            .replace("@P@", &p.to_string())
            .replace("@N@", &ops.len().to_string())
            .replace("@CASES@", cases.trim_end());
        ports += &PORT_V.replace("@P@", &p.to_string());
    }
    s + &TB_V.replace("@PORTS@", &ports)
}

fn icarus(dir: &Path, source: &str) -> String {
    let vpi_dir = slamhdl_dram::vpi_module_dir().unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(dir.join("tb.v"), source).unwrap();
    let out = Command::new("iverilog")
        .current_dir(dir)
        .args(["-g2005", "-o", "tb.vvp", "tb.v"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "iverilog: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::new("vvp")
        .current_dir(dir)
        .arg(format!("-M{}", vpi_dir.display()))
        .arg(format!("-m{}", slamhdl_dram::VPI_MODULE))
        .args(["-n", "tb.vvp"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "vvp: {:?}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout + &String::from_utf8_lossy(&out.stderr)
}

#[test]
fn icarus_vpi_agrees_with_rust() {
    let dir = work_dir("icarus");
    let (cycles, sums, counters) = setup(&dir);
    let out = icarus(&dir, &verilog());
    assert_eq!(sums_line(&out), sums, "{out}");
    assert!(out.contains("STATUS 0"), "{out}");
    check_result(&dir, cycles, &counters);
}

/// R10 (four-state values) on the VPI tasks: `arvalid` is X in cycle 3;
/// `$slamhdl_dram_edge(failed)` sets `failed`, the status of close is 1 and
/// the result names cycle 3, port 0, channel AR, rule unknown-value.
#[test]
fn icarus_r10_unknown_value() {
    let dir = work_dir("icarus-x");
    std::fs::write(dir.join("opts.json"), "{}").unwrap();
    image().save(&dir.join("image.hex")).unwrap();
    let tb = r#"
module tb;
    reg clk = 0;
    reg failed = 0;
    reg [31:0] status = 32'hffffffff;
    reg arready, rvalid, rlast, awready, wready, bvalid;
    reg [63:0] rdata; reg [1:0] rresp, bresp;
    reg arvalid = 0;
    integer c = 0;
    initial begin
        $slamhdl_dram_open("opts.json", "image.hex");
        while (!failed && c < 10) begin
            $slamhdl_dram_outputs(0, arready, rvalid, rdata, rresp, rlast, awready, wready, bvalid, bresp);
            if (c == 3) arvalid = 1'bx;
            #4;
            $slamhdl_dram_clock(0, 32'h40, 8'd0, 3'd3, 2'd1, 4'd0, 3'd0, arvalid, 1'b1,
                32'h0, 8'd0, 3'd3, 2'd1, 4'd0, 3'd0, 1'b0, 64'bx, 8'hxx, 1'bx, 1'b0, 1'b1);
            $slamhdl_dram_edge(failed);
            c = c + 1;
            #1 clk = 1;
            #5 clk = 0;
        end
        $slamhdl_dram_close("result.json", "", "", status);
        $display("STATUS %0d", status);
        $finish;
    end
endmodule
"#;
    let out = icarus(&dir, tb);
    assert!(out.contains("STATUS 1"), "{out}");
    assert!(out.contains("rule R10 unknown-value"), "{out}");
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("result.json")).unwrap()).unwrap();
    assert_eq!(r["ok"], false);
    assert_eq!(r["violation"]["rule"], "unknown-value");
    assert_eq!(r["violation"]["channel"], "AR");
    assert_eq!(r["violation"]["cycle"], 3);
    assert_eq!(r["violation"]["port"], 0);
    assert_eq!(r["image"], Value::Null);
}

/// Without its `failed` argument, `$slamhdl_dram_edge()` ends the simulation
/// on a violation (here R3 at cycle 2: `arsize` = 2 on a 64-bit port): the
/// statement after the loop never runs.
#[test]
fn icarus_edge_without_flag_finishes_on_a_violation() {
    let dir = work_dir("icarus-finish");
    std::fs::write(dir.join("opts.json"), "").unwrap();
    image().save(&dir.join("image.hex")).unwrap();
    let tb = r#"
module tb;
    reg arready, rvalid, rlast, awready, wready, bvalid;
    reg [63:0] rdata; reg [1:0] rresp, bresp;
    integer c;
    initial begin
        $slamhdl_dram_open("", "image.hex");
        for (c = 0; c < 10; c = c + 1) begin
            $slamhdl_dram_outputs(0, arready, rvalid, rdata, rresp, rlast, awready, wready, bvalid, bresp);
            #4;
            $slamhdl_dram_clock(0, 32'h40, 8'd0, 3'd2, 2'd1, 4'd0, 3'd0, c == 2, 1'b1,
                32'h0, 8'd0, 3'd3, 2'd1, 4'd0, 3'd0, 1'b0, 64'd0, 8'h00, 1'b0, 1'b0, 1'b1);
            $slamhdl_dram_edge();
            #6;
        end
        $display("NOT REACHED");
        $finish;
    end
endmodule
"#;
    let out = icarus(&dir, tb);
    assert!(
        out.contains("cycle 2, port 0, channel AR: rule R3 size"),
        "{out}"
    );
    assert!(!out.contains("NOT REACHED"), "{out}");
}

/// 128-bit data through the VPI tasks: a procedural master writes one
/// 128-bit beat with a partial strobe, waits for B, reads it back and prints
/// `rdata`; the bytes whose strobe was low keep the image's values.
#[test]
fn icarus_128_bit_data() {
    let dir = work_dir("icarus-128");
    std::fs::write(dir.join("opts.json"), r#"{"data_width": 128}"#).unwrap();
    image().save(&dir.join("image.hex")).unwrap();
    let tb = r#"
module tb;
    reg arready, rvalid, rlast, awready, wready, bvalid;
    reg [127:0] rdata, got; reg [1:0] rresp, bresp;
    reg arvalid = 0, awvalid = 1, wvalid = 1, aw_done = 0, w_done = 0, failed = 0;
    integer state = 0, c = 0;
    initial begin
        $slamhdl_dram_open("opts.json", "image.hex");
        while (state != 4 && c < 200 && !failed) begin
            $slamhdl_dram_outputs(0, arready, rvalid, rdata, rresp, rlast, awready, wready, bvalid, bresp);
            #4;
            $slamhdl_dram_clock(0, 32'h100, 8'd0, 3'd4, 2'd1, 4'd0, 3'd0, arvalid, 1'b1,
                32'h100, 8'd0, 3'd4, 2'd1, 4'd0, 3'd0, awvalid, 128'h00112233445566778899aabbccddeeff,
                16'h7ffe, 1'b1, wvalid, 1'b1);
            $slamhdl_dram_edge(failed);
            // The edge: the master takes the same handshakes.
            if (awvalid && awready) begin awvalid = 0; aw_done = 1; end
            if (wvalid && wready) begin wvalid = 0; w_done = 1; end
            if (state == 0 && bvalid) begin state = 1; arvalid = 1; end
            else if (state == 1 && arvalid && arready) begin arvalid = 0; state = 2; end
            else if (state == 2 && rvalid) begin got = rdata; state = 4; end
            c = c + 1;
            #6;
        end
        $display("GOT %h", got);
        $slamhdl_dram_close("result.json", "final.hex", "", failed);
        $finish;
    end
endmodule
"#;
    let out = icarus(&dir, tb);
    // Image bytes 0x100.. are 1, 2, ..; strobe 0x7ffe writes bytes 1..=14.
    assert!(
        out.contains("GOT 10112233445566778899aabbccddee01"),
        "{out}"
    );
    let fin = MemImage::load(&dir.join("final.hex")).unwrap();
    assert_eq!(fin.bytes[0x100], 1);
    assert_eq!(fin.bytes[0x101], 0xee);
    assert_eq!(fin.bytes[0x10f], 0x10);
}
