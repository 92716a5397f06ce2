//! The FAST core (`design.core = "fast"`): its tables `[fast]` and
//! `[tessellation]` (and the shared `[image]`), their fields, how they are
//! read and checked, and the rules between them.

use serde::Serialize;
use toml_edit::TableLike;

use super::image::{self, ImageConfig, IMAGE_HEIGHT, IMAGE_WIDTH};
use crate::reader::TomlReader;
use crate::spec::{read_table, report_cross_errors, BoolField, CrossError, FieldSpec, IntField, TableSpec};

/// The tables that apply only to this core: its own parameter table first.
pub const TABLE_NAMES: &[&str] = &["fast", "tessellation"];

/// The `[fast]` table: parameters of the FAST corner detector (`docs/fast.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct FastConfig {
    /// `fast.arc_length`: N, contiguous circle pixels needed for a corner;
    /// default 9, allowed 9..=12 (generation time).
    pub arc_length: u32,
    /// `fast.threshold`: t, the intensity threshold; the reset value of the
    /// run-time threshold port; default 20, allowed 1..=255.
    pub threshold: u8,
    /// `fast.pixel_output`: whether the top also has the per-pixel corner
    /// stream `m_axis_corners`; default false. At least one of this and
    /// [`TessellationConfig::enabled`] is true.
    pub pixel_output: bool,
}

impl Default for FastConfig {
    fn default() -> Self {
        FastConfig {
            arc_length: FAST_ARC_LENGTH.default.unwrap_or(9) as u32,
            threshold: FAST_THRESHOLD.default.unwrap_or(20) as u8,
            pixel_output: FAST_PIXEL_OUTPUT.default.unwrap_or(false),
        }
    }
}

/// The `[tessellation]` table: the best corner of each tile, the tile stream
/// `m_axis_tiles` (`docs/tessellation.md`). With `enabled`, the grid has at
/// most [`MAX_TILE_COLUMNS`] columns, `ceil(image.width / tile_width)`, and
/// at most [`MAX_TILES`] tiles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct TessellationConfig {
    /// `tessellation.enabled`: whether the top has the tile stream
    /// `m_axis_tiles`; default true.
    pub enabled: bool,
    /// `tessellation.tile_width`: pixels, default 40, allowed 1..=4096
    /// (generation time).
    pub tile_width: u32,
    /// `tessellation.tile_height`: pixels, default 40, allowed 1..=4096
    /// (generation time).
    pub tile_height: u32,
}

impl Default for TessellationConfig {
    fn default() -> Self {
        TessellationConfig {
            enabled: TESSELLATION_ENABLED.default.unwrap_or(true),
            tile_width: TESSELLATION_TILE_WIDTH.default.unwrap_or(40) as u32,
            tile_height: TESSELLATION_TILE_HEIGHT.default.unwrap_or(40) as u32,
        }
    }
}

/// Everything a FAST design is generated from besides `[design]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct FastCore {
    /// The `[image]` table.
    pub image: ImageConfig,
    /// The `[fast]` table (defaults when absent).
    pub fast: FastConfig,
    /// The `[tessellation]` table (defaults when absent).
    pub tessellation: TessellationConfig,
}

/// `fast.arc_length` — integer, default `9`, allowed `9..=12`. N, the
/// number of circularly contiguous circle pixels needed for a corner
/// (FAST-N/16), fixed at generation time.
pub const FAST_ARC_LENGTH: IntField = IntField {
    table: "fast",
    key: "arc_length",
    range: 9..=12,
    power_of_two: false,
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
    power_of_two: false,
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
    power_of_two: false,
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
    power_of_two: false,
    default: Some(40),
    meaning: "tile height in pixels (generation time)",
};

/// The most tile columns, `ceil(image.width / tessellation.tile_width)`,
/// allowed when tessellation is enabled (`docs/tessellation.md`).
pub const MAX_TILE_COLUMNS: u64 = 256;

/// The most tiles, `columns * rows`, allowed when tessellation is enabled
/// (`docs/tessellation.md`).
pub const MAX_TILES: u64 = 4096;

/// The core's own tables, for the schema.
pub const TABLES: &[TableSpec] = &[
    TableSpec {
        name: "fast",
        required: "optional (cores `fast` and `slam_frontend`)",
        meaning: "FAST corner detector parameters (`docs/fast.md`)",
    },
    TableSpec {
        name: "tessellation",
        required: "optional (cores `fast` and `slam_frontend`)",
        meaning: "best corner per tile, the tile stream (`docs/tessellation.md`)",
    },
];

/// The fields of its own tables, in document order.
pub const FIELDS: &[FieldSpec] = &[
    FieldSpec::Int(&FAST_ARC_LENGTH),
    FieldSpec::Int(&FAST_THRESHOLD),
    FieldSpec::Bool(&FAST_PIXEL_OUTPUT),
    FieldSpec::Bool(&TESSELLATION_ENABLED),
    FieldSpec::Int(&TESSELLATION_TILE_WIDTH),
    FieldSpec::Int(&TESSELLATION_TILE_HEIGHT),
];

/// The message of the "no output" rule.
pub(crate) const NO_OUTPUT: &str =
    "the design would have no output: set fast.pixel_output = true or tessellation.enabled = true";

/// The values that the rules between fields look at; `None` for a value
/// that was rejected (a rule needing it is then not checked).
#[derive(Debug, Clone, Copy, Default)]
struct CrossValues {
    width: Option<u32>,
    height: Option<u32>,
    pixel_output: Option<bool>,
    tessellation_enabled: Option<bool>,
    tile_width: Option<u32>,
    tile_height: Option<u32>,
}

impl CrossValues {
    fn of(c: &FastCore) -> Self {
        CrossValues {
            width: Some(c.image.width),
            height: Some(c.image.height),
            pixel_output: Some(c.fast.pixel_output),
            tessellation_enabled: Some(c.tessellation.enabled),
            tile_width: Some(c.tessellation.tile_width),
            tile_height: Some(c.tessellation.tile_height),
        }
    }
}

/// Checks the rules between fields (`schema` module docs): the tile grid
/// limits, when tessellation is enabled and the sizes are valid, and that
/// the design has an output.
fn cross_field_errors(v: &CrossValues) -> Vec<CrossError> {
    let mut out = Vec::new();
    let ceil_div = |a: u32, b: u32| u64::from(a).div_ceil(u64::from(b.max(1)));
    if v.tessellation_enabled == Some(true) {
        if let (Some(w), Some(tw)) = (v.width, v.tile_width) {
            let cols = ceil_div(w, tw);
            if cols > MAX_TILE_COLUMNS {
                out.push(CrossError {
                    blame: &["tessellation.tile_width", "image.width"],
                    involves: &["image.width", "tessellation.tile_width"],
                    message: format!(
                        "too many tile columns: ceil(`image.width` / `tessellation.tile_width`) \
                         = ceil({w} / {tw}) = {cols}, at most {MAX_TILE_COLUMNS} are allowed"
                    ),
                });
            }
            if let (Some(h), Some(th)) = (v.height, v.tile_height) {
                let rows = ceil_div(h, th);
                let tiles = cols * rows;
                if tiles > MAX_TILES {
                    out.push(CrossError {
                        blame: &["tessellation.tile_height", "tessellation.tile_width", "image.height"],
                        involves: &["image.width", "image.height", "tessellation.tile_width", "tessellation.tile_height"],
                        message: format!(
                            "too many tiles: ceil(`image.width` / `tessellation.tile_width`) \
                             * ceil(`image.height` / `tessellation.tile_height`) \
                             = ceil({w} / {tw}) * ceil({h} / {th}) = {cols} * {rows} = {tiles}, \
                             at most {MAX_TILES} are allowed"
                        ),
                    });
                }
            }
        }
    }
    if v.pixel_output == Some(false) && v.tessellation_enabled == Some(false) {
        out.push(CrossError {
            blame: &["tessellation.enabled", "fast.pixel_output"],
            involves: &["fast.pixel_output", "tessellation.enabled"],
            message: NO_OUTPUT.to_string(),
        });
    }
    out
}

/// Reads the core's tables from the file's `root`. `chosen`: the design's
/// core is `fast` (else its core is invalid and the tables present are
/// checked, none required). With `image_from_run` the rules between
/// `[image]` and the tile grid are left to the caller, whose run replaces
/// the image size. `None` after a diagnostic.
pub fn read(r: &mut TomlReader<'_>, root: &dyn TableLike, chosen: bool, image_from_run: bool) -> Option<FastCore> {
    let image = read_table(r, root, image::FIELDS, "image", chosen);
    let width = IMAGE_WIDTH.read(r, image.as_ref());
    let height = IMAGE_HEIGHT.read(r, image.as_ref());

    let fast = read_table(r, root, FIELDS, "fast", false);
    let arc_length = FAST_ARC_LENGTH.read(r, fast.as_ref());
    let threshold = FAST_THRESHOLD.read(r, fast.as_ref());
    let pixel_output = FAST_PIXEL_OUTPUT.read(r, fast.as_ref());

    let tessellation = read_table(r, root, FIELDS, "tessellation", false);
    let tess_enabled = TESSELLATION_ENABLED.read(r, tessellation.as_ref());
    let tile_width = TESSELLATION_TILE_WIDTH.read(r, tessellation.as_ref());
    let tile_height = TESSELLATION_TILE_HEIGHT.read(r, tessellation.as_ref());

    // Rules between fields, on the values that passed their own checks.
    let u32_of = |v: Option<i64>| v.and_then(|v| u32::try_from(v).ok());
    let cross = CrossValues {
        width: if image_from_run { None } else { u32_of(width) },
        height: if image_from_run { None } else { u32_of(height) },
        pixel_output,
        tessellation_enabled: tess_enabled,
        tile_width: u32_of(tile_width),
        tile_height: u32_of(tile_height),
    };
    report_cross_errors(r, cross_field_errors(&cross), &[image.as_ref(), fast.as_ref(), tessellation.as_ref()]);

    Some(FastCore {
        image: ImageConfig { width: u32_of(width)?, height: u32_of(height)? },
        fast: FastConfig {
            arc_length: u32_of(arc_length)?,
            threshold: u8::try_from(threshold?).ok()?,
            pixel_output: pixel_output?,
        },
        tessellation: TessellationConfig {
            enabled: tess_enabled?,
            tile_width: u32_of(tile_width)?,
            tile_height: u32_of(tile_height)?,
        },
    })
}

/// Sets the integer field `field` (dotted) to `value`, already checked
/// against the field's range; `false` when the core has no such field.
pub fn set_int(c: &mut FastCore, field: &str, value: i64) -> bool {
    // In range, so the conversions cannot fail.
    match field {
        "image.width" => c.image.width = value as u32,
        "image.height" => c.image.height = value as u32,
        "fast.arc_length" => c.fast.arc_length = value as u32,
        "fast.threshold" => c.fast.threshold = value as u8,
        "tessellation.tile_width" => c.tessellation.tile_width = value as u32,
        "tessellation.tile_height" => c.tessellation.tile_height = value as u32,
        _ => return false,
    }
    true
}

/// The rules between fields that `c` violates.
pub fn cross_errors(c: &FastCore) -> Vec<CrossError> {
    cross_field_errors(&CrossValues::of(c))
}
