//! A double buffer (ping-pong): two banks of `depth` items, one filled by a
//! stream of frames while the other is read at random by its consumer.
//!
//! # Guarantee
//!
//! The producer side takes a [`Stream`] of items whose `last` flag ends a
//! frame (a packet); the consumer side holds one complete frame at a time
//! and reads it by address, as many times as it likes, until it releases it.
//!
//! * **Filling.** The items of a frame are written at addresses 0, 1, 2, ...
//!   of the producer's current bank. When the frame's `last` item is
//!   accepted the bank, with its item count, is handed to the consumer side
//!   and the producer continues in the other bank.
//! * **Stall rule.** The input's ready is `!full[wr_bank]`: 1 while the
//!   producer's bank is free, 0 while it still holds a frame that the
//!   consumer has not released. It is a function of registers only (no
//!   combinational path from `release`, the read port or anything else).
//! * **Frames longer than `depth`.** The first `depth` items are kept, the
//!   excess items (up to and including the `last` one) are accepted and
//!   dropped, the frame's length is `depth` and the sticky `overflow` output
//!   (a register, cleared only by reset) rises at the edge after the first
//!   dropped item.
//! * **Hand-over.** Frames reach the consumer in the order they were filled,
//!   each once (the consumer's bank alternates with each release, as the
//!   producer's does with each frame): never lost, never duplicated. The
//!   producer never writes a bank that holds a frame (handed over and not
//!   yet released), so the consumer's frame does not change under it.
//!   `frame_valid` (the bank the consumer holds is full) and `frame_len`
//!   (`1 ..= depth`, `ceil(log2(depth + 1))` bits) are registers: the frame
//!   whose `last` item is accepted at a clock edge is visible from the
//!   following cycle on.
//! * **Reads.** When `read_enable` is 1 and `frame_valid` is 1 the item at
//!   `read_addr` of the held bank is read; it appears on `read_data` with
//!   `read_valid` = 1 exactly `latency` cycles later (1 or 2, the memory
//!   port's declared read latency: the block RAM's read register, plus its
//!   output register for 2). A read with `frame_valid` = 0 is ignored
//!   (`read_valid` stays 0). Addresses `>= frame_len` return unspecified
//!   contents (an older frame's, or X in a four-state simulator).
//! * **Release.** `release` = 1 while `frame_valid` = 1 returns the bank to
//!   the producer at that edge and the consumer moves to the other bank: if
//!   the producer has already finished the next frame, it is held from the
//!   following cycle on (`frame_valid` stays 1, `frame_len` is the new
//!   frame's), else `frame_valid` is 0 until it is finished. A producer
//!   stalled on the released bank is ready in the following cycle (one cycle from `release` to `ready`, through registers). A read
//!   issued in the release cycle still returns the released frame's item
//!   (the memory is read at that edge, before any write of the producer).
//!   `release` with `frame_valid` = 0 is ignored.
//! * **Full rate.** While the consumer reads bank A for many cycles, the
//!   producer fills bank B at one item per clock; it stalls only once B is
//!   full and A is still held.
//! * **Sequential read-out.** [`PingPong::read_out`] turns the consumer
//!   side into a [`Stream`]: each frame once, in order, `last` on its final
//!   item, released as its final item is read (latency `latency + 2` from a
//!   read to the output through its FIFO).
//! * **`depth` = 1.** Each bank holds one item: every frame has length 1
//!   (longer frames overflow), and the block is a two-entry frame buffer.
//!
//! The items are the stream's fields (fixed-point fraction bits kept) and
//! its `user` flag, packed ([`Layout::pack`]); the `last` flag is not stored
//! (it is the frame's end). The memory `n_mem` is one simple dual-port
//! memory of `2 * 2^a` words, `a = max(1, ceil(log2(depth)))` the address
//! width, of the given [`MemStyle`], the bank as the address's top bit (so
//! a power-of-two `depth` >= 2 wastes no words; 1024 x 32 bits in block RAM
//! is two RAMB36 in Yosys): one write port `w` and one read port `r` of
//! latency `latency`.
//! Registers, for a block named `n`: `n_wr_bank`, `n_wr_count`, `n_rd_bank`,
//! `n_full0`/`n_full1`, `n_len0`/`n_len1`, `n_overflow` and the read-valid
//! delay `n_rvalid<k>`, all reset to 0.
//!
//! [`Layout::pack`]: crate::blocks::stream::Layout::pack

use crate::blocks::stream::{Layout, Stream};
use crate::ir::{DomainId, MemStyle, PortKind, ReadMode};
use crate::module::{addr_bits, ModuleBuilder, Sig, WriteAccess};
use crate::ty::Ty;
use crate::value::{mux, Val};

/// The consumer side of a [`pingpong`] buffer. The three inputs are wires
/// that the caller must drive (with [`ModuleBuilder::assign`]).
#[derive(Debug)]
pub struct PingPong {
    /// A complete frame is held by the consumer side (register).
    pub frame_valid: Val,
    /// Its number of items, `1 ..= depth` (register; meaningful while
    /// `frame_valid`).
    pub frame_len: Val,
    /// Input: read the held frame at `read_addr` in this cycle.
    pub read_enable: Sig,
    /// Input: the address, `ceil(log2(depth))` bits (at least 1).
    pub read_addr: Sig,
    /// The item read `latency` cycles ago is on `read_data`.
    pub read_valid: Val,
    /// The item's fields, named and typed as the input stream's.
    pub read_data: Vec<(String, Val)>,
    /// The item's `user` flag, when the input stream has one.
    pub read_user: Option<Val>,
    /// Input: return the held bank to the producer.
    pub release: Sig,
    /// Sticky: some frame had more than `depth` items (the excess dropped).
    pub overflow: Val,
    /// The producer's bank (register, for observation).
    pub wr_bank: Val,
    /// The consumer's bank (register, for observation).
    pub rd_bank: Val,
    /// The read latency, 1 or 2.
    pub latency: u32,
}

/// Bits of a count `0 ..= n`.
fn count_bits(n: u32) -> u32 {
    (32 - n.leading_zeros()).max(1)
}

/// A double buffer named `name` of two banks of `depth` items in memory of
/// style `style` read with latency `latency` (1 or 2), filled by `input`,
/// whose `last` flag ends a frame (see the [module doc](self)).
#[track_caller]
pub fn pingpong(m: &mut ModuleBuilder, name: &str, depth: u32, style: MemStyle, latency: u32, input: Stream) -> PingPong {
    if depth == 0 {
        m.error(format!("ping-pong buffer `{name}` has depth 0"));
    }
    if latency != 1 && latency != 2 {
        m.error(format!("ping-pong buffer `{name}`: read latency {latency}, must be 1 or 2"));
    }
    if input.last.is_none() {
        m.error(format!("ping-pong buffer `{name}`: the input stream has no `last` flag to end a frame"));
    }
    let depth = depth.max(1);
    let latency = latency.clamp(1, 2);
    let item = Layout { last: false, ..input.layout() };
    if item.width() == 0 {
        m.error(format!("ping-pong buffer `{name}`: the stream has neither fields nor a `user` flag"));
    }
    let aw = addr_bits(depth);
    let cw = count_bits(depth);
    let n = |s: &str| format!("{name}_{s}");

    let wr_bank = m.reg(&n("wr_bank"), Ty::bit(), Some(0));
    let wr_count = m.reg(&n("wr_count"), Ty::u(cw), Some(0));
    let rd_bank = m.reg(&n("rd_bank"), Ty::bit(), Some(0));
    let full = [m.reg(&n("full0"), Ty::bit(), Some(0)), m.reg(&n("full1"), Ty::bit(), Some(0))];
    let len = [m.reg(&n("len0"), Ty::u(cw), Some(0)), m.reg(&n("len1"), Ty::u(cw), Some(0))];
    let overflow = m.reg(&n("overflow"), Ty::bit(), Some(0));
    let mem = m.memory_styled(&n("mem"), Ty::u(item.width().max(1)), 2 << aw, style);
    let wport = m.mem_port(&mem, "w", PortKind::Write, DomainId(0), 1, ReadMode::ReadFirst);
    let rport = m.mem_port(&mem, "r", PortKind::Read, DomainId(0), latency, ReadMode::ReadFirst);

    // producer side
    let wr_full = mux(&wr_bank.q(), &full[1].q(), &full[0].q());
    let in_ready = m.name(&n("in_ready"), &!wr_full);
    let push = m.name(&n("push"), &(&input.valid & &in_ready));
    let last = input.last.clone().unwrap_or_else(|| Val::bool(false));
    let room = wr_count.q().lt(&Val::uint(cw, depth as u128));
    let write = m.name(&n("write"), &(&push & &room));
    let end = m.name(&n("end"), &(&push & &last));
    let data = item.pack(&input.values(), input.user.as_ref(), None);
    let waddr = crate::value::concat(&[wr_bank.q(), wr_count.q().bits(0, aw)]);
    m.port_write(&wport, &waddr, WriteAccess { enable: &write, data: &data, strobe: None });
    let count_up = mux(&room, &(&wr_count.q() + &Val::uint(1, 1)).bits(0, cw), &wr_count.q());
    m.set_next(&wr_count, &mux(&end, &Val::uint(cw, 0), &count_up));
    // the frame's length: its items counted, the last one included
    m.set_enable(&wr_count, &push);
    m.set_next(&wr_bank, &!wr_bank.q());
    m.set_enable(&wr_bank, &end);
    m.set_next(&overflow, &Val::bool(true));
    m.set_enable(&overflow, &(&push & &!room.clone()));

    // consumer side
    let frame_valid = m.name(&n("frame_valid"), &mux(&rd_bank.q(), &full[1].q(), &full[0].q()));
    let frame_len = m.name(&n("frame_len"), &mux(&rd_bank.q(), &len[1].q(), &len[0].q()));
    let read_enable = m.wire(&n("read_enable"), Ty::bit());
    let read_addr = m.wire(&n("read_addr"), Ty::u(aw));
    let release_w = m.wire(&n("release"), Ty::bit());
    let fire = m.name(&n("read_fire"), &(&read_enable.v() & &frame_valid));
    let release = m.name(&n("release_fire"), &(&release_w.v() & &frame_valid));
    let raddr = crate::value::concat(&[rd_bank.q(), read_addr.v()]);
    let rdata = m.port_read(&rport, &n("rdata"), &fire, &raddr);
    let mut rvalid = fire.clone();
    for k in 0..latency {
        rvalid = m.register(&n(&format!("rvalid{k}")), &rvalid, None, Some(0));
    }
    m.set_next(&rd_bank, &!rd_bank.q());
    m.set_enable(&rd_bank, &release);

    // a bank fills at the producer's frame end and empties at the
    // consumer's release: never both in one cycle (the producer writes only
    // a free bank, the consumer releases only a full one)
    for b in 0..2 {
        let is_wr = if b == 1 { wr_bank.q() } else { !wr_bank.q() };
        let is_rd = if b == 1 { rd_bank.q() } else { !rd_bank.q() };
        let set = &end & &is_wr;
        let clear = &release & &is_rd;
        m.set_next(&full[b], &mux(&set, &Val::bool(true), &(&full[b].q() & &!clear)));
        m.set_next(&len[b], &count_up);
        m.set_enable(&len[b], &set);
    }
    input.set_ready(m, &in_ready);
    let (fields, user, _) = item.unpack(&rdata);
    PingPong {
        frame_valid,
        frame_len,
        read_enable,
        read_addr,
        read_valid: rvalid,
        read_data: fields,
        read_user: user,
        release: release_w,
        overflow: overflow.q(),
        wr_bank: wr_bank.q(),
        rd_bank: rd_bank.q(),
        latency,
    }
}

impl PingPong {
    /// The consumer side as a stream: each held frame's items in order,
    /// `last` on its final one, the bank released in the cycle its final
    /// item is read (the read port and `release` are driven here). Reads are
    /// issued only while a place is free in an output FIFO of `latency + 3`
    /// items in distributed RAM (reads in flight counted), so back-pressure
    /// stalls the reads and loses nothing; with the output always ready one
    /// item leaves per clock, also across frames when the next one is
    /// already filled. The FIFO's registers are `<name>_q_*`, the read
    /// counter `<name>_i`, the reads in flight `<name>_in_flight`.
    #[track_caller]
    pub fn read_out(self, m: &mut ModuleBuilder, name: &str) -> Stream {
        let n = |s: &str| format!("{name}_{s}");
        let places = self.latency + 3;
        let aw = self.read_addr.ty().width;
        let lw = self.frame_len.width();
        let fw = count_bits(places);
        let one = Val::uint(1, 1);
        let i = m.reg(&n("i"), Ty::u(lw), Some(0));
        let in_flight = m.reg(&n("in_flight"), Ty::u(fw), Some(0));
        let occupancy = m.wire(&n("occupancy"), Ty::u(fw));
        let credit = (&in_flight.q() + &occupancy.v()).lt(&Val::uint(fw, places as u128));
        // the FIFO's ready (implied by the credits, kept as a safeguard)
        let fifo_ready = m.wire(&n("fifo_ready"), Ty::bit());
        let issue = m.name(&n("issue"), &(&(&self.frame_valid & &credit) & &fifo_ready.v()));
        let next_i = &i.q() + &one;
        let fin = next_i.equals(&self.frame_len);
        m.assign(&self.read_enable, &issue);
        m.assign(&self.read_addr, &i.q().bits(0, aw));
        m.assign(&self.release, &(&issue & &fin));
        m.set_next(&i, &mux(&fin, &Val::uint(lw, 0), &next_i.bits(0, lw)));
        m.set_enable(&i, &issue);
        let mut last = &issue & &fin;
        for k in 0..self.latency {
            last = m.register(&n(&format!("last{k}")), &last, None, Some(0));
        }
        let up = mux(&issue, &(&in_flight.q() + &one).bits(0, fw), &in_flight.q());
        m.set_next(&in_flight, &mux(&self.read_valid, &(&up - &one).bits(0, fw), &up));
        let named: Vec<(&str, Val)> = self.read_data.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
        // the credits leave a place for every item read: the FIFO's ready is
        // 1 whenever an item arrives
        let (rd, ready) = Stream::new(m, &n("rd"), &self.read_valid, &named, self.read_user.as_ref(), Some(&last));
        m.assign(&fifo_ready, &ready);
        let f = crate::blocks::fifo::fifo(m, &n("q"), places, MemStyle::Distributed, rd);
        m.assign(&occupancy, &f.occupancy);
        f.out
    }
}
