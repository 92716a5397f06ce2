//! The Xilinx 7-series cell types of a Yosys `synth_xilinx` netlist, by
//! kind: what the resource count ([`crate::Resources`]) and the logic-depth
//! analysis (`depth`) both classify cells by. A leaf module: `yosys` and
//! `depth` import it rather than each other.

/// Cell types that are fully combinational (every input has a path to every
/// output).  The same list selects what survives for the `ltp` cross-check.
pub(crate) const COMB_TYPES: &[&str] = &[
    "LUT1", "LUT2", "LUT3", "LUT4", "LUT5", "LUT6", "INV", "MUXF7", "MUXF8", "CARRY4",
];

/// Distributed-RAM cell types and the number of LUT sites each occupies.
pub(crate) const LUTRAM_TYPES: &[(&str, u32)] = &[
    ("RAM16X1S", 1),
    ("RAM32X1S", 1),
    ("RAM64X1S", 1),
    ("RAM128X1S", 2),
    ("RAM256X1S", 4),
    ("RAM16X1D", 2),
    ("RAM32X1D", 2),
    ("RAM64X1D", 2),
    ("RAM128X1D", 4),
    ("RAM32M", 4),
    ("RAM64M", 4),
];

/// Shift-register LUT cell types (one LUT site each).
pub(crate) const SRL_TYPES: &[&str] = &["SRL16E", "SRLC16E", "SRLC32E", "SRL16", "SRLC16"];

/// Flip-flop cell types.
pub(crate) const FF_TYPES: &[&str] = &[
    "FDRE", "FDSE", "FDCE", "FDPE", "FDRE_1", "FDSE_1", "FDCE_1", "FDPE_1",
];

/// Latch cell types: the 7-series latches plus Yosys-internal latch / SR
/// cells in case something was left unmapped.
pub(crate) fn is_latch_type(t: &str) -> bool {
    matches!(
        t,
        "LDCE" | "LDPE" | "LDCE_1" | "LDPE_1" | "$dlatch" | "$adlatch" | "$dlatchsr" | "$sr"
    ) || t.starts_with("$_DLATCH")
        || t.starts_with("$_SR_")
}
