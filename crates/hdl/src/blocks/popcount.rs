//! A pipelined population count: the number of ones of a value of any
//! width, as Piat et al. 2018 build the Hamming distance (section 6.3):
//! the input is cut into chunks of at most 6 bits, whose counts are
//! 6-input functions (three LUT6 per chunk on a 7-series device, one per
//! output bit), registered; then a pipelined [`adder_tree`] of the chunk
//! counts, `levels_per_stage` adder levels per register stage.
//!
//! Guarantee: the result is exactly `count_ones` of the input, of
//! `bits(width)` bits (no truncation: `width` ones fit), [`latency`] stages
//! after the input, advancing with the pipeline's enable.

use super::adder_tree::{adder_tree, stages};
use super::pipe::{Pipe, Staged};
use crate::module::ModuleBuilder;
use crate::value::Val;
use crate::{Overflow, Round, Ty};

/// Bits per chunk: a chunk's count is a function of 6 inputs (one LUT6 per
/// output bit).
pub const CHUNK: u32 = 6;

/// The chunks of a `width`-bit value: `ceil(width / 6)`.
pub fn chunks(width: u32) -> u32 {
    width.div_ceil(CHUNK)
}

/// Register stages of [`popcount`] on `width` bits: one for the chunk
/// counts, then the adder tree's.
pub fn latency(width: u32, levels_per_stage: u32) -> u32 {
    1 + stages(chunks(width) as usize, levels_per_stage)
}

/// The number of ones of `x` (at stage `x.stage`), named `<name>_*`, at
/// stage `x.stage + latency(width, levels_per_stage)`.
#[track_caller]
pub fn popcount(m: &mut ModuleBuilder, p: &mut Pipe, name: &str, x: &Staged, levels_per_stage: u32) -> Staged {
    let w = x.v.width();
    let mut counts = vec![];
    for c in 0..chunks(w) {
        let lo = c * CHUNK;
        let n = CHUNK.min(w - lo);
        // the sum of n single bits; the adders widen past what n ones
        // need, so the named narrowing to bits(n) cannot wrap (n <= 6)
        let mut level: Vec<Val> = (0..n).map(|b| x.v.bit(lo + b)).collect();
        while level.len() > 1 {
            level = level.chunks(2).map(|p| if p.len() == 2 { &p[0] + &p[1] } else { p[0].clone() }).collect();
        }
        let s = level.pop().expect("a chunk has a bit").quantize(Ty::u(bits_for(n)), Round::Floor, Overflow::Wrap);
        let count = m.name(&format!("{name}_chunk{c}"), &s);
        counts.push(p.reg(m, &format!("{name}_count{c}"), &Staged { v: count, stage: x.stage }));
    }
    let sum = adder_tree(m, p, &format!("{name}_tree"), &counts, levels_per_stage);
    // the tree widens by one bit per level; the count of w bits is at most
    // w, so the named narrowing to bits(w) cannot wrap
    let want = bits_for(w);
    let v = if sum.v.width() >= want {
        sum.v.quantize(Ty::u(want), Round::Floor, Overflow::Wrap)
    } else {
        sum.v.extend(Ty::u(want))
    };
    Staged { v, stage: sum.stage }
}

/// Bits to hold the values `0 ..= n`.
fn bits_for(n: u32) -> u32 {
    (32 - n.leading_zeros()).max(1)
}
