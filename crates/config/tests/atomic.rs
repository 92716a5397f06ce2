//! `AtomicDir` and `write_file_atomic`: output is complete or absent, never half-written.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use slamhdl_config::atomic::{write_file_atomic, AtomicDir};

/// All entries of `dir`, recursively, as sorted relative paths with contents ("" for dirs).
fn tree(dir: &Path) -> Vec<(PathBuf, String)> {
    fn walk(base: &Path, dir: &Path, out: &mut Vec<(PathBuf, String)>) {
        for e in fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(base).unwrap().to_path_buf();
            if p.is_dir() {
                out.push((rel, String::new()));
                walk(base, &p, out);
            } else {
                out.push((rel, fs::read_to_string(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn entry(rel: &str, content: &str) -> (PathBuf, String) {
    (PathBuf::from(rel), content.to_string())
}

#[test]
fn commit_creates_new_dir_and_parents() {
    let root = tempfile::tempdir().unwrap();
    let final_dir = root.path().join("rtl-out/fast_vga");
    let mut d = AtomicDir::begin(&final_dir).unwrap();
    let tmp = d.path().to_path_buf();
    assert_eq!(tmp.parent().unwrap(), root.path().join("rtl-out"));
    let tmp_name = tmp.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        tmp_name.starts_with(&format!(".fast_vga.tmp-{}-", std::process::id())),
        "{tmp_name}"
    );
    assert!(!final_dir.exists(), "nothing visible before commit");

    d.write("rtl/top.sv", "module m; endmodule\n").unwrap();
    d.write("./a.txt", b"a").unwrap();
    d.write("a.txt", b"A").unwrap(); // rewrite replaces
    assert_eq!(
        d.written().map(Path::to_path_buf).collect::<Vec<_>>(),
        vec![PathBuf::from("a.txt"), PathBuf::from("rtl/top.sv")]
    );
    assert!(!final_dir.exists());
    d.commit().unwrap();
    assert_eq!(
        tree(&final_dir),
        vec![
            entry("a.txt", "A"),
            entry("rtl", ""),
            entry("rtl/top.sv", "module m; endmodule\n")
        ]
    );
    assert!(!tmp.exists());
    assert_eq!(names(&root.path().join("rtl-out")), vec!["fast_vga"]);
}

#[test]
fn commit_replaces_existing_dir_completely() {
    let root = tempfile::tempdir().unwrap();
    let final_dir = root.path().join("out");
    fs::create_dir_all(final_dir.join("old_sub")).unwrap();
    fs::write(final_dir.join("stale.sv"), "old").unwrap();
    fs::write(final_dir.join("old_sub/x"), "old").unwrap();
    fs::write(final_dir.join("top.sv"), "old top").unwrap();

    let mut d = AtomicDir::begin(&final_dir).unwrap();
    d.write("top.sv", "new top").unwrap();
    // the old output is untouched until commit
    assert_eq!(
        fs::read_to_string(final_dir.join("top.sv")).unwrap(),
        "old top"
    );
    d.commit().unwrap();
    assert_eq!(tree(&final_dir), vec![entry("top.sv", "new top")]);
    // no temporary or old directories left beside it
    assert_eq!(names(root.path()), vec!["out"]);
}

#[test]
fn drop_without_commit_cleans_up_and_keeps_old() {
    let root = tempfile::tempdir().unwrap();
    let final_dir = root.path().join("out");
    fs::create_dir_all(&final_dir).unwrap();
    fs::write(final_dir.join("top.sv"), "old").unwrap();
    let tmp;
    {
        let mut d = AtomicDir::begin(&final_dir).unwrap();
        tmp = d.path().to_path_buf();
        d.write("top.sv", "half").unwrap();
        d.write("sub/more.sv", "half").unwrap();
        assert!(tmp.exists());
        // generation fails here: `d` is dropped
    }
    assert!(!tmp.exists());
    assert_eq!(tree(&final_dir), vec![entry("top.sv", "old")]);
    assert_eq!(names(root.path()), vec!["out"]);

    // and when there was no old output, nothing appears at all
    let fresh = root.path().join("fresh");
    {
        let mut d = AtomicDir::begin(&fresh).unwrap();
        d.write("x", "y").unwrap();
    }
    assert!(!fresh.exists());
    assert_eq!(names(root.path()), vec!["out"]);
}

#[test]
fn failed_commit_leaves_old_dir_intact() {
    let root = tempfile::tempdir().unwrap();
    let final_dir = root.path().join("out");
    fs::create_dir_all(&final_dir).unwrap();
    fs::write(final_dir.join("top.sv"), "old").unwrap();
    fs::write(final_dir.join("resources.json"), "{}").unwrap();

    let mut d = AtomicDir::begin(&final_dir).unwrap();
    d.write("top.sv", "new").unwrap();
    // Sabotage: the new directory vanishes, so moving it into place fails
    // after the old one has been moved aside; the old one must come back.
    fs::remove_dir_all(d.path()).unwrap();
    let err = d.commit().unwrap_err();
    assert_eq!(err.kind(), io::ErrorKind::NotFound);
    assert_eq!(
        tree(&final_dir),
        vec![entry("resources.json", "{}"), entry("top.sv", "old")]
    );
    assert_eq!(names(root.path()), vec!["out"]);

    // Same with preserving (which copies from the old dir first).
    let mut d = AtomicDir::begin(&final_dir).unwrap();
    d.write("top.sv", "new").unwrap();
    let tmp = d.path().to_path_buf();
    fs::remove_dir_all(&tmp).unwrap();
    assert!(d.commit_preserving(&["resources.json"]).is_err());
    assert_eq!(
        tree(&final_dir),
        vec![entry("resources.json", "{}"), entry("top.sv", "old")]
    );
    assert_eq!(names(root.path()), vec!["out"]);
}

#[test]
fn commit_preserving_keeps_selected_old_files() {
    let root = tempfile::tempdir().unwrap();
    let final_dir = root.path().join("out");
    fs::create_dir_all(final_dir.join("reports")).unwrap();
    fs::write(final_dir.join("resources.json"), "{\"lut\": 10}").unwrap();
    fs::write(final_dir.join("reports/timing.txt"), "old timing").unwrap();
    fs::write(final_dir.join("top.sv"), "old").unwrap();

    let mut d = AtomicDir::begin(&final_dir).unwrap();
    d.write("top.sv", "new").unwrap();
    d.commit_preserving(&["resources.json", "reports/timing.txt", "absent.json"])
        .unwrap();
    assert_eq!(
        tree(&final_dir),
        vec![
            entry("reports", ""),
            entry("reports/timing.txt", "old timing"),
            entry("resources.json", "{\"lut\": 10}"),
            entry("top.sv", "new"),
        ]
    );

    // a file written anew wins over the old one
    let mut d = AtomicDir::begin(&final_dir).unwrap();
    d.write("resources.json", "{\"lut\": 20}").unwrap();
    d.commit_preserving(&["resources.json"]).unwrap();
    assert_eq!(
        tree(&final_dir),
        vec![entry("resources.json", "{\"lut\": 20}")]
    );

    // preserving with no old dir is a plain commit
    let other = root.path().join("other");
    let mut d = AtomicDir::begin(&other).unwrap();
    d.write("top.sv", "x").unwrap();
    d.commit_preserving(&["resources.json"]).unwrap();
    assert_eq!(tree(&other), vec![entry("top.sv", "x")]);

    // an escaping keep path is rejected and nothing changes
    let mut d = AtomicDir::begin(&other).unwrap();
    d.write("top.sv", "y").unwrap();
    let e = d.commit_preserving(&["../out/top.sv"]).unwrap_err();
    assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
    assert_eq!(tree(&other), vec![entry("top.sv", "x")]);
    assert_eq!(names(root.path()), vec!["other", "out"]);
}

#[test]
fn write_rejects_escaping_paths() {
    let root = tempfile::tempdir().unwrap();
    let final_dir = root.path().join("out");
    let mut d = AtomicDir::begin(&final_dir).unwrap();
    for bad in ["../x", "a/../../x", "a/..", "/etc/passwd", "", ".", "./"] {
        let e = d.write(bad, "x").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{bad:?}");
    }
    assert!(!root.path().join("x").exists());
    assert_eq!(d.written().count(), 0);
    d.commit().unwrap();
    assert!(tree(&final_dir).is_empty());
}

#[test]
fn begin_rejects_a_file_in_the_way() {
    let root = tempfile::tempdir().unwrap();
    let f = root.path().join("out");
    fs::write(&f, "i am a file").unwrap();
    let e = AtomicDir::begin(&f).unwrap_err();
    assert_eq!(e.kind(), io::ErrorKind::AlreadyExists);
    assert_eq!(fs::read_to_string(&f).unwrap(), "i am a file");
    assert_eq!(names(root.path()), vec!["out"]);
    assert!(AtomicDir::begin(Path::new("/")).is_err());
}

#[test]
fn two_writers_do_not_collide() {
    let root = tempfile::tempdir().unwrap();
    let final_dir = root.path().join("out");
    let mut a = AtomicDir::begin(&final_dir).unwrap();
    let mut b = AtomicDir::begin(&final_dir).unwrap();
    assert_ne!(a.path(), b.path());
    a.write("who", "a").unwrap();
    b.write("who", "b").unwrap();
    a.commit().unwrap();
    b.commit().unwrap();
    assert_eq!(tree(&final_dir), vec![entry("who", "b")]);
    assert_eq!(names(root.path()), vec!["out"]);
}

#[test]
fn write_file_atomic_replaces_whole_file() {
    let root = tempfile::tempdir().unwrap();
    let f = root.path().join("sub/resources.json");
    write_file_atomic(&f, b"first").unwrap();
    assert_eq!(fs::read_to_string(&f).unwrap(), "first");
    write_file_atomic(&f, b"second").unwrap();
    assert_eq!(fs::read_to_string(&f).unwrap(), "second");
    assert_eq!(names(&root.path().join("sub")), vec!["resources.json"]);

    // a directory in the way: error, no temp file left
    let d = root.path().join("sub/dir");
    fs::create_dir_all(&d).unwrap();
    assert!(write_file_atomic(&d, b"x").is_err());
    assert!(d.is_dir());
    assert_eq!(
        names(&root.path().join("sub")),
        vec!["dir", "resources.json"]
    );
}
