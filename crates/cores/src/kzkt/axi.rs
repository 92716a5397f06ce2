//! The `P - K Z K^T` array behind an AXI4-Lite slave (`docs/kzkt.md`,
//! "Registers"): the top `<prefix>_kzkt_axi`, the array (`super::top`)
//! with its control ports on the registers of [`regmap`], its streams
//! passed through, and the interrupt `irq` (level: `status.done` set).

use slamhdl_hdl::blocks::axi_lite::axi_lite_slave;
use slamhdl_hdl::blocks::fp32_mul::FpMode;
use slamhdl_hdl::blocks::regmap::{Access, RegField, RegMap, Register};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{ElabError, ModuleBuilder, Val};

use super::interface::{KzktParams, CONTROL_OUTPUTS};
use super::top;
use crate::wrap::wrap;

/// The identifier register's value: "KZ" and the map's version 1.
pub const ID_VALUE: u32 = 0x4b5a_0001;

/// The counters, read-only, in `CONTROL_OUTPUTS` order from `busy` and
/// `done` on: `(register, byte offset)`.
pub const COUNTERS: [(&str, u32); 6] = [
    ("compute_cycles", 0x18),
    ("updates_done", 0x1c),
    ("loads_done", 0x20),
    ("framing_errors", 0x24),
    ("last_load_cycles", 0x28),
    ("last_unload_cycles", 0x2c),
];

/// The register map of the array `p`.
pub fn regmap(p: &KzktParams) -> RegMap {
    let mut registers = vec![
        Register::single("id", 0x00, Access::ReadOnly, 32, "identifier: 0x4b5a0001 (\"KZ\", map version 1)"),
        Register {
            name: "config".into(),
            offset: 0x04,
            access: Access::ReadOnly,
            fields: vec![
                RegField::new("n", 0, 16, "the state size n"),
                RegField::new("pe_count", 16, 5, "PEs"),
                RegField::new("flush_to_zero", 24, 1, "1: flush-to-zero arithmetic, 0: IEEE with subnormals"),
                RegField::new("symmetric", 25, 1, "1: only i <= j computed and mirrored"),
            ],
            doc: "the array's generation parameters".into(),
        },
        Register {
            name: "command".into(),
            offset: 0x08,
            access: Access::Pulse,
            fields: vec![
                RegField::new("start", 0, 1, "run the update on the P, K and Z held (taken while busy is 0)"),
                RegField::new("unload", 1, 1, "send P on m_axis_p (taken while busy is 0)"),
            ],
            doc: "commands".into(),
        },
        Register {
            name: "load".into(),
            offset: 0x0c,
            access: Access::ReadWrite,
            fields: vec![RegField::new("load_p", 0, 1, "1: a load frame carries P, K and Z; 0: K and Z only").reset(1)],
            doc: "load frames".into(),
        },
        Register::single("status", 0x10, Access::ReadOnly, 1, "busy: a load frame is open, an update or an unload runs"),
        Register {
            name: "irq_status".into(),
            offset: 0x14,
            access: Access::Sticky,
            fields: vec![RegField::new("done", 0, 1, "an update finished").interrupt()],
            doc: "sticky events; irq is 1 while done is set".into(),
        },
    ];
    for (name, offset) in COUNTERS {
        let meaning = CONTROL_OUTPUTS.iter().find(|c| c.0 == name).map_or("", |c| c.2);
        registers.push(Register::single(name, offset, Access::ReadOnly, 32, meaning));
    }
    RegMap { name: format!("{}_kzkt", p.prefix), addr_bits: 6, registers, windows: vec![] }
}

/// Builds `<prefix>_kzkt_axi` (see the [module doc](self)).
pub fn build(p: &KzktParams) -> Result<Design, ElabError> {
    let core = top::build(p)?;
    let mut m = ModuleBuilder::new(&format!("{}_axi", p.top_name()));
    m.set_doc("P - K Z K^T array (docs/kzkt.md) with its control on an AXI4-Lite slave (s_axi_control), irq = done.");
    let map = regmap(p);
    let s = axi_lite_slave(&mut m, "control", &map);
    s.drive(&mut m, "id.id", &Val::uint(32, u128::from(ID_VALUE)));
    s.drive(&mut m, "config.n", &Val::uint(16, u128::from(p.n)));
    s.drive(&mut m, "config.pe_count", &Val::uint(5, u128::from(p.pe_count)));
    s.drive(&mut m, "config.flush_to_zero", &Val::uint(1, u128::from(p.mode == FpMode::FlushToZero)));
    s.drive(&mut m, "config.symmetric", &Val::uint(1, u128::from(p.symmetric)));
    let own = [("start", s.field("command.start")), ("unload", s.field("command.unload")), ("load_p", s.field("load.load_p"))];
    let mut used = vec!["busy", "done"];
    used.extend(COUNTERS.iter().map(|c| c.0));
    let i = wrap(&mut m, "array", &core, &own, &used);
    s.drive(&mut m, "status.status", &i.out("busy"));
    s.drive(&mut m, "irq_status.done", &i.out("done"));
    for (name, _) in COUNTERS {
        s.drive(&mut m, &format!("{name}.{name}"), &i.out(name));
    }
    m.unread(&s.field("irq_status.done"));
    m.output_val("irq", &s.interrupt);
    m.finish()
}
