//! Line buffers and the 7x7 window (`<name>_fast_window`).
//!
//! Six previous lines live in one memory of `W` words of 48 bits, word `c`
//! holding column `c` of rows `y-6 .. y-1` (row `y-6` in bits 7..0). For lines
//! of 513 to 1024 pixels the word is split: the four oldest rows in one block
//! RAM (1K x 32, one RAMB36) and the two newest in distributed RAM (see
//! [`split_lines`]). A beat
//! at column `c` reads word `c` (stage 0 → 1, block RAM read latency), then
//! writes it back shifted by one row with its own pixel on top, and shifts the
//! column of seven pixels into the window registers (stage 1 → 2). The window
//! keeps, for each row, only the columns the circle needs. After the beat of
//! pixel `(c, y)` is shifted in, the window's centre is pixel `(c-3, y-3)`.
//!
//! The read of word `c` and the write of word `c - 1` (the previous beat)
//! happen on the same clock edge at different addresses, so the read-first
//! behaviour of the memory never matters for `W >= 2`.

use slamhdl_hdl::ir::{Design, MemStyle};
use slamhdl_hdl::module::addr_bits;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{ElabError, ModuleBuilder, Ty, Val};

/// The Bresenham circle of radius 3, `(dx, dy)` with y down, in Rosten's
/// order (docs/fast.md). The hardware keeps its own copy of the table; a test
/// checks it against the specification.
pub const CIRCLE: [(i32, i32); 16] = [
    (0, 3), (1, 3), (2, 2), (3, 1), (3, 0), (3, -1), (2, -2), (1, -3),
    (0, -3), (-1, -3), (-2, -2), (-3, -1), (-3, 0), (-3, 1), (-2, 2), (-1, 3),
];

/// Stages from a beat at the input to its window at the outputs.
pub const LATENCY: u32 = 2;

/// Columns of row `dy` (-3..=3) the circle or the centre uses: `min dx`.
fn min_dx(dy: i32) -> i32 {
    let mut m = if dy == 0 { 0 } else { 3 };
    for &(dx, cdy) in CIRCLE.iter() {
        if cdy == dy {
            m = m.min(dx);
        }
    }
    m
}

/// Whether the six lines are split into a block RAM of the four oldest and a
/// distributed RAM of the two newest: when `2^addr_width` words of 48 bits
/// would not fit one RAMB36 (36 Kb) but words of 32 bits would (lines of 513
/// to 1024 pixels, VGA among them).
pub fn split_lines(width: u32) -> bool {
    let words = 1u64 << addr_bits(width);
    words * 48 > 36 * 1024 && words * 32 <= 36 * 1024
}

/// The window module for lines of `width` pixels.
pub fn build(prefix: &str, width: u32) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&format!("{prefix}_fast_window"));
    m.set_doc("Six line buffers in one 48-bit-wide block RAM and the 7x7 window of the FAST circle.");
    m.set_latency(LATENCY);
    let xw = addr_bits(width);
    let ce = m.input("ce", Ty::bit());
    let valid = m.input("valid", Ty::bit());
    let pixel = m.input("pixel", Ty::u(8));
    let col = m.input("col", Ty::u(xw));

    let read_en = &ce & &valid;
    let valid1 = m.register("valid_s1", &valid, Some(&ce), Some(0));
    let pixel1 = m.register("pixel_s1", &pixel, Some(&ce), None);
    let col1 = m.register("col_s1", &col, Some(&ce), None);
    let write_en = &ce & &valid1;
    let old = if split_lines(width) {
        // 48-bit words of 1024 entries need three RAMB18s (1.5 RAMB36), but the
        // four oldest lines fit one RAMB36 as 1K x 32: keep the two newest
        // lines in distributed RAM.
        let older = m.memory_styled("lines", Ty::u(32), width, MemStyle::Block);
        let newer = m.memory_styled("lines_recent", Ty::u(16), width, MemStyle::Distributed);
        let a = m.mem_read(&older, "lines_rd", &read_en, &col);
        let b = m.mem_read(&newer, "lines_recent_rd", &read_en, &col);
        let old = concat(&[b, a]);
        let shifted = concat(&[pixel1.clone(), old.bits(8, 40)]);
        m.mem_write(&older, &write_en, &col1, &shifted.bits(0, 32));
        m.mem_write(&newer, &write_en, &col1, &shifted.bits(32, 16));
        old
    } else {
        let lines = m.memory("lines", Ty::u(48), width);
        let old = m.mem_read(&lines, "lines_rd", &read_en, &col);
        let shifted = concat(&[pixel1.clone(), old.bits(8, 40)]);
        m.mem_write(&lines, &write_en, &col1, &shifted);
        old
    };

    // the column entering the window: rows y-6 (r = 0) .. y (r = 6)
    let column: Vec<Val> = (0..7).map(|r| if r == 6 { pixel1.clone() } else { old.bits(8 * r, 8) }).collect();
    // window[r][j], j = 6 newest (dx = +3) down to the least dx the row needs
    let mut win: Vec<Vec<Option<Val>>> = vec![vec![None; 7]; 7];
    for r in 0..7usize {
        let dy = r as i32 - 3;
        let jmin = (min_dx(dy) + 3) as usize;
        let mut prev = column[r].clone();
        for j in (jmin..7).rev() {
            let v = m.register(&format!("win_r{r}_c{j}"), &prev, Some(&write_en), None);
            win[r][j] = Some(v.clone());
            prev = v;
        }
    }
    let at = |dx: i32, dy: i32| win[(dy + 3) as usize][(dx + 3) as usize].clone().expect("window position kept");
    m.output_val("centre", &at(0, 0));
    for (i, &(dx, dy)) in CIRCLE.iter().enumerate() {
        m.output_val(&format!("circle_{i}"), &at(dx, dy));
    }
    m.finish()
}

#[cfg(test)]
mod tests {
    #[test]
    fn circle_matches_the_specification() {
        let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/fast.md")).unwrap();
        let mut found = vec![];
        for tok in doc.split_whitespace() {
            // tokens like `4:(3,0)`
            if let Some((i, rest)) = tok.split_once(":(") {
                if let (Ok(i), Some((a, b))) = (i.parse::<usize>(), rest.trim_end_matches(')').split_once(',')) {
                    found.push((i, (a.parse::<i32>().unwrap(), b.parse::<i32>().unwrap())));
                }
            }
        }
        assert_eq!(found.len(), 16);
        for (i, p) in found {
            assert_eq!(super::CIRCLE[i], p, "circle pixel {i}");
        }
    }
}
