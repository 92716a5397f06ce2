//! `slamhdl kzkt` through the binary (issue 13): the golden model, the DSL
//! simulator and Verilator write identical `P_out.npy` for the shipped
//! configs (n = 159) and for small ones, the hardware engines with random
//! idle cycles and back-pressure; `stats.json` has the compute cycles at the
//! top level and the transfers under `transfer`, and no other top-level
//! key with `cycles`; `--seed` writes its inputs, which `--input` reads
//! back to the same result. Bad input (a shape or dtype that does not fit
//! the config, `fortran_order: True`, `--out` equal to `--input`, both or
//! neither of `--seed` and `--input`, an `n` beyond the block RAM) is
//! refused naming the file, exit code 1, nothing written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{bin, tmp};

fn ok(c: &mut Command) -> Output {
    let o = c.output().unwrap();
    assert!(o.status.success(), "{c:?}\n{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn fails(c: &mut Command) -> String {
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{c:?} should fail\n{}", String::from_utf8_lossy(&o.stdout));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn config(dir: &Path, n: u32, pes: u32, mode: &str, symmetric: bool) -> PathBuf {
    let p = dir.join("k.toml");
    std::fs::write(
        &p,
        format!("[design]\nname = \"kz_cli\"\ncore = \"kzkt\"\n\n[kzkt]\nn = {n}\npe_count = {pes}\nmode = \"{mode}\"\nsymmetric = {symmetric}\n"),
    )
    .unwrap();
    p
}

fn stats(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("stats.json")).unwrap()).unwrap()
}

/// The three engines on one problem: identical P_out.npy.
fn three_engines(cfg: &Path, d: &Path, seed: u64) {
    let g = d.join("golden");
    ok(bin().args(["kzkt", "--seed", &seed.to_string(), "--out"]).arg(&g).arg("--config").arg(cfg));
    let want = std::fs::read(g.join("P_out.npy")).unwrap();
    for (e, extra) in [("sim", ["--idle", "0.2", "--stall", "0.3"]), ("verilator", ["--idle", "0.1", "--stall", "0.5"])] {
        let o = d.join(e);
        ok(bin().args(["kzkt", "--engine", e, "--input"]).arg(&g).arg("--out").arg(&o).arg("--config").arg(cfg).args(extra));
        assert_eq!(std::fs::read(o.join("P_out.npy")).unwrap(), want, "{e}");
        let s = stats(&o);
        assert_eq!(s["cycles"], stats(&g)["cycles"], "{e}: the RTL's compute cycles are the formula's");
        assert!(s["transfer"]["load"].as_u64().unwrap() >= stats(&g)["transfer"]["load"].as_u64().unwrap());
    }
}

#[test]
fn the_three_engines_agree_on_the_shipped_configs() {
    let d = tmp("kzkt_shipped");
    for (k, c) in ["ekf_n20.toml", "ekf_n20_sym8.toml"].iter().enumerate() {
        three_engines(&root().join("configs").join(c), &d.join(k.to_string()), 7 + k as u64);
    }
    let s = stats(&d.join("0/golden"));
    assert_eq!((s["n"].as_u64(), s["pe_count"].as_u64(), s["mode"].as_str()), (Some(159), Some(4), Some("ieee")));
    assert!(s["cycles"].as_u64().unwrap() <= 24_000, "the paper's 0.25 ms at 96 MHz");
    let keys: Vec<&String> = s.as_object().unwrap().keys().filter(|k| k.contains("cycles")).collect();
    assert_eq!(keys, ["cycles"]);
    assert!(s["error"]["max_rel"].as_f64().unwrap() < 1e-2 && s["error"]["max_abs_over_max_ref"].as_f64().unwrap() < 1e-6, "{s}");
}

#[test]
fn small_configs_and_the_default() {
    let d = tmp("kzkt_small");
    three_engines(&config(&d, 11, 3, "flush_to_zero", true), &d.join("a"), 3);
    // no --config: the built-in configs/ekf_n20.toml
    let o = d.join("default");
    ok(bin().args(["kzkt", "--seed", "2", "--out"]).arg(&o));
    assert_eq!(stats(&o)["config"], "ekf_n20");
    // --seed writes the inputs; --input reads them back to the same P_out
    let again = d.join("again");
    ok(bin().args(["kzkt", "--input"]).arg(&o).arg("--out").arg(&again));
    assert_eq!(std::fs::read(o.join("P_out.npy")).unwrap(), std::fs::read(again.join("P_out.npy")).unwrap());
    assert!(!again.join("P.npy").exists(), "--input writes no inputs");
}

fn npy(shape: &[usize], descr: &str, fortran: bool, words: usize) -> Vec<u8> {
    let shape = format!("({})", shape.iter().map(|d| format!("{d}, ")).collect::<String>());
    let h = format!("{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}\n", if fortran { "True" } else { "False" });
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend_from_slice(&(h.len() as u16).to_le_bytes());
    b.extend_from_slice(h.as_bytes());
    b.extend(std::iter::repeat_n(0u8, words * if descr == "<f8" { 8 } else { 4 }));
    b
}

#[test]
fn bad_inputs_are_refused_by_name_and_write_nothing() {
    let d = tmp("kzkt_bad");
    let cfg = config(&d, 5, 2, "ieee", false);
    let inp = d.join("in");
    std::fs::create_dir_all(&inp).unwrap();
    let good = |inp: &Path| {
        std::fs::write(inp.join("P.npy"), npy(&[5, 5], "<f4", false, 25)).unwrap();
        std::fs::write(inp.join("K.npy"), npy(&[5, 2], "<f4", false, 10)).unwrap();
        std::fs::write(inp.join("Z.npy"), npy(&[2, 2], "<f4", false, 4)).unwrap();
    };
    good(&inp);
    let out = d.join("out");
    let run = |out: &Path| {
        let mut c = bin();
        c.args(["kzkt", "--input"]).arg(&inp).arg("--out").arg(out).arg("--config").arg(&cfg);
        c
    };
    ok(&mut run(&out));
    std::fs::remove_dir_all(&out).unwrap();
    for (file, bytes, what) in [
        ("P.npy", npy(&[5, 4], "<f4", false, 20), "P.npy: shape [5, 4] does not fit the config: expected [5, 5] (n = 5)"),
        ("K.npy", npy(&[5, 3], "<f4", false, 15), "K.npy: shape [5, 3] does not fit the config: expected [5, 2]"),
        ("Z.npy", npy(&[4], "<f4", false, 4), "Z.npy: shape [4] does not fit the config: expected [2, 2]"),
        ("P.npy", npy(&[5, 5], "<f8", false, 25), "P.npy: dtype '<f8' is not allowed: expected '<f4'"),
        ("K.npy", npy(&[5, 2], ">f4", false, 10), "K.npy: dtype '>f4' is not allowed"),
        ("P.npy", npy(&[5, 5], "<f4", true, 25), "P.npy: fortran_order is True"),
        ("Z.npy", npy(&[2, 2], "<f4", false, 3), "Z.npy: the data is 12 bytes but the shape [2, 2] needs 16"),
        ("P.npy", b"not numpy".to_vec(), "P.npy: not a NumPy .npy file"),
    ] {
        good(&inp);
        std::fs::write(inp.join(file), bytes).unwrap();
        let e = fails(&mut run(&out));
        assert!(e.contains(what), "{file}: {e}");
        assert!(!out.exists(), "{file}: nothing is written");
    }
    good(&inp);
    let e = fails(&mut run(&inp));
    assert!(e.contains("is the --input directory") && e.contains("P.npy"), "{e}");
    let e = fails(bin().args(["kzkt", "--out"]).arg(&out).arg("--config").arg(&cfg));
    assert!(e.contains("exactly one of --seed"), "{e}");
    let e = fails(bin().args(["kzkt", "--seed", "1", "--idle", "0.5", "--out"]).arg(&out).arg("--config").arg(&cfg));
    assert!(e.contains("--idle is an option of --engine sim"), "{e}");
    let e = fails(bin().args(["kzkt", "--seed", "1", "--engine", "sim", "--stall", "1.5", "--out"]).arg(&out).arg("--config").arg(&cfg));
    assert!(e.contains("--stall 1.5: a probability must be in [0, 1)"), "{e}");
    // beyond the block RAM: the field, the limit
    let big = config(&d, 1000, 2, "ieee", false);
    let e = fails(bin().args(["kzkt", "--seed", "1", "--out"]).arg(&out).arg("--config").arg(&big));
    assert!(e.contains("k.toml:6:5: field `kzkt.n` = 1000 does not fit the Zynq-7020's block RAM with 2 PEs"), "{e}");
    assert!(e.contains("(allowed 1..="), "{e}");
    let e = fails(bin().args(["kzkt", "--seed", "1", "--out"]).arg(&out).arg("--config").arg(root().join("configs/fast_vga.toml")));
    assert!(e.contains("`design.core` must be \"kzkt\""), "{e}");
    assert!(!out.exists());
}
