//! The adapter from the request/response form ([`crate::blocks::mem_req`])
//! to an AXI4 master ([`crate::blocks::axi`]).
//!
//! A block with its memory master (the request form on AXI4-Stream ports
//! here; a real block drives the streams itself):
//!
//! ```
//! # use slamhdl_hdl::ModuleBuilder;
//! # use slamhdl_hdl::blocks::axi_adapter::{axi_adapter_master, AdapterConfig};
//! # use slamhdl_hdl::blocks::mem_req::*;
//! # use slamhdl_hdl::blocks::stream::{stream_in, stream_out};
//! let cfg = AdapterConfig::default(); // 32-bit addresses, 64-bit data
//! let mc = cfg.mem;
//! let mut m = ModuleBuilder::new("dma");
//! let req = MemRequests {
//!     read_req: stream_in(&mut m, "rd_req", &req_fields(&mc), false, false).into_stream(),
//!     write_req: stream_in(&mut m, "wr_req", &req_fields(&mc), false, false).into_stream(),
//!     write_data: stream_in(&mut m, "wr_data", &write_data_fields(&mc), false, false).into_stream(),
//! };
//! let resp = axi_adapter_master(&mut m, "mem", &cfg, req); // ports m_axi_mem_*
//! stream_out(&mut m, "rd_data", &read_data_fields(&mc), false, true).connect(&mut m, resp.read_data);
//! stream_out(&mut m, "wr_resp", &write_resp_fields(), false, false).connect(&mut m, resp.write_resp);
//! let d = m.finish().unwrap();
//! assert_eq!(d.top().axi_masters[0].prefix, "m_axi_mem_");
//! assert!(d.top().find("m_axi_mem_araddr").is_some());
//! ```
//!
//! # Guarantee
//!
//! * **Bursts.** Each request (`len + 1` beats from `addr`, its low
//!   `log2(D/8)` bits cleared) becomes, in order, INCR bursts of at most
//!   `max_burst` beats (1 ..= 16) that never cross a 4 KB boundary: every
//!   burst is as long as the three limits allow (the beats left, `max_burst`,
//!   the beats to the end of the 4 KB page), so the split is a function of
//!   the request only. Addresses wrap at `2^A` (a page never straddles it).
//!   The bursts of one request go out on consecutive cycles when nothing
//!   stalls; the next request is taken in the cycle its last burst leaves.
//! * **Outstanding bursts.** At most `max_outstanding` read bursts (from the
//!   AR beat entering the adapter's AR buffer to the burst's RLAST beat being
//!   taken from its R buffer) and at most `max_outstanding` write bursts
//!   (from the AW beat to its B response being taken) at a time. The
//!   counter of each is the occupancy register of a FIFO of
//!   `max_outstanding` entries that holds what the adapter must remember of
//!   each burst in flight (below); AR or AW waits while it is full.
//! * **Reads.** The R beats are passed on as read data in the order
//!   received, `data` and `resp` unchanged; `last` is 1 only on the RLAST
//!   beat of a request's final burst. The adapter trusts RLAST (the slave
//!   must give `len + 1` beats per burst, as AXI4 requires).
//! * **Writes.** Write-data beats go out on W in order, with WLAST on each
//!   burst's final beat (counted from the burst lengths). W beats may go out
//!   before their AW has been accepted, as AXI4 allows. One write response
//!   per request, after the B response of its final burst, with `error` = 1
//!   if any of its bursts got a BRESP other than OKAY (EXOKAY included: the
//!   adapter makes no exclusive access).
//! * **No beat is dropped or duplicated**: every stream beat transfers on a
//!   valid/ready handshake, and the adapter takes a beat only when it can
//!   keep it.
//! * **Back-pressure, no combinational path.** Every AXI output
//!   (`arvalid` and the AR payload, `awvalid` and the AW payload, `wvalid`
//!   and the W payload, `rready`, `bready`) is a register of a skid buffer
//!   ([`crate::blocks::skid`]), so VALID never depends on READY. On the
//!   block side, the request and write-data readies and the read-data and
//!   write-response valids are functions of registers only (the burst
//!   splitters', the buffers' and the FIFOs' occupancy), and the read-data
//!   and write-response beats come from the R and B buffers' registers. So
//!   no output of the adapter depends on any of its inputs within a cycle
//!   (`slamhdl-verify`'s `axi_adapter` test checks this in every cycle of a
//!   random run); inputs only reach registers. Every stream stalls without
//!   losing a beat when its consumer's ready is 0.
//!
//! # Latency and throughput
//!
//! Not fixed (it depends on the slave); none is declared. With nothing
//! stalled (checked by `slamhdl-verify`'s `axi_adapter` test): a request
//! taken in cycle 0 has its bursts on AR or AW from cycle 2, one per cycle;
//! a burst's write data are taken from cycle 3 (once its length has passed
//! its FIFO), each on W the cycle after it is taken; an R beat taken in
//! cycle t is read data in cycle t + 1; the B response of a request's final
//! burst taken in cycle t is its write response in cycle t + 1. One beat per
//! cycle on R and W.
//!
//! # Widths and errors
//!
//! The request form's `A` and `D` are AXI's; `D` must be 32, 64 or 128 and
//! `A` 12 ..= 64 ([`crate::blocks::axi::AxiConfig::check`]), `k` 1 ..= 24;
//! `max_burst` 1 ..= 16 and `max_outstanding` 1 ..= 256; anything else is an
//! elaboration error. At run time there is no invalid request: a misaligned
//! `addr` is aligned down (its low `log2(D/8)` bits are ignored; strobes are
//! the block's), and every `len` is a valid length. Slave errors are
//! reported (RRESP per read beat, the write response's `error`), never
//! retried.
//!
//! # Registers
//!
//! For an adapter named `n`: the splitters `n_rd_*` / `n_wr_*` (`busy`,
//! `addr`, `rem`), the skid buffers `n_ar`, `n_aw`, `n_w`, `n_r`, `n_b`,
//! the FIFOs of burst information (`max_outstanding` entries each,
//! distributed RAM; their `_count` and `_out_valid` registers are the
//! outstanding counters) `n_rinfo` (final-burst flag, one entry per read
//! burst until its RLAST is taken), `n_winfo` (burst length, until its WLAST
//! goes out) and `n_binfo` (final-burst flag, until its B response is
//! taken), the W beat counter `n_wbeat` and the write error `n_werr`.

use crate::blocks::axi::{axi_master, b_fields, check_layout, r_fields, AxiConfig};
use crate::blocks::fifo::fifo;
use crate::blocks::mem_req::{req_fields, write_data_fields, MemConfig, MemRequests, MemResponses};
use crate::blocks::skid::skid;
use crate::blocks::stream::Stream;
use crate::ir::MemStyle;
use crate::module::{ModuleBuilder, Sig};
use crate::ty::Ty;
use crate::value::{concat, mux, Val};

/// The adapter's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AdapterConfig {
    /// The request form's widths (and AXI's address and data widths).
    pub mem: MemConfig,
    /// Longest burst, in beats: 1 ..= 16 (16: the AXI3 limit of the Zynq
    /// HP ports, so no protocol converter has to split bursts).
    pub max_burst: u32,
    /// Bursts outstanding per direction: 1 ..= 256.
    pub max_outstanding: u32,
}

impl Default for AdapterConfig {
    /// The default request form, bursts of up to 16 beats, 8 outstanding.
    fn default() -> AdapterConfig {
        AdapterConfig { mem: MemConfig::default(), max_burst: 16, max_outstanding: 8 }
    }
}

impl AdapterConfig {
    /// The AXI4 bundle's widths.
    pub fn axi(&self) -> AxiConfig {
        AxiConfig { addr_width: self.mem.addr_width, data_width: self.mem.data_width }
    }
    /// The reason the parameters are not allowed, if they are not.
    pub fn check(&self) -> Result<(), String> {
        self.axi().check()?;
        self.mem.check()?;
        if !(1..=16).contains(&self.max_burst) {
            return Err(format!("max_burst {} not in 1..=16", self.max_burst));
        }
        if !(1..=256).contains(&self.max_outstanding) {
            return Err(format!("max_outstanding {} not in 1..=256", self.max_outstanding));
        }
        Ok(())
    }
}

/// The AXI side of the adapter: the channels it sends ([`ar_fields`](crate::blocks::axi::ar_fields),
/// [`w_fields`](crate::blocks::axi::w_fields) with `last`), for [`crate::blocks::axi::AxiMasterOut::connect`]
/// or a test.
#[derive(Debug)]
pub struct AxiChannels {
    /// AR.
    pub ar: Stream,
    /// AW.
    pub aw: Stream,
    /// W (`last` = WLAST).
    pub w: Stream,
}

/// One burst from a splitter: valid when the splitter has a burst and every
/// consumer can take it (`go`, to be driven).
struct Split {
    valid: Val,
    addr: Val,
    /// Beats - 1, four bits.
    len: Val,
    /// The request's final burst.
    fin: Val,
    go: Sig,
}

/// The burst splitter `n`: takes requests from `req` and offers their
/// bursts (see the [module doc](self)).
#[track_caller]
fn splitter(m: &mut ModuleBuilder, n: &str, cfg: &AdapterConfig, req: Stream) -> Split {
    let (aw, k) = (cfg.mem.addr_width, cfg.mem.len_bits);
    let lb = cfg.axi().size();
    let busy = m.reg(&format!("{n}_busy"), Ty::bit(), Some(0));
    let addr = m.reg(&format!("{n}_addr"), Ty::u(aw), Some(0));
    let rem = m.reg(&format!("{n}_rem"), Ty::u(k), Some(0));
    // beats to the end of the 4 KB page, minus one: the complement of the
    // word index within the page
    let page = m.name(&format!("{n}_page"), &!addr.q().bits(lb, 12 - lb));
    let limit = rem.q().min(&page).min(&Val::uint(4, (cfg.max_burst - 1) as u128));
    let len = m.name(&format!("{n}_len"), &limit.bits(0, 4));
    let fin = m.name(&format!("{n}_fin"), &len.equals(&rem.q()));
    let go = m.wire(&format!("{n}_go"), Ty::bit());
    let valid = m.name(&format!("{n}_valid"), &(&busy.q() & &go.v()));
    let done = &valid & &fin;
    let req_ready = m.name(&format!("{n}_req_ready"), &(&!busy.q() | &done));
    let load = &req.valid & &req_ready;
    let ra = req.fields[0].1.extend(Ty::u(aw));
    let aligned = if lb > 0 { concat(&[ra.bits(lb, aw - lb), Val::uint(lb, 0)]) } else { ra };
    let beats = &len + &Val::uint(1, 1);
    let next_addr = (&addr.q() + &beats.shl(lb)).bits(0, aw);
    let next_rem = (&rem.q() - &beats).bits(0, k);
    m.set_next(&addr, &mux(&load, &aligned, &mux(&valid, &next_addr, &addr.q())));
    m.set_next(&rem, &mux(&load, &req.fields[1].1.extend(Ty::u(k)), &mux(&valid, &next_rem, &rem.q())));
    m.set_next(&busy, &mux(&load, &Val::bool(true), &(&busy.q() & &!done)));
    req.set_ready(m, &req_ready);
    Split { valid, addr: addr.q(), len, fin, go }
}

/// The adapter `name` (see the [module doc](self)): takes the block's
/// requests and the AXI R and B channels (as given by
/// [`crate::blocks::axi::axi_master`]: [`r_fields`] with `last`,
/// [`b_fields`]), returns the block's responses and the AXI AR, AW and W
/// channels. Parameters outside [`AdapterConfig::check`] and streams of
/// another layout are errors at the caller's line.
#[track_caller]
pub fn axi_adapter(
    m: &mut ModuleBuilder,
    name: &str,
    cfg: &AdapterConfig,
    req: MemRequests,
    r: Stream,
    b: Stream,
) -> (MemResponses, AxiChannels) {
    if let Err(e) = cfg.check() {
        m.error(format!("AXI4 adapter `{name}`: {e}"));
    }
    let cfg = AdapterConfig {
        max_burst: cfg.max_burst.clamp(1, 16),
        max_outstanding: cfg.max_outstanding.clamp(1, 256),
        mem: MemConfig { len_bits: cfg.mem.len_bits.clamp(1, 24), ..cfg.mem },
    };
    let axi = cfg.axi();
    let mc = &cfg.mem;
    check_layout(m, &format!("{name}: read request"), &req.read_req, &req_fields(mc), false);
    check_layout(m, &format!("{name}: write request"), &req.write_req, &req_fields(mc), false);
    check_layout(m, &format!("{name}: write data"), &req.write_data, &write_data_fields(mc), false);
    check_layout(m, &format!("{name}: R"), &r, &r_fields(&axi), true);
    check_layout(m, &format!("{name}: B"), &b, &b_fields(), false);
    let n_out = cfg.max_outstanding;
    let u8_of = |v: &Val| v.extend(Ty::u(8));

    // ---- reads: splitter, AR, burst information, R
    let rs = splitter(m, &format!("{name}_rd"), &cfg, req.read_req);
    let ar_f = [("addr", rs.addr.clone()), ("len", u8_of(&rs.len))];
    let (ar_in, ar_ready) = Stream::new(m, &format!("{name}_to_ar"), &rs.valid, &ar_f, None, None);
    let ar = skid(m, &format!("{name}_ar"), ar_in);
    let (ri_in, ri_ready) =
        Stream::new(m, &format!("{name}_to_rinfo"), &rs.valid, &[("fin", rs.fin.clone())], None, None);
    let rinfo = fifo(m, &format!("{name}_rinfo"), n_out, MemStyle::Distributed, ri_in).out;
    // the FIFO's occupancy counts the read bursts outstanding: its ready
    // is the bound
    m.assign(&rs.go, &(&ar_ready & &ri_ready));
    let r = skid(m, &format!("{name}_r"), r);
    let r_last = r.last.clone().unwrap_or(Val::bool(true));
    let r_fin = rinfo.fields[0].1.clone();
    let rd_valid = m.name(&format!("{name}_rdata_valid"), &(&r.valid & &rinfo.valid));
    let rd_last = &r_last & &r_fin;
    let rd_f = [("data", r.fields[0].1.clone()), ("resp", r.fields[1].1.clone())];
    let (read_data, rd_ready) = Stream::new(m, &format!("{name}_read_data"), &rd_valid, &rd_f, None, Some(&rd_last));
    let (r_valid, rinfo_valid) = (r.valid.clone(), rinfo.valid.clone());
    r.set_ready(m, &(&rd_ready & &rinfo_valid));
    rinfo.set_ready(m, &(&(&rd_ready & &r_valid) & &r_last));

    // ---- writes: splitter, AW, burst information, W, B
    let ws = splitter(m, &format!("{name}_wr"), &cfg, req.write_req);
    let aw_f = [("addr", ws.addr.clone()), ("len", u8_of(&ws.len))];
    let (aw_in, aw_ready) = Stream::new(m, &format!("{name}_to_aw"), &ws.valid, &aw_f, None, None);
    let aw = skid(m, &format!("{name}_aw"), aw_in);
    let (wi_in, wi_ready) =
        Stream::new(m, &format!("{name}_to_winfo"), &ws.valid, &[("len", ws.len.clone())], None, None);
    let winfo = fifo(m, &format!("{name}_winfo"), n_out, MemStyle::Distributed, wi_in).out;
    let (bi_in, bi_ready) =
        Stream::new(m, &format!("{name}_to_binfo"), &ws.valid, &[("fin", ws.fin.clone())], None, None);
    let binfo = fifo(m, &format!("{name}_binfo"), n_out, MemStyle::Distributed, bi_in).out;
    // `binfo`'s occupancy counts the write bursts outstanding (`winfo`'s
    // entries leave earlier, at WLAST)
    m.assign(&ws.go, &(&(&aw_ready & &wi_ready) & &bi_ready));

    let wd = req.write_data;
    let beat = m.reg(&format!("{name}_wbeat"), Ty::u(4), Some(0));
    let wlast = m.name(&format!("{name}_wlast"), &beat.q().equals(&winfo.fields[0].1));
    let w_valid = m.name(&format!("{name}_wdata_valid"), &(&wd.valid & &winfo.valid));
    let w_f =
        [("data", wd.fields[0].1.extend(Ty::u(axi.data_width))), ("strb", wd.fields[1].1.extend(Ty::u(axi.bytes())))];
    let (w_in, w_ready) = Stream::new(m, &format!("{name}_to_w"), &w_valid, &w_f, None, Some(&wlast));
    let w = skid(m, &format!("{name}_w"), w_in);
    let w_fire = &w_valid & &w_ready;
    let beat_next = mux(&wlast, &Val::uint(4, 0), &(&beat.q() + &Val::uint(1, 1)).bits(0, 4));
    m.set_next(&beat, &mux(&w_fire, &beat_next, &beat.q()));
    let (wd_valid, winfo_valid) = (wd.valid.clone(), winfo.valid.clone());
    wd.set_ready(m, &(&w_ready & &winfo_valid));
    winfo.set_ready(m, &(&(&w_ready & &wd_valid) & &wlast));

    let b = skid(m, &format!("{name}_b"), b);
    let err = m.reg(&format!("{name}_werr"), Ty::bit(), Some(0));
    let bad = b.fields[0].1.not_equals(&Val::uint(2, 0));
    let b_fin = binfo.fields[0].1.clone();
    let both = m.name(&format!("{name}_b_both"), &(&b.valid & &binfo.valid));
    let error = &err.q() | &bad;
    let (write_resp, wr_ready) =
        Stream::new(m, &format!("{name}_write_resp"), &(&both & &b_fin), &[("error", error.clone())], None, None);
    let pass = &!b_fin.clone() | &wr_ready;
    let take = &both & &pass;
    m.set_next(&err, &mux(&take, &mux(&b_fin, &Val::bool(false), &error), &err.q()));
    let (b_valid, binfo_valid) = (b.valid.clone(), binfo.valid.clone());
    b.set_ready(m, &(&binfo_valid & &pass));
    binfo.set_ready(m, &(&b_valid & &pass));

    (MemResponses { read_data, write_resp }, AxiChannels { ar, aw, w })
}

/// The adapter `name` with its AXI4 master bundle `m_axi_<name>_*`
/// ([`axi_master`]) declared in `m`: the block gives its requests and gets
/// its responses.
#[track_caller]
pub fn axi_adapter_master(m: &mut ModuleBuilder, name: &str, cfg: &AdapterConfig, req: MemRequests) -> MemResponses {
    let bundle = axi_master(m, name, &cfg.axi());
    let (resp, ch) = axi_adapter(m, name, cfg, req, bundle.r, bundle.b);
    bundle.out.connect(m, ch.ar, ch.aw, ch.w);
    resp
}
