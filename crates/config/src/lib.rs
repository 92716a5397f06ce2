//! Parsing and validation of slamhdl hardware configs. (Outputs are written
//! by `slamhdl-io`.)
//!
//! A hardware config is a TOML file describing one generated design; the
//! schema (every table and field, its type, default and allowed range) is
//! documented in [`schema`] and in `crates/config/SCHEMA.md`.
//!
//! ```
//! use std::path::Path;
//! use slamhdl_config::{parse_str, ConfigFile};
//!
//! let text = "[design]\nname = \"fast_vga\"\ncore = \"fast\"\n\n[image]\nwidth = 640\nheight = 480\n";
//! let ConfigFile::Hardware(cfg) = parse_str(Path::new("configs/fast_vga.toml"), text).unwrap() else {
//!     panic!("not a hardware config");
//! };
//! assert_eq!(cfg.core.as_fast().unwrap().fast.threshold, 20); // the default
//!
//! let bad = text.replace("640", "5000");
//! let err = parse_str(Path::new("configs/fast_vga.toml"), &bad).unwrap_err();
//! assert_eq!(
//!     err.to_string(),
//!     "configs/fast_vga.toml:6:9: field `image.width` = 5000 is out of range (allowed 7..=4096)"
//! );
//! ```
//!
//! The contract: a bad config names the file, the field and the allowed
//! range; every problem of a file is reported (one per line, see
//! [`ConfigError`]); nothing here panics on any input.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod cores;
mod error;
mod keywords;
pub mod reader;
pub mod schema;
mod source;
mod spec;
mod validate;

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde::Serialize;
use sha2::{Digest, Sha256};

pub use error::{ConfigError, Diagnostic, DiagnosticKind, Location};
pub use keywords::{is_hdl_keyword, SYSTEMVERILOG_KEYWORDS};
pub use cores::eventor::EventorConfig;
pub use cores::kzkt::KzktConfig;
pub use cores::fast::{FastConfig, FastCore, TessellationConfig};
pub use cores::image::ImageConfig;
pub use cores::slam_frontend::SlamFrontendConfig;
pub use cores::{CoreConfig, CoreKind};
pub use schema::SCHEMA_VERSION;

/// A validated hardware config (schema version 1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HardwareConfig {
    /// The config file's path, as given to [`parse_file`] / [`parse_str`].
    pub path: PathBuf,
    /// `design.name`: prefix of every generated module name and the output
    /// directory name. Matches `^[a-z][a-z0-9_]{0,39}$` and is not a
    /// Verilog/SystemVerilog keyword. Required.
    pub name: String,
    /// `design.clock_mhz`: target clock in MHz for the XDC constraint;
    /// default 100.0, allowed 1.0..=500.0.
    pub clock_mhz: f64,
    /// `design.core` and the core's own tables ([`CoreConfig::kind`] is
    /// `design.core`).
    pub core: CoreConfig,
    /// The tables of [`schema::DELEGATED_TABLES`] that the file holds
    /// (`emvs`): accepted here, validated by the crate that reads them.
    pub delegated: Vec<&'static str>,
    /// The file's text, for the crates that read its delegated tables
    /// (`slamhdl_emvs::EmvsConfig::from_hardware_str(&cfg.path, &cfg.text)`),
    /// so that they need not read the file again.
    #[serde(skip)]
    pub text: String,
    /// Lowercase hex SHA-256 of the raw config file bytes, for generated
    /// file headers. Overrides ([`HardwareConfig::with_threshold`], ...) do
    /// not change it.
    pub source_hash: String,
}

/// What a TOML config file describes.
#[derive(Debug, Clone, PartialEq)]
pub enum ConfigFile {
    /// A hardware config: it has a `[design]` table.
    Hardware(HardwareConfig),
    /// A config that describes no hardware: no `[design]` table but one of
    /// the tables of [`NON_HARDWARE_TABLES`] (`[scene]`: an event-camera scene
    /// for the simulator; `[emvs]`: parameters of the EMVS host pipeline).
    /// Its contents are validated by the crate that reads it, not here.
    NonHardware {
        /// The file's path, as given.
        path: PathBuf,
        /// The table that says what it is (`scene`, `emvs`).
        kind: &'static str,
    },
}

impl ConfigFile {
    /// The file's path, as given.
    pub fn path(&self) -> &Path {
        match self {
            ConfigFile::Hardware(c) => &c.path,
            ConfigFile::NonHardware { path, .. } => path,
        }
    }

    /// The hardware config, or an error saying that this file is a scene.
    pub fn into_hardware(self) -> Result<HardwareConfig, ConfigError> {
        match self {
            ConfigFile::Hardware(c) => Ok(c),
            ConfigFile::NonHardware { path, kind } => Err(ConfigError::single(
                &path,
                DiagnosticKind::NotHardwareScene,
                None,
                format!("this is a `[{kind}]` config, not a hardware config (`[design]`)"),
            )),
        }
    }
}

/// Top-level tables that mark a config as describing no hardware.
pub const NON_HARDWARE_TABLES: [&str; 2] = ["scene", "emvs"];

pub(crate) fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    let mut s = String::with_capacity(64);
    for b in digest {
        s.push_str(&format!("{b:02x}"));
    }
    s
}

/// Reads and validates the config file at `path`.
///
/// Errors: unreadable file, not UTF-8, not TOML, neither `[design]` nor
/// `[scene]`, or any schema violation (all of them, in file order).
pub fn parse_file(path: &Path) -> Result<ConfigFile, ConfigError> {
    match fs::read(path) {
        Ok(bytes) => parse_bytes(path, &bytes),
        Err(e) => Err(ConfigError::single(
            path,
            DiagnosticKind::Io,
            None,
            format!("cannot read config file: {e}"),
        )),
    }
}

/// [`parse_file`] for a command that generates the hardware for the size of
/// its input (`slamhdl fast`): the rules between `[image]` and the tile grid
/// are left to the caller, who checks them against the size the run uses
/// ([`HardwareConfig::with_image_size`]).
pub fn parse_file_for_run(path: &Path) -> Result<ConfigFile, ConfigError> {
    match fs::read(path) {
        Ok(bytes) => match std::str::from_utf8(&bytes) {
            Ok(text) => validate::validate_with(path, text, &bytes, true),
            Err(_) => parse_bytes(path, &bytes),
        },
        Err(e) => Err(ConfigError::single(path, DiagnosticKind::Io, None, format!("cannot read config file: {e}"))),
    }
}

/// [`parse_str`] with the rules of [`parse_file_for_run`].
pub fn parse_str_for_run(path_for_messages: &Path, text: &str) -> Result<ConfigFile, ConfigError> {
    validate::validate_with(path_for_messages, text, text.as_bytes(), true)
}

/// [`parse_file`] for a file that must be a hardware config.
pub fn parse_hardware_file(path: &Path) -> Result<HardwareConfig, ConfigError> {
    parse_file(path)?.into_hardware()
}

/// Validates raw file bytes; `path_for_messages` is used in diagnostics and
/// stored in the config. `source_hash` is the SHA-256 of `bytes`.
pub fn parse_bytes(path_for_messages: &Path, bytes: &[u8]) -> Result<ConfigFile, ConfigError> {
    match std::str::from_utf8(bytes) {
        Ok(text) => validate::validate(path_for_messages, text, bytes),
        Err(e) => Err(reader::utf8_error(path_for_messages, bytes, e.valid_up_to())),
    }
}

/// Validates config text; `path_for_messages` is used in diagnostics and
/// stored in the config. `source_hash` is the SHA-256 of the UTF-8 bytes
/// of `text`.
pub fn parse_str(path_for_messages: &Path, text: &str) -> Result<ConfigFile, ConfigError> {
    validate::validate(path_for_messages, text, text.as_bytes())
}

/// Every `*.toml` file under `dir`, recursively, sorted by path (component
/// by component, byte order), so the result is deterministic. Symbolic links
/// to files are included; symbolic links to directories are not followed.
pub fn find_configs(dir: &Path) -> Result<Vec<PathBuf>, ConfigError> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), ConfigError> {
        let io_err = |p: &Path, e: io::Error| {
            ConfigError::single(
                p,
                DiagnosticKind::Io,
                None,
                format!("cannot read directory: {e}"),
            )
        };
        let entries = fs::read_dir(dir).map_err(|e| io_err(dir, e))?;
        for entry in entries {
            let entry = entry.map_err(|e| io_err(dir, e))?;
            let path = entry.path();
            let ty = entry.file_type().map_err(|e| io_err(&path, e))?;
            if ty.is_dir() {
                walk(&path, out)?;
            } else if path.extension().is_some_and(|x| x == "toml") {
                let is_file = ty.is_file() || (ty.is_symlink() && path.is_file());
                if is_file {
                    out.push(path);
                }
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, &mut out)?;
    out.sort();
    Ok(out)
}

impl HardwareConfig {
    /// The first 16 hex characters of [`HardwareConfig::source_hash`].
    pub fn config_hash_short(&self) -> String {
        self.source_hash.chars().take(16).collect()
    }

    /// A copy with `image.width` and `image.height` replaced, validated
    /// against the schema ranges and the cross-field rules (a larger image
    /// can have too many tiles). Diagnostics are labelled `--width` and
    /// `--height`; use [`HardwareConfig::with_int_override`] for other labels.
    pub fn with_image_size(&self, width: u32, height: u32) -> Result<Self, ConfigError> {
        self.with_int_overrides(&[
            ("--width", "image.width", i64::from(width)),
            ("--height", "image.height", i64::from(height)),
        ])
    }

    /// A copy with `fast.threshold` replaced, validated against its range:
    /// `--threshold: `fast.threshold` = 300 is out of range (allowed 1..=255)`.
    pub fn with_threshold(&self, threshold: i64) -> Result<Self, ConfigError> {
        self.with_int_override("--threshold", "fast.threshold", threshold)
    }

    /// A copy with `tessellation.tile_width` and `tessellation.tile_height`
    /// replaced, validated like [`HardwareConfig::with_image_size`];
    /// diagnostics are labelled `--tile-width` and `--tile-height`:
    /// `--tile-width: `tessellation.tile_width` = 0 is out of range (allowed 1..=4096)`.
    pub fn with_tiles(&self, tile_width: i64, tile_height: i64) -> Result<Self, ConfigError> {
        self.with_int_overrides(&[
            ("--tile-width", "tessellation.tile_width", tile_width),
            ("--tile-height", "tessellation.tile_height", tile_height),
        ])
    }

    /// A copy with the integer field `field` (a dotted path such as
    /// `fast.arc_length`) set to `value`, validated against the schema; the
    /// diagnostic is labelled with `flag` (the command-line option).
    pub fn with_int_override(
        &self,
        flag: &str,
        field: &str,
        value: i64,
    ) -> Result<Self, ConfigError> {
        self.with_int_overrides(&[(flag, field, value)])
    }

    /// Several integer overrides `(flag, field, value)` at once; every
    /// invalid one is reported. When they are all in range, the cross-field
    /// rules are checked on the result; a violation is labelled with the
    /// flags of the overridden fields it involves
    /// (`--width, --height: too many tiles: ...`).
    pub fn with_int_overrides(&self, overrides: &[(&str, &str, i64)]) -> Result<Self, ConfigError> {
        let mut out = self.clone();
        let mut diags = Vec::new();
        let overridable: Vec<String> = schema::FIELDS
            .iter()
            .filter(|f| matches!(f, schema::FieldSpec::Int(_)))
            .map(|f| f.path())
            .collect();
        for &(flag, field, value) in overrides {
            let mut diag = |kind, msg: String| {
                diags.push(Diagnostic {
                    path: self.path.clone(),
                    location: None,
                    kind,
                    field: Some(field.to_string()),
                    message: format!("{flag}: {msg}"),
                })
            };
            let spec = match schema::FieldSpec::find(field) {
                Some(schema::FieldSpec::Int(f)) => f,
                _ => {
                    diag(
                        DiagnosticKind::UnknownField,
                        format!(
                            "`{field}` is not an integer field that can be overridden; expected one of: {}",
                            overridable.join(", ")
                        ),
                    );
                    continue;
                }
            };
            if !spec.allows(value) {
                diag(
                    DiagnosticKind::OutOfRange,
                    validate::int_out_of_range(spec, value),
                );
                continue;
            }
            if !out.core.set_int(field, value) {
                let core = out.core.kind();
                diag(DiagnosticKind::UnknownField, format!("`{field}` is not a field of core `{core}`"));
            }
        }
        if diags.is_empty() {
            for e in out.core.cross_errors() {
                let mut flags: Vec<&str> = Vec::new();
                for &(flag, field, _) in overrides {
                    if e.involves.contains(&field) && !flags.contains(&flag) {
                        flags.push(flag);
                    }
                }
                let field = overrides
                    .iter()
                    .map(|&(_, field, _)| field)
                    .find(|f| e.involves.contains(f))
                    .or_else(|| e.blame.first().copied());
                diags.push(Diagnostic {
                    path: self.path.clone(),
                    location: None,
                    kind: DiagnosticKind::Conflict,
                    field: field.map(str::to_string),
                    message: if flags.is_empty() {
                        e.message
                    } else {
                        format!("{}: {}", flags.join(", "), e.message)
                    },
                });
            }
        }
        if diags.is_empty() {
            Ok(out)
        } else {
            Err(ConfigError::new(diags))
        }
    }
}
