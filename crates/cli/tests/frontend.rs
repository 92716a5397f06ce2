//! `slamhdl brief` and `slamhdl match` through the binary (issue 12,
//! must-shows 1 and 5): the golden model, the DSL simulator and Verilator
//! write identical files on a random image of odd size, the hardware
//! engines with random idle cycles and back-pressure; bad input (points
//! outside the image or without a descriptor, a malformed CSV, a window of 0 or larger than the
//! image, a config with 0 or 65 cores, bench options out of range) is
//! refused with an error naming the file or option and the allowed range,
//! exit code 1, and nothing written. Every image of `data/images/` on the
//! three engines: `scripts/frontend-check`.

use std::process::{Command, Output};

mod common;
use common::{bin, tmp};

fn ok(c: &mut Command) -> Output {
    let o = c.output().unwrap();
    assert!(o.status.success(), "{c:?}\n{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// A small front end: 8 x 8 tiles, 6 correlator cores.
fn config(cores: i64) -> String {
    format!(
        "[design]\nname = \"fe_cli\"\ncore = \"slam_frontend\"\nclock_mhz = 100.0\n\n[image]\nwidth = 64\nheight = 48\n\n\
         [fast]\narc_length = 9\nthreshold = 20\npixel_output = false\n\n[tessellation]\nenabled = true\ntile_width = 8\ntile_height = 8\n\n\
         [brief]\nseed = 3\npixel_output = false\n\n[correlator]\ncores = {cores}\ncorners_only = false\n"
    )
}

/// A binary PGM.
fn pgm(w: usize, h: usize, px: &[u8]) -> Vec<u8> {
    let mut b = format!("P5\n{w} {h}\n255\n").into_bytes();
    b.extend_from_slice(px);
    b
}

/// A `w x h` image of random 3 x 3 blocks with noise (corners everywhere),
/// from `seed`.
fn random_image(w: usize, h: usize, seed: u64) -> Vec<u8> {
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let blocks: Vec<u8> = (0..w.div_ceil(3) * h.div_ceil(3)).map(|_| (next() % 256) as u8).collect();
    (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let b = blocks[(y / 3) * w.div_ceil(3) + x / 3];
            b.saturating_add((next() % 9) as u8)
        })
        .collect()
}

/// `img` moved by `(dx, dy)`; the uncovered border is 128.
fn shifted(img: &[u8], w: usize, h: usize, dx: i64, dy: i64) -> Vec<u8> {
    (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as i64 - dx, (i / w) as i64 - dy);
            if (0..w as i64).contains(&x) && (0..h as i64).contains(&y) {
                img[y as usize * w + x as usize]
            } else {
                128
            }
        })
        .collect()
}

const W: usize = 45;
const H: usize = 33;

/// The three engines' runs of one command: `(engine, extra options)`.
const RUNS: [(&str, &[&str]); 3] = [
    ("golden", &[]),
    ("sim", &["--bench-seed", "2", "--idle", "0.3", "--stall", "0.3"]),
    ("verilator", &["--bench-seed", "3", "--idle", "0.2", "--stall", "0.4"]),
];

#[test]
fn brief_and_match_write_identical_files_on_three_engines() {
    let d = tmp("frontend_cli_engines");
    let a = random_image(W, H, 5);
    std::fs::write(d.join("a.pgm"), pgm(W, H, &a)).unwrap();
    std::fs::write(d.join("b.pgm"), pgm(W, H, &shifted(&a, W, H, 3, -2))).unwrap();
    std::fs::write(d.join("fe.toml"), config(6)).unwrap();
    // every pixel with a descriptor (at least 4 from the border)
    let mut points = String::from("x,y\n");
    for y in 4..H - 4 {
        for x in 4..W - 4 {
            points += &format!("{x},{y}\n");
        }
    }
    std::fs::write(d.join("points.csv"), points).unwrap();
    let mut briefs = vec![];
    let mut matches = vec![];
    for (engine, extra) in RUNS {
        let out = d.join(format!("brief_{engine}.csv"));
        ok(bin()
            .args(["brief", "a.pgm", "--points", "points.csv", "--config", "fe.toml", "--engine", engine])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .current_dir(&d));
        briefs.push((engine, std::fs::read(&out).unwrap()));
        let out = d.join(format!("match_{engine}.csv"));
        ok(bin()
            .args(["match", "a.pgm", "b.pgm", "--window", "15", "--config", "fe.toml", "--engine", engine])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .current_dir(&d));
        matches.push((engine, std::fs::read(&out).unwrap()));
    }
    for (what, files) in [("brief", &briefs), ("match", &matches)] {
        for (engine, bytes) in &files[1..] {
            assert!(bytes == &files[0].1, "{what}: --engine {engine} differs from --engine golden");
        }
    }
    // the comparisons are not of empty files: W*H rows of descriptors, and
    // six references of which the shifted position is found
    let brief = String::from_utf8(briefs[0].1.clone()).unwrap();
    assert_eq!(brief.lines().count(), 1 + (W - 8) * (H - 8));
    let described = brief.lines().skip(1).filter(|l| l.split(',').nth(2).is_some_and(|d| d.len() == 32)).count();
    assert_eq!(described, (W - 8) * (H - 8), "every row holds a 128-bit descriptor");
    let table = String::from_utf8(matches[0].1.clone()).unwrap();
    let rows: Vec<Vec<&str>> = table.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6, "{table}");
    let moved = |r: &Vec<&str>| {
        let n = |i: usize| r[i].parse::<i64>().ok();
        matches!((n(0), n(1), n(2), n(3)), (Some(x0), Some(y0), Some(x), Some(y)) if (x - x0, y - y0) == (3, -2))
    };
    assert!(rows.iter().filter(|r| moved(r)).count() >= 4, "most references found at the shift: {table}");
}

/// Runs `args` in a directory with the images, points and configs of the
/// cases, and checks a refusal: exit code 1, no panic, every `must` in the
/// error, nothing written (the directory holds what it held).
fn refused(args: &[&str], must: &[&str]) {
    let d = tmp(&format!("frontend_cli_refused_{}", args.join("_").replace(['/', '.', ' '], "")));
    let a = random_image(W, H, 9);
    std::fs::write(d.join("a.pgm"), pgm(W, H, &a)).unwrap();
    std::fs::write(d.join("small.pgm"), pgm(W - 2, H, &a[..(W - 2) * H])).unwrap();
    std::fs::write(d.join("fe.toml"), config(6)).unwrap();
    std::fs::write(d.join("zero.toml"), config(0)).unwrap();
    std::fs::write(d.join("many.toml"), config(65)).unwrap();
    std::fs::write(d.join("points.csv"), "x,y\n10,10\n").unwrap();
    std::fs::write(d.join("outside.csv"), "x,y\n10,10\n45,3\n").unwrap();
    std::fs::write(d.join("negative.csv"), "x,y\n-1,3\n").unwrap();
    std::fs::write(d.join("malformed.csv"), "x,y\n10;10\n").unwrap();
    std::fs::write(d.join("noheader.csv"), "10,10\n").unwrap();
    std::fs::write(d.join("border.csv"), "x,y\n3,10\n").unwrap();
    let before: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    let o = bin().args(args).args(["--out", "out.csv"]).current_dir(&d).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?}: exit code; stderr:\n{err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for m in must {
        assert!(err.contains(m), "{args:?}: expected `{m}` in: {err}");
    }
    let after: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(before.len(), after.len(), "{args:?}: nothing written: {after:?}");
    assert!(!d.join("out.csv").exists(), "{args:?}");
}

#[test]
fn bad_points_and_csvs_are_refused_and_nothing_is_written() {
    let brief = |points: &str| ["brief", "a.pgm", "--config", "fe.toml", "--points", points].map(str::to_owned);
    let cases: [(&str, &[&str]); 5] = [
        ("outside.csv", &["outside.csv:3", "45", "0..=44"]),
        ("negative.csv", &["negative.csv:2"]),
        ("malformed.csv", &["malformed.csv:2"]),
        ("border.csv", &["border.csv:2", "no descriptor", "4..=40", "4..=28"]),
        ("noheader.csv", &["noheader.csv", "x,y"]),
    ];
    for (points, must) in cases {
        let args = brief(points);
        refused(&args.iter().map(String::as_str).collect::<Vec<_>>(), must);
    }
}

#[test]
fn bad_windows_configs_and_options_are_refused_and_nothing_is_written() {
    let m = |extra: &[&'static str]| {
        let mut v = vec!["match", "a.pgm", "a.pgm"];
        v.extend_from_slice(extra);
        v
    };
    refused(&m(&["--config", "fe.toml", "--window", "0"]), &["--window", "0", "1..=33"]);
    refused(&m(&["--config", "fe.toml", "--window", "34"]), &["--window", "34", "1..=33"]);
    refused(&m(&["--config", "zero.toml", "--window", "9"]), &["zero.toml", "correlator.cores", "1..=64"]);
    refused(&m(&["--config", "many.toml", "--window", "9"]), &["many.toml", "correlator.cores", "1..=64"]);
    refused(&["match", "a.pgm", "small.pgm", "--config", "fe.toml"], &["small.pgm", "43x33", "45x33"]);
    refused(&m(&["--config", "fe.toml", "--engine", "sim", "--idle", "1.5"]), &["--idle", "[0, 1)"]);
    refused(&m(&["--config", "fe.toml", "--stall", "0.5"]), &["--stall", "--engine golden"]);
    refused(
        &["brief", "a.pgm", "--points", "points.csv", "--config", "many.toml"],
        &["many.toml", "correlator.cores", "1..=64"],
    );
}
