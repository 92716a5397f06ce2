//! The DSL-simulator side of co-simulation: the same stream bench as the
//! Verilator harness, run on `slamhdl_hdl::sim::Sim`, returning the same
//! [`StreamOutcome`].
//!
//! The bench follows the harness's rules: reset held low for `reset_cycles`
//! cycles, then per cycle and per input stream, a beat not yet presented is
//! presented with probability `1 - idle` (so idle cycles before each beat are
//! geometric) and held until its handshake; each output stream's `tready` is
//! low with probability `stall`. Handshakes are sampled after the inputs
//! settle, before the rising edge. The random draws are the one schedule of
//! [`crate::bench`] (a generator per stream), so for the same vectors and
//! options the run has the cycle counts of the harness and of Icarus.
//!
//! Each output stream is either compared with expected beats or captured
//! ([`OutMode`]): [`run_stream`] compares every stream, [`run_stream_capture`]
//! captures the first N beats of each, like the harness with `count_` files,
//! and [`run_stream_with`] takes one mode per stream. A captured stream's
//! count may be [`UNTIL_SCRIPT`]: every beat until the control script has
//! finished, which needs a control script (without one the vectors are
//! refused with an error naming the stream, before the run).
//!
//! # The end of a run
//!
//! The same rule in every mode and on the three engines (the harness's
//! `stream_bench.cpp`, the Icarus testbench of [`crate::icarus`]): the run
//! is done once every input beat was accepted, every output stream delivered
//! its expected or counted beats (a stream in the [`UNTIL_SCRIPT`] mode: none
//! required), the control script finished all its steps and the DRAM has
//! nothing in flight; it ends when [`DRAIN_CYCLES`] more cycles brought no
//! extra beat on any stream. A beat beyond the expected or counted ones is a
//! `Mismatch` with field `Extra`; a beat of an [`UNTIL_SCRIPT`] stream is never
//! extra: it is captured, and in the drain it starts the drain again (so
//! every beat of such a stream is captured). A run not done by cycle
//! `max_cycles - 1` is a `Timeout` at that cycle, and so is a beat of an
//! [`UNTIL_SCRIPT`] stream at cycle `max_cycles` or later (`got` and
//! `expected`: its beats before that one).

use crate::bench::{BenchOptions, Schedule, StreamField, StreamOutcome, DRAIN_CYCLES};
use crate::control::{ControlScript, Encoded, Look, Runner};
use crate::memory::{self, MemoryVectors};
use slamhdl_dram::{Dir, Dram, DramOptions, MasterOut};
use crate::vectors::{until_script_error, CaptureVectors, UNTIL_SCRIPT};
use crate::spec::TbSpec;
use crate::vectors::{Beat, StreamVectors, Word};
use crate::verilator::Captured;
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::sim::vcd::Vcd;
use slamhdl_hdl::sim::{PortId, Sim, SimError};

struct InPorts {
    tdata: PortId,
    tvalid: PortId,
    tready: PortId,
    tuser: Option<PortId>,
    tlast: Option<PortId>,
}

struct OutPorts {
    tdata: PortId,
    tvalid: PortId,
    tready: PortId,
    tuser: Option<PortId>,
    tlast: Option<PortId>,
}

/// Options of a DSL-simulator stream run: the one bench's options. With
/// `trace`, a failed run is repeated with a VCD of every signal
/// (`slamhdl_hdl::sim::vcd`) until 16 cycles past the failure, written to
/// that path.
pub type RunOptions = BenchOptions;

/// What the bench does with the beats of one output stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutMode<'a> {
    /// Compare the beats with these expected ones.
    Compare(&'a [Beat]),
    /// Capture the first `n` beats without comparing them; with `n =`
    /// [`UNTIL_SCRIPT`], every beat until the control script has finished.
    Capture(u64),
}

impl OutMode<'_> {
    /// How many beats the stream must deliver.
    fn target(&self) -> u64 {
        match self {
            OutMode::Compare(e) => e.len() as u64,
            OutMode::Capture(n) => *n,
        }
    }
}

/// Run a stream bench on the DSL simulator, comparing every output stream
/// with `v.expected` and the status outputs with `v.status`.
pub fn run_stream(design: &Design, spec: &TbSpec, v: &StreamVectors, o: &RunOptions) -> Result<StreamOutcome, SimError> {
    let modes: Vec<OutMode> = v.expected.iter().map(|e| OutMode::Compare(e)).collect();
    let extras = Extras { control: &v.control, memory: v.memory.as_ref() };
    Ok(bench(design, spec, &v.inputs, &modes, Some(&v.status), extras, o.capture, o)?.0)
}

/// Run a stream bench on the DSL simulator in capture mode: feed `inputs`
/// and capture the first `counts[j]` beats of `spec.out_streams[j]` (a
/// beat beyond them is a `Mismatch` with field `Extra`; fewer by
/// `max_cycles` is a `Timeout`). The status outputs are captured when the
/// run stops, not compared.
pub fn run_stream_capture(
    design: &Design,
    spec: &TbSpec,
    inputs: &[Vec<Beat>],
    counts: &[u64],
    o: &RunOptions,
) -> Result<(StreamOutcome, Captured), SimError> {
    let modes: Vec<OutMode> = counts.iter().map(|&n| OutMode::Capture(n)).collect();
    bench(design, spec, inputs, &modes, None, Extras::default(), true, o)
}

/// [`run_stream_capture`] of a [`CaptureVectors`], with its control script.
pub fn run_capture_vectors(
    design: &Design,
    spec: &TbSpec,
    v: &CaptureVectors,
    o: &RunOptions,
) -> Result<(StreamOutcome, Captured), SimError> {
    let modes: Vec<OutMode> = v.counts.iter().map(|&n| OutMode::Capture(n)).collect();
    bench(design, spec, &v.inputs, &modes, None, Extras { control: &v.control, memory: v.memory.as_ref() }, true, o)
}

/// Run a stream bench on the DSL simulator with one [`OutMode`] per output
/// stream; the status outputs are compared with `status` when given, and
/// `extras` (a control script, [`crate::control`]; the DRAM's images,
/// [`crate::memory`]) run alongside. The result holds every stream's
/// received beats (a compared stream's up to and including the first
/// mismatching one), as the harness's `--capture` does, the control
/// script's samples and the DRAM's report.
pub fn run_stream_with(
    design: &Design,
    spec: &TbSpec,
    inputs: &[Vec<Beat>],
    modes: &[OutMode],
    status: Option<&[Word]>,
    extras: Extras,
    o: &RunOptions,
) -> Result<(StreamOutcome, Captured), SimError> {
    bench(design, spec, inputs, modes, status, extras, true, o)
}

/// Drives port `p` with `v`: the `u128` path up to 128 bits (as fast as
/// before), [`Sim::set_bits`] above.
#[inline]
fn put(sim: &mut Sim, p: PortId, v: &Word) {
    if p.width() <= 128 {
        sim.set(p, v.low_u128());
    } else {
        sim.set_bits(p, &v.to_bits(p.width()));
    }
}

/// The value of port `p`, of any width.
#[inline]
fn take(sim: &mut Sim, p: PortId) -> Word {
    if p.width() <= 128 {
        Word::from(sim.get(p))
    } else {
        Word::from_bits(&sim.get_bits(p))
    }
}

/// The cycle a failure was reported at.
fn failure_cycle(o: &StreamOutcome) -> Option<u64> {
    match o {
        StreamOutcome::Pass { .. } => None,
        StreamOutcome::Mismatch { cycle, .. }
        | StreamOutcome::StatusMismatch { cycle, .. }
        | StreamOutcome::Protocol { cycle, .. }
        | StreamOutcome::ControlMismatch { cycle, .. }
        | StreamOutcome::ControlTimeout { cycle, .. }
        | StreamOutcome::AxiProtocol { cycle, .. }
        | StreamOutcome::Timeout { cycle, .. } => Some(*cycle),
        StreamOutcome::MemoryMismatch { .. } => None,
    }
}

/// The one bench loop behind every entry point. Beats of compared streams
/// are only recorded with `record_compared`. A failure with `o.trace` set is
/// run again with a waveform.
#[allow(clippy::too_many_arguments)]
fn bench(
    design: &Design,
    spec: &TbSpec,
    inputs: &[Vec<Beat>],
    modes: &[OutMode],
    expected_status: Option<&[Word]>,
    extras: Extras,
    record_compared: bool,
    o: &RunOptions,
) -> Result<(StreamOutcome, Captured), SimError> {
    // a script or DRAM setup that does not fit the spec is refused before
    // the run
    let steps = extras.control.encode(spec).map_err(|e| SimError::Structure(e.to_string()))?;
    let prefixes: Vec<&str> = spec.out_streams.iter().map(|p| p.prefix.as_str()).collect();
    let counts: Vec<u64> = modes.iter().map(|m| if let OutMode::Capture(n) = m { *n } else { 0 }).collect();
    if let Some(msg) = until_script_error(&prefixes, &counts, steps.len()) {
        return Err(SimError::Structure(msg));
    }
    let dram = match memory::memory_for(spec, extras.memory).map_err(SimError::Structure)? {
        Some(m) => Some((memory::dram_options(spec, o).map_err(|e| SimError::Structure(e.to_string()))?, m)),
        None => None,
    };
    let run = |trace| bench_run(design, spec, inputs, modes, expected_status, &steps, dram.as_ref(), record_compared, o, trace);
    let (outcome, captured) = run(None)?;
    let (Some(path), Some(at)) = (&o.trace, failure_cycle(&outcome)) else {
        return Ok((outcome, captured));
    };
    let mut vcd = None;
    run(Some((at + 16, &mut vcd)))?;
    let written = vcd.and_then(|v: Vcd| std::fs::write(path, v.text()).ok()).map(|_| path.clone());
    Ok((outcome.with_waveform(written), captured))
}

#[allow(clippy::too_many_arguments)]
fn bench_run(
    design: &Design,
    spec: &TbSpec,
    inputs: &[Vec<Beat>],
    modes: &[OutMode],
    expected_status: Option<&[Word]>,
    steps: &[Encoded],
    dram_setup: Option<&(DramOptions, &MemoryVectors)>,
    record_compared: bool,
    o: &RunOptions,
    mut trace: Option<(u64, &mut Option<Vcd>)>,
) -> Result<(StreamOutcome, Captured), SimError> {
    assert_eq!(
        inputs.len(),
        spec.in_streams.len(),
        "dslsim: {} input beat lists for {} input streams",
        inputs.len(),
        spec.in_streams.len()
    );
    assert_eq!(
        modes.len(),
        spec.out_streams.len(),
        "dslsim: {} output modes (expected beat lists or counts) for {} output streams",
        modes.len(),
        spec.out_streams.len()
    );
    let mut sim = Sim::new(design)?;
    let ins: Vec<InPorts> = spec
        .in_streams
        .iter()
        .map(|s| {
            Ok(InPorts {
                tdata: sim.port(&s.port("tdata"))?,
                tvalid: sim.port(&s.port("tvalid"))?,
                tready: sim.port(&s.port("tready"))?,
                tuser: if s.tuser { Some(sim.port(&s.port("tuser"))?) } else { None },
                tlast: if s.tlast { Some(sim.port(&s.port("tlast"))?) } else { None },
            })
        })
        .collect::<Result<_, SimError>>()?;
    let outs: Vec<OutPorts> = spec
        .out_streams
        .iter()
        .map(|s| {
            Ok(OutPorts {
                tdata: sim.port(&s.port("tdata"))?,
                tvalid: sim.port(&s.port("tvalid"))?,
                tready: sim.port(&s.port("tready"))?,
                tuser: if s.tuser { Some(sim.port(&s.port("tuser"))?) } else { None },
                tlast: if s.tlast { Some(sim.port(&s.port("tlast"))?) } else { None },
            })
        })
        .collect::<Result<_, SimError>>()?;
    let sideband: Vec<PortId> = spec.sideband.iter().map(|p| sim.port(&p.name)).collect::<Result<_, _>>()?;
    let status: Vec<PortId> = spec.status.iter().map(|p| sim.port(&p.name)).collect::<Result<_, _>>()?;
    let control_in: Vec<PortId> = spec.control_in.iter().map(|p| sim.port(&p.name)).collect::<Result<_, _>>()?;
    // what `until`/`expect`/`sample` look at: the control outputs, then the
    // status ports
    let looked: Vec<PortId> = spec.control_out.iter().chain(&spec.status).map(|p| sim.port(&p.name)).collect::<Result<_, _>>()?;
    let looked_names: Vec<&str> = spec.control_out.iter().chain(&spec.status).map(|p| p.name.as_str()).collect();
    let mut script = Runner::new(steps.to_vec());
    let reset = sim.port(&spec.reset_n)?;
    // the DRAM model and, per port, its signals: (signal, port id) driven
    // by the model and read from the design
    let mut dram = match dram_setup {
        Some((opts, m)) => Some(
            Dram::new(opts.clone(), m.initial.clone()).map_err(|e| SimError::Structure(format!("DRAM model: {e}")))?,
        ),
        None => None,
    };
    let mut axi_in: Vec<Vec<(&'static str, PortId)>> = Vec::new();
    let mut axi_out: Vec<Vec<(&'static str, PortId)>> = Vec::new();
    for a in &spec.axi {
        let (mut i, mut o) = (Vec::new(), Vec::new());
        for sig in a.signals() {
            let id = sim.port(&sig.name)?;
            match sig.dir {
                Dir::MasterIn => i.push((sig.signal, id)),
                Dir::MasterOut => o.push((sig.signal, id)),
            }
        }
        axi_in.push(i);
        axi_out.push(o);
    }
    let drive_dram = |sim: &mut Sim, dram: &Dram| {
        for (p, sigs) in axi_in.iter().enumerate() {
            let s = dram.outputs(p);
            for &(name, id) in sigs {
                sim.set(id, s.get(name).expect("a model-driven signal"));
            }
        }
    };

    let targets: Vec<u64> = modes.iter().map(OutMode::target).collect();
    let record: Vec<bool> = modes.iter().map(|m| record_compared || matches!(m, OutMode::Capture(_))).collect();
    let mut captured = Captured { beats: vec![Vec::new(); outs.len()], status: Vec::new(), control: Vec::new(), dram: None };

    let mut schedule = Schedule::new(o, ins.len(), outs.len());
    sim.set(reset, 0);
    for p in &ins {
        sim.set(p.tvalid, 0);
    }
    for &p in &control_in {
        put(&mut sim, p, &Word::ZERO);
    }
    if let Some(d) = &dram {
        drive_dram(&mut sim, d);
    }
    for _ in 0..o.reset_cycles {
        sim.step();
    }
    sim.set(reset, 1);

    let mut next_in = vec![0usize; ins.len()];
    let mut presented = vec![false; ins.len()];
    let mut next_out = vec![0u64; outs.len()];
    // the beat each output presented without a handshake in the last cycle
    let mut pending: Vec<Option<Beat>> = vec![None; outs.len()];
    let (mut first_in, mut last_out) = (None, None);
    let (mut in_beats, mut out_beats) = (0u64, 0u64);
    let mut done_at: Option<u64> = None;
    let mut cycle = 0u64;
    // `None`: the run ended normally (the status check is left).
    let failure: Option<StreamOutcome> = 'run: loop {
        // inputs
        for (i, p) in ins.iter().enumerate() {
            if !presented[i] && next_in[i] < inputs[i].len() && !schedule.input_idle(i) {
                presented[i] = true;
                let b: &Beat = &inputs[i][next_in[i]];
                put(&mut sim, p.tdata, &b.tdata);
                if let Some(u) = p.tuser {
                    sim.set(u, b.tuser as u128);
                }
                if let Some(l) = p.tlast {
                    sim.set(l, b.tlast as u128);
                }
                if i == 0 {
                    for (k, sp) in sideband.iter().enumerate() {
                        put(&mut sim, *sp, b.sideband.get(k).unwrap_or(&Word::ZERO));
                    }
                }
            }
            sim.set(p.tvalid, presented[i] as u128);
        }
        for (j, p) in outs.iter().enumerate() {
            let ready = !schedule.output_stall(j);
            sim.set(p.tready, ready as u128);
        }
        script.drive(|i, v| put(&mut sim, control_in[i], v));
        if let Some(d) = &dram {
            drive_dram(&mut sim, d);
        }
        if let Some((until, vcd)) = trace.as_mut() {
            if cycle <= *until {
                vcd.get_or_insert_with(|| Vcd::new(&sim, &spec.top)).sample(&mut sim, cycle);
            }
        }
        // sample handshakes before the edge
        for (i, p) in ins.iter().enumerate() {
            if presented[i] && sim.get(p.tready) == 1 {
                presented[i] = false;
                next_in[i] += 1;
                in_beats += 1;
                first_in.get_or_insert(cycle);
            }
        }
        for (i, p) in outs.iter().enumerate() {
            let valid = sim.get(p.tvalid) == 1;
            let now = Beat {
                tdata: take(&mut sim, p.tdata),
                tuser: p.tuser.is_some_and(|u| sim.get(u) == 1),
                tlast: p.tlast.is_some_and(|l| sim.get(l) == 1),
                sideband: Vec::new(),
            };
            // AXI4-Stream: a presented beat must not change or vanish before
            // its handshake (the same rule and report as the other engines).
            if let Some(prev) = &pending[i] {
                let proto = |field, expected, got| StreamOutcome::Protocol {
                    stream: spec.out_streams[i].prefix.clone(),
                    beat: next_out[i],
                    cycle,
                    field,
                    expected,
                    got,
                    seed: o.seed,
                    fst: None,
                };
                let broken = if !valid {
                    Some((StreamField::Tvalid, Word::from(1u8), Word::ZERO))
                } else if now.tdata != prev.tdata {
                    Some((StreamField::Tdata, prev.tdata.clone(), now.tdata.clone()))
                } else if now.tuser != prev.tuser {
                    Some((StreamField::Tuser, prev.tuser.into(), now.tuser.into()))
                } else if now.tlast != prev.tlast {
                    Some((StreamField::Tlast, prev.tlast.into(), now.tlast.into()))
                } else {
                    None
                };
                if let Some((field, e, g)) = broken {
                    break 'run Some(proto(field, e, g));
                }
            }
            let ready = sim.get(p.tready) == 1;
            pending[i] = (valid && !ready).then(|| now.clone());
            if valid && ready {
                let k = next_out[i];
                let got = now;
                let fail = |field, expected, got| StreamOutcome::Mismatch {
                    stream: spec.out_streams[i].prefix.clone(),
                    beat: k,
                    cycle,
                    field,
                    expected,
                    got,
                    seed: o.seed,
                    fst: None,
                };
                if targets[i] == UNTIL_SCRIPT {
                    // never extra; a beat in the drain starts it again
                    if cycle >= o.max_cycles {
                        let stream = spec.out_streams[i].prefix.clone();
                        break 'run Some(StreamOutcome::Timeout { stream, got: k, expected: k, cycle, seed: o.seed, fst: None });
                    }
                    if done_at.is_some() {
                        done_at = Some(cycle);
                    }
                } else if k >= targets[i] {
                    break 'run Some(fail(StreamField::Extra, None, got.tdata));
                }
                let mismatch = match modes[i] {
                    OutMode::Compare(expected) => {
                        let exp = &expected[k as usize];
                        let mut fields = vec![(StreamField::Tdata, exp.tdata.clone(), got.tdata.clone())];
                        if p.tuser.is_some() {
                            fields.push((StreamField::Tuser, exp.tuser.into(), got.tuser.into()));
                        }
                        if p.tlast.is_some() {
                            fields.push((StreamField::Tlast, exp.tlast.into(), got.tlast.into()));
                        }
                        fields.into_iter().find(|(_, e, g)| e != g)
                    }
                    OutMode::Capture(_) => None,
                };
                if record[i] {
                    captured.beats[i].push(got);
                }
                if let Some((field, e, g)) = mismatch {
                    break 'run Some(fail(field, Some(e), g));
                }
                next_out[i] += 1;
                out_beats += 1;
                last_out = Some(cycle);
            }
        }
        // the control script's look point (the handshakes of this edge are
        // counted)
        match script.look(|i| take(&mut sim, looked[i]), |i| next_in[i] as u64, |j| next_out[j]) {
            Look::Ok => {}
            Look::Mismatch { step, port, expected, got } => {
                break 'run Some(StreamOutcome::ControlMismatch {
                    step: step as u64,
                    port: looked_names[port].to_string(),
                    cycle,
                    expected,
                    got,
                    seed: o.seed,
                    fst: None,
                });
            }
            Look::Timeout { step } => {
                break 'run Some(control_timeout(&script, step, cycle, o.seed));
            }
        }
        // the DRAM's look point: the design's AXI outputs of this cycle
        if let Some(d) = dram.as_mut() {
            let masters: Vec<MasterOut> = axi_out
                .iter()
                .map(|sigs| {
                    let mut m = MasterOut::default();
                    for &(name, id) in sigs {
                        m.set(name, sim.get(id));
                    }
                    m
                })
                .collect();
            if let Err(v) = d.clock(&masters) {
                break 'run Some(StreamOutcome::AxiProtocol {
                    port: v.port,
                    channel: v.channel.name().to_string(),
                    rule: v.rule.name().to_string(),
                    cycle,
                    seed: o.seed,
                    fst: None,
                });
            }
        }
        // done, as in the harness, when every output beat arrived, every
        // input beat was accepted, the control script finished and the
        // DRAM has nothing in flight
        let all_out = next_out.iter().zip(&targets).all(|(n, t)| n == t || *t == UNTIL_SCRIPT);
        let all_in = next_in.iter().zip(inputs).all(|(n, v)| *n == v.len());
        let quiet = dram.as_ref().is_none_or(Dram::quiescent);
        if all_out && all_in && script.finished() && quiet && done_at.is_none() {
            done_at = Some(cycle);
        }
        if let Some(d) = done_at {
            if cycle >= d + DRAIN_CYCLES {
                break 'run None;
            }
        }
        if done_at.is_none() && cycle + 1 >= o.max_cycles {
            let (stream, got, expected) = next_out
                .iter()
                .zip(&targets)
                .zip(&spec.out_streams)
                .find(|((n, t), _)| n < t && **t != UNTIL_SCRIPT)
                .map(|((n, t), s)| (s.prefix.clone(), *n, *t))
                .or_else(|| {
                    next_in
                        .iter()
                        .zip(inputs)
                        .zip(&spec.in_streams)
                        .find(|((n, v), _)| **n < v.len())
                        .map(|((n, v), s)| (s.prefix.clone(), *n as u64, v.len() as u64))
                })
                .unwrap_or_default();
            if stream.is_empty() {
                break 'run Some(control_timeout(&script, script.pc(), cycle, o.seed));
            }
            break 'run Some(StreamOutcome::Timeout { stream, got, expected, cycle, seed: o.seed, fst: None });
        }
        sim.step();
        cycle += 1;
    };
    // A traced failure: the waveform goes on until 16 cycles past it (the
    // inputs as they were), as on the other engines; only the waveform of
    // this run is used.
    if let (Some(_), Some((until, vcd))) = (&failure, trace.as_mut()) {
        for t in cycle + 1..=*until {
            sim.step();
            vcd.get_or_insert_with(|| Vcd::new(&sim, &spec.top)).sample(&mut sim, t);
        }
    }
    // The rising edge of the last cycle, as on the other engines: the status
    // outputs are read after it.
    sim.step();
    captured.status = status.iter().map(|p| take(&mut sim, *p)).collect();
    captured.control = script.samples.clone();
    let outcome = failure.unwrap_or_else(|| {
        let mismatch = expected_status.and_then(|expected_status| {
            captured.status.iter().enumerate().find_map(|(i, got)| {
                let (expected, got) = (expected_status.get(i).cloned().unwrap_or_default(), got.clone());
                (got != expected).then(|| StreamOutcome::StatusMismatch {
                    name: spec.status[i].name.clone(),
                    cycle,
                    expected,
                    got,
                    seed: o.seed,
                    fst: None,
                })
            })
        });
        mismatch.unwrap_or(StreamOutcome::Pass { cycles: cycle + 1, first_in, last_out, in_beats, out_beats })
    });
    // the DRAM's result: a violation's details, the final image's check
    if let (Some(d), Some((_, m))) = (&dram, dram_setup) {
        let r = d.result(m.expected.as_ref());
        let outcome = memory::complete(outcome, &r, o.seed);
        captured.dram = Some(memory::DramReport { final_image: Some(d.image().clone()), ..memory::report(r) });
        return Ok((outcome, captured));
    }
    Ok((outcome, captured))
}

/// What runs alongside the streams: a control script and, for a spec with
/// AXI master ports, the DRAM's images.
#[derive(Clone, Copy, Debug)]
pub struct Extras<'a> {
    pub control: &'a ControlScript,
    pub memory: Option<&'a MemoryVectors>,
}

static NO_SCRIPT: ControlScript = ControlScript { steps: Vec::new() };

impl Default for Extras<'_> {
    /// No control script, no DRAM.
    fn default() -> Self {
        Extras { control: &NO_SCRIPT, memory: None }
    }
}

impl<'a> Extras<'a> {
    /// The extras of a set of vectors.
    pub fn of(v: &'a StreamVectors) -> Self {
        Extras { control: &v.control, memory: v.memory.as_ref() }
    }
}

fn control_timeout(script: &Runner, step: usize, cycle: u64, seed: u64) -> StreamOutcome {
    StreamOutcome::ControlTimeout { step: step as u64, op: script.keyword(step).to_string(), cycle, seed, fst: None }
}
