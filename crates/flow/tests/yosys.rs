//! Yosys resource report on the hand-written fixtures in tests/fixtures/.
//! Each test skips (with a message) only if yosys is not installed.

use std::path::PathBuf;

use slamhdl_flow::{run_yosys, yosys_available, FlowError, Resources, RtlSet};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn set(top: &str) -> RtlSet {
    RtlSet {
        top: top.into(),
        files: vec![format!("{top}.v")],
        clock_port: "aclk".into(),
        clock_mhz: 100.0,
        part: "xc7z020clg484-1".into(),
        generator: "slamhdl-flow tests".into(),
        config_name: top.into(),
        config_hash: "0".into(),
    }
}

fn yosys(top: &str) -> Option<Result<Resources, FlowError>> {
    if !yosys_available() {
        eprintln!("SKIPPED: yosys not found (install with scripts/setup); not testing `{top}`");
        return None;
    }
    Some(run_yosys(&fixtures(), &set(top)))
}

fn ok(top: &str) -> Option<Resources> {
    yosys(top).map(|r| {
        let r = r.unwrap_or_else(|e| panic!("{top}: {e}"));
        eprintln!("{top}: {}", r.to_json());
        r
    })
}

#[test]
fn depth3_reports_three_lut_levels() {
    let Some(r) = ok("depth3") else { return };
    assert_eq!(r.lut6, 8);
    assert_eq!(r.lut_total, 8);
    assert_eq!(r.ff, 42);
    assert_eq!(r.logic_depth, 3, "{}", r.critical_path);
    assert_eq!(r.lut_levels, 3);
    assert_eq!(r.ltp_depth, 3);
    assert!(
        r.critical_path.contains("-> LUT6 x3 ->"),
        "{}",
        r.critical_path
    );
    assert!(r.critical_path.starts_with("r1["), "{}", r.critical_path);
    assert!(
        r.critical_path.ends_with("-> FDRE(dout).D"),
        "{}",
        r.critical_path
    );
    assert_eq!(r.latches, 0);
}

#[test]
fn behavioural_wide_xor_needs_three_cell_levels() {
    let Some(r) = ok("wide_xor41") else { return };
    // 41 inputs > 6 * 6: no 2-level cover by 6-input cells exists, so at
    // least 3 combinational cells on the path, at least 2 of them LUTs.
    assert!(r.logic_depth >= 3, "{}", r.critical_path);
    assert!(r.lut_levels >= 2);
    assert_eq!(r.ltp_depth, r.logic_depth);
    assert_eq!(r.ff, 42);
}

#[test]
fn counter8_uses_carry_chain() {
    let Some(r) = ok("counter8") else { return };
    assert!(r.carry4 >= 2, "carry4 = {}", r.carry4);
    assert_eq!(r.ff, 8);
    assert_eq!(r.dsp48e1, 0);
    // count[0] -> INV/LUT1 -> CARRY4 -> CARRY4 -> count[7]: the carry chain
    // counts one level per CARRY4.
    assert!(r.logic_depth >= 3, "{}", r.critical_path);
    assert!(r.critical_path.starts_with("count["), "{}", r.critical_path);
    assert!(
        r.critical_path.contains("CARRY4 x2 -> FDRE(count["),
        "{}",
        r.critical_path
    );
    assert_eq!(r.ltp_depth, r.logic_depth);
}

#[test]
fn sdp_ram_maps_to_one_block_ram() {
    let Some(r) = ok("sdp_ram") else { return };
    assert_eq!(r.ramb18e1 + r.ramb36e1, 1, "{}", r.to_json());
    assert!(r.bram36_equiv == 0.5 || r.bram36_equiv == 1.0);
    assert_eq!(r.lutram, 0);
    assert_eq!(r.logic_depth, 0);
}

#[test]
fn mult16_maps_to_one_dsp() {
    let Some(r) = ok("mult16") else { return };
    assert_eq!(r.dsp48e1, 1);
    assert_eq!(r.lut_total, 0);
    // All registers absorbed into the DSP (AREG/BREG/PREG), which is a
    // sequential cell: no combinational path is left.
    assert_eq!(r.logic_depth, 0);
}

#[test]
fn lutram_read_counts_as_a_level() {
    let Some(r) = ok("lutram") else { return };
    assert!(r.lutram >= 1);
    assert_eq!(r.lutram_luts, 4 * r.lutram);
    assert_eq!(
        r.lut_total,
        r.lutram_luts + r.lut1 + r.lut2 + r.lut3 + r.lut4 + r.lut5 + r.lut6 + r.inv + r.srl
    );
    assert_eq!(r.ramb18e1 + r.ramb36e1, 0);
    // raddr_r -> RAM32M (async read) -> dout: one level.  ltp cuts LUTRAMs.
    assert_eq!(r.logic_depth, 1, "{}", r.critical_path);
    assert_eq!(r.lut_levels, 1);
    assert!(
        r.critical_path.starts_with("raddr_r["),
        "{}",
        r.critical_path
    );
    assert!(
        r.critical_path.contains("-> RAM32M -> FDRE(dout["),
        "{}",
        r.critical_path
    );
    assert_eq!(r.ltp_depth, 0);
}

#[test]
fn srl_delay_line() {
    let Some(r) = ok("srl_delay") else { return };
    assert_eq!(r.srl, 4);
    assert_eq!(r.ff, 0);
    assert_eq!(r.lut_total, 4);
    // Fixed tap: the address is constant, D -> Q is a register.
    assert_eq!(r.logic_depth, 0);
}

#[test]
fn latch_is_an_error() {
    let Some(res) = yosys("latch") else { return };
    match res {
        Err(FlowError::Latches {
            top,
            count,
            signals,
        }) => {
            assert_eq!(top, "latch");
            assert_eq!(count, 4);
            assert_eq!(signals, ["q[0]", "q[1]", "q[2]", "q[3]"]);
            let msg = FlowError::Latches {
                top,
                count,
                signals,
            }
            .to_string();
            assert!(msg.contains("latch"), "{msg}");
        }
        other => panic!("expected a latch error, got {other:?}"),
    }
}

#[test]
fn syntax_error_reports_log_tail() {
    if !yosys_available() {
        eprintln!("SKIPPED: yosys not found");
        return;
    }
    let dir = std::env::temp_dir().join(format!("slamhdl-flow-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("bad.v"),
        "module bad(input wire a, output wire b);\n assign b = a +;\nendmodule\n",
    )
    .unwrap();
    let res = run_yosys(&dir, &set("bad"));
    std::fs::remove_dir_all(&dir).unwrap();
    match res {
        Err(FlowError::YosysFailed { log_tail, .. }) => {
            assert!(log_tail.contains("ERROR"), "{log_tail}");
            assert!(log_tail.lines().count() <= 30);
        }
        other => panic!("expected YosysFailed, got {other:?}"),
    }
}

#[test]
fn missing_yosys_is_reported() {
    let res = slamhdl_flow::run_yosys_with(
        std::path::Path::new("/nonexistent/yosys-for-slamhdl-test"),
        &fixtures(),
        &set("counter8"),
    );
    match res {
        Err(e @ FlowError::YosysNotFound { .. }) => {
            assert!(e.to_string().contains("scripts/setup"))
        }
        other => panic!("expected YosysNotFound, got {other:?}"),
    }
}

#[test]
fn report_is_deterministic_json() {
    let Some(a) = ok("counter8") else { return };
    let b = ok("counter8").unwrap();
    assert_eq!(a.to_json(), b.to_json());
    let j = a.to_json();
    assert!(j.ends_with("}\n"));
    // Stable key order: declaration order.
    let keys = [
        "\"top\"",
        "\"lut1\"",
        "\"lut6\"",
        "\"lut_total\"",
        "\"ff\"",
        "\"carry4\"",
        "\"dsp48e1\"",
        "\"ramb36e1\"",
        "\"latches\"",
        "\"logic_depth\"",
        "\"bram36_equiv\"",
        "\"yosys_version\"",
        "\"tool_flags\"",
    ];
    let pos: Vec<usize> = keys
        .iter()
        .map(|k| j.find(k).unwrap_or_else(|| panic!("{k} missing")))
        .collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "{j}");
    assert!(a.yosys_version.starts_with("Yosys "));
    assert_eq!(
        a.tool_flags,
        "synth_xilinx -family xc7 -top counter8 -flatten -noiopad -noclkbuf; opt_merge -share_all; opt_clean"
    );
    let back: Resources = serde_json::from_str(&j).unwrap();
    assert_eq!(back, a);
    // No absolute paths leak into the report (warnings quote sources
    // relative to the RTL directory).
    assert!(
        !j.contains("/tmp/") && !j.contains(env!("CARGO_MANIFEST_DIR")),
        "{j}"
    );
}
