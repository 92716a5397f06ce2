//! Variable shifts, leading/trailing-zero counts and priority encoders, as
//! DSL operations on [`Val`] lowered to the existing primitives (no new IR
//! operator: the checks, the emitter and the simulator see slices,
//! concatenations, extensions and muxes).
//!
//! The logic has the shape synthesis expects:
//!
//! * a shift by a `k`-bit amount is a **barrel shifter**: `k` stages of
//!   two-input muxes, stage `i` shifting by `2^i` when amount bit `i` is set;
//!   the stages whose shift would move every bit out are merged into one mux
//!   driven by the OR of their amount bits;
//! * a leading- or trailing-zero count and a priority encoder are one
//!   **binary tree** of `log2` levels over the operand padded to a power of
//!   two (each node: "is the upper half zero?" selects the count of the
//!   upper or of the lower half), not a chain of `w` muxes.
//!
//! Width rules (also in the table of [`crate::value`]): `shl_var` widens by
//! `2^k - 1` bits so that it is exact; `shl_var_bits(amount, n)` is the named
//! narrowing to the low `n` bits; `shr_var` keeps the operand's type and drops
//! the bits shifted out (rounding toward minus infinity, as
//! [`crate::Round::Floor`] does); counts are `ceil(log2(w + 1))` bits, a
//! priority-encoded index `max(1, ceil(log2(w)))` bits plus a valid bit.

use crate::ir::SrcLoc;
use crate::ty::{Ty, MAX_WIDTH};
use crate::value::{concat_at, ext_to, mux_at, not_at, reinterpret, slice, NodeKind, Prim, Val};

/// Which set bit a priority encoder reports.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Priority {
    /// The least significant set bit (bit 0 has the highest priority).
    Lowest,
    /// The most significant set bit.
    Highest,
}

/// The result of [`Val::priority_encode`].
#[derive(Clone, Debug)]
pub struct Encoded {
    /// Index of the chosen set bit, unsigned, `max(1, ceil(log2(w)))` bits;
    /// 0 when no bit is set.
    pub index: Val,
    /// One bit: whether any bit is set (the index is meaningful).
    pub valid: Val,
}

/// Bits to hold `0 ..= n`.
pub(crate) fn bits_for(n: u128) -> u32 {
    (128 - n.leading_zeros()).max(1)
}

fn zeros(width: u32, loc: SrcLoc) -> Val {
    Val::mk(NodeKind::Const(0), Ty::u(width), loc)
}

fn first_poison(vals: &[&Val]) -> Option<Val> {
    vals.iter().find(|v| matches!(v.0.kind, NodeKind::Poison(_))).map(|v| (*v).clone())
}

/// The amount of a variable shift must be an unsigned integer.
fn check_amount(amount: &Val, what: &str, loc: SrcLoc) -> Result<(), Val> {
    let t = amount.ty();
    if t.signed || t.frac != 0 {
        return Err(Val::poison(
            format!("the amount of {what} is a {t}; it must be an unsigned integer (use as_unsigned() or bits())"),
            Ty::u(1),
            loc,
        ));
    }
    Ok(())
}

/// One bit, as the select of a mux.
fn amount_bit(amount: &Val, i: u32, loc: SrcLoc) -> Val {
    if amount.width() == 1 {
        reinterpret(amount, Ty::u(1), loc)
    } else {
        slice(amount, i, 1, loc)
    }
}

/// The OR of amount bits `lo ..` (the stages that shift everything out).
fn amount_high(amount: &Val, lo: u32, loc: SrcLoc) -> Val {
    let n = amount.width() - lo;
    if n == 1 {
        amount_bit(amount, lo, loc)
    } else {
        let hi = slice(amount, lo, n, loc);
        Val::prim(Prim::Reduce(crate::ir::ReduceOp::Or), vec![hi], Ty::bit(), loc)
    }
}

/// Raw bits of `v` (an unsigned integer of the same width).
fn raw(v: &Val, loc: SrcLoc) -> Val {
    reinterpret(v, Ty::u(v.width()), loc)
}

/// `w`-bit raw value shifted left by a constant `s < w`, keeping `w` bits.
fn shl_keep(x: &Val, s: u32, loc: SrcLoc) -> Val {
    let w = x.width();
    concat_at(&[slice(x, 0, w - s, loc), zeros(s, loc)], loc)
}

/// The zero-count tree of a raw value whose width `p` is a power of two
/// (`p >= 2`): `(count, zero)` where `count` (`log2(p)` bits) is the number of
/// leading zeros when the value is not zero, and `zero` says it is zero.
fn lz_tree(x: &Val, loc: SrcLoc) -> (Val, Val) {
    let p = x.width();
    debug_assert!(p >= 2 && p.is_power_of_two());
    if p == 2 {
        let b1 = slice(x, 1, 1, loc);
        let b0 = slice(x, 0, 1, loc);
        let any = Val::prim(Prim::Or, vec![b1.clone(), b0], Ty::bit(), loc);
        return (not_at(&b1, loc), not_at(&any, loc));
    }
    let h = p / 2;
    let (ch, zh) = lz_tree(&slice(x, h, h, loc), loc);
    let (cl, zl) = lz_tree(&slice(x, 0, h, loc), loc);
    let zero = Val::prim(Prim::And, vec![zh.clone(), zl], Ty::bit(), loc);
    // upper half zero: h + (count of the lower half) = {1, cl}; else {0, ch}
    let low = Val::prim(Prim::Mux, vec![zh.clone(), cl, ch], Ty::u(h.trailing_zeros()), loc);
    (concat_at(&[zh, low], loc), zero)
}

/// `x` (raw bits, width `w >= 2`) padded with zeros below bit 0 to the next
/// power of two: the leading zeros of a non-zero value do not change.
fn pad_low(x: &Val, loc: SrcLoc) -> Val {
    let w = x.width();
    let p = w.next_power_of_two();
    if p == w {
        x.clone()
    } else {
        concat_at(&[x.clone(), zeros(p - w, loc)], loc)
    }
}

/// The bits of `x` in reverse order (bit 0 becomes the most significant).
fn reversed(x: &Val, loc: SrcLoc) -> Val {
    let w = x.width();
    let bits: Vec<Val> = (0..w).map(|i| slice(x, i, 1, loc)).collect();
    concat_at(&bits, loc)
}

/// Number of leading zeros of raw `x`, in `bits_for(w)` bits.
fn count_leading(x: &Val, loc: SrcLoc) -> Val {
    let w = x.width();
    let out = Ty::u(bits_for(w as u128));
    if w == 1 {
        return not_at(x, loc);
    }
    let (count, zero) = lz_tree(&pad_low(x, loc), loc);
    let count = ext_to(&count, out.width, loc);
    let all = Val::mk(NodeKind::Const(w as u128), out, loc);
    Val::prim(Prim::Mux, vec![zero, all, count], out, loc)
}

impl Val {
    /// `self * 2^amount`, exactly: a barrel shifter whose result has
    /// `2^k - 1` more integer bits than `self` (`k` = the width of `amount`,
    /// an unsigned integer), the same signedness and binary point. Wider than
    /// [`MAX_WIDTH`] is an elaboration error: narrow the amount with `bits()`,
    /// or use [`Val::shl_var_bits`].
    #[track_caller]
    pub fn shl_var(&self, amount: &Val) -> Val {
        let loc = SrcLoc::caller();
        if let Some(p) = first_poison(&[self, amount]) {
            return p;
        }
        if let Err(p) = check_amount(amount, "shl_var", loc) {
            return p;
        }
        let t = self.ty();
        let k = amount.width();
        let extra: u64 = (1u64 << k.min(63)) - 1;
        if k > 12 || t.width as u64 + extra > MAX_WIDTH as u64 {
            return Val::poison(
                format!(
                    "shl_var of a {t} by a {k}-bit amount would be {} bits wide (allowed 1..={MAX_WIDTH}); narrow the amount or use shl_var_bits",
                    t.width as u64 + extra
                ),
                Ty::u(1),
                loc,
            );
        }
        // Stage i: the value so far (w_i bits) widens by 2^i bits, shifted or not.
        let mut x = raw(self, loc);
        for i in 0..k {
            let s = 1u32 << i;
            let w = x.width();
            let grown = ext_to(&reinterpret(&x, Ty::new(t.signed, w, 0), loc), w + s, loc);
            let shifted = concat_at(&[x.clone(), zeros(s, loc)], loc);
            let kept = raw(&grown, loc);
            x = Val::prim(Prim::Mux, vec![amount_bit(amount, i, loc), shifted, kept], Ty::u(w + s), loc);
        }
        reinterpret(&x, Ty::new(t.signed, x.width(), t.frac), loc)
    }

    /// The low `width` bits of [`Val::shl_var`] (an explicit, named
    /// narrowing like [`Val::bits`]: bits shifted beyond `width` are
    /// dropped, which for a signed value is the two's-complement wrap of
    /// [`crate::Overflow::Wrap`]). The result has `self`'s signedness and
    /// binary point and `width` bits; `amount` is any unsigned integer, and
    /// an amount of `width` or more gives 0.
    #[track_caller]
    pub fn shl_var_bits(&self, amount: &Val, width: u32) -> Val {
        let loc = SrcLoc::caller();
        if let Some(p) = first_poison(&[self, amount]) {
            return p;
        }
        if let Err(p) = check_amount(amount, "shl_var_bits", loc) {
            return p;
        }
        let t = self.ty();
        if width == 0 || width > MAX_WIDTH {
            return Val::poison(format!("shl_var_bits to {width} bits (allowed 1..={MAX_WIDTH})"), Ty::u(1), loc);
        }
        // The operand's low `width` bits (sign- or zero-extended first).
        let mut x = if width > t.width {
            raw(&ext_to(&reinterpret(self, Ty::new(t.signed, t.width, 0), loc), width, loc), loc)
        } else {
            slice(self, 0, width, loc)
        };
        let k = amount.width();
        for i in 0..k {
            let s = 1u64 << i.min(63);
            if s >= width as u64 {
                // this and every higher amount bit shift every bit out
                let out = amount_high(amount, i, loc);
                x = Val::prim(Prim::Mux, vec![out, zeros(width, loc), x], Ty::u(width), loc);
                break;
            }
            let shifted = shl_keep(&x, s as u32, loc);
            x = Val::prim(Prim::Mux, vec![amount_bit(amount, i, loc), shifted, x.clone()], Ty::u(width), loc);
        }
        reinterpret(&x, Ty::new(t.signed, width, t.frac), loc)
    }

    /// `floor(self / 2^amount)`, in `self`'s type: a logical right shift of
    /// an unsigned value, an arithmetic one (copies of the sign bit enter) of
    /// a signed value. The bits shifted out are dropped: this rounds toward
    /// minus infinity, as [`crate::Round::Floor`], and is the operation's
    /// stated loss. `amount` is any unsigned integer; an amount of the width
    /// or more gives 0 (unsigned or non-negative) or -1 in the last place
    /// (negative). For the logical shift of a signed value's bits use
    /// `as_unsigned().shr_var(..)`.
    #[track_caller]
    pub fn shr_var(&self, amount: &Val) -> Val {
        let loc = SrcLoc::caller();
        if let Some(p) = first_poison(&[self, amount]) {
            return p;
        }
        if let Err(p) = check_amount(amount, "shr_var", loc) {
            return p;
        }
        let t = self.ty();
        let w = t.width;
        let fill_bit = if t.signed { slice(self, w - 1, 1, loc) } else { zeros(1, loc) };
        // `n` copies of the fill bit
        let fill = |n: u32| -> Val {
            if !t.signed {
                return zeros(n, loc);
            }
            if n == 1 {
                fill_bit.clone()
            } else {
                raw(&ext_to(&reinterpret(&fill_bit, Ty::s(1), loc), n, loc), loc)
            }
        };
        let mut x = raw(self, loc);
        for i in 0..amount.width() {
            let s = 1u64 << i.min(63);
            if s >= w as u64 {
                let out = amount_high(amount, i, loc);
                x = Val::prim(Prim::Mux, vec![out, fill(w), x], Ty::u(w), loc);
                break;
            }
            let s = s as u32;
            let shifted = concat_at(&[fill(s), slice(&x, s, w - s, loc)], loc);
            x = Val::prim(Prim::Mux, vec![amount_bit(amount, i, loc), shifted, x.clone()], Ty::u(w), loc);
        }
        reinterpret(&x, t, loc)
    }

    /// The number of leading zero bits of the raw bits (counted from the most
    /// significant bit; the width when the value is zero), unsigned, in
    /// `ceil(log2(w + 1))` bits. A tree of `log2` levels.
    #[track_caller]
    pub fn leading_zeros(&self) -> Val {
        let loc = SrcLoc::caller();
        if let Some(p) = first_poison(&[self]) {
            return p;
        }
        count_leading(&raw(self, loc), loc)
    }

    /// The number of trailing zero bits of the raw bits (counted from bit 0;
    /// the width when the value is zero), unsigned, in `ceil(log2(w + 1))`
    /// bits. The tree of [`Val::leading_zeros`] over the reversed bits.
    #[track_caller]
    pub fn trailing_zeros(&self) -> Val {
        let loc = SrcLoc::caller();
        if let Some(p) = first_poison(&[self]) {
            return p;
        }
        count_leading(&reversed(&raw(self, loc), loc), loc)
    }

    /// A priority encoder over the raw bits: the index of the lowest or the
    /// highest set bit ([`Priority`]), unsigned in `max(1, ceil(log2(w)))`
    /// bits, and a valid bit (any bit set). With no bit set the index is 0.
    #[track_caller]
    pub fn priority_encode(&self, priority: Priority) -> Encoded {
        let loc = SrcLoc::caller();
        if let Some(p) = first_poison(&[self]) {
            return Encoded { index: p.clone(), valid: p };
        }
        let x = raw(self, loc);
        let w = x.width();
        let valid = Val::prim(Prim::Reduce(crate::ir::ReduceOp::Or), vec![x.clone()], Ty::bit(), loc);
        if w == 1 {
            return Encoded { index: zeros(1, loc), valid };
        }
        let iw = w.next_power_of_two().trailing_zeros();
        let index = match priority {
            // trailing zeros = leading zeros of the reversed bits (padded below)
            Priority::Lowest => lz_tree(&pad_low(&reversed(&x, loc), loc), loc).0,
            // padded above with zeros to p bits: index = p - 1 - lz = !lz
            Priority::Highest => {
                let p = w.next_power_of_two();
                let padded = if p == w { x.clone() } else { raw(&ext_to(&x, p, loc), loc) };
                not_at(&lz_tree(&padded, loc).0, loc)
            }
        };
        let index = mux_at(&valid, &index, &zeros(iw, loc), loc);
        Encoded { index, valid }
    }
}
