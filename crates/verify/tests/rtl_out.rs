//! `rtl-out/` and `testbenches/` are exactly what the generator writes today
//! for every shipped config (resources.json and rate.json aside), and generation is
//! deterministic.

use slamhdl_config::ConfigFile;
use slamhdl_verify::root;
use slamhdl_io::manifest::{Manifest, MANIFEST};
use std::collections::BTreeSet;

fn hardware_configs() -> Vec<slamhdl_config::HardwareConfig> {
    let paths = slamhdl_config::find_configs(&root().join("configs")).unwrap();
    assert!(!paths.is_empty());
    paths
        .iter()
        .filter_map(|p| match slamhdl_config::parse_file(p).unwrap_or_else(|e| panic!("{e}")) {
            ConfigFile::Hardware(mut c) => {
                // the committed files name the config relative to the root
                c.path = p.strip_prefix(root()).unwrap().to_path_buf();
                Some(c)
            }
            ConfigFile::NonHardware { .. } => None,
        })
        .collect()
}

fn listing(dir: &std::path::Path) -> BTreeSet<String> {
    fn walk(base: &std::path::Path, d: &std::path::Path, out: &mut BTreeSet<String>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            // build products of a user's `make` in testbenches/<name>/ (ignored by git)
            if p.file_name().is_some_and(|n| n == "obj_dir") {
                continue;
            }
            if p.is_dir() {
                walk(base, &p, out);
            } else {
                out.insert(p.strip_prefix(base).unwrap().to_string_lossy().replace('\\', "/"));
            }
        }
    }
    let mut s = BTreeSet::new();
    if dir.exists() {
        walk(dir, dir, &mut s);
    }
    s
}

#[test]
fn committed_rtl_and_testbenches_are_fresh() {
    let cfgs = hardware_configs();
    for name in ["fast_vga", "fast_davis", "eventor_davis", "eventor_davis_fast"] {
        assert!(cfgs.iter().any(|c| c.name == name), "{name}: not among the shipped hardware configs");
    }
    let mut stale = vec![];
    for c in &cfgs {
        let g = slamhdl_gen::generate(c).unwrap_or_else(|e| panic!("{e}"));
        for (base, files) in [(root().join("rtl-out").join(&g.name), &g.rtl), (root().join("testbenches").join(&g.name), &g.testbench)] {
            let mut want: BTreeSet<String> = files.iter().map(|(p, _)| p.clone()).collect();
            // the manifest generate writes beside the files (slamhdl_io)
            want.insert(MANIFEST.to_string());
            let manifest = Manifest::of("generate", files.iter().map(|(p, b)| (p.as_str(), b.as_slice()))).to_text();
            match std::fs::read(base.join(MANIFEST)) {
                Ok(b) if b == manifest.as_bytes() => {}
                Ok(_) => stale.push(format!("{}/{MANIFEST}: differs", base.display())),
                Err(_) => stale.push(format!("{}/{MANIFEST}: missing", base.display())),
            }
            let mut have = listing(&base);
            have.remove("resources.json");
            have.remove("rate.json");
            for extra in have.difference(&want) {
                stale.push(format!("{}/{extra}: not generated any more", base.display()));
            }
            for (rel, bytes) in files {
                match std::fs::read(base.join(rel)) {
                    Ok(b) if &b == bytes => {}
                    Ok(_) => stale.push(format!("{}/{rel}: differs", base.display())),
                    Err(_) => stale.push(format!("{}/{rel}: missing", base.display())),
                }
            }
        }
    }
    assert!(
        stale.is_empty(),
        "rtl-out/ or testbenches/ is stale; run `cargo run --release -p slamhdl -- generate --all`:\n{}",
        stale.join("\n")
    );
}

#[test]
fn generation_is_deterministic() {
    for c in hardware_configs() {
        let a = slamhdl_gen::generate(&c).unwrap();
        let b = slamhdl_gen::generate(&c).unwrap();
        assert_eq!(a.rtl, b.rtl, "{}", c.name);
        assert_eq!(a.testbench, b.testbench, "{}", c.name);
        for (name, bytes) in a.rtl.iter().chain(&a.testbench) {
            let text = String::from_utf8_lossy(bytes);
            assert!(!text.contains("/work/") && !text.contains(&*root().to_string_lossy()), "{name}: absolute path");
        }
    }
}
