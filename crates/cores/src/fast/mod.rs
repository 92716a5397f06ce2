//! The FAST-9/16 corner detector of Piat et al. (section 6.1.1), streaming one
//! pixel per clock, with the image tessellation of section 6.1.2. The
//! behaviour is specified in `docs/fast.md` and `docs/tessellation.md`.
//!
//! Structure (each a Verilog module of its own):
//!
//! | module | stages | role |
//! | --- | --- | --- |
//! | `<name>_fast_window` | 2 | line buffers in block RAM (six lines, 48-bit words) and the 7x7 window registers |
//! | `<name>_fast_thresholder` | 1 | brighter/darker vectors and the score terms of each circle pixel |
//! | `<name>_fast_contiguity` | 1 | N contiguous pixels of one polarity, all 16 arcs in parallel |
//! | `<name>_fast_score` | 3 | two pipelined adder trees (two levels per stage) and their maximum |
//! | `<name>_fast_detector` | 6 | frame controller and flush, the four blocks above, score validation |
//! | `<name>_tessellation` | 1 | best corner per tile (`crate::tessellation`) |
//! | `<name>_fast` | +1 | the top: streams, the output registers, the pipeline enable |
//!
//! Each output stream leaves through a skid buffer
//! ([`skid`]: main and skid registers, its ready a register). The whole
//! pipeline advances on `ce`, the AND of the buffers' readies ("the skid
//! register is empty"), so no `tready` reaches the pipeline or
//! `s_axis_pixels_tready` combinationally; the pipeline offers a beat to the
//! buffers only in the cycles where it advances, so back-pressure stalls
//! every stage at once and no beat is lost or duplicated. The input is accepted whenever `ce` is 1 and the
//! detector is not flushing. Tile beats are sparse, so back-pressure on the
//! tile stream rarely stalls the pipeline.

pub mod axi;
mod contiguity;
mod score;
mod thresholder;
mod window;

use crate::tessellation::{self, TileGeometry, TileParams};
use slamhdl_hdl::blocks::pipe::Pipe;
use slamhdl_hdl::blocks::skid::skid;
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field, Stream};
use slamhdl_hdl::ir::{Design, StreamRole};
use slamhdl_hdl::module::addr_bits;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Overflow, Round, Ty, Val};

/// Generation-time parameters of the detector.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FastParams {
    /// Prefix of every module name (the configuration's name).
    pub prefix: String,
    /// Image width in pixels, 7 ..= 4096.
    pub width: u32,
    /// Image height in pixels, 7 ..= 4096.
    pub height: u32,
    /// Contiguous arc length N, 9 ..= 12.
    pub arc_length: u32,
    /// Default threshold t, 1 ..= 255 (used when the `threshold` port is 0).
    pub threshold: u8,
    /// Whether the top has the per-pixel corner stream `m_axis_corners`.
    pub pixel_output: bool,
    /// The tile grid of the tile stream `m_axis_tiles`, if the top has it.
    pub tiles: Option<TileParams>,
    /// The 128 BRIEF tests `[dx1, dy1, dx2, dy2]` (`docs/brief.md`), when the
    /// detector also describes every pixel: its window is then 9x9 (radius
    /// 4) instead of 7x7, and it has the outputs `res_described` and
    /// `res_descriptor` ([`crate::frontend`]).
    pub brief: Option<Vec<[i8; 4]>>,
}

/// Score width, defined in [`crate::corner`] (shared with the tessellation).
pub use crate::corner::SCORE_BITS;

/// Stages from the acceptance of a pixel to the detector's (unregistered)
/// result for the centre it completes (the window, the thresholder, the
/// contiguity and the score; BRIEF's descriptor is delayed to it).
pub const DETECTOR_DEPTH: u32 = 6;

/// `StreamRole::kind` of the top's pixel input (one 8-bit pixel per beat, raster order).
pub const PIXEL_STREAM: &str = "pixel";
/// `StreamRole::kind` of the per-pixel corner stream (one beat per pixel).
pub const CORNER_STREAM: &str = "corner";
/// `StreamRole::kind` of the tile stream (one beat per tile, row-major).
pub const TILE_STREAM: &str = "tile";

/// A raster stream's role: `tuser` marks the first pixel of a frame,
/// `tlast` the last pixel of a line.
fn raster_role(kind: &str) -> StreamRole {
    StreamRole { kind: kind.into(), tuser: Some("start of frame".into()), tlast: Some("end of line".into()) }
}

/// Cycles from the acceptance of a pixel to the output handshake of the
/// centre it completes on `m_axis_corners` (stall-free).
pub const PIPELINE_DEPTH: u32 = DETECTOR_DEPTH + 1;

/// Cycles from the acceptance of a pixel to the handshake of the tile beat it
/// completes on `m_axis_tiles` (stall-free).
pub const TILE_DEPTH: u32 = DETECTOR_DEPTH + tessellation::LATENCY + 1;

/// Figures the report needs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FastInfo {
    /// Input beats a centre waits for beyond its own: `3W + 3`.
    pub window_delay: u32,
    /// [`PIPELINE_DEPTH`].
    pub pipeline_depth: u32,
    /// Cycles from the first input handshake to the first output handshake
    /// on `m_axis_corners` of a stall-free frame: `3W + 3 + PIPELINE_DEPTH`.
    /// The last per-pixel output of the frame leaves `W*H - 1 + latency`
    /// cycles after the first input.
    pub latency: u32,
    /// For the tile stream: cycles from the first input handshake of a
    /// stall-free frame to the handshake of its last tile beat, minus
    /// `W*H - 1`. The last tile's emission pixel `(xe, ye)` is decided when
    /// input pixel `ye*W + xe + 3W + 3` arrives, which is the frame's last
    /// pixel unless the last tile has no candidate pixels.
    pub tile_latency: Option<u32>,
}

impl FastParams {
    /// The window's radius: 3 (7x7), or 4 (9x9) with BRIEF.
    pub fn radius(&self) -> u32 {
        if self.brief.is_some() {
            4
        } else {
            3
        }
    }

    /// The latency figures of this configuration.
    pub fn info(&self) -> FastInfo {
        let (w, h) = (self.width as u64, self.height as u64);
        let r = self.radius();
        let window_delay = r * self.width + r;
        let tile_latency = self.tiles.as_ref().map(|t| {
            let g = TileGeometry::new(self.width, self.height, t);
            let (xe, ye) = g.emission_pixel(g.rows - 1, g.cols - 1);
            let last = ye as u64 * w + xe as u64 + window_delay as u64 + TILE_DEPTH as u64;
            (last - (w * h - 1)) as u32
        });
        FastInfo { window_delay, pipeline_depth: PIPELINE_DEPTH, latency: window_delay + PIPELINE_DEPTH, tile_latency }
    }

    fn check(&self) -> Result<(), String> {
        if !(7..=4096).contains(&self.width) || !(7..=4096).contains(&self.height) {
            return Err(format!("image size {}x{} outside 7..=4096", self.width, self.height));
        }
        if !(9..=12).contains(&self.arc_length) {
            return Err(format!("arc length {} outside 9..=12", self.arc_length));
        }
        if self.threshold == 0 {
            return Err("threshold 0 is not allowed (1..=255)".into());
        }
        if let Some(t) = &self.tiles {
            t.check(self.width, self.height)?;
        }
        if let Some(pairs) = &self.brief {
            if self.width < 9 || self.height < 9 {
                return Err(format!("image size {}x{}: BRIEF's 9x9 patch needs at least 9x9", self.width, self.height));
            }
            if pairs.len() != crate::frontend::brief::TESTS || pairs.iter().flatten().any(|c| !(-4..=4).contains(c)) {
                return Err(format!("{} BRIEF tests, or an offset outside -4..=4 (128 within the patch)", pairs.len()));
            }
        }
        Ok(())
    }
}

#[track_caller]
fn module_error(name: &str, msg: String) -> ElabError {
    ElabError::from(slamhdl_hdl::Diagnostic::new(name, slamhdl_hdl::ir::SrcLoc::caller(), msg))
}

/// The detector module `<prefix>_fast_detector`: frame controller, window,
/// thresholder, contiguity and score. Its results are at stage
/// [`DETECTOR_DEPTH`] after the acceptance of the pixel that completes them,
/// unregistered: the top adds the output registers of the streams it has.
pub fn build_detector(p: &FastParams) -> Result<Design, ElabError> {
    let name = format!("{}_fast_detector", p.prefix);
    p.check().map_err(|e| module_error(&name, e))?;
    let (w, h) = (p.width, p.height);
    let r = p.radius();
    let xw = addr_bits(w);
    // the input row runs past the frame by R rows and R pixels while flushing
    let yw = addr_bits(h + r + 1);
    let cyw = addr_bits(h);
    let brief_points: Vec<(i32, i32)> = p
        .brief
        .iter()
        .flatten()
        .flat_map(|t| [(t[0] as i32, t[1] as i32), (t[2] as i32, t[3] as i32)])
        .collect();

    let window = window::build(&p.prefix, w, r, &brief_points)?;
    let thresholder = thresholder::build(&p.prefix)?;
    let contiguity = contiguity::build(&p.prefix, p.arc_length)?;
    let score = score::build(&p.prefix)?;

    let mut m = ModuleBuilder::new(&name);
    m.set_doc(&format!(
        "FAST-{}/16 detector core, {}x{} pixels: frame control, window, thresholder, contiguity, score (docs/fast.md){}.",
        p.arc_length,
        w,
        h,
        if p.brief.is_some() { ", BRIEF descriptors (docs/brief.md)" } else { "" }
    ));
    m.set_latency(DETECTOR_DEPTH);
    let ce = m.input("ce", Ty::bit());
    let in_valid = m.input("in_valid", Ty::bit());
    let pixel = m.input("in_pixel", Ty::u(8));
    let tuser = m.input("in_tuser", Ty::bit());
    let tlast = m.input("in_tlast", Ty::bit());
    let threshold_port = m.input("threshold", Ty::u(8));
    let in_ready = m.output("in_ready", Ty::bit());
    let framing_errors = m.output("framing_errors", Ty::u(16));
    let lit = |v: u32, bits: u32| Val::uint(bits, v as u128);

    // ---- state
    let open = m.reg("frame_open", Ty::bit(), Some(0));
    let discarding = m.reg("discarding", Ty::bit(), Some(1)); // reset counts as an abort
    let flushing = m.reg("flushing", Ty::bit(), Some(0));
    let in_x = m.reg("in_x", Ty::u(xw), Some(0));
    let in_y = m.reg("in_y", Ty::u(yw), Some(0));
    let cx = m.reg("centre_x", Ty::u(xw), Some(0));
    let cy = m.reg("centre_y", Ty::u(cyw), Some(0));
    let thr = m.reg("threshold_frame", Ty::u(8), Some(p.threshold as i128));
    let errors = m.reg("framing_error_count", Ty::u(16), Some(0));

    // ---- handshake
    let s_ready = m.name("pixels_ready", &(&ce & &!flushing.q()));
    m.assign(&in_ready, &s_ready);
    let acc = m.name("accept", &(&in_valid & &s_ready));

    // ---- framing (stage 0)
    let opening = m.name("opening", &(&acc & &tuser));
    let zero_x = Val::uint(xw, 0);
    let zero_y = Val::uint(yw, 0);
    let pos_x = m.name("pos_x", &mux(&opening, &zero_x, &in_x.q()));
    let pos_y = m.name("pos_y", &mux(&opening, &zero_y, &in_y.q()));
    let end_of_line = m.name("end_of_line", &pos_x.equals(&lit(w - 1, xw)));
    let last_pixel = m.name("last_pixel", &(&end_of_line & &pos_y.equals(&lit(h - 1, yw))));
    let tlast_ok = tlast.equals(&end_of_line);
    let in_frame = &open.q() | &opening;
    let good = m.name("good_beat", &(&(&acc & &in_frame) & &tlast_ok));
    let err_tuser = m.name("error_tuser", &(&opening & &open.q()));
    let err_tlast = m.name("error_tlast", &(&(&acc & &in_frame) & &!tlast_ok.clone()));
    let err_stray = m.name("error_stray", &(&(&acc & &!tuser.clone()) & &(&!open.q() & &!discarding.q())));
    let flush_beat = &flushing.q() & &ce;
    let valid0 = m.name("beat_valid", &(&good | &flush_beat));
    let pixel0 = m.name("beat_pixel", &mux(&flushing.q(), &Val::uint(8, 0), &pixel));
    // the centre (cx, cy) is complete once pixel (cx + R, cy + R) is in
    let issue = m.name(
        "issue",
        &(&valid0 & &(&pos_y.gt(&lit(r, yw)) | &(&pos_y.equals(&lit(r, yw)) & &pos_x.ge(&lit(r, xw))))),
    );
    let centre_eol = cx.q().equals(&lit(w - 1, xw));
    let last_centre = m.name("last_centre", &(&(&issue & &centre_eol) & &cy.q().equals(&lit(h - 1, cyw))));

    // ---- next state
    let inc_wrap = |v: &Val, bits: u32, wrap: &Val| -> Val {
        let one = (v + Val::uint(1, 1)).quantize(Ty::u(bits), Round::Floor, Overflow::Wrap);
        mux(wrap, &Val::uint(bits, 0), &one)
    };
    let nx = inc_wrap(&pos_x, xw, &end_of_line);
    let ny = mux(&end_of_line, &(&pos_y + Val::uint(1, 1)).quantize(Ty::u(yw), Round::Floor, Overflow::Wrap), &pos_y);
    m.set_next(&in_x, &nx);
    m.set_next(&in_y, &ny);
    m.set_enable(&in_x, &valid0);
    m.set_enable(&in_y, &valid0);

    let ncx = inc_wrap(&cx.q(), xw, &centre_eol);
    let ncy = mux(&centre_eol, &(&cy.q() + Val::uint(1, 1)).quantize(Ty::u(cyw), Round::Floor, Overflow::Wrap), &cy.q());
    m.set_next(&cx, &mux(&opening, &Val::uint(xw, 0), &ncx));
    m.set_next(&cy, &mux(&opening, &Val::uint(cyw, 0), &ncy));
    m.set_enable(&cx, &(&opening | &issue));
    m.set_enable(&cy, &(&opening | &issue));

    // open: cleared by a bad tlast or the last pixel, set by an opening beat
    let close = &err_tlast | &(&good & &last_pixel);
    m.set_next(&open, &mux(&close, &Val::bool(false), &mux(&opening, &Val::bool(true), &open.q())));
    m.set_next(&flushing, &mux(&flushing.q(), &!last_centre.clone(), &(&good & &last_pixel)));
    let start_discard = &err_tlast | &err_stray;
    m.set_next(
        &discarding,
        &mux(&start_discard, &Val::bool(true), &mux(&opening, &Val::bool(false), &discarding.q())),
    );
    let port_or_default = mux(&threshold_port.is_zero(), &Val::uint(8, p.threshold as u128), &threshold_port);
    m.set_next(&thr, &mux(&opening, &port_or_default, &thr.q()));
    // framing errors: a mid-frame tuser and a bad tlast on the same beat are two
    // registered first, so that the counter's carry chain does not follow the
    // handshake logic; the count lags by one cycle
    let n_err = m.register("framing_error_events", &(&(&err_tuser + &err_tlast) + &err_stray), None, Some(0));
    m.set_next(&errors, &(&errors.q() + &n_err).quantize(Ty::u(16), Round::Floor, Overflow::Saturate));
    m.assign(&framing_errors, &errors.q());

    // ---- datapath
    let mut pipe = Pipe::new("pipe", &ce);
    let win = m.instance(
        "u_window",
        &window,
        &[("ce", ce.clone()), ("valid", valid0.clone()), ("pixel", pixel0), ("col", pos_x.clone())],
    );
    if p.brief.is_some() {
        // the front end's frame sequencer tells a frame cut short from one
        // that is flushing (crate::frontend::correlator)
        m.output_val("status_open", &open.q());
        m.output_val("status_discarding", &discarding.q());
    }
    // control that travels with the centre, decided at stage 0
    let s0 = |v: &Val| pipe_at(v, 0);
    let cand = m.name(
        "candidate",
        &(&(&cx.q().ge(&lit(3, xw)) & &cx.q().le(&lit(w - 4, xw))) & &(&cy.q().ge(&lit(3, cyw)) & &cy.q().le(&lit(h - 4, cyw)))),
    );
    let first = m.name("centre_first", &(&cx.q().is_zero() & &cy.q().is_zero()));
    let thr_at_window = pipe.delay_to(&mut m, "threshold", &s0(&thr.q()), window::LATENCY);

    let mut th_inputs: Vec<(&str, Val)> = vec![("ce", ce.clone()), ("centre", win.out("centre")), ("threshold", thr_at_window.v.clone())];
    let circle_names: Vec<String> = (0..16).map(|i| format!("circle_{i}")).collect();
    for n in &circle_names {
        th_inputs.push((n.as_str(), win.out(n)));
    }
    let th = m.instance("u_thresholder", &thresholder, &th_inputs);
    let th_stage = window::LATENCY + thresholder::LATENCY;

    let ct = m.instance("u_contiguity", &contiguity, &[("ce", ce.clone()), ("bright", th.out("bright")), ("dark", th.out("dark"))]);
    let mut sc_inputs: Vec<(&str, Val)> = vec![("ce", ce.clone())];
    let term_names: Vec<String> = (0..16).flat_map(|i| [format!("bterm_{i}"), format!("dterm_{i}")]).collect();
    for n in &term_names {
        sc_inputs.push((n.as_str(), th.out(n)));
    }
    let sc = m.instance("u_score", &score, &sc_inputs);
    let score_stage = th_stage + score::LATENCY;
    let arc = pipe.delay_to(&mut m, "arc", &pipe_at(&ct.out("corner"), th_stage + contiguity::LATENCY), score_stage);
    let cand_v = pipe.delay_to(&mut m, "candidate", &s0(&cand), score_stage);
    let first_v = pipe.delay_to(&mut m, "first", &s0(&first), score_stage);
    // the issue bit is the valid of the centre pipeline: reset, and registered per stage
    let mut valid = s0(&issue);
    for k in 1..=score_stage {
        valid = pipe.reg_reset(&mut m, &format!("valid_s{k}"), &valid, 0);
    }
    // ---- score validation
    let corner = m.name("corner", &(&arc.v & &cand_v.v));
    let score_v = m.name("score_valid", &mux(&corner, &sc.out("score"), &Val::uint(SCORE_BITS, 0)));
    debug_assert_eq!(score_stage, DETECTOR_DEPTH);
    m.output_val("res_valid", &valid.v);
    m.output_val("res_corner", &corner);
    m.output_val("res_score", &score_v);
    m.output_val("res_first", &first_v.v);
    if let Some(pairs) = &p.brief {
        let brief = crate::frontend::brief::build(&p.prefix, pairs)?;
        let ports: Vec<String> = crate::frontend::brief::inputs(pairs).iter().map(|&(dx, dy)| window::pixel_port(dx, dy, r)).collect();
        let inputs: Vec<(&str, Val)> =
            std::iter::once(("ce", ce.clone())).chain(ports.iter().map(|n| (n.as_str(), win.out(n)))).collect();
        let b = m.instance("u_brief", &brief, &inputs);
        let desc = pipe.delay_to(&mut m, "descriptor", &pipe_at(&b.out("descriptor"), window::LATENCY + crate::frontend::brief::LATENCY), score_stage);
        // BRIEF rule 4: 4 <= x <= W - 5, 4 <= y <= H - 5
        let described = m.name(
            "described",
            &(&(&cx.q().ge(&lit(4, xw)) & &cx.q().le(&lit(w - 5, xw))) & &(&cy.q().ge(&lit(4, cyw)) & &cy.q().le(&lit(h - 5, cyw)))),
        );
        let described_v = pipe.delay_to(&mut m, "described", &s0(&described), score_stage);
        m.output_val("res_described", &described_v.v);
        m.output_val("res_descriptor", &mux(&described_v.v, &desc.v, &Val::uint(crate::frontend::brief::TESTS as u32, 0)));
    }
    if p.pixel_output || p.brief.is_some() {
        // only the per-pixel streams mark line ends
        let last_v = pipe.delay_to(&mut m, "eol", &s0(&centre_eol), score_stage);
        m.output_val("res_last", &last_v.v);
    }
    m.finish()
}

/// The top `<prefix>_fast`: the pixel stream in; the per-pixel corner stream
/// (`m_axis_corners`, when [`FastParams::pixel_output`]) and the tile stream
/// (`m_axis_tiles`, when [`FastParams::tiles`] is set) out. The pipeline
/// advances when every output register is free or being read.
pub fn build(p: &FastParams) -> Result<Design, ElabError> {
    let name = format!("{}_fast", p.prefix);
    p.check().map_err(|e| module_error(&name, e))?;
    if !p.pixel_output && p.tiles.is_none() {
        return Err(module_error(&name, "the design has no output stream".into()));
    }
    let detector = build_detector(p)?;
    let tess = match &p.tiles {
        Some(t) => Some(tessellation::build(&p.prefix, p.width, p.height, t)?),
        None => None,
    };
    let mut m = ModuleBuilder::new(&name);
    let what = match (p.pixel_output, &p.tiles) {
        (true, Some(t)) => format!("per-pixel corners and the best corner of each {}x{} tile", t.tile_width, t.tile_height),
        (true, None) => "per-pixel corners".to_string(),
        (false, Some(t)) => format!("the best corner of each {}x{} tile", t.tile_width, t.tile_height),
        (false, None) => unreachable!("checked above"),
    };
    m.set_doc(&format!(
        "FAST-{}/16 corner detector, {}x{} pixels, one pixel per clock: {what} (docs/fast.md, docs/tessellation.md).",
        p.arc_length, p.width, p.height
    ));
    let info = p.info();
    m.set_latency(info.latency);

    let s = stream_in(&mut m, "pixels", &[Field::new("pixel", Ty::u(8))], true, true);
    m.set_stream_role("s_axis_pixels", raster_role(PIXEL_STREAM));
    let threshold_port = m.input("threshold", Ty::u(8));
    let framing_errors = m.output("framing_errors", Ty::u(16));
    let corners_out = p.pixel_output.then(|| {
        let out = stream_out(&mut m, "corners", &[Field::new("score", Ty::u(SCORE_BITS)), Field::new("corner", Ty::bit())], true, true);
        m.set_stream_role("m_axis_corners", raster_role(CORNER_STREAM));
        out
    });
    let tiles_out = tess.as_ref().map(|_| {
        let g = TileGeometry::new(p.width, p.height, p.tiles.as_ref().expect("tiles"));
        let out = stream_out(&mut m, "tiles", &g.fields(), true, true);
        m.set_stream_role(
            "m_axis_tiles",
            StreamRole {
                kind: TILE_STREAM.into(),
                tuser: Some("tile (0, 0)".into()),
                tlast: Some("last tile of a tile row".into()),
            },
        );
        out
    });
    // the pipeline advances while every output's skid buffer can take a
    // beat; their readies are registers: no combinational path from any tready
    let ce = m.wire("ce", Ty::bit());
    let det = m.instance(
        "u_detector",
        &detector,
        &[
            ("ce", ce.v()),
            ("in_valid", s.valid.clone()),
            ("in_pixel", s.fields[0].clone()),
            ("in_tuser", s.user.clone().expect("tuser")),
            ("in_tlast", s.last.clone().expect("tlast")),
            ("threshold", threshold_port),
        ],
    );
    m.assign(&s.ready, &det.out("in_ready"));
    m.assign(&framing_errors, &det.out("framing_errors"));
    // a beat is offered only in the cycles where the pipeline advances
    let mut readies = vec![];
    if let Some(out) = corners_out {
        let fields = [("score", det.out("res_score")), ("corner", det.out("res_corner"))];
        let valid = &ce.v() & &det.out("res_valid");
        let (beats, ready) =
            Stream::new(&mut m, "corners_in", &valid, &fields, Some(&det.out("res_first")), Some(&det.out("res_last")));
        readies.push(ready);
        let buffered = skid(&mut m, "corners", beats);
        out.connect(&mut m, buffered);
    }
    if let (Some(t), Some(out)) = (&tess, tiles_out) {
        let outs = m.instance(
            "u_tessellation",
            t,
            &[
                ("ce", ce.v()),
                ("valid", det.out("res_valid")),
                ("corner", det.out("res_corner")),
                ("score", det.out("res_score")),
                ("first", det.out("res_first")),
            ],
        );
        let fields: Vec<(&str, Val)> =
            ["score", "x", "y", "found", "col", "row"].iter().map(|f| (*f, outs.out(&format!("tile_{f}")))).collect();
        let valid = &ce.v() & &outs.out("tile_valid");
        let (beats, ready) =
            Stream::new(&mut m, "tiles_in", &valid, &fields, Some(&outs.out("tile_first")), Some(&outs.out("tile_last")));
        readies.push(ready);
        let buffered = skid(&mut m, "tiles", beats);
        out.connect(&mut m, buffered);
    }
    let all_ready = readies.iter().skip(1).fold(readies[0].clone(), |a, r| &a & r);
    m.assign(&ce, &all_ready);
    m.finish()
}

fn pipe_at(v: &Val, stage: u32) -> slamhdl_hdl::blocks::pipe::Staged {
    slamhdl_hdl::blocks::pipe::Staged { v: v.clone(), stage }
}
