//! The thresholder (`<name>_fast_thresholder`): for each circle pixel, whether
//! it is brighter (`I_x >= I_p + t`) or darker (`I_x <= I_p - t`), and its
//! score term (`I_x - I_p - t` or `I_p - I_x - t`, 0 when neither). `I_p + t`
//! is a `u9` and `I_p - t` an `s9`, both exact; each term is 0 ..= 254 by
//! construction and is narrowed to `u8` by a wrap that never happens.

use slamhdl_hdl::ir::Design;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Overflow, Round, Ty, Val};

/// Register stages.
pub const LATENCY: u32 = 1;

/// The thresholder module.
pub fn build(prefix: &str) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&format!("{prefix}_fast_thresholder"));
    m.set_doc("FAST thresholder: brighter and darker vectors and score terms of the 16 circle pixels.");
    m.set_latency(LATENCY);
    let ce = m.input("ce", Ty::bit());
    let centre = m.input("centre", Ty::u(8));
    let t = m.input("threshold", Ty::u(8));
    let circle: Vec<Val> = (0..16).map(|i| m.input(&format!("circle_{i}"), Ty::u(8))).collect();
    let hi = m.name("bright_limit", &(&centre + &t));
    let lo = m.name("dark_limit", &(&centre - &t));
    let mut bright = vec![];
    let mut dark = vec![];
    for (i, x) in circle.iter().enumerate() {
        let b = m.name(&format!("is_bright_{i}"), &x.ge(&hi));
        let d = m.name(&format!("is_dark_{i}"), &x.le(&lo));
        let zero = Val::uint(8, 0);
        let bt = mux(&b, &(x - &hi).quantize(Ty::u(8), Round::Floor, Overflow::Wrap), &zero);
        let dt = mux(&d, &(&lo - x).quantize(Ty::u(8), Round::Floor, Overflow::Wrap), &zero);
        let bt = m.register(&format!("bterm_r{i}"), &bt, Some(&ce), None);
        let dt = m.register(&format!("dterm_r{i}"), &dt, Some(&ce), None);
        m.output_val(&format!("bterm_{i}"), &bt);
        m.output_val(&format!("dterm_{i}"), &dt);
        bright.push(b);
        dark.push(d);
    }
    // bit i = circle pixel i
    let bv = concat(&bright.iter().rev().cloned().collect::<Vec<_>>());
    let dv = concat(&dark.iter().rev().cloned().collect::<Vec<_>>());
    let bv = m.register("bright_r", &bv, Some(&ce), None);
    let dv = m.register("dark_r", &dv, Some(&ce), None);
    m.output_val("bright", &bv);
    m.output_val("dark", &dv);
    m.finish()
}
