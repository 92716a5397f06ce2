//! Eventor's top (loader, Buf_H/E/P/I, CP and PP controllers, PE_Z0, the
//! PE_Zi array, the vote queue) on the stream bench of the three engines,
//! every vote beat and every counter against the golden model
//! (`slamhdl_verify::eventor_top`): random packets, directed ones (no
//! events, every plane skipped, every event behind the camera, cut short in
//! `H'`, in the `phi` table and among the events, longer than the buffer),
//! with random idle on the packet stream and back-pressure on the votes;
//! the cycle registers against the controllers' documented formulas.

use rand::SeedableRng;
use slamhdl_cores::eventor::interface::{header_beats, EventorParams};
use slamhdl_cosim::dslsim::RunOptions;
use slamhdl_verify::control_bench::{bench_three_engines, bench_two_engines};
use slamhdl_verify::eventor_top::{design, edge_params, params, random_packet, tb, vectors, Expected, TestPacket};


/// Random packets plus the directed ones.
fn packets(p: &EventorParams, seed: u64, n_random: usize) -> Vec<TestPacket> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let ps = p.packet_size as usize;
    let mut v: Vec<TestPacket> = (0..n_random).map(|i| random_packet(&mut rng, p, (i * 7 + 1) % (ps + 1))).collect();
    let header = header_beats(p.dsi.dim_z) as usize;
    let base = random_packet(&mut rng, p, ps.min(9));
    v.push(TestPacket { events: vec![], ..base.clone() });
    v.push(TestPacket { phi: vec![None; p.dsi.dim_z as usize], ..base.clone() });
    let mut behind = base.clone();
    behind.h[8] = -behind.h[8].abs();
    behind.h[6] = 0;
    behind.h[7] = 0;
    v.push(behind);
    v.push(TestPacket { cut: Some(4), ..base.clone() });
    v.push(TestPacket { cut: Some(header - 2), ..base.clone() });
    v.push(TestPacket { cut: Some(header + 2), ..base.clone() });
    v.push(TestPacket { cut: Some(header), ..base.clone() });
    v.push(base.clone());
    let mut long = random_packet(&mut rng, p, ps + 3);
    long.events[ps - 1] = (0x7fff, 0x7fff);
    v.push(long);
    v
}

/// The per-packet cycle registers sampled by the script (steps 7, 8, 9 of
/// each packet's ten, after the seven first steps) against the controllers' formulas, and the packet
/// intervals: never below the PP's cycles (the CP hides under the PP).
fn check_cycles(p: &EventorParams, exp: &[Expected], samples: &[(usize, slamhdl_cosim::Word)]) {
    assert_eq!(samples.len(), 3 * exp.len());
    for (i, e) in exp.iter().enumerate() {
        let s = |k: usize| {
            let (step, w) = &samples[3 * i + k];
            assert_eq!(*step, 7 + 10 * i + 7 + k);
            w.to_u128().expect("a 32-bit value") as u64
        };
        assert_eq!(s(0), e.cp_cycles(), "packet {i}: CP cycles");
        assert_eq!(s(1), e.pp_cycles(p), "packet {i}: PP cycles");
        assert!(s(2) >= e.pp_cycles(p), "packet {i}: {} cycles", s(2));
    }
}

#[test]
fn small_dsi_three_engines_with_stalls() {
    let p = params(37, 5, 7, 16, 3);
    let td = design(&p);
    let spec = tb(&td);
    let (mut v, exp) = vectors(&p, &packets(&p, 1, 12));
    v.control.steps.push(slamhdl_cosim::control::Step::expect("overflow", 1));
    let votes: u64 = exp.iter().map(|e| e.votes).sum();
    assert!(votes > 200, "the random packets vote: {votes}");
    for (seed, idle, stall) in [(1, 0.0, 0.0), (2, 0.3, 0.5)] {
        let o = RunOptions { seed, idle, stall, max_cycles: 2_000_000, ..RunOptions::default() };
        let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &o);
        assert!(sim.0.is_pass(), "{seed}: DSL simulator: {}", sim.0);
        assert!(ver.0.is_pass(), "{seed}: Verilator: {}", ver.0);
        assert!(ica.0.is_pass(), "{seed}: Icarus: {}", ica.0);
        assert_eq!(sim.1.control, ver.1.control, "{seed}: samples");
        assert_eq!(ica.1.control, ver.1.control, "{seed}: samples");
        if idle == 0.0 && stall == 0.0 {
            check_cycles(&p, &exp, &ver.1.control);
        }
    }
}

/// The edge parameters (`edge_params`): one voxel and K = 1, K = 32 over
/// two skip-mask words, a 256 x 256 plane; random and directed packets
/// (their sizes wrap at the buffer's depth, so some overflow).
#[test]
fn edge_parameters_three_engines() {
    for p in edge_params() {
        let td = design(&p);
        let spec = tb(&td);
        let n_random = if p.dsi.dim_x * p.dsi.dim_y < 100 { 40 } else { 6 };
        let (v, exp) = vectors(&p, &packets(&p, u64::from(p.pe_count), n_random));
        let votes: u64 = exp.iter().map(|e| e.votes).sum();
        assert!(votes > 0, "{p:?}: no vote");
        for (seed, idle, stall) in [(5, 0.0, 0.0), (6, 0.4, 0.4)] {
            let o = RunOptions { seed, idle, stall, max_cycles: 1_000_000, ..RunOptions::default() };
            let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &o);
            assert!(sim.0.is_pass(), "{p:?} {seed}: DSL simulator: {}", sim.0);
            assert!(ver.0.is_pass(), "{p:?} {seed}: Verilator: {}", ver.0);
            assert!(ica.0.is_pass(), "{p:?} {seed}: Icarus: {}", ica.0);
            assert_eq!(sim.1.control, ver.1.control);
            assert_eq!(ica.1.control, ver.1.control);
            if idle == 0.0 && stall == 0.0 {
                check_cycles(&p, &exp, &ver.1.control);
            }
        }
    }
}

/// The shipped DSI (240 x 180 x 100, packets of 1024) with K = 8 and
/// K = 20: a full packet, a shorter one, one without events and one cut
/// short, every vote beat and counter against the golden model.
#[test]
fn davis_dsi_k8_and_k20() {
    // K = 8 on three engines without stalls (and its cycle counts); K = 20
    // on the DSL simulator and Verilator with stalls (Icarus takes minutes
    // on a full-size top; the shipped scenes run the whole accelerator in
    // slamhdl-engines' tests)
    for (k, icarus, seed, idle, stall) in [(8, true, 3, 0.0, 0.0), (20, false, 4, 0.2, 0.3)] {
        let p = params(240, 180, 100, 1024, k);
        let td = design(&p);
        let spec = tb(&td);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(k.into());
        let full = random_packet(&mut rng, &p, 1024);
        let header = header_beats(p.dsi.dim_z) as usize;
        let pk = vec![
            full.clone(),
            random_packet(&mut rng, &p, 300),
            TestPacket { events: vec![], ..full.clone() },
            TestPacket { cut: Some(header - 7), ..full.clone() },
            random_packet(&mut rng, &p, 77),
        ];
        let (v, exp) = vectors(&p, &pk);
        assert!(exp[0].votes > 10_000, "{} votes", exp[0].votes);
        {
            let o = RunOptions { seed, idle, stall, max_cycles: 5_000_000, ..RunOptions::default() };
            let (sim, ver) = if icarus {
                let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &o);
                assert!(ica.0.is_pass(), "K={k} {seed}: Icarus: {}", ica.0);
                assert_eq!(ica.1.control, ver.1.control, "K={k} {seed}: samples");
                (sim, ver)
            } else {
                let [sim, ver] = bench_two_engines(&td, &spec, &v, &o);
                (sim, ver)
            };
            assert!(sim.0.is_pass(), "K={k} {seed}: DSL simulator: {}", sim.0);
            assert!(ver.0.is_pass(), "K={k} {seed}: Verilator: {}", ver.0);
            assert_eq!(sim.1.control, ver.1.control, "K={k} {seed}: samples");
            if idle == 0.0 && stall == 0.0 {
                check_cycles(&p, &exp, &ver.1.control);
            }
        }
    }
}

/// The parameters of a shipped config.
fn shipped(name: &str) -> EventorParams {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs").join(name);
    let c = slamhdl_config::parse_hardware_file(&path).unwrap_or_else(|e| panic!("{e}"));
    slamhdl_gen::eventor_params(&c).unwrap_or_else(|e| panic!("{e}")).expect("an eventor config")
}

/// Yosys `synth_xilinx` of a shipped config's whole accelerator (the top
/// with its vote execute unit and memory ports) against a budget
/// `(LUT, FF, RAMB36 equivalents, DSP48E1)`; the DSP count is the products'
/// 12 + 4 K, no latch.
fn fits(config: &str, budget: (u64, u64, f64, u64)) {
    let p = shipped(config);
    let td = slamhdl_verify::eventor_pe_zi::test_design(slamhdl_cores::eventor::top::build(&p).unwrap_or_else(|e| panic!("{e}")));
    let r = slamhdl_verify::dsl::yosys(&td);
    let bram = r.ramb36e1 as f64 + r.ramb18e1 as f64 / 2.0;
    eprintln!("{config}: {} LUT, {} FF, {} DSP48E1, {} RAMB36 + {} RAMB18", r.lut_total, r.ff, r.dsp48e1, r.ramb36e1, r.ramb18e1);
    assert!(r.lut_total as u64 <= budget.0, "{config}: {} LUTs", r.lut_total);
    assert!(r.ff as u64 <= budget.1, "{config}: {} FFs", r.ff);
    assert!(bram <= budget.2, "{config}: {} RAMB36 + {} RAMB18", r.ramb36e1, r.ramb18e1);
    assert!(r.dsp48e1 as u64 <= budget.3, "{config}: {} DSP48E1", r.dsp48e1);
    assert_eq!(r.dsp48e1, slamhdl_cores::eventor::top::info(&p).dsp48e1, "{config}");
    assert_eq!(r.latches, 0, "{config}");
}

/// The default config (K = 8) within the paper's whole accelerator
/// (Eventor, Table "Resource Utilization": 17,538 LUT, 22,830 FF, 64 KB of
/// block RAM = 16 of the device's 140 RAMB36) and the device's 220 DSP48E1.
#[test]
fn default_config_fits_the_papers_budget() {
    fits("eventor_davis.toml", (17_538, 22_830, 16.0, 220));
}

/// The fast config within half the Zynq-7020 (53,200 LUT, 106,400 FF, 140
/// RAMB36, 220 DSP48E1). Ignored in the suite (Yosys takes minutes on it;
/// the suite keeps the default config's): `scripts/eventor-rate` runs it.
#[test]
#[ignore = "minutes of Yosys; scripts/eventor-rate runs it"]
fn fast_config_fits_half_the_device() {
    fits("eventor_davis_fast.toml", (26_600, 53_200, 70.0, 110));
}
