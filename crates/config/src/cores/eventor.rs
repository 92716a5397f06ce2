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
use crate::spec::{read_table, CrossError, FieldSpec, IntField, TableSpec};

/// The tables that apply only to this core: its own parameter table first.
pub const TABLE_NAMES: &[&str] = &["eventor"];

/// The `[eventor]` table: the accelerator's own parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct EventorConfig {
    /// `eventor.pe_count`: K, the number of PE_Zi (votes per clock);
    /// default 8, allowed 1..=32 (generation time).
    pub pe_count: u32,
}

impl Default for EventorConfig {
    fn default() -> Self {
        EventorConfig { pe_count: EVENTOR_PE_COUNT.default.unwrap_or(8) as u32 }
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
    default: Some(8),
    meaning: "K: PE_Zi in the proportional projection, votes per clock (generation time)",
};

/// The core's own tables, for the schema.
pub const TABLES: &[TableSpec] = &[TableSpec {
    name: "eventor",
    required: "optional (core `eventor` only)",
    meaning: "Eventor accelerator parameters; its DSI and packet size are the `[emvs]` table's \
              ([docs/eventor-quantization.md](../../docs/eventor-quantization.md))",
}];

/// The fields of its own tables, in document order.
pub const FIELDS: &[FieldSpec] = &[FieldSpec::Int(&EVENTOR_PE_COUNT)];

/// Reads the core's tables from the file's `root`. `chosen`: the design's
/// core is `eventor` (else its core is invalid and the table, when present,
/// is checked). `None` after a diagnostic.
pub fn read(r: &mut TomlReader<'_>, root: &dyn TableLike, _chosen: bool) -> Option<EventorConfig> {
    let t = read_table(r, root, FIELDS, "eventor", false);
    let pe_count = EVENTOR_PE_COUNT.read(r, t.as_ref());
    Some(EventorConfig { pe_count: u32::try_from(pe_count?).ok()? })
}

/// Sets the integer field `field` (dotted) to `value`, already checked
/// against the field's range; `false` when the core has no such field.
pub fn set_int(c: &mut EventorConfig, field: &str, value: i64) -> bool {
    match field {
        "eventor.pe_count" => c.pe_count = value as u32,
        _ => return false,
    }
    true
}

/// The rules between fields that `c` violates: none (the rules that involve
/// `[emvs]` are checked by `slamhdl-gen`, which reads that table).
pub fn cross_errors(_c: &EventorConfig) -> Vec<CrossError> {
    Vec::new()
}
