//! The harness's C++ lives in `crates/cosim/cpp/` as real C++: the shared
//! header compiles on its own without a warning, its random generator is
//! the Rust bench's (`slamhdl_cosim::bench::BenchRng`) bit for bit, and no
//! Rust source of the crate holds C++.

use std::path::{Path, PathBuf};
use std::process::Command;

use slamhdl_cosim::bench::{BenchRng, IN_LANE_BASE, OUT_LANE_BASE};

fn cpp_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cpp")
}

fn cxx() -> String {
    std::env::var("CXX").unwrap_or_else(|_| "g++".into())
}

#[test]
fn shared_header_compiles_without_warnings() {
    let out = Command::new(cxx())
        .args(["-std=c++17", "-Wall", "-Wextra", "-Werror", "-fsyntax-only", "-x", "c++"])
        .arg(cpp_dir().join("bench_common.hpp"))
        .output()
        .expect("g++ runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn cpp_generator_draws_the_rust_schedule() {
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("rng.cpp");
    std::fs::write(
        &main,
        "#include \"bench_common.hpp\"\n\
         int main(int argc, char** argv) {\n\
         \x20   uint64_t seed = std::strtoull(argv[1], nullptr, 10);\n\
         \x20   for (int a = 2; a < argc; ++a) {\n\
         \x20       Rng r = Rng::lane(seed, std::strtoull(argv[a], nullptr, 10));\n\
         \x20       for (int k = 0; k < 50; ++k) {\n\
         \x20           const unsigned long long v = r.next();\n\
         \x20           const int c = r.chance(0.3) ? 1 : 0;\n\
         \x20           std::printf(\"%llu %d\\n\", v, c);\n\
         \x20       }\n\
         \x20   }\n\
         \x20   return argc > 0 ? 0 : 1;\n\
         }\n",
    )
    .unwrap();
    let exe = dir.path().join("rng");
    let out = Command::new(cxx())
        .args(["-std=c++17", "-Wall", "-Wextra", "-Werror", "-O1", "-I"])
        .arg(cpp_dir())
        .arg("-o")
        .arg(&exe)
        .arg(&main)
        .output()
        .expect("g++ runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lanes = [IN_LANE_BASE, IN_LANE_BASE + 1, OUT_LANE_BASE, OUT_LANE_BASE + 2];
    for seed in [1u64, 7, u64::MAX] {
        let out = Command::new(&exe)
            .arg(seed.to_string())
            .args(lanes.iter().map(|l| l.to_string()))
            .output()
            .unwrap();
        assert!(out.status.success());
        let mut expected = String::new();
        for &lane in &lanes {
            let mut r = BenchRng::lane(seed, lane);
            for _ in 0..50 {
                let v = r.next_u64();
                let c = r.chance(0.3);
                expected.push_str(&format!("{v} {}\n", c as u8));
            }
        }
        assert_eq!(String::from_utf8_lossy(&out.stdout), expected, "seed {seed}");
    }
}

#[test]
fn no_rust_source_of_the_crate_holds_cpp() {
    let mut stack = vec![Path::new(env!("CARGO_MANIFEST_DIR")).join("src")];
    let mut seen = 0;
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                seen += 1;
                let text = std::fs::read_to_string(&p).unwrap();
                assert!(!text.contains(concat!("#include", " <")), "{} holds C++", p.display());
            }
        }
    }
    assert!(seen >= 8, "read {seen} files");
}
