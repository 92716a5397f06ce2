//! Lowering DSL expression trees to the IR's expression arena.
//!
//! Shared subtrees (the same `Rc` node) become one IR node, and structurally
//! identical nodes are merged (hash-consing), so describing `a + b` twice
//! costs one adder. Reinterpretations that do not change the IR type (a moved
//! binary point) vanish. The traversal is iterative: deep expressions do not
//! overflow the stack.

use crate::error::Diagnostic;
use crate::ir::{BitTy, Expr, ExprId, Op, Param, ParamId, SrcLoc};
use crate::value::{NodeKind, Prim, Val};
use std::collections::HashMap;

pub(crate) struct Lowerer {
    uid: u64,
    module: String,
    exprs: Vec<Expr>,
    by_ptr: HashMap<*const crate::value::Node, ExprId>,
    by_shape: HashMap<(Op, BitTy), ExprId>,
    errors: Vec<Diagnostic>,
    params: Vec<Param>,
    // keep the nodes alive so pointer keys stay unique
    keep: Vec<Val>,
}

impl Lowerer {
    pub fn new(uid: u64, module: &str) -> Lowerer {
        Lowerer {
            uid,
            module: module.to_string(),
            exprs: vec![],
            by_ptr: HashMap::new(),
            by_shape: HashMap::new(),
            errors: vec![],
            params: vec![],
            keep: vec![],
        }
    }

    pub fn into_parts(self) -> (Vec<Expr>, Vec<Param>, Vec<Diagnostic>) {
        (self.exprs, self.params, self.errors)
    }

    /// The named constant `name`: the same name always means the same width
    /// and value in one module.
    fn param(&mut self, name: &str, width: u32, value: u128, loc: SrcLoc) -> ParamId {
        if let Some(i) = self.params.iter().position(|p| p.name == name) {
            let p = &self.params[i];
            if p.width != width || p.value != value {
                let d = Diagnostic::new(
                    &self.module,
                    loc,
                    format!(
                        "named constant `{name}` is used as {width}'d{value} here but as {}'d{} elsewhere",
                        p.width, p.value
                    ),
                )
                .note(p.loc, "first used here");
                self.errors.push(d);
            }
            return ParamId(i as u32);
        }
        self.params.push(Param { name: name.to_string(), width, value, loc });
        ParamId(self.params.len() as u32 - 1)
    }

    fn intern(&mut self, op: Op, ty: BitTy, loc: SrcLoc) -> ExprId {
        if let Some(&id) = self.by_shape.get(&(op.clone(), ty)) {
            return id;
        }
        let id = ExprId(self.exprs.len() as u32);
        self.exprs.push(Expr { op: op.clone(), ty, loc });
        self.by_shape.insert((op, ty), id);
        id
    }

    /// Lower a named constant to its parameter (none if `v` is not one).
    pub fn lower_param(&mut self, v: &Val) -> Option<ParamId> {
        let id = self.lower(v);
        match self.exprs[id.0 as usize].op {
            Op::Param(p) => Some(p),
            _ => None,
        }
    }

    /// Lower one tree; returns its root.
    pub fn lower(&mut self, root: &Val) -> ExprId {
        // explicit post-order stack: (node, children pushed?)
        let mut stack: Vec<(Val, bool)> = vec![(root.clone(), false)];
        while let Some((v, expanded)) = stack.pop() {
            let key = std::rc::Rc::as_ptr(&v.0);
            if self.by_ptr.contains_key(&key) {
                continue;
            }
            if !expanded {
                stack.push((v.clone(), true));
                if let NodeKind::Op(_, args) = &v.0.kind {
                    for a in args.iter().rev() {
                        if !self.by_ptr.contains_key(&std::rc::Rc::as_ptr(&a.0)) {
                            stack.push((a.clone(), false));
                        }
                    }
                }
                continue;
            }
            let id = self.lower_node(&v);
            self.by_ptr.insert(key, id);
            self.keep.push(v);
        }
        self.by_ptr[&std::rc::Rc::as_ptr(&root.0)]
    }

    fn lower_node(&mut self, v: &Val) -> ExprId {
        let n = &v.0;
        let ty = BitTy { width: n.ty.width, signed: n.ty.signed };
        let arg = |l: &Lowerer, i: usize| -> ExprId {
            match &n.kind {
                NodeKind::Op(_, args) => l.by_ptr[&std::rc::Rc::as_ptr(&args[i].0)],
                _ => unreachable!("only operators have operands"),
            }
        };
        match &n.kind {
            NodeKind::Const(c) => self.intern(Op::Const(*c), ty, n.loc),
            NodeKind::Named { name, value } => {
                let p = self.param(name, ty.width, *value, n.loc);
                self.intern(Op::Param(p), BitTy::u(ty.width), n.loc)
            }
            NodeKind::Sig { module, id } => {
                if *module != self.uid {
                    self.errors.push(Diagnostic::new(
                        &self.module,
                        n.loc,
                        "this value reads a signal of another module (connect it through a port)",
                    ));
                }
                self.intern(Op::Sig(*id), ty, n.loc)
            }
            NodeKind::Poison(msg) => {
                self.errors.push(Diagnostic::new(&self.module, n.loc, msg.clone()));
                self.intern(Op::Const(0), ty, n.loc)
            }
            NodeKind::Op(p, args) => {
                let a = |i| arg(self, i);
                let op = match p {
                    Prim::Not => Op::Not(a(0)),
                    Prim::Neg => Op::Neg(a(0)),
                    Prim::Add => Op::Add(a(0), a(1)),
                    Prim::Sub => Op::Sub(a(0), a(1)),
                    Prim::Mul => Op::Mul(a(0), a(1)),
                    Prim::And => Op::And(a(0), a(1)),
                    Prim::Or => Op::Or(a(0), a(1)),
                    Prim::Xor => Op::Xor(a(0), a(1)),
                    Prim::Cmp(c) => Op::Cmp(*c, a(0), a(1)),
                    Prim::Reduce(r) => Op::Reduce(*r, a(0)),
                    Prim::Slice(lo) => Op::Slice(a(0), *lo),
                    Prim::Concat => Op::Concat((0..args.len()).map(a).collect()),
                    Prim::Ext => Op::Ext(a(0)),
                    Prim::Cast => {
                        let x = a(0);
                        if self.exprs[x.0 as usize].ty == ty {
                            return x;
                        }
                        Op::Cast(x)
                    }
                    Prim::Mux => Op::Mux(a(0), a(1), a(2)),
                };
                self.intern(op, ty, n.loc)
            }
        }
    }
}
