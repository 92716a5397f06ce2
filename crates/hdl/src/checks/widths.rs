//! Width and signedness rules of every expression, assignment, register and
//! memory port (the rules documented on [`crate::ir::Op`]), and the arena
//! order (every operand is an earlier node).
//!
//! | node | rule |
//! |------|------|
//! | every node, signal and memory word | width in `1 ..= BitTy::MAX_WIDTH` (4096) |
//! | `Const(v)` | `v < 2^width` (raw bits; zero-extended above 128 bits) |
//! | `Sig(s)` | node type = type of `s` |
//! | `Param(p)` | `p` exists; node is unsigned of `p`'s width; `p`'s value fits it |
//! | `Not`, `Neg` | operand type = node type |
//! | `Add`, `Sub`, `And`, `Or`, `Xor` | both operand types = node type |
//! | `Mul(a, b)` | `a`, `b` and node have one signedness; node width = `wa + wb` |
//! | `Cmp(_, a, b)` | type of `a` = type of `b`; node is `u1` |
//! | `Reduce` | node is `u1` |
//! | `Slice(a, lo)` | `lo + width <= wa` (any signedness) |
//! | `Concat(parts)` | at least one part; node width = sum of part widths |
//! | `Ext(a)` | node width `>= wa`; node signedness = `a`'s |
//! | `Cast(a)` | node width = `wa` |
//! | `Mux(s, a, b)` | `s` one bit; `a` and `b` types = node type |
//!
//! Assignments: value type = target type. Registers: `next` type = `q` type,
//! `enable` one bit, reset value fits the width, a reset name is a named
//! constant of the register's width whose value is the reset value. Memories: `addr_width =
//! max(1, ceil(log2(depth)))`, enables one bit, addresses `u<addr_width>`,
//! data `width` bits (write data and read data signal), initial contents at
//! most `depth` words that fit the width.

use super::{expr_name, ty_str};
use crate::error::Diagnostic;
use crate::ir::{BitTy, ExprId, Module, Op};

fn fits(v: u128, width: u32) -> bool {
    width >= 128 || v >> width == 0
}

/// Checks the module's widths, appending diagnostics to `out`.
pub fn check(m: &Module, out: &mut Vec<Diagnostic>) {
    let err = |out: &mut Vec<Diagnostic>, loc, msg: String| out.push(Diagnostic::new(&m.name, loc, msg));

    for s in &m.signals {
        if s.ty.width == 0 || s.ty.width > BitTy::MAX_WIDTH {
            err(out, s.loc, format!("signal `{}` has width {}, outside 1..={}", s.name, s.ty.width, BitTy::MAX_WIDTH));
        }
    }

    let ok_id = |e: ExprId| (e.0 as usize) < m.exprs.len();
    let ok_width = |t: BitTy| (1..=BitTy::MAX_WIDTH).contains(&t.width);

    for (i, e) in m.exprs.iter().enumerate() {
        let name = expr_name(m, i);
        if !ok_width(e.ty) {
            err(out, e.loc, format!("{name} has width {}, outside 1..={}", e.ty.width, BitTy::MAX_WIDTH));
            continue;
        }
        let ops = Module::operands(&e.op);
        let mut bad = false;
        for o in &ops {
            if o.0 as usize >= i {
                err(out, e.loc, format!("{name}: operand #{} is not an earlier node of the arena", o.0));
                bad = true;
            }
        }
        if bad {
            continue;
        }
        let t = |x: ExprId| m.exprs[x.0 as usize].ty;
        let mismatch = |out: &mut Vec<Diagnostic>, what: &str, got: BitTy, want: BitTy| {
            err(out, e.loc, format!("{name}: {what} is {} but must be {}", ty_str(got), ty_str(want)));
        };
        match &e.op {
            Op::Const(v) => {
                if !fits(*v, e.ty.width) {
                    err(out, e.loc, format!("{name}: constant {v:#x} does not fit in {} bits", e.ty.width));
                }
            }
            Op::Sig(s) => match m.signals.get(s.0 as usize) {
                None => err(out, e.loc, format!("{name}: signal #{} does not exist", s.0)),
                Some(sig) => {
                    if sig.ty != e.ty {
                        err(
                            out,
                            e.loc,
                            format!(
                                "{name}: reads `{}` of type {} into a node of type {}",
                                sig.name,
                                ty_str(sig.ty),
                                ty_str(e.ty)
                            ),
                        );
                    }
                }
            },
            Op::Param(p) => match m.params.get(p.0 as usize) {
                None => err(out, e.loc, format!("{name}: named constant #{} does not exist", p.0)),
                Some(par) => {
                    if e.ty != BitTy::u(par.width) {
                        err(out, e.loc, format!("{name}: reads `{}` (u{}) into a node of type {}", par.name, par.width, ty_str(e.ty)));
                    }
                    if !fits(par.value, par.width) {
                        err(out, par.loc, format!("named constant `{}` = {:#x} does not fit in {} bits", par.name, par.value, par.width));
                    }
                }
            },
            Op::Not(a) | Op::Neg(a) => {
                if t(*a) != e.ty {
                    mismatch(out, "the operand", t(*a), e.ty);
                }
            }
            Op::Add(a, b) | Op::Sub(a, b) | Op::And(a, b) | Op::Or(a, b) | Op::Xor(a, b) => {
                if t(*a) != e.ty {
                    mismatch(out, "the first operand", t(*a), e.ty);
                }
                if t(*b) != e.ty {
                    mismatch(out, "the second operand", t(*b), e.ty);
                }
            }
            Op::Mul(a, b) => {
                let (ta, tb) = (t(*a), t(*b));
                if ta.signed != tb.signed || ta.signed != e.ty.signed {
                    err(
                        out,
                        e.loc,
                        format!(
                            "{name}: operands {} and {} and result {} must have the same signedness",
                            ty_str(ta),
                            ty_str(tb),
                            ty_str(e.ty)
                        ),
                    );
                }
                if ta.width + tb.width != e.ty.width {
                    err(
                        out,
                        e.loc,
                        format!(
                            "{name}: the product of {} and {} is {} bits wide, not {}",
                            ty_str(ta),
                            ty_str(tb),
                            ta.width + tb.width,
                            e.ty.width
                        ),
                    );
                }
            }
            Op::Cmp(_, a, b) => {
                if t(*a) != t(*b) {
                    err(out, e.loc, format!("{name}: compares {} with {}", ty_str(t(*a)), ty_str(t(*b))));
                }
                if e.ty != BitTy::u(1) {
                    mismatch(out, "the result", e.ty, BitTy::u(1));
                }
            }
            Op::Reduce(_, _) => {
                if e.ty != BitTy::u(1) {
                    mismatch(out, "the result", e.ty, BitTy::u(1));
                }
            }
            Op::Slice(a, lo) => {
                let wa = t(*a).width;
                if (*lo as u64) + (e.ty.width as u64) > wa as u64 {
                    err(
                        out,
                        e.loc,
                        format!(
                            "{name}: bits {}..{} are out of range of a {wa}-bit operand",
                            lo,
                            *lo as u64 + e.ty.width as u64
                        ),
                    );
                }
            }
            Op::Concat(parts) => {
                if parts.is_empty() {
                    err(out, e.loc, format!("{name}: concatenation of nothing"));
                } else {
                    let sum: u64 = parts.iter().map(|p| t(*p).width as u64).sum();
                    if sum != e.ty.width as u64 {
                        err(out, e.loc, format!("{name}: the parts are {sum} bits wide in all, not {}", e.ty.width));
                    }
                }
            }
            Op::Ext(a) => {
                let ta = t(*a);
                if e.ty.width < ta.width {
                    err(out, e.loc, format!("{name}: extension narrows {} to {}", ty_str(ta), ty_str(e.ty)));
                }
                if e.ty.signed != ta.signed {
                    err(
                        out,
                        e.loc,
                        format!("{name}: extension changes signedness ({} to {}); use Cast", ty_str(ta), ty_str(e.ty)),
                    );
                }
            }
            Op::Cast(a) => {
                if t(*a).width != e.ty.width {
                    err(out, e.loc, format!("{name}: cast changes the width ({} to {})", ty_str(t(*a)), ty_str(e.ty)));
                }
            }
            Op::Mux(s, a, b) => {
                if t(*s).width != 1 {
                    err(out, e.loc, format!("{name}: the select is {}, not one bit", ty_str(t(*s))));
                }
                if t(*a) != e.ty {
                    mismatch(out, "the `then` operand", t(*a), e.ty);
                }
                if t(*b) != e.ty {
                    mismatch(out, "the `else` operand", t(*b), e.ty);
                }
            }
        }
    }

    // A reference from a port or assignment to an expression.
    let check_ref = |out: &mut Vec<Diagnostic>, loc, what: &str, e: ExprId| -> Option<BitTy> {
        if ok_id(e) {
            Some(m.exprs[e.0 as usize].ty)
        } else {
            err(out, loc, format!("{what} refers to expression #{}, which does not exist", e.0));
            None
        }
    };

    for a in &m.assigns {
        let Some(sig) = m.signals.get(a.target.0 as usize) else { continue };
        if let Some(vt) = check_ref(out, a.loc, &format!("the assignment to `{}`", sig.name), a.value) {
            if vt != sig.ty {
                err(out, a.loc, format!("assigns a {} value to `{}` of type {}", ty_str(vt), sig.name, ty_str(sig.ty)));
            }
        }
    }

    for r in &m.regs {
        let Some(q) = m.signals.get(r.q.0 as usize) else { continue };
        if let Some(nt) = check_ref(out, r.loc, &format!("the next value of register `{}`", q.name), r.next) {
            if nt != q.ty {
                err(
                    out,
                    r.loc,
                    format!("register `{}` of type {} has a next value of type {}", q.name, ty_str(q.ty), ty_str(nt)),
                );
            }
        }
        if let Some(en) = r.enable {
            if let Some(et) = check_ref(out, r.loc, &format!("the enable of register `{}`", q.name), en) {
                if et.width != 1 {
                    err(out, r.loc, format!("register `{}` has a {} enable, not one bit", q.name, ty_str(et)));
                }
            }
        }
        if let Some(p) = r.reset_name {
            match m.params.get(p.0 as usize) {
                Some(par) if par.width == q.ty.width && Some(par.value) == r.reset => {}
                Some(par) => err(
                    out,
                    r.loc,
                    format!("register `{}`: the reset name `{}` is {}'d{}, not its reset value", q.name, par.name, par.width, par.value),
                ),
                None => err(out, r.loc, format!("register `{}`: reset name #{} does not exist", q.name, p.0)),
            }
        }
        if let Some(v) = r.reset {
            if !fits(v, q.ty.width) {
                err(
                    out,
                    r.loc,
                    format!("register `{}`: reset value {v:#x} does not fit in {} bits", q.name, q.ty.width),
                );
            }
        }
    }

    for mem in &m.mems {
        let l = mem.loc;
        let n = &mem.name;
        if mem.width == 0 || mem.width > BitTy::MAX_WIDTH {
            err(out, l, format!("memory `{n}` has word width {}, outside 1..={}", mem.width, BitTy::MAX_WIDTH));
        }
        if mem.depth == 0 {
            err(out, l, format!("memory `{n}` has no words"));
        }
        let want_aw = (32 - (mem.depth.max(2) - 1).leading_zeros()).max(1);
        if mem.addr_width != want_aw {
            err(
                out,
                l,
                format!(
                    "memory `{n}` of depth {} must have a {want_aw}-bit address, not {}",
                    mem.depth, mem.addr_width
                ),
            );
        }
        let addr_ty = BitTy::u(mem.addr_width);
        for (k, w) in mem.writes.iter().enumerate() {
            if let Some(t) = check_ref(out, l, &format!("write port {k} of `{n}` (enable)"), w.enable) {
                if t.width != 1 {
                    err(out, l, format!("memory `{n}` write port {k}: the enable is {}, not one bit", ty_str(t)));
                }
            }
            if let Some(t) = check_ref(out, l, &format!("write port {k} of `{n}` (address)"), w.addr) {
                if t != addr_ty {
                    err(
                        out,
                        l,
                        format!("memory `{n}` write port {k}: the address is {}, not {}", ty_str(t), ty_str(addr_ty)),
                    );
                }
            }
            if let Some(t) = check_ref(out, l, &format!("write port {k} of `{n}` (data)"), w.data) {
                if t.width != mem.width {
                    err(
                        out,
                        l,
                        format!("memory `{n}` write port {k}: the data is {}, not {} bits", ty_str(t), mem.width),
                    );
                }
            }
            if let Some(st) = w.strobe {
                if let Some(t) = check_ref(out, l, &format!("write port {k} of `{n}` (strobe)"), st) {
                    if mem.width % 8 != 0 || t.width != mem.width / 8 {
                        err(
                            out,
                            l,
                            format!(
                                "memory `{n}` write port {k}: the byte-write enables are {} for {}-bit words (one bit per byte)",
                                ty_str(t),
                                mem.width
                            ),
                        );
                    }
                }
            }
        }
        for (k, r) in mem.reads.iter().enumerate() {
            if let Some(t) = check_ref(out, l, &format!("read port {k} of `{n}` (enable)"), r.enable) {
                if t.width != 1 {
                    err(out, l, format!("memory `{n}` read port {k}: the enable is {}, not one bit", ty_str(t)));
                }
            }
            if let Some(t) = check_ref(out, l, &format!("read port {k} of `{n}` (address)"), r.addr) {
                if t != addr_ty {
                    err(
                        out,
                        l,
                        format!("memory `{n}` read port {k}: the address is {}, not {}", ty_str(t), ty_str(addr_ty)),
                    );
                }
            }
            if let Some(sig) = m.signals.get(r.data.0 as usize) {
                if sig.ty.width != mem.width {
                    err(
                        out,
                        l,
                        format!(
                            "memory `{n}` read port {k}: `{}` is {}, not {} bits",
                            sig.name,
                            ty_str(sig.ty),
                            mem.width
                        ),
                    );
                }
            }
        }
        if let Some(init) = &mem.init {
            if init.len() > mem.depth as usize {
                err(out, l, format!("memory `{n}`: {} initial words for a depth of {}", init.len(), mem.depth));
            }
            if let Some((a, v)) = init.iter().enumerate().find(|(_, v)| !fits(**v, mem.width)) {
                err(out, l, format!("memory `{n}`: initial word {a} ({v:#x}) does not fit in {} bits", mem.width));
            }
        }
    }

    for inst in &m.instances {
        for (port, e) in &inst.inputs {
            check_ref(out, inst.loc, &format!("input `{port}` of instance `{}`", inst.name), *e);
        }
    }
}
