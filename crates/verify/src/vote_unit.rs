//! The vote execute unit ([`slamhdl_cores::eventor::vote_unit`]) alone, on
//! a bench that feeds it PP rows directly: the wrapper `t_vu_<tag>` takes
//! `s_axis_rows` (per lane `k`, bits `17 k ..`: the vote bit, `x` (8
//! bits), `y` (8 bits); then `z0`, 8 bits; `tlast` marks an end row) and
//! writes the DSI through its `m_axi_dsi<p>_*` ports into the DRAM model.
//! The unit's upstream is idle whenever no row is offered, so the bench's
//! random idle cycles make it flush at random times too.
//!
//! The expected memory is the golden model's
//! ([`slamhdl_emvs::dsi_memory::DsiLayout::execute_votes`], written from the
//! layout's rules, not from the RTL) on the same initial image.

use slamhdl_cores::eventor::interface::EventorParams;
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
pub const CONTROL: [&str; 7] = ["clear", "dsi_base", "idle", "clearing", "block_updates", "block_rmws", "axi_errors"];

/// The wrapper `t_vu_<tag>` of `p`'s unit (see the [module doc](self));
/// `tag` tells the tests' scratch directories apart.
pub fn design(p: &EventorParams, tag: &str) -> TestDesign {
    let k_n = p.pe_count;
    let mut m = ModuleBuilder::new(&format!("t_vu_{tag}"));
    let clear = m.input("clear", Ty::bit());
    let base = m.input("dsi_base", Ty::u(32));
    let w = LANE_BITS * k_n + 8;
    let rows = stream_in(&mut m, "rows", &[Field::new("word", Ty::u(w))], false, true);
    let word = rows.fields[0].clone();
    let upstream_idle = !&rows.valid;
    let rows = rows.into_stream();
    let zb = p.dsi.z_bits();
    let mapped = rows.map(&mut m, "t_rows", |_| {
        let mut out = vec![];
        for k in 0..k_n {
            out.push((format!("v{k}"), word.bit(LANE_BITS * k)));
            out.push((format!("x{k}"), word.bits(LANE_BITS * k + 1, 8)));
            out.push((format!("y{k}"), word.bits(LANE_BITS * k + 9, 8)));
        }
        out.push(("z0".into(), word.bits(LANE_BITS * k_n, zb)));
        for (n, wd) in [("nonpositive_w", 16), ("out_of_range", 16), ("cp_cycles", 32), ("pp_cycles", 32), ("framing_error", 1)] {
            out.push((n.into(), Val::uint(wd, 0)));
        }
        out
    });
    let vu = vote_unit::build(&mut m, p, mapped, &base, &clear, &upstream_idle);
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
    let mut bits = vec![0u64; ((LANE_BITS * p.pe_count + 8) as usize).div_ceil(64)];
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
