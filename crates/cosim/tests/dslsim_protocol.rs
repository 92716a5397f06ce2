//! The DSL simulator's stream bench checks the AXI4-Stream stability rule
//! like the other engines: a master whose stalled beat drifts (the DSL twin
//! of `fixtures/axis_unstable.v`) is a `PROTOCOL` failure, with the same
//! report as Verilator for the same seed (the engines share one schedule).

use slamhdl_cosim::dslsim::{self, RunOptions};
use slamhdl_cosim::spec::{Harness, StreamPort, TbSpec};
use slamhdl_cosim::vectors::{Beat, StreamVectors};
use slamhdl_cosim::verilator::{build, run_stream, test_cache_root, StreamField, StreamOutcome};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::verilog::{emit_design, EmitOptions};
use slamhdl_hdl::{mux, ModuleBuilder, Ty, Val};

/// A register stage whose presented data drifts by one per stalled cycle.
fn unstable() -> Design {
    let mut m = ModuleBuilder::new("axis_unstable_dsl");
    let s_data = m.input("s_axis_tdata", Ty::u(16));
    let s_valid = m.input("s_axis_tvalid", Ty::bit());
    let s_ready = m.output("s_axis_tready", Ty::bit());
    let m_data = m.output("m_axis_tdata", Ty::u(16));
    let m_valid = m.output("m_axis_tvalid", Ty::bit());
    let m_ready = m.input("m_axis_tready", Ty::bit());
    let valid_q = m.reg("valid_q", Ty::bit(), Some(0));
    let data_q = m.reg("data_q", Ty::u(16), Some(0));
    let stalled = m.reg("stalled", Ty::u(16), Some(0));
    let in_ready = &!&valid_q.q() | &m_ready;
    m.set_next(&valid_q, &mux(&in_ready, &s_valid, &valid_q.q()));
    m.set_next(&data_q, &mux(&(&in_ready & &s_valid), &s_data, &data_q.q()));
    let stall_now = &valid_q.q() & &!&m_ready;
    let inc = (&stalled.q() + &Val::uint(1, 1)).bits(0, 16);
    m.set_next(&stalled, &mux(&stall_now, &inc, &Val::uint(16, 0)));
    m.assign(&s_ready, &in_ready);
    m.assign(&m_data, &(&data_q.q() + &stalled.q()).bits(0, 16));
    m.assign(&m_valid, &valid_q.q());
    m.finish().unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_drifting_stalled_beat_is_a_protocol_failure_on_the_dsl_simulator_as_on_verilator() {
    let d = unstable();
    let mut spec = TbSpec::new("axis_unstable_dsl");
    spec.in_streams.push(StreamPort::new("s_axis", 16));
    spec.out_streams.push(StreamPort::new("m_axis", 16));
    let beats: Vec<Beat> = (0..40u128).map(|i| Beat::new(i * 3)).collect();
    let v = StreamVectors { inputs: vec![beats.clone()], expected: vec![beats], status: vec![], ..Default::default() };
    let opts = |stall: f64| RunOptions { seed: 1, stall, max_cycles: 10_000, ..Default::default() };

    // without stalls the beats are right
    assert!(matches!(dslsim::run_stream(&d, &spec, &v, &opts(0.0)).unwrap(), StreamOutcome::Pass { out_beats: 40, .. }));
    let sim = dslsim::run_stream(&d, &spec, &v, &opts(0.5)).unwrap();
    match &sim {
        StreamOutcome::Protocol { stream, beat, field: StreamField::Tdata, expected, got, .. } => {
            assert_eq!(stream, "m_axis");
            assert_eq!(*expected, v.expected[0][*beat as usize].tdata);
            assert_eq!(got.low_u128(), expected.low_u128() + 1);
        }
        other => panic!("expected a protocol violation, got {other}"),
    }

    // the emitted Verilog on Verilator, same seed: the same report
    let dir = tempfile::tempdir().unwrap();
    let mut files = vec![];
    for f in emit_design(&d, &EmitOptions::default()) {
        let p = dir.path().join(&f.name);
        std::fs::write(&p, &f.text).unwrap();
        files.push(p);
    }
    let exe = build(&Harness::Stream(spec.clone()), &files, &test_cache_root()).unwrap_or_else(|e| panic!("{e}"));
    let vdir = tempfile::tempdir().unwrap();
    v.write_dir(&spec, vdir.path()).unwrap();
    let ver = run_stream(&exe, vdir.path(), 1, 0.0, 0.5, None, 10_000).unwrap();
    assert_eq!(sim, ver);

    // with `trace`, the failed run is repeated with a VCD of every signal
    let wave = dir.path().join("fail.vcd");
    let traced = dslsim::run_stream(&d, &spec, &v, &RunOptions { trace: Some(wave.clone()), ..opts(0.5) }).unwrap();
    assert_eq!(traced.fst(), Some(wave.as_path()));
    assert_eq!(traced.clone().with_waveform(None), sim);
    let text = std::fs::read_to_string(&wave).unwrap();
    assert!(text.contains("$scope module axis_unstable_dsl $end"), "{text}");
    for sig in ["m_axis_tdata", "m_axis_tready", "stalled", "valid_q"] {
        assert!(text.contains(&format!(" {sig} $end")), "{sig} is in the VCD");
    }
    let StreamOutcome::Protocol { cycle, .. } = sim else { unreachable!() };
    assert!(text.contains(&format!("\n#{}\n", cycle + 16)) && !text.contains(&format!("\n#{}\n", cycle + 17)));
}
