//! Test designs with AXI4 master ports, run against the DRAM model
//! (`slamhdl_cosim::memory`, `slamhdl-dram`) on the three engines.
//!
//! `dram_copy_inc` has `ports` AXI4 master ports `m_axi_p<i>_*` (32-bit
//! addresses, 64-bit data) and a control interface (`start`, `done`). After
//! `start`, each port walks its own list of bursts: burst `k` reads `len`
//! beats from `src`, and writes each beat plus one (mod 2^64) to `src +
//! dst_offset`, one burst at a time. AR and AW of a burst are presented
//! together in the cycle after the previous burst's B; R beats become W
//! beats combinationally (`wvalid = rvalid`, `rready = wready`, `wlast =
//! rlast`), so W may precede AW; `done` rises in the cycle after the last
//! burst's B of every port; `resp_error` is 1 once an R or B beat had a
//! response other than OKAY. A `BadRule` variant breaks one AXI rule on
//! purpose, for the model's protocol checks.

use crate::dsl::TestDesign;
use slamhdl_cosim::memory::AxiPort;
use slamhdl_cosim::TbSpec;
use slamhdl_cosim::ScalarPort;
use slamhdl_hdl::{mux, ModuleBuilder, Ty, Val};

/// One burst of a port: source byte address and beats (1 to 16).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Burst {
    pub src: u64,
    pub beats: u32,
}

/// A rule the design breaks on purpose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BadRule {
    /// Every rule kept.
    None,
    /// ARVALID drops before ARREADY (R1, valid-held).
    DropArvalid,
    /// ARADDR changes while ARVALID waits (R2, payload-stable).
    ChangeAraddr,
    /// ARSIZE is 2 (4 bytes) on a 64-bit port (R3, size).
    WrongSize,
    /// A FIXED burst (R4, burst-type).
    FixedBurst,
    /// WLAST one beat early (R9, wlast).
    EarlyWlast,
}

/// The copy-and-increment design (module doc) for `bursts[p]` on port `p`.
pub fn copy_inc_design(bursts: &[Vec<Burst>], dst_offset: u64, bad: BadRule) -> TestDesign {
    let name = match bad {
        BadRule::None => "dram_copy_inc".to_string(),
        b => format!("dram_bad_{}", format!("{b:?}").to_lowercase()),
    };
    let mut m = ModuleBuilder::new(&name);
    let start = m.input("start", Ty::bit());
    let c = |ty: Ty, v: u64| Val::constant(ty, v as i128);
    let mut all_done = c(Ty::bit(), 1);
    let mut any_err = c(Ty::bit(), 0);
    for (p, list) in bursts.iter().enumerate() {
        let pre = format!("m_axi_p{p}_");
        let inp = |m: &mut ModuleBuilder, n: &str, w: u32| m.input(&format!("{pre}{n}"), Ty::u(w));
        let arready = inp(&mut m, "arready", 1);
        let rdata = inp(&mut m, "rdata", 64);
        let rresp = inp(&mut m, "rresp", 2);
        let rlast = inp(&mut m, "rlast", 1);
        let rvalid = inp(&mut m, "rvalid", 1);
        let awready = inp(&mut m, "awready", 1);
        let wready = inp(&mut m, "wready", 1);
        let bresp = inp(&mut m, "bresp", 2);
        let bvalid = inp(&mut m, "bvalid", 1);

        let n = list.len() as u64;
        let kw = 64 - n.leading_zeros().max(1);
        let active = m.reg(&format!("p{p}_active"), Ty::bit(), Some(0));
        let finished = m.reg(&format!("p{p}_finished"), Ty::bit(), Some(0));
        let k = m.reg(&format!("p{p}_k"), Ty::u(kw), Some(0));
        let ar_sent = m.reg(&format!("p{p}_ar_sent"), Ty::bit(), Some(0));
        let aw_sent = m.reg(&format!("p{p}_aw_sent"), Ty::bit(), Some(0));
        // the burst table, selected by k
        let (mut src, mut len) = (c(Ty::u(32), 0), c(Ty::u(8), 0));
        for (i, b) in list.iter().enumerate() {
            let hit = k.q().equals(&c(Ty::u(kw), i as u64));
            src = mux(&hit, &c(Ty::u(32), b.src), &src);
            len = mux(&hit, &c(Ty::u(8), u64::from(b.beats - 1)), &len);
        }
        let a = active.q();
        let arvalid_ok = &a & &!&ar_sent.q();
        // R1 / R2: after a cycle of waiting for ARREADY, ARVALID is
        // withdrawn or ARADDR moves on
        let (arvalid, araddr) = match bad {
            BadRule::DropArvalid | BadRule::ChangeAraddr if p == 0 => {
                let waited = m.reg(&format!("p{p}_waited"), Ty::bit(), Some(0));
                m.set(&waited, &(&arvalid_ok & &!&arready));
                if bad == BadRule::DropArvalid {
                    (&arvalid_ok & &!&waited.q(), src.clone())
                } else {
                    (arvalid_ok.clone(), mux(&waited.q(), &(&src + &c(Ty::u(32), 8)).bits(0, 32), &src))
                }
            }
            _ => (arvalid_ok.clone(), src.clone()),
        };
        let awvalid = &a & &!&aw_sent.q();
        let dst = (&src + &c(Ty::u(32), dst_offset)).bits(0, 32);
        let size = if bad == BadRule::WrongSize && p == 0 { 2 } else { 3 };
        let burst = if bad == BadRule::FixedBurst && p == 0 { 0 } else { 1 };
        let out = |m: &mut ModuleBuilder, n: &str, v: &Val| m.output_val(&format!("{pre}{n}"), v);
        out(&mut m, "araddr", &araddr);
        out(&mut m, "arlen", &len);
        out(&mut m, "arsize", &c(Ty::u(3), size));
        out(&mut m, "arburst", &c(Ty::u(2), burst));
        out(&mut m, "arcache", &c(Ty::u(4), 3));
        out(&mut m, "arprot", &c(Ty::u(3), 0));
        out(&mut m, "arvalid", &arvalid);
        let rready = &a & &wready;
        out(&mut m, "rready", &rready);
        out(&mut m, "awaddr", &dst);
        out(&mut m, "awlen", &len);
        out(&mut m, "awsize", &c(Ty::u(3), size));
        out(&mut m, "awburst", &c(Ty::u(2), burst));
        out(&mut m, "awcache", &c(Ty::u(4), 3));
        out(&mut m, "awprot", &c(Ty::u(3), 0));
        out(&mut m, "awvalid", &awvalid);
        let wdata = (&rdata + &c(Ty::u(64), 1)).bits(0, 64);
        out(&mut m, "wdata", &wdata);
        out(&mut m, "wstrb", &c(Ty::u(8), 0xff));
        // R9: WLAST on the second-to-last beat of a burst longer than one
        let wlast = match bad {
            BadRule::EarlyWlast if p == 0 => {
                let beat = m.reg(&format!("p{p}_beat"), Ty::u(8), Some(0));
                let wfire = &(&a & &rvalid) & &wready;
                let next = (&beat.q() + &c(Ty::u(8), 1)).bits(0, 8);
                m.when(&wfire, |m| m.set(&beat, &mux(&rlast, &c(Ty::u(8), 0), &next)));
                let early = beat.q().equals(&(&len - &c(Ty::u(8), 1)).bits(0, 8));
                &rlast | &early
            }
            _ => rlast.clone(),
        };
        out(&mut m, "wlast", &wlast);
        out(&mut m, "wvalid", &(&a & &rvalid));
        out(&mut m, "bready", &a);

        let ar_fire = &arvalid & &arready;
        let aw_fire = &awvalid & &awready;
        let b_fire = &a & &bvalid;
        // a response other than OKAY, sticky
        let err = m.reg(&format!("p{p}_err"), Ty::bit(), Some(0));
        let r_fire = &(&a & &rvalid) & &wready;
        let bad_r = &r_fire & &rresp.not_equals(&c(Ty::u(2), 0));
        let bad_b = &b_fire & &bresp.not_equals(&c(Ty::u(2), 0));
        m.when(&(&bad_r | &bad_b), |m| m.set(&err, &c(Ty::bit(), 1)));
        any_err = &any_err | &err.q();
        let last_burst = k.q().equals(&c(Ty::u(kw), n - 1));
        let k_next = (&k.q() + &c(Ty::u(kw), 1)).bits(0, kw);
        let idle = &!&a & &!&finished.q();
        m.when(&(&start & &idle), |m| {
            m.set(&active, &c(Ty::bit(), 1));
            m.set(&k, &c(Ty::u(kw), 0));
        });
        m.when(&ar_fire, |m| m.set(&ar_sent, &c(Ty::bit(), 1)));
        m.when(&aw_fire, |m| m.set(&aw_sent, &c(Ty::bit(), 1)));
        m.when(&b_fire, |m| {
            m.set(&k, &k_next);
            m.set(&ar_sent, &c(Ty::bit(), 0));
            m.set(&aw_sent, &c(Ty::bit(), 0));
            m.when(&last_burst, |m| {
                m.set(&active, &c(Ty::bit(), 0));
                m.set(&finished, &c(Ty::bit(), 1));
            });
        });
        all_done = &all_done & &finished.q();
    }
    m.output_val("done", &all_done);
    m.output_val("resp_error", &any_err);
    TestDesign::new(m)
}

/// The stream bench of such a design: no streams, `start`/`done` for the
/// control script, and its AXI ports.
pub fn copy_inc_tb(td: &TestDesign, ports: usize) -> TbSpec {
    let mut tb = TbSpec::new(td.top());
    tb.control_in.push(ScalarPort::new("start", 1));
    tb.control_out.push(ScalarPort::new("done", 1));
    tb.control_out.push(ScalarPort::new("resp_error", 1));
    tb.axi = (0..ports).map(|p| AxiPort::new(format!("p{p}"))).collect();
    tb
}
