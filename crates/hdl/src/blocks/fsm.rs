//! A finite-state machine with named states.
//!
//! # Guarantee
//!
//! The state is one register, `<name>_state`, of `max(1, ceil(log2(n)))`
//! bits for `n` states, reset (synchronously, like every register) to the
//! stated reset state. State `k` of the list is encoded as `k` and appears in
//! the Verilog as `localparam [w-1:0] <NAME>_<STATE> = w'dk;` (the machine's
//! and the state's names in capitals), which the state register is compared
//! against, loaded with and reset to, so the names survive into the RTL and
//! its reviews.
//!
//! On each clock edge the machine takes the first of the current state's
//! transitions (in the order they were added) whose condition is 1, and
//! otherwise stays. A state without transitions is final. When `n` is not a
//! power of two, the unused encodings (which reset never produces) lead back
//! to the reset state. The next-state logic is a [`ModuleBuilder::switch`]
//! over the state with one `when` chain per state.
//!
//! Elaboration errors, at the line that caused them: an empty or repeated
//! state name, an unknown reset state or transition state, a condition that
//! is not one bit, a transition that can never be taken (its condition is
//! the constant 0, or an earlier transition from the same state is
//! unconditional), a state that no path of transitions from the reset state
//! reaches, and a machine whose [`Fsm::finish`] is never called (its state
//! register would have no next value).

use crate::ir::SrcLoc;
use crate::module::{addr_bits, ModuleBuilder, Reg};
use crate::ty::Ty;
use crate::value::Val;

struct Transition {
    from: usize,
    cond: Val,
    to: usize,
    loc: SrcLoc,
}

/// A state machine under construction (see the [module doc](self)).
pub struct Fsm {
    name: String,
    states: Vec<String>,
    consts: Vec<Val>,
    reset: usize,
    reg: Reg,
    transitions: Vec<Transition>,
    loc: SrcLoc,
}

impl Fsm {
    /// A machine named `name` with `states` (encoded in this order) that
    /// resets to `reset`.
    #[track_caller]
    pub fn new(m: &mut ModuleBuilder, name: &str, states: &[&str], reset: &str) -> Fsm {
        let loc = SrcLoc::caller();
        if states.is_empty() {
            m.error(format!("state machine `{name}` has no states"));
        }
        for (i, s) in states.iter().enumerate() {
            if states[..i].contains(s) {
                m.error(format!("state machine `{name}` lists state `{s}` twice"));
            }
        }
        let reset_index = match states.iter().position(|s| *s == reset) {
            Some(i) => i,
            None => {
                m.error(format!("the reset state `{reset}` of state machine `{name}` is not one of its states"));
                0
            }
        };
        let n = states.len().max(1) as u32;
        let width = addr_bits(n);
        let consts: Vec<Val> = states
            .iter()
            .enumerate()
            .map(|(k, s)| Val::named(&format!("{}_{}", name.to_uppercase(), s.to_uppercase()), width, k as u128))
            .collect();
        // the localparams are declared in encoding order
        m.named.extend(consts.iter().cloned());
        let reg = m.reg(&format!("{name}_state"), Ty::u(width), Some(reset_index as i128));
        if let Some(c) = consts.get(reset_index) {
            m.set_reset_name(&reg, c);
        }
        Fsm {
            name: name.to_string(),
            states: states.iter().map(|s| s.to_string()).collect(),
            consts,
            reset: reset_index,
            reg,
            transitions: vec![],
            loc,
        }
    }

    /// The state register's value.
    #[track_caller]
    pub fn state(&self) -> Val {
        self.reg.q()
    }

    /// Width of the state register.
    pub fn width(&self) -> u32 {
        self.reg.ty().width
    }

    /// The encoding of `state` as a named constant (an error value if there
    /// is no such state).
    #[track_caller]
    pub fn code(&self, state: &str) -> Val {
        let loc = SrcLoc::caller();
        match self.states.iter().position(|s| s == state) {
            Some(k) => self.consts[k].clone(),
            None => crate::value::Val::poison(
                format!("state machine `{}` has no state `{state}`", self.name),
                Ty::u(self.width()),
                loc,
            ),
        }
    }

    /// One bit: the machine is in `state`.
    #[track_caller]
    pub fn is(&self, state: &str) -> Val {
        let c = self.code(state);
        self.reg.q().equals(&c)
    }

    fn index(&self, m: &mut ModuleBuilder, state: &str, loc: SrcLoc) -> Option<usize> {
        let i = self.states.iter().position(|s| s == state);
        if i.is_none() {
            m.errors.push(crate::error::Diagnostic::new(
                &m.name,
                loc,
                format!("state machine `{}` has no state `{state}`", self.name),
            ));
        }
        i
    }

    /// Go from `from` to `to` when `cond` (one bit) is 1 and no earlier
    /// transition from `from` is taken.
    #[track_caller]
    pub fn transition(&mut self, m: &mut ModuleBuilder, from: &str, cond: &Val, to: &str) {
        let loc = SrcLoc::caller();
        let (f, t) = (self.index(m, from, loc), self.index(m, to, loc));
        if cond.width() != 1 {
            m.errors.push(
                crate::error::Diagnostic::new(&m.name, loc, format!("the condition of a transition of `{}` is a {}, must be one bit", self.name, cond.ty()))
                    .note(cond.loc(), "the condition was built here"),
            );
            return;
        }
        if let (Some(from), Some(to)) = (f, t) {
            self.transitions.push(Transition { from, cond: cond.clone(), to, loc });
        }
    }

    /// Go from `from` to `to` unconditionally (when no earlier transition
    /// from `from` is taken).
    #[track_caller]
    pub fn goto(&mut self, m: &mut ModuleBuilder, from: &str, to: &str) {
        let loc = SrcLoc::caller();
        let one = Val::bool(true);
        let (f, t) = (self.index(m, from, loc), self.index(m, to, loc));
        if let (Some(from), Some(to)) = (f, t) {
            self.transitions.push(Transition { from, cond: one, to, loc });
        }
    }

    /// Check the transitions and build the next-state logic.
    #[track_caller]
    pub fn finish(self, m: &mut ModuleBuilder) {
        let n = self.states.len();
        if n == 0 {
            return;
        }
        // per state, the transitions that can be taken
        let mut per: Vec<Vec<&Transition>> = vec![vec![]; n];
        for t in &self.transitions {
            let earlier = per[t.from].iter().find(|e| e.cond.as_const() == Some(1));
            if let Some(e) = earlier {
                m.errors.push(
                    crate::error::Diagnostic::new(
                        &m.name,
                        t.loc,
                        format!(
                            "this transition of `{}` from `{}` is never taken: an earlier one from `{}` is unconditional",
                            self.name, self.states[t.from], self.states[t.from]
                        ),
                    )
                    .note(e.loc, "the unconditional transition"),
                );
                continue;
            }
            if t.cond.as_const() == Some(0) {
                m.errors.push(crate::error::Diagnostic::new(
                    &m.name,
                    t.loc,
                    format!("this transition of `{}` from `{}` is never taken: its condition is 0", self.name, self.states[t.from]),
                ));
                continue;
            }
            per[t.from].push(t);
        }
        // reachability from the reset state
        let mut seen = vec![false; n];
        let mut todo = vec![self.reset];
        seen[self.reset] = true;
        while let Some(s) = todo.pop() {
            for t in &per[s] {
                if !seen[t.to] {
                    seen[t.to] = true;
                    todo.push(t.to);
                }
            }
        }
        for (k, s) in self.states.iter().enumerate() {
            if !seen[k] {
                m.errors.push(
                    crate::error::Diagnostic::new(
                        &m.name,
                        self.loc,
                        format!(
                            "state `{s}` of state machine `{}` is unreachable: no transitions lead to it from the reset state `{}`",
                            self.name, self.states[self.reset]
                        ),
                    ),
                );
            }
        }
        // the next-state logic
        let reg = &self.reg;
        let mut sw = m.switch(&reg.q());
        for (k, ts) in per.iter().enumerate() {
            if ts.is_empty() {
                continue;
            }
            let consts = &self.consts;
            sw = sw.case_val(&consts[k], |m| {
                let mut w = None;
                for t in ts {
                    let to = &consts[t.to];
                    if t.cond.as_const() == Some(1) {
                        match w.take() {
                            None => m.set(reg, to),
                            Some(wh) => crate::control::When::otherwise(wh, |m: &mut ModuleBuilder| m.set(reg, to)),
                        }
                        break;
                    }
                    w = Some(match w.take() {
                        None => m.when(&t.cond, |m| m.set(reg, to)),
                        Some(wh) => wh.elsewhen(&t.cond, |m| m.set(reg, to)),
                    });
                }
            });
        }
        if !n.is_power_of_two() || n == 1 {
            let reset = &self.consts[self.reset];
            sw.default(|m| m.set(reg, reset));
        }
    }
}
