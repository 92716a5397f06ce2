//! The control script of the stream bench (`slamhdl_cosim::control`) on
//! the three engines: a top with streams and a control interface
//! (`ctl_scale`, see `slamhdl_verify::control_bench`) is driven and
//! checked in one run; the DSL simulator, Verilator and Icarus give the
//! same result line, the same samples, and the same failures for scripts
//! that must fail.

use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::{Beat, StreamOutcome, StreamVectors};
use slamhdl_verify::control_bench::{control_three_engines, scale_design, scale_tb, script};

/// Packets of `(scale, beats)`: the input beats (x = 1, 2, ...; `tlast` on
/// each packet's last) and the expected outputs `x * scale`.
fn packets(p: &[(u128, u128)]) -> (Vec<Beat>, Vec<Beat>) {
    let (mut ins, mut outs) = (vec![], vec![]);
    let mut x = 1u128;
    for &(scale, n) in p {
        for i in 0..n {
            let last = i + 1 == n;
            ins.push(Beat::new(x % 256).with_tlast(last));
            outs.push(Beat::new((x % 256) * scale).with_tlast(last));
            x += 7;
        }
    }
    (ins, outs)
}

fn vectors(p: &[(u128, u128)], control: ControlScript) -> StreamVectors {
    let (ins, outs) = packets(p);
    StreamVectors { inputs: vec![ins], expected: vec![outs], control, ..Default::default() }
}

#[test]
fn packets_driven_by_the_script_agree_on_three_engines() {
    let td = scale_design();
    let spec = scale_tb(&td);
    assert_eq!(spec.control_in.len(), 2);
    assert_eq!(spec.control_out.len(), 3);
    let p = [(3, 10), (5, 6), (255, 1)];
    let v = vectors(&p, script(&p));
    for run in [(1, 0.0, 0.0), (2, 0.3, 0.3), (3, 0.6, 0.2), (4, 0.1, 0.7)] {
        let [sim, ver, ica] = control_three_engines(&td, &spec, &v, run);
        assert!(ver.0.is_pass(), "{run:?}: Verilator: {}", ver.0);
        assert_eq!(sim, ver, "{run:?}: the DSL simulator and Verilator disagree");
        assert_eq!(ica, ver, "{run:?}: Icarus and Verilator disagree");
        // every packet's `sample count` (step 8 of each 9-step packet)
        assert_eq!(ver.1, vec![(8, 10u8.into()), (17, 6u8.into()), (26, 1u8.into())], "{run:?}");
    }
}

#[test]
fn beat_events_and_register_timing() {
    // `in_beats` ends at the look point of the cycle whose edge takes the
    // 4th beat: `count` (a register) still shows 3 there and 4 a cycle later.
    let td = scale_design();
    let spec = scale_tb(&td);
    let p = [(2, 6)];
    let steps = vec![
        Step::set("scale", 2),
        Step::set("start", 1),
        Step::wait(1),
        Step::set("start", 0),
        Step::in_beats("s_axis_x", 4),
        Step::expect("count", 3),
        Step::wait(1),
        Step::expect("count", 4),
        Step::out_beats("m_axis_y", 6),
        Step::expect("done", 1),
        Step::sample("count"),
    ];
    let v = vectors(&p, ControlScript::new(steps));
    for run in [(5, 0.0, 0.0), (6, 0.0, 0.5)] {
        let [sim, ver, ica] = control_three_engines(&td, &spec, &v, run);
        assert!(ver.0.is_pass(), "{run:?}: {}", ver.0);
        assert_eq!(sim, ver, "{run:?}");
        assert_eq!(ica, ver, "{run:?}");
        assert_eq!(ver.1, vec![(10, 6u8.into())]);
    }
}

#[test]
fn failing_scripts_fail_the_same_way_on_three_engines() {
    let td = scale_design();
    let spec = scale_tb(&td);
    let p = [(3, 4)];
    // a wrong count: MISMATCH control=6 port=count
    let mut wrong = script(&p);
    wrong.steps[6] = Step::expect("count", 5);
    // `done` never rises without `start`: the until's own timeout
    let never = ControlScript::new(vec![Step::until("done", 1, 50)]);
    // waiting for a beat that never comes: TIMEOUT at max_cycles names the step
    let stuck = ControlScript::new(vec![Step::in_beats("s_axis_x", 1)]);
    for (what, control) in [("wrong", wrong), ("never", never), ("stuck", stuck)] {
        let v = vectors(&p, control);
        let [sim, ver, ica] = control_three_engines(&td, &spec, &v, (9, 0.2, 0.2));
        assert_eq!(sim.0, ver.0, "{what}: the DSL simulator and Verilator disagree");
        assert_eq!(ica.0, ver.0, "{what}: Icarus and Verilator disagree");
        match (what, &ver.0) {
            ("wrong", StreamOutcome::ControlMismatch { step: 6, port, expected, got, .. }) if *expected == 5 && *got == 4 => {
                assert_eq!(port, "count")
            }
            ("never", StreamOutcome::ControlTimeout { step: 0, op, cycle: 49, .. }) => assert_eq!(op, "until"),
            ("stuck", StreamOutcome::Timeout { stream, got: 0, .. }) => assert_eq!(stream, "m_axis_y"),
            (w, o) => panic!("{w}: unexpected outcome {o}"),
        }
    }
}

#[test]
fn a_script_that_does_not_fit_the_spec_is_refused_before_any_run() {
    let td = scale_design();
    let spec = scale_tb(&td);
    let bad = ControlScript::new(vec![Step::set("busy", 1)]);
    let err = vectors(&[(1, 1)], bad).write_dir(&spec, &slamhdl_verify::scratch("control_bad")).unwrap_err();
    assert!(err.to_string().contains("`busy` is not a control input"), "{err}");
}

/// Capture "until the script ends" (`UNTIL_SCRIPT`, a count file holding
/// `script`): no beat count is given, every beat of `m_axis_y` is captured
/// until the script finished and the drain brought no more. The last
/// packet's last beat leaves the output stage after `done`, so with stalls
/// it often comes after the script's end, in the drain, which starts again.
/// The three engines capture exactly the design's beats, and the run ends
/// at the cycle of the compare run with the same schedule.
#[test]
fn capture_until_the_script_ends_on_three_engines() {
    use slamhdl_cosim::vectors::UNTIL_SCRIPT;
    use slamhdl_cosim::{BenchOptions, CaptureVectors};
    use slamhdl_verify::control_bench::capture_three_engines;
    let td = scale_design();
    let spec = scale_tb(&td);
    let p = [(3, 10), (5, 6), (255, 1)];
    let (ins, outs) = packets(&p);
    let compare = vectors(&p, script(&p));
    let cv = CaptureVectors { inputs: vec![ins], counts: vec![UNTIL_SCRIPT], control: script(&p), memory: None };
    for run in [(11, 0.0, 0.0), (12, 0.3, 0.3), (13, 0.6, 0.2), (14, 0.1, 0.7), (15, 0.0, 0.9)] {
        let (seed, idle, stall) = run;
        let o = BenchOptions { seed, idle, stall, max_cycles: 100_000, ..BenchOptions::default() };
        let [sim, ver, ica] = capture_three_engines(&td, &spec, &cv, &o).map(|r| r.unwrap_or_else(|e| panic!("{run:?}: {e}")));
        assert!(ver.0.is_pass(), "{run:?}: Verilator: {}", ver.0);
        assert_eq!(ver.1.beats, vec![outs.clone()], "{run:?}: the captured beats are the design's");
        assert_eq!(sim, ver, "{run:?}: the DSL simulator and Verilator disagree");
        assert_eq!(ica, ver, "{run:?}: Icarus and Verilator disagree");
        assert_eq!(ver.1.control, vec![(8, 10u8.into()), (17, 6u8.into()), (26, 1u8.into())], "{run:?}");
        // the compare run with this schedule ends at the same cycle
        let [(cmp, _), _, _] = control_three_engines(&td, &spec, &compare, run);
        assert_eq!(cmp, ver.0, "{run:?}: the compare run ends elsewhere");
    }
}

/// A stream captured until the script ends needs a control script: without
/// one, every engine refuses the vectors with an error naming the stream.
#[test]
fn capture_until_the_script_ends_without_a_script_is_an_error() {
    use slamhdl_cosim::vectors::UNTIL_SCRIPT;
    use slamhdl_cosim::{BenchOptions, CaptureVectors};
    use slamhdl_verify::control_bench::capture_three_engines;
    let td = scale_design();
    let spec = scale_tb(&td);
    let (ins, _) = packets(&[(3, 4)]);
    let cv = CaptureVectors { inputs: vec![ins], counts: vec![UNTIL_SCRIPT], ..Default::default() };
    let o = BenchOptions { seed: 21, max_cycles: 10_000, ..BenchOptions::default() };
    for (engine, r) in ["dslsim", "verilator", "icarus"].into_iter().zip(capture_three_engines(&td, &spec, &cv, &o)) {
        let err = r.expect_err(engine);
        assert!(err.contains("output stream m_axis_y: capture until the control script ends"), "{engine}: {err}");
        assert!(err.contains("needs a control script"), "{engine}: {err}");
    }
}

/// A timeout stays a timeout: a beat of a stream captured until the script
/// ends that comes at `max_cycles` or later (here the packet's last beat,
/// which leaves the output stage a cycle after the bench is done) is a
/// `TIMEOUT` on that stream, the same on three engines.
#[test]
fn capture_until_the_script_ends_past_max_cycles_is_a_timeout() {
    use slamhdl_cosim::vectors::UNTIL_SCRIPT;
    use slamhdl_cosim::{BenchOptions, CaptureVectors};
    use slamhdl_verify::control_bench::capture_three_engines;
    let td = scale_design();
    let spec = scale_tb(&td);
    let (ins, _) = packets(&[(3, 5)]);
    let start = ControlScript::new(vec![Step::set("scale", 3), Step::set("start", 1), Step::wait(1), Step::set("start", 0)]);
    let cv = CaptureVectors { inputs: vec![ins], counts: vec![UNTIL_SCRIPT], control: start, memory: None };
    let o = BenchOptions { seed: 31, max_cycles: 10_000, ..BenchOptions::default() };
    let [_, ver, _] = capture_three_engines(&td, &spec, &cv, &o).map(|r| r.unwrap());
    let StreamOutcome::Pass { last_out: Some(last), out_beats: 5, .. } = ver.0 else { panic!("{}", ver.0) };
    let o = BenchOptions { max_cycles: last, ..o };
    let [sim, ver, ica] = capture_three_engines(&td, &spec, &cv, &o).map(|r| r.unwrap().0);
    assert_eq!(sim, ver, "the DSL simulator and Verilator disagree");
    assert_eq!(ica, ver, "Icarus and Verilator disagree");
    match &ver {
        StreamOutcome::Timeout { stream, got: 4, expected: 4, cycle, .. } if *cycle == last => assert_eq!(stream, "m_axis_y"),
        o => panic!("unexpected outcome {o}"),
    }
}
