//! Every input parser under mutation (issue 15, a first step): the seeds
//! in `fuzz/corpus/<target>/` (valid files of each format) mutated by
//! byte flips, insertions, deletions, duplications and truncations, and
//! plain random bytes; no parser panics or takes 5 s on a case, and
//! every error names the file. 300 cases per target here
//! (`SLAMHDL_FUZZ_CASES` raises it: `scripts/fuzz`); the seeds themselves
//! parse.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

fn corpus(target: &str) -> Vec<Vec<u8>> {
    let dir = slamhdl_verify::root().join("fuzz/corpus").join(target);
    let mut v: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .map(|p| (p.clone(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    assert!(!v.is_empty(), "{}: no seed", dir.display());
    v.into_iter().map(|(_, b)| b).collect()
}

fn cases() -> u32 {
    std::env::var("SLAMHDL_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(300)
}

/// A mutation: kind, position (scaled to the input), byte.
type Op = (u8, u32, u8);

fn mutate(seed: &[u8], ops: &[Op]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for &(kind, pos, byte) in ops {
        let at = if b.is_empty() { 0 } else { pos as usize % (b.len() + 1) };
        match kind % 6 {
            0 if at < b.len() => b[at] ^= byte | 1,
            1 => b.insert(at, byte),
            2 if at < b.len() => {
                b.remove(at);
            }
            3 => b.truncate(at),
            4 => {
                let end = (at + byte as usize).min(b.len());
                let chunk = b[at.min(end)..end].to_vec();
                b.splice(at..at, chunk);
            }
            _ => {
                // a digit, a sign, a separator or a line end: the parsers' alphabet
                let c = b"0123456789-+.eE, \n\t#x"[byte as usize % 21];
                if at < b.len() {
                    b[at] = c;
                } else {
                    b.push(c);
                }
            }
        }
    }
    b
}

/// Runs `check` on `cases()` inputs: mutated seeds of `target`, and one in
/// eight plain random bytes.
fn fuzz(target: &str, check: impl Fn(&Path, &[u8]) -> Result<(), String>) {
    let seeds = corpus(target);
    let path = PathBuf::from(format!("fuzz/{target}/input"));
    for s in &seeds {
        check(&path, s).unwrap_or_else(|e| panic!("{target}: a seed does not pass: {e}"));
    }
    let strategy = (any::<u8>(), 0..seeds.len(), prop::collection::vec((any::<u8>(), any::<u32>(), any::<u8>()), 0..24), prop::collection::vec(any::<u8>(), 0..256));
    let mut runner = TestRunner::new(Config { cases: cases(), failure_persistence: None, ..Config::default() });
    runner
        .run(&strategy, |(pick, k, ops, random)| {
            let input = if pick % 8 == 0 { random } else { mutate(&seeds[k], &ops) };
            let t = std::time::Instant::now();
            let _ = check(&path, &input);
            prop_assert!(t.elapsed().as_secs() < 5, "a case took {:?}", t.elapsed());
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{target}: {e}"));
}

/// An error must name the file.
fn named<T, E: std::fmt::Display>(path: &Path, r: Result<T, E>) -> Result<(), String> {
    match r {
        Ok(_) => Ok(()),
        Err(e) => {
            let m = e.to_string();
            assert!(m.contains(&path.display().to_string()), "the error does not name the file: {m}");
            Err(m)
        }
    }
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn events() {
    fuzz("events", |p, b| named(p, slamhdl_events::text::parse_events(p, &text(b), 240, 180)));
}

#[test]
fn trajectory() {
    fuzz("trajectory", |p, b| named(p, slamhdl_events::text::parse_trajectory(p, &text(b))));
}

#[test]
fn calib() {
    fuzz("calib", |p, b| named(p, slamhdl_events::text::parse_calib(p, &text(b), (240, 180))));
}

#[test]
fn packets() {
    fuzz("packets", |p, b| named(p, slamhdl_emvs::packets_file::parse_packets(p, &text(b), None)));
}

#[test]
fn points() {
    fuzz("points", |p, b| named(p, slamhdl_engines::frontend::parse_points(p, &text(b), 64, 48)));
}

#[test]
fn npy() {
    fuzz("npy", |p, b| named(p, slamhdl_io::npy::read_f32(&p.display().to_string(), b)));
}

#[test]
fn config() {
    fuzz("config", |p, b| named(p, slamhdl_config::parse_str(p, &text(b))));
}

#[test]
fn pgm() {
    // read_pgm names the file; write each case to one
    let dir = slamhdl_verify::scratch("fuzz_pgm");
    let file = dir.join("input.pgm");
    fuzz("pgm", |_, b| {
        std::fs::write(&file, b).unwrap();
        named(&file, slamhdl_golden::pgm::read_pgm(&file))
    });
}
