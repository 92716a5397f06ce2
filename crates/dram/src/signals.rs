//! The signals of one AXI4 port, as plain `#[repr(C)]` structs shared by the
//! Rust API, the C ABI (`include/slamhdl_dram.h`) and the VPI tasks.
//!
//! Single-bit signals are `u8`: 0 is low, any other value high. Data of up
//! to 128 bits is `[u64; 2]`, little end first: word 0 holds bits 63..0,
//! word 1 bits 127..64; at D = 32 or 64 only the low D bits are used (the
//! model ignores the others in `wdata` and drives them 0 in `rdata`).
//! `wstrb` bit `i` enables byte `i` (bits 8i+7..8i).

/// What the design (the AXI master) drives on one port, sampled just before
/// the rising edge.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MasterOut {
    pub araddr: u64,
    pub arlen: u8,
    pub arsize: u8,
    pub arburst: u8,
    pub arcache: u8,
    pub arprot: u8,
    pub arvalid: u8,
    pub rready: u8,
    pub awlen: u8,
    pub awaddr: u64,
    pub awsize: u8,
    pub awburst: u8,
    pub awcache: u8,
    pub awprot: u8,
    pub awvalid: u8,
    pub wlast: u8,
    pub wvalid: u8,
    pub bready: u8,
    pub wdata: [u64; 2],
    pub wstrb: u16,
}

/// What the model drives on one port during the current cycle.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SlaveOut {
    pub arready: u8,
    pub rvalid: u8,
    pub rresp: u8,
    pub rlast: u8,
    pub awready: u8,
    pub wready: u8,
    pub bvalid: u8,
    pub bresp: u8,
    pub rdata: [u64; 2],
}

/// The five AXI4 channels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    Ar,
    R,
    Aw,
    W,
    B,
}

impl Channel {
    pub fn name(self) -> &'static str {
        match self {
            Channel::Ar => "AR",
            Channel::R => "R",
            Channel::Aw => "AW",
            Channel::W => "W",
            Channel::B => "B",
        }
    }
}

impl std::fmt::Display for Channel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

pub(crate) fn bit(x: u8) -> bool {
    x != 0
}

/// Data words to their 16 little-endian bytes.
pub(crate) fn words_to_bytes(w: [u64; 2]) -> [u8; 16] {
    let mut b = [0u8; 16];
    b[..8].copy_from_slice(&w[0].to_le_bytes());
    b[8..].copy_from_slice(&w[1].to_le_bytes());
    b
}

/// Little-endian bytes (at most 16) to data words.
pub(crate) fn bytes_to_words(b: &[u8]) -> [u64; 2] {
    let mut x = [0u8; 16];
    x[..b.len()].copy_from_slice(b);
    [
        u64::from_le_bytes(x[..8].try_into().unwrap()),
        u64::from_le_bytes(x[8..].try_into().unwrap()),
    ]
}

/// Which side drives a port signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dir {
    /// Driven by the design (the master): an output of the design.
    MasterOut,
    /// Driven by the model: an input of the design.
    MasterIn,
}

/// One signal of an AXI port as the design names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PortSignal {
    /// `m_axi_<name>_<signal>`, e.g. `m_axi_dsi_araddr`.
    pub name: String,
    /// The AXI signal, e.g. `araddr` (the `MasterOut`/`SlaveOut` field).
    pub signal: &'static str,
    pub width: u32,
    pub dir: Dir,
}

/// The signals of the port `m_axi_<name>_` the model serves, in channel
/// order (AR, R, AW, W, B), with the widths of `opts` (A = `addr_width`,
/// D = `data_width`).
pub fn port_signals(name: &str, opts: &crate::DramOptions) -> Vec<PortSignal> {
    use Dir::{MasterIn as I, MasterOut as O};
    let (a, d) = (opts.addr_width, opts.data_width);
    let list: [(&'static str, u32, Dir); 29] = [
        ("araddr", a, O),
        ("arlen", 8, O),
        ("arsize", 3, O),
        ("arburst", 2, O),
        ("arcache", 4, O),
        ("arprot", 3, O),
        ("arvalid", 1, O),
        ("arready", 1, I),
        ("rdata", d, I),
        ("rresp", 2, I),
        ("rlast", 1, I),
        ("rvalid", 1, I),
        ("rready", 1, O),
        ("awaddr", a, O),
        ("awlen", 8, O),
        ("awsize", 3, O),
        ("awburst", 2, O),
        ("awcache", 4, O),
        ("awprot", 3, O),
        ("awvalid", 1, O),
        ("awready", 1, I),
        ("wdata", d, O),
        ("wstrb", d / 8, O),
        ("wlast", 1, O),
        ("wvalid", 1, O),
        ("wready", 1, I),
        ("bresp", 2, I),
        ("bvalid", 1, I),
        ("bready", 1, O),
    ];
    list.into_iter()
        .map(|(signal, width, dir)| PortSignal {
            name: format!("m_axi_{name}_{signal}"),
            signal,
            width,
            dir,
        })
        .collect()
}

impl SlaveOut {
    /// The value of the model-driven signal `signal` (a [`PortSignal::signal`]
    /// with [`Dir::MasterIn`], e.g. `"rdata"`), as raw bits.
    pub fn get(&self, signal: &str) -> Option<u128> {
        Some(match signal {
            "arready" => self.arready.into(),
            "rvalid" => self.rvalid.into(),
            "rresp" => self.rresp.into(),
            "rlast" => self.rlast.into(),
            "awready" => self.awready.into(),
            "wready" => self.wready.into(),
            "bvalid" => self.bvalid.into(),
            "bresp" => self.bresp.into(),
            "rdata" => u128::from(self.rdata[0]) | (u128::from(self.rdata[1]) << 64),
            _ => return None,
        })
    }
}

impl MasterOut {
    /// Sets the design-driven signal `signal` (a [`PortSignal::signal`] with
    /// [`Dir::MasterOut`], e.g. `"araddr"`) from raw bits (narrowed to the
    /// field); false for a name that is not one.
    pub fn set(&mut self, signal: &str, v: u128) -> bool {
        let b = v as u8;
        match signal {
            "araddr" => self.araddr = v as u64,
            "arlen" => self.arlen = b,
            "arsize" => self.arsize = b,
            "arburst" => self.arburst = b,
            "arcache" => self.arcache = b,
            "arprot" => self.arprot = b,
            "arvalid" => self.arvalid = b,
            "rready" => self.rready = b,
            "awaddr" => self.awaddr = v as u64,
            "awlen" => self.awlen = b,
            "awsize" => self.awsize = b,
            "awburst" => self.awburst = b,
            "awcache" => self.awcache = b,
            "awprot" => self.awprot = b,
            "awvalid" => self.awvalid = b,
            "wdata" => self.wdata = [v as u64, (v >> 64) as u64],
            "wstrb" => self.wstrb = v as u16,
            "wlast" => self.wlast = b,
            "wvalid" => self.wvalid = b,
            "bready" => self.bready = b,
            _ => return false,
        }
        true
    }
}
