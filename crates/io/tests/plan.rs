//! The output plan on its own: a failure while staging leaves no output of
//! the run and the earlier files intact; a commit replaces only what it was
//! given; the manifest is per command.

use std::fs;
use std::path::Path;

use slamhdl_io::manifest::{Manifest, MANIFEST};
use slamhdl_io::Outputs;

fn names(list: &'static [&'static str]) -> impl Fn(&str) -> bool + 'static {
    move |rel: &str| list.contains(&rel)
}

#[test]
fn a_staging_failure_leaves_no_output_and_the_old_files() {
    let d = tempfile::tempdir().unwrap();
    let first = d.path().join("first.csv");
    fs::write(&first, "old").unwrap();
    let out = d.path().join("out");
    fs::create_dir(&out).unwrap();
    // `a` is a directory inside out/: writing the file `a` fails while staging.
    fs::create_dir(out.join("a")).unwrap();
    fs::write(out.join("a/keep"), "k").unwrap();
    let mut plan = Outputs::new("t", true);
    let f = plan.file("--first", &first).unwrap();
    let o = plan.dir("--out", &out, names(&["a", "b"])).unwrap();
    let mut s = plan.stage();
    s.file(f, b"new".to_vec());
    s.dir(o, vec![("b".into(), b"b".to_vec()), ("a".into(), b"a".to_vec())]);
    let e = s.commit().unwrap_err();
    assert!(e.contains("out/a") && e.contains("directory"), "{e}");
    assert_eq!(fs::read_to_string(&first).unwrap(), "old");
    assert!(!out.join("b").exists() && !out.join(MANIFEST).exists());
    assert_eq!(fs::read_to_string(out.join("a/keep")).unwrap(), "k");
    // no temporary is left anywhere
    let mut left = vec![];
    for dir in [d.path(), out.as_path()] {
        for e in fs::read_dir(dir).unwrap() {
            let n = e.unwrap().file_name().to_string_lossy().into_owned();
            if n.contains(".tmp-") {
                left.push(n);
            }
        }
    }
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn commands_keep_their_own_manifest_sections() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let write = |cmd: &str, files: Vec<(&str, &str)>, may: &'static [&'static str]| {
        let mut plan = Outputs::new(cmd, false);
        let o = plan.dir("--out", &out, names(may)).unwrap();
        let mut s = plan.stage();
        s.dir(o, files.into_iter().map(|(a, b)| (a.to_string(), b.as_bytes().to_vec())).collect());
        s.commit().unwrap();
    };
    write("sim", vec![("events.txt", "e"), ("calib.txt", "c")], &["events.txt", "calib.txt"]);
    write("emvs", vec![("depth.png", "d"), ("stats.json", "s")], &["depth.png", "stats.json"]);
    let m = Manifest::read(&out).unwrap().unwrap();
    assert_eq!(m.files_of("sim").len(), 2);
    assert_eq!(m.files_of("emvs").len(), 2);
    // emvs no longer produces depth.png: only its own file goes
    write("emvs", vec![("stats.json", "s2")], &["depth.png", "stats.json"]);
    assert!(!out.join("depth.png").exists());
    assert!(out.join("events.txt").exists() && out.join("calib.txt").exists());
    let m = Manifest::read(&out).unwrap().unwrap();
    assert_eq!(m.files_of("emvs").keys().collect::<Vec<_>>(), vec!["stats.json"]);
    assert_eq!(m.files_of("sim").len(), 2);
    // deterministic: the same outputs give the same manifest bytes
    let a = fs::read(out.join(MANIFEST)).unwrap();
    write("emvs", vec![("stats.json", "s2")], &["depth.png", "stats.json"]);
    assert_eq!(a, fs::read(out.join(MANIFEST)).unwrap());
    assert!(!Path::new(&out.join(".stats.json.tmp")).exists());
}
