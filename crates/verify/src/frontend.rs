//! The SLAM front end (`slamhdl_cores::frontend`) against the golden models
//! (`slamhdl_golden::{fast_stream, tessellation, brief, correlator}`): the
//! beats every output stream must carry for a frame, and a control script
//! that loads the references and ROIs through the host port, arms the front
//! end, waits for `result_available` and reads the whole result map back,
//! each word expected from the golden correlator (`docs/brief.md`).

use slamhdl_cores::fast::FastParams;
use slamhdl_cores::frontend::regmap as rm;
use slamhdl_cores::frontend::{self, FrontendParams};
use slamhdl_cores::tessellation::TileParams;
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::{Beat, StreamVectors, TbSpec, Word};
use slamhdl_golden::brief::{self, Pair};
use slamhdl_golden::correlator::{self, Match, Reference, Roi};
use slamhdl_golden::fast_stream::{self, frame_beats};
use slamhdl_golden::pgm::GrayImage;
use slamhdl_golden::tessellation::{self as gtess, Grid};
use slamhdl_hdl::blocks::stream::Field;

use crate::dsl::TestDesign;

/// The front end for a `w x h` frame: `tile x tile` tiles, `cores` cores.
pub fn params(w: u32, h: u32, tile: (u32, u32), cores: u32, corners_only: bool, seed: u64, descriptors: bool) -> FrontendParams {
    FrontendParams {
        fast: FastParams {
            prefix: format!("t_fe{cores}"),
            width: w,
            height: h,
            arc_length: 9,
            threshold: 20,
            pixel_output: false,
            tiles: Some(TileParams { tile_width: tile.0, tile_height: tile.1 }),
            brief: Some(brief::pairs(seed)),
        },
        cores,
        corners_only,
        descriptor_output: descriptors,
    }
}

/// The top as a test design.
pub fn design(p: &FrontendParams) -> TestDesign {
    TestDesign::from_design(frontend::build(p).unwrap_or_else(|e| panic!("{e}")))
}

/// Its bench description: the host port and the flags on the control script.
pub fn tb(td: &TestDesign) -> TbSpec {
    slamhdl_gen::tb_spec(td.design.top()).with_control(&slamhdl_gen::FRONTEND_CONTROL).expect("the control ports exist")
}

/// `fields` packed from bit 0 with `values` (by name; a missing one is 0).
pub fn pack(fields: &[Field], values: &[(&str, u128)]) -> Word {
    let total: u32 = fields.iter().map(|f| f.ty.width).sum();
    let mut limbs = vec![0u64; total.div_ceil(64) as usize];
    let mut lo = 0u32;
    for f in fields {
        let v = values.iter().find(|(n, _)| *n == f.name).map_or(0, |x| x.1);
        assert!(f.ty.width >= 128 || v >> f.ty.width == 0, "{} = {v:#x} does not fit {} bits", f.name, f.ty.width);
        for b in 0..f.ty.width.min(128) {
            if v >> b & 1 == 1 {
                let i = lo + b;
                limbs[(i / 64) as usize] |= 1 << (i % 64);
            }
        }
        lo += f.ty.width;
    }
    Word::from_limbs(&limbs)
}

/// What the golden models say a frame gives.
pub struct Golden {
    /// Beats of `m_axis_tiles`.
    pub tiles: Vec<Beat>,
    /// Each core's result.
    pub matches: Vec<Option<Match>>,
    /// Beats of `m_axis_matches`.
    pub match_beats: Vec<Beat>,
    /// Beats of `m_axis_descriptors` (every pixel).
    pub descriptors: Vec<Beat>,
}

/// The golden frame of `img` with the references `refs` (one per core, at
/// most M; the other cores hold an empty ROI).
pub fn golden(p: &FrontendParams, img: &GrayImage, refs: &[Reference]) -> Golden {
    let (w, h) = (img.width, img.height);
    let pairs: &[Pair] = p.fast.brief.as_ref().expect("BRIEF");
    let beats = frame_beats(img, 0);
    let r = fast_stream::run(w, h, p.fast.arc_length, p.fast.threshold, &beats);
    let t = p.fast.tiles.as_ref().expect("tiles");
    let grid = Grid::new(w as u32, h as u32, &gtess::TileParams { tile_width: t.tile_width, tile_height: t.tile_height });
    let tf = p.tile_fields();
    let tiles = gtess::tile_stream(&r.out, &grid)
        .iter()
        .map(|b| {
            let t = b.result;
            let d = if t.found { brief::descriptor(img, t.x as usize, t.y as usize, pairs) } else { None };
            let (x, y, score) = if t.found { (t.x, t.y, t.score) } else { (0, 0, 0) };
            Beat::from_word(pack(
                &tf,
                &[
                    ("score", score as u128),
                    ("x", x as u128),
                    ("y", y as u128),
                    ("found", t.found as u128),
                    ("col", t.col as u128),
                    ("row", t.row as u128),
                    ("described", d.is_some() as u128),
                    ("descriptor", d.unwrap_or(0)),
                ],
            ))
            .with_tuser(b.tuser)
            .with_tlast(b.tlast)
        })
        .collect();
    let descs = brief::descriptors(img, pairs);
    let corners: Vec<bool> = r.out.iter().map(|o| o.corner).collect();
    let found = correlator::correlate(w as u32, h as u32, &descs, p.corners_only.then_some(corners.as_slice()), refs);
    let matches: Vec<Option<Match>> = (0..p.cores as usize).map(|c| found.get(c).copied().flatten()).collect();
    let mf = p.match_fields();
    let m = p.cores as usize;
    let match_beats = matches
        .iter()
        .enumerate()
        .map(|(c, r)| {
            let v = r.map_or([0; 5], |r| [1, r.x as u128, r.y as u128, r.distance as u128, r.descriptor]);
            Beat::from_word(pack(
                &mf,
                &[("core", c as u128), ("found", v[0]), ("x", v[1]), ("y", v[2]), ("distance", v[3]), ("descriptor", v[4])],
            ))
            .with_tuser(c == 0)
            .with_tlast(c == m - 1)
        })
        .collect();
    let df = FrontendParams::descriptor_fields();
    let descriptors = descs
        .iter()
        .enumerate()
        .map(|(i, d)| {
            Beat::from_word(pack(&df, &[("described", d.is_some() as u128), ("descriptor", d.unwrap_or(0))]))
                .with_tuser(i == 0)
                .with_tlast(i % w == w - 1)
        })
        .collect();
    Golden { tiles, matches, match_beats, descriptors }
}

/// The result words of core `c` (`RES_DESC`, `RES_XY`, `RES_STATUS`).
pub fn result_words(m: &Option<Match>) -> [u32; rm::RESULT_WORDS as usize] {
    match m {
        None => [0; 6],
        Some(r) => {
            let d = |i: u32| (r.descriptor >> (32 * i)) as u32;
            [d(0), d(1), d(2), d(3), r.x | r.y << 16, 1 << 31 | r.distance]
        }
    }
}

pub use slamhdl_engines::frontend::{config_words, write};

/// A host read expecting `data`.
pub fn read_expect(s: &mut Vec<Step>, addr: u32, data: u32) {
    s.push(Step::set("host_addr", addr as u128));
    s.push(Step::set("host_en", 1));
    s.push(Step::wait(1));
    s.push(Step::set("host_en", 0));
    s.push(Step::expect("host_rdata", data as u128));
}

/// The bench of one frame: the pixels, the golden outputs, and the script
/// (load, arm, wait for the results, read and check the whole map).
pub fn vectors(p: &FrontendParams, img: &GrayImage, refs: &[Reference], timeout: u64) -> StreamVectors {
    let (w, h) = (img.width as u32, img.height as u32);
    let g = golden(p, img, refs);
    let inputs: Vec<Beat> = frame_beats(img, 0)
        .iter()
        .map(|b| Beat::new(b.pixel as u128).with_tuser(b.tuser).with_tlast(b.tlast).with_sideband(vec![0]))
        .collect();
    let mut s = vec![];
    for c in 0..p.cores {
        for (k, word) in config_words(refs.get(c as usize), w, h).iter().enumerate() {
            write(&mut s, rm::core_word(c, k as u32), *word);
        }
    }
    // a write to a result word and to a reserved word changes nothing
    write(&mut s, rm::core_word(0, rm::RES_XY), 0xdead_beef);
    write(&mut s, rm::core_word(0, 7), 0x1234_5678);
    read_expect(&mut s, rm::ID, rm::ID_VALUE);
    read_expect(&mut s, rm::STATUS, 0);
    write(&mut s, rm::CONTROL, 1);
    s.push(Step::until("result_available", 1, timeout));
    for c in 0..p.cores {
        for (k, word) in config_words(refs.get(c as usize), w, h).iter().enumerate() {
            read_expect(&mut s, rm::core_word(c, k as u32), *word);
        }
        read_expect(&mut s, rm::core_word(c, 7), 0);
        for (k, word) in result_words(&g.matches[c as usize]).iter().enumerate() {
            read_expect(&mut s, rm::core_word(c, rm::RES_DESC + k as u32), *word);
        }
    }
    read_expect(&mut s, rm::STATUS, 1);
    read_expect(&mut s, rm::CONTROL, 1);
    read_expect(&mut s, rm::CORES, p.cores);
    read_expect(&mut s, rm::FRAMES, 1);
    read_expect(&mut s, rm::SIZE, w | h << 16);
    write(&mut s, rm::STATUS, 1);
    read_expect(&mut s, rm::STATUS, 0);
    let mut expected = vec![g.tiles, g.match_beats];
    if p.descriptor_output {
        expected.push(g.descriptors);
    }
    StreamVectors { inputs: vec![inputs], expected, status: vec![0u128.into()], control: ControlScript { steps: s }, memory: None }
}

/// References for a test: descriptors of pixels of the image (exact
/// matches exist) and random ones, with ROIs of random sizes and places,
/// some partly outside the image and one empty.
pub fn references(img: &GrayImage, pairs: &[Pair], n: usize, seed: u64) -> Vec<Reference> {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (w, h) = (img.width as i64, img.height as i64);
    (0..n)
        .map(|i| {
            let x = (next() % w as u64) as i64;
            let y = (next() % h as u64) as i64;
            let descriptor = match (i % 3, brief::descriptor(img, x as usize, y as usize, pairs)) {
                (0 | 1, Some(d)) => d,
                _ => (next() as u128) << 64 | next() as u128,
            };
            let size = 1 + (next() % 24) as u32;
            let roi = if i == n - 1 && n > 2 {
                Roi { x0: 3, y0: 3, width: 0, height: 5 }
            } else {
                Roi { x0: x - size as i64 / 2, y0: y - size as i64 / 2, width: size, height: 1 + (next() % 24) as u32 }
            };
            Reference { descriptor, roi }
        })
        .collect()
}

/// The Hamming unit with a valid bit beside it (reset, delayed with the
/// pipeline), its distance shown only when valid: every output is defined
/// on the four-state engine from the first cycle.
pub fn hamming_design() -> TestDesign {
    use slamhdl_cores::frontend::hamming;
    use slamhdl_hdl::blocks::pipe::Pipe;
    use slamhdl_hdl::{mux, ModuleBuilder, Ty, Val};
    let unit = hamming::build("t").unwrap_or_else(|e| panic!("{e}"));
    let mut m = ModuleBuilder::new("t_hamming_top");
    let ce = m.input("ce", Ty::bit());
    let valid = m.input("valid", Ty::bit());
    let a = m.input("a", Ty::u(hamming::BITS));
    let b = m.input("b", Ty::u(hamming::BITS));
    let u = m.instance("u_hamming", &unit, &[("ce", ce.clone()), ("a", a), ("b", b)]);
    let mut p = Pipe::new("v", &ce);
    let mut v = p.at(&valid, 0);
    for k in 1..=hamming::LATENCY {
        v = p.reg_reset(&mut m, &format!("valid_s{k}"), &v, 0);
    }
    m.output_val("out_valid", &v.v);
    m.output_val("distance", &mux(&v.v, &u.out("distance"), &Val::uint(hamming::DISTANCE_BITS, 0)));
    TestDesign::new(m)
}
