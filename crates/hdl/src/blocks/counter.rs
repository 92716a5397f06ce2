//! A counter: `0, 1, ..., max, 0, 1, ...`, with an enable, a synchronous
//! clear and a load, and flags for the last value and for the wrap.
//!
//! # Guarantee
//!
//! The count is a register named after the counter, `width` bits wide
//! (`max(1, ceil(log2(max + 1)))` unless a larger width is asked for), reset
//! to 0. On every clock edge, in this priority:
//!
//! 1. `clear` is 1: the count becomes 0;
//! 2. `load` is 1: the count becomes the load value (an unsigned value that
//!    fits `width` bits, checked at elaboration);
//! 3. `enable` is 1 (or there is no enable): the count becomes 0 if
//!    `at_max`, else count + 1;
//! 4. otherwise it keeps its value.
//!
//! `at_max` is `count >= max` (`count == max` unless a value above `max` was
//! loaded, in which case the next increment wraps to 0 as well), and `wrap`
//! is 1 exactly in the cycles whose clock edge wraps the count to 0 by
//! incrementing (`at_max`, enabled, neither clear nor load). The count never
//! leaves `0 ..= max` unless a larger value is loaded. Described with
//! [`ModuleBuilder::when`], so every back end implements it from one
//! description.

use crate::module::ModuleBuilder;
use crate::ty::Ty;
use crate::value::Val;

/// The outputs of a counter.
#[derive(Clone, Debug)]
pub struct Counter {
    /// The count (the register's value), unsigned.
    pub count: Val,
    /// One bit: `count >= max`.
    pub at_max: Val,
    /// One bit: this cycle's edge wraps the count to 0 by incrementing.
    pub wrap: Val,
    /// Width of the count.
    pub width: u32,
}

/// What a counter is built from (see [`counter`]).
#[derive(Clone, Debug)]
pub struct CounterBuilder {
    name: String,
    max: u128,
    width: Option<u32>,
    enable: Option<Val>,
    clear: Option<Val>,
    load: Option<(Val, Val)>,
}

/// A counter named `name` that counts `0 ..= max` and wraps (see the
/// [module doc](self)); add inputs with the builder's methods, then
/// [`CounterBuilder::build`] it.
pub fn counter(name: &str, max: u128) -> CounterBuilder {
    CounterBuilder { name: name.to_string(), max, width: None, enable: None, clear: None, load: None }
}

impl CounterBuilder {
    /// Make the count `width` bits wide (at least the bits `max` needs).
    pub fn width(mut self, width: u32) -> Self {
        self.width = Some(width);
        self
    }
    /// Count only when `enable` (one bit) is 1.
    pub fn enable(mut self, enable: &Val) -> Self {
        self.enable = Some(enable.clone());
        self
    }
    /// Clear to 0 when `clear` (one bit) is 1 (before load and enable).
    pub fn clear(mut self, clear: &Val) -> Self {
        self.clear = Some(clear.clone());
        self
    }
    /// Load `value` when `load` (one bit) is 1 (after clear, before enable).
    pub fn load(mut self, load: &Val, value: &Val) -> Self {
        self.load = Some((load.clone(), value.clone()));
        self
    }

    /// Build the counter in `m`. Errors (a width too small for `max`, a
    /// control input that is not one bit, a load value that does not fit)
    /// are reported at the caller's line.
    #[track_caller]
    pub fn build(self, m: &mut ModuleBuilder) -> Counter {
        let need = crate::bitops::bits_for(self.max);
        let width = self.width.unwrap_or(need);
        if width < need || width > crate::ty::MAX_WIDTH {
            m.error(format!("counter `{}` counts to {} and needs {need}..={} bits, not {width}", self.name, self.max, crate::ty::MAX_WIDTH));
        }
        let width = width.clamp(need, crate::ty::MAX_WIDTH);
        let ty = Ty::u(width);
        let name = self.name.clone();
        let loc = crate::ir::SrcLoc::caller();
        let mut bit = |what: &str, v: Option<Val>| -> Option<Val> {
            let v = v?;
            if v.width() != 1 {
                let msg = format!("the {what} of counter `{name}` is a {}, must be one bit", v.ty());
                m.errors.push(crate::error::Diagnostic::new(&m.name, loc, msg));
                return Some(Val::bool(false));
            }
            Some(v)
        };
        let enable = bit("enable", self.enable.clone());
        let clear = bit("clear", self.clear.clone());
        let load = match self.load.clone() {
            Some((c, v)) => bit("load", Some(c)).map(|c| (c, v)),
            None => None,
        };
        let self_ = CounterBuilder { enable, clear, load, ..self };
        let load_value = match &self_.load {
            Some((_, v)) if !ty.contains(&v.ty()) => {
                m.error(format!("the load value of counter `{}` is a {}, which does not fit its {ty}", self_.name, v.ty()));
                None
            }
            Some((c, v)) => Some((c.clone(), v.extend(ty))),
            None => None,
        };
        let r = m.reg(&self_.name, ty, Some(0));
        let count = r.q();
        let max = Val::uint(width, self_.max);
        let at_max = m.name(&format!("{}_at_max", self_.name), &count.ge(&max));
        let zero = Val::uint(width, 0);
        let inc = (&count + &Val::uint(1, 1)).bits(0, width);
        let step = crate::value::mux(&at_max, &zero, &inc);
        let one = Val::bool(true);
        let enable = self_.enable.clone().unwrap_or_else(|| one.clone());
        let not = |v: &Option<Val>| v.as_ref().map_or_else(|| one.clone(), |v| !v);
        let wrap_v = &(&enable & &at_max) & &(&not(&self_.clear) & &not(&load_value.as_ref().map(|l| l.0.clone())));
        // not a named wire: a counter whose wrap flag nobody reads leaves no
        // unused signal behind
        let wrap = wrap_v;
        // one `when` chain in the priority of the guarantee
        let mut conds: Vec<(Val, Val)> = vec![];
        if let Some(c) = &self_.clear {
            conds.push((c.clone(), zero.clone()));
        }
        if let Some((c, v)) = &load_value {
            conds.push((c.clone(), v.clone()));
        }
        match &self_.enable {
            Some(e) => conds.push((e.clone(), step.clone())),
            None => conds.push((one.clone(), step.clone())),
        }
        let last = conds.len() - 1;
        if self_.enable.is_none() && last == 0 {
            m.set(&r, &step);
        } else {
            let mut w = None;
            for (k, (c, v)) in conds.iter().enumerate() {
                if k == last && self_.enable.is_none() {
                    if let Some(wh) = w.take() {
                        crate::control::When::otherwise(wh, |m: &mut ModuleBuilder| m.set(&r, v));
                    }
                    break;
                }
                w = Some(match w.take() {
                    None => m.when(c, |m| m.set(&r, v)),
                    Some(wh) => wh.elsewhen(c, |m| m.set(&r, v)),
                });
            }
        }
        Counter { count, at_max, wrap, width }
    }
}
