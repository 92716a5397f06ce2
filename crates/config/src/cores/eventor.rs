//! The Eventor core (`design.core = "eventor"`, issue 10): its table
//! `[eventor]` and its fields. The DSI dimensions and the packet size are
//! not here: they are the `[emvs]` table's (`dim_x`, `dim_y`, `dim_z`,
//! `packet_size`), which the EMVS host reads too, so that the RTL and the
//! host agree by construction. This crate accepts `[emvs]` without looking
//! at it ([`crate::schema::DELEGATED_TABLES`]); `slamhdl-gen` reads it with
//! `slamhdl_emvs::EmvsConfig` and checks the RTL's limits on it.

use serde::Serialize;
use toml_edit::TableLike;

use crate::reader::TomlReader;
use crate::spec::{read_table, ChoiceField, CrossError, FieldSpec, IntArrayField, IntField, TableSpec};

/// The tables that apply only to this core: its own parameter table first.
pub const TABLE_NAMES: &[&str] = &["eventor"];

/// The `[eventor]` table: the accelerator's own parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct EventorConfig {
    /// `eventor.pe_count`: K, the number of PE_Zi (votes per clock);
    /// default 8, allowed 1..=32 (generation time).
    pub pe_count: u32,
    /// `eventor.mem_ports`: the vote execute unit's AXI4 master ports to the
    /// DSI in DRAM; default 4, allowed 1..=4.
    pub mem_ports: u32,
    /// `eventor.cache_lines`: lines of the vote unit's coalescing cache (one
    /// 32-byte DSI block each); default 4096, a power of two in 64..=16384.
    pub cache_lines: u32,
    /// `eventor.brick`: the DSI brick `[bx, by, bz]` of one 32-byte DDR
    /// block; default `[2, 2, 4]`, powers of two whose product is 16.
    pub brick: [u32; 3],
    /// `eventor.clear`: how a clear empties the DSI, `"full"` (zeros
    /// written over it, the default) or `"map"` (per-port block validity
    /// maps on chip; needs `mem_ports` in {1, 2, 4}).
    pub clear: &'static str,
}

impl Default for EventorConfig {
    fn default() -> Self {
        let brick = EVENTOR_BRICK.default.unwrap_or(&[2, 2, 4]);
        EventorConfig {
            pe_count: EVENTOR_PE_COUNT.default.unwrap_or(8) as u32,
            mem_ports: EVENTOR_MEM_PORTS.default.unwrap_or(4) as u32,
            cache_lines: EVENTOR_CACHE_LINES.default.unwrap_or(4096) as u32,
            brick: [brick[0] as u32, brick[1] as u32, brick[2] as u32],
            clear: EVENTOR_CLEAR.default.unwrap_or("full"),
        }
    }
}

/// `eventor.pe_count` — integer, default `8`, allowed `1..=32`. K, the
/// number of PE_Zi of the proportional projection: each canonical point is
/// projected on K consecutive planes per clock (up to K votes per clock),
/// so a packet takes `ceil(emvs.dim_z / K)` passes over its points.
pub const EVENTOR_PE_COUNT: IntField = IntField {
    table: "eventor",
    key: "pe_count",
    range: 1..=32,
    power_of_two: false,
    default: Some(8),
    meaning: "K: PE_Zi in the proportional projection, votes per clock (generation time)",
};

/// `eventor.mem_ports` — integer, default `4`, allowed `1..=4`. The vote
/// execute unit's AXI4 master ports to the DSI in DRAM (the Zynq-7020 has
/// four HP ports).
pub const EVENTOR_MEM_PORTS: IntField = IntField {
    table: "eventor",
    key: "mem_ports",
    range: 1..=4,
    power_of_two: false,
    default: Some(4),
    meaning: "AXI4 master ports to the DSI in DRAM; the Zynq-7020 has four HP ports (generation time)",
};

/// `eventor.cache_lines` — integer, default `4096`, a power of two in
/// `64..=16384`. The lines of the vote execute unit's coalescing cache, one
/// 32-byte DSI block each.
pub const EVENTOR_CACHE_LINES: IntField = IntField {
    table: "eventor",
    key: "cache_lines",
    range: 64..=16384,
    power_of_two: true,
    default: Some(4096),
    meaning: "lines of the vote unit's coalescing cache (one 32-byte DSI block each; generation time)",
};

/// `eventor.brick` — array of three integers, default `[2, 2, 4]`, each a
/// power of two, product 16. The DSI brick `[bx, by, bz]` stored in one
/// 32-byte DDR block (the layout of `slamhdl_emvs::dsi_memory`).
pub const EVENTOR_BRICK: IntArrayField = IntArrayField {
    table: "eventor",
    key: "brick",
    len: 3,
    each: 1..=16,
    power_of_two: true,
    product: Some(16),
    default: Some(&[2, 2, 4]),
    meaning: "the DSI brick [bx, by, bz] stored in one 32-byte DDR block (generation time)",
};

/// `eventor.clear` — string, default `"full"`, one of `"full"`, `"map"`.
/// How a `clear` (before a reference view) empties the DSI in DRAM:
/// `"full"` writes zeros over it (`blocks * 4 / mem_ports` cycles at
/// least); `"map"` resets on-chip block validity maps, one bit per 32-byte
/// block (a scan of `ceil(blocks / mem_ports / 1024) * 16` cycles): a
/// block's first write after the clear needs no read, and the host reads
/// the DSI back through the maps, which the unit writes at `map_base`
/// (`slamhdl_emvs::dsi_memory`, rule 6). `"map"` needs `mem_ports` in
/// {1, 2, 4} (checked by `slamhdl-gen`).
pub const EVENTOR_CLEAR: ChoiceField = ChoiceField {
    table: "eventor",
    key: "clear",
    options: &["full", "map"],
    default: Some("full"),
    meaning: "how a clear empties the DSI: \"full\" writes zeros over it, \"map\" resets on-chip block validity maps (needs mem_ports 1, 2 or 4; generation time)",
};

/// The core's own tables, for the schema.
pub const TABLES: &[TableSpec] = &[TableSpec {
    name: "eventor",
    required: "optional (core `eventor` only)",
    meaning: "Eventor accelerator parameters; its DSI and packet size are the `[emvs]` table's \
              ([docs/eventor-quantization.md](../../docs/eventor-quantization.md))",
}];

/// The fields of its own tables, in document order.
pub const FIELDS: &[FieldSpec] = &[
    FieldSpec::Int(&EVENTOR_PE_COUNT),
    FieldSpec::Int(&EVENTOR_MEM_PORTS),
    FieldSpec::Int(&EVENTOR_CACHE_LINES),
    FieldSpec::IntArray(&EVENTOR_BRICK),
    FieldSpec::Choice(&EVENTOR_CLEAR),
];

/// Reads the core's tables from the file's `root`. `chosen`: the design's
/// core is `eventor` (else its core is invalid and the table, when present,
/// is checked). `None` after a diagnostic.
pub fn read(r: &mut TomlReader<'_>, root: &dyn TableLike, _chosen: bool) -> Option<EventorConfig> {
    let t = read_table(r, root, FIELDS, "eventor", false);
    let pe_count = EVENTOR_PE_COUNT.read(r, t.as_ref());
    let mem_ports = EVENTOR_MEM_PORTS.read(r, t.as_ref());
    let cache_lines = EVENTOR_CACHE_LINES.read(r, t.as_ref());
    let brick = EVENTOR_BRICK.read(r, t.as_ref());
    let clear = EVENTOR_CLEAR.read(r, t.as_ref());
    let u = |v: i64| u32::try_from(v).ok();
    let brick = brick?;
    Some(EventorConfig {
        pe_count: u(pe_count?)?,
        mem_ports: u(mem_ports?)?,
        cache_lines: u(cache_lines?)?,
        brick: [u(brick[0])?, u(brick[1])?, u(brick[2])?],
        clear: clear?,
    })
}

/// Sets the integer field `field` (dotted) to `value`, already checked
/// against the field's range; `false` when the core has no such field.
pub fn set_int(c: &mut EventorConfig, field: &str, value: i64) -> bool {
    match field {
        "eventor.pe_count" => c.pe_count = value as u32,
        "eventor.mem_ports" => c.mem_ports = value as u32,
        "eventor.cache_lines" => c.cache_lines = value as u32,
        _ => return false,
    }
    true
}

/// The rules between fields that `c` violates: none (the rules that involve
/// `[emvs]` are checked by `slamhdl-gen`, which reads that table).
pub fn cross_errors(_c: &EventorConfig) -> Vec<CrossError> {
    Vec::new()
}
