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
fn an_emvs_table_in_a_hardware_config_is_validated_by_emvs() {
    let emvs = format!("{GOOD}\n[emvs]\ndim_z = 300\n");
    assert_refused("emvs_range", &emvs, &["bad.toml:14:9: field `emvs.dim_z` = 300 is out of range (allowed 1..=256)"]);
    let d = tmp("emvs_ok");
    let (o, out) = generate(&d, &emvs.replace("300", "100"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("fast_t").join("report.json").is_file());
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

const EVENTOR: &str = "[design]\nname = \"ev_t\"\ncore = \"eventor\"\nclock_mhz = 130.0\n\n[eventor]\npe_count = 8\n\n[emvs]\ndim_x = 240\ndim_y = 180\ndim_z = 100\npacket_size = 1024\n";

#[test]
fn bad_eventor_configs_are_refused_with_file_field_and_range() {
    // K = 0 and K = 33: the config's range
    assert_refused("ev_k0", &EVENTOR.replace("pe_count = 8", "pe_count = 0"), &["bad.toml:7:12: field `eventor.pe_count` = 0 is out of range (allowed 1..=32)"]);
    assert_refused("ev_k33", &EVENTOR.replace("pe_count = 8", "pe_count = 33"), &["bad.toml:7:12: field `eventor.pe_count` = 33 is out of range (allowed 1..=32)"]);
    // a DSI dimension over 256: allowed by the host, not by the RTL
    assert_refused(
        "ev_dim",
        &EVENTOR.replace("dim_x = 240", "dim_x = 300"),
        &["bad.toml:10:9: field `emvs.dim_x` = 300 is out of range for the Eventor RTL (allowed 1..=256: voxel coordinates are 8-bit)"],
    );
    // a packet size of 0: the host's range
    assert_refused(
        "ev_packet",
        &EVENTOR.replace("packet_size = 1024", "packet_size = 0"),
        &["bad.toml:13:15: field `emvs.packet_size` = 0 is out of range (allowed 1..=1048576)"],
    );
    // over the RTL's buffers
    assert_refused(
        "ev_packet_big",
        &EVENTOR.replace("packet_size = 1024", "packet_size = 20000"),
        &["bad.toml:13:15: field `emvs.packet_size` = 20000 is out of range for the Eventor RTL (allowed 1..=16384"],
    );
    assert_refused("ev_image", &format!("{EVENTOR}[image]\nwidth = 240\nheight = 180\n"), &["table `[image]` applies only to design.core = \"fast\""]);
}

#[test]
fn an_eventor_config_generates_and_emvs_reads_it() {
    let d = tmp("ev_ok");
    let (o, out) = generate(&d, EVENTOR);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = out.join("ev_t");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["core"], "eventor");
    assert_eq!(report["top"], "ev_t_eventor");
    assert_eq!(report["parameters"]["groups"], 13);
    assert!(d.join("tb/ev_t/Makefile").is_file());
    // `emvs --config` of the same file: an unknown table is still refused, after the hardware tables
    let bad = d.join("bad.toml");
    std::fs::write(&bad, format!("{EVENTOR}[eventr]\n")).unwrap();
    for f in ["events.txt", "groundtruth.txt", "calib.txt"] {
        std::fs::write(d.join(f), "").unwrap();
    }
    let o = bin()
        .args(["emvs", "--config"])
        .arg(&bad)
        .arg("--events")
        .arg(d.join("events.txt"))
        .arg("--poses")
        .arg(d.join("groundtruth.txt"))
        .arg("--calib")
        .arg(d.join("calib.txt"))
        .arg("--out")
        .arg(d.join("emvs"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("bad.toml:14:2: unknown table `[eventr]`"), "{err}");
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

fn repo_image(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/images").join(name)
}

fn fast_cmd(dir: &Path, image: &Path, extra: &[&str]) -> Output {
    bin()
        .arg("fast")
        .arg(image)
        .arg("--corners")
        .arg(dir.join("c.csv"))
        .arg("--tiles")
        .arg(dir.join("t.csv"))
        .arg("--overlay")
        .arg(dir.join("o.png"))
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn fast_writes_corners_tiles_and_overlay() {
    let d = tmp("fast_ok");
    let o = fast_cmd(&d, &repo_image("coffee_davis.pgm"), &["--threshold", "25"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c = std::fs::read_to_string(d.join("c.csv")).unwrap();
    assert!(c.starts_with("x,y,score\n") && c.lines().count() > 10);
    let t = std::fs::read_to_string(d.join("t.csv")).unwrap();
    assert!(t.starts_with("row,col,found,x,y,score\n"));
    assert_eq!(t.lines().count(), 1 + 6 * 5, "240x180 in 40x40 tiles");
    assert!(std::fs::read(d.join("o.png")).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn bad_images_are_refused_and_nothing_is_written() {
    let good = std::fs::read(repo_image("coffee_davis.pgm")).unwrap();
    let header_end = good.iter().position(|&b| b == b'\n').unwrap(); // comment line
    let body_start = good.len() - 240 * 180;
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("p2", b"P2\n3 3\n255\n1 2 3 4 5 6 7 8 9\n".to_vec(), "P5"),
        ("truncated", good[..good.len() - 100].to_vec(), "truncated"),
        ("maxval", [&b"P5\n240 180\n65535\n"[..], &good[body_start..]].concat(), "65535"),
        ("empty", vec![], "empty"),
        ("garbage", b"\x00\x01\x02binary".to_vec(), "P5"),
    ];
    let _ = header_end;
    for (name, bytes, must) in cases {
        let d = tmp(&format!("badimg_{name}"));
        let img = d.join("in.pgm");
        std::fs::write(&img, &bytes).unwrap();
        let o = fast_cmd(&d, &img, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(err.contains("in.pgm") && err.to_lowercase().contains(&must.to_lowercase()), "{name}: {err}");
        for f in ["c.csv", "t.csv", "o.png"] {
            assert!(!d.join(f).exists(), "{name}: {f} written");
        }
    }
}

#[test]
fn bad_fast_options_and_tile_configs_are_refused() {
    let d = tmp("fast_badcfg");
    let cfg = d.join("tiles.toml");
    std::fs::write(&cfg, GOOD.to_string() + "\n[tessellation]\ntile_width = 0\n").unwrap();
    let o = fast_cmd(&d, &repo_image("coffee_davis.pgm"), &["--config", cfg.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("tessellation.tile_width") && err.contains("1..=4096"), "{err}");
    let o = fast_cmd(&d, &repo_image("coffee_davis.pgm"), &["--threshold", "0"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("fast.threshold") && err.contains("1..=255"), "{err}");
    assert!(!d.join("c.csv").exists());
    // zero tile size through generate, too
    let (o, out) = generate(&d, &(GOOD.to_string() + "\n[tessellation]\ntile_height = 0\n"));
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("tessellation.tile_height"));
    assert!(!out.exists());
}
