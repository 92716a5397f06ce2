//! The EKF covariance update `P - K Z K^T` (`docs/kzkt.md`) on one
//! problem, on the golden model (`slamhdl_golden::kzkt`) or on the
//! generated array (the DSL simulator or Verilator), which give identical
//! `P`. The hardware run loads `P`, `K` and `Z` in one frame, pulses
//! `start`, waits for `done`, pulses `unload` and captures `m_axis_p`; a
//! control script samples the array's own cycle counters
//! (`last_load_cycles`, `compute_cycles`, `last_unload_cycles`).

use crate::Engine;
use slamhdl_config::HardwareConfig;
use slamhdl_cores::kzkt::interface::{load_words, KzktParams};
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::vectors::CaptureVectors;
use slamhdl_cosim::{Beat, StreamOutcome};
use slamhdl_golden::float32::FloatMode;
use slamhdl_golden::kzkt::{Kzkt, Problem};
use slamhdl_hdl::blocks::fp32_mul::FpMode;
use std::path::PathBuf;

/// What a run asks for.
#[derive(Clone, Debug)]
pub struct KzktRequest {
    /// A config of core `kzkt`.
    pub config: HardwareConfig,
    /// The engine.
    pub engine: Engine,
    /// Where Verilator builds are cached.
    pub cache_root: PathBuf,
    /// A scratch directory for the Verilator engine's files.
    pub work_dir: PathBuf,
    /// The bench's schedule on the hardware engines: seed, the probability
    /// of an idle cycle before each load beat and of back-pressure on
    /// `m_axis_p` per cycle.
    pub schedule: (u64, f64, f64),
}

/// The cycle counts of a run (hardware: the array's counters; golden: the
/// formulas of `slamhdl_cores::kzkt::interface`, which the co-simulation
/// tests hold the hardware to).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KzktCycles {
    /// `start` to `done`.
    pub compute: u64,
    /// The load frame's first beat to its last.
    pub load: u64,
    /// `unload` to the last word out.
    pub unload: u64,
}

/// A run's result.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KzktResult {
    /// The updated `P`, `n^2` words row-major.
    pub p: Vec<u32>,
    /// The cycles.
    pub cycles: KzktCycles,
}

fn not_kzkt(path: &str) -> String {
    format!("{path}: `design.core` must be \"kzkt\" for this command")
}

/// The array's parameters of `cfg` (its `[kzkt]` table).
pub fn params(cfg: &HardwareConfig) -> Result<KzktParams, String> {
    let c = cfg.core.as_kzkt().ok_or_else(|| not_kzkt(&cfg.path.display().to_string()))?;
    slamhdl_gen::kzkt::params(cfg, c).map_err(|e| e.to_string())
}

/// The golden model's mode for the array's.
pub fn golden_mode(mode: FpMode) -> FloatMode {
    match mode {
        FpMode::Ieee => FloatMode::Ieee,
        FpMode::FlushToZero => FloatMode::FlushToZero,
    }
}

/// The beats of one frame of binary32 words on either stream of the array
/// (`s_axis_load`, `m_axis_p`): a word each, `tlast` on the last.
pub fn word_beats(words: &[u32]) -> Vec<Beat> {
    words.iter().enumerate().map(|(i, w)| Beat::new(u128::from(*w)).with_tlast(i + 1 == words.len())).collect()
}

/// Runs the update of `pr` on `req.engine`.
pub fn run(req: &KzktRequest, pr: &Problem) -> Result<KzktResult, String> {
    let p = params(&req.config)?;
    if pr.n != p.n as usize {
        return Err(format!("internal: a problem of n = {} for a config of n = {}", pr.n, p.n));
    }
    match req.engine {
        Engine::Golden => {
            let g = Kzkt { n: pr.n, mode: golden_mode(p.mode), symmetric: p.symmetric };
            let cycles = KzktCycles { compute: p.compute_cycles(), load: p.load_beats(true), unload: p.unload_cycles() };
            Ok(KzktResult { p: g.update(&pr.p, &pr.k, &pr.z), cycles })
        }
        Engine::Sim | Engine::Verilator => run_hardware(req, &p, pr),
    }
}

/// The control script of one update: load, start, done, unload; the
/// counters sampled (steps [`SAMPLES`]).
fn script(p: &KzktParams, timeout: u64) -> Vec<Step> {
    let n2 = u64::from(p.n) * u64::from(p.n);
    vec![
        Step::set("load_p", 1),
        Step::in_beats("s_axis_load", p.load_beats(true)),
        Step::set("start", 1),
        Step::wait(1),
        Step::sample("last_load_cycles"),
        Step::set("start", 0),
        Step::until("done", 1, timeout),
        Step::sample("compute_cycles"),
        Step::set("unload", 1),
        Step::wait(1),
        Step::set("unload", 0),
        Step::out_beats("m_axis_p", n2),
        Step::until("busy", 0, timeout),
        Step::sample("last_unload_cycles"),
    ]
}

fn run_hardware(req: &KzktRequest, p: &KzktParams, pr: &Problem) -> Result<KzktResult, String> {
    let g = slamhdl_gen::generate(&req.config).map_err(|e| e.to_string())?;
    let words = load_words(Some(&pr.p), &pr.k, &pr.z);
    let inputs = word_beats(&words);
    let n2 = u64::from(p.n) * u64::from(p.n);
    let (seed, idle, stall) = req.schedule;
    let slow = 1.0 / ((1.0 - idle) * (1.0 - stall)).max(0.01);
    let work = (words.len() as u64 + n2 + p.compute_cycles() + 1000) as f64;
    let timeout = (slow * 4.0 * work) as u64;
    let v = CaptureVectors {
        inputs: vec![inputs],
        counts: vec![n2],
        control: ControlScript { steps: script(p, timeout) },
        memory: None,
    };
    let bench = slamhdl_cosim::bench::BenchOptions {
        max_cycles: (slow * 8.0 * work) as u64 + 100_000,
        ..slamhdl_cosim::bench::BenchOptions::schedule(seed, idle, stall)
    };
    let (outcome, captured) = crate::capture(req.engine, &g, &v, bench, &req.work_dir, &req.cache_root)?;
    if !matches!(outcome, StreamOutcome::Pass { .. }) {
        return Err(format!("the {} engine did not complete the update: {outcome}", req.engine.name()));
    }
    let beats = captured.beats.first().ok_or("internal: no m_axis_p capture")?;
    if beats.len() as u64 != n2 {
        return Err(format!("internal: {} words of P out, expected {n2}", beats.len()));
    }
    let out: Vec<u32> = beats.iter().map(|b| b.tdata.low_u128() as u32).collect();
    let steps = &v.control.steps;
    let sample = |port: &str| -> Result<u64, String> {
        let at = steps.iter().position(|s| matches!(s, Step::Sample { port: q } if q == port)).ok_or("internal: no sample")?;
        captured
            .control
            .iter()
            .find(|(k, _)| *k == at)
            .map(|(_, w)| w.low_u128() as u64)
            .ok_or_else(|| format!("internal: {port} was not sampled"))
    };
    let cycles = KzktCycles { compute: sample("compute_cycles")?, load: sample("last_load_cycles")?, unload: sample("last_unload_cycles")? };
    Ok(KzktResult { p: out, cycles })
}

/// The update in `f64` with nalgebra, `P - (K Z) K^T`: the accuracy
/// reference of `stats.json` (independent of the golden model's
/// `update_f64`, which a test compares it with).
pub fn reference_f64(pr: &Problem) -> Vec<f64> {
    let n = pr.n;
    let f = |b: u32| f64::from(f32::from_bits(b));
    let p = nalgebra::DMatrix::from_row_iterator(n, n, pr.p.iter().map(|&b| f(b)));
    let k = nalgebra::DMatrix::from_row_iterator(n, 2, pr.k.iter().map(|&b| f(b)));
    let z = nalgebra::Matrix2::from_row_slice(&pr.z.map(f));
    let out = p - (&k * z) * k.transpose();
    // row-major
    (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| out[(i, j)]).collect()
}

/// The input files of `--input DIR`: `P.npy` (n x n), `K.npy` (n x 2) and
/// `Z.npy` (2 x 2), `<f4`, C order; `files` are `(path as shown, bytes)`
/// in that order. Errors name the file, what it holds and what `n` needs.
pub fn problem_from_npy(n: usize, files: [(&str, &[u8]); 3]) -> Result<Problem, String> {
    let shapes = [vec![n, n], vec![n, 2], vec![2, 2]];
    let mut data = vec![];
    for ((name, bytes), want) in files.iter().zip(&shapes) {
        let a = slamhdl_io::npy::read_f32(name, bytes).map_err(|e| e.to_string())?;
        if a.shape != *want {
            return Err(format!(
                "{name}: shape {:?} does not fit the config: expected {want:?} (n = {n})",
                a.shape
            ));
        }
        data.push(a.data);
    }
    let z: [u32; 4] = data[2].clone().try_into().map_err(|_| "internal: Z is 2 x 2".to_string())?;
    Ok(Problem { n, p: std::mem::take(&mut data[0]), k: std::mem::take(&mut data[1]), z })
}

/// The `.npy` files of a problem: `P.npy`, `K.npy`, `Z.npy`.
pub fn problem_npy(pr: &Problem) -> Vec<(String, Vec<u8>)> {
    use slamhdl_io::npy::{write_f32, F32Array};
    let n = pr.n;
    vec![
        ("P.npy".into(), write_f32(&F32Array { shape: vec![n, n], data: pr.p.clone() })),
        ("K.npy".into(), write_f32(&F32Array { shape: vec![n, 2], data: pr.k.clone() })),
        ("Z.npy".into(), write_f32(&F32Array { shape: vec![2, 2], data: pr.z.to_vec() })),
    ]
}

/// `P_out.npy`.
pub fn p_out_npy(n: usize, p: &[u32]) -> Vec<u8> {
    slamhdl_io::npy::write_f32(&slamhdl_io::npy::F32Array { shape: vec![n, n], data: p.to_vec() })
}

/// Where a problem came from (`stats.json`'s `"input"`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// `--seed`: [`Problem::ekf`] of this seed.
    Seed(u64),
    /// `--input`: the files of this directory.
    Dir(String),
}

/// `stats.json` of a run: the compute cycles at the top level (`"cycles"`,
/// the only top-level key with `cycles` in it), the transfers under
/// `"transfer"`, the array's parameters and the error against
/// [`reference_f64`]. `input` says where the problem came from.
pub fn stats_json(req: &KzktRequest, pr: &Problem, r: &KzktResult, source: &Source) -> Result<String, String> {
    let input = match source {
        Source::Seed(s) => serde_json::json!({ "seed": s, "kind": "an EKF correction (slamhdl_golden::kzkt::Problem::ekf)" }),
        Source::Dir(d) => serde_json::json!({ "dir": d }),
    };
    let p = params(&req.config)?;
    let a = slamhdl_golden::kzkt::accuracy(&r.p, &reference_f64(pr));
    let clock = req.config.clock_mhz;
    let v = serde_json::json!({
        "config": req.config.name,
        "engine": req.engine.name(),
        "n": p.n,
        "pe_count": p.pe_count,
        "mode": if p.mode == FpMode::Ieee { "ieee" } else { "flush_to_zero" },
        "symmetric": p.symmetric,
        "cycles": r.cycles.compute,
        "transfer": { "load": r.cycles.load, "unload": r.cycles.unload },
        "clock_mhz": clock,
        "compute_us": r.cycles.compute as f64 / clock,
        "paper": {
            "landmark_correction_cycles": slamhdl_gen::kzkt::PAPER_CYCLES,
            "within": r.cycles.compute <= slamhdl_gen::kzkt::PAPER_CYCLES,
        },
        "error": {
            "max_rel": a.max_rel,
            "max_abs_over_max_ref": a.max_abs_over_max_ref,
            "non_finite": a.non_finite,
            "definition": "against P - (K Z) K^T in f64 (nalgebra) on the same binary32 inputs: max_rel = max |e| / |ref| over entries with |ref| >= 2^-126; max_abs_over_max_ref = max |e| / max |ref|",
        },
        "input": input,
        "definitions": {
            "cycles": "compute: from the clock that takes start (P, K and Z loaded) to the last write-back (the array's compute_cycles; golden: the same formula, which the co-simulation holds the RTL to)",
            "transfer.load": "the load frame of P, K and Z on s_axis_load, its first beat's clock to its last's",
            "transfer.unload": "from the clock that takes unload to the last word of P on m_axis_p",
        },
    });
    let mut s = serde_json::to_string_pretty(&v).map_err(|e| e.to_string())?;
    s.push('\n');
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nalgebra_reference_agrees_with_the_golden_f64_update() {
        for (n, seed) in [(1, 1), (7, 2), (40, 3)] {
            let pr = Problem::ekf(n, seed);
            let a = reference_f64(&pr);
            let b = slamhdl_golden::kzkt::update_f64(n, &pr.p, &pr.k, &pr.z);
            let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() <= 1e-12 * scale, "{x} {y}");
            }
        }
    }

    #[test]
    fn npy_inputs_round_trip_and_wrong_shapes_are_named() {
        let pr = Problem::bits(5, 9);
        let files = problem_npy(&pr);
        let get = |k: usize| (files[k].0.as_str(), files[k].1.as_slice());
        assert_eq!(problem_from_npy(5, [get(0), get(1), get(2)]).unwrap(), pr);
        let e = problem_from_npy(6, [get(0), get(1), get(2)]).unwrap_err();
        assert!(e.contains("P.npy: shape [5, 5] does not fit the config: expected [6, 6] (n = 6)"), "{e}");
        let e = problem_from_npy(5, [get(0), get(0), get(2)]).unwrap_err();
        assert!(e.starts_with("P.npy: shape [5, 5]") && e.contains("expected [5, 2]"), "{e}");
    }
}
