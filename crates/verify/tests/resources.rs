//! `fast_vga` (FAST + tessellation, the paper's design point) stays within the
//! paper's Table 1 budget in Yosys's `synth_xilinx -family xc7` counts: at most
//! 5,963 LUTs and 8,281 flip-flops, one RAMB36 (the paper's figure), no DSP,
//! no latch. These are Yosys counts, a sanity bound for Vivado's.

use slamhdl_verify::{config, scratch};

#[test]
fn fast_vga_fits_the_papers_budget() {
    let g = slamhdl_gen::generate(&config("fast_vga.toml")).unwrap();
    let dir = scratch("resources_fast_vga");
    for (rel, bytes) in &g.rtl {
        if rel.ends_with(".v") {
            std::fs::write(dir.join(rel), bytes).unwrap();
        }
    }
    let r = slamhdl_flow::run_yosys(&dir, &g.rtl_set).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.lut_total <= 5963, "{} LUTs", r.lut_total);
    assert!(r.ff <= 8281, "{} FFs", r.ff);
    assert!(r.ramb36e1 as f64 + r.ramb18e1 as f64 / 2.0 <= 1.0, "{} RAMB36 + {} RAMB18", r.ramb36e1, r.ramb18e1);
    assert_eq!(r.dsp48e1, 0);
    assert_eq!(r.latches, 0);
    assert!(r.logic_depth > 0);
    // rtl_sha256 is the SHA-256 of the synthesized files in filelist.f order
    let mut all = Vec::new();
    for f in &g.rtl_set.files {
        all.extend_from_slice(&g.rtl.iter().find(|(p, _)| p == f).unwrap().1);
    }
    assert_eq!(r.rtl_sha256, slamhdl_io::manifest::sha256_hex(&all));
    assert!(r.to_json().contains(&format!("\"rtl_sha256\": \"{}\"", r.rtl_sha256)));
}
