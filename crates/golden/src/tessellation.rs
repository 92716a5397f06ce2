//! Image tessellation: the best FAST corner of every tile, exactly as
//! specified in `docs/tessellation.md` (Piat et al. 2018, section 6.1.2,
//! equations 6 to 8).
//!
//! # Rules
//!
//! * **Tile size** ([`TileParams`]): `tile_width x tile_height`, each in
//!   1 ..= 4096 (default 40 x 40).
//! * **Grid** ([`Grid`]): for a `W x H` image (`W, H >= 1`) there are
//!   `cols = ceil(W / tile_width)` columns and `rows = ceil(H / tile_height)`
//!   rows of tiles, with `cols <= 256` and `cols * rows <= 4096`. Tile
//!   `(row, col)` covers the inclusive ranges
//!   `x0 = col * tile_width ..= x1 = min(x0 + tile_width, W) - 1` and
//!   `y0 = row * tile_height ..= y1 = min(y0 + tile_height, H) - 1`; where the
//!   tile size does not divide the image the last column / row is narrower.
//! * **Best corner** ([`best_corners`]): the pixels of a tile are visited in
//!   raster order; the tile **takes** a corner when it has none yet or when the
//!   corner's score is **strictly greater** than its best so far. Ties therefore
//!   go to the first corner in raster order, and a corner of score 0 is taken by
//!   an empty tile. A tile without a corner reports `found = false` and
//!   `x = y = score = 0`.
//! * **Emission pixel** ([`Grid::emission_pixel`]):
//!   `xe = clamp(W - 4, x0, x1)`, `ye = clamp(H - 4, y0, y1)` (computed in
//!   signed integers, so `W - 4 < 0` clamps to `x0`). It is the tile's last
//!   candidate pixel in raster order when the tile has candidates
//!   (`3 <= x <= W - 4`, `3 <= y <= H - 4`, see `docs/fast.md`), otherwise the
//!   tile pixel nearest to the candidate region. The raster index of the
//!   emission pixel grows strictly in row-major tile order.
//! * **Output beats** ([`tile_stream`]): one beat per tile, sent with the
//!   detector's decision for the emission pixel, in row-major order; `tuser`
//!   on tile `(0, 0)`, `tlast` on the last tile of each tile row
//!   (`col = cols - 1`). A frame whose detector output is cut short sends only
//!   the tiles whose emission pixel was decided (the first ones in row-major
//!   order).
//! * **Layout** ([`TileLayout`]): `tdata` fields from bit 0: `score` (12 bits),
//!   `x` (`bits(W - 1)`), `y` (`bits(H - 1)`), `found` (1), `col`
//!   (`bits(cols - 1)`), `row` (`bits(rows - 1)`), zero-padded to a multiple of
//!   8 bits; `bits(n)` is the number of bits needed to hold `n`, at least 1.
//! * **Memory** (equation 6, [`Grid::memory_bits`]):
//!   `cols x (bits(W - 1) + bits(H - 1) + 12 + 1)` bits.

use crate::fast::{self, FastParams, PixelResult};
use crate::fast_stream::{self, InBeat, OutBeat};
use crate::pgm::GrayImage;
use std::ops::RangeInclusive;

/// Legal values of [`TileParams::tile_width`] and [`TileParams::tile_height`].
pub const TILE_SIZE_RANGE: RangeInclusive<u32> = 1..=4096;
/// Most tiles a grid may have (`cols * rows`).
pub const MAX_TILES: u64 = 4096;
/// Most tile columns a grid may have.
pub const MAX_COLS: u64 = 256;
/// Width of the `score` field (the detector's score is 12 bits unsigned).
pub const SCORE_BITS: u32 = 12;

/// The number of bits needed to hold the unsigned value `n`, at least 1:
/// `bits(0) = bits(1) = 1`, `bits(2) = 2`, `bits(639) = 10`, `bits(479) = 9`.
pub fn bits(n: u64) -> u32 {
    let mut b = 1;
    while b < 64 && (n >> b) != 0 {
        b += 1;
    }
    b
}

/// The tile size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TileParams {
    /// Tile width in pixels: 1 ..= 4096.
    pub tile_width: u32,
    /// Tile height in pixels: 1 ..= 4096.
    pub tile_height: u32,
}

impl Default for TileParams {
    /// 40 x 40 tiles, the default of `docs/tessellation.md` (16 x 12 at VGA).
    fn default() -> Self {
        TileParams {
            tile_width: 40,
            tile_height: 40,
        }
    }
}

impl TileParams {
    /// Checks the tile size against a `width x height` image: both image sides
    /// at least 1, `tile_width` and `tile_height` in 1 ..= 4096, at most 256
    /// tile columns and at most 4096 tiles in all.
    pub fn validate(&self, width: u32, height: u32) -> Result<(), String> {
        if width == 0 || height == 0 {
            return Err(format!(
                "image size {width}x{height} is out of range: both sides must be at least 1"
            ));
        }
        for (name, v) in [
            ("tile_width", self.tile_width),
            ("tile_height", self.tile_height),
        ] {
            if !TILE_SIZE_RANGE.contains(&v) {
                return Err(format!(
                    "{name} {v} is out of range: must be in {}..={}",
                    TILE_SIZE_RANGE.start(),
                    TILE_SIZE_RANGE.end()
                ));
            }
        }
        let cols = u64::from(width).div_ceil(u64::from(self.tile_width));
        let rows = u64::from(height).div_ceil(u64::from(self.tile_height));
        if cols > MAX_COLS {
            return Err(format!(
                "{cols} tile columns ({width} / {} rounded up) is too many: at most {MAX_COLS}",
                self.tile_width
            ));
        }
        if cols * rows > MAX_TILES {
            return Err(format!(
                "{cols} x {rows} = {} tiles is too many: at most {MAX_TILES}",
                cols * rows
            ));
        }
        Ok(())
    }
}

/// The tile grid of a `width x height` image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Grid {
    pub width: u32,
    pub height: u32,
    pub tile_width: u32,
    pub tile_height: u32,
    /// `ceil(width / tile_width)`.
    pub cols: u32,
    /// `ceil(height / tile_height)`.
    pub rows: u32,
}

impl Grid {
    /// The grid of a `width x height` image with tiles `tp`, or the error of
    /// [`TileParams::validate`].
    pub fn try_new(width: u32, height: u32, tp: &TileParams) -> Result<Grid, String> {
        tp.validate(width, height)?;
        // validate bounds cols <= 256 and rows <= 4096, so both fit u32.
        Ok(Grid {
            width,
            height,
            tile_width: tp.tile_width,
            tile_height: tp.tile_height,
            cols: u64::from(width).div_ceil(u64::from(tp.tile_width)) as u32,
            rows: u64::from(height).div_ceil(u64::from(tp.tile_height)) as u32,
        })
    }

    /// The grid of a `width x height` image with tiles `tp`.
    ///
    /// # Panics
    /// If [`TileParams::validate`] fails.
    pub fn new(width: u32, height: u32, tp: &TileParams) -> Grid {
        match Grid::try_new(width, height, tp) {
            Ok(g) => g,
            Err(e) => panic!("tessellation::Grid::new: {e}"),
        }
    }

    /// `cols * rows`.
    pub fn tile_count(&self) -> usize {
        self.cols as usize * self.rows as usize
    }

    /// The inclusive pixel column range `(x0, x1)` of tile column `col`:
    /// `x0 = col * tile_width`, `x1 = min(x0 + tile_width, W) - 1`.
    ///
    /// # Panics
    /// If `col >= cols`.
    pub fn tile_x_range(&self, col: u32) -> (u32, u32) {
        assert!(
            col < self.cols,
            "tile column {col} outside 0..{}",
            self.cols
        );
        let x0 = col * self.tile_width;
        let x1 = (u64::from(x0) + u64::from(self.tile_width)).min(u64::from(self.width)) - 1;
        (x0, x1 as u32)
    }

    /// The inclusive pixel row range `(y0, y1)` of tile row `row`:
    /// `y0 = row * tile_height`, `y1 = min(y0 + tile_height, H) - 1`.
    ///
    /// # Panics
    /// If `row >= rows`.
    pub fn tile_y_range(&self, row: u32) -> (u32, u32) {
        assert!(row < self.rows, "tile row {row} outside 0..{}", self.rows);
        let y0 = row * self.tile_height;
        let y1 = (u64::from(y0) + u64::from(self.tile_height)).min(u64::from(self.height)) - 1;
        (y0, y1 as u32)
    }

    /// The emission pixel `(xe, ye)` of tile `(row, col)`:
    /// `xe = clamp(W - 4, x0, x1)`, `ye = clamp(H - 4, y0, y1)`, with `W - 4`
    /// and `H - 4` taken as signed values (so below 0 they clamp to `x0`, `y0`).
    ///
    /// # Panics
    /// If the tile is outside the grid.
    pub fn emission_pixel(&self, row: u32, col: u32) -> (u32, u32) {
        let (x0, x1) = self.tile_x_range(col);
        let (y0, y1) = self.tile_y_range(row);
        let xe = (i64::from(self.width) - 4).clamp(i64::from(x0), i64::from(x1));
        let ye = (i64::from(self.height) - 4).clamp(i64::from(y0), i64::from(y1));
        (xe as u32, ye as u32)
    }

    /// The raster index `ye * W + xe` of the emission pixel of tile
    /// `(row, col)`.
    pub fn emission_index(&self, row: u32, col: u32) -> usize {
        let (xe, ye) = self.emission_pixel(row, col);
        ye as usize * self.width as usize + xe as usize
    }

    /// The tile `(row, col)` that contains pixel `(x, y)`:
    /// `(y / tile_height, x / tile_width)`.
    ///
    /// # Panics
    /// If `(x, y)` is outside the image.
    pub fn tile_of(&self, x: u32, y: u32) -> (u32, u32) {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside {}x{} image",
            self.width,
            self.height
        );
        (y / self.tile_height, x / self.tile_width)
    }

    /// `Mem` of equation 6: one word of `found + x + y + score` bits per tile
    /// column, `cols * (bits(W - 1) + bits(H - 1) + 12 + 1)` bits (512 at VGA
    /// with 40 x 40 tiles). The spec notes that the hardware needs no memory
    /// at all for a single tile column; this is the equation's value
    /// regardless.
    pub fn memory_bits(&self) -> u32 {
        let l = TileLayout::new(self);
        self.cols * (l.found_bits + l.x_bits + l.y_bits + l.score_bits)
    }
}

/// The result of one tile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct TileResult {
    pub row: u32,
    pub col: u32,
    /// Whether the tile has a corner.
    pub found: bool,
    /// The best corner's column (0 when `!found`).
    pub x: u32,
    /// The best corner's row (0 when `!found`).
    pub y: u32,
    /// The best corner's score (0 when `!found`).
    pub score: u16,
}

/// Field widths of a tile beat's `tdata`, from bit 0: `score`, `x`, `y`,
/// `found`, `col`, `row`, then zero padding up to `tdata_width`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TileLayout {
    /// 12.
    pub score_bits: u32,
    /// `bits(W - 1)`.
    pub x_bits: u32,
    /// `bits(H - 1)`.
    pub y_bits: u32,
    /// 1.
    pub found_bits: u32,
    /// `bits(cols - 1)`.
    pub col_bits: u32,
    /// `bits(rows - 1)`.
    pub row_bits: u32,
    /// The sum of the field widths rounded up to a multiple of 8.
    pub tdata_width: u32,
}

impl TileLayout {
    /// The layout for `grid`.
    pub fn new(grid: &Grid) -> TileLayout {
        let score_bits = SCORE_BITS;
        let x_bits = bits(u64::from(grid.width) - 1);
        let y_bits = bits(u64::from(grid.height) - 1);
        let found_bits = 1;
        let col_bits = bits(u64::from(grid.cols) - 1);
        let row_bits = bits(u64::from(grid.rows) - 1);
        let used = score_bits + x_bits + y_bits + found_bits + col_bits + row_bits;
        TileLayout {
            score_bits,
            x_bits,
            y_bits,
            found_bits,
            col_bits,
            row_bits,
            tdata_width: used.div_ceil(8) * 8,
        }
    }

    /// `(name, lsb, width)` of each field, from bit 0 up.
    pub fn fields(&self) -> [(&'static str, u32, u32); 6] {
        let widths = [
            ("score", self.score_bits),
            ("x", self.x_bits),
            ("y", self.y_bits),
            ("found", self.found_bits),
            ("col", self.col_bits),
            ("row", self.row_bits),
        ];
        let mut out = [("", 0, 0); 6];
        let mut lsb = 0;
        for (i, (name, w)) in widths.into_iter().enumerate() {
            out[i] = (name, lsb, w);
            lsb += w;
        }
        out
    }
}

impl TileResult {
    /// The result values in [`TileLayout::fields`] order.
    fn field_values(&self) -> [u64; 6] {
        [
            u64::from(self.score),
            u64::from(self.x),
            u64::from(self.y),
            u64::from(self.found),
            u64::from(self.col),
            u64::from(self.row),
        ]
    }

    /// The beat's `tdata`: from bit 0, `score`, `x`, `y`, `found`, `col`,
    /// `row` with the widths of `layout`; bits above the fields are 0.
    ///
    /// # Panics
    /// If a value does not fit its field.
    pub fn tdata(&self, layout: &TileLayout) -> u128 {
        let mut word = 0u128;
        for ((name, lsb, width), v) in layout.fields().into_iter().zip(self.field_values()) {
            assert!(
                u128::from(v) >> width == 0,
                "TileResult::tdata: {name} = {v} does not fit {width} bits"
            );
            word |= u128::from(v) << lsb;
        }
        word
    }

    /// Unpacks a `tdata` word of `layout` (the inverse of [`TileResult::tdata`];
    /// padding bits are ignored).
    pub fn from_tdata(word: u128, layout: &TileLayout) -> TileResult {
        let f = layout.fields();
        let get = |i: usize| -> u64 {
            let (_, lsb, width) = f[i];
            ((word >> lsb) & ((1u128 << width) - 1)) as u64
        };
        TileResult {
            score: get(0) as u16,
            x: get(1) as u32,
            y: get(2) as u32,
            found: get(3) != 0,
            col: get(4) as u32,
            row: get(5) as u32,
        }
    }
}

/// The best corner of tile `(row, col)` among its pixels whose raster index is
/// at most `last_index`, visiting them in raster order: a corner is taken when
/// the tile has none yet or when its score is strictly greater than the best
/// so far. `result(k)` is the detector's result for raster index `k`.
fn best_in_tile(
    grid: &Grid,
    row: u32,
    col: u32,
    last_index: usize,
    result: impl Fn(usize) -> PixelResult,
) -> TileResult {
    let (x0, x1) = grid.tile_x_range(col);
    let (y0, y1) = grid.tile_y_range(row);
    let mut best = TileResult {
        row,
        col,
        found: false,
        x: 0,
        y: 0,
        score: 0,
    };
    for y in y0..=y1 {
        for x in x0..=x1 {
            let k = y as usize * grid.width as usize + x as usize;
            if k > last_index {
                continue;
            }
            let r = result(k);
            if r.corner && (!best.found || r.score > best.score) {
                best.found = true;
                best.x = x;
                best.y = y;
                best.score = r.score;
            }
        }
    }
    best
}

/// The best corner of every tile, in row-major tile order (`rows * cols`
/// results), from the detector's per-pixel `results` (`W * H` in raster order,
/// as returned by [`fast::detect`]). All pixels of each tile are visited in
/// raster order; a corner replaces the best so far only with a strictly greater
/// score, so ties go to the first corner in raster order; tiles without a
/// corner have `found = false`, `x = y = score = 0`.
///
/// # Panics
/// If `results.len() != W * H`.
pub fn best_corners(results: &[PixelResult], grid: &Grid) -> Vec<TileResult> {
    assert_eq!(
        results.len(),
        grid.width as usize * grid.height as usize,
        "best_corners: a {}x{} grid needs {} pixel results",
        grid.width,
        grid.height,
        grid.width as usize * grid.height as usize
    );
    let mut out = Vec::with_capacity(grid.tile_count());
    for row in 0..grid.rows {
        for col in 0..grid.cols {
            out.push(best_in_tile(grid, row, col, usize::MAX, |k| results[k]));
        }
    }
    out
}

/// Runs the FAST detector on `img` and returns the best corner of every tile
/// of size `tp`, in row-major order ([`best_corners`] of [`fast::detect`]).
///
/// # Panics
/// If `fast` or `tp` is invalid for the image.
pub fn tiles(img: &GrayImage, fast: &FastParams, tp: &TileParams) -> Vec<TileResult> {
    let grid = Grid::new(img.width as u32, img.height as u32, tp);
    best_corners(&fast::detect(img, fast), &grid)
}

/// One beat of the tile stream `m_axis_tiles`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TileBeat {
    pub result: TileResult,
    /// Set on the beat of tile `(0, 0)`.
    pub tuser: bool,
    /// Set on the beat of the last tile of each tile row (`col = cols - 1`).
    pub tlast: bool,
}

impl TileBeat {
    fn new(result: TileResult, grid: &Grid) -> TileBeat {
        TileBeat {
            result,
            tuser: result.row == 0 && result.col == 0,
            tlast: result.col == grid.cols - 1,
        }
    }
}

/// The tile stream produced from the detector's per-pixel output stream
/// `corner_beats` (as produced by [`fast_stream::run`]).
///
/// * Frames: a beat with `tuser = 1` starts a frame, which runs up to the next
///   `tuser` beat or the end of the input; beats before the first `tuser` are
///   ignored. Within a frame the `k`-th beat is the decision for pixel `k` in
///   raster order (only `corner`, `score` and `tuser` are read).
/// * A tile's beat is emitted iff the beat of its emission pixel
///   ([`Grid::emission_pixel`]) is present in the frame: a complete frame emits
///   all `rows * cols` tiles; a frame cut short by a framing error emits only
///   the tiles whose emission pixel was reached (which, since emission indices
///   grow strictly in row-major order, are the first tiles).
/// * The emitted tiles of a frame are in row-major order, frames in order;
///   `tuser` marks tile `(0, 0)`, `tlast` the last tile of each tile row.
/// * A tile's result is the best corner (rules of [`best_corners`]) over the
///   tile's pixels up to and including its emission pixel in raster order,
///   i.e. the pixels the hardware has seen when it sends the beat.
///
/// Why the pixels of a tile after its emission pixel `(xe, ye)` can never
/// change the result: such a pixel `(x, y)` has `y > ye`, or `y = ye` and
/// `x > xe`. If `y > ye` then `ye < y1`, so the clamp did not stop at `y1`
/// and `ye = max(H - 4, y0) >= H - 4`, hence `y > H - 4`. If `y = ye` and
/// `x > xe` then likewise `xe < x1`, `xe >= W - 4` and `x > W - 4`. Either way
/// the pixel is not a candidate (`3 <= x <= W - 4`, `3 <= y <= H - 4`), and the
/// detector reports every non-candidate as not a corner, so it cannot be
/// taken. Hence for a complete frame of detector output the result equals
/// [`best_corners`] over the whole tile.
///
/// # Panics
/// If a frame has more than `W * H` beats (impossible for detector output,
/// whose every frame starts with a `tuser` beat and has at most `W * H`).
pub fn tile_stream(corner_beats: &[OutBeat], grid: &Grid) -> Vec<TileBeat> {
    let pixels = grid.width as usize * grid.height as usize;
    // Split into frames at tuser beats, dropping beats before the first one.
    let mut frames: Vec<&[OutBeat]> = Vec::new();
    let mut start: Option<usize> = None;
    for (i, b) in corner_beats.iter().enumerate() {
        if b.tuser {
            if let Some(s) = start {
                frames.push(&corner_beats[s..i]);
            }
            start = Some(i);
        }
    }
    if let Some(s) = start {
        frames.push(&corner_beats[s..]);
    }

    let mut out = Vec::new();
    for frame in frames {
        assert!(
            frame.len() <= pixels,
            "tile_stream: a frame of {} beats is longer than the {} pixels of a {}x{} frame",
            frame.len(),
            pixels,
            grid.width,
            grid.height
        );
        let result = |k: usize| PixelResult {
            corner: frame[k].corner,
            score: frame[k].score,
        };
        for row in 0..grid.rows {
            for col in 0..grid.cols {
                let e = grid.emission_index(row, col);
                if e < frame.len() {
                    out.push(TileBeat::new(best_in_tile(grid, row, col, e, result), grid));
                }
            }
        }
    }
    out
}

/// The whole pipeline on an input pixel stream: [`fast_stream::run`] (frame
/// size `width x height`, `arc_length`, `default_threshold`) followed by
/// [`tile_stream`] with tiles `tp`. Returns the tile beats and the detector's
/// framing error counter.
///
/// # Panics
/// If the parameters are invalid ([`fast_stream::run`], [`TileParams::validate`]).
pub fn stream(
    width: usize,
    height: usize,
    arc_length: u32,
    default_threshold: u8,
    tp: &TileParams,
    beats: &[InBeat],
) -> (Vec<TileBeat>, u16) {
    let (w, h) = (
        u32::try_from(width).expect("stream: width fits u32"),
        u32::try_from(height).expect("stream: height fits u32"),
    );
    let grid = Grid::new(w, h, tp);
    let r = fast_stream::run(width, height, arc_length, default_threshold, beats);
    (tile_stream(&r.out, &grid), r.framing_errors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits_values() {
        assert_eq!(
            [0, 1, 2, 3, 4, 255, 256, 479, 639, 4095, 4096].map(bits),
            [1, 1, 2, 2, 3, 8, 9, 9, 10, 12, 13]
        );
        assert_eq!(bits(u64::MAX), 64);
    }

    #[test]
    fn tiny_images_clamp_below_zero() {
        // W - 4 < 0: the clamp takes x0.
        let g = Grid::new(
            3,
            2,
            &TileParams {
                tile_width: 2,
                tile_height: 1,
            },
        );
        assert_eq!((g.cols, g.rows), (2, 2));
        assert_eq!(g.emission_pixel(0, 0), (0, 0));
        assert_eq!(g.emission_pixel(0, 1), (2, 0));
        assert_eq!(g.emission_pixel(1, 1), (2, 1));
    }
}
