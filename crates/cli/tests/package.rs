//! `slamhdl package` (issue 14, must-show 1) for every shipped config: the
//! files it must write (the RTL behind the AXI4-Lite slave, exactly one C
//! header and one driver example, the IP packaging, block-design and build
//! scripts, the FuseSoC core, the harness), byte-identical on a second
//! run; every TCL script run by `tclsh` against the stub of the Vivado
//! commands (`slamhdl_flow::package::tcl_stub`), and a misspelt command
//! failing there; the header and the driver compiled by gcc; the core
//! checked by FuseSoC (`fusesoc core-info`, from `target/fusesoc`, which
//! `scripts/setup` installs; skipped with a message when it is not there).
//! A config that is not one is refused and writes nothing.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{bin, tmp};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

const SHIPPED: [&str; 7] =
    ["fast_vga", "fast_davis", "slam_frontend_vga", "ekf_n20", "ekf_n20_sym8", "eventor_davis", "eventor_davis_fast"];

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((p.strip_prefix(dir).unwrap().display().to_string(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

fn tclsh(dir: &Path, stub: &Path, script: &str) -> std::process::Output {
    let run = dir.join("run_stub.tcl");
    std::fs::write(&run, format!("source {{{}}}\nsource {{{script}}}\nputs checked\n", stub.display())).unwrap();
    let o = Command::new("tclsh").arg(&run).current_dir(dir).output().expect("tclsh runs (scripts/setup installs tcl)");
    std::fs::remove_file(&run).unwrap();
    o
}

#[test]
fn every_shipped_config_packages_and_its_files_check() {
    let d = tmp("package");
    let stub = d.join("vivado_stub.tcl");
    std::fs::write(&stub, slamhdl_flow::package::tcl_stub()).unwrap();
    let fusesoc = root().join("target/fusesoc/bin/fusesoc");
    if !fusesoc.exists() {
        eprintln!("FuseSoC is not in target/fusesoc (scripts/setup installs it): the .core check is skipped");
    }
    for name in SHIPPED {
        let cfg = root().join(format!("configs/{name}.toml"));
        let (a, b) = (d.join("a"), d.join("b"));
        for out in [&a, &b] {
            let o = bin().arg("package").arg(&cfg).arg("--out").arg(out).output().unwrap();
            assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        }
        let p = a.join(name);
        let fs = files(&p);
        assert_eq!(fs, files(&b.join(name)), "{name}: the same config gives the same bytes");
        let names: Vec<&str> = fs.iter().map(|(n, _)| n.as_str()).collect();
        for must in ["ip/package_ip.tcl", "bd/zedboard.tcl", "build.tcl", "regmap.md", "README.md", "testbench/Makefile", &format!("{name}.core")] {
            assert!(names.contains(&must), "{name}: no {must}");
        }
        let headers: Vec<&&str> = names.iter().filter(|n| n.ends_with(".h")).collect();
        let drivers: Vec<&&str> = names.iter().filter(|n| n.ends_with("_driver.c")).collect();
        assert_eq!((headers.len(), drivers.len()), (1, 1), "{name}: exactly one C header and one driver");
        assert!(names.iter().any(|n| n.starts_with("rtl/") && n.ends_with("_axi.v")), "{name}: the wrapper's RTL");
        let top = std::fs::read_to_string(p.join(names.iter().find(|n| n.ends_with("_axi.v")).unwrap())).unwrap();
        for port in ["s_axi_control_awaddr", "s_axi_control_rdata", "irq", "aclk", "aresetn"] {
            assert!(top.contains(port), "{name}: the top has {port}");
        }
        // Vivado's interface attributes, FREQ_HZ the config's clock
        let mhz = std::fs::read_to_string(&cfg).unwrap().lines().find_map(|l| l.trim().strip_prefix("clock_mhz = ").map(|v| v.split('#').next().unwrap().trim().parse::<f64>().unwrap())).unwrap_or(100.0);
        let hz = format!("FREQ_HZ {}", (mhz * 1e6).round() as u64);
        assert!(top.contains("(* X_INTERFACE_INFO = \"xilinx.com:signal:interrupt:1.0 irq INTERRUPT\" *)"), "{name}");
        assert!(top.contains("(* X_INTERFACE_PARAMETER = \"SENSITIVITY LEVEL_HIGH\" *)"), "{name}");
        assert!(top.contains(&format!("ASSOCIATED_RESET aresetn, {hz}")), "{name}: {hz}");
        assert!(top.contains("(* X_INTERFACE_INFO = \"xilinx.com:interface:aximm:1.0 s_axi_control AWADDR\" *)"), "{name}");
        // the packaged RTL, attributes and all, passes Verilator's lint and Icarus
        let rtl: Vec<String> = names.iter().filter(|n| n.starts_with("rtl/")).map(|n| n.to_string()).collect();
        let top_name = names.iter().find(|n| n.ends_with("_axi.v")).unwrap().trim_start_matches("rtl/").trim_end_matches(".v").to_string();
        let o = Command::new("verilator").args(["--lint-only", "-Wall", "-Wno-DECLFILENAME", "-Wno-UNUSEDSIGNAL", "--top-module", &top_name]).args(&rtl).current_dir(&p).output().unwrap();
        assert!(o.status.success(), "{name}: verilator --lint-only: {}", String::from_utf8_lossy(&o.stderr));
        let o = Command::new("iverilog").args(["-g2005", "-o", "/dev/null", "-s", &top_name]).args(&rtl).current_dir(&p).output().unwrap();
        assert!(o.status.success(), "{name}: iverilog: {}", String::from_utf8_lossy(&o.stderr));
        for script in ["ip/package_ip.tcl", "bd/zedboard.tcl", "build.tcl"] {
            let o = tclsh(&p, &stub, script);
            assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("checked"), "{name} {script}: {}", String::from_utf8_lossy(&o.stderr));
        }
        let o = Command::new("gcc")
            .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c", drivers[0], "-o", "/dev/null"])
            .current_dir(&p)
            .output()
            .expect("gcc runs");
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        if fusesoc.exists() {
            let o = Command::new(&fusesoc)
                .args(["--cores-root", "."])
                .args(["core-info", &format!("slamhdl.org:slamhdl:{name}:1.0")])
                .current_dir(&p)
                .output()
                .unwrap();
            let out = String::from_utf8_lossy(&o.stdout);
            assert!(o.status.success() && out.contains("sim") && out.contains("synth"), "{name}: fusesoc core-info:\n{out}\n{}", String::from_utf8_lossy(&o.stderr));
        }
    }
    // the stub catches a misspelt Vivado command
    let p = d.join("a/fast_vga");
    let bd = std::fs::read_to_string(p.join("bd/zedboard.tcl")).unwrap();
    std::fs::write(p.join("bad.tcl"), bd.replacen("create_bd_cell", "create_bd_cel", 1)).unwrap();
    let o = tclsh(&p, &stub, "bad.tcl");
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("invalid command name \"create_bd_cel\""));
}

#[test]
fn a_bad_config_writes_nothing() {
    let d = tmp("package_bad");
    let cfg = d.join("x.toml");
    std::fs::write(&cfg, "[design]\nname = \"x\"\ncore = \"kzkt\"\n\n[kzkt]\nn = 2000\n").unwrap();
    let o = bin().arg("package").arg(&cfg).arg("--out").arg(d.join("out")).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("kzkt.n"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!d.join("out").exists());
    let o = bin().arg("package").arg(root().join("configs/scenes/slider.toml")).arg("--out").arg(d.join("out")).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(!d.join("out").exists());
}
