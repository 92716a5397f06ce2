//! The BRIEF unit (`<name>_brief`), Piat et al. 2018, section 6.3 and
//! Fig. 20: the 128 binary tests of `docs/brief.md` (rules 1 to 3) on the
//! 9x9 window that the FAST detector shares, one descriptor per clock.
//!
//! Inputs: the window pixels the tests use, `pix_<dx+4>_<dy+4>` (8 bits
//! each), at stage 0. Output: `descriptor`, bit `m` = `I(p + d1) < I(p +
//! d2)` of test `m`, registered: [`LATENCY`] stage.

use slamhdl_hdl::ir::Design;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{ElabError, ModuleBuilder, Ty, Val};

/// Tests per descriptor (its bits).
pub const TESTS: usize = 128;

/// Register stages: the comparators' results are registered once.
pub const LATENCY: u32 = 1;

/// The input port of window position `(dx, dy)`.
pub fn port(dx: i32, dy: i32) -> String {
    format!("pix_{}_{}", dx + 4, dy + 4)
}

/// The distinct positions the tests read, in order of first use.
pub fn inputs(pairs: &[[i8; 4]]) -> Vec<(i32, i32)> {
    let mut out: Vec<(i32, i32)> = vec![];
    for t in pairs {
        for p in [(t[0] as i32, t[1] as i32), (t[2] as i32, t[3] as i32)] {
            if !out.contains(&p) {
                out.push(p);
            }
        }
    }
    out
}

/// The BRIEF unit for the tests `pairs` (`[dx1, dy1, dx2, dy2]`, test 0
/// first).
pub fn build(prefix: &str, pairs: &[[i8; 4]]) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&format!("{prefix}_brief"));
    m.set_doc(&format!(
        "BRIEF: {} binary tests I(p + d1) < I(p + d2) on the 9x9 window, one descriptor per clock (docs/brief.md).",
        pairs.len()
    ));
    m.set_latency(LATENCY);
    let ce = m.input("ce", Ty::bit());
    let pos = inputs(pairs);
    let pix: Vec<Val> = pos.iter().map(|&(dx, dy)| m.input(&port(dx, dy), Ty::u(8))).collect();
    let at = |dx: i8, dy: i8| pix[pos.iter().position(|&p| p == (dx as i32, dy as i32)).expect("listed")].clone();
    // bit m is test m: concat takes the most significant first
    let bits: Vec<Val> = pairs.iter().rev().map(|t| at(t[0], t[1]).lt(&at(t[2], t[3]))).collect();
    let d = m.register("descriptor_r", &concat(&bits), Some(&ce), None);
    m.output_val("descriptor", &d);
    m.finish()
}
