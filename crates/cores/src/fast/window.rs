//! Line buffers and the square window (`<name>_fast_window`).
//!
//! For a window of radius `R` (3: FAST's 7x7; 4: the 9x9 that FAST and
//! BRIEF share, `docs/brief.md`), `2R` previous lines live in one memory of
//! `W` words of `16R` bits, word `c` holding column `c` of rows
//! `y-2R .. y-1` (row `y-2R` in bits 7..0). For `R = 3` and lines of 513 to
//! 1024 pixels the word is split: the four oldest rows in one block RAM
//! (1K x 32, one RAMB36) and the two newest in distributed RAM (see
//! [`split_lines`]). A beat
//! at column `c` reads word `c` (stage 0 → 1, block RAM read latency), then
//! writes it back shifted by one row with its own pixel on top, and shifts the
//! column of `2R + 1` pixels into the window registers (stage 1 → 2). The
//! window keeps, for each row, only the columns the circle, the centre or a
//! requested position needs. After the beat of pixel `(c, y)` is shifted in,
//! the window's centre is pixel `(c-R, y-R)`.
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

/// The least `dx` that row `dy` needs: of the circle, the centre and the
/// requested positions; `None` when the row needs none.
fn min_dx(dy: i32, extra: &[(i32, i32)]) -> Option<i32> {
    CIRCLE.iter().chain(extra).chain(&[(0, 0)]).filter(|p| p.1 == dy).map(|p| p.0).min()
}

/// The name of the window output of position `(dx, dy)`: `pix_<dx+R>_<dy+R>`.
pub fn pixel_port(dx: i32, dy: i32, radius: u32) -> String {
    format!("pix_{}_{}", dx + radius as i32, dy + radius as i32)
}

/// Whether the six lines are split into a block RAM of the four oldest and a
/// distributed RAM of the two newest: when `2^addr_width` words of 48 bits
/// would not fit one RAMB36 (36 Kb) but words of 32 bits would (lines of 513
/// to 1024 pixels, VGA among them).
pub fn split_lines(width: u32) -> bool {
    let words = 1u64 << addr_bits(width);
    words * 48 > 36 * 1024 && words * 32 <= 36 * 1024
}

/// The window module for lines of `width` pixels, of radius `radius` (3 or
/// 4), with an output [`pixel_port`] for each of `extra` (offsets within the
/// radius) besides `centre` and the circle's `circle_<i>`.
pub fn build(prefix: &str, width: u32, radius: u32, extra: &[(i32, i32)]) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&format!("{prefix}_fast_window"));
    let (lines, side) = (2 * radius, 2 * radius + 1);
    m.set_doc(&format!(
        "{lines} line buffers in one {}-bit-wide memory and the {side}x{side} window of the FAST circle{}.",
        8 * lines,
        if extra.is_empty() { "" } else { " and the BRIEF tests" }
    ));
    let r = radius as i32;
    if !(3..=4).contains(&radius) || extra.iter().any(|&(dx, dy)| dx.abs() > r || dy.abs() > r) {
        m.error(format!("window radius {radius} (3 or 4) or a position outside it"));
    }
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
    let old = if radius == 3 && split_lines(width) {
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
        let bits = 8 * lines;
        let mem = m.memory("lines", Ty::u(bits), width);
        let old = m.mem_read(&mem, "lines_rd", &read_en, &col);
        let shifted = concat(&[pixel1.clone(), old.bits(8, bits - 8)]);
        m.mem_write(&mem, &write_en, &col1, &shifted);
        old
    };

    // the column entering the window: rows y-2R (row 0) .. y (row 2R)
    let side = side as usize;
    let column: Vec<Val> =
        (0..side).map(|k| if k == side - 1 { pixel1.clone() } else { old.bits(8 * k as u32, 8) }).collect();
    // window[k][j], j = 2R newest (dx = +R) down to the least dx the row needs
    let mut win: Vec<Vec<Option<Val>>> = vec![vec![None; side]; side];
    for k in 0..side {
        let dy = k as i32 - r;
        let Some(dmin) = min_dx(dy, extra) else { continue };
        let jmin = (dmin + r) as usize;
        let mut prev = column[k].clone();
        for j in (jmin..side).rev() {
            let v = m.register(&format!("win_r{k}_c{j}"), &prev, Some(&write_en), None);
            win[k][j] = Some(v.clone());
            prev = v;
        }
    }
    let at = |dx: i32, dy: i32| win[(dy + r) as usize][(dx + r) as usize].clone().expect("window position kept");
    m.output_val("centre", &at(0, 0));
    for (i, &(dx, dy)) in CIRCLE.iter().enumerate() {
        m.output_val(&format!("circle_{i}"), &at(dx, dy));
    }
    let mut seen = vec![];
    for &(dx, dy) in extra {
        if !seen.contains(&(dx, dy)) {
            seen.push((dx, dy));
            m.output_val(&pixel_port(dx, dy, radius), &at(dx, dy));
        }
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
