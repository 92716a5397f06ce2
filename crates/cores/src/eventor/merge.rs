//! The first stage of Eventor's vote execute unit: the votes of one PP row
//! (one canonical point against K planes) merged into block updates, one per
//! 32-byte DSI block they touch (the layout of
//! [`super::interface::BlockLayout`]).
//!
//! # Guarantee
//!
//! * **Input**: rows with, per lane `k`, fields `v<k>` (a vote), `x<k>`,
//!   `y<k>` (its voxel), and `z0` (the row's first plane, a multiple of K,
//!   as the PP's groups start: lane `k` votes on plane `z0 + k`); `last` on a packet's end row, which has no vote and
//!   carries the packet's info fields (passed on unchanged).
//! * **Output**: per row, one update per distinct block among its valid
//!   lanes, in the order of each block's lowest lane: `block` (the block
//!   index) and `mask` (16 bits: bit `o` is 1 when a lane of this row votes
//!   on the voxel at offset `o` of the block; two lanes of a row are on
//!   different planes, so each voxel gets at most one vote from a row). An
//!   end row gives one update with `mask` = 0 and `last` = 1, its info
//!   fields on it. A row without a valid lane and without `last` gives
//!   nothing.
//! * **Rate**: one update per clock; the next row is taken in the cycle the
//!   current one's last update leaves, so a row of `u` blocks takes `u`
//!   cycles with the output ready. An end token is never offered in the
//!   cycle after another one left (so the top's `done` never pulses in two
//!   consecutive cycles).
//!
//! # Arithmetic
//!
//! `block = x / bx + nbx (y / by + nby (z / bz))`, with the divisions by
//! powers of two as bit slices and the products by the constants `nbx`,
//! `nbx nby` as sums of shifted terms ([`mul_const`]), exact (when `bz`
//! divides K, the lanes of a row share one product `nbx nby (z0 / bz)`,
//! each adding its constant `nbx nby (k / bz)`: `z0` is a multiple of K); the sum is
//! narrowed to the block width by a bit slice that loses nothing for a
//! voxel inside the DSI (its index is below `blocks`). An invalid lane's
//! index is computed and ignored. `offset = x % bx + bx (y % by + by (z %
//! bz))`: the low bits, concatenated.
//!
//! Registers (prefix `vm_`): `vm_rem` (the lanes not yet merged),
//! `vm_blk_<k>`, `vm_off_<k>`, `vm_end`, `vm_info_<name>`.

use slamhdl_hdl::blocks::stream::Stream;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ModuleBuilder, Ty, Val};

use super::interface::{BlockLayout, EventorParams};

/// The info fields of an end row, in order.
pub const INFO_FIELDS: [&str; 5] = ["nonpositive_w", "out_of_range", "cp_cycles", "pp_cycles", "framing_error"];

/// `v * c` for a constant `c`, as the sum of `v` shifted by each set bit of
/// `c` (no multiplier: LUT adders), exact (the result widens).
pub fn mul_const(v: &Val, c: u64) -> Val {
    let mut acc: Option<Val> = None;
    for i in 0..64 {
        if c >> i & 1 == 1 {
            let t = v.shl(i);
            acc = Some(match acc {
                None => t,
                Some(a) => &a + &t,
            });
        }
    }
    acc.unwrap_or_else(|| Val::uint(1, 0))
}

/// The low `n` bits of `v` (`n` may be 0: no bits; a narrower `v` is
/// zero-extended), for concatenation.
fn low(v: &Val, n: u32) -> Option<Val> {
    (n > 0).then(|| if v.width() < n { v.extend(Ty::u(n)) } else { v.bits(0, n) })
}

/// `v / 2^n` as an integer: the bits above the low `n` (at least one bit).
fn high(v: &Val, n: u32) -> Val {
    if n >= v.width() {
        Val::uint(1, 0)
    } else {
        v.bits(n, v.width() - n)
    }
}

/// The block index and offset of voxel `(x, y, z)` under `lay`, with
/// `zterm` = `nbx nby (z / bz)` (the caller's: lanes of one row share it
/// when they share a slab of `bz` planes).
pub fn block_and_offset(lay: &BlockLayout, x: &Val, y: &Val, z: &Val, zterm: &Val) -> (Val, Val) {
    let [lx, ly, lz] = lay.log2();
    let [nbx, _, _] = lay.n;
    let sum = &(&high(x, lx) + &mul_const(&high(y, ly), u64::from(nbx))) + zterm;
    let bw = lay.block_bits();
    // a voxel inside the DSI has block < blocks <= 2^bw: nothing is lost
    let block = if sum.width() >= bw { sum.bits(0, bw) } else { sum.extend(Ty::u(bw)) };
    let parts: Vec<Val> = [low(z, lz), low(y, ly), low(x, lx)].into_iter().flatten().collect();
    (block, concat(&parts))
}

/// `nbx nby (z / bz)`: the block index of the first brick of plane `z`'s
/// slab.
pub fn slab_term(lay: &BlockLayout, z: &Val) -> Val {
    let [_, _, lz] = lay.log2();
    let [nbx, nby, _] = lay.n;
    mul_const(&high(z, lz), u64::from(nbx) * u64::from(nby))
}

/// The merger's output.
pub struct Merged {
    /// Fields `block`, `mask` and [`INFO_FIELDS`]; `last` on end tokens.
    pub updates: Stream,
    /// No row held.
    pub idle: Val,
    /// A row taken this cycle.
    pub taken: Val,
}

/// The merger in `m`, taking `rows` (see the [module doc](self)).
pub fn build(m: &mut ModuleBuilder, p: &EventorParams, rows: Stream) -> Merged {
    let lay = BlockLayout::of(p);
    let bw = lay.block_bits();
    let k_n = p.pe_count as usize;
    let f = |n: &str| rows.field(n).unwrap_or_else(|| panic!("the vote rows have field `{n}`")).clone();
    let z0 = f("z0");
    let in_last = rows.last.clone().expect("the vote rows have last");

    // the work register
    let rem = m.reg("vm_rem", Ty::u(k_n as u32), Some(0));
    let end = m.reg("vm_end", Ty::bit(), Some(0));
    let mut blk = vec![];
    let mut off = vec![];
    for k in 0..k_n {
        blk.push(m.reg(&format!("vm_blk_{k}"), Ty::u(bw), Some(0)));
        off.push(m.reg(&format!("vm_off_{k}"), Ty::u(4), Some(0)));
    }
    let info: Vec<_> = INFO_FIELDS.iter().map(|n| m.reg(&format!("vm_info_{n}"), f(n).ty(), Some(0))).collect();

    // the leader: the lowest remaining lane; the lanes in its block
    let r = rem.q();
    let mut found = Val::uint(1, 0);
    let mut lead = Val::uint(bw, 0);
    for (k, b) in blk.iter().enumerate() {
        let take = &r.bit(k as u32) & &!&found;
        lead = mux(&take, &b.q(), &lead);
        found = &found | &r.bit(k as u32);
    }
    let lead = m.name("vm_lead", &lead);
    let matches: Vec<Val> = (0..k_n).map(|k| &r.bit(k as u32) & &blk[k].q().equals(&lead)).collect();
    let mut mask_bits = vec![];
    for o in 0..16u32 {
        let mut b = Val::uint(1, 0);
        for k in 0..k_n {
            b = &b | &(&matches[k] & &off[k].q().equals(&Val::uint(4, u128::from(o))));
        }
        mask_bits.push(b);
    }
    mask_bits.reverse();
    let mask = m.name("vm_mask", &concat(&mask_bits));
    let mut match_bits = matches.clone();
    match_bits.reverse();
    let matched = concat(&match_bits);
    let left = m.name("vm_left", &(&r & &!&matched));

    let has_votes = r.any();
    // an end token is never offered in the cycle after one left, so `done`
    // never pulses in two consecutive cycles
    let tok_gap = m.reg("vm_tok_gap", Ty::bit(), Some(0));
    let is_token = &!&has_votes & &end.q();
    let out_valid = m.name("vm_out_valid", &(&has_votes | &(&end.q() & &!&tok_gap.q())));
    let mut fields: Vec<(&str, Val)> = vec![("block", lead.clone()), ("mask", mux(&is_token, &Val::uint(16, 0), &mask))];
    for (n, reg) in INFO_FIELDS.iter().zip(&info) {
        fields.push((n, reg.q()));
    }
    let (updates, out_ready) = Stream::new(m, "vm_upd", &out_valid, &fields, None, Some(&is_token));
    let fire = m.name("vm_fire", &(&out_valid & &out_ready));
    m.set_next(&tok_gap, &(&fire & &is_token));
    // the row is done when this update leaves nothing (a token: it was the row)
    let row_done = &fire & &(&is_token | &(&has_votes & &left.is_zero()));
    let held = &has_votes | &end.q();
    let free = m.name("vm_free", &(&!&held | &row_done));
    let take = m.name("vm_take", &(&rows.valid & &free));

    // the new row's lanes
    let shared_slabs = p.pe_count.is_multiple_of(lay.brick[2]);
    let z0_term = if shared_slabs { m.name("vm_z0_term", &slab_term(&lay, &z0)) } else { Val::uint(1, 0) };
    let mut vbits = vec![];
    for k in 0..k_n {
        let zk = &z0 + &Val::uint(super::pe_zi::bits_for(k as u64), k as u128);
        // z0 is a multiple of K (a group's first plane): when bz divides K,
        // lane k's slab is z0's plus k / bz, so one product serves every
        // lane (plus a constant); otherwise each lane computes its own
        let zterm = if shared_slabs {
            let c = u64::from(lay.n[0]) * u64::from(lay.n[1]) * (k as u64 >> lay.log2()[2]);
            &z0_term + &Val::uint(super::pe_zi::bits_for(c), u128::from(c))
        } else {
            slab_term(&lay, &zk)
        };
        let (b, o) = block_and_offset(&lay, &f(&format!("x{k}")), &f(&format!("y{k}")), &zk, &zterm);
        m.when(&take, |m| {
            m.set(&blk[k], &b);
            m.set(&off[k], &o);
        });
        vbits.push(f(&format!("v{k}")));
    }
    vbits.reverse();
    let vin = concat(&vbits);
    m.when(&take, |m| {
        m.set(&rem, &mux(&in_last, &Val::uint(k_n as u32, 0), &vin));
        m.set(&end, &in_last);
        for (n, reg) in INFO_FIELDS.iter().zip(&info) {
            m.set(reg, &f(n));
        }
    })
    .elsewhen(&fire, |m| {
        m.set(&rem, &left);
        m.when(&row_done, |m| m.set(&end, &Val::uint(1, 0)));
    });
    rows.set_ready(m, &free);
    Merged { updates, idle: !&held, taken: take }
}
