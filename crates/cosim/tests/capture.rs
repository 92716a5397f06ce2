//! Capture mode: output streams given a number of beats (`count_` files)
//! instead of expected beats are captured, not compared, on Verilator (the
//! generated harness) and on the DSL simulator.

use std::path::{Path, PathBuf};

use slamhdl_cosim::dslsim::{self, OutMode, RunOptions};
use slamhdl_cosim::spec::{Harness, ScalarPort, StreamPort, TbSpec};
use slamhdl_cosim::vectors::{
    count_file, format_got_status, format_got_stream, got_stream_file, out_stream_file, Beat,
    CaptureVectors, StreamVectors, GOT_STATUS_FILE, STATUS_FILE, UNTIL_SCRIPT,
};
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::verilator::{
    build, test_cache_root, run_stream, run_stream_capture, Captured, StreamField,
    StreamOutcome, StreamRun,
};
use slamhdl_cosim::CosimError;
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::verilog::{emit_design, EmitOptions};
use slamhdl_hdl::{ModuleBuilder, Overflow, Round, Ty, Val};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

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

fn pass_spec() -> TbSpec {
    let mut s = TbSpec::new("axis_pass");
    s.in_streams
        .push(StreamPort::new("s_axis", 16).with_tuser().with_tlast());
    s.out_streams
        .push(StreamPort::new("m_axis", 16).with_tuser().with_tlast());
    s.status.push(ScalarPort::new("beat_count", 32));
    s
}

fn add1_spec() -> TbSpec {
    let mut s = TbSpec::new("axis_add1");
    s.in_streams.push(StreamPort::new("s_axis", 72).with_tlast());
    s.out_streams.push(StreamPort::new("m_axis", 72).with_tlast());
    s.sideband.push(ScalarPort::new("tag", 40));
    s.status.push(ScalarPort::new("last_tag", 40));
    s
}

fn build_stream(spec: &TbSpec, rtl: &[PathBuf]) -> PathBuf {
    build(&Harness::Stream(spec.clone()), rtl, &test_cache_root())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Beats with random tdata/tuser/tlast; expected = inputs, status = count.
fn pass_vectors(n: usize, seed: u64) -> StreamVectors {
    let mut r = SplitMix(seed);
    let beats: Vec<Beat> = (0..n)
        .map(|_| {
            Beat::new(r.bits(16))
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

fn add1_vectors(n: usize, seed: u64) -> StreamVectors {
    let mut r = SplitMix(seed);
    let mut inputs = Vec::new();
    let mut expected = Vec::new();
    for i in 0..n {
        let d = match i {
            0 => (1u128 << 72) - 1,
            1 => (1u128 << 64) - 1,
            _ => r.bits(72),
        };
        let last = i % 10 == 9;
        inputs.push(Beat::new(d).with_tlast(last).with_sideband(vec![r.bits(40)]));
        expected.push(Beat::new((d + 1) & ((1 << 72) - 1)).with_tlast(last));
    }
    let last_tag = inputs.last().unwrap().sideband[0].clone();
    StreamVectors {
        inputs: vec![inputs],
        expected: vec![expected],
        status: vec![last_tag],
        ..Default::default()
    }
}

fn pass_of(o: &StreamOutcome) {
    assert!(o.is_pass(), "expected PASS, got {o}");
}

/// The bytes of `name` in `dir`.
fn bytes(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The harness's got_ files are exactly what the Rust writers produce.
fn assert_got_files_match_rust(spec: &TbSpec, dir: &Path, cap: &Captured) {
    for (port, beats) in spec.out_streams.iter().zip(&cap.beats) {
        let name = got_stream_file(&port.prefix);
        assert_eq!(
            String::from_utf8(bytes(dir, &name)).unwrap(),
            format_got_stream(port, beats).unwrap(),
            "{name}"
        );
    }
    assert_eq!(
        String::from_utf8(bytes(dir, GOT_STATUS_FILE)).unwrap(),
        format_got_status(&spec.status, &cap.status).unwrap()
    );
    let again = tempfile::tempdir().unwrap();
    cap.write_dir(spec, again.path()).unwrap();
    for port in &spec.out_streams {
        let name = got_stream_file(&port.prefix);
        assert_eq!(bytes(dir, &name), bytes(again.path(), &name));
    }
    assert_eq!(
        bytes(dir, GOT_STATUS_FILE),
        bytes(again.path(), GOT_STATUS_FILE)
    );
    assert_eq!(&Captured::read_dir(spec, again.path()).unwrap(), cap);
}

#[test]
fn capture_vectors_files() {
    let spec = add1_spec();
    let v = add1_vectors(5, 1);
    let cv = v.to_capture();
    assert_eq!(cv.counts, vec![5]);
    let dir = tempfile::tempdir().unwrap();
    // Stale compare files are removed: the harness would compare them.
    v.write_dir(&spec, dir.path()).unwrap();
    cv.write_dir(&spec, dir.path()).unwrap();
    assert!(!dir.path().join(out_stream_file("m_axis")).exists());
    assert!(!dir.path().join(STATUS_FILE).exists());
    assert_eq!(bytes(dir.path(), &count_file("m_axis")), b"5\n");
    assert_eq!(CaptureVectors::read_dir(&spec, dir.path()).unwrap(), cv);
    // Wrong shapes are refused.
    let bad = CaptureVectors { inputs: cv.inputs.clone(), counts: vec![], ..Default::default() };
    assert!(matches!(
        bad.write_dir(&spec, dir.path()),
        Err(CosimError::Vector { .. })
    ));
    // A count file with comments; bad ones are refused with the line.
    std::fs::write(dir.path().join(count_file("m_axis")), "# beats\n\n 12 \n").unwrap();
    assert_eq!(CaptureVectors::read_dir(&spec, dir.path()).unwrap().counts, vec![12]);
    for (text, line) in [("1\n2\n", 2), ("-1\n", 1), ("0x10\n", 1), ("# none\n", 0), ("18446744073709551615\n", 1)] {
        std::fs::write(dir.path().join(count_file("m_axis")), text).unwrap();
        match CaptureVectors::read_dir(&spec, dir.path()) {
            Err(CosimError::Vector { line: l, .. }) => assert_eq!(l, line, "{text:?}"),
            other => panic!("{text:?}: {other:?}"),
        }
    }
    // `script`: capture until the control script ends, which needs one.
    let until = CaptureVectors { inputs: cv.inputs.clone(), counts: vec![UNTIL_SCRIPT], ..Default::default() };
    match until.write_dir(&spec, dir.path()) {
        Err(CosimError::Vector { msg, .. }) => assert!(msg.contains("output stream m_axis: capture until the control script ends (count `script`) needs a control script"), "{msg}"),
        other => panic!("{other:?}"),
    }
    std::fs::write(dir.path().join(count_file("m_axis")), "script\n").unwrap();
    assert!(matches!(CaptureVectors::read_dir(&spec, dir.path()), Err(CosimError::Vector { .. })));
    let until = CaptureVectors { control: ControlScript::new(vec![Step::wait(3)]), ..until };
    until.write_dir(&spec, dir.path()).unwrap();
    assert_eq!(bytes(dir.path(), &count_file("m_axis")), b"script\n");
    assert_eq!(CaptureVectors::read_dir(&spec, dir.path()).unwrap(), until);
}

#[test]
fn capture_equals_compare_on_fixtures() {
    for (spec, rtl, v) in [
        (pass_spec(), "axis_pass.v", pass_vectors(200, 7)),
        (add1_spec(), "axis_add1.v", add1_vectors(120, 8)),
    ] {
        let exe = build_stream(&spec, &[fixture(rtl)]);
        let cmp_dir = tempfile::tempdir().unwrap();
        v.write_dir(&spec, cmp_dir.path()).unwrap();
        let cap_dir = tempfile::tempdir().unwrap();
        v.to_capture().write_dir(&spec, cap_dir.path()).unwrap();
        for seed in [1, 2, 3] {
            let compared = run_stream(&exe, cmp_dir.path(), seed, 0.3, 0.3, None, 100_000).unwrap();
            pass_of(&compared);
            // A plain compare run writes no got_ files.
            assert!(!cmp_dir.path().join(got_stream_file("m_axis")).exists());
            let (o, cap) =
                run_stream_capture(&exe, &spec, cap_dir.path(), seed, 0.3, 0.3, 100_000).unwrap();
            // Same schedule, same PASS line.
            assert_eq!(o, compared, "{rtl} seed {seed}");
            assert_eq!(cap.beats, v.expected, "{rtl} seed {seed}");
            assert_eq!(cap.status, v.status, "{rtl} seed {seed}");
            assert_got_files_match_rust(&spec, cap_dir.path(), &cap);
        }
    }
}

#[test]
fn capture_count_too_large_times_out() {
    let spec = pass_spec();
    let exe = build_stream(&spec, &[fixture("axis_pass.v")]);
    let n = 40;
    let v = pass_vectors(n, 9);
    let dir = tempfile::tempdir().unwrap();
    CaptureVectors { inputs: v.inputs.clone(), counts: vec![n as u64 + 1], ..Default::default() }
        .write_dir(&spec, dir.path())
        .unwrap();
    let (o, cap) = run_stream_capture(&exe, &spec, dir.path(), 4, 0.3, 0.3, 2_000).unwrap();
    assert_eq!(
        o,
        StreamOutcome::Timeout {
            stream: "m_axis".into(),
            got: n as u64,
            expected: n as u64 + 1,
            cycle: 1_999,
            seed: 4,
            fst: None,
        }
    );
    // Everything that arrived is captured, and the status as the run left it.
    assert_eq!(cap.beats, v.expected);
    assert_eq!(cap.status, vec![n as u128]);
    assert_got_files_match_rust(&spec, dir.path(), &cap);
}

#[test]
fn capture_extra_beats_are_reported() {
    let spec = pass_spec();
    let exe = build_stream(&spec, &[fixture("axis_pass.v")]);
    let n = 40;
    let v = pass_vectors(n, 10);
    let dir = tempfile::tempdir().unwrap();
    CaptureVectors { inputs: v.inputs.clone(), counts: vec![n as u64 - 1], ..Default::default() }
        .write_dir(&spec, dir.path())
        .unwrap();
    for (idle, stall) in [(0.0, 0.0), (0.3, 0.3)] {
        let (o, cap) = run_stream_capture(&exe, &spec, dir.path(), 2, idle, stall, 10_000).unwrap();
        match o {
            StreamOutcome::Mismatch {
                stream,
                beat,
                field: StreamField::Extra,
                expected: None,
                got,
                seed: 2,
                ..
            } => {
                assert_eq!(stream, "m_axis");
                assert_eq!(beat, n as u64 - 1);
                assert_eq!(got, v.expected[0][n - 1].tdata);
            }
            other => panic!("expected an extra beat, got {other}"),
        }
        // Only the counted beats are captured.
        assert_eq!(cap.beats[0], v.expected[0][..n - 1]);
    }
    // Stall-free, the extra beat leaves in cycle n (one register stage).
    let (o, _) = run_stream_capture(&exe, &spec, dir.path(), 2, 0.0, 0.0, 10_000).unwrap();
    assert!(matches!(o, StreamOutcome::Mismatch { cycle, .. } if cycle == n as u64), "{o}");
}

#[test]
fn capture_flag_on_compared_streams_and_optional_status() {
    let spec = add1_spec();
    let exe = build_stream(&spec, &[fixture("axis_add1.v")]);
    let v = add1_vectors(30, 11);

    // --capture on a compared stream: received beats up to and including
    // the first mismatching one.
    let mut bad = v.clone();
    bad.expected[0][7].tdata ^= 1 << 70;
    let dir = tempfile::tempdir().unwrap();
    bad.write_dir(&spec, dir.path()).unwrap();
    let mut run = StreamRun::new(dir.path());
    run.bench.seed = 4;
    let (o, cap) = run.run_capture(&exe, &spec).unwrap();
    assert_eq!(o, run.run(&exe).unwrap());
    assert!(
        matches!(o, StreamOutcome::Mismatch { beat: 7, field: StreamField::Tdata, .. }),
        "{o}"
    );
    assert_eq!(cap.beats[0], v.expected[0][..8]);
    assert_eq!(cap.status.len(), 1);
    assert_got_files_match_rust(&spec, dir.path(), &cap);

    // --capture on a passing compare run: everything, status included.
    let dir = tempfile::tempdir().unwrap();
    v.write_dir(&spec, dir.path()).unwrap();
    let (o, cap) = StreamRun::new(dir.path()).run_capture(&exe, &spec).unwrap();
    pass_of(&o);
    assert_eq!(cap.beats, v.expected);
    assert_eq!(cap.status, v.status);

    // Without status.txt the status is not compared (a wrong value passes)
    // but still captured.
    let mut wrong = v.clone();
    wrong.status[0] ^= 1;
    let dir = tempfile::tempdir().unwrap();
    wrong.write_dir(&spec, dir.path()).unwrap();
    assert!(matches!(
        run_stream(&exe, dir.path(), 1, 0.3, 0.3, None, 100_000).unwrap(),
        StreamOutcome::StatusMismatch { .. }
    ));
    std::fs::remove_file(dir.path().join(STATUS_FILE)).unwrap();
    pass_of(&run_stream(&exe, dir.path(), 1, 0.3, 0.3, None, 100_000).unwrap());
    let (o, cap) = StreamRun::new(dir.path()).run_capture(&exe, &spec).unwrap();
    pass_of(&o);
    assert_eq!(cap.status, v.status);
}

#[test]
fn stream_without_out_or_count_file_is_an_error() {
    let spec = pass_spec();
    let exe = build_stream(&spec, &[fixture("axis_pass.v")]);
    let v = pass_vectors(5, 12);
    let dir = tempfile::tempdir().unwrap();
    v.to_capture().write_dir(&spec, dir.path()).unwrap();
    std::fs::remove_file(dir.path().join(count_file("m_axis"))).unwrap();
    for capture in [false, true] {
        let r = if capture {
            run_stream_capture(&exe, &spec, dir.path(), 1, 0.0, 0.0, 1_000).map(|x| x.0)
        } else {
            run_stream(&exe, dir.path(), 1, 0.0, 0.0, None, 1_000)
        };
        match r {
            Err(CosimError::Run { status, output, .. }) => {
                assert_eq!(status, "exit code 2");
                assert!(
                    output.contains("ERROR output stream m_axis: neither ")
                        && output.contains("out_m_axis.txt (expected beats) nor ")
                        && output.contains("count_m_axis.txt (number of beats to capture) exists"),
                    "{output}"
                );
            }
            other => panic!("expected a harness error, got {other:?}"),
        }
    }
    // A count of `script` without a control script is one too.
    std::fs::write(dir.path().join(count_file("m_axis")), "script\n").unwrap();
    match run_stream_capture(&exe, &spec, dir.path(), 1, 0.0, 0.0, 1_000) {
        Err(CosimError::Run { status, output, .. }) => {
            assert_eq!(status, "exit code 2");
            assert!(
                output.contains("ERROR output stream m_axis: capture until the control script ends (count `script`) needs a control script"),
                "{output}"
            );
        }
        other => panic!("expected a harness error, got {other:?}"),
    }
    // A malformed count file is a vector error too.
    std::fs::write(dir.path().join(count_file("m_axis")), "many\n").unwrap();
    match run_stream(&exe, dir.path(), 1, 0.0, 0.0, None, 1_000) {
        Err(CosimError::Run { output, .. }) => {
            assert!(output.contains("'many' is not a decimal number"), "{output}")
        }
        other => panic!("expected a harness error, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------
// The DSL simulator

/// Pass-through stream stages built with the DSL, one per channel
/// `s_axis_<ch>` -> `m_axis_<ch>`: one register with a combinational ready
/// path (`s_tready = !valid_q || m_tready`); the status output counts the
/// output handshakes of the first channel.
fn dsl_pass_channels(top: &str, channels: &[&str]) -> Design {
    let mut m = ModuleBuilder::new(top);
    let fields = [Field::new("x", Ty::u(16))];
    for (k, ch) in channels.iter().enumerate() {
        let s = stream_in(&mut m, ch, &fields, true, true);
        let out = stream_out(&mut m, ch, &fields, true, true);
        let valid = m.reg(&format!("{ch}_valid_q"), Ty::bit(), Some(0));
        let in_ready = !&valid.q() | &out.ready;
        m.assign(&s.ready, &in_ready);
        m.set_next(&valid, &s.valid);
        m.set_enable(&valid, &in_ready);
        let load = &in_ready & &s.valid;
        let data = m.register(&format!("{ch}_data_q"), &s.fields[0], Some(&load), None);
        let user = m.register(&format!("{ch}_user_q"), s.user.as_ref().unwrap(), Some(&load), None);
        let last = m.register(&format!("{ch}_last_q"), s.last.as_ref().unwrap(), Some(&load), None);
        out.drive(&mut m, &valid.q(), &[data], Some(&user), Some(&last));
        if k == 0 {
            let count = m.reg("count_q", Ty::u(32), Some(0));
            let inc = (&count.q() + &Val::uint(32, 1)).quantize(Ty::u(32), Round::Floor, Overflow::Wrap);
            m.set_next(&count, &inc);
            m.set_enable(&count, &(&valid.q() & &out.ready));
            m.output_val("beat_count", &count.q());
        }
    }
    m.finish().unwrap_or_else(|e| panic!("{e}"))
}

fn dsl_channels_spec(top: &str, channels: &[&str]) -> TbSpec {
    let mut s = TbSpec::new(top);
    for ch in channels {
        s.in_streams
            .push(StreamPort::new(format!("s_axis_{ch}"), 16).with_tuser().with_tlast());
        s.out_streams
            .push(StreamPort::new(format!("m_axis_{ch}"), 16).with_tuser().with_tlast());
    }
    s.status.push(ScalarPort::new("beat_count", 32));
    s
}

fn dsl_pass_design() -> Design {
    dsl_pass_channels("dsl_pass", &["data"])
}

fn dsl_pass_spec() -> TbSpec {
    dsl_channels_spec("dsl_pass", &["data"])
}

fn dsl_pass_exe(design: &Design, spec: &TbSpec) -> (tempfile::TempDir, PathBuf) {
    let rtl_dir = tempfile::tempdir().unwrap();
    let files: Vec<PathBuf> = emit_design(design, &EmitOptions::default())
        .into_iter()
        .map(|f| {
            let p = rtl_dir.path().join(&f.name);
            std::fs::write(&p, f.text).unwrap();
            p
        })
        .collect();
    let exe = build_stream(spec, &files);
    (rtl_dir, exe)
}

#[test]
fn dsl_capture_equals_verilator_capture() {
    let design = dsl_pass_design();
    let spec = dsl_pass_spec();
    let (_rtl, exe) = dsl_pass_exe(&design, &spec);
    let n = 150;
    let v = pass_vectors(n, 13);
    let dir = tempfile::tempdir().unwrap();
    let cv = v.to_capture();
    cv.write_dir(&spec, dir.path()).unwrap();
    for (seed, idle, stall) in [(1, 0.0, 0.0), (2, 0.3, 0.3), (3, 0.3, 0.3)] {
        let o = RunOptions { seed, idle, stall, max_cycles: 100_000, ..Default::default() };
        let (dsl, dsl_cap) = dslsim::run_stream_capture(&design, &spec, &cv.inputs, &cv.counts, &o).unwrap();
        let (ver, ver_cap) = run_stream_capture(&exe, &spec, dir.path(), seed, idle, stall, 100_000).unwrap();
        pass_of(&dsl);
        pass_of(&ver);
        assert_eq!(dsl_cap, ver_cap, "seed {seed}");
        assert_eq!(dsl_cap.beats, v.expected, "seed {seed}");
        assert_eq!(dsl_cap.status, vec![n as u128]);
        // The DSL capture written out is byte for byte the harness's.
        let out = tempfile::tempdir().unwrap();
        dsl_cap.write_dir(&spec, out.path()).unwrap();
        for name in [got_stream_file("m_axis_data"), GOT_STATUS_FILE.to_string()] {
            assert_eq!(bytes(out.path(), &name), bytes(dir.path(), &name), "{name}");
        }
        // Compare mode on the DSL simulator still agrees.
        let compared = dslsim::run_stream(&design, &spec, &v, &o).unwrap();
        assert_eq!(compared, dsl, "seed {seed}");
    }

    // Too few beats: both time out with all n captured; too many: both report
    // the same extra beat and capture the counted ones.
    for (count, idle_stall) in [(n as u64 + 1, 0.0), (n as u64 + 1, 0.3), (n as u64 - 1, 0.0), (n as u64 - 1, 0.3)] {
        let cv = CaptureVectors { inputs: v.inputs.clone(), counts: vec![count], ..Default::default() };
        cv.write_dir(&spec, dir.path()).unwrap();
        let o = RunOptions { seed: 5, idle: idle_stall, stall: idle_stall, max_cycles: 3_000, ..Default::default() };
        let (dsl, dsl_cap) = dslsim::run_stream_capture(&design, &spec, &cv.inputs, &cv.counts, &o).unwrap();
        let (ver, ver_cap) = run_stream_capture(&exe, &spec, dir.path(), 5, idle_stall, idle_stall, 3_000).unwrap();
        assert_eq!(dsl_cap.beats, ver_cap.beats, "count {count}");
        assert_eq!(dsl_cap.beats[0], v.expected[0][..n.min(count as usize)]);
        match (&dsl, &ver) {
            (
                StreamOutcome::Timeout { stream: s1, got: g1, expected: e1, .. },
                StreamOutcome::Timeout { stream: s2, got: g2, expected: e2, .. },
            ) => {
                assert_eq!(count, n as u64 + 1);
                assert_eq!((s1, g1, e1), (s2, g2, e2));
                assert_eq!((s1.as_str(), *g1, *e1), ("m_axis_data", n as u64, count));
                assert_eq!(dsl_cap.status, ver_cap.status);
            }
            (
                StreamOutcome::Mismatch { stream: s1, beat: b1, field: StreamField::Extra, got: g1, expected: None, .. },
                StreamOutcome::Mismatch { stream: s2, beat: b2, field: StreamField::Extra, got: g2, expected: None, .. },
            ) => {
                assert_eq!(count, n as u64 - 1);
                assert_eq!((s1, b1, g1), (s2, b2, g2));
                assert_eq!((*b1, g1.clone()), (count, v.expected[0][n - 1].tdata.clone()));
            }
            other => panic!("count {count}: {other:?}"),
        }
    }
}

#[test]
fn dsl_modes_mix_and_compare_mismatches() {
    let design = dsl_pass_design();
    let spec = dsl_pass_spec();
    let v = pass_vectors(20, 14);
    let o = RunOptions { seed: 3, idle: 0.3, stall: 0.3, max_cycles: 10_000, ..Default::default() };

    // A compared stream with a wrong tuser at beat 3.
    let mut bad = v.clone();
    bad.expected[0][3].tuser = !bad.expected[0][3].tuser;
    let m = dslsim::run_stream(&design, &spec, &bad, &o).unwrap();
    assert!(
        matches!(m, StreamOutcome::Mismatch { beat: 3, field: StreamField::Tuser, .. }),
        "{m}"
    );
    // The same through run_stream_with, which also returns what arrived.
    let (m2, cap) = dslsim::run_stream_with(
        &design,
        &spec,
        &bad.inputs,
        &[OutMode::Compare(&bad.expected[0])],
        Some(&bad.status),
        Default::default(),
        &o,
    )
    .unwrap();
    assert_eq!(m2, m);
    assert_eq!(cap.beats[0], v.expected[0][..4]);

    // A wrong status is a mismatch in compare mode, captured in capture mode.
    let mut wrong = v.clone();
    wrong.status[0] = 99u8.into();
    assert!(matches!(
        dslsim::run_stream(&design, &spec, &wrong, &o).unwrap(),
        StreamOutcome::StatusMismatch { ref expected, ref got, .. } if *expected == 99 && *got == 20
    ));
    let (p, cap) = dslsim::run_stream_with(&design, &spec, &v.inputs, &[OutMode::Capture(20)], None, Default::default(), &o).unwrap();
    pass_of(&p);
    assert_eq!(cap, Captured { beats: v.expected.clone(), status: vec![20u8.into()], ..Default::default() });
}

#[test]
fn compared_and_counted_streams_in_one_run() {
    let chans = ["a", "b"];
    let design = dsl_pass_channels("dsl_pass2", &chans);
    let spec = dsl_channels_spec("dsl_pass2", &chans);
    let (_rtl, exe) = dsl_pass_exe(&design, &spec);
    let (va, vb) = (pass_vectors(60, 15), pass_vectors(45, 16));
    // Stream a compared (out_ file, status.txt), stream b counted.
    let v = StreamVectors {
        inputs: vec![va.inputs[0].clone(), vb.inputs[0].clone()],
        expected: vec![va.expected[0].clone(), vb.expected[0].clone()],
        status: va.status.clone(),
        ..Default::default()
    };
    let dir = tempfile::tempdir().unwrap();
    v.write_dir(&spec, dir.path()).unwrap();
    std::fs::remove_file(dir.path().join(out_stream_file("m_axis_b"))).unwrap();
    std::fs::write(dir.path().join(count_file("m_axis_b")), "45\n").unwrap();

    // Without --capture only the counted stream is written.
    let o = run_stream(&exe, dir.path(), 6, 0.3, 0.3, None, 100_000).unwrap();
    pass_of(&o);
    assert!(!dir.path().join(got_stream_file("m_axis_a")).exists());
    assert!(!dir.path().join(GOT_STATUS_FILE).exists());
    let spec_b = TbSpec { out_streams: vec![spec.out_streams[1].clone()], status: vec![], ..spec.clone() };
    let got_b = Captured::read_dir(&spec_b, dir.path()).unwrap();
    assert_eq!(got_b.beats[0], vb.expected[0]);

    // With it, both streams and the status; the outcome is the same.
    let mut run = StreamRun::new(dir.path());
    run.bench.seed = 6;
    run.bench.idle = 0.3;
    run.bench.stall = 0.3;
    let (o2, cap) = run.run_capture(&exe, &spec).unwrap();
    assert_eq!(o2, o);
    assert_eq!(cap.beats, v.expected);
    assert_eq!(cap.status, va.status);

    // The DSL simulator with the same mix agrees on what arrived.
    let opts = RunOptions { seed: 6, idle: 0.3, stall: 0.3, max_cycles: 100_000, ..Default::default() };
    let (d, dcap) = dslsim::run_stream_with(
        &design,
        &spec,
        &v.inputs,
        &[OutMode::Compare(&v.expected[0]), OutMode::Capture(45)],
        Some(&v.status),
        Default::default(),
        &opts,
    )
    .unwrap();
    pass_of(&d);
    assert_eq!(dcap, cap);

    // A wrong compared beat fails the run; the counted stream keeps what it
    // received until then.
    let mut bad = v.expected[0].clone();
    bad[10].tdata ^= 1;
    std::fs::write(
        dir.path().join(out_stream_file("m_axis_a")),
        slamhdl_cosim::vectors::format_out_stream(&spec.out_streams[0], &bad).unwrap(),
    )
    .unwrap();
    let (o3, cap) = run.run_capture(&exe, &spec).unwrap();
    assert!(
        matches!(&o3, StreamOutcome::Mismatch { stream, beat: 10, field: StreamField::Tdata, .. } if stream == "m_axis_a"),
        "{o3}"
    );
    assert_eq!(cap.beats[0], v.expected[0][..11]);
    assert_eq!(cap.beats[1], vb.expected[0][..cap.beats[1].len()]);
}
