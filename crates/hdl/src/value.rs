//! DSL values: typed expressions with fixed-point aware operators.
//!
//! # Width rules (arithmetic widens, never wraps)
//!
//! Operands are first aligned: to the larger number of fraction bits (by
//! appending zero bits, which is exact) and, when one operand is signed and the
//! other unsigned, the unsigned one gains a zero sign bit. Then, with `ia`, `ib`
//! the integer bits (`Qm.n`'s `m`, counting a sign bit) and `fa`, `fb` the
//! fraction bits of the aligned operands:
//!
//! | operation | result |
//! | --- | --- |
//! | `a + b` | `max(ia, ib) + 1` integer bits, `max(fa, fb)` fraction bits; signed if either is |
//! | `a - b` | the same, always signed (`u8 - u8` is `s9`) |
//! | `a * b` | `ia + ib` integer, `fa + fb` fraction bits; signed if either is (an unsigned operand of a signed product gains a sign bit first) |
//! | `-a` | signed, one more integer bit |
//! | `a & b`, `a \| b`, `a ^ b`, `!a` | operands of the same type; the same type |
//! | comparisons | one bit, exact on the aligned operands |
//! | [`mux`] | the smallest type holding both alternatives |
//! | `a.shl_var(n)` ([`Val::shl_var`]) | `a * 2^n`, exact: with `k` the width of the unsigned amount `n`, `2^k - 1` more integer bits (`u8.shl_var(u3)` is `u15`); `a`'s signedness and fraction bits |
//! | `a.shl_var_bits(n, w)` | the low `w` bits of `a.shl_var(n)` (a named narrowing, like `bits`); `a`'s signedness and fraction bits |
//! | `a.shr_var(n)` | `floor(a / 2^n)` in `a`'s type: logical for unsigned, arithmetic for signed `a`; the bits shifted out are the stated loss (rounding as `Round::Floor`) |
//! | `a.leading_zeros()`, `a.trailing_zeros()` | unsigned, `ceil(log2(w + 1))` bits for a `w`-bit `a` (the count is `w` when `a` is zero) |
//! | `a.priority_encode(p)` | index of the lowest or highest set bit, unsigned, `max(1, ceil(log2(w)))` bits (0 when none is set), and a one-bit `valid` |
//!
//! The shifts, counts and encoders are in [`crate::bitops`] (barrel shifters
//! and trees of `log2` levels, lowered to the primitives below).
//!
//! Every result is exact, so no operator can overflow or round. Values become
//! narrower only through [`Val::quantize`] (rounding mode + overflow mode),
//! [`Val::bits`] and [`Val::shl_var_bits`] (explicit bit slices),
//! [`Val::shr_var`] (a named floor division) and the reinterpretations
//! [`Val::as_signed`], [`Val::as_unsigned`] and [`Val::with_frac`].
//!
//! Every operator works at any width up to [`MAX_WIDTH`] (4096 bits);
//! constants wider than 128 bits are [`Val::from_bits`] (or [`Val::sint`] and
//! [`Val::constant`], sign-extended), see [`crate::ir::Op::Const`].
//!
//! An operation that cannot be built (bitwise operands of different types, a
//! result wider than [`MAX_WIDTH`]) yields a *poisoned* value; using it in a
//! module is an elaboration error pointing at the line that built it.

use crate::ir::{CmpOp, ReduceOp, SignalId, SrcLoc};
use crate::ty::{Overflow, Round, Ty, MAX_WIDTH};
use std::ops;
use std::rc::Rc;

/// A DSL value: an expression tree with a [`Ty`]. Cheap to clone.
#[derive(Clone, Debug)]
pub struct Val(pub(crate) Rc<Node>);

#[derive(Debug)]
pub(crate) struct Node {
    pub kind: NodeKind,
    pub ty: Ty,
    pub loc: SrcLoc,
}

#[derive(Debug)]
pub(crate) enum NodeKind {
    Const(u128),
    Sig { module: u64, id: SignalId },
    /// A named constant (unsigned integer): lowered to [`crate::ir::Op::Param`].
    Named { name: Rc<str>, value: u128 },
    Op(Prim, Vec<Val>),
    Poison(String),
}

/// Bit-level primitives (the IR's operators, before numbering).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) enum Prim {
    Not,
    Neg,
    Add,
    Sub,
    Mul,
    And,
    Or,
    Xor,
    Cmp(CmpOp),
    Reduce(ReduceOp),
    Slice(u32),
    Concat,
    Ext,
    Cast,
    Mux,
}

pub(crate) fn mask(width: u32) -> u128 {
    if width >= 128 {
        u128::MAX
    } else {
        (1u128 << width) - 1
    }
}

impl Val {
    pub(crate) fn mk(kind: NodeKind, ty: Ty, loc: SrcLoc) -> Val {
        Val(Rc::new(Node { kind, ty, loc }))
    }

    pub(crate) fn poison(msg: impl Into<String>, ty: Ty, loc: SrcLoc) -> Val {
        Val::mk(NodeKind::Poison(msg.into()), ty, loc)
    }

    /// Build a primitive node after checking the width limit.
    pub(crate) fn prim(p: Prim, args: Vec<Val>, ty: Ty, loc: SrcLoc) -> Val {
        if ty.width == 0 || ty.width > MAX_WIDTH {
            return Val::poison(
                format!("result of {p:?} would be {} bits wide (allowed 1..={MAX_WIDTH})", ty.width),
                Ty::u(1),
                loc,
            );
        }
        Val::mk(NodeKind::Op(p, args), ty, loc)
    }

    /// The type.
    pub fn ty(&self) -> Ty {
        self.0.ty
    }
    /// The width in bits.
    pub fn width(&self) -> u32 {
        self.0.ty.width
    }
    /// Whether the value is signed.
    pub fn is_signed(&self) -> bool {
        self.0.ty.signed
    }
    /// Where the value was built.
    pub fn loc(&self) -> SrcLoc {
        self.0.loc
    }
    /// The constant's raw bits, if this is a constant (named or not).
    pub fn as_const(&self) -> Option<u128> {
        match self.0.kind {
            NodeKind::Const(v) | NodeKind::Named { value: v, .. } => Some(v),
            _ => None,
        }
    }

    /// A *named* unsigned constant of `width` bits: the same value as
    /// [`Val::uint`], but the emitted Verilog declares it as `localparam
    /// [width-1:0] name = width'dvalue;` and uses the name wherever the value
    /// is read. Within one module a name must always have the same width and
    /// value (an elaboration error otherwise).
    #[track_caller]
    pub fn named(name: &str, width: u32, value: u128) -> Val {
        let loc = SrcLoc::caller();
        if width == 0 || width > MAX_WIDTH || value & !mask(width) != 0 {
            return Val::poison(format!("named constant `{name}` = {value} does not fit u{width}"), Ty::u(width.clamp(1, 128)), loc);
        }
        Val::mk(NodeKind::Named { name: name.into(), value }, Ty::u(width), loc)
    }

    /// A constant of type `ty` whose raw (integer-encoded) value is `raw`, i.e.
    /// the number `raw / 2^ty.frac`. Out of range is an elaboration error.
    #[track_caller]
    pub fn constant(ty: Ty, raw: i128) -> Val {
        let loc = SrcLoc::caller();
        const_at(ty, raw, loc)
    }

    /// An unsigned integer constant of `width` bits.
    #[track_caller]
    pub fn uint(width: u32, value: u128) -> Val {
        let loc = SrcLoc::caller();
        if width == 0 || width > MAX_WIDTH || value & !mask(width) != 0 {
            return Val::poison(format!("constant {value} does not fit u{width}"), Ty::u(width.clamp(1, 128)), loc);
        }
        Val::mk(NodeKind::Const(value), Ty::u(width), loc)
    }

    /// An unsigned constant of any width with the raw bits `bits` (its
    /// width is the value's): one IR constant up to 128 bits, else a
    /// concatenation of 128-bit constants (see [`crate::ir::Op::Const`]).
    #[track_caller]
    pub fn from_bits(bits: &crate::Bits) -> Val {
        let loc = SrcLoc::caller();
        wide_const(bits, loc)
    }

    /// A signed integer constant of `width` bits.
    #[track_caller]
    pub fn sint(width: u32, value: i128) -> Val {
        let loc = SrcLoc::caller();
        const_at(Ty::s(width), value, loc)
    }

    /// The smallest unsigned constant holding `value` (at least one bit).
    #[track_caller]
    pub fn lit(value: u128) -> Val {
        let loc = SrcLoc::caller();
        let width = (128 - value.leading_zeros()).max(1);
        Val::mk(NodeKind::Const(value), Ty::u(width), loc)
    }

    /// One-bit constant.
    #[track_caller]
    pub fn bool(b: bool) -> Val {
        let loc = SrcLoc::caller();
        Val::mk(NodeKind::Const(b as u128), Ty::bit(), loc)
    }

    /// The nearest constant of type `ty` to `x`, rounded with `round`, which
    /// must be in range (an elaboration error otherwise). For coefficients.
    #[track_caller]
    pub fn from_f64(ty: Ty, x: f64, round: Round) -> Val {
        let loc = SrcLoc::caller();
        let scaled = x * (ty.frac as f64).exp2();
        let r = match round {
            Round::Floor => scaled.floor(),
            Round::TowardZero => scaled.trunc(),
            Round::HalfUp => (scaled + 0.5).floor(),
            Round::HalfAwayFromZero => scaled.round(),
            Round::HalfEven => {
                let f = scaled.floor();
                let d = scaled - f;
                if d > 0.5 || (d == 0.5 && (f as i128) % 2 != 0) {
                    f + 1.0
                } else {
                    f
                }
            }
        };
        if !r.is_finite() || r.abs() > 1e38 {
            return Val::poison(format!("{x} is not representable in {ty}"), ty, loc);
        }
        const_at(ty, r as i128, loc)
    }

    // ----- exact conversions -------------------------------------------------

    /// Convert exactly to a type that contains this one (see [`Ty::contains`]);
    /// anything else is an elaboration error. Assignments do this implicitly.
    #[track_caller]
    pub fn extend(&self, ty: Ty) -> Val {
        let loc = SrcLoc::caller();
        convert_exact(self, ty, loc)
    }

    /// Multiply by `2^k` exactly (appends `k` zero bits; `k` more integer bits).
    #[track_caller]
    pub fn shl(&self, k: u32) -> Val {
        let loc = SrcLoc::caller();
        if k == 0 {
            return self.clone();
        }
        let t = self.ty();
        let z = Val::mk(NodeKind::Const(0), Ty::u(k), loc);
        let c = Val::prim(Prim::Concat, vec![self.clone(), z], Ty::u(t.width + k), loc);
        reinterpret(&c, Ty::new(t.signed, t.width + k, t.frac), loc)
    }

    /// Divide by `2^k` exactly, by moving the binary point (`k` more fraction
    /// bits, the same bits). Integers become fixed point.
    #[track_caller]
    pub fn div_pow2(&self, k: u32) -> Val {
        let loc = SrcLoc::caller();
        let t = self.ty();
        let mut v = self.clone();
        // keep at least the sign bit (signed) or nothing left of the point.
        let need = t.frac + k + u32::from(t.signed);
        if need > t.width {
            v = ext_to(&v, need, loc);
        }
        reinterpret(&v, Ty::new(t.signed, v.width(), t.frac + k), loc)
    }

    // ----- named narrowing ---------------------------------------------------

    /// Convert to `ty`, dropping fraction bits with the rounding `round` and
    /// fitting the integer range with `overflow`. This is the only operation
    /// that narrows a value numerically. See [`Round`] and [`Overflow`]; the
    /// golden models implement the same rules independently.
    ///
    /// Rounding happens first, on the exact value, giving an integer multiple
    /// of `2^-ty.frac` (which may need one more integer bit); then the result
    /// is wrapped (low bits kept, two's complement) or saturated to
    /// `[ty.min, ty.max]`.
    #[track_caller]
    pub fn quantize(&self, ty: Ty, round: Round, overflow: Overflow) -> Val {
        let loc = SrcLoc::caller();
        quantize_at(self, ty, round, overflow, loc)
    }

    /// Raw bits `lo .. lo + width`, unsigned, as an integer: an explicit bit
    /// slice, the other way to make a value narrower.
    #[track_caller]
    pub fn bits(&self, lo: u32, width: u32) -> Val {
        let loc = SrcLoc::caller();
        slice(self, lo, width, loc)
    }

    /// Bit `i`, as one unsigned bit.
    #[track_caller]
    pub fn bit(&self, i: u32) -> Val {
        let loc = SrcLoc::caller();
        slice(self, i, 1, loc)
    }

    /// The same bits read as two's complement (the value changes if the top
    /// bit is set).
    #[track_caller]
    pub fn as_signed(&self) -> Val {
        let loc = SrcLoc::caller();
        let t = self.ty();
        reinterpret(self, Ty::new(true, t.width, t.frac), loc)
    }

    /// The same bits read as unsigned.
    #[track_caller]
    pub fn as_unsigned(&self) -> Val {
        let loc = SrcLoc::caller();
        let t = self.ty();
        reinterpret(self, Ty::new(false, t.width, t.frac), loc)
    }

    /// The same bits with the binary point moved to `frac` (a reinterpretation).
    #[track_caller]
    pub fn with_frac(&self, frac: u32) -> Val {
        let loc = SrcLoc::caller();
        let t = self.ty();
        reinterpret(self, Ty::new(t.signed, t.width, frac), loc)
    }

    // ----- comparisons and reductions ------------------------------------------

    /// `self == other` (exact, after alignment).
    #[track_caller]
    pub fn equals(&self, other: &Val) -> Val {
        cmp(CmpOp::Eq, self, other, SrcLoc::caller())
    }
    /// `self != other`.
    #[track_caller]
    pub fn not_equals(&self, other: &Val) -> Val {
        cmp(CmpOp::Ne, self, other, SrcLoc::caller())
    }
    /// `self < other`.
    #[track_caller]
    pub fn lt(&self, other: &Val) -> Val {
        cmp(CmpOp::Lt, self, other, SrcLoc::caller())
    }
    /// `self <= other`.
    #[track_caller]
    pub fn le(&self, other: &Val) -> Val {
        cmp(CmpOp::Le, self, other, SrcLoc::caller())
    }
    /// `self > other`.
    #[track_caller]
    pub fn gt(&self, other: &Val) -> Val {
        cmp(CmpOp::Gt, self, other, SrcLoc::caller())
    }
    /// `self >= other`.
    #[track_caller]
    pub fn ge(&self, other: &Val) -> Val {
        cmp(CmpOp::Ge, self, other, SrcLoc::caller())
    }
    /// Whether every bit is 1.
    #[track_caller]
    pub fn all_ones(&self) -> Val {
        let loc = SrcLoc::caller();
        Val::prim(Prim::Reduce(ReduceOp::And), vec![self.clone()], Ty::bit(), loc)
    }
    /// `self + 1` in `self`'s width, wrapping at `2^width` (a counter's
    /// next value; an unsigned value): the widening sum narrowed by `bits`.
    #[track_caller]
    pub fn wrapping_inc(&self) -> Val {
        (self + &Val::uint(1, 1)).bits(0, self.width())
    }

    /// Whether any bit is 1.
    #[track_caller]
    pub fn any(&self) -> Val {
        let loc = SrcLoc::caller();
        Val::prim(Prim::Reduce(ReduceOp::Or), vec![self.clone()], Ty::bit(), loc)
    }
    /// Parity: whether an odd number of bits are 1.
    #[track_caller]
    pub fn parity(&self) -> Val {
        let loc = SrcLoc::caller();
        Val::prim(Prim::Reduce(ReduceOp::Xor), vec![self.clone()], Ty::bit(), loc)
    }
    /// Whether the value is zero.
    #[track_caller]
    pub fn is_zero(&self) -> Val {
        let loc = SrcLoc::caller();
        let a = Val::prim(Prim::Reduce(ReduceOp::Or), vec![self.clone()], Ty::bit(), loc);
        Val::prim(Prim::Not, vec![a], Ty::bit(), loc)
    }
    /// The larger of two values (in their common type).
    #[track_caller]
    pub fn max(&self, other: &Val) -> Val {
        let loc = SrcLoc::caller();
        let c = cmp(CmpOp::Ge, self, other, loc);
        mux_at(&c, self, other, loc)
    }
    /// The smaller of two values (in their common type).
    #[track_caller]
    pub fn min(&self, other: &Val) -> Val {
        let loc = SrcLoc::caller();
        let c = cmp(CmpOp::Le, self, other, loc);
        mux_at(&c, self, other, loc)
    }
}

/// `if sel { a } else { b }`, in the smallest type holding both. `sel` must
/// be one bit.
#[track_caller]
pub fn mux(sel: &Val, a: &Val, b: &Val) -> Val {
    mux_at(sel, a, b, SrcLoc::caller())
}

/// Concatenation of raw bits, most significant first, as an unsigned integer.
#[track_caller]
pub fn concat(parts: &[Val]) -> Val {
    let loc = SrcLoc::caller();
    concat_at(parts, loc)
}

pub(crate) fn concat_at(parts: &[Val], loc: SrcLoc) -> Val {
    if parts.is_empty() {
        return Val::poison("concatenation of nothing", Ty::u(1), loc);
    }
    if parts.len() == 1 {
        return reinterpret(&parts[0], Ty::u(parts[0].width()), loc);
    }
    let w: u32 = parts.iter().map(|p| p.width()).sum();
    Val::prim(Prim::Concat, parts.to_vec(), Ty::u(w), loc)
}

// ----- internal helpers (bit level) --------------------------------------------

/// An unsigned constant of `bits`' width and raw bits.
pub(crate) fn wide_const(bits: &crate::Bits, loc: SrcLoc) -> Val {
    let w = bits.width();
    if w == 0 || w > MAX_WIDTH {
        return Val::poison(format!("constant of {w} bits (allowed 1..={MAX_WIDTH})"), Ty::u(1), loc);
    }
    if bits.to_u128().is_some() {
        return Val::mk(NodeKind::Const(bits.low_u128()), Ty::u(w), loc);
    }
    // 128-bit chunks, most significant first
    let parts: Vec<Val> = (0..w)
        .step_by(128)
        .rev()
        .map(|lo| {
            let n = (w - lo).min(128);
            Val::mk(NodeKind::Const(bits.slice(lo, n).low_u128()), Ty::u(n), loc)
        })
        .collect();
    concat_at(&parts, loc)
}

/// The smallest value of `ty`, as a constant of `ty` (any width).
fn min_const(ty: Ty, loc: SrcLoc) -> Val {
    if ty.width <= 128 {
        return const_at(ty, ty.min_raw(), loc);
    }
    let mut b = crate::Bits::zero(ty.width);
    b.set_bit(ty.width - 1, ty.signed);
    reinterpret(&wide_const(&b, loc), ty, loc)
}

/// The largest value of `ty`, as a constant of `ty` (any width).
fn max_const(ty: Ty, loc: SrcLoc) -> Val {
    if ty.width <= 128 {
        return const_at(ty, ty.max_raw(), loc);
    }
    let mut b = crate::Bits::from_i128(ty.width, -1);
    b.set_bit(ty.width - 1, !ty.signed);
    reinterpret(&wide_const(&b, loc), ty, loc)
}

/// Whether the values of `t` reach below those of `ty` (`low`) or above
/// them (`!low`), for types with the same fraction bits (exact at any width).
fn exceeds(t: &Ty, ty: &Ty, low: bool) -> bool {
    if low {
        t.signed && (!ty.signed || t.width > ty.width)
    } else {
        t.width - u32::from(t.signed) > ty.width - u32::from(ty.signed)
    }
}

fn const_at(ty: Ty, raw: i128, loc: SrcLoc) -> Val {
    if ty.width == 0 || ty.width > MAX_WIDTH {
        return Val::poison(format!("constant type {ty} has no legal width"), Ty::u(1), loc);
    }
    if ty.width > 128 && raw < 0 {
        // The IR's constants are zero-extended: a negative wide constant is
        // the sign extension of the 128-bit one.
        let narrow = Val::mk(NodeKind::Const(raw as u128), Ty::new(true, 128, ty.frac), loc);
        return reinterpret(&ext_to(&narrow, ty.width, loc), ty, loc);
    }
    if raw < ty.min_raw() || raw > ty.max_raw() {
        return Val::poison(
            format!("constant {raw} (raw) does not fit {ty}, whose raw range is {}..={}", ty.min_raw(), ty.max_raw()),
            ty,
            loc,
        );
    }
    Val::mk(NodeKind::Const(raw as u128 & mask(ty.width)), ty, loc)
}

pub(crate) fn reinterpret(v: &Val, ty: Ty, loc: SrcLoc) -> Val {
    if v.width() != ty.width {
        return Val::poison("internal: reinterpretation changes the width", ty, loc);
    }
    let t = v.ty();
    if t == ty {
        return v.clone();
    }
    // A cast that changes only the binary point vanishes in lowering (the IR
    // has no fraction bits).
    Val::prim(Prim::Cast, vec![v.clone()], ty, loc)
}

/// Zero- or sign-extend (by the value's signedness) to `width` bits.
pub(crate) fn ext_to(v: &Val, width: u32, loc: SrcLoc) -> Val {
    let t = v.ty();
    if width == t.width {
        return v.clone();
    }
    if width < t.width {
        return Val::poison("internal: extension would narrow", t, loc);
    }
    Val::prim(Prim::Ext, vec![v.clone()], Ty::new(t.signed, width, t.frac), loc)
}

pub(crate) fn slice(v: &Val, lo: u32, width: u32, loc: SrcLoc) -> Val {
    if width == 0 || lo.checked_add(width).is_none_or(|hi| hi > v.width()) {
        return Val::poison(
            format!("bit slice [{lo} +: {width}] is outside the {} bits of a {}", v.width(), v.ty()),
            Ty::u(width.clamp(1, 128)),
            loc,
        );
    }
    if lo == 0 && width == v.width() {
        return reinterpret(v, Ty::u(width), loc);
    }
    Val::prim(Prim::Slice(lo), vec![v.clone()], Ty::u(width), loc)
}

/// Convert exactly to `ty`, which must contain `v`'s type.
pub(crate) fn convert_exact(v: &Val, ty: Ty, loc: SrcLoc) -> Val {
    let t = v.ty();
    if !ty.contains(&t) {
        return Val::poison(
            format!(
                "a {t} does not fit a {ty} without losing {}; use quantize() with a rounding and an overflow mode, or bits()",
                loss(&t, &ty)
            ),
            ty,
            loc,
        );
    }
    align(v, ty, loc)
}

pub(crate) fn loss(from: &Ty, to: &Ty) -> &'static str {
    if to.frac < from.frac {
        if to.contains(&Ty::new(from.signed, from.width - from.frac + to.frac.min(from.frac), to.frac)) {
            "precision"
        } else {
            "range and precision"
        }
    } else {
        "range"
    }
}

/// Exact alignment into a containing type (no checks).
fn align(v: &Val, ty: Ty, loc: SrcLoc) -> Val {
    let mut x = v.clone();
    let t = x.ty();
    // 1. sign
    if ty.signed && !t.signed {
        let e = ext_to(&x, t.width + 1, loc);
        x = reinterpret(&e, Ty::new(true, t.width + 1, t.frac), loc);
    }
    // 2. binary point
    let t = x.ty();
    if ty.frac > t.frac {
        let k = ty.frac - t.frac;
        let z = Val::mk(NodeKind::Const(0), Ty::u(k), loc);
        let c = Val::prim(Prim::Concat, vec![x.clone(), z], Ty::u(t.width + k), loc);
        x = reinterpret(&c, Ty::new(t.signed, t.width + k, ty.frac), loc);
    }
    // 3. integer part
    let x = ext_to(&x, ty.width, loc);
    reinterpret(&x, ty, loc)
}

/// Align two operands to a common fraction and signedness (not width).
fn align_pair(a: &Val, b: &Val, loc: SrcLoc) -> (Val, Val) {
    let (ta, tb) = (a.ty(), b.ty());
    let frac = ta.frac.max(tb.frac);
    let signed = ta.signed || tb.signed;
    let target = |t: Ty| {
        let int = t.int_bits() + i64::from(signed && !t.signed);
        Ty::new(signed, (int + frac as i64).max(1) as u32, frac)
    };
    (align(a, target(ta), loc), align(b, target(tb), loc))
}

fn widen_pair(a: &Val, b: &Val, extra: u32, force_signed: bool, loc: SrcLoc) -> (Val, Val, Ty) {
    let (mut a, mut b) = align_pair(a, b, loc);
    if force_signed && !a.is_signed() {
        // Both unsigned: a zero sign bit each keeps the values; the difference
        // of two values in [0, 2^w) fits w + 1 signed bits, so no more is needed.
        let w = a.width().max(b.width()) + 1;
        a = reinterpret(&ext_to(&a, w, loc), Ty::new(true, w, a.ty().frac), loc);
        b = reinterpret(&ext_to(&b, w, loc), Ty::new(true, w, b.ty().frac), loc);
        let ty = Ty::new(true, w, a.ty().frac);
        return (a, b, ty);
    }
    let w = a.width().max(b.width()) + extra;
    let ty = Ty::new(a.is_signed(), w, a.ty().frac);
    (ext_to(&a, w, loc), ext_to(&b, w, loc), ty)
}

fn first_poison<'a>(vals: &[&'a Val]) -> Option<&'a Val> {
    vals.iter().copied().find(|v| matches!(v.0.kind, NodeKind::Poison(_)))
}

pub(crate) fn add_at(a: &Val, b: &Val, loc: SrcLoc) -> Val {
    if let Some(p) = first_poison(&[a, b]) {
        return p.clone();
    }
    let (x, y, ty) = widen_pair(a, b, 1, false, loc);
    Val::prim(Prim::Add, vec![x, y], ty, loc)
}

pub(crate) fn sub_at(a: &Val, b: &Val, loc: SrcLoc) -> Val {
    if let Some(p) = first_poison(&[a, b]) {
        return p.clone();
    }
    let signed_inputs = a.is_signed() || b.is_signed();
    let (x, y, ty) = widen_pair(a, b, 1, !signed_inputs, loc);
    Val::prim(Prim::Sub, vec![x, y], ty, loc)
}

pub(crate) fn mul_at(a: &Val, b: &Val, loc: SrcLoc) -> Val {
    if let Some(p) = first_poison(&[a, b]) {
        return p.clone();
    }
    let (mut x, mut y) = (a.clone(), b.clone());
    if x.is_signed() != y.is_signed() {
        let to_signed = |v: &Val| {
            let t = v.ty();
            reinterpret(&ext_to(v, t.width + 1, loc), Ty::new(true, t.width + 1, t.frac), loc)
        };
        if !x.is_signed() {
            x = to_signed(&x);
        } else {
            y = to_signed(&y);
        }
    }
    let ty = Ty::new(x.is_signed(), x.width() + y.width(), x.ty().frac + y.ty().frac);
    Val::prim(Prim::Mul, vec![x, y], ty, loc)
}

pub(crate) fn neg_at(a: &Val, loc: SrcLoc) -> Val {
    if let Some(p) = first_poison(&[a]) {
        return p.clone();
    }
    let t = a.ty();
    let w = t.width + 1;
    let x = ext_to(a, w, loc);
    let x = reinterpret(&x, Ty::new(true, w, t.frac), loc);
    Val::prim(Prim::Neg, vec![x], Ty::new(true, w, t.frac), loc)
}

fn bitwise(p: Prim, a: &Val, b: &Val, loc: SrcLoc) -> Val {
    if let Some(x) = first_poison(&[a, b]) {
        return x.clone();
    }
    if a.ty() != b.ty() {
        return Val::poison(
            format!("bitwise {p:?} of a {} and a {}: operands must have the same type", a.ty(), b.ty()),
            a.ty(),
            loc,
        );
    }
    Val::prim(p, vec![a.clone(), b.clone()], a.ty(), loc)
}

pub(crate) fn not_at(a: &Val, loc: SrcLoc) -> Val {
    Val::prim(Prim::Not, vec![a.clone()], a.ty(), loc)
}

fn cmp(op: CmpOp, a: &Val, b: &Val, loc: SrcLoc) -> Val {
    if let Some(x) = first_poison(&[a, b]) {
        return x.clone();
    }
    let (x, y, _) = widen_pair(a, b, 0, false, loc);
    Val::prim(Prim::Cmp(op), vec![x, y], Ty::bit(), loc)
}

pub(crate) fn mux_at(sel: &Val, a: &Val, b: &Val, loc: SrcLoc) -> Val {
    if let Some(x) = first_poison(&[sel, a, b]) {
        return x.clone();
    }
    if sel.width() != 1 {
        return Val::poison(format!("mux select is a {}, must be one bit", sel.ty()), a.ty(), loc);
    }
    let ty = Ty::union(&a.ty(), &b.ty());
    let (x, y) = (align(a, ty, loc), align(b, ty, loc));
    Val::prim(Prim::Mux, vec![sel.clone(), x, y], ty, loc)
}

pub(crate) fn quantize_at(v: &Val, ty: Ty, round: Round, overflow: Overflow, loc: SrcLoc) -> Val {
    if let Some(x) = first_poison(&[v]) {
        return x.clone();
    }
    if ty.width == 0 || ty.width > MAX_WIDTH {
        return Val::poison(format!("quantize to {ty}: width must be 1..={MAX_WIDTH}"), Ty::u(1), loc);
    }
    let t = v.ty();
    // Step 1: the binary point.
    let mut x = v.clone();
    if ty.frac >= t.frac {
        let k = ty.frac - t.frac;
        if k > 0 {
            let z = Val::mk(NodeKind::Const(0), Ty::u(k), loc);
            let c = Val::prim(Prim::Concat, vec![x.clone(), z], Ty::u(t.width + k), loc);
            x = reinterpret(&c, Ty::new(t.signed, t.width + k, ty.frac), loc);
        }
    } else {
        x = round_off(&x, t.frac - ty.frac, round, loc);
    }
    // Step 2: the integer range. `x` now has the target's fraction bits.
    fit(&x, ty, overflow, loc)
}

/// Drop `s` fraction bits of `v` with rounding `mode`; the result has one more
/// integer bit than the floor when rounding can increment.
fn round_off(v: &Val, s: u32, mode: Round, loc: SrcLoc) -> Val {
    let t0 = v.ty();
    // Keep at least one integer bit above the dropped ones (a sign-extended
    // copy does not change the value).
    let v = if s >= t0.width { ext_to(v, s + 1, loc) } else { v.clone() };
    let t = v.ty();
    let new_frac = t.frac - s;
    // floor(v / 2^s): the high bits, keeping signedness (a two's complement
    // value's high bits are its floor).
    let fl_ty = Ty::new(t.signed, t.width - s, new_frac);
    let fl = reinterpret(&slice(&v, s, t.width - s, loc), fl_ty, loc);
    if mode == Round::Floor {
        return fl;
    }
    let zero = || Val::mk(NodeKind::Const(0), Ty::u(1), loc);
    // remainder r = low s bits (unsigned), compared with half = 2^(s-1)
    let half_bit = slice(&v, s - 1, 1, loc);
    // bits below the half bit are non-zero ("sticky")
    let sticky = if s >= 2 { slice(&v, 0, s - 1, loc).any() } else { zero() };
    let negative = if t.signed { slice(&v, t.width - 1, 1, loc) } else { zero() };
    let and = |a: &Val, b: &Val| Val::prim(Prim::And, vec![a.clone(), b.clone()], Ty::bit(), loc);
    let or = |a: &Val, b: &Val| Val::prim(Prim::Or, vec![a.clone(), b.clone()], Ty::bit(), loc);
    let inc = match mode {
        Round::Floor => unreachable!("handled above"),
        // negative with a non-zero remainder: the floor is one too low
        Round::TowardZero => and(&negative, &or(&half_bit, &sticky)),
        // r >= half
        Round::HalfUp => half_bit,
        // positive: r >= half; negative: r > half
        Round::HalfAwayFromZero => and(&half_bit, &or(&not_at(&negative, loc), &sticky)),
        // r > half, or r == half and the floor is odd
        Round::HalfEven => and(&half_bit, &or(&sticky, &slice(&fl, 0, 1, loc))),
    };
    // floor + inc, in one more bit
    let w = fl_ty.width + 1;
    let wide = ext_to(&fl, w, loc);
    let inc_w = reinterpret(&ext_to(&inc, w, loc), Ty::new(fl_ty.signed, w, fl_ty.frac), loc);
    Val::prim(Prim::Add, vec![wide, inc_w], Ty::new(fl_ty.signed, w, fl_ty.frac), loc)
}

/// Fit `x` (same fraction bits as `ty`) into `ty`'s range.
fn fit(x: &Val, ty: Ty, overflow: Overflow, loc: SrcLoc) -> Val {
    let t = x.ty();
    debug_assert_eq!(t.frac, ty.frac);
    if ty.contains(&t) {
        return align(x, ty, loc);
    }
    match overflow {
        Overflow::Wrap => {
            let low = if t.width >= ty.width {
                slice(x, 0, ty.width, loc)
            } else {
                let e = ext_to(x, ty.width, loc);
                reinterpret(&e, Ty::u(ty.width), loc)
            };
            reinterpret(&low, ty, loc)
        }
        Overflow::Saturate => {
            // Compare in a type that holds both x and ty's bounds; a bound that
            // x's own type can never pass needs no comparator.
            let common = Ty::union(&t, &ty);
            let xc = align(x, common, loc);
            let low = if common.width > ty.width { slice(&xc, 0, ty.width, loc) } else { reinterpret(&xc, Ty::u(ty.width), loc) };
            let mut out = reinterpret(&low, ty, loc);
            if exceeds(&t, &ty, true) {
                let min = align(&min_const(ty, loc), common, loc);
                let too_small = Val::prim(Prim::Cmp(CmpOp::Lt), vec![xc.clone(), min], Ty::bit(), loc);
                out = Val::prim(Prim::Mux, vec![too_small, min_const(ty, loc), out], ty, loc);
            }
            if exceeds(&t, &ty, false) {
                let max = align(&max_const(ty, loc), common, loc);
                let too_big = Val::prim(Prim::Cmp(CmpOp::Gt), vec![xc.clone(), max], Ty::bit(), loc);
                out = Val::prim(Prim::Mux, vec![too_big, max_const(ty, loc), out], ty, loc);
            }
            out
        }
    }
}

// ----- operator overloading -----------------------------------------------------

macro_rules! binop {
    ($tr:ident, $m:ident, $f:expr) => {
        impl ops::$tr<Val> for Val {
            type Output = Val;
            #[track_caller]
            fn $m(self, rhs: Val) -> Val {
                $f(&self, &rhs, SrcLoc::caller())
            }
        }
        impl ops::$tr<&Val> for Val {
            type Output = Val;
            #[track_caller]
            fn $m(self, rhs: &Val) -> Val {
                $f(&self, rhs, SrcLoc::caller())
            }
        }
        impl ops::$tr<Val> for &Val {
            type Output = Val;
            #[track_caller]
            fn $m(self, rhs: Val) -> Val {
                $f(self, &rhs, SrcLoc::caller())
            }
        }
        impl ops::$tr<&Val> for &Val {
            type Output = Val;
            #[track_caller]
            fn $m(self, rhs: &Val) -> Val {
                $f(self, rhs, SrcLoc::caller())
            }
        }
    };
}

binop!(Add, add, add_at);
binop!(Sub, sub, sub_at);
binop!(Mul, mul, mul_at);
binop!(BitAnd, bitand, |a: &Val, b: &Val, l| bitwise(Prim::And, a, b, l));
binop!(BitOr, bitor, |a: &Val, b: &Val, l| bitwise(Prim::Or, a, b, l));
binop!(BitXor, bitxor, |a: &Val, b: &Val, l| bitwise(Prim::Xor, a, b, l));

impl ops::Neg for Val {
    type Output = Val;
    #[track_caller]
    fn neg(self) -> Val {
        neg_at(&self, SrcLoc::caller())
    }
}
impl ops::Neg for &Val {
    type Output = Val;
    #[track_caller]
    fn neg(self) -> Val {
        neg_at(self, SrcLoc::caller())
    }
}
impl ops::Not for Val {
    type Output = Val;
    #[track_caller]
    fn not(self) -> Val {
        not_at(&self, SrcLoc::caller())
    }
}
impl ops::Not for &Val {
    type Output = Val;
    #[track_caller]
    fn not(self) -> Val {
        not_at(self, SrcLoc::caller())
    }
}
