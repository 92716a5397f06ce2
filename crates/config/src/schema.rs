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
//! Every field is described by one constant below ([`DESIGN_NAME`],
//! [`DESIGN_CORE`], [`DESIGN_CLOCK_MHZ`], [`IMAGE_WIDTH`], [`IMAGE_HEIGHT`],
//! [`FAST_ARC_LENGTH`], [`FAST_THRESHOLD`], [`FAST_PIXEL_OUTPUT`],
//! [`TESSELLATION_ENABLED`], [`TESSELLATION_TILE_WIDTH`],
//! [`TESSELLATION_TILE_HEIGHT`]), and [`FIELDS`] lists them all.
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
//! # Adding a core
//!
//! 1. Add a variant to [`CoreKind`] (and to [`CoreKind::ALL`], `as_str`, `table`, `tables`).
//! 2. Add a `pub const` field spec per parameter and list it in [`FIELDS`].
//! 3. Add a config struct and read each field with one line in `validate.rs`.

use std::fmt;
use std::ops::RangeInclusive;

use serde::Serialize;

/// The schema version that this crate reads.
pub const SCHEMA_VERSION: u32 = 1;

/// The kind of accelerator core a config generates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CoreKind {
    /// The FAST-9/16 (up to FAST-12/16) corner detector, `docs/fast.md`.
    /// Its parameters are in the `[fast]` table.
    Fast,
}

impl CoreKind {
    /// Every core, in the order they are listed in messages.
    pub const ALL: &'static [CoreKind] = &[CoreKind::Fast];

    /// The names accepted in `design.core`, in the order of [`CoreKind::ALL`].
    pub const NAMES: &'static [&'static str] = &["fast"];

    /// The name used in `design.core`.
    pub fn as_str(self) -> &'static str {
        match self {
            CoreKind::Fast => "fast",
        }
    }

    /// The core's own parameter table (`[fast]`), if it has one.
    pub fn table(self) -> Option<&'static str> {
        match self {
            CoreKind::Fast => Some("fast"),
        }
    }

    /// Every table that applies only to this core: its own parameter table
    /// ([`CoreKind::table`]) first, then the others (`[tessellation]`).
    pub fn tables(self) -> &'static [&'static str] {
        match self {
            CoreKind::Fast => &["fast", "tessellation"],
        }
    }

    /// Whether the core needs the `[image]` table.
    pub fn needs_image(self) -> bool {
        match self {
            CoreKind::Fast => true,
        }
    }

    /// The core named `name` in `design.core`.
    pub fn from_name(name: &str) -> Option<CoreKind> {
        CoreKind::ALL.iter().copied().find(|c| c.as_str() == name)
    }
}

impl fmt::Display for CoreKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An integer field: TOML integer, within `range` (inclusive).
#[derive(Debug, Clone, PartialEq)]
pub struct IntField {
    /// The table it lives in (`fast`).
    pub table: &'static str,
    /// Its key in that table (`threshold`).
    pub key: &'static str,
    /// Allowed values, inclusive.
    pub range: RangeInclusive<i64>,
    /// The value used when the field is absent; `None` means required.
    pub default: Option<i64>,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// A floating-point field: TOML float (an integer is accepted too), within
/// `range` (inclusive; NaN and infinities are out of range).
#[derive(Debug, Clone, PartialEq)]
pub struct FloatField {
    /// The table it lives in.
    pub table: &'static str,
    /// Its key in that table.
    pub key: &'static str,
    /// Allowed values, inclusive.
    pub range: RangeInclusive<f64>,
    /// The value used when the field is absent; `None` means required.
    pub default: Option<f64>,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// A design-name field: TOML string matching [`NAME_PATTERN`], not a
/// Verilog/SystemVerilog keyword. Always required.
#[derive(Debug, Clone, PartialEq)]
pub struct NameField {
    /// The table it lives in.
    pub table: &'static str,
    /// Its key in that table.
    pub key: &'static str,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// A boolean field: TOML boolean (`true` or `false`).
#[derive(Debug, Clone, PartialEq)]
pub struct BoolField {
    /// The table it lives in (`fast`).
    pub table: &'static str,
    /// Its key in that table (`pixel_output`).
    pub key: &'static str,
    /// The value used when the field is absent; `None` means required.
    pub default: Option<bool>,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// A choice field: TOML string, one of `options`.
#[derive(Debug, Clone, PartialEq)]
pub struct ChoiceField {
    /// The table it lives in.
    pub table: &'static str,
    /// Its key in that table.
    pub key: &'static str,
    /// Allowed values.
    pub options: &'static [&'static str],
    /// The value used when the field is absent; `None` means required.
    pub default: Option<&'static str>,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// The pattern a design name must match.
pub const NAME_PATTERN: &str = "^[a-z][a-z0-9_]{0,39}$";

/// Maximum length of a design name, in bytes (all ASCII).
pub const NAME_MAX_LEN: usize = 40;

/// `design.name` — string, **required**, `^[a-z][a-z0-9_]{0,39}$`, not a
/// Verilog/SystemVerilog keyword. The prefix of every generated module name
/// and the name of the output directory.
pub const DESIGN_NAME: NameField = NameField {
    table: "design",
    key: "name",
    meaning: "prefix of every generated module name and the output directory name",
};

/// `design.core` — string, **required**, one of [`CoreKind::NAMES`]
/// (`"fast"`). Which accelerator core to generate.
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

/// `image.width` — integer, **required** (core `fast`), allowed `7..=4096`.
/// Image width in pixels, fixed at generation time.
pub const IMAGE_WIDTH: IntField = IntField {
    table: "image",
    key: "width",
    range: 7..=4096,
    default: None,
    meaning: "image width in pixels (generation time)",
};

/// `image.height` — integer, **required** (core `fast`), allowed `7..=4096`.
/// Image height in pixels, fixed at generation time.
pub const IMAGE_HEIGHT: IntField = IntField {
    table: "image",
    key: "height",
    range: 7..=4096,
    default: None,
    meaning: "image height in pixels (generation time)",
};

/// `fast.arc_length` — integer, default `9`, allowed `9..=12`. N, the
/// number of circularly contiguous circle pixels needed for a corner
/// (FAST-N/16), fixed at generation time.
pub const FAST_ARC_LENGTH: IntField = IntField {
    table: "fast",
    key: "arc_length",
    range: 9..=12,
    default: Some(9),
    meaning: "N: contiguous circle pixels needed for a corner (generation time)",
};

/// `fast.threshold` — integer, default `20`, allowed `1..=255`. t, the
/// intensity threshold of the segment test; the reset value of the
/// run-time threshold port.
pub const FAST_THRESHOLD: IntField = IntField {
    table: "fast",
    key: "threshold",
    range: 1..=255,
    default: Some(20),
    meaning: "t: intensity threshold; reset value of the run-time threshold port",
};

/// `fast.pixel_output` — boolean, default `false`. Whether the top also has
/// the per-pixel corner stream `m_axis_corners` (`docs/fast.md`).
pub const FAST_PIXEL_OUTPUT: BoolField = BoolField {
    table: "fast",
    key: "pixel_output",
    default: Some(false),
    meaning: "whether the top has the per-pixel corner stream `m_axis_corners`",
};

/// `tessellation.enabled` — boolean, default `true`. Whether the top has the
/// tile stream `m_axis_tiles`, the best corner of each tile
/// (`docs/tessellation.md`).
pub const TESSELLATION_ENABLED: BoolField = BoolField {
    table: "tessellation",
    key: "enabled",
    default: Some(true),
    meaning: "whether the top has the tile stream `m_axis_tiles` (best corner per tile)",
};

/// `tessellation.tile_width` — integer, default `40`, allowed `1..=4096`.
/// Tile width in pixels, fixed at generation time. With tessellation
/// enabled, `ceil(image.width / tile_width)` is at most [`MAX_TILE_COLUMNS`].
pub const TESSELLATION_TILE_WIDTH: IntField = IntField {
    table: "tessellation",
    key: "tile_width",
    range: 1..=4096,
    default: Some(40),
    meaning: "tile width in pixels (generation time)",
};

/// `tessellation.tile_height` — integer, default `40`, allowed `1..=4096`.
/// Tile height in pixels, fixed at generation time. With tessellation
/// enabled, the grid has at most [`MAX_TILES`] tiles.
pub const TESSELLATION_TILE_HEIGHT: IntField = IntField {
    table: "tessellation",
    key: "tile_height",
    range: 1..=4096,
    default: Some(40),
    meaning: "tile height in pixels (generation time)",
};

/// The most tile columns, `ceil(image.width / tessellation.tile_width)`,
/// allowed when tessellation is enabled (`docs/tessellation.md`).
pub const MAX_TILE_COLUMNS: u64 = 256;

/// The most tiles, `columns * rows`, allowed when tessellation is enabled
/// (`docs/tessellation.md`).
pub const MAX_TILES: u64 = 4096;

/// A field of any type, for listing the schema.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FieldSpec {
    /// An integer field.
    Int(&'static IntField),
    /// A float field.
    Float(&'static FloatField),
    /// A design-name field.
    Name(&'static NameField),
    /// A choice field.
    Choice(&'static ChoiceField),
    /// A boolean field.
    Bool(&'static BoolField),
}

/// A table of the schema.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TableSpec {
    /// Its name (`fast` for `[fast]`).
    pub name: &'static str,
    /// When it is required.
    pub required: &'static str,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// Every table of the schema, in document order.
pub const TABLES: &[TableSpec] = &[
    TableSpec {
        name: "design",
        required: "always",
        meaning: "what to generate and how to name it",
    },
    TableSpec {
        name: "image",
        required: "for core `fast`",
        meaning: "image geometry, fixed at generation time",
    },
    TableSpec {
        name: "fast",
        required: "optional (core `fast` only)",
        meaning: "FAST corner detector parameters (`docs/fast.md`)",
    },
    TableSpec {
        name: "tessellation",
        required: "optional (core `fast` only)",
        meaning: "best corner per tile, the tile stream (`docs/tessellation.md`)",
    },
];

/// Every field of the schema, in document order.
pub const FIELDS: &[FieldSpec] = &[
    FieldSpec::Name(&DESIGN_NAME),
    FieldSpec::Choice(&DESIGN_CORE),
    FieldSpec::Float(&DESIGN_CLOCK_MHZ),
    FieldSpec::Int(&IMAGE_WIDTH),
    FieldSpec::Int(&IMAGE_HEIGHT),
    FieldSpec::Int(&FAST_ARC_LENGTH),
    FieldSpec::Int(&FAST_THRESHOLD),
    FieldSpec::Bool(&FAST_PIXEL_OUTPUT),
    FieldSpec::Bool(&TESSELLATION_ENABLED),
    FieldSpec::Int(&TESSELLATION_TILE_WIDTH),
    FieldSpec::Int(&TESSELLATION_TILE_HEIGHT),
];

/// Formats a float so that it always reads as a float (`100.0`, `1e300`).
pub(crate) fn fmt_float(v: f64) -> String {
    format!("{v:?}")
}

impl FieldSpec {
    /// The table the field lives in.
    pub fn table(&self) -> &'static str {
        match self {
            FieldSpec::Int(f) => f.table,
            FieldSpec::Float(f) => f.table,
            FieldSpec::Name(f) => f.table,
            FieldSpec::Choice(f) => f.table,
            FieldSpec::Bool(f) => f.table,
        }
    }

    /// The field's key in its table.
    pub fn key(&self) -> &'static str {
        match self {
            FieldSpec::Int(f) => f.key,
            FieldSpec::Float(f) => f.key,
            FieldSpec::Name(f) => f.key,
            FieldSpec::Choice(f) => f.key,
            FieldSpec::Bool(f) => f.key,
        }
    }

    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table(), self.key())
    }

    /// The TOML type, in words.
    pub fn type_name(&self) -> &'static str {
        match self {
            FieldSpec::Int(_) => "integer",
            FieldSpec::Float(_) => "float",
            FieldSpec::Name(_) | FieldSpec::Choice(_) => "string",
            FieldSpec::Bool(_) => "boolean",
        }
    }

    /// The default, or `required`.
    pub fn default_str(&self) -> String {
        match self {
            FieldSpec::Int(f) => f.default.map(|d| d.to_string()),
            FieldSpec::Float(f) => f.default.map(fmt_float),
            FieldSpec::Name(_) => None,
            FieldSpec::Choice(f) => f.default.map(|d| format!("\"{d}\"")),
            FieldSpec::Bool(f) => f.default.map(|d| d.to_string()),
        }
        .unwrap_or_else(|| "required".to_string())
    }

    /// The allowed values, as in the messages.
    pub fn allowed_str(&self) -> String {
        match self {
            FieldSpec::Int(f) => f.allowed(),
            FieldSpec::Float(f) => f.allowed(),
            FieldSpec::Name(_) => format!("`{NAME_PATTERN}`, not a Verilog/SystemVerilog keyword"),
            FieldSpec::Choice(f) => f.allowed(),
            FieldSpec::Bool(f) => f.allowed().to_string(),
        }
    }

    /// The one-line meaning.
    pub fn meaning(&self) -> &'static str {
        match self {
            FieldSpec::Int(f) => f.meaning,
            FieldSpec::Float(f) => f.meaning,
            FieldSpec::Name(f) => f.meaning,
            FieldSpec::Choice(f) => f.meaning,
            FieldSpec::Bool(f) => f.meaning,
        }
    }

    /// The field whose dotted path is `path`.
    pub fn find(path: &str) -> Option<FieldSpec> {
        FIELDS.iter().copied().find(|f| f.path() == path)
    }
}

impl IntField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
    /// The allowed range as written in messages: `9..=12`.
    pub fn allowed(&self) -> String {
        format!("{}..={}", self.range.start(), self.range.end())
    }
}

impl FloatField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
    /// The allowed range as written in messages: `1.0..=500.0`.
    pub fn allowed(&self) -> String {
        format!(
            "{}..={}",
            fmt_float(*self.range.start()),
            fmt_float(*self.range.end())
        )
    }
}

impl NameField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
}

impl ChoiceField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
    /// The allowed values as written in messages: `"fast"`.
    pub fn allowed(&self) -> String {
        self.options
            .iter()
            .map(|o| format!("\"{o}\""))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl BoolField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
    /// The allowed values as written in messages: `true or false`.
    pub fn allowed(&self) -> &'static str {
        "true or false"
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
                _ => format!("`{}`", f.allowed_str()),
            },
            f.meaning()
        ));
    }
    s
}
