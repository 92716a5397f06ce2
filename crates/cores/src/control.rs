//! What every top says of its control ports (a leaf, so that the cores'
//! interfaces do not import each other).

/// A control port of a top: name, width, meaning (`report.json` lists
/// them; the AXI4-Lite wrapper maps them to registers).
pub type ControlPort = (&'static str, u32, &'static str);
