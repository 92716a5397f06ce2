//! The Eventor core: its parameters from the config (`[eventor]`, and the
//! DSI and packet size of `[emvs]`, read with `slamhdl_emvs::EmvsConfig`
//! so that the RTL and the host agree by construction), its elaboration,
//! and its part of `report.json` (`core`, `parameters`, `packet_stream`,
//! `dsi_memory`, `control`, `dsp48e1`, `performance`, `paper_budget`).

use std::path::Path;

use serde_json::{json, Value};
use slamhdl_config::reader::TomlReader;
use slamhdl_config::{ConfigError, DiagnosticKind, EventorConfig, HardwareConfig};
use slamhdl_cores::eventor::interface::{
    header_beats, mask_words, BlockLayout, ClearMode, EventorParams, VoteParams, BLOCK_BYTES, CONTROL_INPUTS, CONTROL_OUTPUTS, H_WORDS,
    PACKET_BEAT_BITS,
};
use slamhdl_cores::eventor::{interface, rmw};
use slamhdl_cores::eventor::pe_zi::PeZiParams;
use slamhdl_cores::eventor::top::{self, EventorInfo};
use slamhdl_emvs::EmvsConfig;
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::ElabError;

/// DSP48E1 of PE_Z0: six `32 x 16` signed products at two DSP48E1 each.
pub const PE_Z0_DSP48E1: u32 = 12;
/// DSP48E1 of one PE_Zi: two `32 x 16` signed products at two each.
pub const PE_ZI_DSP48E1: u32 = 4;

/// The paper's whole accelerator on the Zynq-7020 (Li et al., DAC 2022):
/// LUT, FF, RAMB36 equivalents (its 64 KB, 11.43% of the device: 16 of its
/// 140 RAMB36) and the device's DSP48E1.
pub const PAPER_BUDGET: PaperBudget = PaperBudget {
    lut: 17_538,
    ff: 22_830,
    ramb36_equiv: 16.0,
    dsp48e1: 220,
    source: "the paper's whole accelerator (Li et al., DAC 2022) on the Zynq-7020: at most 17,538 LUT and \
             22,830 FF; its 64 KB of block RAM are 11.43% of the device, 16 of its 140 RAMB36; the device's \
             220 DSP48E1",
};

/// A resource budget: the most of each resource a design may use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperBudget {
    /// LUT sites.
    pub lut: u32,
    /// Flip-flops.
    pub ff: u32,
    /// Block RAM in RAMB36 equivalents (`RAMB36 + RAMB18 / 2`).
    pub ramb36_equiv: f64,
    /// DSP48E1 slices.
    pub dsp48e1: u32,
    /// Where the numbers come from.
    pub source: &'static str,
}

impl PaperBudget {
    /// The budget as the `paper_budget` object of `report.json` and
    /// `resources.json`.
    pub fn to_json(&self) -> Value {
        json!({
            "lut": self.lut,
            "ff": self.ff,
            "ramb36_equiv": self.ramb36_equiv,
            "dsp48e1": self.dsp48e1,
            "source": self.source,
        })
    }
}

/// The `[emvs]` table of `cfg` (its defaults when it has none), read by
/// `slamhdl-emvs` from the config's text.
pub fn emvs_config(cfg: &HardwareConfig) -> Result<EmvsConfig, ConfigError> {
    Ok(EmvsConfig::from_hardware_str(&cfg.path, &cfg.text)?.unwrap_or_default())
}

/// The top's parameters for `cfg`: `prefix` from `design.name`, K and the
/// vote execute unit's `mem_ports`, `cache_lines`, `brick` and `clear` from
/// `[eventor]`, the DSI and packet size from `[emvs]`; the RTL's limits
/// checked, a violation reported at the field (`PATH:LINE:COL: field
/// `emvs.dim_x` = 300 is out of range for the Eventor RTL (allowed 1..=256:
/// ..)`; `PATH: ..` for a field the file does not write).
pub fn params(cfg: &HardwareConfig, c: &EventorConfig) -> Result<EventorParams, ConfigError> {
    let e = emvs_config(cfg)?;
    let p = EventorParams {
        prefix: cfg.name.clone(),
        dsi: PeZiParams { dim_x: e.dim_x, dim_y: e.dim_y, dim_z: e.dim_z },
        packet_size: u32::try_from(e.packet_size).unwrap_or(u32::MAX),
        pe_count: c.pe_count,
        vote: VoteParams {
            mem_ports: c.mem_ports,
            cache_lines: c.cache_lines,
            brick: c.brick,
            clear: if c.clear == "map" { ClearMode::Map } else { ClearMode::Full },
        },
    };
    match p.check() {
        None => Ok(p),
        Some(msg) => Err(at_field(&cfg.path, &cfg.text, &msg)),
    }
}

/// `msg`, which names a field as "field `table.key`", as a diagnostic at
/// that field of `text` (at no position when the file does not write it).
pub(crate) fn at_field(path: &Path, text: &str, msg: &str) -> ConfigError {
    let field = msg.split('`').nth(1).unwrap_or("");
    let (table, key) = field.split_once('.').unwrap_or((field, ""));
    let mut r = TomlReader::new(path, text);
    let span = r.parse().and_then(|doc| {
        let t = r.table(doc.as_table(), table, None)?;
        t.get(key).and_then(|(_, span)| span)
    });
    let mut out = TomlReader::new(path, text);
    out.error(span, DiagnosticKind::OutOfRange, field, msg);
    out.into_error()
}

/// Builds the accelerator: its design, parameters and figures.
pub fn elaborate(p: &EventorParams) -> Result<(Design, EventorInfo), ElabError> {
    Ok((top::build(p)?, top::info(p)))
}

/// The DSP48E1 that the datapath's products need: `12 + 4 K` (the top's
/// [`EventorInfo::dsp48e1`]; a test checks that they agree).
pub fn dsp48e1(p: &EventorParams) -> u32 {
    PE_Z0_DSP48E1 + PE_ZI_DSP48E1 * p.pe_count
}

/// Adds the core's sections to the report `r`.
pub fn report(p: &EventorParams, info: &EventorInfo, clock_mhz: f64, r: &mut Value) {
    let d = p.dsi;
    let k = p.pe_count;
    let (mask, header) = (mask_words(d.dim_z), header_beats(d.dim_z));
    r["core"] = json!("eventor");
    r["parameters"] = json!({
        "dim_x": d.dim_x,
        "dim_y": d.dim_y,
        "dim_z": d.dim_z,
        "packet_size": p.packet_size,
        "pe_count": k,
        "mem_ports": p.vote.mem_ports,
        "cache_lines": p.vote.cache_lines,
        "brick": p.vote.brick,
        "clear": match p.vote.clear {
            ClearMode::Full => "full",
            ClearMode::Map => "map",
        },
        "groups": info.groups,
        "addr_bits": info.addr_bits,
        "clock_mhz": clock_mhz,
        "from": "dim_x, dim_y, dim_z and packet_size are the config's [emvs] table (the host's); pe_count, mem_ports, cache_lines, brick and clear are [eventor]",
    });
    r["packet_stream"] = json!({
        "port": "s_axis_packets",
        "tdata_width": PACKET_BEAT_BITS,
        "h_words": H_WORDS,
        "mask_words": mask,
        "phi_beats": 3 * d.dim_z,
        "header_beats": header,
        "event_beats": format!("E, 0..={} (events past packet_size are dropped and raise overflow)", p.packet_size),
        "max_beats": header + p.packet_size,
        "layout": [
            {"beats": H_WORDS, "tdata": "H' raw (sQ11.21, two's complement), row-major: h00, h01, h02, h10, .., h22"},
            {"beats": mask, "tdata": "the skip mask: bit b of word w is 1 when plane 32 w + b is skipped in this packet (plane_overflow); bits of planes >= dim_z are ignored"},
            {"beats": 3 * d.dim_z, "tdata": "per plane z = 0, 1, ..: phi_a, phi_bx, phi_by raw (sQ11.21); a skipped plane's values are ignored (send 0)"},
            {"beats": "E", "tdata": "the events, one per beat: x raw (sQ9.7) in [15:0], y raw in [31:16]"},
        ],
        "tlast": "1 on the packet's last beat: its last event's, or the last phi_by beat when the packet has no events (E = 0 is legal)",
        "framing_error": "a tlast before the last phi_by beat: the packet is counted in framing_errors and completed as a packet without events whose planes are all skipped (no votes); the next beat starts a new packet",
    });
    let lay = BlockLayout::of(p);
    let [bx, by, bz] = p.vote.brick;
    let [nbx, nby, nbz] = lay.n;
    let ports = p.vote.mem_ports;
    let shares: Vec<Value> = (0..ports)
        .map(|q| {
            let (reqs, beats, last) = rmw::clear_share(&lay, ports, q);
            json!({"port": q, "requests": reqs, "beats": beats, "last_request_beats": last})
        })
        .collect();
    r["dsi_memory"] = json!({
        "layout": {
            "brick": [bx, by, bz],
            "bricks": [nbx, nby, nbz],
            "blocks": lay.blocks(),
            "bytes": lay.bytes(),
            "block_bytes": BLOCK_BYTES,
            "block": "x / bx + bricks_x (y / by + bricks_y (z / bz)): one 32-byte block (one DDR slot of the memory model) per brick of bx x by x bz voxels",
            "offset": "x % bx + bx (y % by + by (z % bz)): the score's index in its block",
            "address": "dsi_base + 32 block + 2 offset, a little-endian u16 (dsi_base's bits 4:0 ignored; addresses wrap at 2^32)",
            "padding": "voxels of the padded grid beyond dim_x, dim_y or dim_z exist in memory, are zeroed by a clear and never voted",
            "host": "slamhdl_emvs::dsi_memory::DsiLayout reads the DSI back with these rules",
        },
        "ports": {
            "count": ports,
            "names": (0..ports).map(|q| format!("m_axi_dsi{q}")).collect::<Vec<_>>(),
            "data_bits": 64,
            "addr_bits": 32,
            "max_burst_beats": 16,
            "max_outstanding_per_direction": rmw::adapter_config().max_outstanding,
            "dispatch": "block b goes to port (b mod 16) mod mem_ports (b mod mem_ports for 1, 2 and 4 ports): a block always meets its earlier writes in one port's hazard window",
        },
        "vote_unit": {
            "merge": "a PP row (one canonical point on K planes) becomes one update per 32-byte block its votes fall in, one update per clock",
            "cache_lines": p.vote.cache_lines,
            "cache": "direct-mapped, line block mod cache_lines in block RAM: {valid, tag, 16 counts of 4 bits}; an update adds its votes to its line when the line holds its block and no count would pass 15, else the old line is evicted and the line restarts; a flush evicts every line when the front end holds no packet (or a clear waits)",
            "read_modify_write": "an eviction reads its block (4 beats), adds each count to its score saturating at 65535 (min(score + count, 65535)) and writes the block back (all strobes)",
            "hazard_window": rmw::WINDOW,
            "hazards": "each port keeps the blocks of its read-modify-writes in flight (read request to write response) in a window; an eviction of a block in the window waits until it has left, so no vote is lost whatever the latency",
        },
        "clear": {
            "how": "clear (a pulse) waits until every vote taken before it is in memory, then every port writes zeros over its 128-byte chunks of the DSI (chunk j = dsi_base + 128 j goes to port j mod mem_ports), 16-beat requests with all strobes; votes taken after the pulse wait in the cache until every write response is back",
            "slots": lay.blocks(),
            "min_cycles": lay.blocks() * 4 / u64::from(ports).min(4),
            "min_cycles_rule": "each port writes one 8-byte beat per cycle, the DDR one block per cycle: blocks x 4 / mem_ports cycles at least (blocks with 4 ports)",
            "shares": shares,
            "mode": match p.vote.clear {
                ClearMode::Full => "full",
                ClearMode::Map => "map",
            },
        },
        "validity_map": match p.vote.clear {
            ClearMode::Full => Value::Null,
            ClearMode::Map => json!({
                "bits_per_port": interface::map_bits(&lay, ports),
                "words_per_port": interface::map_words(&lay, ports),
                "bytes_per_port": interface::map_bytes_per_port(&lay, ports),
                "clear_cycles": interface::map_words(&lay, ports),
                "rule": "clear = \"map\": a clear writes no DSI byte; every port zeroes its on-chip map (one 64-bit word per cycle); block b is bit b >> log2(mem_ports) of port b mod mem_ports's map (1 = written since the last clear, 0 = all scores 0); an eviction whose bit is 0 writes its counts without a read and sets the bit; when the unit falls idle every port writes its map to map_base + q * bytes_per_port (bit i = bit i % 8 of byte i / 8), and the host reads the DSI back through the maps (slamhdl_emvs::dsi_memory rule 6)",
            }),
        },
        "memory_model": {
            "read_latency": 40,
            "write_latency": 20,
            "slots_per_cycle": 1,
            "block_bytes": 32,
            "max_outstanding": 8,
            "rule": "the DRAM model's defaults (crates/dram): one 32-byte block per cycle over all ports, reads and writes together; a read-modify-write costs two slots, a clear one per block",
        },
    });
    let port = |(name, width, meaning): (&str, u32, &str), direction: &str| {
        json!({"name": name, "direction": direction, "width": width, "meaning": meaning})
    };
    r["control"] = Value::Array(
        CONTROL_INPUTS.iter().map(|&c| port(c, "in")).chain(CONTROL_OUTPUTS.iter().map(|&c| port(c, "out"))).collect(),
    );
    r["dsp48e1"] = json!({
        "pe_z0": PE_Z0_DSP48E1,
        "per_pe_zi": PE_ZI_DSP48E1,
        "pe_zi_total": PE_ZI_DSP48E1 * k,
        "total": info.dsp48e1,
        "explanation": format!(
            "a DSP48E1 multiplies 25 x 18 bits, so a 32 x 16 signed product takes two; PE_Z0 has six 32 x 16 products \
             (H' (x, y, 1)) = {PE_Z0_DSP48E1}; each PE_Zi two (phi_a X0, phi_a Y0) = {PE_ZI_DSP48E1}; total 12 + 4 K = \
             {} for K = {k}",
            info.dsp48e1
        ),
    });
    // a full packet whose events are all kept, with the vote stream always ready
    let (e, n) = (u64::from(p.packet_size), u64::from(p.packet_size));
    let cp_full = e + u64::from(info.cp_overhead);
    let pp_full = u64::from(info.groups) * (u64::from(k) + n) + u64::from(info.pp_overhead);
    r["performance"] = json!({
        "items": "events",
        "cp_cycles_per_packet": "E + cp_overhead_cycles: the CP controller streams the packet's E events through PE_Z0 at one per clock, plus its latency and hand-over",
        "cp_overhead_cycles": info.cp_overhead,
        "pp_cycles_per_packet": "groups (K + n) + pp_overhead_cycles, with the vote stream always ready: n = the packet's Buf_I items (its kept canonical points, plus one no-point item when its last event is dropped or it has no events), one per clock against K planes, each group of K planes one pass",
        "pp_overhead_cycles": info.pp_overhead,
        "groups": info.groups,
        "full_packet": {
            "events": e,
            "cp_cycles": cp_full,
            "pp_cycles": pp_full,
            "cp_us": cp_full as f64 / clock_mhz,
            "pp_us": pp_full as f64 / clock_mhz,
            "definition": "a packet of packet_size events, all kept (n = E), at the target clock",
        },
        "pipelining": "every buffer is a double buffer: the loader fills packet k + 2 while the CP runs packet k + 1 and the PP packet k, so a packet costs the largest of the three (the PP's, for any K below dim_z) plus the hand-over cycles",
        "clock_mhz": clock_mhz,
    });
    r["paper_budget"] = PAPER_BUDGET.to_json();
}

#[cfg(test)]
mod tests {
    use super::*;
    use slamhdl_config::schema::EVENTOR_PE_COUNT;
    use slamhdl_cores::eventor::interface::MAX_PACKET_SIZE;
    use slamhdl_cores::eventor::pe_array::MAX_PE_COUNT;

    fn cfg(text: &str) -> HardwareConfig {
        slamhdl_config::parse_str(Path::new("configs/x.toml"), text).unwrap().into_hardware().unwrap()
    }

    const HEAD: &str = "[design]\nname = \"ev\"\ncore = \"eventor\"\n";

    fn params_of(text: &str) -> Result<EventorParams, String> {
        let c = cfg(text);
        let e = *c.core.as_eventor().unwrap();
        params(&c, &e).map_err(|e| e.to_string())
    }

    #[test]
    fn the_config_range_of_k_is_the_rtls() {
        assert_eq!(EVENTOR_PE_COUNT.range, 1..=i64::from(MAX_PE_COUNT));
    }

    #[test]
    fn the_config_values_of_the_vote_unit_are_the_rtls() {
        use slamhdl_config::schema::{EVENTOR_BRICK, EVENTOR_CACHE_LINES, EVENTOR_MEM_PORTS};
        use slamhdl_cores::eventor::interface::{CACHE_LINES, MAX_MEM_PORTS};
        let ok = params_of(HEAD).unwrap();
        let rtl = |vote: VoteParams| EventorParams { vote, ..ok.clone() }.check().is_none();
        assert_eq!(EVENTOR_MEM_PORTS.range, 1..=i64::from(MAX_MEM_PORTS));
        assert_eq!(EVENTOR_CACHE_LINES.range, i64::from(*CACHE_LINES.start())..=i64::from(*CACHE_LINES.end()));
        for n in 0..=(2 * 16384) {
            assert_eq!(EVENTOR_CACHE_LINES.allows(n), rtl(VoteParams { cache_lines: n as u32, ..ok.vote }), "{n}");
        }
        for b in 0..17i64 * 17 * 17 {
            let brick = [b % 17, (b / 17) % 17, b / 289];
            let rtl_brick = [brick[0] as u32, brick[1] as u32, brick[2] as u32];
            assert_eq!(EVENTOR_BRICK.allows(&brick), rtl(VoteParams { brick: rtl_brick, ..ok.vote }), "{brick:?}");
        }
    }

    #[test]
    fn params_come_from_eventor_and_emvs() {
        let p = params_of(&format!("{HEAD}[eventor]\npe_count = 5\n[emvs]\ndim_x = 64\ndim_y = 48\ndim_z = 33\npacket_size = 600\npose_index = 300\n")).unwrap();
        assert_eq!(p, EventorParams { prefix: "ev".into(), dsi: PeZiParams { dim_x: 64, dim_y: 48, dim_z: 33 }, packet_size: 600, pe_count: 5, vote: VoteParams::default() });
        // without [emvs] and [eventor]: the defaults
        let p = params_of(HEAD).unwrap();
        assert_eq!((p.dsi, p.packet_size, p.pe_count), (PeZiParams { dim_x: 240, dim_y: 180, dim_z: 100 }, 1024, 8));
        assert_eq!(p.vote, VoteParams::default());
        // the vote execute unit's fields
        let p = params_of(&format!("{HEAD}[eventor]\nmem_ports = 2\ncache_lines = 256\nbrick = [4, 1, 4]\n")).unwrap();
        assert_eq!(p.vote, VoteParams { mem_ports: 2, cache_lines: 256, brick: [4, 1, 4], ..VoteParams::default() });
        // clear = "map", and its rule on mem_ports reported at the field
        let p = params_of(&format!("{HEAD}[eventor]\nmem_ports = 2\nclear = \"map\"\n")).unwrap();
        assert_eq!(p.vote, VoteParams { mem_ports: 2, clear: ClearMode::Map, ..VoteParams::default() });
        let e = params_of(&format!("{HEAD}[eventor]\nmem_ports = 3\nclear = \"map\"\n")).unwrap_err();
        assert!(e.contains("eventor.clear") && e.contains("{1, 2, 4}"), "{e}");
        assert_eq!(params_of(&format!("{HEAD}[eventor]\nmem_ports = 3\nclear = \"full\"\n")).unwrap().vote.clear, ClearMode::Full);
    }

    #[test]
    fn the_rtls_limits_are_reported_at_the_field() {
        assert_eq!(
            params_of(&format!("{HEAD}[emvs]\ndim_x = 300\n")).unwrap_err(),
            "configs/x.toml:5:9: field `emvs.dim_x` = 300 is out of range for the Eventor RTL (allowed 1..=256: voxel coordinates are 8-bit)"
        );
        assert!(params_of(&format!("{HEAD}[emvs]\ndim_z = 256\ndim_y = 257\n"))
            .unwrap_err()
            .starts_with("configs/x.toml:6:9: field `emvs.dim_y` = 257 is out of range for the Eventor RTL"));
        assert!(params_of(&format!("{HEAD}[emvs]\npacket_size = 20000\n"))
            .unwrap_err()
            .starts_with(&format!("configs/x.toml:5:15: field `emvs.packet_size` = 20000 is out of range for the Eventor RTL (allowed 1..={MAX_PACKET_SIZE}")));
        // the host's own limits come first, from slamhdl-emvs
        assert_eq!(
            params_of(&format!("{HEAD}[emvs]\npacket_size = 0\n")).unwrap_err(),
            "configs/x.toml:5:15: field `emvs.packet_size` = 0 is out of range (allowed 1..=1048576)"
        );
    }

    #[test]
    fn the_report_and_the_testbench() {
        let c = cfg(&format!("{HEAD}clock_mhz = 130.0\n"));
        let g = crate::generate(&c).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(g.elaborated.design.top().name, "ev_eventor");
        let (_, bytes) = g.rtl.iter().find(|(p, _)| p == "report.json").unwrap();
        let r: Value = serde_json::from_slice(bytes).unwrap();
        assert_eq!(r["core"], "eventor");
        assert_eq!(r["clock"]["target_mhz"], 130.0);
        let p = &r["parameters"];
        assert_eq!((p["dim_x"].as_u64(), p["dim_y"].as_u64(), p["dim_z"].as_u64()), (Some(240), Some(180), Some(100)));
        assert_eq!((p["packet_size"].as_u64(), p["pe_count"].as_u64(), p["groups"].as_u64()), (Some(1024), Some(8), Some(13)));
        assert_eq!((p["addr_bits"].as_u64(), p["clock_mhz"].as_f64()), (Some(23), Some(130.0)));
        assert_eq!((p["mem_ports"].as_u64(), p["cache_lines"].as_u64()), (Some(4), Some(4096)));
        assert_eq!(p["brick"], json!([2, 2, 4]));
        let ps = &r["packet_stream"];
        assert_eq!((ps["mask_words"].as_u64(), ps["header_beats"].as_u64()), (Some(4), Some(9 + 4 + 300)));
        assert_eq!(ps["max_beats"].as_u64(), Some(313 + 1024));
        assert_eq!(ps["layout"].as_array().unwrap().len(), 4);
        let dm = &r["dsi_memory"];
        assert_eq!((dm["layout"]["blocks"].as_u64(), dm["layout"]["bytes"].as_u64()), (Some(270_000), Some(8_640_000)));
        assert_eq!(dm["layout"]["bricks"], json!([120, 90, 25]));
        assert_eq!(dm["ports"]["names"], json!(["m_axi_dsi0", "m_axi_dsi1", "m_axi_dsi2", "m_axi_dsi3"]));
        // the clearing shares cover the DSI's beats exactly
        let beats: u64 = dm["clear"]["shares"].as_array().unwrap().iter().map(|s| s["beats"].as_u64().unwrap()).sum();
        assert_eq!(beats, 8_640_000 / 8);
        let control = r["control"].as_array().unwrap();
        assert_eq!(control.len(), CONTROL_INPUTS.len() + CONTROL_OUTPUTS.len());
        assert_eq!((control[0]["name"].as_str(), control[0]["direction"].as_str()), (Some("start"), Some("in")));
        for (c, (name, width, _)) in control[CONTROL_INPUTS.len()..].iter().zip(CONTROL_OUTPUTS) {
            assert_eq!((c["name"].as_str(), c["direction"].as_str(), c["width"].as_u64()), (Some(name), Some("out"), Some(u64::from(width))));
        }
        assert_eq!((r["dsp48e1"]["total"].as_u64(), r["dsp48e1"]["pe_z0"].as_u64()), (Some(44), Some(12)));
        assert_eq!(r["paper_budget"]["lut"].as_u64(), Some(17_538));
        let info = top::info(&params(&c, c.core.as_eventor().unwrap()).unwrap());
        let perf = &r["performance"];
        assert_eq!(perf["cp_overhead_cycles"].as_u64(), Some(u64::from(info.cp_overhead)));
        assert_eq!(perf["pp_overhead_cycles"].as_u64(), Some(u64::from(info.pp_overhead)));
        assert_eq!(perf["full_packet"]["cp_cycles"].as_u64(), Some(1024 + u64::from(info.cp_overhead)));
        assert_eq!(perf["full_packet"]["pp_cycles"].as_u64(), Some(13 * (8 + 1024) + u64::from(info.pp_overhead)));
        // the streams and every control port are ports of the top
        let ports: Vec<&str> = r["ports"].as_array().unwrap().iter().filter_map(|p| p["name"].as_str()).collect();
        for name in ["s_axis_packets_tdata", "s_axis_packets_tlast", "m_axi_dsi0_araddr", "m_axi_dsi3_wdata", "dsi_base", "clear"] {
            assert!(ports.contains(&name), "{name}");
        }
        // the testbench: start driven, the status and counters watched by the control script
        let names = |v: &[slamhdl_cosim::spec::ScalarPort]| v.iter().map(|p| (p.name.clone(), p.width)).collect::<Vec<_>>();
        assert_eq!(
            names(&g.tb.control_in),
            [("start".to_string(), 1), ("clear".to_string(), 1), ("dsi_base".to_string(), 32), ("map_base".to_string(), 32)]
        );
        assert_eq!(names(&g.tb.control_out), CONTROL_OUTPUTS.iter().map(|c| (c.0.to_string(), c.1)).collect::<Vec<_>>());
        assert!(g.tb.sideband.is_empty() && g.tb.status.is_empty());
        assert_eq!((g.tb.in_streams.len(), g.tb.out_streams.len(), g.tb.axi.len()), (1, 0, 4));
    }

    #[test]
    fn resources_json_has_the_papers_budget_beside_the_counts() {
        let g = crate::generate(&cfg(HEAD)).unwrap();
        let res = slamhdl_flow::Resources {
            top: "ev_eventor".into(),
            rtl_sha256: String::new(),
            lut1: 0,
            lut2: 0,
            lut3: 0,
            lut4: 0,
            lut5: 0,
            lut6: 0,
            inv: 0,
            lut_total: 17_539,
            srl: 0,
            lutram: 0,
            lutram_luts: 0,
            ff: 100,
            carry4: 0,
            dsp48e1: 44,
            ramb18e1: 1,
            ramb36e1: 15,
            muxf7: 0,
            muxf8: 0,
            latches: 0,
            logic_depth: 1,
            lut_levels: 1,
            ltp_depth: 1,
            critical_path: String::new(),
            bram36_equiv: 15.5,
            other_cells: Default::default(),
            warnings: vec![],
            yosys_version: String::new(),
            tool_flags: String::new(),
        };
        let text = crate::resources_json(&g.elaborated, &res);
        assert!(text.ends_with("}\n"));
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["dsp48e1"].as_u64(), Some(44));
        assert_eq!(v["paper_budget"]["dsp48e1"].as_u64(), Some(220));
        assert_eq!(v["paper_budget"]["ramb36_equiv"].as_f64(), Some(16.0));
        assert_eq!(v["within_paper_budget"], json!({"lut": false, "ff": true, "ramb36_equiv": true, "dsp48e1": true}));
        // the counts come first, in their own order, as without a budget
        let plain = res.to_json();
        assert!(text.starts_with(plain.trim_end().trim_end_matches('}').trim_end()), "{text}");
        // the same Resources read back
        let back: slamhdl_flow::Resources = serde_json::from_str(&text).unwrap();
        assert_eq!(back, res);
    }

    #[test]
    fn the_shipped_configs_share_their_dsi_and_packets() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let read = |f: &str| slamhdl_config::parse_hardware_file(&root.join(f)).unwrap_or_else(|e| panic!("{e}"));
        let (a, b) = (read("eventor_davis.toml"), read("eventor_davis_fast.toml"));
        let (ea, eb) = (emvs_config(&a).unwrap(), emvs_config(&b).unwrap());
        assert_eq!(ea, EmvsConfig::default());
        // the fast config differs only in its reference-view policy
        assert_eq!(EmvsConfig { reference: ea.reference, keyview_distance: ea.keyview_distance, ..eb }, ea);
        let (pa, pb) = (crate::eventor_params(&a).unwrap().unwrap(), crate::eventor_params(&b).unwrap().unwrap());
        assert_eq!((pa.pe_count, pa.groups(), pb.pe_count, pb.groups()), (8, 13, 20, 5));
        assert_eq!(pb.dsi.dim_z % pb.pe_count, 0, "no idle PE in the last group");
        assert_eq!((pa.packet_size, pa.dsi), (pb.packet_size, pb.dsi));
        assert!(dsp48e1(&pb) <= 110, "the fast config within half the device's DSP48E1");
    }

    #[test]
    fn dsp_count() {
        let p = params_of(HEAD).unwrap();
        assert_eq!(dsp48e1(&p), 44);
        assert_eq!(dsp48e1(&EventorParams { pe_count: 25, ..p.clone() }), 112);
        for k in 1..=MAX_PE_COUNT {
            let p = EventorParams { pe_count: k, ..p.clone() };
            assert_eq!(dsp48e1(&p), top::info(&p).dsp48e1, "K = {k}: the report's explanation and the top's figure");
        }
    }
}
