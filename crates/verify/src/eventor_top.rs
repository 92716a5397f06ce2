//! Eventor's top (`slamhdl_cores::eventor::top`) against the golden model:
//! packets (random, directed, cut short, too long) as the beats of the
//! packet stream, and the vote stream the interface's doc
//! (`slamhdl_cores::eventor::interface`) says must come out, computed with
//! `slamhdl_emvs::quantized::{canonical, voxel}` and the DSI's C-order index
//! (`slamhdl_emvs::dsi::DsiShape::index`): per packet, per group of K planes,
//! per kept point a beat with the lanes that vote, then one end beat. The
//! counters after each `done` are checked by the control script.

use crate::eventor_pe_zi::test_design;
use rand::Rng;
use slamhdl_cores::eventor::interface::{packet_beats, EventorParams, VOTES_CONTROL_INPUTS, VOTES_CONTROL_OUTPUTS, VOTE_VALID_BIT};
use slamhdl_cores::eventor::top;
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::{Beat, StreamVectors, TbSpec, Word};
use slamhdl_emvs::dsi::DsiShape;
use slamhdl_emvs::quantized::{canonical, voxel, Drop};

use crate::dsl::TestDesign;

/// One packet as the test sends it.
#[derive(Clone, Debug)]
pub struct TestPacket {
    /// `H'` raw.
    pub h: [i32; 9],
    /// `phi` per plane, `None` = skipped.
    pub phi: Vec<Option<[i32; 3]>>,
    /// Events, raw `sQ9.7`.
    pub events: Vec<(i16, i16)>,
    /// Send only the first `n` beats, `tlast` on the last of them (a
    /// framing error when it falls before the last `phi_by` beat).
    pub cut: Option<usize>,
}

/// The top as a test design.
pub fn design(p: &EventorParams) -> TestDesign {
    test_design(top::build_votes(p).unwrap_or_else(|e| panic!("{e}")))
}

/// Its bench description: `start` and the counters on the control script.
pub fn tb(td: &TestDesign) -> TbSpec {
    let names: Vec<&str> = VOTES_CONTROL_INPUTS.iter().chain(VOTES_CONTROL_OUTPUTS.iter()).map(|c| c.0).collect();
    slamhdl_gen::tb_spec(td.design.top()).with_control(&names).expect("the control ports exist")
}

/// A random packet whose events mostly land in the DSI.
pub fn random_packet(rng: &mut impl Rng, p: &EventorParams, n_events: usize) -> TestPacket {
    let f = |v: f64| (v * (1u64 << 21) as f64).round() as i32;
    let (dx, dy) = (f64::from(p.dsi.dim_x), f64::from(p.dsi.dim_y));
    let s: f64 = rng.gen_range(0.7..1.3);
    let h = [
        f(s * rng.gen_range(0.9..1.1)),
        f(rng.gen_range(-0.05..0.05)),
        f(rng.gen_range(-0.1 * dx..0.1 * dx)),
        f(rng.gen_range(-0.05..0.05)),
        f(s * rng.gen_range(0.9..1.1)),
        f(rng.gen_range(-0.1 * dy..0.1 * dy)),
        f(rng.gen_range(-0.002..0.002)),
        f(rng.gen_range(-0.002..0.002)),
        f(rng.gen_range(0.8..1.2)),
    ];
    let phi = (0..p.dsi.dim_z)
        .map(|_| {
            (rng.gen_range(0..10) != 0).then(|| {
                let a = rng.gen_range(0.5..1.2);
                [f(a), f(rng.gen_range(-0.1 * dx..0.3 * dx)), f(rng.gen_range(-0.1 * dy..0.3 * dy))]
            })
        })
        .collect();
    let events = (0..n_events)
        .map(|_| {
            let x = rng.gen_range(-0.1 * dx..1.1 * dx) * 128.0;
            let y = rng.gen_range(-0.1 * dy..1.1 * dy) * 128.0;
            (x.clamp(-32768.0, 32767.0) as i16, y.clamp(-32768.0, 32767.0) as i16)
        })
        .collect();
    TestPacket { h, phi, events, cut: None }
}

/// The beats of a packet (cut short if asked).
pub fn beats(p: &EventorParams, t: &TestPacket) -> Vec<Beat> {
    let mut b = packet_beats(&t.h, &t.phi, p.dsi.dim_z, &t.events);
    if let Some(n) = t.cut {
        b.truncate(n);
        if let Some(l) = b.last_mut() {
            l.1 = true;
        }
    }
    b.into_iter().map(|(w, l)| Beat::new(u128::from(w)).with_tlast(l)).collect()
}

/// What the golden model says of one packet: the expected vote beats (end
/// beat included) and the counts.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Expected {
    /// Beats of the vote stream, each lane as a 32-bit word.
    pub beats: Vec<Vec<u32>>,
    /// Events with `w' <= 0`.
    pub nonpositive_w: u64,
    /// Events with `X0` or `Y0` outside `sQ9.7`.
    pub canonical_out_of_range: u64,
    /// Votes.
    pub votes: u64,
    /// Whether the packet is a framing error.
    pub framing_error: bool,
    /// Items of the packet in Buf_E: its events (at most `packet_size`),
    /// or 1 (the no-event item).
    pub buf_e_items: u64,
    /// Items of the packet in Buf_I: its kept points, plus the no-point
    /// item when its last Buf_E item gives no point.
    pub buf_i_items: u64,
}

impl Expected {
    /// The CP's cycles (`slamhdl_cores::eventor::cp`): `len + LATENCY + 3`.
    pub fn cp_cycles(&self) -> u64 {
        self.buf_e_items + u64::from(slamhdl_cores::eventor::pe_z0::LATENCY) + 3
    }
    /// The PP's cycles with the output always ready
    /// (`slamhdl_cores::eventor::pp`): `1 + G (K + len) + 1`.
    pub fn pp_cycles(&self, p: &EventorParams) -> u64 {
        2 + u64::from(p.groups()) * (u64::from(p.pe_count) + self.buf_i_items)
    }
}

/// The golden vote stream of one packet (see the [module doc](self)).
pub fn expected(p: &EventorParams, t: &TestPacket) -> Expected {
    let k_n = p.pe_count as usize;
    let shape = DsiShape { dim_x: p.dsi.dim_x as usize, dim_y: p.dsi.dim_y as usize, dim_z: p.dsi.dim_z as usize };
    let header = slamhdl_cores::eventor::interface::header_beats(p.dsi.dim_z) as usize;
    let mut e = Expected::default();
    let end = vec![0u32; k_n];
    let events: &[(i16, i16)] = match t.cut {
        Some(n) if n < header => {
            e.framing_error = true;
            e.beats.push(end);
            (e.buf_e_items, e.buf_i_items) = (1, 1);
            return e;
        }
        Some(n) => &t.events[..(n - header).min(t.events.len())],
        None => &t.events,
    };
    let events = &events[..events.len().min(p.packet_size as usize)];
    let mut points = vec![];
    let mut last_kept = false;
    for &(x, y) in events {
        let r = canonical(&t.h, x, y);
        last_kept = r.is_ok();
        match r {
            Ok(pt) => points.push(pt),
            Err(Drop::NonPositiveW) => e.nonpositive_w += 1,
            Err(Drop::CanonicalOutOfRange) => e.canonical_out_of_range += 1,
        }
    }
    e.buf_e_items = events.len().max(1) as u64;
    e.buf_i_items = points.len() as u64 + u64::from(!last_kept);
    for g in 0..p.groups() as usize {
        for &(x0, y0) in &points {
            let mut lanes = vec![0u32; k_n];
            for (k, lane) in lanes.iter_mut().enumerate() {
                let z = g * k_n + k;
                if z >= shape.dim_z {
                    continue;
                }
                if let Some(Some(phi)) = t.phi.get(z) {
                    if let Some((vx, vy)) = voxel(phi, x0, y0, shape.dim_x, shape.dim_y) {
                        *lane = 1 << VOTE_VALID_BIT | shape.index(vx.into(), vy.into(), z) as u32;
                        e.votes += 1;
                    }
                }
            }
            if lanes.iter().any(|&l| l != 0) {
                e.beats.push(lanes);
            }
        }
    }
    e.beats.push(end);
    e
}

/// A beat of lanes as a vote-stream beat.
pub fn vote_beat(lanes: &[u32], last: bool) -> Beat {
    let limbs: Vec<u64> = lanes.chunks(2).map(|c| u64::from(c[0]) | c.get(1).map_or(0, |&h| u64::from(h) << 32)).collect();
    Beat::from_word(Word::from_limbs(&limbs)).with_tlast(last)
}

/// The vectors of a run of `packets`: the input beats, the expected vote
/// stream, and the control script (`busy` 0 before `start` and 1 once the
/// first beat is in, after each `done` the running counters and the
/// per-packet cycle registers sampled, `busy` 0 at the end).
pub fn vectors(p: &EventorParams, packets: &[TestPacket]) -> (StreamVectors, Vec<Expected>) {
    let mut ins = vec![];
    let mut outs = vec![];
    let mut exp = vec![];
    let mut steps = vec![
        Step::expect("busy", 0),
        Step::set("start", 1),
        Step::wait(1),
        Step::set("start", 0),
        Step::in_beats("s_axis_packets", 1),
        Step::wait(1),
        Step::expect("busy", 1),
    ];
    let (mut npw, mut oor, mut votes, mut fe) = (0u64, 0u64, 0u64, 0u64);
    let timeout = u64::from(p.groups()) * (u64::from(p.packet_size) + u64::from(p.pe_count) + 40) * 20 + 10_000;
    for (i, t) in packets.iter().enumerate() {
        ins.extend(beats(p, t));
        let e = expected(p, t);
        let n = e.beats.len();
        for (j, b) in e.beats.iter().enumerate() {
            outs.push(vote_beat(b, j + 1 == n));
        }
        npw += e.nonpositive_w;
        oor += e.canonical_out_of_range;
        votes += e.votes;
        fe += u64::from(e.framing_error);
        steps.extend([
            Step::until("done", 1, timeout),
            Step::wait(1),
            Step::expect("packets_done", i as u128 + 1),
            Step::expect("nonpositive_w", npw.into()),
            Step::expect("canonical_out_of_range", oor.into()),
            Step::expect("votes", votes.into()),
            Step::expect("framing_errors", fe.into()),
            Step::sample("last_cp_cycles"),
            Step::sample("last_pp_cycles"),
            Step::sample("last_packet_cycles"),
        ]);
        exp.push(e);
    }
    // everything released once the last end beat has left
    steps.push(Step::expect("busy", 0));
    let v = StreamVectors { inputs: vec![ins], expected: vec![outs], control: ControlScript::new(steps), ..Default::default() };
    (v, exp)
}

/// Parameters of a test top.
pub fn params(dim_x: u32, dim_y: u32, dim_z: u32, packet_size: u32, pe_count: u32) -> EventorParams {
    EventorParams {
        prefix: "t".into(),
        dsi: slamhdl_cores::eventor::pe_zi::PeZiParams { dim_x, dim_y, dim_z },
        packet_size,
        pe_count,
        vote: slamhdl_cores::eventor::interface::VoteParams::default(),
    }
}

/// The edge parameters the tests run: one voxel, one plane and K = 1 with
/// packets of one event; 33 planes (two skip-mask words) with K = 32 (the
/// largest, 1024-bit vote beats, one full group and one of a single plane);
/// a 256 x 256 plane pair with K = 2.
pub fn edge_params() -> Vec<EventorParams> {
    vec![params(1, 1, 1, 1, 1), params(5, 3, 33, 4, 32), params(256, 256, 2, 8, 2)]
}

/// The designs that `rtl_lint` checks: the vote-stream top at the edge
/// parameters, and the whole accelerator at the edge parameters with 1 to 4
/// ports, every brick shape and the smallest and largest caches.
pub fn all_designs() -> Vec<TestDesign> {
    use slamhdl_cores::eventor::interface::{ClearMode, VoteParams};
    let mut v: Vec<TestDesign> = edge_params().iter().map(design).collect();
    v.push(design(&params(37, 5, 7, 16, 3)));
    let votes = [
        VoteParams { mem_ports: 1, cache_lines: 64, brick: [1, 1, 16], clear: ClearMode::Map },
        VoteParams { mem_ports: 2, cache_lines: 16384, brick: [16, 1, 1], clear: ClearMode::Full },
        VoteParams { mem_ports: 3, cache_lines: 128, brick: [2, 2, 4], clear: ClearMode::Full },
        VoteParams { mem_ports: 4, cache_lines: 256, brick: [4, 4, 1], clear: ClearMode::Map },
    ];
    for (i, (p, vote)) in edge_params().into_iter().chain([params(37, 5, 7, 16, 3)]).zip(votes).enumerate() {
        let p = EventorParams { prefix: format!("full{i}"), vote, ..p };
        v.push(test_design(top::build(&p).unwrap_or_else(|e| panic!("{e}"))));
    }
    v
}
