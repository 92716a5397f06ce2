//! `cargo run -p slamhdl-emvs --release --example emvs -- --events F --poses F --calib F --out DIR`:
//! the `slamhdl emvs` subcommand on its own.

use clap::Parser;

#[derive(Parser)]
#[command(name = "emvs", about = "EMVS reconstruction (the `slamhdl emvs` subcommand)")]
struct Cli {
    #[command(flatten)]
    args: slamhdl_emvs::cli::EmvsArgs,
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = slamhdl_emvs::cli::run(&cli.args, false) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
