//! A core's control ports on AXI4-Lite registers, by one rule for every
//! core whose top has a control-port table (Eventor, the SLAM front end):
//! [`regmap`] lays the registers out from a [`ControlSpec`] and [`build`]
//! wraps the core's top (`crate::wrap`) with the slave
//! (`slamhdl_hdl::blocks::axi_lite`) serving them.
//!
//! The layout:
//!
//! | offset | register | access | contents |
//! | --- | --- | --- | --- |
//! | `0x00` | `id` | RO | the core's identifier |
//! | `0x04` | `command` | W1P | bit `k`: pulse input `pulses[k]` |
//! | `0x08` | `status` | RO | bit `k`: one-bit output `status[k]` |
//! | `0x0c` | `irq_status` | W1C | bit `k`: set when output `events[k]` rises; every bit raises `irq` |
//! | `0x10` on | one per `levels` input | RW | its value (reset 0) |
//! | then | one per `counters` output | RO | its value; a wider than 32-bit one as `<name>_lo` and `<name>_hi` |
//!
//! A `window` maps the core's host port (`<p>_en`, `<p>_we`, `<p>_addr`
//! (word), `<p>_wdata`, `<p>_rdata` one clock after `en`) at the first
//! aligned offset above the registers.

use slamhdl_hdl::blocks::axi_lite::axi_lite_slave;
use slamhdl_hdl::blocks::regmap::{Access, RegField, RegMap, Register, Window};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{ElabError, ModuleBuilder, Val};

use crate::control::ControlPort;
use crate::wrap::wrap;

/// A core's host port mapped as a window.
#[derive(Clone, Debug)]
pub struct HostPort {
    /// The ports' prefix (`host`: `host_en`, ...).
    pub prefix: &'static str,
    /// Word address bits of the port.
    pub addr_bits: u32,
    /// What it holds.
    pub doc: &'static str,
}

/// What a core's control ports are (see the [module doc](self)).
#[derive(Clone, Debug)]
pub struct ControlSpec {
    /// The register map's name (the C header's prefix).
    pub name: String,
    /// The wrapper's top name.
    pub top: String,
    /// The `id` register's value.
    pub id: u32,
    /// One-bit pulse inputs (`start`).
    pub pulses: Vec<ControlPort>,
    /// Level inputs, at most 32 bits (`dsi_base`).
    pub levels: Vec<ControlPort>,
    /// One-bit level outputs (`busy`).
    pub status: Vec<ControlPort>,
    /// One-bit outputs whose rising edge sets a sticky bit (`done`).
    pub events: Vec<ControlPort>,
    /// Outputs of 1 to 64 bits read as registers (counters).
    pub counters: Vec<ControlPort>,
    /// The host port, when the core has one.
    pub window: Option<HostPort>,
}

fn bits_field(name: &str, k: u32, doc: &str) -> RegField {
    RegField::new(name, k, 1, doc)
}

/// The register map of `s`.
pub fn regmap(s: &ControlSpec) -> RegMap {
    let mut regs = vec![Register::single("id", 0x00, Access::ReadOnly, 32, "the core's identifier")];
    let group = |name: &str, off: u32, access: Access, ports: &[ControlPort], doc: &str| -> Option<Register> {
        (!ports.is_empty()).then(|| Register {
            name: name.into(),
            offset: off,
            access,
            fields: ports.iter().enumerate().map(|(k, p)| bits_field(p.0, k as u32, p.2)).collect(),
            doc: doc.into(),
        })
    };
    regs.extend(group("command", 0x04, Access::Pulse, &s.pulses, "write 1 to pulse"));
    regs.extend(group("status", 0x08, Access::ReadOnly, &s.status, "status"));
    if let Some(mut r) = group("irq_status", 0x0c, Access::Sticky, &s.events, "sticky: set when the output rises; irq is 1 while any is set") {
        r.fields = r.fields.into_iter().map(RegField::interrupt).collect();
        regs.push(r);
    }
    let mut off = 0x10;
    for p in &s.levels {
        regs.push(Register::single(p.0, off, Access::ReadWrite, p.1.min(32), p.2));
        off += 4;
    }
    for p in &s.counters {
        if p.1 <= 32 {
            regs.push(Register::single(p.0, off, Access::ReadOnly, p.1, p.2));
            off += 4;
        } else {
            regs.push(Register::single(&format!("{}_lo", p.0), off, Access::ReadOnly, 32, p.2));
            regs.push(Register::single(&format!("{}_hi", p.0), off + 4, Access::ReadOnly, p.1 - 32, "the high bits"));
            off += 8;
        }
    }
    let reg_bytes = off.next_power_of_two().max(64);
    let (windows, addr_bits) = match &s.window {
        Some(h) => {
            let words = 1u32 << h.addr_bits;
            let at = reg_bytes.max(4 * words);
            (vec![Window { name: h.prefix.into(), offset: at, words, doc: h.doc.into() }], (at + 4 * words).trailing_zeros())
        }
        None => (vec![], reg_bytes.trailing_zeros()),
    };
    RegMap { name: s.name.clone(), addr_bits, registers: regs, windows }
}

/// The wrapper `s.top`: `core`'s top with its control ports on the
/// registers of [`regmap`], everything else passed through, and `irq`.
pub fn build(core: &Design, s: &ControlSpec) -> Result<Design, ElabError> {
    let map = regmap(s);
    let mut m = ModuleBuilder::new(&s.top);
    m.set_doc(&format!("{} with its control ports on an AXI4-Lite slave (s_axi_control) and irq.", core.top().name));
    let sl = axi_lite_slave(&mut m, "control", &map);
    sl.drive(&mut m, "id.id", &Val::uint(32, u128::from(s.id)));
    let mut own: Vec<(String, Val)> = vec![];
    for p in &s.pulses {
        own.push((p.0.to_string(), sl.field(&format!("command.{}", p.0))));
    }
    for p in &s.levels {
        own.push((p.0.to_string(), sl.field(&format!("{}.{}", p.0, p.0))));
    }
    let mut used: Vec<String> = s.status.iter().chain(&s.events).chain(&s.counters).map(|p| p.0.to_string()).collect();
    if let Some(h) = &s.window {
        let w = sl.window.as_ref().expect("the map has the window");
        let hp = |n: &str| format!("{}_{n}", h.prefix);
        own.push((hp("en"), w.en.clone()));
        own.push((hp("we"), w.we.clone()));
        own.push((hp("addr"), w.addr.clone()));
        own.push((hp("wdata"), w.wdata.clone()));
        used.push(hp("rdata"));
    }
    let own_ref: Vec<(&str, Val)> = own.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let used_ref: Vec<&str> = used.iter().map(String::as_str).collect();
    let i = wrap(&mut m, "core", core, &own_ref, &used_ref);
    if let Some(h) = &s.window {
        let w = sl.window.as_ref().expect("the map has the window");
        m.assign(&w.rdata, &i.out(&format!("{}_rdata", h.prefix)));
    }
    for p in &s.status {
        sl.drive(&mut m, &format!("status.{}", p.0), &i.out(p.0));
    }
    for p in &s.events {
        let v = i.out(p.0);
        let before = m.register(&format!("{}_before", p.0), &v, None, Some(0));
        let rise = &v & &!&before;
        sl.drive(&mut m, &format!("irq_status.{}", p.0), &rise);
        m.unread(&sl.field(&format!("irq_status.{}", p.0)));
    }
    for p in &s.counters {
        let v = i.out(p.0);
        if p.1 <= 32 {
            sl.drive(&mut m, &format!("{0}.{0}", p.0), &v);
        } else {
            sl.drive(&mut m, &format!("{0}_lo.{0}_lo", p.0), &v.bits(0, 32));
            sl.drive(&mut m, &format!("{0}_hi.{0}_hi", p.0), &v.bits(32, p.1 - 32));
        }
    }
    m.output_val("irq", &sl.interrupt);
    m.finish()
}
