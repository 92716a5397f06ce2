//! The cores a hardware config can generate, and the dispatch over them.
//!
//! Each core kind owns a module here (`fast`, `eventor`): its config struct, its
//! tables and fields (field specs, listed in [`crate::schema::FIELDS`]), how
//! they are read and checked, the rules between them and the integer
//! fields that command-line options may override. Shared tables have a
//! module of their own (`image`, used by `fast`); `slam_frontend` reads the
//! `fast` core's tables with `fast::read`. This module only
//! dispatches on the kind.
//!
//! # Adding a core
//!
//! 1. A module `cores/<core>.rs` with its config struct, its `TABLE_NAMES`,
//!    `TABLES` and `FIELDS`, and `read`, `set_int` and `cross_errors`
//!    (see `fast.rs`).
//! 2. A variant of [`CoreKind`] and of [`CoreConfig`], and one arm in each
//!    `match` below.
//! 3. Its tables and fields in [`crate::schema::TABLES`] and
//!    [`crate::schema::FIELDS`]; regenerate the field table of `SCHEMA.md`.

pub mod eventor;
pub mod fast;
pub mod image;
pub mod kzkt;
pub mod slam_frontend;

use std::fmt;

use serde::Serialize;
use toml_edit::TableLike;

use crate::reader::TomlReader;
use crate::spec::CrossError;

/// The kind of accelerator core a config generates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CoreKind {
    /// The FAST-9/16 (up to FAST-12/16) corner detector, `docs/fast.md`.
    /// Its parameters are in the `[fast]` table.
    Fast,
    /// Eventor's EMVS accelerator (issue 10): `[eventor]`, with its DSI and
    /// packet size in the `[emvs]` table.
    Eventor,
    /// The SLAM front end of Piat et al. (issue 12): FAST, the tessellation,
    /// BRIEF and the correlator array; `[image]`, `[fast]` and
    /// `[tessellation]` as the `fast` core's, `[brief]`, `[correlator]`.
    #[serde(rename = "slam_frontend")]
    SlamFrontend,
    /// The EKF covariance update `P - K Z K^T` of Piat et al. (issue 13):
    /// `[kzkt]`.
    Kzkt,
}

impl CoreKind {
    /// Every core, in the order they are listed in messages.
    pub const ALL: &'static [CoreKind] = &[CoreKind::Fast, CoreKind::Eventor, CoreKind::SlamFrontend, CoreKind::Kzkt];

    /// The names accepted in `design.core`, in the order of [`CoreKind::ALL`].
    pub const NAMES: &'static [&'static str] = &["fast", "eventor", "slam_frontend", "kzkt"];

    /// The name used in `design.core`.
    pub fn as_str(self) -> &'static str {
        match self {
            CoreKind::Fast => "fast",
            CoreKind::Eventor => "eventor",
            CoreKind::SlamFrontend => "slam_frontend",
            CoreKind::Kzkt => "kzkt",
        }
    }

    /// The core's own parameter table (`[fast]`), if it has one.
    pub fn table(self) -> Option<&'static str> {
        self.tables().first().copied()
    }

    /// Every table that applies only to this core: its own parameter table
    /// ([`CoreKind::table`]) first, then the others (`[tessellation]`).
    pub fn tables(self) -> &'static [&'static str] {
        match self {
            CoreKind::Fast => fast::TABLE_NAMES,
            CoreKind::Eventor => eventor::TABLE_NAMES,
            CoreKind::SlamFrontend => slam_frontend::TABLE_NAMES,
            CoreKind::Kzkt => kzkt::TABLE_NAMES,
        }
    }

    /// The shared tables this core reads (`[image]` for `fast`).
    pub fn shared_tables(self) -> &'static [&'static str] {
        match self {
            CoreKind::Fast => &["image"],
            CoreKind::Eventor => &[],
            CoreKind::SlamFrontend => slam_frontend::SHARED_TABLES,
            CoreKind::Kzkt => &[],
        }
    }

    /// The core named `name` in `design.core`.
    pub fn from_name(name: &str) -> Option<CoreKind> {
        CoreKind::ALL.iter().copied().find(|c| c.as_str() == name)
    }

    /// Reads this core's tables from the file's `root` (see [`fast::read`]
    /// for `chosen` and `image_from_run`).
    pub(crate) fn read(self, r: &mut TomlReader<'_>, root: &dyn TableLike, chosen: bool, image_from_run: bool) -> Option<CoreConfig> {
        match self {
            CoreKind::Fast => fast::read(r, root, chosen, image_from_run).map(CoreConfig::Fast),
            CoreKind::Eventor => eventor::read(r, root, chosen).map(CoreConfig::Eventor),
            CoreKind::SlamFrontend => {
                slam_frontend::read(r, root, chosen, image_from_run).map(CoreConfig::SlamFrontend)
            }
            CoreKind::Kzkt => kzkt::read(r, root, chosen).map(CoreConfig::Kzkt),
        }
    }
}

impl fmt::Display for CoreKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The configuration of the design's core: one variant per [`CoreKind`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum CoreConfig {
    /// `design.core = "fast"`: `[image]`, `[fast]`, `[tessellation]`.
    Fast(fast::FastCore),
    /// `design.core = "eventor"`: `[eventor]` (and `[emvs]`, read by `slamhdl-emvs`).
    Eventor(eventor::EventorConfig),
    /// `design.core = "slam_frontend"`: `[image]`, `[fast]`, `[tessellation]`,
    /// `[brief]`, `[correlator]`.
    #[serde(rename = "slam_frontend")]
    SlamFrontend(slam_frontend::SlamFrontendConfig),
    /// `design.core = "kzkt"`: `[kzkt]`.
    Kzkt(kzkt::KzktConfig),
}

impl CoreConfig {
    /// Which core it is.
    pub fn kind(&self) -> CoreKind {
        match self {
            CoreConfig::Fast(_) => CoreKind::Fast,
            CoreConfig::Eventor(_) => CoreKind::Eventor,
            CoreConfig::SlamFrontend(_) => CoreKind::SlamFrontend,
            CoreConfig::Kzkt(_) => CoreKind::Kzkt,
        }
    }

    /// The FAST core's configuration, if this is one.
    pub fn as_fast(&self) -> Option<&fast::FastCore> {
        match self {
            CoreConfig::Fast(c) => Some(c),
            _ => None,
        }
    }

    /// [`CoreConfig::as_fast`], mutable.
    pub fn as_fast_mut(&mut self) -> Option<&mut fast::FastCore> {
        match self {
            CoreConfig::Fast(c) => Some(c),
            _ => None,
        }
    }

    /// The FAST detector and tessellation of a `fast` or `slam_frontend`
    /// core (`[image]`, `[fast]`, `[tessellation]`).
    pub fn fast_part(&self) -> Option<&fast::FastCore> {
        match self {
            CoreConfig::Fast(c) => Some(c),
            CoreConfig::SlamFrontend(c) => Some(&c.fast),
            _ => None,
        }
    }

    /// [`CoreConfig::fast_part`], mutable.
    pub fn fast_part_mut(&mut self) -> Option<&mut fast::FastCore> {
        match self {
            CoreConfig::Fast(c) => Some(c),
            CoreConfig::SlamFrontend(c) => Some(&mut c.fast),
            _ => None,
        }
    }

    /// The SLAM front end's configuration, if this is one.
    pub fn as_slam_frontend(&self) -> Option<&slam_frontend::SlamFrontendConfig> {
        match self {
            CoreConfig::SlamFrontend(c) => Some(c),
            _ => None,
        }
    }

    /// [`CoreConfig::as_slam_frontend`], mutable.
    pub fn as_slam_frontend_mut(&mut self) -> Option<&mut slam_frontend::SlamFrontendConfig> {
        match self {
            CoreConfig::SlamFrontend(c) => Some(c),
            _ => None,
        }
    }

    /// The Eventor core's configuration, if this is one.
    pub fn as_eventor(&self) -> Option<&eventor::EventorConfig> {
        match self {
            CoreConfig::Eventor(c) => Some(c),
            _ => None,
        }
    }

    /// The `P - K Z K^T` core's configuration, if this is one.
    pub fn as_kzkt(&self) -> Option<&kzkt::KzktConfig> {
        match self {
            CoreConfig::Kzkt(c) => Some(c),
            _ => None,
        }
    }

    /// Sets the integer field `field` (dotted) to `value`, already checked
    /// against its range; `false` when the core has no such field.
    pub(crate) fn set_int(&mut self, field: &str, value: i64) -> bool {
        match self {
            CoreConfig::Fast(c) => fast::set_int(c, field, value),
            CoreConfig::Eventor(c) => eventor::set_int(c, field, value),
            CoreConfig::SlamFrontend(c) => slam_frontend::set_int(c, field, value),
            CoreConfig::Kzkt(c) => kzkt::set_int(c, field, value),
        }
    }

    /// The rules between fields that the configuration violates.
    pub(crate) fn cross_errors(&self) -> Vec<CrossError> {
        match self {
            CoreConfig::Fast(c) => fast::cross_errors(c),
            CoreConfig::Eventor(c) => eventor::cross_errors(c),
            CoreConfig::SlamFrontend(c) => slam_frontend::cross_errors(c),
            CoreConfig::Kzkt(c) => kzkt::cross_errors(c),
        }
    }
}
