//! Conditional next values: `when` / `elsewhen` / `otherwise` and `switch`
//! with cases, in the style of Chisel and Amaranth, lowered to the muxes and
//! registers of the IR (so every back end gets them from one description).
//!
//! ```
//! use slamhdl_hdl::{ModuleBuilder, Ty, Val};
//! let mut m = ModuleBuilder::new("ctl");
//! let go = m.input("go", Ty::bit());
//! let mode = m.input("mode", Ty::u(2));
//! let count = m.reg("count", Ty::u(8), Some(0));
//! let y = m.wire_default("y", Ty::u(4), &Val::uint(4, 0));
//! m.when(&go, |m| {
//!     let inc = (&count.q() + &Val::uint(1, 1)).bits(0, 8);
//!     m.set(&count, &inc);
//! });
//! m.switch(&mode)
//!     .case(0, |m| m.set(&y, &Val::uint(4, 1)))
//!     .case(2, |m| m.set(&y, &Val::uint(4, 9)));
//! m.output_val("y_out", &y.v());
//! m.output_val("count_q", &count.q());
//! m.finish().unwrap();
//! ```
//!
//! # Semantics
//!
//! * [`ModuleBuilder::set`] gives a register its next value, or a wire (or
//!   output) its value, under the conditions of the `when`s and `case`s
//!   around it. In program order, **the last `set` that applies wins**.
//! * A **register** not set on a path keeps its value (its next value there
//!   is its current one; an enable and the reset apply on top, as for any
//!   register).
//! * A **wire** not set on a path takes its default
//!   ([`ModuleBuilder::wire_default`]); a wire without a default must be set
//!   on every path, otherwise elaboration fails with an error at the line of
//!   the `when` or `switch` (or branch) that leaves a path without a value,
//!   so there is never a latch nor an undriven bit.
//! * `when(c)` / `elsewhen(c)` are tried in order; `otherwise` catches the
//!   rest. `switch(v)` compares `v`'s raw bits with each case value (a case
//!   given twice is an error); `default` catches the values no case names,
//!   and cases naming every value of `v` need no default.
//! * A signal is driven either by `set` or by `assign` / `set_next`, not
//!   both (an error).
//!
//! Each `set` value is fitted to the target's type exactly, as
//! [`ModuleBuilder::assign`] does (a value that would lose range or
//! precision is an error at the `set` line). The muxes are nested as the
//! conditions are: an `if`/`else if` chain per `when` or `switch`.

use crate::error::Diagnostic;
use crate::ir::{SignalId, SignalKind, SrcLoc};
use crate::module::{ModuleBuilder, Reg, Sig};
use crate::ty::Ty;
use crate::procedural::{Branch, If, Stmt};
use crate::value::{mask, mux_at, reinterpret, Val};

/// Something [`ModuleBuilder::set`] can drive: a wire or output ([`Sig`]) or
/// a register ([`Reg`]).
pub trait Target {
    /// The signal.
    fn target_sig(&self) -> &Sig;
}

impl Target for Sig {
    fn target_sig(&self) -> &Sig {
        self
    }
}

impl Target for Reg {
    fn target_sig(&self) -> &Sig {
        self.sig()
    }
}

/// The rest of a `when` chain (see [`ModuleBuilder::when`]).
pub struct When<'a> {
    m: &'a mut ModuleBuilder,
}

/// The cases of a `switch` (see [`ModuleBuilder::switch`]).
pub struct Switch<'a> {
    m: &'a mut ModuleBuilder,
}

impl ModuleBuilder {
    fn branch_body(&mut self, f: impl FnOnce(&mut ModuleBuilder)) -> Vec<Stmt> {
        self.proc.open.push(Vec::new());
        f(self);
        self.proc.open.pop().expect("the block pushed above")
    }

    fn condition(&mut self, cond: &Val, what: &str, loc: SrcLoc) -> Val {
        if cond.width() != 1 {
            let msg = format!("the condition of {what} is a {}, must be one bit", cond.ty());
            self.errors.push(Diagnostic::new(&self.name, loc, msg).note(cond.loc(), "the condition was built here"));
            return Val::mk(crate::value::NodeKind::Const(0), Ty::bit(), loc);
        }
        reinterpret(cond, Ty::bit(), loc)
    }

    /// Run `body` under the condition `cond` (one bit): the `set`s in it
    /// apply when `cond` is 1. Continue with [`When::elsewhen`] and
    /// [`When::otherwise`]. See the [module doc](crate::control).
    #[track_caller]
    pub fn when(&mut self, cond: &Val, body: impl FnOnce(&mut ModuleBuilder)) -> When<'_> {
        let loc = SrcLoc::caller();
        let c = self.condition(cond, "when", loc);
        let body = self.branch_body(body);
        self.proc.current().push(Stmt::If(If {
            what: "when",
            branches: vec![Branch { cond: Some(c), body, loc }],
            complete: false,
            loc,
            sel: None,
            cases: vec![],
        }));
        When { m: self }
    }

    /// A `switch` on the raw bits of `sel`: add cases with [`Switch::case`]
    /// and [`Switch::default`]. See the [module doc](crate::control).
    #[track_caller]
    pub fn switch(&mut self, sel: &Val) -> Switch<'_> {
        let loc = SrcLoc::caller();
        let s = reinterpret(sel, Ty::u(sel.width()), loc);
        self.proc.current().push(Stmt::If(If {
            what: "switch",
            branches: vec![],
            complete: false,
            loc,
            sel: Some(s),
            cases: vec![],
        }));
        Switch { m: self }
    }

    /// Drive `target` (a register's next value, or a wire's or output's
    /// value) with `value` under the enclosing conditions; the last `set`
    /// that applies wins. See the [module doc](crate::control).
    #[track_caller]
    pub fn set(&mut self, target: &impl Target, value: &Val) {
        let loc = SrcLoc::caller();
        let sig = target.target_sig().clone();
        if sig.module != self.uid {
            self.errors.push(Diagnostic::new(&self.name, loc, format!("signal `{}` belongs to another module", sig.name())));
            return;
        }
        let kind = self.signals[sig.id.0 as usize].kind;
        if !matches!(kind, SignalKind::Wire | SignalKind::Reg) {
            let msg = format!("`{}` is a {kind:?} and cannot be set", sig.name());
            self.errors.push(Diagnostic::new(&self.name, loc, msg));
            return;
        }
        let Some(v) = self.fit_value(sig.ty(), value, sig.name(), loc) else { return };
        if !self.proc.targets.iter().any(|(t, _)| *t == sig.id) {
            self.proc.targets.push((sig.id, loc));
        }
        self.proc.current().push(Stmt::Set { target: sig.id, value: v });
    }

    /// A wire of type `ty` whose value is `default` wherever no
    /// [`ModuleBuilder::set`] applies.
    #[track_caller]
    pub fn wire_default(&mut self, name: &str, ty: Ty, default: &Val) -> Sig {
        let loc = SrcLoc::caller();
        let s = self.wire_at(name, ty, loc);
        if let Some(v) = self.fit_value(ty, default, name, loc) {
            self.proc.defaults.insert(s.id, v);
            if !self.proc.targets.iter().any(|(t, _)| *t == s.id) {
                self.proc.targets.push((s.id, loc));
            }
        }
        s
    }

    /// Lower the procedural statements: wires get assignments, registers
    /// their next values. Called by `finish`.
    pub(crate) fn lower_procedural(&mut self) {
        if !self.proc.open.is_empty() {
            unreachable!("blocks are closed by the closures that open them");
        }
        let proc = std::mem::take(&mut self.proc);
        for (t, first) in &proc.targets {
            let decl = &self.signals[t.0 as usize];
            let name = decl.name.clone();
            let decl_loc = decl.loc;
            let is_reg = decl.kind == SignalKind::Reg;
            let start: Cur = if is_reg {
                let ty = decl.ty;
                Ok(Val::mk(crate::value::NodeKind::Sig { module: self.uid, id: *t }, ty, decl_loc))
            } else if let Some(d) = proc.defaults.get(t) {
                Ok(d.clone())
            } else {
                Err((decl_loc, format!("wire `{name}` has no default and is never set")))
            };
            let v = eval(&proc.root, *t, &name, start);
            match v {
                Ok(v) => {
                    if is_reg {
                        let r = self.regs.iter_mut().find(|r| r.q == *t).expect("a Reg signal has a register");
                        if r.next.is_some() {
                            let d = Diagnostic::new(
                                &self.name,
                                *first,
                                format!("register `{name}` is given its next value both by set() and by set_next()"),
                            );
                            self.errors.push(d);
                        } else {
                            r.next = Some(v);
                        }
                    } else if let Some((_, _, l)) = self.assigns.iter().find(|(s, _, _)| s == t) {
                        let d = Diagnostic::new(&self.name, *first, format!("wire `{name}` is driven both by set() and by assign()"))
                            .note(*l, "the assign() is here");
                        self.errors.push(d);
                    } else {
                        self.assigns.push((*t, v, *first));
                    }
                }
                Err((loc, msg)) => {
                    let d = Diagnostic::new(&self.name, loc, msg)
                        .note(decl_loc, format!("`{name}` is declared here; give it a default with wire_default() or set it on every path"));
                    self.errors.push(d);
                }
            }
        }
    }
}

/// The value of a target so far, or why it has none on some path.
type Cur = Result<Val, (SrcLoc, String)>;

fn assigns(stmts: &[Stmt], t: SignalId) -> bool {
    stmts.iter().any(|s| match s {
        Stmt::Set { target, .. } => *target == t,
        Stmt::If(i) => i.branches.iter().any(|b| assigns(&b.body, t)),
    })
}

fn eval(stmts: &[Stmt], t: SignalId, name: &str, mut cur: Cur) -> Cur {
    for s in stmts {
        match s {
            Stmt::Set { target, value } if *target == t => cur = Ok(value.clone()),
            Stmt::Set { .. } => {}
            Stmt::If(i) => {
                if !i.branches.iter().any(|b| assigns(&b.body, t)) {
                    continue;
                }
                let results: Vec<Cur> = i
                    .branches
                    .iter()
                    .map(|b| {
                        let r = eval(&b.body, t, name, cur.clone());
                        match (&r, &cur) {
                            (Err(e), Err(c)) if e == c => Err((
                                b.loc,
                                format!("`{name}` is not set in this branch of the {} and has no default", i.what),
                            )),
                            _ => r,
                        }
                    })
                    .collect();
                let n = i.branches.len();
                let (mut acc, chained) = if i.complete {
                    (results[n - 1].clone(), n - 1)
                } else {
                    let fall = match &cur {
                        Ok(v) => Ok(v.clone()),
                        Err(_) => Err((
                            i.loc,
                            format!(
                                "`{name}` has no default and is not set when no branch of this {} is taken (add {})",
                                i.what,
                                if i.what == "when" { "otherwise" } else { "default" }
                            ),
                        )),
                    };
                    (fall, n)
                };
                for k in (0..chained).rev() {
                    acc = match (&results[k], acc) {
                        (Ok(a), Ok(b)) => {
                            let c = i.branches[k].cond.as_ref().expect("only the last branch has no condition");
                            Ok(mux_at(c, a, &b, i.branches[k].loc))
                        }
                        (Err(e), _) => Err(e.clone()),
                        (Ok(_), Err(e)) => Err(e),
                    };
                }
                cur = acc;
            }
        }
    }
    cur
}

impl<'a> When<'a> {
    /// The next condition of the chain, tried when the earlier ones are 0.
    #[track_caller]
    pub fn elsewhen(self, cond: &Val, body: impl FnOnce(&mut ModuleBuilder)) -> When<'a> {
        let loc = SrcLoc::caller();
        let m = self.m;
        let c = m.condition(cond, "elsewhen", loc);
        let body = m.branch_body(body);
        m.proc.last_if().branches.push(Branch { cond: Some(c), body, loc });
        When { m }
    }

    /// The branch taken when no condition of the chain is 1.
    #[track_caller]
    pub fn otherwise(self, body: impl FnOnce(&mut ModuleBuilder)) {
        let loc = SrcLoc::caller();
        let m = self.m;
        let body = m.branch_body(body);
        let i = m.proc.last_if();
        i.branches.push(Branch { cond: None, body, loc });
        i.complete = true;
    }
}

impl<'a> Switch<'a> {
    /// The branch taken when the selector's raw bits equal `value`.
    #[track_caller]
    pub fn case(self, value: u128, body: impl FnOnce(&mut ModuleBuilder)) -> Switch<'a> {
        let loc = SrcLoc::caller();
        let m = self.m;
        let sel = m.proc.last_if().sel.clone().expect("a switch has a selector");
        let w = sel.width();
        if value & !mask(w) != 0 {
            m.errors.push(Diagnostic::new(&m.name, loc, format!("case {value} does not fit the {w}-bit selector of this switch")));
            return Switch { m };
        }
        let c = Val::mk(crate::value::NodeKind::Const(value), Ty::u(w), loc);
        Switch { m }.case_at(c, value, body, loc)
    }

    /// The branch taken when the selector equals the constant `value` (for
    /// instance a [`Val::named`] constant, which the Verilog then compares
    /// by name); its width must be the selector's.
    #[track_caller]
    pub fn case_val(self, value: &Val, body: impl FnOnce(&mut ModuleBuilder)) -> Switch<'a> {
        let loc = SrcLoc::caller();
        let m = self.m;
        let sel = m.proc.last_if().sel.clone().expect("a switch has a selector");
        let Some(raw) = value.as_const() else {
            m.errors.push(Diagnostic::new(&m.name, loc, "a case value must be a constant"));
            return Switch { m };
        };
        if value.width() != sel.width() {
            let msg = format!("case value {} has {} bits, the selector {}", raw, value.width(), sel.width());
            m.errors.push(Diagnostic::new(&m.name, loc, msg));
            return Switch { m };
        }
        let c = reinterpret(value, Ty::u(sel.width()), loc);
        Switch { m }.case_at(c, raw, body, loc)
    }

    fn case_at(self, c: Val, raw: u128, body: impl FnOnce(&mut ModuleBuilder), loc: SrcLoc) -> Switch<'a> {
        let m = self.m;
        let i = m.proc.last_if();
        if i.complete && i.branches.last().is_some_and(|b| b.cond.is_none()) {
            m.errors.push(Diagnostic::new(&m.name, loc, "a case after the default of a switch"));
            return Switch { m };
        }
        if i.cases.contains(&raw) {
            m.errors.push(Diagnostic::new(&m.name, loc, format!("case {raw} is given twice in this switch")));
            return Switch { m };
        }
        let sel = i.sel.clone().expect("a switch has a selector");
        let body = m.branch_body(body);
        let cond = sel.equals(&c);
        let i = m.proc.last_if();
        i.cases.push(raw);
        i.branches.push(Branch { cond: Some(cond), body, loc });
        let w = sel.width();
        if w < 64 && i.cases.len() as u128 == 1u128 << w {
            // every value has a case: the last one is taken when no other is
            i.complete = true;
        }
        Switch { m }
    }

    /// The branch taken when no case matches.
    #[track_caller]
    pub fn default(self, body: impl FnOnce(&mut ModuleBuilder)) {
        let loc = SrcLoc::caller();
        let m = self.m;
        if m.proc.last_if().complete {
            m.errors.push(Diagnostic::new(&m.name, loc, "the cases of this switch name every value: its default is never taken"));
            return;
        }
        let body = m.branch_body(body);
        let i = m.proc.last_if();
        i.branches.push(Branch { cond: None, body, loc });
        i.complete = true;
    }
}
