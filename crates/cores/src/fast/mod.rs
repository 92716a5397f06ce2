//! The FAST-9/16 corner detector of Piat et al. (section 6.1.1), streaming one
//! pixel per clock. The behaviour is specified in `docs/fast.md`.
//!
//! Structure (each a Verilog module of its own):
//!
//! | module | stages | role |
//! | --- | --- | --- |
//! | `<name>_fast_window` | 2 | line buffers in block RAM (six lines, 48-bit words) and the 7x7 window registers |
//! | `<name>_fast_thresholder` | 1 | brighter/darker vectors and the score terms of each circle pixel |
//! | `<name>_fast_contiguity` | 1 | N contiguous pixels of one polarity, all 16 arcs in parallel |
//! | `<name>_fast_score` | 3 | two pipelined adder trees (two levels per stage) and their maximum |
//! | `<name>_fast` | 1 + control | frame controller, flush, score validation, output register |
//!
//! The whole pipeline advances on `ce = !out_valid || m_axis_corners_tready`,
//! so back-pressure stalls every stage at once and no beat is lost or
//! duplicated; the input is accepted whenever `ce` is 1 and the detector is
//! not flushing.

mod contiguity;
mod score;
mod thresholder;
mod window;

use slamhdl_hdl::blocks::pipe::Pipe;
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field};
use slamhdl_hdl::ir::Design;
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
}

/// Score width: 16 terms of at most 254 sum to at most 4064.
pub const SCORE_BITS: u32 = 12;

/// Cycles from the acceptance of a pixel to the output handshake of the
/// centre it completes (stage 0 → output register), stall-free.
pub const PIPELINE_DEPTH: u32 = 7;

/// Figures the report needs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FastInfo {
    /// Input beats a centre waits for beyond its own: `3W + 3`.
    pub window_delay: u32,
    /// [`PIPELINE_DEPTH`].
    pub pipeline_depth: u32,
    /// Cycles from the first input handshake to the first output handshake of
    /// a stall-free frame: `3W + 3 + PIPELINE_DEPTH`. The last output of the
    /// frame leaves `W*H - 1 + latency` cycles after the first input.
    pub latency: u32,
}

impl FastParams {
    /// The latency figures of this configuration.
    pub fn info(&self) -> FastInfo {
        let window_delay = 3 * self.width + 3;
        FastInfo { window_delay, pipeline_depth: PIPELINE_DEPTH, latency: window_delay + PIPELINE_DEPTH }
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
        Ok(())
    }
}

fn module_error(name: &str, msg: String) -> ElabError {
    ElabError::from(slamhdl_hdl::Diagnostic::new(name, slamhdl_hdl::ir::SrcLoc::caller(), msg))
}

/// The per-pixel FAST detector `<prefix>_fast`.
pub fn build(p: &FastParams) -> Result<Design, ElabError> {
    let name = format!("{}_fast", p.prefix);
    p.check().map_err(|e| module_error(&name, e))?;
    let (w, h) = (p.width, p.height);
    let xw = addr_bits(w);
    let yw = addr_bits(h + 4);
    let cyw = addr_bits(h);

    let window = window::build(&p.prefix, w)?;
    let thresholder = thresholder::build(&p.prefix)?;
    let contiguity = contiguity::build(&p.prefix, p.arc_length)?;
    let score = score::build(&p.prefix)?;

    let mut m = ModuleBuilder::new(&name);
    m.set_doc(&format!(
        "FAST-{}/16 corner detector, {}x{} pixels, one pixel per clock (docs/fast.md).",
        p.arc_length, w, h
    ));
    let info = p.info();
    m.set_latency(info.latency);

    let s = stream_in(&mut m, "pixels", &[Field::new("pixel", Ty::u(8))], true, true);
    let o = stream_out(
        &mut m,
        "corners",
        &[Field::new("score", Ty::u(SCORE_BITS)), Field::new("corner", Ty::bit())],
        true,
        true,
    );
    let threshold_port = m.input("threshold", Ty::u(8));
    let framing_errors = m.output("framing_errors", Ty::u(16));

    let (pixel, tuser, tlast) = (s.fields[0].clone(), s.user.clone().unwrap(), s.last.clone().unwrap());
    let lit = |v: u32, bits: u32| Val::uint(bits, v as u128);

    // ---- state
    let out_valid = m.reg("out_valid", Ty::bit(), Some(0));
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
    let ce = m.name("ce", &(!out_valid.q() | o.ready.clone()));
    let s_ready = m.name("pixels_ready", &(&ce & &!flushing.q()));
    m.assign(&s.ready, &s_ready);
    let acc = m.name("accept", &(&s.valid & &s_ready));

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
    let issue = m.name(
        "issue",
        &(&valid0 & &(&pos_y.gt(&lit(3, yw)) | &(&pos_y.equals(&lit(3, yw)) & &pos_x.ge(&lit(3, xw))))),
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
    let n_err = &(&err_tuser + &err_tlast) + &err_stray;
    m.set_next(&errors, &(&errors.q() + &n_err).quantize(Ty::u(16), Round::Floor, Overflow::Saturate));
    m.assign(&framing_errors, &errors.q());

    // ---- datapath
    let mut pipe = Pipe::new("pipe", &ce);
    let win = m.instance(
        "u_window",
        &window,
        &[("ce", ce.clone()), ("valid", valid0.clone()), ("pixel", pixel0), ("col", pos_x.clone())],
    );
    let get = |outs: &[(String, Val)], n: &str| outs.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone()).unwrap();
    // control that travels with the centre, decided at stage 0
    let s0 = |v: &Val| pipe_at(v, 0);
    let cand = m.name(
        "candidate",
        &(&(&cx.q().ge(&lit(3, xw)) & &cx.q().le(&lit(w - 4, xw))) & &(&cy.q().ge(&lit(3, cyw)) & &cy.q().le(&lit(h - 4, cyw)))),
    );
    let first = m.name("centre_first", &(&cx.q().is_zero() & &cy.q().is_zero()));
    let thr_at_window = pipe.delay_to(&mut m, "threshold", &s0(&thr.q()), window::LATENCY);

    let mut th_inputs: Vec<(&str, Val)> = vec![("ce", ce.clone()), ("centre", get(&win, "centre")), ("threshold", thr_at_window.v.clone())];
    let circle_names: Vec<String> = (0..16).map(|i| format!("circle_{i}")).collect();
    for n in &circle_names {
        th_inputs.push((n.as_str(), get(&win, n)));
    }
    let th = m.instance("u_thresholder", &thresholder, &th_inputs);
    let th_stage = window::LATENCY + thresholder::LATENCY;

    let ct = m.instance("u_contiguity", &contiguity, &[("ce", ce.clone()), ("bright", get(&th, "bright")), ("dark", get(&th, "dark"))]);
    let mut sc_inputs: Vec<(&str, Val)> = vec![("ce", ce.clone())];
    let term_names: Vec<String> = (0..16).flat_map(|i| [format!("bterm_{i}"), format!("dterm_{i}")]).collect();
    for n in &term_names {
        sc_inputs.push((n.as_str(), get(&th, n)));
    }
    let sc = m.instance("u_score", &score, &sc_inputs);
    let score_stage = th_stage + score::LATENCY;
    let arc = pipe.delay_to(&mut m, "arc", &pipe_at(&get(&ct, "corner"), th_stage + contiguity::LATENCY), score_stage);
    let cand_v = pipe.delay_to(&mut m, "candidate", &s0(&cand), score_stage);
    let first_v = pipe.delay_to(&mut m, "first", &s0(&first), score_stage);
    let last_v = pipe.delay_to(&mut m, "eol", &s0(&centre_eol), score_stage);
    // the issue bit is the valid of the centre pipeline: reset, and registered per stage
    let mut valid = s0(&issue);
    for k in 1..=score_stage {
        valid = pipe.reg_reset(&mut m, &format!("valid_s{k}"), &valid, 0);
    }
    // ---- score validation and the output register (stage score_stage + 1)
    let corner = m.name("corner", &(&arc.v & &cand_v.v));
    let score_v = m.name("score_valid", &mux(&corner, &get(&sc, "score"), &Val::uint(SCORE_BITS, 0)));
    m.set_next(&out_valid, &valid.v);
    m.set_enable(&out_valid, &ce);
    let out_corner = m.register("out_corner", &corner, Some(&ce), None);
    let out_score = m.register("out_score", &score_v, Some(&ce), None);
    let out_first = m.register("out_first", &first_v.v, Some(&ce), None);
    let out_last = m.register("out_last", &last_v.v, Some(&ce), None);
    debug_assert_eq!(score_stage + 1, PIPELINE_DEPTH);
    o.drive(&mut m, &out_valid.q(), &[out_score, out_corner], Some(&out_first), Some(&out_last));
    m.finish()
}

fn pipe_at(v: &Val, stage: u32) -> slamhdl_hdl::blocks::pipe::Staged {
    slamhdl_hdl::blocks::pipe::Staged { v: v.clone(), stage }
}
