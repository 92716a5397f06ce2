//! The `P - K Z K^T` array's top (`slamhdl_cores::kzkt::top`) against the
//! golden model (`slamhdl_golden::kzkt`): a plain-Rust model of what the
//! host sees (the `P`, `K` and `Z` the array holds, the load frames' rules
//! of `slamhdl_cores::kzkt::interface`, an update as `Kzkt::update`, an
//! unload), and the stream-bench vectors of a sequence of loads, updates and
//! unloads with the control script that drives them and checks every
//! counter.

use slamhdl_cores::kzkt::interface::{KzktParams, CONTROL_OUTPUTS};
use slamhdl_cores::kzkt::top;
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::{StreamVectors, TbSpec};
use slamhdl_golden::kzkt::Kzkt;
use slamhdl_engines::kzkt::{golden_mode, word_beats};
use slamhdl_hdl::blocks::fp32_mul::FpMode;

use crate::dsl::TestDesign;

/// The array's parameters for a test.
pub fn params(n: u32, pe_count: u32, mode: FpMode, symmetric: bool) -> KzktParams {
    let m = if mode == FpMode::Ieee { "i" } else { "f" };
    let s = if symmetric { "s" } else { "" };
    KzktParams { prefix: format!("t_kz{n}_{pe_count}{m}{s}"), n, pe_count, mode, symmetric }
}

/// The top as a test design.
pub fn design(p: &KzktParams) -> TestDesign {
    TestDesign::from_design(top::build(p).unwrap_or_else(|e| panic!("{e}")))
}

/// Its bench description: every control port on the control script.
pub fn tb(td: &TestDesign) -> TbSpec {
    let ports: Vec<&str> = slamhdl_cores::kzkt::interface::CONTROL_INPUTS.iter().chain(&CONTROL_OUTPUTS).map(|c| c.0).collect();
    slamhdl_gen::tb_spec(td.design.top()).with_control(&ports).expect("the control ports exist")
}

/// What the host sees of the array: the `P`, `K` and `Z` it holds.
#[derive(Clone, Debug)]
pub struct ArrayModel {
    /// The update's golden model.
    pub kzkt: Kzkt,
    /// `P` as held (`n^2`, row-major).
    pub p: Vec<u32>,
    /// `K` as held.
    pub k: Vec<u32>,
    /// `Z` as held.
    pub z: [u32; 4],
}

impl ArrayModel {
    /// The array after reset, as far as a test may rely on it: nothing is
    /// read before it is loaded, so zeros.
    pub fn new(p: &KzktParams) -> ArrayModel {
        let n = p.n as usize;
        ArrayModel {
            kzkt: Kzkt { n, mode: golden_mode(p.mode), symmetric: p.symmetric },
            p: vec![0; n * n],
            k: vec![0; 2 * n],
            z: [0; 4],
        }
    }

    /// A load frame of `words` (its `tlast` on the last one): the words in
    /// the frame's order (`P` when `with_p`, `K`, `Z`); a `K` row whose
    /// second word is missing is not written, words past `Z_11` are
    /// dropped. Returns whether the frame is a framing error (its length
    /// is not the expected one).
    pub fn load(&mut self, words: &[u32], with_p: bool) -> bool {
        let n = self.kzkt.n;
        let pw = if with_p { n * n } else { 0 };
        let expected = pw + 2 * n + 4;
        for (idx, &w) in words.iter().enumerate().take(expected) {
            if idx < pw {
                self.p[idx] = w;
            } else if idx < pw + 2 * n {
                let q = idx - pw;
                if q % 2 == 1 {
                    self.k[q - 1] = words[idx - 1];
                    self.k[q] = w;
                }
            } else {
                self.z[idx - pw - 2 * n] = w;
            }
        }
        words.len() != expected
    }

    /// An update in place.
    pub fn update(&mut self) {
        self.p = self.kzkt.update(&self.p, &self.k, &self.z);
    }

    /// What an unload sends: `P`, its upper triangle mirrored in symmetric
    /// mode.
    pub fn unload(&self) -> Vec<u32> {
        let n = self.kzkt.n;
        let mut out = self.p.clone();
        if self.kzkt.symmetric {
            for i in 0..n {
                for j in 0..i {
                    out[i * n + j] = self.p[j * n + i];
                }
            }
        }
        out
    }
}

/// One host operation.
#[derive(Clone, Debug)]
pub enum Op {
    /// A load frame (`load_p` = `with_p`).
    Load { words: Vec<u32>, with_p: bool },
    /// `start`, then the wait for `done`; `again`: a second `start` pulse
    /// while the update runs (ignored).
    Start { again: bool },
    /// `unload`, then the wait for every word of `P` and for `busy` to fall.
    Unload,
}

/// The vectors of `ops` on the array `p` (the load frames wait in the
/// bench's input queue and enter whenever the array is idle, so a command
/// must come right after a `Load`, whose last beat it follows at once and
/// whose successor it keeps out, or after the last frame: `ops` in another
/// order would race and panics here): the load frames on
/// `s_axis_load`, every unload's words expected on `m_axis_p` (from
/// [`ArrayModel`]), and the script, which checks `compute_cycles` against
/// [`KzktParams::compute_cycles`] after each update and the counters at
/// the end; with `exact_timing` (no idle and no back-pressure) also
/// `last_load_cycles` and `last_unload_cycles`.
pub fn vectors(p: &KzktParams, ops: &[Op], exact_timing: bool) -> StreamVectors {
    let mut model = ArrayModel::new(p);
    let mut inputs = vec![];
    let mut expected = vec![];
    let mut s = vec![];
    let (mut beats_in, mut beats_out) = (0u64, 0u64);
    let (mut loads, mut errors, mut updates) = (0u128, 0u128, 0u128);
    let timeout = 20 * p.compute_cycles() + 1000;
    let mut pending_load = None;
    let expect_load = |s: &mut Vec<Step>, pending: &mut Option<u128>| {
        if let Some(v) = pending.take() {
            s.push(Step::expect("last_load_cycles", v));
        }
    };
    // load_p is set for each frame before the previous frame's last beat
    // has left: the next frame may start in the clock after it
    let with_p_of = |from: usize| ops[from..].iter().find_map(|o| if let Op::Load { with_p, .. } = o { Some(*with_p) } else { None });
    if let Some(w) = with_p_of(0) {
        s.push(Step::set("load_p", u128::from(w)));
    }
    for (at, op) in ops.iter().enumerate() {
        let after_load = at > 0 && matches!(ops[at - 1], Op::Load { .. });
        if !matches!(op, Op::Load { .. }) && !after_load && with_p_of(at).is_some() {
            panic!("op {at} ({op:?}) races the next load frame: put it right after a Load");
        }
        match op {
            Op::Load { words, with_p: _ } => {
                errors += u128::from(model.load(words, matches!(op, Op::Load { with_p: true, .. })));
                loads += 1;
                inputs.extend(word_beats(words));
                beats_in += words.len() as u64;
                s.push(Step::in_beats("s_axis_load", beats_in));
                if let Some(w) = with_p_of(at + 1) {
                    s.push(Step::set("load_p", u128::from(w)));
                }
                // checked one clock later (in_beats ends in the last beat's
                // clock, the counter is set at its edge), in the clock of
                // the next command: a wait here would let the next frame in
                pending_load = exact_timing.then_some(words.len() as u128);
            }
            Op::Start { again } => {
                model.update();
                updates += 1;
                s.push(Step::set("start", 1));
                s.push(Step::wait(1));
                expect_load(&mut s, &mut pending_load);
                s.push(Step::set("start", 0));
                if *again {
                    s.push(Step::wait(7));
                    s.push(Step::expect("busy", 1));
                    s.push(Step::set("start", 1));
                    s.push(Step::wait(2));
                    s.push(Step::set("start", 0));
                }
                s.push(Step::until("done", 1, timeout));
                s.push(Step::expect("compute_cycles", u128::from(p.compute_cycles() as u32)));
                s.push(Step::expect("updates_done", updates));
            }
            Op::Unload => {
                let words = model.unload();
                expected.extend(word_beats(&words));
                s.push(Step::set("unload", 1));
                s.push(Step::wait(1));
                expect_load(&mut s, &mut pending_load);
                s.push(Step::set("unload", 0));
                beats_out += words.len() as u64;
                s.push(Step::out_beats("m_axis_p", beats_out));
                s.push(Step::until("busy", 0, timeout));
                if exact_timing {
                    s.push(Step::expect("last_unload_cycles", u128::from(p.unload_cycles() as u32)));
                }
            }
        }
    }
    s.push(Step::wait(2));
    expect_load(&mut s, &mut pending_load);
    s.push(Step::expect("busy", 0));
    s.push(Step::expect("updates_done", updates));
    s.push(Step::expect("loads_done", loads));
    s.push(Step::expect("framing_errors", errors));
    StreamVectors { inputs: vec![inputs], expected: vec![expected], status: vec![], control: ControlScript { steps: s }, memory: None }
}

/// The usual sequence on a problem: load `P`, `K`, `Z`; update; load a
/// second `K` and `Z` only; update again (with an ignored `start` pulse);
/// unload.
pub fn two_updates(first: &slamhdl_golden::kzkt::Problem, second: &slamhdl_golden::kzkt::Problem) -> Vec<Op> {
    use slamhdl_cores::kzkt::interface::load_words;
    vec![
        Op::Load { words: load_words(Some(&first.p), &first.k, &first.z), with_p: true },
        Op::Start { again: false },
        Op::Load { words: load_words(None, &second.k, &second.z), with_p: false },
        Op::Start { again: true },
        Op::Unload,
    ]
}

/// The array behind its AXI4-Lite slave (`slamhdl_cores::kzkt::axi`) as a
/// test design.
pub fn axi_design(p: &KzktParams) -> TestDesign {
    TestDesign::from_design(slamhdl_cores::kzkt::axi::build(p).unwrap_or_else(|e| panic!("{e}")))
}

/// Its bench: the AXI4-Lite ports and `irq` on the control script.
pub fn axi_tb(td: &TestDesign) -> TbSpec {
    slamhdl_gen::axi_tb_spec(td.design.top()).expect("the control ports exist")
}

/// One update of `pr` driven through the registers: the identifier and
/// the parameters read, the load frame, `start` written, `irq` awaited,
/// every counter read and checked, the sticky `done` cleared, `unload`
/// written and `P` expected on `m_axis_p`; a write and a read outside the
/// map answered `SLVERR`.
pub fn axi_vectors(p: &KzktParams, pr: &slamhdl_golden::kzkt::Problem, exact_timing: bool) -> StreamVectors {
    use slamhdl_cores::kzkt::axi::{regmap, ID_VALUE};
    use slamhdl_cores::kzkt::interface::load_words;
    use slamhdl_cosim::control::lite::{read, write};
    use slamhdl_hdl::blocks::axi_lite::{OKAY, SLVERR};
    let map = regmap(p);
    let off = |n: &str| map.register(n).unwrap_or_else(|| panic!("no register {n}")).offset;
    let c = "s_axi_control";
    let mut model = ArrayModel::new(p);
    let words = load_words(Some(&pr.p), &pr.k, &pr.z);
    model.load(&words, true);
    model.update();
    let inputs = word_beats(&words);
    let mut s = vec![];
    s.extend(read(c, off("id"), Some(ID_VALUE), OKAY));
    let cfg = p.n | p.pe_count << 16 | u32::from(p.mode == FpMode::FlushToZero) << 24 | u32::from(p.symmetric) << 25;
    s.extend(read(c, off("config"), Some(cfg), OKAY));
    s.extend(read(c, off("load"), Some(1), OKAY));
    s.extend(write(c, 0x3c, 7, SLVERR));
    s.extend(read(c, 0x3c, Some(0), SLVERR));
    s.push(Step::in_beats("s_axis_load", words.len() as u64));
    s.extend(write(c, off("command"), 1, OKAY));
    s.push(Step::until("irq", 1, 20 * p.compute_cycles() + 1000));
    s.extend(read(c, off("compute_cycles"), Some(p.compute_cycles() as u32), OKAY));
    s.extend(read(c, off("updates_done"), Some(1), OKAY));
    s.extend(read(c, off("loads_done"), Some(1), OKAY));
    s.extend(read(c, off("framing_errors"), Some(0), OKAY));
    if exact_timing {
        s.extend(read(c, off("last_load_cycles"), Some(words.len() as u32), OKAY));
    }
    s.extend(read(c, off("status"), Some(0), OKAY));
    s.extend(read(c, off("irq_status"), Some(1), OKAY));
    s.extend(write(c, off("irq_status"), 1, OKAY));
    s.extend(read(c, off("irq_status"), Some(0), OKAY));
    s.push(Step::wait(2));
    s.push(Step::expect("irq", 0));
    s.extend(write(c, off("command"), 2, OKAY));
    let n2 = u64::from(p.n) * u64::from(p.n);
    s.push(Step::out_beats("m_axis_p", n2));
    if exact_timing {
        s.extend(read(c, off("last_unload_cycles"), Some(p.unload_cycles() as u32), OKAY));
    }
    let expected = word_beats(&model.unload());
    StreamVectors { inputs: vec![inputs], expected: vec![expected], status: vec![], control: ControlScript { steps: s }, memory: None }
}
