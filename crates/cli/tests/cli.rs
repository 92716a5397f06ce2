//! The command line: bad input gets a clear error naming the file, the field
//! and the allowed range, a non-zero exit (never a panic), and no output.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slamhdl"))
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const GOOD: &str = "[design]\nname = \"fast_t\"\ncore = \"fast\"\n\n[image]\nwidth = 64\nheight = 48\n\n[fast]\narc_length = 9\nthreshold = 20\n";

fn generate(dir: &Path, cfg_text: &str) -> (Output, PathBuf) {
    let cfg = dir.join("bad.toml");
    std::fs::write(&cfg, cfg_text).unwrap();
    let out = dir.join("out");
    let o = bin()
        .arg("generate")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .arg("--tb-out")
        .arg(dir.join("tb"))
        .output()
        .unwrap();
    (o, out)
}

fn assert_refused(case: &str, text: &str, must: &[&str]) {
    let d = tmp(case);
    let (o, out) = generate(&d, text);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{case}: exit code; stderr:\n{err}");
    assert!(!err.contains("panicked"), "{case}: {err}");
    assert!(err.contains("bad.toml"), "{case}: names the file: {err}");
    for m in must {
        assert!(err.contains(m), "{case}: expected `{m}` in: {err}");
    }
    assert!(!out.exists() && !d.join("tb").exists(), "{case}: nothing written");
}

#[test]
fn bad_configs_are_refused_with_file_field_and_range() {
    assert_refused("unknown", &GOOD.replace("arc_length", "arclength"), &["fast.arclength", "arc_length"]);
    assert_refused("arc", &GOOD.replace("arc_length = 9", "arc_length = 13"), &["fast.arc_length", "9..=12", ":10:"]);
    assert_refused("thr_hi", &GOOD.replace("threshold = 20", "threshold = 256"), &["fast.threshold", "1..=255"]);
    assert_refused("thr_lo", &GOOD.replace("threshold = 20", "threshold = 0"), &["fast.threshold", "1..=255"]);
    assert_refused("zero_w", &GOOD.replace("width = 64", "width = 0"), &["image.width", "7..=4096"]);
    assert_refused("neg_h", &GOOD.replace("height = 48", "height = -5"), &["image.height", "7..=4096"]);
    assert_refused("type", &GOOD.replace("width = 64", "width = \"wide\""), &["image.width"]);
    assert_refused("syntax", "[design\nname=", &["bad.toml"]);
    assert_refused("keyword", &GOOD.replace("fast_t", "logic"), &["design.name"]);
}

#[test]
fn a_missing_config_file_is_an_error() {
    let d = tmp("missing");
    let o = bin().arg("generate").arg(d.join("nope.toml")).arg("--out").arg(d.join("out")).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope.toml"));
    assert!(!d.join("out").exists());
}

#[test]
fn generate_writes_rtl_report_scripts_and_testbench_deterministically() {
    let d = tmp("good");
    let (o, out) = generate(&d, GOOD);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = out.join("fast_t");
    for f in ["fast_t_fast.v", "fast_t_fast_window.v", "filelist.f", "report.json", "vivado/build.tcl"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    assert!(d.join("tb/fast_t/Makefile").is_file());
    let first = std::fs::read(dir.join("fast_t_fast.v")).unwrap();
    // a second run replaces the directory with identical bytes and keeps resources.json
    std::fs::write(dir.join("resources.json"), "{}\n").unwrap();
    let (o, _) = generate(&d, GOOD);
    assert!(o.status.success());
    assert_eq!(std::fs::read(dir.join("fast_t_fast.v")).unwrap(), first);
    assert!(dir.join("resources.json").is_file());
    // a bad config afterwards leaves the good output untouched
    let (o, _) = generate(&d, &GOOD.replace("arc_length = 9", "arc_length = 99"));
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read(dir.join("fast_t_fast.v")).unwrap(), first);
}

#[test]
fn generate_needs_a_config_or_all() {
    let o = bin().arg("generate").output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--all"));
}
