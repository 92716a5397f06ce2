//! Diagnostics of the conditional builder (`when` / `switch` / `set`), the
//! state machine, the counter and the shift / count operations: each names
//! the line of Rust that caused it. And the documented result widths.

use slamhdl_hdl::blocks::counter::counter;
use slamhdl_hdl::blocks::fsm::Fsm;
use slamhdl_hdl::verilog::{emit_design, EmitOptions};
use slamhdl_hdl::{ModuleBuilder, Priority, Ty, Val};

fn errors_of(m: ModuleBuilder) -> Vec<String> {
    match m.finish() {
        Ok(_) => vec![],
        Err(e) => e.diagnostics.iter().map(|d| d.to_string()).collect(),
    }
}

fn at(line: u32) -> String {
    format!("elab_control.rs:{line}:")
}

#[test]
fn a_wire_without_default_set_only_under_a_when_is_an_error_at_the_when() {
    let mut m = ModuleBuilder::new("w1");
    let c = m.input("c", Ty::bit());
    let y = m.wire("y", Ty::u(4)); let decl = line!();
    m.when(&c, |m| m.set(&y, &Val::uint(4, 3))); let when = line!();
    m.output_val("o", &y.v());
    let errs = errors_of(m);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert!(errs[0].contains(&at(when)) && errs[0].contains("`y`") && errs[0].contains("otherwise"), "{}", errs[0]);
    assert!(errs[0].contains(&at(decl)), "the note names the declaration: {}", errs[0]);
}

#[test]
fn a_branch_that_leaves_the_wire_unset_is_named() {
    let mut m = ModuleBuilder::new("w2");
    let c = m.input("c", Ty::bit());
    let d = m.input("d", Ty::bit());
    let y = m.wire("y", Ty::u(4));
    m.when(&c, |m| m.set(&y, &Val::uint(4, 3)))
        .elsewhen(&d, |m| m.set(&y, &Val::uint(4, 1)))
        .otherwise(|_| {}); let branch = line!();
    m.output_val("o", &y.v());
    let errs = errors_of(m);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert!(errs[0].contains(&at(branch)) && errs[0].contains("not set in this branch"), "{}", errs[0]);
}

#[test]
fn complete_chains_defaults_and_exhaustive_switches_are_accepted() {
    let mut m = ModuleBuilder::new("w3");
    let c = m.input("c", Ty::bit());
    let s = m.input("s", Ty::u(2));
    let y = m.wire("y", Ty::u(4));
    m.when(&c, |m| m.set(&y, &Val::uint(4, 3))).otherwise(|m| m.set(&y, &Val::uint(2, 1)));
    let z = m.wire("z", Ty::u(4));
    m.switch(&s)
        .case(0, |m| m.set(&z, &Val::uint(4, 0)))
        .case(1, |m| m.set(&z, &Val::uint(4, 1)))
        .case(2, |m| m.set(&z, &Val::uint(4, 2)))
        .case(3, |m| m.set(&z, &Val::uint(4, 3)));
    let d = m.wire_default("d", Ty::u(4), &Val::uint(4, 9));
    m.when(&c, |m| m.set(&d, &Val::uint(4, 1)));
    // a register not set on a path keeps its value
    let r = m.reg("r", Ty::u(4), Some(0));
    m.when(&c, |m| m.set(&r, &s));
    m.output_val("y_o", &y.v());
    m.output_val("z_o", &z.v());
    m.output_val("d_o", &d.v());
    m.output_val("r_o", &r.q());
    let errs = errors_of(m);
    assert!(errs.is_empty(), "{errs:?}");
}

#[test]
fn a_switch_without_default_leaving_values_unset_is_an_error_at_the_switch() {
    let mut m = ModuleBuilder::new("w4");
    let s = m.input("s", Ty::u(2));
    let z = m.wire("z", Ty::u(4));
    m.switch(&s).case(0, |m| m.set(&z, &Val::uint(4, 0))).case(3, |m| m.set(&z, &Val::uint(4, 1))); let line = line!();
    m.output_val("z_o", &z.v());
    let errs = errors_of(m);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert!(errs[0].contains(&at(line)) && errs[0].contains("default"), "{}", errs[0]);
}

#[test]
fn case_and_condition_errors_point_at_their_lines() {
    let mut m = ModuleBuilder::new("w5");
    let s = m.input("s", Ty::u(2));
    let r = m.reg("r", Ty::u(4), Some(0));
    m.switch(&s)
        .case(1, |m| m.set(&r, &Val::uint(4, 0)))
        .case(1, |m| m.set(&r, &Val::uint(4, 1))); let twice = line!();
    m.switch(&s).case(4, |m| m.set(&r, &Val::uint(4, 2))); let wide_case = line!();
    m.when(&s, |m| m.set(&r, &Val::uint(4, 3))); let cond = line!();
    m.when(&s.bit(0), |m| m.set(&r, &Val::uint(5, 16))); let value = line!();
    m.output_val("r_o", &r.q());
    let errs = errors_of(m);
    assert_eq!(errs.len(), 4, "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(twice)) && e.contains("twice")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(wide_case)) && e.contains("does not fit")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(cond)) && e.contains("one bit")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(value)) && e.contains("lose range")), "{errs:?}");
}

#[test]
fn set_conflicts_with_assign_and_set_next() {
    let mut m = ModuleBuilder::new("w6");
    let c = m.input("c", Ty::bit());
    let y = m.wire("y", Ty::bit());
    m.assign(&y, &c); let assign = line!();
    m.set(&y, &c); let set = line!();
    let r = m.reg("r", Ty::bit(), Some(0));
    m.set_next(&r, &c);
    m.set(&r, &c); let set_r = line!();
    m.output_val("y_o", &y.v());
    m.output_val("r_o", &r.q());
    let errs = errors_of(m);
    assert_eq!(errs.len(), 2, "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(set)) && e.contains(&at(assign)) && e.contains("assign()")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(set_r)) && e.contains("set_next()")), "{errs:?}");
}

#[test]
fn state_machine_diagnostics() {
    let mut m = ModuleBuilder::new("f1");
    let go = m.input("go", Ty::bit());
    let mut f = Fsm::new(&mut m, "ctl", &["IDLE", "RUN", "DONE", "LOST"], "IDLE"); let new = line!();
    f.transition(&mut m, "IDLE", &go, "RUN");
    f.transition(&mut m, "RUN", &go, "NOWHERE"); let unknown = line!();
    f.goto(&mut m, "RUN", "DONE"); let uncond = line!();
    f.transition(&mut m, "RUN", &go, "IDLE"); let never = line!();
    f.transition(&mut m, "DONE", &Val::bool(false), "LOST"); let zero = line!();
    m.output_val("st", &f.state());
    f.finish(&mut m);
    let errs = errors_of(m);
    assert_eq!(errs.len(), 4, "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(unknown)) && e.contains("NOWHERE")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(never)) && e.contains(&at(uncond)) && e.contains("never taken")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(zero)) && e.contains("never taken")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(new)) && e.contains("`LOST`") && e.contains("unreachable")), "{errs:?}");
}

#[test]
fn state_machine_setup_errors_and_a_forgotten_finish() {
    let mut m = ModuleBuilder::new("f2");
    let _f = Fsm::new(&mut m, "a", &["X", "Y", "X"], "Z"); let line = line!();
    let errs = errors_of(m);
    assert!(errs.iter().any(|e| e.contains(&at(line)) && e.contains("twice")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(line)) && e.contains("`Z`")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(line)) && e.contains("never given a next value")), "{errs:?}");
}

#[test]
fn states_are_localparams_compared_by_name() {
    let mut m = ModuleBuilder::new("f3");
    let go = m.input("go", Ty::bit());
    let mut f = Fsm::new(&mut m, "ctl", &["IDLE", "RUN", "DONE"], "IDLE");
    f.transition(&mut m, "IDLE", &go, "RUN");
    f.goto(&mut m, "RUN", "DONE");
    f.transition(&mut m, "DONE", &!&go, "IDLE");
    m.output_val("busy", &f.is("RUN"));
    f.finish(&mut m);
    let d = m.finish().unwrap_or_else(|e| panic!("{e}"));
    let v = &emit_design(&d, &EmitOptions::default())[0].text;
    for l in ["localparam [1:0] CTL_IDLE = 2'd0;", "localparam [1:0] CTL_RUN = 2'd1;", "localparam [1:0] CTL_DONE = 2'd2;"] {
        assert!(v.contains(l), "{l} in\n{v}");
    }
    assert!(v.contains("ctl_state == CTL_RUN"), "{v}");
    assert!(v.contains("ctl_state <= CTL_IDLE;"), "reset to IDLE: {v}");
}

#[test]
fn counter_errors_are_at_the_build_line() {
    let mut m = ModuleBuilder::new("c1");
    let en = m.input("en", Ty::u(2));
    let v = m.input("v", Ty::u(9));
    let ld = m.input("ld", Ty::bit());
    let c = counter("cnt", 200).width(7).enable(&en).load(&ld, &v).build(&mut m); let line = line!();
    m.output_val("q", &c.count);
    let errs = errors_of(m);
    assert_eq!(errs.len(), 3, "{errs:?}");
    assert!(errs.iter().all(|e| e.contains(&at(line))), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains("needs 8")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains("enable") && e.contains("one bit")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains("load value") && e.contains("u9")), "{errs:?}");
}

#[test]
fn a_counter_whose_flags_are_not_read_leaves_no_warning() {
    let mut m = ModuleBuilder::new("c2");
    let en = m.input("en", Ty::bit());
    let c = counter("cnt", 11).enable(&en).build(&mut m);
    assert_eq!((c.width, c.count.ty(), c.at_max.ty(), c.wrap.ty()), (4, Ty::u(4), Ty::bit(), Ty::bit()));
    m.output_val("q", &c.count);
    let d = m.finish().unwrap_or_else(|e| panic!("{e}"));
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
}

#[test]
fn shift_and_count_widths_follow_the_table() {
    let mut m = ModuleBuilder::new("sw");
    let a = m.input("a", Ty::u(8));
    let s = m.input("s", Ty::sq(6, 2));
    let n3 = m.input("n3", Ty::u(3));
    let w = m.input("w", Ty::u(100));
    assert_eq!(a.shl_var(&n3).ty(), Ty::u(15));
    assert_eq!(s.shl_var(&n3).ty(), Ty::sq(13, 2));
    assert_eq!(a.shl_var_bits(&n3, 5).ty(), Ty::u(5));
    assert_eq!(s.shr_var(&n3).ty(), Ty::sq(6, 2));
    assert_eq!(a.leading_zeros().ty(), Ty::u(4));
    assert_eq!(a.bits(0, 7).leading_zeros().ty(), Ty::u(3));
    assert_eq!(a.bit(0).leading_zeros().ty(), Ty::u(1));
    assert_eq!(w.trailing_zeros().ty(), Ty::u(7));
    let e = a.priority_encode(Priority::Lowest);
    assert_eq!((e.index.ty(), e.valid.ty()), (Ty::u(3), Ty::bit()));
    assert_eq!(a.bits(0, 5).priority_encode(Priority::Highest).index.ty(), Ty::u(3));
    assert_eq!(a.bit(0).priority_encode(Priority::Highest).index.ty(), Ty::u(1));
    drop(m);
}

#[test]
fn shift_errors_are_at_their_lines() {
    let mut m = ModuleBuilder::new("sh");
    let w = m.input("w", Ty::u(4000));
    let n5 = m.input("n5", Ty::u(7));
    let sn = m.input("sn", Ty::s(3));
    let too_wide = w.shl_var(&n5); let l1 = line!();
    let signed_amount = w.shr_var(&sn); let l2 = line!();
    m.output_val("a", &too_wide);
    m.output_val("b", &signed_amount);
    let errs = errors_of(m);
    assert_eq!(errs.len(), 2, "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(l1)) && e.contains("4127 bits")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&at(l2)) && e.contains("unsigned integer")), "{errs:?}");
}

#[test]
fn a_name_means_one_constant() {
    let mut m = ModuleBuilder::new("nc");
    let a = m.input("a", Ty::u(2));
    m.output_val("x", &a.equals(&Val::named("K_ONE", 2, 1)));
    m.output_val("y", &a.equals(&Val::named("K_ONE", 2, 2))); let line = line!();
    let errs = errors_of(m);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert!(errs[0].contains(&at(line)) && errs[0].contains("K_ONE"), "{}", errs[0]);
}
