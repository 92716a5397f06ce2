//! The AXI4 adapter (`slamhdl_hdl::blocks::axi_adapter`) under test: a
//! plain-Rust reference of its transaction behaviour, a test wrapper that
//! puts the adapter's five AXI channels and five request-form streams on
//! AXI4-Stream ports (which is all the stream bench of `slamhdl_cosim`
//! knows), random scenarios, and the bench vectors of a scenario.
//!
//! # The reference
//!
//! [`split`] cuts a request into bursts beat by beat, independently of the
//! hardware's formula: a new burst starts at the request's first beat, after
//! `max_burst` beats, and at every beat whose address is the start of a 4 KB
//! page. [`reference`] then gives, for a [`Scenario`] (requests, the
//! slave's R beats per burst and B response per burst, the block's write
//! data), every beat the adapter must send: AR, AW, W (WLAST at burst ends),
//! read data (`last` at request ends) and write responses (error if any
//! BRESP of the request is not OKAY).
//!
//! # The wrapper
//!
//! [`adapter_design`]: inputs `s_axis_rd_req`, `s_axis_wr_req`,
//! `s_axis_wr_data` (the request form), `s_axis_r` (`tdata` = `{data,
//! resp}`, `tlast` = RLAST) and `s_axis_b` (`{resp}`); outputs `m_axis_ar`
//! and `m_axis_aw` (`{addr, len}`), `m_axis_w` (`{data, strb}`, `tlast` =
//! WLAST), `m_axis_rd_data` (`{data, resp}`, `tlast`) and `m_axis_wr_resp`
//! (`{error}`). Fields are packed from bit 0 in that order. Outputs show
//! their beat only while valid (0 otherwise), for the per-cycle bench on
//! Icarus. The stream bench feeds R and B beats whenever it likes (before
//! their AR or AW, even): the adapter must still pair them with the right
//! bursts. The fixed AXI values (`arsize`, ...) are not on these streams;
//! `slamhdl-hdl`'s `elab_axi` test checks them on the real bundle.

use crate::dsl::TestDesign;
use crate::streams::out_port;
use rand::Rng;
use slamhdl_cosim::{Beat, StreamVectors};
use slamhdl_hdl::blocks::axi::{b_fields, r_fields};
use slamhdl_hdl::blocks::axi_adapter::{axi_adapter, AdapterConfig};
use slamhdl_hdl::blocks::mem_req::{req_fields, write_data_fields, MemConfig, MemRequests};
use slamhdl_hdl::blocks::stream::stream_in;
use slamhdl_hdl::ModuleBuilder;

/// One burst: byte address, `len` = beats - 1, and whether it is its
/// request's final burst.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Burst {
    /// Byte address of the first beat (aligned to the beat).
    pub addr: u64,
    /// Beats - 1 (AXI's `AxLEN`).
    pub len: u32,
    /// The request's final burst.
    pub fin: bool,
}

/// A beat with a flag: (payload, second field, last).
pub type FlagBeat = (u128, u32, bool);

/// Every transfer of a run.
#[derive(Clone, Debug, Default)]
pub struct Scenario {
    /// Read requests `(addr, len)`, in order.
    pub reads: Vec<(u64, u32)>,
    /// The slave's R beats `(data, resp)`, one list per read burst in
    /// order (as many beats as the burst has).
    pub r: Vec<Vec<(u128, u32)>>,
    /// Write requests `(addr, len)`, in order.
    pub writes: Vec<(u64, u32)>,
    /// The block's write data `(data, strb)`, one list per write request.
    pub wdata: Vec<Vec<(u128, u32)>>,
    /// The slave's BRESP, one per write burst in order.
    pub b: Vec<u32>,
}

/// What the adapter must send for a [`Scenario`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Expected {
    /// AR beats.
    pub ar: Vec<Burst>,
    /// AW beats.
    pub aw: Vec<Burst>,
    /// W beats `(data, strb, wlast)`.
    pub w: Vec<FlagBeat>,
    /// Read data `(data, resp, last)`.
    pub read_data: Vec<FlagBeat>,
    /// Write responses: `error`.
    pub write_resp: Vec<bool>,
}

/// The bursts of a request of `len + 1` beats from `addr` (its low bits
/// ignored) for an adapter of `cfg` (see the [module doc](self)).
pub fn split(cfg: &AdapterConfig, addr: u64, len: u32) -> Vec<Burst> {
    let bytes = cfg.mem.bytes() as u64;
    let wrap = |a: u64| if cfg.mem.addr_width == 64 { a } else { a & ((1u64 << cfg.mem.addr_width) - 1) };
    let start = wrap(addr & !(bytes - 1));
    let mut out: Vec<Burst> = vec![];
    for i in 0..=len as u64 {
        let a = wrap(start.wrapping_add(i * bytes));
        match out.last_mut() {
            Some(b) if b.len + 1 < cfg.max_burst && !a.is_multiple_of(4096) => b.len += 1,
            _ => out.push(Burst { addr: a, len: 0, fin: false }),
        }
    }
    out.last_mut().expect("at least one beat").fin = true;
    out
}

/// The bursts of every request of `reqs`, in order.
pub fn split_all(cfg: &AdapterConfig, reqs: &[(u64, u32)]) -> Vec<Burst> {
    reqs.iter().flat_map(|&(a, l)| split(cfg, a, l)).collect()
}

/// What the adapter must send for `s` (see the [module doc](self)).
pub fn reference(cfg: &AdapterConfig, s: &Scenario) -> Expected {
    let ar = split_all(cfg, &s.reads);
    let aw = split_all(cfg, &s.writes);
    assert_eq!(ar.len(), s.r.len(), "one list of R beats per read burst");
    assert_eq!(aw.len(), s.b.len(), "one B response per write burst");
    let mut read_data = vec![];
    for (b, beats) in ar.iter().zip(&s.r) {
        assert_eq!(beats.len(), b.len as usize + 1, "R beats of a burst");
        for (i, &(d, resp)) in beats.iter().enumerate() {
            read_data.push((d, resp, b.fin && i == b.len as usize));
        }
    }
    let mut w = vec![];
    let mut data = s.wdata.iter().flatten();
    for b in &aw {
        for i in 0..=b.len {
            let &(d, strb) = data.next().expect("write data for every beat");
            w.push((d, strb, i == b.len));
        }
    }
    assert!(data.next().is_none(), "no write data beyond the requests");
    let mut write_resp = vec![];
    let mut err = false;
    for (b, &resp) in aw.iter().zip(&s.b) {
        err |= resp != 0;
        if b.fin {
            write_resp.push(err);
            err = false;
        }
    }
    Expected { ar, aw, w, read_data, write_resp }
}

/// A random request address: often a few beats before the end of a 4 KB
/// page, sometimes at the top of the address space, sometimes misaligned.
fn random_addr(cfg: &AdapterConfig, rng: &mut impl Rng) -> u64 {
    let aw = cfg.mem.addr_width;
    let bytes = cfg.mem.bytes() as u64;
    let pages = 1u64 << (aw - 12);
    let page = match rng.gen_range(0..8) {
        0 => pages - 1,
        1 => 0,
        _ => rng.gen_range(0..pages),
    };
    let off = match rng.gen_range(0..4) {
        0 => 4096 - bytes * rng.gen_range(1..20u64),
        1 => rng.gen_range(0..4096u64),
        _ => rng.gen_range(0..4096 / bytes) * bytes,
    };
    (page << 12) | (off & 4095)
}

/// A random request length: one beat, a few, a whole `max_burst` or so, up
/// to the longest the form allows.
fn random_len(cfg: &AdapterConfig, rng: &mut impl Rng) -> u32 {
    let max = (1u32 << cfg.mem.len_bits) - 1;
    match rng.gen_range(0..6) {
        0 => 0,
        1 => rng.gen_range(0..4).min(max),
        2 => (cfg.max_burst - 1 + rng.gen_range(0..3)).min(max),
        3 => max,
        _ => rng.gen_range(0..=max.min(64)),
    }
}

/// A random response: mostly OKAY, sometimes SLVERR or DECERR (EXOKAY too).
fn random_resp(rng: &mut impl Rng) -> u32 {
    if rng.gen_bool(0.85) {
        0
    } else {
        rng.gen_range(1..4)
    }
}

/// A random scenario of `reads` read and `writes` write requests.
pub fn random_scenario(cfg: &AdapterConfig, rng: &mut impl Rng, reads: usize, writes: usize) -> Scenario {
    let dw = cfg.mem.data_width;
    let dmask = if dw == 128 { u128::MAX } else { (1u128 << dw) - 1 };
    let smask = (1u32 << cfg.mem.bytes()) - 1;
    let reads: Vec<(u64, u32)> = (0..reads).map(|_| (random_addr(cfg, rng), random_len(cfg, rng))).collect();
    let writes: Vec<(u64, u32)> = (0..writes).map(|_| (random_addr(cfg, rng), random_len(cfg, rng))).collect();
    let r = split_all(cfg, &reads)
        .iter()
        .map(|b| (0..=b.len).map(|_| (rng.gen::<u128>() & dmask, random_resp(rng))).collect())
        .collect();
    let wdata = writes
        .iter()
        .map(|&(_, l)| {
            (0..=l)
                .map(|_| {
                    let strb = if rng.gen_bool(0.7) { smask } else { rng.gen::<u32>() & smask };
                    (rng.gen::<u128>() & dmask, strb)
                })
                .collect()
        })
        .collect();
    let b = split_all(cfg, &writes).iter().map(|_| random_resp(rng)).collect();
    Scenario { reads, r, writes, wdata, b }
}

/// The test wrapper of the adapter `ad` of `cfg` (see the
/// [module doc](self)); the module is named by its parameters.
pub fn adapter_design(cfg: &AdapterConfig) -> TestDesign {
    let mc = cfg.mem;
    let name = format!(
        "axi_adapter_a{}_d{}_k{}_b{}_o{}",
        mc.addr_width, mc.data_width, mc.len_bits, cfg.max_burst, cfg.max_outstanding
    );
    let mut m = ModuleBuilder::new(&name);
    let req = MemRequests {
        read_req: stream_in(&mut m, "rd_req", &req_fields(&mc), false, false).into_stream(),
        write_req: stream_in(&mut m, "wr_req", &req_fields(&mc), false, false).into_stream(),
        write_data: stream_in(&mut m, "wr_data", &write_data_fields(&mc), false, false).into_stream(),
    };
    let r = stream_in(&mut m, "r", &r_fields(&cfg.axi()), false, true).into_stream();
    let b = stream_in(&mut m, "b", &b_fields(), false, false).into_stream();
    let (resp, ch) = axi_adapter(&mut m, "ad", cfg, req, r, b);
    out_port(&mut m, "ar", ch.ar);
    out_port(&mut m, "aw", ch.aw);
    out_port(&mut m, "w", ch.w);
    out_port(&mut m, "rd_data", resp.read_data);
    out_port(&mut m, "wr_resp", resp.write_resp);
    TestDesign::new(m)
}

/// The test configurations: the default (64-bit data, bursts of up to 16,
/// 8 outstanding, requests of up to 256 beats) and a small one (32-bit
/// data, bursts of up to 3, 2 outstanding, requests of up to 32 beats, 20
/// address bits).
pub fn test_configs() -> Vec<AdapterConfig> {
    vec![
        AdapterConfig::default(),
        AdapterConfig {
            mem: MemConfig { addr_width: 20, data_width: 32, len_bits: 5 },
            max_burst: 3,
            max_outstanding: 2,
        },
    ]
}

/// `tdata` of a request.
pub fn req_tdata(cfg: &AdapterConfig, addr: u64, len: u32) -> u128 {
    addr as u128 | (len as u128) << cfg.mem.addr_width
}

/// `tdata` of a burst on AR or AW.
pub fn burst_tdata(cfg: &AdapterConfig, b: &Burst) -> u128 {
    b.addr as u128 | (b.len as u128) << cfg.mem.addr_width
}

/// `tdata` of a data beat with its second field (`resp` or `strb`).
pub fn data_tdata(cfg: &AdapterConfig, d: u128, x: u32) -> u128 {
    d | (x as u128) << cfg.mem.data_width
}

/// The stream-bench vectors of `s` against the reference: inputs in the
/// order `rd_req`, `wr_req`, `wr_data`, `r`, `b`; expected outputs `ar`,
/// `aw`, `w`, `rd_data`, `wr_resp`.
pub fn vectors(cfg: &AdapterConfig, s: &Scenario) -> StreamVectors {
    let e = reference(cfg, s);
    let reqs = |v: &[(u64, u32)]| v.iter().map(|&(a, l)| Beat::new(req_tdata(cfg, a, l))).collect::<Vec<_>>();
    let bursts = |v: &[Burst]| v.iter().map(|b| Beat::new(burst_tdata(cfg, b))).collect::<Vec<_>>();
    let flagged =
        |v: &[FlagBeat]| v.iter().map(|&(d, x, l)| Beat::new(data_tdata(cfg, d, x)).with_tlast(l)).collect::<Vec<_>>();
    let wdata = s.wdata.iter().flatten().map(|&(d, st)| Beat::new(data_tdata(cfg, d, st))).collect();
    let ar = split_all(cfg, &s.reads);
    let r = ar
        .iter()
        .zip(&s.r)
        .flat_map(|(b, beats)| {
            beats
                .iter()
                .enumerate()
                .map(move |(i, &(d, resp))| Beat::new(data_tdata(cfg, d, resp)).with_tlast(i == b.len as usize))
        })
        .collect();
    let b = s.b.iter().map(|&x| Beat::new(x as u128)).collect();
    StreamVectors {
        inputs: vec![reqs(&s.reads), reqs(&s.writes), wdata, r, b],
        expected: vec![
            bursts(&e.ar),
            bursts(&e.aw),
            flagged(&e.w),
            flagged(&e.read_data),
            e.write_resp.iter().map(|&x| Beat::new(x as u128)).collect(),
        ],
        ..Default::default()
    }
}

/// The adapter with its real AXI4 master bundle `m_axi_mem_*` (what Vivado
/// sees), the request form on AXI4-Stream ports (`s_axis_rd_req`,
/// `s_axis_wr_req`, `s_axis_wr_data`, `m_axis_rd_data`, `m_axis_wr_resp`),
/// for the closed-loop test against the DRAM model and the lint, compile and
/// synthesis checks. At 128 data bits a data beat with its `resp` or `strb`
/// is wider than 128 bits, which the bench carries like any other width.
pub fn bundle_design(cfg: &AdapterConfig) -> TestDesign {
    use slamhdl_hdl::blocks::axi_adapter::axi_adapter_master;
    use slamhdl_hdl::blocks::mem_req::{read_data_fields, write_resp_fields};
    use slamhdl_hdl::blocks::stream::stream_out;
    let mc = cfg.mem;
    let mut m =
        ModuleBuilder::new(&format!("axi_master_d{}_b{}_o{}", mc.data_width, cfg.max_burst, cfg.max_outstanding));
    let req = MemRequests {
        read_req: stream_in(&mut m, "rd_req", &req_fields(&mc), false, false).into_stream(),
        write_req: stream_in(&mut m, "wr_req", &req_fields(&mc), false, false).into_stream(),
        write_data: stream_in(&mut m, "wr_data", &write_data_fields(&mc), false, false).into_stream(),
    };
    let resp = axi_adapter_master(&mut m, "mem", cfg, req);
    stream_out(&mut m, "rd_data", &read_data_fields(&mc), false, true).connect(&mut m, resp.read_data);
    stream_out(&mut m, "wr_resp", &write_resp_fields(), false, false).connect(&mut m, resp.write_resp);
    TestDesign::new(m)
}

/// Every design of this module: the wrapper of each test configuration and
/// the real bundle of the default configuration and of 128-bit data with
/// 40-bit addresses, bursts of up to 4 and one outstanding.
pub fn all_designs() -> Vec<TestDesign> {
    let mut v: Vec<TestDesign> = test_configs().iter().map(adapter_design).collect();
    v.push(bundle_design(&AdapterConfig::default()));
    let wide = MemConfig { addr_width: 40, data_width: 128, len_bits: 12 };
    v.push(bundle_design(&AdapterConfig { mem: wide, max_burst: 4, max_outstanding: 1 }));
    v
}
