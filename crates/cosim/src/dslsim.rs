//! The DSL-simulator side of co-simulation: the same stream bench as the
//! Verilator harness, run on `slamhdl_hdl::sim::Sim`, returning the same
//! [`StreamOutcome`].
//!
//! The bench follows the harness's rules: reset held low for `reset_cycles`
//! cycles, then per cycle and per input stream, a beat not yet presented is
//! presented with probability `1 - idle` (so idle cycles before each beat are
//! geometric) and held until its handshake; each output stream's `tready` is
//! low with probability `stall`. Handshakes are sampled after the inputs
//! settle, before the rising edge. The random sequence is not the harness's
//! (each engine has its own generator); both are deterministic for a seed.

use crate::spec::TbSpec;
use crate::vectors::{Beat, StreamVectors};
use crate::verilator::{StreamField, StreamOutcome};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::sim::{PortId, Sim, SimError};

/// SplitMix64: a small, well-distributed deterministic generator.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator for `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        p > 0.0 && ((self.next_u64() >> 11) as f64) < p * (1u64 << 53) as f64
    }
}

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

/// Options of a DSL-simulator stream run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Seed of the idle/back-pressure sequence.
    pub seed: u64,
    /// Probability of an idle cycle before each input beat (per cycle).
    pub idle: f64,
    /// Probability that an output's `tready` is low in a cycle.
    pub stall: f64,
    /// Give up after this many cycles.
    pub max_cycles: u64,
    /// Cycles of reset before cycle 0.
    pub reset_cycles: u64,
    /// Cycles after the last expected beat during which no extra beat may
    /// appear.
    pub drain_cycles: u64,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { seed: 1, idle: 0.0, stall: 0.0, max_cycles: 10_000_000, reset_cycles: 2, drain_cycles: 64 }
    }
}

/// Run a stream bench on the DSL simulator.
pub fn run_stream(design: &Design, spec: &TbSpec, v: &StreamVectors, o: &RunOptions) -> Result<StreamOutcome, SimError> {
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
    let reset = sim.port(&spec.reset_n)?;

    let mut rng = SplitMix64::new(o.seed);
    sim.set(reset, 0);
    for p in &ins {
        sim.set(p.tvalid, 0);
    }
    for _ in 0..o.reset_cycles {
        sim.step();
    }
    sim.set(reset, 1);

    let mut next_in = vec![0usize; ins.len()];
    let mut presented = vec![false; ins.len()];
    let mut next_out = vec![0usize; outs.len()];
    let (mut first_in, mut last_out) = (None, None);
    let (mut in_beats, mut out_beats) = (0u64, 0u64);
    let mut done_at: Option<u64> = None;
    let mut cycle = 0u64;
    loop {
        // inputs
        for (i, p) in ins.iter().enumerate() {
            if !presented[i] && next_in[i] < v.inputs[i].len() && !rng.chance(o.idle) {
                presented[i] = true;
                let b: &Beat = &v.inputs[i][next_in[i]];
                sim.set(p.tdata, b.tdata);
                if let Some(u) = p.tuser {
                    sim.set(u, b.tuser as u128);
                }
                if let Some(l) = p.tlast {
                    sim.set(l, b.tlast as u128);
                }
                if i == 0 {
                    for (k, sp) in sideband.iter().enumerate() {
                        sim.set(*sp, b.sideband.get(k).copied().unwrap_or(0));
                    }
                }
            }
            sim.set(p.tvalid, presented[i] as u128);
        }
        for p in &outs {
            let ready = !rng.chance(o.stall);
            sim.set(p.tready, ready as u128);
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
            if sim.get(p.tvalid) == 1 && sim.get(p.tready) == 1 {
                let prefix = spec.out_streams[i].prefix.clone();
                let k = next_out[i];
                let got = sim.get(p.tdata);
                let Some(exp) = v.expected[i].get(k) else {
                    return Ok(StreamOutcome::Mismatch {
                        stream: prefix,
                        beat: k as u64,
                        cycle,
                        field: StreamField::Extra,
                        expected: None,
                        got,
                        seed: o.seed,
                        fst: None,
                    });
                };
                let mut fields = vec![(StreamField::Tdata, exp.tdata, got)];
                if let Some(u) = p.tuser {
                    fields.push((StreamField::Tuser, exp.tuser as u128, sim.get(u)));
                }
                if let Some(l) = p.tlast {
                    fields.push((StreamField::Tlast, exp.tlast as u128, sim.get(l)));
                }
                for (field, e, g) in fields {
                    if e != g {
                        return Ok(StreamOutcome::Mismatch {
                            stream: prefix,
                            beat: k as u64,
                            cycle,
                            field,
                            expected: Some(e),
                            got: g,
                            seed: o.seed,
                            fst: None,
                        });
                    }
                }
                next_out[i] += 1;
                out_beats += 1;
                last_out = Some(cycle);
            }
        }
        let all_out = next_out.iter().zip(&v.expected).all(|(n, e)| *n == e.len());
        if all_out && done_at.is_none() {
            done_at = Some(cycle);
        }
        if let Some(d) = done_at {
            if cycle >= d + o.drain_cycles {
                break;
            }
        }
        if cycle >= o.max_cycles {
            let (stream, got, expected) = next_out
                .iter()
                .zip(&v.expected)
                .zip(&spec.out_streams)
                .find(|((n, e), _)| **n < e.len())
                .map(|((n, e), s)| (s.prefix.clone(), *n as u64, e.len() as u64))
                .unwrap_or_default();
            return Ok(StreamOutcome::Timeout { stream, got, expected, cycle, seed: o.seed, fst: None });
        }
        sim.step();
        cycle += 1;
    }
    for (i, p) in status.iter().enumerate() {
        let got = sim.get(*p);
        let expected = v.status.get(i).copied().unwrap_or(0);
        if got != expected {
            return Ok(StreamOutcome::StatusMismatch {
                name: spec.status[i].name.clone(),
                cycle,
                expected,
                got,
                seed: o.seed,
                fst: None,
            });
        }
    }
    Ok(StreamOutcome::Pass { cycles: cycle, first_in, last_out, in_beats, out_beats })
}
