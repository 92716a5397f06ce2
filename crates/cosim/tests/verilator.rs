//! End-to-end tests: hand-written Verilog fixtures, Verilator builds
//! (shared between tests through the default cache), stream and cycle
//! harness runs.

use std::path::{Path, PathBuf};
use std::time::Instant;

use slamhdl_cosim::harness::{HarnessRng, IN_LANE_BASE, OUT_LANE_BASE};
use slamhdl_cosim::spec::{CycleSpec, Harness, ScalarPort, StreamPort, TbSpec};
use slamhdl_cosim::vectors::{Beat, CycleVectors, StreamVectors, Word};
use slamhdl_cosim::verilator::{
    build, build_with, test_cache_root, run_cycle, run_stream, CycleOutcome, StreamField, StreamOutcome,
    StreamRun,
};
use slamhdl_cosim::CosimError;

fn words(rows: Vec<Vec<u128>>) -> Vec<Vec<Word>> {
    rows.into_iter().map(|r| r.into_iter().map(Word::from).collect()).collect()
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// Small deterministic generator for test data.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn bits(&mut self, width: u32) -> u128 {
        let v = ((self.next() as u128) << 64) | self.next() as u128;
        if width >= 128 {
            v
        } else {
            v & ((1u128 << width) - 1)
        }
    }
}

fn pass_spec(top: &str) -> TbSpec {
    let mut s = TbSpec::new(top);
    s.in_streams
        .push(StreamPort::new("s_axis", 16).with_tuser().with_tlast());
    s.out_streams
        .push(StreamPort::new("m_axis", 16).with_tuser().with_tlast());
    s.status.push(ScalarPort::new("beat_count", 32));
    s
}

fn add1_spec() -> TbSpec {
    let mut s = TbSpec::new("axis_add1");
    s.in_streams
        .push(StreamPort::new("s_axis", 72).with_tlast());
    s.out_streams
        .push(StreamPort::new("m_axis", 72).with_tlast());
    s.sideband.push(ScalarPort::new("tag", 40));
    s.status.push(ScalarPort::new("last_tag", 40));
    s
}

fn mac_spec() -> CycleSpec {
    let mut s = CycleSpec::new("mac_unit");
    s.inputs = vec![
        ScalarPort::new("a", 8),
        ScalarPort::new("b", 8),
        ScalarPort::new("en", 1),
    ];
    s.outputs = vec![
        ScalarPort::new("sum", 9),
        ScalarPort::new("acc", 16),
        ScalarPort::new("flags", 2),
        ScalarPort::new("wide", 76),
    ];
    s
}

fn build_stream(spec: &TbSpec, file: &str) -> PathBuf {
    build(
        &Harness::Stream(spec.clone()),
        &[fixture(file)],
        &test_cache_root(),
    )
    .expect("build")
}

/// Beats with distinct tdata (tdata = index) and random tuser/tlast.
fn pass_vectors(n: usize, seed: u64) -> StreamVectors {
    let mut r = SplitMix(seed);
    let beats: Vec<Beat> = (0..n)
        .map(|i| {
            Beat::new((i as u128 * 0x101) & 0xffff)
                .with_tuser(r.next() & 1 == 1)
                .with_tlast(r.next().is_multiple_of(5))
        })
        .collect();
    StreamVectors {
        inputs: vec![beats.clone()],
        expected: vec![beats],
        status: vec![(n as u128).into()],
        ..Default::default()
    }
}

fn write_vectors(spec: &TbSpec, v: &StreamVectors) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    v.write_dir(spec, dir.path()).unwrap();
    dir
}

fn pass_of(o: &StreamOutcome) -> (u64, Option<u64>, Option<u64>, u64, u64) {
    match o {
        StreamOutcome::Pass {
            cycles,
            first_in,
            last_out,
            in_beats,
            out_beats,
        } => (*cycles, *first_in, *last_out, *in_beats, *out_beats),
        other => panic!("expected PASS, got {other}"),
    }
}

#[test]
fn vectors_round_trip() {
    let spec = add1_spec();
    let mut r = SplitMix(7);
    let mut inputs = Vec::new();
    let mut expected = Vec::new();
    for i in 0..100u128 {
        let d = match i {
            0 => 0,
            1 => (1 << 72) - 1,
            2 => 1 << 64,
            _ => r.bits(72),
        };
        let tag = r.bits(40);
        inputs.push(Beat::new(d).with_tlast(i % 7 == 6).with_sideband(vec![tag]));
        expected.push(Beat::new(r.bits(72)).with_tlast(i % 3 == 0));
    }
    let v = StreamVectors {
        inputs: vec![inputs],
        expected: vec![expected],
        status: vec![((1u128 << 40) - 1).into()],
        ..Default::default()
    };
    let dir = write_vectors(&spec, &v);
    let back = StreamVectors::read_dir(&spec, dir.path()).unwrap();
    assert_eq!(back, v);
    // Writing is deterministic.
    let dir2 = write_vectors(&spec, &back);
    for f in ["in_s_axis.txt", "out_m_axis.txt", "status.txt"] {
        assert_eq!(
            std::fs::read(dir.path().join(f)).unwrap(),
            std::fs::read(dir2.path().join(f)).unwrap(),
            "{f}"
        );
    }

    // u128 extremes in a cycle file.
    let mut cs = CycleSpec::new("x");
    cs.inputs = vec![ScalarPort::new("a", 128), ScalarPort::new("b", 1)];
    cs.outputs = vec![ScalarPort::new("y", 65)];
    let cv = CycleVectors {
        inputs: words(vec![vec![u128::MAX, 1], vec![0, 0], vec![1 << 127, 1]]),
        expected: words(vec![vec![(1 << 65) - 1], vec![0], vec![1 << 64]]),
    };
    let d = tempfile::tempdir().unwrap();
    cv.write_dir(&cs, d.path()).unwrap();
    assert_eq!(CycleVectors::read_dir(&cs, d.path()).unwrap(), cv);
    let text = std::fs::read_to_string(d.path().join("inputs.txt")).unwrap();
    assert!(text.ends_with(
        "ffffffffffffffffffffffffffffffff 1\n0 0\n80000000000000000000000000000000 1\n"
    ));
    // A too-wide value is refused on reading.
    std::fs::write(d.path().join("expected.txt"), "# x\n40000000000000000\n").unwrap();
    let err = CycleVectors::read_dir(&cs, d.path()).unwrap_err();
    assert!(matches!(err, CosimError::Vector { line: 2, .. }), "{err}");
}

#[test]
fn pass_through_stall_free_cycle_count() {
    let spec = pass_spec("axis_pass");
    let exe = build_stream(&spec, "axis_pass.v");
    let n = 50;
    let dir = write_vectors(&spec, &pass_vectors(n, 1));
    let o = run_stream(&exe, dir.path(), 1, 0.0, 0.0, None, 10_000).unwrap();
    let (cycles, first_in, last_out, in_beats, out_beats) = pass_of(&o);
    // One register stage: beat i enters at cycle i and leaves at i + 1.
    assert_eq!(first_in, Some(0));
    assert_eq!(last_out, Some(n as u64));
    assert_eq!(last_out.unwrap() - first_in.unwrap(), (n as u64 - 1) + 1);
    assert_eq!(cycles, n as u64 + 1 + 64);
    assert_eq!((in_beats, out_beats), (n as u64, n as u64));
}

#[test]
fn pass_through_random_idle_and_stall() {
    let spec = pass_spec("axis_pass");
    let exe = build_stream(&spec, "axis_pass.v");
    let n = 200;
    let dir = write_vectors(&spec, &pass_vectors(n, 2));
    let mut cycles_seen = Vec::new();
    for seed in 1..=8 {
        let o = run_stream(&exe, dir.path(), seed, 0.3, 0.3, None, 100_000).unwrap();
        let (cycles, _, _, in_beats, out_beats) = pass_of(&o);
        assert_eq!((in_beats, out_beats), (n as u64, n as u64), "seed {seed}");
        assert!(
            cycles > n as u64 + 65,
            "seed {seed}: random stalls must cost cycles"
        );
        cycles_seen.push(cycles);
    }
    // The harness's schedule is reproducible outside it: a cycle model of
    // axis_pass driven by HarnessRng predicts the PASS line exactly.
    for seed in [1, 4, 8] {
        let o = run_stream(&exe, dir.path(), seed, 0.3, 0.3, None, 100_000).unwrap();
        assert_eq!(
            pass_of(&o),
            axis_pass_model(n as u64, seed, 0.3, 0.3),
            "seed {seed}"
        );
    }
    // Different seeds give different schedules; the same seed the same one.
    cycles_seen.dedup();
    assert!(cycles_seen.len() > 1);
    let a = run_stream(&exe, dir.path(), 5, 0.3, 0.3, None, 100_000).unwrap();
    let b = run_stream(&exe, dir.path(), 5, 0.3, 0.3, None, 100_000).unwrap();
    assert_eq!(a, b);
}

/// Cycle model of the axis_pass fixture (skid buffer) under the stream
/// harness's schedule: (cycles, first_in, last_out, in_beats, out_beats).
fn axis_pass_model(
    n: u64,
    seed: u64,
    idle: f64,
    stall: f64,
) -> (u64, Option<u64>, Option<u64>, u64, u64) {
    let mut irng = HarnessRng::lane(seed, IN_LANE_BASE);
    let mut orng = HarnessRng::lane(seed, OUT_LANE_BASE);
    let (mut next, mut valid) = (0u64, false);
    let (mut out_valid, mut skid_valid) = (false, false);
    let (mut got, mut first_in, mut last_out, mut done_at) = (0u64, None, None, None);
    for c in 0u64.. {
        if !valid && next < n && !irng.chance(idle) {
            valid = true;
        }
        let ready = !orng.chance(stall);
        let in_fire = valid && !skid_valid;
        let out_fire = out_valid && ready;
        let out_busy = out_valid && !ready;
        if in_fire {
            if out_busy {
                skid_valid = true;
            } else {
                out_valid = true;
            }
        } else if !out_busy {
            out_valid = skid_valid;
            skid_valid = false;
        }
        if in_fire {
            valid = false;
            next += 1;
            first_in.get_or_insert(c);
        }
        if out_fire {
            got += 1;
            last_out = Some(c);
        }
        if done_at.is_none() && next == n && got == n {
            done_at = Some(c);
        }
        if done_at.is_some_and(|d| c == d + 64) {
            return (c + 1, first_in, last_out, n, got);
        }
    }
    unreachable!()
}

#[test]
fn wide_add1_with_sideband_and_status() {
    let spec = add1_spec();
    let exe = build_stream(&spec, "axis_add1.v");
    let mut r = SplitMix(3);
    let n = 120;
    let mut inputs = Vec::new();
    let mut expected = Vec::new();
    for i in 0..n {
        let d = match i {
            0 => (1u128 << 72) - 1, // wraps to 0
            1 => (1u128 << 64) - 1, // carry into word 2
            2 => (1u128 << 32) - 1, // carry into word 1
            _ => r.bits(72),
        };
        let last = i % 10 == 9;
        inputs.push(
            Beat::new(d)
                .with_tlast(last)
                .with_sideband(vec![r.bits(40)]),
        );
        expected.push(Beat::new((d + 1) & ((1 << 72) - 1)).with_tlast(last));
    }
    let last_tag = inputs.last().unwrap().sideband[0].clone();
    let v = StreamVectors {
        inputs: vec![inputs],
        expected: vec![expected],
        status: vec![last_tag.clone()],
        ..Default::default()
    };
    let dir = write_vectors(&spec, &v);
    let o = run_stream(&exe, dir.path(), 1, 0.0, 0.0, None, 10_000).unwrap();
    let (_, first_in, last_out, _, _) = pass_of(&o);
    assert_eq!((first_in, last_out), (Some(0), Some(n as u64)));
    for seed in [11, 12, 13] {
        let o = run_stream(&exe, dir.path(), seed, 0.3, 0.3, None, 100_000).unwrap();
        pass_of(&o);
    }

    // A wrong expected value at beat 7 is reported exactly (stall-free:
    // beat 7 leaves at cycle 8).
    let mut bad = v.clone();
    bad.expected[0][7].tdata ^= 1 << 70;
    let dir_bad = write_vectors(&spec, &bad);
    let o = run_stream(&exe, dir_bad.path(), 4, 0.0, 0.0, None, 10_000).unwrap();
    assert_eq!(
        o,
        StreamOutcome::Mismatch {
            stream: "m_axis".into(),
            beat: 7,
            cycle: 8,
            field: StreamField::Tdata,
            expected: Some(bad.expected[0][7].tdata.clone()),
            got: v.expected[0][7].tdata.clone(),
            seed: 4,
            fst: None,
        }
    );

    // The status output is checked.
    let mut bad = v.clone();
    bad.status[0] ^= 0x80_0000_0000;
    let dir_bad = write_vectors(&spec, &bad);
    let o = run_stream(&exe, dir_bad.path(), 1, 0.0, 0.0, None, 10_000).unwrap();
    match o {
        StreamOutcome::StatusMismatch {
            name,
            expected,
            got,
            ..
        } => {
            assert_eq!(name, "last_tag");
            assert_eq!((expected, got), (bad.status[0].clone(), last_tag.clone()));
        }
        other => panic!("expected a status mismatch, got {other}"),
    }
}

#[test]
fn tuser_mismatch_extra_beat_and_timeout() {
    let spec = pass_spec("axis_pass");
    let exe = build_stream(&spec, "axis_pass.v");
    let n = 30;
    let v = pass_vectors(n, 4);

    let mut bad = v.clone();
    bad.expected[0][3].tuser = !bad.expected[0][3].tuser;
    let dir = write_vectors(&spec, &bad);
    let o = run_stream(&exe, dir.path(), 9, 0.0, 0.0, None, 10_000).unwrap();
    assert!(
        matches!(
            &o,
            StreamOutcome::Mismatch {
                beat: 3,
                cycle: 4,
                field: StreamField::Tuser,
                seed: 9,
                ..
            }
        ),
        "{o}"
    );

    // One expected beat too few: the last real beat is an extra one.
    let mut short = v.clone();
    short.expected[0].pop();
    short.status[0] = (n as u128 - 1).into();
    let dir = write_vectors(&spec, &short);
    for (idle, stall) in [(0.0, 0.0), (0.3, 0.3)] {
        let o = run_stream(&exe, dir.path(), 2, idle, stall, None, 10_000).unwrap();
        match o {
            StreamOutcome::Mismatch {
                beat,
                field: StreamField::Extra,
                expected: None,
                got,
                ..
            } => {
                assert_eq!(beat, n as u64 - 1);
                assert_eq!(got, v.expected[0][n - 1].tdata);
            }
            other => panic!("expected an extra beat, got {other}"),
        }
    }

    // One expected beat too many: timeout.
    let mut long = v.clone();
    long.expected[0].push(Beat::new(0x1234));
    let dir = write_vectors(&spec, &long);
    let o = run_stream(&exe, dir.path(), 2, 0.0, 0.0, None, 500).unwrap();
    assert_eq!(
        o,
        StreamOutcome::Timeout {
            stream: "m_axis".into(),
            got: n as u64,
            expected: n as u64 + 1,
            cycle: 499,
            seed: 2,
            fst: None,
        }
    );
}

#[test]
fn broken_register_drops_a_beat_under_back_pressure() {
    let spec = pass_spec("axis_pass_broken");
    // a traced build: the failure writes an FST
    let exe = build_with(&Harness::Stream(spec.clone()), &[fixture("axis_pass_broken.v")], &test_cache_root(), true)
        .expect("build");
    let n = 100;
    let v = pass_vectors(n, 5);
    let dir = write_vectors(&spec, &v);

    // Without back-pressure the bug is invisible ...
    let o = run_stream(&exe, dir.path(), 1, 0.0, 0.0, None, 10_000).unwrap();
    pass_of(&o);

    // ... with it, the first dropped beat is reported: the DUT delivers a
    // later beat in its place.
    let fst_dir = tempfile::tempdir().unwrap();
    let fst = fst_dir.path().join("broken.fst");
    let o = run_stream(&exe, dir.path(), 3, 0.0, 0.3, Some(&fst), 10_000).unwrap();
    match &o {
        StreamOutcome::Mismatch {
            stream,
            beat,
            field,
            expected,
            got,
            seed,
            fst: Some(f),
            ..
        } => {
            assert_eq!(stream, "m_axis");
            assert_eq!(*seed, 3);
            assert_eq!(*field, StreamField::Tdata);
            let b = *beat as usize;
            assert_eq!(*expected, Some(v.expected[0][b].tdata.clone()));
            let later = v.expected[0][b + 1..].iter().position(|e| e.tdata == *got);
            assert!(
                later.is_some(),
                "got {got:#x} should be a later beat than {b}"
            );
            assert_eq!(f, &fst);
            let len = std::fs::metadata(f).unwrap().len();
            assert!(len > 0, "FST file is empty");
        }
        other => panic!("expected a tdata mismatch with an FST, got {other}"),
    }
    // The same seed fails the same way (the FST re-run relied on it).
    let again = run_stream(&exe, dir.path(), 3, 0.0, 0.3, None, 10_000).unwrap();
    let strip = |o: &StreamOutcome| o.to_string().split(" (FST").next().unwrap().to_string();
    assert_eq!(strip(&again), strip(&o));
}

fn mac_golden(rows: &[Vec<u128>]) -> Vec<Vec<u128>> {
    let mut acc: u128 = 0;
    rows.iter()
        .map(|r| {
            let (a, b, en) = (r[0], r[1], r[2]);
            let sum = a + b;
            let flags = (((a == b) as u128) << 1) | (a > b) as u128;
            let wide = (acc << 60)
                | (a << 52)
                | (b << 44)
                | (acc << 28)
                | (a << 20)
                | (b << 12)
                | (0xc << 8)
                | a;
            let out = vec![sum, acc, flags, wide];
            if en == 1 {
                acc = (acc + a * b) & 0xffff;
            }
            out
        })
        .collect()
}

#[test]
fn cycle_harness_mac_unit() {
    let spec = mac_spec();
    // a traced build: the failure below writes an FST
    let exe = build_with(&Harness::Cycle(spec.clone()), &[fixture("mac_unit.v")], &test_cache_root(), true).unwrap();
    let mut r = SplitMix(11);
    let mut inputs: Vec<Vec<u128>> = (0..300)
        .map(|_| vec![r.bits(8), r.bits(8), r.bits(1)])
        .collect();
    inputs[5] = vec![0x42, 0x42, 1];
    let expected = mac_golden(&inputs);
    let v = CycleVectors::from_u128(inputs, expected);
    let dir = tempfile::tempdir().unwrap();
    v.write_dir(&spec, dir.path()).unwrap();
    assert_eq!(
        run_cycle(&exe, dir.path(), None).unwrap(),
        CycleOutcome::Pass { cycles: 300 }
    );

    let mut bad = v.clone();
    bad.expected[123][1] ^= 4;
    let dir = tempfile::tempdir().unwrap();
    bad.write_dir(&spec, dir.path()).unwrap();
    let fst = dir.path().join("mac.fst");
    let o = run_cycle(&exe, dir.path(), Some(&fst)).unwrap();
    assert_eq!(
        o,
        CycleOutcome::Mismatch {
            cycle: 123,
            port: "acc".into(),
            expected: bad.expected[123][1].clone(),
            got: v.expected[123][1].clone(),
            fst: Some(fst.clone()),
        }
    );
    assert!(std::fs::metadata(&fst).unwrap().len() > 0);
}

#[test]
fn build_errors_are_reported() {
    // A lint warning is not waived: the build fails with the log tail.
    let dir = tempfile::tempdir().unwrap();
    let rtl = dir.path().join("lint_bad.v");
    std::fs::write(
        &rtl,
        "`default_nettype none\nmodule lint_bad (input wire aclk, input wire aresetn, input wire [7:0] a, output wire [3:0] y);\n  assign y = a;\nendmodule\n`default_nettype wire\n",
    )
    .unwrap();
    let mut spec = CycleSpec::new("lint_bad");
    spec.inputs = vec![ScalarPort::new("a", 8)];
    spec.outputs = vec![ScalarPort::new("y", 4)];
    let cache = tempfile::tempdir().unwrap();
    let err = build(&Harness::Cycle(spec), &[rtl], cache.path()).unwrap_err();
    match &err {
        CosimError::Build { top, tail, log } => {
            assert_eq!(top, "lint_bad");
            assert!(tail.contains("WIDTH"), "{tail}");
            assert!(log.is_file());
        }
        other => panic!("expected a build error, got {other}"),
    }
    // A spec whose width disagrees with the Verilog port type is caught by
    // the harness's static_assert.
    let mut wrong = pass_spec("axis_pass");
    wrong.in_streams[0].tdata_width = 8; // the port is 16 bits (SData)
    let err = build(
        &Harness::Stream(wrong),
        &[fixture("axis_pass.v")],
        &test_cache_root(),
    )
    .unwrap_err();
    match &err {
        CosimError::Build { tail, .. } => {
            assert!(
                tail.contains("port s_axis_tdata: the spec says 8 bit(s)"),
                "{tail}"
            );
        }
        other => panic!("expected a build error, got {other}"),
    }
    // Invalid specs are refused before anything is built.
    let mut spec = pass_spec("axis_pass");
    spec.status[0].width = slamhdl_cosim::spec::MAX_WIDTH + 1;
    assert!(matches!(
        build(
            &Harness::Stream(spec),
            &[fixture("axis_pass.v")],
            cache.path()
        ),
        Err(CosimError::Spec(_))
    ));
}

#[test]
fn cache_reuse_and_concurrent_builds() {
    // An RTL file no earlier run has seen (a unique comment), so that the
    // first build below really builds; it shares the default cache (and
    // its precompiled Verilator runtime) and removes its entry at the end.
    let src = std::fs::read_to_string(fixture("axis_add1.v")).unwrap();
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos();
    let rtl_dir = tempfile::tempdir().unwrap();
    let rtl = vec![rtl_dir.path().join("axis_add1.v")];
    std::fs::write(
        &rtl[0],
        format!("{src}// cache test {} {nanos}\n", std::process::id()),
    )
    .unwrap();
    let root = test_cache_root();
    let spec = Harness::Stream(add1_spec());

    let t0 = Instant::now();
    let paths: Vec<PathBuf> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..2)
            .map(|_| s.spawn(|| build(&spec, &rtl, &root).unwrap()))
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let first = t0.elapsed();
    assert_eq!(paths[0], paths[1]);
    let entry = paths[0].parent().unwrap().to_path_buf();
    let key = entry.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(entry.parent().unwrap(), root);
    assert!(paths[0].ends_with("Vaxis_add1"));
    // Exactly one entry for this key: no temporary build directory left.
    let related: Vec<String> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(&key))
        .collect();
    assert_eq!(related, vec![key.clone()]);

    let t1 = Instant::now();
    let again = build(&spec, &rtl, &root).unwrap();
    let second = t1.elapsed();
    assert_eq!(again, paths[0]);
    assert!(
        second.as_millis() < 1000,
        "cached build took {second:?} (first {first:?})"
    );
    eprintln!("add1 build: first (2 threads) {first:?}, cached {second:?}");

    // The Makefile in the entry runs the bench without Rust.
    let v = StreamVectors {
        inputs: vec![vec![Beat::new(5).with_tlast(true).with_sideband(vec![9])]],
        expected: vec![vec![Beat::new(6).with_tlast(true)]],
        status: vec![9u8.into()],
        ..Default::default()
    };
    let vec_dir = tempfile::tempdir().unwrap();
    v.write_dir(&add1_spec(), vec_dir.path()).unwrap();
    let out = std::process::Command::new("make")
        .arg("-s")
        .arg("-C")
        .arg(&entry)
        .arg(format!("VECTORS={}", vec_dir.path().display()))
        .arg("SEED=3")
        .arg("IDLE=0.5")
        .arg("STALL=0.5")
        .env_remove("MAKEFLAGS")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("PASS cycles="), "{stdout}");
    assert!(stdout.ends_with("seed=3\n"), "{stdout}");

    // The reset length does not change the result of a synchronous design.
    let mut run = StreamRun::new(vec_dir.path());
    run.bench.seed = 3;
    let a = run.run(&paths[0]).unwrap();
    run.bench.reset_cycles = 5;
    let b = run.run(&paths[0]).unwrap();
    assert_eq!(a, b);

    std::fs::remove_dir_all(&entry).unwrap();
    let _ = std::fs::remove_file(root.join(".locks").join(format!("{key}.lock")));
}

#[test]
fn unstable_master_is_a_protocol_violation() {
    let mut spec = TbSpec::new("axis_unstable");
    spec.in_streams.push(StreamPort::new("s_axis", 16));
    spec.out_streams.push(StreamPort::new("m_axis", 16));
    let exe = build_stream(&spec, "axis_unstable.v");
    let beats: Vec<Beat> = (0..40u128).map(|i| Beat::new(i * 3)).collect();
    let v = StreamVectors {
        inputs: vec![beats.clone()],
        expected: vec![beats],
        status: vec![],
        ..Default::default()
    };
    let dir = write_vectors(&spec, &v);
    let o = run_stream(&exe, dir.path(), 1, 0.0, 0.0, None, 10_000).unwrap();
    assert_eq!(pass_of(&o).4, 40);
    let o = run_stream(&exe, dir.path(), 1, 0.0, 0.5, None, 10_000).unwrap();
    match o {
        StreamOutcome::Protocol {
            stream,
            beat,
            field: StreamField::Tdata,
            expected,
            got,
            ..
        } => {
            assert_eq!(stream, "m_axis");
            assert_eq!(expected, v.expected[0][beat as usize].tdata);
            assert_eq!(got.low_u128(), expected.low_u128() + 1);
        }
        other => panic!("expected a protocol violation, got {other}"),
    }
}
