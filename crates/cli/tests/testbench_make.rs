//! The committed testbench of a shipped config runs without Rust code:
//! `slamhdl vectors` writes golden vectors, `make` in a copy of
//! `testbenches/fast_davis/` builds the harness against the committed
//! `rtl-out/fast_davis/` and passes with random idle cycles and back-pressure;
//! a corrupted expectation makes it fail and name the beat.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
        }
    }
}

#[test]
fn shipped_testbench_runs_with_make() {
    let work = Path::new(env!("CARGO_TARGET_TMPDIR")).join("make_fast_davis");
    let _ = std::fs::remove_dir_all(&work);
    let r = root();
    let vectors = work.join("vectors");
    let o = Command::new(env!("CARGO_BIN_EXE_slamhdl"))
        .current_dir(&r)
        .args(["vectors", "configs/fast_davis.toml", "--image", "data/images/coffee_davis.pgm", "--out"])
        .arg(&vectors)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let tb = work.join("tb");
    copy_dir(&r.join("testbenches/fast_davis"), &tb);
    let make = |vec: &Path| {
        Command::new("make")
            .current_dir(&tb)
            .arg(format!("RTL_DIR={}", r.join("rtl-out/fast_davis").display()))
            .arg(format!("VECTORS={}", vec.display()))
            .args(["SEED=5", "IDLE=0.2", "STALL=0.4"])
            .output()
            .expect("make is installed (scripts/setup)")
    };
    let o = make(&vectors);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && out.contains("PASS "), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("out_beats=30"), "6 x 5 tiles: {out}");
    // corrupt the third expected tile beat: the run must fail at beat 2
    let bad = work.join("bad");
    copy_dir(&vectors, &bad);
    let f = bad.join("out_m_axis_tiles.txt");
    let text = std::fs::read_to_string(&f).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let data_lines: Vec<usize> = (0..lines.len()).filter(|&i| !lines[i].starts_with('#')).collect();
    let i = data_lines[2];
    let mut fields: Vec<String> = lines[i].split(' ').map(String::from).collect();
    let v = u128::from_str_radix(&fields[0], 16).unwrap() ^ 1;
    fields[0] = format!("{v:x}");
    lines[i] = fields.join(" ");
    std::fs::write(&f, lines.join("\n") + "\n").unwrap();
    let o = make(&bad);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!o.status.success(), "{out}");
    assert!(out.contains("MISMATCH stream=m_axis_tiles beat=2"), "{out}");
}
