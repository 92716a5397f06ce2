//! The statements that [`crate::control`]'s `when` / `switch` record while a
//! module is built, lowered to muxes by `ModuleBuilder::finish`. A leaf
//! module: the builder holds them, and control.rs fills and lowers them.

use crate::ir::{SignalId, SrcLoc};
use crate::value::Val;
use std::collections::HashMap;

pub(crate) enum Stmt {
    Set { target: SignalId, value: Val },
    If(If),
}

pub(crate) struct Branch {
    /// `None` for `otherwise` / `default`.
    pub(crate) cond: Option<Val>,
    pub(crate) body: Vec<Stmt>,
    pub(crate) loc: SrcLoc,
}

pub(crate) struct If {
    pub(crate) what: &'static str,
    pub(crate) branches: Vec<Branch>,
    /// Some branch is always taken.
    pub(crate) complete: bool,
    pub(crate) loc: SrcLoc,
    /// For a switch: the selector and the case values so far.
    pub(crate) sel: Option<Val>,
    pub(crate) cases: Vec<u128>,
}

/// The procedural statements of a module under construction.
#[derive(Default)]
pub(crate) struct Procedural {
    pub(crate) root: Vec<Stmt>,
    pub(crate) open: Vec<Vec<Stmt>>,
    /// Driven signals in order of their first `set`, with that location.
    pub(crate) targets: Vec<(SignalId, SrcLoc)>,
    pub(crate) defaults: HashMap<SignalId, Val>,
}

impl Procedural {
    pub(crate) fn current(&mut self) -> &mut Vec<Stmt> {
        match self.open.last_mut() {
            Some(b) => b,
            None => &mut self.root,
        }
    }
    pub(crate) fn last_if(&mut self) -> &mut If {
        match self.current().last_mut() {
            Some(Stmt::If(i)) => i,
            _ => unreachable!("a When or Switch always follows its own statement"),
        }
    }
}

