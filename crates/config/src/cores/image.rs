//! The `[image]` table: the frame size of a core that takes images. A table
//! that cores share (FAST today; an image front end later) rather than own.

use serde::Serialize;

use crate::spec::{FieldSpec, IntField, TableSpec};

/// The `[image]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ImageConfig {
    /// `image.width`: pixels, required, allowed 7..=4096 (generation time).
    pub width: u32,
    /// `image.height`: pixels, required, allowed 7..=4096 (generation time).
    pub height: u32,
}

/// `image.width` — integer, **required** (core `fast`), allowed `7..=4096`.
/// Image width in pixels, fixed at generation time.
pub const IMAGE_WIDTH: IntField = IntField {
    table: "image",
    key: "width",
    range: 7..=4096,
    power_of_two: false,
    default: None,
    meaning: "image width in pixels (generation time)",
};

/// `image.height` — integer, **required** (core `fast`), allowed `7..=4096`.
/// Image height in pixels, fixed at generation time.
pub const IMAGE_HEIGHT: IntField = IntField {
    table: "image",
    key: "height",
    range: 7..=4096,
    power_of_two: false,
    default: None,
    meaning: "image height in pixels (generation time)",
};

/// The table, for the schema.
pub const TABLE: TableSpec = TableSpec {
    name: "image",
    required: "for cores `fast` and `slam_frontend`",
    meaning: "image geometry, fixed at generation time",
};

/// Its fields, in document order.
pub const FIELDS: &[FieldSpec] = &[FieldSpec::Int(&IMAGE_WIDTH), FieldSpec::Int(&IMAGE_HEIGHT)];
