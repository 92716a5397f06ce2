//! The interface of Eventor's top: its parameters, the beat layouts of its
//! two streams and its control ports (`docs/eventor-quantization.md` names
//! the values; this module says where they sit on the wires). The
//! accelerator's loader parses the packet stream with these rules, the
//! engines build it with [`packet_beats`] and decode the vote stream with
//! [`decode_vote_beat`], and the generator writes the layouts and the
//! control ports into `report.json`.
//!
//! # The packet stream `s_axis_packets` (32-bit `tdata`, `tlast`)
//!
//! One packet is, in this order, with `S = ceil(dim_z / 32)`:
//!
//! | beats | `tdata[31:0]` |
//! | --- | --- |
//! | 9 | `H'` raw (`sQ11.21`, two's complement), row-major: `h00, h01, h02, h10, .., h22` |
//! | `S` | the skip mask: bit `b` of word `w` is 1 when plane `32 w + b` is skipped in this packet (`plane_overflow`); bits of planes `>= dim_z` are ignored |
//! | `3 dim_z` | per plane `z = 0, 1, ..`: `phi_a`, `phi_bx`, `phi_by` raw (`sQ11.21`); a skipped plane's values are ignored (send 0) |
//! | `E` | the events, one per beat: `x` raw (`sQ9.7`) in `[15:0]`, `y` raw in `[31:16]` |
//!
//! `tlast` is 1 on the packet's last beat: its last event's, or the last
//! `phi_by` beat when the packet has no events (`E = 0` is legal). A
//! `tlast` before the last `phi_by` beat is a framing error: the packet is
//! counted in `framing_errors` and completed inside the accelerator as a
//! packet without events whose planes are all skipped (no votes; the
//! stream is not stalled for it), so the next beat starts a new packet.
//! At most `packet_size` events are kept per packet; further events are
//! dropped and raise the sticky `overflow` output.
//!
//! # The vote stream `m_axis_votes` (`32 K`-bit `tdata`, `tlast`)
//!
//! Lane `k` of a beat is `tdata[32 k + 31 : 32 k]`: bit 31 is its valid
//! bit, bits `[A-1:0]` the vote address `x + dim_x (y + dim_y z)` (`A =
//! addr_bits`, at most 24), the bits between are 0; an invalid lane is all
//! 0. A packet's votes come in beats with at least one valid lane, for each
//! group of K planes `g K .. g K + K - 1` (lane `k` on plane `g K + k`), the
//! packet's kept canonical points in event order; then one end beat with no
//! valid lane and `tlast` = 1. Every packet ends with exactly one end beat,
//! votes or not, and the `done` output pulses in the cycle it is taken.

use super::pe_zi::PeZiParams;

/// Width of the packet stream's `tdata`.
pub const PACKET_BEAT_BITS: u32 = 32;
/// Width of one lane of the vote stream.
pub const VOTE_LANE_BITS: u32 = 32;
/// Bit of a vote lane that says it holds a vote.
pub const VOTE_VALID_BIT: u32 = 31;
/// Words of `H'` at the start of a packet.
pub const H_WORDS: u32 = 9;

/// The skip-mask words of a DSI of `dim_z` planes: `ceil(dim_z / 32)`.
pub fn mask_words(dim_z: u32) -> u32 {
    dim_z.div_ceil(32)
}

/// Beats before the first event: `9 + S + 3 dim_z`.
pub fn header_beats(dim_z: u32) -> u32 {
    H_WORDS + mask_words(dim_z) + 3 * dim_z
}

/// One packet's beats `(tdata, tlast)`: `h` as [`H_WORDS`] raw values,
/// `phi` per plane (`None` = skipped; exactly `dim_z` entries, missing ones
/// are sent as skipped), the events as raw `(x, y)`.
pub fn packet_beats(h: &[i32; 9], phi: &[Option<[i32; 3]>], dim_z: u32, events: &[(i16, i16)]) -> Vec<(u32, bool)> {
    let mut out = Vec::with_capacity(header_beats(dim_z) as usize + events.len());
    out.extend(h.iter().map(|&v| (v as u32, false)));
    let plane = |z: u32| phi.get(z as usize).copied().flatten();
    for w in 0..mask_words(dim_z) {
        let mut word = 0u32;
        for b in 0..32 {
            let z = 32 * w + b;
            if z < dim_z && plane(z).is_none() {
                word |= 1 << b;
            }
        }
        out.push((word, false));
    }
    for z in 0..dim_z {
        let v = plane(z).unwrap_or([0; 3]);
        out.extend(v.iter().map(|&x| (x as u32, false)));
    }
    out.extend(events.iter().map(|&(x, y)| ((x as u16 as u32) | ((y as u16 as u32) << 16), false)));
    if let Some(last) = out.last_mut() {
        last.1 = true;
    }
    out
}

/// The vote addresses of one vote-stream beat of `pe_count` lanes, given as
/// little-endian 32-bit words (lane `k` is word `k`); `Err` names a lane
/// whose bits outside its valid bit and address are not 0.
pub fn decode_vote_beat(words: &[u32], addr_bits: u32) -> Result<Vec<u32>, String> {
    let mask = if addr_bits >= 32 { u32::MAX } else { (1u32 << addr_bits) - 1 };
    let mut out = Vec::new();
    for (k, &w) in words.iter().enumerate() {
        let valid = w >> VOTE_VALID_BIT & 1 == 1;
        let addr = w & mask;
        let rest = w & !mask & !(1 << VOTE_VALID_BIT);
        if rest != 0 || (!valid && addr != 0) {
            return Err(format!("vote lane {k}: word {w:#010x} has bits outside its valid bit and its {addr_bits}-bit address"));
        }
        if valid {
            out.push(addr);
        }
    }
    Ok(out)
}

/// The largest `packet_size` the RTL takes (Buf_E and Buf_I hold a packet;
/// the per-packet drop counts travel as 16-bit values).
pub const MAX_PACKET_SIZE: u32 = 16384;

/// Eventor's elaboration parameters: the DSI (from the config's `[emvs]`
/// table), the packet size (the buffers' depth) and K.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EventorParams {
    /// The design's name: the top module is `<prefix>_eventor`.
    pub prefix: String,
    /// The DSI's dimensions, 1 to 256 each.
    pub dsi: PeZiParams,
    /// Events per packet (the depth of Buf_E and Buf_I), 1 to [`MAX_PACKET_SIZE`].
    pub packet_size: u32,
    /// K, the number of PE_Zi, 1 to 32.
    pub pe_count: u32,
    /// The vote execute unit and the DSI's memory layout.
    pub vote: VoteParams,
}

/// How a `clear` empties the DSI (`[eventor] clear`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ClearMode {
    /// Every port writes zeros over its share of the DSI (`"full"`, the
    /// default): about `blocks * 4 / mem_ports` cycles.
    #[default]
    Full,
    /// Every port resets its on-chip block validity map (`"map"`): a scan
    /// of [`map_words`] cycles; the first read-modify-write of a block whose
    /// bit is 0 writes its counts without reading DRAM, and the maps are
    /// written to memory at `map_base` when the unit falls idle (see
    /// [`map_words`] for their layout). Needs `mem_ports` in {1, 2, 4}.
    Map,
}

/// The validity map's bits of each port in [`ClearMode::Map`]: block `b`
/// belongs to port `b mod P` (the unit's dispatch for P = 1, 2, 4) and is
/// bit `b >> log2 P` of that port's map; every port's map has
/// `ceil(blocks / P)` bits.
pub fn map_bits(lay: &BlockLayout, ports: u32) -> u64 {
    lay.blocks().div_ceil(u64::from(ports.max(1)))
}

/// 64-bit words of each port's map: [`map_bits`] rounded up to whole
/// 128-byte requests (a multiple of 16 words). Port `q`'s map sits in
/// memory at `map_base + q * 8 * map_words` ([`map_bytes_per_port`]): bit
/// `i` is bit `i % 8` of byte `i / 8` (little-endian 64-bit words, so word
/// `w` holds bits `64 w ..= 64 w + 63`); the bits past [`map_bits`] are 0.
pub fn map_words(lay: &BlockLayout, ports: u32) -> u64 {
    16 * map_bits(lay, ports).div_ceil(1024).max(1)
}

/// Bytes of each port's map in memory: `8 * map_words`, a multiple of 128.
pub fn map_bytes_per_port(lay: &BlockLayout, ports: u32) -> u64 {
    8 * map_words(lay, ports)
}

/// The vote execute unit's parameters (`[eventor]` `mem_ports`,
/// `cache_lines`, `brick`, `clear`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VoteParams {
    /// AXI4 master ports to the DSI, 1 to 4 (`m_axi_dsi<p>_*`).
    pub mem_ports: u32,
    /// Lines of the coalescing cache, a power of two, 64 to 16384.
    pub cache_lines: u32,
    /// The DSI brick `[bx, by, bz]` of one 32-byte block: powers of two
    /// with `bx by bz = 16`.
    pub brick: [u32; 3],
    /// How a `clear` empties the DSI.
    pub clear: ClearMode,
}

impl Default for VoteParams {
    /// 4 ports, 4096 lines, 2 x 2 x 4 bricks, full clears.
    fn default() -> Self {
        VoteParams { mem_ports: 4, cache_lines: 4096, brick: [2, 2, 4], clear: ClearMode::Full }
    }
}

/// Where the DSI sits in memory (the brick layout of `docs/eventor-rtl.md`;
/// the host reads it back with `slamhdl_emvs::dsi_memory`, written from the
/// same rules): a brick `bx x by x bz` of 16 scores is one 32-byte block,
/// `block = x / bx + nbx (y / by + nby (z / bz))`, `offset = x % bx + bx (y
/// % by + by (z % bz))`, the score at byte `base + 32 block + 2 offset`,
/// little-endian.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BlockLayout {
    /// The brick.
    pub brick: [u32; 3],
    /// Bricks along x, y and z: `ceil(dim / brick)`.
    pub n: [u32; 3],
}

/// Bytes of one block (one DDR slot of the memory model).
pub const BLOCK_BYTES: u32 = 32;

impl BlockLayout {
    /// The layout of `p`'s DSI and brick.
    pub fn of(p: &EventorParams) -> BlockLayout {
        let b = p.vote.brick;
        let d = [p.dsi.dim_x, p.dsi.dim_y, p.dsi.dim_z];
        BlockLayout { brick: b, n: [0, 1, 2].map(|i| d[i].div_ceil(b[i].max(1))) }
    }
    /// Blocks of the DSI.
    pub fn blocks(&self) -> u64 {
        self.n.iter().map(|&v| u64::from(v)).product()
    }
    /// Bytes of the DSI in memory.
    pub fn bytes(&self) -> u64 {
        self.blocks() * u64::from(BLOCK_BYTES)
    }
    /// Width of a block index.
    pub fn block_bits(&self) -> u32 {
        super::pe_zi::bits_for(self.blocks().saturating_sub(1))
    }
    /// `log2` of the brick's sides.
    pub fn log2(&self) -> [u32; 3] {
        self.brick.map(|b| b.trailing_zeros())
    }
}

/// The largest `mem_ports` (the Zynq-7020's HP ports).
pub const MAX_MEM_PORTS: u32 = 4;
/// The range of `cache_lines`.
pub const CACHE_LINES: std::ops::RangeInclusive<u32> = 64..=16384;

impl EventorParams {
    /// The first rule the parameters break, as a message naming the config
    /// field (`emvs.dim_x`, `emvs.packet_size`, `eventor.pe_count`, ..) and
    /// its allowed range.
    pub fn check(&self) -> Option<String> {
        let d = &self.dsi;
        for (n, v) in [("emvs.dim_x", d.dim_x), ("emvs.dim_y", d.dim_y), ("emvs.dim_z", d.dim_z)] {
            if !(1..=super::pe_zi::MAX_DIM).contains(&v) {
                return Some(format!(
                    "field `{n}` = {v} is out of range for the Eventor RTL (allowed 1..={}: voxel coordinates are 8-bit)",
                    super::pe_zi::MAX_DIM
                ));
            }
        }
        if !(1..=MAX_PACKET_SIZE).contains(&self.packet_size) {
            return Some(format!(
                "field `emvs.packet_size` = {} is out of range for the Eventor RTL (allowed 1..={MAX_PACKET_SIZE}: the depth of Buf_E and Buf_I)",
                self.packet_size
            ));
        }
        if !(1..=super::pe_array::MAX_PE_COUNT).contains(&self.pe_count) {
            return Some(format!(
                "field `eventor.pe_count` = {} is out of range (allowed 1..={})",
                self.pe_count,
                super::pe_array::MAX_PE_COUNT
            ));
        }
        let v = &self.vote;
        if !(1..=MAX_MEM_PORTS).contains(&v.mem_ports) {
            return Some(format!("field `eventor.mem_ports` = {} is out of range (allowed 1..={MAX_MEM_PORTS})", v.mem_ports));
        }
        if !CACHE_LINES.contains(&v.cache_lines) || !v.cache_lines.is_power_of_two() {
            return Some(format!(
                "field `eventor.cache_lines` = {} is not allowed (a power of two in {}..={})",
                v.cache_lines,
                CACHE_LINES.start(),
                CACHE_LINES.end()
            ));
        }
        if v.brick.iter().any(|b| !b.is_power_of_two()) || v.brick.iter().product::<u32>() != 16 {
            return Some(format!(
                "field `eventor.brick` = {:?} is not allowed (three powers of two [bx, by, bz] whose product is 16: one 32-byte block of 16-bit scores)",
                v.brick
            ));
        }
        if v.clear == ClearMode::Map && !matches!(v.mem_ports, 1 | 2 | 4) {
            return Some(format!(
                "field `eventor.clear` = \"map\" needs `eventor.mem_ports` in {{1, 2, 4}} (it is {}): each port's validity map holds the \
                 blocks b with b mod mem_ports = port, bit b >> log2(mem_ports), which is the unit's dispatch only for a power of two",
                v.mem_ports
            ));
        }
        None
    }
    /// The top module's name.
    pub fn top_name(&self) -> String {
        format!("{}_eventor", self.prefix)
    }
    /// The vote-stream top's name.
    pub fn votes_top_name(&self) -> String {
        format!("{}_eventor_votes", self.prefix)
    }
    /// Groups of K planes per packet: `ceil(dim_z / K)`.
    pub fn groups(&self) -> u32 {
        self.dsi.dim_z.div_ceil(self.pe_count.max(1))
    }
    /// Width of the vote stream's `tdata`: `32 K`.
    pub fn vote_beat_bits(&self) -> u32 {
        VOTE_LANE_BITS * self.pe_count
    }
}

pub use crate::control::ControlPort;

/// The control inputs of the top `<prefix>_eventor`, as ports (for the
/// AXI4-Lite wrapper of a later issue; `report.json` lists them).
pub const CONTROL_INPUTS: [ControlPort; 4] = [
    (
        "start",
        1,
        "pulse: clears every counter, starts the cycle count of the first packet and lets the packet stream in (s_axis_packets_tready is 0 before the first start)",
    ),
    (
        "clear",
        1,
        "pulse (remembered until done): zero the whole DSI in memory, after every vote taken before the pulse is written and before any vote after it; pulse it before a reference view's first packet, which may follow at once",
    ),
    ("dsi_base", 32, "byte address of the DSI in memory (bits 4:0 ignored: 32-byte blocks); hold it while busy"),
    (
        "map_base",
        32,
        "clear = \"map\" only (unused otherwise): byte address of the block validity maps (bits 6:0 ignored); port q's map is at map_base + q * map_bytes_per_port, bit i (block b = i * mem_ports + q valid since the last clear) is bit i % 8 of byte i / 8; written when the unit falls idle, before busy falls; hold it while busy",
    ),
];

/// The control inputs of the vote-stream top `<prefix>_eventor_votes`.
pub const VOTES_CONTROL_INPUTS: [ControlPort; 1] = [CONTROL_INPUTS[0]];

/// The control outputs of the vote-stream top `<prefix>_eventor_votes`:
/// status and counters. Every counter is a register updated at the clock
/// edge that ends a `done` cycle (read it from the cycle after `done`);
/// totals since the last `start`.
pub const VOTES_CONTROL_OUTPUTS: [ControlPort; 11] = [
    ("busy", 1, "a packet is in the accelerator (a buffer holds one, a controller runs or a vote beat waits)"),
    ("done", 1, "pulse: a packet's end beat left on m_axis_votes in this cycle (its votes all left before it)"),
    ("packets_done", 32, "packets whose end beat has left"),
    ("nonpositive_w", 32, "events dropped with w' <= 0 (docs/eventor-quantization.md, PE_Z0 3), over the done packets"),
    ("canonical_out_of_range", 32, "events dropped with X0 or Y0 outside sQ9.7 (PE_Z0 5), over the done packets"),
    ("votes", 48, "votes that have left on m_axis_votes (valid lanes)"),
    ("framing_errors", 32, "done packets whose tlast came before their last phi_by beat (completed without events or votes)"),
    ("overflow", 1, "sticky since reset: a packet had more than packet_size events (the excess dropped)"),
    ("last_packet_cycles", 32, "cycles from the previous done (or from start, for the first packet) to the last done"),
    ("last_cp_cycles", 32, "the last done packet's canonical projection: cycles from the CP controller taking it to its last canonical point stored in Buf_I"),
    ("last_pp_cycles", 32, "the last done packet's proportional projection: cycles from the PP controller taking it to its end beat issued"),
];

/// The control outputs of the top `<prefix>_eventor`: status and
/// counters. The packet counters are registers updated at the clock edge
/// that ends a `done` cycle (read them from the cycle after `done`); totals
/// since the last `start`.
pub const CONTROL_OUTPUTS: [ControlPort; 17] = [
    ("busy", 1, "a packet is in the accelerator or the vote unit holds votes not yet in memory; 0: the DSI in memory is complete"),
    ("done", 1, "pulse: the vote unit took a packet's end token in this cycle (every vote of the packet is in its cache or on its way to memory)"),
    ("packets_done", 32, "packets whose end token the vote unit has taken"),
    ("nonpositive_w", 32, "events dropped with w' <= 0 (docs/eventor-quantization.md, PE_Z0 3), over the done packets"),
    ("canonical_out_of_range", 32, "events dropped with X0 or Y0 outside sQ9.7 (PE_Z0 5), over the done packets"),
    ("votes", 48, "votes the vote unit has taken"),
    ("framing_errors", 32, "done packets whose tlast came before their last phi_by beat (completed without events or votes)"),
    ("overflow", 1, "sticky since reset: a packet had more than packet_size events (the excess dropped)"),
    ("last_packet_cycles", 32, "cycles from the previous done (or from start, for the first packet) to the last done, not counting the cycles with clearing high"),
    ("last_cp_cycles", 32, "the last done packet's canonical projection: cycles from the CP controller taking it to its last canonical point stored in Buf_I"),
    ("last_pp_cycles", 32, "the last done packet's proportional projection: cycles from the PP controller taking it to its end row issued"),
    ("clearing", 1, "a clear is pending (the votes before it being written) or running"),
    ("last_clear_cycles", 32, "cycles of the last clear, from its pulse to its last write response (clear = \"map\": to the end of the maps' reset scan), both included (the keyframe cost)"),
    ("flush_cycles", 32, "cycles in which the front end held no packet and the vote unit was busy outside clearing: its final flushes and drains"),
    ("block_updates", 48, "block updates the coalescing cache took (a packet row's votes in one 32-byte block)"),
    ("block_rmws", 48, "read-modify-writes of a 32-byte block issued to memory"),
    ("axi_errors", 32, "read beats with RRESP other than OKAY and write responses with an error"),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beats_follow_the_table() {
        let h = [1, -2, 3, 4, 5, 6, 7, 8, -9];
        let phi = vec![Some([10, 11, 12]), None, Some([-1, -2, -3])];
        let b = packet_beats(&h, &phi, 3, &[(-1, 2), (0x1234, -0x100)]);
        assert_eq!(b.len() as u32, header_beats(3) + 2);
        assert_eq!(b[1], (0xffff_fffe, false));
        assert_eq!(b[9], (0b010, false), "plane 1 skipped");
        assert_eq!(&b[10..13], &[(10, false), (11, false), (12, false)]);
        assert_eq!(&b[13..16], &[(0, false), (0, false), (0, false)], "skipped plane sends 0");
        assert_eq!(b[19], (0x0002_ffff, false));
        assert_eq!(b[20], (0xff00_1234, true));
        assert_eq!(b.iter().filter(|x| x.1).count(), 1);
        // no events: tlast on the last phi beat
        let b = packet_beats(&h, &phi, 3, &[]);
        assert_eq!(b.len() as u32, header_beats(3));
        assert_eq!(b.last(), Some(&(-3i32 as u32, true)));
        // 33 planes: two mask words, plane 32 in bit 0 of the second
        let mut phi = vec![Some([0; 3]); 33];
        phi[32] = None;
        let b = packet_beats(&h, &phi, 33, &[]);
        assert_eq!((b[9].0, b[10].0), (0, 1));
    }

    #[test]
    fn vote_lanes_decode() {
        assert_eq!(decode_vote_beat(&[0x8000_0005, 0, 0x8000_0000], 23), Ok(vec![5, 0]));
        assert!(decode_vote_beat(&[0x0000_0005], 23).is_err(), "an address without its valid bit");
        assert!(decode_vote_beat(&[0x8080_0000], 23).is_err(), "a bit above the address");
    }

    #[test]
    fn params_name_their_field() {
        let ok = EventorParams { prefix: "e".into(), dsi: PeZiParams { dim_x: 240, dim_y: 180, dim_z: 100 }, packet_size: 1024, pe_count: 8, vote: VoteParams::default() };
        assert_eq!(ok.check(), None);
        assert_eq!(ok.groups(), 13);
        for (p, field) in [
            (EventorParams { pe_count: 0, ..ok.clone() }, "eventor.pe_count"),
            (EventorParams { pe_count: 33, ..ok.clone() }, "eventor.pe_count"),
            (EventorParams { packet_size: 0, ..ok.clone() }, "emvs.packet_size"),
            (EventorParams { dsi: PeZiParams { dim_x: 257, ..ok.dsi }, ..ok.clone() }, "emvs.dim_x"),
            (EventorParams { vote: VoteParams { mem_ports: 5, ..ok.vote }, ..ok.clone() }, "eventor.mem_ports"),
            (EventorParams { vote: VoteParams { cache_lines: 3000, ..ok.vote }, ..ok.clone() }, "eventor.cache_lines"),
            (EventorParams { vote: VoteParams { cache_lines: 32, ..ok.vote }, ..ok.clone() }, "eventor.cache_lines"),
            (EventorParams { vote: VoteParams { brick: [2, 2, 2], ..ok.vote }, ..ok.clone() }, "eventor.brick"),
            (EventorParams { vote: VoteParams { brick: [3, 1, 16], ..ok.vote }, ..ok.clone() }, "eventor.brick"),
            (EventorParams { vote: VoteParams { mem_ports: 3, clear: ClearMode::Map, ..ok.vote }, ..ok.clone() }, "eventor.clear"),
        ] {
            assert!(p.check().is_some_and(|m| m.contains(field)), "{p:?}");
        }
        for ports in [1, 2, 4] {
            let p = EventorParams { vote: VoteParams { mem_ports: ports, clear: ClearMode::Map, ..ok.vote }, ..ok.clone() };
            assert_eq!(p.check(), None, "{ports} ports");
        }
        assert_eq!(EventorParams { vote: VoteParams { mem_ports: 3, ..ok.vote }, ..ok.clone() }.check(), None);
    }
}
