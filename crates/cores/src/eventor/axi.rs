//! Eventor's top behind an AXI4-Lite slave (issue 14): `<prefix>_eventor_axi`,
//! its control ports laid out on registers by `crate::control_axi` from
//! `interface::CONTROL_INPUTS` / `CONTROL_OUTPUTS`: `start` and `clear` in
//! `command`, `dsi_base` and `map_base` read-write, `busy`, `overflow`,
//! `clearing` in `status`, `done` sticky in `irq_status` (`irq`), every
//! counter read-only (48-bit ones as `_lo` / `_hi`). The packet stream and
//! the AXI4 masters to the DSI are passed through.

use slamhdl_hdl::ir::Design;
use slamhdl_hdl::ElabError;

use super::interface::{EventorParams, CONTROL_INPUTS, CONTROL_OUTPUTS};
use crate::control_axi::{self, ControlSpec};

/// The identifier register's value: "EV" and the map's version 1.
pub const ID_VALUE: u32 = 0x4556_0001;

/// The control ports of `p`'s top as registers.
pub fn spec(p: &EventorParams) -> ControlSpec {
    let pick = |names: &[&str], from: &[crate::control::ControlPort]| from.iter().filter(|c| names.contains(&c.0)).copied().collect::<Vec<_>>();
    let status = ["busy", "overflow", "clearing"];
    let counters = CONTROL_OUTPUTS.iter().filter(|c| !status.contains(&c.0) && c.0 != "done").copied().collect();
    ControlSpec {
        name: format!("{}_eventor", p.prefix),
        top: format!("{}_axi", p.top_name()),
        id: ID_VALUE,
        pulses: pick(&["start", "clear"], &CONTROL_INPUTS),
        levels: pick(&["dsi_base", "map_base"], &CONTROL_INPUTS),
        status: pick(&status, &CONTROL_OUTPUTS),
        events: pick(&["done"], &CONTROL_OUTPUTS),
        counters,
        window: None,
    }
}

/// Builds `<prefix>_eventor_axi`.
pub fn build(p: &EventorParams) -> Result<Design, ElabError> {
    control_axi::build(&super::top::build(p)?, &spec(p))
}
