//! The FAST top (per-pixel corners and tiles) on Icarus Verilog, a
//! four-state simulator that starts every register and memory word as X:
//! small random images, several frames with run-time thresholds, framing
//! errors, random idle cycles and back-pressure must PASS, which shows that
//! no compared bit depends on uninitialised state.  Icarus runs the
//! Verilator harness's random schedule, so its result lines must also be
//! the Verilator engine's, and stall-free frames take `W*H - 1 + L` cycles
//! from the first input to the last output beat on both.  With the DSL
//! simulator, all three engines run the one bench schedule: the same frame,
//! seed and probabilities give the same beats and the same cycle counts.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_config::HardwareConfig;
use slamhdl_cosim::icarus::{self, IcarusResult, IcarusRun};
use slamhdl_cosim::{
    build, dslsim, test_cache_root, run_stream, BenchOptions, CaptureVectors, Harness, StreamOutcome, StreamRun,
    StreamVectors,
};
use slamhdl_golden::fast_stream::{frame_beats, InBeat};
use slamhdl_golden::pgm::read_pgm;
use slamhdl_golden::pgm::GrayImage;
use slamhdl_verify::{fast_config, fast_config_tiles, fast_vectors, root, scratch};
use std::path::PathBuf;
use std::time::Instant;

struct Dut {
    g: slamhdl_gen::Generated,
    files: Vec<PathBuf>,
}

fn dut(cfg: &HardwareConfig) -> Dut {
    let g = slamhdl_gen::generate(cfg).unwrap_or_else(|e| panic!("{e}"));
    let dir = scratch(&format!("icarus_rtl_{}", cfg.name));
    let mut files = vec![];
    for (rel, bytes) in &g.rtl {
        if rel.ends_with(".v") {
            let p = dir.join(rel);
            std::fs::write(&p, bytes).unwrap();
            files.push(p);
        }
    }
    // the order of filelist.f: submodules first
    files.sort_by_key(|p| g.rtl_set.files.iter().position(|f| p.ends_with(f)));
    Dut { g, files }
}

/// Icarus runs of one set of vectors, in one directory (compiled once).
struct Bench<'a> {
    d: &'a Dut,
    v: StreamVectors,
    dir: PathBuf,
    name: String,
}

impl<'a> Bench<'a> {
    fn new(d: &'a Dut, v: StreamVectors, name: &str) -> Self {
        Bench {
            d,
            v,
            dir: scratch(&format!("icarus_{name}")),
            name: name.to_string(),
        }
    }

    fn run(&self, seed: u64, idle: f64, stall: f64) -> IcarusResult {
        let t = Instant::now();
        // A failed run is repeated with a VCD (named in the failure message).
        let run = IcarusRun {
            seed,
            idle,
            stall,
            max_cycles: 5_000_000,
            trace: Some(self.dir.join(format!("seed{seed}.vcd"))),
            ..Default::default()
        };
        let r = icarus::run_stream_with(&self.d.files, &self.d.g.tb, &self.v, &self.dir, &run)
            .unwrap_or_else(|e| panic!("{}: {e}", self.name));
        eprintln!(
            "icarus {} seed {seed} idle {idle} stall {stall}: {} ({:.2} s vvp, {:.2} s total)",
            self.name,
            r.line,
            r.seconds,
            t.elapsed().as_secs_f64()
        );
        r
    }

    /// The Verilator engine on the same vectors (its build is cached).
    fn verilator(&self, seed: u64, idle: f64, stall: f64) -> StreamOutcome {
        let t = Instant::now();
        let exe = build(
            &Harness::Stream(self.d.g.tb.clone()),
            &self.d.files,
            &test_cache_root(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let dir = self.dir.join(format!("verilator_{seed}"));
        self.v.write_dir(&self.d.g.tb, &dir).unwrap();
        let o = run_stream(&exe, &dir, seed, idle, stall, None, 5_000_000)
            .unwrap_or_else(|e| panic!("{e}"));
        eprintln!(
            "verilator {} seed {seed}: {o} ({:.2} s with build)",
            self.name,
            t.elapsed().as_secs_f64()
        );
        o
    }
}

/// The assertion that decides whether the design depends on X state.
#[track_caller]
fn assert_x_free_pass(what: &str, r: &IcarusResult) {
    assert!(
        r.outcome.is_pass(),
        "X-DEPENDENCE OR MISMATCH ON ICARUS: {what}: {}{}\n(VCD of the run: {})",
        r.line,
        if r.unknown {
            "  <- the reported value has X/Z bits"
        } else {
            ""
        },
        r.outcome
            .fst()
            .map_or("none".into(), |p| p.display().to_string())
    );
}

fn frame_cycles(o: &StreamOutcome) -> u64 {
    match o {
        StreamOutcome::Pass {
            first_in: Some(a),
            last_out: Some(b),
            ..
        } => b - a,
        other => panic!("no cycle figures: {other}"),
    }
}

fn latency(d: &Dut) -> u64 {
    match &d.g.elaborated.core {
        slamhdl_gen::CoreInfo::Fast(_, info) => info.latency as u64,
        _ => unreachable!("a FAST config"),
    }
}

fn random_image(rng: &mut ChaCha8Rng, w: usize, h: usize) -> GrayImage {
    // smooth blobs plus noise: many corners of both polarities and many ties
    let mut px = vec![0u8; w * h];
    for y in 0..h {
        for x in 0..w {
            let base: i32 = if (x / 5 + y / 4) % 3 == 0 { 200 } else { 40 };
            px[y * w + x] = (base + rng.gen_range(-30..=30)).clamp(0, 255) as u8;
        }
    }
    GrayImage {
        width: w,
        height: h,
        pixels: px,
    }
}

/// (width, height, threshold port of each frame, tile size, schedules).
type Case = (
    u32,
    u32,
    &'static [u8],
    Option<(u32, u32)>,
    &'static [(u64, f64, f64)],
);

#[test]
fn random_images_several_frames_pass_with_idle_and_back_pressure() {
    let mut rng = ChaCha8Rng::seed_from_u64(4242);
    let cases: &[Case] = &[
        (
            23,
            17,
            &[0, 35, 1],
            None,
            &[(7, 0.2, 0.3), (8, 0.5, 0.0), (9, 0.0, 0.7)],
        ),
        (40, 30, &[20, 0], Some((7, 5)), &[(7, 0.2, 0.3)]),
    ];
    for &(w, h, thresholds, tiles, schedules) in cases {
        let cfg = match tiles {
            None => fast_config(w, h),
            Some((tw, th)) => fast_config_tiles(w, h, tw, th),
        };
        let d = dut(&cfg);
        assert_eq!(d.g.tb.out_streams.len(), 2, "both output streams");
        let mut beats: Vec<InBeat> = vec![];
        for &t in thresholds {
            beats.extend(frame_beats(
                &random_image(&mut rng, w as usize, h as usize),
                t,
            ));
        }
        let v = fast_vectors(&cfg, &d.g.tb, &beats);
        assert!(
            v.expected[0].iter().any(|b| b.tdata.bit(12)),
            "{w}x{h}: some corners"
        );
        let b = Bench::new(&d, v, &cfg.name);
        for &(seed, idle, stall) in schedules {
            let r = b.run(seed, idle, stall);
            assert_x_free_pass(
                &format!(
                    "{}, {} frames, seed {seed} idle {idle} stall {stall}",
                    cfg.name,
                    thresholds.len()
                ),
                &r,
            );
            if tiles.is_none() {
                // The Verilator harness runs the same schedule: the same line.
                // (Only for the size fast_cosim.rs builds too, so its
                // Verilator build is usually cached.)
                assert_eq!(
                    r.outcome,
                    b.verilator(seed, idle, stall),
                    "{}: Icarus and Verilator agree",
                    cfg.name
                );
            }
        }
    }
}

#[test]
fn a_real_image_passes_with_idle_and_back_pressure() {
    let img =
        read_pgm(&root().join("data/images/coffee_davis.pgm")).unwrap_or_else(|e| panic!("{e}"));
    let cfg = fast_config(img.width as u32, img.height as u32);
    let d = dut(&cfg);
    let v = fast_vectors(&cfg, &d.g.tb, &frame_beats(&img, 0));
    let b = Bench::new(&d, v, "coffee_davis");
    let r = b.run(7, 0.2, 0.3);
    assert_x_free_pass("coffee_davis 240x180, idle 0.2 stall 0.3", &r);
    assert_eq!(
        r.outcome,
        b.verilator(7, 0.2, 0.3),
        "coffee_davis: Icarus and Verilator agree"
    );
}

/// Corrupt a clean sequence of frames with every kind of framing error.
fn corrupt(rng: &mut ChaCha8Rng, beats: &mut Vec<InBeat>) {
    for _ in 0..6 {
        let i = rng.gen_range(0..beats.len());
        match rng.gen_range(0..4) {
            0 => beats[i].tuser = true,
            1 => beats[i].tlast = !beats[i].tlast,
            2 => {
                beats.remove(i);
            }
            _ => {
                let stray = InBeat {
                    pixel: rng.gen(),
                    tuser: false,
                    tlast: false,
                    threshold_port: 0,
                };
                beats.insert(i, stray);
            }
        }
    }
}

#[test]
fn framing_errors_pass_with_idle_and_back_pressure() {
    let mut rng = ChaCha8Rng::seed_from_u64(78);
    let (w, h) = (31u32, 12u32);
    let cfg = fast_config(w, h);
    let d = dut(&cfg);
    for case in 0..2u64 {
        let mut beats: Vec<InBeat> = vec![];
        // a stray beat after reset, before the first frame
        beats.push(InBeat {
            pixel: 1,
            tuser: false,
            tlast: false,
            threshold_port: 0,
        });
        for t in [0u8, 12, 40, 0] {
            beats.extend(frame_beats(
                &random_image(&mut rng, w as usize, h as usize),
                t,
            ));
        }
        corrupt(&mut rng, &mut beats);
        let v = fast_vectors(&cfg, &d.g.tb, &beats);
        assert!(!v.status[0].is_zero(), "case {case}: the corruption is counted");
        let b = Bench::new(&d, v, &format!("err{w}x{h}_{case}"));
        let r = b.run(11 + case, 0.2, 0.3);
        assert_x_free_pass(
            &format!("{w}x{h} with framing errors, case {case}, idle 0.2 stall 0.3"),
            &r,
        );
        assert_eq!(
            r.outcome,
            b.verilator(11 + case, 0.2, 0.3),
            "case {case}: Icarus and Verilator agree"
        );
    }
}

#[test]
fn stall_free_frame_cycles_equal_the_verilator_engine() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for (w, h) in [(23u32, 17u32), (40, 30)] {
        let cfg = fast_config(w, h);
        let d = dut(&cfg);
        let v = fast_vectors(
            &cfg,
            &d.g.tb,
            &frame_beats(&random_image(&mut rng, w as usize, h as usize), 0),
        );
        let b = Bench::new(&d, v, &format!("stall_free_{w}x{h}"));
        let r = b.run(1, 0.0, 0.0);
        assert_x_free_pass(&format!("{w}x{h} stall-free"), &r);
        let expect = (w * h) as u64 - 1 + latency(&d);
        assert_eq!(
            frame_cycles(&r.outcome),
            expect,
            "{w}x{h}: Icarus frame cycles"
        );
        if w == 23 {
            let ver = b.verilator(1, 0.0, 0.0);
            assert!(ver.is_pass(), "Verilator: {ver}");
            assert_eq!(frame_cycles(&ver), expect, "Verilator frame cycles");
            assert_eq!(
                frame_cycles(&r.outcome),
                frame_cycles(&ver),
                "Icarus frame cycles = Verilator's"
            );
            assert_eq!(r.outcome, ver, "the whole PASS line");
        }
    }
}

#[test]
fn a_wrong_expectation_is_caught_at_its_beat() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let cfg = fast_config(16, 12);
    let d = dut(&cfg);
    let mut v = fast_vectors(
        &cfg,
        &d.g.tb,
        &frame_beats(&random_image(&mut rng, 16, 12), 0),
    );
    let k = v.expected[0]
        .iter()
        .position(|b| b.tdata.bit(12))
        .expect("a corner");
    v.expected[0][k].tdata ^= 1;
    let b = Bench::new(&d, v, "negative_16x12");
    let r = b.run(1, 0.1, 0.1);
    match &r.outcome {
        StreamOutcome::Mismatch { stream, beat, .. } => {
            assert_eq!(
                (stream.as_str(), *beat),
                ("m_axis_corners", k as u64),
                "{}",
                r.line
            )
        }
        other => panic!("expected a mismatch at beat {k}, got {other}"),
    }
    assert!(!r.unknown, "{}", r.line);
    assert!(
        r.outcome.fst().is_some_and(|p| p.is_file()),
        "the failed run is repeated with a VCD"
    );
}

/// `text` without the synchronous reset of register `reg`: `if (!aresetn)
/// reg <= V; else [if (c)] reg <= e;` becomes `[if (c)] reg <= e;`.
fn without_reset(text: &str, reg: &str) -> Option<String> {
    let head = format!("if (!aresetn) {reg} <= ");
    let start = text.find(&head)?;
    let semi = start + text[start..].find(';')?;
    let rest = text[semi + 1..].trim_start();
    let rest = rest.strip_prefix("else ")?;
    Some(format!("{}{rest}", &text[..start]))
}

/// Mutations of the generated RTL (copies in the scratch directory; the
/// design is not changed): without the reset of a register that nothing
/// loads during reset, Verilator's zero-initialised model behaves exactly
/// as before, but on Icarus the register is X and the X reaches a compared
/// output.  This is what the Icarus engine is for.
#[test]
fn a_missing_reset_is_caught_on_icarus_but_not_on_verilator() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let cfg = fast_config(23, 17);
    let d = dut(&cfg);
    let v = fast_vectors(
        &cfg,
        &d.g.tb,
        &frame_beats(&random_image(&mut rng, 23, 17), 0),
    );
    // (register, what Icarus must report)
    for (reg, want) in [
        // the corner stream's output valid: X on tvalid right after reset
        (
            "corners_valid",
            "PROTOCOL stream=m_axis_corners beat=0 cycle=0 field=tvalid expected=0 got=x seed=1",
        ),
        // the framing-error counter: X on the status output at the end
        (
            "framing_error_count",
            "MISMATCH status=framing_errors cycle=",
        ),
    ] {
        let dir = scratch(&format!("icarus_rtl_mutant_{reg}"));
        let mut hits = 0;
        let files: Vec<PathBuf> = d
            .files
            .iter()
            .map(|p| {
                let mut text = std::fs::read_to_string(p).unwrap();
                if let Some(t) = without_reset(&text, reg) {
                    text = t;
                    hits += 1;
                }
                let q = dir.join(p.file_name().unwrap());
                std::fs::write(&q, text).unwrap();
                q
            })
            .collect();
        assert_eq!(
            hits, 1,
            "{reg}: the mutation applies once (has the generated RTL changed?)"
        );
        let mutant = Dut {
            g: slamhdl_gen::generate(&cfg).unwrap(),
            files,
        };
        let b = Bench::new(&mutant, v.clone(), &format!("mutant_{reg}"));
        let ver = b.verilator(1, 0.2, 0.3);
        assert!(
            ver.is_pass(),
            "{reg}: Verilator cannot see the missing reset: {ver}"
        );
        let r = b.run(1, 0.2, 0.3);
        assert!(
            r.line.starts_with(want),
            "{reg}: Icarus must see the missing reset: {}",
            r.line
        );
        assert!(r.unknown, "{reg}: the failure shows X bits: {}", r.line);
    }
}

/// One FAST frame, seed 7, idle 0.2, stall 0.3: Verilator and the DSL
/// simulator capture the same beats and status in the same cycles, and
/// Icarus captures them too and, comparing against what Verilator captured,
/// prints the same PASS line (same `cycles`, `first_in`, `last_out`).
#[test]
fn one_frame_one_schedule_same_beats_and_cycles_on_three_engines() {
    let (w, h) = (23, 17);
    let cfg = fast_config(w, h);
    let d = dut(&cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let beats = frame_beats(&random_image(&mut rng, w as usize, h as usize), 20);
    let v = fast_vectors(&cfg, &d.g.tb, &beats);
    let o = BenchOptions { max_cycles: 1_000_000, ..BenchOptions::schedule(7, 0.2, 0.3) };
    let counts: Vec<u64> = v.expected.iter().map(|e| e.len() as u64).collect();

    let exe = build(&Harness::Stream(d.g.tb.clone()), &d.files, &test_cache_root()).unwrap_or_else(|e| panic!("{e}"));
    let dir = scratch("three_engines_verilator");
    CaptureVectors { inputs: v.inputs.clone(), counts: counts.clone(), ..Default::default() }.write_dir(&d.g.tb, &dir).unwrap();
    let (ver, ver_cap) = StreamRun { vectors: dir, bench: o.clone() }
        .run_capture(&exe, &d.g.tb)
        .unwrap_or_else(|e| panic!("{e}"));

    let (dsl, dsl_cap) = dslsim::run_stream_capture(&d.g.elaborated.design, &d.g.tb, &v.inputs, &counts, &o)
        .unwrap_or_else(|e| panic!("{e}"));

    let captured = StreamVectors { inputs: v.inputs.clone(), expected: ver_cap.beats.clone(), status: ver_cap.status.clone(), ..Default::default() };
    let ic = icarus::run_stream_with(&d.files, &d.g.tb, &captured, &scratch("three_engines_icarus"), &o)
        .unwrap_or_else(|e| panic!("{e}"));
    // Icarus in capture mode, as Verilator and the DSL simulator ran.
    let icap = icarus::run_stream_capture(
        &d.files,
        &d.g.tb,
        &CaptureVectors { inputs: v.inputs.clone(), counts: counts.clone(), ..Default::default() },
        &scratch("three_engines_icarus_capture"),
        &o,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("verilator: {ver}\ndsl:       {dsl}\nicarus:    {}\nicarus capture: {}", ic.line, icap.line);

    assert!(ver.is_pass(), "verilator: {ver}");
    assert_x_free_pass("three engines", &ic);
    assert_eq!(ver_cap.beats, v.expected, "verilator captured the golden beats");
    assert_eq!(dsl_cap, ver_cap, "the DSL simulator captured the same beats and status");
    assert_eq!(dsl, ver, "same cycles, first_in, last_out on the DSL simulator");
    assert_eq!(ic.outcome, ver, "same cycles, first_in, last_out on Icarus");
    assert_x_free_pass("three engines, capture", &icap);
    assert_eq!(icap.outcome, ver, "same cycles on Icarus in capture mode");
    assert_eq!(icap.captured, ver_cap, "Icarus captured the same beats and status");
    // The schedule did idle and stall: slower than the stall-free W*H - 1 + L.
    assert!(frame_cycles(&ver) > (w * h) as u64 - 1 + latency(&d), "{ver}");
}
