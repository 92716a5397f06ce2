//! A pipelined adder tree: the sum of many values, exact (every level widens
//! by one bit), with a register after every `levels_per_stage` levels of
//! two-input adders.

use super::pipe::{Pipe, Staged};
use crate::module::ModuleBuilder;

/// Number of register stages of a tree over `n` inputs.
pub fn stages(n: usize, levels_per_stage: u32) -> u32 {
    let levels = if n <= 1 { 0 } else { usize::BITS - (n - 1).leading_zeros() };
    levels.div_ceil(levels_per_stage.max(1))
}

/// Sum of `inputs` (all at the same stage), named `<name>_l<level>_<i>`.
/// The result is [`stages`] stages after the inputs.
#[track_caller]
pub fn adder_tree(m: &mut ModuleBuilder, p: &mut Pipe, name: &str, inputs: &[Staged], levels_per_stage: u32) -> Staged {
    if inputs.is_empty() {
        m.error("adder tree of no inputs");
        return Staged { v: crate::value::Val::uint(1, 0), stage: 0 };
    }
    let stage0 = inputs.iter().map(|x| x.stage).max().unwrap_or(0);
    let mut level: Vec<Staged> =
        inputs.iter().enumerate().map(|(i, x)| p.delay_to(m, &format!("{name}_in{i}"), x, stage0)).collect();
    let mut depth = 0;
    while level.len() > 1 {
        depth += 1;
        let mut next = vec![];
        for (i, pair) in level.chunks(2).enumerate() {
            let s = if pair.len() == 2 { &pair[0].v + &pair[1].v } else { pair[0].v.clone() };
            let st = Staged { v: s, stage: pair[0].stage };
            next.push(if depth % levels_per_stage.max(1) == 0 {
                p.reg(m, &format!("{name}_l{depth}_{i}"), &st)
            } else {
                st
            });
        }
        level = next;
    }
    let out = level.pop().expect("one value remains");
    // a final partial group of levels is registered too
    let want = stage0 + stages(inputs.len(), levels_per_stage);
    if out.stage < want {
        p.reg(m, &format!("{name}_sum"), &out)
    } else {
        out
    }
}
