//! The FuseSoC core of a package (`slamhdl package`, issue 14): its `sim`
//! target, built by FuseSoC itself (`fusesoc run --target sim --build`,
//! from `target/fusesoc`, which `scripts/setup` installs), runs the
//! Verilator bench of the packaged top: an EKF update of the shipped
//! `configs/ekf_n20.toml` driven through its AXI4-Lite registers
//! (`slamhdl_verify::kzkt::axi_vectors`) with random idle cycles and
//! back-pressure passes, and a wrong expected word fails. Skipped, with a
//! message, when FuseSoC is not installed.

use slamhdl_cosim::bench::BenchOptions;
use slamhdl_cosim::verilator::StreamRun;
use slamhdl_golden::kzkt::Problem;
use slamhdl_verify::kzkt::{axi_design, axi_tb, axi_vectors};
use slamhdl_verify::{config, root, scratch};

#[test]
fn the_sim_target_of_the_ekf_n20_package_runs_the_bench() {
    let fusesoc = root().join("target/fusesoc/bin/fusesoc");
    if !fusesoc.exists() {
        eprintln!("FuseSoC is not in target/fusesoc (scripts/setup installs it): skipped");
        return;
    }
    let cfg = config("ekf_n20.toml");
    let pk = slamhdl_gen::package::package(&cfg).unwrap_or_else(|e| panic!("{e}"));
    let dir = scratch("fusesoc_ekf_n20");
    let _ = std::fs::remove_dir_all(&dir);
    for (f, bytes) in &pk.files {
        let p = dir.join(f);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, bytes).unwrap();
    }
    let o = std::process::Command::new(&fusesoc)
        .args(["--cores-root", ".", "run", "--target", "sim", "--build", "slamhdl.org:slamhdl:ekf_n20:1.0"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "fusesoc run --build: {}\n{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    let exe = dir.join("build/slamhdl.org_slamhdl_ekf_n20_1.0/sim-verilator/Vekf_n20_kzkt_axi");
    assert!(exe.exists(), "{} was not built", exe.display());
    let p = slamhdl_gen::kzkt::params(&cfg, cfg.core.as_kzkt().unwrap()).unwrap();
    let spec = axi_tb(&axi_design(&p));
    let v = axi_vectors(&p, &Problem::ekf(p.n as usize, 3), false);
    let bench = BenchOptions { max_cycles: 2_000_000, ..BenchOptions::schedule(3, 0.1, 0.2) };
    let vdir = dir.join("vectors");
    v.write_dir(&spec, &vdir).unwrap();
    let outcome = StreamRun { vectors: vdir.clone(), bench: bench.clone() }.run(&exe).unwrap();
    assert!(outcome.is_pass(), "{outcome}");
    let mut bad = v.clone();
    let w = bad.expected[0][100].tdata.low_u128();
    bad.expected[0][100].tdata = (w ^ 1).into();
    let bdir = dir.join("vectors_bad");
    bad.write_dir(&spec, &bdir).unwrap();
    let outcome = StreamRun { vectors: bdir, bench }.run(&exe).unwrap();
    assert!(!outcome.is_pass(), "a wrong word passed");
}
