//! Elaboration errors name the line of Rust that caused them.

use slamhdl_hdl::{ModuleBuilder, Overflow, Round, Ty, Val};

fn errors_of(m: ModuleBuilder) -> Vec<String> {
    match m.finish() {
        Ok(_) => vec![],
        Err(e) => e.diagnostics.iter().map(|d| d.to_string()).collect(),
    }
}

#[test]
fn assigning_a_wider_value_is_an_error_at_the_assignment_line() {
    let mut m = ModuleBuilder::new("narrowing");
    let a = m.input("a", Ty::u(8));
    let b = m.input("b", Ty::u(8));
    let y = m.output("y", Ty::u(8));
    let sum = &a + &b; let sum_line = line!();
    m.assign(&y, &sum); let assign_line = line!();
    let errs = errors_of(m);
    assert_eq!(errs.len(), 1, "{errs:?}");
    let e = &errs[0];
    assert!(e.contains(&format!("elab_errors.rs:{assign_line}:")), "{e}");
    assert!(e.contains("u9"), "{e}");
    assert!(e.contains("`y`"), "{e}");
    assert!(e.contains("lose range"), "{e}");
    // the note points at where the value was built
    assert!(e.contains(&format!("elab_errors.rs:{sum_line}:")), "{e}");
}

#[test]
fn dropping_fraction_bits_needs_a_named_rounding() {
    let mut m = ModuleBuilder::new("precision");
    let a = m.input("a", Ty::sq(9, 7));
    let y = m.output("y", Ty::sq(9, 3));
    m.assign(&y, &a); let line = line!();
    let errs = errors_of(m);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert!(errs[0].contains(&format!("elab_errors.rs:{line}:")), "{}", errs[0]);
    assert!(errs[0].contains("sQ9.7") && errs[0].contains("sQ9.3") && errs[0].contains("precision"), "{}", errs[0]);
}

#[test]
fn signed_into_unsigned_is_refused() {
    let mut m = ModuleBuilder::new("sign");
    let a = m.input("a", Ty::s(8));
    let y = m.output("y", Ty::u(16));
    m.assign(&y, &a); let line = line!();
    let errs = errors_of(m);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert!(errs[0].contains(&format!(":{line}:")), "{}", errs[0]);
}

#[test]
fn the_named_operations_are_accepted() {
    let mut m = ModuleBuilder::new("named");
    let a = m.input("a", Ty::u(8));
    let b = m.input("b", Ty::u(8));
    let f = m.input("f", Ty::sq(9, 7));
    m.output_val("wide", &(&a + &b));
    let y = m.output("y", Ty::u(8));
    m.assign(&y, &(&a + &b).quantize(Ty::u(8), Round::Floor, Overflow::Saturate));
    let z = m.output("z", Ty::sq(9, 3));
    m.assign(&z, &f.quantize(Ty::sq(9, 3), Round::HalfEven, Overflow::Wrap));
    let lo = m.output("lo", Ty::u(4));
    m.assign(&lo, &a.bits(0, 4));
    let widened = m.output("widened", Ty::s(12));
    m.assign(&widened, &a); // u8 fits s12 exactly
    assert!(m.finish().is_ok());
}

#[test]
fn bitwise_operands_of_different_types_are_an_error_where_they_are_combined() {
    let mut m = ModuleBuilder::new("bitwise");
    let a = m.input("a", Ty::u(8));
    let b = m.input("b", Ty::u(7));
    let x = &a & &b; let line = line!();
    m.output_val("x", &x);
    let errs = errors_of(m);
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert!(errs[0].contains(&format!(":{line}:")) && errs[0].contains("same type"), "{}", errs[0]);
}

#[test]
fn constants_must_fit_and_registers_need_a_next_value() {
    let mut m = ModuleBuilder::new("consts");
    let c = Val::uint(4, 16); let cline = line!();
    m.output_val("c", &c);
    let _r = m.reg("never", Ty::u(3), Some(0)); let rline = line!();
    let errs = errors_of(m);
    assert_eq!(errs.len(), 2, "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&format!(":{cline}:")) && e.contains("does not fit u4")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&format!(":{rline}:")) && e.contains("never given a next value")), "{errs:?}");
}

#[test]
fn reserved_and_keyword_names_are_refused() {
    let mut m = ModuleBuilder::new("names");
    let a = m.input("logic", Ty::u(1));
    m.output_val("tmp_out", &a);
    let errs = errors_of(m);
    assert!(errs.iter().any(|e| e.contains("logic")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains("tmp_out")), "{errs:?}");
}

#[test]
fn arithmetic_widens_by_the_documented_rules() {
    let mut m = ModuleBuilder::new("widths");
    let u8_ = m.input("a", Ty::u(8));
    let s8 = m.input("b", Ty::s(8));
    let q = m.input("q", Ty::sq(11, 21));
    let e = m.input("e", Ty::sq(9, 7));
    assert_eq!((&u8_ + &u8_).ty(), Ty::u(9));
    assert_eq!((&u8_ - &u8_).ty(), Ty::s(9));
    assert_eq!((&u8_ + &s8).ty(), Ty::s(10));
    assert_eq!((&u8_ * &u8_).ty(), Ty::u(16));
    assert_eq!((&s8 * &s8).ty(), Ty::s(16));
    assert_eq!((&u8_ * &s8).ty(), Ty::s(17));
    assert_eq!((-&u8_).ty(), Ty::s(9));
    assert_eq!((&q * &e).ty(), Ty::sq(20, 28));
    assert_eq!((&q + &e).ty(), Ty::sq(12, 21));
    assert_eq!(u8_.lt(&s8).ty(), Ty::bit());
    drop(m);
}

/// `unread` silences the unused warning of a signal left unread on purpose,
/// and only of that one; anything but a signal of the module is an error.
#[test]
fn unread_signals_declared_on_purpose() {
    let build = |mark: bool| {
        let mut m = ModuleBuilder::new("t_unread");
        let a = m.input("a", Ty::u(8));
        let spare = m.reg("spare", Ty::u(8), Some(0));
        m.set_next(&spare, &a);
        let other = m.reg("other", Ty::u(8), Some(0));
        m.set_next(&other, &a);
        m.output_val("y", &a);
        if mark {
            m.unread(&spare.q());
        }
        m.finish().expect("builds")
    };
    let msgs = |d: &slamhdl_hdl::ir::Design| d.warnings.iter().map(|w| w.message.clone()).collect::<Vec<_>>();
    assert_eq!(msgs(&build(false)), vec!["register `spare` is never read", "register `other` is never read"]);
    assert_eq!(msgs(&build(true)), vec!["register `other` is never read"]);
    let mut m = ModuleBuilder::new("t_unread_bad");
    let a = m.input("a", Ty::u(8));
    m.output_val("y", &a);
    m.unread(&(&a + &a));
    let e = m.finish().expect_err("not a signal");
    assert!(e.to_string().contains("`unread` takes a signal of this module"), "{e}");
}
