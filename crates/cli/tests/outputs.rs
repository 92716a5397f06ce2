//! No data lost, ever: every output rule of the README ("Outputs") on the
//! real binary. Each test builds a directory, snapshots every file in it
//! (contents and link targets), runs `slamhdl`, and checks that nothing but
//! the outputs asked for changed, and that a refused run changed nothing.

use std::collections::BTreeMap;
use std::os::unix::fs::symlink;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_slamhdl"));
    c.env_remove("SLAMHDL_VERILATOR_CACHE");
    c
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("outputs").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

/// Every entry under `dir`: file contents, or `-> target` for a link.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let m = std::fs::symlink_metadata(&p).unwrap();
            let rel = p.strip_prefix(dir).unwrap().to_path_buf();
            if m.file_type().is_symlink() {
                out.insert(rel, format!("-> {}", std::fs::read_link(&p).unwrap().display()).into_bytes());
            } else if m.is_dir() {
                out.insert(rel, b"<dir>".to_vec());
                stack.push(p);
            } else if !m.is_file() {
                // a FIFO or device: reading it would block
                out.insert(rel, b"<special>".to_vec());
            } else {
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit 1, no panic, the message contains every `must`, and `dir` is exactly as before.
fn assert_refused(o: &Output, dir: &Path, before: &BTreeMap<PathBuf, Vec<u8>>, must: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "exit code; stderr:\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    for m in must {
        assert!(err.contains(m), "expected `{m}` in: {err}");
    }
    let after = snapshot(dir);
    assert_eq!(before.keys().collect::<Vec<_>>(), after.keys().collect::<Vec<_>>(), "the files changed: {err}");
    assert!(before == &after, "a file's contents changed: {err}");
}

fn ok(o: &Output) {
    assert!(o.status.success(), "exit {:?}; stderr:\n{}", o.status.code(), stderr(o));
}

const TINY_SCENE: &str = r#"
[scene]
name = "tiny"
seed = 3

[camera]
width = 48
height = 36
fx = 40.0
fy = 40.0

[trajectory]
kind = "linear"
duration = 0.2
rate_hz = 200
groundtruth_rate_hz = 100
start = [-0.1, -0.05, 0.0]
end = [0.1, 0.05, 0.0]

[events]
contrast_threshold = 0.2

[[plane]]
point = [0.0, 0.0, 1.5]
normal = [0.0, 0.0, -1.0]
extent = [4.0, 3.0]
texture = "noise"
feature_size = 0.3
octaves = 1
contrast = 10.0
"#;

const TINY_EMVS: &str = "[emvs]\ndim_x = 48\ndim_y = 36\ndim_z = 20\nsensor_width = 48\nsensor_height = 36\npacket_size = 256\npose_index = 128\n";

/// A tiny simulated dataset in `dir/data` and its emvs config `dir/emvs.toml`.
fn dataset(dir: &Path) -> PathBuf {
    std::fs::write(dir.join("tiny.toml"), TINY_SCENE).unwrap();
    std::fs::write(dir.join("emvs.toml"), TINY_EMVS).unwrap();
    let data = dir.join("data");
    let o = bin().arg("simulate-events").arg("--scene").arg(dir.join("tiny.toml")).arg("--out").arg(&data).output().unwrap();
    ok(&o);
    data
}

fn emvs(dir: &Path, data: &Path, extra: &[&str]) -> Output {
    bin()
        .current_dir(dir)
        .arg("emvs")
        .arg("--events")
        .arg(data.join("events.txt"))
        .arg("--poses")
        .arg(data.join("groundtruth.txt"))
        .arg("--calib")
        .arg(data.join("calib.txt"))
        .arg("--config")
        .arg(dir.join("emvs.toml"))
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn emvs_into_its_input_directory_loses_nothing() {
    let d = tmp("emvs_into_inputs");
    let data = dataset(&d);
    std::fs::write(data.join("notes.txt"), "my notes").unwrap();
    // A dataset slamhdl did not write (no manifest): refused, nothing changes.
    let manifest = std::fs::read(data.join(".slamhdl-manifest")).unwrap();
    std::fs::remove_file(data.join(".slamhdl-manifest")).unwrap();
    let before = snapshot(&d);
    let o = emvs(&d, &data, &["--out", data.to_str().unwrap()]);
    assert_refused(&o, &d, &before, &["is not empty and was not written by slamhdl", "--force"]);
    // The dataset simulate-events wrote (its manifest): emvs adds its files and
    // every file that was there stays as it was.
    std::fs::write(data.join(".slamhdl-manifest"), &manifest).unwrap();
    let before = snapshot(&data);
    ok(&emvs(&d, &data, &["--out", data.to_str().unwrap()]));
    let after = snapshot(&data);
    for (rel, bytes) in &before {
        if rel != Path::new(".slamhdl-manifest") {
            assert!(after.get(rel) == Some(bytes), "{} changed", rel.display());
        }
    }
    assert!(after.contains_key(Path::new("depth.png")) && after.contains_key(Path::new("stats.json")));
    // The manifest still lists the dataset's files beside emvs's.
    let m = std::fs::read_to_string(data.join(".slamhdl-manifest")).unwrap();
    assert!(m.contains("  events.txt\n") && m.contains("  stats.json\n"), "{m}");
    // An output that would replace an input is refused even with --force.
    std::fs::write(d.join("gt.png"), "x").unwrap();
    let out = d.join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::copy(d.join("gt.png"), out.join("depth.png")).unwrap();
    let before = snapshot(&d);
    let o = emvs(&d, &data, &["--force", "--depth-gt", out.join("depth.png").to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_refused(&o, &d, &before, &["would overwrite the input --depth-gt"]);
}

#[test]
fn emvs_force_writes_beside_foreign_files_and_updates_its_own_in_place() {
    let d = tmp("emvs_force");
    let data = dataset(&d);
    let out = d.join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let before = snapshot(&d);
    let o = emvs(&d, &data, &["--out", out.to_str().unwrap()]);
    assert_refused(&o, &d, &before, &["is not empty and was not written by slamhdl", "notes.txt", "--force"]);
    ok(&emvs(&d, &data, &["--force", "--out", out.to_str().unwrap()]));
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    assert!(out.join("stats.json").is_file() && out.join(".slamhdl-manifest").is_file());
    // Now owned: a second run without --force updates it in place.
    std::fs::create_dir_all(out.join("analysis")).unwrap();
    std::fs::write(out.join("analysis/plot.py"), "print(1)").unwrap();
    ok(&emvs(&d, &data, &["--out", out.to_str().unwrap()]));
    assert_eq!(std::fs::read_to_string(out.join("analysis/plot.py")).unwrap(), "print(1)");
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
}

#[test]
fn simulate_events_and_vectors_refuse_a_foreign_directory() {
    let d = tmp("sim_vectors_foreign");
    std::fs::write(d.join("tiny.toml"), TINY_SCENE).unwrap();
    let out = d.join("mine");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("thesis.tex"), "chapter 1").unwrap();
    let before = snapshot(&d);
    let o = bin().arg("simulate-events").arg("--scene").arg(d.join("tiny.toml")).arg("--out").arg(&out).output().unwrap();
    assert_refused(&o, &d, &before, &["mine", "not written by slamhdl", "thesis.tex"]);
    let o = bin()
        .arg("vectors")
        .arg(repo("configs/fast_davis.toml"))
        .arg("--image")
        .arg(repo("data/images/coffee_davis.pgm"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_refused(&o, &d, &before, &["mine", "not written by slamhdl"]);
    // with --force only slamhdl's files are added
    ok(&bin().arg("--force").arg("simulate-events").arg("--scene").arg(d.join("tiny.toml")).arg("--out").arg(&out).output().unwrap());
    assert_eq!(std::fs::read_to_string(out.join("thesis.tex")).unwrap(), "chapter 1");
    assert!(out.join("events.txt").is_file());
}

fn fast(dir: &Path, args: &[&str]) -> Output {
    bin().current_dir(dir).arg("fast").args(args).output().unwrap()
}

#[test]
fn fast_refuses_its_input_as_output_and_colliding_outputs() {
    let d = tmp("fast_collide");
    std::fs::copy(repo("data/images/coffee_davis.pgm"), d.join("img.pgm")).unwrap();
    let before = snapshot(&d);
    assert_refused(&fast(&d, &["img.pgm", "--corners", "img.pgm"]), &d, &before, &["--corners img.pgm is the input IMAGE img.pgm"]);
    assert_refused(&fast(&d, &["img.pgm", "--corners", "X", "--tiles", "X", "--overlay", "X"]), &d, &before, &["--tiles X and --corners X name the same file"]);
    // the same file through a link, and through `..`
    symlink("img.pgm", d.join("alias.pgm")).unwrap();
    std::fs::create_dir(d.join("sub")).unwrap();
    let before = snapshot(&d);
    assert_refused(&fast(&d, &["img.pgm", "--corners", "alias.pgm"]), &d, &before, &["is the input IMAGE"]);
    assert_refused(&fast(&d, &["img.pgm", "--corners", "a.csv", "--tiles", "sub/../a.csv"]), &d, &before, &["name the same file"]);
}

#[test]
fn outputs_are_written_through_links_never_replacing_them() {
    let d = tmp("links");
    std::fs::copy(repo("data/images/coffee_davis.pgm"), d.join("img.pgm")).unwrap();
    std::fs::create_dir(d.join("real")).unwrap();
    std::fs::write(d.join("real/corners.csv"), "old").unwrap();
    symlink("real/corners.csv", d.join("corners.csv")).unwrap();
    symlink("real/tiles.csv", d.join("tiles.csv")).unwrap(); // dangling
    ok(&fast(&d, &["img.pgm", "--corners", "corners.csv", "--tiles", "tiles.csv"]));
    for name in ["corners.csv", "tiles.csv"] {
        let m = std::fs::symlink_metadata(d.join(name)).unwrap();
        assert!(m.file_type().is_symlink(), "{name} is still a link");
        assert_eq!(std::fs::read_link(d.join(name)).unwrap(), Path::new("real").join(name));
    }
    assert!(std::fs::read_to_string(d.join("real/corners.csv")).unwrap().starts_with("x,y,score\n"));
    assert!(std::fs::read_to_string(d.join("real/tiles.csv")).unwrap().starts_with("row,col,found,x,y,score\n"));
}

#[test]
fn dev_stdout_and_dash_are_streaming_targets() {
    let d = tmp("stdout");
    std::fs::copy(repo("data/images/coffee_davis.pgm"), d.join("img.pgm")).unwrap();
    ok(&fast(&d, &["img.pgm", "--corners", "ref.csv"]));
    let want = std::fs::read_to_string(d.join("ref.csv")).unwrap();
    for target in ["-", "/dev/stdout"] {
        let o = fast(&d, &["img.pgm", "--corners", target]);
        ok(&o);
        assert_eq!(String::from_utf8_lossy(&o.stdout), want, "{target}: the CSV and nothing else on stdout");
        assert!(stderr(&o).contains("img.pgm: "), "{target}: the summary goes to stderr");
    }
    assert!(std::fs::symlink_metadata("/dev/stdout").unwrap().file_type().is_symlink(), "/dev/stdout is untouched");
    // /dev/stdout redirected to a file: the file gets the CSV, and is not replaced
    let f = std::fs::File::create(d.join("redirected.csv")).unwrap();
    let o = bin().current_dir(&d).args(["fast", "img.pgm", "--corners", "/dev/stdout"]).stdout(Stdio::from(f)).output().unwrap();
    ok(&o);
    assert_eq!(std::fs::read_to_string(d.join("redirected.csv")).unwrap(), want);
    // /dev/null is a device: written, not replaced
    ok(&fast(&d, &["img.pgm", "--corners", "/dev/null"]));
    assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
    // a FIFO gets a plain streaming write (no rename over it)
    let fifo = d.join("pipe");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo(3) on a NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    ok(&fast(&d, &["img.pgm", "--corners", "pipe"]));
    assert_eq!(reader.join().unwrap(), want);
    assert!(std::os::unix::fs::FileTypeExt::is_fifo(&std::fs::symlink_metadata(&fifo).unwrap().file_type()));
    // two outputs on standard output are refused
    let before = snapshot(&d);
    assert_refused(&fast(&d, &["img.pgm", "--corners", "-", "--tiles", "/dev/stdout"]), &d, &before, &["both write standard output"]);
}

fn generate(dir: &Path, extra: &[&str]) -> Output {
    bin().current_dir(dir).arg("generate").arg(repo("configs/fast_davis.toml")).args(extra).output().unwrap()
}

#[test]
fn generate_with_the_same_rtl_and_testbench_root_is_refused_before_any_work() {
    let d = tmp("gen_same");
    let before = snapshot(&d);
    assert_refused(&generate(&d, &["--out", "D", "--tb-out", "D"]), &d, &before, &["--tb-out D/fast_davis and --out D/fast_davis name the same directory"]);
    assert_refused(&generate(&d, &["--out", "D", "--tb-out", "D/fast_davis/tb"]), &d, &before, &["nested"]);
}

#[test]
fn a_bad_second_output_path_leaves_no_output() {
    let d = tmp("bad_second");
    std::fs::write(d.join("afile"), "keep").unwrap();
    let before = snapshot(&d);
    assert_refused(
        &generate(&d, &["--out", "rtl", "--tb-out", "afile/tb"]),
        &d,
        &before,
        &["cannot create output directory afile/tb/fast_davis: afile is a file"],
    );
    std::fs::copy(repo("data/images/coffee_davis.pgm"), d.join("img.pgm")).unwrap();
    let before = snapshot(&d);
    assert_refused(
        &fast(&d, &["img.pgm", "--corners", "c.csv", "--overlay", "afile/sub/o.png"]),
        &d,
        &before,
        &["cannot create output directory afile/sub: afile is a file"],
    );
    let data = dataset(&d);
    let before = snapshot(&d);
    let o = emvs(&d, &data, &["--out", "out", "--dump-dsi", "afile/x/dsi.npy"]);
    assert_refused(&o, &d, &before, &["cannot create output directory afile/x: afile is a file"]);
    let o = emvs(&d, &data, &["--out", "out", "--dump-dsi", "out/stats.json"]);
    assert_refused(&o, &d, &before, &["--dump-dsi out/stats.json is also a file that --out out writes"]);
    let o = emvs(&d, &data, &["--out", "out", "--dump-dsi", data.join("events.txt").to_str().unwrap()]);
    assert_refused(&o, &d, &before, &["is the input --events"]);
}

#[test]
fn generate_updates_its_own_directories_in_place() {
    let d = tmp("gen_in_place");
    ok(&generate(&d, &["--out", "rtl", "--tb-out", "tb"]));
    let rtl = d.join("rtl/fast_davis");
    let tb = d.join("tb/fast_davis");
    assert!(rtl.join(".slamhdl-manifest").is_file() && tb.join(".slamhdl-manifest").is_file());
    // what the README's Vivado flow and `make` leave there survives
    std::fs::create_dir_all(rtl.join("vivado/build_ooc")).unwrap();
    std::fs::write(rtl.join("vivado/build_ooc/timing.rpt"), "WNS 0.1").unwrap();
    std::fs::create_dir_all(tb.join("obj_dir")).unwrap();
    std::fs::write(tb.join("obj_dir/Vtop"), "binary").unwrap();
    // a file of an older manifest that is no longer produced is removed
    std::fs::write(rtl.join("old_module.v"), "module old; endmodule\n").unwrap();
    let mut m = std::fs::read_to_string(rtl.join(".slamhdl-manifest")).unwrap();
    assert!(m.contains("# command: generate\n"));
    m.push_str(&format!("{}  old_module.v\n", sha256(b"module old; endmodule\n")));
    std::fs::write(rtl.join(".slamhdl-manifest"), m).unwrap();
    let manifest_before = snapshot(&rtl);
    ok(&generate(&d, &["--out", "rtl", "--tb-out", "tb"]));
    assert_eq!(std::fs::read_to_string(rtl.join("vivado/build_ooc/timing.rpt")).unwrap(), "WNS 0.1");
    assert_eq!(std::fs::read_to_string(tb.join("obj_dir/Vtop")).unwrap(), "binary");
    assert!(!rtl.join("old_module.v").exists());
    assert!(manifest_before.contains_key(Path::new("old_module.v")));
    // a hand-edited file is not overwritten without --force
    let top = rtl.join("fast_davis_fast.v");
    let mut text = std::fs::read_to_string(&top).unwrap();
    text.push_str("// my fix\n");
    std::fs::write(&top, &text).unwrap();
    let before = snapshot(&d);
    assert_refused(&generate(&d, &["--out", "rtl", "--tb-out", "tb"]), &d, &before, &["fast_davis_fast.v was changed since slamhdl wrote it", "--force"]);
    assert_refused(&bin().current_dir(&d).args(["report", repo("configs/fast_davis.toml").to_str().unwrap(), "--out", "rtl"]).output().unwrap(), &d, &before, &["fast_davis_fast.v was changed since slamhdl wrote it"]);
    ok(&generate(&d, &["--force", "--out", "rtl", "--tb-out", "tb"]));
    assert!(!std::fs::read_to_string(&top).unwrap().contains("// my fix"));
}

#[test]
fn the_committed_directories_are_owned_and_regenerate_identically() {
    // Today's committed rtl-out/ and testbenches/ hold exactly what generate
    // writes (manifest included): regenerating a copy of them changes nothing.
    let d = tmp("committed");
    for (from, to) in [("rtl-out/fast_davis", "rtl/fast_davis"), ("testbenches/fast_davis", "tb/fast_davis")] {
        copy_tree(&repo(from), &d.join(to));
    }
    let _ = std::fs::remove_file(d.join("rtl/fast_davis/resources.json"));
    let before = snapshot(&d);
    ok(&generate(&d, &["--out", "rtl", "--tb-out", "tb"]));
    assert!(before == snapshot(&d), "regeneration changed the committed files");
    // and without the manifest (as committed before it existed) they are still owned
    std::fs::remove_file(d.join("rtl/fast_davis/.slamhdl-manifest")).unwrap();
    std::fs::write(d.join("rtl/fast_davis/resources.json"), "{}").unwrap();
    ok(&generate(&d, &["--out", "rtl", "--tb-out", "tb"]));
    assert_eq!(std::fs::read_to_string(d.join("rtl/fast_davis/resources.json")).unwrap(), "{}");
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let t = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_tree(&p, &t);
        } else {
            std::fs::copy(&p, &t).unwrap();
        }
    }
}

fn sha256(bytes: &[u8]) -> String {
    slamhdl_io::manifest::sha256_hex(bytes)
}

/// A stand-in tool that answers `--version` and otherwise sleeps, so the
/// interrupt lands while it runs.
fn sleeper(dir: &Path, name: &str, version: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, format!("#!/bin/sh\nif [ \"$1\" = \"--version\" ] || [ \"$1\" = \"-V\" ]; then echo \"{version}\"; exit 0; fi\necho started > \"{}\"\nexec sleep 60\n", dir.join(format!("{name}.started")).display())).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
    p
}

fn interrupt_when(mut child: std::process::Child, ready: &Path) -> std::process::Output {
    let t0 = Instant::now();
    while !ready.exists() {
        assert!(t0.elapsed() < Duration::from_secs(60), "the tool never started");
        if let Ok(Some(s)) = child.try_wait() {
            panic!("slamhdl ended before the interrupt: {s}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(200));
    // SAFETY: kill(2) on our own child.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let t1 = Instant::now();
    let o = child.wait_with_output().unwrap();
    assert!(t1.elapsed() < Duration::from_secs(20), "slamhdl took {:?} to stop", t1.elapsed());
    o
}

fn entries(dir: &Path) -> Vec<String> {
    match std::fs::read_dir(dir) {
        Ok(rd) => rd.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect(),
        Err(_) => vec![],
    }
}

#[test]
fn sigint_during_a_verilator_build_leaves_nothing_behind() {
    let d = tmp("sigint_verilator");
    let tools = d.join("tools");
    let scratch = d.join("tmp");
    let cache = d.join("cache");
    std::fs::create_dir_all(&tools).unwrap();
    std::fs::create_dir_all(&scratch).unwrap();
    let verilator = sleeper(&tools, "verilator", "Verilator 5.006 (stand-in)");
    std::fs::copy(repo("data/images/coffee_davis.pgm"), d.join("img.pgm")).unwrap();
    let child = bin()
        .current_dir(&d)
        .env("VERILATOR", &verilator)
        .env("SLAMHDL_VERILATOR_CACHE", &cache)
        .env("TMPDIR", &scratch)
        .args(["fast", "img.pgm", "--engine", "verilator", "--config", repo("configs/fast_davis.toml").to_str().unwrap(), "--corners", "c.csv"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let o = interrupt_when(child, &tools.join("verilator.started"));
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted"));
    assert!(!d.join("c.csv").exists(), "no output");
    assert!(entries(&scratch).is_empty(), "scratch left: {:?}", entries(&scratch));
    let left: Vec<String> = entries(&cache).into_iter().filter(|n| !n.starts_with(".locks") && !n.starts_with(".runtime")).collect();
    assert!(left.is_empty(), "cache entries left: {left:?}");
}

#[test]
fn sigint_during_report_leaves_nothing_behind() {
    let d = tmp("sigint_report");
    let tools = d.join("tools");
    let scratch = d.join("tmp");
    std::fs::create_dir_all(&tools).unwrap();
    std::fs::create_dir_all(&scratch).unwrap();
    let yosys = sleeper(&tools, "yosys", "Yosys 0.23 (stand-in)");
    ok(&generate(&d, &["--out", "rtl", "--tb-out", "tb"]));
    let before = snapshot(&d.join("rtl"));
    let child = bin()
        .current_dir(&d)
        .env("SLAMHDL_YOSYS", &yosys)
        .env("TMPDIR", &scratch)
        .args(["report", repo("configs/fast_davis.toml").to_str().unwrap(), "--out", "rtl"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let o = interrupt_when(child, &tools.join("yosys.started"));
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(entries(&scratch).is_empty(), "scratch left: {:?}", entries(&scratch));
    assert!(before == snapshot(&d.join("rtl")), "rtl-out changed");
}

#[test]
fn fast_image_errors_name_the_image_and_its_size() {
    let d = tmp("fast_sizes");
    let pgm = |name: &str, w: usize, h: usize| {
        let mut b = format!("P5\n{w} {h}\n255\n").into_bytes();
        b.extend(vec![0u8; w * h]);
        std::fs::write(d.join(name), b).unwrap();
    };
    pgm("tiny.pgm", 3, 3);
    pgm("wide.pgm", 5000, 8);
    pgm("many.pgm", 4000, 1700);
    let before = snapshot(&d);
    for (img, must) in [
        ("tiny.pgm", "tiny.pgm: the image is 3x3, too small"),
        ("wide.pgm", "wide.pgm: the image is 5000x8, too large"),
        ("many.pgm", "many.pgm: the image is 4000x1700: with the 40x40 tiles of configs/fast_vga.toml (built in) that is 100 x 43 = 4300 tiles"),
    ] {
        let o = fast(&d, &[img, "--corners", "c.csv", "--tiles", "t.csv"]);
        assert_refused(&o, &d, &before, &[must]);
        assert!(!stderr(&o).contains("--width") && !stderr(&o).contains("--height"), "{}", stderr(&o));
    }
    // The tile limits are those of the image the run uses, not of the config's [image].
    let cfg = d.join("small_tiles.toml");
    std::fs::write(&cfg, "[design]\nname = \"t\"\ncore = \"fast\"\n[image]\nwidth = 640\nheight = 480\n[tessellation]\nenabled = true\ntile_width = 2\ntile_height = 2\n").unwrap();
    pgm("small.pgm", 64, 48);
    ok(&fast(&d, &["small.pgm", "--config", cfg.to_str().unwrap(), "--corners", "c.csv", "--tiles", "t.csv"]));
    assert_eq!(std::fs::read_to_string(d.join("t.csv")).unwrap().lines().count(), 1 + 32 * 24);
}

#[test]
fn warnings_for_legal_but_suspicious_input() {
    let d = tmp("warnings");
    // generate --all with no config
    std::fs::create_dir(d.join("empty")).unwrap();
    let o = bin().current_dir(&d).args(["generate", "--all", "--configs", "empty"]).output().unwrap();
    ok(&o);
    assert!(stderr(&o).contains("warning: generate --all: no config"), "{}", stderr(&o));
    // emvs: an 8-bit --depth-gt, poses over part of the events, too many threads
    let data = dataset(&d);
    let gt8 = d.join("gt8.png");
    {
        let f = std::fs::File::create(&gt8).unwrap();
        let mut e = png::Encoder::new(f, 48, 36);
        e.set_color(png::ColorType::Grayscale);
        e.set_depth(png::BitDepth::Eight);
        e.write_header().unwrap().write_image_data(&vec![100u8; 48 * 36]).unwrap();
    }
    let poses = std::fs::read_to_string(data.join("groundtruth.txt")).unwrap();
    let lines: Vec<&str> = poses.lines().collect();
    let short: String = lines[..lines.len() / 3].iter().map(|l| format!("{l}\n")).collect();
    std::fs::write(d.join("short_poses.txt"), short).unwrap();
    let o = bin()
        .current_dir(&d)
        .args(["emvs", "--events", "data/events.txt", "--poses", "short_poses.txt", "--calib", "data/calib.txt", "--config", "emvs.toml"])
        .args(["--depth-gt", "gt8.png", "--threads", "10000", "--out", "out"])
        .output()
        .unwrap();
    ok(&o);
    let err = stderr(&o);
    for w in ["warning: gt8.png: the ground-truth depth is a 8-bit image", "warning: short_poses.txt: the poses cover", "warning: --threads 10000 is more than"] {
        assert!(err.contains(w), "expected `{w}` in {err}");
    }
    let stats: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("out/stats.json")).unwrap()).unwrap();
    assert_eq!(stats["warnings"].as_array().unwrap().len(), 3, "{stats}");
    // --quiet silences everything but errors
    let o = bin()
        .current_dir(&d)
        .args(["--quiet", "emvs", "--events", "data/events.txt", "--poses", "short_poses.txt", "--calib", "data/calib.txt", "--config", "emvs.toml"])
        .args(["--depth-gt", "gt8.png", "--out", "out"])
        .output()
        .unwrap();
    ok(&o);
    assert!(o.stderr.is_empty() && o.stdout.is_empty(), "{}", stderr(&o));
    // a scene without motion yields no events
    std::fs::write(d.join("still.toml"), TINY_SCENE.replace("end = [0.1, 0.05, 0.0]", "end = [-0.1, -0.05, 0.0]")).unwrap();
    let o = bin().current_dir(&d).args(["simulate-events", "--scene", "still.toml", "--out", "still"]).output().unwrap();
    ok(&o);
    assert!(stderr(&o).contains("warning: still.toml: the scene yields no events"), "{}", stderr(&o));
}
