//! `slamhdl`: the command-line interface. It only parses arguments, calls the
//! library crates and writes their files atomically; see ARCHITECTURE.md.

use clap::{Parser, Subcommand};
use slamhdl_config::atomic::AtomicDir;
use slamhdl_config::{find_configs, parse_file, ConfigFile, HardwareConfig};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "slamhdl", version, about = "Generate verified RTL for embedded SLAM accelerators (Zynq-7020)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate the RTL, report, Vivado scripts and testbench of a config.
    Generate {
        /// A hardware config (TOML). Omit with --all.
        config: Option<PathBuf>,
        /// Every hardware config under --configs (scene configs are skipped).
        #[arg(long)]
        all: bool,
        /// Where --all looks for configs.
        #[arg(long, default_value = "configs")]
        configs: PathBuf,
        /// Output root: files go to OUT/<config name>/.
        #[arg(long, default_value = "rtl-out")]
        out: PathBuf,
        /// Testbench root: the Verilator harness goes to TB_OUT/<config name>/.
        #[arg(long, default_value = "testbenches")]
        tb_out: PathBuf,
    },
    /// Synthesize the generated RTL with Yosys (synth_xilinx -family xc7) and
    /// write resources.json beside it.
    Report {
        /// A hardware config (TOML).
        config: PathBuf,
        /// Output root used by `generate`.
        #[arg(long, default_value = "rtl-out")]
        out: PathBuf,
    },
}

fn fail(msg: impl std::fmt::Display) -> ExitCode {
    for line in msg.to_string().lines() {
        eprintln!("error: {line}");
    }
    ExitCode::FAILURE
}

/// A hardware config, or `None` with the kind of a config that describes no
/// hardware.
fn load(path: &Path) -> Result<Result<HardwareConfig, &'static str>, String> {
    match parse_file(path).map_err(|e| e.to_string())? {
        ConfigFile::Hardware(c) => Ok(Ok(c)),
        ConfigFile::NonHardware { kind, .. } => Ok(Err(kind)),
    }
}

/// Write a directory's files atomically, keeping `keep` files of an older run.
fn write_dir(dir: &Path, files: &[(String, Vec<u8>)], keep: &[&str]) -> Result<(), String> {
    if let Some(parent) = dir.parent() {
        if !parent.as_os_str().is_empty() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
    }
    let mut d = AtomicDir::begin(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for (rel, bytes) in files {
        d.write(Path::new(rel), bytes).map_err(|e| format!("{}/{rel}: {e}", dir.display()))?;
    }
    d.commit_preserving(keep).map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(())
}

fn generate_one(cfg: &HardwareConfig, out: &Path, tb_out: &Path) -> Result<(), String> {
    let g = slamhdl_gen::generate(cfg).map_err(|e| e.to_string())?;
    write_dir(&out.join(&g.name), &g.rtl, &["resources.json"])?;
    write_dir(&tb_out.join(&g.name), &g.testbench, &[])?;
    println!("{}: wrote {}/ and {}/", cfg.path.display(), out.join(&g.name).display(), tb_out.join(&g.name).display());
    Ok(())
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Generate { config, all, configs, out, tb_out } => {
            let paths = match (config, all) {
                (Some(_), true) => return Err("give a config or --all, not both".into()),
                (None, false) => return Err("give a config file, or --all for every config under --configs".into()),
                (Some(p), false) => vec![p],
                (None, true) => find_configs(&configs).map_err(|e| e.to_string())?,
            };
            // Validate and elaborate everything first: nothing is written if any fails.
            let mut cfgs = vec![];
            let mut errors = vec![];
            for p in &paths {
                match load(p) {
                    Ok(Ok(c)) => cfgs.push(c),
                    Ok(Err(kind)) if all => println!("{}: skipped, a `[{kind}]` config describes no hardware", p.display()),
                    Ok(Err(kind)) => errors.push(format!("{}: a `[{kind}]` config describes no hardware", p.display())),
                    Err(e) => errors.push(e),
                }
            }
            for c in &cfgs {
                if let Err(e) = slamhdl_gen::elaborate(c) {
                    errors.push(e.to_string());
                }
            }
            if !errors.is_empty() {
                return Err(errors.join("\n"));
            }
            let mut names = std::collections::BTreeMap::new();
            for c in &cfgs {
                if let Some(prev) = names.insert(c.name.clone(), c.path.clone()) {
                    return Err(format!(
                        "{}: design.name `{}` is also used by {}; names must be unique",
                        c.path.display(),
                        c.name,
                        prev.display()
                    ));
                }
            }
            for c in &cfgs {
                generate_one(c, &out, &tb_out)?;
            }
            Ok(())
        }
        Command::Report { config, out } => {
            let cfg = load(&config)?
                .map_err(|kind| format!("{}: a `[{kind}]` config describes no hardware", config.display()))?;
            let g = slamhdl_gen::generate(&cfg).map_err(|e| e.to_string())?;
            let dir = out.join(&g.name);
            // Synthesize exactly what generate writes: regenerate when stale.
            let stale = g.rtl.iter().any(|(rel, bytes)| std::fs::read(dir.join(rel)).ok().as_deref() != Some(bytes.as_slice()));
            if stale {
                write_dir(&dir, &g.rtl, &["resources.json"])?;
                println!("{}: regenerated {}/", config.display(), dir.display());
            }
            let res = slamhdl_flow::run_yosys(&dir, &g.rtl_set).map_err(|e| e.to_string())?;
            let json = res.to_json();
            slamhdl_config::atomic::write_file_atomic(&dir.join("resources.json"), json.as_bytes())
                .map_err(|e| format!("{}/resources.json: {e}", dir.display()))?;
            print!("{json}");
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(e),
    }
}
