//! The FAST detector and tessellation behind an AXI4-Lite slave (issue
//! 14): the top `<prefix>_fast_axi`. The core has no start or done of its
//! own; the wrapper adds them: a `start` (register `command`) lets one
//! frame of the pixel stream in (`s_axis_pixels_tready` is 0 otherwise),
//! and the frame is done when its last output beat has left (the last tile
//! of `m_axis_tiles`, or the last pixel of `m_axis_corners` without
//! tessellation): `irq_status.done` is set, `frames_done` counts it,
//! `last_frame_cycles` holds the clocks from the frame's first pixel to
//! that beat and `tiles_found` the tiles with a corner in it. The
//! threshold is a register (reset: the config's), passed to the core's
//! `threshold` port. `irq` is 1 while `irq_status.done` is set.

use slamhdl_hdl::blocks::axi_lite::axi_lite_slave;
use slamhdl_hdl::blocks::regmap::{Access, RegField, RegMap, Register};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Ty, Val};

use super::FastParams;
use crate::tessellation::TileGeometry;
use crate::wrap::wrap;

/// The identifier register's value: "FA" and the map's version 1.
pub const ID_VALUE: u32 = 0x4641_0001;

/// The register map of the detector `p`.
pub fn regmap(p: &FastParams) -> RegMap {
    RegMap {
        name: format!("{}_fast", p.prefix),
        addr_bits: 6,
        registers: vec![
            Register::single("id", 0x00, Access::ReadOnly, 32, "identifier: 0x46410001 (\"FA\", map version 1)"),
            Register {
                name: "size".into(),
                offset: 0x04,
                access: Access::ReadOnly,
                fields: vec![RegField::new("width", 0, 16, "image width"), RegField::new("height", 16, 16, "image height")],
                doc: "the frame size (generation time)".into(),
            },
            Register {
                name: "config".into(),
                offset: 0x08,
                access: Access::ReadOnly,
                fields: vec![
                    RegField::new("arc_length", 0, 4, "N of FAST-N/16"),
                    RegField::new("tiles", 4, 1, "1: the tile stream m_axis_tiles"),
                    RegField::new("corners", 5, 1, "1: the per-pixel stream m_axis_corners"),
                    RegField::new("cols", 8, 8, "tile columns (0 without tiles)"),
                    RegField::new("rows", 16, 13, "tile rows (0 without tiles)"),
                ],
                doc: "the detector's generation parameters".into(),
            },
            Register {
                name: "threshold".into(),
                offset: 0x0c,
                access: Access::ReadWrite,
                fields: vec![RegField::new("threshold", 0, 8, "t of the next frames (0: the config's default)").reset(u32::from(p.threshold))],
                doc: "the FAST threshold, sampled by the core at each frame's first pixel".into(),
            },
            Register {
                name: "command".into(),
                offset: 0x10,
                access: Access::Pulse,
                fields: vec![RegField::new("start", 0, 1, "let one frame of the pixel stream in")],
                doc: "commands".into(),
            },
            Register {
                name: "status".into(),
                offset: 0x14,
                access: Access::ReadOnly,
                fields: vec![
                    RegField::new("armed", 0, 1, "a frame may enter or is entering"),
                    RegField::new("busy", 1, 1, "a started frame's last output beat has not left"),
                ],
                doc: "status".into(),
            },
            Register {
                name: "irq_status".into(),
                offset: 0x18,
                access: Access::Sticky,
                fields: vec![RegField::new("done", 0, 1, "a frame's last output beat left").interrupt()],
                doc: "sticky events; irq is 1 while done is set".into(),
            },
            Register::single("frames_done", 0x1c, Access::ReadOnly, 32, "frames done since reset"),
            Register::single("framing_errors", 0x20, Access::ReadOnly, 32, "the core's framing errors (docs/fast.md)"),
            Register::single("last_frame_cycles", 0x24, Access::ReadOnly, 32, "clocks from the last done frame's first pixel to its last output beat"),
            Register::single("tiles_found", 0x28, Access::ReadOnly, 32, "tiles with a corner in the last done frame"),
        ],
        windows: vec![],
    }
}

/// Builds `<prefix>_fast_axi` (see the [module doc](self)).
pub fn build(p: &FastParams) -> Result<Design, ElabError> {
    let core = super::build(p)?;
    let top = core.top();
    let mut m = ModuleBuilder::new(&format!("{}_axi", top.name));
    m.set_doc("FAST detector and tessellation (docs/fast.md) with an AXI4-Lite control (s_axi_control): start a frame, done, threshold, counters; irq = done.");
    let map = regmap(p);
    let s = axi_lite_slave(&mut m, "control", &map);
    let geo = p.tiles.as_ref().map(|t| TileGeometry::new(p.width, p.height, t));
    s.drive(&mut m, "id.id", &Val::uint(32, u128::from(ID_VALUE)));
    s.drive(&mut m, "size.width", &Val::uint(16, u128::from(p.width)));
    s.drive(&mut m, "size.height", &Val::uint(16, u128::from(p.height)));
    s.drive(&mut m, "config.arc_length", &Val::uint(4, u128::from(p.arc_length)));
    s.drive(&mut m, "config.tiles", &Val::uint(1, u128::from(geo.is_some())));
    s.drive(&mut m, "config.corners", &Val::uint(1, u128::from(p.pixel_output)));
    s.drive(&mut m, "config.cols", &Val::uint(8, u128::from(geo.as_ref().map_or(0, |g| g.cols & 0xff))));
    s.drive(&mut m, "config.rows", &Val::uint(13, u128::from(geo.as_ref().map_or(0, |g| g.rows))));

    // the pixel stream, let in for one frame per start
    let pv = m.input("s_axis_pixels_tvalid", Ty::bit());
    let pl = m.input("s_axis_pixels_tlast", Ty::bit());
    let armed = m.reg("armed", Ty::bit(), Some(0));
    let lines = m.reg("lines", Ty::u(13), Some(0));
    // the output stream that ends a frame
    let (out, beats) = match &geo {
        Some(g) => ("m_axis_tiles", g.cols * g.rows),
        None => ("m_axis_corners", p.width * p.height),
    };
    let out_ready = m.input(&format!("{out}_tready"), Ty::bit());
    let own = [
        ("threshold", s.field("threshold.threshold")),
        ("s_axis_pixels_tvalid", &pv & &armed.q()),
        ("s_axis_pixels_tlast", pl.clone()),
        (&*format!("{out}_tready"), out_ready.clone()),
    ];
    let own: Vec<(&str, Val)> = own.iter().map(|(n, v)| (*n, v.clone())).collect();
    let used = ["s_axis_pixels_tready", "framing_errors", &*format!("{out}_tvalid"), &*format!("{out}_tdata")];
    let i = wrap(&mut m, "fast", &core, &own, &used);
    let in_ready = &i.out("s_axis_pixels_tready") & &armed.q();
    m.output_val("s_axis_pixels_tready", &in_ready);
    let ov = i.out(&format!("{out}_tvalid"));
    let od = i.out(&format!("{out}_tdata"));
    m.output_val(&format!("{out}_tvalid"), &ov);
    m.output_val(&format!("{out}_tdata"), &od);
    s.drive(&mut m, "framing_errors.framing_errors", &i.out("framing_errors"));

    let pixel = &(&pv & &armed.q()) & &i.out("s_axis_pixels_tready");
    let eol = &pixel & &pl;
    let frame_in_end = &eol & &lines.q().equals(&Val::uint(13, u128::from(p.height - 1)));
    let start = s.field("command.start");
    m.when(&frame_in_end, |m| {
        m.set(&armed, &Val::uint(1, 0));
        m.set(&lines, &Val::uint(13, 0));
    })
    .elsewhen(&eol, |m| m.set(&lines, &lines.q().wrapping_inc()));
    m.when(&start, |m| m.set(&armed, &Val::uint(1, 1)));

    // the frame's output beats, its clocks and found tiles
    let fire = &ov & &out_ready;
    let bw = (32 - beats.leading_zeros()).max(1);
    let count = m.reg("out_beats", Ty::u(bw), Some(0));
    let last = &fire & &count.q().equals(&Val::uint(bw, u128::from(beats - 1)));
    m.when(&last, |m| m.set(&count, &Val::uint(bw, 0))).elsewhen(&fire, |m| m.set(&count, &count.q().wrapping_inc()));
    let running = m.reg("running", Ty::bit(), Some(0));
    let cycles = m.reg("cycles", Ty::u(32), Some(0));
    let first_pixel = &pixel & &!&running.q();
    m.when(&first_pixel, |m| {
        m.set(&running, &Val::uint(1, 1));
        m.set(&cycles, &Val::uint(32, 1));
    })
    .elsewhen(&running.q(), |m| m.set(&cycles, &cycles.q().wrapping_inc()));
    m.when(&last, |m| m.set(&running, &Val::uint(1, 0)));
    let found_bit = match &geo {
        Some(g) => {
            let fs = g.fields();
            let lsb: u32 = fs.iter().take_while(|f| f.name != "found").map(|f| f.ty.width).sum();
            od.bit(lsb)
        }
        None => od.bit(0),
    };
    let found = m.reg("found", Ty::u(32), Some(0));
    let found_now = mux(&(&fire & &found_bit), &found.q().wrapping_inc(), &found.q());
    let frames = m.reg("frames", Ty::u(32), Some(0));
    let last_cycles = m.reg("last_cycles", Ty::u(32), Some(0));
    let last_found = m.reg("last_found", Ty::u(32), Some(0));
    m.when(&last, |m| {
        m.set(&frames, &frames.q().wrapping_inc());
        m.set(&last_cycles, &cycles.q().wrapping_inc());
        m.set(&last_found, &found_now);
        m.set(&found, &Val::uint(32, 0));
    })
    .otherwise(|m| m.set(&found, &found_now));
    s.drive(&mut m, "status.armed", &armed.q());
    s.drive(&mut m, "status.busy", &(&armed.q() | &running.q()));
    s.drive(&mut m, "irq_status.done", &last);
    s.drive(&mut m, "frames_done.frames_done", &frames.q());
    s.drive(&mut m, "last_frame_cycles.last_frame_cycles", &last_cycles.q());
    s.drive(&mut m, "tiles_found.tiles_found", &last_found.q());
    m.unread(&s.field("irq_status.done"));
    m.output_val("irq", &s.interrupt);
    m.finish()
}
