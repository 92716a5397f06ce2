//! Image tessellation (`<name>_tessellation`): the best corner of each tile,
//! Piat et al. section 6.1.2, specified in `docs/tessellation.md`.
//!
//! The block reads the detector's per-pixel results in raster order. It keeps
//! its own position counters, restarted by the result of pixel `(0, 0)`
//! (`first`). The tile being scanned is held in registers (`cur`). One memory
//! word per tile column keeps that column's best so far in the current tile
//! row (`found`, `x`, `y`, `score`: equation 6). When the scan leaves a tile
//! on a line, the tile's word is written back and the next tile's word is
//! read, one pixel ahead of its use. The read and the write of one clock edge
//! are at different addresses whenever there are two tile columns or more. A
//! single tile column needs no memory: `cur` carries over from line to line.
//!
//! A tile's result leaves with pixel `(xe, ye)`, where `xe = clamp(W-4, x0,
//! x1)` and likewise `ye`, once no later pixel of the tile can be a corner.
//!
//! Stages: one (the input registers); the result is combinational from them.

use slamhdl_hdl::blocks::stream::Field;
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Overflow, Round, Ty, Val};

use crate::corner::SCORE_BITS;

/// Register stages of the tessellation module.
pub const LATENCY: u32 = 1;

/// The tile grid parameters.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TileParams {
    /// Tile width in pixels, 1 ..= 4096.
    pub tile_width: u32,
    /// Tile height in pixels, 1 ..= 4096.
    pub tile_height: u32,
}

impl TileParams {
    /// Whether the grid is legal for a `width x height` image: at most 256
    /// tile columns and 4096 tiles.
    pub fn check(&self, width: u32, height: u32) -> Result<(), String> {
        if !(1..=4096).contains(&self.tile_width) || !(1..=4096).contains(&self.tile_height) {
            return Err(format!("tile size {}x{} outside 1..=4096", self.tile_width, self.tile_height));
        }
        let g = TileGeometry::new(width, height, self);
        if g.cols > 256 || g.cols * g.rows > 4096 {
            return Err(format!("{} x {} tiles: at most 256 columns and 4096 tiles", g.cols, g.rows));
        }
        Ok(())
    }
}

/// The grid of a frame, and the widths of the tile stream's fields.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TileGeometry {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Tile width.
    pub tile_width: u32,
    /// Tile height.
    pub tile_height: u32,
    /// Tile columns, `ceil(W / tile_width)`.
    pub cols: u32,
    /// Tile rows, `ceil(H / tile_height)`.
    pub rows: u32,
}

/// Bits to hold the values `0 ..= n` (at least one).
fn bits_for(n: u32) -> u32 {
    (32 - n.leading_zeros()).max(1)
}

impl TileGeometry {
    /// The grid of a `width x height` frame.
    pub fn new(width: u32, height: u32, t: &TileParams) -> TileGeometry {
        let cols = width.div_ceil(t.tile_width.max(1));
        let rows = height.div_ceil(t.tile_height.max(1));
        TileGeometry { width, height, tile_width: t.tile_width, tile_height: t.tile_height, cols, rows }
    }
    /// The emission pixel of tile `(row, col)`.
    pub fn emission_pixel(&self, row: u32, col: u32) -> (u32, u32) {
        let x0 = col * self.tile_width;
        let x1 = ((col + 1) * self.tile_width).min(self.width) - 1;
        let y0 = row * self.tile_height;
        let y1 = ((row + 1) * self.tile_height).min(self.height) - 1;
        ((self.width - 4).clamp(x0, x1), (self.height - 4).clamp(y0, y1))
    }
    /// Widths of x, y, col and row.
    pub fn widths(&self) -> (u32, u32, u32, u32) {
        (bits_for(self.width - 1), bits_for(self.height - 1), bits_for(self.cols - 1), bits_for(self.rows - 1))
    }
    /// The fields of the tile stream, from bit 0.
    pub fn fields(&self) -> Vec<Field> {
        let (xw, yw, cw, rw) = self.widths();
        vec![
            Field::new("score", Ty::u(SCORE_BITS)),
            Field::new("x", Ty::u(xw)),
            Field::new("y", Ty::u(yw)),
            Field::new("found", Ty::bit()),
            Field::new("col", Ty::u(cw)),
            Field::new("row", Ty::u(rw)),
        ]
    }
    /// Bits of memory, equation 6 (plus the found bit); 0 for one column.
    pub fn memory_bits(&self) -> u32 {
        let (xw, yw, _, _) = self.widths();
        if self.cols == 1 {
            0
        } else {
            self.cols * (xw + yw + SCORE_BITS + 1)
        }
    }
}

/// A counter `0 ..= last` with wrap, as (next value, at-last flag).
fn wrap_inc(v: &Val, bits: u32, last: u32) -> (Val, Val) {
    let at_last = v.equals(&Val::uint(bits, last as u128));
    let inc = (v + Val::uint(1, 1)).quantize(Ty::u(bits), Round::Floor, Overflow::Wrap);
    (mux(&at_last, &Val::uint(bits, 0), &inc), at_last)
}

/// `v == k || (edge && v < k) || (start && v > k)`: the emission condition
/// along one axis for the clamp of `k` into the tile.
fn emission_axis(v: &Val, bits: u32, k: u32, start: &Val, end: &Val) -> Val {
    let kk = Val::uint(bits, k as u128);
    &(&v.equals(&kk) | &(end & &v.lt(&kk))) | &(start & &v.gt(&kk))
}

/// The tessellation module for a `width x height` frame.
pub fn build(prefix: &str, width: u32, height: u32, t: &TileParams) -> Result<Design, ElabError> {
    build_with_payload(prefix, width, height, t, 0)
}

/// [`build`] with a payload of `payload_bits` (0: none) that travels with
/// each corner: input `payload`, kept with the tile's best corner (in `cur`
/// and the memory) and sent as `tile_payload` (0 when the tile has no
/// corner). The SLAM front end's payload is the corner's descriptor.
pub fn build_with_payload(
    prefix: &str,
    width: u32,
    height: u32,
    t: &TileParams,
    payload_bits: u32,
) -> Result<Design, ElabError> {
    let g = TileGeometry::new(width, height, t);
    let (xw, yw, cw, rw) = g.widths();
    let (txw, tyw) = (bits_for(t.tile_width - 1), bits_for(t.tile_height - 1));
    let sw = SCORE_BITS;
    let mut m = ModuleBuilder::new(&format!("{prefix}_tessellation"));
    m.set_doc(&format!(
        "Tessellation: the best corner of each {}x{} tile, a {}x{} grid (docs/tessellation.md).",
        t.tile_width, t.tile_height, g.cols, g.rows
    ));
    m.set_latency(LATENCY);
    let ce = m.input("ce", Ty::bit());
    let valid = m.input("valid", Ty::bit());
    let corner = m.input("corner", Ty::bit());
    let score = m.input("score", Ty::u(sw));
    let first = m.input("first", Ty::bit());
    let payload = (payload_bits > 0).then(|| m.input("payload", Ty::u(payload_bits)));

    // input registers
    let v = m.register("valid_r", &valid, Some(&ce), Some(0));
    let corner = m.register("corner_r", &corner, Some(&ce), None);
    let score = m.register("score_r", &score, Some(&ce), None);
    let first = m.register("first_r", &first, Some(&ce), None);
    let payload = payload.map(|v| m.register("payload_r", &v, Some(&ce), None));
    let step = m.name("step", &(&v & &ce));

    // position counters; the result of pixel (0, 0) restarts them
    let x = m.reg("x", Ty::u(xw), Some(0));
    let y = m.reg("y", Ty::u(yw), Some(0));
    let tx = m.reg("in_tile_x", Ty::u(txw), Some(0));
    let ty = m.reg("in_tile_y", Ty::u(tyw), Some(0));
    let col = m.reg("col", Ty::u(cw), Some(0));
    let row = m.reg("row", Ty::u(rw), Some(0));
    let at = |r: &slamhdl_hdl::Reg, bits: u32| mux(&first, &Val::uint(bits, 0), &r.q());
    let px = m.name("pos_x", &at(&x, xw));
    let py = m.name("pos_y", &at(&y, yw));
    let ptx = m.name("pos_in_tile_x", &at(&tx, txw));
    let pty = m.name("pos_in_tile_y", &at(&ty, tyw));
    let pc = m.name("pos_col", &at(&col, cw));
    let pr = m.name("pos_row", &at(&row, rw));
    let (nx, x_end) = wrap_inc(&px, xw, width - 1);
    let (ntx, tx_last) = wrap_inc(&ptx, txw, t.tile_width - 1);
    let tile_end_x = m.name("tile_end_x", &(&tx_last | &x_end));
    let tile_start_x = m.name("tile_start_x", &ptx.is_zero());
    let (ny, y_end) = wrap_inc(&py, yw, height - 1);
    let (nty, ty_last) = wrap_inc(&pty, tyw, t.tile_height - 1);
    let tile_end_y = m.name("tile_end_y", &(&ty_last | &y_end));
    let tile_start_y = m.name("tile_start_y", &pty.is_zero());
    let (nc, _) = wrap_inc(&pc, cw, g.cols - 1);
    let (nr, _) = wrap_inc(&pr, rw, g.rows - 1);
    m.set_next(&x, &nx);
    m.set_next(&tx, &mux(&x_end, &Val::uint(txw, 0), &ntx));
    m.set_next(&col, &mux(&x_end, &Val::uint(cw, 0), &mux(&tile_end_x, &nc, &pc)));
    m.set_next(&y, &mux(&x_end, &ny, &py));
    m.set_next(&ty, &mux(&x_end, &mux(&y_end, &Val::uint(tyw, 0), &nty), &pty));
    m.set_next(&row, &mux(&x_end, &mux(&y_end, &Val::uint(rw, 0), &mux(&tile_end_y, &nr, &pr)), &pr));
    for r in [&x, &y, &tx, &ty, &col, &row] {
        m.set_enable(r, &step);
    }

    // the best corner so far: {found, payload, x, y, score}, packed
    let ew = 1 + payload_bits + xw + yw + sw;
    let cur = m.reg("cur", Ty::u(ew), Some(0));
    let stored = if g.cols > 1 {
        let mem = m.memory("best", Ty::u(ew), g.cols);
        let next_col = mux(&x_end, &Val::uint(cw, 0), &nc);
        let prefetch = &step & &tile_end_x;
        let rd = m.mem_read(&mem, "best_rd", &prefetch, &next_col);
        Some((mem, rd))
    } else {
        None
    };
    let carried = match &stored {
        Some((_, rd)) => mux(&tile_start_x, rd, &cur.q()),
        None => cur.q(),
    };
    let base = m.name("base", &mux(&(&tile_start_x & &tile_start_y), &Val::uint(ew, 0), &carried));
    let base_found = base.bit(ew - 1);
    let base_score = base.bits(0, sw);
    let take = m.name("take", &(&corner & &(&!base_found.clone() | &score.gt(&base_score))));
    let mut mine_parts = vec![Val::bool(true)];
    mine_parts.extend(payload.clone());
    mine_parts.extend([px.clone(), py.clone(), score.clone()]);
    let mine = concat(&mine_parts);
    let merged = m.name("merged", &mux(&take, &mine, &base));
    m.set_next(&cur, &merged);
    m.set_enable(&cur, &step);
    if let Some((mem, _)) = &stored {
        m.mem_write(mem, &(&step & &tile_end_x), &pc, &merged);
    }

    // emission at (xe, ye)
    let em_x = emission_axis(&px, xw, width - 4, &tile_start_x, &tile_end_x);
    let em_y = emission_axis(&py, yw, height - 4, &tile_start_y, &tile_end_y);
    m.output_val("tile_valid", &(&v & &(&em_x & &em_y)));
    m.output_val("tile_score", &merged.bits(0, sw));
    m.output_val("tile_y", &merged.bits(sw, yw));
    m.output_val("tile_x", &merged.bits(sw + yw, xw));
    m.output_val("tile_found", &merged.bit(ew - 1));
    if payload_bits > 0 {
        m.output_val("tile_payload", &merged.bits(sw + yw + xw, payload_bits));
    }
    m.output_val("tile_col", &pc);
    m.output_val("tile_row", &pr);
    m.output_val("tile_first", &(&pc.is_zero() & &pr.is_zero()));
    m.output_val("tile_last", &pc.equals(&Val::uint(cw, (g.cols - 1) as u128)));
    m.finish()
}
