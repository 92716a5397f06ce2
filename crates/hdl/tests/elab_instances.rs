//! Instances: outputs typed as the child declares them (fraction bits and
//! latency included), wrong or missing port names as errors at the caller's
//! line, module names made unique per parameters, and the declared latency
//! checked against the registers and instances.

use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{ModuleBuilder, Ty, Val};

fn errors_of(m: ModuleBuilder) -> Vec<String> {
    match m.finish() {
        Ok(_) => vec![],
        Err(e) => e.diagnostics.iter().map(|d| d.to_string()).collect(),
    }
}

/// `y = x` delayed by `stages` registers (named `delay`), declaring
/// `declared` as its latency.
fn delay(stages: u32, declared: Option<u32>) -> Design {
    let mut m = ModuleBuilder::new("delay");
    let x = m.input("x", Ty::sq(8, 4));
    let mut v = x;
    for k in 0..stages {
        v = m.register(&format!("r{k}"), &v, None, None);
    }
    m.output_val("y", &v);
    if let Some(l) = declared {
        m.set_latency(l);
    }
    m.finish().unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn outputs_have_the_childs_type_and_latency() {
    let child = delay(2, Some(2));
    let mut m = ModuleBuilder::new("parent");
    let a = m.input("a", Ty::sq(8, 4));
    let i = m.instance("u_d", &child, &[("x", a)]);
    let y = i.out("y");
    assert_eq!(y.ty(), Ty::sq(8, 4));
    assert_eq!(i.latency(), Some(2));
    assert_eq!(i.module_name(), "delay");
    // fixed-point arithmetic on it is aligned as the type says
    let z = &y + &Val::constant(Ty::sq(8, 4), 16); // + 1.0
    assert_eq!(z.ty().frac, 4);
    m.output_val("z", &z);
    m.set_latency(2);
    m.finish().unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn a_wrong_output_name_is_an_error_at_the_callers_line() {
    let child = delay(1, Some(1));
    let mut m = ModuleBuilder::new("parent");
    let a = m.input("a", Ty::sq(8, 4));
    let i = m.instance("u_d", &child, &[("x", a)]);
    let y = i.out("yy"); let line = line!();
    m.output_val("z", &y);
    let errs = errors_of(m);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert!(errs[0].contains(&format!("elab_instances.rs:{line}:")), "{}", errs[0]);
    assert!(errs[0].contains("no output `yy`") && errs[0].contains("`u_d`") && errs[0].contains("y"), "{}", errs[0]);
}

#[test]
fn a_missing_or_unknown_input_is_an_error_at_the_callers_line() {
    let child = delay(1, Some(1));
    let mut m = ModuleBuilder::new("parent");
    let a = m.input("a", Ty::sq(8, 4));
    let i = m.instance("u_d", &child, &[("xx", a)]); let line = line!();
    m.output_val("z", &i.out("y"));
    let errs = errors_of(m);
    assert_eq!(errs.len(), 2, "{errs:?}");
    assert!(errs.iter().all(|e| e.contains(&format!("elab_instances.rs:{line}:"))), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains("input `x` of instance `u_d`") && e.contains("not connected")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains("no input `xx`")), "{errs:?}");
}

#[test]
fn a_wrong_declared_latency_names_the_module_and_both_numbers() {
    let mut m = ModuleBuilder::new("three_regs");
    let x = m.input("x", Ty::u(4));
    let a = m.register("a", &x, None, None);
    let b = m.register("b", &a, None, None);
    let c = m.register("c", &(&b + &x), None, None);
    m.output_val("y", &c);
    m.set_latency(2);
    let errs = errors_of(m);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert!(errs[0].contains("`three_regs` declares latency 2") && errs[0].contains("give 3"), "{}", errs[0]);
}

#[test]
fn latency_adds_up_through_instances_and_ignores_feedback() {
    let child = delay(2, Some(2));
    for (declared, ok) in [(3, true), (4, false)] {
        let mut m = ModuleBuilder::new("parent");
        let a = m.input("a", Ty::sq(8, 4));
        let en = m.input("en", Ty::bit());
        let i = m.instance("u_d", &child, &[("x", a)]);
        let r = m.register("r", &i.out("y"), None, None);
        m.output_val("z", &r);
        // a counter: on a feedback loop, so no latency of its own
        let cnt = m.reg("cnt", Ty::u(4), Some(0));
        let next = mux_inc(&cnt.q(), &en);
        m.set_next(&cnt, &next);
        m.output_val("count", &cnt.q());
        m.set_latency(declared);
        let errs = errors_of(m);
        assert_eq!(errs.is_empty(), ok, "{declared}: {errs:?}");
        if !ok {
            assert!(errs[0].contains("declares latency 4") && errs[0].contains("give 3"), "{}", errs[0]);
        }
    }
    // a child declaring a latency its registers do not have
    let mut m = ModuleBuilder::new("delay");
    let x = m.input("x", Ty::u(4));
    let r = m.register("r", &x, None, None);
    m.output_val("y", &r);
    m.set_latency(2);
    assert!(errors_of(m).iter().any(|e| e.contains("`delay` declares latency 2") && e.contains("give 1")));
}

fn mux_inc(q: &Val, en: &Val) -> Val {
    let inc = (q + &Val::uint(1, 1)).bits(0, 4);
    slamhdl_hdl::mux(en, &inc, q)
}

/// A module named `scale` whose output is its input times `k`.
fn scale(k: u128) -> Design {
    let mut m = ModuleBuilder::new("scale");
    let x = m.input("x", Ty::u(4));
    m.output_val("y", &(&x * &Val::uint(4, k)));
    m.finish().unwrap()
}

fn two_scales(k1: u128, k2: u128) -> Design {
    let mut m = ModuleBuilder::new("two");
    let x = m.input("x", Ty::u(4));
    let a = m.instance("u_a", &scale(k1), &[("x", x.clone())]);
    let b = m.instance("u_b", &scale(k2), &[("x", x)]);
    m.output_val("ya", &a.out("y"));
    m.output_val("yb", &b.out("y"));
    m.finish().unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn children_with_other_parameters_get_distinct_deterministic_names() {
    let d = two_scales(3, 5);
    let names: Vec<&str> = d.modules.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names.len(), 3, "{names:?}");
    assert_eq!(names[0], "scale");
    assert!(names[1].starts_with("scale_") && names[1].len() == "scale_".len() + 8, "{names:?}");
    assert_eq!(d.top().instances[1].module_name, names[1]);
    assert_eq!(d.top().instances[1].module, 1);
    // deterministic: the same parameters give the same names
    let again = two_scales(3, 5);
    assert_eq!(again.modules.iter().map(|m| m.name.clone()).collect::<Vec<_>>(), names);
    // other parameters, another name
    let other = two_scales(3, 7);
    assert_ne!(other.modules[1].name, names[1]);
    // identical children share one module
    let same = two_scales(3, 3);
    assert_eq!(same.modules.len(), 2);
    assert_eq!(same.top().instances[0].module_name, same.top().instances[1].module_name);
    // and the emitted Verilog names each module once
    let files = slamhdl_hdl::verilog::emit_design(&d, &Default::default());
    let mut fnames: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    fnames.dedup();
    assert_eq!(fnames.len(), 3);
    assert!(files[2].text.contains(&format!("{} u_b (", names[1])), "{}", files[2].text);
}

#[test]
fn a_fixed_point_input_converts_exactly_to_the_childs_type() {
    // the child takes sQ8.4; an sQ6.2 value (1.25 = 5/4) arrives as 20/16
    let child = delay(0, None);
    let mut m = ModuleBuilder::new("parent");
    let a = m.input("a", Ty::sq(6, 2));
    let i = m.instance("u_d", &child, &[("x", a)]);
    m.output_val("z", &i.out("y"));
    let d = m.finish().unwrap_or_else(|e| panic!("{e}"));
    let mut sim = slamhdl_hdl::sim::Sim::new(&d).unwrap();
    sim.set_by_name("a", 5).unwrap();
    assert_eq!(sim.get_by_name("z").unwrap(), 20);
    // a value that needs rounding does not fit silently
    let mut m = ModuleBuilder::new("parent");
    let a = m.input("a", Ty::sq(8, 6));
    let i = m.instance("u_d", &child, &[("x", a)]); let line = line!();
    m.output_val("z", &i.out("y"));
    let errs = errors_of(m);
    assert!(!errs.is_empty() && errs[0].contains(&format!("elab_instances.rs:{line}:")), "{errs:?}");
}
