//! The DSI in memory: the layout Eventor's vote execute unit writes into
//! DRAM and the host reads back, and a plain golden model of the unit's
//! votes on that memory for unit co-simulations.
//!
//! # Rules
//!
//! 1. **Brick** ([`DsiLayout::brick`]): `[bx, by, bz]`, three powers of two
//!    whose product is 16 (`[eventor] brick`, default `[2, 2, 4]`). One brick
//!    is one 32-byte block ([`BLOCK_BYTES`]) of 16 ([`BLOCK_SCORES`]) `u16`
//!    scores, each little-endian.
//! 2. **Grid of blocks**: `BX = ceil(dim_x / bx)`, `BY = ceil(dim_y / by)`,
//!    `BZ = ceil(dim_z / bz)` ([`DsiLayout::grid`]); the DSI has
//!    `BX * BY * BZ` blocks ([`DsiLayout::blocks`]) and takes `32 * blocks`
//!    bytes ([`DsiLayout::bytes`]) from its base address.
//! 3. **Voxel address**: voxel `(x, y, z)` is in block
//!    `(x / bx) + BX * ((y / by) + BY * (z / bz))` ([`DsiLayout::block_of`])
//!    at offset `(x % bx) + bx * ((y % by) + by * (z % bz))`
//!    ([`DsiLayout::offset_of`]); its score is the little-endian `u16` at
//!    byte `base + 32 * block + 2 * offset` ([`DsiLayout::byte_offset`] is
//!    that address less `base`). The map is one-to-one onto the scores of
//!    the blocks that are not padding (property-tested below).
//! 4. **Padding**: where a brick size does not divide a dimension, the last
//!    blocks of that direction hold voxels with `x >= dim_x`, `y >= dim_y` or
//!    `z >= dim_z` ([`DsiLayout::voxel_of`] gives `None` for them). They exist
//!    in memory, are 0 after a clear and are never voted on; the host never
//!    reads them ([`DsiLayout::read_back`]).
//! 5. **Votes** ([`DsiLayout::execute_votes`], the golden model of the vote
//!    execute unit): each vote to a voxel adds 1 to its score, saturating:
//!    a voxel starting at `s` with `n` votes ends at `min(s + n, 65535)`.
//!    Nothing else in memory changes.
//! 6. **Validity maps** (`[eventor] clear = "map"`): with `P` memory ports
//!    (`P` in {1, 2, 4}), block `b` belongs to port `q = b mod P` and is
//!    bit `i = b / P` of port `q`'s map ([`DsiLayout::map_bit_of`]). Every
//!    port's map has `ceil(blocks / P)` bits, rounded up to whole 128-byte
//!    pieces: `map_bytes_per_port = 128 * ceil(ceil(blocks / P) / 1024)`
//!    ([`DsiLayout::map_bytes_per_port`]); port `q`'s map starts at
//!    `map_base + q * map_bytes_per_port` (`map_base` a multiple of 128),
//!    and bit `i` is bit `i % 8` of its byte `i / 8` (little-endian, so
//!    64-bit word `w` holds bits `64 w ..= 64 w + 63`). A bit of 1: the
//!    block holds the scores written since the last clear; 0: the block's
//!    scores are all 0, whatever its bytes hold ([`DsiLayout::read_back_with_map`]).
//!    The bits past `ceil(blocks / P)` are 0 and not read.
//!
//! The default config, `240 x 180 x 100` with `[2, 2, 4]`, has
//! `120 x 90 x 25 = 270,000` blocks, `8,640,000` bytes, no padding. With a
//! base that is a multiple of 32, a brick is exactly one DDR block of the
//! DRAM model (`block_bytes` 32): the votes that fall in one brick can share
//! one read and one write slot.
//!
//! Memory regions are given as a byte slice with the address of its first
//! byte (`mem_base`, as the DRAM model's memory image), and the DSI's base
//! address (`dsi_base`); the DSI must lie inside the slice.

use crate::dsi::{Dsi, DsiShape};

/// Bytes of one brick: one DDR block.
pub const BLOCK_BYTES: usize = 32;
/// Scores of one brick (`u16` each).
pub const BLOCK_SCORES: usize = BLOCK_BYTES / 2;

/// The DSI's layout in memory (the module doc's rules).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DsiLayout {
    /// The DSI's dimensions.
    pub shape: DsiShape,
    /// The brick `[bx, by, bz]` of one 32-byte block.
    pub brick: [usize; 3],
}

impl DsiLayout {
    /// The layout of a DSI of `shape` in bricks of `brick`: an error naming
    /// `eventor.brick` and the allowed values unless `brick` is three powers
    /// of two whose product is 16 (rule 1), an error when a dimension is 0 or
    /// the DSI's bytes overflow `usize`.
    pub fn new(shape: DsiShape, brick: [usize; 3]) -> Result<Self, String> {
        if brick.iter().any(|b| !b.is_power_of_two()) || brick.iter().product::<usize>() != BLOCK_SCORES {
            return Err(format!(
                "field `eventor.brick` = {brick:?} is not allowed \
                 (three powers of two [bx, by, bz] whose product is 16: one 32-byte block of 16-bit scores)"
            ));
        }
        if shape.dim_x == 0 || shape.dim_y == 0 || shape.dim_z == 0 {
            return Err(format!(
                "the DSI {} x {} x {} has no voxel (every dimension must be at least 1)",
                shape.dim_x, shape.dim_y, shape.dim_z
            ));
        }
        let layout = DsiLayout { shape, brick };
        let [bx, by, bz] = layout.grid();
        bx.checked_mul(by).and_then(|n| n.checked_mul(bz)).and_then(|n| n.checked_mul(BLOCK_BYTES)).ok_or_else(|| {
            format!("the DSI {} x {} x {} is too large to address", shape.dim_x, shape.dim_y, shape.dim_z)
        })?;
        Ok(layout)
    }

    /// `[BX, BY, BZ]`: the blocks along x, y and z (rule 2).
    pub fn grid(&self) -> [usize; 3] {
        let s = self.shape;
        [s.dim_x.div_ceil(self.brick[0]), s.dim_y.div_ceil(self.brick[1]), s.dim_z.div_ceil(self.brick[2])]
    }

    /// The DSI's blocks, `BX * BY * BZ` (rule 2).
    pub fn blocks(&self) -> usize {
        self.grid().iter().product()
    }

    /// The DSI's bytes, `32 * blocks` (rule 2).
    pub fn bytes(&self) -> usize {
        BLOCK_BYTES * self.blocks()
    }

    /// The block of voxel `(x, y, z)`: `(x / bx) + BX * ((y / by) + BY * (z / bz))`
    /// (rule 3).
    pub fn block_of(&self, x: usize, y: usize, z: usize) -> usize {
        let [gx, gy, _] = self.grid();
        let [bx, by, bz] = self.brick;
        x / bx + gx * (y / by + gy * (z / bz))
    }

    /// The offset of voxel `(x, y, z)` in its block, 0..16:
    /// `(x % bx) + bx * ((y % by) + by * (z % bz))` (rule 3).
    pub fn offset_of(&self, x: usize, y: usize, z: usize) -> usize {
        let [bx, by, bz] = self.brick;
        x % bx + bx * (y % by + by * (z % bz))
    }

    /// The address of voxel `(x, y, z)`'s score less the DSI's base:
    /// `32 * block + 2 * offset` (rule 3).
    pub fn byte_offset(&self, x: usize, y: usize, z: usize) -> usize {
        BLOCK_BYTES * self.block_of(x, y, z) + 2 * self.offset_of(x, y, z)
    }

    /// The voxel at offset `offset` of block `block` (the inverse of
    /// [`block_of`](Self::block_of) and [`offset_of`](Self::offset_of)):
    /// `None` for a padding voxel (rule 4), a block past the DSI or an
    /// offset of 16 or more.
    pub fn voxel_of(&self, block: usize, offset: usize) -> Option<(usize, usize, usize)> {
        let [gx, gy, gz] = self.grid();
        let [bx, by, _] = self.brick;
        if block >= self.blocks() || offset >= BLOCK_SCORES {
            return None;
        }
        let (cx, cy, cz) = (block % gx, (block / gx) % gy, block / (gx * gy));
        debug_assert!(cz < gz);
        let (ox, oy, oz) = (offset % bx, (offset / bx) % by, offset / (bx * by));
        let (x, y, z) = (cx * bx + ox, cy * by + oy, cz * self.brick[2] + oz);
        let s = self.shape;
        (x < s.dim_x && y < s.dim_y && z < s.dim_z).then_some((x, y, z))
    }

    /// The DSI's bytes inside `mem` (whose first byte is at address
    /// `mem_base`) for a DSI at `dsi_base`; the error says where the DSI and
    /// the memory are when it does not lie inside.
    fn region(&self, mem_len: usize, mem_base: u64, dsi_base: u64) -> Result<std::ops::Range<usize>, String> {
        let bytes = self.bytes();
        let outside = || {
            format!(
                "the DSI at 0x{dsi_base:x}..0x{:x} ({bytes} bytes) is not inside the memory at 0x{mem_base:x}..0x{:x} \
                 ({mem_len} bytes)",
                u128::from(dsi_base) + bytes as u128,
                u128::from(mem_base) + mem_len as u128
            )
        };
        let start = dsi_base.checked_sub(mem_base).and_then(|d| usize::try_from(d).ok()).ok_or_else(outside)?;
        let end = start.checked_add(bytes).filter(|&e| e <= mem_len).ok_or_else(outside)?;
        Ok(start..end)
    }

    /// The DSI read from memory (rule 3; padding is not read): `mem` holds
    /// the bytes from address `mem_base` on, the DSI starts at `dsi_base`.
    /// An error when the DSI does not lie inside `mem`.
    pub fn read_back(&self, mem: &[u8], mem_base: u64, dsi_base: u64) -> Result<Dsi<u16>, String> {
        let r = self.region(mem.len(), mem_base, dsi_base)?;
        let m = &mem[r];
        let s = self.shape;
        let mut dsi = Dsi::new(s);
        let data = dsi.data_mut();
        for z in 0..s.dim_z {
            for y in 0..s.dim_y {
                for x in 0..s.dim_x {
                    let a = self.byte_offset(x, y, z);
                    data[s.index(x, y, z)] = u16::from_le_bytes([m[a], m[a + 1]]);
                }
            }
        }
        Ok(dsi)
    }

    /// Port and bit of block `block` in the validity maps of `ports` ports
    /// (rule 6): `(block mod ports, block / ports)`.
    pub fn map_bit_of(&self, block: usize, ports: usize) -> (usize, usize) {
        (block % ports, block / ports)
    }

    /// Bytes of each port's validity map (rule 6):
    /// `128 * ceil(ceil(blocks / ports) / 1024)`, at least 128.
    pub fn map_bytes_per_port(&self, ports: usize) -> usize {
        128 * self.blocks().div_ceil(ports.max(1)).div_ceil(1024).max(1)
    }

    /// Bytes of all the maps of `ports` ports: `ports * map_bytes_per_port`.
    pub fn map_bytes(&self, ports: usize) -> usize {
        ports * self.map_bytes_per_port(ports)
    }

    /// The DSI read from memory through the validity maps at `map_base`
    /// of `ports` ports (rule 6): a block whose bit is 0 reads as all 0,
    /// the others as [`read_back`](Self::read_back). An error when `ports`
    /// is not 1, 2 or 4, `map_base` is not a multiple of 128, or the DSI or
    /// the maps do not lie inside `mem`.
    pub fn read_back_with_map(
        &self,
        mem: &[u8],
        mem_base: u64,
        dsi_base: u64,
        map_base: u64,
        ports: usize,
    ) -> Result<Dsi<u16>, String> {
        if !matches!(ports, 1 | 2 | 4) {
            return Err(format!("validity maps of {ports} ports (allowed 1, 2 or 4: `eventor.clear` = \"map\")"));
        }
        if map_base % 128 != 0 {
            return Err(format!("the validity maps' base 0x{map_base:x} is not a multiple of 128"));
        }
        let map_len = self.map_bytes(ports) as u64;
        let start = map_base
            .checked_sub(mem_base)
            .and_then(|d| usize::try_from(d).ok())
            .filter(|&s| s.checked_add(map_len as usize).is_some_and(|e| e <= mem.len()))
            .ok_or_else(|| {
                format!(
                    "the validity maps at 0x{map_base:x}..0x{:x} ({map_len} bytes) are not inside the memory at 0x{mem_base:x}..0x{:x} \
                     ({} bytes)",
                    u128::from(map_base) + u128::from(map_len),
                    u128::from(mem_base) + mem.len() as u128,
                    mem.len()
                )
            })?;
        let mut dsi = self.read_back(mem, mem_base, dsi_base)?;
        let per_port = self.map_bytes_per_port(ports);
        let s = self.shape;
        let data = dsi.data_mut();
        for z in 0..s.dim_z {
            for y in 0..s.dim_y {
                for x in 0..s.dim_x {
                    let (q, i) = self.map_bit_of(self.block_of(x, y, z), ports);
                    if mem[start + q * per_port + i / 8] >> (i % 8) & 1 == 0 {
                        data[s.index(x, y, z)] = 0;
                    }
                }
            }
        }
        Ok(dsi)
    }

    /// Writes `dsi`'s scores into memory (rule 3), leaving padding and
    /// everything outside the DSI untouched. An error when the DSI does not
    /// lie inside `mem` or `dsi`'s shape is not the layout's.
    pub fn write(&self, dsi: &Dsi<u16>, mem: &mut [u8], mem_base: u64, dsi_base: u64) -> Result<(), String> {
        if dsi.shape() != self.shape {
            return Err(format!("a DSI of shape {:?} written with the layout of {:?}", dsi.shape(), self.shape));
        }
        let r = self.region(mem.len(), mem_base, dsi_base)?;
        let m = &mut mem[r];
        let s = self.shape;
        for z in 0..s.dim_z {
            for y in 0..s.dim_y {
                for x in 0..s.dim_x {
                    let a = self.byte_offset(x, y, z);
                    m[a..a + 2].copy_from_slice(&dsi.get(x, y, z).to_le_bytes());
                }
            }
        }
        Ok(())
    }

    /// The golden model of the vote execute unit (rule 5): each vote
    /// `(x, y, z)` adds 1 to that voxel's score in memory, saturating at
    /// 65535, whatever the order. An error, before anything is written, when
    /// a vote is outside the DSI or the DSI does not lie inside `mem`.
    pub fn execute_votes(
        &self,
        mem: &mut [u8],
        mem_base: u64,
        dsi_base: u64,
        votes: &[(usize, usize, usize)],
    ) -> Result<(), String> {
        let r = self.region(mem.len(), mem_base, dsi_base)?;
        let s = self.shape;
        if let Some(v) = votes.iter().find(|&&(x, y, z)| x >= s.dim_x || y >= s.dim_y || z >= s.dim_z) {
            return Err(format!("a vote to voxel {v:?} is outside the DSI {} x {} x {}", s.dim_x, s.dim_y, s.dim_z));
        }
        let m = &mut mem[r];
        for &(x, y, z) in votes {
            let a = self.byte_offset(x, y, z);
            let score = u16::from_le_bytes([m[a], m[a + 1]]).saturating_add(1);
            m[a..a + 2].copy_from_slice(&score.to_le_bytes());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn shape(dim_x: usize, dim_y: usize, dim_z: usize) -> DsiShape {
        DsiShape { dim_x, dim_y, dim_z }
    }

    /// The bricks of rule 1: every `[2^a, 2^b, 2^c]` with `a + b + c = 4`.
    fn all_bricks() -> Vec<[usize; 3]> {
        let mut v = Vec::new();
        for a in 0..=4 {
            for b in 0..=4 - a {
                v.push([1 << a, 1 << b, 1 << (4 - a - b)]);
            }
        }
        v
    }

    #[test]
    fn the_default_config_is_270000_blocks() {
        let l = DsiLayout::new(shape(240, 180, 100), [2, 2, 4]).unwrap();
        assert_eq!(l.grid(), [120, 90, 25]);
        assert_eq!(l.blocks(), 270_000);
        assert_eq!(l.bytes(), 8_640_000);
        assert_eq!(l.byte_offset(0, 0, 0), 0);
        // (1, 1, 3): offset 1 + 2 (1 + 2 * 3) = 15, the block's last score
        assert_eq!((l.block_of(1, 1, 3), l.offset_of(1, 1, 3)), (0, 15));
        // (2, 0, 0): the next block along x
        assert_eq!(l.byte_offset(2, 0, 0), 32);
        // (0, 2, 0): the next row of blocks, BX = 120 blocks on
        assert_eq!(l.block_of(0, 2, 0), 120);
        // (0, 0, 4): the next slab, BX * BY = 10800 blocks on
        assert_eq!(l.block_of(0, 0, 4), 10_800);
        // the last voxel is the last score of the last block
        assert_eq!(l.byte_offset(239, 179, 99), 8_640_000 - 2);
    }

    #[test]
    fn padding_rounds_the_grid_up() {
        let l = DsiLayout::new(shape(5, 3, 1), [4, 2, 2]).unwrap();
        assert_eq!(l.grid(), [2, 2, 1]);
        assert_eq!(l.bytes(), 128);
        assert_eq!(l.voxel_of(1, 0), Some((4, 0, 0)));
        assert_eq!(l.voxel_of(1, 1), None); // x = 5
        assert_eq!(l.voxel_of(2, 0), Some((0, 2, 0)));
        assert_eq!(l.voxel_of(2, 4), None); // y = 3
        assert_eq!(l.voxel_of(0, 8), None); // z = 1
        assert_eq!(l.voxel_of(4, 0), None); // past the last block
        assert_eq!(l.voxel_of(0, 16), None);
    }

    #[test]
    fn bad_bricks_name_the_field_and_the_allowed_values() {
        for b in [[2, 2, 2], [3, 1, 16], [0, 4, 4], [1, 1, 32], [16, 1, 2]] {
            let e = DsiLayout::new(shape(4, 4, 4), b).unwrap_err();
            assert!(e.contains("eventor.brick") && e.contains("powers of two") && e.contains("16"), "{e}");
        }
        for b in all_bricks() {
            DsiLayout::new(shape(1, 1, 1), b).unwrap();
        }
        assert_eq!(all_bricks().len(), 15);
        assert!(DsiLayout::new(shape(0, 4, 4), [2, 2, 4]).unwrap_err().contains("no voxel"));
        assert!(DsiLayout::new(shape(usize::MAX, 4, 4), [1, 1, 16]).unwrap_err().contains("too large"));
    }

    #[test]
    fn the_region_must_lie_inside_the_memory() {
        let l = DsiLayout::new(shape(4, 4, 4), [2, 2, 4]).unwrap();
        assert_eq!(l.bytes(), 128);
        let mem = vec![0u8; 160];
        l.read_back(&mem, 0x1000, 0x1000).unwrap();
        l.read_back(&mem, 0x1000, 0x1020).unwrap();
        for base in [0x0fff, 0x1021, 0] {
            let e = l.read_back(&mem, 0x1000, base).unwrap_err();
            assert!(e.contains(&format!("0x{base:x}")) && e.contains("0x1000..0x10a0"), "{e}");
        }
        let mut mem = mem;
        assert!(l.execute_votes(&mut mem, 0x1000, 0x1021, &[(0, 0, 0)]).is_err());
        assert!(l.write(&Dsi::new(l.shape), &mut mem, 0x1000, 0x2000).is_err());
        assert!(l.write(&Dsi::new(shape(4, 4, 3)), &mut mem, 0x1000, 0x1000).unwrap_err().contains("shape"));
        assert!(l.read_back(&[], u64::MAX, u64::MAX).is_err());
    }

    #[test]
    fn votes_saturate_exactly() {
        let l = DsiLayout::new(shape(3, 3, 5), [1, 4, 4]).unwrap();
        let mut dsi = Dsi::new(l.shape);
        dsi.data_mut()[l.shape.index(2, 2, 4)] = 65530;
        dsi.data_mut()[l.shape.index(1, 0, 0)] = 65535;
        let mut mem = vec![0u8; l.bytes()];
        l.write(&dsi, &mut mem, 0, 0).unwrap();
        let mut votes = vec![(2, 2, 4); 10];
        votes.extend([(1, 0, 0), (0, 1, 2), (0, 1, 2)]);
        l.execute_votes(&mut mem, 0, 0, &votes).unwrap();
        let got = l.read_back(&mem, 0, 0).unwrap();
        assert_eq!(got.get(2, 2, 4), 65535);
        assert_eq!(got.get(1, 0, 0), 65535);
        assert_eq!(got.get(0, 1, 2), 2);
        // 65530 + 5 votes is not saturated
        let mut mem2 = vec![0u8; l.bytes()];
        l.write(&dsi, &mut mem2, 0, 0).unwrap();
        l.execute_votes(&mut mem2, 0, 0, &[(2, 2, 4); 5]).unwrap();
        assert_eq!(l.read_back(&mem2, 0, 0).unwrap().get(2, 2, 4), 65535);
        l.execute_votes(&mut mem2, 0, 0, &[]).unwrap();
        let mut mem3 = vec![0u8; l.bytes()];
        l.write(&dsi, &mut mem3, 0, 0).unwrap();
        l.execute_votes(&mut mem3, 0, 0, &[(2, 2, 4); 4]).unwrap();
        assert_eq!(l.read_back(&mem3, 0, 0).unwrap().get(2, 2, 4), 65534);
        // the score is little-endian at its byte address
        let a = l.byte_offset(2, 2, 4);
        assert_eq!(&mem3[a..a + 2], &[0xfe, 0xff]);
        // a vote outside the DSI changes nothing
        let before = mem3.clone();
        assert!(l.execute_votes(&mut mem3, 0, 0, &[(0, 0, 0), (3, 0, 0)]).unwrap_err().contains("(3, 0, 0)"));
        assert_eq!(mem3, before);
    }

    /// Sets bit `valid(block)` of every block in maps of `ports` ports at
    /// `map_at` (an offset into `mem`), per rule 6, written from the rule.
    fn write_map(l: &DsiLayout, mem: &mut [u8], map_at: usize, ports: usize, valid: &dyn Fn(usize) -> bool) {
        let per = l.map_bytes_per_port(ports);
        mem[map_at..map_at + ports * per].fill(0);
        for b in 0..l.blocks() {
            if valid(b) {
                let (q, i) = (b % ports, b / ports);
                mem[map_at + q * per + i / 8] |= 1 << (i % 8);
            }
        }
    }

    #[test]
    fn maps_hide_the_blocks_not_written_since_the_clear() {
        // 240 x 180 x 100 in [1, 1, 16]: 302,400 blocks, 75,600 bits per port on 4 ports, 74 pieces of 128 bytes
        let big = DsiLayout::new(shape(240, 180, 100), [1, 1, 16]).unwrap();
        assert_eq!(big.blocks(), 302_400);
        assert_eq!(big.map_bytes_per_port(4), 128 * 74);
        assert_eq!(big.map_bytes_per_port(1), 128 * 296);
        assert_eq!(big.map_bit_of(302_399, 4), (3, 75_599));
        // 4 x 4 x 8 in [2, 2, 4]: 2 x 2 x 2 = 8 blocks; 2 ports: blocks 0, 2, 4, 6 on port 0
        let l = DsiLayout::new(shape(4, 4, 8), [2, 2, 4]).unwrap();
        assert_eq!(l.map_bytes_per_port(2), 128);
        let (dsi_at, map_at) = (0usize, 256usize);
        let mut mem = vec![0x11u8; 512];
        // block 5 (x 2..4, y 0..2, z 4..8) is port 1's bit 2: byte 128, bit 2
        mem[map_at..].fill(0);
        mem[map_at + 128] = 0b100;
        let got = l.read_back_with_map(&mem, 0x1000, 0x1000 + dsi_at as u64, 0x1000 + map_at as u64, 2).unwrap();
        assert_eq!(l.block_of(3, 1, 7), 5);
        for z in 0..8 {
            for y in 0..4 {
                for x in 0..4 {
                    let want = if l.block_of(x, y, z) == 5 { 0x1111 } else { 0 };
                    assert_eq!(got.get(x, y, z), want, "({x}, {y}, {z})");
                }
            }
        }
        // every bit set: the plain read-back
        write_map(&l, &mut mem, map_at, 2, &|_| true);
        assert_eq!(l.read_back_with_map(&mem, 0, 0, map_at as u64, 2).unwrap(), l.read_back(&mem, 0, 0).unwrap());
        // errors: ports, alignment, maps outside the memory
        assert!(l.read_back_with_map(&mem, 0, 0, 256, 3).unwrap_err().contains("3 ports"));
        assert!(l.read_back_with_map(&mem, 0, 0, 64, 2).unwrap_err().contains("multiple of 128"));
        assert!(l.read_back_with_map(&mem, 0, 0, 384, 2).unwrap_err().contains("not inside"));
        assert!(l.read_back_with_map(&mem, 0x1000, 0x1000, 0x80, 2).unwrap_err().contains("not inside"));
    }

    fn layout_strategy() -> impl Strategy<Value = DsiLayout> {
        (1usize..=40, 1usize..=40, 1usize..=40, 0usize..15).prop_map(|(x, y, z, b)| {
            DsiLayout::new(shape(x, y, z), all_bricks()[b]).unwrap()
        })
    }

    proptest! {
        #[test]
        fn the_map_is_one_to_one_and_in_range(l in layout_strategy()) {
            let s = l.shape;
            let mut seen = vec![false; l.blocks() * BLOCK_SCORES];
            for z in 0..s.dim_z {
                for y in 0..s.dim_y {
                    for x in 0..s.dim_x {
                        let (b, o) = (l.block_of(x, y, z), l.offset_of(x, y, z));
                        prop_assert!(b < l.blocks() && o < BLOCK_SCORES);
                        prop_assert_eq!(l.byte_offset(x, y, z), 32 * b + 2 * o);
                        prop_assert_eq!(l.voxel_of(b, o), Some((x, y, z)));
                        let k = b * BLOCK_SCORES + o;
                        prop_assert!(!seen[k], "two voxels at block {} offset {}", b, o);
                        seen[k] = true;
                    }
                }
            }
            // every other score of the blocks is padding
            for (k, &used) in seen.iter().enumerate() {
                prop_assert_eq!(l.voxel_of(k / BLOCK_SCORES, k % BLOCK_SCORES).is_some(), used);
            }
        }

        #[test]
        fn write_then_read_back_is_the_identity(l in layout_strategy(), seed in any::<u64>(), pad in 0usize..3) {
            let mut dsi = Dsi::new(l.shape);
            let mut r = seed;
            for v in dsi.data_mut() {
                r = r.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                *v = (r >> 48) as u16;
            }
            let (mem_base, dsi_base) = (0x8000_0000u64, 0x8000_0000u64 + 32 * pad as u64);
            let mut mem = vec![0xa5u8; l.bytes() + 64 * pad];
            l.write(&dsi, &mut mem, mem_base, dsi_base).unwrap();
            prop_assert_eq!(&l.read_back(&mem, mem_base, dsi_base).unwrap(), &dsi);
            // padding and the bytes around the DSI are untouched
            let start = 32 * pad;
            prop_assert!(mem[..start].iter().chain(&mem[start + l.bytes()..]).all(|&b| b == 0xa5));
            for k in 0..l.blocks() * BLOCK_SCORES {
                if l.voxel_of(k / BLOCK_SCORES, k % BLOCK_SCORES).is_none() {
                    prop_assert_eq!(&mem[start + 2 * k..start + 2 * k + 2], &[0xa5, 0xa5]);
                }
            }
        }

        #[test]
        fn the_map_zeroes_exactly_the_invalid_blocks(
            l in layout_strategy(),
            seed in any::<u64>(),
            ports in prop::sample::select(vec![1usize, 2, 4]),
            density in 0u64..=4,
        ) {
            let mut r = seed;
            let mut next = move || {
                r = r.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                r >> 33
            };
            // random bytes everywhere: DSI, maps and the bytes after them
            let map_at = l.bytes().div_ceil(128) * 128 + 128;
            let mut mem: Vec<u8> = (0..map_at + l.map_bytes(ports) + 64).map(|_| next() as u8).collect();
            let valid: Vec<bool> = (0..l.blocks()).map(|_| next() % 4 < density).collect();
            write_map(&l, &mut mem, map_at, ports, &|b| valid[b]);
            let (mem_base, dsi_base) = (0x4000_0000u64, 0x4000_0000u64);
            let got = l.read_back_with_map(&mem, mem_base, dsi_base, mem_base + map_at as u64, ports).unwrap();
            let plain = l.read_back(&mem, mem_base, dsi_base).unwrap();
            let s = l.shape;
            for z in 0..s.dim_z {
                for y in 0..s.dim_y {
                    for x in 0..s.dim_x {
                        let want = if valid[l.block_of(x, y, z)] { plain.get(x, y, z) } else { 0 };
                        prop_assert_eq!(got.get(x, y, z), want);
                    }
                }
            }
        }

        #[test]
        fn votes_add_one_each_saturating_and_touch_nothing_else(
            l in layout_strategy(),
            picks in proptest::collection::vec((any::<usize>(), 1usize..=40), 0..100),
            near in any::<bool>(),
        ) {
            let s = l.shape;
            let mut dsi = Dsi::new(s);
            if near {
                for (i, v) in dsi.data_mut().iter_mut().enumerate() {
                    *v = 65500 + (i % 36) as u16;
                }
            }
            // each pick: a voxel and how many votes it gets in a row
            let votes: Vec<_> = picks
                .iter()
                .flat_map(|&(i, n)| {
                    let i = i % s.len();
                    std::iter::repeat((i % s.dim_x, (i / s.dim_x) % s.dim_y, i / s.plane_len())).take(n)
                })
                .collect();
            let mut mem = vec![0x5au8; l.bytes()];
            l.write(&dsi, &mut mem, 0, 0).unwrap();
            l.execute_votes(&mut mem, 0, 0, &votes).unwrap();
            let mut want = dsi.clone();
            let mut count = vec![0u64; s.len()];
            for &(x, y, z) in &votes {
                count[s.index(x, y, z)] += 1;
            }
            for (v, &n) in want.data_mut().iter_mut().zip(&count) {
                *v = (u64::from(*v) + n).min(65535) as u16;
            }
            prop_assert_eq!(&l.read_back(&mem, 0, 0).unwrap(), &want);
            for k in 0..l.blocks() * BLOCK_SCORES {
                if l.voxel_of(k / BLOCK_SCORES, k % BLOCK_SCORES).is_none() {
                    prop_assert_eq!(&mem[2 * k..2 * k + 2], &[0x5a, 0x5a]);
                }
            }
        }
    }
}
