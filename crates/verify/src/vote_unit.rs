//! The vote execute unit ([`slamhdl_cores::eventor::vote_unit`]) alone, on
//! a bench that feeds it PP rows directly: the wrapper `t_vu_<tag>` takes
//! `s_axis_rows` (per lane `k`, bits `17 k ..`: the vote bit, `x` (8
//! bits), `y` (8 bits); then `z0`, 8 bits; then a clear marker bit, see
//! [`clear_marker`]; `tlast` marks an end row) and
//! writes the DSI through its `m_axi_dsi<p>_*` ports into the DRAM model.
//! The unit's upstream is idle whenever no row is offered, so the bench's
//! random idle cycles make it flush at random times too.
//!
//! The expected memory is the golden model's
//! ([`slamhdl_emvs::dsi_memory::DsiLayout::execute_votes`], written from the
//! layout's rules, not from the RTL) on the same initial image. In map
//! mode (`clear = "map"`, [`views`]) the raw memory is not comparable (the
//! blocks not written since the clear keep their garbage): the DSI read
//! back through the validity maps
//! ([`DsiLayout::read_back_with_map`]) is compared with the golden model's
//! on a zero DSI ([`check_views`]).

use slamhdl_cores::eventor::interface::{ClearMode, EventorParams};
use slamhdl_cores::eventor::vote_unit;
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::memory::MemoryVectors;
use slamhdl_cosim::{Beat, TbSpec, Word};
use slamhdl_dram::MemImage;
use slamhdl_emvs::dsi::DsiShape;
use slamhdl_emvs::dsi_memory::DsiLayout;
use slamhdl_hdl::blocks::stream::{stream_in, Field};
use slamhdl_hdl::{ModuleBuilder, Ty, Val};

use crate::dsl::TestDesign;
use crate::eventor_pe_zi::test_design;

/// Where the bench puts the DSI.
pub const DSI_BASE: u64 = 0x0010_0000;

/// Bits of one lane in a row beat.
const LANE_BITS: u32 = 17;

/// The control ports the bench drives or reads.
pub const CONTROL: [&str; 8] = ["clear", "dsi_base", "map_base", "idle", "clearing", "block_updates", "block_rmws", "axi_errors"];

/// The wrapper `t_vu_<tag>` of `p`'s unit (see the [module doc](self));
/// `tag` tells the tests' scratch directories apart.
pub fn design(p: &EventorParams, tag: &str) -> TestDesign {
    let k_n = p.pe_count;
    let mut m = ModuleBuilder::new(&format!("t_vu_{tag}"));
    let clear_in = m.input("clear", Ty::bit());
    let base = m.input("dsi_base", Ty::u(32));
    let map_base = m.input("map_base", Ty::u(32));
    if p.vote.clear != ClearMode::Map {
        m.unread(&map_base);
    }
    let w = LANE_BITS * k_n + 8 + 1;
    let rows = stream_in(&mut m, "rows", &[Field::new("word", Ty::u(w))], false, true);
    let word = rows.fields[0].clone();
    let rows = rows.into_stream();
    // a clear marker (the word's top bit) waits until the unit is idle, then is taken as a clear pulse
    let marker = word.bit(w - 1);
    let vu_idle = m.wire("t_vu_idle", Ty::bit());
    let mark_fire = m.name("t_mark_fire", &(&(&rows.valid & &marker) & &vu_idle.v()));
    let to_unit_valid = &rows.valid & &!&marker;
    let upstream_idle = !&to_unit_valid;
    let zb = p.dsi.z_bits();
    let mut fields: Vec<(String, Val)> = vec![];
    for k in 0..k_n {
        fields.push((format!("v{k}"), word.bit(LANE_BITS * k)));
        fields.push((format!("x{k}"), word.bits(LANE_BITS * k + 1, 8)));
        fields.push((format!("y{k}"), word.bits(LANE_BITS * k + 9, 8)));
    }
    fields.push(("z0".into(), word.bits(LANE_BITS * k_n, zb)));
    for (n, wd) in [("nonpositive_w", 16), ("out_of_range", 16), ("cp_cycles", 32), ("pp_cycles", 32), ("framing_error", 1)] {
        fields.push((n.into(), Val::uint(wd, 0)));
    }
    let named: Vec<(&str, Val)> = fields.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let last = rows.last.clone().expect("rows have tlast");
    let (mapped, unit_ready) = slamhdl_hdl::blocks::stream::Stream::new(&mut m, "t_rows", &to_unit_valid, &named, None, Some(&last));
    rows.set_ready(&mut m, &slamhdl_hdl::mux(&marker, &vu_idle.v(), &unit_ready));
    let clear = &clear_in | &mark_fire;
    let vu = vote_unit::build(&mut m, p, mapped, &base, &map_base, &clear, &upstream_idle);
    let updates = m.reg("updates_q", Ty::u(48), Some(0));
    let rmws = m.reg("rmws_q", Ty::u(48), Some(0));
    let errors = m.reg("errors_q", Ty::u(32), Some(0));
    let one = |b: &Val| slamhdl_hdl::mux(b, &Val::uint(1, 1), &Val::uint(1, 0));
    m.set_next(&updates, &(&updates.q() + &one(&vu.update_taken)).bits(0, 48));
    m.set_next(&rmws, &(&rmws.q() + &vu.rmw_issued).bits(0, 48));
    m.set_next(&errors, &(&errors.q() + &vu.errors).bits(0, 32));
    for v in [&vu.row_taken, &vu.token_taken, &vu.clear_taken] {
        m.unread(v);
    }
    for (_, v) in &vu.token_info {
        m.unread(v);
    }
    m.assign(&vu_idle, &vu.idle);
    m.output_val("idle", &vu.idle);
    m.output_val("clearing", &vu.clearing);
    m.output_val("block_updates", &updates.q());
    m.output_val("block_rmws", &rmws.q());
    m.output_val("axi_errors", &errors.q());
    test_design(m.finish().unwrap_or_else(|e| panic!("{e}")))
}

/// Its bench description.
pub fn tb(td: &TestDesign) -> TbSpec {
    slamhdl_gen::tb_spec(td.design.top()).with_control(&CONTROL).expect("the control ports exist")
}

/// A row: per lane, `Some((x, y))` for a vote on plane `z0 + k`.
pub fn row(p: &EventorParams, lanes: &[Option<(u8, u8)>], z0: u32) -> Beat {
    row_word(p, lanes, z0, false)
}

/// A clear marker: the wrapper waits until the unit is idle, then takes it
/// as a `clear` pulse (so every row before it is cleared, every row after
/// it kept).
pub fn clear_marker(p: &EventorParams) -> Beat {
    row_word(p, &[], 0, true)
}

fn row_word(p: &EventorParams, lanes: &[Option<(u8, u8)>], z0: u32, marker: bool) -> Beat {
    let mut bits = vec![0u64; ((LANE_BITS * p.pe_count + 9) as usize).div_ceil(64)];
    let mut put = |at: u32, v: u64, w: u32| {
        for i in 0..w {
            if v >> i & 1 == 1 {
                let b = (at + i) as usize;
                bits[b / 64] |= 1 << (b % 64);
            }
        }
    };
    for (k, l) in lanes.iter().enumerate() {
        if let Some((x, y)) = l {
            let at = LANE_BITS * k as u32;
            put(at, 1, 1);
            put(at + 1, u64::from(*x), 8);
            put(at + 9, u64::from(*y), 8);
        }
    }
    put(LANE_BITS * p.pe_count, u64::from(z0), 8);
    put(LANE_BITS * p.pe_count + 8, u64::from(marker), 1);
    Beat::from_word(Word::from_limbs(&bits))
}

/// An end row.
pub fn end_row(p: &EventorParams) -> Beat {
    row(p, &[], 0).with_tlast(true)
}

/// The golden layout of `p`'s DSI.
pub fn layout(p: &EventorParams) -> DsiLayout {
    let d = p.dsi;
    let shape = DsiShape { dim_x: d.dim_x as usize, dim_y: d.dim_y as usize, dim_z: d.dim_z as usize };
    DsiLayout::new(shape, p.vote.brick.map(|b| b as usize)).expect("a valid brick")
}

/// A row as the tests write it: per lane `Some((x, y))` for a vote, and
/// `z0`.
pub type Row = (Vec<Option<(u8, u8)>>, u32);

/// The votes of `rows` as `(x, y, z)`.
pub fn votes_of(rows: &[Row]) -> Vec<(usize, usize, usize)> {
    rows.iter()
        .flat_map(|(lanes, z0)| {
            lanes.iter().enumerate().filter_map(move |(k, l)| l.map(|(x, y)| (usize::from(x), usize::from(y), *z0 as usize + k)))
        })
        .collect()
}

/// The memory image the bench starts from: the DSI region (and 4 KB
/// around it, to catch a stray write) filled by `fill(byte index)`.
pub fn image(p: &EventorParams, fill: &dyn Fn(usize) -> u8) -> MemImage {
    let bytes = layout(p).bytes() + 8192;
    let mut img = MemImage::zeroed(DSI_BASE - 4096, bytes);
    for (i, b) in img.bytes.iter_mut().enumerate() {
        *b = fill(i);
    }
    img
}

/// The vectors of a run: `rows` (each followed by nothing; end rows
/// wherever the caller put them), from `initial`, optionally clearing
/// first; the expected image from the golden model.
pub fn vectors(p: &EventorParams, rows: &[Row], ends_every: usize, initial: MemImage, clear: bool) -> slamhdl_cosim::StreamVectors {
    let lay = layout(p);
    let mut beats = vec![];
    for (i, (lanes, z0)) in rows.iter().enumerate() {
        beats.push(row(p, lanes, *z0));
        if ends_every > 0 && (i + 1) % ends_every == 0 {
            beats.push(end_row(p));
        }
    }
    beats.push(end_row(p));
    let mut expected = initial.clone();
    if clear {
        let z = slamhdl_emvs::dsi::Dsi::new(lay.shape);
        lay.write(&z, &mut expected.bytes, expected.base, DSI_BASE).expect("the DSI is in the image");
    }
    lay.execute_votes(&mut expected.bytes, expected.base, DSI_BASE, &votes_of(rows)).expect("the votes are in the DSI");
    let mut steps = vec![Step::set("dsi_base", u128::from(DSI_BASE))];
    if clear {
        steps.extend([Step::wait(1), Step::set("clear", 1), Step::wait(1), Step::set("clear", 0), Step::until("clearing", 0, 0)]);
    }
    steps.extend([
        Step::in_beats("s_axis_rows", beats.len() as u64),
        Step::until("idle", 1, 0),
        Step::sample("block_updates"),
        Step::sample("block_rmws"),
        Step::sample("axi_errors"),
    ]);
    slamhdl_cosim::StreamVectors {
        inputs: vec![beats],
        expected: vec![],
        control: ControlScript::new(steps),
        memory: Some(MemoryVectors { initial, expected: Some(expected) }),
        ..Default::default()
    }
}

/// Where the map-mode bench puts the validity maps: the first 4 KB page
/// after the DSI's, plus one page (a stray write lands in the gap).
pub fn map_base(p: &EventorParams) -> u64 {
    DSI_BASE + (layout(p).bytes() as u64).div_ceil(4096) * 4096 + 4096
}

/// The map-mode bench's initial image: the DSI, the maps and 4 KB around
/// them, filled by `fill(byte index)`.
pub fn map_image(p: &EventorParams, fill: &dyn Fn(usize) -> u8) -> MemImage {
    let lay = layout(p);
    let end = map_base(p) + lay.map_bytes(p.vote.mem_ports as usize) as u64 + 4096;
    let mut img = MemImage::zeroed(DSI_BASE - 4096, (end - (DSI_BASE - 4096)) as usize);
    for (i, b) in img.bytes.iter_mut().enumerate() {
        *b = fill(i);
    }
    img
}

/// The vectors of a map-mode run of several views: each view is a clear
/// marker (a clear once the unit is idle) and its rows (an end row every
/// `ends_every`, and at its end); no expected image ([`check_views`]
/// compares the DSI read back through the maps).
pub fn views(p: &EventorParams, views: &[Vec<Row>], ends_every: usize, initial: MemImage) -> slamhdl_cosim::StreamVectors {
    let mut beats = vec![];
    for rows in views {
        beats.push(clear_marker(p));
        for (i, (lanes, z0)) in rows.iter().enumerate() {
            beats.push(row(p, lanes, *z0));
            if ends_every > 0 && (i + 1) % ends_every == 0 {
                beats.push(end_row(p));
            }
        }
        beats.push(end_row(p));
    }
    let steps = vec![
        Step::set("dsi_base", u128::from(DSI_BASE)),
        Step::set("map_base", u128::from(map_base(p))),
        Step::in_beats("s_axis_rows", beats.len() as u64),
        Step::until("idle", 1, 0),
        Step::sample("block_updates"),
        Step::sample("block_rmws"),
        Step::sample("axi_errors"),
    ];
    slamhdl_cosim::StreamVectors {
        inputs: vec![beats],
        expected: vec![],
        control: ControlScript::new(steps),
        memory: Some(MemoryVectors { initial, expected: None }),
        ..Default::default()
    }
}

/// Checks a map-mode run's final image against the golden model: the DSI
/// read back through the maps equals `execute_votes` of the last view's
/// rows on a zero DSI, and no byte outside the DSI and the maps changed.
pub fn check_views(p: &EventorParams, views: &[Vec<Row>], initial: &MemImage, fin: &MemImage) -> Result<(), String> {
    let lay = layout(p);
    let ports = p.vote.mem_ports as usize;
    let got = lay.read_back_with_map(&fin.bytes, fin.base, DSI_BASE, map_base(p), ports)?;
    let mut zero = vec![0u8; lay.bytes()];
    lay.execute_votes(&mut zero, 0, 0, &votes_of(views.last().map(Vec::as_slice).unwrap_or(&[])))?;
    let want = lay.read_back(&zero, 0, 0)?;
    if got != want {
        let s = lay.shape;
        let mut bad = vec![];
        for z in 0..s.dim_z {
            for y in 0..s.dim_y {
                for x in 0..s.dim_x {
                    if got.get(x, y, z) != want.get(x, y, z) && bad.len() < 8 {
                        bad.push(format!("({x}, {y}, {z}): {} (expected {})", got.get(x, y, z), want.get(x, y, z)));
                    }
                }
            }
        }
        return Err(format!("the DSI read back through the maps differs from the golden one: {}", bad.join(", ")));
    }
    if fin.base != initial.base || fin.bytes.len() != initial.bytes.len() {
        return Err("the final image does not cover the initial one".into());
    }
    let dsi = (DSI_BASE - initial.base) as usize..(DSI_BASE - initial.base) as usize + lay.bytes();
    let mp = (map_base(p) - initial.base) as usize;
    let maps = mp..mp + lay.map_bytes(ports);
    if let Some(i) = (0..fin.bytes.len()).find(|i| !dsi.contains(i) && !maps.contains(i) && fin.bytes[*i] != initial.bytes[*i]) {
        return Err(format!("byte 0x{:x}, outside the DSI and the maps, was written", initial.base + i as u64));
    }
    Ok(())
}
