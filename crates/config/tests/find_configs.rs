//! `find_configs`: every `*.toml` under a directory, sorted, deterministic.

use std::fs;
use std::path::PathBuf;

use slamhdl_config::{find_configs, DiagnosticKind};

#[test]
fn recursive_sorted_only_toml() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for rel in [
        "z.toml",
        "a.toml",
        "b/c.toml",
        "b/a.toml",
        "a/z.toml",
        "a/b/deep.toml",
        "notes.md",
        "x.toml.bak",
        "TOML",
        "upper.TOML",
        "b/.hidden.toml",
    ] {
        let p = d.join(rel);
        fs::create_dir_all(p.parent().unwrap()).unwrap();
        fs::write(&p, "").unwrap();
    }
    // a directory whose name ends in .toml is not a config
    fs::create_dir_all(d.join("dir.toml")).unwrap();

    let found = find_configs(d).unwrap();
    let rel: Vec<PathBuf> = found
        .iter()
        .map(|p| p.strip_prefix(d).unwrap().to_path_buf())
        .collect();
    let expected: Vec<PathBuf> = [
        "a/b/deep.toml",
        "a/z.toml",
        "a.toml",
        "b/.hidden.toml",
        "b/a.toml",
        "b/c.toml",
        "z.toml",
    ]
    .iter()
    .map(PathBuf::from)
    .collect();
    assert_eq!(rel, expected);
    // deterministic
    assert_eq!(find_configs(d).unwrap(), found);
    // paths are under the directory as given
    assert!(found.iter().all(|p| p.starts_with(d)));
}

#[test]
fn empty_and_missing_dirs() {
    let dir = tempfile::tempdir().unwrap();
    assert!(find_configs(dir.path()).unwrap().is_empty());
    let missing = dir.path().join("nope");
    let e = find_configs(&missing).unwrap_err();
    assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::Io);
    assert!(e
        .to_string()
        .starts_with(&format!("{}: cannot read directory: ", missing.display())));
}
