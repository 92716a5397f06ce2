//! The SLAM front end of Piat et al. 2018 (section 6.3, Fig. 21) on one
//! pixel stream: the FAST detector with its window grown to the 9x9 patch
//! that BRIEF shares (Fig. 20), the BRIEF unit inside it, the tessellation
//! carrying each tile corner's descriptor, and the correlator array with
//! its register map. Specified in `docs/brief.md`.
//!
//! | module | role |
//! | --- | --- |
//! | `<name>_brief` | the 128 tests, one descriptor per clock ([`brief`]) |
//! | `<name>_hamming` | XOR, 6-bit popcounts, adder tree, latency 4 ([`hamming`]) |
//! | `<name>_correlator_core` | one reference and ROI, its best match ([`correlator`]) |
//! | `<name>_correlator` | M cores, the register map, the frame sequencer ([`correlator`]) |
//! | `<name>_frontend` | the top: streams, host port, the pipeline enable |
//!
//! As in the FAST top, every output stream leaves through a skid buffer and
//! the whole pipeline advances on `ce`, the AND of their readies. A
//! start-of-frame beat is held at the input until the correlator array has
//! loaded the frame's configuration (`sof_allowed`).

pub mod axi;
pub mod brief;
pub mod correlator;
pub mod hamming;
pub mod regmap;

use crate::fast::{self, FastParams, SCORE_BITS};
use crate::tessellation::{self, TileGeometry, TileParams};
use correlator::CorrelatorParams;
use slamhdl_hdl::blocks::skid::skid;
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field, Stream};
use slamhdl_hdl::ir::{Design, StreamRole};
use slamhdl_hdl::{ElabError, ModuleBuilder, Ty, Val};

/// `StreamRole::kind` of the matches stream (one beat per core per frame).
pub const MATCH_STREAM: &str = "match";
/// `StreamRole::kind` of the per-pixel descriptor stream.
pub const DESCRIPTOR_STREAM: &str = "descriptor";
/// `StreamRole::kind` of the tile stream with descriptors.
pub const TILE_STREAM: &str = "tile_descriptor";

/// Generation-time parameters of the front end.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrontendParams {
    /// The detector's (its `brief` holds the tests, its `tiles` the grid).
    pub fast: FastParams,
    /// M, 1 ..= 64.
    pub cores: u32,
    /// Only FAST corners are correlator candidates.
    pub corners_only: bool,
    /// Whether the top has the per-pixel descriptor stream `m_axis_descriptors`.
    pub descriptor_output: bool,
}

/// Figures the report needs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrontendInfo {
    /// Input beats a centre waits for beyond its own: `4W + 4`.
    pub window_delay: u32,
    /// The Hamming unit's latency (the paper's is 4).
    pub hamming_latency: u32,
    /// Cycles of the load of the cores' configuration at a frame's start
    /// (the read latency included): the first pixel is accepted
    /// `load_cycles + 1` cycles after it is presented to an armed, idle
    /// front end.
    pub load_cycles: u32,
    /// Cycles of the store of their results after a frame (stall-free).
    pub store_cycles: u32,
    /// `L` of a stall-free frame: it takes `W * H + L` cycles from its
    /// first pixel handshake to its last `m_axis_matches` handshake.
    pub frame_latency: u32,
}

impl FrontendParams {
    /// The correlator array's parameters.
    pub fn correlator(&self) -> CorrelatorParams {
        CorrelatorParams {
            prefix: self.fast.prefix.clone(),
            width: self.fast.width,
            height: self.fast.height,
            cores: self.cores,
            corners_only: self.corners_only,
        }
    }

    /// The latency figures.
    pub fn info(&self) -> FrontendInfo {
        let f = self.fast.info();
        let load = correlator::load_cycles(self.cores);
        let store = correlator::store_cycles(self.cores);
        // from the first pixel handshake: W*H beats, then the flush of
        // 4W + 4 beats after which the last centre is issued; its result
        // through the detector, the array's input register and the cores;
        // one cycle into STORE; the last core's beat 6(M - 1) cycles into
        // it; the skid buffer's register (measured: engines/tests/frontend.rs)
        let frame_latency = f.window_delay
            + fast::DETECTOR_DEPTH
            + 1
            + correlator::CORE_LATENCY
            + 1
            + regmap::RESULT_WORDS * (self.cores - 1)
            + 1;
        FrontendInfo {
            window_delay: f.window_delay,
            hamming_latency: hamming::LATENCY,
            load_cycles: load,
            store_cycles: store,
            frame_latency,
        }
    }

    /// The fields of `m_axis_tiles`, from bit 0.
    pub fn tile_fields(&self) -> Vec<Field> {
        let mut f = self.geometry().fields();
        f.push(Field::new("described", Ty::bit()));
        f.push(Field::new("descriptor", Ty::u(brief::TESTS as u32)));
        f
    }

    /// The fields of `m_axis_matches`, from bit 0.
    pub fn match_fields(&self) -> Vec<Field> {
        let (xw, yw) = self.correlator().widths();
        vec![
            Field::new("core", Ty::u(6)),
            Field::new("found", Ty::bit()),
            Field::new("x", Ty::u(xw)),
            Field::new("y", Ty::u(yw)),
            Field::new("distance", Ty::u(hamming::DISTANCE_BITS)),
            Field::new("descriptor", Ty::u(brief::TESTS as u32)),
        ]
    }

    /// The fields of `m_axis_descriptors`, from bit 0.
    pub fn descriptor_fields() -> Vec<Field> {
        vec![Field::new("described", Ty::bit()), Field::new("descriptor", Ty::u(brief::TESTS as u32))]
    }

    /// The tile grid.
    pub fn geometry(&self) -> TileGeometry {
        TileGeometry::new(self.fast.width, self.fast.height, self.tiles())
    }

    fn tiles(&self) -> &TileParams {
        self.fast.tiles.as_ref().expect("the front end has the tessellation")
    }

    fn check(&self) -> Result<(), String> {
        if self.fast.brief.is_none() || self.fast.tiles.is_none() {
            return Err("the front end needs BRIEF's tests and the tessellation".into());
        }
        if !(1..=regmap::MAX_CORES).contains(&self.cores) {
            return Err(format!("{} correlator cores, outside 1..=64", self.cores));
        }
        Ok(())
    }
}

fn raster_role(kind: &str) -> StreamRole {
    StreamRole { kind: kind.into(), tuser: Some("start of frame".into()), tlast: Some("end of line".into()) }
}

/// The top `<prefix>_frontend`.
pub fn build(p: &FrontendParams) -> Result<Design, ElabError> {
    let name = format!("{}_frontend", p.fast.prefix);
    if let Err(e) = p.check() {
        return Err(ElabError::from(slamhdl_hdl::Diagnostic::new(&name, slamhdl_hdl::ir::SrcLoc::caller(), e)));
    }
    let detector = fast::build_detector(&p.fast)?;
    let tess = tessellation::build_with_payload(&p.fast.prefix, p.fast.width, p.fast.height, p.tiles(), 1 + brief::TESTS as u32)?;
    let array = correlator::build(&p.correlator())?;
    let mut m = ModuleBuilder::new(&name);
    let t = p.tiles();
    m.set_doc(&format!(
        "SLAM front end, {}x{} pixels, one pixel per clock: FAST-{}/16, the best corner of each {}x{} tile with its BRIEF descriptor, {} Hamming correlator cores (docs/brief.md).",
        p.fast.width, p.fast.height, p.fast.arc_length, t.tile_width, t.tile_height, p.cores
    ));

    let s = stream_in(&mut m, "pixels", &[Field::new("pixel", Ty::u(8))], true, true);
    m.set_stream_role("s_axis_pixels", raster_role(fast::PIXEL_STREAM));
    let threshold = m.input("threshold", Ty::u(8));
    let host_en = m.input("host_en", Ty::bit());
    let host_we = m.input("host_we", Ty::bit());
    let host_addr = m.input("host_addr", Ty::u(regmap::ADDR_BITS));
    let host_wdata = m.input("host_wdata", Ty::u(32));
    let framing_errors = m.output("framing_errors", Ty::u(16));
    let tiles_out = stream_out(&mut m, "tiles", &p.tile_fields(), true, true);
    m.set_stream_role(
        "m_axis_tiles",
        StreamRole { kind: TILE_STREAM.into(), tuser: Some("tile (0, 0)".into()), tlast: Some("last tile of a tile row".into()) },
    );
    let matches_out = stream_out(&mut m, "matches", &p.match_fields(), true, true);
    m.set_stream_role(
        "m_axis_matches",
        StreamRole { kind: MATCH_STREAM.into(), tuser: Some("core 0".into()), tlast: Some("core M - 1".into()) },
    );
    let corners_out = p.fast.pixel_output.then(|| {
        let out = stream_out(&mut m, "corners", &[Field::new("score", Ty::u(SCORE_BITS)), Field::new("corner", Ty::bit())], true, true);
        m.set_stream_role("m_axis_corners", raster_role(fast::CORNER_STREAM));
        out
    });
    let descriptors_out = p.descriptor_output.then(|| {
        let out = stream_out(&mut m, "descriptors", &FrontendParams::descriptor_fields(), true, true);
        m.set_stream_role("m_axis_descriptors", raster_role(DESCRIPTOR_STREAM));
        out
    });

    let ce = m.wire("ce", Ty::bit());
    let sof_allowed = m.wire("sof_allowed", Ty::bit());
    let user = s.user.clone().expect("tuser");
    // a start-of-frame beat waits until the cores hold the frame's configuration
    let pass = m.name("pixel_pass", &(&!user.clone() | &sof_allowed.v()));
    let det = m.instance(
        "u_detector",
        &detector,
        &[
            ("ce", ce.v()),
            ("in_valid", &s.valid & &pass),
            ("in_pixel", s.fields[0].clone()),
            ("in_tuser", user.clone()),
            ("in_tlast", s.last.clone().expect("tlast")),
            ("threshold", threshold),
        ],
    );
    let in_ready = det.out("in_ready");
    m.assign(&s.ready, &(&in_ready & &pass));
    m.assign(&framing_errors, &det.out("framing_errors"));
    let sof_waiting = m.name("sof_waiting", &(&s.valid & &user));
    let sof_accepted = m.name("sof_accepted", &(&(&sof_waiting & &sof_allowed.v()) & &in_ready));

    let arr = m.instance(
        "u_correlator",
        &array,
        &[
            ("ce", ce.v()),
            ("valid", det.out("res_valid")),
            ("first", det.out("res_first")),
            ("described", det.out("res_described")),
            ("corner", det.out("res_corner")),
            ("descriptor", det.out("res_descriptor")),
            ("sof_waiting", sof_waiting),
            ("sof_accepted", sof_accepted),
            ("det_open", det.out("status_open")),
            ("det_discarding", det.out("status_discarding")),
            ("host_en", host_en),
            ("host_we", host_we),
            ("host_addr", host_addr),
            ("host_wdata", host_wdata),
        ],
    );
    m.assign(&sof_allowed, &arr.out("sof_allowed"));
    m.output_val("host_rdata", &arr.out("host_rdata"));
    m.output_val("result_available", &arr.out("result_available"));
    m.output_val("busy", &arr.out("busy"));

    let mut readies = vec![];
    // tiles, each corner with its descriptor
    let payload = slamhdl_hdl::value::concat(&[det.out("res_described"), det.out("res_descriptor")]);
    let tu = m.instance(
        "u_tessellation",
        &tess,
        &[
            ("ce", ce.v()),
            ("valid", det.out("res_valid")),
            ("corner", det.out("res_corner")),
            ("score", det.out("res_score")),
            ("first", det.out("res_first")),
            ("payload", payload),
        ],
    );
    let tp = tu.out("tile_payload");
    let mut fields: Vec<(&str, Val)> =
        ["score", "x", "y", "found", "col", "row"].iter().map(|f| (*f, tu.out(&format!("tile_{f}")))).collect();
    fields.push(("described", tp.bit(brief::TESTS as u32)));
    fields.push(("descriptor", tp.bits(0, brief::TESTS as u32)));
    let valid = &ce.v() & &tu.out("tile_valid");
    let (beats, ready) = Stream::new(&mut m, "tiles_in", &valid, &fields, Some(&tu.out("tile_first")), Some(&tu.out("tile_last")));
    readies.push(ready);
    let buffered = skid(&mut m, "tiles", beats);
    tiles_out.connect(&mut m, buffered);

    // the correlator results
    let mf: Vec<(&str, Val)> =
        ["core", "found", "x", "y", "distance", "descriptor"].iter().map(|f| (*f, arr.out(&format!("match_{f}")))).collect();
    let valid = &ce.v() & &arr.out("match_valid");
    let (beats, ready) = Stream::new(&mut m, "matches_in", &valid, &mf, Some(&arr.out("match_first")), Some(&arr.out("match_last")));
    readies.push(ready);
    let buffered = skid(&mut m, "matches", beats);
    matches_out.connect(&mut m, buffered);

    if let Some(out) = corners_out {
        let fields = [("score", det.out("res_score")), ("corner", det.out("res_corner"))];
        let valid = &ce.v() & &det.out("res_valid");
        let (beats, ready) =
            Stream::new(&mut m, "corners_in", &valid, &fields, Some(&det.out("res_first")), Some(&det.out("res_last")));
        readies.push(ready);
        let buffered = skid(&mut m, "corners", beats);
        out.connect(&mut m, buffered);
    }
    if let Some(out) = descriptors_out {
        let fields = [("described", det.out("res_described")), ("descriptor", det.out("res_descriptor"))];
        let valid = &ce.v() & &det.out("res_valid");
        let (beats, ready) =
            Stream::new(&mut m, "descriptors_in", &valid, &fields, Some(&det.out("res_first")), Some(&det.out("res_last")));
        readies.push(ready);
        let buffered = skid(&mut m, "descriptors", beats);
        out.connect(&mut m, buffered);
    }
    if !p.fast.pixel_output && !p.descriptor_output {
        m.unread(&det.out("res_last"));
    }
    let all_ready = readies.iter().skip(1).fold(readies[0].clone(), |a, r| &a & r);
    m.assign(&ce, &all_ready);
    m.finish()
}
