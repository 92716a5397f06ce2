//! The multi-core Hamming correlator (Piat et al. 2018, section 6.3,
//! Figs. 19 and 21), specified in `docs/brief.md`: `<name>_correlator_core`
//! (one reference, one ROI, the best match so far) and `<name>_correlator`
//! (M cores on the same pixel results, their position counters, the
//! register map shared with the host and the frame sequencer that loads the
//! cores' configuration from it and stores their results into it).
//!
//! # Pipeline (array stages, advancing with `ce`)
//!
//! * stage 0: the detector's results (valid, first, described, corner,
//!   descriptor), registered at the array's input; the position counters.
//! * stages 0 → 4: each core's Hamming unit ([`hamming::LATENCY`]); its ROI
//!   test on the position of stage 3, registered.
//! * stage 4 → 5: each core's update (correlator rule 3), registered.
//!
//! # Chains
//!
//! The cores' configuration registers form a chain (core `M - 1` takes the
//! staged configuration, core `k` core `k + 1`'s), shifted once per core
//! while loading; their result registers form another (core 0 at the head),
//! shifted once per core while storing. No core needs an address decoder
//! or a read multiplexer.

use slamhdl_hdl::blocks::fsm::Fsm;
use slamhdl_hdl::blocks::pipe::{Pipe, Staged};
use slamhdl_hdl::ir::{Design, DomainId, PortKind, ReadMode};
use slamhdl_hdl::module::addr_bits;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Overflow, Round, Ty, Val, WriteAccess};

use super::brief::TESTS;
use super::hamming::{self, DISTANCE_BITS};
use super::regmap as rm;

/// Bits of a descriptor.
const D: u32 = TESTS as u32;
/// Bits of a core's configuration: the reference and four 16-bit bounds.
pub const CONFIG_BITS: u32 = D + 64;
/// Stages from the array's input registers to the cores' updated results.
pub const CORE_LATENCY: u32 = hamming::LATENCY + 1;
/// Cycles of a load: `CONFIG_WORDS` reads per core, plus the read latency.
pub fn load_cycles(cores: u32) -> u32 {
    rm::CONFIG_WORDS * cores + 1
}
/// Cycles of a store (stall-free): `RESULT_WORDS` writes per core.
pub fn store_cycles(cores: u32) -> u32 {
    rm::RESULT_WORDS * cores
}

/// Generation-time parameters of the array.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CorrelatorParams {
    /// Module name prefix.
    pub prefix: String,
    /// Image width, 9 ..= 4096.
    pub width: u32,
    /// Image height, 9 ..= 4096.
    pub height: u32,
    /// M, 1 ..= 64.
    pub cores: u32,
    /// Only FAST corners are candidates (correlator rule 2).
    pub corners_only: bool,
}

impl CorrelatorParams {
    /// Bits of x and y (`bits(W - 1)`, `bits(H - 1)`).
    pub fn widths(&self) -> (u32, u32) {
        (bits_for(self.width - 1), bits_for(self.height - 1))
    }
}

/// Bits to hold the values `0 ..= n`, at least 1.
fn bits_for(n: u32) -> u32 {
    (32 - n.leading_zeros()).max(1)
}

/// One correlator core for a frame with `xw`- and `yw`-bit positions.
pub fn build_core(prefix: &str, xw: u32, yw: u32) -> Result<Design, ElabError> {
    let hamming = hamming::build(prefix)?;
    let mut m = ModuleBuilder::new(&format!("{prefix}_correlator_core"));
    m.set_doc("Correlator core: one reference and ROI, the Hamming distance of every pixel, the best candidate (docs/brief.md, correlator rules 1 to 4).");
    let ce = m.input("ce", Ty::bit());
    let desc = m.input("desc", Ty::u(D));
    let s3_x = m.input("s3_x", Ty::u(xw));
    let s3_y = m.input("s3_y", Ty::u(yw));
    let s4_cand = m.input("s4_candidate", Ty::bit());
    let s4_first = m.input("s4_first", Ty::bit());
    let s4_x = m.input("s4_x", Ty::u(xw));
    let s4_y = m.input("s4_y", Ty::u(yw));
    let s4_desc = m.input("s4_desc", Ty::u(D));
    let load = m.input("load", Ty::bit());
    let cfg_in = m.input("cfg_in", Ty::u(CONFIG_BITS));
    let store = m.input("store", Ty::bit());
    let in_found = m.input("res_in_found", Ty::bit());
    let in_x = m.input("res_in_x", Ty::u(xw));
    let in_y = m.input("res_in_y", Ty::u(yw));
    let in_dist = m.input("res_in_distance", Ty::u(DISTANCE_BITS));
    let in_desc = m.input("res_in_descriptor", Ty::u(D));

    // the configuration, a link of the load chain
    let cfg = m.register("core_config", &cfg_in, Some(&load), Some(0));
    let reference = cfg.bits(0, D);
    let bound = |k: u32| cfg.bits(D + 16 * k, 16);
    let (x0, x1, y0, y1) = (bound(0), bound(1), bound(2), bound(3));
    m.output_val("cfg_out", &cfg);

    // distance (stage 4) and the ROI test (rule 1, stage 3 -> 4)
    let ham = m.instance("u_hamming", &hamming, &[("ce", ce.clone()), ("a", desc), ("b", reference)]);
    let dist = ham.out("distance");
    let in_roi = &(&s3_x.ge(&x0) & &s3_x.le(&x1)) & &(&s3_y.ge(&y0) & &s3_y.le(&y1));
    let in_roi = m.register("in_roi", &in_roi, Some(&ce), Some(0));

    // the best so far (rules 3 and 4); pixel (0, 0) starts a frame afresh
    let found = m.reg("found", Ty::bit(), Some(0));
    let bx = m.reg("best_x", Ty::u(xw), Some(0));
    let by = m.reg("best_y", Ty::u(yw), Some(0));
    let bd = m.reg("best_distance", Ty::u(DISTANCE_BITS), Some(0));
    let bdesc = m.reg("best_descriptor", Ty::u(D), Some(0));
    let held = m.name("held", &(&found.q() & &!s4_first));
    let better = &!held.clone() | &dist.lt(&bd.q());
    let take = m.name("take", &(&(&s4_cand & &in_roi) & &better));
    m.set_next(&found, &mux(&store, &in_found, &(&take | &held)));
    m.set_next(&bx, &mux(&store, &in_x, &mux(&take, &s4_x, &bx.q())));
    m.set_next(&by, &mux(&store, &in_y, &mux(&take, &s4_y, &by.q())));
    m.set_next(&bd, &mux(&store, &in_dist, &mux(&take, &dist, &bd.q())));
    m.set_next(&bdesc, &mux(&store, &in_desc, &mux(&take, &s4_desc, &bdesc.q())));
    for r in [&found, &bx, &by, &bd, &bdesc] {
        m.set_enable(r, &(&ce | &store));
    }
    m.output_val("res_found", &found.q());
    m.output_val("res_x", &bx.q());
    m.output_val("res_y", &by.q());
    m.output_val("res_distance", &bd.q());
    m.output_val("res_descriptor", &bdesc.q());
    m.finish()
}

/// The array `<prefix>_correlator` with its register map and sequencer.
///
/// Inputs from the detector (unregistered, at the detector's result stage):
/// `ce`, `valid`, `first`, `described`, `corner`, `descriptor`. From the
/// top: `sof_waiting` (a start-of-frame beat waits at the pixel input),
/// `sof_accepted` (it was accepted), `det_open`, `det_discarding` (the
/// detector's frame state) and the host port. Out: `sof_allowed` (the
/// cores hold the frame's configuration: the start-of-frame beat may be
/// accepted), the `match_*` beat of the stream `m_axis_matches`, the host
/// port's `host_rdata`, `result_available`, `busy`.
pub fn build(p: &CorrelatorParams) -> Result<Design, ElabError> {
    let (xw, yw) = p.widths();
    let core = build_core(&p.prefix, xw, yw)?;
    let mcores = p.cores;
    let mut m = ModuleBuilder::new(&format!("{}_correlator", p.prefix));
    m.set_doc(&format!(
        "Correlator array: {mcores} cores on one pixel stream, the register map shared with the host, the frame sequencer (docs/brief.md)."
    ));
    if !(1..=rm::MAX_CORES).contains(&mcores) || p.width < 9 || p.height < 9 {
        m.error(format!("{mcores} cores (1..=64) or image {}x{} (at least 9x9)", p.width, p.height));
    }
    let ce = m.input("ce", Ty::bit());
    let valid_in = m.input("valid", Ty::bit());
    let first_in = m.input("first", Ty::bit());
    let described_in = m.input("described", Ty::bit());
    let corner_in = m.input("corner", Ty::bit());
    let desc_in = m.input("descriptor", Ty::u(D));
    let sof_waiting = m.input("sof_waiting", Ty::bit());
    let sof_accepted = m.input("sof_accepted", Ty::bit());
    let det_open = m.input("det_open", Ty::bit());
    let det_discarding = m.input("det_discarding", Ty::bit());
    let host_en = m.input("host_en", Ty::bit());
    let host_we = m.input("host_we", Ty::bit());
    let host_addr = m.input("host_addr", Ty::u(rm::ADDR_BITS));
    let host_wdata = m.input("host_wdata", Ty::u(32));

    // ---- stage 0: the input registers and the position counters
    let valid = m.register("valid_r", &valid_in, Some(&ce), Some(0));
    let first = m.register("first_r", &first_in, Some(&ce), None);
    let described = m.register("described_r", &described_in, Some(&ce), None);
    let corner = p.corners_only.then(|| m.register("corner_r", &corner_in, Some(&ce), None));
    if !p.corners_only {
        m.unread(&corner_in);
    }
    let desc = m.register("descriptor_r", &desc_in, Some(&ce), None);
    let step = m.name("step", &(&valid & &ce));
    let x = m.reg("x", Ty::u(xw), Some(0));
    let y = m.reg("y", Ty::u(yw), Some(0));
    let px = m.name("pos_x", &mux(&first, &Val::uint(xw, 0), &x.q()));
    let py = m.name("pos_y", &mux(&first, &Val::uint(yw, 0), &y.q()));
    let x_end = px.equals(&Val::uint(xw, (p.width - 1) as u128));
    let y_end = py.equals(&Val::uint(yw, (p.height - 1) as u128));
    let inc = |v: &Val, bits: u32| (v + Val::uint(1, 1)).quantize(Ty::u(bits), Round::Floor, Overflow::Wrap);
    m.set_next(&x, &mux(&x_end, &Val::uint(xw, 0), &inc(&px, xw)));
    m.set_next(&y, &mux(&x_end, &mux(&y_end, &Val::uint(yw, 0), &inc(&py, yw)), &py));
    m.set_enable(&x, &step);
    m.set_enable(&y, &step);
    let mut cand = &valid & &described;
    if let Some(k) = &corner {
        cand = &cand & k;
    }
    let cand = m.name("candidate", &cand);
    let last = m.name("last_pixel", &(&(&valid & &x_end) & &y_end));

    let mut pipe = Pipe::new("arr", &ce);
    let at0 = |v: &Val| Staged { v: v.clone(), stage: 0 };
    let s3_x = pipe.delay_to(&mut m, "x", &at0(&px), 3);
    let s3_y = pipe.delay_to(&mut m, "y", &at0(&py), 3);
    let s4_x = pipe.delay_to(&mut m, "x", &at0(&px), 4);
    let s4_y = pipe.delay_to(&mut m, "y", &at0(&py), 4);
    let s4_desc = pipe.delay_to(&mut m, "descriptor", &at0(&desc), 4);
    // the valid bits of the pipeline are reset
    let mut s_cand = at0(&cand);
    let mut s_first = at0(&(&valid & &first));
    let mut s_last = at0(&last);
    for k in 1..=4 {
        s_cand = pipe.reg_reset(&mut m, &format!("candidate_s{k}"), &s_cand, 0);
        s_first = pipe.reg_reset(&mut m, &format!("first_s{k}"), &s_first, 0);
    }
    for k in 1..=CORE_LATENCY {
        s_last = pipe.reg_reset(&mut m, &format!("last_s{k}"), &s_last, 0);
    }
    // the frame's last pixel has been taken into the cores' results
    let frame_done = m.name("frame_done", &(&s_last.v & &ce));

    // ---- the register map's block RAM (docs/brief.md): port A the host's,
    // port B the sequencer's; the host writes only configuration words, the
    // sequencer only result words, so the ports never write one word together
    let ram = m.memory_init("regmap", Ty::u(32), &vec![0u128; rm::RAM_WORDS as usize]);
    let pa = m.mem_port(&ram, "host", PortKind::ReadWrite, DomainId(0), 1, ReadMode::ReadFirst);
    let pb = m.mem_port(&ram, "fabric", PortKind::ReadWrite, DomainId(0), 1, ReadMode::ReadFirst);
    let ram_aw = addr_bits(rm::RAM_WORDS);
    let global = host_addr.bit(rm::ADDR_BITS - 1);
    let offset = host_addr.bits(0, 4);
    let config_word = offset.lt(&Val::uint(4, rm::CONFIG_WORDS as u128));
    let host_ram_we = m.name("host_ram_we", &(&(&host_we & &!global.clone()) & &config_word));
    let ram_en = m.name("host_ram_en", &(&host_en & &!global.clone()));
    let ram_q = m.port_read_write(
        &pa,
        "host_ram_rdata",
        &ram_en,
        &host_addr.bits(0, ram_aw),
        WriteAccess { enable: &host_ram_we, data: &host_wdata, strobe: None },
    );

    // ---- the sequencer
    let mut fsm = Fsm::new(&mut m, "seq", &["IDLE", "LOAD", "READY", "RUN", "STORE"], "IDLE");
    let arm = m.reg("arm", Ty::bit(), Some(0));
    let cw = addr_bits(mcores);
    let c = m.reg("seq_core", Ty::u(cw), Some(0));
    let w = m.reg("seq_word", Ty::u(3), Some(0));
    let c_last = m.name("seq_core_last", &c.q().equals(&Val::uint(cw, (mcores - 1) as u128)));
    let w_last_cfg = w.q().equals(&Val::uint(3, (rm::CONFIG_WORDS - 1) as u128));
    let w_last_res = w.q().equals(&Val::uint(3, (rm::RESULT_WORDS - 1) as u128));
    let (is_idle, is_load, is_ready, is_run, is_store) =
        (fsm.is("IDLE"), fsm.is("LOAD"), fsm.is("READY"), fsm.is("RUN"), fsm.is("STORE"));

    // load: one read per cycle, words (core, 0..5); each arrives a cycle later
    let reading = m.reg("load_reading", Ty::bit(), Some(0));
    let issue = m.name("load_issue", &(&is_load & &reading.q()));
    let issue_last = m.name("load_issue_last", &(&(&issue & &w_last_cfg) & &c_last));
    let arrived_last_word = m.register("load_shift", &(&issue & &w_last_cfg), None, Some(0));
    let arrived_last = m.register("load_done", &issue_last, None, Some(0));
    // store: one result word per advancing cycle, words (core, 8..13)
    let storing = m.name("storing", &(&is_store & &ce));
    let store_shift = m.name("store_shift", &(&storing & &w_last_res));
    let store_end = m.name("store_end", &(&store_shift & &c_last));
    let word_addr = |hi: u128| concat(&[c.q().extend(Ty::u(ram_aw - 4)), Val::uint(1, hi), w.q()]);
    let b_addr = mux(&is_store, &word_addr(1), &word_addr(0));
    let b_en = m.name("fabric_ram_en", &(&issue | &storing));
    let store_wdata = m.wire("store_wdata", Ty::u(32));
    let port_b_q = m.port_read_write(
        &pb,
        "fabric_ram_rdata",
        &b_en,
        &b_addr,
        WriteAccess { enable: &storing, data: &store_wdata.v(), strobe: None },
    );
    // the words of a core shift into the staging register, word 0 ending
    // lowest; the arriving sixth completes the configuration
    let staging = m.reg("load_staging", Ty::u(CONFIG_BITS), Some(0));
    let staged = m.name("load_staged", &concat(&[port_b_q.clone(), staging.q().bits(32, CONFIG_BITS - 32)]));
    let arrived = m.register("load_arrived", &issue, None, Some(0));
    m.set_next(&staging, &staged);
    m.set_enable(&staging, &arrived);

    // the cores, from M - 1 (the load chain's input) down to 0 (the result
    // chain's head)
    let fields: [(&str, u32); 5] = [("found", 1), ("x", xw), ("y", yw), ("distance", DISTANCE_BITS), ("descriptor", D)];
    let mut prev: Option<slamhdl_hdl::Inst> = None;
    for k in (0..mcores).rev() {
        let (cfg_in, res_in): (Val, Vec<Val>) = match &prev {
            None => (staged.clone(), fields.iter().map(|&(_, wd)| Val::uint(wd, 0)).collect()),
            Some(nx) => (nx.out("cfg_out"), fields.iter().map(|&(n, _)| nx.out(&format!("res_{n}"))).collect()),
        };
        let inst = m.instance(
            &format!("u_core{k}"),
            &core,
            &[
                ("ce", ce.clone()),
                ("desc", desc.clone()),
                ("s3_x", s3_x.v.clone()),
                ("s3_y", s3_y.v.clone()),
                ("s4_candidate", s_cand.v.clone()),
                ("s4_first", s_first.v.clone()),
                ("s4_x", s4_x.v.clone()),
                ("s4_y", s4_y.v.clone()),
                ("s4_desc", s4_desc.v.clone()),
                ("load", arrived_last_word.clone()),
                ("cfg_in", cfg_in),
                ("store", store_shift.clone()),
                ("res_in_found", res_in[0].clone()),
                ("res_in_x", res_in[1].clone()),
                ("res_in_y", res_in[2].clone()),
                ("res_in_distance", res_in[3].clone()),
                ("res_in_descriptor", res_in[4].clone()),
            ],
        );
        prev = Some(inst);
    }
    let head = prev.expect("at least one core");
    m.unread(&head.out("cfg_out"));
    let hf = head.out("res_found");
    let hx = head.out("res_x");
    let hy = head.out("res_y");
    let hd = head.out("res_distance");
    let hdesc = head.out("res_descriptor");
    // the result words (docs/brief.md), 0 when not found
    let z = |v: &Val| mux(&hf, v, &Val::uint(v.width(), 0));
    let xy = concat(&[z(&hy).extend(Ty::u(16)), z(&hx).extend(Ty::u(16))]);
    let status = concat(&[hf.clone(), Val::uint(23, 0), z(&hd)]);
    let mut word = status;
    for k in (0..5u32).rev() {
        let v = if k == 4 { xy.clone() } else { z(&hdesc).bits(32 * k, 32) };
        word = mux(&w.q().equals(&Val::uint(3, k as u128)), &v, &word);
    }
    m.assign(&store_wdata, &word);
    // the beat of m_axis_matches: one per core, with its first word
    let beat = m.name("match_beat", &(&storing & &w.q().is_zero()));
    m.output_val("match_valid", &beat);
    m.output_val("match_core", &c.q().extend(Ty::u(bits_for(rm::MAX_CORES - 1))));
    m.output_val("match_found", &hf);
    m.output_val("match_x", &z(&hx));
    m.output_val("match_y", &z(&hy));
    m.output_val("match_distance", &z(&hd));
    m.output_val("match_descriptor", &z(&hdesc));
    m.output_val("match_first", &c.q().is_zero());
    m.output_val("match_last", &c_last);

    // transitions
    let abort = m.name("frame_abort", &(&sof_waiting & &(&det_open | &det_discarding)));
    fsm.transition(&mut m, "IDLE", &(&arm.q() & &sof_waiting), "LOAD");
    fsm.transition(&mut m, "LOAD", &arrived_last, "READY");
    fsm.transition(&mut m, "READY", &sof_accepted, "RUN");
    fsm.transition(&mut m, "RUN", &frame_done, "STORE");
    fsm.transition(&mut m, "RUN", &abort, "IDLE");
    fsm.transition(&mut m, "STORE", &store_end, "IDLE");
    let start_load = &is_idle & &(&arm.q() & &sof_waiting);
    let start_store = &is_run & &frame_done;
    fsm.finish(&mut m);
    // the counters: reset at a load's or a store's start, else stepped
    let restart = m.name("seq_restart", &(&start_load | &start_store));
    let stepping = &issue | &storing;
    let w_wrap = mux(&is_store, &w_last_res, &w_last_cfg);
    let inc = |v: &Val, bits: u32| (v + Val::uint(1, 1)).quantize(Ty::u(bits), Round::Floor, Overflow::Wrap);
    m.set_next(&w, &mux(&restart, &Val::uint(3, 0), &mux(&w_wrap, &Val::uint(3, 0), &inc(&w.q(), 3))));
    m.set_next(&c, &mux(&restart, &Val::uint(cw, 0), &mux(&w_wrap, &inc(&c.q(), cw), &c.q())));
    m.set_enable(&w, &(&restart | &stepping));
    m.set_enable(&c, &(&restart | &stepping));
    m.set_next(&reading, &mux(&start_load, &Val::bool(true), &mux(&issue_last, &Val::bool(false), &reading.q())));

    // ---- the global registers
    let gaddr = host_addr.bits(0, 3);
    let gwrite = |a: u32| &(&(&host_en & &host_we) & &global) & &gaddr.equals(&Val::uint(3, (a - rm::ID) as u128));
    let write_control = m.name("write_control", &gwrite(rm::CONTROL));
    let clear_result = m.name("clear_result", &(&gwrite(rm::STATUS) & &host_wdata.bit(0)));
    m.set_next(&arm, &mux(&write_control, &host_wdata.bit(0), &arm.q()));
    let result_available = m.reg("result_ready", Ty::bit(), Some(0));
    m.set_next(
        &result_available,
        &mux(&store_end, &Val::bool(true), &mux(&(&start_store | &clear_result), &Val::bool(false), &result_available.q())),
    );
    let frames = m.reg("frames", Ty::u(32), Some(0));
    m.set_next(&frames, &inc(&frames.q(), 32));
    m.set_enable(&frames, &store_end);
    let busy = m.name("seq_busy", &!is_idle.clone());
    let _ = (&is_ready, &is_run);
    let gval = |a: u32| -> Val {
        match a {
            rm::ID => Val::uint(32, rm::ID_VALUE as u128),
            rm::STATUS => concat(&[Val::uint(30, 0), busy.clone(), result_available.q()]),
            rm::CONTROL => arm.q().extend(Ty::u(32)),
            rm::CORES => Val::uint(32, mcores as u128),
            rm::FRAMES => frames.q(),
            rm::SIZE => Val::uint(32, (p.height as u128) << 16 | p.width as u128),
            _ => Val::uint(32, 0),
        }
    };
    let mut g = Val::uint(32, 0);
    for a in (rm::ID..rm::ID + 8).rev() {
        g = mux(&gaddr.equals(&Val::uint(3, (a - rm::ID) as u128)), &gval(a), &g);
    }
    let global_q = m.register("global_rdata", &g, Some(&host_en), Some(0));
    let global_sel = m.register("global_selected", &global, Some(&host_en), Some(0));
    m.output_val("host_rdata", &mux(&global_sel, &global_q, &ram_q));
    m.output_val("sof_allowed", &is_ready);
    m.output_val("result_available", &result_available.q());
    m.output_val("busy", &busy);
    m.finish()
}
