//! The AXI4 master bundle: the ports of a memory-mapped master, named as
//! Vivado's IP integrator infers them.
//!
//! A bundle named `mem` is the ports `m_axi_mem_<signal>` below (`A` the
//! address width, `D` the data width), declared in this order, with no ID
//! signals (every transaction has the same ID, so the slave answers in
//! order) and no `*lock`, `*qos`, `*region`, `*user`:
//!
//! | channel | out of the master | into the master |
//! | --- | --- | --- |
//! | AR | `araddr[A] arlen[8] arsize[3] arburst[2] arcache[4] arprot[3] arvalid` | `arready` |
//! | R | `rready` | `rdata[D] rresp[2] rlast rvalid` |
//! | AW | `awaddr[A] awlen[8] awsize[3] awburst[2] awcache[4] awprot[3] awvalid` | `awready` |
//! | W | `wdata[D] wstrb[D/8] wlast wvalid` | `wready` |
//! | B | `bready` | `bresp[2] bvalid` |
//!
//! The bundle is recorded in the IR ([`crate::ir::AxiInfo`] in
//! `Module::axi_masters`) so that benches and the generator find it without
//! parsing port names. The clock and reset are the module's (`aclk`,
//! `aresetn`); name the IP integrator's `ASSOCIATED_BUSIF` accordingly.
//!
//! # Fixed values
//!
//! The bundle drives `arsize`/`awsize` = log2(D/8) (every beat is a whole
//! data word), `arburst`/`awburst` = `0b01` (INCR), `arcache`/`awcache` =
//! `0b0011` (normal non-cacheable bufferable, as Xilinx recommends for the
//! Zynq-7000 HP ports) and `arprot`/`awprot` = `0b000` (unprivileged, secure,
//! data).
//!
//! # Handshake rules (AXI4, IHI 0022, A3.2)
//!
//! A transfer happens on a rising edge of `aclk` where VALID and READY are
//! both 1. A source must not make VALID depend on READY; once VALID is 1 it
//! stays 1, with the payload unchanged, until the transfer. A destination may
//! wait for VALID before raising READY. Bursts must not cross a 4 KB address
//! boundary (A3.4.1): an INCR burst of `len + 1` beats of `2^size` bytes from
//! `addr` must have `addr / 4096 == (addr + (len + 1) * 2^size - 1) / 4096`.
//! Whoever drives the AR, AW and W streams given to
//! [`AxiMasterOut::connect`] must keep these rules (the adapter of
//! [`crate::blocks::axi_adapter`] does); the bundle adds no logic but the
//! fixed values.
//!
//! # Inside the design
//!
//! The channels are [`Stream`] values, so the library blocks (skid buffer,
//! FIFO, ...) apply to them. [`axi_master`] declares the ports and returns
//! the R and B channels as streams (for the design to consume) and an
//! [`AxiMasterOut`] to which the design gives its AR, AW and W streams. The
//! channel streams' layouts ([`ar_fields`], ...):
//!
//! * AR and AW: fields `addr: u(A)`, `len: u(8)` (beats - 1); no flags.
//! * W: fields `data: u(D)`, `strb: u(D/8)`; `last` (WLAST).
//! * R: fields `data: u(D)`, `resp: u(2)`; `last` (RLAST).
//! * B: field `resp: u(2)`.

use crate::blocks::stream::{Field, Stream};
use crate::ir::AxiInfo;
use crate::module::{ModuleBuilder, Sig};
use crate::ty::Ty;
use crate::value::Val;

/// `AxRESP` OKAY.
pub const RESP_OKAY: u32 = 0b00;
/// `AxBURST` INCR.
pub const BURST_INCR: u32 = 0b01;
/// `AxCACHE` normal non-cacheable bufferable (Xilinx's value for HP ports).
pub const CACHE: u32 = 0b0011;
/// `AxPROT`: unprivileged, secure, data.
pub const PROT: u32 = 0b000;

/// The widths of an AXI4 master bundle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AxiConfig {
    /// Bits of `araddr` / `awaddr`: 12 ..= 64 (at least one 4 KB page).
    pub addr_width: u32,
    /// Bits of `rdata` / `wdata`: 32, 64 or 128.
    pub data_width: u32,
}

impl Default for AxiConfig {
    /// 32-bit addresses, 64-bit data (the Zynq-7000 HP ports' width).
    fn default() -> AxiConfig {
        AxiConfig { addr_width: 32, data_width: 64 }
    }
}

impl AxiConfig {
    /// Bytes per beat, `D / 8`.
    pub fn bytes(&self) -> u32 {
        self.data_width / 8
    }
    /// `AxSIZE`: log2 of the bytes per beat.
    pub fn size(&self) -> u32 {
        self.bytes().max(1).trailing_zeros()
    }
    /// The reason the widths are not allowed, if they are not.
    pub fn check(&self) -> Result<(), String> {
        if !(12..=64).contains(&self.addr_width) {
            return Err(format!("AXI4 address width {} is not in 12..=64", self.addr_width));
        }
        if ![32, 64, 128].contains(&self.data_width) {
            return Err(format!("AXI4 data width {} is not 32, 64 or 128", self.data_width));
        }
        Ok(())
    }
}

/// Fields of the AR and AW channel streams: `addr: u(A)`, `len: u(8)`.
pub fn ar_fields(cfg: &AxiConfig) -> Vec<Field> {
    vec![Field::new("addr", Ty::u(cfg.addr_width)), Field::new("len", Ty::u(8))]
}

/// Fields of the W channel stream (which has `last`): `data: u(D)`,
/// `strb: u(D/8)`.
pub fn w_fields(cfg: &AxiConfig) -> Vec<Field> {
    vec![Field::new("data", Ty::u(cfg.data_width)), Field::new("strb", Ty::u(cfg.bytes()))]
}

/// Fields of the R channel stream (which has `last`): `data: u(D)`,
/// `resp: u(2)`.
pub fn r_fields(cfg: &AxiConfig) -> Vec<Field> {
    vec![Field::new("data", Ty::u(cfg.data_width)), Field::new("resp", Ty::u(2))]
}

/// Fields of the B channel stream: `resp: u(2)`.
pub fn b_fields() -> Vec<Field> {
    vec![Field::new("resp", Ty::u(2))]
}

/// Check that `s` has exactly the fields `fields` (names in order, each no
/// wider than its type) and a `last` flag exactly when `last`; an error at
/// the caller's line otherwise. Returns whether it matches.
#[track_caller]
pub fn check_layout(m: &mut ModuleBuilder, what: &str, s: &Stream, fields: &[Field], last: bool) -> bool {
    let names: Vec<&str> = s.fields.iter().map(|(n, _)| n.as_str()).collect();
    let want: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
    if names != want {
        m.error(format!("{what}: the stream has fields {names:?}, must be {want:?}"));
        return false;
    }
    for ((n, v), f) in s.fields.iter().zip(fields) {
        if v.is_signed() || v.ty().frac > 0 || v.width() > f.ty.width {
            m.error(format!("{what}: field `{n}` is a {}, must fit {}", v.ty(), f.ty));
            return false;
        }
    }
    if s.user.is_some() || s.last.is_some() != last {
        let l = if last { "a `last` flag" } else { "no `last` flag" };
        m.error(format!("{what}: the stream must have no `user` flag and {l}"));
        return false;
    }
    true
}

/// The design side of an AXI4 master bundle: the channels into the master.
#[derive(Debug)]
pub struct AxiMaster {
    /// The R channel ([`r_fields`], `last` = RLAST); its ready is `rready`.
    pub r: Stream,
    /// The B channel ([`b_fields`]); its ready is `bready`.
    pub b: Stream,
    /// Where the AR, AW and W channels go out.
    pub out: AxiMasterOut,
}

/// The output ports of an AXI4 master bundle, driven by
/// [`AxiMasterOut::connect`].
#[derive(Debug)]
pub struct AxiMasterOut {
    cfg: AxiConfig,
    prefix: String,
    ar: Vec<Sig>,
    ar_ready: Val,
    aw: Vec<Sig>,
    aw_ready: Val,
    w: Vec<Sig>,
    w_ready: Val,
}

/// The output ports of AR or AW (`addr len size burst cache prot valid`)
/// and its ready.
fn address_channel(m: &mut ModuleBuilder, p: &str, x: &str, cfg: &AxiConfig) -> (Vec<Sig>, Val) {
    let sigs = vec![
        m.output(&format!("{p}{x}addr"), Ty::u(cfg.addr_width)),
        m.output(&format!("{p}{x}len"), Ty::u(8)),
        m.output(&format!("{p}{x}size"), Ty::u(3)),
        m.output(&format!("{p}{x}burst"), Ty::u(2)),
        m.output(&format!("{p}{x}cache"), Ty::u(4)),
        m.output(&format!("{p}{x}prot"), Ty::u(3)),
        m.output(&format!("{p}{x}valid"), Ty::bit()),
    ];
    let ready = m.input(&format!("{p}{x}ready"), Ty::bit());
    (sigs, ready)
}

/// Declare the AXI4 master bundle `m_axi_<name>_*` of `cfg` (see the
/// [module doc](self)) and record it in the module. A configuration outside
/// [`AxiConfig::check`] is an error at the caller's line.
#[track_caller]
pub fn axi_master(m: &mut ModuleBuilder, name: &str, cfg: &AxiConfig) -> AxiMaster {
    if let Err(e) = cfg.check() {
        m.error(format!("AXI4 master `{name}`: {e}"));
    }
    let p = format!("m_axi_{name}_");
    m.add_axi_master(AxiInfo {
        name: name.to_string(),
        prefix: p.clone(),
        addr_width: cfg.addr_width,
        data_width: cfg.data_width,
    });
    let (ar, ar_ready) = address_channel(m, &p, "ar", cfg);
    let rdata = m.input(&format!("{p}rdata"), Ty::u(cfg.data_width));
    let rresp = m.input(&format!("{p}rresp"), Ty::u(2));
    let rlast = m.input(&format!("{p}rlast"), Ty::bit());
    let rvalid = m.input(&format!("{p}rvalid"), Ty::bit());
    let rready = m.output(&format!("{p}rready"), Ty::bit());
    let (aw, aw_ready) = address_channel(m, &p, "aw", cfg);
    let w = vec![
        m.output(&format!("{p}wdata"), Ty::u(cfg.data_width)),
        m.output(&format!("{p}wstrb"), Ty::u(cfg.bytes())),
        m.output(&format!("{p}wlast"), Ty::bit()),
        m.output(&format!("{p}wvalid"), Ty::bit()),
    ];
    let w_ready = m.input(&format!("{p}wready"), Ty::bit());
    let bresp = m.input(&format!("{p}bresp"), Ty::u(2));
    let bvalid = m.input(&format!("{p}bvalid"), Ty::bit());
    let bready = m.output(&format!("{p}bready"), Ty::bit());

    let (r, r_ready) =
        Stream::new(m, &format!("{p}r"), &rvalid, &[("data", rdata), ("resp", rresp)], None, Some(&rlast));
    m.assign(&rready, &r_ready);
    let (b, b_ready) = Stream::new(m, &format!("{p}b"), &bvalid, &[("resp", bresp)], None, None);
    m.assign(&bready, &b_ready);
    AxiMaster { r, b, out: AxiMasterOut { cfg: *cfg, prefix: p, ar, ar_ready, aw, aw_ready, w, w_ready } }
}

impl AxiMasterOut {
    /// The bundle's port prefix, e.g. `m_axi_mem_`.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// Send the AR ([`ar_fields`]), AW (the same) and W ([`w_fields`], with
    /// `last`) streams out of the bundle: their valid and fields drive the
    /// ports, the fixed values of the [module doc](self) drive the others,
    /// and each stream's ready is the port's. A stream of another layout is
    /// an error at the caller's line.
    #[track_caller]
    pub fn connect(self, m: &mut ModuleBuilder, ar: Stream, aw: Stream, w: Stream) {
        let cfg = self.cfg;
        let ok_ar = check_layout(m, &format!("{}ar", self.prefix), &ar, &ar_fields(&cfg), false);
        let ok_aw = check_layout(m, &format!("{}aw", self.prefix), &aw, &ar_fields(&cfg), false);
        let ok_w = check_layout(m, &format!("{}w", self.prefix), &w, &w_fields(&cfg), true);
        if !(ok_ar && ok_aw && ok_w) {
            return;
        }
        for (sigs, s, ready) in [(&self.ar, ar, &self.ar_ready), (&self.aw, aw, &self.aw_ready)] {
            m.assign(&sigs[0], &s.fields[0].1.extend(Ty::u(cfg.addr_width)));
            m.assign(&sigs[1], &s.fields[1].1.extend(Ty::u(8)));
            m.assign(&sigs[2], &Val::uint(3, cfg.size() as u128));
            m.assign(&sigs[3], &Val::uint(2, BURST_INCR as u128));
            m.assign(&sigs[4], &Val::uint(4, CACHE as u128));
            m.assign(&sigs[5], &Val::uint(3, PROT as u128));
            m.assign(&sigs[6], &s.valid);
            s.set_ready(m, ready);
        }
        m.assign(&self.w[0], &w.fields[0].1.extend(Ty::u(cfg.data_width)));
        m.assign(&self.w[1], &w.fields[1].1.extend(Ty::u(cfg.bytes())));
        m.assign(&self.w[2], w.last.as_ref().expect("checked"));
        m.assign(&self.w[3], &w.valid);
        w.set_ready(m, &self.w_ready);
    }
}
