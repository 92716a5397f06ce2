//! Test designs of values wider than 128 bits (`tests/wide.rs`): every
//! operator at widths from 129 to 1024 bits, signed and unsigned, on the
//! per-cycle bench of the three engines; and skid buffers whose beats are
//! wider than 128 bits (a 600-bit field; a 128-bit descriptor with its x/y
//! coordinates) on the stream bench of the three engines.

use crate::dsl::TestDesign;
use slamhdl_hdl::blocks::skid::skid;
use slamhdl_hdl::blocks::stream::{stream_in, Field};
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, Bits, ModuleBuilder, Ty, Val};

/// The widths of [`wide_ops_design`]'s operands.
pub const WIDE_OP_WIDTHS: [u32; 4] = [129, 200, 600, 1024];

/// The operators of [`wide_ops_design`], as output-name suffixes, in order.
pub const WIDE_OPS: [&str; 17] =
    ["add", "sub", "mul", "neg", "xor", "lt", "ge", "eq", "cat", "slice", "ext", "mux", "shl", "shr", "kx", "nx", "m5"];

/// The wide constant of [`wide_ops_design`] at width `w`: limbs
/// `0xa5..a5 ^ k` (its bits above 128 set, so it is a concatenation of
/// 128-bit IR constants).
pub fn wide_constant(w: u32) -> Bits {
    let limbs: Vec<u64> = (0..w.div_ceil(64) as u64).map(|k| 0xa5a5_a5a5_a5a5_a5a5 ^ k).collect();
    Bits::from_limbs(w, &limbs)
}

/// The value of the named constant `NK_<w>` of [`wide_ops_design`] (a
/// `localparam` of `w` bits).
pub const NAMED_VALUE: u128 = 0xfeed_0000_1111_2222_3333_4444_5555_6666;

/// For every width `w` of [`WIDE_OP_WIDTHS`] and both signednesses
/// (`t` = `u` or `s`): inputs `a_<t><w>`, `b_<t><w>` and one select `s`, a
/// shift amount `n` (u4); outputs `<op>_<t><w>` for every op of
/// [`WIDE_OPS`]: `a + b`, `a - b`, `a * b`, `-a`, `a ^ b`, `a < b`,
/// `a >= b`, `a == b`, `{a, b}`, `a[w/2 +: w - w/2 - 1]`, `a` extended by
/// 100 bits, `s ? a : b`, `a.shl_var(n[2:0])`, `a.shr_var(n)`, `a` xor
/// [`wide_constant`], `a` xor the named constant `NK_<w>`
/// ([`NAMED_VALUE`], a `w`-bit `localparam`), `a + (-5)` (a signed `w`-bit
/// constant, sign-extended above 128 bits).
pub fn wide_ops_design(signed: bool) -> TestDesign {
    let t = if signed { "s" } else { "u" };
    let mut m = ModuleBuilder::new(&format!("wide_ops_{t}"));
    let s = m.input("s", Ty::bit());
    let n = m.input("n", Ty::u(4));
    for w in WIDE_OP_WIDTHS {
        let ty = Ty::new(signed, w, 0);
        let a = m.input(&format!("a_{t}{w}"), ty);
        let b = m.input(&format!("b_{t}{w}"), ty);
        let same = |v: Val| if signed { v.as_signed() } else { v };
        let k = same(Val::from_bits(&wide_constant(w)));
        let named = same(Val::named(&format!("NK_{w}"), w, NAMED_VALUE));
        let outs = [
            &a + &b,
            &a - &b,
            &a * &b,
            -&a,
            &a ^ &b,
            a.lt(&b),
            a.ge(&b),
            a.equals(&b),
            concat(&[a.clone(), b.clone()]),
            a.bits(w / 2, w - w / 2 - 1),
            a.extend(Ty::new(signed, w + 100, 0)),
            mux(&s, &a, &b),
            a.shl_var(&n.bits(0, 3)),
            a.shr_var(&n),
            &a ^ &k,
            &a ^ &named,
            &a + &Val::sint(w, -5),
        ];
        for (op, v) in WIDE_OPS.iter().zip(outs) {
            m.output_val(&format!("{op}_{t}{w}"), &v);
        }
    }
    TestDesign::new(m)
}

/// The field of [`wide_skid_design`].
pub const WIDE_FIELD: (&str, u32) = ("wide", 600);

/// A skid buffer between `s_axis_in` and `m_axis_out` whose beat is one
/// 600-bit field, with `tuser` and `tlast`.
pub fn wide_skid_design() -> TestDesign {
    let mut m = ModuleBuilder::new("stream_skid_wide");
    let s = stream_in(&mut m, "in", &[Field::new(WIDE_FIELD.0, Ty::u(WIDE_FIELD.1))], true, true).into_stream();
    let out = skid(&mut m, "buf", s);
    crate::streams::out_port(&mut m, "out", out);
    TestDesign::new(m)
}

/// The fields of [`descriptor_skid_design`], the first at bit 0: a 128-bit
/// descriptor and its x (10 bits) and y (9 bits) coordinates, 147 bits.
pub const DESCRIPTOR_FIELDS: [(&str, u32); 3] = [("desc", 128), ("x", 10), ("y", 9)];

/// A skid buffer between `s_axis_in` and `m_axis_out` whose beat is a
/// 128-bit descriptor with its coordinates ([`DESCRIPTOR_FIELDS`]) and
/// `tlast`.
pub fn descriptor_skid_design() -> TestDesign {
    let mut m = ModuleBuilder::new("stream_skid_descriptor");
    let fields: Vec<Field> = DESCRIPTOR_FIELDS.iter().map(|(n, w)| Field::new(n, Ty::u(*w))).collect();
    let s = stream_in(&mut m, "in", &fields, false, true).into_stream();
    let out = skid(&mut m, "buf", s);
    crate::streams::out_port(&mut m, "out", out);
    TestDesign::new(m)
}

/// The control ports of [`wide_control_design`].
pub const WIDE_CONTROL_PORTS: [&str; 3] = ["key", "load", "key_q"];

/// A stream of `x` (u8, `tlast`) through a skid buffer, beside a 300-bit
/// control register: control input `key` (300 bits) is loaded into `key_q`
/// (a control output) in a cycle with `load` = 1; the status output
/// `key_next` (301 bits) is `key_q + 1`.
pub fn wide_control_design() -> TestDesign {
    let mut m = ModuleBuilder::new("ctl_wide");
    let key = m.input("key", Ty::u(300));
    let load = m.input("load", Ty::bit());
    let s = stream_in(&mut m, "x", &[Field::new("x", Ty::u(8))], false, true).into_stream();
    let out = skid(&mut m, "buf", s);
    crate::streams::out_port(&mut m, "y", out);
    let r = m.reg("key_r", Ty::u(300), Some(0));
    m.set_next(&r, &key);
    m.set_enable(&r, &load);
    m.output_val("key_q", &r.q());
    m.output_val("key_next", &(&r.q() + &slamhdl_hdl::Val::uint(1, 1)));
    TestDesign::new(m)
}

/// Every wide test design.
pub fn all_designs() -> Vec<TestDesign> {
    vec![
        wide_ops_design(false),
        wide_ops_design(true),
        wide_skid_design(),
        descriptor_skid_design(),
        wide_control_design(),
    ]
}
