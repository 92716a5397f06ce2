//! The SLAM front end (`design.core = "slam_frontend"`): its parameters
//! from the config (the BRIEF tests drawn from `[brief] seed` by
//! `slamhdl_golden::brief::pairs`, the generator of `docs/brief.md` rule 5),
//! its elaboration, its part of `report.json` (`brief.pairs`, the register
//! map, the rate and latency) and the C header of its register map.

use serde_json::{json, Value};
use slamhdl_config::cores::slam_frontend::SlamFrontendConfig;
use slamhdl_cores::frontend::regmap as rm;
use slamhdl_cores::frontend::{FrontendInfo, FrontendParams};
use slamhdl_cores::tessellation::TileGeometry;
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::ElabError;

use crate::eventor::PaperBudget;

/// The paper's resources for the front end (Piat et al. 2018, Table 1 and
/// section 6.3): FAST + tessellation 5,963 LUT and 8,281 FF, the correlator
/// 18% of the Zynq-7020's 53,200 LUT and 6% of its 106,400 registers, its
/// BRAM 836 kb at VGA (23.2 RAMB36) plus FAST's one.
pub const PAPER_BUDGET: PaperBudget = PaperBudget {
    lut: 15_539,
    ff: 14_665,
    ramb36_equiv: 24.5,
    dsp48e1: 0,
    source: "Piat et al. 2018 on the Zynq-7020: FAST + tessellation 5,963 LUT and 8,281 FF (Table 1), the correlator \
             18% of the 53,200 LUT (9,576) and 6% of the 106,400 registers (6,384), 836 kb of block RAM at VGA \
             (23.2 RAMB36) and FAST's one RAMB36; no DSP48E1",
};

/// The correlator array's LUT aim: 12% of the device (6,384).
pub const CORRELATOR_LUT_AIM: u32 = 6_384;

/// The front end's parameters for a design named `name`.
pub fn params(name: &str, c: &SlamFrontendConfig) -> FrontendParams {
    let mut fast = crate::fast::params(name, &c.fast);
    let pairs = slamhdl_golden::brief::pairs(u64::from(c.brief.seed));
    fast.brief = Some(pairs);
    FrontendParams {
        fast,
        cores: c.correlator.cores,
        corners_only: c.correlator.corners_only,
        descriptor_output: c.brief.pixel_output,
    }
}

/// Builds the front end: its design, parameters and figures.
pub fn elaborate(name: &str, c: &SlamFrontendConfig) -> Result<(Design, FrontendParams, FrontendInfo), ElabError> {
    let p = params(name, c);
    let design = slamhdl_cores::frontend::build(&p)?;
    let info = p.info();
    Ok((design, p, info))
}

/// Adds the core's sections to the report `r`.
pub fn report(p: &FrontendParams, info: &FrontendInfo, r: &mut Value) {
    let (w, h) = (p.fast.width as u64, p.fast.height as u64);
    let pairs = p.fast.brief.as_ref().expect("the front end has BRIEF");
    let g: TileGeometry = p.geometry();
    r["core"] = json!("slam_frontend");
    r["parameters"] = json!({
        "width": p.fast.width, "height": p.fast.height, "arc_length": p.fast.arc_length,
        "threshold_default": p.fast.threshold,
        "threshold_port": "threshold[7:0], sampled on each frame's first beat; 0 selects threshold_default",
        "correlator_cores": p.cores, "corners_only": p.corners_only,
    });
    r["brief"] = json!({
        "tests": pairs.len(),
        "patch": "9x9, offsets -4..=4, y downwards (docs/brief.md)",
        "bit_rule": "bit m is 1 when I(p + (dx1, dy1)) < I(p + (dx2, dy2)) for pairs[m]",
        "pairs": pairs.iter().map(|t| json!([t[0], t[1], t[2], t[3]])).collect::<Vec<_>>(),
        "described": "4 <= x <= W - 5 and 4 <= y <= H - 5",
    });
    r["tessellation"] = json!({
        "tile_width": g.tile_width, "tile_height": g.tile_height, "cols": g.cols, "rows": g.rows,
    });
    r["correlator"] = json!({
        "cores": p.cores,
        "corners_only": p.corners_only,
        "hamming_latency_cycles": info.hamming_latency,
        "hamming_latency_paper_cycles": 4,
        "core_latency_cycles": slamhdl_cores::frontend::correlator::CORE_LATENCY,
    });
    r["register_map"] = register_map_json(p);
    r["performance"] = json!({
        "items": "pixels",
        "items_per_cycle": 1.0,
        "window_delay_beats": info.window_delay,
        "load_cycles": info.load_cycles,
        "store_cycles": info.store_cycles,
        "frame_latency_cycles": info.frame_latency,
        "frame_cycles_stall_free": w * h + info.frame_latency as u64,
        "frame_cycles_definition": "cycles from the first pixel handshake to the last m_axis_matches handshake of a \
            stall-free frame: W*H + frame_latency_cycles (the window delay, the pipeline, the store of the results); \
            before it, the load of the cores' configuration holds the first pixel for load_cycles + 1 cycles",
    });
    r["output_layout"] = json!({
        "m_axis_tiles": {
            "one_beat_per": "tile, row-major order",
            "fields": "see streams[] (score, x, y, found, col, row, described, descriptor from bit 0); described is 0 \
                       for a corner too close to the border and when found is 0; descriptor is 0 when not described",
            "tuser": "tile (0, 0)", "tlast": "last tile of a tile row",
        },
        "m_axis_matches": {
            "one_beat_per": "correlator core, after each frame, core 0 first",
            "fields": "core, found, x, y, distance, descriptor from bit 0; all 0 but core when not found",
            "tuser": "core 0", "tlast": "core M - 1",
        },
    });
    r["paper_budget"] = PAPER_BUDGET.to_json();
}

/// The register map as `report.json` lists it.
fn register_map_json(p: &FrontendParams) -> Value {
    let regs: Vec<Value> = rm::REGISTERS
        .iter()
        .map(|&(name, a, access, meaning)| {
            let per_core = access.contains("per core");
            json!({
                "name": name,
                "word": if per_core { format!("16c + {a}") } else { format!("{a:#05x}") },
                "byte_offset": if per_core { format!("64c + {}", 4 * a) } else { format!("{:#06x}", 4 * a) },
                "access": access,
                "meaning": meaning,
            })
        })
        .collect();
    json!({
        "port": "host_en, host_we, host_addr[10:0] (word address), host_wdata[31:0]; host_rdata[31:0] the cycle after a host_en cycle",
        "byte_address": "word address * 4 (for an AXI4-Lite wrapper)",
        "cores": p.cores,
        "registers": regs,
        "c_header": format!("{}_regs.h", p.fast.prefix),
        "protocol": "a frame uses the references and ROIs in the map when its first pixel arrives (the input is held \
                     while they load); after its last pixel the results are stored, sent on m_axis_matches, and \
                     result_available is set; read them before the next frame's store",
    })
}

/// The C header of the register map, `<name>_regs.h`.
pub fn c_header(p: &FrontendParams, generator: &str) -> String {
    let n = p.fast.prefix.to_uppercase();
    let mut s = format!(
        "/* {name}_regs.h: the register map of the SLAM front end `{name}_frontend`\n \
         * (docs/brief.md). Generated by {generator}; do not edit.\n \
         * Byte offsets from the map's base; every register is 32 bits. */\n\
         #ifndef {n}_REGS_H\n#define {n}_REGS_H\n\n",
        name = p.fast.prefix
    );
    s += &format!("#define {n}_CORES {}u\n", p.cores);
    s += &format!("#define {n}_WIDTH {}u\n#define {n}_HEIGHT {}u\n\n", p.fast.width, p.fast.height);
    s += &format!("/* core c's registers: {n}_CORE(c) + offset */\n#define {n}_CORE(c) ((c) * {}u)\n", 4 * rm::CORE_WORDS);
    for &(name, a, access, meaning) in rm::REGISTERS {
        let per_core = access.contains("per core");
        if per_core {
            s += &format!("#define {n}_{name} 0x{:02x}u /* {access}: {meaning} */\n", 4 * a);
        }
    }
    s += "\n/* global registers */\n";
    for &(name, a, access, meaning) in rm::REGISTERS {
        if !access.contains("per core") {
            s += &format!("#define {n}_{name} 0x{:04x}u /* {access}: {meaning} */\n", 4 * a);
        }
    }
    s += &format!(
        "\n#define {n}_ID_VALUE 0x{:08x}u\n#define {n}_STATUS_RESULT_AVAILABLE 0x1u\n#define {n}_STATUS_BUSY 0x2u\n\
         #define {n}_CONTROL_ARM 0x1u\n#define {n}_RES_STATUS_FOUND 0x80000000u\n\n#endif /* {n}_REGS_H */\n",
        rm::ID_VALUE
    );
    s
}
