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

/// The register map of the array behind its AXI4-Lite slave
/// (`slamhdl_cores::kzkt::axi`).
pub fn regmap(p: &KzktParams) -> slamhdl_hdl::blocks::regmap::RegMap {
    slamhdl_cores::kzkt::axi::regmap(p)
}

/// A bare-metal driver example for the array: one update, polled or on
/// the interrupt, from the header `header` (C99; the streams' DMA is the
/// caller's, as a comment shows).
pub fn driver_example(p: &KzktParams, header: &str) -> String {
    let n = format!("{}_KZKT", p.prefix.to_uppercase());
    format!(
        r#"/* {prefix}_kzkt_driver.c: one P - K Z K^T update on `{prefix}_kzkt_axi`
 * (docs/kzkt.md), bare metal. Generated by slamhdl; an example to copy.
 *
 * The load frame (P when LOAD.LOAD_P is 1, then K, then Z, row-major
 * binary32, TLAST on Z_11) goes to s_axis_load and P comes back on m_axis_p,
 * through an AXI DMA's MM2S and S2MM channels: start them with your DMA
 * driver where the comments say. */
#include <stdint.h>
#include "{header}"

#define REG(base, off) (*(volatile uint32_t *)((uintptr_t)(base) + (off)))

/* 0 when the hardware is this map's array of n = {n_val}, else -1. */
int kzkt_check(uintptr_t base)
{{
    if (REG(base, {n}_ID) != 0x{id:08x}u) {{
        return -1;
    }}
    uint32_t cfg = REG(base, {n}_CONFIG);
    return ((cfg & {n}_CONFIG_N_MASK) >> {n}_CONFIG_N_SHIFT) == {n_val}u ? 0 : -1;
}}

/* One update on the P, K and Z the array holds (the load frame already
 * sent). Returns the compute cycles, or 0 when the array was busy. */
uint32_t kzkt_update(uintptr_t base)
{{
    if (REG(base, {n}_STATUS) & 1u) {{
        return 0;
    }}
    REG(base, {n}_IRQ_STATUS) = {n}_IRQ_STATUS_DONE_MASK; /* clear an old done */
    REG(base, {n}_COMMAND) = {n}_COMMAND_START_MASK;
    while ((REG(base, {n}_IRQ_STATUS) & {n}_IRQ_STATUS_DONE_MASK) == 0u) {{
        /* or wait for the irq line */
    }}
    REG(base, {n}_IRQ_STATUS) = {n}_IRQ_STATUS_DONE_MASK;
    return REG(base, {n}_COMPUTE_CYCLES);
}}

/* The whole correction: load P, K, Z (with_p = 1) or K and Z only, update,
 * unload P. */
uint32_t kzkt_correct(uintptr_t base, int with_p)
{{
    REG(base, {n}_LOAD) = with_p ? {n}_LOAD_LOAD_P_MASK : 0u;
    /* start the DMA's MM2S transfer of the load frame here and wait for it:
     * {words_p} words with P, {words} without */
    uint32_t cycles = kzkt_update(base);
    /* start the DMA's S2MM transfer of {n2} words (P) here, then: */
    REG(base, {n}_COMMAND) = {n}_COMMAND_UNLOAD_MASK;
    /* wait for the S2MM transfer to finish */
    return cycles;
}}
"#,
        prefix = p.prefix,
        n_val = p.n,
        id = slamhdl_cores::kzkt::axi::ID_VALUE,
        words_p = p.load_beats(true),
        words = p.load_beats(false),
        n2 = u64::from(p.n) * u64::from(p.n),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> KzktParams {
        KzktParams { prefix: "ekf_t".into(), n: 159, pe_count: 4, mode: FpMode::Ieee, symmetric: false }
    }

    #[test]
    fn the_header_and_the_driver_compile_with_gcc() {
        let p = params();
        let map = regmap(&p);
        assert_eq!(map.check(), None);
        let dir = std::env::temp_dir().join(format!("slamhdl_kzkt_c_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let header = format!("{}_regs.h", map.name);
        std::fs::write(dir.join(&header), crate::regmap::c_header(&map, "test", "ekf_t")).unwrap();
        std::fs::write(dir.join("driver.c"), driver_example(&p, &header)).unwrap();
        // the header's offsets are the map's
        std::fs::write(
            dir.join("offsets.c"),
            format!(
                "#include \"{header}\"\n_Static_assert(EKF_T_KZKT_COMPUTE_CYCLES == {}u, \"offset\");\n_Static_assert(EKF_T_KZKT_LOAD_RESET == 1u, \"reset\");\n",
                map.register("compute_cycles").unwrap().offset
            ),
        )
        .unwrap();
        for f in ["driver.c", "offsets.c"] {
            let o = std::process::Command::new("gcc")
                .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c", f, "-o", "/dev/null"])
                .current_dir(&dir)
                .output()
                .expect("gcc runs");
            assert!(o.status.success(), "{f}: {}", String::from_utf8_lossy(&o.stderr));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
