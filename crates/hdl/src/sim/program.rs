//! The flat program: combinational instructions over a slot array, and the
//! sequential updates applied by a clock edge.
//!
//! Every slot holds the raw bits of one value of at most 128 bits, masked to
//! its width (bits at and above the width are zero), whatever its signedness;
//! a wider value takes `ceil(w / 128)` consecutive slots, and the nodes that
//! touch one are [`Instr::Wide`] operations (`sim/wide.rs`). An instruction
//! reads slots computed earlier in the program (or inputs, state and
//! constants, which no instruction writes) and writes one slot `d`, masking
//! with the precomputed `m` when the operation can carry bits out of the
//! width. Signed operations sign-extend an operand of width `w` by the
//! shift `sh = 128 - w`: `((x << sh) as i128) >> sh`.
//!
//! Operations that do not change bits (`Cast`, zero extension, extension to
//! the same width, a full-width `Slice`, a one-part `Concat`, `Sig`, wires,
//! ports across instance boundaries) produce no instruction: their node simply
//! uses the operand's slot.
//!
//! Every slot index in a program is checked against the slot array when the
//! simulator is built, which is what makes the unchecked indexing in [`run`]
//! sound.

use super::wide::{slots_of, WideBuf, WideInstr};

/// "No slot" (an absent enable or reset).
pub(crate) const NONE: u32 = u32::MAX;

/// One combinational instruction. `d` is the destination slot, `a`, `b`, `s`
/// operand slots, `m` the mask of the destination width.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Instr {
    /// `d = !a & m`
    Not { d: u32, a: u32, m: u128 },
    /// `d = -a & m`
    Neg { d: u32, a: u32, m: u128 },
    /// `d = (a + b) & m`
    Add { d: u32, a: u32, b: u32, m: u128 },
    /// `d = (a - b) & m`
    Sub { d: u32, a: u32, b: u32, m: u128 },
    /// Unsigned product: `d = (a * b) & m` (exact: `m` covers `wa + wb` bits).
    MulU { d: u32, a: u32, b: u32, m: u128 },
    /// Signed product of the operands sign-extended by shifts `sa`, `sb`.
    MulS { d: u32, a: u32, b: u32, sa: u8, sb: u8, m: u128 },
    /// `d = a & b`
    And { d: u32, a: u32, b: u32 },
    /// `d = a | b`
    Or { d: u32, a: u32, b: u32 },
    /// `d = a ^ b`
    Xor { d: u32, a: u32, b: u32 },
    /// `d = a == b`
    Eq { d: u32, a: u32, b: u32 },
    /// `d = a != b`
    Ne { d: u32, a: u32, b: u32 },
    /// Unsigned `d = a < b` (`Gt` swaps the operands).
    LtU { d: u32, a: u32, b: u32 },
    /// Unsigned `d = a <= b` (`Ge` swaps the operands).
    LeU { d: u32, a: u32, b: u32 },
    /// Signed `d = a < b`, operands sign-extended by `sh`.
    LtS { d: u32, a: u32, b: u32, sh: u32 },
    /// Signed `d = a <= b`, operands sign-extended by `sh`.
    LeS { d: u32, a: u32, b: u32, sh: u32 },
    /// `d = a == m` where `m` is the mask of the operand's width.
    RedAnd { d: u32, a: u32, m: u128 },
    /// `d = a != 0`
    RedOr { d: u32, a: u32 },
    /// `d = popcount(a) & 1`
    RedXor { d: u32, a: u32 },
    /// `d = (a >> lo) & m`
    Slice { d: u32, a: u32, lo: u32, m: u128 },
    /// `d = a` (first part of a concatenation).
    Copy { d: u32, a: u32 },
    /// `d = (d << sh) | a` (next part of a concatenation, `sh` = its width).
    Push { d: u32, a: u32, sh: u32 },
    /// Sign extension by `sh` then mask `m`.
    SExt { d: u32, a: u32, sh: u32, m: u128 },
    /// `d = if s != 0 { a } else { b }`
    Mux { d: u32, s: u32, a: u32, b: u32 },
    /// Operation `i` of the wide table (a node or an operand wider than 128
    /// bits, see [`super::wide`]).
    Wide { i: u32 },
}

impl Instr {
    /// Every slot the instruction reads or writes.
    pub(crate) fn slots(&self) -> Vec<u32> {
        use Instr::*;
        match *self {
            Not { d, a, .. } | Neg { d, a, .. } | RedAnd { d, a, .. } | RedOr { d, a } | RedXor { d, a } => vec![d, a],
            Slice { d, a, .. } | Copy { d, a } | Push { d, a, .. } | SExt { d, a, .. } => vec![d, a],
            Add { d, a, b, .. } | Sub { d, a, b, .. } | MulU { d, a, b, .. } | MulS { d, a, b, .. } => vec![d, a, b],
            And { d, a, b } | Or { d, a, b } | Xor { d, a, b } | Eq { d, a, b } | Ne { d, a, b } => vec![d, a, b],
            LtU { d, a, b } | LeU { d, a, b } | LtS { d, a, b, .. } | LeS { d, a, b, .. } => vec![d, a, b],
            Mux { d, s, a, b } => vec![d, s, a, b],
            Wide { .. } => vec![],
        }
    }
}

/// Sign-extends the low `128 - sh` bits of `x`.
#[inline(always)]
fn sext(x: u128, sh: u32) -> i128 {
    ((x << sh) as i128) >> sh
}

/// Runs the program over the slots once, in order.
///
/// # Safety contract
/// Every slot index of every instruction is `< s.len()`; the simulator checks
/// this once when it is built ([`validate`]).
/// `wide` is the table of [`Instr::Wide`], `buf` its limb buffers.
#[inline(never)]
pub(crate) fn run(prog: &[Instr], wide: &[WideInstr], s: &mut [u128], buf: &mut WideBuf) {
    macro_rules! r {
        ($i:expr) => {
            // SAFETY: `validate` checked every index of `prog` against `s`.
            unsafe { *s.get_unchecked($i as usize) }
        };
    }
    macro_rules! w {
        ($i:expr, $v:expr) => {{
            let v = $v;
            // SAFETY: as above.
            unsafe { *s.get_unchecked_mut($i as usize) = v }
        }};
    }
    for ins in prog {
        match *ins {
            Instr::Not { d, a, m } => w!(d, !r!(a) & m),
            Instr::Neg { d, a, m } => w!(d, r!(a).wrapping_neg() & m),
            Instr::Add { d, a, b, m } => w!(d, r!(a).wrapping_add(r!(b)) & m),
            Instr::Sub { d, a, b, m } => w!(d, r!(a).wrapping_sub(r!(b)) & m),
            Instr::MulU { d, a, b, m } => w!(d, r!(a).wrapping_mul(r!(b)) & m),
            Instr::MulS { d, a, b, sa, sb, m } => {
                w!(d, (sext(r!(a), sa as u32).wrapping_mul(sext(r!(b), sb as u32)) as u128) & m)
            }
            Instr::And { d, a, b } => w!(d, r!(a) & r!(b)),
            Instr::Or { d, a, b } => w!(d, r!(a) | r!(b)),
            Instr::Xor { d, a, b } => w!(d, r!(a) ^ r!(b)),
            Instr::Eq { d, a, b } => w!(d, (r!(a) == r!(b)) as u128),
            Instr::Ne { d, a, b } => w!(d, (r!(a) != r!(b)) as u128),
            Instr::LtU { d, a, b } => w!(d, (r!(a) < r!(b)) as u128),
            Instr::LeU { d, a, b } => w!(d, (r!(a) <= r!(b)) as u128),
            Instr::LtS { d, a, b, sh } => w!(d, (sext(r!(a), sh) < sext(r!(b), sh)) as u128),
            Instr::LeS { d, a, b, sh } => w!(d, (sext(r!(a), sh) <= sext(r!(b), sh)) as u128),
            Instr::RedAnd { d, a, m } => w!(d, (r!(a) == m) as u128),
            Instr::RedOr { d, a } => w!(d, (r!(a) != 0) as u128),
            Instr::RedXor { d, a } => w!(d, (r!(a).count_ones() & 1) as u128),
            Instr::Slice { d, a, lo, m } => w!(d, (r!(a) >> lo) & m),
            Instr::Copy { d, a } => w!(d, r!(a)),
            Instr::Push { d, a, sh } => w!(d, (r!(d) << sh) | r!(a)),
            Instr::SExt { d, a, sh, m } => w!(d, (sext(r!(a), sh) as u128) & m),
            Instr::Mux { d, s: sel, a, b } => w!(d, if r!(sel) != 0 { r!(a) } else { r!(b) }),
            Instr::Wide { i } => super::wide::exec(&wide[i as usize], s, buf),
        }
    }
}

/// The slots an instruction reads and the slots it writes (a [`Instr::Push`]
/// reads its destination too; a wide operation writes every slot of its
/// destination).
fn reads_writes(ins: &Instr, wide: &[WideInstr]) -> (Vec<u32>, Vec<u32>) {
    match *ins {
        Instr::Wide { i } => {
            let w = &wide[i as usize];
            let d: Vec<u32> = (0..slots_of(w.dw) as u32).map(|k| w.d + k).collect();
            let r = w.args.iter().flat_map(|&(a, aw)| (0..slots_of(aw) as u32).map(move |k| a + k)).collect();
            (r, d)
        }
        Instr::Push { d, a, .. } => (vec![d, a], vec![d]),
        _ => {
            let mut v = ins.slots();
            let d = v.remove(0);
            (v, vec![d])
        }
    }
}

/// The operation of an instruction, as a small number (the sort key of
/// [`schedule`]).
fn opcode(ins: &Instr) -> u8 {
    use Instr::*;
    match ins {
        Not { .. } => 0,
        Neg { .. } => 1,
        Add { .. } => 2,
        Sub { .. } => 3,
        MulU { .. } => 4,
        MulS { .. } => 5,
        And { .. } => 6,
        Or { .. } => 7,
        Xor { .. } => 8,
        Eq { .. } => 9,
        Ne { .. } => 10,
        LtU { .. } => 11,
        LeU { .. } => 12,
        LtS { .. } => 13,
        LeS { .. } => 14,
        RedAnd { .. } => 15,
        RedOr { .. } => 16,
        RedXor { .. } => 17,
        Slice { .. } => 18,
        Copy { .. } => 19,
        Push { .. } => 20,
        SExt { .. } => 21,
        Mux { .. } => 22,
        Wide { .. } => 23,
    }
}

/// Reorders a program (given in a dependency order) for speed, without
/// changing what it computes. An instruction must follow the last writer of
/// each slot it reads or writes and every reader of a slot it overwrites;
/// among the instructions whose predecessors have all been placed, the
/// scheduler keeps taking ones of the same operation as the last (in their
/// original order) and, when there is none, switches to the operation with
/// the most ready instructions. Runs of one operation make the dispatch in
/// [`run`] predictable: the interpreter's cost is mostly its mispredicted
/// jumps.
pub(crate) fn schedule(prog: Vec<Instr>, wide: &[WideInstr], nslots: usize) -> Vec<Instr> {
    const NO: usize = usize::MAX;
    const OPS: usize = 24;
    let n = prog.len();
    let mut last_write = vec![NO; nslots];
    let mut readers: Vec<Vec<usize>> = vec![Vec::new(); nslots];
    let mut succ: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut indeg = vec![0usize; n];
    for (k, ins) in prog.iter().enumerate() {
        let (r, w) = reads_writes(ins, wide);
        let mut pred: Vec<usize> = Vec::new();
        for &x in &r {
            pred.push(last_write[x as usize]);
        }
        for &x in &w {
            pred.push(last_write[x as usize]);
            pred.extend(readers[x as usize].iter().copied());
        }
        pred.retain(|&p| p != NO && p != k);
        pred.sort_unstable();
        pred.dedup();
        indeg[k] = pred.len();
        for p in pred {
            succ[p].push(k);
        }
        for &x in &r {
            readers[x as usize].push(k);
        }
        for &x in &w {
            last_write[x as usize] = k;
            readers[x as usize].clear();
        }
    }
    let mut ready: Vec<std::collections::VecDeque<usize>> = vec![Default::default(); OPS];
    for k in 0..n {
        if indeg[k] == 0 {
            ready[opcode(&prog[k]) as usize].push_back(k);
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut cur = 0;
    while order.len() < n {
        if ready[cur].is_empty() {
            cur = (0..OPS).max_by_key(|&o| (ready[o].len(), std::cmp::Reverse(o))).expect("operations");
            assert!(!ready[cur].is_empty(), "internal: the program has a dependency cycle");
        }
        let k = ready[cur].pop_front().expect("a ready instruction");
        order.push(k);
        for &t in &succ[k] {
            indeg[t] -= 1;
            if indeg[t] == 0 {
                ready[opcode(&prog[t]) as usize].push_back(t);
            }
        }
    }
    order.into_iter().map(|k| prog[k]).collect()
}

/// Checks that every slot index of `prog` is in range (see [`run`]).
pub(crate) fn validate(prog: &[Instr], wide: &[WideInstr], nslots: usize) -> bool {
    prog.iter().all(|i| match *i {
        Instr::Wide { i } => (i as usize) < wide.len(),
        _ => i.slots().iter().all(|&x| (x as usize) < nslots),
    }) && wide.iter().all(|w| w.slots().iter().all(|&x| (x as usize) < nslots))
}

/// A register update on a clock edge.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RegUpd {
    /// State slot.
    pub q: u32,
    /// Next-value slot.
    pub next: u32,
    /// Enable slot or [`NONE`].
    pub en: u32,
    /// Active-low reset slot or [`NONE`] (no reset value).
    pub rst: u32,
    /// Reset value.
    pub rv: u128,
}

/// A memory read port update.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ReadUpd {
    /// Memory index.
    pub mem: u32,
    /// Read-data state slot.
    pub data: u32,
    /// Enable slot.
    pub en: u32,
    /// Address slot.
    pub addr: u32,
}

/// A memory write port.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WriteUpd {
    /// Memory index.
    pub mem: u32,
    /// Enable slot.
    pub en: u32,
    /// Address slot.
    pub addr: u32,
    /// Data slot.
    pub data: u32,
    /// Byte-write enable slot or [`NONE`] (the whole word).
    pub strobe: u32,
    /// The strobe bit of this memory's first lane (a limb memory of a wide
    /// memory takes lanes `16 k ..`; its strobe slot is already offset).
    pub lane_lo: u32,
    /// Number of byte lanes (with a strobe).
    pub lanes: u32,
    /// Index of the read (in the read list) whose data a write-first port's
    /// write sets too, or [`NONE`].
    pub fwd: u32,
}

/// The contents of one flattened memory (of one 128-bit limb of a wider
/// memory's words).
#[derive(Clone, Debug)]
pub(crate) struct MemState {
    /// The words (`depth` of them).
    pub words: Vec<u128>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instructions_stay_small() {
        assert!(std::mem::size_of::<Instr>() <= 32, "{}", std::mem::size_of::<Instr>());
    }

    #[test]
    fn run_one_of_each() {
        let mut s = vec![0u128; 8];
        s[0] = 0xf0; // a (u8)
        s[1] = 0x0f; // b (u8)
        let m8 = 0xff;
        run(
            &[
                Instr::Add { d: 2, a: 0, b: 1, m: m8 },
                Instr::LtS { d: 3, a: 0, b: 1, sh: 120 }, // -16 < 15
                Instr::SExt { d: 4, a: 0, sh: 120, m: 0xffff },
                Instr::Copy { d: 5, a: 1 },
                Instr::Push { d: 5, a: 0, sh: 8 },
                Instr::MulS { d: 6, a: 0, b: 0, sa: 120, sb: 120, m: 0xffff }, // -16 * -16
            ],
            &[],
            &mut s,
            &mut WideBuf::default(),
        );
        assert_eq!(&s[2..7], &[0xff, 1, 0xfff0, 0x0ff0, 256]);
    }
}
