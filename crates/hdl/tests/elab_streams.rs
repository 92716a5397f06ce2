//! Elaboration errors of streams and the blocks on them name the line of
//! Rust that caused them.

use slamhdl_hdl::blocks::arbiter::arbiter;
use slamhdl_hdl::blocks::fifo::fifo;
use slamhdl_hdl::blocks::join::join;
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field, Stream};
use slamhdl_hdl::ir::MemStyle;
use slamhdl_hdl::{ModuleBuilder, Ty};

fn errors_of(m: ModuleBuilder) -> Vec<String> {
    match m.finish() {
        Ok(_) => vec![],
        Err(e) => e.diagnostics.iter().map(|d| d.to_string()).collect(),
    }
}

fn input(m: &mut ModuleBuilder, name: &str, ty: Ty, flags: bool) -> Stream {
    stream_in(m, name, &[Field::new(name, ty)], flags, flags).into_stream()
}

#[test]
fn a_stream_nobody_consumes_is_an_undriven_ready_at_its_line() {
    let mut m = ModuleBuilder::new("orphan");
    let v = m.input("v", Ty::bit());
    let x = m.input("x", Ty::u(8));
    let (s, ready) = Stream::new(&mut m, "lost", &v, &[("x", x)], None, None); let line = line!();
    m.output_val("r", &ready);
    drop(s);
    let errs = errors_of(m);
    assert!(errs.iter().any(|e| e.contains("lost_ready") && e.contains("undriven") && e.contains(&format!("elab_streams.rs:{line}:"))), "{errs:?}");
}

#[test]
fn two_fields_of_one_name_are_refused() {
    let mut m = ModuleBuilder::new("twice");
    let v = m.input("v", Ty::bit());
    let x = m.input("x", Ty::u(8));
    let (s, _) = Stream::new(&mut m, "dup", &v, &[("x", x.clone()), ("x", x)], None, None); let line = line!();
    s.set_ready(&mut m, &slamhdl_hdl::Val::bool(true));
    let errs = errors_of(m);
    assert!(errs.iter().any(|e| e.contains("two fields named `x`") && e.contains(&format!("elab_streams.rs:{line}:"))), "{errs:?}");
}

#[test]
fn an_arbiter_of_different_beats_is_an_error_at_its_line() {
    let mut m = ModuleBuilder::new("arb_mixed");
    let a = input(&mut m, "a", Ty::u(8), false);
    let b = input(&mut m, "a2", Ty::u(9), false);
    let out = arbiter(&mut m, "arb", vec![a, b]); let line = line!();
    let port = stream_out(&mut m, "out", &[Field::new("a", Ty::u(8)), Field::new("source", Ty::bit())], false, false);
    port.connect(&mut m, out);
    let errs = errors_of(m);
    assert!(errs.iter().any(|e| e.contains("input 1's beat") && e.contains(&format!("elab_streams.rs:{line}:"))), "{errs:?}");
}

#[test]
fn a_join_keeps_only_the_first_inputs_flags() {
    let mut m = ModuleBuilder::new("join_flags");
    let a = input(&mut m, "a", Ty::u(8), true);
    let b = input(&mut m, "b", Ty::u(8), true);
    let out = join(&mut m, "jn", vec![a, b]); let line = line!();
    let port = stream_out(&mut m, "out", &[Field::new("a", Ty::u(8)), Field::new("b", Ty::u(8))], true, true);
    port.connect(&mut m, out);
    let errs = errors_of(m);
    assert!(errs.iter().any(|e| e.contains("input 1 has user or last") && e.contains(&format!("elab_streams.rs:{line}:"))), "{errs:?}");
}

#[test]
fn a_fifo_of_depth_zero_is_an_error_at_its_line() {
    let mut m = ModuleBuilder::new("fifo0");
    let a = input(&mut m, "a", Ty::u(8), false);
    let f = fifo(&mut m, "q", 0, MemStyle::Auto, a); let line = line!();
    m.output_val("occ", &f.occupancy);
    let port = stream_out(&mut m, "out", &[Field::new("a", Ty::u(8))], false, false);
    port.connect(&mut m, f.out);
    let errs = errors_of(m);
    assert!(errs.iter().any(|e| e.contains("depth 0") && e.contains(&format!("elab_streams.rs:{line}:"))), "{errs:?}");
}

#[test]
fn a_stream_keeps_its_field_types_through_the_blocks() {
    let mut m = ModuleBuilder::new("typed");
    let s = input(&mut m, "q", Ty::sq(3, 5), true);
    let f = s.skid(&mut m, "sk").stage(&mut m, "st").fifo(&mut m, "ff", 3, MemStyle::Distributed);
    assert_eq!(f.out.fields[0].1.ty(), Ty::sq(3, 5));
    assert_eq!(f.occupancy.ty(), Ty::u(2));
    m.output_val("occ", &f.occupancy);
    let port = stream_out(&mut m, "out", &[Field::new("q", Ty::sq(3, 5))], true, true);
    port.connect(&mut m, f.out);
    let errs = errors_of(m);
    assert!(errs.is_empty(), "{errs:?}");
}

#[test]
fn stream_roles_are_recorded_and_a_wrong_prefix_or_flag_is_an_error_at_its_line() {
    use slamhdl_hdl::ir::StreamRole;
    let role = |tuser: Option<&str>| StreamRole { kind: "sample".into(), tuser: tuser.map(Into::into), tlast: None };
    // recorded on the top's stream description
    let mut m = ModuleBuilder::new("roles");
    let s = stream_in(&mut m, "a", &[Field::new("x", Ty::u(8))], true, false).into_stream();
    let out = stream_out(&mut m, "b", &[Field::new("x", Ty::u(8))], true, false);
    m.set_stream_role("s_axis_a", role(Some("first sample")));
    out.connect(&mut m, s);
    let d = m.finish().unwrap_or_else(|e| panic!("{e}"));
    let a = d.top().streams.iter().find(|s| s.prefix == "s_axis_a").unwrap();
    assert_eq!(a.role, role(Some("first sample")));
    let b = d.top().streams.iter().find(|s| s.prefix == "m_axis_b").unwrap();
    assert_eq!(b.role, StreamRole::default());
    // an unknown prefix, and a meaning for a flag the stream lacks
    let mut m = ModuleBuilder::new("bad_roles");
    let s = stream_in(&mut m, "a", &[Field::new("x", Ty::u(8))], false, false).into_stream();
    let out = stream_out(&mut m, "b", &[Field::new("x", Ty::u(8))], false, false);
    out.connect(&mut m, s);
    m.set_stream_role("m_axis_nope", role(None)); let l1 = line!();
    m.set_stream_role("s_axis_a", role(Some("first"))); let l2 = line!();
    let errs = errors_of(m);
    assert!(errs.iter().any(|e| e.contains(&format!("elab_streams.rs:{l1}:")) && e.contains("no stream `m_axis_nope`")), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains(&format!("elab_streams.rs:{l2}:")) && e.contains("does not have")), "{errs:?}");
}
