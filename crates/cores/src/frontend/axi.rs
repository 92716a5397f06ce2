//! The SLAM front end behind an AXI4-Lite slave (issue 14):
//! `<prefix>_frontend_axi`. Its host port (`docs/brief.md`, "The register
//! map": the correlators' shared RAM and the global registers, word
//! addresses) is a window of the map, laid out by `crate::control_axi`;
//! `busy` is in `status`, `result_available` rising sets the sticky
//! `irq_status.result_available` (`irq`). The pixel stream and the output
//! streams are passed through.

use slamhdl_hdl::ir::Design;
use slamhdl_hdl::ElabError;

use super::{regmap as rm, FrontendParams};
use crate::control_axi::{self, ControlSpec, HostPort};

/// The identifier register's value: "FE" and the map's version 1.
pub const ID_VALUE: u32 = 0x4645_0001;

/// The control ports of `p`'s top as registers.
pub fn spec(p: &FrontendParams) -> ControlSpec {
    ControlSpec {
        name: format!("{}_frontend", p.fast.prefix),
        top: format!("{}_frontend_axi", p.fast.prefix),
        id: ID_VALUE,
        pulses: vec![],
        levels: vec![],
        status: vec![("busy", 1, "a frame is in the front end")],
        events: vec![("result_available", 1, "the correlators' results of a frame are stored (clear the host map's STATUS too)")],
        counters: vec![],
        window: Some(HostPort {
            prefix: "host",
            addr_bits: rm::ADDR_BITS,
            doc: "the front end's host map (docs/brief.md): core c's words at c * 16, the global registers from word 0x400",
        }),
    }
}

/// Builds `<prefix>_frontend_axi`.
pub fn build(p: &FrontendParams) -> Result<Design, ElabError> {
    control_axi::build(&super::build(p)?, &spec(p))
}
