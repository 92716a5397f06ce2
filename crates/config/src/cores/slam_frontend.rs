//! The SLAM front end (`design.core = "slam_frontend"`, issue 12): FAST and
//! the tessellation (the shared tables `[image]`, `[fast]` and
//! `[tessellation]`, read as the `fast` core reads them), BRIEF (`[brief]`)
//! and the Hamming correlator array (`[correlator]`) on one pixel stream
//! (`docs/brief.md`).

use serde::Serialize;
use toml_edit::TableLike;

use super::fast::{self, FastCore};
use crate::reader::TomlReader;
use crate::spec::{read_table, report_cross_errors, BoolField, CrossError, FieldSpec, IntField, TableSpec};

/// The tables that apply only to this core: its own parameter table first.
pub const TABLE_NAMES: &[&str] = &["brief", "correlator"];

/// The tables it shares with the `fast` core.
pub const SHARED_TABLES: &[&str] = &["image", "fast", "tessellation"];

/// The `[brief]` table (`docs/brief.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct BriefConfig {
    /// `brief.seed`: the seed of the 128 test pairs (generation time).
    pub seed: u32,
    /// `brief.pixel_output`: whether the top has the per-pixel descriptor
    /// stream `m_axis_descriptors`.
    pub pixel_output: bool,
}

/// The `[correlator]` table (`docs/brief.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct CorrelatorConfig {
    /// `correlator.cores`: M, the correlator cores.
    pub cores: u32,
    /// `correlator.corners_only`: only FAST corners are candidates.
    pub corners_only: bool,
}

/// Everything a front-end design is generated from besides `[design]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SlamFrontendConfig {
    /// `[image]`, `[fast]` and `[tessellation]`, as the `fast` core's.
    pub fast: FastCore,
    /// `[brief]`.
    pub brief: BriefConfig,
    /// `[correlator]`.
    pub correlator: CorrelatorConfig,
}

/// `brief.seed` — integer, default `1`, allowed `0..=4294967295`. The seed
/// of the generator of the 128 test pairs (`docs/brief.md`, rule 5); the
/// pairs depend on nothing else.
pub const BRIEF_SEED: IntField = IntField {
    table: "brief",
    key: "seed",
    range: 0..=4_294_967_295,
    power_of_two: false,
    default: Some(1),
    meaning: "seed of the 128 BRIEF test pairs; they depend on nothing else (generation time)",
};

/// `brief.pixel_output` — boolean, default `false`. Whether the top also
/// has the per-pixel descriptor stream `m_axis_descriptors`.
pub const BRIEF_PIXEL_OUTPUT: BoolField = BoolField {
    table: "brief",
    key: "pixel_output",
    default: Some(false),
    meaning: "whether the top has the per-pixel descriptor stream `m_axis_descriptors`",
};

/// `correlator.cores` — integer, default `20`, allowed `1..=64`. M, the
/// correlator cores, each matching one reference in its ROI per frame.
pub const CORRELATOR_CORES: IntField = IntField {
    table: "correlator",
    key: "cores",
    range: 1..=64,
    power_of_two: false,
    default: Some(20),
    meaning: "M: correlator cores, one reference and ROI each (generation time)",
};

/// `correlator.corners_only` — boolean, default `false`. Whether only FAST
/// corners are candidates of the correlator cores.
pub const CORRELATOR_CORNERS_ONLY: BoolField = BoolField {
    table: "correlator",
    key: "corners_only",
    default: Some(false),
    meaning: "whether only FAST corners are correlator candidates (generation time)",
};

/// The least image width and height: the 9 x 9 BRIEF patch.
pub const MIN_IMAGE_SIZE: u32 = 9;

/// The core's own tables, for the schema.
pub const TABLES: &[TableSpec] = &[
    TableSpec {
        name: "brief",
        required: "optional (core `slam_frontend` only)",
        meaning: "BRIEF descriptors (`docs/brief.md`)",
    },
    TableSpec {
        name: "correlator",
        required: "optional (core `slam_frontend` only)",
        meaning: "the Hamming correlator array (`docs/brief.md`)",
    },
];

/// The fields of its own tables, in document order.
pub const FIELDS: &[FieldSpec] = &[
    FieldSpec::Int(&BRIEF_SEED),
    FieldSpec::Bool(&BRIEF_PIXEL_OUTPUT),
    FieldSpec::Int(&CORRELATOR_CORES),
    FieldSpec::Bool(&CORRELATOR_CORNERS_ONLY),
];

/// The rules between fields: the tile stream is the front end's output, and
/// the image holds at least one 9 x 9 patch.
fn cross_field_errors(fast: &FastCore, image_from_run: bool) -> Vec<CrossError> {
    let mut out = Vec::new();
    if !fast.tessellation.enabled {
        out.push(CrossError {
            blame: &["tessellation.enabled"],
            involves: &["tessellation.enabled"],
            message: "`tessellation.enabled` = false: the SLAM front end sends the tile corners with their descriptors, \
                      so the tessellation is required"
                .to_string(),
        });
    }
    if !image_from_run {
        for (field, v) in [("image.width", fast.image.width), ("image.height", fast.image.height)] {
            if v < MIN_IMAGE_SIZE {
                out.push(CrossError {
                    blame: if field == "image.width" { &["image.width"] } else { &["image.height"] },
                    involves: if field == "image.width" { &["image.width"] } else { &["image.height"] },
                    message: format!(
                        "`{field}` = {v} is too small for the SLAM front end: the 9 x 9 BRIEF patch needs \
                         at least {MIN_IMAGE_SIZE} (allowed {MIN_IMAGE_SIZE}..=4096)"
                    ),
                });
            }
        }
    }
    out
}

/// Reads the core's tables from the file's `root` (the shared ones by
/// [`fast::read`]). `None` after a diagnostic.
pub fn read(r: &mut TomlReader<'_>, root: &dyn TableLike, chosen: bool, image_from_run: bool) -> Option<SlamFrontendConfig> {
    // when the design's core is not known, the `fast` core checks the
    // shared tables: this core checks only its own
    let fast = if chosen { fast::read(r, root, chosen, image_from_run) } else { None };
    let b = read_table(r, root, FIELDS, "brief", false);
    let seed = BRIEF_SEED.read(r, b.as_ref());
    let brief_pixels = BRIEF_PIXEL_OUTPUT.read(r, b.as_ref());
    let c = read_table(r, root, FIELDS, "correlator", false);
    let cores = CORRELATOR_CORES.read(r, c.as_ref());
    let corners_only = CORRELATOR_CORNERS_ONLY.read(r, c.as_ref());
    let fast = fast?;
    // the shared tables again, only to place the diagnostics (fast::read
    // has reported their own problems)
    let mut shared = |name: &str| root.get(name).filter(|i| i.is_table_like()).and_then(|_| r.table(root, name, None));
    let (image_t, tess_t) = (shared("image"), shared("tessellation"));
    report_cross_errors(r, cross_field_errors(&fast, image_from_run), &[image_t.as_ref(), tess_t.as_ref()]);
    Some(SlamFrontendConfig {
        fast,
        brief: BriefConfig { seed: u32::try_from(seed?).ok()?, pixel_output: brief_pixels? },
        correlator: CorrelatorConfig { cores: u32::try_from(cores?).ok()?, corners_only: corners_only? },
    })
}

/// Sets the integer field `field` (dotted) to `value`, already checked
/// against the field's range; `false` when the core has no such field.
pub fn set_int(c: &mut SlamFrontendConfig, field: &str, value: i64) -> bool {
    match field {
        "brief.seed" => c.brief.seed = value as u32,
        "correlator.cores" => c.correlator.cores = value as u32,
        _ => return fast::set_int(&mut c.fast, field, value),
    }
    true
}

/// The rules between fields that `c` violates: the `fast` core's and this
/// core's own.
pub fn cross_errors(c: &SlamFrontendConfig) -> Vec<CrossError> {
    let mut out = fast::cross_errors(&c.fast);
    out.extend(cross_field_errors(&c.fast, false));
    out
}
