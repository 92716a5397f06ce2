//! The Icarus Verilog engine on the hand-written fixtures: the same results
//! as the Verilator harness (which runs the same random schedule for a
//! seed), failures reported at the right beat, and X state caught where
//! Verilator's two-state model reads it as 0.

use std::path::{Path, PathBuf};
use std::time::Instant;

use slamhdl_cosim::icarus::{self, Counts, IcarusRun};
use slamhdl_cosim::spec::{Harness, ScalarPort, StreamPort, TbSpec};
use slamhdl_cosim::vectors::{Beat, CaptureVectors, StreamVectors, Word};
use slamhdl_cosim::verilator::{self, build, test_cache_root, StreamField, StreamOutcome, StreamRun};
use slamhdl_cosim::CosimError;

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

fn add1_vectors(n: usize) -> StreamVectors {
    let mut r = SplitMix(3);
    let mut inputs = Vec::new();
    let mut expected = Vec::new();
    for i in 0..n {
        let d = match i {
            0 => (1u128 << 72) - 1,
            1 => (1u128 << 64) - 1,
            2 => (1u128 << 32) - 1,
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
    StreamVectors {
        inputs: vec![inputs],
        expected: vec![expected],
        status: vec![last_tag],
        ..Default::default()
    }
}

/// An Icarus run in a fresh directory (kept under the tempdir).
fn iv(
    rtl: &[PathBuf],
    spec: &TbSpec,
    v: &StreamVectors,
    dir: &Path,
    seed: u64,
    idle: f64,
    stall: f64,
) -> StreamOutcome {
    let t = Instant::now();
    let o = icarus::run_stream(rtl, spec, v, dir, seed, idle, stall, 100_000)
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "icarus {} seed {seed} idle {idle} stall {stall}: {o} ({:?})",
        spec.top,
        t.elapsed()
    );
    o
}

/// The Verilator harness on the same vectors (its build is cached).
fn ver(
    rtl: &[PathBuf],
    spec: &TbSpec,
    v: &StreamVectors,
    seed: u64,
    idle: f64,
    stall: f64,
) -> StreamOutcome {
    let exe = build(&Harness::Stream(spec.clone()), rtl, &test_cache_root())
        .unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    v.write_dir(spec, dir.path()).unwrap();
    verilator::run_stream(&exe, dir.path(), seed, idle, stall, None, 100_000)
        .unwrap_or_else(|e| panic!("{e}"))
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
fn pass_through_passes_and_agrees_with_verilator() {
    let spec = pass_spec("axis_pass");
    let rtl = [fixture("axis_pass.v")];
    let n = 50;
    let v = pass_vectors(n, 1);
    let dir = tempfile::tempdir().unwrap();
    let o = iv(&rtl, &spec, &v, dir.path(), 1, 0.0, 0.0);
    let (cycles, first_in, last_out, in_beats, out_beats) = pass_of(&o);
    assert_eq!((first_in, last_out), (Some(0), Some(n as u64)));
    assert_eq!(cycles, n as u64 + 1 + 64);
    assert_eq!((in_beats, out_beats), (n as u64, n as u64));
    // stall-free first_in / last_out (and everything else) as Verilator
    assert_eq!(o, ver(&rtl, &spec, &v, 1, 0.0, 0.0));

    // Random idle and stall: PASS, and the harness's exact schedule.
    let v = pass_vectors(200, 2);
    let dir = tempfile::tempdir().unwrap();
    let mut cycles_seen = vec![];
    for seed in [1, 4, 8] {
        let o = iv(&rtl, &spec, &v, dir.path(), seed, 0.3, 0.3);
        let (cycles, ..) = pass_of(&o);
        assert!(cycles > 200 + 65, "seed {seed}: stalls must cost cycles");
        assert_eq!(o, ver(&rtl, &spec, &v, seed, 0.3, 0.3), "seed {seed}");
        cycles_seen.push(cycles);
    }
    cycles_seen.dedup();
    assert!(cycles_seen.len() > 1);
}

#[test]
fn compile_is_reused_and_plusargs_work_by_hand() {
    let spec = pass_spec("axis_pass");
    let rtl = [fixture("axis_pass.v")];
    let v = pass_vectors(40, 9);
    let dir = tempfile::tempdir().unwrap();
    let counts = icarus::write_hex_files(&spec, &v, dir.path()).unwrap();
    assert_eq!(
        counts,
        Counts {
            inputs: vec![40],
            expected: vec![40],
            ..Default::default()
        }
    );
    let t = Instant::now();
    let c = icarus::compile(&rtl, &spec, &counts, dir.path()).unwrap();
    eprintln!("iverilog compile of axis_pass: {:?}", t.elapsed());
    assert!(!c.reused);
    let again = icarus::compile(&rtl, &spec, &counts, dir.path()).unwrap();
    assert!(again.reused);
    assert_eq!(again.sim, c.sim);
    // The hex files: a header comment, then one packed word per beat.
    let text = std::fs::read_to_string(dir.path().join("icarus_in_s_axis.hex")).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("// slamhdl-cosim icarus input stream s_axis: 40 words of 18 bits: [15:0] tdata, [16] tuser, [17] tlast"));
    let b = &v.inputs[0][3];
    let word = (b.tlast as u32) << 17 | (b.tuser as u32) << 16 | b.tdata.low_u128() as u32;
    assert_eq!(lines.nth(3).unwrap(), format!("{word:05x}"));
    // The ordinary vector files are there too: Verilator runs the same dir.
    assert!(dir.path().join("in_s_axis.txt").is_file());

    // vvp by hand with permille probabilities and the default seed.
    let out = std::process::Command::new("vvp")
        .arg("-n")
        .arg(&c.sim)
        .arg("+idle_permille=300")
        .arg("+stall_permille=300")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let slamhdl_cosim::bench::ResultLine { outcome: o, line, unknown } =
        slamhdl_cosim::bench::parse_stream_result(&stdout).expect(&stdout);
    assert!(o.is_pass(), "{line}");
    assert!(!unknown);
    assert!(line.ends_with(" seed=1"), "{line}");
    // ... which is the same schedule as idle = stall = 0.3 through the API.
    let r = icarus::run(&IcarusRun { seed: 1, idle: 0.3, stall: 0.3, ..Default::default() }, &spec, &c.sim, dir.path()).unwrap();
    assert_eq!(r.line, line);
    assert!(r.outcome.is_pass());

    // A vector file the bench cannot read is an error, not an outcome.
    std::fs::remove_file(dir.path().join("icarus_out_m_axis.hex")).unwrap();
    match icarus::run(&IcarusRun::default(), &spec, &c.sim, dir.path()) {
        Err(CosimError::Run { output, .. }) => assert!(output.contains("ERROR"), "{output}"),
        other => panic!("expected a run error, got {other:?}"),
    }
}

#[test]
fn wide_add1_with_sideband_and_status() {
    let spec = add1_spec();
    let rtl = [fixture("axis_add1.v")];
    let n = 120;
    let v = add1_vectors(n);
    let dir = tempfile::tempdir().unwrap();
    let o = iv(&rtl, &spec, &v, dir.path(), 1, 0.0, 0.0);
    let (_, first_in, last_out, _, _) = pass_of(&o);
    assert_eq!((first_in, last_out), (Some(0), Some(n as u64)));
    assert_eq!(o, ver(&rtl, &spec, &v, 1, 0.0, 0.0));
    for seed in [11, 12] {
        let o = iv(&rtl, &spec, &v, dir.path(), seed, 0.3, 0.3);
        pass_of(&o);
        assert_eq!(o, ver(&rtl, &spec, &v, seed, 0.3, 0.3), "seed {seed}");
    }

    // A corrupted expectation at beat 7 is caught at that beat (stall-free:
    // it leaves at cycle 8), exactly as Verilator reports it.
    let mut bad = v.clone();
    bad.expected[0][7].tdata ^= 1 << 70;
    let dir_bad = tempfile::tempdir().unwrap();
    let o = iv(&rtl, &spec, &bad, dir_bad.path(), 4, 0.0, 0.0);
    let want = StreamOutcome::Mismatch {
        stream: "m_axis".into(),
        beat: 7,
        cycle: 8,
        field: StreamField::Tdata,
        expected: Some(bad.expected[0][7].tdata.clone()),
        got: v.expected[0][7].tdata.clone(),
        seed: 4,
        fst: None,
    };
    assert_eq!(o, want);
    assert_eq!(ver(&rtl, &spec, &bad, 4, 0.0, 0.0), want);
    // ... and under idle and stall at the same beat.
    let o = iv(&rtl, &spec, &bad, dir_bad.path(), 5, 0.3, 0.3);
    assert!(
        matches!(
            o,
            StreamOutcome::Mismatch {
                beat: 7,
                field: StreamField::Tdata,
                ..
            }
        ),
        "{o}"
    );
    assert_eq!(o, ver(&rtl, &spec, &bad, 5, 0.3, 0.3));

    // The status output is checked.
    let mut bad = v.clone();
    bad.status[0] ^= 0x80_0000_0000;
    let o = iv(&rtl, &spec, &bad, dir_bad.path(), 1, 0.0, 0.0);
    match &o {
        StreamOutcome::StatusMismatch {
            name,
            expected,
            got,
            ..
        } => {
            assert_eq!(name, "last_tag");
            assert_eq!((expected, got), (&bad.status[0], &v.status[0]));
        }
        other => panic!("expected a status mismatch, got {other}"),
    }
    assert_eq!(o, ver(&rtl, &spec, &bad, 1, 0.0, 0.0));
}

#[test]
fn broken_register_drops_a_beat_under_back_pressure() {
    let spec = pass_spec("axis_pass_broken");
    let rtl = [fixture("axis_pass_broken.v")];
    let n = 100;
    let v = pass_vectors(n, 5);
    let dir = tempfile::tempdir().unwrap();
    let o = iv(&rtl, &spec, &v, dir.path(), 1, 0.0, 0.0);
    let (_, first_in, last_out, _, _) = pass_of(&o);
    let vo = ver(&rtl, &spec, &v, 1, 0.0, 0.0);
    assert_eq!((first_in, last_out), (pass_of(&vo).1, pass_of(&vo).2));
    assert_eq!(o, vo);

    for seed in [3, 6] {
        let vcd = dir.path().join(format!("broken_{seed}.vcd"));
        let run = IcarusRun {
            seed,
            idle: 0.0,
            stall: 0.3,
            trace: Some(vcd.clone()),
            ..Default::default()
        };
        let r = icarus::run_stream_with(&rtl, &spec, &v, dir.path(), &run).unwrap();
        eprintln!("icarus broken seed {seed}: {} ({:.2} s)", r.line, r.seconds);
        match &r.outcome {
            StreamOutcome::Mismatch {
                stream,
                beat,
                field,
                expected,
                got,
                seed: s,
                fst,
                ..
            } => {
                assert_eq!(stream, "m_axis");
                assert_eq!(*s, seed);
                assert_eq!(*field, StreamField::Tdata);
                let b = *beat as usize;
                assert_eq!(*expected, Some(v.expected[0][b].tdata.clone()));
                assert!(
                    v.expected[0][b + 1..].iter().any(|e| e.tdata == *got),
                    "got {got:#x} is a later beat"
                );
                assert_eq!(fst.as_deref(), Some(vcd.as_path()));
                let text = std::fs::read_to_string(&vcd).unwrap();
                assert!(text.contains("$enddefinitions"), "a VCD file");
                assert!(text.contains("m_axis_tready"));
                // The dump goes on for 16 cycles past the failing one
                // (cycle c ends at time 10c + 30).
                let last_time: u64 = text
                    .lines()
                    .filter_map(|l| l.strip_prefix('#')?.parse().ok())
                    .max()
                    .unwrap();
                let StreamOutcome::Mismatch { cycle, .. } = &r.outcome else {
                    unreachable!()
                };
                assert!(
                    last_time >= 10 * (cycle + 16) + 20,
                    "VCD ends at {last_time}, failure in cycle {cycle}"
                );
            }
            other => panic!("expected a tdata mismatch with a VCD, got {other}"),
        }
        // The same failure, word for word, as Verilator's for the seed.
        let strip = |o: &StreamOutcome| o.to_string().split(" (FST").next().unwrap().to_string();
        assert_eq!(
            strip(&r.outcome),
            strip(&ver(&rtl, &spec, &v, seed, 0.0, 0.3))
        );
    }
}

#[test]
fn tuser_mismatch_extra_beat_and_timeout() {
    let spec = pass_spec("axis_pass");
    let rtl = [fixture("axis_pass.v")];
    let n = 30;
    let v = pass_vectors(n, 4);
    let dir = tempfile::tempdir().unwrap();

    let mut bad = v.clone();
    bad.expected[0][3].tuser = !bad.expected[0][3].tuser;
    let o = iv(&rtl, &spec, &bad, dir.path(), 9, 0.0, 0.0);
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

    let mut short = v.clone();
    short.expected[0].pop();
    short.status[0] = (n as u128 - 1).into();
    for (idle, stall) in [(0.0, 0.0), (0.3, 0.3)] {
        let o = iv(&rtl, &spec, &short, dir.path(), 2, idle, stall);
        match &o {
            StreamOutcome::Mismatch {
                beat,
                field: StreamField::Extra,
                expected: None,
                got,
                ..
            } => {
                assert_eq!(*beat, n as u64 - 1);
                assert_eq!(*got, v.expected[0][n - 1].tdata);
            }
            other => panic!("expected an extra beat, got {other}"),
        }
        assert_eq!(o, ver(&rtl, &spec, &short, 2, idle, stall));
    }

    let mut long = v.clone();
    long.expected[0].push(Beat::new(0x1234));
    let o = icarus::run_stream(&rtl, &spec, &long, dir.path(), 2, 0.0, 0.0, 500).unwrap();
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
fn unstable_master_is_a_protocol_violation() {
    let mut spec = TbSpec::new("axis_unstable");
    spec.in_streams.push(StreamPort::new("s_axis", 16));
    spec.out_streams.push(StreamPort::new("m_axis", 16));
    let rtl = [fixture("axis_unstable.v")];
    let beats: Vec<Beat> = (0..40u128).map(|i| Beat::new(i * 3)).collect();
    let v = StreamVectors {
        inputs: vec![beats.clone()],
        expected: vec![beats],
        status: vec![],
        ..Default::default()
    };
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(pass_of(&iv(&rtl, &spec, &v, dir.path(), 1, 0.0, 0.0)).4, 40);
    let o = iv(&rtl, &spec, &v, dir.path(), 1, 0.0, 0.5);
    match &o {
        StreamOutcome::Protocol {
            stream,
            beat,
            field: StreamField::Tdata,
            expected,
            got,
            ..
        } => {
            assert_eq!(stream, "m_axis");
            assert_eq!(*expected, v.expected[0][*beat as usize].tdata);
            assert_eq!(got.low_u128(), expected.low_u128() + 1);
        }
        other => panic!("expected a protocol violation, got {other}"),
    }
    assert_eq!(o, ver(&rtl, &spec, &v, 1, 0.0, 0.5));
}

/// A register stage with a bug Verilator cannot see: `out_valid` is reset
/// but `junk`, xor-ed into the data, is never initialised (it is written
/// only after a beat 0xdead), and `s_axis_tready` comes from an
/// unreset register in the `UNRESET_READY` variant.
fn x_fixture(dir: &Path, name: &str, unreset_ready: bool) -> PathBuf {
    let ready = if unreset_ready {
        "    reg ready_q;\n    always @(posedge aclk) if (s_axis_tvalid) ready_q <= 1'b1;\n    assign s_axis_tready = ready_q;\n"
    } else {
        "    assign s_axis_tready = !out_valid || m_axis_tready;\n"
    };
    let text = format!(
        "`default_nettype none\n\
         module {name} (\n\
         \x20   input  wire        aclk,\n\
         \x20   input  wire        aresetn,\n\
         \x20   input  wire [15:0] s_axis_tdata,\n\
         \x20   input  wire        s_axis_tvalid,\n\
         \x20   output wire        s_axis_tready,\n\
         \x20   output wire [15:0] m_axis_tdata,\n\
         \x20   output wire        m_axis_tvalid,\n\
         \x20   input  wire        m_axis_tready\n\
         );\n\
         \x20   reg [15:0] data_q;\n\
         \x20   reg [15:0] junk;\n\
         \x20   reg        out_valid;\n\
         {ready}\
         \x20   always @(posedge aclk) begin\n\
         \x20       if (!aresetn) out_valid <= 1'b0;\n\
         \x20       else if (!out_valid || m_axis_tready) begin\n\
         \x20           out_valid <= s_axis_tvalid && s_axis_tready;\n\
         \x20           if (s_axis_tvalid) data_q <= s_axis_tdata;\n\
         \x20       end\n\
         \x20       if (s_axis_tvalid && s_axis_tdata == 16'hdead) junk <= 16'h0000;\n\
         \x20   end\n\
         \x20   assign m_axis_tdata  = data_q ^ (junk & 16'h0f00);\n\
         \x20   assign m_axis_tvalid = out_valid;\n\
         endmodule\n\
         `default_nettype wire\n"
    );
    let p = dir.join(format!("{name}.v"));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn uninitialised_state_is_caught_where_verilator_reads_zero() {
    let rtl_dir = tempfile::tempdir().unwrap();
    let beats: Vec<Beat> = (0..20u128).map(|i| Beat::new(0x1000 + i)).collect();
    let v = StreamVectors {
        inputs: vec![beats.clone()],
        expected: vec![beats],
        status: vec![],
        ..Default::default()
    };

    let mut spec = TbSpec::new("axis_xdata");
    spec.in_streams.push(StreamPort::new("s_axis", 16));
    spec.out_streams.push(StreamPort::new("m_axis", 16));
    let rtl = [x_fixture(rtl_dir.path(), "axis_xdata", false)];
    // Verilator (two-state, X read as 0) passes ...
    assert!(ver(&rtl, &spec, &v, 1, 0.2, 0.3).is_pass());
    // ... Icarus reports the first beat, with the unknown bits.
    let dir = tempfile::tempdir().unwrap();
    let r = icarus::run_stream_with(&rtl, &spec, &v, dir.path(), &IcarusRun::default()).unwrap();
    eprintln!("{}", r.line);
    assert!(r.unknown);
    assert!(
        r.line.starts_with(
            "MISMATCH stream=m_axis beat=0 cycle=1 field=tdata expected=1000 got=1x00 seed=1"
        ),
        "{}",
        r.line
    );
    assert_eq!(
        r.outcome,
        StreamOutcome::Mismatch {
            stream: "m_axis".into(),
            beat: 0,
            cycle: 1,
            field: StreamField::Tdata,
            expected: Some(0x1000u32.into()),
            got: 0x1000u32.into(),
            seed: 1,
            fst: None,
        }
    );

    // An input's tready that is X while a beat is presented.
    let mut spec = TbSpec::new("axis_xready");
    spec.in_streams.push(StreamPort::new("s_axis", 16));
    spec.out_streams.push(StreamPort::new("m_axis", 16));
    let rtl = [x_fixture(rtl_dir.path(), "axis_xready", true)];
    let dir = tempfile::tempdir().unwrap();
    let r = icarus::run_stream_with(&rtl, &spec, &v, dir.path(), &IcarusRun::default()).unwrap();
    eprintln!("{}", r.line);
    assert!(r.unknown);
    assert_eq!(
        r.line,
        "PROTOCOL stream=s_axis beat=0 cycle=0 field=tready expected=0 got=x seed=1"
    );
    assert!(matches!(
        r.outcome,
        StreamOutcome::Protocol {
            beat: 0,
            cycle: 0,
            field: StreamField::Tvalid,
            ..
        }
    ));
}

#[test]
fn compiler_messages_fail_the_compile() {
    // A spec width that disagrees with the Verilog port: iverilog warns
    // about the padded port, and no warning is waived.
    let mut wrong = pass_spec("axis_pass");
    wrong.in_streams[0].tdata_width = 8;
    let beats: Vec<Beat> = (0..4).map(Beat::new).collect();
    let v = StreamVectors {
        inputs: vec![beats.clone()],
        expected: vec![beats],
        status: vec![4u8.into()],
        ..Default::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let err = icarus::run_stream(
        &[fixture("axis_pass.v")],
        &wrong,
        &v,
        dir.path(),
        1,
        0.0,
        0.0,
        1000,
    )
    .unwrap_err();
    match &err {
        CosimError::Build { top, tail, log } => {
            assert_eq!(top, "axis_pass");
            assert!(tail.contains("s_axis_tdata"), "{tail}");
            assert!(log.is_file());
        }
        other => panic!("expected a build error, got {other}"),
    }
    eprintln!("{err}");
    // A syntax error.
    let bad = dir.path().join("bad.v");
    std::fs::write(
        &bad,
        "module axis_pass(input wire aclk); assign = ; endmodule\n",
    )
    .unwrap();
    let err = icarus::run_stream(
        &[bad],
        &pass_spec("axis_pass"),
        &pass_vectors(4, 1),
        dir.path(),
        1,
        0.0,
        0.0,
        1000,
    )
    .unwrap_err();
    assert!(matches!(err, CosimError::Build { .. }), "{err}");
    // A DUT named like the bench is refused.
    let err = icarus::compile(
        &[fixture("axis_pass.v")],
        &pass_spec("tb"),
        &Counts::of(&v),
        dir.path(),
    )
    .unwrap_err();
    assert!(matches!(err, CosimError::Spec(_)), "{err}");
}

#[test]
fn empty_streams() {
    let spec = pass_spec("axis_pass");
    let rtl = [fixture("axis_pass.v")];
    let dir = tempfile::tempdir().unwrap();
    // Nothing in, nothing out: PASS after the drain, no handshake at all.
    let none = StreamVectors {
        inputs: vec![vec![]],
        expected: vec![vec![]],
        status: vec![Word::ZERO],
        ..Default::default()
    };
    let o = iv(&rtl, &spec, &none, dir.path(), 1, 0.0, 0.0);
    assert_eq!(
        o,
        StreamOutcome::Pass {
            cycles: 65,
            first_in: None,
            last_out: None,
            in_beats: 0,
            out_beats: 0
        }
    );
    assert_eq!(o, ver(&rtl, &spec, &none, 1, 0.0, 0.0));
    // Beats in, none expected: the first one is extra.
    let mut extra = pass_vectors(3, 1);
    extra.expected[0].clear();
    let o = iv(&rtl, &spec, &extra, dir.path(), 1, 0.0, 0.0);
    assert!(
        matches!(
            o,
            StreamOutcome::Mismatch {
                beat: 0,
                cycle: 1,
                field: StreamField::Extra,
                ..
            }
        ),
        "{o}"
    );
    assert_eq!(o, ver(&rtl, &spec, &extra, 1, 0.0, 0.0));
}

#[test]
fn capture_mode_on_icarus_matches_verilator() {
    let spec = add1_spec();
    let rtl = [fixture("axis_add1.v")];
    let v = add1_vectors(40);
    let o = IcarusRun { seed: 3, idle: 0.3, stall: 0.3, capture: true, ..Default::default() };

    // Counted streams: every beat and the status captured, nothing compared.
    let cv = CaptureVectors { inputs: v.inputs.clone(), counts: vec![40], ..Default::default() };
    let dir = tempfile::tempdir().unwrap();
    let r = icarus::run_stream_capture(&rtl, &spec, &cv, dir.path(), &o).unwrap();
    pass_of(&r.outcome);
    assert_eq!(r.captured.beats, v.expected);
    assert_eq!(r.captured.status, v.status);
    let exe = build(&Harness::Stream(spec.clone()), &rtl, &test_cache_root()).unwrap();
    let vdir = tempfile::tempdir().unwrap();
    cv.write_dir(&spec, vdir.path()).unwrap();
    let (vo, vcap) = StreamRun { vectors: vdir.path().to_path_buf(), bench: o.clone() }.run_capture(&exe, &spec).unwrap();
    assert_eq!(r.outcome, vo);
    assert_eq!(r.captured, vcap);

    // Compared streams with capture on: received beats up to and including
    // the first mismatching one, as the harness's --capture.
    let mut bad = v.clone();
    bad.expected[0][7].tdata ^= 1;
    let dir = tempfile::tempdir().unwrap();
    let r = icarus::run_stream_with(&rtl, &spec, &bad, dir.path(), &o).unwrap();
    assert!(matches!(r.outcome, StreamOutcome::Mismatch { beat: 7, .. }), "{}", r.line);
    assert_eq!(r.captured.beats[0], v.expected[0][..8]);
    // One counted beat too few: the 40th is extra.
    let dir = tempfile::tempdir().unwrap();
    let short = CaptureVectors { inputs: v.inputs.clone(), counts: vec![39], ..Default::default() };
    let r = icarus::run_stream_capture(&rtl, &spec, &short, dir.path(), &o).unwrap();
    assert!(matches!(r.outcome, StreamOutcome::Mismatch { field: StreamField::Extra, beat: 39, .. }), "{}", r.line);
}
