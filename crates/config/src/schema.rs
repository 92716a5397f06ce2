//! The hardware config schema, version 1: the tables, the fields, their
//! types, defaults and allowed ranges.
//!
//! A hardware config is a TOML file such as
//!
//! ```toml
//! # configs/fast_vga.toml
//! [design]
//! name = "fast_vga"
//! core = "fast"
//! clock_mhz = 100.0
//!
//! [image]
//! width = 640
//! height = 480
//!
//! [fast]
//! arc_length = 9
//! threshold = 20
//! pixel_output = false
//!
//! [tessellation]
//! enabled = true
//! tile_width = 40
//! tile_height = 40
//! ```
//!
//! Every field is described by one constant (defined with its table's module,
//! re-exported here) ([`DESIGN_NAME`],
//! [`DESIGN_CORE`], [`DESIGN_CLOCK_MHZ`], [`IMAGE_WIDTH`], [`IMAGE_HEIGHT`],
//! [`FAST_ARC_LENGTH`], [`FAST_THRESHOLD`], [`FAST_PIXEL_OUTPUT`],
//! [`TESSELLATION_ENABLED`], [`TESSELLATION_TILE_WIDTH`],
//! [`TESSELLATION_TILE_HEIGHT`], [`EVENTOR_PE_COUNT`], [`EVENTOR_MEM_PORTS`],
//! [`EVENTOR_CACHE_LINES`], [`EVENTOR_BRICK`], [`EVENTOR_CLEAR`], [`BRIEF_SEED`],
//! [`BRIEF_PIXEL_OUTPUT`], [`CORRELATOR_CORES`], [`CORRELATOR_CORNERS_ONLY`], [`KZKT_N`], [`KZKT_PE_COUNT`],
//! [`KZKT_MODE`], [`KZKT_SYMMETRIC`]), and [`FIELDS`] lists
//! them all.
//! The validator reads each field through its constant, so the ranges in the
//! messages, in [`schema_markdown`] and in `SCHEMA.md` are the ones enforced.
//!
//! Besides the per-field ranges, there are cross-field rules, checked after
//! the fields are read (and again after command-line overrides):
//!
//! - with tessellation enabled, the tile grid has at most
//!   [`MAX_TILE_COLUMNS`] columns, `ceil(image.width / tessellation.tile_width)`,
//!   and at most [`MAX_TILES`] tiles, `columns * ceil(image.height /
//!   tessellation.tile_height)` (`docs/tessellation.md`);
//! - the design has at least one output: `fast.pixel_output = false` together
//!   with `tessellation.enabled = false` is an error.
//!
//! Tables and fields not listed here are errors. A file without `[design]`
//! but with `[scene]` is not a hardware config but an event-camera scene
//! description (see [`crate::ConfigFile::NonHardware`]).
//!
//! The field types are in `spec.rs`; each core's tables, fields and rules
//! are in `cores/<core>.rs` (see the module `cores` for adding a core), and
//! this module lists them all ([`TABLES`], [`FIELDS`]).
//!
//! Besides its core's tables, a hardware config may hold tables that other
//! crates read ([`DELEGATED_TABLES`]: `[emvs]`, read by `slamhdl-emvs`); they
//! are accepted here and validated there.
//!
//! A config of core `eventor` has no `[image]`; its `[eventor]` table holds
//! K and the vote execute unit's parameters, and its DSI and packet size are
//! those of its `[emvs]` table:
//!
//! ```toml
//! # configs/eventor_davis.toml
//! [design]
//! name = "eventor_davis"
//! core = "eventor"
//! clock_mhz = 130.0
//!
//! [eventor]
//! pe_count = 8
//! mem_ports = 4
//! cache_lines = 4096
//! brick = [2, 2, 4]
//!
//! [emvs]
//! dim_x = 240
//! dim_y = 180
//! dim_z = 100
//! packet_size = 1024
//! ```

use crate::cores::{eventor, fast, image, kzkt, slam_frontend};

pub use crate::cores::fast::{
    FAST_ARC_LENGTH, FAST_PIXEL_OUTPUT, FAST_THRESHOLD, MAX_TILES, MAX_TILE_COLUMNS, TESSELLATION_ENABLED,
    TESSELLATION_TILE_HEIGHT, TESSELLATION_TILE_WIDTH,
};
pub use crate::cores::eventor::{EVENTOR_BRICK, EVENTOR_CACHE_LINES, EVENTOR_CLEAR, EVENTOR_MEM_PORTS, EVENTOR_PE_COUNT};
pub use crate::cores::image::{IMAGE_HEIGHT, IMAGE_WIDTH};
pub use crate::cores::kzkt::{KZKT_MODE, KZKT_N, KZKT_PE_COUNT, KZKT_SYMMETRIC};
pub use crate::cores::slam_frontend::{BRIEF_PIXEL_OUTPUT, BRIEF_SEED, CORRELATOR_CORES, CORRELATOR_CORNERS_ONLY};
pub use crate::cores::CoreKind;
pub use crate::spec::{
    BoolField, ChoiceField, FieldSpec, FloatField, IntArrayField, IntField, NameField, TableSpec, NAME_MAX_LEN,
    NAME_PATTERN,
};

/// The schema version that this crate reads.
pub const SCHEMA_VERSION: u32 = 1;

/// `design.name` — string, **required**, `^[a-z][a-z0-9_]{0,39}$`, not a
/// Verilog/SystemVerilog keyword. The prefix of every generated module name
/// and the name of the output directory.
pub const DESIGN_NAME: NameField = NameField {
    table: "design",
    key: "name",
    meaning: "prefix of every generated module name and the output directory name",
};

/// `design.core` — string, **required**, one of [`CoreKind::NAMES`]
/// (`"fast"`, `"eventor"`, `"slam_frontend"`, `"kzkt"`). Which accelerator core to generate.
pub const DESIGN_CORE: ChoiceField = ChoiceField {
    table: "design",
    key: "core",
    options: CoreKind::NAMES,
    default: None,
    meaning: "which accelerator core to generate",
};

/// `design.clock_mhz` — float, default `100.0`, allowed `1.0..=500.0`.
/// The target clock frequency in MHz, used for the XDC clock constraint.
/// An integer (`clock_mhz = 125`) is accepted.
pub const DESIGN_CLOCK_MHZ: FloatField = FloatField {
    table: "design",
    key: "clock_mhz",
    range: 1.0..=500.0,
    default: Some(100.0),
    meaning: "target clock frequency in MHz (the XDC clock constraint)",
};

/// The `[design]` table.
pub const DESIGN_TABLE: TableSpec = TableSpec {
    name: "design",
    required: "always",
    meaning: "what to generate and how to name it",
};

/// The fields of `[design]`, in document order.
pub const DESIGN_FIELDS: &[FieldSpec] =
    &[FieldSpec::Name(&DESIGN_NAME), FieldSpec::Choice(&DESIGN_CORE), FieldSpec::Float(&DESIGN_CLOCK_MHZ)];

/// Every table of the schema, in document order: `[design]`, the shared
/// `[image]`, then each core's own tables.
pub const TABLES: &[TableSpec] = &[
    DESIGN_TABLE,
    image::TABLE,
    fast::TABLES[0],
    fast::TABLES[1],
    eventor::TABLES[0],
    slam_frontend::TABLES[0],
    slam_frontend::TABLES[1],
    kzkt::TABLES[0],
];

/// Every field of the schema, in document order (that of [`TABLES`]).
pub const FIELDS: &[FieldSpec] = &[
    DESIGN_FIELDS[0],
    DESIGN_FIELDS[1],
    DESIGN_FIELDS[2],
    image::FIELDS[0],
    image::FIELDS[1],
    fast::FIELDS[0],
    fast::FIELDS[1],
    fast::FIELDS[2],
    fast::FIELDS[3],
    fast::FIELDS[4],
    fast::FIELDS[5],
    eventor::FIELDS[0],
    eventor::FIELDS[1],
    eventor::FIELDS[2],
    eventor::FIELDS[3],
    eventor::FIELDS[4],
    slam_frontend::FIELDS[0],
    slam_frontend::FIELDS[1],
    slam_frontend::FIELDS[2],
    slam_frontend::FIELDS[3],
    kzkt::FIELDS[0],
    kzkt::FIELDS[1],
    kzkt::FIELDS[2],
    kzkt::FIELDS[3],
];

/// Tables a hardware config may hold besides the schema's, whose contents
/// another crate validates: `[emvs]` (the EMVS host pipeline, read by
/// `slamhdl-emvs`; the Eventor core's configs hold both).
pub const DELEGATED_TABLES: &[&str] = &["emvs"];

impl FieldSpec {
    /// The field whose dotted path is `path`.
    pub fn find(path: &str) -> Option<FieldSpec> {
        FIELDS.iter().copied().find(|f| f.path() == path)
    }
}

/// The field table of `SCHEMA.md`, generated from [`FIELDS`] (a test checks
/// that `SCHEMA.md` contains exactly this).
pub fn schema_markdown() -> String {
    let mut s = String::from(
        "| field | type | default | allowed | meaning |\n| --- | --- | --- | --- | --- |\n",
    );
    for f in FIELDS {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            f.path(),
            f.type_name(),
            match f.default_str().as_str() {
                "required" => "**required**".to_string(),
                d => format!("`{d}`"),
            },
            match f {
                FieldSpec::Name(_) => f.allowed_str(),
                FieldSpec::Bool(_) => "`true` or `false`".to_string(),
                FieldSpec::Int(i) if i.power_of_two => {
                    format!("a power of two in `{}..={}`", i.range.start(), i.range.end())
                }
                FieldSpec::IntArray(a) => {
                    let each = format!("`{}..={}`", a.each.start(), a.each.end());
                    a.allowed().replace(&format!("{}..={}", a.each.start(), a.each.end()), &each)
                }
                _ => format!("`{}`", f.allowed_str()),
            },
            f.meaning()
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_and_tables_are_those_of_design_and_every_core() {
        let mut fields: Vec<FieldSpec> = DESIGN_FIELDS.to_vec();
        fields.extend_from_slice(image::FIELDS);
        fields.extend_from_slice(fast::FIELDS);
        fields.extend_from_slice(eventor::FIELDS);
        fields.extend_from_slice(slam_frontend::FIELDS);
        fields.extend_from_slice(kzkt::FIELDS);
        assert_eq!(FIELDS, fields.as_slice());
        let mut tables = vec![DESIGN_TABLE, image::TABLE];
        tables.extend_from_slice(fast::TABLES);
        tables.extend_from_slice(eventor::TABLES);
        tables.extend_from_slice(slam_frontend::TABLES);
        tables.extend_from_slice(kzkt::TABLES);
        assert_eq!(TABLES, tables.as_slice());
        for t in TABLES {
            assert!(FIELDS.iter().any(|f| f.table() == t.name), "table {} has no field", t.name);
        }
        for kind in CoreKind::ALL {
            for t in kind.tables().iter().chain(kind.shared_tables()) {
                assert!(TABLES.iter().any(|s| s.name == *t), "table {t} of core {kind} is not in TABLES");
            }
        }
    }
}
