//! The corner score (`<name>_fast_score`), equation 5 of Piat et al.:
//! `V = max(sum of brighter terms, sum of darker terms)`, two 16-input adder
//! trees with a register every two levels (8-bit terms widen to a 12-bit sum,
//! exact), then the maximum, registered.

use slamhdl_hdl::blocks::adder_tree::{adder_tree, stages};
use slamhdl_hdl::blocks::pipe::Pipe;
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{ElabError, ModuleBuilder, Ty};

use crate::corner::SCORE_BITS;

/// Register stages: two per tree of four levels, one for the maximum.
pub const LATENCY: u32 = 3;

/// The score module.
pub fn build(prefix: &str) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&format!("{prefix}_fast_score"));
    m.set_doc("FAST corner score (equation 5): two pipelined adder trees and their maximum.");
    m.set_latency(LATENCY);
    let ce = m.input("ce", Ty::bit());
    let mut p = Pipe::new("score", &ce);
    let mut b = vec![];
    let mut d = vec![];
    for i in 0..16 {
        b.push(p.at(&m.input(&format!("bterm_{i}"), Ty::u(8)), 0));
        d.push(p.at(&m.input(&format!("dterm_{i}"), Ty::u(8)), 0));
    }
    let sb = adder_tree(&mut m, &mut p, "bright", &b, 2);
    let sd = adder_tree(&mut m, &mut p, "dark", &d, 2);
    debug_assert_eq!(sb.stage, stages(16, 2));
    let v = p.reg(&mut m, "max", &p.at(&sb.v.max(&sd.v), sb.stage));
    debug_assert_eq!(v.stage, LATENCY);
    m.output_val("score", &v.v.extend(Ty::u(SCORE_BITS)));
    m.finish()
}
