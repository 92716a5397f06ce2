//! Pipelines whose latency is part of the value.
//!
//! A [`Staged`] value knows the pipeline stage it belongs to. Registering it
//! ([`Pipe::reg`]) moves it one stage on; combining values of different stages
//! first delays the earlier ones ([`Pipe::align`]), with delay registers named
//! after the value, so parallel paths of unequal depth stay in step by
//! construction. The whole pipeline advances when its enable is 1, which is
//! how back-pressure stalls it without losing or duplicating data.

use crate::module::ModuleBuilder;
use crate::value::Val;
use std::collections::HashMap;

/// A value at a pipeline stage.
#[derive(Clone, Debug)]
pub struct Staged {
    /// The value.
    pub v: Val,
    /// Its stage (0 = pipeline input).
    pub stage: u32,
}

/// A pipeline with one enable.
pub struct Pipe {
    name: String,
    enable: Val,
    delays: HashMap<(usize, u32), Val>,
}

impl Pipe {
    /// A pipeline named `name` (a prefix of its register names) that advances
    /// when `enable` is 1.
    pub fn new(name: &str, enable: &Val) -> Pipe {
        Pipe { name: name.to_string(), enable: enable.clone(), delays: HashMap::new() }
    }

    /// The pipeline's enable.
    pub fn enable(&self) -> &Val {
        &self.enable
    }

    /// A value entering at `stage`.
    pub fn at(&self, v: &Val, stage: u32) -> Staged {
        Staged { v: v.clone(), stage }
    }

    /// Register `x` (no reset: datapath) as `<pipe>_<name>`, one stage later.
    #[track_caller]
    pub fn reg(&mut self, m: &mut ModuleBuilder, name: &str, x: &Staged) -> Staged {
        let n = format!("{}_{name}", self.name);
        let v = m.register(&n, &x.v, Some(&self.enable), None);
        Staged { v, stage: x.stage + 1 }
    }

    /// Register a control bit `x` with reset value `reset`, one stage later.
    #[track_caller]
    pub fn reg_reset(&mut self, m: &mut ModuleBuilder, name: &str, x: &Staged, reset: i128) -> Staged {
        let n = format!("{}_{name}", self.name);
        let v = m.register(&n, &x.v, Some(&self.enable), Some(reset));
        Staged { v, stage: x.stage + 1 }
    }

    /// `x` delayed to `stage` (>= its own) through delay registers, which are
    /// shared when the same value is delayed again.
    #[track_caller]
    pub fn delay_to(&mut self, m: &mut ModuleBuilder, name: &str, x: &Staged, stage: u32) -> Staged {
        if stage < x.stage {
            m.error(format!("value `{name}` of stage {} is needed at the earlier stage {stage}", x.stage));
            return x.clone();
        }
        let key = std::rc::Rc::as_ptr(&x.v.0) as usize;
        let mut cur = x.clone();
        while cur.stage < stage {
            let next_stage = cur.stage + 1;
            if let Some(v) = self.delays.get(&(key, next_stage)) {
                cur = Staged { v: v.clone(), stage: next_stage };
                continue;
            }
            let n = format!("{}_{name}_d{}", self.name, next_stage - x.stage);
            let v = m.register(&n, &cur.v, Some(&self.enable), None);
            self.delays.insert((key, next_stage), v.clone());
            cur = Staged { v, stage: next_stage };
        }
        cur
    }

    /// Bring several values to the latest of their stages.
    #[track_caller]
    pub fn align(&mut self, m: &mut ModuleBuilder, xs: &[(&str, &Staged)]) -> Vec<Staged> {
        let s = xs.iter().map(|(_, x)| x.stage).max().unwrap_or(0);
        xs.iter().map(|(n, x)| self.delay_to(m, n, x, s)).collect()
    }
}
