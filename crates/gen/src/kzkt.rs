//! The `P - K Z K^T` core (`design.core = "kzkt"`, `docs/kzkt.md`): its
//! parameters from `[kzkt]` with the block RAM limit of the Zynq-7020
//! checked at `kzkt.n`, its elaboration, and its part of `report.json`
//! (`parameters`, `streams_layout`, `p_memory`, `control`, `dsp48e1`,
//! `performance`, `paper`).

use serde_json::{json, Value};
use slamhdl_config::{ConfigError, HardwareConfig, KzktConfig};
use slamhdl_cores::kzkt::interface::{KzktParams, CONTROL_INPUTS, CONTROL_OUTPUTS, DEVICE_RAMB36, OUT_FIFO_DEPTH, WRITE_BACK};
use slamhdl_cores::kzkt::{pe, top};
use slamhdl_hdl::blocks::fp32_add::ADD_LATENCY;
use slamhdl_hdl::blocks::fp32_mul::{FpMode, MUL_LATENCY};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::ElabError;

use crate::eventor::{at_field, PaperBudget};

/// The paper's whole SoC on the Zynq-7020 (Piat et al. 2018, Table 4: FAST
/// and tessellation, the correlator and the `P - K Z K^T` unit together):
/// the update alone must fit in it.
pub const PAPER_BUDGET: PaperBudget = PaperBudget {
    lut: 27_256,
    ff: 34_127,
    ramb36_equiv: 58.5,
    dsp48e1: 40,
    source: "Piat et al. 2018, Table 4: the whole SoC (FAST + tessellation, correlator, P - K Z K^T) on the Zynq-7020, \
             27,256 LUT, 34,127 slice registers, 40 DSP48E, 51 RAMB36 and 15 RAMB18; the update alone has no figures \
             of its own there",
};

/// The paper's time for one landmark correction: 0.25 ms at 96 MHz.
pub const PAPER_CYCLES: u64 = 24_000;

/// DSP48E1 of one binary32 multiplier (a 24 x 24 significand product).
pub const MUL_DSP48E1: u32 = 2;

/// The array's parameters for `cfg`: `prefix` from `design.name`, the rest
/// from `[kzkt]`; an `n` whose memories do not fit the device is reported
/// at `kzkt.n` with the largest `n` that fits this PE count.
pub fn params(cfg: &HardwareConfig, c: &KzktConfig) -> Result<KzktParams, ConfigError> {
    let p = KzktParams {
        prefix: cfg.name.clone(),
        n: c.n,
        pe_count: c.pe_count,
        mode: if c.flush_to_zero() { FpMode::FlushToZero } else { FpMode::Ieee },
        symmetric: c.symmetric,
    };
    if let Some(e) = p.check() {
        return Err(at_field(&cfg.path, &cfg.text, &format!("field `kzkt.n`: {e}")));
    }
    if !p.fits_device() {
        let max = KzktParams::max_n(p.pe_count);
        return Err(at_field(
            &cfg.path,
            &cfg.text,
            &format!(
                "field `kzkt.n` = {} does not fit the Zynq-7020's block RAM with {} PEs: P needs {} RAMB36 (and K {}) of the {DEVICE_RAMB36} (allowed 1..={max} with kzkt.pe_count = {})",
                p.n,
                p.pe_count,
                p.p_ramb36(),
                p.k_ramb36(),
                p.pe_count
            ),
        ));
    }
    Ok(p)
}

/// Builds the array.
pub fn elaborate(p: &KzktParams) -> Result<Design, ElabError> {
    top::build(p)
}

/// Adds the core's sections to the report `r`.
pub fn report(p: &KzktParams, clock_mhz: f64, r: &mut Value) {
    let n = u64::from(p.n);
    r["core"] = json!("kzkt");
    r["parameters"] = json!({
        "n": p.n,
        "pe_count": p.pe_count,
        "mode": if p.mode == FpMode::Ieee { "ieee" } else { "flush_to_zero" },
        "symmetric": p.symmetric,
        "arithmetic": "IEEE 754 binary32, round to nearest even, every NaN result 0x7fc00000; flush_to_zero: subnormal inputs read as zeros of their sign, results below 2^-126 flushed to zeros of their sign (docs/kzkt.md)",
        "order_of_operations": "KZ_i0 = K_i0 Z_00 + K_i1 Z_10, KZ_i1 = K_i0 Z_01 + K_i1 Z_11; m0 = KZ_i0 K_j0, m1 = KZ_i1 K_j1, s = m0 + m1, out_ij = P_ij - s; each rounded, no fused multiply-add",
    });
    r["streams_layout"] = json!({
        "s_axis_load": {
            "beat": "one binary32 bit pattern in tdata[31:0]",
            "frame": ["P row-major, n^2 words (only when load_p is 1 at the frame's first beat)", "K row-major, 2n words", "Z row-major, 4 words"],
            "words_with_p": p.load_beats(true),
            "words_without_p": p.load_beats(false),
            "tlast": "on the frame's last word, Z_11",
            "framing": "a frame whose tlast comes early keeps the words it delivered (a K row whose second word is missing keeps its old value); words after Z_11 up to tlast are dropped; both count in framing_errors",
            "tready": "1 while busy is 0 or a frame is open, not in a clock that takes start or unload",
        },
        "m_axis_p": {
            "beat": "one binary32 bit pattern in tdata[31:0]",
            "frame": "P row-major after an unload pulse, n^2 words; symmetric mode: entry (i, j) with j < i is entry (j, i)",
            "words": n * n,
            "tlast": "on P_n-1,n-1",
        },
    });
    r["p_memory"] = json!({
        "banks": p.pe_count,
        "words_per_bank": p.bank_depth(),
        "layout": "P_ij is word i C + floor(j / pe_count) of bank j mod pe_count, C = ceil(n / pe_count); updated in place",
        "slots_c": p.slots(),
        "p_ramb36_equiv": p.p_ramb36(),
        "k_and_kz": format!("per PE {} words of 64 bits each, in {}", p.slots(), if p.k_in_block_ram() { "block RAM" } else { "distributed RAM" }),
        "k_ramb36_equiv": p.k_ramb36(),
        "device_ramb36": DEVICE_RAMB36,
        "max_n_with_this_pe_count": KzktParams::max_n(p.pe_count),
    });
    let port = |(name, width, meaning): (&str, u32, &str), direction: &str| {
        json!({"name": name, "direction": direction, "width": width, "meaning": meaning})
    };
    r["control"] = Value::Array(
        CONTROL_INPUTS.iter().map(|&c| port(c, "in")).chain(CONTROL_OUTPUTS.iter().map(|&c| port(c, "out"))).collect(),
    );
    let mul = MUL_DSP48E1 * 2 * p.pe_count;
    r["dsp48e1"] = json!({
        "per_multiplier": MUL_DSP48E1,
        "total": mul,
        "explanation": format!("each PE has two binary32 multipliers, a 24 x 24 significand product each on two DSP48E1 (25 x 18); the adder and the subtractor use LUTs: {mul} for {} PEs", p.pe_count),
    });
    let cycles = p.compute_cycles();
    r["performance"] = json!({
        "compute_cycles": cycles,
        "compute_us": cycles as f64 / clock_mhz,
        "formula": "1 + 2 C + phase2_issue + 2 write_back: the clock that takes start, Phase I (2 C), Phase II (n C, or sum_i (C - floor(i / pe_count)) symmetric), each phase's drain",
        "phase1_issue_cycles": p.phase1_issue(),
        "phase2_issue_cycles": p.phase2_issue(),
        "write_back_cycles": WRITE_BACK,
        "pe_latency_cycles": pe::LATENCY,
        "multiplier_latency_cycles": MUL_LATENCY,
        "adder_latency_cycles": ADD_LATENCY,
        "entries_per_cycle": p.pe_count,
        "load_cycles_with_p": p.load_beats(true),
        "unload_cycles": p.unload_cycles(),
        "output_fifo_depth": OUT_FIFO_DEPTH,
        "clock_mhz": clock_mhz,
    });
    r["paper"] = json!({
        "landmark_correction_cycles": PAPER_CYCLES,
        "source": "Piat et al. 2018, section 7.2: 0.25 ms per landmark correction at 96 MHz (n = 159, 4 PEs)",
        "within": cycles <= PAPER_CYCLES,
    });
    r["paper_budget"] = PAPER_BUDGET.to_json();
}
