//! Testbench specifications: which ports a DUT has and how the generated
//! harness drives and checks them.
//!
//! Two kinds of bench exist:
//! * [`TbSpec`]: a transaction-level AXI4-Stream bench (random idle cycles
//!   on inputs, random back-pressure on outputs, beat-by-beat comparison);
//! * [`CycleSpec`]: a per-cycle bench for arbitrary logic (one vector line
//!   per clock cycle, every output compared every cycle).
//!
//! [`Harness`] wraps either one; it is what [`crate::verilator::build`]
//! takes.

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use crate::CosimError;

/// Widest port (tdata, sideband, status or cycle-bench port) of a bench:
/// the DSL's widest value ([`slamhdl_hdl::MAX_WIDTH`], 4096 bits). Every
/// engine handles any width up to it (the Verilator harness's values grow
/// with the spec's widest port, Icarus reads words of any width).
pub const MAX_WIDTH: u32 = slamhdl_hdl::MAX_WIDTH;

/// An AXI4-Stream interface of the DUT, named by its port prefix:
/// `<prefix>_tdata`, `<prefix>_tvalid`, `<prefix>_tready` and, when
/// enabled, `<prefix>_tuser` (1 bit) and `<prefix>_tlast`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct StreamPort {
    /// Port-name prefix, e.g. `"s_axis_pixels"`.
    pub prefix: String,
    /// Width of `tdata`, 1..=[`MAX_WIDTH`].
    pub tdata_width: u32,
    /// The interface has a 1-bit `tuser`.
    pub tuser: bool,
    /// The interface has `tlast`.
    pub tlast: bool,
}

impl StreamPort {
    /// A stream with only tdata/tvalid/tready.
    pub fn new(prefix: impl Into<String>, tdata_width: u32) -> Self {
        StreamPort {
            prefix: prefix.into(),
            tdata_width,
            tuser: false,
            tlast: false,
        }
    }

    /// Builder: enable `tuser`.
    pub fn with_tuser(mut self) -> Self {
        self.tuser = true;
        self
    }

    /// Builder: enable `tlast`.
    pub fn with_tlast(mut self) -> Self {
        self.tlast = true;
        self
    }

    /// `<prefix>_<signal>`.
    pub fn port(&self, signal: &str) -> String {
        format!("{}_{}", self.prefix, signal)
    }

    /// All Verilog port names of this interface, tdata first.
    pub fn port_names(&self) -> Vec<String> {
        let mut v = vec![self.port("tdata"), self.port("tvalid"), self.port("tready")];
        if self.tuser {
            v.push(self.port("tuser"));
        }
        if self.tlast {
            v.push(self.port("tlast"));
        }
        v
    }
}

/// A plain (non-stream) port.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ScalarPort {
    pub name: String,
    /// 1..=[`MAX_WIDTH`].
    pub width: u32,
}

impl ScalarPort {
    pub fn new(name: impl Into<String>, width: u32) -> Self {
        ScalarPort {
            name: name.into(),
            width,
        }
    }
}

/// An AXI4 master port of the DUT, `m_axi_<name>_*` (the signal list of
/// `slamhdl_dram::port_signals`).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct AxiPort {
    /// The `<name>` of `m_axi_<name>_araddr`.
    pub name: String,
    /// Width of `araddr`/`awaddr`.
    pub addr_width: u32,
    /// Width of `rdata`/`wdata` (32, 64 or 128).
    pub data_width: u32,
}

impl AxiPort {
    /// A port with 32-bit addresses and 64-bit data (the defaults).
    pub fn new(name: impl Into<String>) -> Self {
        AxiPort { name: name.into(), addr_width: 32, data_width: 64 }
    }

    /// Its signals, named and sized.
    pub fn signals(&self) -> Vec<slamhdl_dram::PortSignal> {
        let o = slamhdl_dram::DramOptions { addr_width: self.addr_width, data_width: self.data_width, ..slamhdl_dram::DramOptions::default() };
        slamhdl_dram::port_signals(&self.name, &o)
    }
}

/// An AXI4-Stream testbench.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct TbSpec {
    /// Verilog module name of the DUT.
    pub top: String,
    /// Clock port (rising edge).
    pub clock: String,
    /// Synchronous active-low reset port.
    pub reset_n: String,
    /// AXI4-Stream slaves of the DUT (the bench is their master).
    pub in_streams: Vec<StreamPort>,
    /// AXI4-Stream masters of the DUT (the bench is their slave).
    pub out_streams: Vec<StreamPort>,
    /// DUT inputs whose values travel with each beat of `in_streams[0]`:
    /// they are set when that beat is presented and held until the next
    /// beat of `in_streams[0]` is presented (0 before the first one).
    pub sideband: Vec<ScalarPort>,
    /// DUT outputs whose final value is checked after the run.
    pub status: Vec<ScalarPort>,
    /// DUT inputs driven by the control script ([`crate::control`]): 0
    /// during reset and until a `set` step drives them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub control_in: Vec<ScalarPort>,
    /// DUT outputs the control script waits for, checks or samples.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub control_out: Vec<ScalarPort>,
    /// AXI4 master ports of the DUT, served by the DRAM model
    /// ([`crate::memory`]); port `i` is the model's port `i`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub axi: Vec<AxiPort>,
}

impl TbSpec {
    /// A spec with the conventional `aclk` / `aresetn` and no ports yet.
    pub fn new(top: impl Into<String>) -> Self {
        TbSpec {
            top: top.into(),
            clock: "aclk".into(),
            reset_n: "aresetn".into(),
            in_streams: Vec::new(),
            out_streams: Vec::new(),
            sideband: Vec::new(),
            status: Vec::new(),
            control_in: Vec::new(),
            control_out: Vec::new(),
            axi: Vec::new(),
        }
    }

    /// The spec with the scalar ports `names` moved from `sideband` to
    /// `control_in` and from `status` to `control_out` (for a top whose
    /// control interface the control script drives); a name that is
    /// neither is an error.
    pub fn with_control(mut self, names: &[&str]) -> Result<Self, CosimError> {
        for &n in names {
            if let Some(i) = self.sideband.iter().position(|p| p.name == n) {
                self.control_in.push(self.sideband.remove(i));
            } else if let Some(i) = self.status.iter().position(|p| p.name == n) {
                self.control_out.push(self.status.remove(i));
            } else {
                return Err(CosimError::Spec(format!("`{n}` is not a sideband input or status output of `{}`", self.top)));
            }
        }
        Ok(self)
    }

    /// The width of the widest port of the bench (tdata, sideband, status,
    /// control): what the engines size their values by.
    pub fn widest_port(&self) -> u32 {
        let scalars = self.sideband.iter().chain(&self.status).chain(&self.control_in).chain(&self.control_out);
        let streams = self.in_streams.iter().chain(&self.out_streams).map(|s| s.tdata_width);
        streams.chain(scalars.map(|p| p.width)).max().unwrap_or(1)
    }

    /// Checks identifiers, widths and name clashes.
    pub fn validate(&self) -> Result<(), CosimError> {
        let mut names = Names::default();
        check_ident("top module", &self.top)?;
        names.add(&self.clock)?;
        names.add(&self.reset_n)?;
        for s in self.in_streams.iter().chain(&self.out_streams) {
            check_ident("stream prefix", &s.prefix)?;
            check_width(&s.port("tdata"), s.tdata_width)?;
            for p in s.port_names() {
                names.add(&p)?;
            }
        }
        for p in self.sideband.iter().chain(&self.status).chain(&self.control_in).chain(&self.control_out) {
            check_width(&p.name, p.width)?;
            names.add(&p.name)?;
        }
        for a in &self.axi {
            check_ident("AXI port name", &a.name)?;
            if !matches!(a.data_width, 32 | 64 | 128) || !(12..=64).contains(&a.addr_width) {
                return Err(CosimError::Spec(format!(
                    "AXI port `{}`: data width {} (32, 64 or 128) / address width {} (12..=64)",
                    a.name, a.data_width, a.addr_width
                )));
            }
            for sig in a.signals() {
                names.add(&sig.name)?;
            }
        }
        if self.axi.len() > 4 {
            return Err(CosimError::Spec(format!("{} AXI master ports; the DRAM model serves 1 to 4", self.axi.len())));
        }
        if !self.sideband.is_empty() && self.in_streams.is_empty() {
            return Err(CosimError::Spec(
                "sideband ports travel with in_streams[0], but there is no input stream".into(),
            ));
        }
        Ok(())
    }
}

/// A per-cycle testbench: one line of `inputs.txt` and one line of
/// `expected.txt` per clock cycle after reset.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct CycleSpec {
    pub top: String,
    pub clock: String,
    /// Synchronous active-low reset, held low for `--reset-cycles` cycles
    /// (default 2) before the first vector line, then high.
    pub reset_n: String,
    /// Driven from `inputs.txt`, in this order.
    pub inputs: Vec<ScalarPort>,
    /// Compared against `expected.txt`, in this order, after the inputs of
    /// the cycle settled and before the rising edge.
    pub outputs: Vec<ScalarPort>,
}

impl CycleSpec {
    /// A spec with the conventional `aclk` / `aresetn` and no ports yet.
    pub fn new(top: impl Into<String>) -> Self {
        CycleSpec {
            top: top.into(),
            clock: "aclk".into(),
            reset_n: "aresetn".into(),
            inputs: Vec::new(),
            outputs: Vec::new(),
        }
    }

    /// Checks identifiers, widths and name clashes.
    pub fn validate(&self) -> Result<(), CosimError> {
        let mut names = Names::default();
        check_ident("top module", &self.top)?;
        names.add(&self.clock)?;
        names.add(&self.reset_n)?;
        for p in self.inputs.iter().chain(&self.outputs) {
            check_width(&p.name, p.width)?;
            names.add(&p.name)?;
        }
        Ok(())
    }
}

/// Either kind of bench.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Harness {
    Stream(TbSpec),
    Cycle(CycleSpec),
}

impl Harness {
    /// Verilog module name of the DUT.
    pub fn top(&self) -> &str {
        match self {
            Harness::Stream(s) => &s.top,
            Harness::Cycle(s) => &s.top,
        }
    }

    pub fn validate(&self) -> Result<(), CosimError> {
        match self {
            Harness::Stream(s) => s.validate(),
            Harness::Cycle(s) => s.validate(),
        }
    }
}

impl From<TbSpec> for Harness {
    fn from(s: TbSpec) -> Self {
        Harness::Stream(s)
    }
}

impl From<CycleSpec> for Harness {
    fn from(s: CycleSpec) -> Self {
        Harness::Cycle(s)
    }
}

/// A stream spec with every kind of port (two inputs, one with tuser, one
/// with tlast; a 100-bit output with both; sideband; status), for the
/// generators' unit tests.
#[cfg(test)]
pub(crate) fn mixed_spec() -> TbSpec {
    let mut s = TbSpec::new("dut");
    s.in_streams.push(StreamPort::new("s_axis_a", 8).with_tuser());
    s.in_streams.push(StreamPort::new("s_axis_b", 33).with_tlast());
    s.out_streams.push(StreamPort::new("m_axis", 100).with_tuser().with_tlast());
    s.sideband.push(ScalarPort::new("mode", 17));
    s.status.push(ScalarPort::new("count", 64));
    s
}

/// The C++ type Verilator 5 uses for a port of `width` bits.
pub fn verilator_type(width: u32) -> String {
    match width {
        0..=8 => "CData".into(),
        9..=16 => "SData".into(),
        17..=32 => "IData".into(),
        33..=64 => "QData".into(),
        w => format!("VlWide<{}>", w.div_ceil(32)),
    }
}

#[derive(Default)]
struct Names(BTreeSet<String>);

impl Names {
    fn add(&mut self, name: &str) -> Result<(), CosimError> {
        check_ident("port", name)?;
        if !self.0.insert(name.to_string()) {
            return Err(CosimError::Spec(format!("port `{name}` appears twice")));
        }
        Ok(())
    }
}

/// Names must be plain identifiers that Verilator keeps unchanged in the
/// C++ model (it escapes names containing `__` and reserved words).
fn check_ident(what: &str, name: &str) -> Result<(), CosimError> {
    let mut chars = name.chars();
    let ok_start = matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_');
    let ok_rest = chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ok_start || !ok_rest {
        return Err(CosimError::Spec(format!(
            "{what} `{name}` is not a plain identifier ([A-Za-z_][A-Za-z0-9_]*)"
        )));
    }
    if name.contains("__") {
        return Err(CosimError::Spec(format!(
            "{what} `{name}`: Verilator mangles names containing `__`"
        )));
    }
    if CPP_RESERVED.contains(&name) {
        return Err(CosimError::Spec(format!(
            "{what} `{name}` is a C++ reserved word (Verilator would rename it)"
        )));
    }
    Ok(())
}

fn check_width(name: &str, width: u32) -> Result<(), CosimError> {
    if !(1..=MAX_WIDTH).contains(&width) {
        return Err(CosimError::Spec(format!(
            "port `{name}` has width {width}; supported widths are 1..={MAX_WIDTH}"
        )));
    }
    Ok(())
}

const CPP_RESERVED: &[&str] = &[
    "alignas",
    "alignof",
    "and",
    "and_eq",
    "asm",
    "auto",
    "bitand",
    "bitor",
    "bool",
    "break",
    "case",
    "catch",
    "char",
    "class",
    "compl",
    "const",
    "constexpr",
    "const_cast",
    "continue",
    "decltype",
    "default",
    "delete",
    "do",
    "double",
    "dynamic_cast",
    "else",
    "enum",
    "explicit",
    "export",
    "extern",
    "false",
    "float",
    "for",
    "friend",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "mutable",
    "namespace",
    "new",
    "noexcept",
    "not",
    "not_eq",
    "nullptr",
    "operator",
    "or",
    "or_eq",
    "private",
    "protected",
    "public",
    "register",
    "reinterpret_cast",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "static_assert",
    "static_cast",
    "struct",
    "switch",
    "template",
    "this",
    "thread_local",
    "throw",
    "true",
    "try",
    "typedef",
    "typeid",
    "typename",
    "union",
    "unsigned",
    "using",
    "virtual",
    "void",
    "volatile",
    "wchar_t",
    "while",
    "xor",
    "xor_eq",
];

#[cfg(test)]
mod tests {
    use super::*;

    fn pass_spec() -> TbSpec {
        let mut s = TbSpec::new("axis_pass");
        s.in_streams
            .push(StreamPort::new("s_axis", 16).with_tuser().with_tlast());
        s.out_streams
            .push(StreamPort::new("m_axis", 16).with_tuser().with_tlast());
        s.status.push(ScalarPort::new("beat_count", 32));
        s
    }

    #[test]
    fn valid_spec_passes() {
        pass_spec().validate().unwrap();
    }

    #[test]
    fn clashes_and_bad_widths_are_rejected() {
        let mut s = pass_spec();
        s.status.push(ScalarPort::new("m_axis_tdata", 3));
        assert!(s.validate().is_err());
        let mut s = pass_spec();
        s.in_streams[0].tdata_width = MAX_WIDTH + 1;
        assert!(s.validate().is_err());
        s.in_streams[0].tdata_width = 600;
        assert!(s.validate().is_ok());
        let mut s = pass_spec();
        s.status[0].width = 0;
        assert!(s.validate().is_err());
        let mut s = pass_spec();
        s.top = "9top".into();
        assert!(s.validate().is_err());
        let mut s = pass_spec();
        s.clock = "a__clk".into();
        assert!(s.validate().is_err());
        let mut s = pass_spec();
        s.in_streams.clear();
        s.sideband.push(ScalarPort::new("x", 1));
        assert!(s.validate().is_err());
    }

    #[test]
    fn verilator_types() {
        assert_eq!(verilator_type(1), "CData");
        assert_eq!(verilator_type(8), "CData");
        assert_eq!(verilator_type(9), "SData");
        assert_eq!(verilator_type(16), "SData");
        assert_eq!(verilator_type(17), "IData");
        assert_eq!(verilator_type(32), "IData");
        assert_eq!(verilator_type(33), "QData");
        assert_eq!(verilator_type(64), "QData");
        assert_eq!(verilator_type(65), "VlWide<3>");
        assert_eq!(verilator_type(96), "VlWide<3>");
        assert_eq!(verilator_type(128), "VlWide<4>");
    }
}
