//! Contiguity (`<name>_fast_contiguity`): whether N circularly contiguous
//! circle pixels are all brighter or all darker. All 16 arcs of each polarity
//! are tested in parallel (32 N-input ANDs and a 32-input OR), registered once.

use slamhdl_hdl::ir::Design;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{ElabError, ModuleBuilder, Ty, Val};

/// Register stages.
pub const LATENCY: u32 = 1;

fn any_arc(v: &Val, n: u32) -> Val {
    let arcs: Vec<Val> = (0..16u32)
        .map(|start| {
            let bits: Vec<Val> = (0..n).map(|k| v.bit((start + k) % 16)).collect();
            concat(&bits).all_ones()
        })
        .collect();
    concat(&arcs).any()
}

/// The contiguity module for arcs of `n` pixels.
pub fn build(prefix: &str, n: u32) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&format!("{prefix}_fast_contiguity"));
    m.set_doc(&format!("FAST contiguity: {n} contiguous brighter or darker pixels on the circle, all arcs in parallel."));
    m.set_latency(LATENCY);
    let ce = m.input("ce", Ty::bit());
    let bright = m.input("bright", Ty::u(16));
    let dark = m.input("dark", Ty::u(16));
    let b = m.name("bright_arc", &any_arc(&bright, n));
    let d = m.name("dark_arc", &any_arc(&dark, n));
    let c = m.register("corner_r", &(&b | &d), Some(&ce), None);
    m.output_val("corner", &c);
    m.finish()
}
