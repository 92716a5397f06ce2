//! Tests of the tessellation golden model (`docs/tessellation.md`).

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_golden::fast::{self, Corner, FastParams, PixelResult};
use slamhdl_golden::fast_stream::{self, frame_beats, frame_outputs, lookahead, OutBeat};
use slamhdl_golden::pgm::{read_pgm, GrayImage};
use slamhdl_golden::tessellation::{
    best_corners, bits, stream, tile_stream, tiles, Grid, TileBeat, TileLayout, TileParams,
    TileResult,
};
use std::cmp::Reverse;
use std::collections::HashMap;
use std::path::Path;

fn tp(tile_width: u32, tile_height: u32) -> TileParams {
    TileParams {
        tile_width,
        tile_height,
    }
}

fn fp(arc_length: u32, threshold: u8) -> FastParams {
    FastParams {
        arc_length,
        threshold,
    }
}

fn found(row: u32, col: u32, x: u32, y: u32, score: u16) -> TileResult {
    TileResult {
        row,
        col,
        found: true,
        x,
        y,
        score,
    }
}

fn empty(row: u32, col: u32) -> TileResult {
    TileResult {
        row,
        col,
        ..TileResult::default()
    }
}

/// A `w x h` raster of non-corners with the given `(x, y, score)` corners.
fn synthetic(w: usize, h: usize, corners: &[(usize, usize, u16)]) -> Vec<PixelResult> {
    let mut r = vec![PixelResult::default(); w * h];
    for &(x, y, score) in corners {
        r[y * w + x] = PixelResult {
            corner: true,
            score,
        };
    }
    r
}

/// Pixel-level detector output beats of one complete frame of results.
fn beats_of(results: &[PixelResult], w: usize) -> Vec<OutBeat> {
    results
        .iter()
        .enumerate()
        .map(|(k, r)| OutBeat {
            corner: r.corner,
            score: r.score,
            tuser: k == 0,
            tlast: k % w == w - 1,
        })
        .collect()
}

/// The tile beats of a complete frame with these results (row-major order).
fn beats_for(results: &[TileResult], grid: &Grid) -> Vec<TileBeat> {
    results
        .iter()
        .map(|&r| TileBeat {
            result: r,
            tuser: r.row == 0 && r.col == 0,
            tlast: r.col == grid.cols - 1,
        })
        .collect()
}

/// A noisy image with bright and dark dots on a jittered grid of pitch 4:
/// many corners of both polarities all over the frame.
fn test_image(seed: u64, w: usize, h: usize) -> GrayImage {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut img = GrayImage::from_fn(w, h, |_, _| rng.gen_range(140..170));
    for gy in (0..h).step_by(4) {
        for gx in (0..w).step_by(4) {
            if rng.gen_bool(0.3) {
                continue;
            }
            let (x, y) = (
                (gx + rng.gen_range(0..2)).min(w - 1),
                (gy + rng.gen_range(0..2)).min(h - 1),
            );
            let v = if rng.gen_bool(0.5) {
                rng.gen_range(0..60)
            } else {
                rng.gen_range(230..=255)
            };
            img.set(x, y, v);
        }
    }
    img
}

/// The second, independent formulation: group the corners of
/// `fast::corners` by tile (`x / tile_width`, `y / tile_height`) and take the
/// maximum by `(score, -raster index)`.
fn tiles_by_grouping(img: &GrayImage, p: &FastParams, t: &TileParams) -> Vec<TileResult> {
    let (w, h) = (img.width as u32, img.height as u32);
    let cols = w.div_ceil(t.tile_width);
    let rows = h.div_ceil(t.tile_height);
    let mut by_tile: HashMap<(u32, u32), Vec<Corner>> = HashMap::new();
    for c in fast::corners(img, p) {
        by_tile
            .entry((c.y / t.tile_height, c.x / t.tile_width))
            .or_default()
            .push(c);
    }
    let mut out = Vec::new();
    for row in 0..rows {
        for col in 0..cols {
            let best = by_tile.get(&(row, col)).and_then(|cs| {
                cs.iter().max_by_key(|c| {
                    (
                        c.score,
                        Reverse(u64::from(c.y) * u64::from(w) + u64::from(c.x)),
                    )
                })
            });
            out.push(match best {
                Some(c) => found(row, col, c.x, c.y, c.score),
                None => empty(row, col),
            });
        }
    }
    out
}

fn data_image(name: &str) -> GrayImage {
    read_pgm(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../data/images")
            .join(name),
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"))
}

const IMAGES: [&str; 5] = [
    "astronaut_512.pgm",
    "brick_512.pgm",
    "camera_512.pgm",
    "coffee_davis.pgm",
    "coffee_vga.pgm",
];

// ---------------------------------------------------------------- parameters

#[test]
fn tile_params_default_and_validate() {
    assert_eq!(TileParams::default(), tp(40, 40));
    assert!(TileParams::default().validate(640, 480).is_ok());
    assert!(tp(1, 1).validate(64, 64).is_ok(), "4096 tiles is allowed");
    assert!(tp(4096, 4096).validate(7, 7).is_ok());
    assert!(
        tp(1, 4096).validate(256, 4096).is_ok(),
        "256 columns is allowed"
    );

    let e = tp(0, 40).validate(640, 480).unwrap_err();
    assert!(e.contains("tile_width 0") && e.contains("1..=4096"), "{e}");
    let e = tp(40, 4097).validate(640, 480).unwrap_err();
    assert!(e.contains("tile_height 4097"), "{e}");
    let e = tp(1, 4096).validate(257, 1).unwrap_err();
    assert!(e.contains("257 tile columns"), "{e}");
    let e = tp(1, 1).validate(64, 65).unwrap_err();
    assert!(e.contains("4160 tiles"), "{e}");
    let e = tp(40, 40).validate(0, 480).unwrap_err();
    assert!(e.contains("0x480"), "{e}");
    assert!(Grid::try_new(64, 65, &tp(1, 1))
        .unwrap_err()
        .contains("4160 tiles"));
}

#[test]
#[should_panic(expected = "tile columns")]
fn grid_new_rejects_too_many_columns() {
    Grid::new(640, 480, &tp(2, 480));
}

// ---------------------------------------------------------------------- grid

#[test]
fn vga_grid_is_16_by_12_and_equation_6_gives_512_bits() {
    let g = Grid::new(640, 480, &TileParams::default());
    assert_eq!((g.cols, g.rows), (16, 12));
    assert_eq!(g.tile_x_range(15), (600, 639));
    assert_eq!(g.tile_y_range(11), (440, 479));
    let l = TileLayout::new(&g);
    assert_eq!(
        (
            l.score_bits,
            l.x_bits,
            l.y_bits,
            l.found_bits,
            l.col_bits,
            l.row_bits
        ),
        (12, 10, 9, 1, 4, 4)
    );
    assert_eq!(l.tdata_width, 40);
    assert_eq!(g.memory_bits(), 16 * (10 + 9 + 12 + 1));
    assert_eq!(g.memory_bits(), 512);
    // Last candidate pixel of the last tile: (636, 476).
    assert_eq!(g.emission_pixel(11, 15), (636, 476));
    assert_eq!(g.emission_pixel(0, 0), (39, 39));
}

#[test]
fn tiles_that_do_not_divide_the_image() {
    let g = Grid::new(97, 61, &TileParams::default());
    assert_eq!((g.cols, g.rows), (3, 2));
    assert_eq!(
        (0..3).map(|c| g.tile_x_range(c)).collect::<Vec<_>>(),
        vec![(0, 39), (40, 79), (80, 96)]
    );
    assert_eq!(
        (0..2).map(|r| g.tile_y_range(r)).collect::<Vec<_>>(),
        vec![(0, 39), (40, 60)]
    );
    // W - 4 = 93, H - 4 = 57.
    assert_eq!(g.emission_pixel(0, 0), (39, 39));
    assert_eq!(g.emission_pixel(0, 2), (93, 39));
    assert_eq!(g.emission_pixel(1, 1), (79, 57));
    assert_eq!(g.emission_pixel(1, 2), (93, 57));
    assert_eq!(g.emission_index(1, 2), 57 * 97 + 93);
    assert_eq!(g.tile_of(0, 0), (0, 0));
    assert_eq!(g.tile_of(39, 40), (1, 0));
    assert_eq!(g.tile_of(80, 39), (0, 2));
    assert_eq!(g.tile_of(96, 60), (1, 2));

    // Corners in the narrow last column and row are found.
    let r = synthetic(97, 61, &[(93, 57, 9), (85, 50, 9), (90, 5, 3)]);
    let t = best_corners(&r, &g);
    assert_eq!(t.len(), 6);
    assert_eq!(t[2], found(0, 2, 90, 5, 3));
    assert_eq!(t[5], found(1, 2, 85, 50, 9), "tie: first in raster order");
    assert!(t
        .iter()
        .enumerate()
        .all(|(i, r)| i == 2 || i == 5 || !r.found));
}

#[test]
#[should_panic(expected = "outside")]
fn tile_of_rejects_pixels_outside_the_image() {
    Grid::new(97, 61, &TileParams::default()).tile_of(97, 0);
}

#[test]
fn tdata_packing() {
    // 97x61, 3x2 tiles: score 12, x 7, y 6, found 1, col 2, row 1 = 29 -> 32.
    let g = Grid::new(97, 61, &TileParams::default());
    let l = TileLayout::new(&g);
    assert_eq!(
        (l.x_bits, l.y_bits, l.col_bits, l.row_bits, l.tdata_width),
        (7, 6, 2, 1, 32)
    );
    assert_eq!(
        l.fields(),
        [
            ("score", 0, 12),
            ("x", 12, 7),
            ("y", 19, 6),
            ("found", 25, 1),
            ("col", 26, 2),
            ("row", 28, 1)
        ]
    );
    let r = found(1, 2, 93, 57, 4064);
    assert_eq!(r.tdata(&l), 0x1bcd_dfe0);
    assert_eq!(TileResult::from_tdata(r.tdata(&l), &l), r);
    // Not found: only col and row.
    assert_eq!(empty(1, 2).tdata(&l), (2 << 26) | (1 << 28));
    assert_eq!(empty(0, 0).tdata(&l), 0);
    assert_eq!(
        found(0, 0, 0, 0, 0).tdata(&l),
        1 << 25,
        "a score-0 corner at (0, 0)"
    );

    let vga = TileLayout::new(&Grid::new(640, 480, &TileParams::default()));
    let r = found(11, 15, 600, 470, 5);
    assert_eq!(r.tdata(&vga), 0xbf_f5a5_8005);
    assert_eq!(TileResult::from_tdata(r.tdata(&vga), &vga), r);

    // One tile, 1x1 image: every variable field is 1 bit; 17 -> 24.
    let one = TileLayout::new(&Grid::new(1, 1, &tp(1, 1)));
    assert_eq!((one.x_bits, one.col_bits, one.tdata_width), (1, 1, 24));
    assert_eq!(bits(0), 1);
}

#[test]
#[should_panic(expected = "does not fit")]
fn tdata_rejects_values_that_do_not_fit() {
    let l = TileLayout::new(&Grid::new(97, 61, &TileParams::default()));
    found(0, 0, 128, 0, 0).tdata(&l);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    /// Emission pixels lie in their tile, strictly increase in raster order in
    /// row-major tile order, are the last candidate of their tile when it has
    /// candidates, and no tile pixel after them is a candidate.
    #[test]
    fn emission_pixels_strictly_increase(
        w in 1u32..=120,
        h in 1u32..=120,
        tw in 1u32..=130,
        th in 1u32..=130,
    ) {
        let t = tp(tw, th);
        prop_assume!(t.validate(w, h).is_ok());
        let g = Grid::new(w, h, &t);
        prop_assert_eq!(g.cols, w.div_ceil(tw));
        prop_assert_eq!(g.rows, h.div_ceil(th));
        let is_candidate = |x: u32, y: u32| x >= 3 && y >= 3 && x + 4 <= w && y + 4 <= h;
        let mut prev: Option<usize> = None;
        for row in 0..g.rows {
            for col in 0..g.cols {
                let (x0, x1) = g.tile_x_range(col);
                let (y0, y1) = g.tile_y_range(row);
                prop_assert!(x0 <= x1 && x1 < w && y0 <= y1 && y1 < h);
                let (xe, ye) = g.emission_pixel(row, col);
                prop_assert!((x0..=x1).contains(&xe) && (y0..=y1).contains(&ye));
                let e = g.emission_index(row, col);
                prop_assert_eq!(e, (ye * w + xe) as usize);
                if let Some(p) = prev {
                    prop_assert!(e > p, "tile ({}, {}): {} after {}", row, col, e, p);
                }
                prev = Some(e);
                // Tile pixels in raster order.
                let pixels: Vec<(u32, u32)> =
                    (y0..=y1).flat_map(|y| (x0..=x1).map(move |x| (x, y))).collect();
                let pos = pixels.iter().position(|&p| p == (xe, ye)).unwrap();
                prop_assert!(pixels[pos + 1..].iter().all(|&(x, y)| !is_candidate(x, y)));
                if let Some(last) = pixels.iter().rev().find(|&&(x, y)| is_candidate(x, y)) {
                    prop_assert_eq!(*last, (xe, ye));
                }
                for &(x, y) in &pixels {
                    prop_assert_eq!(g.tile_of(x, y), (row, col));
                }
            }
        }
    }
}

// ------------------------------------------------------------ best corners

#[test]
fn ties_go_to_the_first_in_raster_order_and_strictly_greater_replaces() {
    // 20x14, tiles 8x5: columns [0,8) [8,16) [16,20), rows [0,5) [5,10) [10,14).
    let g = Grid::new(20, 14, &tp(8, 5));
    assert_eq!((g.cols, g.rows), (3, 3));
    let r = synthetic(
        20,
        14,
        &[
            // (0,0): equal scores; (6,3) comes first in raster order although
            // (3,4) has the smaller x.
            (3, 4, 7),
            (6, 3, 7),
            // (0,1): a greater score later replaces, an equal one after it does not.
            (9, 3, 5),
            (14, 3, 6),
            (10, 4, 6),
            // (0,2): a smaller score later does not replace.
            (16, 3, 100),
            (16, 4, 99),
            // (1,0): a lone corner of score 0 is found.
            (5, 7, 0),
            // (1,1): two score-0 corners: the first.
            (12, 6, 0),
            (8, 9, 0),
            // (1,2): score 0 first, then 1 replaces it.
            (16, 5, 0),
            (17, 9, 1),
            // (2,0): maximum score, at the tile's last pixel.
            (7, 13, 4064),
            // (2,1), (2,2): no corner.
        ],
    );
    assert_eq!(
        best_corners(&r, &g),
        vec![
            found(0, 0, 6, 3, 7),
            found(0, 1, 14, 3, 6),
            found(0, 2, 16, 3, 100),
            found(1, 0, 5, 7, 0),
            found(1, 1, 12, 6, 0),
            found(1, 2, 17, 9, 1),
            found(2, 0, 7, 13, 4064),
            empty(2, 1),
            empty(2, 2),
        ]
    );
}

#[test]
fn dots_image_with_known_fast_results() {
    // Background 100, t = 20: an isolated dot of value v >= 120 has all 16
    // circle pixels darker (100 <= v - 20), so it is a corner of score
    // 16 * (v - 120); v = 120 gives a corner of score 0. No dot is on another
    // dot's circle, and no background pixel sees 9 contiguous dots.
    let dots: [(u32, u32, u8); 11] = [
        (7, 3, 150),
        (12, 3, 120),
        (3, 4, 150),
        (16, 4, 255),
        (15, 6, 140),
        (10, 7, 140),
        (3, 8, 130),
        (7, 9, 140),
        (6, 10, 121),
        (12, 10, 120),
        (14, 10, 120),
    ];
    let mut img = GrayImage::from_fn(20, 14, |_, _| 100);
    for &(x, y, v) in &dots {
        img.set(x as usize, y as usize, v);
    }
    let p = fp(9, 20);
    let expected_corners: Vec<Corner> = dots
        .iter()
        .map(|&(x, y, v)| Corner {
            x,
            y,
            score: 16 * (u16::from(v) - 120),
        })
        .collect();
    assert_eq!(
        fast::corners(&img, &p),
        expected_corners,
        "the image's FAST corners"
    );

    let t = tp(8, 5);
    let expected = vec![
        found(0, 0, 7, 3, 480), // tie with (3, 4): (7, 3) is first in raster order
        found(0, 1, 12, 3, 0),  // score 0
        found(0, 2, 16, 4, 2160),
        found(1, 0, 7, 9, 320),  // strictly greater than (3, 8)'s 160
        found(1, 1, 15, 6, 320), // tie with (10, 7)
        empty(1, 2),             // has candidates (x = 16), but no corner
        found(2, 0, 6, 10, 16),
        found(2, 1, 12, 10, 0), // two score-0 corners: the first
        empty(2, 2),
    ];
    assert_eq!(tiles(&img, &p, &t), expected);
    assert_eq!(tiles_by_grouping(&img, &p, &t), expected);

    // The stream gives the same, with tuser on (0, 0) and tlast on column 2.
    let g = Grid::new(20, 14, &t);
    let (beats, errors) = stream(20, 14, 9, 20, &t, &frame_beats(&img, 0));
    assert_eq!(errors, 0);
    assert_eq!(beats, beats_for(&expected, &g));
    assert_eq!(
        beats.iter().map(|b| (b.tuser, b.tlast)).collect::<Vec<_>>(),
        [
            (true, false),
            (false, false),
            (false, true),
            (false, false),
            (false, false),
            (false, true),
            (false, false),
            (false, false),
            (false, true)
        ]
    );
}

#[test]
fn one_by_one_tiles_are_the_pixels() {
    let img = test_image(1, 20, 14);
    let p = FastParams::default();
    let res = fast::detect(&img, &p);
    let g = Grid::new(20, 14, &tp(1, 1));
    assert_eq!((g.cols, g.rows), (20, 14));
    let t = best_corners(&res, &g);
    assert_eq!(t.len(), 280);
    for (k, (r, px)) in t.iter().zip(&res).enumerate() {
        let (x, y) = ((k % 20) as u32, (k / 20) as u32);
        assert_eq!((r.row, r.col), (y, x));
        let expected = if px.corner {
            found(y, x, x, y, px.score)
        } else {
            empty(y, x)
        };
        assert_eq!(*r, expected);
        assert_eq!(g.emission_pixel(y, x), (x, y));
    }
    let n = res.iter().filter(|r| r.corner).count();
    assert!(n >= 5, "{n} corners");
    // The stream emits each tile with its own pixel.
    assert_eq!(tile_stream(&beats_of(&res, 20), &g), beats_for(&t, &g));
}

#[test]
fn tiles_as_large_as_the_image_give_one_tile() {
    let img = test_image(2, 20, 14);
    let p = FastParams::default();
    let cs = fast::corners(&img, &p);
    let best = cs
        .iter()
        .max_by_key(|c| (c.score, Reverse((c.y, c.x))))
        .unwrap();
    for t in [tp(20, 14), tp(4096, 4096), tp(21, 100)] {
        let g = Grid::new(20, 14, &t);
        assert_eq!((g.cols, g.rows), (1, 1));
        assert_eq!(g.tile_x_range(0), (0, 19));
        assert_eq!(g.tile_y_range(0), (0, 13));
        assert_eq!(g.emission_pixel(0, 0), (16, 10), "the last candidate");
        assert_eq!(
            tiles(&img, &p, &t),
            vec![found(0, 0, best.x, best.y, best.score)]
        );
        let l = TileLayout::new(&g);
        assert_eq!((l.col_bits, l.row_bits), (1, 1));
        assert_eq!(g.memory_bits(), 5 + 4 + 12 + 1);
    }
}

#[test]
fn tiles_without_candidates_report_not_found() {
    // W = 82: the last column [80, 82) is beyond W - 4 = 78; H = 50: the last
    // row [40, 50) has candidates up to y = 46.
    let (w, h) = (82usize, 50usize);
    let img = test_image(3, w, h);
    let p = FastParams::default();
    let t = TileParams::default();
    let g = Grid::new(82, 50, &t);
    assert_eq!((g.cols, g.rows), (3, 2));
    assert_eq!(g.tile_x_range(2), (80, 81));
    assert_eq!(
        g.emission_pixel(0, 2),
        (80, 39),
        "nearest to the candidate region"
    );
    assert_eq!(g.emission_pixel(1, 2), (80, 46));
    assert_eq!(g.emission_pixel(1, 1), (78, 46));
    let got = tiles(&img, &p, &t);
    assert_eq!(got, tiles_by_grouping(&img, &p, &t));
    for r in &got {
        assert_eq!(r.found, r.col != 2, "{r:?}");
    }
    assert_eq!(got[2], empty(0, 2));
    assert_eq!(got[5], empty(1, 2));

    // Even an image too small for any candidate has a full grid of empty tiles.
    let tiny = test_image(4, 6, 6);
    assert_eq!(
        tiles(&tiny, &p, &tp(4, 4)),
        vec![empty(0, 0), empty(0, 1), empty(1, 0), empty(1, 1)]
    );
    let g = Grid::new(6, 6, &tp(4, 4));
    assert_eq!(g.emission_pixel(0, 0), (2, 2));
    assert_eq!(g.emission_pixel(1, 1), (4, 4));

    // The stream sends the no-candidate tile (0, 2) with pixel (80, 39).
    let outs = frame_outputs(&img, &p);
    let e = g_index(82, 80, 39);
    let grid = Grid::new(82, 50, &t);
    assert_eq!(tile_stream(&outs[..e], &grid).len(), 2);
    let s = tile_stream(&outs[..e + 1], &grid);
    assert_eq!(s.len(), 3);
    assert_eq!(s[2].result, empty(0, 2));
    assert!(s[2].tlast);
}

fn g_index(w: usize, x: usize, y: usize) -> usize {
    y * w + x
}

#[test]
#[should_panic(expected = "pixel results")]
fn best_corners_rejects_a_wrong_raster_size() {
    best_corners(&[PixelResult::default(); 10], &Grid::new(4, 4, &tp(2, 2)));
}

// ----------------------------------------------------------------- streaming

#[test]
fn tile_stream_of_a_complete_frame_equals_best_corners() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..100 {
        let (w, h) = (rng.gen_range(1..=60usize), rng.gen_range(1..=50usize));
        let t = tp(rng.gen_range(1..=30), rng.gen_range(1..=30));
        if t.validate(w as u32, h as u32).is_err() {
            continue;
        }
        let img = test_image(rng.gen(), w, h);
        let p = fp(rng.gen_range(9..=12), rng.gen_range(1..=60));
        let g = Grid::new(w as u32, h as u32, &t);
        let expected = tiles(&img, &p, &t);
        assert_eq!(expected, tiles_by_grouping(&img, &p, &t));
        let outs = frame_outputs(&img, &p);
        assert_eq!(
            tile_stream(&outs, &g),
            beats_for(&expected, &g),
            "{w}x{h} {t:?}"
        );
    }
    assert!(tile_stream(&[], &Grid::new(8, 8, &tp(4, 4))).is_empty());
}

#[test]
fn truncated_frame_emits_exactly_the_tiles_whose_emission_pixel_arrived() {
    let (w, h) = (20usize, 14usize);
    let img = test_image(5, w, h);
    let p = FastParams::default();
    for t in [tp(8, 5), tp(3, 4), tp(1, 1), tp(20, 14), tp(7, 14)] {
        let g = Grid::new(20, 14, &t);
        let full = beats_for(&tiles(&img, &p, &t), &g);
        let outs = frame_outputs(&img, &p);
        for n in 0..=w * h {
            let got = tile_stream(&outs[..n], &g);
            let expected: Vec<TileBeat> = full
                .iter()
                .copied()
                .filter(|b| g.emission_index(b.result.row, b.result.col) < n)
                .collect();
            assert_eq!(got, expected, "{t:?}, {n} beats");
            // The emitted tiles are the first ones.
            assert_eq!(got[..], full[..got.len()]);
        }
    }
}

#[test]
fn aborted_frames_through_the_detector() {
    // An input frame aborted after j accepted pixels yields j - (3W + 3)
    // detector beats, hence the tiles whose emission index is below that.
    let (w, h) = (20usize, 14usize);
    let a = test_image(6, w, h);
    let b = test_image(7, w, h);
    let t = tp(8, 5);
    let g = Grid::new(20, 14, &t);
    let p = FastParams::default();
    let full_a = beats_for(&tiles(&a, &p, &t), &g);
    let full_b = beats_for(&tiles(&b, &p, &t), &g);
    for j in (0..w * h).step_by(7) {
        let mut seq = frame_beats(&a, 0)[..j].to_vec();
        seq.extend(frame_beats(&b, 0));
        let (got, errors) = stream(w, h, 9, 20, &t, &seq);
        assert_eq!(errors, u16::from(j > 0));
        let decided = j.saturating_sub(lookahead(w));
        let mut expected: Vec<TileBeat> = full_a
            .iter()
            .copied()
            .filter(|b| g.emission_index(b.result.row, b.result.col) < decided)
            .collect();
        expected.extend(&full_b);
        assert_eq!(got, expected, "j = {j}");
    }
}

#[test]
fn two_frames_back_to_back() {
    let (w, h) = (20usize, 14usize);
    let a = test_image(8, w, h);
    let b = test_image(9, w, h);
    let t = tp(8, 5);
    let g = Grid::new(20, 14, &t);
    let mut seq = frame_beats(&a, 10);
    seq.extend(frame_beats(&b, 0));
    let (got, errors) = stream(w, h, 9, 30, &t, &seq);
    assert_eq!(errors, 0);
    let mut expected = beats_for(&tiles(&a, &fp(9, 10), &t), &g);
    expected.extend(beats_for(&tiles(&b, &fp(9, 30), &t), &g));
    assert_eq!(got, expected);
    assert_eq!(got.len(), 18);
    assert_eq!(got.iter().filter(|b| b.tuser).count(), 2);
    assert_ne!(got[..9], got[9..], "different frames");

    // Same on the detector's output directly, with junk before the first tuser.
    let mut outs = vec![
        OutBeat {
            corner: true,
            score: 99,
            tuser: false,
            tlast: false
        };
        5
    ];
    outs.extend(fast_stream::run(w, h, 9, 30, &seq).out);
    assert_eq!(tile_stream(&outs, &g), expected);
}

#[test]
#[should_panic(expected = "longer than")]
fn tile_stream_rejects_an_overlong_frame() {
    let g = Grid::new(4, 4, &tp(2, 2));
    let mut outs = beats_of(&[PixelResult::default(); 16], 4);
    outs.push(OutBeat::default());
    tile_stream(&outs, &g);
}

// --------------------------------------------------------------- real images

#[test]
fn real_images_best_corner_is_the_max_score_first_corner_of_the_tile() {
    let p = FastParams::default();
    for name in IMAGES {
        let img = data_image(name);
        let (w, h) = (img.width as u32, img.height as u32);
        let corners = fast::corners(&img, &p);
        assert!(corners.len() > 100, "{name}: {} corners", corners.len());
        for t in [
            TileParams::default(),
            tp(16, 16),
            tp(64, 32),
            tp(100, 3),
            tp(7, 13),
        ] {
            let g = Grid::new(w, h, &t);
            let got = tiles(&img, &p, &t);
            assert_eq!(got.len(), g.tile_count());
            assert_eq!(got, tiles_by_grouping(&img, &p, &t), "{name} {t:?}");
            for r in &got {
                let (x0, x1) = g.tile_x_range(r.col);
                let (y0, y1) = g.tile_y_range(r.row);
                let inside: Vec<&Corner> = corners
                    .iter()
                    .filter(|c| (x0..=x1).contains(&c.x) && (y0..=y1).contains(&c.y))
                    .collect();
                if r.found {
                    // A corner of the tile, of the maximum score, and the first
                    // (raster order) of those.
                    let max = inside.iter().map(|c| c.score).max().unwrap();
                    let first = inside.iter().find(|c| c.score == max).unwrap();
                    assert_eq!((r.x, r.y, r.score), (first.x, first.y, first.score));
                } else {
                    assert!(inside.is_empty());
                    assert_eq!((r.x, r.y, r.score), (0, 0, 0));
                }
            }
        }
    }
}

#[test]
fn vga_image_stream_equals_best_corners() {
    let img = data_image("coffee_vga.pgm");
    assert_eq!((img.width, img.height), (640, 480));
    let p = FastParams::default();
    let t = TileParams::default();
    let g = Grid::new(640, 480, &t);
    let results = fast::detect(&img, &p);
    let start = std::time::Instant::now();
    let best = best_corners(&results, &g);
    let elapsed = start.elapsed();
    assert!(elapsed.as_secs_f64() < 1.0, "best_corners took {elapsed:?}");
    assert_eq!(best.len(), 192);
    assert!(best.iter().filter(|r| r.found).count() > 100);
    let (beats, errors) = stream(640, 480, 9, 20, &t, &frame_beats(&img, 0));
    assert_eq!(errors, 0);
    assert_eq!(beats, beats_for(&best, &g));
    let l = TileLayout::new(&g);
    for b in &beats {
        assert_eq!(TileResult::from_tdata(b.result.tdata(&l), &l), b.result);
        assert!(b.result.tdata(&l) >> l.tdata_width == 0);
    }
}

#[test]
fn tile_stream_reads_each_tile_only_up_to_its_emission_pixel() {
    // Detector output never flags a non-candidate, but on such input the model
    // does what the hardware does: the beat leaves with the emission pixel's
    // decision, so later pixels of the tile are not part of it.
    // 10x10, one 10x10 tile: emission pixel (6, 6), index 66.
    let g = Grid::new(10, 10, &tp(10, 10));
    assert_eq!(g.emission_index(0, 0), 66);
    let r = synthetic(10, 10, &[(5, 5, 3), (7, 6, 50), (2, 9, 60)]);
    assert_eq!(best_corners(&r, &g), vec![found(0, 0, 2, 9, 60)]);
    let s = tile_stream(&beats_of(&r, 10), &g);
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].result, found(0, 0, 5, 5, 3));
}
