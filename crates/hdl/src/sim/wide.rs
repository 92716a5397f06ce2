//! Operations on values wider than 128 bits (the slow path of the program).
//!
//! A value of width `w` occupies `ceil(w / 128)` consecutive slots, least
//! significant first, each masked like a narrow value (bits at and above `w`
//! are zero). A node is computed here when its width or an operand's width is
//! above 128 bits; every other node keeps the single-slot instructions of
//! [`super::program`], so narrow designs run exactly as before. The operands
//! are loaded into `u64` limb buffers (zero- or sign-extended to the limbs
//! the operation needs), the result is computed on limbs and stored back
//! masked. The buffers belong to the simulator, so a step allocates nothing
//! once they have grown to the widest operand.

/// Number of slots of a `w`-bit value.
pub(crate) fn slots_of(w: u32) -> usize {
    (w as usize).div_ceil(128).max(1)
}

fn limbs_of(w: u32) -> usize {
    (w as usize).div_ceil(64).max(1)
}

/// What a [`WideInstr`] computes (the IR operator it implements).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum WOp {
    Not,
    Neg,
    Add,
    Sub,
    Mul,
    And,
    Or,
    Xor,
    Eq,
    Ne,
    /// `a < b` (`Gt` swaps the operands).
    Lt,
    /// `a <= b` (`Ge` swaps the operands).
    Le,
    RedAnd,
    RedOr,
    RedXor,
    /// Bits from `lo`.
    Slice(u32),
    /// Most significant part first.
    Concat,
    /// Zero or sign extension by the operand's signedness.
    Ext,
    /// `args[0] ? args[1] : args[2]`.
    Mux,
}

/// One wide operation: destination slot `d` of width `dw`, operands as
/// (first slot, width), `signed` the operands' signedness.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct WideInstr {
    pub op: WOp,
    pub d: u32,
    pub dw: u32,
    pub signed: bool,
    pub args: Vec<(u32, u32)>,
}

impl WideInstr {
    /// Every slot the instruction reads or writes.
    pub(crate) fn slots(&self) -> Vec<u32> {
        let mut v: Vec<u32> = (0..slots_of(self.dw) as u32).map(|k| self.d + k).collect();
        for &(a, w) in &self.args {
            v.extend((0..slots_of(w) as u32).map(|k| a + k));
        }
        v
    }
}

/// The limb buffers of the wide operations.
#[derive(Clone, Debug, Default)]
pub(crate) struct WideBuf {
    a: Vec<u64>,
    b: Vec<u64>,
    r: Vec<u64>,
}

/// Loads the `w`-bit value at `slot` into `buf`, extended (sign-extended if
/// `signed`) to at least `n` limbs; the top limb is filled above `w` too.
fn load(s: &[u128], slot: u32, w: u32, signed: bool, n: usize, buf: &mut Vec<u64>) {
    buf.clear();
    for k in 0..slots_of(w) {
        let v = s[slot as usize + k];
        buf.push(v as u64);
        buf.push((v >> 64) as u64);
    }
    buf.truncate(limbs_of(w));
    let top = buf.len() - 1;
    let neg = signed && (buf[top] >> ((w - 1) % 64)) & 1 == 1;
    if neg && !w.is_multiple_of(64) {
        buf[top] |= !((1u64 << (w % 64)) - 1);
    }
    if buf.len() < n {
        buf.resize(n, if neg { u64::MAX } else { 0 });
    }
}

/// Stores the low `w` bits of `r` at `slot` (masked).
fn store(s: &mut [u128], slot: u32, w: u32, r: &mut Vec<u64>) {
    let n = limbs_of(w);
    r.resize(n.max(r.len()), 0);
    if !w.is_multiple_of(64) {
        r[n - 1] &= (1u64 << (w % 64)) - 1;
    }
    for k in 0..slots_of(w) {
        let lo = r[2 * k] as u128;
        let hi = if 2 * k + 1 < n { r[2 * k + 1] as u128 } else { 0 };
        s[slot as usize + k] = lo | hi << 64;
    }
}

fn set_bool(s: &mut [u128], d: u32, v: bool) {
    s[d as usize] = v as u128;
}

/// Unsigned (or, with `signed`, two's complement on the top limb) `a < b`
/// (`or_equal`: `a <= b`) of equal-length limb vectors.
fn less(a: &[u64], b: &[u64], signed: bool, or_equal: bool) -> bool {
    let top = a.len() - 1;
    if signed && a[top] as i64 != b[top] as i64 {
        return (a[top] as i64) < (b[top] as i64);
    }
    for k in (0..=top).rev() {
        if a[k] != b[k] {
            return a[k] < b[k];
        }
    }
    or_equal
}

/// Runs one wide instruction.
pub(crate) fn exec(i: &WideInstr, s: &mut [u128], buf: &mut WideBuf) {
    let WideBuf { a, b, r } = buf;
    let n = limbs_of(i.dw);
    let arg = |k: usize| i.args[k];
    match i.op {
        WOp::Not | WOp::Neg | WOp::Ext => {
            let (x, w) = arg(0);
            load(s, x, w, i.signed, n, a);
            r.clear();
            match i.op {
                WOp::Not => r.extend(a.iter().map(|v| !v)),
                WOp::Neg => {
                    let mut borrow = false;
                    for &v in a.iter() {
                        let (t, b1) = 0u64.overflowing_sub(v);
                        let (t, b2) = t.overflowing_sub(borrow as u64);
                        r.push(t);
                        borrow = b1 || b2;
                    }
                }
                _ => r.extend_from_slice(a),
            }
            store(s, i.d, i.dw, r);
        }
        WOp::Add | WOp::Sub | WOp::And | WOp::Or | WOp::Xor | WOp::Mul => {
            let ((x, wx), (y, wy)) = (arg(0), arg(1));
            load(s, x, wx, i.signed, n, a);
            load(s, y, wy, i.signed, n, b);
            r.clear();
            match i.op {
                WOp::Add => {
                    let mut c = false;
                    for k in 0..n {
                        let (t, c1) = a[k].overflowing_add(b[k]);
                        let (t, c2) = t.overflowing_add(c as u64);
                        r.push(t);
                        c = c1 || c2;
                    }
                }
                WOp::Sub => {
                    let mut c = false;
                    for k in 0..n {
                        let (t, c1) = a[k].overflowing_sub(b[k]);
                        let (t, c2) = t.overflowing_sub(c as u64);
                        r.push(t);
                        c = c1 || c2;
                    }
                }
                WOp::And => r.extend((0..n).map(|k| a[k] & b[k])),
                WOp::Or => r.extend((0..n).map(|k| a[k] | b[k])),
                WOp::Xor => r.extend((0..n).map(|k| a[k] ^ b[k])),
                _ => {
                    // The product modulo 2^(64 n) of the extended operands:
                    // exact, since the node has wa + wb bits.
                    r.resize(n, 0);
                    for p in 0..n {
                        let mut carry = 0u128;
                        for q in 0..n - p {
                            let t = a[p] as u128 * b[q] as u128 + r[p + q] as u128 + carry;
                            r[p + q] = t as u64;
                            carry = t >> 64;
                        }
                    }
                }
            }
            store(s, i.d, i.dw, r);
        }
        WOp::Eq | WOp::Ne | WOp::Lt | WOp::Le => {
            let ((x, w), (y, _)) = (arg(0), arg(1));
            let m = limbs_of(w);
            load(s, x, w, i.signed, m, a);
            load(s, y, w, i.signed, m, b);
            let v = match i.op {
                WOp::Eq => a == b,
                WOp::Ne => a != b,
                WOp::Lt => less(a, b, i.signed, false),
                _ => less(a, b, i.signed, true),
            };
            set_bool(s, i.d, v);
        }
        WOp::RedAnd | WOp::RedOr | WOp::RedXor => {
            let (x, w) = arg(0);
            load(s, x, w, false, 1, a);
            let v = match i.op {
                WOp::RedOr => a.iter().any(|&v| v != 0),
                WOp::RedXor => a.iter().map(|v| v.count_ones()).sum::<u32>() % 2 == 1,
                _ => a.iter().map(|v| v.count_ones()).sum::<u32>() == w,
            };
            set_bool(s, i.d, v);
        }
        WOp::Slice(lo) => {
            let (x, w) = arg(0);
            load(s, x, w, false, 1, a);
            let (q, sh) = ((lo / 64) as usize, lo % 64);
            let at = |k: usize| a.get(k).copied().unwrap_or(0);
            r.clear();
            for k in 0..n {
                let v = if sh == 0 { at(q + k) } else { at(q + k) >> sh | at(q + k + 1) << (64 - sh) };
                r.push(v);
            }
            store(s, i.d, i.dw, r);
        }
        WOp::Concat => {
            r.clear();
            r.resize(n + 1, 0);
            let mut off = 0u32;
            for &(x, w) in i.args.iter().rev() {
                load(s, x, w, false, 1, a);
                let (q, sh) = ((off / 64) as usize, off % 64);
                for (k, &v) in a.iter().enumerate() {
                    if q + k < r.len() {
                        r[q + k] |= v << sh;
                    }
                    if sh != 0 && q + k + 1 < r.len() {
                        r[q + k + 1] |= v >> (64 - sh);
                    }
                }
                off += w;
            }
            r.truncate(n);
            store(s, i.d, i.dw, r);
        }
        WOp::Mux => {
            let (sel, _) = arg(0);
            let (x, _) = if s[sel as usize] != 0 { arg(1) } else { arg(2) };
            for k in 0..slots_of(i.dw) {
                s[i.d as usize + k] = s[x as usize + k];
            }
        }
    }
}
